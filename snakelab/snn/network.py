"""Feed-forward R-STDP network: Poisson/parrot inputs → LIF outputs, all-to-all plastic.

Thesis §5.2–5.3 and ch. 6 (the target-tracking network: 64 Poisson inputs → 2 LIF outputs,
R-STDP, 0.1 ms resolution, 50 ms control steps). Units: ms, mV, pA, Hz.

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
from pathlib import Path

import numpy as np

from snakelab import _validate as check
from snakelab.snn import _kernel
from snakelab.snn.inputs import poisson_events
from snakelab.snn.lif import Propagators
from snakelab.snn.params import LIFParams, RSTDPParams, grid_steps

#: Version of the ``.npz`` state format written by :meth:`RSTDPNetwork.save`.
STATE_VERSION = 1

_MODES = ("write", "hold", "spikes")
_HIST = 64


def write_state_file(path, config: dict, arrays: dict) -> None:
    """Write a versioned network state: ``version``, a JSON ``config`` and named arrays."""
    import json
    np.savez(Path(path), version=np.array(STATE_VERSION), config=np.array(json.dumps(config)),
             **arrays)


def read_state_file(path, what: str = "network") -> tuple[dict, dict]:
    """(config, {name: array}) of a file written by :func:`write_state_file`.

    Raises:
        ValueError: the file has no version/config (not a snakelab state) or another version.
    """
    import json
    with np.load(Path(path), allow_pickle=False) as f:
        if "version" not in f or "config" not in f:
            raise ValueError(f"{path} is not a snakelab {what} state (no version/config)")
        version = int(f["version"])
        if version != STATE_VERSION:
            raise ValueError(f"{path} has state version {version}, this snakelab reads version {STATE_VERSION}")
        cfg = json.loads(str(f["config"]))
        arrays = {k: f[k] for k in f.files if k not in ("version", "config")}
    return cfg, arrays


def strip_prefix(arrays: dict, prefix: str) -> dict:
    """The arrays whose names start with ``prefix``, under their names without it."""
    return {k[len(prefix):]: v for k, v in arrays.items() if k.startswith(prefix)}


class RSTDPNetwork:
    """Inputs (parrots) → LIF outputs with all-to-all R-STDP synapses, NEST-identical.

    Args:
        n_inputs: number of input neurons (≥ 1).
        n_outputs: number of LIF output neurons (≥ 1).
        lif: neuron parameters (Table A.2).
        stdp: synapse parameters (Tables A.3–A.5).
        w_init: initial weights, pA: a (low, high) pair for U(low, high) (Table A.3: (500, 501))
            or an (n_inputs, n_outputs) array.
        rng: random generator for the initial weights and the Poisson inputs.
        dt: resolution, ms (0.1).
        step_ms: control step, ms (50).
        delay: synaptic delay of the plastic synapses, ms (≥ dt; NEST default 1.0), counted as
            dendritic by the STDP rule.
        min_delay: NEST's min_delay (length of a communication slice), ms; ``None`` = ``delay``.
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
        self.lif, self.stdp, self.dopamine_mode, self.plastic = lif, stdp, dopamine, bool(plastic)
        self.dt = check.real("dt", dt, 0.0, 10.0, lo_open=True, unit="ms")
        self.htics = int(round(self.dt * 1000.0))
        if abs(self.htics - self.dt * 1000.0) > 1e-9:
            raise ValueError(f"dt must be a multiple of 0.001 ms, got {dt!r}")
        self.delay = check.real("delay", delay, self.dt, 1000.0, unit="ms")
        self.d_steps = grid_steps("delay", self.delay, self.dt)
        self.min_delay = self.delay if min_delay is None else check.real("min_delay", min_delay, self.dt, self.delay, unit="ms")
        self.D = grid_steps("min_delay", self.min_delay, self.dt)
        self.step_steps = grid_steps("step_ms", check.real("step_ms", step_ms, 0.0, lo_open=True, unit="ms"), self.dt)
        self.step_ms = step_ms
        self.deliver_interval = check.integer("deliver_interval", deliver_interval, lo=1)
        self.deliver_every = self.D * self.deliver_interval
        if self.step_steps % self.deliver_every:
            raise ValueError(f"step_ms ({step_ms} ms) must be a multiple of min_delay × deliver_interval "
                             f"({self.deliver_every * self.dt:g} ms)")
        self.rng = rng if rng is not None else np.random.default_rng(0)
        self._P = Propagators.from_params(lif, self.dt)
        inv_tau_n = 0.0 if dopamine == "hold" else 1.0 / stdp.tau_n
        self._sp = np.array([stdp.A_plus, stdp.A_minus, stdp.b, stdp.W_min, stdp.W_max, stdp.tau_c,
                             1.0 / (1.0 / stdp.tau_c + inv_tau_n)])
        self._tab, self._rates = _kernel.exp_tables(self.dt, stdp.tau_c, inv_tau_n, stdp.tau_plus,
                                                    lif.tau_minus, 8 * (self.d_steps + self.deliver_every))
        self._P_arr = self._P.as_array()
        self._scr = np.zeros((5, _HIST + 1))             # per-group factors of a delivery
        self._init_state(w_init)
        self.recording: dict[str, list] = {}
        self._zero_cache: dict[tuple, np.ndarray] = {}
        self._record: set[str] = set()

    # ------------------------------------------------------------------ state
    def _init_state(self, w_init) -> None:
        ni, no = self.n_inputs, self.n_outputs
        if isinstance(w_init, tuple) and len(w_init) == 2 and np.ndim(w_init[0]) == 0:
            lo, hi = check.real("w_init low", w_init[0], unit="pA"), check.real("w_init high", w_init[1], unit="pA")
            if hi < lo:
                raise ValueError(f"w_init must be (low, high) with low ≤ high, got {w_init!r}")
            w = self.rng.uniform(lo, hi, size=(ni, no))
        else:
            w = check.array("w_init", w_init, (ni, no))
        s = {}
        z = np.zeros(no)
        s["u"], s["I_ex"], s["dI_ex"], s["I_in"], s["dI_in"] = (z.copy() for _ in range(5))
        s["refractory"] = np.zeros(no, dtype=np.int64)
        rb = self.d_steps + 2
        s["ring_ex"], s["ring_in"] = np.zeros((rb, no)), np.zeros((rb, no))
        s["w"] = np.ascontiguousarray(w, dtype=float).ravel().copy()
        k = ni * no
        s["c"], s["n"], s["kplus"] = (np.zeros(k) for _ in range(3))
        s["t_last"] = np.zeros(k, dtype=np.int64)
        s["n_t"] = np.zeros(k, dtype=np.int64)
        s["didx"] = np.zeros(k, dtype=np.int64)
        s["h_t"], s["h_K"] = np.zeros((no, _HIST), dtype=np.int64), np.zeros((no, _HIST))
        s["h_cnt"] = np.zeros((no, _HIST), dtype=np.int64)
        s["h_len"] = np.zeros(no, dtype=np.int64)
        s["kminus"] = np.zeros(no)
        s["last_spike"] = np.full(no, -round(1.0 / self.dt), dtype=np.int64)   # NEST: −1 ms
        cap = self.deliver_every + 2
        s["vt_t"], s["vt_m"] = np.zeros(cap, dtype=np.int64), np.zeros(cap)
        s["vt_len"] = np.ones(1, dtype=np.int64)
        s["pending"] = np.zeros((self.D, ni), dtype=np.int64)
        s["t_step"] = np.zeros(1, dtype=np.int64)
        self._s = s

    @property
    def time(self) -> float:
        """Simulated time, ms."""
        return float(self._s["t_step"][0]) * self.dt

    def _sync(self) -> int:
        """Bring every synapse to the last volume-transmitter delivery (NEST's state there)."""
        s = self._s
        t = int(s["t_step"][0]) // self.deliver_every * self.deliver_every
        if self.plastic and s["t_last"].min() < t:
            _kernel.flush(t, self.n_outputs, self.d_steps, s["w"], s["c"], s["n"], s["kplus"], s["t_last"],
                          s["didx"], s["n_t"], s["h_t"], s["h_cnt"], s["h_len"], s["vt_t"], s["vt_m"],
                          int(s["vt_len"][0]), self._tab, self._rates, self._sp, self.dt, self._scr)
        return t

    @property
    def weights(self) -> np.ndarray:
        """(n_inputs, n_outputs) synaptic weights at the last delivery, pA (a copy)."""
        self._sync()
        return self._s["w"].reshape(self.n_inputs, self.n_outputs).copy()

    @weights.setter
    def weights(self, value) -> None:
        w = check.array("weights", value, (self.n_inputs, self.n_outputs))
        self._s["w"][:] = w.ravel()

    @property
    def eligibility(self) -> np.ndarray:
        """(n_inputs, n_outputs) eligibility c at the last delivery (NEST's ``c``)."""
        self._sync()
        return self._s["c"].reshape(self.n_inputs, self.n_outputs).copy()

    @property
    def dopamine(self) -> np.ndarray:
        """(n_inputs, n_outputs) dopamine n at the last delivery (NEST's ``n``)."""
        self._sync()
        return self._s["n"].reshape(self.n_inputs, self.n_outputs).copy()

    @property
    def membrane(self) -> np.ndarray:
        """(n_outputs,) membrane potentials V_m, mV."""
        return self._s["u"] + self.lif.E_L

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
        self._s["n"][:] = np.broadcast_to(n, (self.n_inputs, self.n_outputs)).ravel()
        self._s["n_t"][:] = t
        self._s["didx"][:] = 0

    def _reward_dopamine(self, reward) -> np.ndarray:
        """Validated (n_outputs,) dopamine λ·reward to write now."""
        if self.dopamine_mode == "spikes":
            raise ValueError("dopamine='spikes': the reward enters as dopamine spikes, not written")
        if self._s["t_step"][0] % self.deliver_every:
            raise ValueError("the reward can only be written at a volume-transmitter delivery")
        r = check.array("reward", reward)
        try:
            r = np.broadcast_to(r, (self.n_outputs,))
        except ValueError:
            raise ValueError(f"reward must be a scalar or have shape ({self.n_outputs},), "
                             f"got shape {r.shape}") from None
        return self.stdp.reward_factor * r

    def step(self, rates, reward=None) -> np.ndarray:
        """One control step: write the reward, drive the inputs with Poisson trains.

        Args:
            rates: (n_inputs,) input rates, Hz (≥ 0).
            reward: scalar or (n_outputs,) reward (``None`` = leave n as it is).

        Returns:
            (n_outputs,) spike counts of the output neurons in this step.
        """
        r = check.array("rates", rates, (self.n_inputs,))
        ev_loc, ev_in = poisson_events(r, self.step_steps, self.dt, self.rng)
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
        if reward is not None:
            self.write_reward(reward)
        spikes = self.run(input_counts, dopamine_spikes=dopamine_spikes)
        return spikes.sum(axis=0)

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
        x = np.asarray(input_counts)
        if x.ndim != 2 or x.shape[1] != self.n_inputs:
            raise ValueError(f"input_counts must have shape (n_steps, {self.n_inputs}), got {x.shape}")
        if x.size and (not np.issubdtype(x.dtype, np.integer) and not np.all(x == np.round(x))):
            raise ValueError("input_counts must be integer spike counts")
        if np.any(x < 0):
            raise ValueError("input_counts must be ≥ 0")
        n_steps = x.shape[0]
        if n_steps % self.D:
            raise ValueError(f"the number of steps ({n_steps}) must be a multiple of min_delay/dt = {self.D}")
        if (self._s["t_step"][0] + n_steps) % self.deliver_every and self.dopamine_mode != "spikes":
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
        return self._run(x, dopa, dex, din)

    def _zeros(self, shape) -> np.ndarray:
        z = self._zero_cache.get(shape)
        if z is None:
            z = self._zero_cache[shape] = np.zeros(shape)
        return z

    def _run(self, x, dopa, dex, din) -> np.ndarray:
        """Advance with validated inputs: counts ``x`` (n_steps, n_inputs), ``None`` = no such input."""
        rows, cols = np.nonzero(x)
        mult = x[rows, cols]
        if mult.size and mult.max() > 1:       # multiplicity m = m equal events
            rows, cols = np.repeat(rows, mult), np.repeat(cols, mult)
        return self._run_events(x.shape[0], rows.astype(np.int64), cols.astype(np.int64), dopa, dex, din)[0]

    def _run_events(self, n_steps, ev_loc, ev_in, dopa, dex, din, n_write=None):
        """Advance ``n_steps`` with input events (step, input) sorted by step; returns the
        (n_steps, n_outputs) output spikes and their counts per output."""
        no = self.n_outputs
        ev_loc = np.ascontiguousarray(ev_loc, dtype=np.int64)     # one compiled signature only
        ev_in = np.ascontiguousarray(ev_in, dtype=np.int64)
        dopa = self._zeros((n_steps,)) if dopa is None else np.ascontiguousarray(dopa)
        dex = self._zeros((n_steps, no)) if dex is None else np.ascontiguousarray(dex)
        din = self._zeros((n_steps, no)) if din is None else np.ascontiguousarray(din)
        rec_v = "membrane" in self._record
        v_rec = np.zeros((n_steps, no)) if rec_v else self._zeros((1, no))
        out = np.zeros((n_steps, no), dtype=np.bool_)
        count = np.zeros(no, dtype=np.int64)
        do_write = n_write is not None
        s = self._s
        _kernel.run_kernel(
            n_steps, int(s["t_step"][0]), self.D, self.d_steps, self.deliver_every,
            self.plastic, self.dt, self._P_arr, self._P.ref_steps, self._sp, self._tab, self._rates,
            ev_loc, ev_in, dex, din, dopa, do_write, n_write if do_write else self._zeros((no,)),
            s["u"], s["I_ex"], s["dI_ex"], s["I_in"], s["dI_in"], s["refractory"], s["ring_ex"], s["ring_in"],
            s["w"], s["c"], s["n"], s["kplus"], s["t_last"], s["didx"], s["n_t"],
            s["h_t"], s["h_K"], s["h_cnt"], s["h_len"], s["kminus"], s["last_spike"],
            s["vt_t"], s["vt_m"], s["vt_len"], s["pending"], self._scr, out, count, v_rec, rec_v, self.lif.E_L)
        t0 = float(s["t_step"][0])
        s["t_step"][0] += n_steps
        if self._record:
            self._store_recordings(out, v_rec if rec_v else None, t0)
        return out, count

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

    # ------------------------------------------------------------ save/load
    def _config(self) -> dict:
        return {"n_inputs": self.n_inputs, "n_outputs": self.n_outputs, "dt": self.dt,
                "step_ms": self.step_ms, "delay": self.delay, "min_delay": self.min_delay,
                "dopamine": self.dopamine_mode,
                "plastic": self.plastic, "deliver_interval": self.deliver_interval,
                "lif": asdict(self.lif), "stdp": asdict(self.stdp)}

    def save(self, path) -> None:
        """Write the complete state (weights, traces, neuron state, pending spikes) to ``.npz``."""
        self._sync()
        write_state_file(path, self._config(), {f"state_{k}": v for k, v in self._s.items()})

    @classmethod
    def load(cls, path, rng: np.random.Generator | None = None) -> "RSTDPNetwork":
        """Rebuild a network saved by :meth:`save`.

        Raises:
            ValueError: the file is not a snakelab network state, has another version, or its
                arrays do not match the shapes its configuration implies.
        """
        cfg, arrays = read_state_file(path, "RSTDPNetwork")
        arrays = strip_prefix(arrays, "state_")
        net = cls(cfg["n_inputs"], cfg["n_outputs"], lif=LIFParams(**cfg["lif"]), stdp=RSTDPParams(**cfg["stdp"]),
                  rng=rng, dt=cfg["dt"], step_ms=cfg["step_ms"], delay=cfg["delay"],
                  min_delay=cfg["min_delay"], dopamine=cfg["dopamine"],
                  plastic=cfg["plastic"], deliver_interval=cfg["deliver_interval"])
        net._set_state(arrays, path)
        return net

    def load_state(self, path) -> None:
        """Load the state saved by :meth:`save` into this network (shapes must match)."""
        _, arrays = read_state_file(path, "RSTDPNetwork")
        arrays = strip_prefix(arrays, "state_")
        self._set_state(arrays, path)

    def _set_state(self, arrays: dict, path) -> None:
        missing = set(self._s) - set(arrays)
        if missing:
            raise ValueError(f"{path} lacks state arrays {sorted(missing)}")
        for k, ref in self._s.items():
            a = arrays[k]
            if a.shape != ref.shape:
                raise ValueError(f"{path}: state '{k}' has shape {a.shape}, this network needs {ref.shape} "
                                 f"({self.n_inputs} inputs, {self.n_outputs} outputs)")
        for k in self._s:
            self._s[k][...] = arrays[k]

    @staticmethod
    def engine() -> str:
        """Which implementation runs the inner loop: "numba" or "python"."""
        return _kernel.ENGINE
