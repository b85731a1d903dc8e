"""Tests for auvftc.filters: causality, noise reduction, equivariance of the
wavelet denoiser, angle handling, hand values of the simple filters,
batching and validation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auvftc import filters
from auvftc.filters import FirstOrderLowPass, MovingAverage, WaveletDenoiser
from auvftc.sensors import CHANNEL_INDEX

rng = np.random.default_rng(2024)


def run(filt, ys):
    """Feed samples ys[k] (k along axis 0) through a fresh filter."""
    filt.reset()
    return np.stack([filt(y) for y in ys])


def _wrap(a):
    return (np.asarray(a) + np.pi) % (2 * np.pi) - np.pi


FILTERS = [
    lambda **kw: WaveletDenoiser(**kw),
    lambda **kw: WaveletDenoiser(wavelet="sym5", level=2, threshold="hard", window=40, **kw),
    lambda **kw: MovingAverage(7, **kw),
    lambda **kw: FirstOrderLowPass(0.2, 0.01, **kw),
]


# --------------------------------------------------------------------------
# all filters
# --------------------------------------------------------------------------


@pytest.mark.parametrize("make", FILTERS)
def test_causal_future_samples_do_not_change_past_outputs(make):
    k = 150
    a = rng.standard_normal((300, 3))
    b = a.copy()
    b[k + 1 :] = rng.standard_normal((300 - k - 1, 3)) * 5.0
    out_a = run(make(), a)
    out_b = run(make(), b)
    np.testing.assert_array_equal(out_a[: k + 1], out_b[: k + 1])
    assert np.any(out_a[k + 1 :] != out_b[k + 1 :])


@pytest.mark.parametrize("make", FILTERS)
def test_batch_equals_separate_runs(make):
    ys = rng.standard_normal((120, 4, 2))  # time, batch 4, 2 channels
    together = run(make(), ys)
    for i in range(4):
        np.testing.assert_allclose(together[:, i], run(make(), ys[:, i]), rtol=0, atol=1e-12)


def test_wavelet_batch_across_kernel_blocks_equals_separate_runs():
    """The compiled path takes runs in blocks of _LANES: a batch spanning blocks (12 standard
    channels, angles crossing +-pi, an unmeasured channel, a dropout) equals separate filters."""
    runs = filters._LANES + 5
    n = 160
    ys = rng.standard_normal((n, runs, 12))
    ys[..., 3:6] = _wrap(ys[..., 3:6] + 0.05 * np.arange(n)[:, None, None])
    ys[:, :, CHANNEL_INDEX["w"]] = np.nan
    ys[90:93, ::3, CHANNEL_INDEX["x"]] = np.nan
    f = WaveletDenoiser()
    assert f._compiled is not None
    together = run(f, ys)
    for i in range(runs):
        alone = run(WaveletDenoiser(), ys[:, i])
        np.testing.assert_array_equal(np.isnan(together[:, i]), np.isnan(alone))
        diff = np.nan_to_num(together[:, i] - alone)
        diff[:, 3:6] = _wrap(diff[:, 3:6])
        np.testing.assert_allclose(diff, 0.0, rtol=0, atol=1e-12)


@pytest.mark.parametrize("make", FILTERS)
def test_reset_restarts_and_shape_is_fixed(make):
    f = make()
    ys = rng.standard_normal((80, 3))
    first = run(f, ys)
    np.testing.assert_array_equal(run(f, ys), first)
    with pytest.raises(ValueError, match="^y:"):
        f(np.zeros(4))


@pytest.mark.parametrize("make", FILTERS)
def test_channel_selection_passes_others_through(make):
    f = make(channels=["u", "r"])
    ys = rng.standard_normal((100, 12))
    ys[:, CHANNEL_INDEX["x"]] = np.nan  # an unmeasured channel
    out = run(f, ys)
    others = [i for i in range(12) if i not in (CHANNEL_INDEX["u"], CHANNEL_INDEX["r"])]
    np.testing.assert_array_equal(out[:, others], ys[:, others])  # NaN compare equal here
    assert np.any(out[70:, CHANNEL_INDEX["u"]] != ys[70:, CHANNEL_INDEX["u"]])
    with pytest.raises(ValueError, match="^y:"):
        make(channels=["u"])(np.zeros(6))  # named channels need the 12 standard columns


# --------------------------------------------------------------------------
# wavelet denoiser
# --------------------------------------------------------------------------


def test_wavelet_lowers_noise_rms_on_a_sinusoid():
    fs, f0, sigma, n = 100.0, 0.5, 0.1, 1200
    t = np.arange(n) / fs
    clean = np.stack([np.sin(2 * np.pi * f0 * t), 2.0 + 0.5 * np.cos(2 * np.pi * 0.2 * t)], axis=-1)
    noisy = clean + sigma * rng.standard_normal(clean.shape)
    out = run(WaveletDenoiser(), noisy)
    w = 64
    rms_in = np.sqrt(np.mean((noisy[w:] - clean[w:]) ** 2, axis=0))
    rms_out = np.sqrt(np.mean((out[w:] - clean[w:]) ** 2, axis=0))
    assert np.all(rms_out <= 0.7 * rms_in), rms_out / rms_in


def test_wavelet_outputs_raw_samples_until_window_full():
    ys = rng.standard_normal((80, 2))
    out = run(WaveletDenoiser(window=32, level=2), ys)
    np.testing.assert_array_equal(out[:31], ys[:31])
    assert np.all(out[31:] != ys[31:])


def test_wavelet_constant_signal_reproduced():
    """All details of a constant vanish (db4 high-pass sums to zero), so lambda = 0 and PR holds."""
    ys = np.full((70, 3), [1.5, -2.0, 0.0])
    out = run(WaveletDenoiser(), ys)
    np.testing.assert_allclose(out, ys, rtol=0, atol=1e-12)


def test_wavelet_scale_and_shift_equivariance_per_channel():
    """The universal threshold scales with sigma of each channel: D(a y + c) = a D(y) + c."""
    base = rng.standard_normal(200)
    ys = np.stack([base, 1000.0 * base - 7.0, 1e-3 * base + 4.0], axis=-1)
    out = run(WaveletDenoiser(), ys)
    np.testing.assert_allclose(out[:, 1], 1000.0 * out[:, 0] - 7.0, rtol=0, atol=1e-9)
    np.testing.assert_allclose(out[:, 2], 1e-3 * out[:, 0] + 4.0, rtol=0, atol=1e-12)


def test_wavelet_soft_shrinks_more_than_hard():
    ys = 0.1 * rng.standard_normal((400, 1)) + 1.0
    soft = run(WaveletDenoiser(threshold="soft"), ys)[64:]
    hard = run(WaveletDenoiser(threshold="hard"), ys)[64:]
    assert np.std(soft) < np.std(hard) < np.std(ys[64:])


def test_wavelet_angle_channel_unwrapped_across_pi():
    n = 600
    t = np.arange(n) * 0.01
    psi_true = 3.0 + 0.1 * t  # crosses +pi near t = 1.4 s and keeps going
    ys = np.zeros((n, 12))
    ys[:, CHANNEL_INDEX["psi"]] = _wrap(psi_true + 0.02 * rng.standard_normal(n))
    out = run(WaveletDenoiser(channels=["psi"]), ys)[:, CHANNEL_INDEX["psi"]]
    assert np.all(out >= -np.pi) and np.all(out < np.pi)
    assert np.max(np.abs(_wrap(out - psi_true))) < 0.1


def test_wavelet_nan_channel_stays_nan_and_others_unaffected():
    ys = rng.standard_normal((100, 2))
    ys[:, 1] = np.nan
    out = run(WaveletDenoiser(), ys)
    assert np.all(np.isnan(out[:, 1]))
    np.testing.assert_array_equal(out[:, 0], run(WaveletDenoiser(), ys[:, :1])[:, 0])


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(wavelet="db99"), "wavelet"),
        (dict(wavelet="morl"), "wavelet"),  # continuous wavelet
        (dict(level=4), "level"),  # dwt_max_level(64, db4) = 3
        (dict(level=0), "level"),
        (dict(window=32, level=3), "level"),
        (dict(window=1), "window"),
        (dict(threshold="garrote"), "threshold"),
        (dict(channels=["u", "speed"]), "channels"),
        (dict(channels=["u", "u"]), "channels"),
        (dict(mode="nope"), "mode"),
    ],
)
def test_wavelet_validation_names_the_parameter(kwargs, name):
    with pytest.raises(ValueError) as e:
        WaveletDenoiser(**kwargs)
    assert str(e.value).startswith(name), str(e.value)


# --------------------------------------------------------------------------
# moving average and low-pass
# --------------------------------------------------------------------------


def test_moving_average_hand_values():
    out = run(MovingAverage(3), np.array([[1.0], [2.0], [3.0], [4.0], [5.0], [-5.0]]))[:, 0]
    np.testing.assert_allclose(out, [1.0, 1.5, 2.0, 3.0, 4.0, 4.0 / 3.0], rtol=0, atol=1e-15)


def test_moving_average_of_angles_across_pi():
    ys = np.zeros((2, 12))
    ys[:, CHANNEL_INDEX["psi"]] = [np.pi - 0.1, -np.pi + 0.1]
    out = run(MovingAverage(2), ys)[1, CHANNEL_INDEX["psi"]]
    assert abs(_wrap(out - np.pi)) < 1e-12  # the mean is pi, not 0


def test_low_pass_hand_values():
    tau = 0.1
    dt = tau * math.log(2.0)  # alpha = 1 - exp(-dt/tau) = 0.5
    out = run(FirstOrderLowPass(tau, dt), np.array([[0.0], [1.0], [1.0], [1.0], [-1.0]]))[:, 0]
    np.testing.assert_allclose(out, [0.0, 0.5, 0.75, 0.875, -0.0625], rtol=0, atol=1e-15)


def test_low_pass_step_response_is_exact_at_samples():
    tau, dt = 0.3, 0.01
    ys = np.ones((200, 1))
    ys[0] = 0.0
    out = run(FirstOrderLowPass(tau, dt), ys)[:, 0]
    k = np.arange(200)
    np.testing.assert_allclose(out, 1.0 - np.exp(-k * dt / tau), rtol=0, atol=1e-13)


def test_low_pass_angle_takes_the_short_way():
    tau = 0.1
    dt = tau * math.log(2.0)
    ys = np.zeros((2, 12))
    ys[:, CHANNEL_INDEX["psi"]] = [np.pi - 0.05, -np.pi + 0.05]
    out = run(FirstOrderLowPass(tau, dt), ys)[1, CHANNEL_INDEX["psi"]]
    assert abs(_wrap(out - np.pi)) < 1e-12  # halfway along the short arc = pi


@pytest.mark.parametrize(
    "make, name",
    [
        (lambda: MovingAverage(0), "window"),
        (lambda: MovingAverage(2.5), "window"),
        (lambda: FirstOrderLowPass(0.0, 0.01), "time_constant"),
        (lambda: FirstOrderLowPass(-1.0, 0.01), "time_constant"),
        (lambda: FirstOrderLowPass(0.1, 0.0), "dt"),
        (lambda: FirstOrderLowPass(0.1, 0.01, channels="psi"), "channels"),
    ],
)
def test_simple_filter_validation_names_the_parameter(make, name):
    with pytest.raises(ValueError) as e:
        make()
    assert str(e.value).startswith(name), str(e.value)
