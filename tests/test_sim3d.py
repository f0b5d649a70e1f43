"""Tests of snakelab.sim3d: MJCF builder, servos, simulator, gaits, off-screen rendering."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from snakelab.analysis import locomotion_speeds
from snakelab.control import Gait3DController
from snakelab.gait import Gait3DParams, gait3d_joint_angles, gait3d_preset
from snakelab.sim3d import (CAMERAS, ModularSnakeParams, SimulationError, Snake3D, build_model,
                            check_gait, joint_axes, rendering_available)
from snakelab.sim3d import _gl

import mujoco  # noqa: E402  (after snakelab.sim3d, which picks MUJOCO_GL first)

R = math.radians
LIMIT_TOL = math.radians(2.0)        # MuJoCo joint limits are soft constraints


# -- parameters and the servo conversion ----------------------------------------------------
def test_servo_conversion_from_datasheet():
    p = ModularSnakeParams()
    # 12.8 kgf·cm at the horn, times the 3.71 reduction
    assert p.torque_limit == pytest.approx(12.8 * 9.80665 / 100 * 3.71, rel=1e-12)
    assert p.torque_limit == pytest.approx(4.657, abs=1e-3)
    # 60° in 0.07 s at the horn, divided by the reduction
    assert p.speed_limit == pytest.approx(math.radians(60) / 0.07 / 3.71, rel=1e-12)
    assert math.degrees(p.speed_limit) == pytest.approx(231.0, abs=0.2)
    assert p.n_joints == 13 and p.substeps == 25
    assert p.module_mass * p.n_modules == pytest.approx(2.0)


@pytest.mark.parametrize("field, value, match", [
    ("n_modules", 0, "n_modules"),
    ("n_modules", 1, "n_modules"),
    ("total_mass", -1.0, "total_mass"),
    ("total_mass", 0.0, "total_mass"),
    ("diameter", -0.06, "diameter"),
    ("total_length", 0.05, "total_length"),           # shorter than the diameter
    ("joint_limit", 2.0, "joint_limit"),
    ("kp", 0.0, "kp"),
    ("friction", -0.1, "friction"),
    ("timestep", 0.01, "timestep"),
    ("control_dt", 0.051, "integer multiple"),
])
def test_bad_parameters_raise(field, value, match):
    with pytest.raises(ValueError, match=match):
        ModularSnakeParams(**{field: value})


def test_bad_types_raise():
    with pytest.raises(TypeError, match="n_modules"):
        ModularSnakeParams(n_modules=3.5)
    with pytest.raises(TypeError, match="first_lateral"):
        ModularSnakeParams(first_lateral=1)


def test_amplitude_beyond_joint_limit_raises():
    with pytest.raises(ValueError, match="amplitude_lateral"):
        Gait3DParams(amplitude_lateral=R(95))
    # a robot with ±45° joints refuses a 60° gait that the gait equation itself accepts
    robot = ModularSnakeParams(joint_limit=R(45))
    gait = gait3d_preset("rolling", amplitude=R(60))
    with pytest.raises(ValueError, match="joint limit"):
        check_gait(gait, robot)
    with pytest.raises(ValueError, match="joint limit"):
        Snake3D(robot).run(Gait3DController(gait), 0.1)
    with pytest.raises(ValueError, match="n_joints"):
        check_gait(gait3d_preset("rolling", n_joints=7), ModularSnakeParams())


def test_step_rejects_bad_targets():
    sim = Snake3D(ModularSnakeParams(n_modules=4))
    with pytest.raises(ValueError, match="shape"):
        sim.step(np.zeros(4))
    with pytest.raises(ValueError, match="joint limit"):
        sim.step([0.0, R(91), 0.0])
    with pytest.raises(ValueError, match="finite"):
        sim.step([0.0, np.nan, 0.0])
    assert sim.time == 0.0


# -- the MJCF -------------------------------------------------------------------------------
@pytest.mark.parametrize("n_modules, first_lateral", [(14, True), (5, False), (2, True)])
def test_mjcf_structure(n_modules, first_lateral):
    p = ModularSnakeParams(n_modules=n_modules, first_lateral=first_lateral)
    m = build_model(p)
    n = n_modules - 1
    hinge = m.jnt_type == mujoco.mjtJoint.mjJNT_HINGE
    assert hinge.sum() == n and m.njnt == n + 1
    assert (m.jnt_type == mujoco.mjtJoint.mjJNT_FREE).sum() == 1
    axes = m.jnt_axis[hinge]
    lateral = np.arange(1, n + 1) % 2 == (1 if first_lateral else 0)
    # lateral joints turn about the vertical, dorsal about the horizontal transverse axis
    assert np.all(np.abs(axes[lateral]) == [0, 0, 1])
    assert np.all(np.abs(axes[~lateral]) == [0, 1, 0])
    assert lateral.sum() == (n + first_lateral) // 2
    np.testing.assert_allclose(axes, joint_axes(p))
    assert np.all(m.jnt_limited[hinge])
    np.testing.assert_allclose(m.jnt_range[hinge], [[-math.pi / 2, math.pi / 2]] * n)
    assert m.body_mass.sum() == pytest.approx(2.0, rel=1e-9)
    assert m.nu == n
    np.testing.assert_allclose(m.actuator_forcerange, [[-p.torque_limit, p.torque_limit]] * n)
    np.testing.assert_allclose(m.actuator_ctrlrange, [[-math.pi / 2, math.pi / 2]] * n)
    assert m.nsensor == 3 * n + 2
    for cam in CAMERAS:
        assert mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_CAMERA, cam) >= 0
    # geometry: Ø 60 mm, 0.70 m tip to tip when straight
    sim = Snake3D(p)
    pos = sim.module_positions
    tip_to_tip = pos[0, 0] - pos[-1, 0] + p.diameter + p.module_pitch
    assert tip_to_tip == pytest.approx(0.70, abs=1e-9)
    np.testing.assert_allclose(pos[:, 2], p.radius, atol=1e-9)
    assert np.all(m.geom_size[1:, 0] == pytest.approx(0.03))


def test_sensors_agree_with_state():
    sim = Snake3D(ModularSnakeParams(n_modules=6))
    gait = gait3d_preset("sidewinding", n_joints=5)
    sim.run(Gait3DController(gait), 0.5)
    np.testing.assert_allclose(sim.joint_angles, sim.data.qpos[7:], atol=1e-12)
    np.testing.assert_allclose(sim.joint_velocities, sim.data.qvel[6:], atol=1e-12)
    np.testing.assert_allclose(sim.actuator_torques, sim.data.actuator_force, atol=1e-12)
    pos, quat = sim.head_pose
    np.testing.assert_allclose(pos, sim.data.qpos[:3], atol=1e-12)
    assert abs(abs(np.dot(quat, sim.data.qpos[3:7])) - 1.0) < 1e-9


def test_joint_sign_convention():
    """φ > 0 on a lateral joint turns the front part left; on a dorsal joint it lifts the front."""
    p = ModularSnakeParams(n_modules=3)          # joint 1 lateral, joint 2 dorsal
    sim = Snake3D(p)
    ids = sim._module_ids

    def front_axis_in_rear_frame(k):             # x axis of module k−1 seen from module k
        rear = sim.data.xmat[ids[k]].reshape(3, 3)
        front = sim.data.xmat[ids[k - 1]].reshape(3, 3)
        return rear.T @ front[:, 0]

    sim.data.qpos[7:] = [R(30), 0.0]
    mujoco.mj_kinematics(sim.model, sim.data)
    v = front_axis_in_rear_frame(1)
    assert math.atan2(v[1], v[0]) == pytest.approx(R(30)) and abs(v[2]) < 1e-12
    sim.data.qpos[7:] = [0.0, R(30)]
    mujoco.mj_kinematics(sim.model, sim.data)
    v = front_axis_in_rear_frame(2)
    assert math.atan2(v[2], v[0]) == pytest.approx(R(30)) and abs(v[1]) < 1e-12


# -- servos ---------------------------------------------------------------------------------
def test_servo_speed_limit_step_response():
    p = ModularSnakeParams()
    sim = Snake3D(p)
    target = np.zeros(p.n_joints)
    target[-1] = R(60)                            # the tail joint: small load
    for _ in range(10):
        sim.step(target)
    rec = sim.record()
    q, t = rec.joint_angles[:, -1], rec.t
    # the set-point ramps at exactly the speed limit, the joint follows it
    np.testing.assert_allclose(rec.setpoints[:, -1], np.minimum(p.speed_limit * t, R(60)), atol=1e-12)
    assert np.all(q <= p.speed_limit * t + 1e-9)
    assert np.abs(rec.joint_velocities[:, -1]).max() <= 1.05 * p.speed_limit
    # 60° take 0.07 s × 3.71 = 0.26 s: not there at 0.2 s, there (±1°) from 0.35 s on
    assert q[t <= 0.2 + 1e-9].max() < R(50)
    np.testing.assert_allclose(q[t >= 0.35 - 1e-9], R(60), atol=R(1.0))


def _lift_middle(params, steps=30):
    """Dorsal joint 6 to −60°: the body arches up around it, lifting both halves."""
    sim = Snake3D(params)
    target = np.zeros(params.n_joints)
    target[5] = R(-60)
    for _ in range(steps):
        sim.step(target)
    return sim.record()


def test_servo_torque_limit_saturates_and_holds():
    weak = ModularSnakeParams(servo_torque_kgcm=3.0)          # 1.09 N·m at the joint
    rec = _lift_middle(weak)
    assert rec.torque_peak.max() <= weak.torque_limit + 1e-12
    assert np.abs(rec.torques).max() <= weak.torque_limit + 1e-12
    # too weak to lift the robot: stalls near the start, pushing with all it has
    assert abs(rec.joint_angles[-1, 5]) < R(15)
    assert rec.torques[-1, 5] == pytest.approx(-weak.torque_limit)
    full = ModularSnakeParams()
    rec = _lift_middle(full)
    assert rec.torque_peak.max() <= full.torque_limit + 1e-12
    # the thesis servo lifts it; the P-gain leaves a small static error (τ/k_p)
    err = rec.joint_angles[-1, 5] - R(-60)
    assert abs(err) < R(5)
    assert err == pytest.approx(-rec.torques[-1, 5] / full.kp, abs=R(0.5))


# -- simulator ------------------------------------------------------------------------------
def test_deterministic():
    gait = gait3d_preset("sidewinding")
    a = Snake3D().run(Gait3DController(gait), 2.0)
    b = Snake3D().run(Gait3DController(gait), 2.0)
    for name in ("module_positions", "joint_angles", "torques", "summed_torque_peak"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    sim = Snake3D()
    sim.run(Gait3DController(gait), 1.0)
    sim.reset()
    c = sim.run(Gait3DController(gait), 2.0)
    np.testing.assert_array_equal(a.module_positions, c.module_positions)


def test_record_shapes_and_control_step():
    p = ModularSnakeParams(n_modules=6)
    sim = Snake3D(p, position=(1.0, -2.0), heading=R(90))
    np.testing.assert_allclose(sim.module_positions[0], [1.0, -2.0, p.radius])
    assert sim.module_positions[1, 1] < -2.0                          # body behind the head
    ctrl = Gait3DController(gait3d_preset("rolling", n_joints=5))
    rec = sim.run(ctrl, 1.0)
    assert rec.t.shape == (20,)
    np.testing.assert_allclose(rec.t, 0.05 * np.arange(1, 21))
    assert rec.module_positions.shape == (20, 6, 3) and rec.torques.shape == (20, 5)
    np.testing.assert_allclose(rec.commanded, gait3d_joint_angles(ctrl.params, rec.t - 0.05))
    assert np.all(rec.summed_torque_peak >= np.abs(rec.torques).sum(axis=1) - 1e-9)
    assert len(rec.after(0.5).t) == 11


# -- gaits ----------------------------------------------------------------------------------
def _gait_run(name, duration=14.0, **kw):
    gait = gait3d_preset(name, **kw)
    rec = Snake3D().run(Gait3DController(gait), duration)
    return rec, locomotion_speeds(rec.t, rec.com[:, :2], rec.body_axis, t0=4.0)


def test_slithering_moves_along_body_axis():
    rec, v = _gait_run("slithering")
    print(f"slithering: along {v.along:+.4f} m/s, sideways {v.sideways:+.4f} m/s")
    assert v.along > 0.005                        # head first
    assert abs(v.along) > 4 * abs(v.sideways)
    assert np.abs(rec.joint_angles).max() <= math.pi / 2 + LIMIT_TOL


def test_sidewinding_moves_sideways():
    rec, v = _gait_run("sidewinding")
    print(f"sidewinding: along {v.along:+.4f} m/s, sideways {v.sideways:+.4f} m/s")
    assert abs(v.sideways) > 0.05
    assert abs(v.sideways) > 8 * abs(v.along)
    assert np.abs(rec.joint_angles).max() <= math.pi / 2 + LIMIT_TOL


@pytest.mark.parametrize("amplitude_deg", [5.0, 15.0])
def test_rolling_moves_sideways(amplitude_deg):
    rec, v = _gait_run("rolling", amplitude=R(amplitude_deg))
    print(f"rolling {amplitude_deg}°: along {v.along:+.4f} m/s, sideways {v.sideways:+.4f} m/s")
    assert abs(v.sideways) > 8 * abs(v.along)
    assert abs(v.sideways) > 0.004


def test_shallow_rolling_rolls_like_a_log():
    """A nearly straight rolling snake is a cylinder turning at ω: lateral speed ≈ ω·r."""
    rec, v = _gait_run("rolling", amplitude=R(5.0))
    omega = 0.75 * math.pi
    expected = omega * ModularSnakeParams().radius
    assert abs(v.sideways) == pytest.approx(expected, rel=0.15)
    assert abs(v.turn) < R(20)


angle = st.floats(0.0, math.pi / 2)


@st.composite
def gaits(draw):
    n_modules = draw(st.integers(3, 14))
    a_lat, a_dor = draw(angle), draw(angle)
    p_head, p_tail = draw(st.floats(0, 1)), draw(st.floats(0, 1))
    pmax = max(p_head, p_tail)
    u, w = draw(st.floats(-1, 1)), draw(st.floats(-1, 1))
    gait = Gait3DParams(
        n_joints=n_modules - 1, amplitude_lateral=a_lat, amplitude_dorsal=a_dor,
        frequency_lateral=draw(st.floats(0, 4 * math.pi)),
        frequency_dorsal=draw(st.floats(0, 4 * math.pi)),
        spatial_lateral=draw(st.floats(-2 * math.pi, 2 * math.pi)),
        spatial_dorsal=draw(st.floats(-2 * math.pi, 2 * math.pi)),
        offset_lateral=u * (math.pi / 2 - a_lat * pmax) * 0.999,
        offset_dorsal=w * (math.pi / 2 - a_dor * pmax) * 0.999,
        phase_offset=draw(st.floats(-math.pi, math.pi)), p_head=p_head, p_tail=p_tail)
    return n_modules, gait


@settings(max_examples=12, deadline=None)
@given(gaits())
def test_simulation_stays_finite_and_within_limits(case):
    n_modules, gait = case
    p = ModularSnakeParams(n_modules=n_modules)
    try:
        rec = Snake3D(p).run(Gait3DController(gait), 2.0)
    except SimulationError as exc:          # pragma: no cover - a failure to report
        pytest.fail(f"diverged for {gait}: {exc}")
    for name in ("module_positions", "joint_angles", "joint_velocities", "torques"):
        assert np.all(np.isfinite(getattr(rec, name)))
    assert np.abs(rec.joint_angles).max() <= p.joint_limit + LIMIT_TOL
    assert rec.torque_peak.max() <= p.torque_limit + 1e-12
    assert np.abs(rec.module_positions[:, :, 2]).max() < 1.0          # nothing flew off


# -- rendering ------------------------------------------------------------------------------
def test_gl_backend_choice_logic(monkeypatch):
    env = {"MUJOCO_GL": "osmesa"}
    assert _gl.select_gl_backend(env) == "osmesa" and env == {"MUJOCO_GL": "osmesa"}
    monkeypatch.setattr(_gl, "_PROBES", {"egl": lambda: False, "osmesa": lambda: True})
    env = {}
    assert _gl.select_gl_backend(env) == "osmesa" and env["MUJOCO_GL"] == "osmesa"
    monkeypatch.setattr(_gl, "_PROBES", {"egl": lambda: True, "osmesa": lambda: True})
    env = {}
    assert _gl.select_gl_backend(env) == "egl" and env["PYOPENGL_PLATFORM"] == "egl"
    monkeypatch.setattr(_gl, "_PROBES", {"egl": lambda: False, "osmesa": lambda: False})
    env = {}
    assert _gl.select_gl_backend(env) is None and "MUJOCO_GL" not in env


@pytest.mark.slow
@pytest.mark.skipif(not rendering_available(), reason="no off-screen OpenGL backend works here")
def test_frames_from_both_cameras():
    sim = Snake3D(ModularSnakeParams(n_modules=8))
    rec = sim.run(Gait3DController(gait3d_preset("sidewinding", n_joints=7)), 1.0,
                  cameras=CAMERAS, fps=10, width=64, height=48)
    assert set(rec.frames) == set(CAMERAS)
    np.testing.assert_allclose(rec.frame_times, 0.1 * np.arange(11), atol=1e-9)
    for cam in CAMERAS:
        f = rec.frames[cam]
        assert f.shape == (11, 48, 64, 3) and f.dtype == np.uint8
        assert f.std() > 5.0                                         # not a blank image
    # the tracking camera sees the red head and orange/blue modules; they change as it moves
    track = rec.frames["tracking"].astype(int)
    reddish = (track[..., 0] > 150) & (track[..., 1] < 110) & (track[..., 2] < 110)
    assert reddish.any(axis=(1, 2)).all()
    assert np.abs(np.diff(rec.frames["head"].astype(int), axis=0)).mean() > 0.5
    img = sim.render("head", width=32, height=24)
    assert img.shape == (24, 32, 3)
    with pytest.raises(ValueError, match="camera"):
        sim.render("side")
    sim.close()




# -- the head camera's view of the floor (issue 24) -----------------------------------------
# A head-camera frame of the straight snake at rest on the plain floor, measured three ways:
# - the horizon: the first non-sky row of every column; a level, unpitched camera 3 cm above an
#   infinite plane puts it on the middle row in every column;
# - shadow streaks: floor pixels darker than 0.8 × the floor's 5th percentile (the darker
#   checker square). Nothing on the floor in front of the resting robot is darker than that
#   square: the clean frame has none at 64×64, 320×240 and 640×480; the shadow-map streaks of
#   a shadow-casting sun put 1.5–3.0 % of the floor at 0.37 × that square (measured with
#   EGL), so the bound of 0.1 % lies 15× below the smallest broken value;
# - high-frequency stripes: the mean |I − median₅ₓ₅(I)| of the grey floor at 320×240: 0.18
#   grey levels clean (the checker edges and the horizon), 1.35 with the streaks; the bound
#   0.5 is their geometric mean, a factor 2.7–2.8 from either. (At 64×64 the checker edges alone
#   give 0.9, too close to the streaks' 1.1 for this measure; the darkness measure holds there.)
HORIZON_SKY_BLUE = 20.0          # grey levels: sky has b − r ≈ 90, the grey floor ≈ 5
DARK_FLOOR_FRACTION_MAX = 1e-3
FLOOR_RIPPLE_MAX = 0.5           # grey levels, at 320×240


def _floor_view_statistics(img: np.ndarray) -> tuple[np.ndarray, float, float]:
    """Horizon row per column, fraction of too-dark floor pixels, mean high-frequency ripple."""
    from scipy.ndimage import median_filter

    f = img.astype(float)
    sky = f[..., 2] - f[..., 0] > HORIZON_SKY_BLUE
    horizon = np.argmin(sky, axis=0)                   # first non-sky row of each column
    h = img.shape[0]
    floor = f.mean(axis=2)[h // 2 + max(1, h // 32):]  # a margin below the horizon
    dark = float(np.mean(floor < 0.8 * np.percentile(floor, 5)))
    ripple = float(np.abs(floor - median_filter(floor, size=5, mode="nearest")).mean())
    return horizon, dark, ripple


def test_no_light_casts_a_shadow():
    # the cause of the streaks (docs/conventions.md#head-camera-3d), checked without a renderer
    model = build_model()
    assert model.nlight >= 1 and not model.light_castshadow.any()


@pytest.mark.skipif(not rendering_available(), reason="no off-screen OpenGL backend works here")
@pytest.mark.parametrize("width, height", [(64, 64), (320, 240)])
def test_head_camera_at_rest_sees_a_level_clean_floor(width, height):
    sim = Snake3D()
    img = sim.render("head", width=width, height=height)
    horizon, dark, ripple = _floor_view_statistics(img)
    print(f"{width}×{height}: horizon rows {horizon.min()}–{horizon.max()}, dark {dark:.4f}, "
          f"ripple {ripple:.3f}")
    assert np.all(np.abs(horizon - height // 2) <= 1)          # level and not pitched
    assert dark <= DARK_FLOOR_FRACTION_MAX
    if width == 320:
        assert ripple <= FLOOR_RIPPLE_MAX
    # the same measures see the streaks when the sun's shadow map is switched back on
    sim.model.light_castshadow[:] = 1
    _, dark_on, ripple_on = _floor_view_statistics(sim.render("head", width=width, height=height))
    sim.close()
    print(f"  with the shadow map: dark {dark_on:.4f}, ripple {ripple_on:.3f}")
    assert dark_on > 10 * DARK_FLOOR_FRACTION_MAX
    if width == 320:
        assert ripple_on > FLOOR_RIPPLE_MAX


def test_a_second_run_must_render_the_cameras_and_size_of_the_first():
    # other sizes broke record() for good (np.stack); other cameras gave frames whose times
    # were not frame_times
    s = Snake3D()
    ctrl = lambda t, sim: np.zeros(sim.params.n_joints)
    s.run(ctrl, 0.1, cameras=("head",), width=16, height=16)
    for kw in ({"cameras": ("head",), "width": 32, "height": 32},
               {"cameras": ("tracking",), "width": 16, "height": 16}):
        with pytest.raises(ValueError, match="must be those of the frames recorded so far"):
            s.run(ctrl, 0.1, **kw)
    s.run(ctrl, 0.1, cameras=("head",), width=16, height=16)
    r = s.record()
    assert r.frames["head"].shape[0] == r.frame_times.shape[0]
