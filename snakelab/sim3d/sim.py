"""Simulator of the 3-D modular snake: servos, control loop, records (thesis ch. 7, §7.1–7.2).

:class:`Snake3D` owns a MuJoCo model built by :func:`snakelab.sim3d.build_mjcf` and advances
it one *control step* (50 ms, thesis Table A.2) per :meth:`Snake3D.step` call, sub-stepping the
physics (2 ms by default). Within a control step the servos model the DS1509MG servo of each
module:

- **speed limit** — the position set-point u_n moves towards the commanded angle at no more
  than ω_max = 4.03 rad/s (the servo's 0.07 s/60° through the 3.71 : 1 gearbox): inside the
  step, u_n(t_k) = u_n(t_0) + clip(φ_cmd,n − u_n(t_0), ±ω_max·(t_k − t_0)), vectorised over the
  sub-steps and joints;
- **PD position loop and torque limit** — MuJoCo's ``position`` actuator applies
  τ = clip(k_p (u − φ) − k_v φ̇, ±τ_max), τ_max = 4.66 N·m.

After each control step the model is brought up to date (``mj_forward``) so that sensors,
poses and records all describe the state at the same instant ``sim.time``.

The run is deterministic: MuJoCo is single-threaded here and draws no random numbers, so the
same parameters, initial pose and command sequence give bit-identical records. A diverging
simulation (MuJoCo's bad-acceleration warning, which would otherwise silently reset the state)
raises :class:`SimulationError`.

Any callable ``controller(t, sim) -> targets`` drives :meth:`Snake3D.run`: the closed-form
:class:`snakelab.control.Gait3DController` (eq. 7.1) or the CPG
:class:`snakelab.control.CPG3DController`; :func:`check_gait` tells whether a gait fits the
robot. How a run moved relative to the body is measured by :mod:`snakelab.analysis.motion3d`.

Units: SI, rad; time in s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np

import mujoco

from snakelab import _validate as check
from snakelab.gait.gait3d import Gait3DParams
from snakelab.sim3d.mjcf import build_mjcf
from snakelab.sim3d.params import ModularSnakeParams

CAMERAS: tuple[str, ...] = ("tracking", "head")


class SimulationError(RuntimeError):
    """The physics diverged (non-finite or exploding accelerations)."""


@dataclass
class Snake3DRecord:
    """Per-control-step records of a run (one row per :meth:`Snake3D.step`, after the step).

    Attributes:
        t: s, (T,).
        module_positions: module centres in the world frame, m, (T, M, 3); module 0 = head.
        head_quat: head orientation quaternion (w, x, y, z), (T, 4).
        com: centre of mass of the robot, m, (T, 3).
        joint_angles: measured φ, rad, (T, N).
        joint_velocities: measured φ̇, rad/s, (T, N).
        commanded: joint targets given to ``step``, rad, (T, N).
        setpoints: speed-limited servo set-points at the end of the step, rad, (T, N).
        torques: actuator torques applied in the last physics sub-step of the step, N·m, (T, N).
        torque_peak: max |actuator torque| over the physics sub-steps of the step, N·m, (T, N).
        summed_torque_peak: max over the sub-steps of Σ_n |τ_n|, N·m, (T,).
        frames: camera name → rendered frames (F, H, W, 3) uint8, if a run asked for them.
        frame_times: s, (F,), the times of the frames.
    """

    t: np.ndarray
    module_positions: np.ndarray
    head_quat: np.ndarray
    com: np.ndarray
    joint_angles: np.ndarray
    joint_velocities: np.ndarray
    commanded: np.ndarray
    setpoints: np.ndarray
    torques: np.ndarray
    torque_peak: np.ndarray
    summed_torque_peak: np.ndarray
    frames: dict[str, np.ndarray] = field(default_factory=dict)
    frame_times: np.ndarray = field(default_factory=lambda: np.zeros(0))

    _ARRAYS = ("t", "module_positions", "head_quat", "com", "joint_angles", "joint_velocities",
               "commanded", "setpoints", "torques", "torque_peak", "summed_torque_peak")

    @property
    def head_position(self) -> np.ndarray:
        """m, (T, 3)."""
        return self.module_positions[:, 0]

    @property
    def body_axis(self) -> np.ndarray:
        """Unit horizontal direction of the body, tail → head, (T, 2).

        The principal axis of the module centres projected on the ground, signed so that it
        points from the tail to the head; well defined for the curved shapes of every gait.
        """
        xy = self.module_positions[:, :, :2]
        x = xy - xy.mean(axis=1, keepdims=True)
        cov = np.einsum("tmi,tmj->tij", x, x)
        _, vec = np.linalg.eigh(cov)
        axis = vec[:, :, -1]
        sign = np.sign(np.einsum("ti,ti->t", axis, xy[:, 0] - xy[:, -1]))
        sign[sign == 0] = 1.0
        return axis * sign[:, None]

    def after(self, t0: float) -> "Snake3DRecord":
        """The part of the record with t ≥ t0 (frames included)."""
        m = self.t >= t0
        fm = self.frame_times >= t0
        kw = {k: getattr(self, k)[m] for k in self._ARRAYS}
        return Snake3DRecord(**kw, frames={k: v[fm] for k, v in self.frames.items()},
                             frame_times=self.frame_times[fm])


class Snake3D:
    """The modular snake in MuJoCo, stepped at the control rate.

    Args:
        params: robot and numerics (thesis robot by default).
        position: (x, y) of the head centre on the ground, m.
        heading: yaw of the body axis (tail → head), rad.
        record: keep per-step records (``False`` saves time in long runs).
        target: a track ``t -> (x, y)`` (m, s; e.g. :mod:`snakelab.tasks.tracks`): a red ball
            of ``target_radius`` follows it on the floor, placed at every control step (a
            mocap body without contacts: it is seen by the cameras and never touches the
            robot). ``None``: no ball.
        target_radius: m, the ball's radius.

    Attributes:
        params: the robot's parameters.
        model: the MuJoCo model (``mujoco.MjModel``).
        data: the MuJoCo state (``mujoco.MjData``).
        time: s, simulated time.
    """

    def __init__(self, params: ModularSnakeParams | None = None, *, position=(0.0, 0.0),
                 heading: float = 0.0, record: bool = True, target=None,
                 target_radius: float = 0.1) -> None:
        self.params = params if params is not None else ModularSnakeParams()
        if not isinstance(self.params, ModularSnakeParams):
            raise TypeError(f"params must be a ModularSnakeParams, got {type(self.params).__name__}")
        self._pos0 = check.array("position", position, (2,))
        self._heading0 = check.real("heading", heading, unit="rad")
        self.recording = bool(record)
        if target is not None and not callable(target):
            raise TypeError(f"target must be a track t -> (x, y) or None, got {target!r}")
        self.target = target
        self.target_radius = check.real("target_radius", target_radius, 0.0, 10.0, lo_open=True,
                                        unit="m")
        self.model = mujoco.MjModel.from_xml_string(
            build_mjcf(self.params, target_radius=self.target_radius if target is not None
                       else None))
        self.data = mujoco.MjData(self.model)
        n = self.params.n_joints
        adr = self.model.sensor_adr
        sid = lambda name: mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_SENSOR, name)
        self._s_angle = int(adr[sid("angle1")])
        self._s_vel = int(adr[sid("velocity1")])
        self._s_tau = int(adr[sid("torque1")])
        self._s_hpos = int(adr[sid("head_pos")])
        self._s_hquat = int(adr[sid("head_quat")])
        self._module_ids = np.array([mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, nm)
                                     for nm in ["head"] + [f"m{k}" for k in range(1, n + 1)]])
        self._head_id = int(self._module_ids[0])
        k = self.params.substeps
        self._reach = (self.params.speed_limit * self.params.timestep
                       * np.arange(1, k + 1))[:, None]                     # (K, 1) rad
        self._tau_buf = np.zeros((k, n))
        self._renderers: dict[tuple[int, int], object] = {}
        self._mocap = (int(self.model.body_mocapid[mujoco.mj_name2id(
            self.model, mujoco.mjtObj.mjOBJ_BODY, "target")]) if target is not None else -1)
        self.reset()

    # -- state ----------------------------------------------------------------------------
    def reset(self) -> None:
        """Back to the straight robot at rest at the initial pose, t = 0, records cleared."""
        mujoco.mj_resetData(self.model, self.data)
        h = self._heading0
        self.data.qpos[:7] = [self._pos0[0], self._pos0[1], self.params.radius,
                              np.cos(h / 2), 0.0, 0.0, np.sin(h / 2)]
        self._place_target(0.0)
        mujoco.mj_forward(self.model, self.data)
        self._steps = 0
        self.time = 0.0
        self._setpoint = np.zeros(self.params.n_joints)
        self._cmd = np.zeros(self.params.n_joints)
        self._rec: dict[str, list] = {k: [] for k in Snake3DRecord._ARRAYS}
        self._frames: dict[str, list] = {}
        self._frame_t: list[float] = []
        self._frame_spec: tuple = ()

    def _place_target(self, t: float) -> None:
        if self._mocap < 0:
            return
        xy = np.asarray(self.target(t), dtype=float)
        if xy.shape != (2,) or not np.all(np.isfinite(xy)):
            raise ValueError(f"target(t) must give a finite (x, y) in m, got {xy!r} at t = {t:g} s")
        self.data.mocap_pos[self._mocap] = (xy[0], xy[1], self.target_radius)

    @property
    def target_position(self) -> np.ndarray | None:
        """(x, y) of the ball now, m, or ``None`` without one."""
        if self._mocap < 0:
            return None
        return self.data.mocap_pos[self._mocap, :2].copy()

    @property
    def n_joints(self) -> int:
        """Number of joints (modules − 1)."""
        return self.params.n_joints

    @property
    def joint_angles(self) -> np.ndarray:
        """Measured φ (joint-angle sensors), rad, (N,)."""
        s = self._s_angle
        return self.data.sensordata[s:s + self.n_joints].copy()

    @property
    def joint_velocities(self) -> np.ndarray:
        """Measured φ̇ (joint-velocity sensors), rad/s, (N,)."""
        s = self._s_vel
        return self.data.sensordata[s:s + self.n_joints].copy()

    @property
    def actuator_torques(self) -> np.ndarray:
        """Servo torques (actuator-force sensors), N·m, (N,)."""
        s = self._s_tau
        return self.data.sensordata[s:s + self.n_joints].copy()

    @property
    def head_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """Head position (m, (3,)) and orientation quaternion (w, x, y, z) from the sensors."""
        d = self.data.sensordata
        return d[self._s_hpos:self._s_hpos + 3].copy(), d[self._s_hquat:self._s_hquat + 4].copy()

    @property
    def module_positions(self) -> np.ndarray:
        """Module centres, m, (M, 3), head first."""
        return self.data.xpos[self._module_ids].copy()

    @property
    def com(self) -> np.ndarray:
        """Centre of mass of the robot, m, (3,)."""
        return self.data.subtree_com[self._head_id].copy()

    @property
    def setpoints(self) -> np.ndarray:
        """Current speed-limited servo set-points, rad, (N,)."""
        return self._setpoint.copy()

    # -- stepping -------------------------------------------------------------------------
    def step(self, joint_targets) -> None:
        """Advance one control step (``params.control_dt``) with the servos aiming at the targets.

        Args:
            joint_targets: commanded joint angles φ_1 … φ_N, rad, (N,), within ±joint_limit.

        Raises:
            ValueError: wrong shape, non-finite values or a target beyond the joint limit.
            SimulationError: the physics diverged.
        """
        p = self.params
        n = p.n_joints
        tgt = check.joint_targets("joint_targets", joint_targets, n, p.joint_limit)
        m, d = self.model, self.data
        u = self._setpoint + np.clip(tgt - self._setpoint, -self._reach, self._reach)   # (K, N)
        buf = self._tau_buf
        for k in range(p.substeps):
            d.ctrl[:] = u[k]
            mujoco.mj_step(m, d)
            buf[k] = d.actuator_force
        if d.warning[mujoco.mjtWarning.mjWARN_BADQACC].number > 0 or not np.all(np.isfinite(d.qpos)):
            raise SimulationError(f"the physics diverged at t = {self.time:.3f} s; try a smaller "
                                  f"timestep or softer gains")
        self._steps += 1
        self.time = self._steps * p.control_dt
        self._place_target(self.time)
        mujoco.mj_forward(m, d)
        self._setpoint = u[-1].copy()
        self._cmd = tgt.copy()
        if self.recording:
            self._record(buf)

    def _record(self, buf: np.ndarray) -> None:
        r = self._rec
        r["t"].append(self.time)
        r["module_positions"].append(self.module_positions)
        r["head_quat"].append(self.head_pose[1])
        r["com"].append(self.com)
        r["joint_angles"].append(self.joint_angles)
        r["joint_velocities"].append(self.joint_velocities)
        r["commanded"].append(self._cmd)
        r["setpoints"].append(self._setpoint)
        r["torques"].append(buf[-1].copy())      # the torque applied in the last sub-step
        a = np.abs(buf)
        r["torque_peak"].append(a.max(axis=0))
        r["summed_torque_peak"].append(a.sum(axis=1).max())

    def run(self, controller: Callable[[float, "Snake3D"], np.ndarray], duration: float, *,
            cameras: Sequence[str] = (), fps: float = 20.0, width: int = 320, height: int = 240,
            progress: bool = False) -> Snake3DRecord:
        """Run ``controller(t, sim) -> joint targets`` for ``duration`` seconds.

        Args:
            controller: called once per control step with the current time and this simulator.
            duration: s, rounded to whole control steps.
            cameras: names from :data:`CAMERAS` to render during the run (off-screen).
            fps: frames per second for the cameras, at most the control rate.
            width, height: frame size, pixels (≤ 640 × 480).
            progress: show a tqdm progress bar.

        Returns:
            The whole record so far (:meth:`record`).
        """
        duration = check.real("duration", duration, 0.0, unit="s")
        cams = tuple(cameras)
        for c in cams:
            if c not in CAMERAS:
                raise ValueError(f"cameras must be among {CAMERAS}, got {c!r}")
        every = 1
        if cams:
            fps = check.real("fps", fps, 0.0, 1.0 / self.params.control_dt, lo_open=True, unit="Hz")
            every = max(1, int(round(1.0 / (fps * self.params.control_dt))))
        steps = int(round(duration / self.params.control_dt))
        it = range(steps)
        if progress:
            from tqdm.auto import tqdm
            it = tqdm(it, desc="sim3d", leave=False)
        if cams:
            self._check_frame_spec(cams, width, height)
        if cams and not self._frame_t:
            self.grab_frames(cams, width, height)
        for i in it:
            self.step(controller(self.time, self))
            if cams and (i + 1) % every == 0:
                self.grab_frames(cams, width, height)
        return self.record()

    def _check_frame_spec(self, cams, width, height) -> tuple:
        """(cameras, width, height) of new frames, which must be those of the frames recorded
        so far (the record keeps one time line for all the cameras and one size)."""
        spec = (tuple(cams), int(width), int(height))
        if self._frame_t and spec != self._frame_spec:
            raise ValueError(
                f"cameras, width and height must be those of the frames recorded so far, "
                f"{self._frame_spec}, got {spec} (the record keeps one time line for all the "
                f"cameras; take record() and reset() first to start another)")
        return spec

    def grab_frames(self, cams: Sequence[str], width: int = 320, height: int = 240) -> None:
        """Render one frame from each camera of ``cams`` now and keep it for :meth:`record`.

        Raises:
            ValueError: other cameras or another size than the frames kept so far (the record
                holds one time line for all of them and one size per camera).
        """
        self._frame_spec = self._check_frame_spec(cams, width, height)
        for c in cams:
            self._frames.setdefault(c, []).append(self.render(c, width=width, height=height))
        self._frame_t.append(self.time)

    def record(self) -> Snake3DRecord:
        """Everything recorded so far, as arrays."""
        r = self._rec
        n, mm = self.params.n_joints, self.params.n_modules
        if not r["t"]:
            z = lambda *s: np.zeros((0, *s))
            kw = dict(t=z(), module_positions=z(mm, 3), head_quat=z(4), com=z(3),
                      joint_angles=z(n), joint_velocities=z(n), commanded=z(n), setpoints=z(n),
                      torques=z(n), torque_peak=z(n), summed_torque_peak=z())
        else:
            kw = {k: np.asarray(v, dtype=float) for k, v in r.items()}
        frames = {k: np.stack(v) for k, v in self._frames.items() if v}
        return Snake3DRecord(**kw, frames=frames, frame_times=np.asarray(self._frame_t, float))

    # -- rendering ------------------------------------------------------------------------
    def render(self, camera: str = "tracking", *, width: int = 320, height: int = 240) -> np.ndarray:
        """An off-screen frame from camera ``"tracking"`` or ``"head"``, (height, width, 3) uint8.

        Raises:
            ValueError: unknown camera or a size beyond 640 × 480.
            RuntimeError: no off-screen OpenGL backend works (see :mod:`snakelab.sim3d._gl`).
        """
        from snakelab.sim3d.render import make_renderer

        if camera not in CAMERAS:
            raise ValueError(f"camera must be one of {CAMERAS}, got {camera!r}")
        width = check.integer("width", width, 1, 640)
        height = check.integer("height", height, 1, 480)
        key = (width, height)
        if key not in self._renderers:
            self._renderers[key] = make_renderer(self.model, width=width, height=height)
        rend = self._renderers[key]
        rend.update_scene(self.data, camera=camera)
        return rend.render().copy()

    def target_mask(self, camera: str = "head", *, width: int = 64, height: int = 64) -> np.ndarray:
        """The ball's pixels in ``camera``'s view without OpenGL, (height, width) bool
        (:func:`snakelab.sim3d.render.ball_mask`: the robot does not hide the ball here).

        Raises:
            ValueError: unknown camera, or the simulator has no ball (``target``).
        """
        from snakelab.sim3d.render import ball_mask

        if camera not in CAMERAS:
            raise ValueError(f"camera must be one of {CAMERAS}, got {camera!r}")
        if self._mocap < 0:
            raise ValueError("this Snake3D has no ball: give it a target track (Snake3D(target=...))")
        cid = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_CAMERA, camera)
        center = self.data.mocap_pos[self._mocap]
        return ball_mask(self.data.cam_xpos[cid], self.data.cam_xmat[cid], center,
                         self.target_radius, width=width, height=height,
                         fovy=math.radians(float(self.model.cam_fovy[cid])))

    def close(self) -> None:
        """Release the renderers' OpenGL contexts."""
        for rend in self._renderers.values():
            rend.close()
        self._renderers.clear()

    def __del__(self) -> None:          # pragma: no cover - best effort at interpreter exit
        try:
            self.close()
        except Exception:
            pass


# -- does a gait fit the robot? -----------------------------------------------------------
def check_gait(gait: Gait3DParams, snake: ModularSnakeParams) -> None:
    """Raise ``ValueError`` if ``gait`` does not fit ``snake`` (joint count, layout, limits)."""
    if not isinstance(gait, Gait3DParams):
        raise TypeError(f"gait must be a Gait3DParams, got {type(gait).__name__}")
    check.instance("snake", snake, ModularSnakeParams)
    if gait.n_joints != snake.n_joints:
        raise ValueError(f"gait.n_joints must equal the robot's joint count {snake.n_joints}, "
                         f"got {gait.n_joints}")
    if gait.first_lateral != snake.first_lateral:
        raise ValueError(f"gait.first_lateral must match the robot's layout "
                         f"({snake.first_lateral}), got {gait.first_lateral}")
    pmax = max(gait.p_head, gait.p_tail)
    for side in ("lateral", "dorsal"):
        peak = getattr(gait, f"amplitude_{side}") * pmax + abs(getattr(gait, f"offset_{side}"))
        if peak > snake.joint_limit + 1e-12:
            raise ValueError(f"amplitude_{side}·max(P) + |offset_{side}| must be within the "
                             f"robot's joint limit {snake.joint_limit:.4g} rad, got {peak:.4g} rad")
