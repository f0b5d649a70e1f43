"""Feed-forward R-STDP network with a hidden layer: inputs → hidden LIF → output LIF.

Thesis ch. 5–6 (the controllers are input → output networks; the hidden layer is the
issue's extension for deeper networks). Units: ms, mV, pA, Hz.

Two :class:`~snakelab.snn.network.RSTDPNetwork` layers in series, the hidden layer's output
spikes being the second layer's input trains:

- inputs (Poisson generators copied through parrots) → hidden LIF neurons, all to all, with
  *fixed* weights (``hidden_plastic=False``, NEST's ``static_synapse``) or with the same
  R-STDP synapses as the output layer (``hidden_plastic=True``);
- hidden → output LIF neurons, all to all, R-STDP (``stdp_dopamine_synapse``).

This is exact, not an approximation: the network is feed-forward and every delay is at least
one communication slice, so a hidden spike emitted at the end of grid step k reaches the
output layer's synapses at the start of the next slice, exactly as an input (parrot) spike
would; running the hidden layer over a whole control step first and then the output layer
over the same step gives what NEST gives for the joint network (both layers see the same
volume transmitter, i.e. the same dopamine spikes in the ``"spikes"`` mode). All synapses
share one ``delay`` (NEST's min_delay is then that delay, or ``min_delay``).

Reward: :meth:`HiddenRSTDPNetwork.step` writes n = λ·reward_j into the synapses onto output
j, as :class:`RSTDPNetwork` does. Plastic hidden synapses have no output of their own, so by
default they receive the mean reward over the outputs (the one global dopamine signal of a
single volume transmitter); pass ``hidden_reward`` (scalar or (n_hidden,)) to choose another.
"""

from __future__ import annotations

import numpy as np

from dataclasses import asdict

from snakelab import _validate as check
from snakelab.snn import io
from snakelab.snn.inputs import check_rates, checked_poisson_events
from snakelab.snn.network import RSTDPNetwork, _set_state_arrays, _state_arrays
from snakelab.snn.params import LIFParams, RSTDPParams


class HiddenRSTDPNetwork:
    """Inputs → hidden LIF (fixed or R-STDP synapses) → output LIF (R-STDP), NEST-identical.

    Same ``step(rates, reward) -> spike counts`` interface as :class:`RSTDPNetwork`.

    Args:
        n_inputs: number of input neurons (≥ 1).
        n_hidden: number of hidden LIF neurons (≥ 1).
        n_outputs: number of output LIF neurons (≥ 1).
        lif: parameters of the output neurons (Table A.2).
        hidden_lif: parameters of the hidden neurons (``None`` = ``lif``).
        stdp: R-STDP parameters of the hidden → output synapses.
        hidden_stdp: R-STDP parameters of plastic input → hidden synapses (``None`` = ``stdp``).
        w_init: hidden → output initial weights, pA: (low, high) for U(low, high) or an
            (n_hidden, n_outputs) array.
        w_hidden: input → hidden weights, pA: (low, high) or an (n_inputs, n_hidden) array;
            drawn before ``w_init``.
        hidden_plastic: False = fixed input → hidden weights, True = R-STDP.
        rng: random generator for the initial weights and the Poisson inputs, or an int
            seed ≥ 0 for ``numpy.random.default_rng`` (``None`` = ``default_rng(0)``).
        dt, step_ms, delay, min_delay, dopamine, deliver_interval: as for
            :class:`RSTDPNetwork`, shared by both layers.
    """

    def __init__(self, n_inputs: int = 64, n_hidden: int = 16, n_outputs: int = 2, *,
                 lif: LIFParams = LIFParams(), hidden_lif: LIFParams | None = None,
                 stdp: RSTDPParams = RSTDPParams(), hidden_stdp: RSTDPParams | None = None,
                 w_init=(500.0, 501.0), w_hidden=(500.0, 501.0), hidden_plastic: bool = False,
                 rng: np.random.Generator | None = None, dt: float = 0.1, step_ms: float = 50.0,
                 delay: float = 1.0, min_delay: float | None = None, dopamine: str = "write",
                 deliver_interval: int = 1) -> None:
        check.integer("n_inputs", n_inputs, lo=1)
        check.integer("n_hidden", n_hidden, lo=1)
        check.integer("n_outputs", n_outputs, lo=1)
        self.rng = check.generator("rng", rng) if rng is not None else np.random.default_rng(0)
        common = dict(rng=self.rng, dt=dt, step_ms=step_ms, delay=delay, min_delay=min_delay,
                      dopamine=dopamine, deliver_interval=deliver_interval)
        self.hidden_plastic = bool(check.instance("hidden_plastic", hidden_plastic,
                                                  (bool, np.bool_), "bool"))
        self.hidden = RSTDPNetwork(n_inputs, n_hidden, lif=lif if hidden_lif is None else hidden_lif,
                                   stdp=stdp if hidden_stdp is None else hidden_stdp, w_init=w_hidden,
                                   plastic=self.hidden_plastic, **common)
        self.output = RSTDPNetwork(n_hidden, n_outputs, lif=lif, stdp=stdp, w_init=w_init, **common)
        self.n_inputs, self.n_hidden = self.hidden.n_inputs, self.hidden.n_outputs
        self.n_outputs = self.output.n_outputs
        self.dt, self.step_ms, self.step_steps = self.output.dt, self.output.step_ms, self.output.step_steps
        self.delay, self.min_delay, self.dopamine_mode = self.output.delay, self.output.min_delay, dopamine
        self.deliver_interval = self.output.deliver_interval
        self.lif, self.stdp = lif, stdp
        #: (n_hidden,) spike counts of the hidden neurons in the last control step.
        self.hidden_counts = np.zeros(self.n_hidden, dtype=np.int64)

    # ------------------------------------------------------------------ state
    @property
    def time(self) -> float:
        """Simulated time, ms."""
        return self.output.time

    @property
    def weights(self) -> np.ndarray:
        """(n_hidden, n_outputs) hidden → output weights at the last delivery, pA (a copy)."""
        return self.output.weights

    @weights.setter
    def weights(self, value) -> None:
        self.output.weights = value

    @property
    def hidden_weights(self) -> np.ndarray:
        """(n_inputs, n_hidden) input → hidden weights, pA (a copy)."""
        return self.hidden.weights

    @hidden_weights.setter
    def hidden_weights(self, value) -> None:
        self.hidden.weights = value

    @property
    def eligibility(self) -> np.ndarray:
        """(n_hidden, n_outputs) eligibility c of the hidden → output synapses."""
        return self.output.eligibility

    @property
    def hidden_eligibility(self) -> np.ndarray:
        """(n_inputs, n_hidden) eligibility c of plastic input → hidden synapses."""
        return self.hidden.eligibility

    @property
    def dopamine(self) -> np.ndarray:
        """(n_hidden, n_outputs) dopamine n of the hidden → output synapses."""
        return self.output.dopamine

    @property
    def hidden_dopamine(self) -> np.ndarray:
        """(n_inputs, n_hidden) dopamine n of plastic input → hidden synapses."""
        return self.hidden.dopamine

    @property
    def membrane(self) -> np.ndarray:
        """(n_outputs,) membrane potentials of the outputs, mV."""
        return self.output.membrane

    @property
    def hidden_membrane(self) -> np.ndarray:
        """(n_hidden,) membrane potentials of the hidden neurons, mV."""
        return self.hidden.membrane

    # ------------------------------------------------------------ recordings
    def record(self, *what: str) -> None:
        """As :meth:`RSTDPNetwork.record`, for both layers; see :attr:`recording`."""
        self.output.record(*what)
        self.hidden.record(*what)

    @property
    def recording(self) -> dict[str, list]:
        """The output layer's recordings under their names, the hidden layer's under
        ``"hidden_<name>"`` (e.g. ``"hidden_spikes"``: times and hidden-neuron indices)."""
        rec = dict(self.output.recording)
        rec.update({f"hidden_{k}": v for k, v in self.hidden.recording.items()})
        return rec

    # ------------------------------------------------------------- stepping
    def _hidden_reward(self, reward, hidden_reward):
        """The reward of the plastic input → hidden synapses (default: the mean reward)."""
        if hidden_reward is not None:
            return hidden_reward
        return float(np.mean(np.broadcast_to(check.array("reward", reward), (self.n_outputs,))))

    def _rewards(self, reward, hidden_reward):
        """Validated dopamine (λ·reward) of the output and, if plastic, hidden synapses."""
        if reward is None:
            if hidden_reward is not None:
                raise ValueError("hidden_reward needs reward as well")
            return None, None
        n_out = self.output._reward_dopamine(reward)
        if not self.hidden_plastic:
            if hidden_reward is not None:
                raise ValueError("hidden_reward needs hidden_plastic=True")
            return n_out, None
        return n_out, self.hidden._reward_dopamine(self._hidden_reward(reward, hidden_reward))

    def write_reward(self, reward, hidden_reward=None) -> None:
        """Write n = λ·reward_j into the synapses onto output j and, with plastic hidden
        synapses, λ·hidden_reward (default: the mean reward) into those onto the hidden layer."""
        self._rewards(reward, hidden_reward)              # validate everything first
        self.output.write_reward(reward)
        if self.hidden_plastic:
            self.hidden.write_reward(self._hidden_reward(reward, hidden_reward))

    def step(self, rates, reward=None, hidden_reward=None) -> np.ndarray:
        """One control step: write the reward, drive the inputs with Poisson trains.

        Args:
            rates: (n_inputs,) input rates, Hz, in [0, :data:`~snakelab.snn.inputs.MAX_RATE`].
            reward: scalar or (n_outputs,) reward (``None`` = leave n as it is).
            hidden_reward: scalar or (n_hidden,) reward of plastic input → hidden synapses
                (``None`` = the mean of ``reward``).

        Returns:
            (n_outputs,) spike counts of the output neurons in this step (the hidden layer's
            are in :attr:`hidden_counts`).
        """
        r = check_rates(rates, self.n_inputs)
        n_out, n_hid = self._rewards(reward, hidden_reward)
        ev_loc, ev_in = checked_poisson_events(r, self.step_steps, self.dt, self.rng)
        h_spikes, self.hidden_counts = self.hidden._run_events(self.step_steps, ev_loc, ev_in,
                                                               None, None, None, n_hid)
        rows, cols = np.nonzero(h_spikes)                     # sorted by step, then neuron
        return self.output._run_events(self.step_steps, rows, cols, None, None, None, n_out)[1]

    def step_spikes(self, input_counts, reward=None, dopamine_spikes=None, hidden_reward=None) -> np.ndarray:
        """One control step with given input trains (see :meth:`RSTDPNetwork.step_spikes`)."""
        if reward is not None:
            self.write_reward(reward, hidden_reward)
        elif hidden_reward is not None:
            raise ValueError("hidden_reward needs reward as well")
        return self.run(input_counts, dopamine_spikes=dopamine_spikes).sum(axis=0)

    def run(self, input_counts, *, dopamine_spikes=None, drive_ex=None, drive_in=None) -> np.ndarray:
        """Advance by ``len(input_counts)`` grid steps (see :meth:`RSTDPNetwork.run`).

        ``dopamine_spikes`` reach both layers (one volume transmitter); ``drive_ex`` and
        ``drive_in`` ((n_steps, n_outputs), pA) drive the output neurons. The hidden spikes
        are recorded with ``record("spikes")`` under ``"hidden_spikes"``.

        Returns:
            (n_steps, n_outputs) bool output spikes.
        """
        h_spikes = self.hidden.run(input_counts, dopamine_spikes=dopamine_spikes)
        self.hidden_counts = h_spikes.sum(axis=0)
        return self.output.run(h_spikes.astype(np.int64), dopamine_spikes=dopamine_spikes,
                               drive_ex=drive_ex, drive_in=drive_in)

    # ------------------------------------------------------------ save/load
    def save(self, path) -> None:
        """Write the complete state of both layers to ``.npz`` (versioned, as RSTDPNetwork;
        :func:`snakelab.snn.io.save_network`)."""
        io.save_network(self, path)

    @classmethod
    def load(cls, path, rng: np.random.Generator | None = None) -> "HiddenRSTDPNetwork":
        """Rebuild a network saved by :meth:`save` (:func:`snakelab.snn.io.load_network`).

        Raises:
            ValueError: not a snakelab hidden-layer state, another version, or arrays whose
                shapes do not match the configuration.
        """
        return io.load_network(path, rng, kind=_HIDDEN)

    def load_state(self, path) -> None:
        """Load the state saved by :meth:`save` into this network (shapes must match)."""
        io.load_state(self, path)

    @staticmethod
    def engine() -> str:
        """Which implementation runs the inner loop: "numba" or "python"."""
        return RSTDPNetwork.engine()


# -- the network's state format (snakelab.snn.io) --------------------------------------------------
_HIDDEN = "hidden"


def _config(net: HiddenRSTDPNetwork) -> dict:
    return {"n_inputs": net.n_inputs, "n_hidden": net.n_hidden,
            "n_outputs": net.n_outputs, "dt": net.dt, "step_ms": net.step_ms, "delay": net.delay,
            "min_delay": net.min_delay, "dopamine": net.dopamine_mode,
            "hidden_plastic": net.hidden_plastic, "deliver_interval": net.deliver_interval,
            "lif": asdict(net.output.lif), "hidden_lif": asdict(net.hidden.lif),
            "stdp": asdict(net.output.stdp), "hidden_stdp": asdict(net.hidden.stdp)}


def _arrays(net: HiddenRSTDPNetwork) -> dict:
    arrays = _state_arrays(net.hidden, "hidden_state_")
    arrays.update(_state_arrays(net.output, "output_state_"))
    return arrays


def _build(cfg: dict, rng) -> HiddenRSTDPNetwork:
    return HiddenRSTDPNetwork(cfg["n_inputs"], cfg["n_hidden"], cfg["n_outputs"],
                              lif=LIFParams(**cfg["lif"]), hidden_lif=LIFParams(**cfg["hidden_lif"]),
                              stdp=RSTDPParams(**cfg["stdp"]),
                              hidden_stdp=RSTDPParams(**cfg["hidden_stdp"]),
                              hidden_plastic=cfg["hidden_plastic"], rng=rng, dt=cfg["dt"],
                              step_ms=cfg["step_ms"], delay=cfg["delay"],
                              min_delay=cfg["min_delay"], dopamine=cfg["dopamine"],
                              deliver_interval=cfg["deliver_interval"])


def _set_arrays(net: HiddenRSTDPNetwork, arrays: dict, path) -> None:
    _set_state_arrays(net.hidden, arrays, path, "hidden_state_")
    _set_state_arrays(net.output, arrays, path, "output_state_")


io.register_state(io.StateKind(_HIDDEN, HiddenRSTDPNetwork, _config, _arrays, _build, _set_arrays,
                               what="a network with a hidden layer"))
