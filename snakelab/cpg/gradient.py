"""The gradient-system chain CPG (thesis §4.1, eqs. 4.1–4.17, corrected: docs/conventions.md#cpg-matrices).

n phase oscillators in a chain. With the (n−1)×n incidence matrix T (row i: +1 at column i,
−1 at column i+1) the phase differences are Θ = TΦ, θ_i = φ_i − φ_{i+1}. The potential

    V(Φ) = ½ (TΦ − Θ̃)ᵀ M (TΦ − Θ̃),     M = diag(μ_1 … μ_{n−1}) > 0,

is zero exactly when the phase differences equal the commanded Θ̃. The phases follow its
gradient on top of a common rotation:

    Φ̇ = ω·1 − Tᵀ M (TΦ − Θ̃) = ω·1 + AΦ + BΘ̃,   A = −TᵀMT,  B = TᵀM     (4.11, corrected)

(for a shared μ: A = −μTᵀT, B = μTᵀ). The thesis's (4.12)–(4.13) print B without μ and A
with mis-indexed entries; with those, the fixed point is Θ̃ only for μ = 1.
:func:`coupling_matrices` returns the corrected A and B, :func:`printed_matrices` the printed
ones (for the course's erratum exercise).

Because ω·1 lies in the null space of T, Θ = TΦ obeys the linear system Θ̇ = −TTᵀM(Θ − Θ̃)
(when every oscillator has the same ω): TTᵀM has positive eigenvalues, so Θ → Θ̃ from any
initial phases, exponentially, at a rate that grows in proportion to μ.

μ may be shared, per edge (n − 1 values, the M above) or per oscillator (n values, D =
diag(μ_i): Φ̇ = ω·1 − D·Tᵀ(TΦ − Θ̃), a gradient flow with a diagonal metric; it has the same
fixed point Θ̃ and still lowers V(Φ) = ½‖TΦ − Θ̃‖²).

Amplitude and bias follow critically damped second-order filters (4.14)–(4.15)

    r̈_i = a_i (a_i/4 (R_i − r_i) − ṙ_i),      c̈_i = a_i (a_i/4 (C_i − c_i) − ċ_i),

whose step response 1 − (1 + a t/2)·e^{−a t/2} never overshoots; the output is
x_i = c_i + r_i·sin φ_i (4.16).

State rows: φ, r, ṙ, c, ċ (5 × n). Units: rad, rad/s, s; μ and a in 1/s.

Speed: in a closed loop the CPG takes one RK4 step of 5 ms per physics step, on arrays of a
few elements, where numpy's per-call cost dominates. With numba installed,
:class:`GradientCPG` integrates (RK4 or Euler) and reads out x and ẋ in compiled loops
(:func:`_integrate`, :func:`_output_and_rate`) that do the same floating-point operations in
the same order as :meth:`GradientCPG.rhs` with :func:`~snakelab.cpg.integrators.rk4_step`,
so the trajectories are the same bit for bit; without numba the numpy code runs. A closed
loop advances and reads out in one call (:meth:`GradientCPG._advance_and_read`).
The thesis gives no values for μ and a; snakelab's defaults (μ = 5 /s, a = 10 /s) settle the
phase lags of an 8-oscillator chain in ≈ 3 s and an amplitude or bias step in ≈ 1 s (90 % after
0.78 s), and are stable for RK4 at 5 ms by a wide margin.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from snakelab import _validate as check
from snakelab.cpg.base import PhaseAmplitudeChain, expand, scalar_or_vector

from snakelab._jit import ENGINE
from snakelab._jit import jit as _jit

#: rows of the packed coefficients of the compiled loops (θ̃ and per-edge μ: first n − 1 columns)
_OMEGA, _MU_OSC, _R, _C, _A, _A4, _THETA, _MU_EDGE = range(8)


@_jit
def _rhs_into(src, coef, dst):  # pragma: no cover - compiled
    """dst = :meth:`GradientCPG.rhs` (src), (5, n) each, element by element in the same order.

    (Rows of ``work`` are handed in as views, not as row numbers: numba compiles a helper once
    per distinct constant argument, four times for the four calls of :func:`_integrate`.)"""
    n = src.shape[1]
    e = 0.0
    prev = 0.0
    for i in range(n):
        if i < n - 1:
            e = coef[_MU_EDGE, i] * ((src[0, i] - src[0, i + 1]) - coef[_THETA, i])
        if i == 0:
            te = e
        elif i < n - 1:
            te = e - prev
        else:
            te = -prev
        prev = e
        a = coef[_A, i]
        a4 = coef[_A4, i]
        dst[0, i] = coef[_OMEGA, i] - coef[_MU_OSC, i] * te
        dst[1, i] = src[2, i]
        dst[2, i] = a * (a4 * (coef[_R, i] - src[1, i]) - src[2, i])
        dst[3, i] = src[4, i]
        dst[4, i] = a * (a4 * (coef[_C, i] - src[3, i]) - src[4, i])


@_jit
def _integrate(y, h, steps, rk4, coef, work, out):  # pragma: no cover - compiled
    """``steps`` steps of ``h`` from ``y`` into ``out``: RK4 (``rk4``) as
    :func:`~snakelab.cpg.integrators.rk4_step` computes it, else explicit Euler.

    ``work``: scratch (6, 5, n): k1, k2, k3, k4, the stage argument, the state."""
    rows, n = y.shape
    for r in range(rows):
        for i in range(n):
            work[5, r, i] = y[r, i]
    half = 0.5 * h
    sixth = h / 6.0
    for _ in range(steps):
        _rhs_into(work[5], coef, work[0])
        if rk4:
            for r in range(rows):
                for i in range(n):
                    work[4, r, i] = work[5, r, i] + half * work[0, r, i]
            _rhs_into(work[4], coef, work[1])
            for r in range(rows):
                for i in range(n):
                    work[4, r, i] = work[5, r, i] + half * work[1, r, i]
            _rhs_into(work[4], coef, work[2])
            for r in range(rows):
                for i in range(n):
                    work[4, r, i] = work[5, r, i] + h * work[2, r, i]
            _rhs_into(work[4], coef, work[3])
            for r in range(rows):
                for i in range(n):
                    work[5, r, i] = work[5, r, i] + sixth * (
                        (work[0, r, i] + 2.0 * (work[1, r, i] + work[2, r, i])) + work[3, r, i])
        else:
            for r in range(rows):
                for i in range(n):
                    work[5, r, i] = work[5, r, i] + h * work[0, r, i]
    for r in range(rows):
        for i in range(n):
            out[r, i] = work[5, r, i]


@_jit
def _output_and_rate(y, coef, x, rate):  # pragma: no cover - compiled
    """x = c + r·sin φ and ẋ = ċ + ṙ·sin φ + r·φ̇·cos φ (φ̇ from the right-hand side), as
    :meth:`PhaseAmplitudeChain._readout` computes them.

    Returns:
        max |x_i| over i ≥ 1 (0 for n = 1; a NaN does not count), for a caller that clips."""
    n = y.shape[1]
    e = 0.0
    prev = 0.0
    worst = 0.0
    for i in range(n):
        if i < n - 1:
            e = coef[_MU_EDGE, i] * ((y[0, i] - y[0, i + 1]) - coef[_THETA, i])
        if i == 0:
            te = e
        elif i < n - 1:
            te = e - prev
        else:
            te = -prev
        prev = e
        dphi = coef[_OMEGA, i] - coef[_MU_OSC, i] * te
        s = math.sin(y[0, i])
        x[i] = y[3, i] + y[1, i] * s
        rate[i] = (y[4, i] + y[2, i] * s) + y[1, i] * dphi * math.cos(y[0, i])
        if i >= 1 and abs(x[i]) > worst:
            worst = abs(x[i])
    return worst


@_jit
def _advance_and_read(y, h, steps, rk4, coef, work, out, x, rate):  # pragma: no cover - compiled
    """:func:`_integrate` into ``out``, then :func:`_output_and_rate` of ``out``: one call
    instead of two (a closed loop makes both at every physics step). Returns what
    :func:`_output_and_rate` returns."""
    _integrate(y, h, steps, rk4, coef, work, out)
    return _output_and_rate(out, coef, x, rate)


@_jit
def _run_samples(y, t_now, t, max_step, rk4, coef, work, x, rate, phi, r, c):  # pragma: no cover
    """:meth:`ChainCPG.run`'s loop from state ``y`` at time ``t_now`` (= ``t[0]``): at every
    sample time after the first, :meth:`ChainCPG.advance` (the same step count and length,
    nothing below 1e-12 s), then the read-out of :func:`_output_and_rate` and the state's
    φ, r, c into row k of ``x``, ``rate``, ``phi``, ``r``, ``c``. ``y`` ends at ``t[-1]``;
    returns the CPG's time then."""
    for k in range(t.shape[0]):
        if k > 0:
            span = t[k] - t_now
            if span > 1e-12:
                steps = max(1, math.ceil(span / max_step - 1e-9))
                _integrate(y, span / steps, steps, rk4, coef, work, y)
                t_now = t[k]
        _output_and_rate(y, coef, x[k], rate[k])
        for i in range(y.shape[1]):
            phi[k, i] = y[0, i]
            r[k, i] = y[1, i]
            c[k, i] = y[3, i]
    return t_now


def incidence_matrix(n: int) -> np.ndarray:
    """The (n−1)×n incidence matrix T of a chain: row i has +1 at column i and −1 at i+1 (4.4)."""
    n = check.integer("n", n, lo=2)
    T = np.zeros((n - 1, n))
    idx = np.arange(n - 1)
    T[idx, idx] = 1.0
    T[idx, idx + 1] = -1.0
    return T


def _mu_vector(mu, n: int) -> tuple[np.ndarray, np.ndarray]:
    """(per-edge weights (n−1,), per-oscillator gains (n,)) from a shared/per-edge/per-oscillator μ."""
    if np.ndim(mu) == 0:
        m = check.real("mu", mu, 0.0, lo_open=True, unit="1/s")
        return np.full(n - 1, m), np.ones(n)
    arr = np.asarray(mu, dtype=float)
    if arr.shape == (n - 1,):
        return arr.copy(), np.ones(n)
    if arr.shape == (n,):
        return np.ones(n - 1), arr.copy()
    raise ValueError(f"mu must be a number, have length {n - 1} (one per edge) or {n} "
                     f"(one per oscillator), got length {arr.size}")


def coupling_matrices(n: int, mu=1.0) -> tuple[np.ndarray, np.ndarray]:
    """The corrected matrices of (4.11): A = −D·TᵀMT (n×n) and B = D·TᵀM (n×(n−1)).

    Args:
        n: number of oscillators.
        mu: shared μ (1/s), per-edge μ (n − 1 values: M) or per-oscillator μ (n values: D).

    Returns:
        (A, B) with Φ̇ = ω·1 + AΦ + BΘ̃.
    """
    T = incidence_matrix(n)
    for v in np.atleast_1d(np.asarray(mu, dtype=float)):
        check.real("mu", v, 0.0, lo_open=True, unit="1/s")
    m_edge, d_osc = _mu_vector(mu, n)
    B = d_osc[:, None] * (T.T * m_edge[None, :])
    A = -B @ T
    return A, B


def printed_matrices(n: int, mu: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """The matrices A (4.12) and B (4.13) as the thesis prints them (an erratum: do not use).

    A has −μ on the first diagonal entry, −2μ in the middle rows and −μ at the end, with the
    off-diagonal μ of row i taken from μ_{i}; B is Tᵀ without the factor μ. With a shared μ ≠ 1
    the fixed point of Φ̇ = ω + AΦ + BΘ̃ is Θ̃/μ instead of Θ̃.
    """
    n = check.integer("n", n, lo=2)
    mu = check.real("mu", mu, 0.0, lo_open=True, unit="1/s")
    T = incidence_matrix(n)
    A = -mu * (T.T @ T)
    return A, T.T.copy()


@dataclass(frozen=True)
class GradientCPGParams:
    """Parameters of :class:`GradientCPG`.

    Attributes:
        mu: convergence gain μ of the phase differences, 1/s, > 0: a number, one per edge
            (n − 1) or one per oscillator (n).
        a: gain of the amplitude and bias filters (4.14)–(4.15), 1/s, > 0: a number or one per
            oscillator.
    """

    mu: float | tuple[float, ...] = 5.0
    a: float | tuple[float, ...] = 10.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "mu", scalar_or_vector("mu", self.mu, 0.0, lo_open=True, unit="1/s"))
        object.__setattr__(self, "a", scalar_or_vector("a", self.a, 0.0, lo_open=True, unit="1/s"))


class GradientCPG(PhaseAmplitudeChain):
    """The gradient-system chain CPG; see the module docstring for the equations.

    Example:
        >>> from snakelab.cpg import CPGCommand
        >>> cpg = GradientCPG(3, CPGCommand(frequency=np.pi, phase_lag=0.5), start="rest")
        >>> trace = cpg.run(np.arange(0.0, 2.0, 0.005))
        >>> trace.output.shape
        (400, 3)
    """

    name = "gradient"
    n_rows = 5
    params_class = GradientCPGParams

    def _set_params(self, params: GradientCPGParams) -> None:
        self.mu_edge, self.mu_osc = _mu_vector(params.mu, self.n)
        self.a = expand("a", params.a, self.n, "oscillator")
        self.a4 = self.a / 4.0
        # the filters' double pole at −a/2; the phase coupling's largest eigenvalue below
        # 4 × the largest edge weight × the largest oscillator gain (A = −D·TᵀMT)
        mu = 4.0 * (float(np.max(self.mu_edge)) if self.mu_edge.size else 0.0) * float(
            np.max(self.mu_osc))
        self.rate_max = max(float(np.max(self.a)) / 2.0, mu)
        self._work = np.empty((6, 5, self.n))
        # the compiled loops stand in for rhs and the read-out only where a subclass keeps them
        self._compiled = (ENGINE == "numba" and type(self).rhs is GradientCPG.rhs
                          and type(self)._readout is PhaseAmplitudeChain._readout)

    def _prepare(self) -> None:
        coef = np.zeros((8, self.n))
        coef[_OMEGA], coef[_MU_OSC], coef[_R], coef[_C] = self.omega, self.mu_osc, self.R, self.C
        coef[_A], coef[_A4] = self.a, self.a4
        coef[_THETA, :-1], coef[_MU_EDGE, :-1] = self.theta, self.mu_edge
        self._coef = coef

    def _integrate(self, y: np.ndarray, h: float, k: int, method: str) -> np.ndarray:
        if not self._compiled or method not in ("rk4", "euler"):
            return super()._integrate(y, h, k, method)
        out = np.empty((5, self.n))
        _integrate(np.asarray(y, dtype=float), h, k, method == "rk4", self._coef, self._work, out)
        return out

    def _run_compiled(self, t, max_step, method, out) -> bool:
        method = self.method if method is None else method
        if not self._compiled or method not in ("rk4", "euler"):
            return False
        max_step = check.real("max_step", max_step, 0.0, lo_open=True, unit="s")
        y = np.array(self.y, dtype=float)
        self.t = float(_run_samples(y, float(self.t), np.ascontiguousarray(t, dtype=float),
                                    max_step, method == "rk4", self._coef, self._work, out["x"],
                                    out["dx"], out["phi"], out["r"], out["c"]))
        self.y = y
        return True

    def _output_and_rate(self) -> tuple[np.ndarray, np.ndarray]:
        if not self._compiled:
            return super()._output_and_rate()
        x, rate = np.empty(self.n), np.empty(self.n)
        _output_and_rate(np.asarray(self.y, dtype=float), self._coef, x, rate)
        return x, rate

    def _advance_and_read(self, t: float, max_step: float) -> tuple[np.ndarray, np.ndarray, float]:
        if not self._compiled or self.method not in ("rk4", "euler"):
            return super()._advance_and_read(t, max_step)
        if type(max_step) is not float or not 0.0 < max_step < math.inf:
            max_step = check.real("max_step", max_step, 0.0, lo_open=True, unit="s")
        if type(t) is not float or not math.isfinite(t):
            t = check.real("t", t, unit="s")
        span = t - self.t
        if span < -1e-12:
            raise ValueError(f"t must not lie before the CPG's time {self.t:.6g} s, got {t!r}")
        x, rate = np.empty(self.n), np.empty(self.n)
        if span <= 1e-12:
            worst = _output_and_rate(np.asarray(self.y, dtype=float), self._coef, x, rate)
            return x, rate, worst
        k = max(1, math.ceil(span / max_step - 1e-9))
        out = np.empty((5, self.n))
        worst = _advance_and_read(np.asarray(self.y, dtype=float), span / k, k,
                                  self.method == "rk4", self._coef, self._work, out, x, rate)
        self.y = out
        self.t = float(t)
        return x, rate, worst

    def _initial_state(self, phases: np.ndarray, steady: bool) -> np.ndarray:
        y = np.zeros((5, self.n))
        y[0] = phases
        if steady:
            y[1] = self.R
            y[3] = self.C
        return y

    def rhs(self, y: np.ndarray) -> np.ndarray:
        phi, r, dr, c, dc = y
        e = self.mu_edge * (phi[:-1] - phi[1:] - self.theta)       # M(TΦ − Θ̃)
        te = np.empty(self.n)                                       # Tᵀ·e
        te[0] = e[0]
        te[1:-1] = e[1:] - e[:-1]
        te[-1] = -e[-1]
        out = np.empty_like(y)
        out[0] = self.omega - self.mu_osc * te
        out[1] = dr
        out[2] = self._filter(r, dr, self.R, self.a, self.a4)
        out[3] = dc
        out[4] = self._filter(c, dc, self.C, self.a, self.a4)
        return out

    @property
    def phase_differences(self) -> np.ndarray:
        """θ_i = φ_i − φ_{i+1}, rad, (n − 1,)."""
        return self.y[0, :-1] - self.y[0, 1:]

    def potential(self) -> float:
        """V(Φ) = ½ Σ μ_e (θ_e − Θ̃_e)², rad²/s (per-edge μ; for per-oscillator μ: ½‖TΦ − Θ̃‖²)."""
        e = self.phase_differences - self.theta
        return 0.5 * float(np.sum(self.mu_edge * e * e))


def convergence_tolerance(x) -> np.ndarray:
    """The thesis's synchronisation tolerance (4.17): mean over the chain of |x_i − x_{i+1}|.

    Args:
        x: outputs, rad, (n,) or (T, n).

    Returns:
        rad, a float or shape (T,).
    """
    arr = check.array("x", x)
    if arr.ndim not in (1, 2) or arr.shape[-1] < 2:
        raise ValueError(f"x must have shape (n,) or (T, n) with n ≥ 2, got {arr.shape}")
    tol = np.mean(np.abs(np.diff(arr, axis=-1)), axis=-1)
    return float(tol) if arr.ndim == 1 else tol


def convergence_time(t, tolerance, threshold: float) -> float:
    """First time after which ``tolerance`` stays below ``threshold`` for the rest of the record.

    Returns ``t[0]`` if it is below from the start and ``inf`` if it is still above at the end.
    """
    tt = check.array("t", t)
    tol = np.asarray(tolerance, dtype=float)
    threshold = check.real("threshold", threshold, 0.0)
    if tt.shape != tol.shape or tt.ndim != 1:
        raise ValueError(f"t and tolerance must be 1-D of equal length, got {tt.shape}, {tol.shape}")
    above = np.nonzero(tol >= threshold)[0]
    if above.size == 0:
        return float(tt[0])
    last = above[-1]
    return math.inf if last == tt.size - 1 else float(tt[last + 1])
