"""STDP window and closed forms of the R-STDP rule (thesis eqs. 5.4–5.8).

Units: ms. Sign convention: Δt = t_post − t_pre, with the post spike taken where the synapse
sees it (NEST: t_post + d, the delay being dendritic). Pre before post (Δt > 0) raises the
eligibility c by A₊e^{−Δt/τ₊}; post before pre (Δt < 0) lowers it by A₋e^{Δt/τ₋}; Δt = 0
changes nothing (NEST skips coincident pairs; eq. 5.5 as printed would count them as
potentiation).

- :func:`stdp_window` — W(Δt), eqs. 5.4–5.5;
- :func:`eligibility_trace` — c(t) for given spike trains, eqs. 5.6–5.7 in closed form;
- :func:`weight_change_write`, :func:`weight_change_hold` — Δw of eq. 5.8 over a control
  step without spikes, for the two ways of writing the reward.
"""

from __future__ import annotations

import numpy as np

from snakelab import _validate as check
from snakelab.snn.params import LIFParams, RSTDPParams


def stdp_window(dt_ms, stdp: RSTDPParams = RSTDPParams(), lif: LIFParams = LIFParams()) -> np.ndarray:
    """W(Δt) of one pre/post pair, Δt = t_post − t_pre in ms (array in, array out)."""
    d = check.array("dt_ms", dt_ms)
    check.instance("stdp", stdp, RSTDPParams)
    check.instance("lif", lif, LIFParams)
    return np.where(d > 0, stdp.A_plus * np.exp(-np.abs(d) / stdp.tau_plus),
                    np.where(d < 0, -stdp.A_minus * np.exp(-np.abs(d) / lif.tau_minus), 0.0))


def weight_change_write(c0, n0, duration_ms, stdp: RSTDPParams = RSTDPParams()):
    """Δw over ``duration_ms`` without spikes when n starts at n0 and decays ("write" mode).

    ẇ = c(n − b), c = c₀e^{−t/τ_c}, n = n₀e^{−t/τ_n}: Δw = c₀n₀τ_s(1 − e^{−T/τ_s}) −
    b c₀ τ_c (1 − e^{−T/τ_c}), with the time constant τ_s of the product c·n,
    1/τ_s = 1/τ_c + 1/τ_n (ms; no clipping). (The docstring wrote τ_s for the rate 1/τ_s; the
    formula is the same.)
    """
    T = check.real("duration_ms", duration_ms, 0.0, unit="ms")
    check.instance("stdp", stdp, RSTDPParams)
    ts = 1.0 / stdp.tau_c + 1.0 / stdp.tau_n
    c0, n0 = check.array("c0", c0), check.array("n0", n0)
    return c0 * n0 * -np.expm1(-ts * T) / ts - stdp.b * c0 * stdp.tau_c * -np.expm1(-T / stdp.tau_c)


def weight_change_hold(c0, n0, duration_ms, stdp: RSTDPParams = RSTDPParams()):
    """Δw over ``duration_ms`` without spikes when n is held at n0 ("hold" mode):
    Δw = c₀(n₀ − b)τ_c(1 − e^{−T/τ_c}) (no clipping)."""
    T = check.real("duration_ms", duration_ms, 0.0, unit="ms")
    check.instance("stdp", stdp, RSTDPParams)
    c0, n0 = check.array("c0", c0), check.array("n0", n0)
    return c0 * (n0 - stdp.b) * stdp.tau_c * -np.expm1(-T / stdp.tau_c)


def eligibility_trace(pre_times, post_times, t, stdp: RSTDPParams | None = None,
                      lif: LIFParams | None = None) -> np.ndarray:
    """Closed form of the eligibility c(t) under all-to-all pairing (eqs. 5.6–5.7).

    c(t) = Σ_{pre i, post j} W(p_j − q_i)·e^{−(t − max(p_j, q_i))/τ_c} over the pairs whose later
    spike is at or before t: eq. 5.7 (C₁ = 1) solved for the pairs of eq. 5.6. ``post_times``
    must be the times *as the synapse sees them* (the output spike times plus the dendritic
    delay, as in NEST); coincident pairs count 0.
    (An :class:`~snakelab.snn.RSTDPNetwork` read at time t has not yet processed the pre spikes
    of the last delay before t: a pre spike reaches the synapse one delay after it is emitted.
    It also counts a pair twice when the pre spike comes less than one delay after the post
    spike at the soma, 0 < Δt < d, because a volume-transmitter delivery in between makes NEST
    revisit that post spike; this function gives the rule without that artefact.)

    Args:
        pre_times, post_times: spike times, ms (1-D).
        t: times at which to evaluate c, ms (1-D).
        stdp: window amplitudes, τ₊ and τ_c (``None`` = the thesis's values).
        lif: τ₋ (``tau_minus``; ``None`` = 20 ms).

    Returns:
        c at ``t``, same shape as ``t``.
    """
    stdp = stdp or RSTDPParams()
    q = check.array("pre_times", pre_times, (None,))[:, None]
    p = check.array("post_times", post_times, (None,))[None, :]
    tt = check.array("t", t, (None,))
    w = stdp_window(p - q, stdp, lif or LIFParams())              # (pre, post)
    later = np.maximum(p, q)
    age = tt[:, None, None] - later[None]
    return np.sum(np.where(age >= 0, w[None] * np.exp(-np.maximum(age, 0.0) / stdp.tau_c), 0.0),
                  axis=(1, 2))
