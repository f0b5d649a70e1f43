"""Figures behind the interactive demos of course chapter 8, part 1: the head sensors.

The learner drives the planar snake open-loop through a scene (thesis ch. 6, SPEC §4) and
watches what the three head sensors of :mod:`snakelab.sim2d.sensors` report:

- :func:`drive` runs the slithering gait (speed set by the temporal frequency ω = 2π f, turning
  by the bias C, thesis eqs. 3.8–3.16) in a world and samples camera, proximity sensors and DVS
  once per control step (50 ms, SPEC §4);
- :func:`sensor_demo` draws one such run: top view with rays and field of view, the last camera
  frame, the DVS events of the last frames and the proximity readings over time;
- :func:`wall_edge_rows` and :func:`camera_geometry_demo` show the 2.5-D camera model: a wall
  at forward depth z with height h occupies the rows between H/2 − f·(h − h_c)/z (top edge) and
  H/2 + f·h_c/z (bottom edge), f = (W/2)/tan(fov/2) px, h_c the camera's mount height; a nearer
  wall hides the part of a farther one it covers.

As in :mod:`snakelab.widgets`, every function takes plain numbers (slider units: Hz and degrees
where the argument names say so), returns its figure together with the numbers it shows so that
tests can check them, and picks short runs under :data:`snakelab.config.FAST`.

Units: m, s, rad inside; image rows and columns in pixels (row 0 at the top).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from snakelab import _validate as check
from snakelab.config import FAST
from snakelab.control import SlitheringController
from snakelab.gait import SlitheringParams
from snakelab.sim2d import (DVS, Camera, CameraParams, EventAccumulator,
                            ProximitySensors, World, draw_world, eight_maze, obstacle_training,
                            tracking_arena, two_rooms)

__all__ = ["SCENES", "CONTROL_STEP", "CameraGeometryDemo", "SensorDemo", "SensorRun",
           "camera_geometry_demo", "drive", "make_scene", "sensor_demo", "wall_edge_rows"]

#: Control step of the thesis's controllers, s (sensors are read once per step).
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
        head_compensation: point the head along the body's mean heading (SPEC §1.4), so the
            camera does not swing with the wave.
        camera, sensors, dvs: the sensors (defaults: 64×64 camera, 5 proximity sensors,
            128×128 DVS).
        control_step: s between sensor samples (a multiple of the physics step).

    Returns:
        :class:`SensorRun`; its first sample is the start, before any motion.
    """
    f = check.real("frequency_hz", frequency_hz, 0.0, 3.0, unit="Hz")
    c = math.radians(check.real("bias_deg", bias_deg, -30.0, 30.0, unit="deg"))
    duration = check.real("duration", duration, 0.0, 600.0, unit="s")
    if world.snake is not None:
        raise ValueError("world already holds a snake; drive needs a fresh world (make_scene)")
    pose = world.extras.get("start_pose", (0.0, 0.0, 0.0)) if head_pose is None else head_pose
    snake = world.add_snake(head_pose=tuple(check.array("head_pose", pose, shape=(3,))))
    snake.recording = False
    dt = snake.params.dt
    per = max(1, int(round(check.real("control_step", control_step, dt, 1.0, unit="s") / dt)))
    gait = SlitheringParams(temporal_frequency=2.0 * math.pi * f, bias=c,
                            head_compensation=bool(head_compensation))
    controller = SlitheringController(gait)
    camera = camera or Camera()
    sensors = sensors or ProximitySensors()
    dvs = dvs or DVS()
    dvs.reset()
    n = int(round(duration / (per * dt)))
    t, poses, prox, imgs, evs = [], [], [], [], []
    for k in range(n + 1):
        if k:
            for _ in range(per):
                targets, rates = controller(snake.time, snake)
                world.step(targets, rates)
        p = snake.head_pose
        t.append(snake.time)
        poses.append(p)
        prox.append(sensors.read(world, p))
        imgs.append(camera.render(world, p))
        evs.append(dvs.step(world, p))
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
    for ev in run.events[-accumulate:]:
        total = acc.push(ev)
    fig, ax = plt.subplots(1, 4, figsize=(16, 4), gridspec_kw={"width_ratios": [1.3, 1, 1, 1.2]})
    draw_world(run.world, ax=ax[0], proximity=run.sensors, camera=run.camera, path_duration=60.0,
               fov_range=2.0)
    ax[0].plot(run.poses[:, 0], run.poses[:, 1], color="tab:blue", lw=1, label="head path")
    x, y, _ = run.poses[-1]
    ax[0].set_aspect("equal", adjustable="box")
    ax[0].set_xlim(x - 4.0, x + 4.0)
    ax[0].set_ylim(y - 3.5, y + 3.5)
    ax[1].imshow(run.images[-1], interpolation="nearest")
    ax[1].set(title=f"camera {run.camera.params.width}×{run.camera.params.height}, "
                    f"t = {run.t[-1]:.2f} s", xlabel="column u", ylabel="row v")
    lim = max(1, int(np.abs(total).max()))
    ax[2].imshow(total, cmap="bwr", vmin=-lim, vmax=lim, interpolation="nearest")
    ax[2].set(title=f"DVS: last {accumulate} frames (red ON, blue OFF)", xlabel="column",
              ylabel="row")
    sp = run.sensors.params
    for j, name in enumerate(sp.names):
        ax[3].plot(run.t, run.proximity[:, j], label=name)
    ax[3].axhline(sp.max_range, color="0.5", ls=":", lw=1)
    ax[3].axhline(sp.min_range, color="0.5", ls=":", lw=1)
    ax[3].set(title="proximity readings", xlabel="t [s]", ylabel="distance [m]",
              ylim=(0.0, sp.max_range * 1.1))
    ax[3].legend(fontsize="x-small", loc="lower left")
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
