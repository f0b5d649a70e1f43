"""Every public entry point refuses its typical bad inputs with a clear error.

The public names are read from the ``__all__`` of each library subpackage (``snakelab.gait``,
``cpg``, ``snn``, ``coding``, ``analysis``, ``sim2d``, ``sim3d``, ``control``, ``tasks``; the apps
are not walked). Each name has either rows in :data:`ROWS` (bad
inputs: a wrong type, NaN or inf, a value out of range, a wrong shape) or an entry in
:data:`EXEMPT` that says why it has none (a constant, a record of results, a protocol, a function
without arguments). :func:`test_every_public_name_is_listed` fails when a name is added to an
``__all__`` and to neither table, so a new entry point cannot be forgotten.

A row is ``(parameter, call)``: ``call()`` must raise a ``ValueError`` or ``TypeError`` whose
message contains ``parameter`` as a whole word (``dt`` inside ``dtype``, or ``t`` inside any word,
does not count). Every call constructs and calls once (no long simulation).
"""

from __future__ import annotations

import dataclasses
import importlib
import math
import re
from pathlib import Path

import numpy as np
import pytest

import snakelab.analysis as an
import snakelab.coding as co
import snakelab.control as ct
import snakelab.cpg as cp
import snakelab.gait as ga
import snakelab.sim2d as s2
import snakelab.snn as sn
import snakelab.tasks as tk

SUBPACKAGES = ("gait", "cpg", "snn", "coding", "analysis", "sim2d", "sim3d", "control", "tasks")
NAN, INF = math.nan, math.inf
GAIT = ga.SlitheringParams()
LATERAL_3D = ga.Gait3DParams().lateral_mask
CLEAR = (ValueError, TypeError)


def _sim3d():
    return importlib.import_module("snakelab.sim3d")


def _proximity_encoder():
    return co.ProximityEncoder(3)


def _missing(tmp=Path("/nonexistent/snakelab/no_such_network.npz")):
    return tmp


def _blocked_start():
    """The obstacle-training scene with a cylinder on the snake's body behind the head."""
    w = tk.obstacle_training()
    w.add_cylinder((-2.0, 0.0), 0.3)
    return w


def _blocked_path():
    """A scene whose target runs into a box."""
    w = s2.World(name="blocked")
    w.add_box((4.0, 0.0), (0.5, 0.5))
    w.set_target(tk.PolylinePath([(0.0, 0.0), (8.0, 0.0)]))
    w.extras["start_pose"] = (-1.0, 0.0, 0.0)
    return w


def _concrete_cpg(name: str):
    """An 8-oscillator instance of CPG class ``name`` (the abstract ChainCPG: a GradientCPG)."""
    return (cp.GradientCPG if name == "ChainCPG" else getattr(cp, name))(8)


def _tracker():
    from snakelab.tasks.tracking import tracking_network

    return tracking_network(0, plastic=False)


# The record of bad inputs, entry point -> [(parameter the message must name, call), ...].
ROWS: dict[str, list[tuple[str, object]]] = {
    # ------------------------------------------------------------------------------- gait
    "gait.SlitheringParams": [
        ("amplitude", lambda: ga.SlitheringParams(amplitude=NAN)),
        ("amplitude", lambda: ga.SlitheringParams(amplitude="0.5")),
        ("n_joints", lambda: ga.SlitheringParams(n_joints=1)),
        ("n_joints", lambda: ga.SlitheringParams(n_joints=8.0)),
        ("bias", lambda: ga.SlitheringParams(bias=INF)),
        ("amplitude_deg", lambda: ga.SlitheringParams.from_degrees("40")),
    ],
    "gait.joint_angles": [
        ("params", lambda: ga.joint_angles({}, 0.0)),
        ("t", lambda: ga.joint_angles(GAIT, NAN)),
        ("t", lambda: ga.joint_angles(GAIT, np.zeros((2, 2)))),
    ],
    "gait.joint_rates": [
        ("params", lambda: ga.joint_rates(None, 0.0)),
        ("t", lambda: ga.joint_rates(GAIT, INF)),
    ],
    "gait.wave_phase": [
        ("params", lambda: ga.wave_phase("x", 0.0)),
        ("t", lambda: ga.wave_phase(GAIT, NAN)),
    ],
    "gait.body_profile": [
        ("p_head", lambda: ga.body_profile(NAN, 1.0, 8)),
        ("p_tail", lambda: ga.body_profile(1.0, 2.0, 8)),
        ("n_joints", lambda: ga.body_profile(1.0, 1.0, 1)),
    ],
    "gait.serpentine_curvature": [
        ("s", lambda: ga.serpentine_curvature(NAN, 0.5, 1.0)),
        ("s", lambda: ga.serpentine_curvature(INF, 0.5, 1.0)),
        ("s", lambda: ga.serpentine_curvature("x", 0.5, 1.0)),
        ("wavelength", lambda: ga.serpentine_curvature(0.0, 0.5, 0.0)),
        ("alpha", lambda: ga.serpentine_curvature(0.0, NAN, 1.0)),
    ],
    "gait.serpentine_angle": [
        ("s", lambda: ga.serpentine_angle(NAN, 0.5, 1.0)),
        ("s", lambda: ga.serpentine_angle([0.0, INF], 0.5, 1.0)),
        ("wavelength", lambda: ga.serpentine_angle(0.0, 0.5, -1.0)),
    ],
    "gait.serpentine_joint_angles": [
        ("alpha", lambda: ga.serpentine_joint_angles(NAN, 1.0, 0.35, 8)),
        ("wavelength", lambda: ga.serpentine_joint_angles(0.5, 0.0, 0.35, 8)),
        ("module_length", lambda: ga.serpentine_joint_angles(0.5, 1.0, -1.0, 8)),
        ("n_joints", lambda: ga.serpentine_joint_angles(0.5, 1.0, 0.35, "8")),
    ],
    "gait.wave_amplitude": [
        ("alpha", lambda: ga.wave_amplitude(NAN, 1.0, 0.35)),
        ("wavelength", lambda: ga.wave_amplitude(0.5, 0.0, 0.35)),
        ("module_length", lambda: ga.wave_amplitude(0.5, 1.0, INF)),
    ],
    "gait.module_angles": [
        ("amplitude", lambda: ga.module_angles(2.0, 0.7, 8)),
        ("phase_lag", lambda: ga.module_angles(0.5, NAN, 8)),
        ("n_joints", lambda: ga.module_angles(0.5, 0.7, 0)),
    ],
    "gait.effective_length": [
        ("module_length", lambda: ga.effective_length(0.5, 0.7, 8, 0.0)),
        ("reference", lambda: ga.effective_length(0.5, 0.7, 8, 0.35, reference="tail")),
        ("n_phases", lambda: ga.effective_length(0.5, 0.7, 8, 0.35, n_phases=0)),
    ],
    "gait.turning_radius": [
        ("bias", lambda: ga.turning_radius(NAN, 0.5, 0.7, 8, 0.35)),
        ("bias", lambda: ga.turning_radius(2.0, 0.5, 0.7, 8, 0.35)),
        ("amplitude", lambda: ga.turning_radius(0.1, "a", 0.7, 8, 0.35)),
    ],
    "gait.bias_for_radius": [
        ("radius", lambda: ga.bias_for_radius("abc", 0.5, 0.7, 8, 0.35)),
        ("radius", lambda: ga.bias_for_radius(None, 0.5, 0.7, 8, 0.35)),
        ("radius", lambda: ga.bias_for_radius(NAN, 0.5, 0.7, 8, 0.35)),
        ("radius", lambda: ga.bias_for_radius(0.0, 0.5, 0.7, 8, 0.35)),
        ("radius", lambda: ga.bias_for_radius(0.01, 0.5, 0.7, 8, 0.35)),
    ],
    "gait.turning_radius_printed": [
        ("bias", lambda: ga.turning_radius_printed(INF, 0.5, 0.7, 8, 0.35)),
        ("module_length", lambda: ga.turning_radius_printed(0.1, 0.5, 0.7, 8, -1.0)),
    ],
    "gait.head_compensation_angle": [
        ("phase_lag", lambda: ga.head_compensation_angle(np.zeros(7), NAN)),
        ("rest_joint_angles", lambda: ga.head_compensation_angle([0.0, NAN, 0.0], 0.7)),
    ],
    "gait.head_compensation_coefficients": [
        ("n_joints", lambda: ga.head_compensation_coefficients(1, 0.7)),
        ("phase_lag", lambda: ga.head_compensation_coefficients(8, INF)),
    ],
    "gait.head_relative_heading": [
        ("phase_lag", lambda: ga.head_relative_heading(np.zeros(8), NAN)),
        ("joint_angles_all", lambda: ga.head_relative_heading([0.0, NAN, 0.0, 0.0], 0.7)),
    ],
    "gait.chain_pose": [
        ("head_pose", lambda: ga.chain_pose((0.0, 0.0), np.zeros(8), 0.35)),
        ("joint_angles", lambda: ga.chain_pose((0.0, 0.0, 0.0), [0.0, NAN], 0.35)),
        ("module_length", lambda: ga.chain_pose((0.0, 0.0, 0.0), np.zeros(8), -1.0)),
        ("module_length", lambda: ga.chain_pose((0.0, 0.0, 0.0), np.zeros(8), NAN)),
    ],
    "gait.simulate_noslip_chain": [
        ("duration", lambda: ga.simulate_noslip_chain(lambda t: np.zeros(8), lambda t: np.zeros(8), NAN)),
        ("dt", lambda: ga.simulate_noslip_chain(lambda t: np.zeros(8), lambda t: np.zeros(8), 1.0, dt=0.0)),
        ("head_pose", lambda: ga.simulate_noslip_chain(lambda t: np.zeros(8), lambda t: np.zeros(8), 1.0,
                                                       head_pose=(0.0, 0.0))),
    ],
    "gait.Gait3DParams": [
        ("n_joints", lambda: ga.Gait3DParams(n_joints=0)),
        ("amplitude_lateral", lambda: ga.Gait3DParams(amplitude_lateral=NAN)),
        ("frequency_dorsal", lambda: ga.Gait3DParams(frequency_dorsal="1")),
    ],
    "gait.gait3d_joint_angles": [
        ("params", lambda: ga.gait3d_joint_angles(GAIT, 0.0)),
        ("t", lambda: ga.gait3d_joint_angles(ga.Gait3DParams(), NAN)),
    ],
    "gait.gait3d_preset": [
        ("name", lambda: ga.gait3d_preset("moonwalk")),
        ("n_joints", lambda: ga.gait3d_preset("rolling", n_joints=0)),
        ("frequency", lambda: ga.gait3d_preset("rolling", frequency=NAN)),
    ],
    "gait.SidewindingSteering": [
        ("amplitude", lambda: ga.SidewindingSteering(amplitude=NAN)),
        ("frequency", lambda: ga.SidewindingSteering(frequency=-1.0)),
        ("frequency", lambda: ga.SidewindingSteering(frequency=math.pi)),      # no table for it
        ("head_compensation", lambda: ga.SidewindingSteering(head_compensation=1)),
        ("offsets", lambda: ga.SidewindingSteering(offsets=(0.1, 0.0), curvatures=(-1.0, 1.0))),
        ("curvatures", lambda: ga.SidewindingSteering(offsets=(-0.1, 0.1), curvatures=(1.0, -1.0))),
        ("curvature", lambda: ga.SidewindingSteering().offset_for_curvature(INF)),
        ("radius", lambda: ga.SidewindingSteering().curvature_for_radius(0.1)),
    ],
    "gait.check_heading": [
        ("heading", lambda: ga.check_heading(4.0)),
        ("heading", lambda: ga.check_heading(NAN)),
    ],
    "gait.wrap_angle": [("angle", lambda: ga.wrap_angle([0.0, NAN]))],
    "gait.module_frames": [
        ("joint_angles", lambda: ga.module_frames(np.full(13, NAN), LATERAL_3D)),
        ("lateral_mask", lambda: ga.module_frames(np.zeros(13), [1, 0])),
        ("pitch", lambda: ga.module_frames(np.zeros(13), LATERAL_3D, pitch=-1.0)),
    ],
    "gait.body_axis": [
        ("joint_angles", lambda: ga.body_axis(np.zeros(12), LATERAL_3D)),
        ("joint_angles", lambda: ga.body_axis(np.full(13, INF), LATERAL_3D)),
    ],
    "gait.head_axis_error": [
        ("joint_angles", lambda: ga.head_axis_error(np.full(13, NAN), LATERAL_3D)),
    ],
    "gait.head_compensation_3d": [
        ("joint_angles", lambda: ga.head_compensation_3d(np.full(13, NAN), LATERAL_3D)),
        ("lateral_mask", lambda: ga.head_compensation_3d(np.zeros(3), np.array([True, True, False]))),
        ("lateral_mask", lambda: ga.head_compensation_3d(np.zeros(2), np.array([True, False]))),
    ],
    "gait.yaw_pitch_roll": [("rotations", lambda: ga.yaw_pitch_roll(np.zeros((3, 2))))],
    # -------------------------------------------------------------------------------- cpg
    # ChainCPG is the abstract base: its own advance/step are called on a concrete GradientCPG.
    **{f"cpg.{name}": [
        ("n_oscillators", (lambda c=name: getattr(cp, c)(0))),
        ("n_oscillators", (lambda c=name: getattr(cp, c)(8.5))),
        ("t", (lambda c=name: getattr(cp, c).advance(_concrete_cpg(c), NAN))),
        ("t", (lambda c=name: getattr(cp, c).advance(_concrete_cpg(c), INF))),
        ("dt", (lambda c=name: getattr(cp, c).step(_concrete_cpg(c), -0.01))),
        ("method", (lambda c=name: getattr(cp, c)(8, method="rk5"))),
    ] for name in ("ChainCPG", "GradientCPG", "KuramotoCPG", "HopfCPG", "VanDerPolCPG")},
    "cpg.CPGCommand": [
        ("frequency", lambda: cp.CPGCommand(frequency=NAN)),
        ("amplitude", lambda: cp.CPGCommand(amplitude="0.5")),
        ("phase_lag", lambda: cp.CPGCommand(phase_lag=INF)),
    ],
    "cpg.GradientCPGParams": [
        ("mu", lambda: cp.GradientCPGParams(mu=-1.0)),
        ("a", lambda: cp.GradientCPGParams(a=NAN)),
    ],
    "cpg.KuramotoCPGParams": [
        ("coupling", lambda: cp.KuramotoCPGParams(coupling=NAN)),
        ("a", lambda: cp.KuramotoCPGParams(a=-1.0)),
    ],
    "cpg.HopfCPGParams": [
        ("gamma", lambda: cp.HopfCPGParams(gamma=NAN)),
        ("coupling", lambda: cp.HopfCPGParams(coupling="x")),
    ],
    "cpg.VanDerPolCPGParams": [
        ("alpha", lambda: cp.VanDerPolCPGParams(alpha=NAN)),
        ("a", lambda: cp.VanDerPolCPGParams(a=-1.0)),
    ],
    "cpg.incidence_matrix": [
        ("n", lambda: cp.incidence_matrix(0)),
        ("n", lambda: cp.incidence_matrix(2.5)),
    ],
    "cpg.coupling_matrices": [
        ("n", lambda: cp.coupling_matrices(0)),
        ("mu", lambda: cp.coupling_matrices(4, mu=NAN)),
    ],
    "cpg.printed_matrices": [
        ("n", lambda: cp.printed_matrices(-1)),
        ("mu", lambda: cp.printed_matrices(4, mu=NAN)),
    ],
    "cpg.convergence_tolerance": [
        ("x", lambda: cp.convergence_tolerance([0.0, NAN])),
        ("x", lambda: cp.convergence_tolerance("x")),
    ],
    "cpg.convergence_time": [
        ("threshold", lambda: cp.convergence_time(np.arange(3.0), np.zeros(3), NAN)),
        ("tolerance", lambda: cp.convergence_time(np.arange(3.0), np.zeros(2), 0.1)),
    ],
    "cpg.rk4_step": [
        ("dt", lambda: cp.rk4_step(lambda y: -y, np.ones(2), NAN)),
        ("f", lambda: cp.rk4_step(None, np.ones(2), 0.01)),
    ],
    "cpg.euler_step": [
        ("dt", lambda: cp.euler_step(lambda y: -y, np.ones(2), -0.1)),
        ("f", lambda: cp.euler_step("f", np.ones(2), 0.01)),
    ],
    "cpg.potential_grid": [
        ("mu", lambda: cp.potential_grid(NAN, [0.5, 0.5])),
        ("points", lambda: cp.potential_grid(1.0, [0.5, 0.5], points=1)),
    ],
    "cpg.phase_difference_paths": [
        ("duration", lambda: cp.phase_difference_paths(1.0, [0.5, 0.5], [[0.0, 0.0]], -1.0)),
        ("mu", lambda: cp.phase_difference_paths(NAN, [0.5, 0.5], [[0.0, 0.0]], 1.0)),
    ],
    "cpg.filter_step_response": [
        ("a", lambda: cp.filter_step_response(1.0, -1.0, np.arange(3.0))),
        ("target", lambda: cp.filter_step_response(NAN, 10.0, np.arange(3.0))),
        ("t", lambda: cp.filter_step_response(1.0, 10.0, [0.0, NAN])),
    ],
    "cpg.convergence_run": [
        ("duration", lambda: cp.convergence_run(1.0, np.zeros(4), 0.7, -1.0)),
        ("mu", lambda: cp.convergence_run(NAN, np.zeros(4), 0.7, 1.0)),
        ("dt", lambda: cp.convergence_run(1.0, np.zeros(4), 0.7, 1.0, dt=0.0)),
    ],
    # -------------------------------------------------------------------------------- snn
    "snn.LIFParams": [
        ("tau_m", lambda: sn.LIFParams(tau_m=-1.0)),
        ("C_m", lambda: sn.LIFParams(C_m=NAN)),
        ("V_th", lambda: sn.LIFParams(V_th="x")),
    ],
    "snn.RSTDPParams": [
        ("tau_c", lambda: sn.RSTDPParams(tau_c=0.0)),
        ("A_plus", lambda: sn.RSTDPParams(A_plus=NAN)),
    ],
    "snn.simulate_lif": [
        ("params", lambda: sn.simulate_lif(None, np.zeros((10, 1)))),
        ("dt", lambda: sn.simulate_lif(sn.LIFParams(), np.zeros((10, 1)), dt=0.0)),
        ("ex_input", lambda: sn.simulate_lif(sn.LIFParams(), np.full((10, 1), NAN))),
    ],
    "snn.lif_rate": [
        ("current", lambda: sn.lif_rate(sn.LIFParams(), NAN)),
        ("params", lambda: sn.lif_rate("p", 400.0)),
    ],
    "snn.poisson_counts": [
        ("rates", lambda: sn.poisson_counts([NAN], 10, 0.1, np.random.default_rng(0))),
        ("rates", lambda: sn.poisson_counts([-1.0], 10, 0.1, np.random.default_rng(0))),
        ("n_steps", lambda: sn.poisson_counts([10.0], 0, 0.1, np.random.default_rng(0))),
        ("dt", lambda: sn.poisson_counts([10.0], 10, 0.0, np.random.default_rng(0))),
        ("dt", lambda: sn.poisson_counts([10.0], 10, NAN, np.random.default_rng(0))),
        ("rng", lambda: sn.poisson_counts([10.0], 10, 0.1, 42)),
    ],
    "snn.poisson_events": [
        ("rates", lambda: sn.poisson_events([[1.0]], 10, 0.1, np.random.default_rng(0))),
        ("dt", lambda: sn.poisson_events([10.0], 10, -0.1, np.random.default_rng(0))),
    ],
    "snn.spike_times_to_counts": [
        ("times[0]", lambda: sn.spike_times_to_counts([np.array([NAN])], 10, 0.1)),
        ("n_steps", lambda: sn.spike_times_to_counts([np.array([0.1])], -1, 0.1)),
        ("dt", lambda: sn.spike_times_to_counts([np.array([0.1])], 10, 0.0)),
        ("times", lambda: sn.spike_times_to_counts(3.0, 10, 0.1)),
    ],
    "snn.counts_to_times": [
        ("counts", lambda: sn.counts_to_times(np.zeros(3), 0.1)),
        ("dt", lambda: sn.counts_to_times(np.zeros((3, 1)), NAN)),
    ],
    "snn.RSTDPNetwork": [
        ("n_inputs", lambda: sn.RSTDPNetwork(0)),
        ("n_outputs", lambda: sn.RSTDPNetwork(4, "2")),
        ("dt", lambda: sn.RSTDPNetwork(4, 2, dt=NAN)),
        ("rng", lambda: sn.RSTDPNetwork(4, 2, rng="seed")),
        ("rng", lambda: sn.RSTDPNetwork(4, 2, rng=-1)),
        ("path", lambda: sn.RSTDPNetwork.load(_missing())),
        ("rates", lambda: sn.RSTDPNetwork(4, 2).step(np.full(4, NAN))),
    ],
    "snn.HiddenRSTDPNetwork": [
        ("n_hidden", lambda: sn.HiddenRSTDPNetwork(4, 0, 2)),
        ("n_inputs", lambda: sn.HiddenRSTDPNetwork(0, 3, 2)),
        ("n_outputs", lambda: sn.HiddenRSTDPNetwork(4, 3, 0)),
        ("rng", lambda: sn.HiddenRSTDPNetwork(4, 3, 2, rng=1.5)),
        ("path", lambda: sn.HiddenRSTDPNetwork.load(_missing())),
    ],
    "snn.save_network": [
        ("net", lambda: sn.save_network("net", "/tmp/x.npz")),
    ],
    "snn.MaskedRSTDPNetwork": [
        ("mask", lambda: sn.MaskedRSTDPNetwork(np.ones(3, bool))),
        ("mask", lambda: sn.MaskedRSTDPNetwork(np.array([[True, False]] * 3))),
        ("w_init", lambda: sn.MaskedRSTDPNetwork(np.eye(2, dtype=bool), w_init=np.ones((2, 2)))),
        ("rng", lambda: sn.MaskedRSTDPNetwork(np.eye(2, dtype=bool), rng=-1)),
    ],
    "snn.save_trained": [
        ("task", lambda: sn.save_trained("/tmp/x.npz", sn.RSTDPNetwork(4, 2), task="")),
        ("net", lambda: sn.save_trained("/tmp/x.npz", "net", task="tracking")),
    ],
    "snn.load_trained": [
        ("path", lambda: sn.load_trained(_missing(), task="tracking")),
        ("path", lambda: sn.load_trained(Path(__file__), task="tracking")),
        ("seed", lambda: sn.load_trained(_missing(), task="tracking", seed=-1)),
    ],
    "snn.read_trained": [
        ("path", lambda: sn.read_trained(_missing(), "tracking")),
        ("path", lambda: sn.read_trained(Path(__file__), "tracking")),
    ],
    "snn.load_network": [
        ("path", lambda: sn.load_network(_missing())),
        ("path", lambda: sn.load_network(Path(__file__))),
    ],
    "snn.stdp_window": [
        ("dt_ms", lambda: sn.stdp_window([NAN])),
        ("stdp", lambda: sn.stdp_window([1.0], stdp="x")),
    ],
    "snn.weight_change_write": [
        ("duration_ms", lambda: sn.weight_change_write(1.0, 1.0, -1.0)),
        ("c0", lambda: sn.weight_change_write(NAN, 1.0, 10.0)),
    ],
    "snn.weight_change_hold": [
        ("duration_ms", lambda: sn.weight_change_hold(1.0, 1.0, NAN)),
        ("n0", lambda: sn.weight_change_hold(1.0, "x", 10.0)),
    ],
    "snn.eligibility_trace": [
        ("pre_times", lambda: sn.eligibility_trace([NAN], [5.0], np.arange(3.0))),
        ("t", lambda: sn.eligibility_trace([1.0], [5.0], [NAN])),
    ],
    "snn.alpha_psc": [
        ("tau_syn", lambda: sn.alpha_psc(np.arange(3.0), 1.0, 0.0)),
        ("weight", lambda: sn.alpha_psc(np.arange(3.0), NAN, 2.0)),
        ("t_ms", lambda: sn.alpha_psc([NAN], 1.0, 2.0)),
    ],
    "snn.rheobase": [
        ("params", lambda: sn.rheobase(None)),
    ],
    "snn.fi_curve": [
        ("currents", lambda: sn.fi_curve([NAN])),
        ("duration_ms", lambda: sn.fi_curve([400.0], duration_ms=-1.0)),
        ("dt", lambda: sn.fi_curve([400.0], dt=0.0)),
    ],
    "snn.lif_response": [
        ("params", lambda: sn.lif_response(None, [1.0], 100.0)),
        ("duration_ms", lambda: sn.lif_response(sn.LIFParams(), [1.0], 100.0, duration_ms=NAN)),
        ("weight_ex", lambda: sn.lif_response(sn.LIFParams(), [1.0], NAN)),
    ],
    "snn.measured_window": [
        ("offsets_ms", lambda: sn.measured_window([NAN])),
        ("delay", lambda: sn.measured_window([5.0], delay=-1.0)),
    ],
    "snn.rstdp_run": [
        ("mode", lambda: sn.rstdp_run(mode="nope")),
        ("tau_c", lambda: sn.rstdp_run(tau_c=-1.0)),
        ("duration_ms", lambda: sn.rstdp_run(duration_ms=NAN)),
        # found by a probe: 500 ms (before the last pairing) gave an IndexError, 1025 ms ran
        # 1000 ms, a negative reward named an internal argument
        ("duration_ms", lambda: sn.rstdp_run(duration_ms=500.0, reward_time_ms=300.0)),
        ("duration_ms", lambda: sn.rstdp_run(duration_ms=1025.0, reward_time_ms=1020.0)),
        ("reward", lambda: sn.rstdp_run(reward=-1.0)),
    ],
    "snn.membrane_charging": [
        ("current", lambda: sn.membrane_charging(sn.LIFParams(), NAN, np.arange(3.0))),
        ("t_ms", lambda: sn.membrane_charging(sn.LIFParams(), 100.0, [NAN])),
    ],
    "snn.euler_psp": [
        # steps=0 is a valid empty integration (the PSP widget asks for it): -1 is the bad count
        ("steps", lambda: sn.euler_psp(sn.LIFParams(), 1.0, -1)),
        ("dt", lambda: sn.euler_psp(sn.LIFParams(), 1.0, 10, dt=0.0)),
        ("weight", lambda: sn.euler_psp(sn.LIFParams(), NAN, 10)),
    ],
    # ----------------------------------------------------------------------------- coding
    "coding.ImageRateParams": [
        ("grid", lambda: co.ImageRateParams(grid=(0, 16))),
        ("max_rate", lambda: co.ImageRateParams(max_rate=NAN)),
        ("channel", lambda: co.ImageRateParams(channel=5)),
    ],
    "coding.image_to_rates": [
        ("image", lambda: co.image_to_rates(np.zeros(3))),
        ("image", lambda: co.image_to_rates("x")),
        ("params", lambda: co.image_to_rates(np.zeros((64, 64, 3)), params="p")),
    ],
    "coding.ProximityEncoderParams": [
        ("dt", lambda: co.ProximityEncoderParams(dt=0.3)),
        ("dt", lambda: co.ProximityEncoderParams(dt=0.0)),
        ("window_ms", lambda: co.ProximityEncoderParams(window_ms=NAN)),
        ("a", lambda: co.ProximityEncoderParams(a=-1.0)),
        ("b", lambda: co.ProximityEncoderParams(b=1e-20)),    # its spike period overflowed
        ("d_max", lambda: co.ProximityEncoderParams(d_max=1e4)),  # ProximityInput's range
    ],
    "coding.ProximityEncoder": [
        ("params", lambda: co.ProximityEncoder(3, "x")),
        ("n_sensors", lambda: co.ProximityEncoder(0)),
        ("n_sensors", lambda: co.ProximityEncoder("3")),
        ("distances", lambda: _proximity_encoder().encode(np.zeros(2))),
        ("readings", lambda: _proximity_encoder().encode_counts(np.zeros(3))),
    ],
    "coding.proximity_input": [
        ("d_max", lambda: co.proximity_input([0.5], d_max=0.0)),
        ("d_max", lambda: co.proximity_input([0.5], d_max=1e4)),    # as the encoders' range
        ("distances", lambda: co.proximity_input("x")),
    ],
    "coding.EventAccumulator": [
        ("n_frames", lambda: co.EventAccumulator(0)),
        ("n_frames", lambda: co.EventAccumulator(2.5)),
    ],
    "coding.DVSEncoderParams": [
        ("n_frames", lambda: co.DVSEncoderParams(n_frames=0)),
        ("max_rate", lambda: co.DVSEncoderParams(max_rate=NAN)),
        ("grid", lambda: co.DVSEncoderParams(grid=(0, 8))),
        ("normalise", lambda: co.DVSEncoderParams(normalise="max")),
        ("count_max", lambda: co.DVSEncoderParams(normalise="window", count_max=5.0)),
    ],
    "coding.DVSEncoder": [
        ("params", lambda: co.DVSEncoder("x")),
    ],
    "coding.DecoderParams": [
        ("step_ms", lambda: co.DecoderParams(step_ms=0.0)),
        ("c_turn", lambda: co.DecoderParams(c_turn=NAN)),
    ],
    "coding.SteeringDecoder": [
        ("params", lambda: co.SteeringDecoder("x")),
        ("bias", lambda: co.SteeringDecoder(bias=NAN)),
        ("n_left", lambda: co.SteeringDecoder().decode(-1, 0)),
    ],
    "coding.MaskEncoder": [
        ("grid", lambda: co.MaskEncoder(grid=(0, 16))),
        ("max_rate", lambda: co.MaskEncoder(max_rate=NAN)),
        ("key", lambda: co.MaskEncoder(key=3)),
        ("mask", lambda: co.MaskEncoder().encode({"events": np.zeros((64, 64))})),
    ],
    "coding.ProximityInput": [
        ("d_max", lambda: co.ProximityInput(d_max=0.0)),
        ("key", lambda: co.ProximityInput(key=None)),
        ("proximity", lambda: co.ProximityInput().encode({"mask": np.zeros(3)})),
    ],
    "coding.EventRateEncoder": [
        ("params", lambda: co.EventRateEncoder(params="p")),
        ("key", lambda: co.EventRateEncoder(key=3)),
    ],
    "coding.bias_to_radius": [
        ("effective_length", lambda: co.bias_to_radius(0.1, -1.0, 8)),
        ("n_joints", lambda: co.bias_to_radius(0.1, 2.0, 0)),
        ("r_min", lambda: co.bias_to_radius(0.1, 2.0, 8, r_min=NAN)),
    ],
    # --------------------------------------------------------------------------- analysis
    "analysis.fit_circle": [
        ("points", lambda: an.fit_circle(np.zeros((5, 3)))),
        ("points", lambda: an.fit_circle([[0.0, 0.0], [NAN, 1.0], [1.0, 0.0]])),
        ("points", lambda: an.fit_circle(np.zeros((2, 2)))),
    ],
    "analysis.forward_speed": [
        ("points", lambda: an.forward_speed(np.arange(3.0), np.zeros((4, 2)))),
        ("period", lambda: an.forward_speed(np.arange(3.0), np.zeros((3, 2)), period=-1.0)),
        ("t", lambda: an.forward_speed([0.0, NAN, 2.0], np.zeros((3, 2)))),
    ],
    "analysis.head_roll_turns": [
        ("head_quat", lambda: an.head_roll_turns(np.zeros((5, 3)))),
        ("head_quat", lambda: an.head_roll_turns(np.full((5, 4), NAN))),
    ],
    "analysis.head_sway": [
        ("head_quat", lambda: an.head_sway(np.arange(5.0), np.zeros((5, 3)))),
        ("t0", lambda: an.head_sway(np.arange(5.0), np.tile([1.0, 0, 0, 0], (5, 1)), t0=9.0)),
    ],
    "analysis.head_angles_detrended": [
        ("head_quat", lambda: an.head_angles_detrended(np.arange(5.0), np.zeros((5, 3)))),
        ("t", lambda: an.head_angles_detrended([0.0, NAN, 2.0], np.tile([1.0, 0, 0, 0], (3, 1)))),
        ("t0", lambda: an.head_angles_detrended(np.arange(5.0), np.tile([1.0, 0, 0, 0], (5, 1)),
                                                t0=9.0)),
    ],
    "analysis.path_turning": [
        ("com_xy", lambda: an.path_turning(np.arange(5.0), np.zeros((4, 2)), 1.0)),
        ("period", lambda: an.path_turning(np.arange(5.0), np.zeros((5, 2)), -1.0)),
        ("period", lambda: an.path_turning(np.arange(5.0), np.zeros((5, 2)), 4.0)),
    ],
    "analysis.locomotion_speeds": [
        ("com_xy", lambda: an.locomotion_speeds(np.arange(3.0), np.zeros((2, 2)), np.zeros((3, 2)))),
        ("window", lambda: an.locomotion_speeds(np.arange(3.0), np.zeros((3, 2)), np.zeros((3, 2)),
                                                window=-1.0)),
    ],
    "analysis.path_length": [
        ("points", lambda: an.path_length(np.zeros(3))),
        ("points", lambda: an.path_length([[0.0, 0.0], [NAN, 0.0]])),
    ],
    "analysis.sideways_speed": [
        ("com_xy", lambda: an.sideways_speed(np.arange(3.0), np.zeros((3, 3)), np.zeros((3, 2)))),
        ("t", lambda: an.sideways_speed([0.0, INF, 1.0], np.zeros((3, 2)), np.zeros((3, 2)))),
    ],
    "analysis.torque_load": [
        ("joints", lambda: an.torque_load(np.zeros((3, 2)), joints="mean")),
        ("torques", lambda: an.torque_load(np.full((3, 2), NAN))),
    ],
    "analysis.track_deviation": [
        # a valid path here (a callable path was checked, and named, before the bad points)
        ("points", lambda: an.track_deviation(np.zeros((3, 2)), np.zeros(3))),
        ("path", lambda: an.track_deviation(np.zeros(3), np.zeros((3, 2)))),
    ],
    "analysis.transition_torque_ratio": [
        ("t_switch", lambda: an.transition_torque_ratio(np.arange(5.0), np.zeros((5, 2)), NAN)),
        ("joints", lambda: an.transition_torque_ratio(np.arange(5.0), np.zeros((5, 2)), 2.0, joints="x")),
        ("torques", lambda: an.transition_torque_ratio(np.arange(5.0), np.zeros((4, 2)), 2.0)),
    ],
    "analysis.turning_circle": [
        ("period", lambda: an.turning_circle(np.arange(5.0), np.zeros((5, 2)), -1.0, 0.0)),
        ("start", lambda: an.turning_circle(np.arange(5.0), np.zeros((5, 2)), 1.0, NAN)),
    ],
    "analysis.whole_periods": [
        ("period", lambda: an.whole_periods(np.arange(5.0), 0.0, 0.0)),
        ("start", lambda: an.whole_periods(np.arange(5.0), 1.0, INF)),
    ],
    "analysis.yaw_amplitude": [
        ("yaw", lambda: an.yaw_amplitude(np.arange(5.0), np.zeros(4))),
        ("period", lambda: an.yaw_amplitude(np.arange(5.0), np.zeros(5), period=NAN)),
    ],
    # ------------------------------------------------------------------------------ sim2d
    "sim2d.Snake2D": [
        ("params", lambda: s2.Snake2D("x")),
        ("head_pose", lambda: s2.Snake2D(head_pose=(0.0, 0.0))),
        ("head_pose", lambda: s2.Snake2D(head_pose=(0.0, NAN, 0.0))),
        ("controller", lambda: s2.Snake2D().run(lambda t, s: np.zeros(8), 0.1)),
        ("controller", lambda: s2.Snake2D().run("c", 0.1)),
        ("duration", lambda: s2.Snake2D().run(lambda t, s: (np.zeros(8), None), NAN)),
        ("targets", lambda: s2.Snake2D().step(np.zeros(3))),
    ],
    "sim2d.SnakeParams": [
        ("n_modules", lambda: s2.SnakeParams(n_modules=1)),
        ("module_length", lambda: s2.SnakeParams(module_length=-1.0)),
        ("friction_lateral", lambda: s2.SnakeParams(friction_lateral=NAN)),
    ],
    "sim2d.animate": [
        ("record", lambda: s2.animate("r")),
    ],
    "sim2d.animation_html": [
        ("animation", lambda: s2.animation_html("not an animation")),
    ],
    "sim2d.draw_snake": [
        ("positions", lambda: s2.draw_snake(None, np.zeros(3), np.zeros(3))),
    ],
    "sim2d.plot_top_view": [
        ("record", lambda: s2.plot_top_view("r")),
    ],
    "sim2d.Box": [
        ("center", lambda: s2.Box((0.0,))),
        ("size", lambda: s2.Box((0.0, 0.0), size=(-1.0, 1.0))),
        ("height", lambda: s2.Box((0.0, 0.0), height=NAN)),
    ],
    "sim2d.Cylinder": [
        ("radius", lambda: s2.Cylinder((0.0, 0.0), radius=0.0)),
        ("center", lambda: s2.Cylinder((NAN, 0.0))),
    ],
    "sim2d.TargetBall": [
        ("radius", lambda: s2.TargetBall(radius=-1.0)),
        ("path", lambda: s2.TargetBall(path="x")),
    ],
    "sim2d.Wall": [
        ("points", lambda: s2.Wall(((0.0, 0.0),))),
        ("height", lambda: s2.Wall(((0.0, 0.0), (1.0, 0.0)), height=NAN)),
        ("thickness", lambda: s2.Wall(((0.0, 0.0), (1.0, 0.0)), thickness=-1.0)),
    ],
    "sim2d.World": [
        ("height", lambda: s2.World().add_wall([(0.0, 0.0), (1.0, 0.0)], height=-1.0)),
        ("radius", lambda: s2.World().add_cylinder((0.0, 0.0), radius=NAN)),
    ],
    "sim2d.Camera": [
        ("world", lambda: s2.Camera().render("x", (0.0, 0.0, 0.0))),
        ("pose", lambda: s2.Camera().render(s2.World(), (0.0, 0.0))),
        ("params", lambda: s2.Camera("p")),
    ],
    "sim2d.CameraParams": [
        ("width", lambda: s2.CameraParams(width=0)),
        ("fov", lambda: s2.CameraParams(fov=NAN)),
    ],
    "sim2d.DVS": [
        ("params", lambda: s2.DVS("p")),
        ("world", lambda: s2.DVS().step("w", (0.0, 0.0, 0.0))),
    ],
    "sim2d.DVSSensorParams": [
        ("threshold", lambda: s2.DVSSensorParams(threshold=-1.0)),
        ("width", lambda: s2.DVSSensorParams(width=0)),
    ],
    "sim2d.ProximitySensorParams": [
        ("min_range", lambda: s2.ProximitySensorParams(min_range=NAN)),
        ("max_range", lambda: s2.ProximitySensorParams(max_range=0.05)),
        ("angles", lambda: s2.ProximitySensorParams(angles=(0.0,))),
    ],
    "sim2d.ProximitySensors": [
        ("params", lambda: s2.ProximitySensors("p")),
        ("world", lambda: s2.ProximitySensors().read("w", (0.0, 0.0, 0.0))),
        ("pose", lambda: s2.ProximitySensors().read(s2.World(), (0.0, NAN, 0.0))),
    ],
    "sim2d.Shading": [
        ("wall_ambient", lambda: s2.Shading(wall_ambient=NAN)),
        ("fog_distance", lambda: s2.Shading(fog_distance=-1.0)),
    ],
    "sim2d.cast_rays": [
        ("geometry", lambda: s2.cast_rays("g", np.zeros((1, 2)), np.zeros(1))),
        ("origins", lambda: s2.cast_rays(s2.World().geometry(), np.zeros((1, 3)), np.zeros(1))),
    ],
    "sim2d.dvs_events": [
        ("threshold", lambda: s2.dvs_events(np.zeros((4, 4)), np.zeros((4, 4)), threshold=-1.0)),
        ("current", lambda: s2.dvs_events(np.zeros((4, 4)), np.zeros((4, 5)))),
    ],
    "sim2d.log_intensity": [
        ("eps", lambda: s2.log_intensity(np.zeros((4, 4)), eps=0.0)),
        ("frame", lambda: s2.log_intensity("x")),
    ],
    "sim2d.luminance": [
        ("img", lambda: s2.luminance(np.zeros((4, 4, 2)))),
        ("img", lambda: s2.luminance("x")),
    ],
    "sim2d.ray_circle_hits": [
        ("circles", lambda: s2.ray_circle_hits(np.zeros((1, 2)), np.ones((1, 2)), np.zeros((1, 2)))),
        ("origins", lambda: s2.ray_circle_hits(np.zeros((1, 3)), np.ones((1, 2)), np.zeros((1, 3)))),
    ],
    "sim2d.ray_segment_hits": [
        ("segments", lambda: s2.ray_segment_hits(np.zeros((1, 2)), np.ones((1, 2)), np.zeros((1, 3)))),
        ("directions", lambda: s2.ray_segment_hits(np.zeros((1, 2)), np.full((1, 2), NAN), np.zeros((1, 4)))),
    ],
    "sim2d.red_mask": [
        ("img", lambda: s2.red_mask(np.zeros((4, 4)))),
        ("threshold", lambda: s2.red_mask(np.zeros((4, 4, 3)), threshold=NAN)),
    ],
    "sim2d.EightMaze": [
        ("segment", lambda: s2.EightMaze(segment=-1.0)),
        ("width", lambda: s2.EightMaze(width=NAN)),
    ],
    "sim2d.add_boundary": [
        ("world", lambda: s2.add_boundary("w", np.zeros((2, 2)), 1.0, 1.0)),
        ("path_pts", lambda: s2.add_boundary(s2.World(), np.zeros(3), 1.0, 1.0)),
        ("height", lambda: s2.add_boundary(s2.World(), np.zeros((2, 2)), 1.0, -1.0)),
        ("margin", lambda: s2.add_boundary(s2.World(), np.zeros((2, 2)), NAN, 1.0)),
    ],
    "sim2d.draw_world": [
        ("world", lambda: s2.draw_world("w")),
    ],
    "sim2d.eight_maze": [
        ("wall_height", lambda: s2.eight_maze(wall_height=-1.0)),
        ("wall_height", lambda: s2.eight_maze(wall_height="2")),
        ("thickness", lambda: s2.eight_maze(thickness=0.0)),
        ("segment", lambda: s2.eight_maze(segment=NAN)),
    ],
    "sim2d.mirror_y": [
        ("points", lambda: s2.mirror_y(np.zeros(3))),
        ("points", lambda: s2.mirror_y("x")),
    ],
    "sim2d.turtle_polyline": [
        ("start", lambda: s2.turtle_polyline((0.0,), 0.0, [(1.0, 0.0)])),
        ("heading", lambda: s2.turtle_polyline((0.0, 0.0), NAN, [(1.0, 0.0)])),
    ],
    # ------------------------------------------------------------------------------ sim3d
    "sim3d.ModularSnakeParams": [
        ("n_modules", lambda: _sim3d().ModularSnakeParams(n_modules=1)),
        ("total_length", lambda: _sim3d().ModularSnakeParams(total_length=NAN)),
        ("joint_limit", lambda: _sim3d().ModularSnakeParams(joint_limit=-1.0)),
    ],
    "sim3d.servo_torque_nm": [
        ("torque_kgcm", lambda: _sim3d().servo_torque_nm(NAN)),
        ("torque_kgcm", lambda: _sim3d().servo_torque_nm("12")),
    ],
    "sim3d.servo_speed_rad_s": [
        ("seconds_per_60deg", lambda: _sim3d().servo_speed_rad_s(0.0)),
        ("seconds_per_60deg", lambda: _sim3d().servo_speed_rad_s(INF)),
    ],
    "sim3d.build_mjcf": [
        ("params", lambda: _sim3d().build_mjcf("p")),
        # not "a b<": a legal MJCF model name (ElementTree escapes it, MuJoCo compiles it)
        ("name", lambda: _sim3d().build_mjcf(name=3)),
    ],
    "sim3d.build_model": [
        ("params", lambda: _sim3d().build_model("p")),
    ],
    "sim3d.joint_axes": [
        ("params", lambda: _sim3d().joint_axes(None)),
    ],
    "sim3d.make_renderer": [
        ("model", lambda: _sim3d().make_renderer("m")),
        ("width", lambda: _sim3d().make_renderer(_sim3d().build_model(), width=0)),
    ],
    "sim3d.Snake3D": [
        ("params", lambda: _sim3d().Snake3D("p")),
        ("heading", lambda: _sim3d().Snake3D(heading=NAN)),
        ("position", lambda: _sim3d().Snake3D(position=(0.0,))),
        ("joint_targets", lambda: _sim3d().Snake3D().step(np.zeros(2))),
    ],
    "sim3d.check_gait": [
        ("gait", lambda: _sim3d().check_gait("g", _sim3d().ModularSnakeParams())),
        ("snake", lambda: _sim3d().check_gait(ga.Gait3DParams(), "s")),
    ],
    # ---------------------------------------------------------------------------- control
    "control.CPG3DController": [
        ("params", lambda: ct.CPG3DController(GAIT)),
        ("max_step", lambda: ct.CPG3DController(ga.Gait3DParams(), max_step=0.0)),
        ("start", lambda: ct.CPG3DController(ga.Gait3DParams(), start="x")),
    ],
    "control.CPGController": [
        ("params", lambda: ct.CPGController("p")),
        ("compensation_source", lambda: ct.CPGController(compensation_source="x")),
        ("t0", lambda: ct.CPGController(t0=NAN)),
        ("max_step", lambda: ct.CPGController(max_step=-1.0)),
    ],
    "control.Gait3DController": [
        ("params", lambda: ct.Gait3DController(GAIT)),
        ("t0", lambda: ct.Gait3DController(ga.Gait3DParams(), t0=NAN)),
    ],
    "control.SteeredSidewindingController": [
        ("steering", lambda: ct.SteeredSidewindingController(GAIT)),
        ("curvature", lambda: ct.SteeredSidewindingController(curvature=NAN)),
        ("heading", lambda: ct.SteeredSidewindingController(heading=9.0)),
        ("gain", lambda: ct.SteeredSidewindingController(gain=0.0)),
        ("compensation_source", lambda: ct.SteeredSidewindingController(compensation_source="x")),
        ("radius", lambda: ct.SteeredSidewindingController().command_radius(-0.1)),
        ("offset", lambda: ct.SteeredSidewindingController().command_offset(NAN)),
    ],
    "control.SlitheringController": [
        ("params", lambda: ct.SlitheringController("p")),
        ("compensation_source", lambda: ct.SlitheringController(compensation_source="x")),
        ("t0", lambda: ct.SlitheringController(t0=INF)),
    ],
    "control.command_from_gait": [
        ("params", lambda: ct.command_from_gait("p")),
    ],
    "control.commands_from_gait3d": [
        ("params", lambda: ct.commands_from_gait3d(GAIT)),
    ],
    "control.switch_at": [
        ("t_switch", lambda: ct.switch_at(ct.SlitheringController(), GAIT, NAN)),
    ],
    # ------------------------------------------------------------------------------ tasks
    "tasks.Command": [
        ("bias", lambda: tk.Command(bias=NAN)),
        ("frequency", lambda: tk.Command(frequency="x")),
    ],
    "tasks.CommandSchedule": [
        ("events", lambda: tk.CommandSchedule([(NAN, tk.Command(bias=0.1))])),
        ("events", lambda: tk.CommandSchedule([(1.0, "c")])),
    ],
    "tasks.ControllerStack": [
        ("gait", lambda: tk.ControllerStack("g")),
        ("pathways", lambda: tk.ControllerStack(ct.SlitheringController(), pathways=3)),
    ],
    "tasks.Environment": [
        ("task", lambda: tk.Environment("t", tk.ControllerStack(ct.SlitheringController()))),
        ("seed", lambda: tk.Environment(tk.Locomotion(), tk.ControllerStack(ct.SlitheringController()),
                                        seed=-1)),
    ],
    "tasks.FunctionEncoder": [
        ("function", lambda: tk.FunctionEncoder("f")),
    ],
    "tasks.GaitStage": [
        ("controller", lambda: tk.GaitStage("c")),
    ],
    "tasks.Locomotion": [
        ("head_pose", lambda: tk.Locomotion(head_pose=(0.0, 0.0))),
        ("snake", lambda: tk.Locomotion(snake="s")),
    ],
    "tasks.Locomotion3D": [
        ("heading", lambda: tk.Locomotion3D(heading=NAN)),
        ("fps", lambda: tk.Locomotion3D(fps=0.0)),
    ],
    "tasks.ModularBody": [
        ("sim", lambda: tk.ModularBody("s")),
    ],
    "tasks.Pathway": [
        ("learn", lambda: tk.Pathway(None, None, None, learn="yes")),
    ],
    "tasks.PlanarBody": [
        ("robot", lambda: tk.PlanarBody("r")),
    ],
    "tasks.PolylinePath": [
        ("vertices", lambda: tk.PolylinePath(np.zeros(3))),
        ("speed", lambda: tk.PolylinePath([(0.0, 0.0), (1.0, 0.0)], speed=NAN)),
    ],
    "tasks.RecordOptions": [
        ("weights_every", lambda: tk.RecordOptions(weights_every=-1)),
        ("sensors", lambda: tk.RecordOptions(sensors="camera")),
    ],
    "tasks.SceneTask": [
        ("world", lambda: tk.SceneTask("w")),
        ("control_period", lambda: tk.SceneTask(s2.World(), control_period=0.0)),
    ],
    "tasks.SinePath": [
        ("speed", lambda: tk.SinePath(speed=-1.0)),
        ("side", lambda: tk.SinePath(side=0)),
        ("amplitude", lambda: tk.SinePath(amplitude=NAN)),
    ],
    "tasks.SteeringDecoderStage": [
        ("max_bias", lambda: tk.SteeringDecoderStage(max_bias=NAN)),
        ("decoder", lambda: tk.SteeringDecoderStage(decoder="d")),
    ],
    "tasks.as_track": [
        ("track", lambda: tk.as_track("t")),
        ("track", lambda: tk.as_track(np.zeros(3))),
        ("speed", lambda: tk.as_track([(0.0, 0.0), (1.0, 0.0)], speed=NAN)),
        ("track", lambda: tk.as_track(5)),                     # a TypeError, as documented
        # a (2, T) function passed the check at T = 2 (found by a probe)
        ("track", lambda: tk.as_track(lambda t: np.array([1.0, 2.0]) if np.ndim(t) == 0 else
                                      np.stack([np.zeros(np.size(t)), np.ones(np.size(t))]))),
    ],
    "tasks.double_sine": [
        ("speed", lambda: tk.double_sine(speed=NAN)),
        ("side", lambda: tk.double_sine(side=2)),
    ],
    "tasks.ladder_path": [
        ("n_waves", lambda: tk.ladder_path(n_waves=0)),
        ("wavelength", lambda: tk.ladder_path(wavelength=-1.0)),
    ],
    "tasks.obstacle_training": [
        ("obstacle_radius", lambda: tk.obstacle_training(obstacle_radius=-1.0)),
        ("wall_height", lambda: tk.obstacle_training(wall_height=NAN)),
    ],
    "tasks.run": [
        ("task", lambda: tk.run("t", tk.ControllerStack(ct.SlitheringController()), 1.0)),
        ("duration", lambda: tk.run(tk.Locomotion(), tk.ControllerStack(ct.SlitheringController()), NAN)),
        ("steps", lambda: tk.run(tk.Locomotion(), tk.ControllerStack(ct.SlitheringController()), steps=-1)),
    ],
    "tasks.target_training": [
        ("speed", lambda: tk.target_training(speed=NAN)),
        ("wall_height", lambda: tk.target_training(wall_height=-1.0)),
    ],
    "tasks.tracking_arena": [
        ("duration", lambda: tk.tracking_arena(duration=-1.0)),
        ("margin", lambda: tk.tracking_arena(margin=NAN)),
    ],
    "tasks.training_sine": [
        ("speed", lambda: tk.training_sine(speed=0.0)),
        ("half_period", lambda: tk.training_sine(half_period=NAN)),
    ],
    "tasks.two_rooms": [
        ("room", lambda: tk.two_rooms(room=-1.0)),
        ("corridor_width", lambda: tk.two_rooms(corridor_width=NAN)),
    ],
    "tasks.zigzag_path": [
        ("n_waves", lambda: tk.zigzag_path(n_waves=1.5)),
        ("amplitude", lambda: tk.zigzag_path(amplitude=INF)),
    ],
    "tasks.head_yaw_amplitude": [
        ("params", lambda: tk.head_yaw_amplitude("p", 1.0)),
        ("duration", lambda: tk.head_yaw_amplitude(GAIT, NAN)),
    ],
    "tasks.run_gait": [
        ("params", lambda: tk.run_gait("p", 1.0)),
        ("duration", lambda: tk.run_gait(GAIT, -1.0)),
        ("compensation_source", lambda: tk.run_gait(GAIT, 0.1, compensation_source="x")),
    ],
    "tasks.run_gait_3d": [
        ("params", lambda: tk.run_gait_3d(GAIT, 1.0)),
        ("controller", lambda: tk.run_gait_3d(ga.Gait3DParams(), 0.1, controller="x")),
        ("duration", lambda: tk.run_gait_3d(ga.Gait3DParams(), NAN)),
    ],
    "tasks.steering_table_3d": [
        ("steering", lambda: tk.steering_table_3d(GAIT)),
        ("duration", lambda: tk.steering_table_3d(duration=NAN)),
        ("offsets_deg", lambda: tk.steering_table_3d(offsets_deg=[0.0, NAN], duration=5.0)),
    ],
    "tasks.new_steady_ratio": [
        ("t_switch", lambda: tk.new_steady_ratio(None, NAN)),
    ],
    "tasks.setpoints": [
        ("t_switch", lambda: tk.setpoints(ct.SlitheringController(), GAIT, NAN, 1.0)),
        ("t_end", lambda: tk.setpoints(ct.SlitheringController(), GAIT, 0.5, 0.1)),
    ],
    "tasks.startup_scan": [
        ("amplitudes_deg", lambda: tk.startup_scan([NAN])),
        ("duration", lambda: tk.startup_scan([30.0], duration=-1.0)),
    ],
    "tasks.switch_times": [
        ("n", lambda: tk.switch_times(-1)),
        ("period", lambda: tk.switch_times(3, period=0.0)),
    ],
    "tasks.switched_run": [
        ("t_switch", lambda: tk.switched_run(ct.SlitheringController(), GAIT, NAN, 1.0)),
        ("duration", lambda: tk.switched_run(ct.SlitheringController(), GAIT, 0.5, -1.0)),
    ],
    "tasks.switched_run_3d": [
        ("t_switch", lambda: tk.switched_run_3d(ct.Gait3DController(ga.Gait3DParams()), ga.Gait3DParams(), NAN)),
        ("p1", lambda: tk.switched_run_3d(ct.Gait3DController(ga.Gait3DParams()), GAIT, 0.5)),
    ],
    # tracking with obstacle avoidance (tasks.avoidance)
    "tasks.AvoidanceParams": [
        ("sensor_range", lambda: tk.AvoidanceParams(sensor_range=0.0)),
        ("sensor_range", lambda: tk.AvoidanceParams(sensor_range=-1.0)),
        ("sensor_range", lambda: tk.AvoidanceParams(sensor_range=NAN)),
        ("min_range", lambda: tk.AvoidanceParams(min_range=1.0)),
        ("evade_window", lambda: tk.AvoidanceParams(evade_window=0)),
        ("balanced", lambda: tk.AvoidanceParams(balanced="yes")),
    ],
    "tasks.TrackingWithAvoidance": [
        ("params", lambda: tk.TrackingWithAvoidance(params="p")),
        ("scenes", lambda: tk.TrackingWithAvoidance(scenes=3)),
        ("scenes", lambda: tk.TrackingWithAvoidance(scenes=[])),
        ("scenes", lambda: tk.TrackingWithAvoidance(scenes=_blocked_start)),
        ("scenes", lambda: tk.TrackingWithAvoidance(scenes=[_blocked_path])),
    ],
    "tasks.CowardNetwork": [
        ("mask", lambda: tk.CowardNetwork(np.ones((5, 3), dtype=bool))),
        ("w_init", lambda: tk.CowardNetwork(w_init=np.full((5, 2), 500.0))),
        ("w_init", lambda: tk.CowardNetwork(w_init=np.zeros((4, 2)))),
        ("rng", lambda: tk.CowardNetwork(rng=-1)),
        ("stdp", lambda: tk.CowardNetwork(stdp="s")),
        ("x", lambda: tk.CowardNetwork().step([0.0, 0.0, 0.0, 0.0, 2.0])),
    ],
    "tasks.ObstacleSelection": [
        ("key", lambda: tk.ObstacleSelection(key=3)),
        ("commands", lambda: tk.ObstacleSelection().select({"tracking": tk.Command(bias=0.1)},
                                                            {"obstacle": True})),
        ("observation", lambda: tk.ObstacleSelection().select(
            {"tracking": tk.Command(bias=0.1), "avoidance": tk.Command(bias=0.2)}, {})),
        ("hold", lambda: tk.ObstacleSelection(hold=-1)),
        ("hold", lambda: tk.ObstacleSelection(hold=2.5)),
    ],
    "tasks.avoidance_network": [
        ("w_init", lambda: tk.avoidance_network(weights=np.full((5, 2), 1.0))),
        ("rng", lambda: tk.avoidance_network(-1)),
    ],
    "tasks.avoidance_stack": [
        ("sensor_range", lambda: tk.avoidance_stack(_tracker(), None, sensor_range=0.0)),
        ("sensor_range", lambda: tk.avoidance_stack(_tracker(), tk.hand_wired_network(),
                                                    sensor_range=-1.0)),
        ("selection", lambda: tk.avoidance_stack(_tracker(), tk.hand_wired_network(),
                                                 selection="coward")),
        ("tracking_network", lambda: tk.avoidance_stack("net")),
        ("avoidance_network", lambda: tk.avoidance_stack(_tracker(), "net")),
    ],
    "tasks.check_scene": [
        ("start_pose", lambda: tk.check_scene(tk.obstacle_training(), (0.0, 0.0))),
        ("start_pose", lambda: tk.check_scene(_blocked_start(), (0.0, 0.0, 0.0))),
        ("clearance", lambda: tk.check_scene(tk.obstacle_training(), (0.0, 0.0, 0.0),
                                             clearance=NAN)),
    ],
    "tasks.choose_angle": [
        ("alpha_tf", lambda: tk.choose_angle(NAN, 0.1, True)),
        ("beta_oa", lambda: tk.choose_angle(0.1, "x", True)),
    ],
    "tasks.coward_mask": [
        ("n_sensors", lambda: tk.coward_mask(0)),
        ("left sensor index", lambda: tk.coward_mask(left=(9,))),
    ],
    "tasks.evaluate_avoidance": [
        ("seed", lambda: tk.evaluate_avoidance(_tracker(), seed=-1)),
        ("sensor_range", lambda: tk.evaluate_avoidance(_tracker(), sensor_range=0.0)),
        ("selection", lambda: tk.evaluate_avoidance(_tracker(), tk.hand_wired_network(),
                                                    selection="coward")),
        ("scene", lambda: tk.evaluate_avoidance(_tracker(), scene=_blocked_path)),
    ],
    "tasks.hand_wired_network": [
        ("weight", lambda: tk.hand_wired_network(-1.0)),
        ("weight", lambda: tk.hand_wired_network(NAN)),
        ("seed", lambda: tk.hand_wired_network(seed=-1)),
    ],
    "tasks.make_selection": [
        ("selection", lambda: tk.make_selection("coward")),
        ("selection", lambda: tk.make_selection(3)),
        ("hold", lambda: tk.make_selection("algorithm 3", hold=-1)),
        ("hold", lambda: tk.make_selection("tracking", hold=2)),
    ],
    "tasks.obstacle_reward": [
        ("detected", lambda: tk.obstacle_reward("collision", (True, False, True))),
    ],
    "tasks.train_avoidance": [
        ("steps", lambda: tk.train_avoidance(0)),
        ("seed", lambda: tk.train_avoidance(10, seed=-1)),
        ("params", lambda: tk.train_avoidance(10, tracking_network=_tracker(), params="p")),
        ("scenes", lambda: tk.train_avoidance(10, tracking_network=_tracker(),
                                              scenes=[_blocked_start])),
    ],
    # wall following (tasks.wall_following)
    # the task registry, saved networks, the training loop
    "tasks.TaskEntry": [
        ("name", lambda: dataclasses.replace(tk.registry.get("tracking"), name="My task")),
        ("train_steps", lambda: dataclasses.replace(tk.registry.get("tracking"), train_steps=0)),
    ],
    "tasks.load_shipped": [
        ("task", lambda: tk.load_shipped("walls")),
        ("seed", lambda: tk.load_shipped("tracking", seed=-1)),
    ],
    "tasks.load_network": [
        ("task", lambda: tk.load_network("walls", _missing())),
        ("path", lambda: tk.load_network("tracking", _missing())),
        ("path", lambda: tk.load_network("avoidance", Path(__file__))),
        ("seed", lambda: tk.load_network("wall-following",
                                         tk.registry.get("wall-following").shipped_path(), seed=-1)),
    ],
    "tasks.save_network": [
        ("task", lambda: tk.save_network("walls", "/tmp/x.npz", _tracker())),
        ("network", lambda: tk.save_network("tracking", "/tmp/x.npz", "net")),
    ],
    "tasks.ProfiledPath": [
        ("times", lambda: tk.ProfiledPath([[0, 0], [1, 0]], [], [])),
        ("speeds", lambda: tk.ProfiledPath([[0, 0], [1, 0]], [0.0], [9.0])),
        ("dt", lambda: tk.ProfiledPath([[0, 0], [1, 0]], [0.0], [0.1], dt=0.0)),
    ],
    "tasks.evaluation_tracks": [
        ("seed", lambda: tk.evaluation_tracks(-1)),
        ("n", lambda: tk.evaluation_tracks(n=0)),
        ("duration", lambda: tk.evaluation_tracks(duration=1.0)),
    ],
    # target tracking (tasks.tracking)
    "tasks.TargetTracking": [
        ("params", lambda: tk.TargetTracking(params="p")),
        ("track", lambda: tk.TargetTracking(lambda t: np.full((np.size(t), 2), NAN),
                                            tk.TrackingParams(alternate=False))),
    ],
    "tasks.TrackingParams": [
        ("gamma", lambda: tk.TrackingParams(gamma=NAN)),
        ("max_steps", lambda: tk.TrackingParams(max_steps=0)),
        ("alternate", lambda: tk.TrackingParams(alternate="yes")),
    ],
    "tasks.evaluate_tracking": [
        ("steps", lambda: tk.evaluate_tracking(tk.tracking_network(), tk.training_sine(), steps=0)),
        ("track", lambda: tk.evaluate_tracking(tk.tracking_network(), lambda t: np.where(
            np.asarray(t)[..., None] > 1.0, NAN, 0.0) * np.ones(2), steps=40)),
        ("track", lambda: tk.evaluate_tracking(tk.tracking_network(), tk.training_sine(speed=9.0),
                                               steps=40)),
        ("track", lambda: tk.evaluate_tracking(tk.tracking_network(), lambda t: np.stack(
            [2.9 * np.asarray(t), 0.0 * np.asarray(t)], -1), steps=4000)),
        ("seed", lambda: tk.evaluate_tracking(tk.tracking_network(), tk.training_sine(), steps=5,
                                              seed=-1)),
    ],
    "tasks.tracking_network": [
        ("seed", lambda: tk.tracking_network(-1)),
        ("grid rows", lambda: tk.tracking_network(grid=(0, 16))),
    ],
    "tasks.tracking_stack": [
        ("network", lambda: tk.tracking_stack("net")),
    ],
    "tasks.train_tracking": [
        ("steps", lambda: tk.train_tracking(0)),
        ("seed", lambda: tk.train_tracking(10, seed=-1)),
    ],
    "tasks.shipped_pair": [
        ("seed", lambda: tk.shipped_pair(seed=-1)),
    ],
    "tasks.train": [
        ("steps", lambda: tk.train(tk.Environment(tk.Locomotion(), ct.SlitheringController()), 0)),
    ],
    "tasks.WallFollowing": [
        ("params", lambda: tk.WallFollowing(params="p")),
        ("head_pose", lambda: tk.WallFollowing(head_pose=(5.0, 1.0, 0.785))),
        ("width", lambda: tk.WallFollowing(tk.WallFollowingParams(width=0.5))),
    ],
    "tasks.WallFollowingParams": [
        ("wall_height", lambda: tk.WallFollowingParams(wall_height=0.0)),
        ("wall_height", lambda: tk.WallFollowingParams(wall_height=NAN)),
        ("width", lambda: tk.WallFollowingParams(width=NAN)),
        ("segment", lambda: tk.WallFollowingParams(segment=-1.0)),
        ("turn", lambda: tk.WallFollowingParams(turn=0.7)),
        ("direction", lambda: tk.WallFollowingParams(direction=0)),
        ("max_steps", lambda: tk.WallFollowingParams(max_steps=0)),
    ],
    "tasks.balance_weights": [
        ("peak", lambda: tk.balance_weights(peak=NAN)),
        ("grid rows", lambda: tk.balance_weights(grid=(0, 8))),
    ],
    "tasks.body_width": [
        ("n_phases", lambda: tk.body_width(n_phases=0)),
    ],
    "tasks.check_walls": [
        ("left", lambda: tk.check_walls([(0.0, 0.0)], [(0.0, 1.0), (1.0, 1.0)])),
    ],
    "tasks.evaluate_wall_following": [
        ("seed", lambda: tk.evaluate_wall_following(tk.wall_following_network(), seed=-1)),
        ("wall_height", lambda: tk.evaluate_wall_following(tk.wall_following_network(), 0.0)),
        ("direction", lambda: tk.evaluate_wall_following(tk.wall_following_network(), 2.0, 0)),
    ],
    "tasks.track_length": [
        ("window", lambda: tk.track_length(np.zeros((10, 2)), 0)),
        ("xy", lambda: tk.track_length(np.zeros((10, 3)), 2)),
    ],
    "tasks.train_wall_following": [
        ("steps", lambda: tk.train_wall_following(0)),
        ("seed", lambda: tk.train_wall_following(10, seed=-1)),
        ("params", lambda: tk.train_wall_following(10, params="p")),
    ],
    "tasks.wall_following_baselines": [
        ("seed", lambda: tk.wall_following_baselines(-1)),
        ("peak", lambda: tk.wall_following_baselines(peak=-1.0)),
    ],
    "tasks.wall_following_dvs": [
        ("plain", lambda: tk.wall_following_dvs(plain="yes")),
        ("scene", lambda: tk.wall_following_dvs("shiny")),
    ],
    "tasks.wall_following_network": [
        ("seed", lambda: tk.wall_following_network(-1)),
        ("weights", lambda: tk.wall_following_network(weights=np.ones((3, 2)))),
    ],
    "tasks.wall_following_stack": [
        ("network", lambda: tk.wall_following_stack("net")),
    ],
    "tasks.wall_reward": [
        ("c_r", lambda: tk.wall_reward(1.0, c_r=NAN)),
        ("d", lambda: tk.wall_reward(NAN)),
    ],
}

# Names with no row, and why. Anything not a callable entry point with arguments belongs here.
EXEMPT: dict[str, str] = {
    # plain constants
    "sim2d.PLAYER_GLYPHS": "a constant",
    "gait.JOINT_LIMIT": "constant", "gait.STEERING_TABLE": "constant (measured data)",
    "analysis.HeadSway": "result record", "analysis.PathTurning": "result record", "cpg.MODELS": "constant", "cpg.METHODS": "constant",
    "snn.STATE_VERSION": "constant", "sim2d.GRAVITY": "constant", "sim3d.GL_BACKEND": "constant",
    "sim3d.CAMERAS": "constant", "tasks.CONTROLLERS_3D": "constant", "tasks.SETTLE": "constant",
    "tasks.PLANAR_TRANSITION_GAIT": "constant", "tasks.PLANAR_TRANSITION_SNAKE": "constant",
    "tasks.SETPOINT_DT": "constant", "tasks.SWITCH_BASE_GAIT": "constant",
    "tasks.TRANSITION_3D_AMPLITUDE": "constant", "tasks.TRANSITION_3D_FREQUENCY": "constant",
    "tasks.TRANSITION_3D_GAITS": "constant", "tasks.TRANSITION_3D_PERIOD": "constant",
    "tasks.TrackingEvaluation": "result record", "tasks.TrackingTraining": "result record",
    "coding.DVS_NORMALISATIONS": "constant",
    "tasks.registry": "a module (its functions have rows: load_shipped, load_network, …)",
    "tasks.PLAIN_SHADING_CHANGES": "constant", "tasks.THESIS_TABLE_6_1": "constant",
    # records of results: built by the package from checked inputs, not by users
    "gait.ChainTrajectory": "result record", "cpg.CPGTrace": "result record",
    "snn.LIFState": "state record", "snn.Propagators": "derived record (Propagators.from_params)",
    "snn.NetworkState": "state record", "snn.FICurve": "result record",
    "snn.LIFResponse": "result record", "snn.RSTDPRun": "result record",
    "analysis.CircleFit": "result record", "analysis.LocomotionSpeeds": "result record",
    "analysis.TurningCircle": "result record", "sim2d.SnakeRecord": "result record",
    "sim2d.Contact": "result record", "sim3d.Snake3DRecord": "result record",
    "tasks.TaskRecord": "result record",
    "tasks.AvoidanceEvaluation": "result record", "tasks.AvoidanceTraining": "result record",
    "tasks.WallFollowingEvaluation": "result record",
    "tasks.WallFollowingTraining": "result record",
    # exceptions and protocols
    "sim3d.SimulationError": "exception class",
    "tasks.Task": "abstract base (subclassed, not called)",
    "tasks.OnlyPathway": "selection stage without arguments",
    # functions without arguments
    "sim3d.gl_backend": "no arguments", "sim3d.rendering_available": "no arguments",
    "tasks.planar_transitions": "no arguments", "tasks.transitions_3d": "no arguments",
}

# Rows that do not give a clear error yet (found by this table; left for a follow-up). Each is a
# strict xfail: when one is fixed, the test turns red until its id is removed from this set.
# Some may be rows whose call needs correcting rather than the entry point: check before fixing.
NOT_YET_CLEAR: frozenset[str] = frozenset()


def public_names() -> list[str]:
    """``"<subpackage>.<name>"`` for every name in every library subpackage's ``__all__``."""
    out = []
    for sub in SUBPACKAGES:
        mod = importlib.import_module(f"snakelab.{sub}")
        out += [f"{sub}.{name}" for name in mod.__all__]
    return out


def _case(name: str, i: int, param: str, call):
    cid = f"{name}-{i}-{param}"
    marks = ([pytest.mark.xfail(strict=True, reason="not a clear error yet (NOT_YET_CLEAR)")]
             if cid in NOT_YET_CLEAR else [])
    return pytest.param(name, param, call, id=cid, marks=marks)


CASES = [_case(name, i, param, call)
         for name, rows in ROWS.items() for i, (param, call) in enumerate(rows)]


def test_every_public_name_is_listed():
    names = set(public_names())
    missing = sorted(names - set(ROWS) - set(EXEMPT))
    assert not missing, (f"public names with neither bad-input rows in ROWS nor a reason in "
                         f"EXEMPT (tests/test_bad_inputs.py): {missing}")
    both = sorted(set(ROWS) & set(EXEMPT))
    assert not both, f"names both tested and exempt: {both}"
    stale = sorted((set(ROWS) | set(EXEMPT)) - names)
    assert not stale, f"names in the tables that no __all__ exports any more: {stale}"
    assert all(ROWS.values()), "every ROWS entry needs at least one bad input"
    ids = {f"{n}-{i}-{p}" for n, rows in ROWS.items() for i, (p, _) in enumerate(rows)}
    assert NOT_YET_CLEAR <= ids, f"NOT_YET_CLEAR ids without a row: {sorted(NOT_YET_CLEAR - ids)}"


@pytest.mark.filterwarnings("ignore")
@pytest.mark.parametrize("name, param, call", CASES)
def test_bad_input_gives_a_clear_error(name, param, call):
    exc_types = CLEAR + (FileNotFoundError,) if param == "path" else CLEAR
    with pytest.raises(exc_types) as info:
        call()
    named = re.search(rf"(?<!\w){re.escape(param)}(?!\w)", str(info.value))
    assert named, (f"{name}: the error does not name {param!r}: "
                   f"{type(info.value).__name__}: {info.value}")


def test_ranges_in_multiples_of_pi_print_as_such_on_both_sides():
    from snakelab import _validate as check

    with pytest.raises(ValueError, match=r"x must be in \[-π, π\] rad, got 5"):
        check.real("x", 5, -math.pi, math.pi, unit="rad")
    with pytest.raises(ValueError, match=r"\[-π/2, π/4\]"):
        check.real("x", 1.0, -math.pi / 2, math.pi / 4)
    with pytest.raises(ValueError, match=r"\[-3, 0.5\]"):
        check.real("x", 1.0, -3.0, 0.5)


def test_the_sensor_drive_refuses_a_frequency_the_gait_cannot_take_by_its_own_name():
    """Found by a probe: drive() took 2.5 Hz as within [0, 3] Hz, then the gait refused
    temporal_frequency = 15.7 rad/s."""
    from snakelab.widgets.sensors import drive, make_scene

    with pytest.raises(ValueError, match=r"frequency_hz must be in \[0, 2\] Hz"):
        drive(make_scene("tracking_arena"), frequency_hz=2.5)


@pytest.mark.parametrize("name", ["tau_plus", "tau_c", "tau_n"])
def test_an_stdp_time_constant_below_the_grid_step_is_refused(name):
    """Found by a probe: τ_c = 1e-12 ms (in the documented (0, 1e5] ms) overflowed the
    exponential tables and the weights became NaN."""
    from snakelab.snn import RSTDPParams

    with pytest.raises(ValueError, match=rf"{name} must be in \[0.1, inf\] ms"):
        RSTDPParams(**{name: 1e-12})
    assert getattr(RSTDPParams(**{name: 0.1}), name) == 0.1


def test_network_flags_and_masks_are_what_they_say():
    """Found by a probe: hidden_plastic="no" and plastic="no" read as True; a mask of 0.5 as
    a connection."""
    from snakelab.snn import HiddenRSTDPNetwork
    from snakelab.snn.masked import MaskedRSTDPNetwork

    with pytest.raises(TypeError, match="hidden_plastic must be a bool"):
        HiddenRSTDPNetwork(4, 3, 2, hidden_plastic="no")
    mask = np.ones((4, 2), bool)
    with pytest.raises(TypeError, match="plastic must be a bool"):
        MaskedRSTDPNetwork(mask, plastic="no")
    with pytest.raises(ValueError, match="mask must hold booleans"):
        MaskedRSTDPNetwork(np.full((4, 2), 0.5))
    assert MaskedRSTDPNetwork(mask.astype(int), plastic=np.True_).mask.dtype == bool


def test_a_bad_count_in_a_decoded_sequence_leaves_the_decoder_as_it_was():
    """Found by a probe: decode() moved the bias with the good counts before refusing a bad
    one (0.457 rad left behind)."""
    from snakelab.coding import SteeringDecoder

    dec = SteeringDecoder()
    with pytest.raises(ValueError, match=r"n_left\[2\] must be in"):
        dec.decode([25, 25, -1], [0, 0, 0])
    assert dec.bias == 0.0


def test_input_counts_beyond_the_most_a_grid_step_holds_are_refused():
    """Found by a probe: step_spikes with counts of 10⁶ ran the process out of memory."""
    from snakelab.snn import RSTDPNetwork

    net = RSTDPNetwork(4, 2)
    with pytest.raises(ValueError, match=r"input_counts must be ≤ 1000 spikes"):
        net.step_spikes(np.full((500, 4), 10**6))
    net.step_spikes(np.full((500, 4), 10))                   # MAX_RATE's mean: fine


def test_weights_set_beyond_the_bounds_of_a_plastic_network_are_refused():
    """Found by a probe: n.weights = 1e6 was taken and clipped to W_max at the first step,
    where w_init of the same values was refused."""
    from snakelab.snn import RSTDPNetwork

    net = RSTDPNetwork(4, 2)
    with pytest.raises(ValueError, match=r"weights must lie within the synapses' bounds"):
        net.weights = np.full((4, 2), 1e6)
    frozen = RSTDPNetwork(4, 2, plastic=False)
    frozen.weights = np.full((4, 2), 1e4)                   # fixed weights are used as given
    assert frozen.weights.max() == 1e4


def test_head_yaw_amplitude_says_what_a_short_run_lacks():
    """Found by a probe: a 3 s run (settle 5 s) said 't must hold at least 3 samples, got 0',
    ω = 0 'period must be finite, got inf'."""
    from snakelab.gait import SlitheringParams
    from snakelab.tasks.locomotion import head_yaw_amplitude

    with pytest.raises(ValueError, match=r"duration must cover the start-up \(settle = 5 s\)"):
        head_yaw_amplitude(SlitheringParams(), 3.0)
    with pytest.raises(ValueError, match="ω = 0 has no head oscillation"):
        head_yaw_amplitude(SlitheringParams(temporal_frequency=0.0), 10.0)


def test_parameter_objects_of_the_wrong_kind_are_named():
    """Found by a probe: these ended in AttributeError deep inside."""
    from snakelab.coding import ProximityEncoder
    from snakelab.snn import membrane_charging
    from snakelab.snn.stdp import weight_change_write

    for call, name in ((lambda: membrane_charging("x", 100.0, [1.0]), "params"),
                       (lambda: weight_change_write(1.0, 1.0, 10.0, stdp="x"), "stdp"),
                       (lambda: ProximityEncoder.spike_count([0.5], params="x"), "params")):
        with pytest.raises(TypeError, match=rf"^{name} must be a"):
            call()


def test_a_proximity_sweep_over_no_positions_is_refused():
    """Found by a probe: proximity_sweep(world, []) raised IndexError."""
    from snakelab.sim2d import World
    from snakelab.widgets.sensors import proximity_sweep

    with pytest.raises(ValueError, match="xs must hold at least one head position"):
        proximity_sweep(World(), [])


def test_weight_figures_check_their_arrays():
    """Found by a probe: a 3-column array used its first two columns, an odd middle column
    counted in the right half, all-zero weights coloured NaN."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from snakelab.figures import plot_weight_history, plot_weight_map

    fig, axes = plt.subplots(1, 3)
    with pytest.raises(ValueError, match=r"weights must have shape \(64, 2\)"):
        plot_weight_map(axes[:2], np.ones((64, 3)))
    plot_weight_map(axes[:2], np.zeros((64, 2)))
    w = np.zeros((1, 3, 2))
    w[0, 1, :] = 9.0                                     # the middle of a 1×3 grid
    plot_weight_history(axes[2], [0], w, grid=(1, 3))
    assert all(line.get_ydata()[0] == 0.0 for line in axes[2].get_lines())
    plt.close(fig)
