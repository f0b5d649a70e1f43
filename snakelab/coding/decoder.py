"""Agonist–antagonist steering decoder (thesis §5.4, eqs. 5.10–5.14).

Spike counts of the left and right output neurons in one control step become a turning bias:
m = n_spikes / n_max with n_max = T_step / t_ref (= 25 for 50 ms and 2 ms), a = m_left −
m_right ∈ [−1, 1], C = c_turn·a, smoothed by C_t = τ·C + (1 − τ)·C_{t−1} with the activity
τ = sqrt((m_left² + m_right²)/2) ∈ [0, 1]: a quiet network keeps the previous command, a busy
one overrides it. C is a bias angle in rad (c_turn = 0.5, Table A.1) with the sign of
m_left − m_right. :func:`bias_to_radius` turns it into a turning radius through the
turning-radius relation of thesis eq. 3.16, r = l_e / (N·|C|) (with the corrections listed in
``docs/conventions.md``), clipped to [1, 25] m (Table A.1).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from snakelab import _validate as check


@dataclass(frozen=True)
class DecoderParams:
    """Attributes:
        step_ms: control step, ms (50).
        t_ref: refractory period of the output neurons, ms (2): n_max = step_ms / t_ref.
        c_turn: gain k from activity difference to bias, rad (0.5).
    """

    step_ms: float = 50.0
    t_ref: float = 2.0
    c_turn: float = 0.5

    def __post_init__(self) -> None:
        check.real("step_ms", self.step_ms, 0.0, lo_open=True, unit="ms")
        check.real("t_ref", self.t_ref, 0.0, self.step_ms, lo_open=True, unit="ms")
        check.real("c_turn", self.c_turn, 0.0, unit="rad")

    @property
    def n_max(self) -> float:
        """Most spikes an output neuron can fire in one step: step_ms / t_ref."""
        return self.step_ms / self.t_ref


class SteeringDecoder:
    """Stateful decoder: call :meth:`update` once per control step."""

    def __init__(self, params: DecoderParams = DecoderParams(), bias: float = 0.0) -> None:
        self.params = check.instance("params", params, DecoderParams)
        self.bias = check.real("bias", bias, unit="rad")

    def reset(self, bias: float = 0.0) -> None:
        """Start again from the turning bias ``bias`` (rad)."""
        self.bias = check.real("bias", bias, unit="rad")

    def update(self, n_left, n_right) -> float:
        """New smoothed bias C_t (rad) from the spike counts of this step.

        Raises:
            ValueError: negative or non-finite counts.
        """
        nl = check.real("n_left", n_left, 0.0)
        nr = check.real("n_right", n_right, 0.0)
        ml = min(nl / self.params.n_max, 1.0)
        mr = min(nr / self.params.n_max, 1.0)
        c = self.params.c_turn * (ml - mr)
        tau = math.sqrt((ml * ml + mr * mr) / 2.0)
        self.bias = tau * c + (1.0 - tau) * self.bias
        return self.bias

    def decode(self, n_left, n_right) -> np.ndarray:
        """Smoothed biases C_t (rad) after each of a sequence of control steps.

        Args:
            n_left, n_right: (T,) spike counts of the left and right output neurons.

        Returns:
            (T,) float, the bias after each step (the decoder keeps the last one).
        """
        nl = np.asarray(n_left)
        nr = np.asarray(n_right)
        if nl.ndim != 1 or nl.shape != nr.shape:
            raise ValueError(f"n_left and n_right must be 1-D of equal length, got shapes "
                             f"{nl.shape} and {nr.shape}")
        for name, counts in (("n_left", nl), ("n_right", nr)):    # all of them before any step:
            for k, v in enumerate(counts.tolist()):               # a bad one left the bias moved
                check.real(f"{name}[{k}]", v, 0.0)
        return np.array([self.update(a, b) for a, b in zip(nl.tolist(), nr.tolist())], dtype=float)


def bias_to_radius(bias, effective_length: float, n_joints: int, r_min: float = 1.0,
                   r_max: float = 25.0) -> np.ndarray:
    """Turning radius (m, ≥ 0) for a bias (rad): r = l_e / (N·|C|) clipped to [r_min, r_max];
    a zero bias gives r_max (straight ahead as far as the table goes)."""
    c = np.abs(check.array("bias", bias))
    le = check.real("effective_length", effective_length, 0.0, lo_open=True, unit="m")
    n = check.integer("n_joints", n_joints, lo=1)
    check.real("r_min", r_min, 0.0, lo_open=True, unit="m")
    check.real("r_max", r_max, r_min, unit="m")
    with np.errstate(divide="ignore"):
        r = np.where(c > 0, le / (n * np.where(c > 0, c, 1.0)), np.inf)
    return np.clip(r, r_min, r_max)
