"""Exercises of chapter 8: the head sensors of the planar snake (part 1, thesis §5.3.3 and
ch. 6, Figs. 6.5 and 6.12) and the spiking encoders and steering decoder (part 2, thesis
§5.3–5.4, Algorithm 1, eqs. 5.10–5.14).

8.1 project 3-D world points into the head camera (pinhole model, mount height and offset);
8.2 a proximity reading by ray–segment intersection, clipped to the sensor's range;
8.3 DVS events between two camera frames (log-intensity change beyond a threshold);
8.4 spikes of the proximity IF encoder in one window (Algorithm 1 + integrate-and-fire);
8.5 input rates of the image encoder for a camera frame (crop, block average, red, × max rate);
8.6 the agonist–antagonist steering decoder with its activity-dependent smoothing.

Cases are drawn from fixed seeds; expected answers come from :mod:`snakelab.sim2d`
(``Camera.project``, ``ray_segment_hits``, ``dvs_events``) and :mod:`snakelab.coding`
(``ProximityEncoder``, ``image_to_rates``, ``SteeringDecoder``) at grading time.
"""

from __future__ import annotations

import math

import numpy as np

from snakelab.coding import (DecoderParams, ImageRateParams, ProximityEncoder,
                             ProximityEncoderParams, SteeringDecoder, image_to_rates)
from snakelab.grading.core import Case, Exercise, case_rng, close
from snakelab.sim2d import Camera, CameraParams, dvs_events, ray_segment_hits
from snakelab.tasks import obstacle_training, tracking_arena


# -- references (thin wrappers with the exercises' signatures) --------------------------------
def project_points(points, pose, params: CameraParams) -> np.ndarray:
    """(N, 3) columns (u, v, z): image column and row (px, continuous) and forward depth (m)
    of world points (N, 3) seen by a camera with ``params`` on the head at ``pose``."""
    u, v, z = Camera(params).project(points, pose)
    return np.column_stack([u, v, z])


def proximity_reading(origin, angle, segments, min_range: float, max_range: float) -> float:
    """Distance (m) from ``origin`` (2,) along world direction ``angle`` (rad) to the nearest
    segment of ``segments`` (S, 4); ``max_range`` when none is hit within it, at least
    ``min_range``."""
    d = np.array([[math.cos(angle), math.sin(angle)]])
    t = ray_segment_hits(np.asarray(origin, dtype=float)[None], d, segments)[0]
    nearest = float(t.min()) if t.size else math.inf
    if not nearest <= max_range:
        return float(max_range)
    return float(max(nearest, min_range))


def frame_events(previous, current, threshold: float, eps: float) -> np.ndarray:
    """DVS events (H, W) of two RGB frames: +1 / −1 where log(I + eps) rose / fell by more
    than ``threshold`` (I = BT.601 luminance), else 0."""
    return dvs_events(previous, current, threshold, eps)


#: Units of the case parameters of chapter 8.
UNITS = {"fov": "rad", "h_c": "m", "offset": "m", "yaw": "rad", "ray": "rad", "a": "1/ms",
         "b": "1/ms", "d_max": "m", "window": "ms", "dt": "ms", "T": "ms", "t_ref": "ms",
         "c_turn": "rad"}


# -- cases ------------------------------------------------------------------------------------
def _cases_8_1() -> list[Case]:
    rng = case_rng(801)
    cases = [Case("default camera at the origin, points straight ahead",
                  (np.array([[2.175, 0.0, 0.15], [3.175, 0.5, 0.65], [1.175, -0.2, 0.0]]),
                   np.zeros(3), CameraParams()))]
    for _ in range(4):
        params = CameraParams(width=int(rng.integers(16, 129)), height=int(rng.integers(16, 129)),
                              fov=float(rng.uniform(math.radians(50), math.radians(120))),
                              mount_height=float(rng.uniform(0.05, 0.4)),
                              mount_offset=float(rng.uniform(0.0, 0.3)))
        pose = np.array([*rng.uniform(-5, 5, 2), rng.uniform(-math.pi, math.pi)])
        n = int(rng.integers(3, 8))
        # points in front: forward depth 0.5–6 m, within ±40° sideways, 0–1.5 m high
        depth = rng.uniform(0.5, 6.0, n)
        side = depth * np.tan(rng.uniform(-0.7, 0.7, n))
        c, s = math.cos(pose[2]), math.sin(pose[2])
        cx, cy = pose[0] + params.mount_offset * c, pose[1] + params.mount_offset * s
        pts = np.column_stack([cx + c * depth - s * side, cy + s * depth + c * side,
                               rng.uniform(0.0, 1.5, n)])
        cases.append(Case(f"{params.width}×{params.height} px, {n} points", (pts, pose, params),
                          params={"fov": params.fov, "h_c": params.mount_height,
                                  "offset": params.mount_offset, "yaw": float(pose[2])}))
    return cases


def _cases_8_2() -> list[Case]:
    rng = case_rng(802)
    cases = []
    kinds = ["hit", "hit", "miss (out of range)", "too close", "hit among many"]
    for kind in kinds:
        origin = rng.uniform(-2, 2, 2)
        angle = float(rng.uniform(-math.pi, math.pi))
        fwd = np.array([math.cos(angle), math.sin(angle)])
        left = np.array([-fwd[1], fwd[0]])
        dist = {"hit": rng.uniform(0.2, 0.9), "miss (out of range)": rng.uniform(1.3, 3.0),
                "too close": rng.uniform(0.02, 0.08), "hit among many": rng.uniform(0.3, 0.8)}[kind]
        # a segment crossing the ray at distance `dist`, tilted, crossing well inside it
        tilt = rng.uniform(-1.0, 1.0)
        a, b = rng.uniform(0.2, 0.8), rng.uniform(0.2, 0.8)
        dirn = left + tilt * fwd
        p = origin + dist * fwd
        segs = [np.concatenate([p - a * dirn, p + b * dirn])]
        n_extra = 6 if kind == "hit among many" else 2
        for _ in range(n_extra):
            # farther crossings, and segments beside or behind the sensor
            q = origin + rng.uniform(-2, 3) * fwd + rng.uniform(-2, 2) * left
            e = rng.normal(size=2)
            segs.append(np.concatenate([q, q + rng.uniform(0.3, 1.5) * e / np.linalg.norm(e)]))
        segs = np.array(segs)
        cases.append(Case(f"{kind}: {len(segs)} segments", (origin, angle, segs, 0.1, 1.0),
                          params={"ray": angle}))
    cases.append(Case("no segments crossing: ray parallel to a wall",
                      (np.array([0.0, 0.0]), 0.0, np.array([[-1.0, 0.5, 3.0, 0.5]]), 0.1, 1.0)))
    # the three hits a student's answer got wrong and still earned 10/10: the first hit in
    # list order instead of the nearest, a wall's line instead of its segment, a wall behind
    for kind in ("nearest of two, the farther listed first", "a wall beside the ray (its line "
                 "crosses the ray, the wall does not)", "a wall behind the sensor"):
        origin = rng.uniform(-2, 2, 2)
        angle = float(rng.uniform(-math.pi, math.pi))
        fwd = np.array([math.cos(angle), math.sin(angle)])
        left = np.array([-fwd[1], fwd[0]])
        near, far = float(rng.uniform(0.2, 0.5)), float(rng.uniform(0.6, 0.95))

        def across(dist, lo=-0.5, hi=0.5):
            """A wall square to the ray at ``dist`` along it, from ``lo`` to ``hi`` m to its left."""
            p = origin + dist * fwd
            return np.concatenate([p + lo * left, p + hi * left])

        if kind.startswith("nearest"):
            segs = [across(far), across(near)]
        elif kind.startswith("a wall beside"):
            side = float(rng.choice([-1.0, 1.0]))
            segs = [across(near, *sorted((side * 0.2, side * 1.0)))]
        else:
            segs = [across(-near)]
        cases.append(Case(f"{kind}: {len(segs)} segment{'s' if len(segs) > 1 else ''}",
                          (origin, angle, np.array(segs), 0.1, 1.0), params={"ray": angle}))
    return cases


def _frames(seed: int, size: int, move: str):
    rng = case_rng(seed)
    world = obstacle_training()
    cam = Camera(CameraParams(width=size, height=size))
    pose = np.array([rng.uniform(-0.5, 1.5), rng.uniform(-0.5, 0.5), rng.uniform(-0.4, 0.4)])
    step = {"still": np.zeros(3), "turn": np.array([0.0, 0.0, rng.uniform(0.02, 0.08)]),
            "forward": np.array([rng.uniform(0.05, 0.2), 0.0, 0.0])}[move]
    a = cam.render(world, pose).astype(float)
    b = cam.render(world, pose + step).astype(float)
    return a, b


def _cases_8_3() -> list[Case]:
    rng = case_rng(803)
    cases = []
    for k, move in enumerate(["turn", "forward", "still", "turn"]):
        size = int(rng.integers(16, 40))
        th = float(rng.uniform(0.05, 0.3))
        a, b = _frames(8030 + k, size, move)
        cases.append(Case(f"camera {size}×{size}, {move}, threshold {th:.3f}", (a, b, th, 1e-3)))
    a = rng.uniform(0.0, 1.0, (12, 10, 3))
    b = np.clip(a * rng.uniform(0.6, 1.6, (12, 10, 1)), 0.0, 1.0)
    cases.append(Case("random 12×10 frames, threshold 0.2, eps 0.01", (a, b, 0.2, 0.01)))
    return cases


# -- part 2: encoders and decoder -------------------------------------------------------------
def proximity_spikes(distances, a, b, d_max, window_ms, dt) -> np.ndarray:
    """Spikes per sensor in one window of the IF encoder started at u = 0 (int array)."""
    d = np.asarray(distances, dtype=float)
    p = ProximityEncoderParams(a=a, b=b, d_max=d_max, window_ms=window_ms, dt=dt)
    return ProximityEncoder(d.size, p).encode(d).sum(axis=0)


def image_rates(image, crop, grid, max_rate) -> np.ndarray:
    """Rates (Hz) of the image encoder for an RGB frame in [0, 1]: crop (top, bottom, left,
    right), block average onto ``grid`` (rows, cols), red channel, × max_rate, row-major."""
    return image_to_rates(image, ImageRateParams(crop=tuple(crop), grid=tuple(grid), channel=0,
                                                 max_rate=max_rate, full_scale=1.0))


def decode_steering(n_left, n_right, step_ms, t_ref, c_turn) -> np.ndarray:
    """Smoothed bias C_t (rad) after each control step for the output spike counts, from C = 0."""
    return SteeringDecoder(DecoderParams(step_ms=step_ms, t_ref=t_ref, c_turn=c_turn)).decode(
        n_left, n_right)


def _cases_8_4() -> list[Case]:
    rng = case_rng(804)
    cases = [Case("thesis values, nothing near (d = d_max) and touching (d → 0)",
                  (np.array([1.0, 1e-9]), 0.2, 0.025, 1.0, 50.0, 0.1)),
             Case("thesis values, invalid readings (NaN, inf, 0, −1, 2)",
                  (np.array([np.nan, np.inf, 0.0, -1.0, 2.0]), 0.2, 0.025, 1.0, 50.0, 0.1))]
    for _ in range(3):
        a, b = float(rng.uniform(0.05, 0.5)), float(rng.uniform(0.01, 0.08))
        d_max = float(rng.uniform(0.5, 2.0))
        d = rng.uniform(0.0, 1.2 * d_max, 6)
        window, dt = float(rng.choice([20.0, 50.0, 100.0])), float(rng.choice([0.1, 0.25, 0.5]))
        cases.append(Case("6 readings", (d, a, b, d_max, window, dt),
                          params={"a": a, "b": b, "d_max": d_max, "window": window, "dt": dt}))
    # a spike exactly at a step within rounding, and a window that ends one step before a spike:
    # an answer that compared u ≥ 1 without a tolerance, or u > 1, or ran one step too many,
    # earned 10/10 on the cases above
    b, dt, k = _rounding_step(rng)
    a, d_max, m = float(rng.uniform(0.05, 0.5)), float(rng.uniform(0.5, 2.0)), int(rng.integers(2, 5))
    d = np.array([d_max, np.nan, float(rng.uniform(0.2, 0.8)) * d_max])
    for label, n_steps in ((f"(a·x + b)·dt = 1/{k} where x = 0: every {k}th step fires, within "
                            f"rounding", m * k),
                           (f"(a·x + b)·dt = 1/{k} where x = 0, a window that ends one step before "
                            f"a spike", m * k - 1)):
        window = n_steps * dt
        cases.append(Case(f"{label}; readings d_max, NaN, one near", (d, a, b, d_max, window, dt),
                          params={"a": a, "b": b, "d_max": d_max, "window": window, "dt": dt}))
    return cases


def _rounding_step(rng) -> tuple[float, float, int]:
    """(b, dt, k): b·dt = 1/k in decimals, whose k steps add up to just below 1 in floating point
    (u += b·dt reaches 1 only within rounding), and for which the encoder fires every k steps."""
    for _ in range(200):
        k, dt = int(rng.integers(3, 16)), float(rng.choice([0.1, 0.2, 0.25, 0.5]))
        b = 1.0 / (k * dt)
        inc, u = b * dt, 0.0                    # (a·x + b)·dt at x = 0
        for _ in range(k):
            u += inc
        period = proximity_spikes(np.array([1.0]), 0.1, b, 1.0, 4 * k * dt, dt)[0]
        if u < 1.0 and period == 4:
            return b, dt, k
    raise RuntimeError("no increment found that reaches 1 only within rounding")


def _camera_frame(seed: int, size: int):
    rng = case_rng(seed)
    world = tracking_arena()
    xy = world.target_state()[0]
    back, yaw = rng.uniform(0.6, 2.5), rng.uniform(-math.pi, math.pi)
    off = rng.uniform(-0.5, 0.5)                     # the ball left or right of the centre
    pose = np.array([xy[0] - back * math.cos(yaw), xy[1] - back * math.sin(yaw), yaw + off])
    return Camera(CameraParams(width=size, height=size)).render(world, pose).astype(float)


def _cases_8_5() -> list[Case]:
    cases = [Case("64×64 frame, thesis crop (24, 24, 0, 0) → 4×16, 300 Hz",
                  (_camera_frame(8050, 64), (24, 24, 0, 0), (4, 16), 300.0)),
             Case("64×64 frame, crop (24, 24, 0, 0) → 2×8 (16 inputs), 300 Hz",
                  (_camera_frame(8051, 64), (24, 24, 0, 0), (2, 8), 300.0)),
             Case("48×48 frame, crop (8, 16, 4, 4) → 3×4, 200 Hz",
                  (_camera_frame(8052, 48), (8, 16, 4, 4), (3, 4), 200.0)),
             Case("64×64 frame, no crop → 8×8, 150 Hz",
                  (_camera_frame(8053, 64), (0, 0, 0, 0), (8, 8), 150.0))]
    return cases


def _cases_8_6() -> list[Case]:
    rng = case_rng(806)
    cases = [Case("quiet network: counts 0 keep the bias", (np.array([0, 25, 0, 0]), np.array([0, 0, 0, 5]),
                                                             50.0, 2.0, 0.5))]
    for _ in range(4):
        k = int(rng.integers(4, 10))
        nl, nr = rng.integers(0, 31, k), rng.integers(0, 31, k)     # > 25 saturates m at 1
        step, tref = float(rng.choice([50.0, 100.0])), float(rng.choice([1.0, 2.0, 4.0]))
        c_turn = float(rng.uniform(0.2, 1.0))
        cases.append(Case(f"{k} steps", (nl, nr, step, tref, c_turn),
                          params={"T": step, "t_ref": tref, "c_turn": c_turn}))
    return cases


EXERCISES = [
    Exercise(
        id="8.1", title="project points into the head camera", name="project_points",
        reference=project_points, cases=_cases_8_1, compare=close(1e-6, 1e-6), units=UNITS,
        hint="move to the optical centre (mount_offset ahead of the head), rotate by −yaw to get "
             "forward z and left y, then u = W/2 − f·y/z, v = H/2 − f·(h − mount_height)/z with "
             "f = (W/2)/tan(fov/2); return the columns (u, v, z)"),
    Exercise(
        id="8.2", title="proximity reading by ray–segment intersection", name="proximity_reading",
        reference=proximity_reading, cases=_cases_8_2, compare=close(1e-6, 1e-9), units=UNITS,
        unit="m",
        hint="with w = p − o and den = d×e: t = (w×e)/den, s = (w×d)/den; keep t > 0 and "
             "0 ≤ s ≤ 1 (skip den = 0), take the smallest t, return max_range if it is beyond "
             "max_range (or nothing was hit), and never less than min_range"),
    Exercise(
        id="8.3", title="DVS events between two frames", name="frame_events",
        reference=frame_events, cases=_cases_8_3, compare=close(0.0, 0.0),
        hint="I = 0.299 R + 0.587 G + 0.114 B; Δ = log(I_now + eps) − log(I_before + eps); "
             "+1 where Δ > threshold, −1 where Δ < −threshold, else 0; shape (H, W)"),
    Exercise(
        id="8.4", title="spikes of the proximity IF encoder", name="proximity_spikes",
        reference=proximity_spikes, cases=_cases_8_4, compare=close(0.0, 0.0), units=UNITS,
        hint="x = 1 − d/d_max, with NaN, inf, d ≤ 0 or d > d_max read as d_max (x = 0); u grows "
             "by (a·x + b)·dt per step from 0 and fires at the end of the step where u ≥ 1, then "
             "restarts from 0: ⌈1/((a·x + b)·dt)⌉ steps per spike; count spikes in the window"),
    Exercise(
        id="8.5", title="image encoder: camera frame to input rates", name="image_rates",
        reference=image_rates, cases=_cases_8_5, compare=close(1e-9, 1e-9), unit="Hz",
        hint="image[top:H−bottom, left:W−right, 0], reshape to (rows, h, cols, w) and average "
             "over the block axes, clip to [0, 1], × max_rate, then .ravel() (row-major)"),
    Exercise(
        id="8.6", title="agonist–antagonist steering decoder", name="decode_steering",
        reference=decode_steering, cases=_cases_8_6, compare=close(1e-9, 1e-12), units=UNITS,
        unit="rad",
        hint="m = min(n / n_max, 1) with n_max = step_ms / t_ref; C = c_turn·(m_left − m_right); "
             "τ = sqrt((m_left² + m_right²)/2); C_t = τ·C + (1 − τ)·C_{t−1}, starting from 0; "
             "return every C_t"),
]
