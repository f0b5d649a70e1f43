"""The reference lap along the centre line (snakelab.tasks.wall_following.reference) and the readings of
Table 6.1's track length."""

import math

import numpy as np
import pytest

from snakelab.tasks.wall_following.reference import LENGTH_READINGS, centre_line_lap, length_readings


def test_length_readings_of_a_wiggling_chain():
    # three modules moving along x at 1 m per step, the head wiggling ±0.5 m with period 10
    t = np.arange(200.0)
    head = np.column_stack([t, 0.5 * np.sin(2 * math.pi * t / 10)])
    mid = np.column_stack([t - 1.0, np.zeros_like(t)])
    tail = np.column_stack([t - 2.0, -0.5 * np.sin(2 * math.pi * t / 10)])
    pos = np.stack([head, mid, tail], axis=1)
    r = length_readings(pos, 10)
    assert set(r) == set(LENGTH_READINGS)
    assert r["middle"] == pytest.approx(199.0)
    assert r["com"] == pytest.approx(199.0)               # the wiggles cancel
    assert r["head"] > 203.0                              # the raw head path counts the wiggle
    assert r["head_period"] == pytest.approx(199.0, rel=0.01)
    with pytest.raises(ValueError):
        length_readings(np.zeros((5, 3)), 10)


def test_centre_line_lap_keeps_to_the_centre_line():
    lap = centre_line_lap(2.0, 1, max_steps=300)          # 15 s: the first segment's half
    assert lap.positions.shape == (300, 9, 2) and lap.events is None
    assert lap.termination is None and not lap.finished   # cut by max_steps
    assert lap.error < 0.3
    back = centre_line_lap(2.0, -1, max_steps=100, render=True)
    assert back.events.shape == (100, 128, 128)
    with pytest.raises(ValueError, match="lookahead"):
        centre_line_lap(lookahead=0.0)
    with pytest.raises(TypeError, match="render"):
        centre_line_lap(render=1)
