"""Seed 002's adaptive-reaching-law NTSMC (controllers/ntsmc.py) on the RexROV (ROPOS stand-in)."""

from __future__ import annotations


import numpy as np
import pytest

from auvftc.controllers.ntsmc import TABLE_1, AdaptiveNTSMC
from auvftc.controllers.sliding import SIG_EPS, sig
from auvftc.references import RefSample, Sinusoid
from auvftc.rotations import body_to_inertial, jacobian, jacobian_dot, wrap_angle
from auvftc.scenario import load_scenario
from auvftc.scenario.build import build
from auvftc.actuators import Actuators
from auvftc.simulation import Feedback, Timing, run_loop
from auvftc.vehicle import load_vehicle

DT = 0.01
REF_002 = Sinusoid(  # note 002 §12: η1 = 0.4 t, η2 = 0.4 + 0.4 sin(0.2 t), η3 = 0.1 t, angles 0
    offset=[0, 0.4, 0, 0, 0, 0], amplitude=[0, 0.4, 0, 0, 0, 0], omega=[0, 0.2, 0, 0, 0, 0], rate=[0.4, 0, 0.1, 0, 0, 0]
)
ETA0 = np.array([0.4, 0.5, 0.4, np.pi / 18, np.pi / 9, np.pi / 9])
ETA_DOT0 = np.array([0.02, 0.02, 0.02, 0.01, 0.01, 0.01])
T1 = TABLE_1
SIGMA = dict(sigma4=0.7, sigma5=0.3)  # make u3, u4 visible in the algebra checks
RHO = [0.3, 0.02, 0.5, 1e-3, 2e-4]


@pytest.fixture(scope="module")
def rov():
    return load_vehicle("rexrov_ropos")


def feedback_near(ref, rng, scale=0.05):
    eta = ref.eta + rng.normal(scale=scale, size=6)
    eta_dot = ref.eta_dot + rng.normal(scale=scale, size=6)
    return Feedback(eta, np.linalg.solve(jacobian(eta), eta_dot), eta_dot)


def eq20(v, fb, ref, rho, *, reaching="adaptive", k_exp=0.8, q_exp=8.0, sigma4=0.7, sigma5=0.3):
    """Seed 002 eq. (20) written out from the note (§9), on the NumPy reference of the inertial model.

    Returns the thruster command u = B⁺Jᵀ[u₁ + u₂ + u₃ + u₄] and the regressors of eq. (18).
    """
    beta, gamma, lam = T1["beta"], T1["gamma"], T1["lambda_1"]
    sig1 = np.asarray(T1["sigma1"])
    M, C, D, g = v.inertial_reference(fb.eta, fb.eta_dot)
    ed = fb.eta_dot
    e = fb.eta - ref.eta
    e[3:] = wrap_angle(e[3:])
    e_dot = ed - ref.eta_dot
    z1, z2 = e, e_dot + lam * e  # z₂ = η̇ − η̇_d − α₁, α₁ = −λ₁z₁
    s = z1 + beta * sig(z2, gamma)
    alpha1_dot = -lam * e_dot
    base = C @ ed + D @ ed + g + M @ (alpha1_dot + ref.eta_ddot) - M @ (sig(z2, 2 - gamma) / (gamma * beta))
    if reaching == "adaptive":
        law = -T1["k1"] * np.abs(s) ** T1["alpha"] * np.tanh(sig1 * s) - T1["k2"] * (
            T1["mu"] + (1 - T1["mu"]) * np.exp(-T1["delta"] * s**2)
        ) * np.tanh(T1["sigma2"] * s)
    else:
        law = -k_exp * np.tanh(T1["sigma2"] * s) - q_exp * s
    u1 = base + M @ (np.abs(z2) ** (1 - gamma) / (gamma * beta) * law)
    n_eta, n_ed2, n3, n4 = np.linalg.norm(fb.eta), ed @ ed, np.linalg.norm(C @ ed + D @ ed), np.linalg.norm(base)
    u2 = -M @ ((rho[0] + rho[1] * n_eta + rho[2] * n_ed2) * np.tanh(T1["sigma3"] * s))
    u3 = -M @ (rho[3] * n3 * np.tanh(sigma4 * s))
    u4 = -M @ (rho[4] * n4 * np.tanh(sigma5 * s))
    tau = jacobian(fb.eta).T @ (u1 + u2 + u3 + u4)
    Y = np.array([1.0, n_eta, n_ed2, n3, n4])
    G = beta * gamma * np.abs(z2) ** (gamma - 1)
    return np.linalg.pinv(v.thrusters.B) @ tau, Y, s, G


@pytest.mark.parametrize("reaching", ["adaptive", "exponential"])
def test_step_is_eq_20_term_by_term_and_eq_18_advances_by_euler(rov, reaching):
    """Two steps: u equals eq. (20) (or its exponential-law 'traditional' twin), ρ̂ follows eq. (18)."""
    rng = np.random.default_rng(1)
    c = AdaptiveNTSMC(rov, DT, reaching=reaching, rho_init=RHO, **SIGMA)
    rho = np.repeat(np.asarray(RHO)[:, None], 6, axis=1)
    q = np.asarray(T1["q"])[:, None]
    for k in range(2):
        t = 3.0 + k * DT
        ref = REF_002(t)
        fb = feedback_near(ref, rng)
        if k == 0:
            c.reset(t, fb, ref)
        u_paper, Y, s, G = eq20(rov, fb, ref, rho, reaching=reaching, **SIGMA)
        u = c.step(t, fb, ref)
        np.testing.assert_allclose(u, u_paper, rtol=1e-9, atol=1e-8)
        np.testing.assert_allclose(c.diagnostics["rho_hat"], rho, rtol=1e-12)
        np.testing.assert_allclose(c.diagnostics["s"], s, rtol=1e-12)
        rho = rho + DT * q * Y[:, None] * (G * np.abs(s))[None, :]  # eq. (18), forward Euler
    np.testing.assert_allclose(c.rho_hat, rho, rtol=1e-12)


def nominal_s_dot(v, fb, ref, u):
    """ṡ on the nominal body-frame plant (no current, no uncertainty) under thruster command u.

    ν̇ from `VehicleModel.acceleration`, η̈ = J ν̇ + J̇ ν, then eq. (14): ṡ = ż₁ + βγ|z₂|^{γ−1} ż₂.
    """
    beta, gamma, lam = T1["beta"], T1["gamma"], T1["lambda_1"]
    nu_dot = v.acceleration(fb.eta, fb.nu, v.thrusters.B @ u)
    eta_ddot = jacobian(fb.eta) @ nu_dot + jacobian_dot(fb.eta, fb.nu) @ fb.nu
    e = fb.eta - ref.eta
    e[3:] = wrap_angle(e[3:])
    e_dot, e_ddot = fb.eta_dot - ref.eta_dot, eta_ddot - ref.eta_ddot
    z1, z2 = e, e_dot + lam * e
    return e_dot + beta * gamma * np.abs(z2) ** (gamma - 1) * (e_ddot + lam * e_dot), z1, z1 + beta * sig(z2, gamma)


@pytest.mark.parametrize("reaching", ["adaptive", "exponential"])
@pytest.mark.parametrize("paper_u1", [True, False])
def test_nominal_plant_realises_the_commanded_reaching_law(rov, reaching, paper_u1):
    """ρ̂ = 0: ṡ = ℓ(s) − λ₁z₁ with the printed u₁, ṡ = ℓ(s) with the exact one."""
    rng = np.random.default_rng(2)
    for _ in range(5):
        ref = REF_002(rng.uniform(0, 60))
        fb = feedback_near(ref, rng, 0.2)
        c = AdaptiveNTSMC(rov, DT, reaching=reaching, paper_u1=paper_u1)
        c.reset(0.0, fb, ref)
        u = c.step(0.0, fb, ref)
        s_dot, z1, s = nominal_s_dot(rov, fb, ref, u)
        want = c.reaching_law(s) - (T1["lambda_1"] * z1 if paper_u1 else 0.0)
        np.testing.assert_allclose(s_dot, want, rtol=1e-8, atol=1e-9)


def test_sign_switching_uses_sgn_in_every_term(rov):
    """switching='sign' is eq. (17): the robust terms are ρ̂-weighted sgn(s), whatever the σ's."""
    rng = np.random.default_rng(3)
    ref = REF_002(10.0)
    fb = feedback_near(ref, rng)
    outs = []
    for sig4 in (0.01, 1e6):
        c = AdaptiveNTSMC(rov, DT, switching="sign", rho_init=RHO, sigma4=sig4, sigma5=sig4)
        c.reset(0.0, fb, ref)
        outs.append(c.step(0.0, fb, ref))
    np.testing.assert_array_equal(outs[0], outs[1])
    s = c.diagnostics["s"]
    np.testing.assert_allclose(c.reaching_law(s), -T1["k1"] * np.abs(s) ** 0.45 * np.sign(s)
                               - c.reaching_law.rate(s) * np.sign(s), rtol=1e-13)


def test_adaptive_bounds_are_non_decreasing_and_dead_zone_and_leakage_behave(rov):
    rng = np.random.default_rng(4)
    plain = AdaptiveNTSMC(rov, DT)
    dz = AdaptiveNTSMC(rov, DT, dead_zone=0.05)
    leak = AdaptiveNTSMC(rov, DT, leakage=2.0, rho_init=0.1)
    ref = REF_002(0.0)
    fb = feedback_near(ref, rng)
    for c in (plain, dz, leak):
        c.reset(0.0, fb, ref)
    prev = plain.rho_hat.copy()
    for k in range(200):
        ref = REF_002(k * DT)
        fb = feedback_near(ref, rng, scale=rng.choice([1e-4, 0.01, 0.3]))
        for c in (plain, dz, leak):
            c.step(k * DT, fb, ref)
        assert np.all(plain.rho_hat >= prev)  # eq. (18): ρ̂̇ᵢ ≥ 0
        frozen = np.abs(dz.diagnostics["s"]) <= 0.05
        np.testing.assert_array_equal((dz.rho_hat - dz.diagnostics["rho_hat"])[:, frozen], 0.0)
        assert np.all(leak.rho_hat >= 0.1)  # σ-modification towards ρ̂(0), never below it
        prev = plain.rho_hat.copy()
    assert np.all(plain.rho_hat[0] > 0)
    # leakage alone (on the reference: s = 0, no adaptation) decays ρ̂ back to ρ̂(0) at rate ℓ
    leak.rho_hat = leak.rho_hat + 1.0
    ref = REF_002(5.0)
    fb = Feedback(ref.eta, np.linalg.solve(jacobian(ref.eta), ref.eta_dot), ref.eta_dot)
    before = leak.rho_hat.copy()
    leak.step(5.0, fb, ref)
    np.testing.assert_allclose(leak.rho_hat - 0.1, (1 - 2.0 * DT) * (before - 0.1), rtol=1e-12)


def test_z2_zero_singularity_is_regularised(rov):
    """|z₂|^{1−γ} at z₂ = 0 (ė = −λ₁e): finite command, continuous in z₂, 1/G ≤ ε^{1−γ}/(βγ) (ε = 1e-9)."""
    ref = RefSample(np.zeros(6), np.zeros(6), np.array([0.01, -0.02, 0.0, 0.0, 0.01, 0.0]))  # so z₂ = 0 is exact
    e = np.array([0.02, -0.01, 0.03, 0.0, 0.0, 0.0])  # angle errors 0: wrap_angle would round them
    outs = []
    for dz2 in (0.0, 1e-12, -1e-12, 1e-7):
        eta = e
        eta_dot = -T1["lambda_1"] * e + dz2
        fb = Feedback(eta, np.linalg.solve(jacobian(eta), eta_dot), eta_dot)
        c = AdaptiveNTSMC(rov, DT, rho_init=RHO)
        c.reset(0.0, fb, ref)
        u = c.step(0.0, fb, ref)
        assert np.all(np.isfinite(u)) and np.all(np.isfinite(c.rho_hat))
        if dz2 == 0.0:
            np.testing.assert_array_equal(c.diagnostics["z2"], 0.0)
            terms = c.surface.terms(*_errors(fb, ref))
            assert np.all(terms.gain >= T1["beta"] * T1["gamma"] * SIG_EPS ** (T1["gamma"] - 1) * (1 - 1e-12))
        outs.append(u)
    # the regularised 1/G jumps by at most ε^{1−γ}/(βγ) − (1e-7)^{1−γ}/(βγ) ≈ 0.03 across |z₂| < 1e-7: u barely moves
    for u in outs[1:]:
        np.testing.assert_allclose(u, outs[0], rtol=0.05, atol=1.0)
    np.testing.assert_allclose(outs[1], outs[0], rtol=1e-9, atol=1e-9)  # inside ε: exactly the regularised value


def _errors(fb, ref):
    e = fb.eta - ref.eta
    e[3:] = wrap_angle(e[3:])
    return e, fb.eta_dot - ref.eta_dot


def test_batched_feedback_and_gains_match_single_runs_and_inputs_untouched(rov):
    rng = np.random.default_rng(5)
    ref = REF_002(7.0)
    eta = ref.eta + rng.normal(scale=0.05, size=(3, 6))
    eta_dot = ref.eta_dot + rng.normal(scale=0.05, size=(3, 6))
    fb = Feedback(eta, np.einsum("...ij,...j->...i", np.linalg.inv(jacobian(eta)), eta_dot), eta_dot)
    for a in fb[:3]:
        a.setflags(write=False)
    k1 = np.array([8.0, 5.0, 3.0])[:, None] * np.ones(6)
    q0 = [[0.1] * 6, [0.5] * 6, [0.0] * 6]
    cb = AdaptiveNTSMC(rov, DT, k1=k1.tolist(), q0=q0, rho_init=RHO, **SIGMA)
    cb.reset(0.0, fb, ref)
    copies = [a.copy() for a in fb[:3]]
    ub = [cb.step(0.0, fb, ref), cb.step(DT, fb, ref)]
    for a, b in zip(fb[:3], copies):
        np.testing.assert_array_equal(a, b)
    assert cb.rho_hat.shape == (3, 5, 6) and cb.diagnostics["s"].shape == (3, 6)
    for i in range(3):
        c = AdaptiveNTSMC(rov, DT, k1=k1[i].tolist(), q0=q0[i], rho_init=RHO, **SIGMA)
        fbi = Feedback(eta[i], fb.nu[i], eta_dot[i])
        c.reset(0.0, fbi, ref)
        for k in range(2):
            np.testing.assert_allclose(c.step(k * DT, fbi, ref), ub[k][i], rtol=1e-12, atol=1e-9)
        np.testing.assert_allclose(c.rho_hat, cb.rho_hat[i], rtol=1e-13)


@pytest.mark.parametrize(
    "kw, key",
    [
        (dict(gamma=1.0), "controller.gamma:"),
        (dict(gamma=2.0), "controller.gamma:"),
        (dict(beta=0.0), "controller.beta:"),
        (dict(lambda_1=-1.0), "controller.lambda_1:"),
        (dict(k2=1.2), "controller.k2:"),
        (dict(alpha=1.0), "controller.alpha:"),
        (dict(mu=0.0), "controller.mu:"),
        (dict(q3=-1.0), "controller.q3:"),
        (dict(sigma1=[0.05, 0.05]), "controller.sigma1:"),
        (dict(switching="boundary"), "controller.switching:"),
        (dict(reaching="power"), "controller.reaching:"),
        (dict(rho_init=[0.0, 1.0]), "controller.rho_init:"),
        (dict(rho_init=-1.0), "controller.rho_init:"),
        (dict(leakage=100.0), "controller.leakage:"),
        (dict(dead_zone=-0.1), "controller.dead_zone:"),
        (dict(eps=0.0), "controller.eps:"),
        (dict(reaching="exponential", q_exp=-1.0), "controller.q_exp:"),
    ],
)
def test_invalid_parameters_are_rejected(rov, kw, key):
    with pytest.raises(ValueError, match="^" + key):
        AdaptiveNTSMC(rov, DT, **kw)


def run(v, ctrl, duration):
    nu0 = np.linalg.solve(jacobian(ETA0), ETA_DOT0)
    return run_loop(plant=v, controller=ctrl, reference=REF_002, actuators=Actuators(v.thrusters),
                    timing=Timing(duration, DT, 1), eta0=ETA0, nu0=nu0)


@pytest.mark.parametrize("reaching", ["adaptive", "exponential"])
def test_closed_loop_tracks_the_002_reference_nominal_true_state(rov, reaching):
    """Table 1 gains, 002's initial state and reference, nominal plant, true state, saturation on, no faults."""
    res = run(rov, AdaptiveNTSMC(rov, DT, reaching=reaching), 15.0)
    assert res.status == "ok"
    e = res.tracking_error()
    assert np.abs(e[res.t >= 6.5]).max() < 1e-3  # the paper's 6.5 s convergence time, at 1 mm / 1 mrad
    assert np.abs(e[res.t >= 10.0]).max() < 1e-4
    rho = res.diagnostics["rho_hat"]
    assert rho.shape == (res.t.size, 5, 6)
    assert np.all(np.diff(rho, axis=0) >= 0) and np.all(rho[-1, 0] > 0)  # eq. (18) non-decreasing
    assert np.all(np.abs(res.u_applied[res.t >= 10.0]) < 900.0)  # no saturation once on the manifold


def test_bundled_scenarios_build_the_proposed_and_traditional_configurations():
    for name, reaching in (("s002_proposed_faults", "adaptive"), ("s002_traditional_faults", "exponential"),
                           ("s002_proposed_nofault", "adaptive"), ("s002_traditional_nofault", "exponential")):
        b = build(load_scenario(name))
        assert isinstance(b.controller, AdaptiveNTSMC) and b.controller.reaching == reaching
        assert b.controller.switching == "tanh" and b.feedback == "measured"
        assert b.measurement_filter is not None
        has_faults = "nofault" not in name
        assert bool(b.actuators.faults) == has_faults

