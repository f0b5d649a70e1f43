"""Sensor encoders: image → Poisson rates, proximity → IF spikes, DVS events → rates.

Thesis §5.3 (Figs. 5.4–5.6) and §6.3–6.5, SPEC §3.3. Rates in Hz, times in ms (the SNN's
units), distances in m, images as arrays (H, W) or (H, W, C), row 0 at the top.

- :func:`image_to_rates`: crop, block-average to the input grid, one colour channel,
  normalise to [0, 1], × max rate (300 Hz). The rates drive Poisson/parrot inputs
  (:func:`snakelab.snn.poisson_counts`).
- :class:`ProximityEncoder`: Algorithm 1 (x = 1 − d/d_max, invalid readings → d_max) and the
  integrate-and-fire neuron du/dt = (a·x + b)/ms, threshold 1, reset to 0, integrated on the
  SNN grid. With a = 0.2, b = 0.025 and a 50 ms window from u = 0 it fires exactly 1 spike at
  x = 0 (period 40 ms) and 11 at x = 1 (period ⌈1/0.0225⌉ = 45 steps = 4.5 ms).
- :func:`dvs_events`: events where |Δ log intensity| between consecutive frames exceeds a
  threshold; polarity (+1 brighter, −1 darker) is kept.
- :class:`DVSEncoder`: sums |events| of the last 10 frames, crops (128×128 → 128×80 by
  dropping the bottom 48 rows for wall following), sum-pools to 8×5 and maps counts to rates
  r = min(count / count_max, 1) × max rate. ``count_max`` (events per block and window that
  give the maximum rate) is not stated in the thesis; the default, 10 % of the block's pixels
  per frame, is this package's choice.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np

from snakelab import _validate as check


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
    blocks = img.reshape(rows, h // rows, cols, w // cols)
    return blocks.mean(axis=(1, 3)) if how == "mean" else blocks.sum(axis=(1, 3))


def _crop_tuple(name: str, crop) -> tuple[int, int, int, int]:
    if len(crop) != 4:
        raise ValueError(f"{name} must be (top, bottom, left, right), got {crop!r}")
    return tuple(check.integer(f"{name}[{i}]", c, lo=0) for i, c in enumerate(crop))


@dataclass(frozen=True)
class ImageRateParams:
    """Image → rate encoder (§6.3: 64×64 camera, 24 px cropped top and bottom, 64 inputs).

    Attributes:
        crop: pixels removed (top, bottom, left, right).
        grid: (rows, cols) of the input layer; (4, 16) = 64 inputs, (2, 8) = 16.
        channel: colour channel used for a (H, W, C) image (0 = red, the target's colour).
        max_rate: rate of a fully bright block, Hz (Table A.3: 300).
        full_scale: pixel value that maps to 1 (255 for uint8 images, 1 for floats in [0, 1]);
            ``None`` divides by the brightest block instead (relative normalisation).
    """

    crop: tuple[int, int, int, int] = (24, 24, 0, 0)
    grid: tuple[int, int] = (4, 16)
    channel: int = 0
    max_rate: float = 300.0
    full_scale: float | None = 255.0

    def __post_init__(self) -> None:
        _crop_tuple("crop", self.crop)
        if len(self.grid) != 2:
            raise ValueError(f"grid must be (rows, cols), got {self.grid!r}")
        check.integer("grid rows", self.grid[0], lo=1)
        check.integer("grid cols", self.grid[1], lo=1)
        check.integer("channel", self.channel, lo=0)
        check.real("max_rate", self.max_rate, 0.0, unit="Hz")
        if self.full_scale is not None:
            check.real("full_scale", self.full_scale, 0.0, lo_open=True)


def image_to_rates(image, params: ImageRateParams = ImageRateParams()) -> np.ndarray:
    """Rates (Hz) of the input neurons for one image, row-major over the grid.

    Raises:
        ValueError: not a 2-D/3-D image, NaN or negative pixels, a channel that does not
            exist, or a crop/grid that does not fit.
    """
    img = np.asarray(image)
    if img.ndim not in (2, 3):
        raise ValueError(f"image must have shape (H, W) or (H, W, C), got {img.shape}")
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
@dataclass(frozen=True)
class ProximityParams:
    """Proximity → IF encoder (Algorithm 1, Fig. 5.5, Table A.4).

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
        check.real("d_max", self.d_max, 0.0, lo_open=True, unit="m")
        check.real("window_ms", self.window_ms, 0.0, lo_open=True, unit="ms")
        check.real("dt", self.dt, 0.0, self.window_ms, lo_open=True, unit="ms")


def proximity_input(distances, d_max: float = 1.0) -> np.ndarray:
    """Algorithm 1: x = 1 − d/d_max in [0, 1]; invalid readings (NaN, inf, ≤ 0, > d_max) → x = 0."""
    d = np.asarray(distances, dtype=float)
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

    def __init__(self, n_sensors: int, params: ProximityParams = ProximityParams()) -> None:
        self.n_sensors = check.integer("n_sensors", n_sensors, lo=1)
        self.params = params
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
        k = np.arange(1, self.n_steps + 1)[:, None]
        fire = (k >= first) & ((k - first) % period == 0)
        n = fire.sum(axis=0)
        last = first + (n - 1) * period
        self.u = np.where(n > 0, (self.n_steps - last) * inc, self.u + self.n_steps * inc)
        return fire.astype(np.int64)

    @staticmethod
    def spike_count(x, params: ProximityParams = ProximityParams()) -> np.ndarray:
        """Spikes in one window from u = 0 for inputs x in [0, 1] (closed form on the grid)."""
        xv = check.array("x", x)
        if np.any((xv < 0) | (xv > 1)):
            raise ValueError("x must lie in [0, 1]")
        n_steps = int(round(params.window_ms / params.dt))
        period = np.ceil(1.0 / ((params.a * xv + params.b) * params.dt) - 1e-9)
        return (n_steps // period).astype(np.int64)


# ------------------------------------------------------------------------------ DVS
def dvs_events(prev_frame, frame, threshold: float = 0.15, eps: float = 1e-3) -> np.ndarray:
    """DVS events between two grey frames: +1 where log(I + eps) rose by more than the
    threshold, −1 where it fell by more, 0 elsewhere (int8, same shape as the frames)."""
    a = check.array("prev_frame", prev_frame)
    b = check.array("frame", frame, a.shape)
    if np.any(a < 0) or np.any(b < 0):
        raise ValueError("frames must not contain negative intensities")
    check.real("threshold", threshold, 0.0, lo_open=True)
    check.real("eps", eps, 0.0, lo_open=True)
    dl = np.log(b + eps) - np.log(a + eps)
    return (np.sign(dl) * (np.abs(dl) > threshold)).astype(np.int8)


@dataclass(frozen=True)
class DVSParams:
    """DVS encoder (§6.5, Fig. 6.21): 128×128 events → crop bottom 48 → 8×5 blocks.

    Attributes:
        n_frames: frames summed per encoding (10).
        crop: pixels removed (top, bottom, left, right).
        grid: (rows, cols) of the input layer (5 rows × 8 columns = 40 inputs).
        max_rate: Hz.
        count_max: events per block and window mapped to max_rate; ``None`` = 10 % of the
            block's pixels per frame (see the module docstring).
    """

    n_frames: int = 10
    crop: tuple[int, int, int, int] = (0, 48, 0, 0)
    grid: tuple[int, int] = (5, 8)
    max_rate: float = 300.0
    count_max: float | None = None

    def __post_init__(self) -> None:
        check.integer("n_frames", self.n_frames, lo=1)
        _crop_tuple("crop", self.crop)
        check.integer("grid rows", self.grid[0], lo=1)
        check.integer("grid cols", self.grid[1], lo=1)
        check.real("max_rate", self.max_rate, 0.0, unit="Hz")
        if self.count_max is not None:
            check.real("count_max", self.count_max, 0.0, lo_open=True)


class DVSEncoder:
    """Accumulates DVS event frames and turns the last ``n_frames`` into input rates."""

    def __init__(self, params: DVSParams = DVSParams()) -> None:
        self.params = params
        self._frames: deque[np.ndarray] = deque(maxlen=params.n_frames)

    def add(self, events) -> None:
        """Append one event frame (as returned by :func:`dvs_events`)."""
        e = check.array("events", events, (None, None))
        if self._frames and e.shape != self._frames[0].shape:
            raise ValueError(f"event frames must all have shape {self._frames[0].shape}, got {e.shape}")
        self._frames.append(np.abs(e))

    def counts(self) -> np.ndarray:
        """(rows, cols) event counts per block over the stored frames."""
        if not self._frames:
            raise ValueError("no event frame added yet")
        total = np.sum(self._frames, axis=0)
        return _pool(_crop(total, self.params.crop, "events"), self.params.grid, "sum")

    def rates(self) -> np.ndarray:
        """Input rates, Hz, row-major over the grid."""
        c = self.counts()
        p = self.params
        if p.count_max is None:
            h, w = self._frames[0].shape
            t, b, l, r = p.crop
            block = (h - t - b) * (w - l - r) / (p.grid[0] * p.grid[1])
            cmax = 0.1 * block * p.n_frames
        else:
            cmax = p.count_max
        return np.clip(c / cmax, 0.0, 1.0).ravel() * p.max_rate
