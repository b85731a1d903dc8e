"""Seed 004's FTFTARSMC (controllers/fixed_time.py) and its ablations CWA / CWO on the 70 kg torpedo."""

from __future__ import annotations

import time

import numpy as np
import pytest

from auvftc.controllers.fixed_time import (
    TABLE_1,
    FixedTimeFTSMC,
    ads_c,
    ads_h,
    ads_rate,
    tau3_acceleration,
    theorem3_conditions,
)
from auvftc.observers.base import nominal_acceleration
from auvftc.references import HydrothermalSurvey
from auvftc.rotations import body_to_inertial, jacobian, jacobian_dot
from auvftc.actuators import Actuators
from auvftc.simulation import Feedback, Timing, run_loop
from auvftc.vehicle import load_vehicle

DT = 0.001  # : 1 ms control period
ETA0 = np.array([126.0, 0.0, 35.0, 0.0, 0.0, 0.0])  #  initial state (seed)
LIMITS = np.array([600.0, 500.0, 500.0, 150.0, 150.0, 150.0])  # (R5)


@pytest.fixture(scope="module")
def torpedo():
    return load_vehicle("torpedo_70kg")


@pytest.fixture(scope="module")
def survey():
    return HydrothermalSurvey()


def _state(rng, scale=1.0):
    eta = np.array([126.0, 0.2, 35.5, 0.05, -0.08, 0.3]) + scale * rng.normal(0, [0.3, 0.3, 0.3, 0.05, 0.05, 0.2])
    nu = scale * rng.normal(0, [0.5, 0.1, 0.1, 0.05, 0.05, 0.05])
    return eta, nu


def _fb(eta, nu, H=None):
    return Feedback(eta, nu, body_to_inertial(eta, nu), H)


# --------------------------------------------------------------------------- the law, eqs. (72)–(75)


def _paper_law(v, eta, nu, ref, xi, a_hat, H, k_A=0.1):
    """τ_n of eqs. (72)–(75) written in the paper's own matrices from the body-frame model (not inverse_dynamics).

    F(x1, x2) = J̇J⁻¹x2 − JM̂⁻¹(Ĉυ + D̂υ + ĝ) (eq. 20); τ₁ of (73) with Ḟ(e₃) = F'(e₃)e₄;
    τ₂ = ẑ₂; τ₃ of (75) with ε₂ = 1/(1 − k_A).
    """
    b3, b4 = np.array(TABLE_1["beta_3"]), np.array(TABLE_1["beta_4"])
    k3, k4, k5 = (np.array(TABLE_1[k]) for k in ("k_3", "k_4", "k_5"))
    r1, r2, eps1, r0, l1, l2 = 0.42, 1.4, 0.01, 2.0, (2 - 0.42) * 0.01 ** (0.42 - 1), (0.42 - 1) * 0.01 ** (0.42 - 2)
    lam1, lam2 = 1.4, 5 / 7
    J, Jd = jacobian(eta), jacobian_dot(eta, nu)
    Minv = np.linalg.inv(v.mass_matrix)
    x2 = J @ nu
    G = v.coriolis_matrix(nu) @ nu + v.damping(nu) @ nu + v.restoring(eta)
    F = Jd @ np.linalg.solve(J, x2) - J @ Minv @ G
    e3 = eta - ref.eta
    e3[5] = (e3[5] + np.pi) % (2 * np.pi) - np.pi
    e4 = x2 - ref.eta_dot
    a = np.abs(e3)
    Fe = np.where(a >= eps1, np.sign(e3) * a**r1, l1 * e3 + l2 * np.sign(e3) * a**r0)
    Fp = np.where(a >= eps1, r1 * a ** (r1 - 1), l1 + r0 * l2 * a ** (r0 - 1))
    s = e4 + b3 * Fe + b4 * np.sign(e3) * a**r2 + 2 * b4 * e3                              # (57)
    sg = lambda x, p: np.sign(x) * np.abs(x) ** p  # noqa: E731
    tau1 = (-F - b3 * Fp * e4 - r2 * b4 * a ** (r2 - 1) * e4 - 2 * b4 * e4 + ref.eta_ddot
            - k3 * sg(s, lam1) - k4 * sg(s, lam2) + k5 * xi)                              # (73)
    tau2 = H                                                                             # (74)
    MJ = v.mass_matrix @ np.linalg.inv(J)
    ns = np.linalg.norm(s)
    eps2 = 1 / (1 - k_A)
    tau3 = 0 * s if ns <= eps2 else (-a_hat * MJ @ s / ns + k_A * a_hat * MJ @ s / ns + a_hat * MJ @ s / ns**2)  # (75)
    return MJ @ (tau1 - tau2) + tau3, s


@pytest.mark.parametrize("far", [False, True])
def test_step_equals_eqs_72_to_75_in_the_papers_matrices(torpedo, survey, far):
    """One step with ξ ≠ 0, â ≠ 1 and ẑ₂ ≠ 0 equals the printed law; far=True puts ‖s‖ > ε₂ (τ₃ on)."""
    v = torpedo
    rng = np.random.default_rng(4 + far)
    eta, nu = _state(rng, scale=3.0 if far else 0.05)
    ref = survey(12.3)
    if not far:  # near the reference: |e3| inside the ε₁ band for some DOFs, ‖s‖ < ε₂
        eta = ref.eta + rng.normal(0, 2e-4, 6)
        nu = np.linalg.solve(jacobian(eta), ref.eta_dot) + rng.normal(0, 1e-5, 6)
    H = rng.normal(0, 0.05, 6)
    ctrl = FixedTimeFTSMC(v, DT)
    fb = _fb(eta, nu, H)
    ctrl.reset(0.0, fb, ref)
    xi = rng.normal(0, 0.5, 6)
    ctrl.xi, ctrl.a_hat = xi.copy(), np.float64(3.7)
    u = ctrl.step(12.3, fb, ref)
    expected, s = _paper_law(v, eta, nu, ref, xi, 3.7, H)
    assert (np.linalg.norm(s) > 10 / 9) == far
    np.testing.assert_allclose(ctrl.diagnostics["s"], s, rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(u, expected, rtol=1e-8, atol=1e-8 * np.abs(expected).max())


def test_on_the_nominal_model_s_dot_is_the_commanded_law(torpedo, survey):
    """Nominal η̈ for the command gives ṡ = −k₃sig^λ₁(s) − k₄sig^λ₂(s) + k₅ξ + a₃ − ẑ₂ exactly ((★) of surfaces)."""
    v = torpedo
    rng = np.random.default_rng(11)
    eta, nu = _state(rng, scale=2.0)
    ref = survey(40.0)
    H = rng.normal(0, 0.1, 6)
    ctrl = FixedTimeFTSMC(v, DT)
    fb = _fb(eta, nu, H)
    ctrl.reset(0.0, fb, ref)
    ctrl.xi = rng.normal(0, 1.0, 6)
    xi, a_hat = ctrl.xi.copy(), 2.5
    ctrl.a_hat = np.float64(a_hat)
    u = ctrl.step(40.0, fb, ref)  # the unsaturated command (the plant would clip it)
    eta_ddot = nominal_acceleration(v, eta, fb.eta_dot, u)
    e = eta - ref.eta
    e[5] = (e[5] + np.pi) % (2 * np.pi) - np.pi
    terms = ctrl.surface.terms(e, fb.eta_dot - ref.eta_dot)
    s_dot = terms.drift + (eta_ddot - ref.eta_ddot)
    law = ctrl.reaching(terms.s) + np.array(TABLE_1["k_5"]) * xi + tau3_acceleration(terms.s, a_hat, 0.1, 10 / 9) - H
    np.testing.assert_allclose(s_dot, law, rtol=1e-9, atol=1e-9)


def test_cwo_ignores_the_disturbance_estimate_and_the_proposed_subtracts_it(torpedo, survey):
    v = torpedo
    rng = np.random.default_rng(2)
    eta, nu = _state(rng)
    ref = survey(30.0)
    H = rng.normal(0, 0.2, 6)
    outs = {}
    for use_obs in (True, False):
        for h in (None, H):
            c = FixedTimeFTSMC(v, DT, use_observer=use_obs)
            c.reset(0.0, _fb(eta, nu, h), ref)
            outs[use_obs, h is None] = c.step(30.0, _fb(eta, nu, h), ref)
    np.testing.assert_array_equal(outs[False, True], outs[False, False])
    np.testing.assert_array_equal(outs[True, True], outs[False, True])  # None: no compensation
    d = nominal_acceleration(v, eta, body_to_inertial(eta, nu), outs[True, False]) - nominal_acceleration(
        v, eta, body_to_inertial(eta, nu), outs[True, True])
    np.testing.assert_allclose(d, -H, atol=1e-10)


# --------------------------------------------------------------------------- τ₃, h(ξ), ADS, â


def test_tau3_is_inward_continuous_and_zero_in_the_dead_zone():
    rng = np.random.default_rng(0)
    k_A, eps2, a_hat = 0.1, 1 / (1 - 0.1), 4.0
    s = rng.normal(0, 1, (2000, 6)) * rng.uniform(0, 5, (2000, 1))
    a3 = tau3_acceleration(s, a_hat, k_A, eps2)
    assert np.all(np.sum(s * a3, axis=-1) <= 1e-12)
    inside = np.linalg.norm(s, axis=-1) <= eps2
    assert inside.any() and np.all(a3[inside] == 0)
    d = rng.normal(0, 1, 6)
    d /= np.linalg.norm(d)
    for r in (eps2 * (1 - 1e-9), eps2 * (1 + 1e-9)):
        assert np.linalg.norm(tau3_acceleration(r * d, a_hat, k_A, eps2)) < 1e-8
    # with a small ε₂ the paper's printed law points outward just outside the dead zone
    assert np.dot(0.1 * d, tau3_acceleration(0.1 * d, a_hat, k_A, 0.01)) > 0
    # batch dims: â per run
    np.testing.assert_allclose(tau3_acceleration(np.stack([3 * d, 3 * d]), np.array([1.0, 2.0]), k_A, eps2)[1],
                               2 * tau3_acceleration(3 * d, 1.0, k_A, eps2))


def test_h_is_continuous_at_mu1_mu2_radial_and_xi_dot_h_is_c_hhat():
    rng = np.random.default_rng(1)
    mu1, mu2, c = 0.001, 4.0, 7.3
    d = rng.normal(0, 1, 6)
    d /= np.linalg.norm(d)
    for mu in (mu1, mu2):
        lo, hi = ads_h((mu * (1 - 1e-10)) * d, c, mu1, mu2), ads_h((mu * (1 + 1e-10)) * d, c, mu1, mu2)
        assert np.linalg.norm(hi - lo) < 1e-6 * c / mu
    assert np.all(ads_h(0.5 * mu1 * d, c, mu1, mu2) == 0)
    assert np.all(ads_h(np.zeros(6), c, mu1, mu2) == 0)
    for r, w in ((mu1 + 0.25 * (mu2 - mu1), 0.5 + 0.5 * np.sin(-np.pi / 4)), (0.5 * (mu1 + mu2), 0.5), (9.0, 1.0)):
        xi = r * d
        np.testing.assert_allclose(xi @ ads_h(xi, c, mu1, mu2), c * w, rtol=1e-12)
        np.testing.assert_allclose(np.cross(xi[:3], ads_h(xi, c, mu1, mu2)[:3]), 0, atol=1e-12)
    # c(s, Δτ) of (71)
    sJM, dt_ = rng.normal(0, 1, 6), rng.normal(0, 10, 6)
    np.testing.assert_allclose(ads_c(sJM, dt_, 0.5, 5 / 7),
                               np.abs(sJM * dt_).sum() + 0.5 * np.linalg.norm(dt_) ** (12 / 7))


def _limited(v, lim):
    from dataclasses import replace

    from auvftc.actuators import ThrusterConfig

    return replace(v, thrusters=ThrusterConfig.generalized_force(-lim, lim))


@pytest.mark.parametrize("excess, xi_norm", [(3.0, 2.0), (3.0, 6.0), (2000.0, 2.0)])
def test_ads_step_is_forward_euler_of_eq_70_and_the_clamp_stops_overshoot(torpedo, survey, excess, xi_norm):
    """Without the clamp the ADS update is exactly ξ + dt·ξ̇(70); the clamp caps the h-part of the step at −ξ.

    The limits are set `excess` below the command, so Δτ̂ = sat(τ_n) − τ_n is known; ‖ξ‖ = 2 is in the ĥ branch,
    6 beyond μ₂. A 2000 N excess makes dt·h larger than ξ (γ > 1), the case the clamp exists for.
    """
    rng = np.random.default_rng(6)
    eta, nu = _state(rng, scale=0.3)
    ref = survey(50.0)
    fb = _fb(eta, nu)
    xi0 = rng.normal(0, 1, 6)
    xi0 *= xi_norm / np.linalg.norm(xi0)
    probe = FixedTimeFTSMC(torpedo, DT)
    probe.reset(0.0, fb, ref)
    probe.xi = xi0.copy()
    tau = probe.step(50.0, fb, ref)
    v = _limited(torpedo, np.maximum(np.abs(tau) - excess, 1.0))
    k1, k2 = np.array(TABLE_1["k_1"]), np.array(TABLE_1["k_2"])
    for clamp in (False, True):
        c = FixedTimeFTSMC(v, DT, ads_radial_clamp=clamp)
        c.reset(0.0, fb, ref)
        c.xi = xi0.copy()
        u = c.step(50.0, fb, ref)
        np.testing.assert_array_equal(u, tau)
        dtau = c.diagnostics["delta_tau"]
        np.testing.assert_array_equal(dtau, v.thrusters.saturate(u) - u)  # G10: sat(τ_n) − τ_n
        JM = jacobian(eta) @ np.linalg.inv(torpedo.mass_matrix)
        cc = ads_c(c.diagnostics["s"] @ JM, dtau, 0.5, 5 / 7)
        rate = ads_rate(xi0, dtau, cc, k1, k2, 1.4, 5 / 7, 0.001, 4.0)
        h = ads_h(xi0, cc, 0.001, 4.0)
        gamma = DT * (h @ xi0) / (xi0 @ xi0)  # dt·h = γ ξ
        assert (gamma > 1) == (excess > 100)
        expected = xi0 + DT * rate if not clamp else xi0 + DT * (rate + h) - min(gamma, 1.0) * xi0
        np.testing.assert_allclose(c.xi, expected, rtol=1e-10, atol=1e-10)
        if clamp and gamma > 1:  # the unclamped step overshoots through the origin, the clamped one does not
            assert (xi0 + DT * rate) @ xi0 < 0 and c.xi @ xi0 > 0


def test_ads_and_a_hat_in_a_saturating_closed_loop(torpedo, survey):
    """Tight limits: Δτ̂ ≠ 0 makes ξ move (first against τ_n), â never decreases and grows by dt·k_A‖s‖."""
    tight = _limited(torpedo, LIMITS / 10)
    ctrl = FixedTimeFTSMC(tight, DT)
    res = run_loop(plant=tight, controller=ctrl, reference=survey, actuators=Actuators(tight.thrusters),
                   timing=Timing(1.0, DT), eta0=ETA0, nu0=np.zeros(6))
    d = res.diagnostics
    assert res.ok
    sat = np.any(d["delta_tau"] != 0, axis=-1)
    assert sat[:100].all()
    first = np.argmax(np.any(d["xi"] != 0, axis=-1))
    assert first == np.argmax(sat) + 1
    nz = d["delta_tau"][first - 1] != 0
    np.testing.assert_array_equal(np.sign(d["xi"][first][nz]), -np.sign(res.u_cmd[first - 1][nz]))
    a = d["a_hat"]
    assert np.all(np.diff(a) >= 0)
    np.testing.assert_allclose(np.diff(a), DT * 0.1 * np.linalg.norm(d["s"][:-1], axis=-1), rtol=1e-12)


# --------------------------------------------------------------------------- Table 1, Theorems 2 and 3


def test_table_1_defaults_and_validation(torpedo):
    c = FixedTimeFTSMC(torpedo, DT)
    np.testing.assert_allclose(c.beta_3, [12, 1.5, 52.5, 75, 36, 0.75])
    np.testing.assert_allclose(c.beta_4, [0.01, 150, 0.01, 62, 58, 0.1])
    np.testing.assert_allclose(c.k_3, 0.00002 * np.array([1, 0.01, 1, 8, 9, 10]))
    np.testing.assert_allclose(c.k_4, 0.01 * np.array([30, 0.002, 10, 1, 1, 1]))
    np.testing.assert_allclose(c.k_5, 0.01 * np.array([2, 2.3, 2.01, 2.31, 1.9, 0.1]))
    np.testing.assert_allclose(c.k_1, 0.02 * np.array([1, 0.01, 1, 8, 9, 10]))
    np.testing.assert_allclose(c.k_2, 0.022 * np.array([2.1, 2.6, 2.7, 1.8, 2.6, 2.8]))
    assert c.epsilon_2 == pytest.approx(10 / 9)
    np.testing.assert_allclose([c.surface.l_1, c.surface.l_2], [22.8379, -838.355], rtol=1e-5)
    for kwargs, key in (
        ({"beta_3": [1.0, 2.0]}, "controller.beta_3"),
        ({"k_4": -1.0}, "controller.k_4"),
        ({"k_3": 0.0}, "controller.k_3"),
        ({"r_1": 1.2}, "controller.r_1"),
        ({"r_2": 2.5}, "controller.r_2"),
        ({"lambda_1": 0.9}, "controller.lambda_1"),
        ({"lambda_2": 1.0}, "controller.lambda_2"),
        ({"mu_1": 5.0}, "controller.mu_2"),
        ({"k_A": 1.5}, "controller.epsilon_2"),
        ({"surface": "other"}, "controller.surface"),
    ):
        with pytest.raises(ValueError, match=f"^{key}"):
            FixedTimeFTSMC(torpedo, DT, **kwargs)
    assert FixedTimeFTSMC(torpedo, DT, k_A=1.5, epsilon_2=0.01).epsilon_2 == 0.01


def test_table_1_violates_theorem_3s_conditions_g17():
    m = theorem3_conditions(TABLE_1["k_2"], TABLE_1["k_3"], TABLE_1["k_4"], TABLE_1["k_5"], 1.4, 5 / 7, 0.1, 0.5)
    expected = {"k4": (2e-5, 9.13e-4), "k2": (0.0396, 0.5833), "k3": (2e-7, 0.5963), "k_A": (0.1, 1.0), "varpi": (0.5, 0.5833)}
    for name, (lhs, rhs) in expected.items():
        left, right = m[name]
        np.testing.assert_allclose([left, right], [lhs, rhs], rtol=2e-3)
        assert not left > right, name  # every condition is violated by Table 1
    # gains that satisfy them are recognised
    ok = theorem3_conditions([1.0] * 6, [2.0] * 6, [0.5] * 6, [0.1] * 6, 1.4, 5 / 7, 2.0, 1.0)
    assert all(left > right for left, right in ok.values())


def test_fixed_time_bounds_for_table_1(torpedo):
    """Theorem 2's T₁ (720.0 s with the proof's 2, 722.2 s with the theorem's 3; G18) and the reaching-law bound."""
    c = FixedTimeFTSMC(torpedo, DT)
    assert float(c.surface.convergence_time_bound(6)) == pytest.approx(722.2, abs=0.05)
    assert float(c.surface.convergence_time_bound(6, log_factor=2.0)) == pytest.approx(720.0, abs=0.05)
    T_reach = c.reaching.fixed_time_bound()
    np.testing.assert_allclose(T_reach, 1 / (c.k_3 * 0.4) + 1 / (c.k_4 * (1 - 5 / 7)))
    assert T_reach.min() > 100.0  # Table 1's k₃, k₄ alone give no useful bound (≥ 117 s; sway 1.75e8 s)
    # on s = 0 (eq. 59) the slowest channel (yaw: β₃ = 0.75, β₄ = 0.1) reaches |e| < 1e-3 well before T₁
    e, t, srf = np.array([1.0]), 0.0, c.surface
    b3, b4 = 0.75, 0.1
    while abs(e[0]) >= 1e-3:
        e = e - DT * (b3 * srf.F(e) + b4 * np.sign(e) * np.abs(e) ** 1.4 + 2 * b4 * e)
        t += DT
    assert t < 0.1 * 720.0


# --------------------------------------------------------------------------- closed loop


@pytest.fixture(scope="module")
def nominal_run(torpedo, survey):
    ctrl = FixedTimeFTSMC(torpedo, DT)
    t0 = time.perf_counter()
    res = run_loop(plant=torpedo, controller=ctrl, reference=survey, actuators=Actuators(torpedo.thrusters),
                   timing=Timing(20.0, DT), eta0=ETA0, nu0=np.zeros(6))
    return res, time.perf_counter() - t0


def test_closed_loop_tracks_the_004_reference_nominal_true_state(nominal_run):
    """20 s of the survey, study initial state (e₃(0) = [0.377, 0, −0.729, 0, 0, 0]), nominal plant, no faults."""
    res, _ = nominal_run
    assert res.ok
    e = res.tracking_error()
    late = res.t >= 10.0
    assert np.abs(e[late, :3]).max() < 2e-3  # m
    assert np.abs(e[late, 3:]).max() < 1e-3  # rad
    assert np.abs(e[-1, :3]).max() < 5e-4
    assert np.linalg.norm(res.diagnostics["s"][-1]) < np.linalg.norm(res.diagnostics["s"][0]) / 50


def test_ads_state_stays_exactly_zero_without_saturation(nominal_run):
    res, _ = nominal_run
    assert np.all(np.abs(res.u_cmd) < LIMITS)
    assert np.all(res.diagnostics["delta_tau"] == 0)
    assert np.all(res.diagnostics["xi"] == 0)


def test_cwa_equals_the_proposed_when_nothing_saturates(torpedo, survey):
    runs = []
    for ads in (True, False):
        ctrl = FixedTimeFTSMC(torpedo, DT, ads=ads)
        runs.append(run_loop(plant=torpedo, controller=ctrl, reference=survey, actuators=Actuators(torpedo.thrusters),
                             timing=Timing(2.0, DT), eta0=ETA0, nu0=np.zeros(6)))
    assert np.all(np.abs(runs[0].u_cmd) < LIMITS)
    np.testing.assert_array_equal(runs[0].u_cmd, runs[1].u_cmd)
    np.testing.assert_array_equal(runs[0].eta, runs[1].eta)


def test_batched_feedback_and_gains_match_single_runs_and_inputs_untouched(torpedo, survey):
    v = torpedo
    rng = np.random.default_rng(9)
    states = [_state(rng, scale=2.0) for _ in range(2)]
    ref = survey(70.0)
    H = rng.normal(0, 0.1, (2, 6))
    b3 = np.stack([np.array(TABLE_1["beta_3"]), 2 * np.array(TABLE_1["beta_3"])])
    eta = np.stack([s[0] for s in states])
    nu = np.stack([s[1] for s in states])
    fb = _fb(eta, nu, H)
    copies = [a.copy() for a in (fb.eta, fb.nu, fb.eta_dot, fb.disturbance, ref.eta, ref.eta_dot, ref.eta_ddot)]
    c = FixedTimeFTSMC(v, DT, beta_3=b3.tolist())
    c.reset(0.0, fb, ref)
    c.xi = rng.normal(0, 2.0, (2, 6))
    xi0 = c.xi.copy()
    outs = [c.step(70.0, fb, ref) for _ in range(3)]
    assert outs[-1].shape == (2, 6) and c.a_hat.shape == (2,)
    for a, b in zip(copies, (fb.eta, fb.nu, fb.eta_dot, fb.disturbance, ref.eta, ref.eta_dot, ref.eta_ddot)):
        np.testing.assert_array_equal(a, b)
    for i in range(2):
        ci = FixedTimeFTSMC(v, DT, beta_3=b3[i].tolist())
        fbi = _fb(eta[i], nu[i], H[i])
        ci.reset(0.0, fbi, ref)
        ci.xi = xi0[i].copy()
        oi = [ci.step(70.0, fbi, ref) for _ in range(3)]
        np.testing.assert_allclose(oi[-1], outs[-1][i], rtol=1e-12, atol=1e-9)


def test_kappa_switched_variant_runs(torpedo, survey):
    """Remark 4's (69) as an option; in |e| ≤ 1 its power term is β₄e."""
    c = FixedTimeFTSMC(torpedo, DT, surface="kappa-switched")
    eta = survey(5.0).eta + np.array([0.2, -0.1, 0.3, 0.01, 0.02, 0.05])
    fb = _fb(eta, np.zeros(6))
    c.reset(0.0, fb, survey(5.0))
    c.step(5.0, fb, survey(5.0))
    s = c.diagnostics["s"]
    e = eta - survey(5.0).eta
    ed = fb.eta_dot - survey(5.0).eta_dot
    np.testing.assert_allclose(s, ed + c.beta_3 * c.surface.F(e) + 3 * c.beta_4 * e, rtol=1e-12)


def test_registered():
    from auvftc.scenario.registry import REGISTRIES

    assert REGISTRIES["controller"].entry("fixed_time_smc").cls is FixedTimeFTSMC
    assert "fteso" in REGISTRIES["observer"].names()


def test_bundled_004_scenarios_build_the_three_configurations():
    from auvftc.observers.fteso import AdaptiveFiniteTimeESO
    from auvftc.scenario import load_scenario
    from auvftc.scenario.build import build

    built = {n: build(load_scenario(n)) for n in ("s004_ftftarsmc", "s004_cwa", "s004_cwo")}
    for n, b in built.items():
        assert isinstance(b.controller, FixedTimeFTSMC)
        assert b.timing.dt_control == DT and b.timing.duration == 200.0 and b.timing.substeps == 1
        np.testing.assert_array_equal(b.eta0, ETA0)
    p, a, o = built["s004_ftftarsmc"], built["s004_cwa"], built["s004_cwo"]
    assert p.controller.ads and p.controller.use_observer and p.feedback == "observer"
    assert not a.controller.ads and a.controller.use_observer and a.feedback == "observer"
    assert o.controller.ads and not o.controller.use_observer and o.feedback == "true-state" and o.observer is None
    for b in (p, a):
        assert isinstance(b.observer, AdaptiveFiniteTimeESO) and b.observer.measures == "state"
