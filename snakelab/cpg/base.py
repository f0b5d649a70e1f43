"""What every chain CPG in snakelab shares: commands, state, stepping and recording (thesis ch. 4).

A chain CPG drives n joints with n coupled oscillators; neighbour i, i+1 are coupled so that
their phase difference θ_i = φ_i − φ_{i+1} settles at a commanded Θ̃_i, and oscillator i puts
out x_i(t) ≈ c_i + r_i·sin φ_i with amplitude r_i → R_i and bias c_i → C_i. The four models
(:class:`~snakelab.cpg.GradientCPG`, :class:`~snakelab.cpg.KuramotoCPG`,
:class:`~snakelab.cpg.HopfCPG`, :class:`~snakelab.cpg.VanDerPolCPG`) differ only in how they
get there; this module holds what they have in common:

- :class:`CPGCommand`: the commands (frequency ω, phase lag Θ̃, amplitude A, bias C and a
  body-regulation profile P, so that R_i = A·P_i), each shared or per oscillator / per edge;
  a running CPG takes a new command at any time and glides to it;
- :class:`ChainCPG`: state, :meth:`~ChainCPG.step` (one fixed step, RK4 or Euler, for closed
  loops) and :meth:`~ChainCPG.run` (a whole time grid, for plots), returning a
  :class:`CPGTrace`.

Sign convention: with phase lag β > 0 the phases satisfy φ_i − φ_{i+1} = β, so oscillator i
leads oscillator i+1 and the wave runs from oscillator 1 (head) to n (tail), the same as
:mod:`snakelab.gait` (φ_i = ωt − (i−1)β).

Units: rad, rad/s, s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, ClassVar, Literal

import numpy as np

from snakelab import _validate as check
from snakelab.cpg.integrators import get_stepper

Start = Literal["steady", "rest"]


# -- helpers shared by the parameter classes -----------------------------------------------------
def scalar_or_vector(name: str, value, lo: float = -math.inf, *, lo_open: bool = False,
                     unit: str = "") -> float | tuple[float, ...]:
    """Validate a shared value (a number) or a per-element one (a non-empty 1-D sequence).

    Returns a float or a tuple of floats (hashable, so that frozen dataclasses stay immutable).
    """
    if type(value) is float or (type(value) is not tuple and np.ndim(value) == 0):
        return check.real(name, value, lo, lo_open=lo_open, unit=unit)   # (the common case first)
    if type(value) is tuple and value and all(type(v) is float and math.isfinite(v) and
                                              (v > lo if lo_open else v >= lo) for v in value):
        return value                      # a tuple of good floats: as the checks below return it
    arr = check.array(name, value, shape=(None,))
    if arr.size == 0:
        raise ValueError(f"{name} must not be empty")
    bad = arr <= lo if lo_open else arr < lo
    if np.any(bad):
        op = ">" if lo_open else "≥"
        u = f" {unit}" if unit else ""
        raise ValueError(f"{name} must have every element {op} {lo:g}{u}, got {arr.tolist()!r}")
    return tuple(float(v) for v in arr)


def expand(name: str, value, length: int, what: str) -> np.ndarray:
    """A shared value or a per-element tuple as an array of ``length`` (``what`` names the unit).

    Raises:
        ValueError: a sequence of the wrong length.
    """
    if type(value) is float or (type(value) is not tuple and np.ndim(value) == 0):
        return np.full(length, float(value))
    arr = np.array(value, dtype=float)
    if arr.shape != (length,):
        raise ValueError(f"{name} must be a number or have length {length} (one per {what}), "
                         f"got length {arr.size}")
    return arr


# -- commands ------------------------------------------------------------------------------
@dataclass(frozen=True)
class CPGCommand:
    """The set-points of a chain CPG; every field may be shared (a number) or per element.

    Defaults are the slithering gait of :class:`snakelab.gait.SlitheringParams`.

    Attributes:
        frequency: ω, rad/s, ≥ 0; a number or one per oscillator (n).
        phase_lag: Θ̃, desired φ_i − φ_{i+1}, rad; a number or one per edge (n − 1).
        amplitude: A, rad, ≥ 0; a number or one per oscillator.
        bias: C, rad; a number or one per oscillator.
        profile: body-regulation factors P_i ≥ 0 (one per oscillator), or None for all ones;
            the amplitude set-point of oscillator i is R_i = A_i·P_i (thesis (3.17)–(3.18)).
    """

    frequency: float | tuple[float, ...] = 1.5 * math.pi
    phase_lag: float | tuple[float, ...] = 2.0 * math.pi / 9.0
    amplitude: float | tuple[float, ...] = math.radians(40.0)
    bias: float | tuple[float, ...] = 0.0
    profile: tuple[float, ...] | None = None

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, "frequency", scalar_or_vector("frequency", self.frequency, 0.0, unit="rad/s"))
        set_(self, "phase_lag", scalar_or_vector("phase_lag", self.phase_lag, unit="rad"))
        set_(self, "amplitude", scalar_or_vector("amplitude", self.amplitude, 0.0, unit="rad"))
        set_(self, "bias", scalar_or_vector("bias", self.bias, unit="rad"))
        if self.profile is not None:
            if np.ndim(self.profile) == 0:
                raise ValueError(f"profile must be a sequence of factors (one per oscillator) or "
                                 f"None, got {self.profile!r}")
            set_(self, "profile", scalar_or_vector("profile", self.profile, 0.0))

    def resolve(self, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Arrays (ω (n,), Θ̃ (n−1,), R = A·P (n,), C (n,)) for a chain of ``n`` oscillators.

        Raises:
            ValueError: a per-element field of the wrong length.
        """
        omega = expand("frequency", self.frequency, n, "oscillator")
        theta = expand("phase_lag", self.phase_lag, n - 1, "edge between neighbours")
        amp = expand("amplitude", self.amplitude, n, "oscillator")
        prof = np.ones(n) if self.profile is None else expand("profile", self.profile, n, "oscillator")
        bias = expand("bias", self.bias, n, "oscillator")
        return omega, theta, amp * prof, bias

    def with_(self, **changes) -> "CPGCommand":
        """A copy with some fields changed (validated again)."""
        from dataclasses import replace
        return replace(self, **changes)


# -- records -------------------------------------------------------------------------------
@dataclass
class CPGTrace:
    """Samples of a CPG run, one row per sample time.

    Attributes:
        t: s, (T,).
        output: x_i, rad, (T, n).
        rate: ẋ_i, rad/s, (T, n) (with the command in force at each sample).
        phase: φ_i, rad, (T, n), continuous (not wrapped) for the phase models; the angle of the
            state in its oscillator plane for Hopf and Van der Pol (wrapped to (−π, π]).
        amplitude: r_i, rad, (T, n).
        bias: c_i, rad, (T, n).
    """

    t: np.ndarray
    output: np.ndarray
    rate: np.ndarray
    phase: np.ndarray
    amplitude: np.ndarray
    bias: np.ndarray

    @property
    def phase_differences(self) -> np.ndarray:
        """θ_i = φ_i − φ_{i+1}, rad, (T, n − 1) (wrapped to (−π, π] for the planar models)."""
        d = self.phase[:, :-1] - self.phase[:, 1:]
        return d


# -- the base class ------------------------------------------------------------------------
#: The largest rate × step (the fastest rate of a CPG's linear parts times its integration
#: step) accepted: RK4 is stable to 2.78 and Euler to 2, but both give finite outputs far
#: from the solution well before that (a filter gain of 800/s at 5 ms overshot its command by
#: a third); at 1 RK4's step factor is 0.375 against the exact e⁻¹ = 0.368.
STIFFNESS_LIMIT = 1.0


class ChainCPG:
    """Base class of the chain CPGs: n oscillators, a command, a state and a clock.

    Subclasses define the state layout (``n_rows`` rows of length n), :meth:`rhs`,
    :meth:`_prepare` (constants from command and parameters), :meth:`_initial_state` and
    :meth:`_readout`. The bias c_i follows the critically damped filter
    c̈ = a(a/4·(C − c) − ċ) (4.15) in every model, in the last two state rows.

    Args:
        n_oscillators: n ≥ 2.
        command: the initial :class:`CPGCommand` (default: the default slithering gait).
        params: the model's parameter dataclass (default: its defaults).
        start: ``"steady"`` starts on the commanded wave (locked phases, r = R, c = C);
            ``"rest"`` starts with zero amplitude and bias (locked phases), so the output
            rises smoothly from 0.
        phases: initial phases φ_i, rad, (n,); default φ_i = ω̄·t0 − Σ_{k<i} Θ̃_k.
        t0: initial time, s.
        method: default integrator, ``"rk4"`` or ``"euler"``.
    """

    #: Short name used in tables and benchmarks.
    name: ClassVar[str] = "chain"
    #: Number of state rows (each of length n).
    n_rows: ClassVar[int] = 0
    #: Parameter dataclass of the model.
    params_class: ClassVar[type] = object

    def __init__(self, n_oscillators: int, command: CPGCommand | None = None, params=None, *,
                 start: Start = "steady", phases=None, t0: float = 0.0,
                 method: str = "rk4") -> None:
        self.n = check.integer("n_oscillators", n_oscillators, lo=2)
        if params is None:
            params = self.params_class()
        if not isinstance(params, self.params_class):
            raise TypeError(f"params must be a {self.params_class.__name__}, "
                            f"got {type(params).__name__}")
        self.params = params
        get_stepper(method)
        self.method = method
        self._set_params(params)
        self.command = command if command is not None else CPGCommand()
        self.reset(start=start, phases=phases, t0=t0)

    # -- commands --------------------------------------------------------------------------
    @property
    def command(self) -> CPGCommand:
        """The command in force; assign a new :class:`CPGCommand` at any time to glide to it."""
        return self._command

    @command.setter
    def command(self, value: CPGCommand) -> None:
        if not isinstance(value, CPGCommand):
            raise TypeError(f"command must be a CPGCommand, got {type(value).__name__}")
        omega, theta, amp, bias = value.resolve(self.n)
        self._command = value
        self.omega, self.theta, self.R, self.C = omega, theta, amp, bias
        self._prepare()

    def set_command(self, **changes) -> CPGCommand:
        """Change some command fields (``frequency=…``, ``bias=…``); returns the new command."""
        self.command = self._command.with_(**changes)
        return self._command

    # -- state -----------------------------------------------------------------------------
    def reset(self, start: Start = "steady", phases=None, t0: float = 0.0) -> None:
        """Put the oscillators back on the commanded wave (``"steady"``) or at rest."""
        if start not in ("steady", "rest"):
            raise ValueError(f"start must be 'steady' or 'rest', got {start!r}")
        t0 = check.real("t0", t0, unit="s")
        if phases is None:
            phi = float(np.mean(self.omega)) * t0 - np.concatenate(([0.0], np.cumsum(self.theta)))
        else:
            phi = check.array("phases", phases, shape=(self.n,)).copy()
        self.t = t0
        self.y = self._initial_state(phi, start == "steady")

    def rhs(self, y: np.ndarray) -> np.ndarray:
        """dy/dt for state ``y`` of shape (n_rows, n) under the current command."""
        raise NotImplementedError

    def step(self, dt: float, method: str | None = None) -> None:
        """Advance the state by one fixed step ``dt`` (s) with the command held constant.

        Raises:
            ValueError: ``dt`` not > 0, or a step so long that the state is no longer finite
                (the integrator diverged: the state is left as it was).
        """
        dt = check.real("dt", dt, 0.0, lo_open=True, unit="s")
        self._check_step("dt", dt)
        method = self.method if method is None else method
        y = self._integrate(self.y, dt, 1, method)
        if not np.isfinite(y).all():
            raise self._diverged(self.t + dt, "dt", dt, method)
        self.y = y
        self.t += dt

    #: 1/s, the fastest rate of the model's linear parts (its stiffest eigenvalue), or ``None``
    #: where the model does not say; an integration step must keep rate·step ≤ 1
    #: (:data:`STIFFNESS_LIMIT`).
    rate_max: float | None = None

    def _check_step(self, name: str, h: float) -> None:
        """An integration step ``h`` (s) the model's gains allow: rate_max·h ≤ 1; else the
        integrators (RK4, Euler) give finite but wrong outputs, then diverge."""
        r = self.rate_max
        if r is not None and r * h > STIFFNESS_LIMIT:
            raise ValueError(
                f"{name} = {h!r} s is too long for the {self.name} CPG's gains "
                f"({self.params!r}): its fastest rate is {r:.4g} 1/s and an integration step "
                f"must keep rate × step ≤ {STIFFNESS_LIMIT:g}, so {name} ≤ {STIFFNESS_LIMIT / r:.4g} s;"
                f" use a shorter {name} or lower gains")

    def _diverged(self, t: float, name: str, step: float, method: str) -> ValueError:
        """The error of an integration that left the state non-finite at time ``t``."""
        return ValueError(
            f"the {self.name} CPG diverged: its state is not finite at t = {t:.6g} s with "
            f"{name} = {step!r} s ({method}); the step is too long for its parameters "
            f"({self.params!r}) and command: use a shorter {name} (the thesis integrates with "
            f"0.005 s)")

    def advance(self, t: float, max_step: float = 0.005, method: str | None = None) -> None:
        """Integrate up to time ``t`` (s) in equal steps no longer than ``max_step``."""
        if type(max_step) is not float or not 0.0 < max_step < math.inf:   # the common case, fast
            max_step = check.real("max_step", max_step, 0.0, lo_open=True, unit="s")
        if type(t) is not float or not math.isfinite(t):                    # the common case, fast
            t = check.real("t", t, unit="s")
        span = t - self.t
        if span < -1e-12:
            raise ValueError(f"t must not lie before the CPG's time {self.t:.6g} s, got {t!r}")
        if span <= 1e-12:
            return
        k = max(1, math.ceil(span / max_step - 1e-9))
        h = span / k
        self._check_step("max_step", h)
        method = self.method if method is None else method
        y = self._integrate(self.y, h, k, method)
        if not np.isfinite(y).all():                   # the state is left as it was
            raise self._diverged(float(t), "max_step", max_step, method)
        self.y = y
        self.t = float(t)

    def _integrate(self, y: np.ndarray, h: float, k: int, method: str) -> np.ndarray:
        """``k`` fixed steps of ``h`` (s) from state ``y`` with ``method``; a new array.

        Subclasses may replace this by a compiled loop that does the same operations."""
        stepper = get_stepper(method)
        for _ in range(k):
            y = stepper(self.rhs, y, h)
        return y

    # -- outputs ---------------------------------------------------------------------------
    def output(self) -> np.ndarray:
        """x_i, rad, (n,)."""
        return self._readout(self.y, None)[0]

    def output_rate(self) -> np.ndarray:
        """ẋ_i, rad/s, (n,), from the right-hand side under the current command."""
        return self._readout(self.y, self.rhs(self.y))[1]

    def _output_and_rate(self) -> tuple[np.ndarray, np.ndarray]:
        """(:meth:`output`, :meth:`output_rate`) in one call (closed loops call both at every
        step; subclasses may compute them together)."""
        return self.output(), self.output_rate()

    def _advance_and_read(self, t: float, max_step: float) -> tuple[np.ndarray, np.ndarray, float]:
        """:meth:`advance` to ``t``, then (output, rate, max |x_i| over i ≥ 1) in one call (a
        closed loop's gait controller makes these at every physics step; subclasses may fuse
        them). The maximum lets the caller test for clipping without another pass."""
        self.advance(t, max_step)
        x, rate = self._output_and_rate()
        tail = np.abs(x[1:])
        tail = tail[~np.isnan(tail)]                    # a NaN counts as not beyond any limit
        return x, rate, float(tail.max()) if tail.size else 0.0

    @property
    def phases(self) -> np.ndarray:
        """rad, the phase of each oscillator now."""
        return self._readout(self.y, None)[2]

    @property
    def amplitudes(self) -> np.ndarray:
        """rad, the amplitude of each oscillator now."""
        return self._readout(self.y, None)[3]

    @property
    def biases(self) -> np.ndarray:
        """rad, the bias (offset) state of the chain now."""
        return self.y[-2].copy()

    def run(self, t, method: str | None = None, max_step: float = 0.005,
            schedule: Callable[[float, "ChainCPG"], None] | None = None) -> CPGTrace:
        """Integrate over the sample times ``t`` and record the outputs.

        Args:
            t: increasing sample times, s, 1-D; ``t[0]`` ≥ the CPG's current time (the CPG is
                first advanced to ``t[0]``).
            method: integrator for this run (default: the CPG's).
            max_step: longest integration step, s; each interval between samples is cut into
                equal steps no longer than this.
            schedule: ``schedule(t_k, cpg)`` is called at every sample time before the step from
                it, to change commands while the CPG runs (``cpg.set_command(...)``).

        Returns:
            :class:`CPGTrace` with one row per sample time.

        Raises:
            ValueError: bad times or ``max_step``, or an integration that diverged (a
                non-finite output: ``max_step`` too long for the model's parameters).
        """
        tt = check.array("t", t, shape=(None,))
        if tt.size == 0:
            raise ValueError("t must contain at least one time")
        if np.any(np.diff(tt) <= 0):
            raise ValueError("t must be strictly increasing")
        max_step = check.real("max_step", max_step, 0.0, lo_open=True, unit="s")
        self._check_step("max_step", min(max_step, float(np.diff(tt).max()) if tt.size > 1
                                        else max_step))
        self.advance(tt[0], max_step, method)
        n, T = self.n, tt.size
        out = {k: np.empty((T, n)) for k in ("x", "dx", "phi", "r", "c")}
        if not (schedule is None and self._run_compiled(tt, max_step, method, out)):
            for k in range(T):
                if k > 0:
                    self.advance(tt[k], max_step, method)
                if schedule is not None:
                    schedule(float(tt[k]), self)
                x, dx, phi, r = self._readout(self.y, self.rhs(self.y))
                out["x"][k], out["dx"][k], out["phi"][k], out["r"][k] = x, dx, phi, r
                out["c"][k] = self.y[-2]
        finite = np.isfinite(out["x"]).all(axis=1) & np.isfinite(out["dx"]).all(axis=1)
        if not finite.all():
            k = int(np.argmin(finite))
            raise self._diverged(float(tt[k]), "max_step", max_step,
                                 self.method if method is None else method)
        return CPGTrace(tt.copy(), out["x"], out["dx"], out["phi"], out["r"], out["c"])

    # -- hooks for subclasses --------------------------------------------------------------
    def _run_compiled(self, t: np.ndarray, max_step: float, method: str | None,
                      out: dict[str, np.ndarray]) -> bool:
        """:meth:`run`'s loop without a schedule in one compiled call: fill ``out``'s rows
        (the CPG already at ``t[0]``) with what the loop would record, advance the CPG to
        ``t[-1]`` and return True; or return False to let :meth:`run` loop in Python."""
        return False

    def _set_params(self, params) -> None:
        """Expand and store the model parameters (per element) for ``self.n`` oscillators."""
        raise NotImplementedError

    def _prepare(self) -> None:
        """Recompute constants after a change of command."""
        raise NotImplementedError

    def _initial_state(self, phases: np.ndarray, steady: bool) -> np.ndarray:
        raise NotImplementedError

    def _readout(self, y: np.ndarray, dy: np.ndarray | None):
        """(x, ẋ or None, phase, amplitude) from a state (and its derivative)."""
        raise NotImplementedError

    # -- shared pieces ---------------------------------------------------------------------
    @staticmethod
    def _filter(value: np.ndarray, rate: np.ndarray, target: np.ndarray, a: np.ndarray,
                a4: np.ndarray) -> np.ndarray:
        """Acceleration a·(a/4·(target − value) − rate) of the critically damped filter (4.14)."""
        return a * (a4 * (target - value) - rate)

    def __repr__(self) -> str:
        return f"{type(self).__name__}(n={self.n}, t={self.t:.4g} s, command={self._command!r})"


class PhaseAmplitudeChain(ChainCPG):
    """A chain whose state rows are (φ, r, ṙ, c, ċ) and whose output is x = c + r·sin φ
    (the gradient-system and the Kuramoto models share this read-out)."""

    def _readout(self, y, dy):
        phi, r, dr, c, dc = y
        s = np.sin(phi)
        x = c + r * s
        rate = None if dy is None else dc + dr * s + r * dy[0] * np.cos(phi)
        return x, rate, phi.copy(), r.copy()


def neighbour_ratios(R: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Amplitude ratios R_i/R_{i+1} and R_{i+1}/R_i used to couple planar oscillators of unequal size.

    A neighbour with zero amplitude set-point has nothing to lock to: the ratio is 0 then,
    except that two neighbours both at zero keep a ratio of 1.
    """
    a, b = R[:-1], R[1:]

    def ratio(num, den):
        out = np.zeros_like(num)
        pos = den > 0
        out[pos] = num[pos] / den[pos]
        out[(den == 0) & (num == 0)] = 1.0
        return out

    return ratio(a, b), ratio(b, a)
