"""STDP window and closed forms of the R-STDP rule (thesis eqs. 5.4–5.8).

Units: ms. Sign convention: Δt = t_post − t_pre, with the post spike taken where the synapse
sees it (NEST: t_post + d, the delay being dendritic). Pre before post (Δt > 0) raises the
eligibility c by A₊e^{−Δt/τ₊}; post before pre (Δt < 0) lowers it by A₋e^{Δt/τ₋}; Δt = 0
changes nothing (NEST skips coincident pairs).
"""

from __future__ import annotations

import numpy as np

from snakelab import _validate as check
from snakelab.snn.params import LIFParams, RSTDPParams


def stdp_window(dt_ms, stdp: RSTDPParams = RSTDPParams(), lif: LIFParams = LIFParams()) -> np.ndarray:
    """W(Δt) of one pre/post pair, Δt = t_post − t_pre in ms (array in, array out)."""
    d = check.array("dt_ms", dt_ms)
    return np.where(d > 0, stdp.A_plus * np.exp(-np.abs(d) / stdp.tau_plus),
                    np.where(d < 0, -stdp.A_minus * np.exp(-np.abs(d) / lif.tau_minus), 0.0))


def weight_change_write(c0, n0, duration_ms, stdp: RSTDPParams = RSTDPParams()):
    """Δw over ``duration_ms`` without spikes when n starts at n0 and decays ("write" mode).

    ẇ = c(n − b), c = c₀e^{−t/τ_c}, n = n₀e^{−t/τ_n}: Δw = c₀n₀(1 − e^{−τ_s T})/τ_s −
    b c₀ τ_c (1 − e^{−T/τ_c}), τ_s = 1/τ_c + 1/τ_n (no clipping).
    """
    T = check.real("duration_ms", duration_ms, 0.0, unit="ms")
    ts = 1.0 / stdp.tau_c + 1.0 / stdp.tau_n
    c0, n0 = np.asarray(c0, float), np.asarray(n0, float)
    return c0 * n0 * -np.expm1(-ts * T) / ts - stdp.b * c0 * stdp.tau_c * -np.expm1(-T / stdp.tau_c)


def weight_change_hold(c0, n0, duration_ms, stdp: RSTDPParams = RSTDPParams()):
    """Δw over ``duration_ms`` without spikes when n is held at n0 ("hold" mode):
    Δw = c₀(n₀ − b)τ_c(1 − e^{−T/τ_c}) (no clipping)."""
    T = check.real("duration_ms", duration_ms, 0.0, unit="ms")
    c0, n0 = np.asarray(c0, float), np.asarray(n0, float)
    return c0 * (n0 - stdp.b) * stdp.tau_c * -np.expm1(-T / stdp.tau_c)
