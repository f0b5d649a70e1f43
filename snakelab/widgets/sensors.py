"""Figures behind course chapter 8: the head sensors (part 1) and the encoders (part 2).

The learner drives the planar snake open-loop through a scene (thesis ch. 6) and watches what
the three head sensors of :mod:`snakelab.sim2d` (camera, proximity sensors, DVS) report, then
what the encoders of :mod:`snakelab.coding` make of it:

- :func:`drive` runs the slithering gait (speed set by the temporal frequency ω = 2π f, turning
  by the bias C, thesis eqs. 3.8–3.16) in a world and samples camera, proximity sensors and DVS
  once per control step (50 ms, Table A.2);
- :func:`sensor_demo` draws one such run: top view with rays and field of view, the last camera
  frame, the DVS events of the last frames and the proximity readings over time;
- :func:`wall_edge_rows` and :func:`camera_geometry_demo` show the 2.5-D camera model: a wall
  at forward depth z with height h occupies the rows between H/2 − f·(h − h_c)/z (top edge) and
  H/2 + f·h_c/z (bottom edge), f = (W/2)/tan(fov/2) px, h_c the camera's mount height; a nearer
  wall hides the part of a farther one it covers;
- :func:`scene_view`, :func:`camera_view`, :func:`proximity_sweep`, :func:`dvs_turn_demo` and
  :func:`frame_pair` draw the other figures of part 1 (a scene from above, a frame with its
  depth, readings along a line of poses, the events of a turning head, two frames);
- :func:`image_encoder_demo`, :func:`proximity_encoding_demo`, :func:`dvs_encoder_demo` and
  :func:`decoder_demo` draw the encoders and the decoder of part 2 (thesis §5.3–5.4) on real
  sensor frames.

As in :mod:`snakelab.widgets`, every function takes plain numbers (slider units: Hz and degrees
where the argument names say so), returns its figure together with the numbers it shows so that
tests can check them, and picks short runs under :data:`snakelab.config.FAST`. The numbers come
from the model functions of :mod:`snakelab.sim2d` and :mod:`snakelab.coding`; nothing here
computes a model of its own.

Units: m, s, rad inside; image rows and columns in pixels (row 0 at the top).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from snakelab import _validate as check
from snakelab.coding import (DVSEncoder, DVSEncoderParams, EventAccumulator, ImageRateParams,
                             ProximityEncoder, ProximityEncoderParams, SteeringDecoder,
                             bias_to_radius, image_to_rates)
from snakelab.config import FAST
from snakelab.control import SlitheringController
from snakelab.gait import SlitheringParams
from snakelab.sim2d import (DVS, Camera, CameraParams, ProximitySensors, SnakeParams, World,
                            draw_world, dvs_events, eight_maze, log_intensity, red_mask)
from snakelab.snn import poisson_counts
from snakelab.tasks import (Environment, RecordOptions, SceneTask, obstacle_training,
                            tracking_arena, two_rooms)

__all__ = ["SCENES", "CONTROL_STEP", "CameraGeometryDemo", "CameraView", "DVSEncoderDemo",
           "DVSTurnDemo", "DecoderDemo", "ImageEncoderDemo", "ProximityEncodingDemo",
           "ProximitySweep", "SensorDemo", "SensorRun", "camera_geometry_demo", "camera_view",
           "decoder_demo", "drive", "dvs_encoder_demo", "dvs_turn_demo", "frame_pair",
           "image_encoder_demo", "make_scene", "proximity_encoding_demo", "proximity_sweep",
           "scene_view", "sensor_demo", "wall_edge_rows"]

#: Control step of the thesis's controllers, s (sensors are read once per step; Table A.2).
CONTROL_STEP = 0.05

#: Scenes the demo can drive through, by name.
SCENES: dict[str, Callable[[], World]] = {
    "obstacle_training": obstacle_training,
    "two_rooms": two_rooms,
    "tracking_arena": tracking_arena,
    "eight_maze": eight_maze,
}


def make_scene(name: str) -> World:
    """A fresh world of :data:`SCENES` by name (``world.extras["start_pose"]`` is its start)."""
    if name not in SCENES:
        raise ValueError(f"scene must be one of {sorted(SCENES)}, got {name!r}")
    return SCENES[name]()


@dataclass
class SensorRun:
    """Sensor samples of a drive, one row per control step.

    Attributes:
        t: s, (T,) sample times.
        poses: head poses (x, y, yaw), m and rad, (T, 3).
        proximity: readings, m, (T, n_sensors), in [min_range, max_range].
        images: camera frames, (T, H, W, 3) float32 RGB in [0, 1].
        events: DVS event frames, (T, H_dvs, W_dvs) int8, +1 ON, −1 OFF (row 0: no events).
        world: the world (with its snake and contact log).
        gait: the gait that drove the snake.
        camera, sensors, dvs: the sensor objects used.
    """

    t: np.ndarray
    poses: np.ndarray
    proximity: np.ndarray
    images: np.ndarray
    events: np.ndarray
    world: World
    gait: SlitheringParams
    camera: Camera
    sensors: ProximitySensors
    dvs: DVS

    @property
    def n_events(self) -> np.ndarray:
        """Events per frame, (T,)."""
        return np.abs(self.events.astype(np.int32)).sum(axis=(1, 2))

    @property
    def target_pixels(self) -> np.ndarray:
        """Pixels of the red target in each camera frame, (T,) (:func:`snakelab.sim2d.red_mask`)."""
        return red_mask(self.images).sum(axis=(1, 2))

    @property
    def collided(self) -> bool:
        """Whether the snake touched a wall or an obstacle during the drive."""
        return bool(self.world.collisions())


def drive(world: World, frequency_hz: float = 0.75, bias_deg: float = 0.0, duration: float = 3.0,
          head_pose=None, head_compensation: bool = True, camera: Camera | None = None,
          sensors: ProximitySensors | None = None, dvs: DVS | None = None,
          control_step: float = CONTROL_STEP) -> SensorRun:
    """Drive a new snake open-loop through ``world`` and sample its head sensors.

    Args:
        world: a world without a snake (one is added at ``head_pose``).
        frequency_hz: ω/2π of the slithering gait, Hz (the speed grows with it; 0 stands still).
        bias_deg: the bias C, degrees (+ turns left).
        duration: s of simulated time.
        head_pose: start pose (x, y, yaw) of the head; default ``world.extras["start_pose"]``.
        head_compensation: point the head along the body's mean heading (thesis §3.4), so the
            camera does not swing with the wave.
        camera, sensors, dvs: the sensors (defaults: 64×64 camera, 5 proximity sensors,
            128×128 DVS).
        control_step: s between sensor samples (a multiple of the physics step).

    Returns:
        :class:`SensorRun`; its first sample is the start, before any motion.
    """
    f = check.real("frequency_hz", frequency_hz, 0.0, 2.0, unit="Hz")   # ω ≤ 4π: the gait's range
    c = math.radians(check.real("bias_deg", bias_deg, -30.0, 30.0, unit="deg"))
    duration = check.real("duration", duration, 0.0, 600.0, unit="s")
    if world.snake is not None:
        raise ValueError("world already holds a snake; drive needs a fresh world (make_scene)")
    pose = world.extras.get("start_pose", (0.0, 0.0, 0.0)) if head_pose is None else head_pose
    pose = tuple(check.array("head_pose", pose, shape=(3,)))
    dt = SnakeParams().dt
    step = check.real("control_step", control_step, dt, 1.0, unit="s")
    per = int(round(step / dt))
    if abs(per * dt - step) > 1e-9:
        # it sampled every round(control_step/dt) physics steps without a word (0.0074 s: 5 ms)
        raise ValueError(f"control_step must be a multiple of the physics step {dt:g} s, got "
                         f"{control_step!r} s (the nearest: {per * dt:g} s)")
    gait = SlitheringParams(temporal_frequency=2.0 * math.pi * f, bias=c,
                            head_compensation=bool(head_compensation))
    camera = camera or Camera()
    sensors = sensors or ProximitySensors()
    dvs = dvs or DVS()
    task = SceneTask(world, {"proximity": sensors, "camera": camera, "dvs": dvs},
                     control_period=per * dt, head_pose=pose)
    env = Environment(task, SlitheringController(gait), record=RecordOptions.off())
    obs = env.reset()
    samples = [obs]
    for _ in range(int(round(duration / (per * dt)))):
        obs, _ = env.step(obs)
        samples.append(obs)
    t, poses, prox, imgs, evs = ([o[k] for o in samples]
                                 for k in ("time", "head_pose", "proximity", "camera", "dvs"))
    return SensorRun(np.asarray(t), np.asarray(poses), np.asarray(prox), np.asarray(imgs),
                     np.asarray(evs), world, gait, camera, sensors, dvs)


@dataclass
class SensorDemo:
    """What :func:`sensor_demo` drew: the figure, the run, the events summed over the last
    ``accumulate`` frames (H_dvs, W_dvs) and the closest proximity reading (m)."""

    figure: object
    run: SensorRun
    accumulated: np.ndarray
    closest: float


def sensor_demo(frequency_hz: float = 0.75, bias_deg: float = 0.0,
                scene: str = "obstacle_training", duration: float | None = None,
                accumulate: int = 10) -> SensorDemo:
    """Drive through a scene and show camera, DVS and proximity side by side.

    Args:
        frequency_hz: ω/2π, Hz (speed).
        bias_deg: C, degrees (+ = left).
        scene: a name of :data:`SCENES`.
        duration: s (default 3 s under FAST, else 8 s).
        accumulate: how many of the last DVS frames to sum (signed) in the event panel.

    Returns:
        :class:`SensorDemo`.
    """
    import matplotlib.pyplot as plt

    duration = (3.0 if FAST else 8.0) if duration is None else duration
    run = drive(make_scene(scene), frequency_hz, bias_deg, duration)
    acc = EventAccumulator(check.integer("accumulate", accumulate, lo=1, hi=10000), signed=True)
    shown = run.events[-accumulate:]
    for ev in shown:
        total = acc.push(ev)
    # a short drive has fewer frames than asked for: the title says how many were summed
    summed = (f"last {accumulate} frames" if len(shown) == accumulate
              else f"all {len(shown)} frames of the drive")
    # two rows of two, about as wide as the site's page (a 16-inch row was shown at 45–60 %)
    fig, axes = plt.subplots(2, 2, figsize=(8.5, 7))
    ax = axes.ravel()
    draw_world(run.world, ax=ax[0], proximity=run.sensors, camera=run.camera, path_duration=60.0,
               fov_range=2.0)
    ax[0].plot(run.poses[:, 0], run.poses[:, 1], color="tab:blue", lw=1, label="head path")
    ax[0].legend(fontsize="x-small", loc="upper right")
    x, y, _ = run.poses[-1]
    ax[0].set_aspect("equal", adjustable="box")
    ax[0].set_xlim(x - 4.0, x + 4.0)
    ax[0].set_ylim(y - 3.5, y + 3.5)
    ax[1].imshow(run.images[-1], interpolation="nearest")
    ax[1].set(title=f"camera {run.camera.params.width}×{run.camera.params.height}, "
                    f"t = {run.t[-1]:.2f} s", xlabel="column u", ylabel="row v")
    lim = max(1, int(np.abs(total).max()))
    ax[2].imshow(total, cmap="bwr", vmin=-lim, vmax=lim, interpolation="nearest")
    ax[2].set(title=f"DVS: {summed} (red ON, blue OFF)", xlabel="column",
              ylabel="row")
    sp = run.sensors.params
    # wide to thin, solid to dotted: readings at the range (nothing seen) lie on one another
    styles = ("-", "--", "-.", ":", (0, (6, 2, 1, 2)))
    for j, name in enumerate(sp.names):
        ax[3].plot(run.t, run.proximity[:, j], label=name, ls=styles[j % len(styles)],
                   lw=3.2 - 0.5 * min(j, 5))
    ax[3].axhline(sp.max_range, color="0.5", ls=":", lw=1)
    ax[3].axhline(sp.min_range, color="0.5", ls=":", lw=1)
    ax[3].set(title="proximity readings", xlabel="t [s]", ylabel="distance [m]",
              ylim=(0.0, sp.max_range * 1.1))
    ax[3].legend(fontsize="small", loc="upper left", bbox_to_anchor=(1.02, 1.0), title="sensor")
    fig.suptitle(f"{run.world.name}: f = {frequency_hz:.2f} Hz, C = {bias_deg:.1f}°"
                 + ("  (collision!)" if run.collided else ""))
    fig.tight_layout()
    return SensorDemo(fig, run, total, float(run.proximity.min()))


# -- the camera model -------------------------------------------------------------------------
def wall_edge_rows(distance, wall_height, params: CameraParams | None = None):
    """Continuous image rows of the top and bottom edge of a wall at forward depth ``distance``.

    Args:
        distance: z, m (> 0), forward depth of the wall from the optical centre.
        wall_height: h, m.
        params: the camera (default :class:`CameraParams`).

    Returns:
        (top, bottom) rows in px (pixel centres at k + ½): H/2 − f·(h − h_c)/z and H/2 + f·h_c/z.
    """
    p = params or CameraParams()
    z = np.asarray(distance, dtype=float)
    if np.any(~np.isfinite(z)) or np.any(z <= 0):
        raise ValueError(f"distance must be positive and finite (m), got {distance!r}")
    h = np.asarray(wall_height, dtype=float)
    f = p.focal
    return p.height / 2 - f * (h - p.mount_height) / z, p.height / 2 + f * p.mount_height / z


@dataclass
class CameraGeometryDemo:
    """What :func:`camera_geometry_demo` drew: the image, the predicted (top, bottom) rows of
    the near and the far wall (px, continuous), and the first and last rendered row (integers)
    of the near wall in the centre column, of the far wall in the centre column (the part that
    shows above the near wall) and of the far wall in column 0."""

    figure: object
    image: np.ndarray
    near_rows: tuple
    far_rows: tuple
    centre_near: tuple
    centre_far: tuple
    edge_far: tuple


def _rows_at_depth(depth: np.ndarray, column: int, z: float) -> tuple[int, int]:
    rows = np.nonzero(np.isclose(depth[:, column], z, rtol=1e-9, atol=1e-12))[0]
    return (int(rows[0]), int(rows[-1])) if len(rows) else (-1, -1)


def camera_geometry_demo(near_distance: float = 2.0, near_height: float = 0.3,
                         far_distance: float = 4.0, far_height: float = 1.0,
                         width: int = 64, height: int = 64) -> CameraGeometryDemo:
    """A low wall in front of a tall one, rendered and compared with the projection formulas.

    The near wall (0.6 m wide, centred) stands at forward depth ``near_distance`` (m) from the
    optical centre, the far wall (40 m wide) at ``far_distance`` (m); both face the camera. The
    predicted edge rows (:func:`wall_edge_rows`) are drawn over the image.
    """
    import matplotlib.pyplot as plt

    zn = check.real("near_distance", near_distance, 0.0, 50.0, lo_open=True, unit="m")
    zf = check.real("far_distance", far_distance, zn, 50.0, lo_open=True, unit="m")
    params = CameraParams(width=width, height=height)
    cam = Camera(params)
    off = params.mount_offset                     # head at the origin, optical centre at x = off
    w = World(name="camera geometry")
    w.add_wall([(off + zf, -20.0), (off + zf, 20.0)], height=far_height)
    w.add_wall([(off + zn, -0.3), (off + zn, 0.3)], height=near_height, color=(0.55, 0.45, 0.35))
    img = cam.render(w, (0.0, 0.0, 0.0))
    near = wall_edge_rows(zn, near_height, params)
    far = wall_edge_rows(zf, far_height, params)
    depth, mid = cam.last_depth, width // 2
    fig, ax = plt.subplots(figsize=(5.5, 5))
    ax.imshow(img, interpolation="nearest", extent=(0, width, height, 0))
    for rows, col, label in ((near, "tab:orange", "near wall"), (far, "tab:blue", "far wall")):
        for r, ls, edge in zip(rows, ("-", "--"), ("top", "bottom")):
            ax.axhline(float(r), color=col, ls=ls, lw=1.2, label=f"{label} {edge}")
    ax.set(title="predicted edges over the rendered image", xlabel="column u", ylabel="row v")
    ax.legend(fontsize="x-small", loc="upper right")
    return CameraGeometryDemo(fig, img, tuple(map(float, near)), tuple(map(float, far)),
                              _rows_at_depth(depth, mid, zn), _rows_at_depth(depth, mid, zf),
                              _rows_at_depth(depth, 0, zf))


# -- part 1: the figures of the sensors -------------------------------------------------------
def scene_view(world: World, camera: Camera | None = None, sensors: ProximitySensors | None = None,
               xlim=None, ylim=None, pose=None, path_duration: float | None = -1.0, ax=None):
    """A scene from above (:func:`snakelab.sim2d.draw_world`) with equal axes and limits.

    Args:
        world: the world (its snake, if any, is drawn).
        camera, sensors: sensors whose field of view and rays to draw at ``pose``.
        xlim, ylim: (lo, hi) m, the part of the scene to show (default: all of it).
        pose: head pose (x, y, yaw) for the sensors (default: the snake's head).
        path_duration: s of the target path to draw (see :func:`~snakelab.sim2d.draw_world`).
        ax: axes to draw into (new figure when omitted).

    Returns:
        The axes.
    """
    ax = draw_world(world, ax=ax, camera=camera, proximity=sensors, pose=pose,
                    path_duration=path_duration)
    ax.set_aspect("equal", adjustable="box")
    if xlim is not None:
        ax.set_xlim(*xlim)
    if ylim is not None:
        ax.set_ylim(*ylim)
    return ax


@dataclass
class CameraView:
    """What :func:`camera_view` drew: the figure, the frame (H, W, 3) and its forward depth
    (H, W) m (``inf`` for the sky)."""

    figure: object
    image: np.ndarray
    depth: np.ndarray


def camera_view(world: World, pose, camera: Camera | None = None,
                depth_clip: float = 15.0) -> CameraView:
    """A camera frame beside the forward depth of each of its pixels.

    Args:
        world: the world.
        pose: head pose (x, y, yaw), m and rad.
        camera: the camera (default 64×64).
        depth_clip: m, depths beyond it (and the sky) are drawn in the colour of ``depth_clip``.
    """
    import matplotlib.pyplot as plt

    camera = camera or Camera()
    clip = check.real("depth_clip", depth_clip, 0.0, lo_open=True, unit="m")
    image = camera.render(world, pose)
    depth = camera.last_depth
    p = camera.params
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    ax[0].imshow(image, interpolation="nearest")
    ax[0].set(title=f"camera {p.width}×{p.height}", xlabel="column u", ylabel="row v")
    im = ax[1].imshow(np.minimum(depth, clip), cmap="viridis", interpolation="nearest")
    ax[1].set(title=f"forward depth [m] (clipped at {clip:g} m)", xlabel="column u")
    fig.colorbar(im, ax=ax[1])
    return CameraView(fig, image, depth)


@dataclass
class ProximitySweep:
    """What :func:`proximity_sweep` drew: the figure, the head x positions (m) and the readings
    (len(xs), n_sensors) m."""

    figure: object
    xs: np.ndarray
    readings: np.ndarray


def proximity_sweep(world: World, xs, y: float = 1.0, yaw: float = 0.0,
                    sensors: ProximitySensors | None = None, show_x: float | None = None,
                    xlim=None, ylim=None) -> ProximitySweep:
    """Proximity readings with the head at (x, y, yaw) for each x of ``xs``, and the rays at one
    of these poses drawn from above.

    Args:
        world: the world.
        xs: head x positions, m.
        y: head y, m; yaw: head yaw, rad.
        sensors: the sensors (default: the five of Fig. 6.12).
        show_x: m, head x of the drawn pose (default: the middle of ``xs``).
        xlim, ylim: (lo, hi) m of the top view (default: around the swept line).
    """
    import matplotlib.pyplot as plt

    sensors = sensors or ProximitySensors()
    xs = check.array("xs", xs, shape=(None,))
    if not xs.size:
        raise ValueError("xs must hold at least one head position, got none")
    y = check.real("y", y, unit="m")
    yaw = check.real("yaw", yaw, unit="rad")
    readings = np.array([sensors.read(world, (x, y, yaw)) for x in xs])
    show_x = float(np.median(xs)) if show_x is None else check.real("show_x", show_x, unit="m")
    fig, ax = plt.subplots(1, 2, figsize=(11, 4))
    # markers shrinking from sensor to sensor: readings at the range (nothing seen) coincide,
    # and a plain line per sensor hid all but the last one drawn there
    markers = "osD^v<>"
    for j, name in enumerate(sensors.params.names):
        ax[0].plot(xs, readings[:, j], marker=markers[j % len(markers)], ms=10 - 1.5 * min(j, 5),
                   lw=2.5 - 0.35 * min(j, 5), label=name, alpha=0.85)
    ax[0].set(xlabel=f"head x [m] (y = {y:g} m, yaw = {math.degrees(yaw):.0f}°)",
              ylabel="reading [m]", ylim=(0, 1.1 * sensors.params.max_range))
    ax[0].legend(fontsize="small", title=f"{sensors.params.max_range:g} m: nothing seen",
                 title_fontsize="small")
    span = max(float(xs.max() - xs.min()), 1.0)
    scene_view(world, sensors=sensors, pose=(show_x, y, yaw), path_duration=None, ax=ax[1],
               xlim=xlim or (float(xs.min()), float(xs.min()) + span + 0.5),
               ylim=ylim or (y - 1.0, y + 2.0))
    ax[1].set_title(f"rays at x = {show_x:.2f} m")
    fig.tight_layout()
    return ProximitySweep(fig, xs, readings)


@dataclass
class DVSTurnDemo:
    """What :func:`dvs_turn_demo` drew: the figure, the frame before, the events of a still
    camera (nothing changed) and of the turned camera (int8 (H, W))."""

    figure: object
    before: np.ndarray
    still: np.ndarray
    events: np.ndarray


def dvs_turn_demo(world: World, pose, turn_deg: float = 2.0, size: int = 128,
                  threshold: float = 0.15, eps: float = 1e-3) -> DVSTurnDemo:
    """DVS events (:func:`snakelab.sim2d.dvs_events`) of a still and of a turning head.

    Args:
        world: the world.
        pose: head pose (x, y, yaw) of the first frame, m and rad.
        turn_deg: degrees the head turns (left +) between the two frames of the turning case.
        size: px, the DVS frame is size × size.
        threshold, eps: of the event rule.
    """
    import matplotlib.pyplot as plt

    turn = math.radians(check.real("turn_deg", turn_deg, -180.0, 180.0, unit="deg"))
    cam = Camera(CameraParams(width=size, height=size))
    x, y, yaw = check.array("pose", pose, shape=(3,))
    before = cam.render(world, (x, y, yaw))
    still = dvs_events(before, cam.render(world, (x, y, yaw)), threshold, eps)
    events = dvs_events(before, cam.render(world, (x, y, yaw + turn)), threshold, eps)
    fig, ax = plt.subplots(1, 3, figsize=(13, 4))
    ax[0].imshow(log_intensity(before, eps), cmap="gray")
    ax[0].set_title("log luminance")
    ax[1].imshow(still, cmap="bwr", vmin=-1, vmax=1)
    ax[1].set_title(f"still: {int(np.abs(still).sum())} events")
    im = ax[2].imshow(events, cmap="bwr", vmin=-1, vmax=1)
    side = "left" if turn >= 0 else "right"
    ax[2].set_title(f"turned {abs(turn_deg):g}° {side}: {int((events > 0).sum())} ON, "
                    f"{int((events < 0).sum())} OFF")
    for a in ax:
        a.set(xlabel="column [px]", ylabel="row [px]")
    bar = fig.colorbar(im, ax=list(ax[1:]), ticks=[-1, 0, 1], shrink=0.8)
    bar.ax.set_yticklabels(["OFF (darker)", "none", "ON (brighter)"])
    return DVSTurnDemo(fig, before, still, events)


def frame_pair(first, second, titles=("before", "after")):
    """Two camera frames side by side; returns the figure."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(1, 2, figsize=(8, 3.5))
    for a, img, title in zip(ax, (first, second), titles):
        a.imshow(np.asarray(img), interpolation="nearest")
        a.set_title(title)
    return fig


# -- part 2: encoders and decoder -------------------------------------------------------------
@dataclass
class ImageEncoderDemo:
    """What :func:`image_encoder_demo` drew: the figure, the rates (Hz, row-major over the grid)
    of the red channel and of the red mask, and the Poisson counts (n_steps, n_inputs) that the
    mask's rates gave in one window."""

    figure: object
    rates_red: np.ndarray
    rates_mask: np.ndarray
    counts: np.ndarray


def image_encoder_demo(frame, params: ImageRateParams | None = None, window_ms: float = 50.0,
                       dt: float = 0.1, seed: int = 0) -> ImageEncoderDemo:
    """The image encoder (:func:`snakelab.coding.image_to_rates`) on a camera frame.

    Encodes the frame's red channel and its red mask (:func:`snakelab.sim2d.red_mask`), draws the
    frame with the crop lines, both rate maps and the Poisson trains of the mask's rates in one
    window (:func:`snakelab.snn.poisson_counts`, seeded).

    Args:
        frame: (H, W, 3) RGB camera frame in [0, 1].
        params: the encoder (default: thesis crop and grid, ``full_scale=1`` for float frames).
        window_ms: ms, the control step; dt: ms, the SNN grid.
        seed: of the Poisson trains.
    """
    import matplotlib.pyplot as plt

    params = params or ImageRateParams(full_scale=1.0)
    frame = np.asarray(frame)
    window_ms = check.real("window_ms", window_ms, 0.0, lo_open=True, unit="ms")
    dt = check.real("dt", dt, 0.0, window_ms, lo_open=True, unit="ms")
    rates_red = image_to_rates(frame, params)
    rates_mask = image_to_rates(red_mask(frame).astype(float), params)
    counts = poisson_counts(rates_mask, int(round(window_ms / dt)), dt, np.random.default_rng(seed))
    top, bottom = params.crop[0], frame.shape[0] - params.crop[1]
    fig, ax = plt.subplots(1, 4, figsize=(16, 3.2))
    ax[0].imshow(frame, interpolation="nearest")
    for row in (top, bottom):
        ax[0].axhline(row, color="w")
    ax[0].set_title("camera, crop lines")
    for a, r, title in ((ax[1], rates_red, "red channel [Hz]"), (ax[2], rates_mask, "red mask [Hz]")):
        im = a.imshow(r.reshape(params.grid), cmap="magma", vmin=0, vmax=params.max_rate)
        a.set_title(title)
    fig.colorbar(im, ax=ax[1:3], shrink=0.8)
    t_sp, i_sp = np.nonzero(counts)
    ax[3].plot(t_sp * dt, i_sp, "|", color="k")
    ax[3].set(xlabel="t [ms]", ylabel="input", title=f"Poisson trains, {window_ms:g} ms",
              xlim=(0, window_ms))
    return ImageEncoderDemo(fig, rates_red, rates_mask, counts)


@dataclass
class ProximityEncodingDemo:
    """What :func:`proximity_encoding_demo` drew: the figure and the spikes per window
    (T, n_sensors) of the run's readings."""

    figure: object
    spikes: np.ndarray


def proximity_encoding_demo(run: SensorRun,
                            params: ProximityEncoderParams | None = None) -> ProximityEncodingDemo:
    """The proximity readings of a drive and their spikes per control step
    (:meth:`snakelab.coding.ProximityEncoder.encode_counts`, one window per sample)."""
    import matplotlib.pyplot as plt

    params = params or ProximityEncoderParams()
    spikes = ProximityEncoder(run.proximity.shape[1], params).encode_counts(run.proximity)
    fig, ax = plt.subplots(1, 2, figsize=(11, 3.5), sharex=True)
    ax[0].plot(run.t, run.proximity)
    ax[0].axhline(params.d_max, color="0.5", ls=":", lw=1)
    ax[0].set(xlabel="t [s]", ylabel=f"reading [m] (d_max = {params.d_max:g} m)",
              ylim=(0.0, 1.1 * params.d_max))
    ax[1].plot(run.t, spikes, drawstyle="steps-post")
    ax[1].set(xlabel="t [s]", ylabel=f"spikes per {params.window_ms:g} ms")
    ax[1].legend(run.sensors.params.names, fontsize="x-small")
    fig.tight_layout()
    return ProximityEncodingDemo(fig, spikes)


@dataclass
class DVSEncoderDemo:
    """What :func:`dvs_encoder_demo` drew: the figure, |events| summed over the last frames
    (H, W), the counts per block (rows, cols), the rates (Hz, row-major) and how many blocks
    saturate (count ≥ count_max, so their rate is max_rate)."""

    figure: object
    accumulated: np.ndarray
    counts: np.ndarray
    rates: np.ndarray
    saturated: int


def dvs_encoder_demo(events, params: DVSEncoderParams | None = None) -> DVSEncoderDemo:
    """The DVS encoder (:class:`snakelab.coding.DVSEncoder`) fed a sequence of event frames.

    Args:
        events: (T, H, W) event frames (e.g. ``SensorRun.events``); the encoder keeps the last
            ``params.n_frames``.
        params: the encoder (default: thesis §6.5.2, 128×128 → crop 48 rows → 8×5).
    """
    import matplotlib.pyplot as plt

    params = params or DVSEncoderParams()
    ev = np.asarray(events)
    if ev.ndim != 3 or len(ev) == 0:
        raise ValueError(f"events must have shape (T, H, W) with T ≥ 1, got {ev.shape}")
    enc = DVSEncoder(params)
    acc = EventAccumulator(params.n_frames)
    for frame in ev:
        enc.add(frame)
        total = acc.push(frame)
    counts, rates = enc.counts(), enc.rates()
    rows, cols = params.grid
    n = min(len(ev), params.n_frames)
    saturated = int(np.sum(rates >= params.max_rate)) if params.max_rate > 0 else 0
    fig, ax = plt.subplots(1, 3, figsize=(15, 3.5))
    im = ax[0].imshow(total, cmap="gray_r")
    ax[0].axhline(ev.shape[1] - params.crop[1], color="tab:red")
    ax[0].set_title(f"|events| per pixel, last {n} frames (red: crop)")
    fig.colorbar(im, ax=ax[0])
    im = ax[1].imshow(counts, cmap="viridis")
    ax[1].set_title(f"counts per block ({rows} rows × {cols} columns)")
    fig.colorbar(im, ax=ax[1])
    im = ax[2].imshow(rates.reshape(rows, cols), cmap="magma", vmin=0, vmax=params.max_rate)
    ax[2].set_title(f"rates [Hz]: {saturated} of {rows * cols} blocks at {params.max_rate:g} Hz")
    fig.colorbar(im, ax=ax[2])
    fig.tight_layout()
    return DVSEncoderDemo(fig, total, counts, rates, saturated)


@dataclass
class DecoderDemo:
    """What :func:`decoder_demo` drew: the figure, the bias after each step (rad) and the
    turning radius it commands (m; ``inf`` for a zero bias, which drives straight ahead as
    :class:`snakelab.tasks.common.RadiusLimit` leaves it)."""

    figure: object
    bias: np.ndarray
    radius: np.ndarray


def decoder_demo(n_left, n_right, effective_length: float = 2.5, n_joints: int = 8,
                 decoder: SteeringDecoder | None = None) -> DecoderDemo:
    """The steering decoder (:class:`snakelab.coding.SteeringDecoder`, eqs. 5.10–5.14) on a
    sequence of output spike counts, and the radius of each bias
    (:func:`snakelab.coding.bias_to_radius`, r = l_e/(N·|C|) of eq. 3.15 clipped to [1, 25] m;
    a zero bias is drawn as "straight", not as the 25 m limit).

    Both panels share the control-step axis: the counts of step k are drawn as a bar from
    k − ½ to k + ½, centred on the bias point k that they produce.

    Args:
        n_left, n_right: (T,) spike counts per control step.
        effective_length: m, l_e of the radius relation; n_joints: N.
        decoder: the decoder (default: thesis values, starting from C = 0).
    """
    import matplotlib.pyplot as plt

    decoder = decoder or SteeringDecoder()
    bias = decoder.decode(n_left, n_right)
    straight = bias == 0.0
    radius = np.where(straight, np.inf, bias_to_radius(bias, effective_length, n_joints))
    k = np.arange(len(bias))
    edges = np.arange(len(bias) + 1) - 0.5
    fig, ax = plt.subplots(1, 2, figsize=(11, 3.5), sharex=True)
    ax[0].stairs(np.asarray(n_left), edges, label="n_L")
    ax[0].stairs(np.asarray(n_right), edges, label="n_R")
    ax[0].set(xlabel="control step", ylabel="spikes per step")
    ax[0].legend()
    line, = ax[1].plot(k, np.degrees(bias), "o-", color="tab:blue", label="bias C (left axis)")
    ax[1].set(xlabel="control step")
    ax[1].set_ylabel("bias C [deg]", color="tab:blue")
    twin = ax[1].twinx()
    crosses, = twin.plot(k, np.where(straight, np.nan, radius), "x:", color="tab:gray",
                         label="radius (right axis)")
    twin.set(ylim=(0, 26))
    twin.set_ylabel(f"radius [m] (l_e = {effective_length:g} m, N = {n_joints})", color="tab:gray")
    ax[1].legend(handles=[line, crosses], fontsize="small")
    for j in k[straight]:
        ax[1].annotate("straight", (j, 0.0), textcoords="offset points", xytext=(0, 8),
                       ha="center", fontsize="x-small", color="tab:gray")
    fig.tight_layout()
    return DecoderDemo(fig, bias, radius)
