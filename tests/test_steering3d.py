"""Tests of the steered sidewinding gait and the 3-D head compensation (issue 24;
docs/conventions.md#steerable-3d, #head-still-3d)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from snakelab.analysis import head_sway, path_turning
from snakelab.control import Gait3DController, SteeredSidewindingController
from snakelab.gait import (STEERING_TABLE, SidewindingSteering, gait3d_joint_angles,
                           head_axis_error, head_compensation_3d, module_frames, wrap_angle)
from snakelab.gait.sidewinding import monotone_table
from snakelab.sim3d import ModularSnakeParams, Snake3D
from snakelab.tasks import steering_table_3d

import mujoco  # noqa: E402  (after snakelab.sim3d, which picks MUJOCO_GL first)

R = math.radians


# -- kinematics and compensation, no physics -------------------------------------------------
def test_forward_kinematics_matches_mujoco():
    sim = Snake3D()
    phi = np.random.default_rng(3).uniform(-1.2, 1.2, sim.n_joints)
    sim.data.qpos[7:] = phi
    mujoco.mj_forward(sim.model, sim.data)
    world_r = sim.data.xmat[sim._module_ids].reshape(-1, 3, 3)
    world_p = sim.data.xpos[sim._module_ids]
    rot, pos = module_frames(phi, sim.params.lateral_mask, sim.params.module_pitch)
    np.testing.assert_allclose(rot, world_r[0].T @ world_r, atol=1e-12)
    np.testing.assert_allclose(pos, (world_p - world_p[0]) @ world_r[0], atol=1e-9)


@pytest.mark.parametrize("first_lateral", [True, False])
def test_head_compensation_points_the_head_along_the_body_axis(first_lateral):
    steer = SidewindingSteering()
    gait = steer.gait(0.5).with_(first_lateral=first_lateral)
    phi = gait3d_joint_angles(gait, np.linspace(0.0, steer.period, 27))
    before = head_axis_error(phi, gait.lateral_mask)
    comp = phi.copy()
    comp[:, :2] = head_compensation_3d(phi, gait.lateral_mask)
    after = head_axis_error(comp, gait.lateral_mask)
    assert np.degrees(np.abs(before[:, 0]).max()) > 15.0         # the wave swings the head
    assert np.degrees(np.abs(after).max()) < 0.01
    # joints 1 and 2 of the input do not matter
    other = phi.copy()
    other[:, :2] = 0.7
    np.testing.assert_allclose(head_compensation_3d(other, gait.lateral_mask), comp[:, :2])


def test_compiled_compensation_agrees_with_numpy():
    """One configuration goes through the compiled kernel (power iteration), many through
    numpy (eigh): the same angles to rounding, both layouts, gait shapes and random ones."""
    from snakelab.gait.head3d import _compensate_numpy

    rng = np.random.default_rng(7)
    for first_lateral in (True, False):
        gait = SidewindingSteering().gait(0.3).with_(first_lateral=first_lateral)
        shapes = np.concatenate([gait3d_joint_angles(gait, np.linspace(0.0, 3.0, 20)),
                                 rng.uniform(-1.2, 1.2, (20, gait.n_joints))])
        many = _compensate_numpy(shapes, gait.lateral_mask)
        one = np.array([head_compensation_3d(phi, gait.lateral_mask) for phi in shapes])
        np.testing.assert_allclose(one, many, atol=1e-12)
        np.testing.assert_allclose(head_compensation_3d(shapes, gait.lateral_mask), many)


def test_head_compensation_rejects_bad_input():
    lat = SidewindingSteering().gait().lateral_mask
    with pytest.raises(ValueError, match="finite"):
        head_compensation_3d(np.full(13, np.nan), lat)
    with pytest.raises(ValueError, match="shape"):
        head_compensation_3d(np.zeros(12), lat)
    with pytest.raises(ValueError, match="one lateral and one dorsal"):
        head_compensation_3d(np.zeros(3), np.array([True, True, False]))


def test_monotone_table_pools_violators():
    # an increasing table is kept; a dip is pooled with its neighbour into one mean row
    assert monotone_table([1, 2, 3], [-1.0, 0.5, 2.0]) == ((1.0, 2.0, 3.0), (-1.0, 0.5, 2.0))
    offs, curv = monotone_table([1, 2, 3, 4], [-1.0, 1.0, 0.6, 2.0])
    assert offs == (1.0, 2.5, 4.0) and curv == pytest.approx((-1.0, 0.8, 2.0))
    with pytest.raises(ValueError, match="offsets must be strictly increasing"):
        monotone_table([1, 1], [0.0, 1.0])


def test_wrap_angle():
    np.testing.assert_allclose(wrap_angle([0.0, math.pi, -math.pi, 3 * math.pi / 2, 7.0]),
                               [0.0, math.pi, math.pi, -math.pi / 2, 7.0 - 2 * math.pi])


# -- the steering table and the commands -----------------------------------------------------
@pytest.mark.parametrize("compensated", [False, True])
def test_shipped_table_is_monotonic_and_both_ways(compensated):
    steer = SidewindingSteering(head_compensation=compensated)
    tab = STEERING_TABLE[compensated]
    assert np.all(np.diff(tab["offset_deg"]) > 0)
    assert min(tab["speed"]) >= 0.07                         # issue 24: ≥ 7 cm/s on every turn
    # the steering reads the measured rows through the isotonic fit
    assert np.all(np.diff(steer.curvatures) > 0) and np.all(np.diff(steer.offsets) > 0)
    assert steer.offsets[0] == pytest.approx(R(tab["offset_deg"][0]))
    assert steer.offsets[-1] == pytest.approx(R(tab["offset_deg"][-1]))
    assert steer.max_curvature == pytest.approx(min(-tab["curvature"][0], tab["curvature"][-1]))
    ks = np.linspace(-steer.max_curvature, steer.max_curvature, 41)
    offs = [steer.offset_for_curvature(k) for k in ks]
    assert np.all(np.diff(offs) > 0)                         # more left curvature, more C_odd
    assert steer.curvature_for_radius(2.0) == 0.5 and steer.curvature_for_radius(-math.inf) == 0.0
    # a copy with the other setting takes that setting's table; another wave needs its own
    assert steer.with_(head_compensation=not compensated) == \
        SidewindingSteering(head_compensation=not compensated)
    with pytest.raises(ValueError, match="offsets and curvatures must be given"):
        steer.with_(frequency=math.pi)
    own = steer.with_(frequency=math.pi, offsets=(-0.1, 0.1), curvatures=(-1.0, 1.0))
    assert own.offset_for_curvature(0.5) == pytest.approx(0.05)


@pytest.mark.parametrize("call, match", [
    (lambda s, c: c.command_curvature(math.nan), r"curvature must be finite, got nan"),
    (lambda s, c: c.command_curvature(10.0), r"curvature must be in \[-1\.\d+, 1\.\d+\] 1/m, got 10\.0"),
    (lambda s, c: c.command_radius(0.2), r"radius must be ±inf or \|radius\| ≥ min_radius = 0\.\d+ m .*got 0\.2"),
    (lambda s, c: c.command_radius(math.nan), r"radius .* got nan"),
    (lambda s, c: c.command_heading(4.0), r"heading must be in \[-π, π\] rad, got 4\.0"),
    (lambda s, c: c.command_heading(math.inf), r"heading must be finite, got inf"),
    (lambda s, c: c.command_offset(R(70)), r"offset must be in \[-1\.0472, 1\.0472\] rad"),
    (lambda s, c: SteeredSidewindingController(s, gain=-1.0), r"gain must be in \(0, 1000\]"),
    (lambda s, c: SteeredSidewindingController(s, heading=-4.0), r"heading must be in"),
    (lambda s, c: SidewindingSteering(offsets=(0.1, 0.0), curvatures=(-1.0, 1.0)), "offsets must"),
    (lambda s, c: SidewindingSteering(offsets=(-0.1, 0.1), curvatures=(1.0, -1.0)), "curvatures must"),
    (lambda s, c: SidewindingSteering(frequency=math.pi), "offsets and curvatures must be given"),
])
def test_bad_commands_raise(call, match):
    steer = SidewindingSteering()
    ctrl = SteeredSidewindingController(steer)
    with pytest.raises(ValueError, match=match):
        call(steer, ctrl)


def test_controller_refuses_another_robot():
    ctrl = SteeredSidewindingController()
    with pytest.raises(ValueError, match="13 joints"):
        Snake3D(ModularSnakeParams(n_modules=8)).run(ctrl, 0.1)


# -- the gait on the robot (short runs: 8–12 s simulated, about 1 s of wall time each) -------
def _turning(steer, ctrl, duration=8.0, heading=0.0):
    rec = Snake3D(heading=heading).run(ctrl, duration)
    return rec, path_turning(rec.t, rec.com[:, :2], steer.period, t0=steer.period)


@pytest.mark.parametrize("compensated", [False, True])
def test_radius_command_sets_the_turn(compensated):
    """Radius +1 m turns left, −1 m right, ∞ goes straight, each at ≥ 7 cm/s (issue 24), and
    the measured curvature lies within 0.25/m of the command (measured in these 8 s runs:
    −0.88, −0.04, +1.00 1/m without compensation, −0.95, +0.02, +0.98 with;
    docs/conventions.md#steered-sidewinding)."""
    steer = SidewindingSteering(head_compensation=compensated)
    measured = {}
    for radius in (-1.0, math.inf, 1.0):
        ctrl = SteeredSidewindingController(steer)
        ctrl.command_radius(radius)
        _, turn = _turning(steer, ctrl)
        measured[radius] = turn
        print(f"radius {radius:+} m: curvature {turn.curvature:+.3f} 1/m, "
              f"speed {100 * turn.speed:.1f} cm/s")
        assert turn.speed >= 0.07
        assert turn.curvature == pytest.approx(1.0 / radius, abs=0.25)
    assert measured[-1.0].curvature < -0.5 < measured[math.inf].curvature < 0.5 \
        < measured[1.0].curvature
    assert measured[-1.0].heading_rate < 0.0 < measured[1.0].heading_rate


@pytest.mark.parametrize("compensated", [False, True])
def test_heading_command_is_reached_from_two_starts(compensated):
    """Travel heading 0 from travel directions about +45° and −45° (the body axis −45° and
    −135°): within 5° from 9 s on (measured: within 10° after 5.4–6.4 s, ≤ 2° after 10 s)."""
    steer = SidewindingSteering(head_compensation=compensated)
    for body_heading in (-math.pi / 4, -3 * math.pi / 4):
        ctrl = SteeredSidewindingController(steer, heading=0.0)
        sim = Snake3D(heading=body_heading)
        errors = []
        for _ in range(int(round(12.0 / sim.params.control_dt))):
            sim.step(ctrl(sim.time, sim))
            if sim.time >= 9.0:
                errors.append(abs(wrap_angle(ctrl.measured_heading - 0.0)))
        start = math.degrees(body_heading) + 90.0
        print(f"start ≈ {start:+.0f}°: worst error after 9 s {math.degrees(max(errors)):.2f}°")
        assert math.degrees(max(errors)) <= 5.0
        assert ctrl.curvature == pytest.approx(0.0, abs=0.3)


def test_heading_loop_waits_for_a_period_and_restarts_after_reset():
    steer = SidewindingSteering()
    ctrl = SteeredSidewindingController(steer, heading=1.0)
    sim = Snake3D()
    sim.run(ctrl, 0.5)
    assert ctrl.measured_heading is None and ctrl.curvature == 0.0
    sim.run(ctrl, steer.period)
    assert ctrl.measured_heading is not None
    sim.reset()
    sim.step(ctrl(sim.time, sim))
    assert ctrl.measured_heading is None


def test_head_compensation_holds_the_head_still():
    """Straight sidewinding for 8 s, sway after the first period: yaw −89.8 %, pitch −85.6 %
    measured (docs/conventions.md#head-still-3d); asserted with a margin: ≥ 85 % and ≥ 80 %
    (the issue's goal). Roll is not asserted: two yaw/pitch joints cannot cancel it."""
    sways = {}
    for on in (False, True):
        steer = SidewindingSteering(head_compensation=on)
        rec, turn = _turning(steer, SteeredSidewindingController(steer))
        sways[on] = head_sway(rec.t, rec.head_quat, t0=steer.period)
        print(f"compensation {on}: sway yaw/pitch/roll "
              f"{np.degrees(sways[on]).round(2)} deg, speed {100 * turn.speed:.1f} cm/s")
        assert turn.speed >= 0.07
    off, on = sways[False], sways[True]
    assert 1.0 - on.yaw / off.yaw >= 0.85
    assert 1.0 - on.pitch / off.pitch >= 0.80


def test_sinusoid_gait_is_unchanged_by_the_steering_module():
    # the steering's uncompensated targets are (7.1) itself
    steer = SidewindingSteering()
    c = steer.offset_for_curvature(0.4)
    np.testing.assert_array_equal(steer.targets(1.3, c),
                                  Gait3DController(steer.gait(0.4)).targets(1.3))


def test_steering_table_measurement_reproduces_the_shipped_rows():
    """tasks.steering_table_3d, two rows in 8 s runs, against the shipped 60 s rows."""
    tab = steering_table_3d(offsets_deg=[-10.0, 5.0], duration=8.0)
    shipped = STEERING_TABLE[False]
    for c, k, v in zip(tab["offset_deg"], tab["curvature"], tab["speed"]):
        i = shipped["offset_deg"].index(c)
        print(f"C_odd {c:+} deg: curvature {k:+.3f} (shipped {shipped['curvature'][i]:+.3f}) 1/m, "
              f"speed {100 * v:.1f} cm/s")
        assert k == pytest.approx(shipped["curvature"][i], abs=0.1)
        assert v == pytest.approx(shipped["speed"][i], abs=0.01)
