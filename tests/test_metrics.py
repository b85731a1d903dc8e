"""Tests for auvftc.metrics against hand-computed values on synthetic signals.

Every expected number below is derived analytically in the comment next to it
(never taken from a previous run of the code).
"""

import math

import numpy as np
import pytest

from auvftc import metrics as M

H = 0.01  # sampling step of the uniform grids
T_END = 5.0


def grid(t_end=T_END, h=H):
    n = int(round(t_end / h))
    return np.arange(n + 1) * h  # 0, h, ..., t_end exactly n+1 samples


def col(*channels):
    """Stack 1-D channels into a (T, n) signal."""
    return np.stack(channels, axis=-1)


# --------------------------------------------------------------------------
# constant and linear errors: trapezoid is exact (integrands at most linear)
# --------------------------------------------------------------------------


def test_constant_error_integrals():
    t = grid()
    c = -2.0
    e = col(np.full_like(t, c), np.full_like(t, 0.5))
    T = T_END
    np.testing.assert_allclose(M.iae(t, e), [abs(c) * T, 0.5 * T])  # |c| T
    np.testing.assert_allclose(M.ise(t, e), [c**2 * T, 0.25 * T])  # c^2 T
    np.testing.assert_allclose(M.itae(t, e), [abs(c) * T**2 / 2, 0.5 * T**2 / 2])  # |c| T^2/2
    np.testing.assert_allclose(M.itse(t, e), [c**2 * T**2 / 2, 0.25 * T**2 / 2])  # c^2 T^2/2
    np.testing.assert_allclose(M.rms(t, e), [2.0, 0.5])
    np.testing.assert_allclose(M.rms(t, e, weighting="samples"), [2.0, 0.5])
    np.testing.assert_allclose(M.mate(t, e), [2.0, 0.5])
    np.testing.assert_allclose(M.mate(t, e, weighting="samples"), [2.0, 0.5])
    np.testing.assert_allclose(M.max_abs(t, e), [2.0, 0.5])


def test_linear_error():
    t = grid()
    T, h = T_END, H
    e = col(t, -3.0 * t)
    # IAE of t: T^2/2 (linear integrand, trapezoid exact)
    np.testing.assert_allclose(M.iae(t, e), [T**2 / 2, 3 * T**2 / 2])
    # ITAE of t: int t^2 = T^3/3; trapezoid of t^2 on a uniform grid adds T h^2 / 6
    np.testing.assert_allclose(
        M.itae(t, e), [T**3 / 3 + T * h**2 / 6, 3 * (T**3 / 3 + T * h**2 / 6)], rtol=1e-12
    )
    # ISE of t equals ITAE of t (same integrand t^2)
    np.testing.assert_allclose(M.ise(t, e)[0], T**3 / 3 + T * h**2 / 6, rtol=1e-12)
    # ITSE of t: int t^3 = T^4/4 (+ O(h^2) trapezoid error: T^2 h^2 / 4)
    np.testing.assert_allclose(M.itse(t, e)[0], T**4 / 4 + T**2 * h**2 / 4, rtol=1e-12)
    # mean |t| over [0,T] = T/2; RMS = T/sqrt(3) up to O(h^2)
    np.testing.assert_allclose(M.mate(t, e)[0], T / 2, rtol=1e-12)
    np.testing.assert_allclose(M.rms(t, e)[0], T / math.sqrt(3), rtol=1e-5)
    np.testing.assert_allclose(M.max_abs(t, e), [T, 3 * T])


def test_004_itae_is_abs_of_e_times_t():
    # 004 §5.4: ITAE = int |e(t) t| dt; e = -1 on [0, 2] -> 2^2/2 = 2
    t = np.linspace(0.0, 2.0, 201)
    e = col(-np.ones_like(t))
    np.testing.assert_allclose(M.itae(t, e), [2.0])
    # ITASE = int t |e|^2 = 2, IASE = int |e|^2 = 2
    np.testing.assert_allclose(M.itase(t, e), [2.0])
    np.testing.assert_allclose(M.iase(t, e), [2.0])


def test_aliases_share_logic():
    assert M.iase is M.ise
    assert M.itase is M.itse
    assert M.consumption is M.control_energy


# --------------------------------------------------------------------------
# periodic signals
# --------------------------------------------------------------------------


def test_sinusoid_rms_and_mate_over_whole_periods():
    A, P, periods, n_per = 1.7, 2.0, 3, 400
    N = periods * n_per
    t = np.linspace(0.0, periods * P, N + 1)
    e = col(A * np.sin(2 * np.pi * t / P), A * np.cos(2 * np.pi * t / P))
    # time-weighted RMS of a sinusoid over whole periods: A/sqrt(2)
    np.testing.assert_allclose(M.rms(t, e), [A / math.sqrt(2)] * 2, rtol=1e-12)
    # mean |sin| = 2/pi; with n = n_per/2 intervals per half period (zeros on
    # grid points) the trapezoid rule gives exactly A cot(pi/(2n)) / n
    n = n_per // 2
    np.testing.assert_allclose(M.mate(t, e), [A / math.tan(np.pi / (2 * n)) / n] * 2, rtol=1e-12)
    np.testing.assert_allclose(M.mate(t, e), [2 * A / np.pi] * 2, rtol=1e-4)
    # sample RMS of sin over N+1 samples (endpoint counted twice, value 0):
    # sum_{k=0}^{N} sin^2(2 pi k m / N) = N/2  ->  A sqrt(N / (2 (N+1)))
    np.testing.assert_allclose(
        M.rms(t, e, weighting="samples")[0], A * math.sqrt(N / (2 * (N + 1))), rtol=1e-12
    )
    # ISE = A^2/2 * duration
    np.testing.assert_allclose(M.ise(t, e), [A**2 / 2 * periods * P] * 2, rtol=1e-12)


def test_square_wave_chattering():
    A, Mh, h = 3.0, 25, 0.004  # half period = Mh samples
    K = 10 * Mh  # 5 whole periods
    k = np.arange(K + 1)
    t = k * h
    u = np.where((k // Mh) % 2 == 0, A, -A)
    # K // Mh = 10 jumps of size 2A over duration K h -> 20A / (K h) = 4A/P, P = 2 Mh h
    P = 2 * Mh * h
    np.testing.assert_allclose(M.chattering(t, col(u, np.zeros_like(u))), [4 * A / P, 0.0])
    np.testing.assert_allclose(M.chattering(t, col(u))[0], 20 * A / (K * h))


def test_smooth_chattering_is_mean_abs_rate():
    # u = sin(t) over [0, 2 pi]: total variation 4, per unit time 4 / (2 pi)
    t = np.linspace(0.0, 2 * np.pi, 2001)
    np.testing.assert_allclose(M.chattering(t, col(np.sin(t)))[0], 4 / (2 * np.pi), rtol=1e-6)


def test_control_energy_and_consumption():
    t = grid()
    u = col(np.full_like(t, 3.0), np.full_like(t, -4.0))
    # (3^2 + 4^2) T = 25 T
    np.testing.assert_allclose(M.control_energy(t, u), 25 * T_END)
    np.testing.assert_allclose(M.consumption(t, u), 25 * T_END)
    assert M.control_energy(t, u).shape == ()


# --------------------------------------------------------------------------
# settling time
# --------------------------------------------------------------------------


def test_settling_exponential():
    t = np.arange(0, 1001) * H  # 0..10 s
    e = col(np.exp(-t), 2 * np.exp(-t))
    ts = M.settling_time(t, e, 0.01)
    # exp(-t) <= 0.01 from t = ln(100); 2 exp(-t) <= 0.01 from ln(200)
    for got, exact in zip(ts, [math.log(100), math.log(200)]):
        assert exact <= got < exact + H
    # all channels at once (002 convergence time): the slower channel
    ts_all = M.settling_time(t, e, 0.01, all_channels=True)
    assert ts_all.shape == ()
    assert math.log(200) <= ts_all < math.log(200) + H
    # per-channel tolerance: channel 2 with tol 0.02 settles at ln(100) too
    ts2 = M.settling_time(t, e, np.array([0.01, 0.02]))
    assert math.log(100) <= ts2[1] < math.log(100) + H


def test_settling_edge_cases():
    t = grid()
    e = col(np.ones_like(t), np.zeros_like(t), np.zeros_like(t))
    e[300, 2] = 1.0  # a late excursion at t = 3.00 s
    e[-1, 1] = np.nan  # NaN last sample counts as outside
    ts = M.settling_time(t, e, 0.1)
    assert ts[0] == np.inf  # never within tol
    assert ts[1] == np.inf
    np.testing.assert_allclose(ts[2], 3.01)  # first sample after the excursion
    # within tol from the start -> the first selected sample time
    z = col(np.zeros_like(t))
    assert M.settling_time(t, z, 0.1)[0] == 0.0
    np.testing.assert_allclose(M.settling_time(t, z, 0.1, t_start=1.5)[0], 1.5)
    # tol is inclusive (|e| <= tol)
    assert M.settling_time(t, col(np.full_like(t, 0.25)), 0.25)[0] == 0.0


# --------------------------------------------------------------------------
# non-uniform sampling
# --------------------------------------------------------------------------


def test_non_uniform_time():
    rng = np.random.default_rng(1)
    T = 4.0
    t = np.concatenate([[0.0], np.sort(rng.uniform(0, T, 57)), [T]])
    t = np.unique(t)
    e = col(t, np.full_like(t, -1.5))
    # linear / constant integrands are integrated exactly on any grid
    np.testing.assert_allclose(M.iae(t, e), [T**2 / 2, 1.5 * T])
    np.testing.assert_allclose(M.ise(t, e)[1], 2.25 * T)
    np.testing.assert_allclose(M.itae(t, e)[1], 1.5 * T**2 / 2)
    np.testing.assert_allclose(M.itse(t, e)[1], 2.25 * T**2 / 2)
    np.testing.assert_allclose(M.mate(t, e), [T / 2, 1.5])
    np.testing.assert_allclose(M.rms(t, e)[1], 1.5)
    # u = t is monotone: total variation T over duration T -> 1
    np.testing.assert_allclose(M.chattering(t, e), [1.0, 0.0])
    # settling: e = 3 - t within tol 1 from t = 2 on; answer is the first sample >= 2
    s = M.settling_time(t, col(3.0 - t), 1.0)[0]
    assert s == t[np.argmax(t >= 2.0)]


# --------------------------------------------------------------------------
# batch dims, valid masks, t_start
# --------------------------------------------------------------------------

PER_CHANNEL = [M.iae, M.ise, M.itae, M.itse, M.rms, M.mate, M.max_abs, M.chattering]


def test_batch_equals_per_element():
    rng = np.random.default_rng(0)
    t = np.cumsum(rng.uniform(0.01, 0.05, 60))
    e = rng.normal(size=(3, 4, t.size, 2)) * np.exp(-t)[:, None]
    for fn in PER_CHANNEL:
        out = fn(t, e)
        assert out.shape == (3, 4, 2)
        for i in range(3):
            for j in range(4):
                np.testing.assert_allclose(out[i, j], fn(t, e[i, j]), rtol=1e-13)
    s = M.settling_time(t, e, 0.3)
    s_all = M.settling_time(t, e, 0.3, all_channels=True)
    en = M.control_energy(t, e)
    assert s.shape == (3, 4, 2) and s_all.shape == (3, 4) and en.shape == (3, 4)
    for i in range(3):
        for j in range(4):
            np.testing.assert_array_equal(s[i, j], M.settling_time(t, e[i, j], 0.3))
            assert s_all[i, j] == M.settling_time(t, e[i, j], 0.3, all_channels=True)
            np.testing.assert_allclose(en[i, j], M.control_energy(t, e[i, j]))


def test_valid_half_equals_truncated():
    t = grid()
    T = t.size
    half = T // 2
    rng = np.random.default_rng(2)
    e = rng.normal(size=(T, 3)) * np.exp(-t)[:, None]
    e_bad = e.copy()
    e_bad[half:] = np.nan  # diverged: garbage after the valid prefix
    e_bad[half + 3] = np.inf
    valid = np.arange(T) < half
    for fn in PER_CHANNEL:
        np.testing.assert_allclose(fn(t, e_bad, valid=valid), fn(t[:half], e[:half]), rtol=1e-13)
    np.testing.assert_array_equal(
        M.settling_time(t, e_bad, 0.05, valid=valid), M.settling_time(t[:half], e[:half], 0.05)
    )
    np.testing.assert_allclose(
        M.control_energy(t, e_bad, valid=valid), M.control_energy(t[:half], e[:half])
    )
    # hand value: constant 2 valid on [0, 2.5] -> IAE 5
    c = col(np.full(T, 2.0))
    np.testing.assert_allclose(M.iae(t, c, valid=t <= 2.5), [5.0])


def test_valid_is_prefix_and_batched():
    t = grid()
    T = t.size
    e = col(np.ones(T))
    # True again after a False is ignored: only the leading prefix [0, 1] counts
    valid = (t <= 1.0) | (t >= 3.0)
    np.testing.assert_allclose(M.iae(t, e, valid=valid), [1.0])
    # per-run masks in a batch: run r valid up to t = r+1
    eb = np.broadcast_to(e, (4, T, 1))
    vb = t[None, :] <= np.arange(1, 5)[:, None]
    np.testing.assert_allclose(M.iae(t, eb, valid=vb)[:, 0], [1.0, 2.0, 3.0, 4.0])
    # nothing valid (or a single valid sample: zero duration) -> NaN, not 0
    assert np.isnan(M.iae(t, e, valid=np.zeros(T, bool))).all()
    assert np.isnan(M.rms(t, e, valid=np.arange(T) < 1)).all()
    assert np.isnan(M.settling_time(t, e, 0.1, valid=np.zeros(T, bool))).all()
    assert np.isnan(M.max_abs(t, e, valid=np.zeros(T, bool))).all()


def test_t_start():
    t = grid()
    k = 200  # t[k] = 2.0
    rng = np.random.default_rng(3)
    e = rng.normal(size=(2, t.size, 2))
    for fn in PER_CHANNEL:
        np.testing.assert_allclose(fn(t, e, t_start=t[k]), fn(t[k:], e[..., k:, :]), rtol=1e-13)
    # hand values, constant c = 3 on [2, 5]: IAE 9, ITAE 3 (25 - 4)/2 (absolute-time weight)
    c = col(np.full_like(t, 3.0))
    np.testing.assert_allclose(M.iae(t, c, t_start=2.0), [9.0])
    np.testing.assert_allclose(M.itae(t, c, t_start=2.0), [3 * (25 - 4) / 2])
    # combined with valid (prefix up to 4 s): window [2, 4] -> IAE 6
    np.testing.assert_allclose(M.iae(t, c, t_start=2.0, valid=t <= 4.0), [6.0])


# --------------------------------------------------------------------------
# integration rule and averaging (per-paper definitions)
# --------------------------------------------------------------------------


def test_rectangle_rule_against_trapezoid_on_a_linear_error():
    t = grid()
    T, h = T_END, H
    N = int(round(T / h))
    e = col(t, np.full_like(t, 2.0))
    # left rectangle of t: sum_{k<N} k h * h = h^2 N (N - 1) / 2 = T (T - h) / 2 (trapezoid: T^2/2)
    np.testing.assert_allclose(M.iae(t, e, rule="rectangle"), [T * (T - h) / 2, 2.0 * T], rtol=1e-12)
    np.testing.assert_allclose(M.iae(t, e), [T**2 / 2, 2.0 * T], rtol=1e-12)
    # left rectangle of t^2 (ISE of e = t): h^3 (N-1) N (2N-1) / 6; ITAE of the constant 2: 2 T (T - h) / 2
    sq = h**3 * (N - 1) * N * (2 * N - 1) / 6
    np.testing.assert_allclose(M.ise(t, e, rule="rectangle")[0], sq, rtol=1e-12)
    np.testing.assert_allclose(M.itae(t, e, rule="rectangle")[1], 2.0 * T * (T - h) / 2, rtol=1e-12)
    # ITSE of e = t: left rectangle of t^3 = h^4 ((N-1) N / 2)^2
    np.testing.assert_allclose(M.itse(t, e, rule="rectangle")[0], h**4 * ((N - 1) * N / 2) ** 2, rtol=1e-12)
    # on a uniform grid, trapezoid - rectangle = h (g_b - g_a) / 2 (g = |t e| for ITAE of e = t: g_b = T^2)
    np.testing.assert_allclose(M.itae(t, e)[0] - M.itae(t, e, rule="rectangle")[0], h * T**2 / 2, rtol=1e-9)


def test_rectangle_rule_on_a_non_uniform_grid():
    t = np.array([0.0, 1.0, 3.0])
    g = col(np.array([1.0, 2.0, 5.0]))
    # left rectangle: 1*1 + 2*2 = 5; trapezoid: (1+2)/2*1 + (2+5)/2*2 = 8.5
    assert M.iae(t, g, rule="rectangle")[0] == pytest.approx(5.0)
    assert M.iae(t, g)[0] == pytest.approx(8.5)
    # energy sums the channels: sum of u^2 = 1, 4, 25 -> rectangle 1*1 + 4*2 = 9
    assert M.control_energy(t, g, rule="rectangle") == pytest.approx(9.0)
    # time mean by the rectangle rule: 5 / 3
    assert M.mate(t, g, rule="rectangle")[0] == pytest.approx(5.0 / 3.0)
    with pytest.raises(ValueError, match="^rule: must be 'trapezoid' or 'rectangle', got 'simpson'"):
        M.itae(t, g, rule="simpson")


def test_sample_rms_against_time_weighted_rms():
    t = np.array([0.0, 1.0, 2.0, 3.0])
    e = col(np.array([3.0, 0.0, 0.0, 4.0]))
    # samples: sqrt((9 + 0 + 0 + 16) / 4) = 2.5
    assert M.rms(t, e, weighting="samples")[0] == pytest.approx(2.5)
    # time, trapezoid: integral of e^2 = 9/2 + 0 + 16/2 = 12.5 over 3 s
    assert M.rms(t, e)[0] == pytest.approx(math.sqrt(12.5 / 3))
    # time, rectangle: 9*1 + 0 + 0 = 9 over 3 s
    assert M.rms(t, e, rule="rectangle")[0] == pytest.approx(math.sqrt(3.0))
    # sample MATE: (3 + 4) / 4
    assert M.mate(t, e, weighting="samples")[0] == pytest.approx(1.75)


# --------------------------------------------------------------------------
# convergence under noise: first entry, settling of the moving average
# --------------------------------------------------------------------------


def _alternating(t, a):
    return a * np.where(np.arange(t.size) % 2 == 0, 1.0, -1.0)  # +a, -a, +a, ...


def test_first_entry_time_known_answers():
    t = grid(3.0)
    step = np.where(t < 1.0 - H / 2, 0.5, 0.0)  # 0.5 until t = 0.99, 0 from t = 1.00
    e = col(step + _alternating(t, 0.008), 1.0 - t)
    tol = 0.015
    # channel 0: |e| = 0.5 +- 0.008 before 1 s, 0.008 <= tol from 1 s; channel 1: |1 - t| <= 0.015 first at 0.99
    np.testing.assert_allclose(M.first_entry_time(t, e, tol), [1.0, 0.99], atol=1e-12)
    # channel 1 leaves the band again after 1.015 s: it never settles, but it entered
    st = M.settling_time(t, e, tol)
    assert st[0] == pytest.approx(1.0) and st[1] == np.inf
    # all channels: the time by which every channel has entered once
    assert M.first_entry_time(t, e, tol, all_channels=True) == pytest.approx(1.0)
    # never inside -> inf; batched; the valid prefix bounds the search
    never = col(np.full_like(t, 1.0))
    assert M.first_entry_time(t, never, tol)[0] == np.inf
    valid = t < 0.5
    assert M.first_entry_time(t, e, tol, valid=valid, all_channels=True) == np.inf
    b = M.first_entry_time(t, np.stack([e, e[::-1]]), tol, all_channels=True)
    assert b.shape == (2,) and b[0] == pytest.approx(1.0)


def test_moving_average_values():
    t = grid(1.0)
    x = col(t, _alternating(t, 1.0))
    w = 0.105  # |t_j - t_k| <= 0.0525: 11 samples in the interior
    avg = M.moving_average(t, x, w)
    assert avg.shape == x.shape
    k = 50
    assert avg[k, 0] == pytest.approx(t[k])  # a centered average leaves a line unchanged (no lag)
    assert avg[k, 1] == pytest.approx(-1.0 / 11)  # samples 45..55: five +1 (even) and six -1 (odd)
    assert avg[0, 0] == pytest.approx(np.mean(t[:6]))  # truncated at the start: samples 0..5
    # a window shorter than the step returns the signal
    np.testing.assert_allclose(M.moving_average(t, x, 0.001), x)
    # samples after the valid prefix never enter an average, and are NaN themselves
    xn = x.copy()
    xn[60:] = np.nan
    valid = np.arange(t.size) < 60
    avg_v = M.moving_average(t, xn, w, valid=valid)
    assert np.isnan(avg_v[60:]).all()
    assert avg_v[59, 0] == pytest.approx(np.mean(t[54:60]))  # window 54..64 truncated to 54..59
    # non-uniform time: the window is in seconds
    tn = np.array([0.0, 0.1, 0.15, 1.0])
    np.testing.assert_allclose(M.moving_average(tn, col(np.array([1.0, 2.0, 3.0, 4.0])), 0.3)[:, 0], [2.0, 2.0, 2.0, 4.0])
    for bad in (0.0, -1.0, np.nan, np.inf):
        with pytest.raises(ValueError, match="^window: must be"):
            M.moving_average(t, x, bad)


def test_settling_of_the_moving_average_under_noise():
    # a step converged at 1 s, plus noise of +-0.02, twice the band of 0.01
    t = grid(3.0)
    e = col(np.where(t < 1.0 - H / 2, 0.5, 0.0) + _alternating(t, 0.02))
    tol = 0.01
    # raw: never inside after 1 s (|e| = 0.02): no settling time, no first entry
    assert M.settling_time(t, e, tol)[0] == np.inf
    assert M.first_entry_time(t, e, tol)[0] == np.inf
    # 11-sample centered average: noise +-0.02/11 (or 0 for an even count at the ends), inside;
    # the step stays in the average until the window no longer reaches t < 1 s: k - 5 >= 100,
    # t = 1.05 (the step time plus half the window, rounded to the sample)
    avg = M.moving_average(t, e, 0.105)
    assert M.settling_time(t, avg, tol)[0] == pytest.approx(1.05)
    assert M.first_entry_time(t, avg, tol)[0] == pytest.approx(1.05)


# --------------------------------------------------------------------------
# summarize
# --------------------------------------------------------------------------


def test_summarize_keys_and_values():
    t = grid()
    e = col(np.full_like(t, 0.5), np.exp(-t))
    u = col(np.full_like(t, 2.0), np.full_like(t, 1.0))
    s = M.summarize(t, e, u, dofs_names=["x", "psi"], tol=0.01)
    expected = [
        f"{m}_{d}"
        for m in ("rms", "mate", "max_abs", "iae", "ise", "itae", "itse")
        for d in ("x", "psi")
    ] + ["settling_x", "settling_psi", "settling_all", "first_entry_x", "first_entry_psi", "first_entry_all", "energy", "chattering"]
    assert list(s) == expected
    assert list(M.summarize(t, e, u, dofs_names=["x", "psi"])) == expected
    np.testing.assert_allclose(s["rms_x"], 0.5)
    np.testing.assert_allclose(s["iae_x"], 0.5 * T_END)
    np.testing.assert_allclose(s["itae_x"], 0.5 * T_END**2 / 2)
    assert s["settling_x"] == np.inf and s["settling_all"] == np.inf
    assert math.log(100) <= s["settling_psi"] < math.log(100) + H
    np.testing.assert_allclose(s["energy"], 5 * T_END)  # (4 + 1) T
    assert s["chattering"] == 0.0
    # without u: no effort keys; batch shapes carried through
    sb = M.summarize(t, np.broadcast_to(e, (3, *e.shape)), dofs_names=["x", "psi"])
    assert "energy" not in sb and sb["rms_psi"].shape == (3,)


# --------------------------------------------------------------------------
# bad input
# --------------------------------------------------------------------------


def test_value_errors():
    t = grid()
    e = col(np.ones_like(t))
    with pytest.raises(ValueError, match="^e: time axis"):
        M.iae(t[:-1], e)
    with pytest.raises(ValueError, match="^u: time axis"):
        M.chattering(t, e[:-1])
    with pytest.raises(ValueError, match="^e: must have shape"):
        M.rms(t, np.ones_like(t))
    t_rep = t.copy()
    t_rep[10] = t_rep[9]
    with pytest.raises(ValueError, match="^t: must be strictly increasing"):
        M.iae(t_rep, e)
    with pytest.raises(ValueError, match="^t: must be strictly increasing"):
        M.ise(t[::-1], e)
    with pytest.raises(ValueError, match="^t: must be 1-D"):
        M.ise(t[None, :], e)
    for bad in (0.0, -0.01, np.nan, [0.1, 0.0]):
        with pytest.raises(ValueError, match="^tol: must be > 0"):
            M.settling_time(t, col(np.ones_like(t), np.ones_like(t)), bad)
    with pytest.raises(ValueError, match="^tol: must be > 0"):
        M.summarize(t, e, dofs_names=["x"], tol=0)
    with pytest.raises(ValueError, match="^valid:"):
        M.iae(t, e, valid=np.ones(t.size - 1, bool))
    with pytest.raises(ValueError, match="^t_start:"):
        M.iae(t, e, t_start=t[-1] + 1)
    with pytest.raises(ValueError, match="^dofs_names:"):
        M.summarize(t, e, dofs_names=["x", "y"])
    with pytest.raises(ValueError, match="^weighting:"):
        M.rms(t, e, weighting="trapz")
    # one-line messages
    with pytest.raises(ValueError) as info:
        M.iae(t_rep, e)
    assert "\n" not in str(info.value)


# --------------------------------------------------------------------------
# compiled summary = the metric functions
# --------------------------------------------------------------------------


@pytest.mark.parametrize("rule,weighting", [("trapezoid", "time"), ("rectangle", "time"), ("rectangle", "samples"), ("trapezoid", "samples")])
@pytest.mark.parametrize("t_start", [None, 0.0, 1.3])
def test_compiled_summarize_equals_the_metric_functions(t_start, rule, weighting):
    rng = np.random.default_rng(7)
    t = np.cumsum(rng.uniform(0.01, 0.05, size=120))  # non-uniform grid
    e = rng.normal(scale=0.02, size=(4, 3, 120, 2)) * np.exp(-t)[:, None] * 5
    u = rng.normal(size=(4, 3, 120, 3))
    valid = np.ones((4, 3, 120), dtype=bool)
    valid[0, 1, 60:] = False  # diverged half-way: NaN afterwards must not leak in
    e[0, 1, 61:] = np.nan
    u[0, 1, 61:] = np.inf
    valid[1, 2, 1:] = False  # a single valid sample
    valid[2, 0, 40:] = False
    valid[2, 0, 45] = True  # only the leading run of True counts
    e[3, 0, 100, 1] = np.nan  # a NaN inside the window: outside tol, and the peak is NaN
    tol = np.array([0.01, 0.02])
    u_cmd = 3.0 * u
    kw = dict(dofs_names=["x", "psi"], t_start=t_start, tol=tol, valid=valid, u_cmd=u_cmd, rule=rule, weighting=weighting)
    fast = M.summarize(t, e, u, **kw)
    ref = M.summarize_reference(t, e, u, **kw)
    assert "energy_commanded" in ref and "first_entry_all" in ref
    np.testing.assert_allclose(ref["energy_commanded"], 9.0 * ref["energy"], rtol=1e-12)
    assert list(fast) == list(ref)
    for k in ref:
        assert fast[k].shape == ref[k].shape == (4, 3), k
        np.testing.assert_allclose(fast[k], ref[k], rtol=1e-12, atol=0, equal_nan=True, err_msg=k)
    assert np.isinf(ref["settling_all"]).any() and np.isnan(ref["iae_x"]).any()  # the edge cases were exercised
