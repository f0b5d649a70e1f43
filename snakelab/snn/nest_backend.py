"""The feed-forward R-STDP network run by NEST 3 (optional backend, ``pip install nest-simulator``).

Same parameters and the same ``step(rates, reward) -> spike counts`` interface as
:class:`snakelab.snn.network.RSTDPNetwork`, for users whose networks outgrow snakelab's
kernel and for the cross-validation tests. Units: ms, mV, pA, Hz.

What is built (the thesis's NEST network, ch. 5–6): ``poisson_generator`` → ``parrot_neuron``
(one per input) → ``iaf_psc_alpha`` outputs, all to all through a copy of
``stdp_dopamine_synapse`` whose common properties are set explicitly from
:class:`~snakelab.snn.params.RSTDPParams` (NEST's defaults differ: A₋ = 1.5, W_max = 200), and
a ``volume_transmitter`` created last (so that it is updated after the neurons, as
snakelab's kernel assumes). Given spike trains enter through ``spike_generator`` → parrot with
the delay ``input_delay``; with ``input_delay = dt`` trains can be fed step by step, and NEST's
min_delay becomes ``dt`` — build the snakelab network with ``min_delay=dt`` to compare.

The reward is written with ``conns.set(n=…)`` between two ``Simulate`` calls, the thesis's mode
("write"); dopamine spikes go to the volume transmitter through a spike generator.
Uses the NEST 3 API (``nest.Create``/``Connect``, ``NodeCollection.set``/``get``,
``spike_recorder``), not the deprecated ``SetStatus``/``GetStatus``.
"""

from __future__ import annotations

import os

import numpy as np

from snakelab import _validate as check
from snakelab.snn.params import LIFParams, RSTDPParams, grid_steps


def import_nest():
    """Import NEST without its start-up banner (``PYNEST_QUIET``, unless the user set it)."""
    os.environ.setdefault("PYNEST_QUIET", "1")
    import nest

    return nest


def nest_available() -> bool:
    """True when ``import nest`` works."""
    try:
        import_nest()
    except ImportError:
        return False
    return True


def _quiet(nest) -> None:
    if hasattr(nest, "VerbosityLevel"):
        nest.verbosity = nest.VerbosityLevel.ERROR
    else:  # pragma: no cover - older NEST 3
        nest.set_verbosity("M_ERROR")


class NestRSTDPNetwork:
    """:class:`~snakelab.snn.network.RSTDPNetwork` built in NEST (resets the NEST kernel).

    Args:
        n_inputs, n_outputs, lif, stdp, w_init, rng, dt, step_ms, delay, deliver_interval:
            as for :class:`~snakelab.snn.network.RSTDPNetwork` (``w_init`` drawn with ``rng``
            in the same order, so the same seed gives the same initial weights).
        input_delay: delay generator → parrot (and of the dopamine and drive generators), ms.
        drive: also create one spike generator per output for static excitatory and
            inhibitory drive (see :meth:`run_spikes`).
        n_hidden: 0 = no hidden layer; otherwise the network of
            :class:`~snakelab.snn.hidden.HiddenRSTDPNetwork`: parrots → ``n_hidden``
            ``iaf_psc_alpha`` (parameters ``hidden_lif``, default ``lif``) → outputs, the
            hidden → output synapses R-STDP, the parrot → hidden ones static
            (``hidden_plastic=False``) or R-STDP with ``hidden_stdp`` (default ``stdp``), both
            plastic sets on the one volume transmitter. ``w_hidden`` is drawn before
            ``w_init``, as snakelab does; ``w_init`` then has shape (n_hidden, n_outputs) and
            :attr:`weights` refers to the hidden → output synapses.
    """

    def __init__(self, n_inputs: int = 64, n_outputs: int = 2, *, lif: LIFParams = LIFParams(),
                 stdp: RSTDPParams = RSTDPParams(), w_init=(500.0, 501.0),
                 rng: np.random.Generator | None = None, dt: float = 0.1, step_ms: float = 50.0,
                 delay: float = 1.0, input_delay: float = 1.0, deliver_interval: int = 1,
                 drive: bool = False, n_hidden: int = 0, hidden_plastic: bool = False,
                 w_hidden=(500.0, 501.0), hidden_lif: LIFParams | None = None,
                 hidden_stdp: RSTDPParams | None = None) -> None:
        nest = import_nest()
        self.nest = nest
        self.n_inputs = check.integer("n_inputs", n_inputs, lo=1)
        self.n_outputs = check.integer("n_outputs", n_outputs, lo=1)
        self.lif, self.stdp = lif, stdp
        self.dt = check.real("dt", dt, 0.0, 10.0, lo_open=True, unit="ms")
        self.step_ms = check.real("step_ms", step_ms, 0.0, lo_open=True, unit="ms")
        self.step_steps = grid_steps("step_ms", step_ms, dt)
        self.delay = check.real("delay", delay, dt, unit="ms")
        self.input_delay = check.real("input_delay", input_delay, dt, unit="ms")
        self.rng = rng if rng is not None else np.random.default_rng(0)
        self.n_hidden = check.integer("n_hidden", n_hidden, lo=0)
        self.hidden_plastic = bool(hidden_plastic)
        ni, nh, no = self.n_inputs, self.n_hidden, self.n_outputs
        if nh:
            wh = self._draw("w_hidden", w_hidden, (ni, nh))
        w = self._draw("w_init", w_init, (nh if nh else ni, no))

        nest.ResetKernel()
        _quiet(nest)
        nest.resolution = self.dt
        self.pg = nest.Create("poisson_generator", ni, params={"rate": 0.0})
        self.sg = nest.Create("spike_generator", ni)
        self.parrots = nest.Create("parrot_neuron", ni)
        self.hid = (nest.Create("iaf_psc_alpha", nh, params=(hidden_lif or lif).nest_dict())
                    if nh else None)
        self.out = nest.Create("iaf_psc_alpha", no, params=lif.nest_dict())
        self.dopa_sg = nest.Create("spike_generator")
        self.drive_ex = nest.Create("spike_generator", no) if drive else None
        self.drive_in = nest.Create("spike_generator", no) if drive else None
        self.rec = nest.Create("spike_recorder")
        self.hidden_rec = nest.Create("spike_recorder") if nh else None
        self.vt = nest.Create("volume_transmitter", params={"deliver_interval": int(deliver_interval)})
        nest.CopyModel("stdp_dopamine_synapse", "snakelab_rstdp",
                       {**stdp.nest_dict(), "volume_transmitter": self.vt})
        nest.Connect(self.pg, self.parrots, "one_to_one", {"delay": self.input_delay})
        nest.Connect(self.sg, self.parrots, "one_to_one", {"delay": self.input_delay})
        pre = self.hid if nh else self.parrots
        nest.Connect(pre, self.out, "all_to_all",
                     {"synapse_model": "snakelab_rstdp", "weight": w.T.copy(), "delay": self.delay})
        self.hidden_stdp = hidden_stdp or stdp
        if nh and self.hidden_plastic:
            nest.CopyModel("stdp_dopamine_synapse", "snakelab_rstdp_hidden",
                           {**self.hidden_stdp.nest_dict(), "volume_transmitter": self.vt})
            nest.Connect(self.parrots, self.hid, "all_to_all",
                         {"synapse_model": "snakelab_rstdp_hidden", "weight": wh.T.copy(), "delay": self.delay})
        elif nh:
            nest.Connect(self.parrots, self.hid, "all_to_all",
                         {"synapse_model": "static_synapse", "weight": wh.T.copy(), "delay": self.delay})
        self.dopa_parrot = nest.Create("parrot_neuron")   # devices cannot feed a volume transmitter
        nest.Connect(self.dopa_sg, self.dopa_parrot, syn_spec={"delay": self.input_delay})
        nest.Connect(self.dopa_parrot, self.vt, syn_spec={"delay": self.input_delay})
        if drive:
            nest.Connect(self.drive_ex, self.out, "one_to_one", {"delay": self.input_delay})
            nest.Connect(self.drive_in, self.out, "one_to_one", {"delay": self.input_delay})
        nest.Connect(self.out, self.rec)
        self.conns = nest.GetConnections(pre, self.out)
        self._src = np.asarray(self.conns.get("source")) - pre[0].global_id
        self._tgt = np.asarray(self.conns.get("target")) - self.out[0].global_id
        self._steps_run = 0            # grid steps simulated through this object (querying NEST's
        #                                biological_time gets slower with every Simulate call)
        if nh:
            nest.Connect(self.hid, self.hidden_rec)
            self.hidden_conns = nest.GetConnections(self.parrots, self.hid)
            self._hsrc = np.asarray(self.hidden_conns.get("source")) - self.parrots[0].global_id
            self._htgt = np.asarray(self.hidden_conns.get("target")) - self.hid[0].global_id

    def _draw(self, name, w_init, shape):
        if isinstance(w_init, tuple) and len(w_init) == 2 and np.ndim(w_init[0]) == 0:
            return self.rng.uniform(float(w_init[0]), float(w_init[1]), size=shape)
        return check.array(name, w_init, shape)

    # ---------------------------------------------------------------- state
    @property
    def time(self) -> float:
        """NEST's biological time, ms."""
        return float(self.nest.biological_time)

    def _syn(self, key: str, hidden: bool = False) -> np.ndarray:
        if hidden:
            conns, src, tgt, shape = self.hidden_conns, self._hsrc, self._htgt, (self.n_inputs, self.n_hidden)
        else:
            conns, src, tgt = self.conns, self._src, self._tgt
            shape = (self.n_hidden if self.n_hidden else self.n_inputs, self.n_outputs)
        v = np.asarray(conns.get(key), dtype=float)
        out = np.empty(shape)
        out[src, tgt] = v
        return out

    @property
    def weights(self) -> np.ndarray:
        """(n_inputs or n_hidden, n_outputs) weights onto the outputs, pA."""
        return self._syn("weight")

    @property
    def hidden_weights(self) -> np.ndarray:
        """(n_inputs, n_hidden) parrot → hidden weights, pA."""
        return self._syn("weight", hidden=True)

    @property
    def hidden_eligibility(self) -> np.ndarray:
        return self._syn("c", hidden=True)

    @property
    def eligibility(self) -> np.ndarray:
        return self._syn("c")

    @property
    def dopamine(self) -> np.ndarray:
        return self._syn("n")

    def write_reward(self, reward) -> None:
        """n = λ·reward_j into every synapse onto output j (the thesis's mode)."""
        r = np.broadcast_to(check.array("reward", reward), (self.n_outputs,))
        self.conns.set(n=(self.stdp.reward_factor * r[self._tgt]).tolist())
        if self.n_hidden and self.hidden_plastic:         # as HiddenRSTDPNetwork: the mean reward
            self.hidden_conns.set(n=self.hidden_stdp.reward_factor * float(np.mean(r)))

    # ------------------------------------------------------------- stepping
    def _collect(self, n_steps: int) -> np.ndarray:
        ev = self.rec.get("events")
        times, senders = np.asarray(ev["times"]), np.asarray(ev["senders"])
        new_t, new_s = times, senders
        self.rec.n_events = 0          # clear the recorder: reading all events each step is O(t)
        self._steps_run += n_steps
        t0 = (self._steps_run - n_steps) * self.dt
        k = np.round((new_t - t0) / self.dt).astype(int) - 1
        out = np.zeros((n_steps, self.n_outputs), dtype=bool)
        out[k, new_s - self.out[0].global_id] = True
        if self.n_hidden:
            ev = self.hidden_rec.get("events")
            ht, hs = np.asarray(ev["times"]), np.asarray(ev["senders"])
            new_t, new_s = ht, hs
            self.hidden_rec.n_events = 0
            kh = np.round((new_t - t0) / self.dt).astype(int) - 1
            self.hidden_counts = np.bincount(new_s - self.hid[0].global_id, minlength=self.n_hidden)
            self.last_hidden_spikes = np.zeros((n_steps, self.n_hidden), dtype=bool)
            self.last_hidden_spikes[kh, new_s - self.hid[0].global_id] = True
        return out

    def step(self, rates, reward=None) -> np.ndarray:
        """One control step with Poisson inputs (NEST's own random numbers).

        Returns:
            (n_outputs,) spike counts.
        """
        r = check.array("rates", rates, (self.n_inputs,))
        if np.any(r < 0):
            raise ValueError("rates must be ≥ 0 Hz")
        self.pg.set(rate=r.tolist())
        if reward is not None:
            self.write_reward(reward)
        self.nest.Simulate(self.step_ms)
        return self._collect(self.step_steps).sum(axis=0)

    def _schedule(self, gens, counts, t_start: float, weights=None, lead: float | None = None) -> None:
        """Set spike generators so that their spikes arrive ``lead`` ms later on the grid."""
        c = np.asarray(counts)
        lead = self.input_delay if lead is None else lead
        for g in range(c.shape[1]):          # one call per generator
            k = np.nonzero(c[:, g])[0]
            times = (t_start + (k + 1) * self.dt - lead)
            if times.size and times[0] < self.time + self.dt - 1e-9:
                raise ValueError(f"spikes arriving within {lead:g} ms of the current time cannot be "
                                 "scheduled in NEST; use input_delay = dt or start the trains later")
            params = {"spike_times": np.round(times, 10).tolist()}
            if not times.size:
                pass
            elif weights is None:
                params["spike_multiplicities"] = c[k, g].astype(int).tolist()
            else:
                params["spike_weights"] = weights[k, g].tolist()
            gens[g].set(params | {"origin": 0.0})

    def schedule_trains(self, input_counts, *, dopamine_spikes=None, drive_ex=None, drive_in=None) -> None:
        """Load given trains, starting now, into the spike generators (for any later
        :meth:`simulate` calls; replaces earlier schedules). Same meaning as the arguments of
        :meth:`RSTDPNetwork.run`; spikes must arrive later than ``input_delay`` from now
        (dopamine: 2·input_delay, it passes a parrot)."""
        x = np.asarray(input_counts)
        t0 = self.time
        self._schedule(self.sg, x, t0)
        if dopamine_spikes is not None:
            self._schedule(self.dopa_sg, np.asarray(dopamine_spikes).reshape(-1, 1), t0,
                           lead=2 * self.input_delay)
        for arr, gens in ((drive_ex, self.drive_ex), (drive_in, self.drive_in)):
            if arr is not None:
                if gens is None:
                    raise ValueError("build the network with drive=True to use drive inputs")
                a = np.asarray(arr, dtype=float)
                self._schedule(gens, (a != 0).astype(int), t0, weights=a)

    def simulate(self, n_steps: int, reward=None) -> np.ndarray:
        """Write the reward (if given) and run ``n_steps`` grid steps; returns (n_steps,
        n_outputs) bool output spikes."""
        if reward is not None:
            self.write_reward(reward)
        self.nest.Simulate(n_steps * self.dt)
        return self._collect(n_steps)

    def run_spikes(self, input_counts, *, reward=None, dopamine_spikes=None, drive_ex=None,
                   drive_in=None) -> np.ndarray:
        """Schedule the trains of one window and run it (see :meth:`schedule_trains`)."""
        self.schedule_trains(input_counts, dopamine_spikes=dopamine_spikes, drive_ex=drive_ex,
                             drive_in=drive_in)
        return self.simulate(np.asarray(input_counts).shape[0], reward)

    def step_spikes(self, input_counts, reward=None, dopamine_spikes=None) -> np.ndarray:
        """One control step with given trains; returns (n_outputs,) spike counts."""
        return self.run_spikes(input_counts, reward=reward, dopamine_spikes=dopamine_spikes).sum(axis=0)
