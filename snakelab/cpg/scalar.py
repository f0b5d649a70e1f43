"""Pure-Python, one-number-at-a-time references of the four chain CPGs (thesis §4.2, Fig. 4.4).

The thesis compares the models by their execution time on an 8-bit microcontroller, where
nothing is vectorised. To compare them the same way here, each model has a scalar
implementation: plain Python floats and lists, one loop over oscillators or edges, the classic
RK4 step written out, and the outputs x_i computed at the end of the step. Each is written as
lean as its equations allow (constants that depend only on the command, such as a/4, R²,
cos Θ̃ or the coupling gains times amplitude ratios, are computed once per command change, as
firmware would; the Kuramoto model computes one sine per edge, since the two directions of an
edge share it).

Two measurements come from the *same* code:

- :func:`count_operations` runs one RK4 step on :class:`Counted` numbers, which count every
  addition/subtraction/negation, multiplication, division and sine/cosine they take part in:
  the operation count is taken from the right-hand sides by construction, not estimated;
- :func:`time_step` times the step on plain floats with :mod:`math` (the best round of each
  model), :func:`time_ratios` each model against one of them in paired rounds (the median of
  per-round ratios: robust to a machine whose speed drifts; R5's verdict uses it).

A test checks that every scalar model gives the same step as its vectorised class.
Units as in :mod:`snakelab.cpg`.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Callable

import numpy as np

from snakelab import _validate as check
from snakelab.cpg.base import ChainCPG


# -- operation counting ----------------------------------------------------------------------
class _Tally:
    def __init__(self) -> None:
        self.add = self.mul = self.div = self.trig = 0


_TALLY = _Tally()


def _v(x):
    return x.v if isinstance(x, Counted) else x


class Counted:
    """A float that counts the arithmetic it takes part in (into a module-level tally)."""

    __slots__ = ("v",)

    def __init__(self, v: float) -> None:
        self.v = float(v)

    def __add__(self, o):
        _TALLY.add += 1
        return Counted(self.v + _v(o))

    __radd__ = __add__

    def __sub__(self, o):
        _TALLY.add += 1
        return Counted(self.v - _v(o))

    def __rsub__(self, o):
        _TALLY.add += 1
        return Counted(_v(o) - self.v)

    def __neg__(self):
        _TALLY.add += 1
        return Counted(-self.v)

    def __mul__(self, o):
        _TALLY.mul += 1
        return Counted(self.v * _v(o))

    __rmul__ = __mul__

    def __truediv__(self, o):
        _TALLY.div += 1
        return Counted(self.v / _v(o))

    def __rtruediv__(self, o):
        _TALLY.div += 1
        return Counted(_v(o) / self.v)

    def __float__(self) -> float:
        return self.v

    def __repr__(self) -> str:
        return f"Counted({self.v!r})"


class _CountingMath:
    """Stands in for :mod:`math` and counts the transcendental calls."""

    @staticmethod
    def sin(x):
        _TALLY.trig += 1
        return Counted(math.sin(_v(x)))

    @staticmethod
    def cos(x):
        _TALLY.trig += 1
        return Counted(math.cos(_v(x)))


@dataclass(frozen=True)
class OpCount:
    """Operations of one RK4 step plus the output read-out.

    Attributes:
        add: additions, subtractions and negations.
        mul: multiplications.
        div: divisions.
        trig: sine and cosine evaluations.
    """

    add: int
    mul: int
    div: int
    trig: int

    @property
    def arithmetic(self) -> int:
        """add + mul + div."""
        return self.add + self.mul + self.div

    @property
    def total(self) -> int:
        """Every operation, a sine or cosine counted as one."""
        return self.arithmetic + self.trig


# -- the scalar step -------------------------------------------------------------------------
def _rk4(rhs, y: list, h, h2, h6, m) -> list:
    k1 = rhs(y, m)
    k2 = rhs([a + h2 * b for a, b in zip(y, k1)], m)
    k3 = rhs([a + h2 * b for a, b in zip(y, k2)], m)
    k4 = rhs([a + h * b for a, b in zip(y, k3)], m)
    return [a + h6 * (b + 2.0 * (c + d) + e) for a, b, c, d, e in zip(y, k1, k2, k3, k4)]


def _lst(a) -> list[float]:
    return [float(v) for v in np.asarray(a, dtype=float).ravel()]


class ScalarCPG:
    """Scalar copy of a vectorised :class:`~snakelab.cpg.ChainCPG` (same command and state).

    Args:
        cpg: the vectorised model to copy (its constants and current state).
        dt: step, s.
    """

    def __init__(self, cpg: ChainCPG, dt: float = 0.005) -> None:
        if type(self) is ScalarCPG:
            raise TypeError("use scalar_model(cpg) to get the scalar copy of a model")
        self.n = cpg.n
        self.dt = check.real("dt", dt, 0.0, lo_open=True, unit="s")
        self.h, self.h2, self.h6 = self.dt, 0.5 * self.dt, self.dt / 6.0
        self.y = _lst(cpg.y)
        self._load(cpg)

    def _load(self, cpg: ChainCPG) -> None:
        raise NotImplementedError

    def rhs(self, y: list, m) -> list:
        raise NotImplementedError

    def outputs(self, y: list, m) -> list:
        raise NotImplementedError

    def step(self, m=math) -> list:
        """One RK4 step of ``dt``; returns the outputs x_i after it."""
        self.y = _rk4(self.rhs, self.y, self.h, self.h2, self.h6, m)
        return self.outputs(self.y, m)

    def _wrap(self) -> None:
        """Replace every float attribute (and list of floats) by :class:`Counted` numbers."""
        for k, v in list(vars(self).items()):
            if k == "n":
                continue
            if isinstance(v, float):
                setattr(self, k, Counted(v))
            elif isinstance(v, list):
                setattr(self, k, [Counted(x) for x in v])


class ScalarGradient(ScalarCPG):
    """Φ̇ = ω − μTᵀ(TΦ − Θ̃); r̈, c̈ filters; x = c + r sin φ. State φ, r, ṙ, c, ċ."""

    def _load(self, cpg) -> None:
        self.omega, self.theta = _lst(cpg.omega), _lst(cpg.theta)
        self.mu_e = _lst(cpg.mu_edge)
        self.per_osc = bool(np.any(cpg.mu_osc != 1.0))
        self.mu_o = _lst(cpg.mu_osc)
        self.R, self.C = _lst(cpg.R), _lst(cpg.C)
        self.a, self.a4 = _lst(cpg.a), _lst(cpg.a4)

    def rhs(self, y, m):
        n = self.n
        th, mu, a, a4, R, C = self.theta, self.mu_e, self.a, self.a4, self.R, self.C
        if self.per_osc:
            g = [0.0] * n
        else:
            g = list(self.omega)
        for i in range(n - 1):                      # −μTᵀ(TΦ − Θ̃), one edge at a time
            e = mu[i] * (y[i] - y[i + 1] - th[i])
            g[i] = g[i] - e
            g[i + 1] = g[i + 1] + e
        if self.per_osc:
            g = [self.omega[i] + self.mu_o[i] * g[i] for i in range(n)]
        dr, ddr, dc, ddc = [], [], [], []
        for i in range(n):                          # amplitude and bias filters
            ri, vi, ci, wi = y[n + i], y[2 * n + i], y[3 * n + i], y[4 * n + i]
            dr.append(vi)
            ddr.append(a[i] * (a4[i] * (R[i] - ri) - vi))
            dc.append(wi)
            ddc.append(a[i] * (a4[i] * (C[i] - ci) - wi))
        return g + dr + ddr + dc + ddc

    def outputs(self, y, m):
        n = self.n
        return [y[3 * n + i] + y[n + i] * m.sin(y[i]) for i in range(n)]


class ScalarKuramoto(ScalarCPG):
    """φ̇_i = ω_i + Σ_j w r_j sin(φ_j − φ_i + θ_ij); r̈, c̈ filters. State φ, r, ṙ, c, ċ."""

    def _load(self, cpg) -> None:
        self.omega, self.theta, self.w = _lst(cpg.omega), _lst(cpg.theta), _lst(cpg.w)
        self.R, self.C = _lst(cpg.R), _lst(cpg.C)
        self.a, self.a4 = _lst(cpg.a), _lst(cpg.a4)

    def rhs(self, y, m):
        n = self.n
        phi, r, dr, c, dc = y[:n], y[n:2 * n], y[2 * n:3 * n], y[3 * n:4 * n], y[4 * n:]
        th, w, a, a4, R, C = self.theta, self.w, self.a, self.a4, self.R, self.C
        dphi = list(self.omega)
        for i in range(n - 1):                      # one sine per edge, used both ways
            s = m.sin(phi[i + 1] - phi[i] + th[i])
            dphi[i] = dphi[i] + w[i] * r[i + 1] * s
            dphi[i + 1] = dphi[i + 1] - w[i] * r[i] * s
        ddr, ddc = [], []
        for i in range(n):
            ddr.append(a[i] * (a4[i] * (R[i] - r[i]) - dr[i]))
            ddc.append(a[i] * (a4[i] * (C[i] - c[i]) - dc[i]))
        return dphi + dr + ddr + dc + ddc

    def outputs(self, y, m):
        n = self.n
        return [y[3 * n + i] + y[n + i] * m.sin(y[i]) for i in range(n)]


class ScalarHopf(ScalarCPG):
    """Hopf oscillators with rotation coupling. State u, v, c, ċ; x = c + v."""

    def _load(self, cpg) -> None:
        self.omega, self.gamma, self.R2 = _lst(cpg.omega), _lst(cpg.gamma), _lst(cpg.R2)
        self.kdeg = _lst(cpg.kdeg)
        self.fc, self.fs, self.bc, self.bs = _lst(cpg.fc), _lst(cpg.fs), _lst(cpg.bc), _lst(cpg.bs)
        self.C, self.a, self.a4 = _lst(cpg.C), _lst(cpg.a), _lst(cpg.a4)

    def rhs(self, y, m):
        n = self.n
        u, v, c, dc = y[:n], y[n:2 * n], y[2 * n:3 * n], y[3 * n:]
        om, ga, R2, kd = self.omega, self.gamma, self.R2, self.kdeg
        fc, fs, bc, bs, a, a4, C = self.fc, self.fs, self.bc, self.bs, self.a, self.a4, self.C
        du, dv = [], []
        for i in range(n):
            g = ga[i] * (R2[i] - (u[i] * u[i] + v[i] * v[i])) - kd[i]
            du.append(g * u[i] - om[i] * v[i])
            dv.append(g * v[i] + om[i] * u[i])
        for i in range(n - 1):
            du[i] = du[i] + (fc[i] * u[i + 1] - fs[i] * v[i + 1])
            dv[i] = dv[i] + (fs[i] * u[i + 1] + fc[i] * v[i + 1])
            du[i + 1] = du[i + 1] + (bc[i] * u[i] + bs[i] * v[i])
            dv[i + 1] = dv[i + 1] + (bc[i] * v[i] - bs[i] * u[i])
        ddc = [a[i] * (a4[i] * (C[i] - c[i]) - dc[i]) for i in range(n)]
        return du + dv + dc + ddc

    def outputs(self, y, m):
        n = self.n
        return [y[2 * n + i] + y[n + i] for i in range(n)]


class ScalarVanDerPol(ScalarCPG):
    """Van der Pol oscillators with phase-shifted velocity coupling. State x̂, v, c, ċ; x = c + x̂."""

    def _load(self, cpg) -> None:
        self.alpha, self.p2, self.w2 = _lst(cpg.alpha), _lst(cpg.p2), _lst(cpg.w2)
        self.kdeg = _lst(cpg.kdeg)
        self.fc, self.fs, self.bc, self.bs = _lst(cpg.fc), _lst(cpg.fs), _lst(cpg.bc), _lst(cpg.bs)
        self.C, self.a, self.a4 = _lst(cpg.C), _lst(cpg.a), _lst(cpg.a4)

    def rhs(self, y, m):
        n = self.n
        x, v, c, dc = y[:n], y[n:2 * n], y[2 * n:3 * n], y[3 * n:]
        al, p2, w2, kd = self.alpha, self.p2, self.w2, self.kdeg
        fc, fs, bc, bs, a, a4, C = self.fc, self.fs, self.bc, self.bs, self.a, self.a4, self.C
        dv = [(al[i] * (p2[i] - x[i] * x[i]) - kd[i]) * v[i] - w2[i] * x[i] for i in range(n)]
        for i in range(n - 1):
            dv[i] = dv[i] + (fc[i] * v[i + 1] - fs[i] * x[i + 1])
            dv[i + 1] = dv[i + 1] + (bc[i] * v[i] + bs[i] * x[i])
        ddc = [a[i] * (a4[i] * (C[i] - c[i]) - dc[i]) for i in range(n)]
        return v + dv + dc + ddc

    def outputs(self, y, m):
        n = self.n
        return [y[2 * n + i] + y[i] for i in range(n)]


_SCALAR: dict[str, type[ScalarCPG]] = {
    "gradient": ScalarGradient, "kuramoto": ScalarKuramoto,
    "hopf": ScalarHopf, "vanderpol": ScalarVanDerPol,
}


def scalar_model(cpg: ChainCPG, dt: float = 0.005) -> ScalarCPG:
    """The scalar reference of ``cpg`` (same constants and current state)."""
    try:
        cls = _SCALAR[cpg.name]
    except KeyError:
        raise ValueError(f"no scalar reference for model {cpg.name!r}; known: {sorted(_SCALAR)}") from None
    return cls(cpg, dt)


def count_operations(cpg: ChainCPG, dt: float = 0.005) -> OpCount:
    """Operations of one scalar RK4 step of ``cpg`` plus its output read-out, counted by running it."""
    model = scalar_model(cpg, dt)
    model._wrap()
    _TALLY.__init__()
    model.step(_CountingMath)
    return OpCount(_TALLY.add, _TALLY.mul, _TALLY.div, _TALLY.trig)


def time_step(models: dict[str, ChainCPG], steps: int = 2000, repeats: int = 5,
              dt: float = 0.005, clock: Callable[[], float] = time.perf_counter) -> dict[str, float]:
    """Seconds per scalar RK4 step of each model, measured side by side in one call.

    The models are timed in turn, ``repeats`` rounds of ``steps`` steps each, interleaved so
    that a slow moment of the machine hits all of them; the best round of each is kept.

    Args:
        models: name → vectorised model to copy.
        steps: steps per round, ≥ 1.
        repeats: rounds, ≥ 1.
        dt: step, s.

    Returns:
        name → seconds per step.
    """
    steps = check.integer("steps", steps, lo=1)
    repeats = check.integer("repeats", repeats, lo=1)
    best = {k: math.inf for k in models}
    for _ in range(repeats):
        for name, cpg in models.items():
            model = scalar_model(cpg, dt)
            step = model.step
            t0 = clock()
            for _ in range(steps):
                step()
            best[name] = min(best[name], (clock() - t0) / steps)
    return best


@dataclass(frozen=True)
class TimeRatios:
    """Times per scalar step measured in paired rounds (:func:`time_ratios`).

    Attributes:
        reference: the model the others are compared with.
        seconds: name → median seconds per step over the rounds.
        ratio: name → median over the rounds of (its round's time ÷ the reference's time in
            the same round); the reference's is 1.
        quartiles: name → (25th, 75th percentile) of those per-round ratios: their spread.
        rounds, steps: rounds measured and steps per model in each.
    """

    reference: str
    seconds: dict[str, float]
    ratio: dict[str, float]
    quartiles: dict[str, tuple[float, float]]
    rounds: int
    steps: int


def time_ratios(models: dict[str, ChainCPG], reference: str = "gradient", steps: int = 100,
                rounds: int = 100, dt: float = 0.005,
                clock: Callable[[], float] = time.perf_counter) -> TimeRatios:
    """Time per scalar RK4 step of each model against ``reference``'s, in paired rounds.

    Each round times ``steps`` steps of every model, one after the other (the order rotated
    from round to round), and divides each model's time by the reference's of the same round;
    the ratio reported is the median of those per-round ratios. A machine whose speed drifts
    (a shared or throttled core) slows a whole round alike, so the ratio cancels it, where the
    best round of each model, taken separately (:func:`time_step`), may come from moments of
    different speed: on the 2-core machine under load the best-round ratios of the same code
    ranged from 0.64 to 1.89, the paired medians from 1.11 to 1.19 (Hopf against the gradient).

    Args:
        models: name → vectorised model to time (its scalar reference, :func:`scalar_model`).
        reference: the name of the model the others are divided by.
        steps: steps per model and round, ≥ 1.
        rounds: rounds, ≥ 1.
        dt: step, s.
        clock: seconds (a monotonic clock).

    Raises:
        ValueError: a ``reference`` that is not one of ``models``, steps or rounds below 1.
    """
    check.instance("models", models, dict)
    if reference not in models:
        raise ValueError(f"reference must name one of the models {sorted(models)}, got {reference!r}")
    steps = check.integer("steps", steps, lo=1)
    rounds = check.integer("rounds", rounds, lo=1)
    names = list(models)
    scalar = {k: scalar_model(m, dt) for k, m in models.items()}
    t = {k: np.empty(rounds) for k in names}
    for r in range(rounds):
        s = r % len(names)
        for name in names[s:] + names[:s]:
            step = scalar[name].step
            t0 = clock()
            for _ in range(steps):
                step()
            t[name][r] = (clock() - t0) / steps
    ref = t[reference]
    if np.any(ref <= 0):
        raise ValueError(f"clock measured a round of {reference!r} as taking no time: give more "
                         f"steps per round (steps = {steps})")
    per_round = {k: t[k] / ref for k in names}
    return TimeRatios(
        reference=reference,
        seconds={k: float(np.median(t[k])) for k in names},
        ratio={k: float(np.median(v)) for k, v in per_round.items()},
        quartiles={k: (float(np.percentile(v, 25)), float(np.percentile(v, 75)))
                   for k, v in per_round.items()},
        rounds=rounds, steps=steps)
