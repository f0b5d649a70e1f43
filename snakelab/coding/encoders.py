"""Sensor encoders: image → Poisson rates, proximity → IF spikes, DVS event frames → rates.

Thesis §5.3 (Figs. 5.4–5.6) and §6.3–6.5. Rates in Hz, times in ms (the SNN's units), distances
in m, images as arrays (H, W) or (H, W, C), row 0 at the top. The sensors that produce the frames
and readings live in :mod:`snakelab.sim2d` (camera, proximity sensors, DVS); everything here
turns them into spikes or rates.

- :func:`image_to_rates`: crop, block-average to the input grid, one colour channel,
  normalise to [0, 1], × max rate (300 Hz, Table A.3). The rates drive Poisson/parrot inputs
  (:func:`snakelab.snn.poisson_counts`).
- :class:`ProximityEncoder`: Algorithm 1 (x = 1 − d/d_max, invalid readings → d_max) and the
  integrate-and-fire neuron du/dt = (a·x + b)/ms of §5.3.2 (Fig. 5.5), threshold 1, reset to 0,
  integrated on the SNN grid. With a = 0.2, b = 0.025 and a 50 ms window from u = 0 it fires
  exactly 1 spike at x = 0 (period 40 ms) and 11 at x = 1 (period ⌈1/0.0225⌉ = 45 steps =
  4.5 ms).
- :class:`EventAccumulator`: the sum of the last N DVS event frames (§5.3.3: "we accumulate ten
  consecutive DVS frames and count every event regardless of the polarity"); the events
  themselves come from the sensor, :func:`snakelab.sim2d.dvs_events` / :class:`snakelab.sim2d.DVS`.
- :class:`DVSEncoder`: accumulates |events| of the last 10 frames, crops (128×128 → 128×80 by
  dropping the bottom 48 rows for wall following, §6.5.2, Table A.5), sum-pools to 8×5 and maps
  counts to rates. The thesis states no scale for the counts (§6.5.4: "the pixel values of the
  4×4 images are used to excite Poisson neurons to fire with the respective rate"), so
  ``normalise`` names three readings: ``"fixed"``, r = min(count / count_max, 1) × max rate
  with ``count_max`` (default 10 % of the block's pixels per frame, this package's choice);
  ``"full"``, count / (block pixels × frames), §6.3.2's normalisation carried over (every pixel
  of a block firing in every frame gives the maximum rate); ``"window"``, count / the busiest
  block's count, the condensed image normalised by its own largest value as an image is.

``ProximityParams`` and ``DVSParams`` were renamed ``ProximityEncoderParams`` and
``DVSEncoderParams`` in 0.2.0 (the sensors' parameters are ``ProximitySensorParams`` and
``DVSSensorParams`` in :mod:`snakelab.sim2d`); the old names are gone, and so is ``dvs_events``
here (it is the sensor's, :func:`snakelab.sim2d.dvs_events`).
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np

from snakelab import _validate as check
from snakelab._jit import ENGINE
from snakelab._jit import jit as _jit

__all__ = ["DVSEncoder", "DVSEncoderParams", "DVS_NORMALISATIONS", "EventAccumulator", "ImageRateParams",
           "ProximityEncoder", "ProximityEncoderParams", "image_to_rates", "proximity_input"]

#: Hz, the highest ``max_rate`` of an encoder: the spiking networks' input limit
#: (:data:`snakelab.snn.inputs.MAX_RATE`, 100 kHz; the thesis's encoders give 300 Hz).
MAX_RATE = 1e5


#: the proximity encoder writes its spike trains in a compiled loop (:func:`_if_spikes`, when
#: numba is installed); ``False``: the numpy code (tests compare the two).
FAST = ENGINE == "numba"


@_jit
def _if_spikes(first, period, fire, count):  # pragma: no cover - compiled
    """fire[k − 1, i] = 1 for k = first_i, first_i + period_i, … ≤ n_steps (else 0) and
    count_i = the number of those: the integrate-and-fire trains of
    :meth:`ProximityEncoder.encode` (``first`` ≥ 1, ``period`` ≥ 1, integers: exact)."""
    n_steps, n = fire.shape
    for k in range(n_steps):
        for i in range(n):
            fire[k, i] = 0
    for i in range(n):
        c = 0
        for k in range(first[i], n_steps + 1, period[i]):
            fire[k - 1, i] = 1
            c += 1
        count[i] = c


@_jit
def _block_sums(img, rows, cols, out):  # pragma: no cover - compiled
    """out[i, j] = the sum of block (i, j) of an integer image split into rows × cols equal
    blocks, in int64 (numpy's ``sum`` of a smaller integer type accumulates in int64; integer
    sums are exact in any order)."""
    bh, bw = img.shape[0] // rows, img.shape[1] // cols
    for i in range(rows):
        for j in range(cols):
            acc = 0
            for v in range(i * bh, (i + 1) * bh):
                for u in range(j * bw, (j + 1) * bw):
                    acc += img[v, u]
            out[i, j] = acc


def _crop(img: np.ndarray, crop: tuple[int, int, int, int], name: str) -> np.ndarray:
    top, bottom, left, right = crop
    h, w = img.shape[:2]
    if top + bottom >= h or left + right >= w:
        raise ValueError(f"{name}: crop {crop} leaves nothing of a {h}×{w} image")
    return img[top:h - bottom, left:w - right]


def _pool(img: np.ndarray, grid: tuple[int, int], how: str) -> np.ndarray:
    rows, cols = grid
    h, w = img.shape
    if h % rows or w % cols:
        raise ValueError(f"a {h}×{w} (cropped) image cannot be split into a {rows}×{cols} grid of equal blocks")
    if (how == "sum" and FAST and img.dtype in (np.int8, np.int16, np.int32, np.int64)
            and img.ndim == 2):
        out = np.empty((rows, cols), dtype=np.int64)     # the event counts: one compiled pass
        _block_sums(img, rows, cols, out)
        return out
    blocks = img.reshape(rows, h // rows, cols, w // cols)
    return blocks.mean(axis=(1, 3)) if how == "mean" else blocks.sum(axis=(1, 3))


def _crop_tuple(name: str, crop) -> tuple[int, int, int, int]:
    if isinstance(crop, (str, bytes)) or not hasattr(crop, "__len__") or len(crop) != 4:
        raise ValueError(f"{name} must be (top, bottom, left, right), got {crop!r}")
    return tuple(check.integer(f"{name}[{i}]", c, lo=0) for i, c in enumerate(crop))


def _grid_tuple(name: str, grid) -> tuple[int, int]:
    if isinstance(grid, (str, bytes)) or not hasattr(grid, "__len__") or len(grid) != 2:
        raise ValueError(f"{name} must be (rows, cols), got {grid!r}")
    return (check.integer(f"{name} rows", grid[0], lo=1),
            check.integer(f"{name} cols", grid[1], lo=1))


@dataclass(frozen=True)
class ImageRateParams:
    """Image → rate encoder (§6.3: 64×64 camera, 24 px cropped top and bottom, 64 inputs).

    Attributes:
        crop: pixels removed (top, bottom, left, right).
        grid: (rows, cols) of the input layer; (4, 16) = 64 inputs, (2, 8) = 16.
        channel: colour channel used for a (H, W, C) image: 0 = red (the target's colour),
            1 = green, 2 = blue, 3 = alpha.
        max_rate: rate of a fully bright block, Hz (Table A.3: 300), at most :data:`MAX_RATE`.
        full_scale: pixel value that maps to 1 (255 for uint8 images, 1 for floats in [0, 1]);
            ``None`` divides by the brightest block instead (relative normalisation).
    """

    crop: tuple[int, int, int, int] = (24, 24, 0, 0)
    grid: tuple[int, int] = (4, 16)
    channel: int = 0
    max_rate: float = 300.0
    full_scale: float | None = 255.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "crop", _crop_tuple("crop", self.crop))
        object.__setattr__(self, "grid", _grid_tuple("grid", self.grid))
        check.integer("channel", self.channel, lo=0, hi=3)           # R, G, B, A
        check.real("max_rate", self.max_rate, 0.0, MAX_RATE, unit="Hz")
        if self.full_scale is not None:
            check.real("full_scale", self.full_scale, 0.0, lo_open=True)


def image_to_rates(image, params: ImageRateParams = ImageRateParams()) -> np.ndarray:
    """Rates (Hz) of the input neurons for one image, row-major over the grid.

    Raises:
        ValueError: not a 2-D/3-D image, NaN or negative pixels, a channel that does not
            exist, or a crop/grid that does not fit.
        TypeError: ``params`` is not an :class:`ImageRateParams`.
    """
    check.instance("params", params, ImageRateParams)
    img = np.asarray(image)
    if img.ndim not in (2, 3):
        raise ValueError(f"image must have shape (H, W) or (H, W, C), got {img.shape}")
    if img.dtype == np.float64 and img.size and img.min() >= 0.0 and img.max() < np.inf:
        pass                        # finite and ≥ 0 (a NaN fails min() ≥ 0): two cheap passes
    else:
        img = check.array("image", img)
        if np.any(img < 0):
            raise ValueError("image must not contain negative pixel values")
    if img.ndim == 3:
        if params.channel >= img.shape[2]:
            raise ValueError(f"channel {params.channel} does not exist in an image with {img.shape[2]} channels")
        img = img[:, :, params.channel]
    pooled = _pool(_crop(img, params.crop, "image"), params.grid, "mean")
    if params.full_scale is None:
        top = pooled.max()
        x = pooled / top if top > 0 else pooled
    else:
        x = pooled / params.full_scale
    return np.clip(x, 0.0, 1.0).ravel() * params.max_rate


# ------------------------------------------------------------------------ proximity
#: the smallest bias drive per SNN step, b·dt, of :class:`ProximityEncoderParams`: a bias
#: neuron fires at least once in 10¹² steps (b = 1e-20 1/ms overflowed the spike period)
MIN_BIAS_STEP = 1e-12

#: m, the longest sensor range ``d_max`` the proximity encoders take (the sensors'
#: ``ProximitySensorParams.max_range`` has the same bound)
MAX_RANGE = 1e3


@dataclass(frozen=True)
class ProximityEncoderParams:
    """Proximity → IF encoder (Algorithm 1, Fig. 5.5, Table A.4).

    (Called ``ProximityParams`` before 0.2.0; the sensors' parameters are
    :class:`snakelab.sim2d.ProximitySensorParams`.)

    Attributes:
        a: gain of the input, 1/ms per unit x.
        b: bias current, 1/ms (fires even when nothing is near).
        d_max: sensor range, m (readings beyond it, NaN, inf or ≤ 0 count as d_max).
        window_ms: encoding window = control step, ms.
        dt: SNN resolution, ms.
    """

    a: float = 0.2
    b: float = 0.025
    d_max: float = 1.0
    window_ms: float = 50.0
    dt: float = 0.1

    def __post_init__(self) -> None:
        check.real("a", self.a, 0.0, unit="1/ms")
        check.real("b", self.b, 0.0, lo_open=True, unit="1/ms")
        check.real("d_max", self.d_max, 0.0, MAX_RANGE, lo_open=True, unit="m")
        w = check.real("window_ms", self.window_ms, 0.0, lo_open=True, unit="ms")
        dt = check.real("dt", self.dt, 0.0, w, lo_open=True, unit="ms")
        # dt is the SNN grid step: the window must hold a whole number of them, or the encoder
        # would silently run a window of round(window_ms/dt)·dt ms instead of window_ms
        steps = w / dt
        if abs(steps - round(steps)) > 1e-6 * max(1.0, steps):
            raise ValueError(f"dt must divide window_ms ({w:g} ms) into a whole number of SNN "
                             f"steps, got dt={self.dt!r} ms ({steps:.4g} steps)")
        # the slowest drive is the bias alone: its spike period, 1/(b·dt) steps, is an int64
        if self.b * dt < MIN_BIAS_STEP:
            raise ValueError(f"b·dt must be ≥ {MIN_BIAS_STEP:g} (a bias neuron that fires at least "
                             f"once in 10¹² SNN steps), got b={self.b!r} 1/ms with dt={self.dt!r} ms")


def proximity_input(distances, d_max: float = 1.0) -> np.ndarray:
    """Algorithm 1: x = 1 − d/d_max in [0, 1]; invalid readings (NaN, inf, ≤ 0, > d_max) → x = 0.

    Raises:
        TypeError: ``distances`` is not an array of numbers, ``d_max`` not a number.
        ValueError: ``d_max`` is not a finite range > 0 m.
    """
    check.real("d_max", d_max, 0.0, MAX_RANGE, lo_open=True, unit="m")   # checked; used as given
    try:
        d = np.asarray(distances, dtype=float)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"distances must be an array of numbers (m; NaN or inf for no reading), "
                        f"got {distances!r}") from exc
    valid = np.isfinite(d) & (d > 0) & (d <= d_max)
    d = np.where(valid, d, d_max)
    return 1.0 - d / d_max


class ProximityEncoder:
    """Integrate-and-fire encoding of proximity readings, one neuron per sensor.

    The membrane u (dimensionless) starts at 0 and is carried from window to window
    (``reset()`` sets it to 0). With drive r = a·x + b (1/ms), held over the window, u grows by
    r·dt per grid step; the neuron fires at the end of the step in which u reaches 1 (1e-9
    tolerance for rounding) and restarts from 0, i.e. every ⌈1/(r·dt)⌉ steps.
    """

    def __init__(self, n_sensors: int, params: ProximityEncoderParams = ProximityEncoderParams()) -> None:
        self.n_sensors = check.integer("n_sensors", n_sensors, lo=1)
        self.params = check.instance("params", params, ProximityEncoderParams)
        self.n_steps = int(round(params.window_ms / params.dt))
        self.u = np.zeros(n_sensors)

    def reset(self) -> None:
        """Membranes back to 0."""
        self.u[:] = 0.0

    def encode(self, distances) -> np.ndarray:
        """(n_steps, n_sensors) spike counts for one window of readings ``distances`` (m).

        Raises:
            ValueError: wrong number of readings.
        """
        d = np.asarray(distances, dtype=float)
        if d.shape != (self.n_sensors,):
            raise ValueError(f"distances must have shape ({self.n_sensors},), got {d.shape}")
        p = self.params
        inc = (p.a * proximity_input(d, p.d_max) + p.b) * p.dt        # u per step
        first = np.maximum(np.ceil((1.0 - self.u) / inc - 1e-9), 1).astype(np.int64)
        period = np.ceil(1.0 / inc - 1e-9).astype(np.int64)
        if FAST and period.min() >= 1 and first.min() >= 1:
            fire = np.empty((self.n_steps, self.n_sensors), dtype=np.int64)
            n = np.empty(self.n_sensors, dtype=np.int64)
            _if_spikes(first, period, fire, n)
        else:
            k = np.arange(1, self.n_steps + 1)[:, None]
            fire = ((k >= first) & ((k - first) % period == 0)).astype(np.int64)
            n = fire.sum(axis=0)
        last = first + (n - 1) * period
        self.u = np.where(n > 0, (self.n_steps - last) * inc, self.u + self.n_steps * inc)
        return fire

    def encode_counts(self, readings) -> np.ndarray:
        """Spike counts of consecutive windows, one row of readings per window.

        Args:
            readings: (T, n_sensors) m, e.g. one row per 50 ms control step.

        Returns:
            (T, n_sensors) int64 spikes per window; the membranes carry over from window to
            window (as repeated :meth:`encode` calls do).
        """
        d = np.asarray(readings, dtype=float)
        if d.ndim != 2 or d.shape[1] != self.n_sensors:
            raise ValueError(f"readings must have shape (T, {self.n_sensors}), got {d.shape}")
        return np.array([self.encode(row).sum(axis=0) for row in d], dtype=np.int64).reshape(
            len(d), self.n_sensors)

    @staticmethod
    def spike_count(x, params: ProximityEncoderParams = ProximityEncoderParams()) -> np.ndarray:
        """Spikes in one window from u = 0 for inputs x in [0, 1] (closed form on the grid)."""
        check.instance("params", params, ProximityEncoderParams)
        xv = check.array("x", x)
        if np.any((xv < 0) | (xv > 1)):
            raise ValueError("x must lie in [0, 1]")
        n_steps = int(round(params.window_ms / params.dt))
        period = np.ceil(1.0 / ((params.a * xv + params.b) * params.dt) - 1e-9)
        return (n_steps // period).astype(np.int64)


# ------------------------------------------------------------------------------ DVS
def _event_frame(name: str, events) -> np.ndarray:
    """``events`` as a checked (H, W) frame of whole event counts (the int64 sum takes them
    exactly: a fraction would be cut off, a NaN or a count beyond ±10⁶ would not be a count)."""
    ev = check.array(name, events, (None, None))
    if ev.size and not (np.abs(ev).max() <= 1e6 and np.array_equal(ev, np.trunc(ev))):
        bad = ev[(np.abs(ev) > 1e6) | (ev != np.trunc(ev))]
        raise ValueError(f"{name} must hold whole numbers of events within ±1e6, got "
                         f"{float(bad.flat[0])!r}")
    return ev


class EventAccumulator:
    """Sum of the event counts of the last ``n_frames`` event frames (thesis §5.3.3, Fig. 5.6).

    Polarity is ignored (|events| are summed) unless ``signed``; the thesis's DVS encoder sums
    10 frames regardless of polarity. The running sum is updated in O(H·W) per frame.
    """

    def __init__(self, n_frames: int = 10, signed: bool = False) -> None:
        self.n_frames = check.integer("n_frames", n_frames, lo=1, hi=100000)
        if not isinstance(signed, (bool, np.bool_)):
            raise TypeError(f"signed must be a bool, got {signed!r}")
        self.signed = bool(signed)
        self._buf: deque = deque()
        self._sum: np.ndarray | None = None

    def reset(self) -> None:
        """Forget every frame."""
        self._buf.clear()
        self._sum = None

    def push(self, events) -> np.ndarray:
        """Add one event frame (H, W) of whole event counts; returns the current sum (H, W)
        int64 (exact for any ``n_frames``: 10⁵ frames of ±10⁶ stay far below its limit).

        Raises:
            ValueError: not a 2-D array of finite whole numbers within ±10⁶, or a frame whose
                shape differs from the first one's.
            TypeError: not numbers.
        """
        ev = events
        if not (isinstance(ev, np.ndarray) and ev.ndim == 2 and ev.dtype in _EXACT_INTS):
            ev = _event_frame("events", events)
        self._push(ev)
        return self._sum.copy()

    def _push(self, events) -> None:
        ev = np.asarray(events).astype(np.int64)
        if not self.signed:
            np.abs(ev, out=ev)
        if self._sum is None:
            self._sum = np.zeros(ev.shape, np.int64)
        elif ev.shape != self._sum.shape:
            raise ValueError(f"event frame shape {ev.shape} differs from {self._sum.shape}")
        self._buf.append(ev)
        self._sum += ev
        if len(self._buf) > self.n_frames:
            self._sum -= self._buf.popleft()

    @property
    def n_stored(self) -> int:
        """How many frames the sum holds now (≤ ``n_frames``)."""
        return len(self._buf)

    @property
    def total(self) -> np.ndarray | None:
        """The current sum (H, W) int64, ``None`` before the first frame."""
        return None if self._sum is None else self._sum.copy()


#: The readings of the DVS encoder's scale (:attr:`DVSEncoderParams.normalise`).
DVS_NORMALISATIONS = ("fixed", "full", "window")


@dataclass(frozen=True)
class DVSEncoderParams:
    """DVS encoder (§6.5.2, Fig. 6.21, Table A.5): 128×128 events → crop bottom 48 → 8×5 blocks.

    (Called ``DVSParams`` before 0.2.0; the sensor's parameters are
    :class:`snakelab.sim2d.DVSSensorParams`.)

    Attributes:
        n_frames: frames summed per encoding (10).
        crop: pixels removed (top, bottom, left, right).
        grid: (rows, cols) of the input layer (5 rows × 8 columns = 40 inputs).
        max_rate: Hz, at most :data:`MAX_RATE`.
        count_max: events per block and window mapped to max_rate with ``normalise="fixed"``;
            ``None`` = 10 % of the block's pixels per frame (see the module docstring).
        normalise: how counts become rates (:data:`DVS_NORMALISATIONS`): ``"fixed"``
            (count / count_max, clipped at 1), ``"full"`` (count / (block pixels × n_frames))
            or ``"window"`` (count / the busiest block's count in the window; no events, no
            rates).
    """

    n_frames: int = 10
    crop: tuple[int, int, int, int] = (0, 48, 0, 0)
    grid: tuple[int, int] = (5, 8)
    max_rate: float = 300.0
    count_max: float | None = None
    normalise: str = "fixed"

    def __post_init__(self) -> None:
        if self.normalise not in DVS_NORMALISATIONS:
            raise ValueError(f"normalise must be one of {DVS_NORMALISATIONS}, got "
                             f"{self.normalise!r}")
        if self.count_max is not None and self.normalise != "fixed":
            raise ValueError(f"count_max is the scale of normalise='fixed'; with "
                             f"normalise={self.normalise!r} it must be None, got "
                             f"{self.count_max!r}")
        check.integer("n_frames", self.n_frames, lo=1, hi=100000)     # EventAccumulator's limit
        object.__setattr__(self, "crop", _crop_tuple("crop", self.crop))
        object.__setattr__(self, "grid", _grid_tuple("grid", self.grid))
        check.real("max_rate", self.max_rate, 0.0, MAX_RATE, unit="Hz")
        if self.count_max is not None:
            check.real("count_max", self.count_max, 0.0, lo_open=True)


#: Event-frame dtypes whose values float64 holds exactly and int32 holds whole.
_EXACT_INTS = frozenset(np.dtype(t) for t in (np.bool_, np.int8, np.int16, np.int32, np.uint8,
                                               np.uint16))


class DVSEncoder:
    """Accumulates DVS event frames (:class:`EventAccumulator`, polarity ignored) and turns the
    last ``n_frames`` into input rates."""

    def __init__(self, params: DVSEncoderParams = DVSEncoderParams()) -> None:
        self.params = check.instance("params", params, DVSEncoderParams)
        self._acc = EventAccumulator(params.n_frames)

    def reset(self) -> None:
        """Forget every frame."""
        self._acc.reset()

    def add(self, events) -> None:
        """Append one event frame (H, W) (as returned by :meth:`snakelab.sim2d.DVS.step`).

        Raises:
            ValueError: not a 2-D array of finite whole numbers within ±10⁶ (events are counted,
                a fraction would be cut off), or a shape that differs from the first frame's.
        """
        ev = events
        if not (isinstance(ev, np.ndarray) and ev.ndim == 2 and ev.dtype in _EXACT_INTS):
            ev = _event_frame("events", events)
        # small integers (the DVS's int8 frames) are finite and convert to float and back
        # exactly: the check is skipped, the sum is the same
        self._acc._push(ev)

    def counts(self) -> np.ndarray:
        """(rows, cols) event counts per block over the stored frames.

        Raises:
            ValueError: no frame added yet.
        """
        total = self._acc._sum                        # read only: no copy
        if total is None:
            raise ValueError("no event frame added yet")
        return _pool(_crop(total, self.params.crop, "events"), self.params.grid, "sum")

    def rates(self) -> np.ndarray:
        """Input rates, Hz, row-major over the grid."""
        c = self.counts()
        p = self.params
        if p.normalise == "window":
            top = c.max()
            if top <= 0:
                return np.zeros(c.size)
            return (c / top).ravel() * p.max_rate
        if p.count_max is None:
            h, w = self._acc._sum.shape
            t, b, l, r = p.crop
            block = (h - t - b) * (w - l - r) / (p.grid[0] * p.grid[1])
            # "fixed": 10 % of the block's pixels per frame, in 0.2's order of operations
            cmax = block * p.n_frames if p.normalise == "full" else 0.1 * block * p.n_frames
        else:
            cmax = p.count_max
        return np.clip(c / cmax, 0.0, 1.0).ravel() * p.max_rate
