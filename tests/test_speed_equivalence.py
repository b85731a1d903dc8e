"""The speed paths of filters, faults and references give the results of the plain formulation
bit for bit (a performance path never changes results)."""

from __future__ import annotations

import numpy as np
import pytest
import pywt

from auvftc import faults as F
from auvftc.filters import (
    WaveletDenoiser,
    _load_window,
    _median_network,
    _median_time,
    _unwrap_last,
    _unwrap_time,
    _wrap_scalar,
)
from auvftc.references import HydrothermalSurvey
from auvftc.rotations import wrap_angle
from auvftc.sensors import ANGLE_CHANNELS, CHANNEL_INDEX, CHANNELS


def reference_denoiser(samples, wavelet="db4", level=3, threshold="soft", window=64, channels=None, mode="symmetric"):
    """Steps 1-4 of the WaveletDenoiser docstring with pywt.wavedec / pywt.waverec on the full window."""
    names = channels if channels is not None else (CHANNELS if samples[0].shape[-1] == 12 else ())
    cols = [CHANNEL_INDEX[c] for c in channels] if channels is not None else list(range(samples[0].shape[-1]))
    ang = [i for i, c in enumerate(names) if c in ANGLE_CHANNELS]
    root = np.sqrt(2.0 * np.log(window))
    hist, outs = [], []
    for y in samples:
        x = y[..., cols]
        hist.append(x)
        if len(hist) < window:
            outs.append(y.copy())
            continue
        seq = np.stack(hist[-window:], axis=-2)
        if ang:
            seq[..., ang] = _unwrap_time(seq[..., ang])
        with np.errstate(invalid="ignore"):
            c = pywt.wavedec(seq, wavelet, mode=mode, level=level, axis=-2)
            lam = _median_time(np.abs(c[-1])) / 0.6745 * root
            for j in range(1, len(c)):
                d = c[j]
                if threshold == "soft":
                    c[j] = np.sign(d) * np.maximum(np.abs(d) - lam, 0.0)
                else:
                    c[j] = np.where(np.abs(d) > lam, d, 0.0)
            last = pywt.waverec(c, wavelet, mode=mode, axis=-2)[..., window - 1, :]
        if ang:
            last[..., ang] = wrap_angle(last[..., ang])
        out = y.copy()
        out[..., cols] = np.where(np.isnan(seq).any(axis=-2), x, last)
        outs.append(out)
    return outs


def _signal(rng, batch, steps, n=12):
    ph = rng.uniform(0, 6, size=batch + (n,))
    ys = []
    for k in range(steps):
        y = np.sin(0.05 * k + ph) * 3 + 0.3 * rng.normal(size=batch + (n,))
        if n == 12:
            y[..., 3:6] = (y[..., 3:6] + 0.3 * k + np.pi) % (2 * np.pi) - np.pi  # headings crossing +-pi
            y[..., 9:12] = np.nan  # unmeasured channels
        if 70 <= k < 73:
            y[..., 0] = np.nan  # dropout inside the window
        ys.append(y)
    return ys


@pytest.mark.parametrize(
    "kw",
    [
        {},
        {"threshold": "hard", "wavelet": "db2", "level": 4, "window": 50, "mode": "reflect"},
        {"wavelet": "sym5", "level": 2, "window": 40, "mode": "smooth", "channels": ["psi", "x", "u"]},
        {"wavelet": "coif2", "level": 3, "window": 96, "mode": "antireflect"},
        {"wavelet": "haar", "level": 1, "window": 17, "mode": "zero"},
        {"wavelet": "bior3.5", "level": 2, "window": 64, "mode": "constant"},
        {"wavelet": "db4", "level": 2, "window": 33, "mode": "periodization"},
        {"wavelet": "db3", "level": 2, "window": 40, "mode": "periodic"},
    ],
)
@pytest.mark.parametrize("batch", [(), (3,)])
def test_wavelet_denoiser_matches_wavedec_waverec(kw, batch):
    rng = np.random.default_rng(len(str(kw)) + len(batch))
    ys = _signal(rng, batch, kw.get("window", 64) + 40)
    ref = reference_denoiser(ys, **kw)
    filt = WaveletDenoiser(**kw)
    filt._compiled = None  # the pywt path (the compiled one is checked to round-off below)
    for k, (y, r) in enumerate(zip(ys, ref)):
        out = filt(y)
        assert out.shape == r.shape
        assert out.tobytes() == r.tobytes(), f"sample {k}"


KERNEL_CASES = [
    {},
    {"threshold": "hard"},
    {"threshold": "hard", "wavelet": "db2", "level": 4, "window": 50, "mode": "reflect"},
    {"wavelet": "sym5", "level": 2, "window": 40, "channels": ["psi", "x", "u"]},
    {"wavelet": "coif2", "level": 3, "window": 96, "mode": "constant"},
    {"wavelet": "haar", "level": 1, "window": 17, "mode": "zero"},
    {"wavelet": "db4", "level": 3, "window": 65, "mode": "zero", "threshold": "hard"},
    {"wavelet": "bior3.5", "level": 2, "window": 64, "mode": "periodic"},
    {"wavelet": "db3", "level": 2, "window": 40, "mode": "periodic"},
    {"wavelet": "db10", "level": 1, "window": 45},
]


def _hostile_signal(rng, batch, window):
    """_signal over 2 windows + 40 samples, with inf samples and an angle outside [-pi, pi)."""
    ys = _signal(rng, batch, 2 * window + 40)
    k = window + 10
    ys[k][..., 1] = np.inf  # a plain channel: no NaN in its window, the transform sees inf
    ys[k + 3][..., 2] = -np.inf
    ys[k + 5][..., 4] = np.inf  # an angle: its unwrapped window holds NaN, raw output
    ys[k - 20][..., 5] = 12.0  # an angle jump > 3 pi: the general remainder of the unwrap
    return ys


def _assert_matches(out, ref, names, scale, what):
    """out == ref to rtol 1e-12, atol 1e-12 scale, NaN and inf in the same places; angle
    columns compared through their wrapped difference (a round-off may flip pi to -pi)."""
    assert out.shape == ref.shape, what
    np.testing.assert_array_equal(np.isnan(out), np.isnan(ref), err_msg=what)
    np.testing.assert_array_equal(np.isposinf(out), np.isposinf(ref), err_msg=what)
    np.testing.assert_array_equal(np.isneginf(out), np.isneginf(ref), err_msg=what)
    fin = np.isfinite(ref)
    diff = np.subtract(out, ref, out=np.zeros_like(ref), where=fin)
    ang = [i for i, c in enumerate(names) if c in ANGLE_CHANNELS]
    diff[..., ang] = wrap_angle(diff[..., ang])
    tol = 1e-12 * scale + 1e-12 * np.abs(np.where(fin, ref, 0.0))
    assert np.all(np.abs(diff) <= tol), f"{what}: max |diff| {np.max(np.abs(diff))}"


@pytest.mark.parametrize("kw", KERNEL_CASES)
@pytest.mark.parametrize("batch", [(), (3,), (7, 2)])
def test_compiled_wavelet_denoiser_matches_wavedec_waverec(kw, batch):
    """the numba kernel agrees with steps 1-4 done by pywt.wavedec / waverec to round-off."""
    rng = np.random.default_rng(len(str(kw)) + 7 * len(batch))
    ys = _hostile_signal(rng, batch, kw.get("window", 64))
    with np.errstate(invalid="ignore"):  # wrap_angle(inf) in the reference's unwrap
        ref = reference_denoiser(ys, **kw)
    filt = WaveletDenoiser(**kw)
    assert filt._compiled is not None
    scale = max(np.max(np.abs(y[np.isfinite(y)])) for y in ys)
    for k, (y, r) in enumerate(zip(ys, ref)):
        _assert_matches(filt(y), r, CHANNELS, scale, f"sample {k}")


@pytest.mark.parametrize("mode", pywt.Modes.modes)
def test_compiled_path_covers_the_index_modes(mode):
    filt = WaveletDenoiser(mode=mode)
    assert (filt._compiled is not None) == (mode in ("symmetric", "reflect", "periodic", "constant", "zero"))


def test_kernel_wrap_matches_wrap_angle_bitwise():
    pi, tau = np.pi, 2 * np.pi
    special = [0.0, -0.0, pi, -pi, tau, -tau, 3 * pi, -3 * pi, 1e-300, -1e-300, 1e300, -1e300, np.inf, -np.inf, np.nan]
    near = [np.nextafter(v, d) for v in (pi, -pi, 3 * pi, -3 * pi, tau, -tau) for d in (-np.inf, np.inf)]
    x = np.concatenate([special, near, np.random.default_rng(3).uniform(-40, 40, 20000)])
    got = np.array([_wrap_scalar(v) for v in x])
    with np.errstate(invalid="ignore"):
        assert got.tobytes() == wrap_angle(x).tobytes()


def test_kernel_window_unwrap_matches_unwrap_last_bitwise():
    """The kernel's unwrap (a fast remainder for differences in (-3 pi, 3 pi)) is _unwrap_last's;
    lanes that are not angles are copied."""
    rng = np.random.default_rng(4)
    N, runs = 64, 40
    pi = np.pi
    x = wrap_angle(np.cumsum(rng.normal(scale=2.0, size=(runs, N)), axis=-1))
    x[0] = np.linspace(-pi, pi - 1e-9, N)  # differences at the fast-path edges
    x[1, ::2], x[1, 1::2] = -pi, np.nextafter(pi, 0)
    x[2, 10] = 20.0  # a lane on the general path
    x[3, 5] = np.nan
    x[4, 7] = -np.inf
    ang = np.ones(runs, dtype=bool)
    ang[30:] = False
    x[35, 3] = 50.0  # not an angle: copied, and not sent down the general path
    tile = np.zeros((2 * N, runs))
    tile[:N] = tile[N:] = x.T
    V = np.zeros((N + 1, runs))
    _load_window(tile, 0, runs, ang, V, np.zeros(runs))
    with np.errstate(invalid="ignore"):
        expect = np.where(ang[:, None], _unwrap_last(x), x)
    assert V[:N].T.tobytes() == expect.tobytes()


@pytest.mark.parametrize("n", list(range(1, 80)) + [130])
def test_median_network_gives_np_sort_median(n):
    rng = np.random.default_rng(n)
    net = _median_network(n)
    for trial in range(6):
        x = rng.integers(0, 4, n).astype(float) if trial % 2 else rng.normal(size=n)
        if trial >= 4:
            x[rng.integers(0, n, 1 + n // 3)] = np.nan  # NaN sorts last, as in np.sort
        t = x.copy()
        for i, j in net:
            if t[j] < t[i] or t[i] != t[i]:
                t[i], t[j] = t[j], t[i]
        med = [n // 2] if n % 2 else [n // 2 - 1, n // 2]
        np.testing.assert_array_equal(t[med], np.sort(x)[med])


def _without_sliding(filt):
    """filt with the sliding level 1 of its compiled plan off: every block recomputes all of d_1."""
    ints = filt._compiled[-2].copy()
    ints[6] = 0
    filt._compiled = filt._compiled[:-2] + (ints, filt._compiled[-1])
    return filt


def _same_bits(a, b):
    """Equal bit for bit, NaN anywhere counting as equal to NaN (its sign and payload may differ)."""
    nan = np.isnan(a)
    return np.array_equal(nan, np.isnan(b)) and a[~nan].tobytes() == b[~nan].tobytes()


def _long_signal(rng, batch, window, windows=6):
    """_signal over several windows; NaN and inf samples enter and leave the windows of plain and
    angle channels, one huge sample."""
    ys = _signal(rng, batch, windows * window)
    w = window
    for k, c, v in [(w + 3, 1, np.nan), (2 * w + 7, 2, np.inf), (2 * w + 8, 2, -np.inf), (2 * w + 9, 7, np.inf),
                    (3 * w, 4, np.nan), (3 * w + 5, 6, np.inf), (4 * w + 1, 8, 1e300)]:  # fmt: skip
        ys[k][..., c] = v
    return ys


@pytest.mark.parametrize("kw", KERNEL_CASES)
@pytest.mark.parametrize("batch", [(), (5,)])
def test_sliding_level1_matches_reference_at_every_sample(kw, batch):
    """The plain lanes keep level-1 coefficients and sorted |d_1| between calls: over long signals
    (NaN and inf entering and leaving the window, a reset in the middle) they agree with the
    pywt reference, and bit for bit with the kernel that recomputes all of d_1."""
    rng = np.random.default_rng(len(str(kw)) + 3 * len(batch))
    N = kw.get("window", 64)
    ys = _long_signal(rng, batch, N)
    cut = 3 * N + N // 2
    with np.errstate(invalid="ignore"):
        ref = reference_denoiser(ys[:cut], **kw) + reference_denoiser(ys[cut:], **kw)
    filt, full = WaveletDenoiser(**kw), _without_sliding(WaveletDenoiser(**kw))
    assert filt._compiled[-2][6] > 0  # the plan slides level 1
    for k, (y, r) in enumerate(zip(ys, ref)):
        if k == cut:
            filt.reset()
            full.reset()
        out = filt(y)
        win = np.stack(ys[max(0, k - N + 1) : k + 1])
        scale = np.max(np.abs(win[np.isfinite(win)]))  # of the window: a huge sample passes by
        _assert_matches(out, r, CHANNELS, scale, f"sample {k}")
        assert _same_bits(out, full(y)), f"sample {k}"


def test_sliding_state_does_not_depend_on_batch_position():
    """A run's output is the same bits alone and anywhere in a batch spanning several blocks
    (runs reversed: every run changes block and lane), over long signals."""
    runs, N = 2 * 64 + 5, 64
    rng = np.random.default_rng(11)
    ys = np.stack(_long_signal(rng, (runs,), N, windows=5))
    ys[:, 7::9, 5] = (ys[:, 7::9, 5] + 2.9) % (2 * np.pi) - np.pi  # heading offset for some runs
    together, backwards = WaveletDenoiser(), WaveletDenoiser()
    out = np.stack([together(y) for y in ys])
    back = np.stack([backwards(y) for y in ys[:, ::-1]])[:, ::-1]
    assert _same_bits(out, back)
    for i in range(0, runs, 11):
        alone = WaveletDenoiser()
        assert _same_bits(out[:, i], np.stack([alone(y) for y in ys[:, i]])), f"run {i}"


def test_hydrothermal_survey_matches_spline_calls():
    ref = HydrothermalSurvey()
    T = ref.points[:, 0]
    ts = np.concatenate([np.linspace(-1, 121, 4001), T, np.nextafter(T, -np.inf), np.nextafter(T, np.inf)])
    for t in ts:
        t = float(t)
        sample = ref(t)
        if not (T[0] <= t < ref.t_encircle):
            continue
        x, xd, xdd = (float(ref._sx(t, nu)) for nu in range(3))
        expect_eta = [x, float(ref._sy(x)), float(ref._sz(x)), 0.0, 0.0, float(ref._spsi(t))]
        fy1, fy2 = float(ref._sy(x, 1)), float(ref._sy(x, 2))
        fz1, fz2 = float(ref._sz(x, 1)), float(ref._sz(x, 2))
        expect_dot = [xd, fy1 * xd, fz1 * xd, 0.0, 0.0, float(ref._spsi(t, 1))]
        expect_ddot = [xdd, fy2 * xd**2 + fy1 * xdd, fz2 * xd**2 + fz1 * xdd, 0.0, 0.0, float(ref._spsi(t, 2))]
        assert sample.eta.tobytes() == np.array(expect_eta).tobytes(), t
        assert sample.eta_dot.tobytes() == np.array(expect_dot).tobytes(), t
        assert sample.eta_ddot.tobytes() == np.array(expect_ddot).tobytes(), t


FAULTS = [
    lambda: F.SensorBias("r", -0.1, onset=50.0, profile="slow"),
    lambda: F.SensorBias("q", [0.3, -0.2, 0.0], onset=1.0, profile="slow", t1=3.0, end=60.0, ripple=0.05),
    lambda: F.SensorBias("r", -0.1, onset=1.0, end=5.0),
    lambda: F.SensorGain("u", 0.5, onset=1.0, end=5.0),
    lambda: F.SensorFreeze("u", onset=1.0, value=0.2),
    lambda: F.SensorDropout("x", onset=1.0, end=5.0),
]
THRUSTER_FAULTS = [
    lambda: F.LossOfEffectiveness([0, 3], 0.25, onset=1.0),
    lambda: F.LossOfEffectiveness([0, 1, 2], [0.1, 0.5, 1.0], onset=2.0, profile="incipient", time_constant=4.0),
    lambda: F.LossOfEffectiveness([5], 1.0, onset=1.0, profile="ramp", ramp_duration=3.0, end=60.0),
    lambda: F.StuckThruster([2, 4], onset=1.0, value=[3.0, -1.0]),
    lambda: F.ThrusterBias([1, 2], [1.0, -2.0], onset=1.0, end=5.0),
    lambda: F.GeneralizedActuatorFault([0, 1, 2, 3, 4, 5], 0.5, 30.0, [20, 10, 5, 5, 5, 15], onset=2.0),
]
TIMES = [0.0, 0.5, 1.0, 2.0, 2.5, 4.99, 5.0, 50.0, 55.0, 69.99, 70.0, 80.0, 3, 50]


@pytest.mark.parametrize("make", FAULTS)
def test_sensor_fault_scalar_time_path_matches_array_path(make):
    f = make()
    rng = np.random.default_rng(0)
    for shape in [(), (3,)]:
        for t in TIMES:
            y = rng.normal(size=shape)
            fast = f.apply(t, y)  # python scalar time: the scalar path
            slow = f.apply(np.asarray(t, dtype=float), y)  # 0-d array: the general path
            assert type(fast) is type(slow)
            assert np.asarray(fast).tobytes() == np.asarray(slow).tobytes(), t


@pytest.mark.parametrize("make", THRUSTER_FAULTS)
def test_thruster_fault_scalar_time_path_matches_array_path(make):
    f = make()
    rng = np.random.default_rng(1)
    for shape in [(8,), (4, 8)]:
        for t in TIMES:
            u = rng.normal(size=shape)
            fast = f.apply(t, u)
            slow = f.apply(np.asarray(t, dtype=float), u)
            assert fast.shape == slow.shape and fast.tobytes() == slow.tobytes(), t
