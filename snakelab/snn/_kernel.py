"""Compiled inner loop of the feed-forward R-STDP network (NEST-identical event order).

Internal module. It reproduces, step by step, what NEST 3 does for parrot inputs →
``iaf_psc_alpha`` outputs through ``stdp_dopamine_synapse`` with a ``volume_transmitter``:

- time advances in *slices* of ``D`` grid steps (NEST's ``min_delay``); spikes emitted in one
  slice are delivered to their synapses at the start of the next slice (``send``);
- each synapse updates only at its presynaptic spikes (``send``) and when the volume
  transmitter triggers at the end of every ``deliver_every`` steps (``trigger``), integrating
  c, n and w exactly in between (SPEC §3.2);
- the postsynaptic neuron keeps a spike history with NEST's trace K₋, access counters and
  pruning rule; the delay is purely dendritic (post spikes are seen at t_post + d).

The consequences of this order are NEST's, not textbook STDP: a pre spike is delivered after
the trigger that ends its slice, so the trigger pairs post spikes seen in that slice only with
earlier pre spikes, and the next update re-reads post spikes seen after that pre spike. A
plain all-to-all STDP rule does not give these numbers; NEST does, and the thesis ran NEST.

The compiled functions run without numba's reference counting (``_nrt=False``): they never
allocate, and the counting of the many array arguments of the helpers was what made a first
version slower than NEST. Only the small leaf helpers are inlined at numba level; inlining
the big ones as well doubles the speed but takes minutes to compile.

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


@_inline
def _x(tab, row, k, rates):
    """Table value of row ``row`` at step difference k. Beyond the table the exponential is
    assembled from table entries in a loop (a direct exp() here would be evaluated
    speculatively on every lookup by the compiler and make the table pointless)."""
    kk = tab.shape[1] // 2
    if k >= -kk and k <= kk:
        return tab[row, k + kk]
    one = 1.0 if row >= EM_S else 0.0      # expm1 rows store exp − 1
    step = (tab[row, 2 * kk] if k > 0 else tab[row, 0]) + one
    v = 1.0
    kr = k
    while kr > kk or kr < -kk:
        v *= step
        kr = kr - kk if kr > 0 else kr + kk
    return v * (tab[row, kr + kk] + one) - one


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
def _history_range(j, t1, t2, h_t, h_cnt, h_len):
    """NEST's get_history: entries with t1 < t ≤ t2; increments their access counters."""
    r = h_len[j] - 1
    while r >= 0 and h_t[j, r] > t2:
        r -= 1
    finish = r + 1
    while r >= 0 and h_t[j, r] > t1:
        h_cnt[j, r] += 1
        r -= 1
    return r + 1, finish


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
def _facilitate_posts(k, j, t_spike, t_end, is_send, d, w, c, n, kp, t_last, didx, n_t, h_t, h_cnt, h_len,
                      vt_t, vt_m, vt_len, tab, rates, sp, h):
    start, finish = _history_range(j, t_last[k] - d, t_end - d, h_t, h_cnt, h_len)
    t0 = t_last[k]
    for e in range(start, finish):
        te = h_t[j, e] + d
        _process_dopa(k, t0, te, w, c, n, didx, n_t, vt_t, vt_m, vt_len, tab, rates, sp, h)
        t0 = te
        if (not is_send) or t_spike > h_t[j, e]:
            c[k] += sp[A_PLUS] * kp[k] * _x(tab, E_PLUS, t_last[k] - t0, rates)
    return t0


@_jit
def _send(k, j, t_spike, d, w, c, n, kp, t_last, didx, n_t, h_t, h_K, h_cnt, h_len, vt_t, vt_m, vt_len,
          tab, rates, sp, h):
    """NEST's stdp_dopamine_synapse::send for a pre spike stamped t_spike (steps)."""
    t0 = _facilitate_posts(k, j, t_spike, t_spike, True, d, w, c, n, kp, t_last, didx, n_t, h_t, h_cnt,
                           h_len, vt_t, vt_m, vt_len, tab, rates, sp, h)
    _process_dopa(k, t0, t_spike, w, c, n, didx, n_t, vt_t, vt_m, vt_len, tab, rates, sp, h)
    c[k] -= sp[A_MINUS] * _k_value(j, t_spike - d, h_t, h_K, h_len, tab, rates)
    kp[k] = kp[k] * _x(tab, E_PLUS, t_last[k] - t_spike, rates) + 1.0
    t_last[k] = t_spike
    return w[k]


@_jit
def _trigger(k, j, t_trig, d, w, c, n, kp, t_last, didx, n_t, h_t, h_cnt, h_len, vt_t, vt_m, vt_len,
             tab, rates, sp, h):
    """NEST's trigger_update_weight at a volume-transmitter delivery t_trig (steps)."""
    t0 = _facilitate_posts(k, j, t_trig, t_trig, False, d, w, c, n, kp, t_last, didx, n_t, h_t, h_cnt,
                           h_len, vt_t, vt_m, vt_len, tab, rates, sp, h)
    _process_dopa(k, t0, t_trig, w, c, n, didx, n_t, vt_t, vt_m, vt_len, tab, rates, sp, h)
    t_n = n_t[k] if didx[k] == 0 else vt_t[didx[k]]
    n[k] = n[k] * _x(tab, E_N, t_n - t_trig, rates)
    kp[k] = kp[k] * _x(tab, E_PLUS, t_last[k] - t_trig, rates)
    t_last[k] = t_trig
    n_t[k] = t_trig
    didx[k] = 0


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
def run_kernel(n_steps, t0_step, D, d, deliver_every, plastic, h,
               P, ref_steps, sp, tab, rates,
               in_counts, drive_ex, drive_in, dopa,
               u, Iex, dIex, Iin, dIin, refr, ring_ex, ring_in,
               w, c, n, kp, t_last, didx, n_t,
               h_t, h_K, h_cnt, h_len, kminus, last_spike,
               vt_t, vt_m, vt_len_arr, pend,
               out_spikes, v_rec, record_v, E_L):
    """Advance the network by ``n_steps`` grid steps (a multiple of ``D``); see module doc.

    Synapse k = i·n_out + j connects input i to output j. With ``plastic`` False the weights
    ``w`` stay fixed and no STDP bookkeeping is done. Times are in grid steps.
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
    n_slices = n_steps // D
    for s in range(n_slices):
        slice_start = t0_step + s * D
        # 1. deliver the spikes emitted in the previous slice, in time order
        for lag in range(D):
            stamp = slice_start - D + lag + 1
            arr = (stamp + d) % RB
            for i in range(n_in):
                m = pend[lag, i]
                if m == 0:
                    continue
                for j in range(n_out):
                    k = i * n_out + j
                    for _rep in range(m):     # a parrot spike of multiplicity m = m sends
                        if plastic:
                            wk = _send(k, j, stamp, d, w, c, n, kp, t_last, didx, n_t, h_t, h_K, h_cnt, h_len,
                                       vt_t, vt_m, vt_len, tab, rates, sp, h)
                        else:
                            wk = w[k]
                        if wk >= 0.0:
                            ring_ex[arr, j] += wk
                        else:
                            ring_in[arr, j] += wk
                pend[lag, i] = 0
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
                    if plastic:
                        _set_spiketime(j, step + 1, n_in, d, h_t, h_K, h_cnt, h_len, kminus, last_spike,
                                       tab, rates)
                if record_v:
                    v_rec[loc, j] = u[j] + E_L
            for i in range(n_in):
                pend[lag, i] = in_counts[loc, i]
            if dopa[loc] > 0.0:
                vt_t[vt_len] = step + 1
                vt_m[vt_len] = dopa[loc]
                vt_len += 1
        # 3. volume-transmitter delivery at the end of the slice. A synapse whose update would
        # only propagate it exactly (no post spike in its history range, no dopamine spike
        # since the last delivery, b = 0) is left where it is: the next update integrates over
        # the longer interval, which is the same up to rounding (with b = 0 the weight is
        # monotone between events, so clipping later changes nothing). flush() catches up
        # before the state is read or the reward is written.
        t_trig = slice_start + D
        if t_trig % deliver_every == 0:
            if plastic:
                for j in range(n_out):
                    # latest post spike of j that this delivery can read (t ≤ t_trig − d)
                    r = h_len[j] - 1
                    while r >= 0 and h_t[j, r] > t_trig - d:
                        r -= 1
                    latest = h_t[j, r] if r >= 0 else -(1 << 40)
                    for i in range(n_in):
                        k = i * n_out + j
                        if vt_len == 1 and latest <= t_last[k] - d and sp[B] == 0.0:
                            continue
                        _trigger(k, j, t_trig, d, w, c, n, kp, t_last, didx, n_t, h_t, h_cnt, h_len,
                                 vt_t, vt_m, vt_len, tab, rates, sp, h)
            vt_t[0] = t_trig
            vt_m[0] = 0.0
            vt_len = 1
    vt_len_arr[0] = vt_len


@_jit
def flush(t_trig, n_out, d, w, c, n, kp, t_last, didx, n_t, h_t, h_cnt, h_len, vt_t, vt_m, vt_len,
          tab, rates, sp, h):
    """Bring every synapse that skipped the delivery at t_trig (steps) up to t_trig, as NEST's
    trigger did; call only at a delivery time with no dopamine spikes pending."""
    for k in range(w.shape[0]):
        if t_last[k] < t_trig:
            _trigger(k, k % n_out, t_trig, d, w, c, n, kp, t_last, didx, n_t, h_t, h_cnt, h_len,
                     vt_t, vt_m, vt_len, tab, rates, sp, h)
