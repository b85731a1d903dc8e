"""Tests for auvftc.environment: Gauss–Markov statistics and exactness, currents'
direction, pulse edges, sinusoids, the plume force, tabulated forces,
composition and batching, and parameter validation."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from auvftc.environment import (
    TORPEDO_SURVEY_SINUSOIDS,
    ConstantCurrent,
    Environment,
    GaussMarkovCurrent,
    PlumeDisturbance,
    PulseDisturbance,
    SinusoidalDisturbance,
    TabulatedDisturbance,
    current_direction,
)
from auvftc.rotations import rotation

# [002] Eq. (22) values: mu = 3, omega with mean -0.8 and variance (intensity) 0.5
MU, W_MEAN, W_VAR = 3.0, -0.8, 0.5
Z = 5.0  # z-score of every statistical tolerance below (fixed seeds; ~6e-7 two-sided per check)


def run_gm(current, h, n, batch=(8,), seed=2024, burn=0):
    """Samples (n, *batch) of the amplitude at t = (burn + 1) h, ..., (burn + n) h."""
    current.reset(0.0, np.random.default_rng(seed), batch)
    for k in range(1, burn + 1):
        current.sample(k * h)
    out = np.empty((n,) + tuple(batch))
    for k in range(n):
        current.sample((burn + 1 + k) * h)
        out[k] = current.magnitude
    return out


def lag1(x):
    """Lag-one sample autocorrelation of each column of x (n, m)."""
    d = x - x.mean(axis=0)
    return np.sum(d[1:] * d[:-1], axis=0) / np.sum(d * d, axis=0)


# --------------------------------------------------------------------------
# Gauss–Markov current
# --------------------------------------------------------------------------


@pytest.mark.parametrize("h", [0.01, 0.1])
def test_gauss_markov_continuous_stationary_statistics(h):
    """Mean w_mean/mu, variance w_variance/(2 mu) and lag-1 correlation e^{-mu h}, for any step.

    Tolerances come from the AR(1) structure of the samples (rho = e^{-mu h}):
    Var(mean) = s2 (1 + rho) / ((1 - rho) N), Var(s^2) = 2 s2^2 (1 + rho^2) / ((1 - rho^2) N),
    Var(r1) = (1 - rho^2) / n per stream (Bartlett).
    """
    gm = GaussMarkovCurrent(MU, W_MEAN, W_VAR)
    n, m = 25_000, 8  # 200k samples in 8 independent streams
    burn = int(math.ceil(5.0 / (MU * h)))
    x = run_gm(gm, h, n, batch=(m,), burn=burn)
    mean, var = W_MEAN / MU, W_VAR / (2 * MU)
    assert gm.stationary_mean == pytest.approx(mean) and gm.stationary_variance == pytest.approx(var)
    rho = math.exp(-MU * h)
    N = n * m
    se_mean = math.sqrt(var * (1 + rho) / ((1 - rho) * N))
    se_var = var * math.sqrt(2 * (1 + rho**2) / ((1 - rho**2) * N))
    assert abs(x.mean() - mean) < Z * se_mean
    assert abs(x.var() - var) < Z * se_var
    r1 = lag1(x).mean()
    se_r1 = math.sqrt((1 - rho**2) / N)
    assert abs(r1 - rho) < Z * se_r1 + 2.0 / n  # + small-sample bias O((1 + 4 rho) / n)


def test_gauss_markov_continuous_innovations_are_exact():
    """x_{k+1} - E[x_{k+1} | x_k] is iid N(0, q (1 - e^{-2 mu h}) / (2 mu)) and independent across runs."""
    h, n, m = 0.05, 20_000, 4
    gm = GaussMarkovCurrent(MU, W_MEAN, W_VAR)
    x = run_gm(gm, h, n, batch=(m,), seed=7)
    a = math.exp(-MU * h)
    e = x[1:] - a * x[:-1] - (1 - a) * W_MEAN / MU
    s2 = W_VAR * (1 - math.exp(-2 * MU * h)) / (2 * MU)
    N = e.shape[0]
    np.testing.assert_array_less(np.abs(e.mean(axis=0)), Z * math.sqrt(s2 / N))
    np.testing.assert_array_less(np.abs(e.var(axis=0) / s2 - 1), Z * math.sqrt(2 / N))
    c = np.corrcoef(e.T)  # 4 streams: pairwise correlation of innovations ~ N(0, 1/N)
    off = c[~np.eye(m, dtype=bool)]
    assert np.all(np.abs(off) < Z / math.sqrt(N))
    np.testing.assert_array_less(np.abs(lag1(e)), Z / math.sqrt(N))  # white in time


def test_gauss_markov_per_step_is_euler_and_step_dependent():
    """The literal Euler reading: mean w_mean/mu, variance h q/(2 mu - mu^2 h), lag-1 = 1 - mu h."""
    h, n, m = 0.1, 20_000, 8
    gm = GaussMarkovCurrent(MU, W_MEAN, W_VAR, noise="per_step")
    x = run_gm(gm, h, n, batch=(m,), burn=100)
    var = h * W_VAR / (2 * MU - MU**2 * h)
    rho = 1 - MU * h
    N = n * m
    assert abs(x.mean() - W_MEAN / MU) < Z * math.sqrt(var * (1 + rho) / ((1 - rho) * N))
    assert abs(x.var() - var) < Z * var * math.sqrt(2 * (1 + rho**2) / ((1 - rho**2) * N))
    assert abs(lag1(x).mean() - rho) < Z * math.sqrt((1 - rho**2) / N) + 2.0 / n
    # far from the continuous-time variance q / (2 mu) at this step
    assert x.var() < 0.5 * gm.stationary_variance


@settings(max_examples=40, deadline=None)
@given(
    v0=st.floats(-2.0, 2.0),
    steps=st.lists(st.floats(1e-3, 0.7), min_size=1, max_size=15),
)
def test_gauss_markov_noise_free_follows_exact_solution(v0, steps):
    """With q = 0, V(t) = m/mu + (v0 - m/mu) e^{-mu (t - t0)} for any call pattern."""
    gm = GaussMarkovCurrent(MU, W_MEAN, 0.0, v0=v0)
    t0 = 1.5
    gm.reset(t0, np.random.default_rng(0))
    t = t0
    for h in steps:
        t += h
        v = gm.sample(t)
        expect = W_MEAN / MU + (v0 - W_MEAN / MU) * math.exp(-MU * (t - t0))
        np.testing.assert_allclose(v, [expect, 0.0, 0.0], rtol=1e-12, atol=1e-13)


def test_gauss_markov_default_v0_is_stationary_mean_and_reset_time():
    gm = GaussMarkovCurrent(MU, W_MEAN, W_VAR, beta=math.pi / 2)
    gm.reset(3.0, np.random.default_rng(0), (2,))
    np.testing.assert_allclose(gm.sample(3.0), [[0.0, W_MEAN / MU, 0.0]] * 2, atol=1e-15)


@pytest.mark.parametrize("noise", ["continuous", "per_step"])
def test_gauss_markov_clamping_keeps_bounds(noise):
    gm = GaussMarkovCurrent(1.0, 0.0, 50.0, v_min=-0.3, v_max=0.2, noise=noise)
    assert gm.v0 == 0.0
    x = run_gm(gm, 0.1, 2000, batch=(5,))
    assert x.min() >= -0.3 and x.max() <= 0.2
    assert np.any(x == -0.3) and np.any(x == 0.2)  # the bounds are actually reached
    # default v0 = stationary mean clamped into the bounds
    assert GaussMarkovCurrent(MU, W_MEAN, W_VAR, v_min=0.1, v_max=1.0).v0 == 0.1


def test_gauss_markov_seeds_and_batch_streams():
    def seq(seed, batch=(4,)):
        gm = GaussMarkovCurrent(MU, W_MEAN, W_VAR, direction_sigma=0.1, direction_tau=5.0)
        gm.reset(0.0, np.random.default_rng(seed), batch)
        return np.stack([gm.sample(0.1 * k) for k in range(1, 200)])

    a, b, c = seq(11), seq(11), seq(12)
    np.testing.assert_array_equal(a, b)
    assert not np.allclose(a, c)
    assert a.shape == (199, 4, 3)
    # the four runs are different streams
    for i in range(4):
        for j in range(i):
            assert not np.allclose(a[:, i], a[:, j])


def test_gauss_markov_uses_only_the_given_generator():
    np.random.seed(0)
    state = np.random.get_state()
    gm = GaussMarkovCurrent(MU, W_MEAN, W_VAR)
    gm.reset(0.0, np.random.default_rng(5))
    first = [gm.sample(0.1 * k).copy() for k in range(1, 20)]
    after = np.random.get_state()
    assert state[0] == after[0] and np.array_equal(state[1], after[1]) and state[2:] == after[2:]
    np.random.seed(123)  # global seeding must not matter
    gm.reset(0.0, np.random.default_rng(5))
    second = [gm.sample(0.1 * k).copy() for k in range(1, 20)]
    np.testing.assert_array_equal(first, second)


def test_gauss_markov_time_contract():
    gm = GaussMarkovCurrent(MU, W_MEAN, W_VAR)
    with pytest.raises(RuntimeError):
        gm.sample(0.0)
    with pytest.raises(ValueError, match="^rng:"):
        gm.reset(0.0, 42)
    gm.reset(0.0, np.random.default_rng(1), (3,))
    v1 = gm.sample(0.5)
    np.testing.assert_array_equal(gm.sample(0.5), v1)  # repeated t: same value, no draw
    v2 = gm.sample(0.6)
    assert not np.allclose(v1, v2)
    with pytest.raises(ValueError, match="^t:"):
        gm.sample(0.55)
    assert gm.sample(0.6, np.zeros((3, 6))).shape == (3, 3)


def test_gauss_markov_direction_process():
    """|v_c| = |V_c| always; beta is stationary N(beta, sigma^2); sigma = 0 keeps it fixed."""
    sigma, tau, m = 0.2, 4.0, 4000
    gm = GaussMarkovCurrent(MU, W_MEAN, W_VAR, beta=0.5, direction_sigma=sigma, direction_tau=tau)
    gm.reset(0.0, np.random.default_rng(3), (m,))
    for k in range(1, 21):  # 20 time constants: stationary
        vc = gm.sample(k * tau)
    np.testing.assert_allclose(np.linalg.norm(vc, axis=-1), np.abs(gm.magnitude), rtol=1e-12)
    beta = gm.direction
    assert abs(beta.mean() - 0.5) < Z * sigma / math.sqrt(m)
    assert abs(beta.std() / sigma - 1) < Z * math.sqrt(1 / (2 * m))

    fixed = GaussMarkovCurrent(MU, W_MEAN, W_VAR, alpha=math.pi / 4, beta=math.pi / 6)
    fixed.reset(0.0, np.random.default_rng(3), (5,))
    for k in range(1, 30):
        vc = fixed.sample(0.1 * k)
        unit = vc / fixed.magnitude[:, None]
        np.testing.assert_allclose(unit, np.broadcast_to(current_direction(math.pi / 4, math.pi / 6), (5, 3)))


# --------------------------------------------------------------------------
# constant current and direction convention ([002] Eq. (21))
# --------------------------------------------------------------------------


@pytest.mark.parametrize(
    "alpha, beta, expect",
    [
        (0.0, 0.0, [1.0, 0.0, 0.0]),
        (0.0, math.pi / 2, [0.0, 1.0, 0.0]),
        (math.pi / 2, 0.0, [0.0, 0.0, 1.0]),
        (0.0, math.pi / 4, [math.sqrt(0.5), math.sqrt(0.5), 0.0]),  # [000]: horizontal, pi/4
        # [002]: alpha = pi/4, beta = pi/6 -> [cos45 cos30, sin30, sin45 cos30]
        (math.pi / 4, math.pi / 6, [math.sqrt(0.5) * math.sqrt(3) / 2, 0.5, math.sqrt(0.5) * math.sqrt(3) / 2]),
    ],
)
def test_constant_current_hand_values(alpha, beta, expect):
    c = ConstantCurrent(0.7, alpha, beta)
    np.testing.assert_allclose(c.sample(0.0), 0.7 * np.array(expect), atol=1e-15)
    c.reset(0.0, None, (2,))
    assert c.sample(5.0).shape == (2, 3)
    assert c.sample(5.0, np.zeros((3, 2, 6))).shape == (3, 2, 3)


@given(st.floats(-3, 3), st.floats(-7, 7), st.floats(-7, 7))
def test_current_magnitude_is_speed(speed, alpha, beta):
    v = ConstantCurrent(speed, alpha, beta).sample(1.0)
    assert np.linalg.norm(v) == pytest.approx(abs(speed), rel=1e-12, abs=1e-15)


# --------------------------------------------------------------------------
# pulse ([003])
# --------------------------------------------------------------------------


@pytest.mark.parametrize("duration", [0.2, 3.0])
def test_pulse_edges(duration):
    f = [10.0, 10.0, 0, 0, 0, 0]
    p = PulseDisturbance(f, start=87.0, duration=duration)
    assert p.onset == 87.0 and p.end == pytest.approx(87.0 + duration)
    np.testing.assert_array_equal(p.sample(87.0), f)
    np.testing.assert_array_equal(p.sample(87.0 - 1e-6), np.zeros(6))
    np.testing.assert_array_equal(p.sample(87.0 + duration - 1e-6), f)
    np.testing.assert_array_equal(p.sample(87.0 + duration), np.zeros(6))
    for dt in (0.1, 0.01):  # on a control grid t_k = k dt the pulse lasts duration / dt samples
        grid = np.arange(int(round(100 / dt))) * dt
        n_on = sum(p.active(t) for t in grid)
        assert n_on == round(duration / dt)


@given(t=st.floats(0.0, 10.0), start=st.floats(0.0, 5.0), duration=st.floats(0.01, 5.0))
def test_pulse_is_indicator(t, start, duration):
    p = PulseDisturbance([1, 2, 3, 4, 5, 6], start, duration)
    if min(abs(t - start), abs(t - start - duration)) > 1e-6:
        on = start <= t < start + duration
        np.testing.assert_array_equal(p.sample(t), np.arange(1, 7) * on)


# --------------------------------------------------------------------------
# sinusoids ([004] §2.3)
# --------------------------------------------------------------------------


@pytest.mark.parametrize("t", [0.0, 7.3, 41.0])
def test_paper004_sinusoids_hand_values(t):
    d = SinusoidalDisturbance(**TORPEDO_SURVEY_SINUSOIDS)
    expect = [
        4 + 3 * math.sin(0.3 * t),
        5 * math.sin(0.2 * t),
        2 + 4 * math.sin(0.1 * t),
        3 + 2 * math.cos(0.1 * t),
        4 * math.cos(0.2 * t),
        4 + math.cos(0.3 * t),
    ]
    np.testing.assert_allclose(d.sample(t), expect, rtol=1e-13, atol=1e-13)


def test_sum_of_sinusoids_and_batch():
    d = SinusoidalDisturbance(
        amplitude=[[1, 0, 0, 0, 0, 2], [0.5, 0, 0, 0, 0, 0]],
        omega=[[1, 0, 0, 0, 0, 3], [2, 0, 0, 0, 0, 0]],
        phase=[0, 0, 0, 0, 0, 0.25],
        offset=[0, 1, 0, 0, 0, 0],
    )
    t = 0.8
    tau = d.sample(t)
    assert tau[0] == pytest.approx(math.sin(t) + 0.5 * math.sin(2 * t))
    assert tau[1] == pytest.approx(1.0)
    assert tau[5] == pytest.approx(2 * math.sin(3 * t + 0.25))
    d.reset(0.0, None, (3,))
    assert d.sample(t).shape == (3, 6)


def test_sinusoid_inertial_frame_maps_with_jacobian_transpose():
    d = SinusoidalDisturbance(amplitude=[0] * 6, omega=[0] * 6, offset=[5, 0, 0, 0, 0, 1], frame="inertial")
    eta = np.array([[0, 0, 0, 0, 0, math.pi / 2], [0, 0, 0, 0, 0, 0]], dtype=float)
    tau = d.sample(0.0, eta)
    # heading east: a northward earth force is a force to port (-y body); T = I at phi = theta = 0
    np.testing.assert_allclose(tau[0], [0, -5, 0, 0, 0, 1], atol=1e-14)
    np.testing.assert_allclose(tau[1], [5, 0, 0, 0, 0, 1], atol=1e-14)
    with pytest.raises(ValueError, match="^eta:"):
        d.sample(0.0)


# --------------------------------------------------------------------------
# hydrothermal plume ([004] Eq. (88), note (R7))
# --------------------------------------------------------------------------

XC, YC, ZC = 210.54724, 19.00057, 57.3737


def test_plume_hand_values():
    p = PlumeDisturbance()
    assert (p.force, p.diameter, p.x_c, p.y_c, p.z_c) == (20.0, 30.0, XC, YC, ZC)
    # at (xc + 6, yc + 8, zc): L1 = 10, |f| = 20 (30 - 10)/30 = 40/3, towards the vent axis
    eta = np.array([XC + 6, YC + 8, ZC, 0, 0, 0])
    mag = 20 * (30 - 10) / 30
    f = mag * np.array([-0.6, -0.8, 0.0])
    np.testing.assert_allclose(p.sample(0.0, eta), [*f, 0, 0, 0], atol=1e-12)
    # heading east (psi = pi/2): body = R^T f = [f_y, -f_x, 0]
    eta_e = eta.copy()
    eta_e[5] = math.pi / 2
    np.testing.assert_allclose(p.sample(0.0, eta_e), [f[1], -f[0], 0, 0, 0, 0], atol=1e-12)
    # 20 m above the vent: L1 = sqrt(500), the force stays horizontal
    eta_up = eta + np.array([0, 0, 20, 0, 0, 0])
    mag_up = 20 * (30 - math.sqrt(500)) / 30
    np.testing.assert_allclose(p.sample(0.0, eta_up)[:3], mag_up * np.array([-0.6, -0.8, 0]), atol=1e-12)


def test_plume_zero_outside_and_below():
    p = PlumeDisturbance()
    far = np.array([XC + 18, YC + 24.01, ZC + 0.1, 0, 0, 0])  # L1 just above 30 m
    np.testing.assert_array_equal(p.sample(0.0, far), np.zeros(6))
    edge = np.array([XC + 18, YC + 24, ZC, 0, 0, 0])  # L1 = 30: continuous, zero
    np.testing.assert_allclose(p.sample(0.0, edge), np.zeros(6), atol=1e-12)
    below = np.array([XC + 6, YC + 8, ZC - 1, 0, 0, 0])  # inside the sphere but below the vent
    np.testing.assert_array_equal(p.sample(0.0, below), np.zeros(6))
    assert np.linalg.norm(PlumeDisturbance(above_only=False).sample(0.0, below)) > 0
    # NED depth numbers: "above" means z <= z_c
    assert np.linalg.norm(PlumeDisturbance(z_axis="down").sample(0.0, below)) > 0
    np.testing.assert_array_equal(p.sample(0.0, np.array([XC, YC, ZC + 5, 0, 0, 0])), np.zeros(6))  # on the axis


@settings(max_examples=100)
@given(
    dx=st.floats(-40, 40),
    dy=st.floats(-40, 40),
    dz=st.floats(-40, 40),
    angles=st.lists(st.floats(-1.2, 1.2), min_size=3, max_size=3),
)
def test_plume_properties(dx, dy, dz, angles):
    p = PlumeDisturbance()
    eta = np.array([XC + dx, YC + dy, ZC + dz, *angles])
    tau = p.sample(0.0, eta)
    dx, dy, dz = eta[:3] - [XC, YC, ZC]  # offsets as represented after rounding
    L1 = math.sqrt(dx * dx + dy * dy + dz * dz)
    f = p.inertial_force(eta)
    assert f[2] == 0.0
    np.testing.assert_allclose(tau[:3], rotation(eta).T @ f, atol=1e-12)  # J^T on a pure force
    np.testing.assert_array_equal(tau[3:], 0.0)
    expect = 20 * (30 - L1) / 30 if (L1 <= 30 and dz >= 0 and math.hypot(dx, dy) > 0) else 0.0
    assert np.linalg.norm(tau) == pytest.approx(expect, abs=1e-9)
    if expect > 0:  # pointing towards the vent axis
        assert f[0] * dx + f[1] * dy < 0


def test_plume_batched_positions():
    p = PlumeDisturbance()
    eta = np.zeros((2, 3, 6))
    eta[..., 0], eta[..., 1], eta[..., 2] = XC + 6, YC + 8, ZC
    eta[1, :, 0] = 0.0  # far away
    tau = p.sample(0.0, eta)
    assert tau.shape == (2, 3, 6)
    assert np.all(np.linalg.norm(tau[0], axis=-1) > 13) and np.all(tau[1] == 0)


# --------------------------------------------------------------------------
# tabulated
# --------------------------------------------------------------------------


@pytest.fixture
def table(tmp_path):
    path = tmp_path / "dist.csv"
    path.write_text("t,X,Y,Z,K,M,N,note\n0,0,1,2,3,4,5,a\n1,10,1,2,3,4,5,b\n3,30,-1,2,3,4,5,c\n")
    return str(path)


def test_tabulated_linear(table):
    d = TabulatedDisturbance(table)
    assert (d.onset, d.end) == (0.0, 3.0)
    np.testing.assert_allclose(d.sample(0.0), [0, 1, 2, 3, 4, 5])
    np.testing.assert_allclose(d.sample(1.0), [10, 1, 2, 3, 4, 5])
    np.testing.assert_allclose(d.sample(3.0), [30, -1, 2, 3, 4, 5])
    np.testing.assert_allclose(d.sample(0.25), [2.5, 1, 2, 3, 4, 5])
    np.testing.assert_allclose(d.sample(2.0), [20, 0, 2, 3, 4, 5])  # halfway between rows 1 and 3
    np.testing.assert_array_equal(d.sample(3.5), np.zeros(6))
    np.testing.assert_array_equal(d.sample(-0.5), np.zeros(6))
    d.reset(0.0, None, (4,))
    assert d.sample(2.0, np.zeros(6)).shape == (4, 6)


def test_tabulated_previous_and_hold(table):
    d = TabulatedDisturbance(table, interpolation="previous", outside="hold")
    np.testing.assert_allclose(d.sample(0.999), [0, 1, 2, 3, 4, 5])
    np.testing.assert_allclose(d.sample(1.0), [10, 1, 2, 3, 4, 5])
    np.testing.assert_allclose(d.sample(2.9), [10, 1, 2, 3, 4, 5])
    np.testing.assert_allclose(d.sample(3.0), [30, -1, 2, 3, 4, 5])
    np.testing.assert_allclose(d.sample(9.0), [30, -1, 2, 3, 4, 5])
    np.testing.assert_allclose(d.sample(-1.0), [0, 1, 2, 3, 4, 5])


def test_tabulated_custom_columns_and_errors(tmp_path, table):
    path = tmp_path / "named.csv"
    path.write_text("t,fx,fy,fz,mx,my,mz\n0,1,0,0,0,0,0\n2,3,0,0,0,0,0\n")
    d = TabulatedDisturbance(str(path), columns=["fx", "fy", "fz", "mx", "my", "mz"])
    assert d.sample(1.0)[0] == pytest.approx(2.0)
    with pytest.raises(ValueError, match="^columns:"):
        TabulatedDisturbance(str(path))  # no X..N columns
    bad = tmp_path / "bad.csv"
    bad.write_text("t,X,Y,Z,K,M,N\n0,0,0,0,0,0,0\n0,1,0,0,0,0,0\n")
    with pytest.raises(ValueError, match="^path:"):
        TabulatedDisturbance(str(bad))
    with pytest.raises(ValueError, match="^path:"):
        TabulatedDisturbance(str(tmp_path / "missing.csv"))


# --------------------------------------------------------------------------
# composition
# --------------------------------------------------------------------------


def test_environment_composition_and_shapes():
    pulse = PulseDisturbance([10, 10, 0, 0, 0, 0], 1.0, 0.5)
    sines = SinusoidalDisturbance(**TORPEDO_SURVEY_SINUSOIDS)
    env = Environment(ConstantCurrent(0.3, beta=math.pi / 2), [pulse, sines])
    env.reset(0.0, np.random.default_rng(0), (4,))
    vc, tau = env.sample(1.2, np.zeros(6))
    assert vc.shape == (4, 3) and tau.shape == (4, 6)
    np.testing.assert_allclose(vc, [[0, 0.3, 0]] * 4, atol=1e-15)
    np.testing.assert_allclose(tau, np.broadcast_to(pulse.sample(1.2) + sines.sample(1.2), (4, 6)))
    vc, tau = env.sample(2.0, np.zeros((4, 6)))
    np.testing.assert_allclose(tau[0], sines.value(2.0))  # pulse over
    with pytest.raises(ValueError, match="^t:"):
        env.sample(1.9, np.zeros(6))
    with pytest.raises(ValueError, match="^eta:"):
        env.sample(2.0, np.zeros((3, 6)))

    empty = Environment()
    empty.reset(0.0, None, ())
    vc, tau = empty.sample(0.0, np.zeros((5, 6)))
    assert vc.shape == (5, 3) and tau.shape == (5, 6) and not vc.any() and not tau.any()


def test_environment_gauss_markov_repeated_time_and_reset():
    env = Environment(GaussMarkovCurrent(MU, W_MEAN, W_VAR), [PlumeDisturbance()])
    env.reset(0.0, np.random.default_rng(9), (2,))
    eta = np.tile([XC + 6, YC + 8, ZC, 0, 0, 0], (2, 1))
    a = env.sample(0.1, eta)
    b = env.sample(0.1, eta)
    np.testing.assert_array_equal(a[0], b[0])
    np.testing.assert_array_equal(a[1], b[1])
    c = [env.sample(0.1 * k, eta)[0] for k in range(2, 10)]
    env.reset(0.0, np.random.default_rng(9), (2,))
    env.sample(0.1, eta)
    d = [env.sample(0.1 * k, eta)[0] for k in range(2, 10)]
    np.testing.assert_array_equal(c, d)


# --------------------------------------------------------------------------
# validation and schema
# --------------------------------------------------------------------------

GOOD_SINE = dict(amplitude=[1.0] * 6, omega=[1.0] * 6)


@pytest.mark.parametrize(
    "cls, kwargs, name",
    [
        (GaussMarkovCurrent, dict(mu=0.0, w_mean=0.0, w_variance=1.0), "mu"),
        (GaussMarkovCurrent, dict(mu=-1.0, w_mean=0.0, w_variance=1.0), "mu"),
        (GaussMarkovCurrent, dict(mu=3.0, w_mean=0.0, w_variance=-1.0), "w_variance"),
        (GaussMarkovCurrent, dict(mu=3.0, w_mean=float("nan"), w_variance=1.0), "w_mean"),
        (GaussMarkovCurrent, dict(mu=3.0, w_mean=0.0, w_variance=1.0, v_min=1.0, v_max=0.0), "v_min"),
        (GaussMarkovCurrent, dict(mu=3.0, w_mean=0.0, w_variance=1.0, v0=2.0, v_max=1.0), "v0"),
        (GaussMarkovCurrent, dict(mu=3.0, w_mean=0.0, w_variance=1.0, noise="euler"), "noise"),
        (GaussMarkovCurrent, dict(mu=3.0, w_mean=0.0, w_variance=1.0, direction_sigma=-0.1), "direction_sigma"),
        (GaussMarkovCurrent, dict(mu=3.0, w_mean=0.0, w_variance=1.0, direction_tau=0.0), "direction_tau"),
        (ConstantCurrent, dict(speed=float("inf")), "speed"),
        (ConstantCurrent, dict(speed=1.0, alpha="north"), "alpha"),
        (PulseDisturbance, dict(force=[1.0] * 6, start=0.0, duration=0.0), "duration"),
        (PulseDisturbance, dict(force=[1.0] * 6, start=0.0, duration=-1.0), "duration"),
        (PulseDisturbance, dict(force=[1.0] * 5, start=0.0, duration=1.0), "force"),
        (SinusoidalDisturbance, dict(amplitude=[1.0] * 5, omega=[1.0] * 6), "amplitude"),
        (SinusoidalDisturbance, dict(amplitude=[[1.0] * 6] * 2, omega=[[1.0] * 6] * 3), "omega"),
        (SinusoidalDisturbance, dict(amplitude=[1.0] * 6, omega=[-1.0] * 6), "omega"),
        (SinusoidalDisturbance, dict(GOOD_SINE, phase=[0.0] * 7), "phase"),
        (SinusoidalDisturbance, dict(GOOD_SINE, offset=[0.0] * 3), "offset"),
        (SinusoidalDisturbance, dict(GOOD_SINE, frame="ned"), "frame"),
        (PlumeDisturbance, dict(diameter=0.0), "diameter"),
        (PlumeDisturbance, dict(force=-1.0), "force"),
        (PlumeDisturbance, dict(z_axis="sideways"), "z_axis"),
    ],
)
def test_bad_parameters_name_the_parameter(cls, kwargs, name):
    with pytest.raises(ValueError) as info:
        cls(**kwargs)
    msg = str(info.value)
    assert msg.startswith(f"{name}:") and "\n" not in msg


def test_tabulated_bad_options(table):
    with pytest.raises(ValueError, match="^columns:"):
        TabulatedDisturbance(table, columns=["X", "Y", "Z", "K", "M"])
    with pytest.raises(ValueError, match="^interpolation:"):
        TabulatedDisturbance(table, interpolation="cubic")
    with pytest.raises(ValueError, match="^outside:"):
        TabulatedDisturbance(table, outside="extrapolate")


def test_w_variance_message():
    with pytest.raises(ValueError, match=r"^w_variance: must be ≥ 0, got -1$"):
        GaussMarkovCurrent(mu=3, w_mean=0, w_variance=-1)


@pytest.mark.parametrize(
    "cls, params",
    [
        (ConstantCurrent, dict(speed=0.5, alpha=0.1)),
        (GaussMarkovCurrent, dict(mu=3, w_mean=-0.8, w_variance=0.5, v_min=-1, noise="per_step")),
        (SinusoidalDisturbance, dict(amplitude=[[1, 2, 3, 4, 5, 6]] * 2, omega=[1] * 6, frame="inertial")),
        (PulseDisturbance, dict(force=[10, 10, 0, 0, 0, 0], start=87, duration=0.2)),
        (PlumeDisturbance, dict(z_axis="down")),
    ],
)
def test_schema_derives_from_signature(cls, params):
    """The scenario registry builds a schema from each __init__ and the validated kwargs construct the class."""
    from auvftc.scenario.registry import Registry

    reg = Registry("environment-test")
    reg.add("x", cls)
    kwargs = reg.validate("x", params)
    assert isinstance(cls(**kwargs), cls)
