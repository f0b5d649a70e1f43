"""Exercises of chapter 9: target tracking (thesis §6.3, eqs. 6.2–6.3; §5.2 and §5.4,
eqs. 5.6–5.8 and 5.10–5.14).

9.1 the target's offset d in the image (the image moment of eq. 6.2) and the reward r of
    eq. 6.3, keeping the last d while the target is out of view;
9.2 one step of the steering decoder's activity-weighted smoothing, C_t = τ·C + (1 − τ)·C_{t−1}
    with τ = sqrt((m_L² + m_R²)/2) and m = min(n/n_max, 1), for many situations at once;
9.3 one R-STDP weight update over a control step from a recorded eligibility and the reward:
    ẇ = c·n with c decaying with τ_c, the dopamine n = λ·(−r, +r) (left, right output) written
    at the start of the step and decaying with τ_n, then clipped to [W_min, W_max].

Cases are drawn from fixed seeds; the masks come from frames of the tracking arena rendered by
:mod:`snakelab.sim2d`, the eligibilities from a :class:`snakelab.snn.RSTDPNetwork` driven by a
mask's rates. Expected answers come from :mod:`snakelab.tasks.common` (``target_offset``,
``tracking_reward``), :class:`snakelab.coding.SteeringDecoder` and
:func:`snakelab.snn.weight_change_write` at grading time.
"""

from __future__ import annotations

import math

import numpy as np

from snakelab.coding import DecoderParams, SteeringDecoder
from snakelab.grading.core import Case, Exercise, case_rng, close, num
from snakelab.sim2d import Camera, CameraParams, red_mask
from snakelab.snn import RSTDPParams, weight_change_write
from snakelab.tasks import tracking_arena
from snakelab.coding import MaskEncoder
from snakelab.tasks.common import target_offset, tracking_reward
from snakelab.tasks.tracking import tracking_network


# -- references (thin wrappers with the exercises' signatures) --------------------------------
def offset_and_reward(mask, gamma, d_last) -> np.ndarray:
    """[d, r]: the offset d (eq. 6.2, column centres k + ½, divided by the width) of the mask's
    target pixels, or ``d_last`` when the mask is empty, and r = 2/(1 + e^{−γd}) − 1."""
    d = target_offset(mask)
    d = float(d_last) if d is None else d
    return np.array([d, tracking_reward(d, gamma)])


def smooth_bias(previous, n_left, n_right, step_ms, t_ref, c_turn) -> np.ndarray:
    """C_t (rad) for each situation k: the bias C_{t−1} = previous[k] and the spike counts
    n_left[k], n_right[k] of one control step of ``step_ms`` ms."""
    params = DecoderParams(step_ms=step_ms, t_ref=t_ref, c_turn=c_turn)
    return np.array([SteeringDecoder(params, bias=float(c)).update(nl, nr)
                     for c, nl, nr in zip(np.asarray(previous, float).tolist(),
                                          np.asarray(n_left).tolist(),
                                          np.asarray(n_right).tolist())])


def rstdp_step(weights, eligibility, reward, step_ms, reward_factor, tau_c, tau_n, w_min,
               w_max) -> np.ndarray:
    """Weights (n_inputs, 2) pA after one control step without spikes: the left column gets the
    dopamine λ·(−r), the right λ·(+r), written at the step's start (eq. 5.8, ``"write"``)."""
    stdp = RSTDPParams(tau_c=tau_c, tau_n=tau_n, W_min=w_min, W_max=w_max,
                       reward_factor=reward_factor)
    n0 = reward_factor * np.array([-reward, reward])
    dw = weight_change_write(np.asarray(eligibility, float), n0, step_ms, stdp)
    return np.clip(np.asarray(weights, float) + dw, w_min, w_max)


# -- cases ------------------------------------------------------------------------------------
def _tracking_mask(seed: int, width: int = 64, height: int = 64, crop=(0, 0)):
    """The red-target mask of a frame of the tracking arena: the head 0.6–3 m behind the ball,
    turned so that the ball is off the centre (seeded)."""
    rng = case_rng(seed)
    world = tracking_arena(walls=False)
    xy = world.target_state()[0]
    back, yaw = rng.uniform(0.6, 3.0), rng.uniform(-math.pi, math.pi)
    off = rng.uniform(-0.6, 0.6)
    pose = np.array([xy[0] - back * math.cos(yaw), xy[1] - back * math.sin(yaw), yaw + off])
    mask = red_mask(Camera(CameraParams(width=width, height=height)).render(world, pose))
    return mask[crop[0]:height - crop[1]]


def _cases_9_1() -> list[Case]:
    rng = case_rng(901)
    centre = np.zeros((16, 64), dtype=bool)
    centre[7:9, 31:33] = True                    # a 2×2 target exactly at the centre: d = 0
    left = np.zeros((10, 40), dtype=bool)
    left[2:6, 0:3] = True                        # at the left edge of a wide, low mask
    cases = [Case("64×64 camera mask, ball off the centre, γ = 8",
                  (_tracking_mask(9010), 8.0, 0.0)),
             Case("the thesis's cropped mask, rows 24–40 of 64 (16×64), γ = 8",
                  (_tracking_mask(9011, crop=(24, 24)), 8.0, 0.0)),
             Case("2×2 target at the centre of a 16×64 mask: d = 0, r = 0",
                  (centre, 8.0, 0.5)),
             Case("10×40 mask, target at the left edge, γ = 3", (left, 3.0, 0.0)),
             Case("empty 16×64 mask: the target is out of view, last d = −0.7",
                  (np.zeros((16, 64), dtype=bool), 8.0, -0.7))]
    for k in range(3):
        w, h = int(rng.choice([48, 80, 96])), int(rng.choice([32, 40, 56]))
        g = float(rng.uniform(2.0, 12.0))
        cases.append(Case(f"{h}×{w} camera mask (as 0/1 integers), γ = {g:.2f}",
                          (_tracking_mask(9020 + k, w, h).astype(int), g, 0.0)))
    m = rng.random((12, 30)) < 0.15
    cases.append(Case("12×30 scattered pixels, γ = 8", (m, 8.0, 0.0)))
    return cases


def _cases_9_2() -> list[Case]:
    rng = case_rng(902)
    cases = [Case("thesis values (50 ms, t_ref 2 ms: n_max = 25), hand-picked",
                  (np.array([0.2, 0.2, -0.1, 0.0, 0.3, -0.25]), np.array([0, 25, 30, 10, 5, 2]),
                   np.array([0, 0, 5, 10, 20, 40]), 50.0, 2.0, 0.5))]
    for _ in range(4):
        k = int(rng.integers(6, 13))
        step, tref = float(rng.choice([50.0, 100.0])), float(rng.choice([1.0, 2.0, 4.0]))
        n_max = step / tref
        hi = int(1.3 * n_max) + 1                               # some counts saturate m at 1
        prev = rng.uniform(-0.6, 0.6, k)
        nl, nr = rng.integers(0, hi, k), rng.integers(0, hi, k)
        nl[0], nr[0] = 0, 0                                     # a quiet network keeps C
        c_turn = float(rng.uniform(0.2, 1.0))
        cases.append(Case(f"{k} situations, T = {step:g} ms, t_ref = {tref:g} ms "
                          f"(n_max = {n_max:g}), c_turn = {c_turn:.2f} rad",
                          (prev, nl, nr, step, tref, c_turn)))
    return cases


def _recorded_eligibility(seed: int, reward_factor: float, weights=None):
    """Weights and eligibility (n_inputs, 2) of a tracking network after three control steps
    driven by the rates of a camera mask, then one quiet step (nothing left in flight)."""
    net = tracking_network(seed, reward_factor=reward_factor, weights=weights)
    rates = MaskEncoder().encode({"mask": _tracking_mask(seed)})
    rng = case_rng(seed)
    for _ in range(3):
        r = float(rng.uniform(-1.0, 1.0))
        net.step(rates, np.array([-r, r]))
    net.step(np.zeros(net.n_inputs), np.zeros(2))
    return net.weights, net.eligibility


def _cases_9_3() -> list[Case]:
    from snakelab.tasks.registry import load_shipped

    rng = case_rng(903)
    w, c = _recorded_eligibility(9030, 0.0015)
    cases = [Case("Table A.3 (λ = 0.0015, τ_c = 1 s, τ_n = 200 ms), recorded c, r = 0.6",
                  (w, c, 0.6, 50.0, 0.0015, 1000.0, 200.0, -2500.0, 2500.0))]
    trained = load_shipped("tracking")[0].weights           # shipped in snakelab.data
    w, c = _recorded_eligibility(9031, 0.0015, weights=trained)
    cases.append(Case("trained weights (some at the bounds), recorded c, λ = 5, r = −0.9",
                      (w, c * 10.0, -0.9, 50.0, 5.0, 1000.0, 200.0, -2500.0, 2500.0)))
    for k in range(3):
        lam = float(rng.uniform(0.01, 1.0))
        tc, tn = float(rng.uniform(300.0, 2000.0)), float(rng.uniform(50.0, 400.0))
        w_max = float(rng.uniform(1500.0, 3000.0))
        w0 = rng.uniform(-w_max, w_max, (64, 2))
        w0[rng.random((64, 2)) < 0.1] = w_max - 1.0             # next to the bounds
        w0[rng.random((64, 2)) < 0.1] = -w_max + 1.0
        _, c = _recorded_eligibility(9032 + k, lam)
        scale = float(rng.uniform(0.5, 3.0))
        c = c * scale + rng.normal(0.0, 20.0, c.shape)
        r = float(rng.choice([-1.0, 1.0]) * rng.uniform(0.2, 1.0))
        step = float(rng.choice([20.0, 50.0, 100.0]))
        # (the label said "c of a run ×" and lost the factor)
        cases.append(Case(f"random weights in ±{w_max:.0f} pA, a run's c × {scale:.2f} plus noise, "
                          f"r = {num(r, '+.2f')}, "
                          f"T = {step:g} ms, λ = {lam:.3f}, τ_c = {tc:.0f} ms, τ_n = {tn:.0f} ms",
                          (w0, c, r, step, lam, tc, tn, -w_max, w_max)))
    return cases


EXERCISES = [
    Exercise(
        id="9.1", title="image moment d and reward r", name="offset_and_reward",
        reference=offset_and_reward, cases=_cases_9_1, compare=close(1e-9, 1e-12),
        hint="column sums s_k of the mask, M00 = Σ s_k, M10 = Σ s_k·(k + ½) (pixel centres), "
             "d = 2·M10/(M00·W) − 1 with W the number of columns (not rows); d = d_last when "
             "M00 = 0; r = 2/(1 + e^{−γ·d}) − 1; return np.array([d, r])"),
    Exercise(
        id="9.2", title="decoder: activity-weighted smoothing", name="smooth_bias",
        reference=smooth_bias, cases=_cases_9_2, compare=close(1e-9, 1e-12), unit="rad",
        hint="n_max = step_ms / t_ref; m = min(n / n_max, 1) for each output; "
             "C = c_turn·(m_L − m_R); τ = sqrt((m_L² + m_R²)/2) from the activities m, not the "
             "counts; C_t = τ·C + (1 − τ)·previous, element by element"),
    Exercise(
        id="9.3", title="one R-STDP update from eligibility and reward", name="rstdp_step",
        reference=rstdp_step, cases=_cases_9_3, compare=close(1e-9, 1e-9), unit="pA",
        hint="n₀ = λ·(−r, +r) for the (left, right) columns; within the step c = c₀e^{−s/τ_c} "
             "and n = n₀e^{−s/τ_n} both decay, so Δw = c₀·n₀·τ_s·(1 − e^{−T/τ_s}) with "
             "1/τ_s = 1/τ_c + 1/τ_n; then clip w + Δw to [w_min, w_max]"),
]
