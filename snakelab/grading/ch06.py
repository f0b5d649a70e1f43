"""Exercises of chapter 6, the LIF neuron with alpha-shaped PSCs (thesis §5.1, eqs. 5.2–5.3).

6.1 one exact grid step of ``iaf_psc_alpha`` (the propagators of Rotter & Diesmann 1999);
6.2 the analytic firing rate under a constant current (the continuous-time f–I curve);
6.3 the firing rate the 0.1 ms grid actually gives (spike times land on the grid).

Units: ms, mV, pA, pF, Hz. Cases are drawn from fixed seeds; expected answers come from
:mod:`snakelab.snn` (``simulate_lif``, ``lif_rate``, ``fi_curve``) at grading time.
"""

from __future__ import annotations

import numpy as np

from snakelab.grading.core import Case, Exercise, case_rng, close
from snakelab.snn import LIFParams, LIFState, fi_curve, lif_rate, rheobase, simulate_lif


# -- references (thin wrappers with the exercises' signatures) --------------------------------
def lif_step(v, i_syn, di_syn, weight, params: LIFParams, dt: float) -> np.ndarray:
    """[V_m (mV), I (pA), dI (pA/ms)] after one grid step of ``dt`` ms of a non-refractory
    neuron with excitatory current I, the alpha current's second variable dI (İ = dI − I/τ_s,
    the derivative only where I = 0), and an input spike of ``weight`` pA
    (≥ 0) arriving at the end of the step; V_m ≥ V_th resets to V_reset."""
    s = LIFState.rest(1)
    s.u[:] = v - params.E_L
    s.I_ex[:], s.dI_ex[:] = i_syn, di_syn
    _, vm = simulate_lif(params, np.array([[float(weight)]]), dt=dt, state=s)
    return np.array([vm[0, 0], s.I_ex[0], s.dI_ex[0]])


def analytic_rate(current, params: LIFParams) -> float:
    """Continuous-time firing rate (Hz) under a constant current (pA)."""
    return lif_rate(params, current)


def grid_rate(current, params: LIFParams, dt: float) -> float:
    """Steady firing rate (Hz) of the grid simulation under a constant current I_e (pA):
    1000 / (first inter-spike interval in ms)."""
    return float(fi_curve([current], params, duration_ms=400.0, dt=dt).simulated[0])


# -- cases ------------------------------------------------------------------------------------
def _random_params(rng, **fixed) -> LIFParams:
    kw = dict(C_m=float(rng.uniform(100.0, 400.0)), tau_m=float(rng.uniform(5.0, 30.0)),
              tau_syn_ex=float(rng.uniform(0.5, 4.0)), E_L=float(rng.uniform(-75.0, -60.0)))
    kw["V_th"] = kw["E_L"] + float(rng.uniform(10.0, 20.0))
    # below rest, as Table A.2's is not: with V_reset = E_L in every case, a step or a rate that
    # reset to E_L instead of V_reset earned full marks (found by a student's wrong answer)
    kw["V_reset"] = kw["E_L"] - float(rng.uniform(2.0, 8.0))
    kw.update(fixed)
    return LIFParams(**kw)


def _label(p: LIFParams) -> str:
    return (f"C={p.C_m:.0f} pF, τ_m={p.tau_m:.1f} ms, τ_s={p.tau_syn_ex:.2f} ms, "
            f"E_L={p.E_L:.1f} mV, V_th={p.V_th:.1f} mV, V_reset={p.V_reset:.1f} mV")


#: The cases of 6.1 that start just below the threshold with a strong current: they spike and
#: reset (a step without the reset, or resetting to E_L, fails them).
CROSSING_6_1 = (2, 4)


def _cases_6_1() -> list[Case]:
    rng = case_rng(601)
    cases = []
    for k, dt in enumerate([0.1, 0.1, 0.5, 1.0, 0.1]):
        p = _random_params(rng, I_e=float(rng.uniform(-100.0, 300.0)))
        v = p.E_L + float(rng.uniform(-5.0, 0.8 * (p.V_th - p.E_L)))
        i_syn, di_syn = float(rng.uniform(0.0, 500.0)), float(rng.uniform(-200.0, 400.0))
        weight = 0.0 if k == 0 else float(rng.uniform(0.0, 1000.0))
        if k in CROSSING_6_1:                           # these cross the threshold: 3 nA
            v, i_syn = p.V_th - 0.05, 3000.0            # outrun the leak even at dt = 1 ms
        cases.append(Case(f"{_label(p)}, I_e={p.I_e:.0f} pA, dt={dt} ms, V={v:.2f} mV, "
                          f"I={i_syn:.0f} pA, dI={di_syn:.0f} pA/ms, w={weight:.0f} pA",
                          (v, i_syn, di_syn, weight, p, dt)))
    return cases


def _cases_6_2() -> list[Case]:
    rng = case_rng(602)
    cases = []
    for k in range(5):
        # one case without a refractory period (k = 1); the others have one, so that a rate
        # that forgets t_ref (or takes it in s) fails three cases of five, not one
        t_ref = 0.0 if k == 1 else float(rng.choice([1.0, 2.0, 3.5]))
        p = _random_params(rng, t_ref=t_ref)
        if k == 3:                                      # Table A.2's synapses, t_ref 2 ms
            p = LIFParams(V_reset=float(p.E_L - 5.0), E_L=p.E_L, V_th=p.V_th, C_m=p.C_m, tau_m=p.tau_m)
        current = rheobase(p) * (0.7 if k == 0 else float(rng.uniform(1.05, 4.0)))
        cases.append(Case(f"{_label(p)}, t_ref={p.t_ref} ms, "
                          f"I={current:.1f} pA ({current / rheobase(p):.2f}× rheobase)", (current, p)))
    return cases


def _cases_6_3() -> list[Case]:
    rng = case_rng(603)
    cases = []
    for k, dt in enumerate([0.1, 0.1, 0.1, 0.2, 0.5]):
        p = _random_params(rng, t_ref=float(rng.choice([1.0, 2.0, 3.0])))
        current = rheobase(p) * (0.9 if k == 1 else float(rng.uniform(1.2, 4.0)))
        cases.append(Case(f"{_label(p)}, t_ref={p.t_ref} ms, dt={dt} ms, "
                          f"I={current:.1f} pA ({current / rheobase(p):.2f}× rheobase)", (current, p, dt)))
    return cases


EXERCISES = [
    Exercise(
        id="6.1", title="one exact grid step of the LIF neuron", name="lif_step",
        reference=lif_step, cases=_cases_6_1, compare=close(1e-9, 1e-9),
        hint="update V with the OLD I and dI (u = V − E_L: u·e^{−h/τ_m} + P30·I_e + P31·dI + "
             "P32·I), then I ← e^{−h/τ_s}(h·dI + I), dI ← e^{−h/τ_s}·dI + w·e/τ_s, then the "
             "threshold test V ≥ V_th → V_reset; return [V, I, dI]"),
    Exercise(
        id="6.2", title="analytic LIF rate under a constant current", name="analytic_rate",
        reference=analytic_rate, cases=_cases_6_2, compare=close(1e-9, 1e-9), unit="Hz",
        hint="R = τ_m/C_m; 0 Hz when R·I ≤ V_th − E_L, else 1000 / (t_ref + τ_m·ln((R·I − "
             "(V_reset − E_L)) / (R·I − (V_th − E_L)))) with times in ms"),
    Exercise(
        id="6.3", title="firing rate on the simulation grid", name="grid_rate",
        reference=grid_rate, cases=_cases_6_3, compare=close(1e-9, 1e-9), unit="Hz",
        hint="after a spike the membrane is clamped for round(t_ref/dt) steps, then climbs from "
             "V_reset; it fires at the END of the first step with V ≥ V_th, so the interval is a "
             "whole number of steps (simulate_lif with I_e set in the params will tell you)"),
]
