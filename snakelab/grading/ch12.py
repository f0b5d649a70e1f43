"""Exercises of chapter 12, the 3-D modular snake (thesis ch. 7, eq. 7.1).

12.1 the joint-angle vector of the extended gait equation (7.1) at one instant;
12.2 the parameter set that makes the robot roll: graded by simulating the learner's gait on
     the MuJoCo robot and checking that it moves sideways and turns about its own axis;
12.3 the sideways speed of a simulated sidewinding run, from its record.

Cases are drawn from fixed seeds; expected answers come from the reference implementation at
grading time.
"""

from __future__ import annotations

import math

from snakelab.grading.core import Case, Exercise, case_rng, close, fmt, num

#: Units of the case parameters of chapter 12.
UNITS = {"N": "", "A_lateral": "rad", "A_dorsal": "rad", "first_lateral": "", "t": "s",
         "A": "rad", "ω": "rad/s", "f": "Hz", "periods": ""}


def _cases_12_1() -> list[Case]:
    from snakelab.gait import Gait3DParams

    rng = case_rng(1201)
    cases = []
    for k in range(5):
        n = int(rng.integers(4, 16))
        amp_l, amp_d = (float(v) for v in rng.uniform(0.05, 0.6, 2))
        p = Gait3DParams(
            n_joints=n, amplitude_lateral=amp_l, amplitude_dorsal=amp_d,
            frequency_lateral=float(rng.uniform(0.5, 6.0)),
            frequency_dorsal=float(rng.uniform(0.5, 6.0)),
            spatial_lateral=float(rng.uniform(-2.0, 2.0)),
            spatial_dorsal=float(rng.uniform(-2.0, 2.0)),
            offset_lateral=float(rng.uniform(-0.3, 0.3)) if k else 0.0,
            offset_dorsal=float(rng.uniform(-0.3, 0.3)) if k else 0.0,
            phase_offset=float(rng.uniform(-math.pi, math.pi)),
            p_head=float(rng.uniform(0.3, 1.0)) if k > 1 else 1.0,
            p_tail=float(rng.uniform(0.3, 1.0)) if k > 1 else 1.0,
            first_lateral=bool(k != 3))
        t = float(rng.uniform(0.0, 5.0))
        cases.append(Case("", (p, t), params={"N": n, "A_lateral": amp_l, "A_dorsal": amp_d,
                                              "first_lateral": p.first_lateral, "t": t}))
    return cases


def _gait_angles_reference(params, t):
    from snakelab.gait import gait3d_joint_angles

    return gait3d_joint_angles(params, float(t))


# -- 12.2 -----------------------------------------------------------------------------------
def _rolling_reference(n_joints, amplitude, frequency):
    from snakelab.gait import gait3d_preset

    return gait3d_preset("rolling", n_joints=n_joints, amplitude=amplitude, frequency=frequency)


def _cases_12_2() -> list[Case]:
    rng = case_rng(1202)
    cases = []
    for n in (13, 9, 11):
        amp = float(rng.uniform(math.radians(8.0), math.radians(14.0)))
        omega = float(rng.uniform(0.75 * math.pi, 1.25 * math.pi))
        cases.append(Case("", (n, amp, omega), params={"N": n, "A": amp, "ω": omega}))
    return cases


def rolling_motion(params) -> tuple[float, float, float]:
    """Simulate ``params`` on the MuJoCo robot for 1 s + one period + 0.5 s.

    Returns:
        (sideways speed m/s, speed along the body m/s, turns of the head about its long axis),
        measured after the first second.
    """
    from snakelab.analysis import head_roll_turns, locomotion_speeds
    from snakelab.tasks import run_gait_3d

    period = 2.0 * math.pi / max(params.frequency_lateral, 1e-3)
    period = min(period, 4.0)
    rec = run_gait_3d(params, 1.0 + period + 0.5)
    sp = locomotion_speeds(rec.t, rec.com[:, :2], rec.body_axis, 1.0, window=period)
    return sp.sideways, sp.along, head_roll_turns(rec.after(1.0).head_quat)


def _compare_rolling(got, expected) -> tuple[bool, str]:
    from snakelab.gait import Gait3DParams

    if not isinstance(got, Gait3DParams):
        return False, f"got {fmt(got)}, which is not a Gait3DParams"
    if got.n_joints != expected.n_joints:
        return False, f"n_joints {got.n_joints} instead of {expected.n_joints}"
    if got.first_lateral != expected.first_lateral:
        return False, "first_lateral must be True (the robot's joint 1 is lateral)"
    try:
        side, along, turns = rolling_motion(got)
    except Exception as exc:  # noqa: BLE001 - a gait the robot cannot take is feedback
        return False, f"the robot could not run this gait ({type(exc).__name__}: {exc})"
    e_side, _, e_turns = rolling_motion(expected)
    # sizes only, in either direction (the criterion's): a signed answer beside an unsigned
    # reference read as a sign mistake
    msg = (f"sideways {num(100 * abs(side), '.1f')} cm/s, along {num(100 * abs(along), '.1f')} "
           f"cm/s, head {num(abs(turns), '.2f')} turns, each in either direction (reference: "
           f"sideways {100 * abs(e_side):.1f} cm/s, {abs(e_turns):.2f} turns)")
    ok = (abs(side) >= 0.5 * abs(e_side) and abs(along) <= 0.5 * abs(side)
          and abs(turns) >= 0.5 * abs(e_turns))
    return ok, ("" if ok else "the robot does not roll sideways: " + msg)


# -- 12.3 -----------------------------------------------------------------------------------
def _sideways_reference(t, com_xy, body_axis):
    from snakelab.analysis import sideways_speed

    return sideways_speed(t, com_xy, body_axis)


def _cases_12_3() -> list[Case]:
    from snakelab.gait import gait3d_preset
    from snakelab.tasks import run_gait_3d

    rng = case_rng(1203)
    cases = []
    for _ in range(3):
        amp = float(rng.uniform(20.0, 40.0))
        f = float(rng.uniform(0.3, 0.6))
        periods = 1 if f < 0.45 else 2
        gait = gait3d_preset("sidewinding", amplitude=math.radians(amp),
                             frequency=2.0 * math.pi * f)
        rec = run_gait_3d(gait, 0.5 + periods / f)
        r = rec.after(0.5)
        cases.append(Case("sidewinding run", (r.t, r.com[:, :2], r.body_axis),
                          params={"A": math.radians(amp), "f": f, "periods": periods}))
    return cases


EXERCISES = [
    Exercise(
        id="12.1", title="joint angles of the 3-D gait (eq. 7.1)", name="gait_angles",
        reference=_gait_angles_reference, cases=_cases_12_1, compare=close(1e-9, 1e-12),
        units=UNITS, unit="rad",
        hint="group index g = (n−1)//2 + 1; lateral joints use C_odd, A_odd, Ω_odd, ω_odd and no "
             "δ, dorsal ones the even set plus δ; P_n is linear from p_head (n=1) to p_tail (n=N)"),
    Exercise(
        id="12.2", title="a parameter set that makes the robot roll", name="rolling_params",
        reference=_rolling_reference, cases=_cases_12_2, compare=_compare_rolling, units=UNITS,
        hint="bend the whole body into one arc (Ω = 0 for both groups), give lateral and dorsal "
             "joints the same amplitude and frequency and shift the dorsal wave by a quarter "
             "period (δ = π/2), so that the arc turns about the body axis"),
    Exercise(
        id="12.3", title="sideways speed of sidewinding from a record", name="sideways_speed",
        reference=_sideways_reference, cases=_cases_12_3, compare=close(1e-6, 1e-9), units=UNITS,
        unit="m/s",
        hint="net displacement (last − first centre of mass) ÷ elapsed time, projected on the "
             "left normal (−a_y, a_x) of the normalised mean body axis a"),
]
