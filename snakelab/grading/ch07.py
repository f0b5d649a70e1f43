"""Exercises of chapter 7, STDP and R-STDP (thesis §5.2, eqs. 5.4–5.8).

7.1 the STDP window W(Δt) with its sign convention Δt = t_post − t_pre;
7.2 the eligibility trace c(t) of a synapse under given pre and post spikes (all-to-all
    pairing, post spikes seen one dendritic delay late, as in NEST);
7.3 the weights of a synapse over control steps when the reward is written every step
    (n = λ·r at the start of a step, decaying with τ_n within it).

Units: ms. Cases are drawn from fixed seeds; expected answers come from :mod:`snakelab.snn`
(``stdp_window``, ``weight_change_write`` and ``eligibility_trace``, the last itself checked
against :class:`snakelab.snn.RSTDPNetwork` in the tests) at grading time.
"""

from __future__ import annotations

import numpy as np

from snakelab.grading.core import Case, Exercise, case_rng, close, num
from snakelab.snn import LIFParams, RSTDPParams, eligibility_trace, weight_change_write
from snakelab.snn import stdp_window as _stdp_window


# -- references (thin wrappers with the exercises' signatures) --------------------------------
def stdp_window(dt_ms, A_plus, A_minus, tau_plus, tau_minus) -> np.ndarray:
    """W(Δt) for Δt = t_post − t_pre (ms, array): A₊e^{−Δt/τ₊} (Δt > 0), −A₋e^{Δt/τ₋}
    (Δt < 0), 0 at Δt = 0."""
    return _stdp_window(dt_ms, RSTDPParams(A_plus=A_plus, A_minus=A_minus, tau_plus=tau_plus),
                        LIFParams(tau_minus=tau_minus))


def eligibility(pre_times, post_times, t, delay, tau_c, tau_plus, tau_minus) -> np.ndarray:
    """c at the times ``t`` (ms) for pre spikes and post spikes (at the soma, ms), the post
    spikes reaching the synapse ``delay`` ms later; A₊ = A₋ = 1."""
    post = np.asarray(post_times, dtype=float) + delay
    return eligibility_trace(pre_times, post, t, RSTDPParams(tau_c=tau_c, tau_plus=tau_plus),
                             LIFParams(tau_minus=tau_minus))


def write_mode_weights(w0, c0, rewards, step_ms, reward_factor, tau_c, tau_n) -> np.ndarray:
    """Weight (pA) after each control step, no spikes, b = 0, no bounds: at the start of step k
    n = λ·rewards[k]; c decays from c0 with τ_c throughout, n with τ_n within each step."""
    stdp = RSTDPParams(tau_c=tau_c, tau_n=tau_n, reward_factor=reward_factor)
    r = np.asarray(rewards, dtype=float)
    ck = c0 * np.exp(-np.arange(r.size) * step_ms / tau_c)
    return w0 + np.cumsum(weight_change_write(ck, reward_factor * r, step_ms, stdp))


# -- cases ------------------------------------------------------------------------------------
def _values(a) -> str:
    """The values of a short case array, written out (a failing case's inputs can be typed
    into the notebook again: the labels said only "9 Δt" or "7 pre spikes")."""
    return "[" + ", ".join(num(x, "g") for x in np.asarray(a).ravel()) + "]"


def _cases_7_1() -> list[Case]:
    rng = case_rng(701)
    cases = [Case("thesis values, Δt = −60 … 60 ms", (np.linspace(-60.0, 60.0, 13), 1.0, 1.0, 20.0, 20.0))]
    for _ in range(4):
        a_p, a_m = float(rng.uniform(0.2, 2.0)), float(rng.uniform(0.2, 2.0))
        t_p, t_m = float(rng.uniform(5.0, 40.0)), float(rng.uniform(5.0, 40.0))
        d = np.round(rng.uniform(-80.0, 80.0, 9), 1)
        d[0] = 0.0
        cases.append(Case(f"A₊={a_p:.2f}, A₋={a_m:.2f}, τ₊={t_p:.1f} ms, τ₋={t_m:.1f} ms, Δt = "
                          f"{_values(d)} ms", (d, a_p, a_m, t_p, t_m)))
    return cases


def _cases_7_2() -> list[Case]:
    rng = case_rng(702)
    cases = [Case("one pre at 10 ms, one post at 14 ms, delay 1 ms, t = [5, 14.5, 15, 20, 500] ms",
                  (np.array([10.0]), np.array([14.0]), np.array([5.0, 14.5, 15.0, 20.0, 500.0]),
                   1.0, 1000.0, 20.0, 20.0)),
             Case("post at 10 ms before pre at 20 ms, delay 1 ms, t = [12, 19, 20, 300] ms",
                  (np.array([20.0]), np.array([10.0]), np.array([12.0, 19.0, 20.0, 300.0]),
                   1.0, 1000.0, 20.0, 20.0))]
    for _ in range(3):
        pre = np.sort(np.round(rng.uniform(0.0, 200.0, int(rng.integers(3, 8))), 1))
        post = np.sort(np.round(rng.uniform(0.0, 200.0, int(rng.integers(2, 6))), 1)) + 0.05
        t = np.sort(np.round(rng.uniform(0.0, 400.0, 8), 1))
        delay = float(rng.choice([0.5, 1.0, 2.0]))
        tau_c = float(rng.uniform(100.0, 1500.0))
        tp, tm = float(rng.uniform(10.0, 30.0)), float(rng.uniform(10.0, 30.0))
        cases.append(Case(f"pre {_values(pre)} ms, post {_values(post)} ms, t = {_values(t)} ms, "
                          f"delay {delay} ms, τ_c={tau_c:.0f} ms, τ₊={tp:.1f} ms, τ₋={tm:.1f} ms",
                          (pre, post, t, delay, tau_c, tp, tm)))
    return cases


def _cases_7_3() -> list[Case]:
    rng = case_rng(703)
    cases = [Case("thesis values (w0=500 pA, λ=0.0015, τ_c=1000 ms, τ_n=200 ms), c0 = 2, 4 steps "
                  "of 50 ms, rewards [1, 1, 0, -1]",
                  (500.0, 2.0, np.array([1.0, 1.0, 0.0, -1.0]), 50.0, 0.0015, 1000.0, 200.0))]
    for _ in range(4):
        k = int(rng.integers(3, 9))
        w0 = float(rng.uniform(-500.0, 500.0))
        c0 = float(rng.choice([-1.0, 1.0]) * rng.uniform(0.5, 3.0))
        lam, tc, tn = float(rng.uniform(0.5, 5.0)), float(rng.uniform(200.0, 2000.0)), float(rng.uniform(20.0, 400.0))
        rewards = np.round(rng.uniform(-1.0, 1.0, k), 3)
        cases.append(Case(f"w0={w0:.1f} pA, c0={c0:.2f}, {k} steps of 50 ms, λ={lam:.2f}, "
                          f"τ_c={tc:.0f} ms, τ_n={tn:.0f} ms, rewards {_values(rewards)}",
                          (w0, c0, rewards, 50.0, lam, tc, tn)))
    return cases


EXERCISES = [
    Exercise(
        id="7.1", title="the STDP window", name="stdp_window",
        reference=stdp_window, cases=_cases_7_1, compare=close(1e-9, 1e-12),
        hint="Δt = t_post − t_pre: A₊·e^{−Δt/τ₊} for Δt > 0 (pre before post strengthens), "
             "−A₋·e^{Δt/τ₋} for Δt < 0, exactly 0 for Δt = 0; work on the whole array"),
    Exercise(
        id="7.2", title="eligibility trace of given spike trains", name="eligibility",
        reference=eligibility, cases=_cases_7_2, compare=close(1e-9, 1e-12),
        hint="every pre/post pair counts (all-to-all) with Δt = (t_post + delay) − t_pre; the "
             "pair adds W(Δt) at its later spike (post + delay, or pre), then decays as "
             "e^{−(t − later)/τ_c}; pairs whose later spike is after t do not count yet"),
    Exercise(
        id="7.3", title="weights when the reward is written every step", name="write_mode_weights",
        reference=write_mode_weights, cases=_cases_7_3, compare=close(1e-9, 1e-9), unit="pA",
        hint="in step k: c = c_k·e^{−s/τ_c} with c_k = c0·e^{−k·T/τ_c}, n = λ·r_k·e^{−s/τ_n}, so "
             "Δw_k = c_k·λ·r_k·(1 − e^{−T/τ_cn})·τ_cn with 1/τ_cn = 1/τ_c + 1/τ_n; return the "
             "running sums w0 + Δw_0 + … (one value per step)"),
]
