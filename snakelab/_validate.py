"""Input checks shared by every public boundary of snakelab.

Each helper raises a ``ValueError`` or ``TypeError`` whose message names the parameter, the
value that came in and the valid range, so that a bad call fails loudly instead of producing a
NaN, a silent clip or a physics blow-up.
"""

from __future__ import annotations

import math
from numbers import Integral, Real

import numpy as np


def real(name: str, value, lo: float = -math.inf, hi: float = math.inf, *,
         lo_open: bool = False, hi_open: bool = False, unit: str = "") -> float:
    """Return ``value`` as a float after checking that it is a finite number in range."""
    if type(value) is float:                # the common case first (the ABC check costs more)
        v = value
    elif isinstance(value, bool) or not isinstance(value, Real | np.floating | np.integer):
        raise TypeError(f"{name} must be a real number, got {value!r} ({type(value).__name__})")
    else:
        v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"{name} must be finite, got {value!r}")
    below = v <= lo if lo_open else v < lo
    above = v >= hi if hi_open else v > hi
    if below or above:
        left = "(" if lo_open else "["
        right = ")" if hi_open else "]"
        u = f" {unit}" if unit else ""
        raise ValueError(f"{name} must be in {left}{_fmt(lo)}, {_fmt(hi)}{right}{u}, got {value!r}")
    return v


def integer(name: str, value, lo: int | None = None, hi: int | None = None) -> int:
    """Return ``value`` as an int after checking its type and range."""
    if isinstance(value, bool) or not isinstance(value, Integral | np.integer):
        raise TypeError(f"{name} must be an integer, got {value!r} ({type(value).__name__})")
    v = int(value)
    if (lo is not None and v < lo) or (hi is not None and v > hi):
        lo_s = "-inf" if lo is None else str(lo)
        hi_s = "inf" if hi is None else str(hi)
        raise ValueError(f"{name} must be an integer in [{lo_s}, {hi_s}], got {value!r}")
    return v


def array(name: str, value, shape: tuple[int | None, ...] | None = None) -> np.ndarray:
    """Return ``value`` as a finite float array, checking its shape (``None`` = any length)."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"{name} must be an array of numbers, got {value!r}") from exc
    if shape is not None and arr.shape != shape:        # (equal: fine, the common case)
        ok = arr.ndim == len(shape) and all(s is None or s == n for s, n in zip(shape, arr.shape))
        if not ok:
            want = "(" + ", ".join("any" if s is None else str(s) for s in shape)
            want += ",)" if len(shape) == 1 else ")"
            raise ValueError(f"{name} must have shape {want}, got shape {arr.shape}")
    if not np.isfinite(arr).all():
        raise ValueError(f"{name} must contain only finite numbers, got {arr!r}")
    return arr


def times(name: str, value, min_len: int = 1) -> np.ndarray:
    """``value`` as a finite (T,) float array of strictly increasing times, T ≥ ``min_len``
    (a record's clock: reversed or repeated times made speeds negative or divided by zero)."""
    t = array(name, value, shape=(None,))
    if t.size < min_len:
        raise ValueError(f"{name} must hold at least {min_len} time{'s' if min_len > 1 else ''}, "
                         f"got {t.size}")
    if t.size > 1 and not np.all(np.diff(t) > 0):
        k = int(np.argmax(np.diff(t) <= 0))
        raise ValueError(f"{name} must increase from sample to sample, got {name}[{k}] = "
                         f"{float(t[k])!r}, then {float(t[k + 1])!r}")
    return t


def instance(name: str, value, types, what: str = ""):
    """Return ``value`` after checking that it is an instance of ``types`` (a class or tuple)."""
    if not isinstance(value, types):
        if not what:
            ts = types if isinstance(types, tuple) else (types,)
            what = " or ".join(t.__name__ for t in ts)
        raise TypeError(f"{name} must be a {what}, got {value!r} ({type(value).__name__})")
    return value


def generator(name: str, value) -> np.random.Generator:
    """Return ``value`` as a ``numpy.random.Generator``: a Generator as is, an int ≥ 0 as a seed."""
    if isinstance(value, np.random.Generator):
        return value
    if isinstance(value, Integral | np.integer) and not isinstance(value, bool):
        return np.random.default_rng(integer(name, value, lo=0))
    raise TypeError(f"{name} must be a numpy.random.Generator or an int seed ≥ 0, got {value!r} "
                    f"({type(value).__name__})")


def bound(x: float) -> str:
    """A range bound as the error messages print it: ``inf``, a multiple of π by name
    (``π``, ``-π/2``, ``π/4``), else ``{x:g}``."""
    return _fmt(x)


def _fmt(x: float) -> str:
    if x == math.inf:
        return "inf"
    if x == -math.inf:
        return "-inf"
    for frac, sym in ((1.0, "π"), (0.5, "π/2"), (0.25, "π/4")):
        if abs(abs(x) - frac * math.pi) < 1e-12:
            return sym if x > 0 else "-" + sym
    return f"{x:g}"


def joint_targets(name: str, value, n: int, limit: float) -> np.ndarray:
    """Return commanded joint angles as a float array of shape (n,), finite and within ±limit."""
    tgt = np.asarray(value, dtype=float)
    if tgt.shape != (n,):
        raise ValueError(f"{name} must have shape ({n},), got {tgt.shape}")
    if not np.all(np.isfinite(tgt)):
        raise ValueError(f"{name} must be finite, got {tgt!r}")
    worst = float(np.abs(tgt).max()) if n else 0.0
    if worst > limit + 1e-9:
        raise ValueError(f"{name} must be within ±{limit:.4g} rad (the joint limit), got max "
                         f"|target| {worst:.4g} rad")
    return tgt
