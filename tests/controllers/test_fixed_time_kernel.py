"""The compiled step of FixedTimeFTSMC equals its NumPy reference (`_step_reference`) to round-off.

Two controllers with the same parameters are driven over many steps with the same random
feedback (errors from 1e-4 to several units, so every branch of F, τ₃, the κ switch and the
ADS h(ξ) is taken, and commands saturate), one through `step` (the kernel), one through
`_step_reference`; commands, diagnostics and the states ξ, â must agree to ≤ 1e-12 relative
(they are bit-identical on this platform: the kernel performs the reference's operations in
its order). Batched runs use per-run parameter arrays of shape (B, 1) and (B,), as stacked
parameters of a merged batch arrive.
"""

from __future__ import annotations

import numpy as np
import pytest

from auvftc.controllers.fixed_time import TABLE_1, FixedTimeFTSMC
from auvftc.references import HydrothermalSurvey
from auvftc.rotations import body_to_inertial
from auvftc.simulation import Feedback
from auvftc.vehicle import load_vehicle

DT = 0.001
B = 7


@pytest.fixture(scope="module")
def torpedo():
    return load_vehicle("torpedo_70kg")


@pytest.fixture(scope="module")
def survey():
    return HydrothermalSurvey()


def _rel(a, b) -> float:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    assert a.shape == b.shape
    den = np.maximum(np.maximum(np.abs(a), np.abs(b)), 1e-300)
    d = np.where(a == b, 0.0, np.abs(a - b) / den)
    return float(np.max(d)) if d.size else 0.0


def _feedback(rng, ref, batch, with_H, n=6):
    scale = rng.choice([1e-4, 3e-3, 0.3, 2.0, 8.0])
    shp = batch + (6,)
    eta = np.asarray(ref.eta) + scale * rng.normal(0, [1.0, 1.0, 1.0, 0.05, 0.05, 0.3], shp)
    eta[..., 5] += rng.choice([0.0, 2 * np.pi, -4 * np.pi])  # yaw errors that need wrapping
    nu = scale * rng.normal(0, [0.5, 0.2, 0.2, 0.05, 0.05, 0.1], shp)
    H = rng.normal(0, 0.3, batch + (n,)) if with_H else None
    return Feedback(eta, nu, body_to_inertial(eta, nu), H)


def _stack_parameters(c: FixedTimeFTSMC, rng) -> None:
    """Per-run parameters on a built controller, as a merged batch stacks them ((B, 1) and (B,))."""
    col = lambda lo, hi: rng.uniform(lo, hi, (B, 1))  # noqa: E731
    sf = c.surface
    sf.r_1, sf.r_2, sf.epsilon_1 = col(0.3, 0.6), col(1.2, 1.6), col(0.005, 0.02)
    sf.r_0 = np.full((B, 1), 2.0)  # an exponent array of size > 1: NumPy takes pow, not x·x
    sf.l_1 = (2.0 - sf.r_1) * sf.epsilon_1 ** (sf.r_1 - 1.0)
    sf.l_2 = (sf.r_1 - 1.0) * sf.epsilon_1 ** (sf.r_1 - sf.r_0)
    c.reaching.lambda1, c.reaching.lambda2 = col(1.2, 1.6), col(0.5, 0.9)
    c._ads_exponents = (col(1.2, 1.6), col(0.5, 0.9))
    c.lambda_2 = rng.uniform(0.5, 0.9, B)
    c.k_A = rng.uniform(0.05, 0.2, B)
    c.epsilon_2 = 1.0 / (1.0 - c.k_A)
    c.varpi, c.mu_1, c.mu_2 = rng.uniform(0.3, 0.7, B), rng.uniform(1e-4, 2e-3, B), rng.uniform(2.0, 5.0, B)
    c.a_hat_0 = rng.uniform(0.5, 2.0, B)


def _pair(v, batch, rng, stacked, **kw):
    if batch:
        g = lambda name: np.asarray(TABLE_1[name])[list(v.dofs)] * rng.uniform(0.5, 2.0, batch + (v.n,))  # noqa: E731
        kw = dict(kw, beta_3=g("beta_3"), k_3=g("k_3"), k_5=g("k_5"), k_1=g("k_1"))
    pair = (FixedTimeFTSMC(v, DT, **kw), FixedTimeFTSMC(v, DT, **kw))
    if stacked:
        for c in pair:
            _stack_parameters(c, np.random.default_rng(99))
    return pair


def _drive(v, survey, batch, steps=400, seed=0, stacked=False, with_H=True, **kw):
    """Max relative difference kernel vs reference over `steps` steps (and how often the ADS h acted)."""
    rng = np.random.default_rng(seed)
    kern, ref_c = _pair(v, batch, rng, stacked, **kw)
    ref0 = survey(0.0)
    fb0 = _feedback(rng, ref0, batch, with_H, v.n)
    kern.reset(0.0, fb0, ref0)
    ref_c.reset(0.0, fb0, ref0)
    assert kern._kernel is not None
    worst, h_steps = 0.0, 0
    for k in range(steps):
        t = 0.37 * k
        ref = survey(t)
        fb = _feedback(rng, ref, batch, with_H, v.n)
        r_before = np.linalg.norm(ref_c.xi, axis=-1)
        u_k = kern.step(t, fb, ref)
        u_r = ref_c._step_reference(t, fb, ref)
        h_steps += bool(np.any(r_before >= ref_c.mu_1) and np.any(ref_c.diagnostics["delta_tau"]))
        dk, dr = kern.diagnostics, ref_c.diagnostics
        assert set(dk) == set(dr)
        worst = max(worst, _rel(u_k, u_r), _rel(kern.xi, ref_c.xi), _rel(kern.a_hat, ref_c.a_hat),
                    *(_rel(dk[name], dr[name]) for name in dr))
    return worst, h_steps


@pytest.mark.parametrize("kw", [{}, {"ads": False}, {"use_observer": False}, {"surface": "kappa-switched"},
                                {"ads_radial_clamp": False}])
def test_single_run_kernel_equals_reference(torpedo, survey, kw):
    worst, h_steps = _drive(torpedo, survey, (), **kw)
    assert worst <= 1e-12
    if kw.get("ads", True):
        assert h_steps > 20  # the h(ξ) branch of the ADS was exercised


def test_single_run_without_disturbance_estimate(torpedo, survey):
    worst, _ = _drive(torpedo, survey, (), with_H=False)
    assert worst <= 1e-12


@pytest.mark.parametrize("stacked", [False, True])
@pytest.mark.parametrize("kw", [{}, {"surface": "kappa-switched"}, {"ads": False}])
def test_batched_kernel_equals_reference(torpedo, survey, stacked, kw):
    worst, h_steps = _drive(torpedo, survey, (B,), steps=250, seed=3, stacked=stacked, **kw)
    assert worst <= 1e-12
    if kw.get("ads", True):
        assert h_steps > 20


def test_two_leading_batch_dimensions(torpedo, survey):
    worst, _ = _drive(torpedo, survey, (2, 3), steps=100, seed=5)
    assert worst <= 1e-12


@pytest.mark.parametrize("name", ["odin", "beaver2", "bluerov2_heavy"])
def test_other_vehicles(survey, name):
    """DOF subsets (x, y, ψ; ψ) and thruster matrices B ≠ I (4, 2 and 8 thrusters): the kernel
    selects, embeds, wraps, allocates and maps the excess back like the reference."""
    worst, _ = _drive(load_vehicle(name), survey, (), steps=200, seed=8)
    assert worst <= 1e-12
    worst, _ = _drive(load_vehicle(name), survey, (B,), steps=100, seed=9, stacked=True)
    assert worst <= 1e-12


def test_step_takes_the_compiled_path(torpedo, survey, monkeypatch):
    c = FixedTimeFTSMC(torpedo, DT)
    ref = survey(1.0)
    fb = _feedback(np.random.default_rng(1), ref, (), True)
    c.reset(0.0, fb, ref)

    def refuse(*a, **k):
        raise AssertionError("the reference path ran")

    monkeypatch.setattr(c, "_step_reference", refuse)
    for _ in range(3):
        c.step(1.0, fb, ref)


def test_uncovered_input_shape_falls_back_to_the_reference(torpedo, survey):
    """A reference sample with its own (1, 6) leading shape: the reference path broadcasts it."""
    rng = np.random.default_rng(2)
    ref = survey(3.0)
    ref2 = type(ref)(*(np.asarray(x)[None] if np.ndim(x) == 1 else x for x in ref))
    a, b = FixedTimeFTSMC(torpedo, DT), FixedTimeFTSMC(torpedo, DT)
    fb = _feedback(rng, ref, (B,), True)
    a.reset(0.0, fb, ref)
    b.reset(0.0, fb, ref)
    for _ in range(5):
        np.testing.assert_array_equal(a.step(3.0, fb, ref2), b._step_reference(3.0, fb, ref2))
        np.testing.assert_array_equal(a.xi, b.xi)
