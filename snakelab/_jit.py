"""Compiling the hot loops with numba when it is installed (the physics step, the CPG, the SNN).

``jit(fn)`` compiles ``fn`` ahead of its first call with numba's ``njit`` (cached on disk, numpy's
error model, no reference counting: the compiled loops allocate nothing); ``inline(fn)``
does the same for small helpers that numba should inline into their callers. Without numba
both return the function unchanged and the same code runs as plain Python (slow, for
reference). :data:`ENGINE` says which: ``"numba"`` or ``"python"``.
"""

from __future__ import annotations

__all__ = ["ENGINE", "inline", "jit"]

try:  # pragma: no cover - exercised by whichever environment runs the tests
    import numba

    def jit(fn):
        return numba.njit(cache=True, error_model="numpy", _nrt=False)(fn)

    def inline(fn):
        return numba.njit(cache=True, inline="always", error_model="numpy", _nrt=False)(fn)

    ENGINE = "numba"
except ImportError:  # pragma: no cover
    def jit(fn):
        return fn

    inline = jit

    ENGINE = "python"
