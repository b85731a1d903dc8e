"""The compiled step of the RNN sliding-mode controllers equals its NumPy reference (`_step_reference`).

Two controllers built alike are driven with the same random feedback and references over many
periods, one through `step` (the kernel), one through `_step_reference`; commands, states,
diagnostics and the lumped estimate must agree to 1e-12 relative (they are bit-identical on
single runs: the kernel keeps NumPy's operation and summation order; batched, the reference's
einsum sums non-contiguous weight arrays in another order, so there the check is relative).
"""

from __future__ import annotations

import numpy as np
import pytest

from auvftc.controllers import rnn_smc_kernel
from auvftc.controllers.rnn_smc import RNNIntegralSMC, RNNModelInversionSMC
from auvftc.references import RefSample
from auvftc.rotations import body_to_inertial
from auvftc.simulation import Feedback
from auvftc.vehicle import load_vehicle

from _kernel_equality import close as _close  # noqa: E402

DT = 0.01


@pytest.fixture(scope="module")
def odin():
    return load_vehicle("odin")


def _inputs(rng, batch, scale):
    """Random feedback and reference samples: poses around a figure-8, large velocities so that
    some commands saturate and some do not."""
    eta = rng.normal(0.0, 1.0, batch + (6,)) * [1, 1, 0, 0, 0, 2]
    eta[..., 5] += rng.choice([0.0, 6.0, -6.0])  # angles off the [−π, π) branch too
    nu = rng.normal(0.0, scale, batch + (6,)) * [1, 1, 0, 0, 0, 1]
    fb = Feedback(eta, nu, body_to_inertial(eta, nu))
    r = RefSample(eta + rng.normal(0.0, 0.2, eta.shape), rng.normal(0.0, 0.5, eta.shape), rng.normal(0.0, 1.0, eta.shape))
    return fb, r



def _compare(make, batch, steps=150, seed=0, scale=0.3, exact=True):
    rng = np.random.default_rng(seed)
    kern, ref = make(), make()
    fb0, r0 = _inputs(rng, batch, scale)
    kern.reset(0.0, fb0, r0)
    ref.reset(0.0, fb0, r0)
    assert kern._kernel is not None, "the kernel does not cover this configuration"
    calls = []
    real = rnn_smc_kernel.rnn_smc_step
    worst = [0.0]
    try:
        rnn_smc_kernel.rnn_smc_step = lambda *a: (calls.append(1), real(*a))[1]
        for k in range(1, steps + 1):
            fb, r = _inputs(rng, batch, scale)
            t = k * DT
            u_k = kern.step(t, fb, r)
            u_r = ref._step_reference(t, fb, r)
            _close(u_k, u_r, "u", worst, exact)
            dk, dr = kern.diagnostics, ref.diagnostics
            assert list(dk) == list(dr)
            for name in dr:
                _close(dk[name], dr[name], name, worst, exact)
            _close(kern.lumped_estimate, ref.lumped_estimate, "lumped_estimate", worst, exact)
            _close(kern.h_hat, ref.h_hat, "h_hat", worst, exact)
            for a, b, name in zip(kern.network.weights, ref.network.weights, "W alpha beta gamma".split()):
                _close(a, b, name, worst, exact)
            _close(kern.network.Q_prev, ref.network.Q_prev, "Q_prev", worst, exact)
            _close(kern.surface.integral, np.broadcast_to(ref.surface.integral, kern.surface.integral.shape), "integral", worst, exact)
    finally:
        rnn_smc_kernel.rnn_smc_step = real
    assert len(calls) == steps  # every step went through the kernel
    assert np.all(np.isfinite(u_k))
    return worst[0], dr


CASES = {
    "001_adaptive_freeze": lambda v: RNNIntegralSMC(v, DT, freeze_under_saturation="all"),
    "001_known_bound": lambda v: RNNIntegralSMC(v, DT, robust="known_bound", phi=0.05),
    "001_linear_reaching_bound_leak": lambda v: RNNIntegralSMC(v, DT, reaching_exponent=1.0, h_bound=0.5, h_leakage=0.3,
                                                              Gamma_h=1e3, phi=0.001, freeze_under_saturation="robust"),
    "001_fast_power_paths": lambda v: RNNIntegralSMC(v, DT, reaching_exponent=0.5, h_exponent=2.0, phi=0.001,
                                                    freeze_under_saturation="all"),
    "000_b": lambda v: RNNModelInversionSMC(v, DT, h_bound=1.0),
    "000_a_sin_cos_pose": lambda v: RNNModelInversionSMC(v, DT, robust_reading="a", h_bound=0.2, nn_input="pose_velocity",
                                                         angle_input="sin_cos", saturation_aware=False, observer_feed="network"),
    "000_aware_weighted": lambda v: RNNModelInversionSMC(v, DT, allocation_weights=[1.0, 2.0, 0.5, 1.5], reference_model=False,
                                                         h_bound=2.0),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_single_run_kernel_equals_reference(odin, case):
    worst, diag = _compare(lambda: CASES[case](odin), ())
    assert diag["saturated"].shape == ()


@pytest.mark.parametrize("case", ["001_adaptive_freeze", "001_known_bound", "000_b"])
def test_batched_kernel_equals_reference_with_per_run_parameters(odin, case):
    B = 7
    rng = np.random.default_rng(3)
    lam = np.repeat(rng.uniform(2.0, 6.0, (B, 1)), 3, axis=1)  # per-run parameters
    k = rng.uniform(1.0, 8.0, (B, 3))
    rate = rng.uniform(0.1, 2.0, B)
    if case.startswith("001"):
        make = lambda: RNNIntegralSMC(odin, DT, Lambda=lam, k=k, Gamma_W=rate, freeze_under_saturation="all",
                                      robust=("known_bound" if "known" in case else "adaptive"), phi=0.02)
    else:
        make = lambda: RNNModelInversionSMC(odin, DT, Lambda=lam, k=k, lambda_alpha=rate, h_bound=1.0)
    # (bit for bit up to the summation order: np.einsum sums the reference's non-contiguous
    # batched weights in another order than a single run's, a last-bit difference that the
    # random, non-converging inputs of this test then carry along)
    worst, diag = _compare(make, (B,), steps=30, seed=5, exact=False)
    assert diag["s"].shape == (B, 3) and diag["norm_W"].shape == (B,)
    sat = diag["saturated"]
    assert sat.shape == (B,)


def test_batched_freeze_acts_per_run(odin):
    """Runs on their reference (small commands) and far from it (saturating) in one batch: the
    weights freeze only in the saturated runs, as in the reference."""
    rng = np.random.default_rng(11)
    make = lambda: RNNIntegralSMC(odin, DT, freeze_under_saturation="all", reference_model=False)
    a, b = make(), make()
    fb, r = _inputs(rng, (6,), 0.3)
    near = np.arange(6) < 3
    small = 1e-3 * rng.normal(size=fb.eta.shape)
    r = RefSample(np.where(near[:, None], fb.eta + small, r.eta), np.where(near[:, None], fb.eta_dot, r.eta_dot), r.eta_ddot * 0.0)
    a.reset(0.0, fb, r)
    b.reset(0.0, fb, r)
    W0 = np.array(a.network.weights.W)
    worst = [0.0]
    for k in range(1, 6):
        u = a.step(k * DT, fb, r)
        _close(u, b._step_reference(k * DT, fb, r), "u", worst, False)
    sat = a.diagnostics["saturated"]
    np.testing.assert_array_equal(sat, b.diagnostics["saturated"])
    assert np.any(sat == 1.0) and np.any(sat == 0.0)
    frozen = sat == 1.0
    np.testing.assert_array_equal(a.network.weights.W[frozen], W0[frozen])
    assert not np.array_equal(a.network.weights.W[~frozen], W0[~frozen])
    _close(a.network.weights.W, b.network.weights.W, "W", worst, False)


def test_inputs_the_kernel_does_not_cover_fall_back_to_the_reference(odin):
    """A feedback batch larger than the controller's: the reference broadcasts, the kernel is skipped."""
    rng = np.random.default_rng(2)
    a, b = RNNIntegralSMC(odin, DT), RNNIntegralSMC(odin, DT)
    fb, r = _inputs(rng, (), 0.3)
    a.reset(0.0, fb, r)
    b.reset(0.0, fb, r)
    fb2, r2 = _inputs(rng, (2,), 0.3)
    r2 = RefSample(r.eta, r.eta_dot, r.eta_ddot)
    calls = []
    real = rnn_smc_kernel.rnn_smc_step
    try:
        rnn_smc_kernel.rnn_smc_step = lambda *x: (calls.append(1), real(*x))[1]
        np.testing.assert_array_equal(a.step(DT, fb2, r2), b._step_reference(DT, fb2, r2))
        # the states now carry the larger batch: the reference keeps going
        np.testing.assert_array_equal(a.step(2 * DT, fb, r), b._step_reference(2 * DT, fb, r))
    finally:
        rnn_smc_kernel.rnn_smc_step = real
    assert calls == []


def test_per_run_exponents_of_a_merged_batch(odin):
    """Exponents stacked per run, (B, 1) as `scenario.batch` merges them: NumPy's pow for every run
    (2.0 and 0.5 included, which a scalar exponent would send to x·x and √x)."""
    B = 4
    expo = np.array([[2.4], [2.0], [0.5], [3.0]])
    alpha = np.array([[5 / 7], [0.5], [0.9], [0.6]])

    def make():
        c = RNNIntegralSMC(odin, DT, phi=0.001, freeze_under_saturation="all")
        c.h_exponent = expo
        c.reaching.alpha = alpha
        return c
    _compare(make, (B,), steps=30, seed=8, exact=False)
