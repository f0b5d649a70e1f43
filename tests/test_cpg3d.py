"""The CPG controller of the 3-D snake and the pieces of R7b (snakelab.control.cpg3d_controller,
snakelab.tasks.transitions, snakelab.reproduce.sim3d_experiments)."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from snakelab.control.cpg3d_controller import (CPG3DController, commands_from_gait3d,
                                               joint_profile)
from snakelab.cpg import GradientCPGParams
from snakelab.gait import Gait3DParams, gait3d_joint_angles, gait3d_preset
from snakelab.analysis import locomotion_speeds
from snakelab.control import Gait3DController
from snakelab.reproduce.sim3d_experiments import r7b_ratio
from snakelab.sim3d import Snake3D
from snakelab.tasks import TRANSITION_3D_PERIOD, switch_times, switched_run_3d, transitions_3d

DT = 0.05


def _targets(ctrl, t):
    return np.array([ctrl.targets(float(tk)) for tk in t])


@pytest.mark.parametrize("name", ["slithering", "rolling", "sidewinding"])
def test_steady_start_reproduces_the_closed_form(name):
    p = gait3d_preset(name)
    t = np.arange(0.0, 6.0, DT)
    out = _targets(CPG3DController(p, start="steady"), t)
    np.testing.assert_allclose(out, gait3d_joint_angles(p, t), atol=1e-9)


def test_steady_start_with_offsets_profile_and_dorsal_first_joint():
    p = Gait3DParams(n_joints=10, amplitude_lateral=0.4, amplitude_dorsal=0.2,
                     frequency_lateral=2.0, frequency_dorsal=4.0, spatial_lateral=-0.9,
                     spatial_dorsal=0.6, offset_lateral=0.1, offset_dorsal=-0.2,
                     phase_offset=1.1, p_head=0.3, p_tail=0.9, first_lateral=False)
    t = np.arange(1.0, 4.0, DT)
    out = _targets(CPG3DController(p, start="steady", t0=1.0), t)
    np.testing.assert_allclose(out, gait3d_joint_angles(p, t), atol=1e-9)


@settings(max_examples=15, deadline=None)
@given(n=st.integers(4, 15), amp=st.floats(0.0, 0.7), omega=st.floats(0.1, 8.0),
       spatial=st.floats(-3.0, 3.0), delta=st.floats(-math.pi, math.pi), t=st.floats(0.0, 3.0))
def test_steady_start_matches_closed_form_property(n, amp, omega, spatial, delta, t):
    p = Gait3DParams(n_joints=n, amplitude_lateral=amp, amplitude_dorsal=amp / 2,
                     frequency_lateral=omega, frequency_dorsal=omega, spatial_lateral=spatial,
                     spatial_dorsal=-spatial, phase_offset=delta)
    ctrl = CPG3DController(p, start="steady")
    np.testing.assert_allclose(ctrl.targets(t), gait3d_joint_angles(p, t), atol=1e-9)


def test_commands_split_the_joints_into_two_chains():
    p = gait3d_preset("sidewinding", n_joints=13).with_(p_head=0.5)
    cmds = commands_from_gait3d(p)
    lat, dor = cmds["lateral"][0], cmds["dorsal"][0]
    assert len(lat.profile) == 7 and len(dor.profile) == 6
    np.testing.assert_allclose(lat.profile, joint_profile(p)[0::2])
    np.testing.assert_allclose(dor.profile, joint_profile(p)[1::2])
    assert lat.phase_lag == pytest.approx(-p.spatial_lateral)
    assert cmds["lateral"][1] == pytest.approx(4.0 * p.spatial_lateral)       # ḡ = (7 + 1)/2
    assert cmds["dorsal"][1] == pytest.approx(3.5 * p.spatial_dorsal + p.phase_offset)


def test_rest_start_rises_smoothly_to_the_commanded_amplitudes():
    p = gait3d_preset("rolling", amplitude=math.radians(20))
    ctrl = CPG3DController(p)                      # start="rest"
    assert np.all(ctrl.targets(0.0) == 0.0)
    t = np.arange(0.0, 5.0, DT)
    out = _targets(ctrl, t)
    assert np.abs(np.diff(out, axis=0)).max() < 1.2 * np.abs(np.diff(
        gait3d_joint_angles(p, t), axis=0)).max()
    for chain in ctrl.chains.values():
        np.testing.assert_allclose(chain.amplitudes, chain.R, rtol=1e-3)


def test_switch_glides_to_the_new_wave_and_keeps_the_phase_offset():
    """rolling (Ω = 0) → sidewinding: phase lags, ψ and amplitudes settle on the new gait."""
    p0 = gait3d_preset("rolling", amplitude=math.radians(20))
    p1 = gait3d_preset("sidewinding", amplitude=math.radians(30))
    ctrl = CPG3DController(p0, start="steady")
    ctrl.targets(1.0)
    ctrl.params = p1
    ctrl.targets(9.0)
    lat, dor = ctrl.chains["lateral"], ctrl.chains["dorsal"]
    np.testing.assert_allclose(lat.phase_differences, -p1.spatial_lateral, atol=2e-3)
    np.testing.assert_allclose(dor.phase_differences, -p1.spatial_dorsal, atol=2e-3)
    np.testing.assert_allclose(ctrl.phase_shift, [4.0 * p1.spatial_lateral,
                                                  3.5 * p1.spatial_dorsal + p1.phase_offset],
                               atol=1e-6)
    np.testing.assert_allclose(lat.amplitudes, lat.R, rtol=1e-4)
    # the outputs are the new closed-form wave up to one common time shift: the dorsal wave
    # keeps its offset δ to the lateral one (phase of joint n minus the closed form's)
    phase = {s: ctrl.chains[s].phases + ctrl.phase_shift[k]
             for k, s in enumerate(("lateral", "dorsal"))}
    g_lat, g_dor = np.arange(1, 8), np.arange(1, 7)
    res_lat = phase["lateral"] - (p1.spatial_lateral * g_lat + p1.frequency_lateral * 9.0)
    res_dor = phase["dorsal"] - (p1.spatial_dorsal * g_dor + p1.frequency_dorsal * 9.0
                                 + p1.phase_offset)
    res = np.concatenate([res_lat, res_dor]) - res_lat[0]
    res = np.remainder(res + math.pi, 2 * math.pi) - math.pi
    np.testing.assert_allclose(res, 0.0, atol=5e-3)


@pytest.mark.parametrize("name", ["rolling", "sidewinding"])
def test_cpg_switch_is_smooth_where_the_sinusoid_jumps(name):
    p0, p1 = transitions_3d()[(name, "frequency")]
    t = np.arange(0.0, 8.0, DT)
    ts = 3.0
    steps = {}
    for label, ctrl in (("cpg", CPG3DController(p0, start="steady")),
                        ("sin", Gait3DController(p0))):
        out = []
        for tk in t:
            if tk >= ts - 1e-9 and ctrl.params is p0:
                ctrl.params = p1
            out.append(ctrl.targets(float(tk)))
        steps[label] = np.abs(np.diff(np.array(out), axis=0)).max(axis=1)
    steady_new = steps["cpg"][t[1:] > ts + 4.0].max()
    k = int(round(ts / DT)) - 1                    # the step into the switch
    assert steps["sin"][k] > 2.0 * steady_new      # the closed form jumps
    assert steps["cpg"].max() < 1.3 * steady_new   # the CPG does not


def test_cpg_drives_the_robot_like_the_closed_form():
    p = gait3d_preset("sidewinding")
    speeds = {}
    for label, ctrl in (("cpg", CPG3DController(p, start="steady")), ("sin", Gait3DController(p))):
        rec = Snake3D().run(ctrl, 4.0)
        speeds[label] = locomotion_speeds(rec.t, rec.com[:, :2], rec.body_axis, 1.0)
        assert np.all(np.abs(rec.joint_angles) < math.pi / 2)
    assert speeds["sin"].sideways > 0.03
    assert speeds["cpg"].sideways == pytest.approx(speeds["sin"].sideways, rel=1e-6)


@pytest.mark.parametrize("kwargs, err", [
    (dict(params=gait3d_preset("rolling", n_joints=3)), ValueError),
    (dict(params="rolling"), TypeError),
    (dict(params=gait3d_preset("rolling"), start="later"), ValueError),
    (dict(params=gait3d_preset("rolling"), max_step=0.01), ValueError),
    (dict(params=gait3d_preset("rolling"), cpg_params=GradientCPGParams(mu=(1.0, 2.0))),
     ValueError),
])
def test_bad_construction_raises(kwargs, err):
    with pytest.raises(err):
        CPG3DController(**kwargs)


def test_bad_switches_and_times_raise():
    ctrl = CPG3DController(gait3d_preset("rolling"))
    with pytest.raises(ValueError, match="n_joints"):
        ctrl.params = gait3d_preset("rolling", n_joints=11)
    with pytest.raises(ValueError, match="first_lateral"):
        ctrl.params = gait3d_preset("rolling").with_(first_lateral=False)
    with pytest.raises(TypeError):
        ctrl.params = 3.0
    ctrl.targets(1.0)
    with pytest.raises(ValueError, match="before"):
        ctrl.targets(0.5)


# -- R7b pieces ---------------------------------------------------------------------------
def test_switch_times_lie_on_the_control_grid_within_one_period():
    ts = switch_times(4)
    assert len(ts) == 4 and ts[0] == pytest.approx(2 * TRANSITION_3D_PERIOD, abs=DT / 2)
    assert ts[-1] - ts[0] < TRANSITION_3D_PERIOD
    for t in ts:
        assert t / DT == pytest.approx(round(t / DT), abs=1e-9)


def test_r7b_ratio_known_answer():
    t = np.round(np.arange(1, 101) * DT, 10)           # 0.05 … 5 s
    s = np.full(t.size, 2.0)
    s[(t > 0.1) & (t < 0.3)] = 5.0                      # an old peak, before the base period
    s[(t > 2.5) & (t <= 3.0)] = 4.0                     # steady peak before the switch at 3 s
    s[np.isclose(t, 3.5)] = 10.0                        # spike in the second after
    s[np.isclose(t, 4.5)] = 50.0                        # later than one second: ignored
    rec = SimpleNamespace(t=t, summed_torque_peak=s)
    assert r7b_ratio(rec, 3.0) == pytest.approx(10.0 / 4.0)
    with pytest.raises(ValueError):
        r7b_ratio(rec, 4.5)                             # record ends too early


def test_r7b_one_switch_cpg_below_sinusoid():
    p0, p1 = transitions_3d()[("rolling", "amplitude")]
    ts = switch_times(4)[1]
    rec_cpg = switched_run_3d(CPG3DController(p0, start="steady"), p1, ts)
    r_cpg = r7b_ratio(rec_cpg, ts)
    r_sin = r7b_ratio(switched_run_3d(Gait3DController(p0), p1, ts), ts)
    assert r_cpg < 1.5 < r_sin
