"""An R-STDP network whose outputs hear only some of the inputs: a connection mask.

The obstacle-avoidance network of thesis §6.4.4.2 is wired this way (Braitenberg's "coward":
each output neuron is connected only to the sensors of the opposite side). A forbidden synapse
does not exist, so its weight is 0 through any training: the network is built from one
:class:`~snakelab.snn.network.RSTDPNetwork` per output, holding only the inputs that output is
allowed, and :attr:`MaskedRSTDPNetwork.weights` shows the (inputs × outputs) matrix with zeros
where the mask forbids a connection.

It takes input *spikes* (whatever made them: integrate-and-fire input neurons, Poisson trains),
one control step at a time, and can be given a reward after an episode
(:meth:`MaskedRSTDPNetwork.deliver`, Algorithm 2's terminal reward).

Units: ms, pA (NEST's, as in the rest of :mod:`snakelab.snn`).
"""

from __future__ import annotations

from dataclasses import asdict

import numpy as np

from snakelab import _validate as check
from snakelab.snn import io
from snakelab.snn.network import RSTDPNetwork
from snakelab.snn.params import LIFParams, RSTDPParams

__all__ = ["MaskedRSTDPNetwork"]


class MaskedRSTDPNetwork:
    """Input spikes → LIF outputs through R-STDP synapses, output j hearing only the inputs
    with ``mask[:, j]``.

    Args:
        mask: (n_inputs, n_outputs) bool connection mask; every output needs an input.
        w_init: (low, high) for U(low, high) pA on the allowed synapses, or an
            (n_inputs, n_outputs) array (0 where the mask forbids a connection).
        rng: seed or generator of the initial weights and the networks' random state.
        plastic: ``False`` freezes the weights.
        stdp: synapse parameters (:class:`~snakelab.snn.RSTDPParams`).
        lif: the output neurons (:class:`~snakelab.snn.LIFParams`, default Table A.2).

    Raises:
        ValueError: a mask that is not 2-D boolean, an output without inputs, weights where
            the mask forbids a synapse.
    """

    def __init__(self, mask, w_init=(500.0, 501.0), rng=0, plastic: bool = True,
                 stdp: RSTDPParams | None = None, lif: LIFParams | None = None) -> None:
        raw = np.asarray(mask)
        if raw.dtype != bool and not (np.issubdtype(raw.dtype, np.number)
                                      and np.all(np.isin(raw, (0, 1)))):
            raise ValueError(f"mask must hold booleans (or 0/1), got values of type {raw.dtype}"
                             f"{'' if raw.dtype == object else ' other than 0 and 1'}")
        self.mask = raw.astype(bool)
        if self.mask.ndim != 2 or self.mask.shape[1] < 1 or self.mask.shape[0] < 1:
            raise ValueError(f"mask must have shape (n_inputs, n_outputs), got {self.mask.shape}")
        if not self.mask.any(axis=0).all():
            raise ValueError(f"mask must give every output at least one input, got columns "
                             f"{self.mask.any(axis=0).tolist()}")
        self.stdp = stdp if stdp is not None else RSTDPParams()
        check.instance("stdp", self.stdp, RSTDPParams)
        lif = lif if lif is not None else LIFParams()
        check.instance("lif", lif, LIFParams)
        rng = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(
            check.integer("rng", rng, lo=0))
        self.n_inputs, self.n_outputs = self.mask.shape
        self.plastic = bool(check.instance("plastic", plastic, (bool, np.bool_), "bool"))
        if isinstance(w_init, tuple) and len(w_init) == 2 and np.ndim(w_init[0]) == 0:
            lo, hi = (check.real("w_init low", w_init[0], unit="pA"),
                      check.real("w_init high", w_init[1], unit="pA"))
            full = np.where(self.mask, rng.uniform(lo, hi, size=self.mask.shape), 0.0)
        else:
            full = check.array("w_init", w_init, self.mask.shape)
            if np.any(full[~self.mask] != 0):
                raise ValueError("w_init must be 0 where the mask forbids a connection")
        self._inputs = [np.flatnonzero(self.mask[:, j]) for j in range(self.n_outputs)]
        self.nets = [RSTDPNetwork(len(idx), 1, lif=lif, stdp=self.stdp,
                                  w_init=full[idx, j:j + 1].copy(), rng=rng, plastic=self.plastic)
                     for j, idx in enumerate(self._inputs)]

    @property
    def lif(self) -> LIFParams:
        """The output neurons' parameters."""
        return self.nets[0].lif

    @property
    def weights(self) -> np.ndarray:
        """(n_inputs, n_outputs) weights, pA; 0 where the mask forbids a connection (a copy)."""
        w = np.zeros(self.mask.shape)
        for j, (idx, net) in enumerate(zip(self._inputs, self.nets)):
            w[idx, j] = net.weights[:, 0]
        return w

    @weights.setter
    def weights(self, value) -> None:
        w = check.array("weights", value, self.mask.shape)
        if np.any(w[~self.mask] != 0):
            raise ValueError("weights must be 0 where the mask forbids a connection")
        for j, (idx, net) in enumerate(zip(self._inputs, self.nets)):
            net.weights = w[idx, j:j + 1]

    def frozen(self, seed: int = 0) -> "MaskedRSTDPNetwork":
        """A frozen copy of this network's weights and parameters, its random state started
        afresh from ``seed`` (the same seed, the same run)."""
        return MaskedRSTDPNetwork(self.mask, w_init=self.weights, rng=seed, plastic=False,
                                  stdp=self.stdp, lif=self.lif)

    def reset(self, rng=None) -> None:
        """A new episode: nothing to reset (the synapses keep what they learned)."""

    def step_spikes(self, spikes, reward=None) -> np.ndarray:
        """One control step of input spikes.

        Args:
            spikes: (grid steps of one control step, n_inputs) spike counts.
            reward: ``None`` or (n_outputs,) rewards.

        Returns:
            (n_outputs,) spike counts of the outputs.
        """
        r = None if reward is None else check.array("reward", reward, (self.n_outputs,))
        return np.array([int(net.step_spikes(spikes[:, idx], None if r is None else r[j:j + 1])[0])
                         for j, (idx, net) in enumerate(zip(self._inputs, self.nets))])

    def deliver(self, reward, seconds: float = 1.0) -> None:
        """Give a reward after an episode: write it, then run ``seconds`` of silent input, so
        the dopamine (τ_n) acts on the eligibility the episode left behind.

        Args:
            reward: (n_outputs,) rewards (the synapses' λ scales them).
            seconds: s of silence, > 0.
        """
        r = check.array("reward", reward, (self.n_outputs,))
        if not self.plastic or not np.any(r):
            return
        n = max(1, int(round(check.real("seconds", seconds, 0.0, 60.0, lo_open=True, unit="s")
                             / (self.nets[0].step_ms / 1000.0))))
        for j, (idx, net) in enumerate(zip(self._inputs, self.nets)):
            silent = np.zeros((net.step_steps, len(idx)), dtype=np.int64)
            net.step_spikes(silent, r[j:j + 1])
            for _ in range(n - 1):
                net.step_spikes(silent, np.zeros(1))


# -- the trained format (snakelab.snn.io) -------------------------------------------------------
def trained_meta(net: MaskedRSTDPNetwork) -> dict:
    """What the trained format keeps of a masked network besides its weights and mask."""
    return {"stdp": asdict(net.stdp), "lif": asdict(net.lif)}


def trained_arrays(net: MaskedRSTDPNetwork) -> dict:
    """The weights and the mask of a masked network, for the trained format."""
    return {"weights": np.asarray(net.weights), "mask": np.asarray(net.mask, dtype=bool)}


def _build(meta: dict, arrays: dict, plastic: bool, rng) -> MaskedRSTDPNetwork:
    if "mask" not in arrays:
        raise ValueError("a masked network needs its connection mask")
    return MaskedRSTDPNetwork(arrays["mask"], w_init=arrays["weights"], rng=rng, plastic=plastic,
                              stdp=RSTDPParams(**meta["stdp"]), lif=LIFParams(**meta["lif"]))


io.register_trained(io.TrainedKind("masked", MaskedRSTDPNetwork, trained_meta, trained_arrays,
                                   _build))
