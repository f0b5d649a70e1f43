"""Encoders as stages of a controller stack: an observation entry in, input rates (or inputs)
out (thesis §6.3.2, §6.4.2, §6.5.2).

Each adapter reads one entry of a task's observation and hands it to an encoder of
:mod:`snakelab.coding.encoders`; a :class:`~snakelab.tasks.stack.Pathway` calls its
``encode(observation)`` once per control step.

- :class:`MaskEncoder`: the camera's red-target mask → 4×16 Poisson rates (Fig. 6.5);
- :class:`ProximityInput`: proximity readings → Algorithm 1's x = 1 − d/d_max;
- :class:`EventRateEncoder`: DVS event frames → 8×5 rates of the last 10 frames (§6.5.2).

Units: rates in Hz, distances in m.
"""

from __future__ import annotations

import numpy as np

from snakelab import _validate as check
from snakelab.coding.encoders import (MAX_RANGE, DVSEncoder, DVSEncoderParams, ImageRateParams,
                                      image_to_rates, proximity_input)

__all__ = ["EventRateEncoder", "MaskEncoder", "ProximityInput"]


def _key(key) -> str:
    """``key`` checked as the name of an observation entry."""
    if not isinstance(key, str):
        raise TypeError(f"key must be the name of an observation entry (a str), got {key!r}")
    return key


def _entry(observation, key: str):
    """The observation's entry ``key``; a ValueError that names the entries it has when it
    has none of that name."""
    try:
        return observation[key]
    except (KeyError, IndexError, TypeError):
        have = ", ".join(map(repr, observation)) if hasattr(observation, "keys") else "none"
        raise ValueError(f"observation has no entry {key!r} (the encoder's key); its entries: "
                         f"{have}") from None


class MaskEncoder:
    """Camera mask → input rates (thesis §6.3.2, Fig. 6.5): crop, block-average, × max rate.

    Args:
        crop: pixels cut (top, bottom, left, right); Table A.3: 24 top and bottom.
        grid: (rows, cols) of the input layer; Table A.3: 4×16 = 64 inputs (2×8 = 16 in §6.3.4).
        max_rate: Hz of a block full of target pixels (300).
        key: the observation entry holding the mask.
    """

    def __init__(self, crop=(24, 24, 0, 0), grid=(4, 16), max_rate: float = 300.0,
                 key: str = "mask") -> None:
        self.params = ImageRateParams(crop=tuple(crop), grid=tuple(grid), max_rate=max_rate,
                                      full_scale=1.0)
        self.key = _key(key)

    @property
    def n_inputs(self) -> int:
        """Number of input rates, rows × columns of the grid."""
        return self.params.grid[0] * self.params.grid[1]

    def encode(self, observation) -> np.ndarray:
        """The input rates, Hz, of the observation's mask."""
        return image_to_rates(np.asarray(_entry(observation, self.key), dtype=float), self.params)


class ProximityInput:
    """Algorithm 1: x = 1 − d/d_max of each proximity reading (0 when nothing is in range), for
    integrate-and-fire input neurons (the avoidance task's coward network).

    Args:
        d_max: m, the sensor range (> 0).
        key: the observation entry holding the distances.
    """

    def __init__(self, d_max: float = 1.0, key: str = "proximity") -> None:
        self.d_max = check.real("d_max", d_max, 0.0, MAX_RANGE, lo_open=True, unit="m")
        self.key = _key(key)

    def encode(self, observation) -> np.ndarray:
        """Algorithm 1's x of the observation's proximity readings, in [0, 1]."""
        return proximity_input(_entry(observation, self.key), self.d_max)


class EventRateEncoder:
    """DVS event frames → input rates (§6.5.2): each control step adds the observation's event
    frame to a :class:`snakelab.coding.DVSEncoder` (the sum of the last 10 frames, the bottom
    48 rows cropped, sum-pooled to 5 rows × 8 columns) and returns its rates.

    Args:
        params: :class:`snakelab.coding.DVSEncoderParams` (Table A.5 by default).
        key: the observation entry holding the event frame.
    """

    def __init__(self, params=None, key: str = "events") -> None:
        if params is not None and not isinstance(params, DVSEncoderParams):
            raise TypeError(f"params must be DVSEncoderParams, got {type(params).__name__}")
        self.key = _key(key)
        self.encoder = DVSEncoder(params if params is not None else DVSEncoderParams())

    @property
    def params(self):
        """The DVS encoder's parameters (:class:`~snakelab.coding.DVSEncoderParams`)."""
        return self.encoder.params

    @property
    def n_inputs(self) -> int:
        """Number of input rates, rows × columns of the grid."""
        return self.params.grid[0] * self.params.grid[1]

    def reset(self, rng=None) -> None:
        """A new episode: no event frames condensed yet."""
        self.encoder.reset()

    def encode(self, observation) -> np.ndarray:
        """Add this step's event frame and return the input rates, Hz."""
        self.encoder.add(_entry(observation, self.key))
        return self.encoder.rates()
