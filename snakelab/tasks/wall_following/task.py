"""Wall following, the task: an event camera in the eight-shaped maze (thesis §6.5, Table A.5,
Table 6.1).

The task's content, apart from its controller (:mod:`snakelab.tasks.wall_following.control`).

**Description.** The planar snake runs laps of an eight-shaped corridor and must keep to its
middle, steered by what an event camera on its head sees of the walls.

- *The maze* (:func:`snakelab.sim2d.eight_maze`): 16 straight segments of 10 m with 45° turns,
  walls 5 m apart, a 160 m centre line; segment, corridor width, turn angle (180°/k), wall
  height and wall thickness are parameters (:class:`WallFollowingParams`). The centre line runs
  clockwise in the positive direction, so the *inner* wall (the island) is on the right of
  travel in the positive direction and on the left in the negative one.
- *The scene the DVS sees* (:func:`wall_following_dvs`): walls with a face (1 m squares,
  area-sampled so that squares finer than a pixel average out) on a plain floor, so that the
  events come from the whole face of a wall and the wall's height moves them up and down the
  frame (Fig. 6.24). The crop removes image rows 80–127 (the floor nearer than 0.6 m; the
  horizon of the level camera is row 64). The condensed events become rates normalised by
  the busiest block of the window (:data:`DEFAULT_ENCODING`, "window"): the thesis's "pixel
  values ... used to excite Poisson neurons to fire with the respective rate" (§6.5.4) read
  as an image normalised as §6.3.2 normalises the camera's. The plain scene with the fixed
  scale is the named variant ``"plain"`` (:data:`WALL_VARIANTS`;
  docs/conventions.md#wall-following).
- *The gait*: the thesis gives none for this task; the tracking task's
  (:func:`snakelab.tasks.common.tracking_gait`, 0.2 Hz, about 0.46 m/s), at a fixed frequency.

**Observation.** ``"events"`` (the DVS's int8 128×128 event frame of this step),
``"distance"``, the signed distance d of the head to the centre line (m, **positive on the
left of the direction of travel**: d = direction · :meth:`snakelab.sim2d.EightMaze.signed_distance`),
``"progress"`` (laps since the start, unwrapped), ``"lap_position"`` (the head's place along
the lap, [0, 1) from vertex 0 of the centre line, :meth:`~snakelab.sim2d.EightMaze.progress`:
the start pose sits at 1/32 of the thesis's maze, 31/32 going the other way), ``"head_pose"``,
``"time"``.

**Command.** The turning bias of the agonist–antagonist decoder (the gait's frequency fixed).

**Reward** (eq. 6.4, :func:`wall_reward`). r_left = −c_r·d³, r_right = +c_r·d³. Close to the
left wall (d > 0) the right output is rewarded; its spikes turn the snake right (output 0 turns
left, as in every snakelab decoder), away from the wall. The thesis words it with the other two
signs flipped — its d is positive towards the right wall ("during left turns ... closer to the
outer wall resulting in a negative distance", §6.5.6.1) and its right neuron turns left
(§6.5.5) — which is the same behaviour. **c_r is Table A.5's λ**: both are 0.00025, and the
reward is written into the dopamine once, n = λ·r; this module hands the network ±d³ and the
network's ``reward_factor`` is c_r. (Applying both, n = λ·c_r·d³, would leave at most 9·10⁻⁷
of dopamine even with the head at the wall, d = 2.4 m: over a thousand times less than the
tracking task's λ·|r| ≤ 0.0015.) With c_r once, n reaches 0.0035 at the wall and 0.00025 at
1 m: the cube keeps a corridor about the middle almost free of reward, as §6.5.3 intends.

**Start** (§6.5.5). Mid-way along segment 0, facing the direction of travel; the next episode
runs in the other direction.

**Episode end** (§6.5.5). The head leaves the corridor. The thesis's "deviation distance of
0.25 m" cannot be the threshold: its own trained controller runs at mean errors of 0.25–0.41 m
(Table 6.1) and finishes every lap. It reads as the wall — the robot is reset "once it hits the
wall in either side" — and "0.25 m" as a slip for 2.5 m, half the 5 m corridor (the thesis's
Fig. 6.22 also shows weights below its own W_min = −1000, so its numbers are not all
consistent). So by default the head leaves the corridor when it touches a wall (a physics
contact of module 0), or when its centre passes a wall's face, |d| ≥ width/2 − thickness/2
(2.45 m: half the corridor width, 2.5 m, less half the wall; a safety net, the wall stops the
head first). A reset at |d| ≥ 2.5 m alone could never fire: the head's centre gets no closer to
a wall's centre line than (thickness + module width)/2 = 0.1 m, and less close still when it
meets the wall at an angle. ``reset_distance`` sets a distance instead (0.25 for the thesis's
literal reading). Episodes also end when a lap is finished (the head crosses the finish line —
the start line, mid-way along segment 0 — after a whole lap), when the snake turns back (its
lap progress falls 10 % of a lap behind its best), when it stalls (less than 1 m of progress in
30 s: e.g. circling in place, which a network that learned one turn only does) or at the step
limit.

**Parameters.** :class:`WallFollowingParams`.

**Metrics** per episode (Table 6.1): the mean signed distance, the mean |d| ("error"), the
length of the covered track (the head's raw path, ``path_length``: :data:`TABLE_LENGTH`; the
path averaged over one gait period is ``track_length``), whether the lap was finished, the
steps.
Table 6.1's "mean" counts towards the inner wall as positive (the thesis's sign);
:attr:`~snakelab.tasks.wall_following.WallFollowingEvaluation.mean_inner` gives it in that
sign.

Units: SI and rad.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from snakelab import _validate as check
from snakelab.sim2d.scenes import check_maze_walls, check_walls
from snakelab.tasks.runner import SceneTask

__all__ = ["DEFAULT_ENCODING", "DEFAULT_SCENE", "ERROR_FACTOR", "FACE_STRIPE", "LENGTH_TOLERANCE",
           "PATHWAY", "PLAIN_SHADING_CHANGES", "TABLE_LENGTH", "THESIS_TABLE_6_1", "WALL_SCENES",
           "WALL_VARIANTS", "WallFollowing",
           "WallFollowingParams", "body_width", "check_walls", "track_length",
           "wall_following_dvs", "wall_reward"]

#: Name of the task's pathway (and its reward) in the controller stack.
PATHWAY = "wall-following"

#: Table 6.1's "length of the covered track" is the head's raw path (``"head"``; the other
#: reading, ``"head_period"``, averages it over one gait period, :func:`track_length`). On a
#: lap driven along the centre line (:mod:`snakelab.tasks.wall_following.reference`) the raw head path is
#: 2–6 % over the 160 m centre line, as the thesis's 169.48 m (mean 0.005 m) is; the averaged
#: path, the centre of mass's and the middle module's are not (docs/conventions.md#wall-following).
TABLE_LENGTH = "head"

#: Table 6.1: wall height (m) -> (mean, error, length) in m; the mean counts towards the inner
#: wall as positive.
THESIS_TABLE_6_1 = {0.5: (0.258, 0.414, 163.75), 1.0: (0.217, 0.280, 163.42),
                    1.5: (-0.008, 0.253, 170.56), 2.0: (0.005, 0.263, 169.48),
                    2.5: (-0.019, 0.291, 170.55), 3.0: (-0.080, 0.359, 172.21)}

#: R12's criterion at each height (issue 23): a finished lap with an error of at most
#: ERROR_FACTOR × Table 6.1's and a length within ± LENGTH_TOLERANCE of Table 6.1's.
ERROR_FACTOR = 1.25
LENGTH_TOLERANCE = 0.05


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
    from snakelab.tasks.common import tracking_gait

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
    position (the average starts and ends half a window inside the path). Not Table 6.1's
    reading (:data:`TABLE_LENGTH`): on a lap along the centre line it comes out 1–3 % short of
    the 160 m, where the thesis's lap is 6 % over (docs/conventions.md#wall-following).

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


#: The wall-following scene's wall faces: squares of this size (m) on the walls, area-sampled
#: (:attr:`~snakelab.sim2d.CameraParams.texture_filter`), on a plain floor.
FACE_STRIPE = 1.0

#: The scenes the task's event camera can see (:func:`wall_following_dvs`).
WALL_SCENES = ("faces", "plain", "textured", "floor")
#: The task's scene (docs/conventions.md#wall-following).
DEFAULT_SCENE = "faces"
#: The task's encoding of the condensed events (:attr:`snakelab.coding.DVSEncoderParams.
#: normalise`; docs/conventions.md#wall-following).
DEFAULT_ENCODING = "window"
#: Named variants of the scene and the encoding: name -> (scene, encoding). ``"faces"`` is the
#: task's reading, ``"plain"`` snakelab 0.2's (plain walls, Table A.5's counts on the package's
#: fixed scale), kept so that R12 shows what the walls' faces and the encoding change.
WALL_VARIANTS = {"faces": ("faces", "window"), "plain": ("plain", "fixed")}


def wall_following_dvs(scene: str | None = None, *, plain: bool | None = None, **changes):
    """The task's event camera: 128×128 (Table A.5) on the head camera of §6.3, drawing one of
    :data:`WALL_SCENES` (docs/conventions.md#wall-following):

    - ``"faces"`` (the default, :data:`DEFAULT_SCENE`): walls with a face, squares of :data:`FACE_STRIPE` m, area-sampled
      so that squares finer than a pixel average out (a still camera sees still walls), on a
      plain floor. Events come from the whole face of a wall, so the wall's height moves them
      up and down the frame, as Fig. 6.24 shows ("DVS events in the top of the frame in case
      of scenario_3 or missing events in the middle area of the frame in case of
      scenario_0_5", §6.5.6.1).
    - ``"plain"``: plain walls and a plain floor (:data:`PLAIN_SHADING_CHANGES`): events from
      the walls' top edges and corners only.
    - ``"floor"``: the walls of ``"faces"`` on the camera's 1 m checkerboard floor, the floor
      area-sampled too (its squares average out to grey where they are finer than a pixel).
    - ``"textured"``: the camera's default scene of the other tasks (0.5 m squares, point
      sampled, the floor's checkerboard): the far walls' squares flicker in the row just above
      the horizon and saturate the fixed-scale inputs.

    Args:
        scene: one of :data:`WALL_SCENES` (default :data:`DEFAULT_SCENE`).
        plain: the older switch: ``True`` is ``"plain"``, ``False`` ``"textured"``.
        changes: more :class:`~snakelab.sim2d.DVSSensorParams` fields (e.g. ``threshold``).
    """
    from dataclasses import replace

    from snakelab.sim2d import CameraParams, DVSSensorParams
    from snakelab.sim2d.camera import Shading

    if plain is not None:
        if not isinstance(plain, bool):
            raise TypeError(f"plain must be a bool, got {plain!r}")
        if scene is not None:
            raise ValueError(f"give scene or plain, not both (scene={scene!r}, plain={plain!r})")
        scene = "plain" if plain else "textured"
    scene = DEFAULT_SCENE if scene is None else scene
    if scene not in WALL_SCENES:
        raise ValueError(f"scene must be one of {WALL_SCENES}, got {scene!r}")
    if scene == "plain":
        camera = CameraParams(shading=Shading(**PLAIN_SHADING_CHANGES))
    elif scene == "faces":
        camera = CameraParams(shading=Shading(floor_haze_depth=PLAIN_SHADING_CHANGES[
            "floor_haze_depth"]), stripe=FACE_STRIPE, texture_filter="area")
    elif scene == "floor":
        camera = CameraParams(stripe=FACE_STRIPE, texture_filter="area")
    else:
        camera = CameraParams()
    params = DVSSensorParams(camera=camera)
    return replace(params, **changes) if changes else params


def _scene_name(dvs) -> str:
    """The name in :data:`WALL_SCENES` of an event camera :func:`wall_following_dvs` makes,
    or ``"custom"``."""
    return next((k for k in WALL_SCENES if wall_following_dvs(k) == dvs), "custom")


@dataclass(frozen=True)
class WallFollowingParams:
    """Parameters of the wall-following task (thesis §6.5, Table A.5).

    Attributes:
        wall_height: m (training: 2; evaluation 0.5–3, Table 6.1).
        segment: m, length of each straight segment (10; the maze has 2k + 8 of them for
            turn = 180°/k: 16 at the thesis's 45°).
        width: m, distance between the walls' centre lines (5); at most segment / 1.5, and
            narrow enough for ``turn`` that neither wall crosses itself (:func:`check_walls`).
        thickness: m, wall thickness (0.1).
        turn: rad, the angle between two segments (the thesis's 45°); 180°/k for an integer
            k in [4, 180] (45°, 36°, 30°, … 1°), so that the maze closes (:class:`snakelab.sim2d.EightMaze`)
            and its walls do not cross: at 90° the centre line runs over itself and at 60° its
            two halves touch at the start, so the walls cross at any width.
        direction: +1 or −1, the direction of travel of the first episode.
        alternate: switch the direction at every reset (§6.5.5).
        reset_distance: m, |d| at which the head counts as out of the corridor; ``None``: the
            head touching a wall, or |d| ≥ width/2 − thickness/2 (module docstring).
        max_steps: the step limit of an episode (15,000 = 750 s, about two laps' time).
        stall_steps: an episode ends when the head progressed less than 1 m along the centre
            line in this many steps (600 = 30 s).
        control_period: s (Table A.2: 0.05).
        dvs: the event camera (128×128, Table A.5; default :func:`wall_following_dvs`: walls
            with a face on a plain floor, docs/conventions.md#wall-following).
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
        check_maze_walls(self.maze())
        if (self.direction not in (1, -1) or isinstance(self.direction, (bool, np.bool_))
                or not isinstance(self.direction, (int, np.integer))):
            raise ValueError(f"direction must be the whole number +1 or -1, got "
                             f"{self.direction!r}")
        object.__setattr__(self, "direction", int(self.direction))
        if not isinstance(self.alternate, (bool, np.bool_)):        # as TrackingParams takes
            raise TypeError(f"alternate must be a bool, got {self.alternate!r}")
        object.__setattr__(self, "alternate", bool(self.alternate))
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

    def maze(self):
        """The maze's centre line (:class:`~snakelab.sim2d.EightMaze`) of these parameters."""
        from snakelab.sim2d import EightMaze

        return EightMaze(self.segment, self.width, self.turn)

    def world(self):
        """The maze's walls as a world (:func:`~snakelab.sim2d.scenes.eight_maze`), without a
        snake."""
        from snakelab.sim2d import eight_maze

        return eight_maze(self.wall_height, self.segment, self.width, self.thickness, self.turn)

    def __repr__(self) -> str:
        # the generated repr printed the whole event camera (about 900 characters)
        scene = repr(_scene_name(self.dvs))
        return (f"WallFollowingParams(wall_height={self.wall_height:g}, segment={self.segment:g}, "
                f"width={self.width:g}, thickness={self.thickness:g}, "
                f"turn={math.degrees(self.turn):.6g}°, direction={self.direction:+d}, "
                f"alternate={self.alternate}, reset_distance={self.reset_distance!r}, "
                f"max_steps={self.max_steps}, stall_steps={self.stall_steps}, "
                f"control_period={self.control_period:g}, dvs={scene})")


class WallFollowing(SceneTask):
    """The wall-following task of thesis §6.5 on the planar snake (module docstring: its
    observation, reward, start and episode end).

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
        from snakelab.sim2d import DVS, SnakeParams

        self.params = p = params if params is not None else WallFollowingParams()
        if not isinstance(p, WallFollowingParams):
            raise TypeError(f"params must be WallFollowingParams, got {type(p).__name__}")
        snake = snake if snake is not None else SnakeParams()
        check.instance("snake", snake, SnakeParams)
        if gait is not None:
            from snakelab.gait import SlitheringParams

            check.instance("gait", gait, SlitheringParams)
        self.maze = p.maze()                                   # its walls: checked by p
        free = p.width - p.thickness
        need = body_width(gait, snake)
        from snakelab.tasks.common import tracking_gait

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
        else:                       # the maze's own start, in every direction an episode takes
            for d in ((p.direction, -p.direction) if p.alternate else (p.direction,)):
                self._check_start(self.maze.start_pose(d), d, given=False)
        self.dvs = DVS(p.dvs)
        self._direction = p.direction
        self.episodes_started = 0
        super().__init__(self._world, sensors={}, control_period=p.control_period, snake=snake)

    # -- episodes ------------------------------------------------------------------------------
    def _check_start(self, pose, direction: int, given: bool = True) -> None:
        """The head and the straight body behind it must lie inside the corridor (``given``:
        the pose is the caller's ``head_pose``, else the maze's start pose)."""
        x, y, yaw = pose
        length, n = self._module
        back = np.arange(n)[:, None] * length * np.array([[math.cos(yaw), math.sin(yaw)]])
        d = direction * self.maze.signed_distance(np.array([x, y]) - back)
        worst = int(np.argmax(np.abs(d)))
        if abs(d[worst]) >= self._inside:
            part = "the head" if worst == 0 else f"module {worst} of the body"
            what = (f"head_pose {tuple(map(float, pose))!r}" if given else
                    f"the maze's start pose in direction {direction:+d} (mid-segment 0: the "
                    f"segment of {self.params.segment:g} m is too short for the body, or the "
                    f"corridor too narrow; give a longer segment, fewer modules or head_pose)")
            raise ValueError(f"{what} puts {part} {abs(d[worst]):.3g} m from the centre line, "
                             f"outside the corridor (|d| < {self._inside:.3g} m)")

    def _world(self):
        p = self.params
        world = p.world()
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
                           middle_path=0.0, last_mid=None,
                           p_last=float(self.maze.progress(xy, self._direction)), laps=0.0,
                           best=0.0, stall_ref=(0, 0.0), d=[], xy=[])
        return world

    def __repr__(self) -> str:
        p = self.params
        scene = _scene_name(p.dvs)
        return (f"WallFollowing(wall_height={p.wall_height:g} m, {len(self.maze.vertices)} "
                f"segments of {p.segment:g} m, turn {math.degrees(p.turn):g}°, width "
                f"{p.width:g} m, centre line {self.maze.length:g} m, direction "
                f"{self._direction:+d}{' alternating' if p.alternate else ''}, scene {scene!r}, "
                f"episodes started {self.episodes_started})")

    # -- reading ------------------------------------------------------------------------------
    def observe(self, body) -> dict[str, Any]:
        pose = body.head_pose
        xy = np.asarray(pose[:2])
        st = self._stats
        d = float(self._direction * self.maze.signed_distance(xy))
        p = float(self.maze.progress(xy, self._direction))
        return {"time": body.time, "head_pose": pose, "events": self.dvs.step(body.world, pose),
                "distance": d, "progress": st["laps"] + ((p - st["p_last"] + 0.5) % 1.0 - 0.5),
                "lap_position": p}

    def rewards(self, body, observation) -> dict[str, Any]:
        # ±d³: the network's reward_factor λ is eq. 6.4's c_r (module docstring)
        return {PATHWAY: wall_reward(observation["distance"], 1.0)}

    def termination(self, body, observation) -> str | None:
        st = self._stats
        step = round(body.time / self.params.control_period)
        head_hit = self.reset_on_contact and any(m == 0 for m, _ in body.world.touching)
        if head_hit or abs(observation["distance"]) >= self.reset_distance:
            return "left the corridor"
        if st["laps"] >= 1.0:
            return "lap finished"
        if st["laps"] < st["best"] - 0.1:
            return "turned back"
        if step - st["stall_ref"][0] >= self.params.stall_steps:
            return "stalled"
        if step >= self.params.max_steps:
            return "step limit"
        return None

    def metrics(self, record, body) -> dict[str, Any]:
        """Per episode: ``mean_distance`` and ``mean_abs_distance`` (m, d + left of travel),
        ``mean_inner`` (m, the mean towards the inner wall, Table 6.1's sign),
        ``path_length`` (m, the head's path, wiggle included: Table 6.1's length,
        :data:`TABLE_LENGTH`), ``track_length`` (m, :func:`track_length` of the head's path
        over one gait period), ``middle_path`` (m, the middle module's path),
        ``finished`` (the lap), ``laps`` (progress, unwrapped), ``direction``, ``steps`` and
        ``distance`` (d at every control step)."""
        st = self._stats
        n = max(st["n"], 1)
        mean = st["sum_d"] / n if st["n"] else math.nan
        return {"mean_distance": mean, "mean_abs_distance": st["sum_abs"] / n if st["n"] else math.nan,
                "mean_inner": -self._direction * mean, "path_length": st["path"],
                "middle_path": st["middle_path"],
                "track_length": track_length(np.asarray(st["xy"]).reshape(-1, 2),
                                             self.track_window),
                "finished": record.termination == "lap finished", "laps": st["laps"],
                "direction": self._direction, "steps": record.steps,
                "distance": np.asarray(st["d"])}

    # -- bookkeeping ----------------------------------------------------------------------------
    def after_observe(self, body, observation) -> None:
        st = self._stats
        xy = np.asarray(observation["head_pose"][:2])
        d = observation["distance"]
        st["laps"] = observation["progress"]
        st["p_last"] = observation["lap_position"]
        st["best"] = max(st["best"], st["laps"])
        st["path"] += float(np.hypot(*(xy - st["last_xy"])))
        st["last_xy"] = xy.copy()
        mid = body.world.snake.positions[(self._module[1] - 1) // 2]
        if st["last_mid"] is not None:
            st["middle_path"] += float(np.hypot(*(mid - st["last_mid"])))
        st["last_mid"] = mid
        st["sum_d"] += d
        st["sum_abs"] += abs(d)
        st["n"] += 1
        st["d"].append(d)
        st["xy"].append(xy.copy())

    def before_step(self, body, observation) -> None:
        st = self._stats
        body.world.clear_contacts()                # the log would grow; touching stays live
        step = round(body.time / self.params.control_period)
        if (st["laps"] - st["stall_ref"][1]) * self.maze.length >= 1.0:
            st["stall_ref"] = (step, st["laps"])
