"""State of an R-STDP network: what NEST keeps in its neurons, synapses and volume transmitter.

Thesis §5.1–5.2 (the LIF neuron of eqs. 5.2–5.3 with the parameters of Table A.2; the R-STDP
synapse of eqs. 5.4–5.8). Units: ms, mV, pA (NEST's); times are whole grid steps of the
resolution h (0.1 ms, Table A.2), as NEST's own times are.

One :class:`NetworkState` holds four groups of numpy arrays, each a ``NamedTuple`` because
the compiled kernel (:mod:`snakelab.snn._kernel`) takes them as they are:

- :class:`NeuronState` — the output neurons (NEST ``iaf_psc_alpha``): membrane, the two alpha
  currents, refractory counter, the ring buffers of arriving input;
- :class:`SynapseState` — every plastic synapse (NEST ``stdp_dopamine_synapse``): weight w,
  eligibility c (eq. 5.7), dopamine n (the reward signal r of eq. 5.8), presynaptic trace K₊
  and the times these refer to;
- :class:`SpikeArchive` — the spike history each output neuron keeps for its incoming STDP
  synapses (NEST's ``ArchivingNode``): spike times, the postsynaptic trace K₋ after each, and
  NEST's read counters that decide when an entry may be dropped;
- :class:`TransmitterState` — the dopamine spikes the volume transmitter received since its
  last delivery (``"spikes"`` mode only; otherwise just the delivery time).

Synapse k = i·n_outputs + j connects input i to output j (row-major (n_inputs, n_outputs)).
The arrays are allocated once and then only changed in place (by the kernel, by
:meth:`~snakelab.snn.network.RSTDPNetwork.write_reward` and when a state is loaded), so a
reference to one of them stays valid for the network's lifetime.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

#: Capacity of each output neuron's spike archive (entries; NEST prunes it to a few).
ARCHIVE_CAPACITY = 64


def archive_capacity(delay_steps: int, deliver_every: int, step_steps: int,
                     ref_steps: int) -> int:
    """Entries each output's spike history needs: at least :data:`ARCHIVE_CAPACITY`, and room
    for every spike an output can fire (one per ``ref_steps`` + 1 grid steps) while its entries
    wait to be read and pruned: within twice the delay (the delay and a slice, which is at
    most the delay) plus a delivery interval and a control step, with two to spare. NEST's history has no limit; a fixed one dropped the
    oldest entries and gave wrong eligibilities once a 100 ms delay held more than 64."""
    window = 2 * delay_steps + deliver_every + step_steps
    return max(ARCHIVE_CAPACITY, -(-window // (ref_steps + 1)) + 2)


class NeuronState(NamedTuple):
    """State of the n output neurons (NEST ``iaf_psc_alpha``, Table A.2).

    Attributes:
        u: (n,) membrane potential relative to rest, V_m − E_L, mV.
        I_ex: (n,) excitatory alpha current, pA.
        dI_ex: (n,) its derivative, pA/ms (an arriving spike of weight w adds w·e/τ_syn,ex).
        I_in: (n,) inhibitory alpha current, pA (≤ 0).
        dI_in: (n,) its derivative, pA/ms.
        refractory: (n,) int64 remaining refractory steps (membrane clamped to V_reset).
        ring_ex: (delay steps + 2, n) summed excitatory weights, pA, arriving at the end of
            the grid steps ahead (slot = step mod length).
        ring_in: the same for inhibitory (negative) weights, pA.
    """

    u: np.ndarray
    I_ex: np.ndarray
    dI_ex: np.ndarray
    I_in: np.ndarray
    dI_in: np.ndarray
    refractory: np.ndarray
    ring_ex: np.ndarray
    ring_in: np.ndarray


class SynapseState(NamedTuple):
    """State of the n_inputs·n_outputs plastic synapses (NEST ``stdp_dopamine_synapse``).

    A synapse is brought up to date only at its presynaptic spikes and at volume-transmitter
    deliveries, integrating c, n and w exactly in between; each value below holds at the time
    stated.

    Attributes:
        w: weight, pA (eq. 5.8, clipped to [W_min, W_max] of Tables A.3–A.5), at ``t_last``.
        c: eligibility trace (eq. 5.7, dimensionless: a sum of STDP windows W of eq. 5.5),
            at ``t_last``.
        n: dopamine concentration (NEST's ``n``; the reward signal r(t) of eq. 5.8), at
            ``n_time`` when ``n_index`` is 0, else at the transmitter spike ``n_index``.
        K_plus: presynaptic STDP trace K₊ just after the last presynaptic spike (at ``t_last``).
        t_last: int64 time of the last update, grid steps.
        n_time: int64 time at which ``n`` holds when ``n_index`` is 0, grid steps.
        n_index: int64 index into :attr:`TransmitterState.t` of the dopamine spike at which
            ``n`` holds (0 = at ``n_time``).
    """

    w: np.ndarray
    c: np.ndarray
    n: np.ndarray
    K_plus: np.ndarray
    t_last: np.ndarray
    n_time: np.ndarray
    n_index: np.ndarray


class SpikeArchive(NamedTuple):
    """Spike history of the n output neurons, read by their incoming STDP synapses.

    NEST's ``ArchivingNode``: the postsynaptic trace K₋ (time constant τ₋ = ``tau_minus`` of
    :class:`~snakelab.snn.params.LIFParams`) lives in the neuron; an entry is dropped once
    every incoming synapse has read it and it is older than the delay.

    Attributes:
        t: (n, capacity) int64 spike times, grid steps (first ``length`` entries;
            capacity: :func:`archive_capacity`).
        K_minus: (n, capacity) value of K₋ just after each spike.
        reads: (n, capacity) int64 how many synapse updates have read each entry.
        length: (n,) int64 entries in use.
        K_minus_last: (n,) K₋ just after the neuron's last spike.
        last_spike: (n,) int64 time of the last spike, grid steps (−1 ms before the first,
            as NEST).
    """

    t: np.ndarray
    K_minus: np.ndarray
    reads: np.ndarray
    length: np.ndarray
    K_minus_last: np.ndarray
    last_spike: np.ndarray


class TransmitterState(NamedTuple):
    """Dopamine spikes received by the volume transmitter since its last delivery.

    Attributes:
        t: int64 times, grid steps; entry 0 is the time of the last delivery, entries
            1 … length − 1 the dopamine spikes since.
        m: multiplicities of those spikes (entry 0 unused, 0).
        length: (1,) int64 entries in use (1 = no dopamine spike pending, always so in the
            ``"write"`` and ``"hold"`` modes).
    """

    t: np.ndarray
    m: np.ndarray
    length: np.ndarray


@dataclass(frozen=True)
class NetworkState:
    """The complete state of an :class:`~snakelab.snn.network.RSTDPNetwork`.

    Attributes:
        neurons: the output neurons.
        synapses: the plastic synapses.
        archive: the output neurons' spike history.
        transmitter: the volume transmitter.
        pending: (min_delay steps, n_inputs) int64 input spikes emitted in the last slice of
            the previous run, not yet delivered (row = step within that slice).
        t_step: (1,) int64 simulated time, grid steps.
    """

    neurons: NeuronState
    synapses: SynapseState
    archive: SpikeArchive
    transmitter: TransmitterState
    pending: np.ndarray
    t_step: np.ndarray

    @classmethod
    def initial(cls, weights: np.ndarray, *, delay_steps: int, min_delay_steps: int,
                deliver_every: int, dt: float,
                capacity: int = ARCHIVE_CAPACITY) -> "NetworkState":
        """A network at rest with the given (n_inputs, n_outputs) weights (pA): no spikes
        yet, c = n = K₊ = 0, t = 0 (``delay_steps``, ``min_delay_steps``, ``deliver_every``
        in grid steps of ``dt`` ms; ``capacity``: entries of each output's spike history,
        :func:`archive_capacity`)."""
        n_in, n_out = weights.shape
        k = n_in * n_out

        def zeros(*shape, dtype=float):
            return np.zeros(shape, dtype=dtype)

        ring = delay_steps + 2
        neurons = NeuronState(u=zeros(n_out), I_ex=zeros(n_out), dI_ex=zeros(n_out),
                              I_in=zeros(n_out), dI_in=zeros(n_out),
                              refractory=zeros(n_out, dtype=np.int64),
                              ring_ex=zeros(ring, n_out), ring_in=zeros(ring, n_out))
        synapses = SynapseState(w=np.ascontiguousarray(weights, dtype=float).ravel().copy(),
                                c=zeros(k), n=zeros(k), K_plus=zeros(k),
                                t_last=zeros(k, dtype=np.int64), n_time=zeros(k, dtype=np.int64),
                                n_index=zeros(k, dtype=np.int64))
        h = int(capacity)
        archive = SpikeArchive(t=zeros(n_out, h, dtype=np.int64), K_minus=zeros(n_out, h),
                               reads=zeros(n_out, h, dtype=np.int64),
                               length=zeros(n_out, dtype=np.int64), K_minus_last=zeros(n_out),
                               last_spike=np.full(n_out, -round(1.0 / dt), dtype=np.int64))
        cap = deliver_every + 2
        transmitter = TransmitterState(t=zeros(cap, dtype=np.int64), m=zeros(cap),
                                       length=np.ones(1, dtype=np.int64))
        return cls(neurons, synapses, archive, transmitter,
                   pending=zeros(min_delay_steps, n_in, dtype=np.int64),
                   t_step=zeros(1, dtype=np.int64))

    @property
    def groups(self) -> dict[str, NamedTuple]:
        """The four groups by name: ``neurons``, ``synapses``, ``archive``, ``transmitter``."""
        return {"neurons": self.neurons, "synapses": self.synapses, "archive": self.archive,
                "transmitter": self.transmitter}

    def arrays(self) -> dict[str, np.ndarray]:
        """Every array under ``"<group>.<field>"`` (and ``"pending"``, ``"t_step"``), live."""
        out = {f"{g}.{f}": a for g, tup in self.groups.items() for f, a in zip(tup._fields, tup)}
        out["pending"] = self.pending
        out["t_step"] = self.t_step
        return out
