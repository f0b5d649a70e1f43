"""Saving and loading R-STDP networks: the versioned ``.npz`` state format.

A saved network is one ``.npz`` file (numpy's zip of arrays, no pickles) holding

- ``version``: the format version, :data:`STATE_VERSION`;
- ``config``: a JSON string with everything needed to rebuild the network (sizes,
  resolution, delays, dopamine mode, the :class:`~snakelab.snn.params.LIFParams` and
  :class:`~snakelab.snn.params.RSTDPParams` fields); networks with a hidden layer also
  have ``"kind": "hidden"``;
- the complete state (:class:`~snakelab.snn.state.NetworkState`) as one array per field,
  under ``state_<key>`` (``hidden_state_<key>`` and ``output_state_<key>`` for the two layers
  of a :class:`~snakelab.snn.hidden.HiddenRSTDPNetwork`), the keys of :data:`FILE_KEYS`.

Version 1 is the format snakelab has written since save/load existed; its short array keys
(``kplus``, ``h_t``, ``vt_len`` …) are kept, mapped to the named fields of the state by
:data:`FILE_KEYS`, so that files written before the state had names still load and files
written now load in those versions too. A file of another version is refused with an error
that names both versions.

The state is taken at the last volume-transmitter delivery (every synapse brought up to
it, as :attr:`~snakelab.snn.network.RSTDPNetwork.weights` reads it), so a loaded network
continues exactly as the saved one does (same spikes and weights for the same inputs).
"""

from __future__ import annotations

import json
from dataclasses import asdict
from pathlib import Path

import numpy as np

from snakelab.snn.hidden import HiddenRSTDPNetwork
from snakelab.snn.network import RSTDPNetwork
from snakelab.snn.params import LIFParams, RSTDPParams
from snakelab.snn.state import NetworkState

#: Version of the ``.npz`` state format written by :func:`save_network`.
STATE_VERSION = 1

#: File key (format version 1) of every state array, by ``"<group>.<field>"`` of
#: :meth:`NetworkState.arrays <snakelab.snn.state.NetworkState.arrays>`.
FILE_KEYS = {
    "neurons.u": "u", "neurons.I_ex": "I_ex", "neurons.dI_ex": "dI_ex", "neurons.I_in": "I_in",
    "neurons.dI_in": "dI_in", "neurons.refractory": "refractory", "neurons.ring_ex": "ring_ex",
    "neurons.ring_in": "ring_in",
    "synapses.w": "w", "synapses.c": "c", "synapses.n": "n", "synapses.K_plus": "kplus",
    "synapses.t_last": "t_last", "synapses.n_time": "n_t", "synapses.n_index": "didx",
    "archive.t": "h_t", "archive.K_minus": "h_K", "archive.reads": "h_cnt",
    "archive.length": "h_len", "archive.K_minus_last": "kminus", "archive.last_spike": "last_spike",
    "transmitter.t": "vt_t", "transmitter.m": "vt_m", "transmitter.length": "vt_len",
    "pending": "pending", "t_step": "t_step",
}

_HIDDEN = "hidden"


# -- the file --------------------------------------------------------------------------------
def write_state_file(path, config: dict, arrays: dict) -> None:
    """Write a versioned network state: ``version``, a JSON ``config`` and named arrays."""
    np.savez(Path(path), version=np.array(STATE_VERSION), config=np.array(json.dumps(config)),
             **arrays)


def read_state_file(path, what: str = "network") -> tuple[dict, dict]:
    """(config, {name: array}) of a file written by :func:`write_state_file`.

    Raises:
        FileNotFoundError: no file at ``path``.
        ValueError: the file is not an .npz archive, has no version/config (not a snakelab
            state) or another version.
    """
    p = Path(path)
    if not p.is_file():
        raise FileNotFoundError(f"path: no {what} state file at {str(p)!r} (file not found)")
    try:
        f = np.load(p, allow_pickle=False)
    except (ValueError, OSError) as exc:
        raise ValueError(f"path: {str(p)!r} is not a snakelab {what} state (.npz): {exc}") from exc
    with f:
        if not hasattr(f, "files"):
            raise ValueError(f"path: {str(p)!r} is not a snakelab {what} state (.npz), it holds "
                             f"a single array")
        if "version" not in f or "config" not in f:
            raise ValueError(f"{path} is not a snakelab {what} state (no version/config)")
        version = int(f["version"])
        if version != STATE_VERSION:
            raise ValueError(f"{path} has state version {version}, this snakelab reads version "
                             f"{STATE_VERSION}")
        cfg = json.loads(str(f["config"]))
        arrays = {k: f[k] for k in f.files if k not in ("version", "config")}
    return cfg, arrays


def strip_prefix(arrays: dict, prefix: str) -> dict:
    """The arrays whose names start with ``prefix``, under their names without it."""
    return {k[len(prefix):]: v for k, v in arrays.items() if k.startswith(prefix)}


def state_arrays(state: NetworkState, prefix: str = "") -> dict[str, np.ndarray]:
    """The arrays of ``state`` under their file keys (:data:`FILE_KEYS`), with ``prefix``."""
    return {prefix + FILE_KEYS[name]: a for name, a in state.arrays().items()}


def set_state(state: NetworkState, arrays: dict, path, sizes: str = "") -> None:
    """Copy ``arrays`` (file keys, no prefix) into ``state`` in place, after checking that
    every array is there with the shape ``state`` has.

    Raises:
        ValueError: an array is missing or has another shape (``sizes`` describes the
            network in the message, e.g. "8 inputs, 2 outputs").
    """
    live = {FILE_KEYS[name]: a for name, a in state.arrays().items()}
    missing = set(live) - set(arrays)
    if missing:
        raise ValueError(f"{path} lacks state arrays {sorted(missing)}")
    for key, ref in live.items():
        if arrays[key].shape != ref.shape:
            raise ValueError(f"{path}: state '{key}' has shape {arrays[key].shape}, this network "
                             f"needs {ref.shape}" + (f" ({sizes})" if sizes else ""))
    for key, ref in live.items():
        ref[...] = arrays[key]


# -- networks --------------------------------------------------------------------------------
def _config(net: RSTDPNetwork) -> dict:
    return {"n_inputs": net.n_inputs, "n_outputs": net.n_outputs, "dt": net.dt,
            "step_ms": net.step_ms, "delay": net.delay, "min_delay": net.min_delay,
            "dopamine": net.dopamine_mode, "plastic": net.plastic,
            "deliver_interval": net.deliver_interval,
            "lif": asdict(net.lif), "stdp": asdict(net.stdp)}


def _hidden_config(net: HiddenRSTDPNetwork) -> dict:
    return {"kind": _HIDDEN, "n_inputs": net.n_inputs, "n_hidden": net.n_hidden,
            "n_outputs": net.n_outputs, "dt": net.dt, "step_ms": net.step_ms, "delay": net.delay,
            "min_delay": net.min_delay, "dopamine": net.dopamine_mode,
            "hidden_plastic": net.hidden_plastic, "deliver_interval": net.deliver_interval,
            "lif": asdict(net.output.lif), "hidden_lif": asdict(net.hidden.lif),
            "stdp": asdict(net.output.stdp), "hidden_stdp": asdict(net.hidden.stdp)}


def _sizes(net: RSTDPNetwork) -> str:
    return f"{net.n_inputs} inputs, {net.n_outputs} outputs"


def save_network(net: RSTDPNetwork | HiddenRSTDPNetwork, path) -> None:
    """Write the complete state of ``net`` (weights, traces, neuron state, pending spikes) to
    the ``.npz`` file ``path``.

    Raises:
        TypeError: ``net`` is neither an RSTDPNetwork nor a HiddenRSTDPNetwork.
    """
    if isinstance(net, HiddenRSTDPNetwork):
        net.hidden._sync()
        net.output._sync()
        arrays = state_arrays(net.hidden.state, "hidden_state_")
        arrays.update(state_arrays(net.output.state, "output_state_"))
        write_state_file(path, _hidden_config(net), arrays)
    elif isinstance(net, RSTDPNetwork):
        net._sync()
        write_state_file(path, _config(net), state_arrays(net.state, "state_"))
    else:
        raise TypeError(f"net must be an RSTDPNetwork or HiddenRSTDPNetwork, got {type(net).__name__}")


def _read(path, hidden: bool) -> tuple[dict, dict]:
    what = "HiddenRSTDPNetwork" if hidden else "RSTDPNetwork"
    cfg, arrays = read_state_file(path, what)
    if hidden and cfg.get("kind") != _HIDDEN:
        raise ValueError(f"{path} holds a network without hidden layer; use RSTDPNetwork.load")
    if not hidden and cfg.get("kind") == _HIDDEN:
        raise ValueError(f"{path} holds a network with a hidden layer; use HiddenRSTDPNetwork.load")
    return cfg, arrays


def load_rstdp(path, rng: np.random.Generator | None = None) -> RSTDPNetwork:
    """Rebuild an :class:`RSTDPNetwork` saved by :func:`save_network`.

    Raises:
        ValueError: the file is not a snakelab network state, has another version, holds a
            network with a hidden layer, or its arrays do not match the shapes its
            configuration implies.
    """
    cfg, arrays = _read(path, hidden=False)
    net = RSTDPNetwork(cfg["n_inputs"], cfg["n_outputs"], lif=LIFParams(**cfg["lif"]),
                       stdp=RSTDPParams(**cfg["stdp"]), rng=rng, dt=cfg["dt"],
                       step_ms=cfg["step_ms"], delay=cfg["delay"], min_delay=cfg["min_delay"],
                       dopamine=cfg["dopamine"], plastic=cfg["plastic"],
                       deliver_interval=cfg["deliver_interval"])
    set_state(net.state, strip_prefix(arrays, "state_"), path, _sizes(net))
    return net


def load_hidden(path, rng: np.random.Generator | None = None) -> HiddenRSTDPNetwork:
    """Rebuild a :class:`HiddenRSTDPNetwork` saved by :func:`save_network`.

    Raises:
        ValueError: not a snakelab hidden-layer state, another version, or arrays whose
            shapes do not match the configuration.
    """
    cfg, arrays = _read(path, hidden=True)
    net = HiddenRSTDPNetwork(cfg["n_inputs"], cfg["n_hidden"], cfg["n_outputs"],
                             lif=LIFParams(**cfg["lif"]), hidden_lif=LIFParams(**cfg["hidden_lif"]),
                             stdp=RSTDPParams(**cfg["stdp"]),
                             hidden_stdp=RSTDPParams(**cfg["hidden_stdp"]),
                             hidden_plastic=cfg["hidden_plastic"], rng=rng, dt=cfg["dt"],
                             step_ms=cfg["step_ms"], delay=cfg["delay"], min_delay=cfg["min_delay"],
                             dopamine=cfg["dopamine"], deliver_interval=cfg["deliver_interval"])
    _set_layers(net, arrays, path)
    return net


def _set_layers(net: HiddenRSTDPNetwork, arrays: dict, path) -> None:
    set_state(net.hidden.state, strip_prefix(arrays, "hidden_state_"), path, _sizes(net.hidden))
    set_state(net.output.state, strip_prefix(arrays, "output_state_"), path, _sizes(net.output))


def load_network(path, rng: np.random.Generator | None = None) -> RSTDPNetwork | HiddenRSTDPNetwork:
    """Rebuild whichever network ``path`` holds (with or without hidden layer)."""
    cfg, _ = read_state_file(path)
    return load_hidden(path, rng) if cfg.get("kind") == _HIDDEN else load_rstdp(path, rng)


def load_state(net: RSTDPNetwork | HiddenRSTDPNetwork, path) -> None:
    """Load the state saved by :func:`save_network` into ``net`` (shapes must match)."""
    if isinstance(net, HiddenRSTDPNetwork):
        _, arrays = _read(path, hidden=True)
        _set_layers(net, arrays, path)
    else:
        _, arrays = _read(path, hidden=False)
        set_state(net.state, strip_prefix(arrays, "state_"), path, _sizes(net))
