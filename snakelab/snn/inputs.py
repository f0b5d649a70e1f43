"""Input spike trains: Poisson generators copied through parrot neurons, and given trains.

Thesis §5.3 (encoders drive Poisson neurons; 50 ms windows and 0.1 ms steps, Table A.2).
Units: Hz, ms.

NEST's ``poisson_generator`` draws an independent Poisson count for every target and every
grid step; the thesis therefore puts one ``parrot_neuron`` behind each generator, so that all
targets of one input see the same train. Here an input *is* the parrot: one train per input,
shared by all its synapses. A train is stored as integer counts per grid step (a count of 2
is a parrot spike of multiplicity 2, as NEST's).

:func:`poisson_counts` draws the counts of one window: per input a Poisson total with mean
rate·T, spread uniformly over the steps — the same distribution as independent Poisson counts
with mean rate·dt per step, at a fraction of the cost.
"""

from __future__ import annotations

import numpy as np

from snakelab import _validate as check


#: Hz, the highest input rate (100 kHz: ten spikes per 0.1 ms grid step on average; the
#: thesis's encoders give at most 300 Hz). A rate of 10⁹ Hz drew 10⁸ spikes per input and
#: step and ran out of memory.
MAX_RATE = 1e5


def check_rates(rates, n_inputs: int | None = None) -> np.ndarray:
    """``rates`` as a finite (n_inputs,) float array of rates in [0, :data:`MAX_RATE`] Hz
    (``None`` = any length).

    Raises:
        ValueError: wrong shape, non-finite, negative or too high rates.
        TypeError: not numbers.
    """
    r = check.array("rates", rates, (n_inputs,))
    if r.size and not 0.0 <= r.min() <= r.max() <= MAX_RATE:
        if r.min() < 0:
            raise ValueError(f"rates must be ≥ 0 Hz, got min {r.min()!r}")
        raise ValueError(f"rates must be in [0, {MAX_RATE:g}] Hz (MAX_RATE), got max "
                         f"{r.max()!r}")
    return r


def _draw(r: np.ndarray, n_steps: int, dt: float, rng) -> tuple[np.ndarray, np.ndarray]:
    """(step of each spike, input of each spike) of one window for checked rates ``r``: per
    input a Poisson total with mean rate·T, spread uniformly over the steps."""
    if not isinstance(rng, np.random.Generator):
        raise TypeError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")
    totals = rng.poisson(r * (n_steps * dt * 1e-3))
    which = np.repeat(np.arange(r.size, dtype=np.int64), totals)
    steps = rng.integers(0, n_steps, size=which.size)
    return steps, which


def _draw_poisson(rates, n_steps: int, dt: float, rng: np.random.Generator):
    """Validated (rates, n_steps, step of each spike, input of each spike) of one window."""
    r = check_rates(rates)
    n_steps = check.integer("n_steps", n_steps, lo=1)
    dt = check.real("dt", dt, 0.0, lo_open=True, unit="ms")
    mean = float(r.max()) * n_steps * dt * 1e-3 if r.size else 0.0
    if mean > 1e7:
        raise ValueError(f"rates × n_steps × dt must ask for at most 1e7 spikes per input, got "
                         f"{mean:.3g} (max rate {float(r.max()):g} Hz, n_steps {n_steps}, dt "
                         f"{dt:g} ms)")
    return (r, n_steps) + _draw(r, n_steps, dt, rng)


def checked_poisson_events(r: np.ndarray, n_steps: int, dt: float,
                           rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """:func:`poisson_events` for rates already passed through :func:`check_rates` and a
    valid ``n_steps`` (the network's control step: it checks its rates once, not twice)."""
    return _sorted_events(r.size, *_draw(r, n_steps, dt, rng))


def _sorted_events(n_inputs: int, steps: np.ndarray, which: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    key = steps * n_inputs + which
    key.sort()
    return key // n_inputs, key % n_inputs


def poisson_counts(rates, n_steps: int, dt: float, rng: np.random.Generator) -> np.ndarray:
    """Poisson spike counts per grid step for one window.

    Args:
        rates: (n_inputs,) firing rates, Hz, ≥ 0.
        n_steps: steps in the window (≥ 1).
        dt: resolution, ms.
        rng: the random generator (the only source of randomness).

    Returns:
        (n_steps, n_inputs) int64 counts.

    Raises:
        ValueError: negative or non-finite rates, wrong shape.
    """
    r, n_steps, steps, which = _draw_poisson(rates, n_steps, dt, rng)
    flat = np.bincount(steps * r.size + which, minlength=n_steps * r.size)
    return flat.reshape(n_steps, r.size).astype(np.int64)


def poisson_events(rates, n_steps: int, dt: float, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """The trains of :func:`poisson_counts` as events, without the dense count array.

    Draws the same random numbers in the same order as :func:`poisson_counts`, so the same
    generator state gives the same trains.

    Args:
        rates: (n_inputs,) firing rates, Hz, ≥ 0.
        n_steps: steps in the window (≥ 1).
        dt: resolution, ms.
        rng: the random generator.

    Returns:
        ``(steps, inputs)``: int64 arrays, one entry per spike (a count of m in one step = m
        equal entries), sorted by step and, within a step, by input.
    """
    r, n_steps, steps, which = _draw_poisson(rates, n_steps, dt, rng)
    return _sorted_events(r.size, steps, which)


def spike_times_to_counts(times, n_steps: int, dt: float, t_start: float = 0.0) -> np.ndarray:
    """Counts per grid step of spike times that fall in (t_start, t_start + n_steps·dt].

    Args:
        times: a sequence (one per input) of spike-time arrays, ms; each time must lie on the
            grid (a multiple of ``dt``). A spike at t belongs to the step that ends at t.
        n_steps: steps in the window.
        dt: resolution, ms.
        t_start: start of the window, ms.

    Returns:
        (n_steps, n_inputs) int64 counts.

    Raises:
        ValueError: a spike time that is not finite or off the grid; a bad ``n_steps``,
            ``dt`` or ``t_start``.
        TypeError: ``times`` is not a sequence of arrays of numbers.
    """
    n_steps = check.integer("n_steps", n_steps, lo=1)
    dt = check.real("dt", dt, 0.0, lo_open=True, unit="ms")
    t_start = check.real("t_start", t_start, unit="ms")
    if isinstance(times, str | bytes) or not hasattr(times, "__len__"):
        raise TypeError(f"times must be a sequence of spike-time arrays (one per input), got "
                        f"{times!r} ({type(times).__name__})")
    out = np.zeros((n_steps, len(times)), dtype=np.int64)
    for i, t in enumerate(times):      # one call per input train, not per spike
        t = check.array(f"times[{i}]", t)
        k = np.round((t - t_start) / dt).astype(np.int64)
        if t.size and np.max(np.abs((t - t_start) / dt - k)) > 1e-6:
            raise ValueError(f"spike times of input {i} must lie on the {dt:g} ms grid")
        k = k[(k >= 1) & (k <= n_steps)] - 1
        np.add.at(out[:, i], k, 1)
    return out


def counts_to_times(counts, dt: float, t_start: float = 0.0) -> list[np.ndarray]:
    """Spike times (ms, repeated for multiplicity) of each column of a count array.

    Args:
        counts: spike counts per step and input, non-negative integers, shape (n_steps, n_inputs).
        dt: step, ms (> 0); the spikes of step k (from 0) are at (k + 1)·dt + t_start.
        t_start: time before the first step, ms.

    Returns:
        One array of spike times (ms) per input.

    Raises:
        TypeError: ``counts`` is not an integer array, or ``dt``/``t_start`` is not a number.
        ValueError: ``counts`` is not 2-D or has negative entries, ``dt`` ≤ 0 or not finite.
    """
    check.real("dt", dt, 0.0, lo_open=True, unit="ms")           # checked; used as given
    check.real("t_start", t_start, unit="ms")
    c = np.asarray(counts)
    if c.dtype.kind not in "biu":
        raise TypeError(f"counts must be an array of integer spike counts, got dtype {c.dtype}")
    if c.ndim != 2:
        raise ValueError(f"counts must have shape (n_steps, n_inputs), got shape {c.shape}")
    if c.size and c.min() < 0:
        raise ValueError(f"counts must be ≥ 0, got minimum {c.min()!r}")
    return [np.repeat((np.nonzero(c[:, i])[0] + 1) * dt + t_start, c[np.nonzero(c[:, i])[0], i])
            for i in range(c.shape[1])]
