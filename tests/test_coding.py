"""Tests of snakelab.coding: encoders' shapes, ranges, Algorithm 1, DVS, decoder."""

from __future__ import annotations

import math

import numpy as np
import pytest

from snakelab.coding import (DecoderParams, DVSEncoder, DVSEncoderParams, EventAccumulator,
                             ImageRateParams, ProximityEncoder, ProximityEncoderParams,
                             SteeringDecoder, bias_to_radius, image_to_rates, proximity_input)
from snakelab.sim2d import dvs_events


def test_image_to_rates_shape_range_and_position():
    img = np.zeros((64, 64, 3), dtype=np.uint8)
    img[30:34, 48:52, 0] = 255                     # a red blob right of centre, mid-height
    r = image_to_rates(img)
    assert r.shape == (64,) and r.min() >= 0 and r.max() <= 300.0
    grid = r.reshape(4, 16)
    row, col = np.unravel_index(np.argmax(grid), grid.shape)
    assert col == 12 and row in (1, 2)              # 16 columns of 4 px: px 48–51 → column 12
    assert grid[row, col] == pytest.approx(300.0 * 0.5)   # half of the 4×4 block is red
    r16 = image_to_rates(img, ImageRateParams(grid=(2, 8), full_scale=None))
    assert r16.shape == (16,) and r16.max() == pytest.approx(300.0)
    assert image_to_rates(np.zeros((64, 64))).sum() == 0.0


def test_image_to_rates_bad_input():
    with pytest.raises(ValueError, match="finite"):
        image_to_rates(np.full((64, 64), np.nan))
    with pytest.raises(ValueError, match="shape"):
        image_to_rates(np.zeros(64))
    with pytest.raises(ValueError, match="grid"):
        image_to_rates(np.zeros((64, 64)), ImageRateParams(grid=(3, 16)))
    with pytest.raises(ValueError, match="channel"):
        image_to_rates(np.zeros((64, 64, 1)), ImageRateParams(channel=2))
    with pytest.raises(ValueError, match="negative"):
        image_to_rates(-np.ones((64, 64)))
    with pytest.raises(ValueError, match="max_rate"):
        ImageRateParams(max_rate=-1.0)


def test_algorithm1_preprocessing():
    x = proximity_input([0.0, 0.25, 1.0, 1.5, np.nan, np.inf, -0.1], d_max=1.0)
    assert np.allclose(x, [0.0, 0.75, 0.0, 0.0, 0.0, 0.0, 0.0])


def test_proximity_encoder_one_to_eleven_spikes():
    enc = ProximityEncoder(2)
    counts = enc.encode([1.0, 1e-6])               # x = 0 and x ≈ 1
    assert counts.shape == (500, 2)
    assert counts[:, 0].sum() == 1 and counts[:, 1].sum() == 11
    assert np.nonzero(counts[:, 0])[0][0] == 399   # u reaches 1 after 40 ms
    xs = np.linspace(0.0, 1.0, 41)
    n = ProximityEncoder.spike_count(xs)
    assert n[0] == 1 and n[-1] == 11 and np.all(np.diff(n) >= 0)
    # grid simulation and closed form agree from rest
    for x in xs[::5]:
        e = ProximityEncoder(1)
        d = max(1.0 - x, 1e-9)                     # a reading of exactly 0 is invalid (→ d_max)
        assert e.encode([d]).sum() == ProximityEncoder.spike_count(np.array([1.0 - d]))[0]


def test_proximity_encoder_carries_membrane():
    e = ProximityEncoder(1)
    total = sum(e.encode([1.0]).sum() for _ in range(4))     # 200 ms at 0.025/ms: 5 spikes
    assert total == 5
    e.reset()
    assert e.u[0] == 0.0
    with pytest.raises(ValueError, match="shape"):
        e.encode([0.5, 0.5])
    with pytest.raises(ValueError, match="b"):
        ProximityEncoderParams(b=0.0)


def test_dvs_events_and_encoder():
    rng = np.random.default_rng(0)
    a = rng.uniform(0.2, 0.8, (128, 128))
    b = a.copy()
    b[2:12, 0:16] *= 2.0                            # brighter patch → +1 events
    b[100:110, 100:116] *= 0.5                     # darker, but inside the cropped bottom 48
    ev = dvs_events(a, b)
    assert ev.dtype == np.int8 and set(np.unique(ev)) <= {-1, 0, 1}
    assert np.all(ev[2:12, 0:16] == 1) and np.all(ev[100:110, 100:116] == -1)
    assert ev.sum() == 160 - 160
    enc = DVSEncoder()
    for _ in range(12):                             # only the last 10 frames count
        enc.add(ev)
    c = enc.counts()
    assert c.shape == (5, 8)
    assert c[0, 0] == 10 * 160 and c.sum() == 10 * 160   # bottom patch cropped away
    r = enc.rates()
    assert r.shape == (40,) and r[0] == pytest.approx(300.0 * min(1600 / (0.1 * 256 * 10), 1.0))
    assert np.all(r[1:] == 0)
    with pytest.raises(ValueError, match="shape"):
        enc.add(np.zeros((64, 64)))
    with pytest.raises(ValueError, match="negative"):
        dvs_events(-a, b)
    with pytest.raises(ValueError, match="no event"):
        DVSEncoder(DVSEncoderParams()).counts()


def test_decoder_smoothing_and_sign():
    dec = SteeringDecoder()
    assert DecoderParams().n_max == 25
    c1 = dec.update(25, 0)                          # full left activity: τ = sqrt(1/2)
    tau = math.sqrt(0.5)
    assert c1 == pytest.approx(tau * 0.5)
    c2 = dec.update(0, 0)                           # silent: keeps the previous command
    assert c2 == c1
    c3 = dec.update(0, 25)
    assert c3 == pytest.approx(tau * -0.5 + (1 - tau) * c1)
    c4 = dec.update(40, 40)                         # counts above n_max saturate; τ = 1
    assert c4 == 0.0
    with pytest.raises(ValueError):
        dec.update(-1, 0)
    with pytest.raises(ValueError):
        dec.update(np.nan, 0)


def test_decode_is_update_step_by_step():
    rng = np.random.default_rng(5)
    nl, nr = rng.integers(0, 31, 20), rng.integers(0, 31, 20)
    by_step = SteeringDecoder(bias=0.1)
    expected = [by_step.update(a, b) for a, b in zip(nl, nr)]
    dec = SteeringDecoder(bias=0.1)
    np.testing.assert_array_equal(dec.decode(nl, nr), expected)
    assert dec.bias == expected[-1]
    with pytest.raises(ValueError, match="equal length"):
        dec.decode([1, 2], [1])


def test_proximity_encode_counts_is_repeated_encode():
    rng = np.random.default_rng(3)
    readings = rng.uniform(0.0, 1.3, (15, 5))
    readings[3, 1] = np.nan
    a, b = ProximityEncoder(5), ProximityEncoder(5)
    expected = np.array([a.encode(d).sum(axis=0) for d in readings])
    np.testing.assert_array_equal(b.encode_counts(readings), expected)
    np.testing.assert_array_equal(b.u, a.u)                 # membranes carried the same way
    with pytest.raises(ValueError, match="shape"):
        b.encode_counts(readings[:, :4])


# -- event accumulation (the one place where event frames are condensed) ---------------------
def test_event_accumulator_sums_last_n_frames():
    acc = EventAccumulator(n_frames=3)
    frames = [np.array([[k, -1]]) for k in range(5)]
    sums = [acc.push(f) for f in frames]
    assert sums[2].tolist() == [[0 + 1 + 2, 3]]
    assert sums[4].tolist() == [[2 + 3 + 4, 3]]              # only frames 2, 3, 4 count
    assert acc.n_stored == 3 and acc.total.tolist() == sums[4].tolist()
    signed = EventAccumulator(n_frames=2, signed=True)
    signed.push(np.array([[1, -1]]))
    assert signed.push(np.array([[1, -1]])).tolist() == [[2, -2]]
    with pytest.raises(ValueError, match="n_frames"):
        EventAccumulator(0)
    with pytest.raises(ValueError, match="shape"):
        signed.push(np.zeros((2, 2)))
    signed.reset()
    assert signed.total is None and signed.n_stored == 0


def test_dvs_encoder_counts_are_the_accumulated_events_pooled():
    rng = np.random.default_rng(11)
    frames = rng.integers(-1, 2, (13, 128, 128)).astype(np.int8)
    enc, acc = DVSEncoder(), EventAccumulator(10)
    for f in frames:
        enc.add(f)
        total = acc.push(f)
    np.testing.assert_array_equal(total, np.abs(frames[-10:].astype(int)).sum(axis=0))
    pooled = total[:80].reshape(5, 16, 8, 16).sum(axis=(1, 3))
    np.testing.assert_array_equal(enc.counts(), pooled)
    enc.reset()
    with pytest.raises(ValueError, match="no event"):
        enc.counts()


def test_encoder_and_sensor_parameters_are_two_classes():
    import snakelab.coding as coding
    import snakelab.sim2d as sim2d

    assert coding.ProximityEncoderParams is not sim2d.ProximitySensorParams
    assert coding.DVSEncoderParams is not sim2d.DVSSensorParams


def test_bias_to_radius():
    r = bias_to_radius([0.0, 0.05, -0.05, 10.0], effective_length=2.8, n_joints=8)
    assert r[0] == 25.0 and r[3] == 1.0
    assert r[1] == pytest.approx(2.8 / (8 * 0.05)) and r[2] == r[1]
    with pytest.raises(ValueError):
        bias_to_radius(0.1, effective_length=0.0, n_joints=8)


def test_dvs_encoder_normalisations():
    # one block (rows 0–15, cols 0–15 of a 128×128 frame, bottom 48 cropped) with 64 events
    # per frame, another with 16: fixed scale 10 % of 256 px × 10 frames = 256 events
    ev = np.zeros((128, 128), np.int8)
    ev[:8, :8] = 1
    ev[:4, 16:20] = -1
    rates = {}
    for norm in ("fixed", "full", "window"):
        enc = DVSEncoder(DVSEncoderParams(normalise=norm))
        for _ in range(10):
            enc.add(ev)
        rates[norm] = enc.rates()
    assert rates["fixed"][0] == pytest.approx(300.0)              # 640 events > 256: clipped
    assert rates["fixed"][1] == pytest.approx(300.0 * 160 / 256)
    assert rates["full"][0] == pytest.approx(300.0 * 640 / 2560)
    assert rates["full"][1] == pytest.approx(300.0 * 160 / 2560)
    assert rates["window"][0] == pytest.approx(300.0)
    assert rates["window"][1] == pytest.approx(300.0 * 160 / 640)
    assert not np.any(rates["window"][2:])
    # no events: no rates, not a division by zero
    enc = DVSEncoder(DVSEncoderParams(normalise="window"))
    enc.add(np.zeros((128, 128), np.int8))
    assert not np.any(enc.rates())
    with pytest.raises(ValueError, match="normalise"):
        DVSEncoderParams(normalise="max")
    with pytest.raises(ValueError, match="count_max"):
        DVSEncoderParams(normalise="window", count_max=10.0)
def test_compiled_proximity_trains_equal_the_numpy_ones(monkeypatch):
    # the integrate-and-fire trains written by _if_spikes: the numpy code's spikes and
    # membranes over windows of readings near, far, at d_max and beyond it
    from snakelab.coding import encoders

    if not encoders.FAST:
        pytest.skip("numba not installed: only the numpy code runs")
    rng = np.random.default_rng(8)
    readings = rng.uniform(0.0, 1.3, (300, 5))
    readings[::17] = 1.0
    readings[5::23, :2] = 0.0
    fast, slow = ProximityEncoder(5), ProximityEncoder(5)
    for d in readings:
        a = fast.encode(d)
        monkeypatch.setattr(encoders, "FAST", False)
        b = slow.encode(d)
        monkeypatch.setattr(encoders, "FAST", True)
        assert a.dtype == b.dtype == np.int64 and np.array_equal(a, b)
        assert np.array_equal(fast.u, slow.u)
    assert readings.size and fast.encode(readings[0]).sum() > 0


def test_compiled_event_counts_equal_the_numpy_sums(monkeypatch):
    # DVSEncoder.counts pools the integer event sum in a compiled loop (_block_sums): numpy's
    # block sums (int64) for the DVS's int8 frames, cropped, and for wider integer images
    from snakelab.coding import DVSEncoder, DVSEncoderParams, encoders

    if not encoders.FAST:
        pytest.skip("numba not installed: only the numpy code runs")
    rng = np.random.default_rng(6)
    enc = DVSEncoder(DVSEncoderParams())
    for _ in range(25):
        enc.add(rng.integers(-1, 2, (128, 128)).astype(np.int8))
        fast, rates = enc.counts(), enc.rates()
        monkeypatch.setattr(encoders, "FAST", False)
        ref, ref_rates = enc.counts(), enc.rates()
        monkeypatch.setattr(encoders, "FAST", True)
        assert fast.dtype == ref.dtype and np.array_equal(fast, ref)
        assert np.array_equal(rates, ref_rates)
    img = rng.integers(-5000, 5000, (12, 20)).astype(np.int32)
    fast = encoders._pool(img, (3, 4), "sum")
    monkeypatch.setattr(encoders, "FAST", False)
    assert np.array_equal(fast, encoders._pool(img, (3, 4), "sum"))


# -- found by trying unseen cases (issue probe11) -------------------------------------------
@pytest.mark.parametrize("frame, error, match", [
    (np.full((4, 4), 0.7), ValueError, "whole numbers"), (np.full((4, 4), 1e10), ValueError,
                                                           "whole numbers"),
    (np.full((4, 4), np.nan), ValueError, "finite"), ("x", TypeError, "events"),
    (np.ones(4), ValueError, "shape")])
def test_event_frames_must_be_whole_counts(frame, error, match):
    """0.7 events were cut to 0 by the int32 sum, a NaN or 1e10 wrapped to garbage, 'x' was
    "invalid literal for int()"."""
    from snakelab.coding import DVSEncoder, EventAccumulator

    with pytest.raises(error, match=match):
        EventAccumulator().push(frame)
    if np.shape(frame) == (4, 4):                      # the encoder's own check, 128×128
        with pytest.raises(error, match=match):
            DVSEncoder().add(np.full((128, 128), frame[0, 0]))
    assert EventAccumulator().push(np.full((4, 4), 2.0)).sum() == 32


def test_a_long_window_of_large_counts_does_not_wrap():
    # the int32 sum wrapped to −2,094,967,296 after 2,200 frames of 10⁶ events
    from snakelab.coding import DVSEncoder, DVSEncoderParams, EventAccumulator

    e = DVSEncoder(DVSEncoderParams(n_frames=3000, crop=(0, 0, 0, 0), grid=(1, 1),
                                    normalise="window"))
    acc = EventAccumulator(3000)
    for _ in range(2200):
        e.add(np.array([[1e6, 0.0]]))
        acc.push(np.array([[10**6, 0]], np.int32))
    assert e.counts()[0, 0] == 2_200_000_000 and e.rates()[0] == 300.0
    assert acc.total[0, 0] == 2_200_000_000


def test_encoder_max_rate_is_bounded_by_the_networks_input_limit():
    """max_rate = 1e12 Hz was accepted and made rates no network can draw (MemoryError)."""
    from snakelab.coding import DVSEncoderParams, ImageRateParams, MaskEncoder
    from snakelab.coding.encoders import MAX_RATE
    from snakelab.snn.inputs import MAX_RATE as NETWORK_MAX_RATE

    assert MAX_RATE == NETWORK_MAX_RATE
    for make in (ImageRateParams, DVSEncoderParams, MaskEncoder):
        with pytest.raises(ValueError, match=r"max_rate must be in \[0, 100000\] Hz"):
            make(max_rate=1e12)


@pytest.mark.parametrize("kw", [{"grid": (5,)}, {"grid": 5}, {"grid": (5, 8, 2)}, {"crop": 5},
                                {"crop": "abcd"}])
def test_encoder_params_check_the_shape_of_grid_and_crop(kw):
    # were an IndexError, "'int' object is not subscriptable", a 3-tuple grid taken silently
    from snakelab.coding import DVSEncoderParams, ImageRateParams

    for P in (DVSEncoderParams, ImageRateParams):
        with pytest.raises(ValueError, match="grid must be|crop must be"):
            P(**kw)
    p = DVSEncoderParams(grid=[5, 8], crop=[0, 48, 0, 0])        # lists: stored as tuples
    assert p.grid == (5, 8) and p.crop == (0, 48, 0, 0) and hash(p) == hash(DVSEncoderParams())
    with pytest.raises(ValueError, match="n_frames"):
        DVSEncoderParams(n_frames=200_000)
