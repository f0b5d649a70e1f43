"""Exercises of chapter 11: wall following with an event camera (thesis §6.5, eq. 6.4,
Table A.5; §5.3.3, Fig. 5.6).

11.1 the signed distance of points to a polyline centre line: the distance to the nearest point
     of the nearest *segment*, positive on the left of the direction of travel (the order of the
     vertices), negative on the right — the convention of :mod:`snakelab.tasks.wall_following`
     and :meth:`snakelab.sim2d.EightMaze.signed_distance`;
11.2 the cubic reward of eq. (6.4), (r_left, r_right) = (−c_r·d³, +c_r·d³), for any array of
     distances;
11.3 the state image of the event camera: the sum of |events| over the last k event frames
     (all of them when fewer were given), the bottom 48 of the 128 rows dropped and the
     remaining 80×128 summed over 16×16 blocks into 5 rows × 8 columns.

Cases are drawn from fixed seeds; 11.1 includes the eight-shaped maze's own centre line in both
directions, 11.3 event frames rendered by :class:`snakelab.sim2d.DVS` in the task's maze. Expected
answers come from :func:`snakelab.tasks.wall_following.wall_reward` and
:class:`snakelab.coding.DVSEncoder` at grading time; 11.1's reference is written out here (the
maze's :class:`~snakelab.sim2d.EightMaze` knows only its own closed centre line) and agrees with
``EightMaze.signed_distance`` on it (tests/test_grading.py).
"""

from __future__ import annotations

import math

import numpy as np

from snakelab.coding import DVSEncoder, DVSEncoderParams
from snakelab.grading.core import Case, Exercise, case_rng, close
from snakelab.sim2d import DVS, EightMaze, eight_maze
from snakelab.tasks.wall_following import wall_following_dvs, wall_reward


# -- references (with the exercises' signatures) ----------------------------------------------
def signed_distance(points, polyline) -> np.ndarray:
    """(P,) signed distances (m) of the points (P, 2) to the polyline (N, 2), N ≥ 2: the distance
    to the nearest point of the nearest segment, + where the point lies on the left of that
    segment's direction (vertex k to k + 1), − on the right."""
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    v = np.asarray(polyline, dtype=float)
    a, e = v[:-1], v[1:] - v[:-1]                                    # (S, 2)
    rel = p[:, None, :] - a[None]                                    # (P, S, 2)
    s = np.clip(np.sum(rel * e[None], axis=2) / np.sum(e * e, axis=1)[None], 0.0, 1.0)
    gap = rel - s[..., None] * e[None]
    dist = np.hypot(gap[..., 0], gap[..., 1])
    k = np.argmin(dist, axis=1)
    i = np.arange(len(p))
    cross = e[k, 0] * rel[i, k, 1] - e[k, 1] * rel[i, k, 0]
    return dist[i, k] * np.where(cross < 0, -1.0, 1.0)


def cubic_reward(d, c_r=0.00025) -> np.ndarray:
    """(..., 2): (r_left, r_right) = (−c_r·d³, +c_r·d³) of eq. (6.4)."""
    return wall_reward(d, c_r)


def condense_events(frames, k) -> np.ndarray:
    """(5, 8) event counts: |events| summed over the last ``k`` of the (T, 128, 128) frames
    (oldest first), the bottom 48 rows dropped, summed over 16×16 blocks."""
    enc = DVSEncoder(DVSEncoderParams(n_frames=int(k)))
    for f in np.asarray(frames):
        enc.add(f)
    return enc.counts()


# -- feedback ---------------------------------------------------------------------------------
def explain_11_1(got, expected, points, polyline):
    """11.1's feedback for two known mistakes: every sign flipped (the distances right, + on
    the right of travel) and no sign at all (|d| everywhere); ``None`` for anything else (the
    usual comparison then speaks)."""
    g = np.asarray(got, dtype=float)
    e = np.asarray(expected, dtype=float)
    if g.shape != e.shape or not np.all(np.isfinite(g)):
        return None
    lines = _to_lines(points, polyline)
    if lines is not None and np.allclose(np.abs(g), lines, rtol=1e-9, atol=1e-9) \
            and not np.allclose(np.abs(g), np.abs(e), rtol=1e-9, atol=1e-9):
        return (("the distances are those to the segments' infinite lines, not to the "
                 "segments: a point beyond a segment's end is nearer the line than the segment"),
                ("clip the projection to the segment, s = clip(((p − a)·(b − a)) / |b − a|², "
                 "0, 1), before taking the distance |p − a − s (b − a)|"))
    signed = np.abs(e) > 1e-9                          # points on the line have no sign
    if not signed.any() or not np.allclose(np.abs(g), np.abs(e), rtol=1e-9, atol=1e-9):
        return None
    if np.allclose(g[signed], -e[signed], rtol=1e-9, atol=1e-9):
        return (f"all {int(signed.sum())} signs are flipped: the distances are right, but "
                f"your + is on the right of the direction of travel",
                "the sign is that of the cross product (b − a) × (p − a) = "
                "e_x·(p_y − a_y) − e_y·(p_x − a_x) of the nearest segment a → b: positive "
                "when p lies on the left; (p − a) × (b − a), or the right-hand normal, gives "
                "the opposite sign")
    if np.all(g >= 0):
        return (f"the distances are right but carry no sign ({int((e < -1e-9).sum())} points "
                f"lie on the right of travel and need −)",
                "multiply the distance by the sign of the nearest segment's cross product "
                "(b − a) × (p − a): + on the left, − on the right")
    return None


def _to_lines(points, polyline):
    """|distance| of each point to the nearest of the polyline's segments taken as infinite
    lines (the projection not clipped): the answer of the slip "no clip" (``None`` when a
    segment has no length)."""
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    v = np.asarray(polyline, dtype=float)
    a, e = v[:-1], np.diff(v, axis=0)
    n = np.hypot(e[:, 0], e[:, 1])
    if not np.all(n > 0):
        return None
    rel = p[:, None, :] - a[None]
    cross = np.abs(e[None, :, 0] * rel[..., 1] - e[None, :, 1] * rel[..., 0]) / n[None]
    return cross.min(axis=1).reshape(np.shape(points)[:-1])


# -- cases ------------------------------------------------------------------------------------
def _zigzag(rng, n: int) -> np.ndarray:
    """A polyline of n vertices with segments of 2–6 m and turns of at most 80°."""
    heading = rng.uniform(-math.pi, math.pi)
    pts = [rng.uniform(-5.0, 5.0, 2)]
    for _ in range(n - 1):
        length = rng.uniform(2.0, 6.0)
        pts.append(pts[-1] + length * np.array([math.cos(heading), math.sin(heading)]))
        heading += rng.uniform(-1.4, 1.4)
    return np.array(pts)


def _near(rng, line: np.ndarray, n: int, spread: float) -> np.ndarray:
    """n points scattered within ``spread`` m of random points of the polyline."""
    seg = rng.integers(0, len(line) - 1, n)
    s = rng.uniform(0.0, 1.0, n)[:, None]
    base = line[seg] + s * (line[seg + 1] - line[seg])
    return base + rng.uniform(-spread, spread, (n, 2))


def _cases_11_1() -> list[Case]:
    rng = case_rng(1101)
    straight = np.array([[0.0, 0.0], [10.0, 0.0]])
    corner = np.array([[0.0, 0.0], [6.0, 0.0], [6.0, 6.0]])          # a left turn of 90°
    cases = [
        Case("one segment along x, points left (+y) and right (−y) of it",
             (np.array([[2.0, 1.5], [5.0, -2.0], [8.0, 0.3], [1.0, -0.1]]), straight)),
        Case("one segment, points beyond its ends (the nearest point is an end vertex)",
             (np.array([[-3.0, 1.0], [13.0, -4.0], [12.0, 0.5], [-1.0, -1.0]]), straight)),
        Case("a left turn: points inside the bend (left), outside it (right), in the middle of "
             "the segments", (np.array([[3.0, 1.0], [5.0, 2.5], [7.5, -1.5], [3.0, -2.0],
                                        [7.0, 3.0], [4.5, 4.0]]), corner)),
        Case("the same bend driven the other way: every sign flips",
             (np.array([[3.0, 1.0], [5.0, 2.5], [7.5, -1.5], [3.0, -2.0], [7.0, 3.0],
                        [4.5, 4.0]]), corner[::-1].copy())),
    ]
    maze = EightMaze()
    closed = np.vstack([maze.vertices, maze.vertices[:1]])
    pts = _near(rng, closed, 400, 3.0)
    inside = pts[np.abs(maze.signed_distance(pts)) < 2.4][:25]
    cases.append(Case(f"the eight maze's centre line (16 segments of 10 m, closed: the first "
                      f"vertex repeated at the end), {len(inside)} points in the corridor",
                      (inside, closed)))
    cases.append(Case("the eight maze driven in the negative direction (vertices reversed)",
                      (inside, closed[::-1].copy())))
    for _ in range(3):
        n = int(rng.integers(4, 8))
        line = _zigzag(rng, n)
        pts = _near(rng, line, int(rng.integers(8, 16)), 2.5)
        cases.append(Case(f"a random polyline of {n} vertices (turns up to 80°), {len(pts)} "
                          f"points near it", (pts, line)))
    return cases


def _cases_11_2() -> list[Case]:
    rng = case_rng(1102)
    return [
        Case("one distance, d = 1 m, c_r = 0.00025 (Table A.5): shape (2,)", (1.0,)),
        Case("d from −2.5 m to 2.5 m (across the corridor), c_r = 1",
             (np.linspace(-2.5, 2.5, 11), 1.0)),
        Case("d near the centre and near the walls, c_r = 0.00025",
             (np.array([-2.4, -1.0, -0.3, 0.0, 0.3, 1.0, 2.4]), 0.00025)),
        Case("negative distances only (the right of travel), c_r = 0.5",
             (-rng.uniform(0.1, 2.5, 6), 0.5)),
        Case("a (3, 4) array of random distances, c_r = 2: shape (3, 4, 2)",
             (rng.uniform(-2.5, 2.5, (3, 4)), 2.0)),
    ]


def _random_frames(rng, t: int) -> np.ndarray:
    """(t, 128, 128) int8 events, ON and OFF, denser on the left and towards the top."""
    rows = np.linspace(0.35, 0.05, 128)[:, None]
    cols = np.linspace(1.6, 0.2, 128)[None, :]
    p = rows * cols
    u = rng.random((t, 128, 128))
    on = u < p / 2
    off = (u >= p / 2) & (u < p)
    return on.astype(np.int8) - off.astype(np.int8)


def _maze_frames(t: int) -> np.ndarray:
    """(t, 128, 128) event frames of the head sliding forward 2 cm per frame and swaying in
    the maze with 2 m walls, rendered by the task's DVS (Table A.5; walls with a face,
    :func:`~snakelab.tasks.wall_following.wall_following_dvs`)."""
    maze = EightMaze()
    world = eight_maze(2.0)
    x, y, yaw = maze.start_pose(1)
    dvs = DVS(wall_following_dvs())
    out = []
    for j in range(t + 1):
        a = yaw + 0.15 * math.sin(0.6 * j)
        pose = (x + 0.02 * j * math.cos(yaw) - 0.8 * math.sin(yaw),      # 0.8 m left of
                y + 0.02 * j * math.sin(yaw) + 0.8 * math.cos(yaw), a)        # the centre line
        out.append(dvs.step(world, pose))
    return np.array(out[1:])


def _cases_11_3() -> list[Case]:
    rng = case_rng(1103)
    bottom = np.zeros((4, 128, 128), dtype=np.int8)
    bottom[:, 80:, :] = rng.choice(np.array([-1, 0, 1], dtype=np.int8), (4, 48, 128))
    cases = [
        Case("12 random frames, k = 10: the first two drop out", (_random_frames(rng, 12), 10)),
        Case("exactly 10 frames, k = 10", (_random_frames(rng, 10), 10)),
        Case("15 random frames, k = 3", (_random_frames(rng, 15), 3)),
        Case("one frame, k = 1", (_random_frames(rng, 1), 1)),
        Case("only 4 frames so far, k = 10: the sum of what there is", (_random_frames(rng, 4), 10)),
        Case("events only in the bottom 48 rows, which are cropped away: all zero", (bottom, 10)),
    ]
    frames = _maze_frames(14)
    cases.append(Case("14 DVS frames of the maze (the head sliding forward near the left wall), "
                      "k = 10", (frames, 10)))
    cases.append(Case("the same 14 maze frames, k = 5", (frames, 5)))
    return cases


EXERCISES = [
    Exercise(
        id="11.1", title="the signed distance to a polyline centre line", name="signed_distance",
        reference=signed_distance, cases=_cases_11_1, compare=close(1e-9, 1e-9), unit="m",
        explain=explain_11_1,
        hint="for every segment a→b project the point, clip the projection to the segment "
             "(s in [0, 1]) and measure the gap; take the smallest; its sign is the sign of the "
             "cross product (b − a) × (p − a) of that segment: + on the left of travel"),
    Exercise(
        id="11.2", title="the cubic reward (eq. 6.4)", name="cubic_reward",
        reference=cubic_reward, cases=_cases_11_2, compare=close(1e-9, 1e-15),
        hint="r_left = −c_r·d³ and r_right = +c_r·d³ keep the sign of d (d³, not d² or |d|³); "
             "stack them on a new last axis: shape d.shape + (2,), left first"),
    Exercise(
        id="11.3", title="condensing event frames into the 8×5 state", name="condense_events",
        reference=condense_events, cases=_cases_11_3, compare=close(0.0, 1e-9),
        hint="sum np.abs(frames[-k:]) over the frames (k frames, all when fewer), keep rows "
             "0–79 (drop the bottom 48), then cut the 80 × 128 image into 5 rows × 8 columns of "
             "16×16-pixel blocks and count the events in each (counts, not means); a reshape "
             "must keep each block's rows and columns apart from the block index"),
]
