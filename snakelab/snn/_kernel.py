"""Compiled inner loop of the feed-forward R-STDP network (NEST-identical event order).

Internal module. It reproduces, step by step, what NEST 3 does for parrot inputs →
``iaf_psc_alpha`` outputs through ``stdp_dopamine_synapse`` with a ``volume_transmitter``:

- time advances in *slices* of ``D`` grid steps (NEST's ``min_delay``); spikes emitted in one
  slice are delivered to their synapses at the start of the next slice (``send``);
- each synapse updates only at its presynaptic spikes (``send``) and when the volume
  transmitter triggers at the end of every ``deliver_every`` steps (``trigger_update_weight``), integrating
  c, n and w exactly in between (SPEC §3.2);
- the postsynaptic neuron keeps a spike history with NEST's trace K₋, access counters and
  pruning rule; the delay is purely dendritic (post spikes are seen at t_post + d).

The consequences of this order are NEST's, not textbook STDP: a pre spike is delivered after
the trigger that ends its slice, so the trigger pairs post spikes seen in that slice only with
earlier pre spikes, and the next update re-reads post spikes seen after that pre spike. A
plain all-to-all STDP rule does not give these numbers; NEST does, and the thesis ran NEST.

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
"""

from __future__ import annotations

import math

import numpy as np

try:  # pragma: no cover - exercised by whichever environment runs the tests
    import numba

    def _jit(fn):
        return numba.njit(cache=True, error_model="numpy", _nrt=False)(fn)

    def _inline(fn):
        return numba.njit(cache=True, inline="always", error_model="numpy", _nrt=False)(fn)

    ENGINE = "numba"
except ImportError:  # pragma: no cover
    def _jit(fn):
        return fn

    _inline = _jit

    ENGINE = "python"


# rows of the exponential tables
E_C, E_N, E_PLUS, E_MINUS, EM_S, EM_C = range(6)
# indices into the STDP constant vector
A_PLUS, A_MINUS, B, W_MIN, W_MAX, TAU_C, ONE_OVER_TAUS = range(7)


def exp_tables(h: float, tau_c: float, inv_tau_n: float, tau_plus: float, tau_minus: float,
               k_max: int) -> tuple[np.ndarray, np.ndarray]:
    """Tables of exp(k·h/τ) (τ_c, τ_n, τ₊, τ₋) and expm1(k·h·τ_s), expm1(k·h/τ_c), |k| ≤ k_max.

    ``inv_tau_n`` = 0 gives a dopamine trace that does not decay ("hold" mode). Returns the
    (6, 2·k_max + 1) table and the six rates per step used beyond the table.
    """
    rates = np.array([h / tau_c, h * inv_tau_n, h / tau_plus, h / tau_minus,
                      h * (1.0 / tau_c + inv_tau_n), h / tau_c])
    k = np.arange(-k_max, k_max + 1, dtype=float)
    tab = np.empty((6, k.size))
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


@_inline
def _x(tab, row, k, rates):
    """Table value of row ``row`` at step difference k (see :func:`_x_far` beyond it)."""
    kk = tab.shape[1] // 2
    if k >= -kk and k <= kk:
        return tab[row, k + kk]
    return _x_far(row, k, rates)


@_inline
def _update_weight(w, c0, n0, k, tab, rates, sp):
    """NEST's update_weight_: exact ẇ = c(n − b) over minus_dt = k steps (k ≤ 0), then clip."""
    w = w - c0 * (n0 * sp[ONE_OVER_TAUS] * _x(tab, EM_S, k, rates)
                  - sp[B] * sp[TAU_C] * _x(tab, EM_C, k, rates))
    if w < sp[W_MIN]:
        w = sp[W_MIN]
    if w > sp[W_MAX]:
        w = sp[W_MAX]
    return w


@_jit
def _process_dopa(k, t0, t1, w, c, n, didx, n_t, vt_t, vt_m, vt_len, tab, rates, sp, h):
    """Propagate synapse k from t0 to t1 (steps), folding in dopamine spikes in (t0, t1].

    n[k] is the dopamine at time vt_t[didx[k]] (NEST's convention); for didx = 0 that time is
    kept per synapse in n_t[k], because a synapse may skip a delivery (see run_kernel).
    """
    idx = didx[k]
    t_n = n_t[k] if idx == 0 else vt_t[idx]
    if vt_len > idx + 1 and t1 >= vt_t[idx + 1]:
        n0 = n[k] * _x(tab, E_N, t_n - t0, rates)
        w[k] = _update_weight(w[k], c[k], n0, t0 - vt_t[idx + 1], tab, rates, sp)
        n[k] = n[k] * _x(tab, E_N, t_n - vt_t[idx + 1], rates) + vt_m[idx + 1] * rates[E_N] / h
        idx += 1
        while vt_len > idx + 1 and t1 >= vt_t[idx + 1]:
            cd = c[k] * _x(tab, E_C, t0 - vt_t[idx], rates)
            w[k] = _update_weight(w[k], cd, n[k], vt_t[idx] - vt_t[idx + 1], tab, rates, sp)
            n[k] = n[k] * _x(tab, E_N, vt_t[idx] - vt_t[idx + 1], rates) + vt_m[idx + 1] * rates[E_N] / h
            idx += 1
        cd = c[k] * _x(tab, E_C, t0 - vt_t[idx], rates)
        w[k] = _update_weight(w[k], cd, n[k], vt_t[idx] - t1, tab, rates, sp)
    else:
        n0 = n[k] * _x(tab, E_N, t_n - t0, rates)
        w[k] = _update_weight(w[k], c[k], n0, t0 - t1, tab, rates, sp)
    didx[k] = idx
    c[k] = c[k] * _x(tab, E_C, t0 - t1, rates)


@_inline
def _k_value(j, t, h_t, h_K, h_len, tab, rates):
    """NEST's get_K_value: post trace K₋ at t from the latest spike strictly before t."""
    r = h_len[j] - 1
    while r >= 0:
        if t > h_t[j, r]:
            return h_K[j, r] * _x(tab, E_MINUS, h_t[j, r] - t, rates)
        r -= 1
    return 0.0


@_jit
def _set_spiketime(j, t_sp, n_incoming, d, h_t, h_K, h_cnt, h_len, kminus, last_spike, tab, rates):
    """NEST's ArchivingNode::set_spiketime: prune read entries, append (t, K₋)."""
    while h_len[j] > 1:
        if h_cnt[j, 0] >= n_incoming and t_sp - h_t[j, 1] > d:
            for r in range(h_len[j] - 1):
                h_t[j, r] = h_t[j, r + 1]
                h_K[j, r] = h_K[j, r + 1]
                h_cnt[j, r] = h_cnt[j, r + 1]
            h_len[j] -= 1
        else:
            break
    if h_len[j] >= h_t.shape[1]:
        # capacity reached (cannot happen while every synapse is updated every slice)
        for r in range(h_len[j] - 1):
            h_t[j, r] = h_t[j, r + 1]
            h_K[j, r] = h_K[j, r + 1]
            h_cnt[j, r] = h_cnt[j, r + 1]
        h_len[j] -= 1
    kminus[j] = kminus[j] * _x(tab, E_MINUS, last_spike[j] - t_sp, rates) + 1.0
    last_spike[j] = t_sp
    r = h_len[j]
    h_t[j, r] = t_sp
    h_K[j, r] = kminus[j]
    h_cnt[j, r] = 0
    h_len[j] += 1


@_jit
def _deliver(t_trig, skip, n_out, d, w, c, n, kp, t_last, didx, n_t, h_t, h_cnt, h_len, vt_t, vt_m, vt_len,
             tab, rates, sp, h, scr):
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
    n_in = w.shape[0] // n_out
    a_plus = sp[A_PLUS]
    b = sp[B]
    ots = sp[ONE_OVER_TAUS]
    tc = sp[TAU_C]
    w_lo = sp[W_MIN]
    w_hi = sp[W_MAX]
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
                    _process_dopa(k, t0, te, w, c, n, didx, n_t, vt_t, vt_m, vt_len, tab, rates, sp, h)
                    t0 = te
                    c[k] += a_plus * kp[k] * _x(tab, E_PLUS, tl - t0, rates)
                _process_dopa(k, t0, t_trig, w, c, n, didx, n_t, vt_t, vt_m, vt_len, tab, rates, sp, h)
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
                wk = wk - ck * (n0 * ots * scr[1, e] - b * tc * scr[2, e])
                if wk < w_lo:
                    wk = w_lo
                if wk > w_hi:
                    wk = w_hi
                ck = ck * scr[3, e]
                if e < m:
                    ck += a_plus * kpk * scr[4, e]
            w[k] = wk
            c[k] = ck
            n[k] = nk * f_n
            kp[k] = kpk * f_kp
            t_last[k] = t_trig
            n_t[k] = t_trig
            didx[k] = 0


@_jit
def run_kernel(n_steps, t0_step, D, d, deliver_every, plastic, h,
               P, ref_steps, sp, tab, rates,
               ev_loc, ev_in, drive_ex, drive_in, dopa, do_write, n_write,
               u, Iex, dIex, Iin, dIin, refr, ring_ex, ring_in,
               w, c, n, kp, t_last, didx, n_t,
               h_t, h_K, h_cnt, h_len, kminus, last_spike,
               vt_t, vt_m, vt_len_arr, pend, scr,
               out_spikes, out_count, v_rec, record_v, E_L):
    """Advance the network by ``n_steps`` grid steps (a multiple of ``D``); see module doc.

    Synapse k = i·n_out + j connects input i to output j. With ``plastic`` False the weights
    ``w`` stay fixed and no STDP bookkeeping is done. Times are in grid steps.

    The input spikes of this run are events: ``ev_loc`` (step within the run, sorted) and
    ``ev_in`` (input), a parrot spike of multiplicity m being m equal events. Those of the
    last slice of the previous run wait in ``pend`` (counts per lag and input); the last
    slice's events of this run are left there. With ``do_write`` the synapses are first
    brought to t0_step (a delivery time) and the dopamine n of every synapse onto output j is
    set to ``n_write[j]`` ("write"/"hold" modes). ``out_count`` (per output) is incremented
    by the output spikes.
    """
    n_in = pend.shape[1]
    n_out = u.shape[0]
    RB = ring_ex.shape[0]
    vt_len = vt_len_arr[0]
    P11_ex = P[0]
    P21_ex = P[1]
    P11_in = P[2]
    P21_in = P[3]
    P30 = P[4]
    P31_ex = P[5]
    P32_ex = P[6]
    P31_in = P[7]
    P32_in = P[8]
    em1 = P[9]
    init_ex = P[10]
    init_in = P[11]
    theta = P[12]
    v_reset = P[13]
    I_e = P[14]
    a_plus = sp[A_PLUS]
    a_minus = sp[A_MINUS]
    if do_write:
        if plastic:
            _deliver(t0_step, False, n_out, d, w, c, n, kp, t_last, didx, n_t, h_t, h_cnt, h_len,
                     vt_t, vt_m, vt_len, tab, rates, sp, h, scr)
        for k in range(w.shape[0]):
            n[k] = n_write[k % n_out]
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
                        for e in range(r + 1, finish):
                            te = h_t[j, e] + d
                            if vt_len == 1:     # no dopamine spike pending: n only decays
                                wk = _update_weight(wk, ck, nk * _x(tab, E_N, t_n - t0, rates), t0 - te,
                                                    tab, rates, sp)
                                ck = ck * _x(tab, E_C, t0 - te, rates)
                            else:
                                w[k] = wk
                                c[k] = ck
                                _process_dopa(k, t0, te, w, c, n, didx, n_t, vt_t, vt_m, vt_len, tab, rates,
                                              sp, h)
                                wk = w[k]
                                ck = c[k]
                            t0 = te
                            if stamp > h_t[j, e]:
                                ck += a_plus * kpk * _x(tab, E_PLUS, tl - t0, rates)
                        if vt_len == 1:
                            wk = _update_weight(wk, ck, nk * _x(tab, E_N, t_n - t0, rates), t0 - stamp,
                                                tab, rates, sp)
                            ck = ck * _x(tab, E_C, t0 - stamp, rates)
                        else:
                            w[k] = wk
                            c[k] = ck
                            _process_dopa(k, t0, stamp, w, c, n, didx, n_t, vt_t, vt_m, vt_len, tab, rates,
                                          sp, h)
                            wk = w[k]
                            ck = c[k]
                        ck -= a_minus * _k_value(j, stamp - d, h_t, h_K, h_len, tab, rates)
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
        # 2. update the neurons step by step
        for lag in range(D):
            step = slice_start + lag
            loc = s * D + lag
            slot = (step + 1) % RB
            for j in range(n_out):
                if refr[j] == 0:
                    u[j] = (P30 * I_e + P31_ex * dIex[j] + P32_ex * Iex[j] + P31_in * dIin[j]
                            + P32_in * Iin[j] + em1 * u[j] + u[j])
                else:
                    refr[j] -= 1
                Iex[j] = P21_ex * dIex[j] + P11_ex * Iex[j]
                dIex[j] = dIex[j] * P11_ex + init_ex * (ring_ex[slot, j] + drive_ex[loc, j])
                Iin[j] = P21_in * dIin[j] + P11_in * Iin[j]
                dIin[j] = dIin[j] * P11_in + init_in * (ring_in[slot, j] + drive_in[loc, j])
                ring_ex[slot, j] = 0.0
                ring_in[slot, j] = 0.0
                if u[j] >= theta:
                    refr[j] = ref_steps
                    u[j] = v_reset
                    out_spikes[loc, j] = True
                    out_count[j] += 1
                    if plastic:
                        _set_spiketime(j, step + 1, n_in, d, h_t, h_K, h_cnt, h_len, kminus, last_spike,
                                       tab, rates)
                if record_v:
                    v_rec[loc, j] = u[j] + E_L
            if dopa[loc] > 0.0:
                vt_t[vt_len] = step + 1
                vt_m[vt_len] = dopa[loc]
                vt_len += 1
        prev_lo = ev_ptr
        while ev_ptr < n_ev and ev_loc[ev_ptr] < (s + 1) * D:
            ev_ptr += 1
        prev_hi = ev_ptr
        # 3. volume-transmitter delivery at the end of the slice (see _deliver)
        t_trig = slice_start + D
        if t_trig % deliver_every == 0:
            if plastic:
                _deliver(t_trig, True, n_out, d, w, c, n, kp, t_last, didx, n_t, h_t, h_cnt, h_len,
                         vt_t, vt_m, vt_len, tab, rates, sp, h, scr)
            vt_t[0] = t_trig
            vt_m[0] = 0.0
            vt_len = 1
    if n_slices > 0:                    # the last slice's spikes wait for the next run
        base = (n_slices - 1) * D
        for q in range(prev_lo, prev_hi):
            pend[ev_loc[q] - base, ev_in[q]] += 1
    vt_len_arr[0] = vt_len


@_jit
def flush(t_trig, n_out, d, w, c, n, kp, t_last, didx, n_t, h_t, h_cnt, h_len, vt_t, vt_m, vt_len,
          tab, rates, sp, h, scr):
    """Bring every synapse that skipped the delivery at t_trig (steps) up to t_trig, as NEST's
    trigger did; call only at a delivery time with no dopamine spikes pending."""
    _deliver(t_trig, False, n_out, d, w, c, n, kp, t_last, didx, n_t, h_t, h_cnt, h_len, vt_t, vt_m,
             vt_len, tab, rates, sp, h, scr)
