"""Target tracking on the 3-D modular snake, the task (beyond the thesis; issue 24, §6.3 + ch. 7).

The planar task of §6.3 (:mod:`snakelab.tasks.tracking.task`) carried over to the MuJoCo snake
of chapter 7, which moves by the steered sidewinding gait
(:class:`snakelab.control.SteeredSidewindingController`; docs/conventions.md#tracking-3d).

**Description.** A red ball (a mocap body of :class:`snakelab.sim3d.Snake3D`: kinematic, no
contacts) moves along a track (:mod:`snakelab.tasks.tracks`, any function of time); the snake
starts with its head ``gap`` behind the ball, travelling towards it, and must keep it in view.
Sidewinding travels across the body, to its left, so the head camera is mounted turned by
+90° (``ModularSnakeParams(head_camera_yaw=π/2)``) and the head's two joints hold the head
along the body axis (head compensation): the camera then looks where the snake goes.

**Observation.** ``"mask"`` (the ball's pixels in the 64×64, 90° head camera: the red-target
mask of the rendered frame, or the analytic projection of the ball, ``sensor``), ``"image"``
(the frame, with ``sensor="render"``), ``"offset"`` d of eq. 6.2 (``None`` out of view),
``"distance"`` (m, camera to ball centre, from the ball's image area: ``distance_reading``),
``"target"`` (its true position), ``"true_distance"`` (m, head to ball), ``"head_pose"``,
``"time"``.

**Command.** The agonist–antagonist decoder's bias, turned into a curvature command of the
gait (:class:`~snakelab.tasks.tracking3d.control.CurvatureGait`), and a stand while the ball is
near and centred (:class:`~snakelab.tasks.tracking3d.control.StandCentred`).

**Reward.** As the planar task (eqs. 6.2–6.3): r = 2/(1 + e^{−γd}) − 1, −r to the left and +r
to the right output (:class:`~snakelab.tasks.common.OffsetTeacher`).

**Start.** The track's first point with the ball on it, the head ``gap`` behind it along the
direction the track leaves in, the body across that direction; each reset mirrors the track
(s = ±1) and, in training, turns the snake by U(−spread, spread).

**Episode end.** The ball out of view for ``lost_steps`` control steps, or the step limit.

**Parameters.** :class:`Tracking3DParams` (:data:`TRAINING_3D` for training).

Units: SI and rad.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from snakelab import _validate as check
from snakelab.tasks.common import OffsetTeacher, TargetEpisodes, target_readings
from snakelab.tasks.runner import ModularBody, Task
from snakelab.tasks.tracking.task import TrackingParams

__all__ = ["DISTANCE_READINGS", "FOLLOW_WINDOW", "GAIT_PACE", "SENSORS", "TEST_SHAPES", "TRAINING_3D", "Tracking3D",
           "Tracking3DParams", "check_track_3d", "pace_probes_3d", "scaled_shape_3d",
           "scaled_shapes_3d", "track_seconds", "training_sine_3d"]

#: m/s, the pace of the steered sidewinding gait with head compensation: the median speed of
#: its steering table's rows (:data:`snakelab.gait.STEERING_TABLE`), rounded down.
GAIT_PACE = 0.15

#: m, the stretch of track over which its curvature is judged (the start gap): the snake
#: follows the ball from about that far behind and so sees the track smoothed over it.
FOLLOW_WINDOW = 1.0

#: The head camera's two sensors: the MuJoCo frame's red mask, or the ball's projection.
SENSORS = ("render", "projection")

#: The two readings of the ball's distance from its image: ``"extent"``
#: (:func:`~snakelab.tasks.common.apparent_distance`, the planar tasks') or ``"area"``
#: (:func:`~snakelab.tasks.common.ball_distance`, corrected for the angle off the axis both ways).
DISTANCE_READINGS = ("extent", "area")


def training_sine_3d(side: int = 1):
    """The training sine of eq. 6.1 at the 3-D snake's scale: 0.1 m/s forward, A = 0.5 m,
    τ = 20 s (a 4 m wavelength, curvature ≤ 1.23/m, speed along the curve ≤ 0.13 m/s), after
    a 5 s straight run-in."""
    from snakelab.tasks.tracks import training_sine

    return training_sine(speed=0.1, amplitude=0.5, half_period=20.0, side=side)


#: The three test shapes of Fig. 6.4, in the order R10 runs them.
TEST_SHAPES = ("double sine", "zigzag", "ladder")


def track_seconds(track, default: float = 120.0) -> float:
    """s, how long a run along ``track`` lasts: a polyline's ``duration`` plus 5 s, else
    ``default`` (the sines never end; as :func:`snakelab.tasks.tracking.track_steps`)."""
    duration = getattr(track, "duration", None)
    return float(default) if duration is None else float(duration) + 5.0


def _sine_top_speed(speed: float, amplitude: float, half_period: float) -> float:
    """m/s, the largest speed along a sine of eq. 6.1 (:class:`~snakelab.tasks.tracks.SinePath`)."""
    return speed * math.sqrt(1.0 + (math.pi * amplitude / (speed * half_period)) ** 2)


def scaled_shape_3d(kind: str, *, side: int = 1, training=None, steering=None,
                  max_scale: float = 3.0):
    """A test shape of Fig. 6.4 scaled to the 3-D snake (docs/conventions.md#tracking-3d).

    **The rule** (fixed before any closed-loop run of it):

    1. As Fig. 6.4's shapes are drawn at the planar training sine's scale (its amplitude, its
       wavelength 2·v·τ, its run-in and forward speed v; the double sine at half the
       wavelength), the 3-D ones are drawn at ``training``'s (default
       :func:`training_sine_3d`: A = 0.5 m, 4 m, a 5 s = 0.5 m run-in, 0.1 m/s).
    2. Speed, by the pace: the ball moves at the training sine's forward speed, lowered where
       needed so that its top speed along the path is at most the training sine's top speed
       (0.127 m/s, under the gait's pace): the polylines move at v along the path; the double
       sine, at v, would move 1.46× faster along its curve, so its forward speed is lowered
       and its half period set to keep the half wavelength.
    3. Length, by the turning radius: every length of the shape (amplitude, wavelength, run-in)
       is multiplied by the smallest factor k in 1, 1.05, 1.10, … ≤ ``max_scale`` at which
       the shape and its mirror image pass :func:`check_track_3d` over the run
       (:func:`track_seconds`).

    Args:
        kind: one of :data:`TEST_SHAPES`.
        side: s = ±1, which way the first bend goes.
        training: the training sine (a :class:`~snakelab.tasks.tracks.SinePath`).
        steering: the gait's :class:`~snakelab.gait.SidewindingSteering` (default: with head
            compensation).
        max_scale: the largest length factor tried (≥ 1).

    Returns:
        The track (a :class:`~snakelab.tasks.tracks.SinePath` or
        :class:`~snakelab.tasks.tracks.PolylinePath`), with ``mirrored()``.

    Raises:
        ValueError: an unknown ``kind``, or a shape that no factor up to ``max_scale`` fits to
            the 3-D snake (the message gives the check's reason at ``max_scale``).
    """
    from snakelab.gait import SidewindingSteering
    from snakelab.tasks.tracks import SinePath, ladder_path, zigzag_path

    if kind not in TEST_SHAPES:
        raise ValueError(f"kind must be one of {TEST_SHAPES}, got {kind!r}")
    if side not in (1, -1):
        raise ValueError(f"side must be +1 or -1, got {side!r}")
    training = training if training is not None else training_sine_3d()
    check.instance("training", training, SinePath)
    steering = steering if steering is not None else SidewindingSteering(head_compensation=True)
    check.instance("steering", steering, SidewindingSteering)
    top = check.real("max_scale", max_scale, 1.0, 100.0)
    v, a, tau = training.speed, training.amplitude, training.half_period
    wavelength, run_in = 2.0 * v * tau, training.straight
    v_top = _sine_top_speed(v, a, tau)

    def shape(k: float):
        if kind == "double sine":
            half = k * wavelength / 4.0                   # m, half of the halved wavelength
            speed = min(v, v_top / math.sqrt(1.0 + (math.pi * a / (wavelength / 4.0)) ** 2))
            return SinePath(speed, k * a, half / speed, k * run_in * v / speed, side,
                            training.origin, training.heading)
        make = zigzag_path if kind == "zigzag" else ladder_path
        return make(speed=v, amplitude=k * a, wavelength=k * wavelength,
                    straight=k * run_in * v, side=side, origin=training.origin,
                    heading=training.heading)

    n = int(math.floor((top - 1.0) / 0.05 + 1e-9))
    reason = ""
    for i in range(n + 1):
        track = shape(1.0 + 0.05 * i)
        try:
            for t in (track, track.mirrored()):
                check_track_3d(t, track_seconds(t), steering)
        except ValueError as exc:
            reason = str(exc)
            continue
        return track
    raise ValueError(f"the {kind} at the training sine's scale (A = {a:g} m, wavelength "
                     f"{wavelength:g} m, {v:g} m/s) does not fit the 3-D snake even scaled up "
                     f"{top:g}× (max_scale): {reason}. Give a wider training sine or a larger "
                     f"max_scale")


def scaled_shapes_3d(side: int = 1, training=None, steering=None) -> dict:
    """The three test shapes of Fig. 6.4 at the 3-D scale (:func:`scaled_shape_3d`), by name."""
    return {kind: scaled_shape_3d(kind, side=side, training=training, steering=steering)
            for kind in TEST_SHAPES}


def pace_probes_3d(training=None, steering=None, max_scale: float = 3.0) -> dict:
    """The selection scenes of the 3-D speed stage (docs/conventions.md#tracking-3d), by name:
    ``(track, steps)``. The rule (fixed before any run of a candidate stage): the hand-made
    probes of the planar speed stage (:func:`snakelab.tasks.tracks.pace_probes`) carried to the
    3-D scale as :func:`scaled_shape_3d` carries Fig. 6.4's shapes, none of them one of R13's
    test shapes.

    - the 3-D training sine on both sides (2,400 steps each), which the planar sines at 0.3
      and 0.45 m/s become (their speed lowered to the training sine's);
    - every polyline probe (the two 90° corners at 0.45 m/s; at 0.3 m/s with a 25 s stop 5 m
      along; the two full circles of radius 2.5 m after a 3 m run-in, at 0.3 and 0.45 m/s)
      with its lengths × L = 4 m / 9 m (the ratio of the training sines' wavelengths 2·v·τ)
      and its speeds × 1/3 (of their forward speeds), lowered to the training sine's top
      speed along its path (0.127 m/s); the stop keeps its 25 s; then every length × the
      smallest k in 1, 1.05, … ≤ ``max_scale`` at which the probe and its mirror image pass
      :func:`check_track_3d`; run to its end plus 5 s (:func:`track_seconds`);
    - the ball standing still (1,200 steps).

    The planar sine at 0.15 m/s is left out: at the 3-D scale (0.05 m/s, the training sine's
    τ) it halves the wavelength, the geometry of the judged double sine.

    Args:
        training: the 3-D training sine (default :func:`training_sine_3d`).
        steering: the gait's :class:`~snakelab.gait.SidewindingSteering` (default: with head
            compensation), for the track check.
        max_scale: the largest length factor tried (≥ 1).
    """
    from snakelab.gait import SidewindingSteering
    from snakelab.tasks.tracks import PolylinePath, ProfiledPath, SinePath, training_sine

    training = training if training is not None else training_sine_3d()
    check.instance("training", training, SinePath)
    steering = steering if steering is not None else SidewindingSteering(head_compensation=True)
    check.instance("steering", steering, SidewindingSteering)
    top = check.real("max_scale", max_scale, 1.0, 100.0)
    planar = training_sine()
    length = training.speed * training.half_period / (planar.speed * planar.half_period)
    v_top = _sine_top_speed(training.speed, training.amplitude, training.half_period)

    def speed(v: float) -> float:
        return min(v * training.speed / planar.speed, v_top)

    corner = np.array([[0.0, 0.0], [6.0, 0.0], [6.0, 8.0], [12.0, 8.0]])

    def circles(v: float, k: float):
        a = np.linspace(0.0, 4.0 * math.pi, 241)
        r, run_in = 2.5 * k, 3.0 * k
        xy = np.stack([run_in + r * np.sin(a), r - r * np.cos(a)], axis=1)
        return PolylinePath(np.vstack([[0.0, 0.0], xy]), speed(v))

    def stop(k: float):
        v = speed(0.3)
        t = 5.0 * k / v
        return ProfiledPath(corner * k, [0.0, t, t + 0.01, t + 25.0, t + 25.01],
                            [v, v, 0.0, 0.0, v])

    makers = {"corners": lambda k: PolylinePath(corner * k, speed(0.45)),
              "corners, a stop": stop,
              "circles, slow": lambda k: circles(0.3, k),
              "circles, fast": lambda k: circles(0.45, k)}
    out = {"training sine +1": (training, 2_400), "training sine -1": (training.mirrored(), 2_400)}
    n = int(math.floor((top - 1.0) / 0.05 + 1e-9))
    for name, make in makers.items():
        for i in range(n + 1):
            track = make(length * (1.0 + 0.05 * i))
            try:
                for t in (track, track.mirrored()):
                    check_track_3d(t, track_seconds(t), steering)
            except ValueError:
                continue
            out[name] = (track, int(round(track_seconds(track) / 0.05)))
            break
        else:
            raise ValueError(f"the probe {name!r} does not fit the 3-D snake even scaled up "
                             f"{top:g}× (max_scale)")
    out["still"] = (ProfiledPath([[0.0, 0.0], [1.0, 0.0]], [0.0], [0.0]), 1_200)
    return out


def check_track_3d(track, duration: float, steering, dt: float = 0.05) -> None:
    """Check that the 3-D snake can follow ``track`` over ``duration`` s.

    - finite (x, y) of shape (T, 2);
    - its speed, averaged over 1 s, at most the gait's top speed (the fastest row of
      ``steering``'s table within its command range);
    - its curvature, the turn of its direction over every :data:`FOLLOW_WINDOW` of its length
      divided by that length, at most the gait's ``steering.max_curvature``.

    Raises:
        ValueError: naming the track, the time, the value found, the valid range and what to do.
    """
    from snakelab.gait import STEERING_TABLE, wrap_angle

    t = np.arange(0.0, duration + dt / 2, dt)
    try:
        xy = np.asarray(track(t), dtype=float)
    except Exception as exc:  # a user's function may fail in any way: say where
        raise ValueError(f"track(t) failed for t in [0, {duration:g}] s: {exc!r}") from exc
    if xy.shape != (t.size, 2) or not np.all(np.isfinite(xy)):
        raise ValueError(f"track(t) must return finite positions of shape ({t.size}, 2), got "
                         f"shape {xy.shape}")
    tab = STEERING_TABLE[steering.head_compensation]
    kmax = steering.max_curvature
    v_max = max(v for k, v in zip(tab["curvature"], tab["speed"]) if abs(k) <= kmax + 1e-9)
    w = max(1, int(round(1.0 / dt)))
    if t.size > w:
        v = np.hypot(*(xy[w:] - xy[:-w]).T) / (w * dt)
        if v.max() > v_max:
            # where it first goes too fast (the fastest moment of a track at one speed was
            # any time along it: "around t = 18.45 s" for a polyline at 0.3 m/s from t = 0)
            first = int(np.argmax(v > v_max))
            k = int(np.argmax(v))
            raise ValueError(f"track: the ball moves at up to {v[k]:.3g} m/s, from t = "
                             f"{t[first]:g} s on, "
                             f"faster than the 3-D snake's top speed {v_max:.3g} m/s (valid: "
                             f"[0, {v_max:.3g}] m/s, averaged over 1 s): slow the track down "
                             f"(e.g. speed={GAIT_PACE} m/s, the gait's pace)")
    seg = np.diff(xy, axis=0)
    ds = np.hypot(*seg.T)
    moving = ds > 1e-9
    if np.count_nonzero(moving) < 2:
        return
    s = np.concatenate([[0.0], np.cumsum(ds[moving])])[:-1]
    head = np.unwrap(np.arctan2(seg[moving, 1], seg[moving, 0]))
    j = np.searchsorted(s, s + FOLLOW_WINDOW)
    ok = j < s.size
    if not np.any(ok):
        return
    turn = np.abs(wrap_angle(head[j[ok]] - head[ok]))
    kappa = turn / (s[j[ok]] - s[ok])
    if kappa.max() > kmax:
        k = int(np.argmax(kappa))
        where = float(t[1:][moving][ok][k])
        raise ValueError(f"track: it turns with curvature {kappa[k]:.3g}/m (radius "
                         f"{1 / kappa[k]:.3g} m) over {FOLLOW_WINDOW:g} m from t = {where:g} s, "
                         f"tighter than the 3-D snake can turn (valid: curvature ≤ {kmax:.4g}/m, "
                         f"radius ≥ {1 / kmax:.3g} m): widen its bends or scale it up")


@dataclass(frozen=True)
class Tracking3DParams(TrackingParams):
    """Parameters of the 3-D tracking task: the planar task's
    (:class:`~snakelab.tasks.tracking.task.TrackingParams`: ``gamma``, ``lost_steps``,
    ``max_steps`` 1,500, ``control_period`` 0.05 s, which must equal the robot's control step,
    ``alternate``, ``start_heading_spread``) and the 3-D scene's.

    Attributes:
        gap: m, the head's start distance behind the ball.
        target_radius: m, the ball's radius.
        sensor: ``"render"`` (MuJoCo's off-screen frame, OpenGL needed) or ``"projection"``
            (the ball's pixels computed, :func:`snakelab.sim3d.render.ball_mask`).
        image_size: px, the square head camera's side (Fig. 6.3: 64).
        distance_reading: how ``"distance"`` is read from the mask, one of
            :data:`DISTANCE_READINGS` (``"extent"`` reads the 3-D camera's ball about 9 %
            short: docs/conventions.md#tracking-3d).
    """

    gap: float = 1.0
    target_radius: float = 0.1
    sensor: str = "render"
    image_size: int = 64
    distance_reading: str = "area"

    def __post_init__(self) -> None:
        super().__post_init__()
        check.real("gap", self.gap, 0.2, 5.0, unit="m")
        check.real("target_radius", self.target_radius, 0.01, 0.5, unit="m")
        if self.sensor not in SENSORS:
            raise ValueError(f"sensor must be one of {SENSORS}, got {self.sensor!r}")
        check.integer("image_size", self.image_size, lo=16, hi=480)
        if self.distance_reading not in DISTANCE_READINGS:
            raise ValueError(f"distance_reading must be one of {DISTANCE_READINGS}, got "
                             f"{self.distance_reading!r}")


class Tracking3D(TargetEpisodes, Task):
    """Target tracking on the 3-D modular snake (module docstring: observation, reward, start,
    episode end).

    Args:
        track: the ball's track, a callable t -> (x, y) or polyline vertices (default
            :func:`training_sine_3d`); with ``params.alternate`` it must have ``mirrored()``.
        params: :class:`Tracking3DParams`.
        robot: :class:`~snakelab.sim3d.ModularSnakeParams` (default: the thesis robot with the
            head camera turned to +90°).
        steering: the gait's :class:`~snakelab.gait.SidewindingSteering` (default: with head
            compensation), for the track check.

    Raises:
        ValueError: a track the snake cannot follow (:func:`check_track_3d`).
        RuntimeError: ``sensor="render"`` without a working OpenGL back end (the message says
            to install one or to take ``sensor="projection"``).
    """

    def __init__(self, track=None, params: Tracking3DParams | None = None, robot=None,
                 steering=None) -> None:
        from snakelab.gait import SidewindingSteering
        from snakelab.sim3d import ModularSnakeParams
        from snakelab.tasks.tracks import as_track

        self.params = params if params is not None else Tracking3DParams()
        check.instance("params", self.params, Tracking3DParams)
        self.robot = robot if robot is not None else ModularSnakeParams(head_camera_yaw=math.pi / 2)
        check.instance("robot", self.robot, ModularSnakeParams)
        self.steering = steering if steering is not None else SidewindingSteering(
            head_compensation=True)
        check.instance("steering", self.steering, SidewindingSteering)
        self.control_period = self.params.control_period
        if abs(self.control_period - self.robot.control_dt) > 1e-12:
            raise ValueError(f"params.control_period must equal the robot's control_dt "
                             f"{self.robot.control_dt:g} s, got {self.control_period!r} s")
        self.track = as_track(track) if track is not None else training_sine_3d()
        if self.params.alternate and not hasattr(self.track, "mirrored"):
            raise ValueError("params.alternate needs a track with mirrored() (a built-in track); "
                             "pass Tracking3DParams(alternate=False) for a plain function")
        duration = self.params.max_steps * self.params.control_period
        check_track_3d(self.track, duration, self.steering)
        if self.params.alternate:
            check_track_3d(self.track.mirrored(), duration, self.steering)
        if self.params.sensor == "render":
            from snakelab.sim3d import rendering_available

            if not rendering_available():
                raise RuntimeError("sensor='render' needs an off-screen OpenGL back end and none "
                                   "works here: install EGL (libegl1) or OSMesa (libosmesa6) with "
                                   "PyOpenGL, or take Tracking3DParams(sensor='projection')")
        self.teacher = OffsetTeacher(self.params.gamma)

    def __repr__(self) -> str:
        return (f"Tracking3D(track={self.track!r}, params={self.params!r}, "
                f"episodes_started={self.episodes_started})")

    def start_pose(self, track) -> tuple[np.ndarray, float]:
        """(head position (x, y), body heading) for ``track``: the head ``gap`` behind the
        ball's first point along the direction the track leaves it in
        (:func:`~snakelab.tasks.scenes.start_heading`), the body across it
        (sidewinding travels to the body's left: heading = direction − π/2)."""
        from snakelab.tasks.scenes import start_heading

        p0 = np.asarray(track(0.0), dtype=float)
        direction = start_heading(track, 60.0)      # the planar arena's rule, in its first 60 s
        head = p0 - self.params.gap * np.array([math.cos(direction), math.sin(direction)])
        return head, direction - math.pi / 2

    def initialize_episode(self, rng):
        from snakelab.sim3d import Snake3D

        self._next_episode(rng)
        track = self.track if self._side > 0 else self.track.mirrored()
        head, heading = self.start_pose(track)
        sim = Snake3D(self.robot, position=head, heading=heading + self._turn, record=False,
                      target=track, target_radius=self.params.target_radius)
        # no multisampling: the mask thresholds colours, and a 64×64 frame renders in about
        # half the time without it (docs/conventions.md#tracking-3d)
        sim.model.vis.quality.offsamples = 0
        self._clear_episode()
        return ModularBody(sim)

    def observe(self, body) -> dict[str, Any]:
        sim, n = body.sim, self.params.image_size
        pose = body.head_pose
        obs: dict[str, Any] = {"time": body.time, "head_pose": pose}
        if self.params.sensor == "render":
            from snakelab.sim2d import red_mask

            image = sim.render("head", width=n, height=n).astype(np.float32) / np.float32(255.0)
            obs["image"] = image
            mask = red_mask(image)
        else:
            mask = sim.target_mask("head", width=n, height=n)
        target = sim.target_position
        offset, distance = target_readings(mask, self.params.target_radius, math.pi / 2,
                                           self.params.distance_reading)  # one pass
        obs.update(mask=mask, offset=offset, distance=distance,
                   target=target, true_distance=float(np.hypot(*(target - pose[:2]))))
        return obs


#: Training defaults: mirrored tracks and a start heading spread of π/4, half the head camera's
#: 90° view, so that an episode may start with the ball anywhere in the view (the planar task's
#: 0.6 rad left the view's outer quarter unlearned: docs/conventions.md#tracking-3d).
TRAINING_3D = Tracking3DParams(start_heading_spread=math.pi / 4)
