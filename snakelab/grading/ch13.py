"""Exercises of chapter 13, the 3-D modular snake tracks a target (beyond the thesis; §8.3.1,
docs/conventions.md#steered-sidewinding, #head-still-3d, #tracking-3d).

13.1 the head's two compensating joint angles from the body's joint angles (forward
     kinematics, the body's principal axis, the fixed point of the head's own share);
13.2 the turning command of the steered sidewinding gait: the lateral offset C_odd that a
     curvature command asks for, read from a measured (not necessarily monotone) table;
13.3 the transfer question: the curvature the 3-D snake turns with when a network trained on
     the planar snake asks for a bias C.

Cases are drawn from fixed seeds (random joint configurations, tables and gaits the learner
has not seen); the expected answers come from the package's own functions at grading time.
"""

from __future__ import annotations

import math

import numpy as np

from snakelab.grading.core import Case, Exercise, case_rng, close

#: Units of the case parameters of chapter 13.
UNITS = {"N": "", "first_lateral": "", "rows": "", "commands": "", "A": "rad", "β": "rad",
         "κ_max": "1/m"}

#: m, the planar snake's module length and its tightest turning radius (Table A.1), which
#: exercise 13.3 uses to give a bias its share of the planar turning range.
PLANAR_MODULE_LENGTH = 0.35
PLANAR_MIN_RADIUS = 1.0


# -- 13.1 -----------------------------------------------------------------------------------
def _head_angles_reference(joint_angles, lateral_mask):
    from snakelab.gait import head_compensation_3d

    return head_compensation_3d(joint_angles, lateral_mask)


def _cases_13_1() -> list[Case]:
    rng = case_rng(1301)
    cases = []
    for k in range(6):
        n = 13 if k == 0 else int(rng.integers(9, 16))     # the head's share is small
        first_lateral = k not in (2, 5)
        lateral = (np.arange(n) % 2 == 0) == first_lateral
        spread = float(rng.uniform(0.2, 0.7))
        phi = rng.uniform(-spread, spread, n)
        label = "the robot's 13 joints" if n == 13 and first_lateral else ""
        cases.append(Case(label, (phi, lateral), params={"N": n, "first_lateral": first_lateral}))
    return cases


# -- 13.2 -----------------------------------------------------------------------------------
def offset_for_curvature(curvature, table) -> np.ndarray:
    """C_odd (rad) for curvature commands κ (1/m): the table made monotone by
    :func:`snakelab.gait.sidewinding.monotone_table`, read by linear interpolation (what
    :meth:`snakelab.gait.SidewindingSteering.offset_for_curvature` does on the shipped tables).

    Args:
        curvature: commands, 1/m, (K,).
        table: ``{"offset_deg": (...), "curvature": (...)}`` as
            :data:`snakelab.gait.STEERING_TABLE` holds them.
    """
    from snakelab.gait.sidewinding import monotone_table

    offs, curv = monotone_table(table["offset_deg"], table["curvature"])
    return np.radians(np.interp(np.asarray(curvature, dtype=float), curv, offs))


def _command_range(table) -> float:
    from snakelab.gait.sidewinding import monotone_table

    _, curv = monotone_table(table["offset_deg"], table["curvature"])
    return float(min(-curv[0], curv[-1]))


def _synthetic_table(rng: np.random.Generator) -> dict:
    """A measured-looking table: a noisy increasing curve with dips, both signs."""
    rows = int(rng.integers(9, 22))
    top = float(rng.uniform(6.0, 12.0))
    offs = np.linspace(-top, top, rows)
    gain = float(rng.uniform(0.1, 0.3))
    bias = float(rng.uniform(-0.4, 0.6))
    curv = bias + gain * offs + 0.004 * offs ** 3 * float(rng.uniform(0.0, 1.0))
    curv = curv + rng.normal(0.0, 0.6 * gain * (offs[1] - offs[0]), rows)
    span = float(np.ptp(curv))
    curv[0], curv[-1] = min(curv[0], -0.2 * span), max(curv[-1], 0.2 * span)
    return {"offset_deg": tuple(round(float(o), 4) for o in offs),
            "curvature": tuple(round(float(c), 4) for c in curv)}


def _cases_13_2() -> list[Case]:
    from snakelab.gait import STEERING_TABLE

    rng = case_rng(1302)
    tables = [("the shipped table", STEERING_TABLE[False]),
              ("the shipped table, head compensated", STEERING_TABLE[True])]
    tables += [("a measured table", _synthetic_table(rng)) for _ in range(3)]
    cases = []
    for label, table in tables:
        kmax = _command_range(table)
        k = np.concatenate([[-kmax, 0.0, kmax], rng.uniform(-kmax, kmax, 9)])
        table = {"offset_deg": tuple(table["offset_deg"]), "curvature": tuple(table["curvature"])}
        cases.append(Case(label, (k, table), params={"rows": len(table["offset_deg"]),
                                                     "commands": k.size}))
    return cases


# -- 13.3 -----------------------------------------------------------------------------------
def curvature_for_bias(bias, gait, max_curvature) -> np.ndarray:
    """κ (1/m, + left) of the 3-D gait for the planar decoder's bias C (rad): the same share of
    each snake's turning range, κ = κ_max·clip(C/C_1, −1, 1) with C_1 = l_e/(N·r_min), the
    bias at which the planar gait ``gait`` turns on its tightest radius r_min = 1 m
    (:class:`snakelab.tasks.tracking3d.CurvatureGait`; l_e with the period-mean reference,
    :func:`snakelab.gait.effective_length`, module length 0.35 m).

    Args:
        bias: C, rad, (K,).
        gait: the planar gait (:class:`snakelab.gait.SlitheringParams`).
        max_curvature: κ_max, 1/m, the 3-D gait's command range.
    """
    from snakelab.gait import effective_length

    le = effective_length(gait.amplitude, gait.phase_lag, gait.n_joints, PLANAR_MODULE_LENGTH)
    full = le / (gait.n_joints * PLANAR_MIN_RADIUS)
    return float(max_curvature) * np.clip(np.asarray(bias, dtype=float) / full, -1.0, 1.0)


def _cases_13_3() -> list[Case]:
    from snakelab.gait import SidewindingSteering, SlitheringParams
    from snakelab.tasks.common import tracking_gait

    rng = case_rng(1303)
    settings = [(tracking_gait(), SidewindingSteering(head_compensation=True).max_curvature)]
    for _ in range(3):
        g = SlitheringParams(amplitude=math.radians(float(rng.uniform(20.0, 45.0))),
                             phase_lag=float(rng.uniform(math.pi / 9, math.pi / 3)),
                             n_joints=int(rng.integers(6, 11)))
        settings.append((g, float(rng.uniform(0.8, 2.5))))
    from snakelab.gait import effective_length

    cases = []
    for k, (g, kmax) in enumerate(settings):
        # biases in units of the case's C_1: six inside ±C_1, and in every case two beyond it,
        # one on each side, so that a missing clip shows in each case
        c1 = effective_length(g.amplitude, g.phase_lag, g.n_joints,
                              PLANAR_MODULE_LENGTH) / (g.n_joints * PLANAR_MIN_RADIUS)
        share = np.concatenate([[0.0], rng.uniform(-0.95, 0.95, 6), rng.uniform(1.2, 3.0, 1),
                                -rng.uniform(1.2, 3.0, 1), rng.uniform(-3.0, 3.0, 1)])
        b = c1 * share
        label = "the tracking gait and the compensated 3-D table" if k == 0 else ""
        cases.append(Case(label, (b, g, kmax), params={"A": g.amplitude, "β": g.phase_lag,
                                                       "N": g.n_joints, "κ_max": kmax}))
    return cases


EXERCISES = [
    Exercise(
        id="13.1", title="head compensation from the joint angles in 3-D", name="head_angles",
        reference=_head_angles_reference, cases=_cases_13_1, compare=close(0.0, 4e-4),
        units=UNITS, unit="rad",
        hint="place modules 0 … N with module_frames (φ_1, φ_2 set to your current guess), take "
             "the first principal axis of their centres signed tail → head, express it in "
             "module 2's frame (R_2ᵀ·d) and set φ_1 = asin d_y, φ_2 = atan2(d_z, d_x) (joint 1 "
             "lateral; swap y and z when joint 1 is dorsal); repeat from φ_1 = φ_2 = 0 until "
             "it no longer changes"),
    Exercise(
        id="13.2", title="the turning command: C_odd from a measured table",
        name="offset_for_curvature", reference=offset_for_curvature, cases=_cases_13_2,
        compare=close(1e-9, 1e-12), units=UNITS, unit="rad",
        hint="pool adjacent rows whose curvature does not increase (replace them by their mean "
             "offset and mean curvature, and repeat) so the table is strictly increasing, then "
             "interpolate the offset against the curvature (np.interp(κ, curvatures, offsets)) "
             "and convert degrees to radians"),
    Exercise(
        id="13.3", title="the transfer: the 3-D curvature of a planar bias",
        name="curvature_for_bias", reference=curvature_for_bias, cases=_cases_13_3,
        compare=close(1e-9, 1e-12), units=UNITS, unit="1/m",
        hint="C_1 = l_e/(N·1 m) with l_e = effective_length(A, β, N, 0.35) (the period-mean "
             "reference, not the head's); κ = κ_max·clip(C/C_1, −1, 1)"),
]
