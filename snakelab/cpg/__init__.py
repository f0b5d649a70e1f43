"""Central pattern generators for the snake's joints (thesis ch. 4, eqs. 4.1–4.17).

- :class:`GradientCPG`: the gradient-system chain CPG Φ̇ = ω·1 − μTᵀ(TΦ − Θ̃) with critically
  damped amplitude and bias filters and outputs x_i = c_i + r_i sin φ_i (4.1–4.17, corrected);
  :func:`incidence_matrix`, :func:`coupling_matrices` (corrected A, B) and
  :func:`printed_matrices` (the thesis's erratum: ``docs/conventions.md``, "CPG coupling
  matrices"), :func:`convergence_tolerance` (4.17);
- :func:`potential_grid`, :func:`phase_difference_paths`: the potential V(Θ) of a
  3-oscillator chain and the paths of Θ(t) that descend it (§4.1, eqs. 4.4–4.13);
- :class:`KuramotoCPG`, :class:`HopfCPG`, :class:`VanDerPolCPG`: the peers of §4.2 with the
  same interface (:class:`ChainCPG`) and the same wave;
- :func:`filter_step_response`: the closed-form step response of the amplitude and bias
  filters (4.14–4.15) from rest;
- :class:`CPGCommand`: frequency, phase lag, amplitude, bias, body-regulation profile;
- :func:`rk4_step`, :func:`euler_step`: fixed-step integrators;
- :mod:`snakelab.cpg.scalar`: pure-Python one-step references of the four models, with
  arithmetic-operation counts per RK4 step taken from their right-hand sides (thesis Fig. 4.4).

Pure numpy; no simulator, no gait module.
"""

from snakelab.cpg.base import ChainCPG, CPGCommand, CPGTrace
from snakelab.cpg.gradient import (GradientCPG, GradientCPGParams, convergence_time,
                                   convergence_tolerance, coupling_matrices, incidence_matrix,
                                   printed_matrices)
from snakelab.cpg.convergence import convergence_run
from snakelab.cpg.filters import filter_step_response
from snakelab.cpg.integrators import METHODS, euler_step, rk4_step
from snakelab.cpg.landscape import phase_difference_paths, potential_grid
from snakelab.cpg.peers import (MODELS, HopfCPG, HopfCPGParams, KuramotoCPG, KuramotoCPGParams,
                                VanDerPolCPG, VanDerPolCPGParams)

__all__ = [
    "ChainCPG", "CPGCommand", "CPGTrace", "GradientCPG", "GradientCPGParams", "KuramotoCPG",
    "KuramotoCPGParams", "HopfCPG", "HopfCPGParams", "VanDerPolCPG", "VanDerPolCPGParams",
    "MODELS", "incidence_matrix", "coupling_matrices", "printed_matrices",
    "convergence_tolerance", "convergence_time", "rk4_step", "euler_step", "METHODS",
    "potential_grid", "phase_difference_paths", "filter_step_response", "convergence_run",
]
