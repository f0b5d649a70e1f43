"""Parameter sets of the spiking layer (thesis ch. 5, Tables A.2–A.5, Fig. 5.1).

Units inside :mod:`snakelab.snn` are NEST's: ms, mV, pA, pF, Hz. Every class is a frozen
dataclass that checks itself on construction.

- :class:`LIFParams` — the leaky integrate-and-fire neuron with alpha-shaped PSCs (NEST
  ``iaf_psc_alpha``), defaults = Table A.2.
- :class:`RSTDPParams` — the dopamine-modulated STDP synapse (NEST ``stdp_dopamine_synapse``),
  defaults = the thesis's values (τ₊ = τ₋ = 20 ms from Fig. 5.1; A₊ = A₋ = 1, τ_c = 1000 ms,
  τ_n = 200 ms from Tables A.3–A.5; b = 0, eq. 5.8 having no baseline) and the
  target-tracking bounds of Table A.3 (weights in [−2500, 2500], λ = 0.0015). Obstacle
  avoidance (Table A.4) uses [0, 3000] and λ = 0.0015, wall following (Table A.5)
  [−1000, 10000] and λ = 0.00025.
  NEST's own defaults differ (A₋ = 1.5, W_max = 200, W_min = 0); the NEST backend always sets
  these values explicitly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from snakelab import _validate as check


@dataclass(frozen=True)
class LIFParams:
    """LIF neuron with alpha-shaped PSCs, C du/dt = −(u − E_L)·C/τ_m + I_syn + I_e (eq. 5.3).

    Defaults: Table A.2 (E_L, C_m, τ_m, τ_syn,ex, τ_syn,in, t_ref, V_reset, V_th, I_e); τ₋ =
    20 ms from Fig. 5.1. The PSC of one input spike is the alpha function of eq. 5.2,
    w·(e/τ_syn)·t·e^{−t/τ_syn} (:func:`~snakelab.snn.lif.alpha_psc`).

    Attributes:
        E_L: resting potential, mV.
        C_m: membrane capacitance, pF (> 0).
        tau_m: membrane time constant, ms (> 0).
        tau_syn_ex: time constant of excitatory PSCs, ms (> 0); a PSC of weight w peaks at w pA
            at t = tau_syn_ex.
        tau_syn_in: time constant of inhibitory PSCs (negative weights), ms (> 0).
        t_ref: absolute refractory period, ms (≥ 0); the membrane is clamped to V_reset.
        V_reset: reset potential, mV (< V_th).
        V_th: spike threshold, mV.
        I_e: constant external current, pA.
        tau_minus: time constant of the postsynaptic STDP trace K₋ kept by the neuron
            (NEST stores it in the neuron, not in the synapse), ms (> 0).
    """

    E_L: float = -70.0
    C_m: float = 250.0
    tau_m: float = 10.0
    tau_syn_ex: float = 2.0
    tau_syn_in: float = 2.0
    t_ref: float = 2.0
    V_reset: float = -70.0
    V_th: float = -55.0
    I_e: float = 0.0
    tau_minus: float = 20.0

    def __post_init__(self) -> None:
        check.real("E_L", self.E_L, -200.0, 100.0, unit="mV")
        check.real("C_m", self.C_m, 0.0, lo_open=True, unit="pF")
        check.real("tau_m", self.tau_m, 0.0, lo_open=True, unit="ms")
        check.real("tau_syn_ex", self.tau_syn_ex, 0.0, lo_open=True, unit="ms")
        check.real("tau_syn_in", self.tau_syn_in, 0.0, lo_open=True, unit="ms")
        check.real("t_ref", self.t_ref, 0.0, unit="ms")
        th = check.real("V_th", self.V_th, -200.0, 100.0, unit="mV")
        check.real("V_reset", self.V_reset, -200.0, th, hi_open=True, unit="mV")
        check.real("I_e", self.I_e, unit="pA")
        check.real("tau_minus", self.tau_minus, 0.0, lo_open=True, unit="ms")

    def nest_dict(self) -> dict:
        """The parameters under NEST's ``iaf_psc_alpha`` names (V_m starts at E_L)."""
        return {"E_L": self.E_L, "C_m": self.C_m, "tau_m": self.tau_m,
                "tau_syn_ex": self.tau_syn_ex, "tau_syn_in": self.tau_syn_in,
                "t_ref": self.t_ref, "V_reset": self.V_reset, "V_th": self.V_th,
                "I_e": self.I_e, "tau_minus": self.tau_minus, "V_m": self.E_L}


#: ms, the shortest STDP time constant (τ₊, τ_c, τ_n): the network's 0.1 ms grid step
MIN_TAU = 0.1


@dataclass(frozen=True)
class RSTDPParams:
    """Dopamine-modulated STDP, NEST ``stdp_dopamine_synapse`` (eqs. 5.4–5.8, Tables A.3–A.5).

    The STDP window (eqs. 5.4–5.5) is W(Δt) = A₊e^{−Δt/τ₊} for Δt = t_post − t_pre > 0 and
    −A₋e^{Δt/τ₋} for Δt < 0 (τ₋ lives in :class:`LIFParams` as ``tau_minus``, as in NEST).
    The eligibility c decays with τ_c and jumps by W at each pairing (eq. 5.7 with C₁ = 1;
    all-to-all as in eq. 5.6, through NEST's traces), the dopamine n decays with τ_n, and
    ẇ = c·(n − b) (eq. 5.8, the reward r being n − b), clipped to [W_min, W_max].

    Attributes:
        A_plus: amplitude of pre-before-post pairings (≥ 0).
        A_minus: amplitude of post-before-pre pairings (≥ 0); the thesis uses 1 (NEST: 1.5).
        tau_plus: time constant of the presynaptic trace K₊, ms (≥ :data:`MIN_TAU`).
        tau_c: eligibility time constant, ms (≥ :data:`MIN_TAU`).
        tau_n: dopamine time constant, ms (≥ :data:`MIN_TAU`).
        b: dopamine baseline (the thesis: 0).
        W_min: lower weight bound, pA.
        W_max: upper weight bound, pA (≥ W_min).
        reward_factor: λ, n = λ·reward when the reward is written every control step.
    """

    A_plus: float = 1.0
    A_minus: float = 1.0
    tau_plus: float = 20.0
    tau_c: float = 1000.0
    tau_n: float = 200.0
    b: float = 0.0
    W_min: float = -2500.0
    W_max: float = 2500.0
    reward_factor: float = 0.0015

    def __post_init__(self) -> None:
        check.real("A_plus", self.A_plus, 0.0)
        check.real("A_minus", self.A_minus, 0.0)
        # a trace faster than the 0.1 ms grid step is none on it: at 1e-3 ms the exponential
        # tables overflowed and the weights became NaN
        for name in ("tau_plus", "tau_c", "tau_n"):
            check.real(name, getattr(self, name), MIN_TAU, unit="ms")
        check.real("b", self.b)
        lo = check.real("W_min", self.W_min, unit="pA")
        check.real("W_max", self.W_max, lo, unit="pA")
        check.real("reward_factor", self.reward_factor)

    def nest_dict(self) -> dict:
        """The common properties under NEST's ``stdp_dopamine_synapse`` names."""
        return {"A_plus": self.A_plus, "A_minus": self.A_minus, "tau_plus": self.tau_plus,
                "tau_c": self.tau_c, "tau_n": self.tau_n, "b": self.b,
                "Wmin": self.W_min, "Wmax": self.W_max}


def grid_steps(name: str, value_ms: float, dt: float) -> int:
    """``value_ms`` as a whole number of grid steps of ``dt`` ms; raises if it is not one."""
    k = value_ms / dt
    n = int(round(k))
    if not math.isclose(k, n, rel_tol=0.0, abs_tol=1e-9):
        raise ValueError(f"{name} must be a multiple of the resolution {dt:g} ms, got {value_ms!r} ms")
    return n
