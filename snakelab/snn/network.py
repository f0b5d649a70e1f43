"""Feed-forward R-STDP network: Poisson/parrot inputs → LIF outputs, all-to-all plastic.

Thesis §5.1–5.3 and ch. 6 (the target-tracking network: 64 Poisson inputs → 2 LIF outputs,
R-STDP, 0.1 ms resolution, 50 ms control steps). Units: ms, mV, pA, Hz.

Where the thesis's equations are implemented:

- the LIF neuron with alpha-shaped PSCs (eqs. 5.2–5.3, parameters Table A.2):
  :class:`~snakelab.snn.params.LIFParams`, integrated by :mod:`snakelab.snn.lif` and, inside
  the network, by :func:`snakelab.snn._kernel.run_kernel`;
- the STDP window (eqs. 5.4–5.6), the eligibility trace (eq. 5.7) and the weight change
  ẇ = c·(n − b) (eq. 5.8, the reward r being the dopamine n, b = 0): the kernel, with
  :class:`~snakelab.snn.params.RSTDPParams` (τ_c, τ_n, A₊, A₋, weight bounds and λ of
  Tables A.3–A.5) and their closed forms in :mod:`snakelab.snn.stdp`;
- the initial weights U(500, 501) pA of Table A.3 (``w_init``; Table A.5 uses U(200, 201)).

The network's state is a :class:`~snakelab.snn.state.NetworkState` (:attr:`RSTDPNetwork.state`),
saved and loaded by :mod:`snakelab.snn.io`.

The network is NEST-identical (see :mod:`snakelab.snn._kernel` for the event order): for the
same input spike trains it gives the same output spikes, membrane potentials and weights as
NEST 3 with ``parrot_neuron`` → ``iaf_psc_alpha`` through ``stdp_dopamine_synapse``, every
delay = ``delay`` (default 1 ms, the delay counted as dendritic by NEST's STDP).

Dopamine modes (``dopamine=``):

- ``"write"`` (the thesis's mode, default): at the start of every control step the reward is
  written into every synapse, n = λ·reward_j for the synapses onto output j (λ =
  ``RSTDPParams.reward_factor``); within the step n *decays* with τ_n, n(t) = n₀e^{−(t−t_k)/τ_n},
  exactly what NEST does after ``SetStatus(conn, {"n": …})`` between two ``Simulate`` calls.
- ``"hold"``: as ``"write"`` but n is *held* constant until the next write (τ_n → ∞ inside
  the step). Not a NEST mode; offered for experiments with the reward signal.
- ``"spikes"``: n is driven by dopamine spikes delivered by a volume transmitter,
  n ← n + m/τ_n at each arrival (multiplicity m); pass them per grid step to :meth:`run`.

For a single synapse with c and n given at the start of a step of length T and no spikes,
the weight changes by Δw = c₀n₀(1 − e^{−T(1/τ_c + 1/τ_n)})/(1/τ_c + 1/τ_n) − b·c₀τ_c(1 −
e^{−T/τ_c}) in "write" mode and c₀(n₀ − b)τ_c(1 − e^{−T/τ_c}) in "hold" mode.

A hidden layer (inputs → hidden LIF → outputs) is :class:`snakelab.snn.hidden.HiddenRSTDPNetwork`,
two of these networks in series with the same ``step`` interface.

:meth:`RSTDPNetwork.step` hands the Poisson trains to the compiled kernel as a sorted event
list (:func:`~snakelab.snn.inputs.poisson_events`, the same trains as ``poisson_counts``) and
writes the reward inside the kernel; see ``benchmarks/bench_snn.py`` for its speed against NEST.

Spikes emitted in the last ``min_delay`` of a step are delivered (and change the weights) at
the start of the next step, as in NEST; :attr:`weights` is what NEST's ``GetStatus`` would
read at that moment. The weights, eligibilities and dopamine read back are those at the last
volume-transmitter delivery (the end of the last whole slice).
"""

from __future__ import annotations

from dataclasses import asdict

import numpy as np

from snakelab import _validate as check
from snakelab.snn import _kernel, io
from snakelab.snn.inputs import check_rates, checked_poisson_events
from snakelab.snn.lif import Propagators
from snakelab.snn.params import LIFParams, RSTDPParams, grid_steps
from snakelab.snn.state import NetworkState, archive_capacity

_MODES = ("write", "hold", "spikes")

#: ms, the default min_delay's ceiling (see :class:`RSTDPNetwork`).
DEFAULT_MIN_DELAY = 1.0

#: Most spikes one input may bring in one grid step (a parrot spike's multiplicity): the
#: highest input rate, ``snakelab.snn.inputs.MAX_RATE`` (10⁵ Hz), gives 10 per 0.1 ms on average.
MAX_COUNT = 1000


class RSTDPNetwork:
    """Inputs (parrots) → LIF outputs with all-to-all R-STDP synapses, NEST-identical.

    Args:
        n_inputs: number of input neurons (≥ 1).
        n_outputs: number of LIF output neurons (≥ 1).
        lif: neuron parameters (Table A.2).
        stdp: synapse parameters (Tables A.3–A.5).
        w_init: initial weights, pA: a (low, high) pair for U(low, high) (Table A.3: (500, 501))
            or an (n_inputs, n_outputs) array.
        rng: random generator for the initial weights and the Poisson inputs, or an int
            seed ≥ 0 for ``numpy.random.default_rng`` (``None`` = ``default_rng(0)``).
        dt: resolution, ms (0.1).
        step_ms: control step, ms (50).
        delay: synaptic delay of the plastic synapses, ms (≥ dt; NEST default 1.0), counted as
            dendritic by the STDP rule.
        min_delay: NEST's min_delay (length of a communication slice), ms; ``None`` = the
            smaller of ``delay`` and 1 ms, NEST's min_delay for the thesis's network, whose
            generator → parrot connections take 1 ms (:data:`DEFAULT_MIN_DELAY`). With
            slices longer than that, a pre spike is sent to its synapses only after the
            slice's dopamine delivery has brought them past it, as in NEST's event order, and
            its eligibility then differs from eq. 5.5's (docs/conventions.md, "NEST semantics").
            NEST sets it to the smallest delay in the whole network, e.g. 0.1 ms when spike
            generators feed the parrots with a 0.1 ms delay; it changes when NEST delivers
            spikes to the synapses and hence the STDP numbers.
        dopamine: "write", "hold" or "spikes" (see the module docstring).
        plastic: False freezes the weights (static synapses, no STDP bookkeeping).
        deliver_interval: slices between two volume-transmitter deliveries (NEST's
            ``deliver_interval``, default 1).
    """

    def __init__(self, n_inputs: int = 64, n_outputs: int = 2, *, lif: LIFParams = LIFParams(),
                 stdp: RSTDPParams = RSTDPParams(), w_init=(500.0, 501.0),
                 rng: np.random.Generator | None = None, dt: float = 0.1, step_ms: float = 50.0,
                 delay: float = 1.0, min_delay: float | None = None, dopamine: str = "write",
                 plastic: bool = True, deliver_interval: int = 1) -> None:
        self.n_inputs = check.integer("n_inputs", n_inputs, lo=1)
        self.n_outputs = check.integer("n_outputs", n_outputs, lo=1)
        if not isinstance(lif, LIFParams):
            raise TypeError(f"lif must be LIFParams, got {type(lif).__name__}")
        if not isinstance(stdp, RSTDPParams):
            raise TypeError(f"stdp must be RSTDPParams, got {type(stdp).__name__}")
        if dopamine not in _MODES:
            raise ValueError(f"dopamine must be one of {_MODES}, got {dopamine!r}")
        if not isinstance(plastic, (bool, np.bool_)):
            raise TypeError(f"plastic must be a bool, got {plastic!r}")
        self.lif, self.stdp, self.dopamine_mode, self.plastic = lif, stdp, dopamine, bool(plastic)
        self.dt = check.real("dt", dt, 0.0, 10.0, lo_open=True, unit="ms")
        self.htics = int(round(self.dt * 1000.0))
        if abs(self.htics - self.dt * 1000.0) > 1e-9:
            raise ValueError(f"dt must be a multiple of 0.001 ms, got {dt!r}")
        self.delay = check.real("delay", delay, self.dt, 1000.0, unit="ms")
        self.d_steps = grid_steps("delay", self.delay, self.dt)
        self.min_delay = (min(self.delay, max(DEFAULT_MIN_DELAY, self.dt)) if min_delay is None
                          else check.real("min_delay", min_delay, self.dt, self.delay, unit="ms"))
        self.D = grid_steps("min_delay", self.min_delay, self.dt)
        self.step_steps = grid_steps("step_ms", check.real("step_ms", step_ms, 0.0, lo_open=True, unit="ms"), self.dt)
        self.step_ms = step_ms
        self.deliver_interval = check.integer("deliver_interval", deliver_interval, lo=1)
        self.deliver_every = self.D * self.deliver_interval
        if self.step_steps % self.deliver_every:
            raise ValueError(f"step_ms ({step_ms} ms) must be a multiple of min_delay × deliver_interval "
                             f"({self.deliver_every * self.dt:g} ms)")
        self.rng = check.generator("rng", rng) if rng is not None else np.random.default_rng(0)
        self._P = Propagators.from_params(lif, self.dt)
        inv_tau_n = 0.0 if dopamine == "hold" else 1.0 / stdp.tau_n
        tab, rates = _kernel.exp_tables(self.dt, stdp.tau_c, inv_tau_n, stdp.tau_plus,
                                        lif.tau_minus, 8 * (self.d_steps + self.deliver_every))
        grid = _kernel.Grid(h=self.dt, min_delay=self.D, delay=self.d_steps,
                            deliver_every=self.deliver_every, plastic=self.plastic)
        lif_c = _kernel.LIFConstants.from_propagators(self._P, lif.E_L)
        stdp_c = _kernel.STDPConstants(A_plus=stdp.A_plus, A_minus=stdp.A_minus, b=stdp.b,
                                       W_min=stdp.W_min, W_max=stdp.W_max, tau_c=stdp.tau_c,
                                       tau_s=1.0 / (1.0 / stdp.tau_c + inv_tau_n),
                                       exp_table=tab, exp_rate=rates)
        cap = archive_capacity(self.d_steps, self.deliver_every, self.step_steps,
                               self._P.ref_steps)
        self._scr = np.zeros((5, cap + 1))                 # per-group factors of a delivery
        self._state = NetworkState.initial(self._initial_weights(w_init), delay_steps=self.d_steps,
                                           min_delay_steps=self.D, deliver_every=self.deliver_every,
                                           dt=self.dt, capacity=cap)
        st = self._state
        # the kernel's arguments that never change, as plain tuples (see snakelab.snn._kernel)
        self._constants = _kernel.plain(grid, lif_c, stdp_c)
        self._groups = _kernel.plain(st.neurons, st.synapses, st.archive, st.transmitter)
        self._flush_args = _kernel.plain(grid, stdp_c, st.synapses, st.archive, st.transmitter)
        self.recording: dict[str, list] = {}
        self._zero_cache: dict[tuple, np.ndarray] = {}
        self._record: set[str] = set()

    # ------------------------------------------------------------------ state
    def _initial_weights(self, w_init) -> np.ndarray:
        """(n_inputs, n_outputs) initial weights, pA: drawn U(low, high) or given."""
        ni, no = self.n_inputs, self.n_outputs
        if isinstance(w_init, tuple) and len(w_init) == 2 and np.ndim(w_init[0]) == 0:
            lo, hi = check.real("w_init low", w_init[0], unit="pA"), check.real("w_init high", w_init[1], unit="pA")
            if hi < lo:
                raise ValueError(f"w_init must be (low, high) with low ≤ high, got {w_init!r}")
            # drawn: as in NEST, a start beyond [W_min, W_max] is clipped by each synapse at
            # its first update (a sweep of W_max below Table A.3's start relies on it)
            return self.rng.uniform(lo, hi, size=(ni, no))
        w = check.array("w_init", w_init, (ni, no))
        lo, hi = self.stdp.W_min, self.stdp.W_max
        if self.plastic and w.size and not lo <= w.min() <= w.max() <= hi:
            # given weights beyond the bounds are a mistake the first update would hide; static
            # synapses (plastic=False) never update, so the bounds do not apply to them (and a
            # network drawn beyond them, without plasticity, can be frozen)
            raise ValueError(f"w_init must lie within the synapses' bounds [W_min, W_max] = "
                             f"[{lo:g}, {hi:g}] pA, got weights in [{w.min():g}, {w.max():g}] pA")
        return w

    @property
    def state(self) -> NetworkState:
        """The complete state (live arrays: writing into them changes the network).

        Synapses are brought up to date lazily; read :attr:`weights`, :attr:`eligibility` or
        :attr:`dopamine` for their values at the last volume-transmitter delivery.
        """
        return self._state

    @property
    def time(self) -> float:
        """Simulated time, ms."""
        return float(self._state.t_step[0]) * self.dt

    def _sync(self) -> int:
        """Bring every synapse to the last volume-transmitter delivery (NEST's state there)."""
        st = self._state
        t = int(st.t_step[0]) // self.deliver_every * self.deliver_every
        if self.plastic and st.synapses.t_last.min() < t:
            _kernel.flush(t, *self._flush_args, self._scr)
        return t

    @property
    def weights(self) -> np.ndarray:
        """(n_inputs, n_outputs) synaptic weights at the last delivery, pA (a copy)."""
        self._sync()
        return self._state.synapses.w.reshape(self.n_inputs, self.n_outputs).copy()

    @weights.setter
    def weights(self, value) -> None:
        w = check.array("weights", value, (self.n_inputs, self.n_outputs))
        lo, hi = self.stdp.W_min, self.stdp.W_max
        if self.plastic and w.size and not lo <= w.min() <= w.max() <= hi:
            # as for a given w_init: the next update would clip them without a word
            raise ValueError(f"weights must lie within the synapses' bounds [W_min, W_max] = "
                             f"[{lo:g}, {hi:g}] pA, got weights in [{w.min():g}, {w.max():g}] pA")
        self._state.synapses.w[:] = w.ravel()

    @property
    def eligibility(self) -> np.ndarray:
        """(n_inputs, n_outputs) eligibility c (eq. 5.7) at the last delivery (NEST's ``c``)."""
        self._sync()
        return self._state.synapses.c.reshape(self.n_inputs, self.n_outputs).copy()

    @property
    def dopamine(self) -> np.ndarray:
        """(n_inputs, n_outputs) dopamine n at the last delivery (NEST's ``n``; the reward
        signal r of eq. 5.8)."""
        self._sync()
        return self._state.synapses.n.reshape(self.n_inputs, self.n_outputs).copy()

    @property
    def membrane(self) -> np.ndarray:
        """(n_outputs,) membrane potentials V_m, mV."""
        return self._state.neurons.u + self.lif.E_L

    # ------------------------------------------------------------ recordings
    def record(self, *what: str) -> None:
        """Record, from now on, any of "membrane" (V_m every step), "spikes" (output spike
        times, ms), "weights", "eligibility", "dopamine" (after every call of :meth:`run`).
        Results accumulate in :attr:`recording`; call without arguments to stop."""
        allowed = {"membrane", "spikes", "weights", "eligibility", "dopamine"}
        bad = set(what) - allowed
        if bad:
            raise ValueError(f"can record {sorted(allowed)}, got {sorted(bad)}")
        self._record = set(what)
        for key in what:
            self.recording.setdefault(key, [])

    # ------------------------------------------------------------- stepping
    def write_reward(self, reward) -> None:
        """Write n = λ·reward into every synapse (``"write"``/``"hold"`` modes).

        Args:
            reward: scalar or (n_outputs,) reward per output neuron.
        """
        n = self._reward_dopamine(reward)
        t = self._sync()
        syn = self._state.synapses
        syn.n[:] = np.broadcast_to(n, (self.n_inputs, self.n_outputs)).ravel()
        syn.n_time[:] = t
        syn.n_index[:] = 0

    def _reward_dopamine(self, reward) -> np.ndarray:
        """Validated (n_outputs,) dopamine λ·reward to write now."""
        if self.dopamine_mode == "spikes":
            raise ValueError("dopamine='spikes': the reward enters as dopamine spikes, not written")
        if self._state.t_step[0] % self.deliver_every:
            raise ValueError("the reward can only be written at a volume-transmitter delivery")
        if isinstance(reward, bool | np.bool_ | str | bytes):
            raise TypeError(f"reward must be a number or an array of numbers, got {reward!r} "
                            f"({type(reward).__name__})")
        r = check.array("reward", reward)
        no = self.n_outputs
        if r.shape == (no,):
            return self.stdp.reward_factor * r
        if r.ndim == 0 or r.shape == (1,):        # a scalar: the same reward for every output
            return np.full(no, self.stdp.reward_factor * float(r.reshape(())))
        raise ValueError(f"reward must be a scalar or have shape ({no},), got shape {r.shape}")

    def step(self, rates, reward=None) -> np.ndarray:
        """One control step: write the reward, drive the inputs with Poisson trains.

        Args:
            rates: (n_inputs,) input rates, Hz, in [0, :data:`~snakelab.snn.inputs.MAX_RATE`].
            reward: scalar or (n_outputs,) reward (``None`` = leave n as it is).

        Returns:
            (n_outputs,) spike counts of the output neurons in this step.
        """
        r = check_rates(rates, self.n_inputs)
        ev_loc, ev_in = checked_poisson_events(r, self.step_steps, self.dt, self.rng)
        n_write = None if reward is None else self._reward_dopamine(reward)
        return self._run_events(self.step_steps, ev_loc, ev_in, None, None, None, n_write)[1]

    def step_spikes(self, input_counts, reward=None, dopamine_spikes=None) -> np.ndarray:
        """One control step with given input trains (counts per grid step).

        Args:
            input_counts: (step_steps, n_inputs) non-negative integer counts; row k holds the
                input spikes at the end of step k of this control step.
            reward: as in :meth:`step` ("write"/"hold" modes).
            dopamine_spikes: (step_steps,) dopamine spike multiplicities ("spikes" mode).

        Returns:
            (n_outputs,) spike counts.
        """
        # the reward is written by the kernel before the run, as write_reward() writes it
        # (the same delivery first, then n = λ·reward), as in step()
        n_write = None if reward is None else self._reward_dopamine(reward)
        # run()'s checks and events; the counts as the kernel counted them (= the spikes' sum)
        return self._run(*self._checked_run(input_counts, dopamine_spikes, None, None),
                         counts=True, n_write=n_write)

    def run(self, input_counts, *, dopamine_spikes=None, drive_ex=None, drive_in=None) -> np.ndarray:
        """Advance by ``len(input_counts)`` grid steps (a multiple of ``delay``).

        Args:
            input_counts: (n_steps, n_inputs) integer input counts (see :meth:`step_spikes`).
            dopamine_spikes: (n_steps,) multiplicities of dopamine spikes arriving at the volume
                transmitter at the end of each step ("spikes" mode; ``None`` = none).
            drive_ex: (n_steps, n_outputs) extra static excitatory input, pA, arriving at the end
                of each step (delay already applied) — for tests and for external drive.
            drive_in: same, inhibitory (≤ 0 pA).

        Returns:
            (n_steps, n_outputs) bool, True where an output fired at the end of the step.
        """
        return self._run(*self._checked_run(input_counts, dopamine_spikes, drive_ex, drive_in))

    def _checked_run(self, input_counts, dopamine_spikes, drive_ex, drive_in) -> tuple:
        """:meth:`run`'s arguments checked: (counts int64 C-contiguous, dopamine spikes,
        excitatory drive, inhibitory drive), ``None`` where not given."""
        x = np.asarray(input_counts)
        if x.ndim != 2 or x.shape[1] != self.n_inputs:
            raise ValueError(f"input_counts must have shape (n_steps, {self.n_inputs}), got {x.shape}")
        kind = x.dtype.kind                          # (np.issubdtype(…, np.integer): "i", "u")
        if x.size and (kind not in "iu" and not np.all(x == np.round(x))):
            raise ValueError("input_counts must be integer spike counts")
        if kind != "u" and (x < 0).any():
            raise ValueError("input_counts must be ≥ 0")
        if x.size and x.max() > MAX_COUNT:           # 10⁶ per step ran out of memory
            raise ValueError(f"input_counts must be ≤ {MAX_COUNT} spikes per input and grid step "
                             f"(MAX_COUNT: MAX_RATE gives 10 on average), got {x.max()!r}")
        n_steps = x.shape[0]
        if n_steps % self.D:
            raise ValueError(f"the number of steps ({n_steps}) must be a multiple of min_delay/dt = {self.D}")
        if (self._state.t_step[0] + n_steps) % self.deliver_every and self.dopamine_mode != "spikes":
            raise ValueError("runs must end on a volume-transmitter delivery (a multiple of "
                             f"{self.deliver_every * self.dt:g} ms) in the '{self.dopamine_mode}' mode")
        x = np.ascontiguousarray(x, dtype=np.int64)
        dopa = dex = din = None
        if dopamine_spikes is not None:
            if self.dopamine_mode != "spikes":
                raise ValueError("dopamine_spikes need dopamine='spikes'")
            dopa = check.array("dopamine_spikes", dopamine_spikes, (n_steps,))
            if np.any(dopa < 0):
                raise ValueError("dopamine_spikes must be ≥ 0")
        no = self.n_outputs
        if drive_ex is not None:
            dex = check.array("drive_ex", drive_ex, (n_steps, no))
            if np.any(dex < 0):
                raise ValueError("drive_ex must be ≥ 0 pA")
        if drive_in is not None:
            din = check.array("drive_in", drive_in, (n_steps, no))
            if np.any(din > 0):
                raise ValueError("drive_in must be ≤ 0 pA")
        return x, dopa, dex, din

    def _zeros(self, shape) -> np.ndarray:
        z = self._zero_cache.get(shape)
        if z is None:
            z = self._zero_cache[shape] = np.zeros(shape)
        return z

    def _run(self, x, dopa, dex, din, counts: bool = False, n_write=None) -> np.ndarray:
        """Advance with validated inputs: counts ``x`` (n_steps, n_inputs), ``None`` = no such
        input. Returns the output spikes (n_steps, n_outputs), or with ``counts`` their counts
        per output."""
        rows, cols = np.nonzero(x)
        mult = x[rows, cols]
        if mult.size and mult.max() > 1:       # multiplicity m = m equal events
            rows, cols = np.repeat(rows, mult), np.repeat(cols, mult)
        out = self._run_events(x.shape[0], rows, cols, dopa, dex, din, n_write)
        return out[1] if counts else out[0]

    def _run_events(self, n_steps, spike_step, spike_input, dopamine_spikes, drive_ex, drive_in,
                    n_write=None):
        """Advance ``n_steps`` with input events (step, input) sorted by step; returns the
        (n_steps, n_outputs) output spikes and their counts per output."""
        no = self.n_outputs
        spike_step = np.ascontiguousarray(spike_step, dtype=np.int64)   # one compiled signature only
        spike_input = np.ascontiguousarray(spike_input, dtype=np.int64)
        z = self._zeros
        dopamine_spikes = z((n_steps,)) if dopamine_spikes is None else np.ascontiguousarray(dopamine_spikes)
        drive_ex = z((n_steps, no)) if drive_ex is None else np.ascontiguousarray(drive_ex)
        drive_in = z((n_steps, no)) if drive_in is None else np.ascontiguousarray(drive_in)
        write = n_write is not None
        if not write:
            n_write = z((no,))
        record_v = "membrane" in self._record
        spikes = np.zeros((n_steps, no), dtype=np.bool_)
        counts = np.zeros(no, dtype=np.int64)
        v = np.zeros((n_steps, no)) if record_v else z((1, no))
        st = self._state
        t0 = int(st.t_step[0])
        # the groups _kernel.Inputs and _kernel.Outputs as plain tuples in their field order
        # (built directly: a NamedTuple and its conversion would cost 2 µs per control step)
        _kernel.run_kernel(n_steps, t0, *self._constants,
                           (spike_step, spike_input, drive_ex, drive_in, dopamine_spikes, write, n_write),
                           *self._groups, st.pending, self._scr, (spikes, counts, v, record_v))
        st.t_step[0] += n_steps
        if self._record:
            self._store_recordings(spikes, v if record_v else None, float(t0))
        return spikes, counts

    def _store_recordings(self, out, v_rec, t0_step) -> None:
        rec = self._record
        if not rec:
            return
        if "membrane" in rec:
            self.recording["membrane"].append(v_rec.copy())
        if "spikes" in rec:
            k, j = np.nonzero(out)
            self.recording["spikes"].append(np.column_stack([(t0_step + k + 1) * self.dt, j]))
        for key, attr in (("weights", "weights"), ("eligibility", "eligibility"), ("dopamine", "dopamine")):
            if key in rec:
                self.recording[key].append(getattr(self, attr))

    def frozen(self, seed: int = 0) -> "RSTDPNetwork":
        """A frozen copy: this network's weights and parameters, no plasticity, and a random
        state (the Poisson inputs) started afresh from ``seed``, so that the same seed gives the
        same run whatever this network did before (evaluations, baselines).

        Raises:
            ValueError: ``seed`` is not a whole number ≥ 0.
        """
        return RSTDPNetwork(self.n_inputs, self.n_outputs, lif=self.lif, stdp=self.stdp,
                            w_init=np.array(self.weights),
                            rng=np.random.default_rng(check.integer("seed", seed, lo=0)),
                            dt=self.dt, step_ms=self.step_ms, delay=self.delay,
                            min_delay=self.min_delay, dopamine=self.dopamine_mode, plastic=False,
                            deliver_interval=self.deliver_interval)

    # ------------------------------------------------------------ save/load
    def save(self, path) -> None:
        """Write the complete state (weights, traces, neuron state, pending spikes) to ``.npz``
        (:func:`snakelab.snn.io.save_network`)."""
        io.save_network(self, path)

    @classmethod
    def load(cls, path, rng: np.random.Generator | None = None) -> "RSTDPNetwork":
        """Rebuild a network saved by :meth:`save` (:func:`snakelab.snn.io.load_network`).

        Raises:
            FileNotFoundError: no file at ``path``.
            ValueError: the file is not a snakelab network state, has another version, or its
                arrays do not match the shapes its configuration implies.
        """
        return io.load_network(path, rng, kind="rstdp")

    def load_state(self, path) -> None:
        """Load the state saved by :meth:`save` into this network (shapes must match)."""
        io.load_state(self, path)

    @staticmethod
    def engine() -> str:
        """Which implementation runs the inner loop: "numba" or "python"."""
        return _kernel.ENGINE


# -- the network's file formats (snakelab.snn.io) -------------------------------------------------
def _state_config(net: RSTDPNetwork) -> dict:
    return {"n_inputs": net.n_inputs, "n_outputs": net.n_outputs, "dt": net.dt,
            "step_ms": net.step_ms, "delay": net.delay, "min_delay": net.min_delay,
            "dopamine": net.dopamine_mode, "plastic": net.plastic,
            "deliver_interval": net.deliver_interval,
            "lif": asdict(net.lif), "stdp": asdict(net.stdp)}


def _state_arrays(net: RSTDPNetwork, prefix: str = "state_") -> dict:
    net._sync()
    return io.state_arrays(net.state, prefix)


def _build_from_state(cfg: dict, rng) -> RSTDPNetwork:
    stdp = RSTDPParams(**cfg["stdp"])
    # the saved state sets the weights: a start inside the bounds, not drawn, so that loading
    # uses up no numbers of ``rng`` (the loaded network then continues as the saved one did)
    start = np.full((cfg["n_inputs"], cfg["n_outputs"]), min(max(0.0, stdp.W_min), stdp.W_max))
    return RSTDPNetwork(cfg["n_inputs"], cfg["n_outputs"], lif=LIFParams(**cfg["lif"]),
                        stdp=stdp, rng=rng, w_init=start, dt=cfg["dt"],
                        step_ms=cfg["step_ms"], delay=cfg["delay"], min_delay=cfg["min_delay"],
                        dopamine=cfg["dopamine"], plastic=cfg["plastic"],
                        deliver_interval=cfg["deliver_interval"])


def sizes(net) -> str:
    """"n inputs, m outputs", for error messages."""
    return f"{net.n_inputs} inputs, {net.n_outputs} outputs"


def _set_state_arrays(net: RSTDPNetwork, arrays: dict, path, prefix: str = "state_") -> None:
    io.set_state(net.state, io.strip_prefix(arrays, prefix), path, sizes(net))


#: The timing of an R-STDP network, as the trained format keeps it (a file without it: the
#: defaults, which every network shipped so far has).
TIMING_FIELDS = ("dt", "step_ms", "delay", "min_delay", "dopamine", "deliver_interval")


def trained_meta(net) -> dict:
    """What the trained format keeps of an R-STDP network's synapses, neurons and timing."""
    timing = {"dt": net.dt, "step_ms": net.step_ms, "delay": net.delay,
              "min_delay": net.min_delay, "dopamine": net.dopamine_mode,
              "deliver_interval": net.deliver_interval}
    return {"stdp": asdict(net.stdp), "lif": asdict(net.lif), "timing": timing}


def _build_trained(meta: dict, arrays: dict, plastic: bool, rng) -> RSTDPNetwork:
    if "mask" in arrays:
        raise ValueError("an RSTDPNetwork has no connection mask (this file holds a masked "
                         "network: load it with its own kind)")
    w = arrays["weights"]
    timing = meta.get("timing", {})
    unknown = sorted(set(timing) - set(TIMING_FIELDS))
    if unknown:
        raise ValueError(f"the file's timing has unknown entries {unknown}")
    return RSTDPNetwork(w.shape[0], w.shape[1], lif=LIFParams(**meta["lif"]),
                        stdp=RSTDPParams(**meta["stdp"]), w_init=w, rng=rng, plastic=plastic,
                        **timing)


io.register_state(io.StateKind("rstdp", RSTDPNetwork, _state_config, _state_arrays,
                               _build_from_state, _set_state_arrays,
                               what="a network without hidden layer"))
io.register_trained(io.TrainedKind("rstdp", RSTDPNetwork, trained_meta,
                                   lambda net: {"weights": np.asarray(net.weights)},
                                   _build_trained))
