"""The event camera (DVS) on the head of the planar snake (thesis §5.3.3, Fig. 5.6; §6.5).

A dynamic vision sensor reports, per pixel, when the logarithm of the intensity has changed by
more than a contrast threshold ϑ since the last report. Simulated on frames, as in the thesis
(§5.3.3: events "acquired by comparing the intensity of illumination of the pixels in
consecutive image frames"), an event frame between two frames is

    Δ = log(I_now + ε) − log(I_before + ε),    e = +1 (ON) where Δ > ϑ, −1 (OFF) where Δ < −ϑ,
    0 elsewhere,

with I the luminance (ITU-R BT.601) of an RGB frame, or the frame itself when it is grey, and a
small ε that keeps black pixels finite, in the frames' precision (float32 for the camera's
frames). :func:`dvs_events` computes it for two frames;
:class:`DVS` renders a 128×128 frame (Table A.5) with the head camera
(:class:`~snakelab.sim2d.camera.Camera`) at each step and returns the events against the previous
frame. Both use the same rule (:func:`log_intensity`, ``_polarity``), so they agree exactly.
With numba, :meth:`DVS.step` takes the luminance straight from the camera's compiled kernels
(no RGB image, no checks of a frame that is valid by construction) and applies the event rule
in one compiled loop (:mod:`snakelab.sim2d._render`); the logarithm stays numpy's, and the
events are bit-identical to the numpy path's.

The sensor produces event frames only; condensing the last ten of them into one input image
(§6.5) is encoding: :class:`snakelab.coding.EventAccumulator`, :class:`snakelab.coding.DVSEncoder`.

Units: m, rad; frames (H, W) or (H, W, 3) with intensities ≥ 0 (floats in [0, 1] from the
camera); event frames int8 (H, W), row 0 at the top.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from snakelab import _validate as check
from snakelab.sim2d import _render as _kernels
from snakelab.sim2d.camera import Camera, CameraParams, luminance
from snakelab.sim2d.world import World

__all__ = ["DVS", "DVSSensorParams", "dvs_events", "log_intensity"]


def log_intensity(frame, eps: float = 1e-3) -> np.ndarray:
    """log(I + eps) of a frame: I is the luminance of an (H, W, 3) RGB frame, else the frame.

    Args:
        frame: (H, W) intensities or (H, W, 3) RGB, ≥ 0.
        eps: offset inside the logarithm (> 0).

    Returns:
        (H, W), float32 for a float32 frame (the camera's), else float64.

    Raises:
        TypeError: ``frame`` is not an array of numbers, ``eps`` not a number.
        ValueError: ``eps`` ≤ 0 or not finite, NaN, inf or negative intensities.
    """
    check.real("eps", eps, 0.0, lo_open=True)                   # checked; used as given
    f = np.asarray(frame)
    if f.dtype.kind not in "biuf":
        raise TypeError(f"frame must be an array of intensities, got {frame!r} (dtype {f.dtype})")
    if f.size and not (np.all(np.isfinite(f)) and f.min() >= 0):
        raise ValueError(f"frame must hold finite intensities ≥ 0, got values in "
                         f"[{np.nanmin(f)!r}, {np.nanmax(f)!r}]")
    if not np.issubdtype(f.dtype, np.floating):
        f = f.astype(float)
    if f.ndim == 3:
        f = luminance(f)
    return np.log(f + eps)


def _polarity(delta: np.ndarray, threshold: float) -> np.ndarray:
    """The event rule: +1 where Δ > threshold, −1 where Δ < −threshold, else 0 (int8)."""
    return (delta > threshold).astype(np.int8) - (delta < -threshold).astype(np.int8)


def dvs_events(previous, current, threshold: float = 0.15, eps: float = 1e-3) -> np.ndarray:
    """Events between two frames: +1 / −1 where log(I + eps) rose / fell by more than
    ``threshold``, else 0.

    Args:
        previous, current: (H, W) intensities or (H, W, 3) RGB frames of the same shape, ≥ 0.
        threshold: contrast threshold ϑ on |Δ log I| (> 0).
        eps: offset inside the logarithm (> 0).

    Returns:
        int8 (H, W).

    Raises:
        ValueError: frames empty, of different shapes, not 2-D or RGB, negative or not finite;
            threshold or eps ≤ 0.
    """
    previous, current = np.asarray(previous), np.asarray(current)
    a = check.array("previous", previous)
    b = check.array("current", current, a.shape)
    if a.size == 0:
        raise ValueError("frames must not be empty")
    if a.ndim not in (2, 3) or (a.ndim == 3 and a.shape[2] != 3):
        raise ValueError(f"frames must have shape (H, W) or (H, W, 3), got {a.shape}")
    if np.any(a < 0) or np.any(b < 0):
        raise ValueError("frames must not contain negative intensities")
    threshold = check.real("threshold", threshold, 0.0, lo_open=True)
    eps = check.real("eps", eps, 0.0, lo_open=True)
    # computed in the frames' own precision, as the sensor does (float32 camera frames)
    return _polarity(log_intensity(current, eps) - log_intensity(previous, eps), threshold)


@dataclass(frozen=True)
class DVSSensorParams:
    """The event camera (thesis Table A.5: 128×128 px; log-intensity contrast threshold).

    (Called ``DVSParams`` before 0.2.0; the encoder's parameters are
    :class:`snakelab.coding.DVSEncoderParams`.)

    Attributes:
        width, height: px.
        threshold: contrast threshold ϑ on |Δ log I| (not given in the thesis; 0.15 is this
            package's choice).
        eps: offset inside the logarithm (dark pixels).
        camera: the underlying camera (its size is replaced by width × height).
    """

    width: int = 128
    height: int = 128
    threshold: float = 0.15
    eps: float = 1e-3
    camera: CameraParams = field(default_factory=CameraParams)

    def __post_init__(self) -> None:
        check.integer("width", self.width, lo=1, hi=8192)
        check.integer("height", self.height, lo=1, hi=8192)
        check.real("threshold", self.threshold, 0.0, 100.0, lo_open=True)
        check.real("eps", self.eps, 0.0, 1.0, lo_open=True)
        if not isinstance(self.camera, CameraParams):
            raise TypeError(f"camera must be a CameraParams, got {type(self.camera).__name__}")


class DVS:
    """Dynamic vision sensor: :meth:`step` renders a frame and returns its events (int8 (H, W),
    +1 ON, −1 OFF) against the previous frame; the first frame gives no events."""

    def __init__(self, params: DVSSensorParams | None = None) -> None:
        self.params = p = params or DVSSensorParams()
        if not isinstance(p, DVSSensorParams):
            raise TypeError(f"params must be a DVSSensorParams, got {type(p).__name__}")
        self.camera = Camera(replace(p.camera, width=p.width, height=p.height))
        self._prev_log: np.ndarray | None = None

    def reset(self) -> None:
        """Forget the previous frame (the next step gives no events)."""
        self._prev_log = None

    def step(self, world: World, pose) -> np.ndarray:
        """Render the world from head pose (x, y, yaw) and return the events of the new frame."""
        check.instance("world", world, World)
        if _kernels.FAST and world.target_state() is None:
            # the compiled renderer gives the luminance with the frame (no ball to draw over it)
            cam = self.camera
            frame = cam._render_compiled(world.geometry(), cam.optical_centre(pose), lum=True)
            if frame is not None:
                img, cam.last_depth, lum = frame
                logi = lum + self.params.eps            # as log_intensity: its frames are valid
                return self._events(np.log(logi, out=logi))
        return self.events_from_image(self.camera.render(world, pose))

    def events_from_image(self, img) -> np.ndarray:
        """Events of a new frame ((H, W, 3) RGB or (H, W) grey) against the previous one."""
        return self._events(log_intensity(img, self.params.eps))

    def _events(self, logi: np.ndarray) -> np.ndarray:
        prev, self._prev_log = self._prev_log, logi
        if prev is None:
            return np.zeros(logi.shape, np.int8)
        if _kernels.FAST and prev.shape == logi.shape and prev.dtype == logi.dtype:
            # the threshold in the precision numpy compares in (float32 frames: float32)
            thr = np.result_type(logi, self.params.threshold).type(self.params.threshold)
            events = np.empty(logi.shape, np.int8)
            _kernels.polarity(logi, prev, thr, events)
            return events
        return _polarity(logi - prev, self.params.threshold)

    @staticmethod
    def event_list(events) -> np.ndarray:
        """(E, 3) int array of (row, column, polarity) for an event frame."""
        ev = np.asarray(events)
        r, c = np.nonzero(ev)
        return np.column_stack([r, c, ev[r, c]]).astype(int)
