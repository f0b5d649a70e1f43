"""Saving and loading networks: one layer for every saved network, two versioned formats.

Every file snakelab writes for a network is one ``.npz`` (numpy's zip of arrays, no pickles),
written atomically by :func:`atomic_write` (a temporary file in the same folder, then renamed:
an interrupted save leaves the old file as it was). There are two formats, each with its
version in :data:`VERSIONS` (one scheme: a file of another version is refused with an error
naming both versions):

- **state** (:func:`save_network`, :func:`load_network`): the complete state of a network,
  to continue exactly where it stopped (same spikes and weights for the same inputs). It holds
  ``version``, a JSON ``config`` with everything needed to rebuild the network (sizes,
  resolution, delays, dopamine mode, the :class:`~snakelab.snn.params.LIFParams` and
  :class:`~snakelab.snn.params.RSTDPParams` fields, ``"kind"``), and one array per field of
  the :class:`~snakelab.snn.state.NetworkState` under the short keys of :data:`FILE_KEYS`
  (kept since version 1, so that old files load). The state is taken at the last
  volume-transmitter delivery, as :attr:`~snakelab.snn.network.RSTDPNetwork.weights` reads it.
- **trained** (:func:`save_trained`, :func:`load_trained`): a trained network's weights (and
  connection ``mask``, if it has one) with its provenance in a JSON ``meta``: the task it was
  trained for (checked on loading), the snakelab version, the seed, the exact command, what
  the training did. This is what a task ships (``snakelab.data``) and what ``snakelab train``
  writes.

This module imports no network. Each kind of network registers itself, with the functions
that turn it into arrays and back (:func:`register_state`, :func:`register_trained`), from its
own module: :mod:`snakelab.snn.network` registers ``"rstdp"``, :mod:`snakelab.snn.hidden`
``"hidden"``, :mod:`snakelab.snn.masked` ``"masked"``, and a task may register its own (the
avoidance task's coward network, ``"coward"``). A file of a kind that nobody registered is
refused with an error that names the kind.
"""

from __future__ import annotations

import json
import os
import tempfile
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

import numpy as np

#: Version of each file format this snakelab writes and reads.
VERSIONS = {"state": 1, "trained": 1}

#: Version of the ``.npz`` state format written by :func:`save_network`.
STATE_VERSION = VERSIONS["state"]

#: Version of the trained-network format written by :func:`save_trained`.
TRAINED_VERSION = VERSIONS["trained"]

#: The ``format`` entry of a trained-network file's ``meta``.
TRAINED_FORMAT = "snakelab trained network"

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


# -- one writer, one version check -------------------------------------------------------------
def to_json(data: dict) -> str:
    """``data`` as JSON, numpy scalars and arrays written as Python numbers and lists (a
    parameter given as ``np.float32(250)`` or a seed as ``np.int64(3)`` is valid everywhere
    else, and failed only here, after the training)."""
    def plain(value):
        if isinstance(value, np.generic):
            return value.item()
        if isinstance(value, np.ndarray):
            return value.tolist()
        raise TypeError(f"{type(value).__name__} {value!r} cannot be written to a network file")

    return json.dumps(data, default=plain)


def atomic_write(path, write: Callable[[Any], None]) -> None:
    """Write a file through ``write(binary file)`` so that it appears whole or not at all.

    The data go to a temporary file in the same folder, which is then renamed over ``path``
    (the folder is made if needed). If ``write`` fails, or the process is interrupted, the
    temporary file is removed and an existing ``path`` stays as it was. The new file gets the
    permissions of any file the user creates (the umask), not a temporary file's private ones.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(suffix=path.suffix or ".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            write(f)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def check_version(found, fmt: str, path) -> None:
    """Refuse a file of ``fmt`` (``"state"`` or ``"trained"``) whose version is not ours."""
    expected = VERSIONS[fmt]
    if found != expected:
        raise ValueError(f"path {str(path)!r} has {fmt} format version {found!r}; this snakelab "
                         f"reads version {expected}")


# -- registered kinds ---------------------------------------------------------------------------
@dataclass(frozen=True)
class StateKind:
    """How one kind of network is written to and rebuilt from the state format.

    Attributes:
        name: the ``"kind"`` in the file's config.
        cls: the network class (``save_network`` picks the kind by ``isinstance``).
        config: net -> JSON-able config (without ``"kind"``).
        arrays: net -> {file key: array}, the state synced to its last delivery.
        build: (config, rng) -> a fresh network of that configuration.
        set_arrays: (net, arrays, path) -> None, copy the saved state in (checking shapes).
        what: the kind in words, for error messages ("a network with a hidden layer").
    """

    name: str
    cls: type
    config: Callable
    arrays: Callable
    build: Callable
    set_arrays: Callable
    what: str = ""


@dataclass(frozen=True)
class TrainedKind:
    """How one kind of network is written to and rebuilt from the trained format.

    Attributes:
        name: the ``"kind"`` in the file's meta.
        cls: the network class (``save_trained`` picks the kind by ``isinstance``; the most
            derived registered class wins).
        meta: net -> JSON-able facts the kind needs to rebuild it (e.g. ``"stdp"``, ``"lif"``).
        arrays: net -> {name: array}; ``"weights"`` always, ``"mask"`` where the network has one.
        build: (meta, arrays, plastic, rng) -> the network.
    """

    name: str
    cls: type
    meta: Callable
    arrays: Callable
    build: Callable


_STATE: dict[str, StateKind] = {}
_TRAINED: dict[str, TrainedKind] = {}


def register_state(kind: StateKind) -> StateKind:
    """Register ``kind`` with the state format (called by the network's own module)."""
    _STATE[kind.name] = kind
    return kind


def register_trained(kind: TrainedKind) -> TrainedKind:
    """Register ``kind`` with the trained format (called by the network's own module)."""
    _TRAINED[kind.name] = kind
    return kind


def _kind_of(net, kinds: dict):
    matches = [k for k in kinds.values() if isinstance(net, k.cls)]
    if not matches:
        names = ", ".join(sorted(k.cls.__name__ for k in kinds.values()))
        raise TypeError(f"net must be one of the networks registered with snakelab.snn.io "
                        f"({names}), got {type(net).__name__}")
    # the most derived class: a subclass registered for itself wins over its base
    return max(matches, key=lambda k: len(k.cls.__mro__))


def _registered(kinds: dict, name: str, path, fmt: str):
    if name not in kinds:
        raise ValueError(f"path {str(path)!r} holds a network of kind {name!r}, which no module "
                         f"has registered with snakelab.snn.io's {fmt} format (registered: "
                         f"{sorted(kinds)}); import the module that defines it first")
    return kinds[name]


# -- the state format ---------------------------------------------------------------------------
def write_state_file(path, config: dict, arrays: dict) -> None:
    """Write a versioned network state: ``version``, a JSON ``config`` and named arrays (to
    ``path``, with ``.npz`` added when it has another suffix, as :func:`numpy.savez` does)."""
    path = Path(path)
    if path.suffix != ".npz":
        path = path.with_name(path.name + ".npz")
    atomic_write(path, lambda f: np.savez(f, version=np.array(STATE_VERSION),
                                          config=np.array(to_json(config)), **arrays))


def read_state_file(path, what: str = "network") -> tuple[dict, dict]:
    """(config, {name: array}) of a file written by :func:`write_state_file`.

    Raises:
        FileNotFoundError: no file at ``path``.
        ValueError: the file is not an .npz archive, has no version/config (not a snakelab
            state) or another version.
    """
    p = Path(path)
    if not p.is_file() and p.suffix != ".npz" and p.with_name(p.name + ".npz").is_file():
        p = p.with_name(p.name + ".npz")            # as write_state_file named it
    if not p.is_file():
        raise FileNotFoundError(f"path: no {what} state file at {str(p)!r} (file not found)")
    try:
        f = np.load(p, allow_pickle=False)
    except (ValueError, OSError, EOFError, zipfile.BadZipFile) as exc:   # damaged or empty
        why = "not a NumPy file" if "pickle" in str(exc) else f"{type(exc).__name__}: {exc}"
        raise ValueError(f"path: {str(p)!r} is not a snakelab {what} state (.npz): {why}") from exc
    if not hasattr(f, "files"):
        raise ValueError(f"path: {str(p)!r} is not a snakelab {what} state (.npz), it holds "
                         f"a single array")
    with f:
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


def state_arrays(state, prefix: str = "") -> dict[str, np.ndarray]:
    """The arrays of a :class:`~snakelab.snn.state.NetworkState` under their file keys
    (:data:`FILE_KEYS`), with ``prefix``."""
    return {prefix + FILE_KEYS[name]: a for name, a in state.arrays().items()}


def set_state(state, arrays: dict, path, sizes: str = "") -> None:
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
    for key, table in (("h_len", "h_t"), ("vt_len", "vt_t")):   # lengths index those tables
        n, cap = np.asarray(arrays[key]), live[table].shape[-1]
        if n.size and not (np.issubdtype(n.dtype, np.integer) and 0 <= n.min()
                           and n.max() <= cap):
            raise ValueError(f"{path} is damaged: state '{key}' must hold integers in [0, "
                             f"{cap}] (the entries of '{table}'), got {n.tolist()}")
    for key, ref in live.items():
        ref[...] = arrays[key]


#: The kind of a state file written before files named their kind.
_DEFAULT_STATE_KIND = "rstdp"


def save_network(net, path) -> None:
    """Write the complete state of ``net`` (weights, traces, neuron state, pending spikes) to
    the ``.npz`` file ``path`` (atomically).

    Raises:
        TypeError: ``net`` is not a network registered with the state format.
    """
    kind = _kind_of(net, _STATE)
    config = {**kind.config(net), "kind": kind.name}
    write_state_file(path, config, kind.arrays(net))


def _read_kind(path, kind: str | None) -> tuple[StateKind, dict, dict]:
    what = "network" if kind is None else _STATE[kind].cls.__name__ if kind in _STATE else kind
    cfg, arrays = read_state_file(path, what)
    found = cfg.get("kind", _DEFAULT_STATE_KIND)
    if kind is not None and found != kind:
        def words(k):
            return (_STATE[k].what or f"a network of kind {k!r}") if k in _STATE else repr(k)
        loader = f"{_STATE[found].cls.__name__}.load" if found in _STATE else "its own loader"
        raise ValueError(f"{path} holds {words(found)}, not {words(kind)}; load it with "
                         f"{loader} or snakelab.snn.load_network")
    return _registered(_STATE, found, path, "state"), cfg, arrays


def load_network(path, rng: np.random.Generator | None = None, *, kind: str | None = None):
    """Rebuild whichever network ``path`` holds (or check that it is of ``kind``).

    Raises:
        FileNotFoundError: no file at ``path``.
        ValueError: not a snakelab network state, another version, another kind than asked
            for, or arrays whose shapes do not match the configuration.
    """
    k, cfg, arrays = _read_kind(path, kind)
    net = k.build(cfg, rng)
    k.set_arrays(net, arrays, path)
    return net


def load_state(net, path) -> None:
    """Load the state saved by :func:`save_network` into ``net``: kind, shapes and configuration
    (neurons, synapses, timing) must match; a file of another configuration is refused (its
    weights and traces belong to that one: load it as it was saved with ``load_network``)."""
    kind = _kind_of(net, _STATE)
    _, cfg, arrays = _read_kind(path, kind.name)
    mine = json.loads(to_json(kind.config(net)))
    theirs = {k: v for k, v in cfg.items() if k != "kind"}
    sizes = {"n_inputs", "n_outputs", "n_hidden"}           # the shape check names those
    differ = [k for k in sorted((set(mine) | set(theirs)) - sizes) if mine.get(k) != theirs.get(k)]
    if differ:
        k = differ[0]
        raise ValueError(f"{path} holds a network of another configuration ({', '.join(differ)} "
                         f"differ; {k}: {theirs.get(k)!r} in the file, {mine.get(k)!r} here): "
                         f"load it as saved with {type(net).__name__}.load or "
                         f"snakelab.snn.load_network")
    kind.set_arrays(net, arrays, path)


# -- the trained format -------------------------------------------------------------------------
def save_trained(path, network, *, task: str, seed: int | None = None, command: str = "",
                 extra: dict | None = None) -> None:
    """Save a trained network's weights and provenance to a versioned ``.npz`` (atomically).

    Args:
        path: the ``.npz`` file.
        network: a network of a registered trained kind (its weights, its ``mask`` if it has
            one, and what its kind needs to rebuild it).
        task: which task it was trained for (checked on loading), e.g. ``"tracking"``.
        seed, command: how it was made (the exact command line and seed).
        extra: more JSON-able facts (e.g. training steps, episodes).

    Raises:
        TypeError: ``network`` is not of a registered kind, or ``task`` not a string.
    """
    from snakelab import __version__

    if not isinstance(task, str) or not task:
        raise TypeError(f"task must be a non-empty str, got {task!r}")
    kind = _kind_of(network, _TRAINED)
    arrays = kind.arrays(network)
    meta = {"format": TRAINED_FORMAT, "version": TRAINED_VERSION, "task": task,
            "snakelab_version": __version__, "seed": None if seed is None else int(seed),
            "command": command, "n_inputs": int(network.n_inputs),
            "n_outputs": int(network.n_outputs), **kind.meta(network), "kind": kind.name}
    extra = dict(extra or {})
    clash = sorted(set(extra) & set(meta))
    if clash:
        raise ValueError(f"extra must not set the file's own entries {clash} (they say what the "
                         f"file holds); got extra keys {sorted(extra)}")
    text = to_json({**meta, **extra})
    atomic_write(path, lambda f: np.savez(f, meta=np.array(text), **arrays))


def is_network_file(path) -> bool:
    """Whether ``path`` is a file that snakelab wrote (a trained network or a network state):
    the CLI overwrites only those."""
    try:
        f = np.load(Path(path), allow_pickle=False)
    except Exception:  # noqa: BLE001 - anything unreadable is not ours
        return False
    if not hasattr(f, "files"):
        return False
    with f:
        if "version" in f.files and "config" in f.files:
            return True
        if "meta" not in f.files:
            return False
        try:
            return json.loads(str(f["meta"])).get("format") == TRAINED_FORMAT
        except (ValueError, AttributeError):
            return False


def read_trained(path, task: str | tuple[str, ...]) -> tuple[dict, dict[str, np.ndarray]]:
    """Read and check a file written by :func:`save_trained` for ``task`` (or for any of a
    tuple of names of one task: its name and older spellings), without building the network.

    Returns:
        (meta, arrays): the saved provenance, and ``"weights"`` ((n_inputs, n_outputs) finite
        floats) plus ``"mask"`` (bools of the same shape) if the network had one.

    Raises:
        FileNotFoundError: no such file.
        ValueError: not a snakelab trained-network file, a damaged one, another format version,
            a network for another task, or weights (or a mask) of the wrong shape.
    """
    accepted = (task,) if isinstance(task, str) else tuple(task)
    if not accepted or not all(isinstance(t, str) and t for t in accepted):
        raise ValueError(f"task must be a task name or a tuple of names, got {task!r}")
    path = Path(path)
    if path.is_dir():
        raise FileNotFoundError(f"path {str(path)!r} is a folder, not a trained network (.npz)")
    if not path.is_file():
        raise FileNotFoundError(f"no trained network at path {str(path)!r}")
    try:
        f = np.load(path, allow_pickle=False)
        if not hasattr(f, "files"):
            raise ValueError("it holds a single array, not an .npz archive")
        with f:
            meta = json.loads(str(f["meta"]))
            arrays = {"weights": np.array(f["weights"], dtype=float)}
            if "mask" in f.files:
                arrays["mask"] = np.array(f["mask"])
    except (KeyError, ValueError, OSError, EOFError, zipfile.BadZipFile,
            json.JSONDecodeError) as exc:
        # numpy's message for a file that is no array at all suggests unpickling: not here
        why = ("not a NumPy file" if "pickle" in str(exc)
               else f"{type(exc).__name__}: {exc}")
        raise ValueError(f"path {str(path)!r} is not a readable snakelab trained-network file "
                         f"({why})") from exc
    if not isinstance(meta, dict) or meta.get("format") != TRAINED_FORMAT:
        raise ValueError(f"path {str(path)!r} is not a snakelab trained-network file")
    check_version(meta.get("version"), "trained", path)
    if meta.get("task") not in accepted:
        raise ValueError(f"path {str(path)!r} holds a network for the task {meta.get('task')!r}, "
                         f"not {accepted[0]!r}")
    weights = arrays["weights"]
    shape = (meta.get("n_inputs"), meta.get("n_outputs"))
    if weights.shape != shape or not np.all(np.isfinite(weights)):
        raise ValueError(f"path {str(path)!r} is damaged: weights of shape {weights.shape}, "
                         f"expected {shape} finite values")
    mask = arrays.get("mask")
    if mask is not None and (mask.dtype != bool or mask.shape != shape):
        raise ValueError(f"path {str(path)!r} is damaged: a mask of shape {mask.shape} and type "
                         f"{mask.dtype}, expected {shape} bools")
    return meta, arrays


def trained_kind(meta: dict, arrays: dict) -> str:
    """The kind of a trained file: its ``meta["kind"]``, or, for files written before files
    named their kind, ``"coward"`` for a masked network saved for the avoidance task,
    ``"masked"`` for another masked one and ``"rstdp"`` otherwise."""
    if "kind" in meta:
        return str(meta["kind"])
    if "mask" in arrays:
        return "coward" if meta.get("task") == "avoidance" else "masked"
    return "rstdp"


def load_trained(path, *, task: str | tuple[str, ...], plastic: bool = False, seed: int = 0,
                 kind: str | None = None):
    """Load a network saved by :func:`save_trained` for ``task``.

    Args:
        path: the ``.npz`` file.
        task: the task it must have been trained for (or a tuple of its names).
        plastic: ``False`` (default) freezes the weights.
        seed: seed of the network's random state (its Poisson inputs).
        kind: the kind it must be (e.g. ``"rstdp"``); ``None``: whatever the file holds.

    Returns:
        (network, meta).

    Raises:
        FileNotFoundError: no such file.
        ValueError: as :func:`read_trained`; a kind nobody registered or not ``kind``; or a
            file whose arrays its kind cannot take (a damaged file).
        TypeError: ``plastic`` not a bool.
    """
    from snakelab import _validate as check

    seed = check.integer("seed", seed, lo=0)
    if not isinstance(plastic, (bool, np.bool_)):
        raise TypeError(f"plastic must be a bool, got {plastic!r}")
    meta, arrays = read_trained(path, task)
    found = trained_kind(meta, arrays)
    if kind is not None and found != kind:
        raise ValueError(f"path {str(path)!r} holds a network of kind {found!r} (task "
                         f"{meta.get('task')!r}), not {kind!r}")
    k = _registered(_TRAINED, found, path, "trained")
    try:
        net = k.build(meta, arrays, bool(plastic), np.random.default_rng(seed))
    except (ValueError, TypeError, KeyError) as exc:
        raise ValueError(f"path {str(path)!r} is damaged: {exc}") from exc
    return net, meta
