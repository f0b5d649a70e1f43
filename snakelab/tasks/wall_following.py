"""Wall following with an event camera in the eight-shaped maze (thesis §6.5, Table A.5, Table 6.1).

The loop of Fig. 6.1 with one pathway (Fig. 6.21), every 50 ms (Table A.2):

    DVS 128×128 on the head ─► crop the bottom 48 rows ─► 128×80 ─► sum-pooled to 8×5 ─► the
    sum of the last 10 event frames ─► Poisson rates (300 Hz max) ─► all-to-all R-STDP ─►
    2 LIF outputs ─► agonist–antagonist decoder ─► turning bias C (radius in [1, 25] m) ─► CPG

- **The maze** (:func:`snakelab.sim2d.eight_maze`): 16 straight segments of 10 m with 45°
  turns, walls 5 m apart, a 160 m centre line; segment, corridor width, turn angle (180°/k),
  wall height and wall thickness are parameters (:class:`WallFollowingParams`). The centre
  line runs clockwise in the positive direction, so the *inner* wall (the island) is on the
  right of travel in the positive direction and on the left in the negative one.
- **The scene the DVS sees** (:func:`wall_following_dvs`): plain walls and a plain floor, so
  that the events come from the walls' edges and corners. The crop removes image rows 80–127
  (the floor nearer than 0.6 m; the horizon of the level camera is row 64). With the textured
  scene of the other tasks the network does not learn (docs/conventions.md#wall-following).
- **Signed distance** d of the head to the centre line: **positive on the left of the
  direction of travel** (d = direction · :meth:`snakelab.sim2d.EightMaze.signed_distance`).
- **Reward** (eq. 6.4): r_left = −c_r·d³, r_right = +c_r·d³ (:func:`wall_reward`). Close to
  the left wall (d > 0) the right output is rewarded; its spikes turn the snake right (output 0
  turns left, as in every snakelab decoder), away from the wall. The thesis words it with the
  other two signs flipped — its d is positive towards the right wall ("during left turns ...
  closer to the outer wall resulting in a negative distance", §6.5.6.1) and its right neuron
  turns left (§6.5.5) — which is the same behaviour. **c_r is Table A.5's λ**: both are
  0.00025, and the reward is written into the dopamine once, n = λ·r; this module hands the
  network ±d³ and the network's ``reward_factor`` is c_r. (Applying both, n = λ·c_r·d³,
  would leave at most 9·10⁻⁷ of dopamine even with the head at the wall, d = 2.4 m: over a
  thousand times less than the tracking task's λ·|r| ≤ 0.0015.) With c_r once, n reaches
  0.0035 at the wall and 0.00025 at 1 m: the cube keeps a corridor about the middle almost
  free of reward, as §6.5.3 intends.
- **Reset** (§6.5.5): an episode ends when the head leaves the corridor, and the next one starts
  in the other direction. The thesis's "deviation distance of 0.25 m" cannot be the threshold:
  its own trained controller runs at mean errors of 0.25–0.41 m (Table 6.1) and finishes every
  lap. It reads as the wall — the robot is reset "once it hits the wall in either side" — and
  "0.25 m" as a slip for 2.5 m, half the 5 m corridor (the thesis's Fig. 6.22 also shows
  weights below its own W_min = −1000, so its numbers are not all consistent). So by
  default the head leaves the corridor when it touches a wall (a physics contact of module 0),
  or when its centre passes a wall's face, |d| ≥ width/2 − thickness/2 (2.45 m: half the
  corridor width, 2.5 m, less half the wall; a safety net, the wall stops the head first). A
  reset at |d| ≥ 2.5 m alone could never fire: the head's centre gets no closer to a wall's
  centre line than (thickness + module width)/2 = 0.1 m, and less close still when it meets
  the wall at an angle. ``reset_distance`` sets a distance instead (0.25 for the thesis's
  literal reading). Episodes also end when a lap is finished (the head crosses the finish
  line — the start line, mid-way along segment 0 — after a whole lap), when the snake turns
  back (its lap progress falls 10 % of a lap behind its best), when it stalls (less than 1 m
  of progress in 30 s: e.g. circling in place, which a network that learned one turn only
  does) or at the step limit.
- **Metrics** per episode (Table 6.1): the mean signed distance, the mean |d| ("error"), the
  length of the track (:func:`track_length`: the head's path averaged over one gait period;
  the raw head path, wiggle included, is ``path_length``), whether the lap was finished, the
  steps. Table 6.1's "mean" counts
  towards the inner wall as positive (the thesis's sign); :attr:`WallFollowingEvaluation.
  mean_inner` gives it in that sign.
- **Gait**: the thesis gives none for this task; the tracking task's
  (:func:`snakelab.tasks.tracking.tracking_gait`, 0.2 Hz, about 0.46 m/s), at a fixed frequency.

Units: SI and rad; rates in Hz; weights in pA (NEST's units, as in :mod:`snakelab.snn`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from snakelab import _validate as check
from snakelab.tasks.runner import SceneTask

__all__ = ["PATHWAY", "PLAIN_SHADING_CHANGES", "SHIPPED_WALL_FOLLOWING", "THESIS_TABLE_6_1",
           "EventRateEncoder", "WallFollowing", "WallFollowingEvaluation", "WallFollowingParams",
           "WallFollowingTraining", "balance_weights", "body_width", "check_walls",
           "evaluate_wall_following", "load_shipped_wall_following", "load_wall_following",
           "save_wall_following", "track_length", "train_wall_following",
           "wall_following_baselines", "wall_following_dvs", "wall_following_network",
           "wall_following_stack", "wall_reward"]

#: Name of the task's pathway (and its reward) in the controller stack.
PATHWAY = "wall following"
#: The task name in saved-network files (:func:`save_wall_following`).
TASK = "wall following"

#: Table 6.1: wall height (m) -> (mean, error, length) in m; the mean counts towards the inner
#: wall as positive.
THESIS_TABLE_6_1 = {0.5: (0.258, 0.414, 163.75), 1.0: (0.217, 0.280, 163.42),
                    1.5: (-0.008, 0.253, 170.56), 2.0: (0.005, 0.263, 169.48),
                    2.5: (-0.019, 0.291, 170.55), 3.0: (-0.080, 0.359, 172.21)}


def wall_reward(d, c_r: float = 0.00025) -> np.ndarray:
    """Reward of eq. (6.4): (r_left, r_right) = (−c_r·d³, +c_r·d³).

    Args:
        d: signed distance(s) of the head to the centre line, m (+ left of travel).
        c_r: the scaling constant (thesis: 0.00025), ≥ 0.

    Returns:
        (..., 2): the left and the right output's reward.
    """
    c = check.real("c_r", c_r, 0.0, 1e6)
    x = check.array("d", d)
    r = c * x ** 3
    return np.stack([-r, r], axis=-1)


# --------------------------------------------------------------------------------------------
def _segments(poly: np.ndarray) -> np.ndarray:
    return np.stack([poly, np.roll(poly, -1, axis=0)], axis=1)          # (n, 2, 2) closed


def _crossings(s: np.ndarray, t: np.ndarray, same: bool) -> list[tuple[int, int]]:
    """Index pairs of segments of s and t that cross (proper crossings; with ``same``, the
    neighbours sharing a vertex are skipped)."""
    a, b = s[:, None, 0], s[:, None, 1]
    c, d = t[None, :, 0], t[None, :, 1]

    def orient(p, q, r):
        return (q[..., 0] - p[..., 0]) * (r[..., 1] - p[..., 1]) - (q[..., 1] - p[..., 1]) * (r[..., 0] - p[..., 0])

    hit = (orient(a, b, c) * orient(a, b, d) < 0) & (orient(c, d, a) * orient(c, d, b) < 0)
    if same:
        n = len(s)
        i, j = np.indices(hit.shape)
        hit &= (np.abs(i - j) > 1) & (np.abs(i - j) != n - 1)
        hit &= i < j
    return [tuple(map(int, k)) for k in np.argwhere(hit)]


def check_walls(left, right) -> None:
    """Check that two closed wall polygons make a corridor: neither crosses itself and they do
    not cross each other.

    Args:
        left, right: (n, 2) vertices of the closed left and right walls, m.

    Raises:
        ValueError: naming the wall and the segments that cross.
    """
    walls = {"left": check.array("left", left, (None, 2)),
             "right": check.array("right", right, (None, 2))}
    for name, w in walls.items():
        if len(w) < 3:
            raise ValueError(f"the {name} wall needs at least 3 vertices, got {len(w)}")
        x = _crossings(_segments(w), _segments(w), same=True)
        if x:
            raise ValueError(f"the {name} wall crosses itself (segments {x[0][0]} and {x[0][1]}): "
                             f"the corridor is too wide for its segments and turns")
    x = _crossings(_segments(walls["left"]), _segments(walls["right"]), same=False)
    if x:
        raise ValueError(f"the left and the right wall intersect (segments {x[0][0]} and "
                         f"{x[0][1]}): this maze has no corridor")


def body_width(gait=None, snake=None, n_phases: int = 24) -> float:
    """The width the snake sweeps while it slithers straight, m: the largest lateral spread of
    its module centres about their mean line over one gait period, plus one module width.

    Args:
        gait: a :class:`~snakelab.gait.SlitheringParams` (default the tracking gait).
        snake: the robot (:class:`~snakelab.sim2d.SnakeParams`; default robot).
        n_phases: phases of one period sampled.
    """
    from snakelab.gait import chain_pose, joint_angles
    from snakelab.sim2d import SnakeParams
    from snakelab.tasks.tracking import tracking_gait

    gait = gait if gait is not None else tracking_gait()
    snake = snake if snake is not None else SnakeParams()
    n = check.integer("n_phases", n_phases, lo=2)
    period = 2.0 * math.pi / gait.temporal_frequency if gait.temporal_frequency > 0 else 1.0
    widest = 0.0
    for t in np.linspace(0.0, period, n, endpoint=False) + 10.0 * period:   # past the ramp-up
        pos, _ = chain_pose((0.0, 0.0, 0.0), joint_angles(gait, t), snake.module_length)
        axis = pos[0] - pos[-1]
        axis /= max(np.hypot(*axis), 1e-12)
        lateral = (pos - pos.mean(axis=0)) @ np.array([-axis[1], axis[0]])
        widest = max(widest, float(lateral.max() - lateral.min()))
    return widest + snake.module_width


def track_length(xy, window: int) -> float:
    """The length of the track a slithering snake covers, m: the path of its head with the
    gait's lateral oscillation removed — the moving average of the head positions over
    ``window`` control steps (one gait period), its ends joined to the first and the last head
    position (the average starts and ends half a window inside the path). Table 6.1's
    lengths, 2–8 % over the 160 m centre line, are of such a track: the raw head path of the
    slithering snake is 1.3–1.5 times the centre line (docs/conventions.md#wall-following).

    Args:
        xy: (T, 2) head positions, m, one per control step.
        window: the moving average's length in steps (≥ 1; 1: the raw path).
    """
    p = check.array("xy", xy, (None, 2))
    n = check.integer("window", window, lo=1)
    if len(p) < 2:
        return 0.0
    if len(p) <= n or n == 1:
        return float(np.hypot(*np.diff(p, axis=0).T).sum())
    c = np.cumsum(np.vstack([np.zeros((1, 2)), p]), axis=0)
    sm = (c[n:] - c[:-n]) / n
    inner = float(np.hypot(*np.diff(sm, axis=0).T).sum())
    return inner + float(np.hypot(*(sm[0] - p[0])) + np.hypot(*(p[-1] - sm[-1])))


#: The wall-following scene's shading: plain walls (no texture squares) and a plain floor (the
#: checkerboard's weight exp(−z/(floor_haze_depth·max_depth)) is 0 at every depth, so the floor
#: is the uniform haze grey). The dark cap along the top edge, the shading by orientation and the
#: distance fog stay. docs/conventions.md#wall-following.
PLAIN_SHADING_CHANGES = {"texture_step": 0.0, "floor_haze_depth": 1e-9}


def wall_following_dvs(plain: bool = True, **changes):
    """The task's event camera: 128×128 (Table A.5) on the head camera of §6.3, drawing the
    scene with plain walls and a plain floor (:data:`PLAIN_SHADING_CHANGES`), so that the
    events come from the walls' edges and corners — what §6.5.2's crop is for ("we mainly focus
    on the events generated by the walls"). In the textured scene of the other tasks
    (``plain=False``) the far walls' fine texture flickers in the input row just above the
    horizon and the floor's checkerboard fires in the rows kept above the crop: a third to a
    half of the 8×5 inputs saturate, the outputs start near n_max, and R-STDP drives them into
    a silence it cannot leave (docs/conventions.md#wall-following).

    Args:
        plain: plain walls and floor (default) or the camera's textured default scene.
        changes: more :class:`~snakelab.sim2d.DVSSensorParams` fields (e.g. ``threshold``).
    """
    from dataclasses import replace

    from snakelab.sim2d import CameraParams, DVSSensorParams
    from snakelab.sim2d.camera import Shading

    if not isinstance(plain, bool):
        raise TypeError(f"plain must be a bool, got {plain!r}")
    camera = CameraParams(shading=Shading(**PLAIN_SHADING_CHANGES)) if plain else CameraParams()
    params = DVSSensorParams(camera=camera)
    return replace(params, **changes) if changes else params


# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class WallFollowingParams:
    """Parameters of the wall-following task (thesis §6.5, Table A.5).

    Attributes:
        wall_height: m (training: 2; evaluation 0.5–3, Table 6.1).
        segment: m, length of each of the 16 straight segments (10).
        width: m, distance between the walls' centre lines (5).
        thickness: m, wall thickness (0.1).
        turn: rad, the angle between two segments (the thesis's 45°); 180°/k for an integer
            k ≥ 2, so that the maze closes (:class:`snakelab.sim2d.EightMaze`).
        direction: +1 or −1, the direction of travel of the first episode.
        alternate: switch the direction at every reset (§6.5.5).
        reset_distance: m, |d| at which the head counts as out of the corridor; ``None``: the
            head touching a wall, or |d| ≥ width/2 − thickness/2 (module docstring).
        max_steps: the step limit of an episode (15,000 = 750 s, about two laps' time).
        stall_steps: an episode ends when the head progressed less than 1 m along the centre
            line in this many steps (600 = 30 s).
        control_period: s (Table A.2: 0.05).
        dvs: the event camera (128×128, Table A.5; default :func:`wall_following_dvs`: plain
            walls and a plain floor, docs/conventions.md#wall-following).
    """

    wall_height: float = 2.0
    segment: float = 10.0
    width: float = 5.0
    thickness: float = 0.1
    turn: float = math.pi / 4
    direction: int = 1
    alternate: bool = True
    reset_distance: float | None = None
    max_steps: int = 15_000
    stall_steps: int = 600
    control_period: float = 0.05
    dvs: Any = None

    def __post_init__(self) -> None:
        from snakelab.sim2d import DVSSensorParams

        check.real("wall_height", self.wall_height, 0.0, 100.0, lo_open=True, unit="m")
        check.real("segment", self.segment, 1.0, 1e3, unit="m")
        t = check.real("thickness", self.thickness, 0.0, 10.0, lo_open=True, unit="m")
        w, lo, hi = check.real("width", self.width, unit="m"), max(0.1, 4 * t), self.segment / 1.5
        if not lo <= w <= hi:
            raise ValueError(f"width must be in [{lo:g}, {hi:g}] m: at least 4 × the thickness "
                             f"({t:g} m) and at most the segment ({self.segment:g} m) / 1.5, so "
                             f"that neighbouring segments' walls stay apart; got {self.width!r}")
        from snakelab.sim2d import EightMaze

        EightMaze.turn_order(self.turn)                 # 180°/k, else a clear error
        if self.direction not in (1, -1) or isinstance(self.direction, bool):
            raise ValueError(f"direction must be +1 or -1, got {self.direction!r}")
        if not isinstance(self.alternate, bool):
            raise TypeError(f"alternate must be a bool, got {self.alternate!r}")
        if self.reset_distance is not None:
            check.real("reset_distance", self.reset_distance, 0.0, self.width / 2,
                       lo_open=True, unit="m")
        check.integer("max_steps", self.max_steps, lo=1)
        check.integer("stall_steps", self.stall_steps, lo=1)
        check.real("control_period", self.control_period, 0.0, 10.0, lo_open=True, unit="s")
        if self.dvs is None:
            object.__setattr__(self, "dvs", wall_following_dvs())
        elif not isinstance(self.dvs, DVSSensorParams):
            raise TypeError(f"dvs must be a DVSSensorParams, got {type(self.dvs).__name__}")

    def with_(self, **changes) -> "WallFollowingParams":
        """A copy with ``changes`` (checked again)."""
        from dataclasses import replace

        return replace(self, **changes)


class WallFollowing(SceneTask):
    """The wall-following task of thesis §6.5 on the planar snake.

    Observations: ``"events"`` (the DVS's int8 128×128 event frame of this step), ``"distance"``
    (d, m, + left of travel), ``"progress"`` (laps since the start, unwrapped), ``"head_pose"``.

    Args:
        params: :class:`WallFollowingParams`.
        snake: the robot's parameters (:class:`~snakelab.sim2d.SnakeParams`).
        gait: the gait whose swept width the corridor must leave room for (default the
            tracking gait).
        head_pose: a start pose (x, y, yaw) for every episode instead of the maze's (mid-way
            along segment 0, facing the direction of travel).

    Raises:
        ValueError: walls that intersect, a corridor narrower than the snake's swept width
            (:func:`body_width`), a start pose (head or body) outside the corridor.
    """

    def __init__(self, params: WallFollowingParams | None = None, snake=None, gait=None,
                 head_pose=None) -> None:
        from snakelab.sim2d import DVS, EightMaze, SnakeParams

        self.params = p = params if params is not None else WallFollowingParams()
        if not isinstance(p, WallFollowingParams):
            raise TypeError(f"params must be WallFollowingParams, got {type(p).__name__}")
        snake = snake if snake is not None else SnakeParams()
        check.instance("snake", snake, SnakeParams)
        self.maze = EightMaze(p.segment, p.width, p.turn)
        check_walls(*self.maze.walls())
        free = p.width - p.thickness
        need = body_width(gait, snake)
        from snakelab.tasks.tracking import tracking_gait

        g = gait if gait is not None else tracking_gait()
        period = 2.0 * math.pi / g.temporal_frequency if g.temporal_frequency > 0 else 0.0
        #: control steps of one gait period: the window of the track length's moving average
        self.track_window = max(1, int(round(period / p.control_period)))
        if free <= need:
            raise ValueError(f"width must leave the snake room: the corridor is {free:.3g} m wide "
                             f"between the walls (width {p.width:g} m − thickness "
                             f"{p.thickness:g} m), narrower than the {need:.3g} m the snake "
                             f"sweeps while it slithers")
        self.reset_distance = (p.reset_distance if p.reset_distance is not None else
                               p.width / 2 - p.thickness / 2)
        self.reset_on_contact = p.reset_distance is None
        self._inside = min(self.reset_distance, p.width / 2 - (p.thickness + snake.module_width) / 2)
        self._module = (snake.module_length, snake.n_modules)
        self._pose = None
        if head_pose is not None:
            pose = tuple(check.array("head_pose", head_pose, (3,)))
            self._check_start(pose, p.direction)
            self._pose = pose
        self.dvs = DVS(p.dvs)
        self._direction = p.direction
        self.episodes_started = 0
        super().__init__(self._world, sensors={}, control_period=p.control_period, snake=snake)

    # -- episodes ------------------------------------------------------------------------------
    def _check_start(self, pose, direction: int) -> None:
        """The head and the straight body behind it must lie inside the corridor."""
        x, y, yaw = pose
        length, n = self._module
        back = np.arange(n)[:, None] * length * np.array([[math.cos(yaw), math.sin(yaw)]])
        d = direction * self.maze.signed_distance(np.array([x, y]) - back)
        worst = int(np.argmax(np.abs(d)))
        if abs(d[worst]) >= self._inside:
            part = "the head" if worst == 0 else f"module {worst} of the body"
            raise ValueError(f"head_pose {tuple(map(float, pose))!r} puts {part} "
                             f"{abs(d[worst]):.3g} m from the centre line, outside the corridor "
                             f"(|d| < {self._inside:.3g} m)")

    def _world(self):
        from snakelab.sim2d import eight_maze

        p = self.params
        world = eight_maze(p.wall_height, p.segment, p.width, p.thickness, p.turn)
        world.extras["start_pose"] = self._pose or self.maze.start_pose(self._direction)
        world.extras["direction"] = self._direction
        return world

    @property
    def direction(self) -> int:
        """The direction of travel of the current episode, +1 or −1."""
        return self._direction

    def initialize_episode(self, rng):
        if self.episodes_started and self.params.alternate:
            self._direction = -self._direction
        if self._pose is not None:
            self._check_start(self._pose, self._direction)
        self.episodes_started += 1
        world = super().initialize_episode(rng)
        self.dvs.reset()
        xy = np.asarray(world.snake.head_pose[:2])
        self._stats = dict(sum_d=0.0, sum_abs=0.0, n=0, path=0.0, last_xy=xy.copy(),
                           p_last=float(self.maze.progress(xy, self._direction)), laps=0.0,
                           best=0.0, stall_ref=(0, 0.0), finished=False, d=[], xy=[])
        return world

    def observe(self, body) -> dict[str, Any]:
        pose = body.head_pose
        xy = np.asarray(pose[:2])
        st = self._stats
        d = float(self._direction * self.maze.signed_distance(xy))
        p = float(self.maze.progress(xy, self._direction))
        st["laps"] += (p - st["p_last"] + 0.5) % 1.0 - 0.5
        st["p_last"] = p
        st["best"] = max(st["best"], st["laps"])
        st["path"] += float(np.hypot(*(xy - st["last_xy"])))
        st["last_xy"] = xy.copy()
        st["sum_d"] += d
        st["sum_abs"] += abs(d)
        st["n"] += 1
        st["d"].append(d)
        st["xy"].append(xy.copy())
        return {"time": body.time, "head_pose": pose, "events": self.dvs.step(body.world, pose),
                "distance": d, "progress": st["laps"]}

    def rewards(self, body, observation) -> dict[str, Any]:
        # ±d³: the network's reward_factor λ is eq. 6.4's c_r (module docstring)
        return {PATHWAY: wall_reward(observation["distance"], 1.0)}

    def termination(self, body, observation) -> str | None:
        st = self._stats
        step = round(body.time / self.params.control_period)
        world = body.world
        head_hit = self.reset_on_contact and any(m == 0 for m, _ in world.touching)
        world.clear_contacts()                     # the log would grow; touching stays live
        if head_hit or abs(observation["distance"]) >= self.reset_distance:
            return "left the corridor"
        if st["laps"] >= 1.0:
            st["finished"] = True
            return "lap finished"
        if st["laps"] < st["best"] - 0.1:
            return "turned back"
        k0, l0 = st["stall_ref"]
        if (st["laps"] - l0) * self.maze.length >= 1.0:
            st["stall_ref"] = (step, st["laps"])
        elif step - k0 >= self.params.stall_steps:
            return "stalled"
        if step >= self.params.max_steps:
            return "step limit"
        return None

    def metrics(self, record, body) -> dict[str, Any]:
        """Per episode: ``mean_distance`` and ``mean_abs_distance`` (m, d + left of travel),
        ``mean_inner`` (m, the mean towards the inner wall, Table 6.1's sign),
        ``path_length`` (m, the head's path, wiggle included), ``track_length`` (m, Table 6.1's
        length: :func:`track_length` of the head's path over one gait period),
        ``finished`` (the lap), ``laps`` (progress, unwrapped), ``direction``, ``steps`` and
        ``distance`` (d at every control step)."""
        st = self._stats
        n = max(st["n"], 1)
        mean = st["sum_d"] / n if st["n"] else math.nan
        return {"mean_distance": mean, "mean_abs_distance": st["sum_abs"] / n if st["n"] else math.nan,
                "mean_inner": -self._direction * mean, "path_length": st["path"],
                "track_length": track_length(np.asarray(st["xy"]).reshape(-1, 2),
                                             self.track_window),
                "finished": st["finished"], "laps": st["laps"], "direction": self._direction,
                "steps": record.steps, "distance": np.asarray(st["d"])}


# --------------------------------------------------------------------------------------------
# the controller
# --------------------------------------------------------------------------------------------
class EventRateEncoder:
    """DVS event frames → input rates (§6.5.2): each control step adds the observation's event
    frame to a :class:`snakelab.coding.DVSEncoder` (the sum of the last 10 frames, the bottom
    48 rows cropped, sum-pooled to 5 rows × 8 columns) and returns its rates.

    Args:
        params: :class:`snakelab.coding.DVSEncoderParams` (Table A.5 by default).
        key: the observation entry holding the event frame.
    """

    def __init__(self, params=None, key: str = "events") -> None:
        from snakelab.coding import DVSEncoder, DVSEncoderParams

        if params is not None and not isinstance(params, DVSEncoderParams):
            raise TypeError(f"params must be DVSEncoderParams, got {type(params).__name__}")
        if not isinstance(key, str):
            raise TypeError(f"key must be the name of an observation entry (a str), got {key!r}")
        self.encoder = DVSEncoder(params if params is not None else DVSEncoderParams())
        self.key = key

    @property
    def params(self):
        return self.encoder.params

    @property
    def n_inputs(self) -> int:
        return self.params.grid[0] * self.params.grid[1]

    def reset(self, rng=None) -> None:
        self.encoder.reset()

    def encode(self, observation) -> np.ndarray:
        self.encoder.add(observation[self.key])
        return self.encoder.rates()


def wall_following_network(seed: int | np.random.Generator = 0, plastic: bool = True,
                           weights=None, grid=(5, 8)):
    """The R-STDP network of §6.5.4 with Table A.5's parameters: 40 Poisson inputs (8×5), all to
    all onto 2 LIF outputs (left, right; Table A.2), weights from U(200, 201) pA within
    [−1000, 10000] pA, λ = c_r = 0.00025, τ_n = 200 ms, τ_c = 1 s, A₊ = A₋ = 1.

    Args:
        seed: seed (or generator) of the initial weights and the Poisson inputs.
        plastic: ``False`` freezes the weights (evaluation, baselines).
        weights: (n_inputs, 2) weights instead of the random start (e.g. trained ones).
        grid: the input grid (rows, cols).
    """
    from snakelab.snn import RSTDPNetwork, RSTDPParams

    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(
        check.integer("seed", seed, lo=0))
    n = check.integer("grid rows", grid[0], lo=1) * check.integer("grid cols", grid[1], lo=1)
    stdp = RSTDPParams(W_min=-1000.0, W_max=10000.0, reward_factor=0.00025, tau_n=200.0,
                       tau_c=1000.0, A_plus=1.0, A_minus=1.0)
    w = (200.0, 201.0) if weights is None else check.array("weights", weights, (n, 2))
    return RSTDPNetwork(n, 2, stdp=stdp, w_init=w, rng=rng, plastic=plastic)


def balance_weights(grid=(5, 8), peak: float = 400.0) -> np.ndarray:
    """Hand-wired weights (pA, (n_inputs, 2)) that steer from the left/right event balance:
    the right output listens to the left half of the image and the left output to the right
    half, most strongly at the edges (:func:`snakelab.tasks.tracking.braitenberg_weights`
    crossed). A near wall on the left fills the left half with events and turns the snake right,
    away from it. The peak, 400 pA, keeps the outputs below saturation at the maze's event rates
    (about 15 of n_max = 25 spikes per step; at 2,500 pA, the tracking baseline's, both outputs
    fire near n_max and the balance is lost). Those rates are the textured scene's
    (``wall_following_dvs(plain=False)``), where it laps at 1.5–3 m walls; in the task's plain
    scene it gets 0.41 and 0.23 of a lap at 0.5 and 1 m walls and leaves at the first corner
    at 1.5–3 m (at 400, 1000 or 2500 pA alike; docs/conventions.md#wall-following)."""
    from snakelab.tasks.tracking import braitenberg_weights

    rows, cols = (check.integer("grid rows", grid[0], lo=1),
                  check.integer("grid cols", grid[1], lo=1))
    return braitenberg_weights((rows, cols), check.real("peak", peak, unit="pA"))[:, ::-1].copy()


def wall_following_baselines(seed: int = 0, grid=(5, 8), peak: float = 400.0) -> dict[str, Any]:
    """The two baselines, frozen: ``"hand-wired"`` (:func:`balance_weights`) and
    ``"untrained"`` (the initial U(200, 201) weights of ``seed``)."""
    return {"hand-wired": wall_following_network(seed, plastic=False, grid=grid,
                                                 weights=balance_weights(grid, peak)),
            "untrained": wall_following_network(seed, plastic=False, grid=grid)}


def wall_following_stack(network, *, learn: bool = True, gait=None,
                         encoder: EventRateEncoder | None = None):
    """The hierarchy of Fig. 6.1 for wall following, around ``network``: event frames →
    :class:`EventRateEncoder` → ``network`` → agonist–antagonist decoder → radius limit
    [1, 25] m (Table A.1) → the gradient CPG at the gait's fixed frequency (the tracking
    stack without its speed stage: there is no target to keep pace with).

    Args:
        network: anything with ``step(rates, reward) -> counts`` for 2 outputs (left, right).
        learn: pass the reward to the network (training) or not (evaluation).
        gait: the gait (default :func:`snakelab.tasks.tracking.tracking_gait`).
        encoder: the event encoder (default :class:`EventRateEncoder`).
    """
    from snakelab.control import CPGController
    from snakelab.gait import effective_length
    from snakelab.tasks.stack import ControllerStack, Pathway, SteeringDecoderStage
    from snakelab.tasks.tracking import RadiusLimit, tracking_gait

    gait = gait if gait is not None else tracking_gait()
    le = effective_length(gait.amplitude, gait.phase_lag, gait.n_joints, 0.35)
    return ControllerStack(
        CPGController(gait, follow_the_leader=False),
        pathways={PATHWAY: Pathway(encoder or EventRateEncoder(), network,
                                   SteeringDecoderStage(), learn=learn)},
        modulators=[RadiusLimit(le, gait.n_joints)])


# --------------------------------------------------------------------------------------------
# training and evaluation
# --------------------------------------------------------------------------------------------
@dataclass
class WallFollowingTraining:
    """The outcome of :func:`train_wall_following`.

    Attributes:
        network: the trained network (still plastic).
        episodes: per episode: ``start`` (training step), ``steps``, ``termination``,
            ``direction``, ``finished``, ``laps``, ``mean_distance``, ``mean_abs_distance``.
        weight_steps, weights: the training step of every stored weight matrix and the
            (K, n_inputs, 2) matrices (pA).
        seed: the seed.
        wall_seconds: wall-clock s of the training loop.
        control_period: s per step.
    """

    network: Any
    episodes: list[dict]
    weight_steps: np.ndarray
    weights: np.ndarray
    seed: int
    wall_seconds: float = math.nan
    control_period: float = 0.05

    @property
    def steps(self) -> int:
        return int(sum(e["steps"] for e in self.episodes))

    @property
    def real_time_factor(self) -> float:
        """Simulated s per wall-clock s of the training."""
        return self.steps * self.control_period / self.wall_seconds

    def laps_finished(self) -> dict[int, int]:
        """Direction -> number of laps finished in training."""
        out = {1: 0, -1: 0}
        for e in self.episodes:
            out[e["direction"]] += int(e["finished"])
        return out


def train_wall_following(steps: int = 30_000, seed: int = 0, *,
                         params: WallFollowingParams | None = None, network=None,
                         weights_every: int = 250, progress: bool = False,
                         encoder: EventRateEncoder | None = None, gait=None,
                         until_laps: int | None = None) -> WallFollowingTraining:
    """Train the wall-following network for ``steps`` control steps of 50 ms in the maze with
    2 m walls, episode after episode, the direction alternating at every reset (§6.5.5).

    Args:
        steps: the budget of control steps.
        seed: seed of everything random (weights, Poisson inputs).
        params: the task's parameters (default :class:`WallFollowingParams`: 2 m walls).
        network: a network to train further (default a fresh :func:`wall_following_network`).
        weights_every: store the weights every this many steps (≥ 1).
        progress: a progress bar.
        encoder: the event encoder (default :class:`EventRateEncoder`).
        gait: the gait (default the tracking gait).
        until_laps: stop once this many laps were finished in each direction.
    """
    import time

    from snakelab.tasks.record import RecordOptions
    from snakelab.tasks.runner import Environment, train

    steps = check.integer("steps", steps, lo=1)
    seed = check.integer("seed", seed, lo=0)
    every = check.integer("weights_every", weights_every, lo=1)
    params = params if params is not None else WallFollowingParams()
    rng = np.random.default_rng(seed)
    net = network if network is not None else wall_following_network(rng)
    env = Environment(WallFollowing(params, gait=gait),
                      wall_following_stack(net, learn=True, encoder=encoder, gait=gait),
                      record=RecordOptions(body=False, poses=False, stack=False,
                                           weights_every=every), seed=rng)
    until = None
    if until_laps is not None:
        need = check.integer("until_laps", until_laps, lo=1)

        def until(records) -> bool:
            done = {1: 0, -1: 0}
            for r in records:
                done[r.metrics["direction"]] += int(r.metrics["finished"])
            return min(done.values()) >= need

    t0 = time.perf_counter()
    records = train(env, steps, progress=progress, desc=TASK, until=until,
                    summary=lambda rec: {"laps": f"{rec.metrics['laps']:.2f}",
                                         "|d|": f"{rec.metrics['mean_abs_distance']:.2f}"})
    wall = time.perf_counter() - t0
    eps, w_steps, w_hist, start = [], [], [], 0
    for rec in records:
        m = rec.metrics
        eps.append({"start": start, "steps": rec.steps, "termination": rec.termination,
                    **{k: m[k] for k in ("direction", "finished", "laps", "mean_distance",
                                         "mean_abs_distance")}})
        w_steps += [start + int(round(t / params.control_period)) for t, _ in rec.weights]
        w_hist += [w[PATHWAY] for _, w in rec.weights]
        start += rec.steps
    w_steps.append(start)
    w_hist.append(np.array(net.weights))
    return WallFollowingTraining(net, eps, np.asarray(w_steps), np.asarray(w_hist), seed, wall,
                                 params.control_period)


@dataclass
class WallFollowingEvaluation:
    """One frozen-network lap attempt (:func:`evaluate_wall_following`).

    Attributes:
        record: the episode's :class:`~snakelab.tasks.record.TaskRecord`.
        wall_height: m.
        direction: +1 or −1.
        finished: whether the lap was finished.
        termination: why the run ended.
        mean: mean signed distance to the centre line, m (+ left of travel).
        mean_inner: the same towards the inner wall (Table 6.1's sign).
        error: mean |distance|, m.
        length: the track's length, m (Table 6.1's length, :func:`track_length`).
        steps: control steps run.
        laps: progress, in laps.
        head_path: the head's raw path, m.
    """

    record: Any
    wall_height: float
    direction: int
    finished: bool
    termination: str | None
    mean: float
    mean_inner: float
    error: float
    length: float
    steps: int
    laps: float
    head_path: float = math.nan

    def row(self) -> dict[str, Any]:
        """Table 6.1's row: mean (thesis's sign: towards the inner wall), error, length,
        finished."""
        return {"mean": self.mean_inner, "error": self.error, "length": self.length,
                "finished": self.finished}


def evaluate_wall_following(network, wall_height: float | None = None,
                            direction: int | None = None, seed: int = 0, *,
                            params: WallFollowingParams | None = None,
                            record_body: bool = False, gait=None,
                            encoder: EventRateEncoder | None = None,
                            sensors: tuple[str, ...] = ()) -> WallFollowingEvaluation:
    """Run a network without learning for one lap of the maze with walls ``wall_height`` m high.

    Args:
        network: a network (an :class:`~snakelab.snn.RSTDPNetwork` is evaluated through a
            fresh frozen copy of its weights, with Poisson inputs from ``seed``: evaluation never
            changes it, and the same seed gives the same run).
        wall_height: m (Table 6.1: 0.5, 1, 1.5, 2, 2.5, 3); ``None``: ``params``'s (default
            2 m).
        direction: +1 or −1; ``None``: ``params``'s (default +1).
        seed: seed of the Poisson inputs.
        params: the rest of the task (default :class:`WallFollowingParams`); a
            ``wall_height`` or ``direction`` given as an argument replaces its own.
        record_body: keep the physics record too (for animations).
        gait, encoder: as in :func:`wall_following_stack`.
        sensors: more observation entries to record (e.g. ``("events",)``).
    """
    from snakelab.snn import RSTDPNetwork
    from snakelab.tasks.record import RecordOptions
    from snakelab.tasks.runner import Environment

    base = params if params is not None else WallFollowingParams()
    params = base.with_(wall_height=base.wall_height if wall_height is None else wall_height,
                        direction=base.direction if direction is None else direction,
                        alternate=False)
    direction = params.direction
    if isinstance(network, RSTDPNetwork):       # a fresh frozen copy: the same seed, the same run
        network = RSTDPNetwork(network.n_inputs, network.n_outputs, lif=network.lif,
                               stdp=network.stdp, w_init=np.array(network.weights),
                               rng=np.random.default_rng(check.integer("seed", seed, lo=0)),
                               plastic=False)
    env = Environment(WallFollowing(params, gait=gait),
                      wall_following_stack(network, learn=False, gait=gait, encoder=encoder),
                      record=RecordOptions(body=record_body, sensors=("distance", *sensors)),
                      seed=check.integer("seed", seed, lo=0))
    rec = env.run(steps=params.max_steps)
    m = rec.metrics
    return WallFollowingEvaluation(rec, params.wall_height, direction, bool(m["finished"]),
                                   rec.termination or "step limit", float(m["mean_distance"]),
                                   float(m["mean_inner"]), float(m["mean_abs_distance"]),
                                   float(m["track_length"]), int(rec.steps), float(m["laps"]),
                                   float(m["path_length"]))


# -- saved networks --------------------------------------------------------------------------
def save_wall_following(path, network, *, seed: int | None = None, command: str = "",
                        extra: dict | None = None) -> None:
    """Save a trained wall-following network (:func:`snakelab.tasks.tracking.save_trained`
    with task ``"wall following"``)."""
    from snakelab.snn import RSTDPNetwork
    from snakelab.tasks.tracking import save_trained

    if not isinstance(network, RSTDPNetwork):
        raise TypeError(f"network must be an RSTDPNetwork (wall_following_network), got "
                        f"{type(network).__name__}")
    save_trained(path, network, task=TASK, seed=seed, command=command, extra=extra)


def load_wall_following(path, *, plastic: bool = False, seed: int = 0):
    """Load a network saved by :func:`save_wall_following`; returns (network, meta).

    Raises:
        FileNotFoundError, ValueError: as :func:`snakelab.tasks.tracking.load_trained`
            (e.g. a network saved for another task).
    """
    from snakelab.tasks.tracking import load_trained

    return load_trained(path, task=TASK, plastic=plastic, seed=seed)


#: The shipped trained network (``snakelab train wall-following``; data/README.md).
SHIPPED_WALL_FOLLOWING = Path(__file__).resolve().parents[2] / "data" / "wall_following_network.npz"


def load_shipped_wall_following(*, plastic: bool = False, seed: int = 0):
    """The shipped trained network, :data:`SHIPPED_WALL_FOLLOWING`, through
    :func:`load_wall_following`.

    Returns:
        (network, meta).

    Raises:
        FileNotFoundError: the file is not there (snakelab run outside its repository).
    """
    return load_wall_following(SHIPPED_WALL_FOLLOWING, plastic=plastic, seed=seed)
