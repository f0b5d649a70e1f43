"""Compiled inner loop of the feed-forward R-STDP network (NEST-identical event order).

Internal module. It reproduces, step by step, what NEST 3 does for parrot inputs →
``iaf_psc_alpha`` outputs through ``stdp_dopamine_synapse`` with a ``volume_transmitter``:

- time advances in *slices* of ``D`` grid steps (NEST's ``min_delay``); spikes emitted in one
  slice are delivered to their synapses at the start of the next slice (``send``);
- each synapse updates only at its presynaptic spikes (``send``) and when the volume
  transmitter triggers at the end of every ``deliver_every`` steps (``trigger_update_weight``),
  integrating c, n and w exactly in between (thesis eqs. 5.7–5.8, see below);
- the postsynaptic neuron keeps a spike history with NEST's trace K₋, access counters and
  pruning rule; the delay is purely dendritic (post spikes are seen at t_post + d).

What is integrated, in the thesis's terms (§5.2; NEST's names in brackets):

- the STDP window of eq. 5.5 with Δt = t_post − t_pre (eq. 5.4), summed over all pairs
  (eq. 5.6) through two traces: a post spike seen at t adds A₊·K₊(t) to c (pre before
  post), a pre spike at t subtracts A₋·K₋(t − d) (post before pre); coincident pairs add
  nothing (NEST's rule; eq. 5.5 as printed would count them as potentiation);
- the eligibility of eq. 5.7, ċ = −c/τ_c + W·δ(…) (C₁ = 1): c decays with τ_c between jumps;
- the dopamine [n]: ṅ = −n/τ_n + Σ m_k δ(t − t_k)/τ_n for dopamine spikes of multiplicity m_k
  (``"spikes"`` mode), or written as n = λ·reward at the start of a control step
  (``"write"``/``"hold"``, the thesis's mode; "hold" sets 1/τ_n = 0 in the tables);
- the weight of eq. 5.8, ẇ = c·(n − b) (the reward r of eq. 5.8 is n − b, b = 0 in the
  thesis), integrated exactly over an interval Δ without spikes:
  w ← w − c₀·(n₀·τ_s·expm1(−Δ/τ_s) − b·τ_c·expm1(−Δ/τ_c)), 1/τ_s = 1/τ_c + 1/τ_n, then
  clipped to [W_min, W_max] (Tables A.3–A.5) [``update_weight_``];
- the neurons of eqs. 5.2–5.3 (Table A.2), one exact grid step at a time (see
  :mod:`snakelab.snn.lif`).

The consequences of this order are NEST's, not textbook STDP: a pre spike is delivered after
the trigger that ends its slice, so the trigger pairs post spikes seen in that slice only with
earlier pre spikes, and the next update re-reads post spikes seen after that pre spike. A
plain all-to-all STDP rule does not give these numbers; NEST does, and the thesis ran NEST.

What goes in and out: the functions called from Python, :func:`run_kernel` and
:func:`flush`, take the run's constants and the network's state as a few groups —
:class:`Grid`, :class:`LIFConstants`, :class:`STDPConstants`, :class:`Inputs`,
:class:`Outputs` (here) and the four state groups of :mod:`snakelab.snn.state`
(:class:`~snakelab.snn.state.NeuronState`, :class:`~snakelab.snn.state.SynapseState`,
:class:`~snakelab.snn.state.SpikeArchive`, :class:`~snakelab.snn.state.TransmitterState`) —
each passed as a *plain* tuple in its field order and named again on entry
(``SynapseState(*synapses)``). The reason is speed: numba's dispatcher types a plain tuple in
C but a named tuple in Python, which costs about 5 µs per call, 6 % of a control step. Use
:func:`plain` to make the plain tuples; the compiled helpers inside take the named groups.

The compiled functions run without numba's reference counting (``_nrt=False``): they never
allocate (scratch space is passed in). Speed comes from the structure, not from inlining big
helpers at numba level (that doubled the speed of an earlier version but took minutes to
compile):

- the input spikes of a run arrive as a sorted event list, so no work is done per idle input
  and grid step;
- NEST's ``send`` is written out inside the main loop, and the volume-transmitter delivery
  (:func:`_deliver`) computes the exponential factors of a delivery once for all synapses
  onto one output that share their last update and dopamine times (all silent inputs do)
  and then applies them with a few multiplications per synapse;
- the reward is written inside the kernel at the start of a control step.

Each of these does the same floating-point operations in the same order as the
straightforward synapse-by-synapse version (one function call per NEST update), and gave
the same numbers bit for bit when the kernel was restructured (compared on random trains in
all dopamine modes). Only the dopamine-spike case (a volume transmitter that received spikes
since its last delivery) goes through the general :func:`_process_dopa`. Exponentials of
step differences beyond the table (a synapse left alone for long) are computed directly.

All times are integer grid steps (NEST's own times are multiples of the resolution too), and
the exponentials of step differences come from tables built once per network
(:func:`exp_tables`), which is what makes the loop fast; they agree with NEST's direct
``exp``/``expm1`` calls to rounding (≈1e-16 relative).

The functions are compiled with numba when it is installed (``ENGINE == "numba"``); without
numba the same code runs as plain Python (``ENGINE == "python"``, slow, for reference only).
The small helpers (:func:`_x`, :func:`_update_weight`, :func:`_k_value`) are compiled functions
of their own, not inlined by numba: numba types an inlined helper again at each of its ~30 call
sites, which made the first compile of :func:`run_kernel` take about 25 s; as calls (which the
compiler may still inline) it takes about 17 s, and the kernel runs as fast and gives the same
bits (``benchmarks/bench_snn.py`` prints both).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from snakelab.snn.state import NeuronState, SpikeArchive, SynapseState, TransmitterState

from snakelab._jit import ENGINE
from snakelab._jit import jit as _jit


# rows of the exponential tables (see exp_tables); numpy integers, not Python ones: numba
# compiles a helper once per Python-int constant argument (six copies of _x), once for int64
E_C, E_N, E_PLUS, E_MINUS, EM_S, EM_C = (np.int64(k) for k in range(6))
# _deliver's `skip` argument, for the same reason (one compile instead of one per value)
_SKIP, _EVERY = np.bool_(True), np.bool_(False)


class Grid(NamedTuple):
    """The time grid of a network (all but ``h`` in grid steps).

    Attributes:
        h: resolution, ms (0.1, Table A.2).
        min_delay: D, the length of a communication slice (NEST's min_delay).
        delay: d, the synaptic delay of the plastic synapses (dendritic for STDP).
        deliver_every: steps between two volume-transmitter deliveries (D · deliver_interval).
        plastic: False = static synapses (fixed weights, no STDP bookkeeping).
    """

    h: float
    min_delay: int
    delay: int
    deliver_every: int
    plastic: bool


class LIFConstants(NamedTuple):
    """One exact grid step of ``iaf_psc_alpha`` (:class:`~snakelab.snn.lif.Propagators` of
    Table A.2's neuron, plus E_L), mV, pA, pF, ms; see :mod:`snakelab.snn.lif`."""

    P11_ex: float
    P21_ex: float
    P11_in: float
    P21_in: float
    P30: float
    P31_ex: float
    P32_ex: float
    P31_in: float
    P32_in: float
    expm1_tau_m: float
    psc_init_ex: float
    psc_init_in: float
    theta: float           # V_th − E_L, mV
    v_reset: float         # V_reset − E_L, mV
    I_e: float             # pA
    E_L: float             # mV
    ref_steps: int         # refractory period, grid steps

    @classmethod
    def from_propagators(cls, P, E_L: float) -> "LIFConstants":
        """From :class:`~snakelab.snn.lif.Propagators` and the resting potential (mV)."""
        return cls(P.P11_ex, P.P21_ex, P.P11_in, P.P21_in, P.P30, P.P31_ex, P.P32_ex, P.P31_in,
                   P.P32_in, P.expm1_tau_m, P.psc_init_ex, P.psc_init_in, P.theta, P.v_reset,
                   P.I_e, float(E_L), int(P.ref_steps))


class STDPConstants(NamedTuple):
    """Constants of the R-STDP synapse (eqs. 5.5–5.8; Tables A.3–A.5) and its exponentials.

    Attributes:
        A_plus, A_minus: amplitudes of the STDP window (eq. 5.5).
        b: dopamine baseline (ẇ = c·(n − b); 0 in the thesis).
        W_min, W_max: weight bounds, pA.
        tau_c: eligibility time constant, ms (eq. 5.7).
        tau_s: 1/(1/τ_c + 1/τ_n), ms (τ_c in the "hold" mode, where n does not decay).
        exp_table, exp_rate: the tables of :func:`exp_tables`.
    """

    A_plus: float
    A_minus: float
    b: float
    W_min: float
    W_max: float
    tau_c: float
    tau_s: float
    exp_table: np.ndarray
    exp_rate: np.ndarray


class Inputs(NamedTuple):
    """What drives one run of :func:`run_kernel` (n_steps grid steps).

    Attributes:
        spike_step: int64 step within the run of each input spike, sorted (a parrot spike of
            multiplicity m is m equal events).
        spike_input: int64 input index of each spike.
        drive_ex: (n_steps, n_out) extra excitatory input arriving at each step end, pA.
        drive_in: (n_steps, n_out) the same, inhibitory, pA (≤ 0).
        dopamine_spikes: (n_steps,) multiplicities of dopamine spikes at each step end.
        write: write ``n_write`` into the synapses first ("write"/"hold" modes).
        n_write: (n_out,) dopamine λ·reward for the synapses onto each output.
    """

    spike_step: np.ndarray
    spike_input: np.ndarray
    drive_ex: np.ndarray
    drive_in: np.ndarray
    dopamine_spikes: np.ndarray
    write: bool
    n_write: np.ndarray


class Outputs(NamedTuple):
    """What one run of :func:`run_kernel` writes (arrays filled in place).

    Attributes:
        spikes: (n_steps, n_out) bool, True where an output fired at the end of the step.
        counts: (n_out,) int64, incremented by the output spikes of the run.
        v: (n_steps, n_out) membrane V_m after each step, mV (if ``record_v``; else any
            (1, n_out) array, untouched).
        record_v: fill ``v``.
    """

    spikes: np.ndarray
    counts: np.ndarray
    v: np.ndarray
    record_v: bool


def plain(*groups: tuple) -> tuple:
    """The named tuples ``groups`` as plain tuples, in order (see the module docstring)."""
    return tuple(tuple(g) for g in groups)


def exp_tables(h: float, tau_c: float, inv_tau_n: float, tau_plus: float, tau_minus: float,
               k_max: int) -> tuple[np.ndarray, np.ndarray]:
    """Tables of exp(k·h/τ) (τ_c, τ_n, τ₊, τ₋) and expm1(k·h/τ_s), expm1(k·h/τ_c), |k| ≤ k_max.

    ``inv_tau_n`` = 0 gives a dopamine trace that does not decay ("hold" mode). Returns the
    (6, 2·k_max + 1) table (rows ``E_C``, ``E_N``, ``E_PLUS``, ``E_MINUS``, ``EM_S``, ``EM_C``)
    and the six rates per step used beyond the table.
    """
    rates = np.array([h / tau_c, h * inv_tau_n, h / tau_plus, h / tau_minus,
                      h * (1.0 / tau_c + inv_tau_n), h / tau_c])
    k = np.arange(-k_max, k_max + 1, dtype=float)
    tab = np.empty((6, k.size))
    # the kernel looks up k ≤ 0 (an earlier time minus a later one) and small k > 0; for long
    # delays and short time constants the far k > 0 end is beyond float range: inf, as the
    # exponential itself (which the kernel would compute there), not a warning
    with np.errstate(over="ignore"):
        tab[:4] = np.exp(k[None, :] * rates[:4, None])
        tab[4:] = np.expm1(k[None, :] * rates[4:, None])
    return tab, rates


@_jit
def _x_far(row, k, rates):
    """Beyond the table: the exponential itself (a synapse left alone for long, e.g. one onto
    a silent output). Kept out of line: inlined, the compiler would evaluate the exp()
    speculatively on every lookup and make the table pointless."""
    if row >= EM_S:
        return math.expm1(k * rates[row])
    return math.exp(k * rates[row])


@_jit
def _x(tab, row, k, rates):
    """Table value of row ``row`` at step difference k (see :func:`_x_far` beyond it)."""
    kk = tab.shape[1] // 2
    if k >= -kk and k <= kk:
        return tab[row, k + kk]
    return _x_far(row, k, rates)


@_jit
def _update_weight(w, c0, n0, k, stdp):
    """NEST's update_weight_: eq. 5.8, ẇ = c(n − b), exact over minus_dt = k steps (k ≤ 0),
    then clipped to [W_min, W_max]."""
    tab = stdp.exp_table
    rates = stdp.exp_rate
    w = w - c0 * (n0 * stdp.tau_s * _x(tab, EM_S, k, rates)
                  - stdp.b * stdp.tau_c * _x(tab, EM_C, k, rates))
    if w < stdp.W_min:
        w = stdp.W_min
    if w > stdp.W_max:
        w = stdp.W_max
    return w


@_jit
def _process_dopa(k, t0, t1, syn, vt, vt_len, stdp, h):
    """Propagate synapse k from t0 to t1 (steps), folding in dopamine spikes in (t0, t1].

    n[k] is the dopamine at time vt.t[n_index[k]] (NEST's convention); for n_index = 0 that
    time is kept per synapse in n_time[k], because a synapse may skip a delivery (see
    run_kernel). A dopamine spike of multiplicity m raises n by m/τ_n.
    """
    tab = stdp.exp_table
    rates = stdp.exp_rate
    w = syn.w
    c = syn.c
    n = syn.n
    vt_t = vt.t
    vt_m = vt.m
    idx = syn.n_index[k]
    t_n = syn.n_time[k] if idx == 0 else vt_t[idx]
    if vt_len > idx + 1 and t1 >= vt_t[idx + 1]:
        n0 = n[k] * _x(tab, E_N, t_n - t0, rates)
        w[k] = _update_weight(w[k], c[k], n0, t0 - vt_t[idx + 1], stdp)
        n[k] = n[k] * _x(tab, E_N, t_n - vt_t[idx + 1], rates) + vt_m[idx + 1] * rates[E_N] / h
        idx += 1
        while vt_len > idx + 1 and t1 >= vt_t[idx + 1]:
            cd = c[k] * _x(tab, E_C, t0 - vt_t[idx], rates)
            w[k] = _update_weight(w[k], cd, n[k], vt_t[idx] - vt_t[idx + 1], stdp)
            n[k] = n[k] * _x(tab, E_N, vt_t[idx] - vt_t[idx + 1], rates) + vt_m[idx + 1] * rates[E_N] / h
            idx += 1
        cd = c[k] * _x(tab, E_C, t0 - vt_t[idx], rates)
        w[k] = _update_weight(w[k], cd, n[k], vt_t[idx] - t1, stdp)
    else:
        n0 = n[k] * _x(tab, E_N, t_n - t0, rates)
        w[k] = _update_weight(w[k], c[k], n0, t0 - t1, stdp)
    syn.n_index[k] = idx
    c[k] = c[k] * _x(tab, E_C, t0 - t1, rates)


@_jit
def _k_value(j, t, arc, tab, rates):
    """NEST's get_K_value: post trace K₋ at t from the latest spike strictly before t."""
    r = arc.length[j] - 1
    while r >= 0:
        if t > arc.t[j, r]:
            return arc.K_minus[j, r] * _x(tab, E_MINUS, arc.t[j, r] - t, rates)
        r -= 1
    return 0.0


@_jit
def _set_spiketime(j, t_sp, n_incoming, keep, arc, stdp):
    """NEST's ArchivingNode::set_spiketime: prune read entries, append (t, K₋). An entry goes
    once every synapse has read it and the next one lies more than ``keep`` steps before t_sp:
    the delay plus a slice (a pre spike of this slice, sent after it, reads K₋ at its stamp
    minus the delay; with the delay alone that entry could be gone)."""
    h_t = arc.t
    h_K = arc.K_minus
    h_cnt = arc.reads
    h_len = arc.length
    while h_len[j] > 1:
        if h_cnt[j, 0] >= n_incoming and t_sp - h_t[j, 1] > keep:
            for r in range(h_len[j] - 1):
                h_t[j, r] = h_t[j, r + 1]
                h_K[j, r] = h_K[j, r + 1]
                h_cnt[j, r] = h_cnt[j, r + 1]
            h_len[j] -= 1
        else:
            break
    if h_len[j] >= h_t.shape[1]:
        # never with snakelab.snn.state.archive_capacity's room; dropping an entry would make
        # the eligibilities wrong without a word
        raise RuntimeError("an output's spike history is full (snakelab.snn.state."
                           "archive_capacity is too small for this network)")
    kminus = arc.K_minus_last
    kminus[j] = kminus[j] * _x(stdp.exp_table, E_MINUS, arc.last_spike[j] - t_sp, stdp.exp_rate) + 1.0
    arc.last_spike[j] = t_sp
    r = h_len[j]
    h_t[j, r] = t_sp
    h_K[j, r] = kminus[j]
    h_cnt[j, r] = 0
    h_len[j] += 1


@_jit
def _deliver(t_trig, skip, n_out, d, syn, arc, vt, vt_len, stdp, h, scr):
    """Volume-transmitter delivery at t_trig (steps): NEST's trigger_update_weight for every
    synapse (``skip`` False: every synapse with t_last < t_trig, as :func:`flush`).

    With ``skip`` True, a synapse whose update would only propagate it exactly (no post spike
    in its history range, no dopamine spike since the last delivery, b = 0) is left where it
    is: the next update integrates over the longer interval, which is the same up to rounding
    (with b = 0 the weight is monotone between events, so clipping later changes nothing).

    Without dopamine spikes since the last delivery (``vt_len`` = 1, always so in the
    "write"/"hold" modes) the update of a synapse depends on its own state only through c, n,
    K₊ and w, linearly, and on (t_last, t_n) through exponentials of step differences: the
    factors are computed once per (output, t_last, t_n) group into ``scr`` and applied to every
    synapse of the group with the same operations, in the same order, as NEST's step-by-step
    trigger. With dopamine spikes pending, each synapse is updated on its own through
    :func:`_process_dopa`.
    """
    tab = stdp.exp_table
    rates = stdp.exp_rate
    w = syn.w
    c = syn.c
    n = syn.n
    kp = syn.K_plus
    t_last = syn.t_last
    didx = syn.n_index
    n_t = syn.n_time
    h_t = arc.t
    h_cnt = arc.reads
    h_len = arc.length
    vt_t = vt.t
    n_in = w.shape[0] // n_out
    a_plus = stdp.A_plus
    b = stdp.b
    ots = stdp.tau_s
    tc = stdp.tau_c
    w_lo = stdp.W_min
    w_hi = stdp.W_max
    for j in range(n_out):
        r = h_len[j] - 1
        while r >= 0 and h_t[j, r] > t_trig - d:
            r -= 1
        fin = r + 1
        latest = h_t[j, r] if r >= 0 else -(1 << 40)    # latest post spike this delivery reads
        have = False
        key_tl = 0
        key_tn = 0
        st = 0
        m = 0
        f_n = 1.0
        f_kp = 1.0
        for i in range(n_in):
            k = i * n_out + j
            tl = t_last[k]
            if skip:
                if vt_len == 1 and latest <= tl - d and b == 0.0:
                    continue
            elif tl >= t_trig:
                continue
            if vt_len != 1:             # dopamine spikes pending: NEST's trigger, step by step
                r = fin - 1
                while r >= 0 and h_t[j, r] > tl - d:
                    h_cnt[j, r] += 1
                    r -= 1
                t0 = tl
                for e in range(r + 1, fin):
                    te = h_t[j, e] + d
                    _process_dopa(k, t0, te, syn, vt, vt_len, stdp, h)
                    t0 = te
                    c[k] += a_plus * kp[k] * _x(tab, E_PLUS, tl - t0, rates)
                _process_dopa(k, t0, t_trig, syn, vt, vt_len, stdp, h)
                t_n = n_t[k] if didx[k] == 0 else vt_t[didx[k]]
                n[k] = n[k] * _x(tab, E_N, t_n - t_trig, rates)
                kp[k] = kp[k] * _x(tab, E_PLUS, tl - t_trig, rates)
                t_last[k] = t_trig
                n_t[k] = t_trig
                didx[k] = 0
                continue
            t_n = n_t[k] if didx[k] == 0 else vt_t[didx[k]]
            if not have or tl != key_tl or t_n != key_tn:
                have = True
                key_tl = tl
                key_tn = t_n
                r = fin - 1
                while r >= 0 and h_t[j, r] > tl - d:
                    r -= 1
                st = r + 1
                t0 = tl
                m = 0
                for e in range(st, fin):
                    te = h_t[j, e] + d
                    scr[0, m] = _x(tab, E_N, t_n - t0, rates)
                    scr[1, m] = _x(tab, EM_S, t0 - te, rates)
                    scr[2, m] = _x(tab, EM_C, t0 - te, rates)
                    scr[3, m] = _x(tab, E_C, t0 - te, rates)
                    t0 = te
                    scr[4, m] = _x(tab, E_PLUS, tl - t0, rates)
                    m += 1
                scr[0, m] = _x(tab, E_N, t_n - t0, rates)
                scr[1, m] = _x(tab, EM_S, t0 - t_trig, rates)
                scr[2, m] = _x(tab, EM_C, t0 - t_trig, rates)
                scr[3, m] = _x(tab, E_C, t0 - t_trig, rates)
                f_n = _x(tab, E_N, t_n - t_trig, rates)
                f_kp = _x(tab, E_PLUS, tl - t_trig, rates)
            for e in range(st, fin):
                h_cnt[j, e] += 1
            wk = w[k]
            ck = c[k]
            nk = n[k]
            kpk = kp[k]
            for e in range(m + 1):
                n0 = nk * scr[0, e]
                wk = wk - ck * (n0 * ots * scr[1, e] - b * tc * scr[2, e])      # eq. 5.8
                if wk < w_lo:
                    wk = w_lo
                if wk > w_hi:
                    wk = w_hi
                ck = ck * scr[3, e]                                              # eq. 5.7
                if e < m:
                    ck += a_plus * kpk * scr[4, e]                               # eq. 5.5, Δt > 0
            w[k] = wk
            c[k] = ck
            n[k] = nk * f_n
            kp[k] = kpk * f_kp
            t_last[k] = t_trig
            n_t[k] = t_trig
            didx[k] = 0


@_jit
def run_kernel(n_steps, t0_step, grid, lif, stdp, inputs, neurons, synapses, archive, transmitter,
               pending, scratch, outputs):
    """Advance the network by ``n_steps`` grid steps (a multiple of ``D``); see module doc.

    Args:
        n_steps: grid steps to run.
        t0_step: the network's time at the start, grid steps (a slice boundary).
        grid, lif, stdp, inputs: plain tuples of :class:`Grid`, :class:`LIFConstants`,
            :class:`STDPConstants`, :class:`Inputs`.
        neurons, synapses, archive, transmitter: plain tuples of the state groups of
            :mod:`snakelab.snn.state` (changed in place).
        pending: (D, n_in) int64 input counts of the previous run's last slice (per lag and
            input); they are delivered first, and this run's last slice is left there.
        scratch: (5, capacity + 1) float scratch space of :func:`_deliver`.
        outputs: plain tuple of :class:`Outputs` (filled in place).

    Synapse k = i·n_out + j connects input i to output j. With ``grid.plastic`` False the
    weights stay fixed and no STDP bookkeeping is done. With ``inputs.write`` the synapses are
    first brought to t0_step (a delivery time) and the dopamine n of every synapse onto output
    j is set to ``n_write[j]`` ("write"/"hold" modes).
    """
    grid = Grid(*grid)
    lif = LIFConstants(*lif)
    stdp = STDPConstants(*stdp)
    inputs = Inputs(*inputs)
    neu = NeuronState(*neurons)
    syn = SynapseState(*synapses)
    arc = SpikeArchive(*archive)
    vt = TransmitterState(*transmitter)
    out = Outputs(*outputs)
    D = grid.min_delay
    d = grid.delay
    h = grid.h
    plastic = grid.plastic
    tab = stdp.exp_table
    rates = stdp.exp_rate
    ev_loc = inputs.spike_step
    ev_in = inputs.spike_input
    drive_ex = inputs.drive_ex
    drive_in = inputs.drive_in
    dopa = inputs.dopamine_spikes
    u = neu.u
    Iex = neu.I_ex
    dIex = neu.dI_ex
    Iin = neu.I_in
    dIin = neu.dI_in
    refr = neu.refractory
    ring_ex = neu.ring_ex
    ring_in = neu.ring_in
    w = syn.w
    c = syn.c
    n = syn.n
    kp = syn.K_plus
    t_last = syn.t_last
    didx = syn.n_index
    n_t = syn.n_time
    h_t = arc.t
    h_cnt = arc.reads
    h_len = arc.length
    vt_t = vt.t
    pend = pending
    n_in = pend.shape[1]
    n_out = u.shape[0]
    RB = ring_ex.shape[0]
    vt_len = vt.length[0]
    a_plus = stdp.A_plus
    a_minus = stdp.A_minus
    if inputs.write:
        if plastic:
            _deliver(t0_step, _EVERY, n_out, d, syn, arc, vt, vt_len, stdp, h, scratch)
        for k in range(w.shape[0]):
            n[k] = inputs.n_write[k % n_out]
            n_t[k] = t0_step
            didx[k] = 0
    n_slices = n_steps // D
    n_ev = ev_loc.shape[0]
    ev_ptr = 0
    prev_lo = 0
    prev_hi = 0
    for s in range(n_slices):
        slice_start = t0_step + s * D
        # 1. deliver the spikes emitted in the previous slice, in time order
        n_q = D * n_in if s == 0 else prev_hi - prev_lo
        for q in range(n_q):
            if s == 0:                  # from the previous run: counts in pend
                lag = q // n_in
                i = q - lag * n_in
                mult = pend[lag, i]
                if mult == 0:
                    continue
                pend[lag, i] = 0
                stamp = slice_start - D + lag + 1
            else:
                i = ev_in[prev_lo + q]
                mult = 1
                stamp = t0_step + ev_loc[prev_lo + q] + 1
            arr = (stamp + d) % RB
            for j in range(n_out):
                k = i * n_out + j
                for _rep in range(mult):     # a parrot spike of multiplicity m = m sends
                    if plastic:
                        # NEST's stdp_dopamine_synapse::send for a pre spike stamped `stamp`
                        tl = t_last[k]
                        ck = c[k]
                        wk = w[k]
                        nk = n[k]
                        kpk = kp[k]
                        t_n = n_t[k] if didx[k] == 0 else vt_t[didx[k]]
                        r = h_len[j] - 1
                        while r >= 0 and h_t[j, r] > stamp - d:
                            r -= 1
                        finish = r + 1
                        while r >= 0 and h_t[j, r] > tl - d:
                            h_cnt[j, r] += 1
                            r -= 1
                        t0 = tl
                        # post spikes seen since the last update: pre before post (eq. 5.5)
                        for e in range(r + 1, finish):
                            te = h_t[j, e] + d
                            if vt_len == 1:     # no dopamine spike pending: n only decays
                                wk = _update_weight(wk, ck, nk * _x(tab, E_N, t_n - t0, rates), t0 - te,
                                                    stdp)
                                ck = ck * _x(tab, E_C, t0 - te, rates)
                            else:
                                w[k] = wk
                                c[k] = ck
                                _process_dopa(k, t0, te, syn, vt, vt_len, stdp, h)
                                wk = w[k]
                                ck = c[k]
                            t0 = te
                            if stamp > h_t[j, e]:
                                ck += a_plus * kpk * _x(tab, E_PLUS, tl - t0, rates)
                        if vt_len == 1:
                            wk = _update_weight(wk, ck, nk * _x(tab, E_N, t_n - t0, rates), t0 - stamp,
                                                stdp)
                            ck = ck * _x(tab, E_C, t0 - stamp, rates)
                        else:
                            w[k] = wk
                            c[k] = ck
                            _process_dopa(k, t0, stamp, syn, vt, vt_len, stdp, h)
                            wk = w[k]
                            ck = c[k]
                        # this pre spike after the post spikes (eq. 5.5, Δt < 0)
                        ck -= a_minus * _k_value(j, stamp - d, arc, tab, rates)
                        c[k] = ck
                        w[k] = wk
                        kp[k] = kpk * _x(tab, E_PLUS, tl - stamp, rates) + 1.0
                        t_last[k] = stamp
                    else:
                        wk = w[k]
                    if wk >= 0.0:
                        ring_ex[arr, j] += wk
                    else:
                        ring_in[arr, j] += wk
        # 2. update the neurons step by step (eqs. 5.2–5.3, exact on the grid)
        for lag in range(D):
            step = slice_start + lag
            loc = s * D + lag
            slot = (step + 1) % RB
            for j in range(n_out):
                if refr[j] == 0:
                    u[j] = (lif.P30 * lif.I_e + lif.P31_ex * dIex[j] + lif.P32_ex * Iex[j]
                            + lif.P31_in * dIin[j] + lif.P32_in * Iin[j] + lif.expm1_tau_m * u[j] + u[j])
                else:
                    refr[j] -= 1
                Iex[j] = lif.P21_ex * dIex[j] + lif.P11_ex * Iex[j]
                dIex[j] = dIex[j] * lif.P11_ex + lif.psc_init_ex * (ring_ex[slot, j] + drive_ex[loc, j])
                Iin[j] = lif.P21_in * dIin[j] + lif.P11_in * Iin[j]
                dIin[j] = dIin[j] * lif.P11_in + lif.psc_init_in * (ring_in[slot, j] + drive_in[loc, j])
                ring_ex[slot, j] = 0.0
                ring_in[slot, j] = 0.0
                if u[j] >= lif.theta:
                    refr[j] = lif.ref_steps
                    u[j] = lif.v_reset
                    out.spikes[loc, j] = True
                    out.counts[j] += 1
                    if plastic:
                        _set_spiketime(j, step + 1, n_in, d + D, arc, stdp)
                if out.record_v:
                    out.v[loc, j] = u[j] + lif.E_L
            if dopa[loc] > 0.0:
                vt_t[vt_len] = step + 1
                vt.m[vt_len] = dopa[loc]
                vt_len += 1
        prev_lo = ev_ptr
        while ev_ptr < n_ev and ev_loc[ev_ptr] < (s + 1) * D:
            ev_ptr += 1
        prev_hi = ev_ptr
        # 3. volume-transmitter delivery at the end of the slice (see _deliver)
        t_trig = slice_start + D
        if t_trig % grid.deliver_every == 0:
            if plastic:
                _deliver(t_trig, _SKIP, n_out, d, syn, arc, vt, vt_len, stdp, h, scratch)
            vt_t[0] = t_trig
            vt.m[0] = 0.0
            vt_len = 1
    if n_slices > 0:                    # the last slice's spikes wait for the next run
        base = (n_slices - 1) * D
        for q in range(prev_lo, prev_hi):
            pend[ev_loc[q] - base, ev_in[q]] += 1
    vt.length[0] = vt_len


@_jit
def flush(t_trig, grid, stdp, synapses, archive, transmitter, scratch):
    """Bring every synapse that skipped the delivery at t_trig (steps) up to t_trig, as NEST's
    trigger did; call only at a delivery time with no dopamine spikes pending. Arguments as
    for :func:`run_kernel` (plain tuples)."""
    grid = Grid(*grid)
    syn = SynapseState(*synapses)
    arc = SpikeArchive(*archive)
    vt = TransmitterState(*transmitter)
    _deliver(t_trig, _EVERY, arc.length.shape[0], grid.delay, syn, arc, vt, vt.length[0],
             STDPConstants(*stdp), grid.h, scratch)
