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

__all__ = ["PolylinePath", "SinePath", "Track", "as_track", "double_sine", "ladder_path",
           "training_sine", "zigzag_path"]

#: A track: a callable t (s) -> (x, y) (m), vectorised over t.
Track = Callable[[object], np.ndarray]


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
        if self.side not in (1, -1):
            raise ValueError(f"side must be +1 or -1, got {self.side!r}")
        check.array("origin", self.origin, shape=(2,))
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
    return SinePath(speed, amplitude, half_period, straight, side, tuple(origin), heading)


def double_sine(speed: float = 0.3, amplitude: float = 1.5, half_period: float = 15.0,
                side: int = 1, straight: float = 5.0, origin=(0.0, 0.0),
                heading: float = 0.0) -> SinePath:
    """Test track 1 (Fig. 6.4): the training sine at double frequency (τ → τ/2)."""
    return SinePath(speed, amplitude, half_period / 2, straight, side, tuple(origin), heading)


class PolylinePath:
    """A target moving at constant ``speed`` along a polyline, waiting at its last vertex.

    Args:
        vertices: (P, 2) m, P ≥ 2 points (consecutive duplicates are not allowed).
        speed: m/s along the polyline.

    Calling the path with time(s) ``t`` (s) gives (2,) or (T, 2) positions, m; for t < 0 the
    target sits at the first vertex.
    """

    def __init__(self, vertices, speed: float = 0.3) -> None:
        v = check.array("vertices", vertices, shape=(None, 2))
        if len(v) < 2:
            raise ValueError(f"vertices must hold at least 2 points, got {len(v)}")
        seg = np.linalg.norm(np.diff(v, axis=0), axis=1)
        if np.any(seg <= 0):
            raise ValueError("vertices must not repeat consecutively (zero-length segment)")
        self.vertices = v
        self.speed = check.real("speed", speed, 0.0, 100.0, lo_open=True, unit="m/s")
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
        """Mirror image about the line through the first vertex along the first segment."""
        v = self.vertices
        d = (v[1] - v[0]) / np.linalg.norm(v[1] - v[0])
        rel = v - v[0]
        along = rel @ d
        normal = np.array([-d[1], d[0]])
        across = rel @ normal
        return PolylinePath(v[0] + np.outer(along, d) - np.outer(across, normal), self.speed)

    def __repr__(self) -> str:
        return f"PolylinePath({len(self.vertices)} vertices, length={self.length:.3g} m, " \
               f"speed={self.speed:g} m/s)"


def _place(x, y, heading, origin) -> np.ndarray:
    return _rotate(np.asarray(x, float), np.asarray(y, float), heading, origin)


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
    k = np.arange(2 * n)
    xs = np.concatenate([[0.0, st], st + wl / 4 + k * wl / 2, [st + n * wl]])
    ys = np.concatenate([[0.0, 0.0], side * a * (-1.0) ** k, [0.0]])
    if st == 0.0:
        xs, ys = xs[1:], ys[1:]
    return PolylinePath(_place(xs, ys, heading, origin), speed)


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
            pt = np.asarray(track(np.array([0.0, 1.0])), dtype=float)
        except Exception as exc:  # a user's function may fail in any way: say which call
            raise ValueError(f"track must accept a time in s (scalar or array); calling it "
                             f"failed: {exc!r}") from exc
        if p0.shape != (2,) or pt.shape != (2, 2):
            raise ValueError(f"track(t) must return (2,) for a scalar t and (T, 2) for T times, "
                             f"got shapes {p0.shape} and {pt.shape}")
        if not (np.all(np.isfinite(p0)) and np.all(np.isfinite(pt))):
            raise ValueError(f"track(t) must return finite positions, got {p0!r} at t = 0")
        return track
    if isinstance(track, str) or track is None:
        raise TypeError(f"track must be a callable t -> (x, y) or (P, 2) vertices, got {track!r}")
    try:
        return PolylinePath(track, speed)
    except (TypeError, ValueError) as exc:
        if "speed" in str(exc):
            raise
        raise type(exc)(f"track as vertices: {exc}") from exc
