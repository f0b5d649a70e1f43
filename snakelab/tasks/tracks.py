"""Target tracks: where the red ball goes, as a function of time (thesis eq. 6.1, Fig. 6.4).

A track is any callable ``t -> (x, y)`` (m, vectorised over ``t`` in s: a scalar gives (2,), an
array (T,) gives (T, 2)); a task accepts one as it is, or a polyline through :func:`as_track`.
The built-in ones:

- :class:`SinePath`: eq. (6.1) after a straight run-in; :func:`training_sine` is the training
  track of thesis §6.3, :func:`double_sine` the first test track (twice the frequency);
- :class:`PolylinePath`: a polyline at constant speed; :func:`zigzag_path` (triangle wave) and
  :func:`ladder_path` (square wave) are the other two test tracks of Fig. 6.4.

Each preset starts with a short straight part, so the robot can find the target before it turns.
Mind the units of that run-in: ``straight`` is a duration in s for the sines (the sine of eq. 6.1
is a function of time) and a length in m for the polylines (a polyline is a shape).
Every built-in track has ``mirrored()``, the same track bending the other way first: the thesis
alternates the side at every reset so that training is balanced (§6.3).

The speed is a parameter: the thesis writes x = t + x₀ (one length unit per second); here the
default forward speed is 0.3 m/s, the speed of the thesis author's public model, which the
planar snake can keep up with.

Units: m, s, rad.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Callable

import numpy as np

from snakelab import _validate as check

__all__ = ["EVALUATION_KINDS", "PolylinePath", "ProfiledPath", "SinePath", "Track", "as_track",
           "double_sine", "evaluation_tracks", "ladder_path", "pace_probes", "random_curve",
           "training_sine", "zigzag_path"]

#: A track: a callable t (s) -> (x, y) (m), vectorised over t.
Track = Callable[[object], np.ndarray]


def _side(side) -> int:
    """``side`` as +1 or −1 (an int, not a bool or a float)."""
    if isinstance(side, bool) or not isinstance(side, int | np.integer) or side not in (1, -1):
        raise ValueError(f"side must be +1 or -1 (an integer), got {side!r}")
    return int(side)


def _origin(origin) -> tuple[float, float]:
    """``origin`` as a finite (x₀, y₀) pair, m."""
    o = check.array("origin", origin, shape=(2,))
    return float(o[0]), float(o[1])


def _rotate(x: np.ndarray, y: np.ndarray, heading: float, origin) -> np.ndarray:
    c, s = math.cos(heading), math.sin(heading)
    return np.stack([origin[0] + c * x - s * y, origin[1] + s * x + c * y], axis=-1)


@dataclass(frozen=True)
class SinePath:
    """Sinusoidal target path of thesis eq. (6.1), after a straight run-in.

    In path coordinates (x along ``heading``, y to its left), with ``t' = t − t_straight``::

        x = speed·t,                                  y = 0                     (t < t_straight)
        x = speed·t,                                  y = side·A·sin(π t'/τ)    (t ≥ t_straight)

    then rotated by ``heading`` and moved to ``origin``. The thesis writes x = t + x₀ (one length
    unit per second); here ``speed`` is the forward speed in m/s (default 0.3 m/s, the speed of
    the thesis author's public model), so the snake can keep up. The speed along the curve is
    higher on the slopes: at most speed·sqrt(1 + (π A / (speed τ))²).

    Attributes:
        speed: m/s, forward speed (along ``heading``).
        amplitude: A_target, m, lateral amplitude.
        half_period: τ_target, s: the sine changes sign every τ seconds.
        straight: s, duration of the straight run-in.
        side: s = ±1, which way the first bend goes (+1 = left); the thesis alternates it.
        origin: (x₀, y₀), m, start point.
        heading: rad, direction of travel.
    """

    speed: float = 0.3
    amplitude: float = 1.5
    half_period: float = 15.0
    straight: float = 5.0
    side: int = 1
    origin: tuple[float, float] = (0.0, 0.0)
    heading: float = 0.0

    def __post_init__(self) -> None:
        check.real("speed", self.speed, 0.0, 100.0, lo_open=True, unit="m/s")
        check.real("amplitude", self.amplitude, 0.0, 1e3, unit="m")
        check.real("half_period", self.half_period, 0.0, 1e6, lo_open=True, unit="s")
        check.real("straight", self.straight, 0.0, 1e6, unit="s")
        # stored as a plain int and a tuple of floats: a list origin made the frozen path
        # unhashable, a numpy side stayed numpy (found by a probe)
        object.__setattr__(self, "side", _side(self.side))
        object.__setattr__(self, "origin", _origin(self.origin))
        check.real("heading", self.heading, unit="rad")

    def __call__(self, t) -> np.ndarray:
        """Target position at time(s) ``t`` (s): (2,) for a scalar, (T, 2) for an array, m."""
        t = np.asarray(t, dtype=float)
        x = self.speed * t
        tp = np.maximum(t - self.straight, 0.0)
        y = self.side * self.amplitude * np.sin(math.pi * tp / self.half_period)
        return _rotate(x, y, self.heading, self.origin)

    def mirrored(self) -> "SinePath":
        """The same path bending the other way first (s → −s)."""
        return replace(self, side=-self.side)


def training_sine(speed: float = 0.3, amplitude: float = 1.5, half_period: float = 15.0,
                  side: int = 1, straight: float = 5.0, origin=(0.0, 0.0),
                  heading: float = 0.0) -> SinePath:
    """The training track of thesis §6.3 (eq. 6.1): see :class:`SinePath`."""
    return SinePath(speed, amplitude, half_period, straight, side, _origin(origin), heading)


def double_sine(speed: float = 0.3, amplitude: float = 1.5, half_period: float = 15.0,
                side: int = 1, straight: float = 5.0, origin=(0.0, 0.0),
                heading: float = 0.0) -> SinePath:
    """Test track 1 (Fig. 6.4): the training sine at double frequency (τ → τ/2)."""
    half_period = check.real("half_period", half_period, 0.0, 1e6, lo_open=True, unit="s")
    return SinePath(speed, amplitude, half_period / 2, straight, side, _origin(origin), heading)


class PolylinePath:
    """A target moving at constant ``speed`` along a polyline, waiting at its last vertex.

    Args:
        vertices: (P, 2) m, P ≥ 2 points (consecutive duplicates are not allowed).
        speed: m/s along the polyline.
        axis: rad, the direction of the line through the first vertex that :meth:`mirrored`
            mirrors about (the track's own heading); ``None``: along the first segment.

    Calling the path with time(s) ``t`` (s) gives (2,) or (T, 2) positions, m; for t < 0 the
    target sits at the first vertex.
    """

    def __init__(self, vertices, speed: float = 0.3, axis: float | None = None) -> None:
        v = check.array("vertices", vertices, shape=(None, 2))
        if len(v) < 2:
            raise ValueError(f"vertices must hold at least 2 points, got {len(v)}")
        seg = np.linalg.norm(np.diff(v, axis=0), axis=1)
        if np.any(seg <= 0):
            raise ValueError("vertices must not repeat consecutively (zero-length segment)")
        self.vertices = v
        self.speed = check.real("speed", speed, 0.0, 100.0, lo_open=True, unit="m/s")
        self.axis = None if axis is None else check.real("axis", axis, unit="rad")
        self.arc = np.concatenate([[0.0], np.cumsum(seg)])

    @property
    def length(self) -> float:
        """m, total length."""
        return float(self.arc[-1])

    @property
    def duration(self) -> float:
        """s, time to reach the last vertex."""
        return self.length / self.speed

    def __call__(self, t) -> np.ndarray:
        s = np.clip(np.asarray(t, dtype=float) * self.speed, 0.0, self.length)
        x = np.interp(s, self.arc, self.vertices[:, 0])
        y = np.interp(s, self.arc, self.vertices[:, 1])
        return np.stack([x, y], axis=-1)

    def mirrored(self) -> "PolylinePath":
        """Mirror image about the line through the first vertex along :attr:`axis` (default:
        along the first segment)."""
        v = self.vertices
        d = ((v[1] - v[0]) / np.linalg.norm(v[1] - v[0]) if self.axis is None
             else np.array([math.cos(self.axis), math.sin(self.axis)]))
        rel = v - v[0]
        along = rel @ d
        normal = np.array([-d[1], d[0]])
        across = rel @ normal
        return PolylinePath(v[0] + np.outer(along, d) - np.outer(across, normal), self.speed,
                            self.axis)

    def __repr__(self) -> str:
        return f"PolylinePath({len(self.vertices)} vertices, length={self.length:.3g} m, " \
               f"speed={self.speed:g} m/s)"


def _place(x, y, heading, origin) -> np.ndarray:
    heading = check.real("heading", heading, unit="rad")
    return _rotate(np.asarray(x, float), np.asarray(y, float), heading, _origin(origin))


def zigzag_path(speed: float = 0.3, amplitude: float = 1.5, wavelength: float = 9.0,
                n_waves: int = 4, straight: float = 1.5, side: int = 1, origin=(0.0, 0.0),
                heading: float = 0.0) -> PolylinePath:
    """Test track 3 (Fig. 6.4): a triangle wave of ``amplitude`` (m) and ``wavelength`` (m).

    Starts with ``straight`` metres along ``heading``; the peaks sit where the training sine of
    the same wavelength (speed·2τ) has them.
    """
    n = check.integer("n_waves", n_waves, lo=1, hi=1000)
    wl = check.real("wavelength", wavelength, 0.0, 1e4, lo_open=True, unit="m")
    a = check.real("amplitude", amplitude, 0.0, 1e3, lo_open=True, unit="m")
    st = check.real("straight", straight, 0.0, 1e4, unit="m")
    side = _side(side)
    k = np.arange(2 * n)
    xs = np.concatenate([[0.0, st], st + wl / 4 + k * wl / 2, [st + n * wl]])
    ys = np.concatenate([[0.0, 0.0], side * a * (-1.0) ** k, [0.0]])
    if st == 0.0:
        xs, ys = xs[1:], ys[1:]
    # mirrored about its heading: without a straight start the first segment runs diagonally
    # (its mirror image was the zigzag turned by 67°; found by a probe)
    return PolylinePath(_place(xs, ys, heading, origin), speed,
                        axis=check.real("heading", heading, unit="rad"))


def ladder_path(speed: float = 0.3, amplitude: float = 1.5, wavelength: float = 9.0,
                n_waves: int = 4, straight: float = 1.5, side: int = 1, origin=(0.0, 0.0),
                heading: float = 0.0) -> PolylinePath:
    """Test track 2 (Fig. 6.4): a square wave with sharp 90° corners (our reading of "ladder").

    After ``straight`` metres, the target steps sideways to ±``amplitude``, runs half a
    ``wavelength`` forward, steps across to the other side, and so on.
    """
    n = check.integer("n_waves", n_waves, lo=1, hi=1000)
    wl = check.real("wavelength", wavelength, 0.0, 1e4, lo_open=True, unit="m")
    a = check.real("amplitude", amplitude, 0.0, 1e3, lo_open=True, unit="m")
    st = check.real("straight", straight, 0.0, 1e4, lo_open=True, unit="m")
    side = _side(side)
    xs, ys = [0.0, st], [0.0, 0.0]
    x = st
    for k in range(2 * n):                      # 2n corner pairs: a handful of vertices
        y_new = side * a * (-1.0) ** k
        xs += [x, x + wl / 2]
        ys += [y_new, y_new]
        x += wl / 2
    xs += [x]
    ys += [0.0]
    return PolylinePath(_place(xs, ys, heading, origin), speed)


def as_track(track, speed: float = 0.3) -> Callable:
    """A track from a callable ``t -> (x, y)`` or from polyline vertices.

    Args:
        track: a callable of time (returned as it is, after checking that it gives a finite
            (x, y) at t = 0 and a (T, 2) array for T times), or (P, 2) vertices in m (P ≥ 2),
            which become a :class:`PolylinePath`.
        speed: m/s along a polyline (ignored for a callable).

    Returns:
        The track.

    Raises:
        TypeError: ``track`` is neither callable nor an array of points.
        ValueError: the callable returns the wrong shape or non-finite positions, or the
            vertices are not (P, 2) with P ≥ 2 distinct consecutive points.
    """
    if callable(track):
        try:
            p0 = np.asarray(track(0.0), dtype=float)
            # three times, not two: a function giving (2, T) passed with T = 2 (a probe)
            pt = np.asarray(track(np.array([0.0, 0.5, 1.0])), dtype=float)
        except Exception as exc:  # a user's function may fail in any way: say which call
            raise ValueError(f"track must accept a time in s (scalar or array); calling it "
                             f"failed: {exc!r}") from exc
        if p0.shape != (2,) or pt.shape != (3, 2):
            raise ValueError(f"track(t) must return (2,) for a scalar t and (T, 2) for T times, "
                             f"got shapes {p0.shape} and {pt.shape}")
        if not (np.all(np.isfinite(p0)) and np.all(np.isfinite(pt))):
            raise ValueError(f"track(t) must return finite positions, got {p0!r} at t = 0")
        return track
    if isinstance(track, str) or track is None or np.ndim(track) == 0:     # 5, True, None, "x"
        raise TypeError(f"track must be a callable t -> (x, y) or (P, 2) vertices, got {track!r}")
    try:
        return PolylinePath(track, speed)
    except (TypeError, ValueError) as exc:
        if "speed" in str(exc):
            raise
        raise type(exc)(f"track as vertices: {exc}") from exc


#: The most steps of ``dt`` on which :class:`ProfiledPath` integrates s(t) (10⁷: 80 MB a grid).
_MAX_GRID = 1e7


class ProfiledPath:
    """A target moving along a polyline with a speed that changes in time (stops included).

    The speed is piecewise linear through ``(times[k], speeds[k])`` and constant outside them;
    the target covers the arc length s(t) = ∫₀ᵗ v dt along the polyline and waits at its last
    vertex. A speed of 0 is a stop: a target that stands still from the start is
    ``ProfiledPath(vertices, [0.0], [0.0])``.

    Args:
        vertices: (P, 2) m, P ≥ 2 points (no consecutive duplicates).
        times: (K,) s, increasing, K ≥ 1; the last at most 10⁷·``dt`` (10⁵ s at 0.01 s).
        speeds: (K,) m/s, each in [0, :data:`~snakelab.tasks.tracking.MAX_TARGET_SPEED`].
        dt: s, the step on which s(t) is integrated by trapezoids: exact where every knot time
            lies on the grid (multiples of ``dt``); a knot between grid points is cut by the
            grid, off by less than |Δv|·dt/2 in s per knot (at most 1.5 mm at the default
            0.01 s and 0.3 m/s), and :attr:`duration` is rounded up to the grid.

    Calling the path with time(s) ``t`` (s) gives (2,) or (T, 2) positions, m.
    """

    def __init__(self, vertices, times, speeds, dt: float = 0.01) -> None:
        from snakelab.tasks.tracking import MAX_TARGET_SPEED

        self.polyline = PolylinePath(vertices, 1.0)
        tk = check.array("times", times, shape=(None,))
        vk = check.array("speeds", speeds, shape=(tk.size,))
        if tk.size < 1:
            raise ValueError("times must hold at least one time")
        if np.any(np.diff(tk) <= 0):
            raise ValueError(f"times must increase strictly, got {tk.tolist()}")
        if np.any(vk < 0) or np.any(vk > MAX_TARGET_SPEED):
            raise ValueError(f"speeds must lie in [0, {MAX_TARGET_SPEED:g}] m/s, got "
                             f"{vk.tolist()}")
        self.times, self.speeds = tk, vk
        self.dt = check.real("dt", dt, 0.0, 1.0, lo_open=True, unit="s")
        if tk[-1] / self.dt > _MAX_GRID:
            raise ValueError(f"times must end by {_MAX_GRID * self.dt:g} s ({_MAX_GRID:.0e} "
                             f"steps of dt = {self.dt:g} s, on which s(t) is integrated), got a "
                             f"last time of {tk[-1]:g} s")
        # s(t) on a grid up to the last knot (trapezoids: exact for a piecewise-linear speed)
        g = np.arange(0.0, float(tk[-1]) + self.dt, self.dt)
        v = np.interp(g, tk, vk)
        self._g = g
        self._s = np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * self.dt)])
        length = self.polyline.length
        if self._s[-1] >= length:
            self._duration = float(g[np.searchsorted(self._s, length)])
        elif vk[-1] > 0:
            self._duration = float(g[-1] + (length - self._s[-1]) / vk[-1])
        else:
            self._duration = None                        # stops for good before the end

    def _integrate(self, t: np.ndarray) -> np.ndarray:
        t = np.maximum(t, 0.0)
        t_last = float(self._g[-1])
        return (np.interp(np.minimum(t, t_last), self._g, self._s)
                + np.maximum(t - t_last, 0.0) * self.speeds[-1])

    @property
    def duration(self) -> float | None:
        """s, when the target reaches the last vertex (``None``: it stops for good before)."""
        return self._duration

    @property
    def vertices(self) -> np.ndarray:
        """(P, 2) vertices of the path, m."""
        return self.polyline.vertices

    def __call__(self, t) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        s = np.clip(self._integrate(t.reshape(-1)), 0.0, self.polyline.length)
        out = self.polyline(s)
        return out.reshape(t.shape + (2,))

    def mirrored(self) -> "ProfiledPath":
        """The mirror image about the first segment's line, with the same speed profile."""
        return ProfiledPath(self.polyline.mirrored().vertices, self.times, self.speeds, self.dt)

    def __repr__(self) -> str:
        return (f"ProfiledPath({len(self.vertices)} vertices, length="
                f"{self.polyline.length:.3g} m, speeds {self.speeds.min():g}–"
                f"{self.speeds.max():g} m/s)")


#: The kinds of track in :func:`evaluation_tracks`, in the order they repeat.
EVALUATION_KINDS = ("bends", "loop", "stops", "slow", "fast", "still at the start")


def random_curve(rng, length: float, min_radius: float = 2.5, loop_radius: float | None = None,
                 straight: float = 1.5, ds: float = 0.1) -> np.ndarray:
    """A smooth random curve from (0, 0) heading along +x: ``straight`` metres, then a
    curvature κ(s) that is a sum of three sines of random wavelength (8–25 m) and phase,
    scaled so that its radius never falls below ``min_radius``; with ``loop_radius`` a full
    circle of that radius is inserted in the middle (the track crosses itself).

    Args:
        rng: a :class:`numpy.random.Generator`.
        length: m of curve after the straight part, in [1, 10⁴].
        min_radius: m, in [0.5, 10³]; loop_radius: m, in [0.5, 10³] (or ``None``).
        straight: m, in [0, 10⁴]; ds: m, the spacing of the vertices, in [0.001, 1].

    Returns:
        (P, 2) vertices, m, ``ds`` apart.
    """
    rng = check.instance("rng", rng, np.random.Generator, "numpy.random.Generator")
    length = check.real("length", length, 1.0, 1e4, unit="m")
    r_min = check.real("min_radius", min_radius, 0.5, 1e3, unit="m")
    straight = check.real("straight", straight, 0.0, 1e4, unit="m")
    ds = check.real("ds", ds, 1e-3, 1.0, unit="m")
    if loop_radius is not None:
        check.real("loop_radius", loop_radius, 0.5, 1e3, unit="m")
    n = int(round(length / ds))
    s = np.arange(n) * ds
    wl = rng.uniform(8.0, 25.0, 3)
    ph = rng.uniform(0.0, 2.0 * math.pi, 3)
    amp = rng.uniform(0.5, 1.0, 3)
    kappa = (amp[:, None] * np.sin(2.0 * math.pi * s[None, :] / wl[:, None] + ph[:, None])).sum(0)
    kappa *= rng.uniform(0.5, 1.0) / (r_min * max(np.abs(kappa).max(), 1e-9))
    if loop_radius is not None:
        r = check.real("loop_radius", loop_radius, 0.5, 1e3, unit="m")
        m = int(round(2.0 * math.pi * r / ds))
        sign = 1.0 if rng.random() < 0.5 else -1.0
        mid = n // 2
        kappa = np.concatenate([kappa[:mid], np.full(m, sign / r), kappa[mid:]])
    heading = np.concatenate([[0.0], np.cumsum(kappa * ds)])
    st = np.arange(0.0, straight, ds)
    pts = [np.stack([st, np.zeros_like(st)], axis=1)]
    xy = np.array([straight, 0.0]) + np.concatenate(
        [[[0.0, 0.0]], np.cumsum(ds * np.stack([np.cos(heading[:-1]), np.sin(heading[:-1])], 1),
                                 axis=0)])
    pts.append(xy)
    return np.concatenate(pts)


def evaluation_tracks(seed: int = 0, n: int = 12,
                      duration: float = 60.0) -> dict[str, "ProfiledPath"]:
    """A set of ``n`` tracks built by rule from ``seed``, to evaluate a tracking controller on
    targets none of its choices were made on (R10).

    Track k is of kind ``EVALUATION_KINDS[k % 6]``; every one is a :func:`random_curve`
    (radius ≥ 2.5 m) starting along +x, and moves for at least about ``duration`` s: the
    curve is at least 4 m long and a loop's circle at least 15.7 m, so short or slow tracks
    move longer (measured over seeds 0–4 at the default 60 s: loops 60–96 s, slow ones
    60–91 s, the others 60 s; at 10 s: loops 68–142 s, slow 38–77 s, the others 12–42 s):

    - ``bends``: speed changing every 10–20 s, each level from U(0.1, 0.45) m/s;
    - ``loop``: a full circle of radius U(2.5, 4) m in the middle (the track crosses itself),
      at U(0.2, 0.4) m/s;
    - ``stops``: U(0.2, 0.4) m/s with one or two stops of U(20, 25) s;
    - ``slow``: U(0.05, 0.15) m/s;
    - ``fast``: U(0.4, 0.45) m/s;
    - ``still at the start``: stands still U(20, 25) s, then moves at U(0.15, 0.35) m/s.

    Args:
        seed: seed of everything random (the same seed gives the same tracks).
        n: number of tracks, ≥ 1.
        duration: s of motion per track (at least; stops come on top), in [10, 600].

    Returns:
        ``{name: track}``, names ``"k: kind"``.
    """
    rng = np.random.default_rng(check.integer("seed", seed, lo=0))
    n = check.integer("n", n, lo=1, hi=1000)
    duration = check.real("duration", duration, 10.0, 600.0, unit="s")
    out = {}
    for k in range(n):
        kind = EVALUATION_KINDS[k % len(EVALUATION_KINDS)]
        loop = None
        if kind == "bends":
            times, speeds, t = [], [], 0.0
            while t < duration:
                v = float(rng.uniform(0.1, 0.45))
                times += [t, t + 2.0]            # a 2 s ramp to each new level
                speeds += [speeds[-1] if speeds else v, v]
                t += float(rng.uniform(10.0, 20.0))
        elif kind == "loop":
            loop = float(rng.uniform(2.5, 4.0))
            v = float(rng.uniform(0.2, 0.4))
            times, speeds = [0.0], [v]
        elif kind == "stops":
            v = float(rng.uniform(0.2, 0.4))
            n_stops = int(rng.integers(1, 3))
            times, speeds, t = [0.0], [v], 0.0
            for j in range(n_stops):
                t += duration / (n_stops + 1)
                pause = float(rng.uniform(20.0, 25.0))
                times += [t, t + 1.0, t + 1.0 + pause, t + 2.0 + pause]
                speeds += [v, 0.0, 0.0, v]
                t += 2.0 + pause
        elif kind == "slow":
            times, speeds = [0.0], [float(rng.uniform(0.05, 0.15))]
        elif kind == "fast":
            times, speeds = [0.0], [float(rng.uniform(0.4, 0.45))]
        else:                                    # still at the start
            pause = float(rng.uniform(20.0, 25.0))
            v = float(rng.uniform(0.15, 0.35))
            times, speeds = [0.0, pause, pause + 1.0], [0.0, 0.0, v]
        path_len = _distance_covered(np.asarray(times), np.asarray(speeds), duration)
        loop_len = 0.0 if loop is None else 2.0 * math.pi * loop
        verts = random_curve(rng, max(path_len - 1.5 - loop_len, 4.0), loop_radius=loop)
        out[f"{k}: {kind}"] = ProfiledPath(verts, times, speeds)
    return out


def _circles(speed: float, radius: float = 2.5, run_in: float = 3.0,
             turns: int = 2) -> PolylinePath:
    """A straight ``run_in`` (m) along +x into ``turns`` full left circles of ``radius`` (m),
    as a polyline of 120 segments per circle."""
    a = np.linspace(0.0, 2.0 * math.pi * turns, 120 * turns + 1)
    circle = np.stack([run_in + radius * np.sin(a), radius - radius * np.cos(a)], axis=1)
    return PolylinePath(np.vstack([[0.0, 0.0], circle]), speed)


def pace_probes() -> dict[str, tuple[Callable, int | None]]:
    """The hand-made probes on which the speed stage's laws are chosen (issue 22,
    ``docs/conventions.md#tracking``), by name: ``(track, steps)`` (``steps`` ``None``: the
    track's own, :func:`~snakelab.tasks.tracking.track_steps`). None of them is a test track
    of Fig. 6.4 or one of :func:`evaluation_tracks`.

    - the training sine (side +1) at 0.15 m/s (2,400 steps), 0.3 and 0.45 m/s;
    - the polyline (0, 0) → (6, 0) → (6, 8) → (12, 8) m (a 90° turn left, then right) at
      0.45 m/s, and at 0.3 m/s with a 25 s stop 5 m along it (1 m before the first corner);
    - a 3 m run-in into two full left circles of radius 2.5 m at 0.3 and 0.45 m/s;
    - a target standing still for 60 s (1,200 steps).
    """
    corner = np.array([[0.0, 0.0], [6.0, 0.0], [6.0, 8.0], [12.0, 8.0]])
    t_stop = 5.0 / 0.3
    stop = ProfiledPath(corner, [0.0, t_stop, t_stop + 0.01, t_stop + 25.0, t_stop + 25.01],
                        [0.3, 0.3, 0.0, 0.0, 0.3])
    return {"sine 0.15 m/s": (training_sine(speed=0.15), 2400),
            "sine 0.3 m/s": (training_sine(), None),
            "sine 0.45 m/s": (training_sine(speed=0.45), None),
            "corners 0.45 m/s": (PolylinePath(corner, 0.45), None),
            "corners, a stop": (stop, None),
            "circles 0.3 m/s": (_circles(0.3), None),
            "circles 0.45 m/s": (_circles(0.45), None),
            "still": (ProfiledPath([[0.0, 0.0], [1.0, 0.0]], [0.0], [0.0]), 1200)}


def _distance_covered(times: np.ndarray, speeds: np.ndarray, moving: float) -> float:
    """m covered in the first ``moving`` s of motion (stops not counted) of a piecewise-linear
    speed profile (constant after the last knot)."""
    g = np.arange(0.0, float(times[-1]) + 2.0 * moving, 0.05)
    v = np.interp(g, times, speeds)
    t_moving = np.cumsum((v > 0) * 0.05)
    s = np.cumsum(v * 0.05)
    k = min(int(np.searchsorted(t_moving, moving)), len(s) - 1)
    return float(s[k])
