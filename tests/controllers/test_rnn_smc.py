"""Seeds 000/001 recurrent-NN sliding-mode controllers (controllers/rnn_smc.py) on ODIN."""

from __future__ import annotations

import numpy as np
import pytest
import yaml

from auvftc import simulate
from auvftc.controllers.rnn import initial_weights
from auvftc.controllers.rnn_smc import RNNIntegralSMC, RNNModelInversionSMC
from auvftc.observers.base import input_gain, nominal_acceleration
from auvftc.references import FigureEight, ReferenceModel
from auvftc.rotations import jacobian, wrap_angle
from auvftc.scenario import scenario_from_text
from auvftc.actuators import Actuators
from auvftc.simulation import Feedback, Timing, run_loop
from auvftc.vehicle import load_vehicle

D = [0, 1, 5]
ETA0 = np.array([0.05, 0.05, 0.0, 0.0, 0.0, 0.01])  # 000 §6.2, 001 (46)
REF = FigureEight()  # 000 eq. 40


@pytest.fixture(scope="module")
def odin():
    return load_vehicle("odin")


def fb(eta, eta_dot):
    eta, eta_dot = np.asarray(eta, float), np.asarray(eta_dot, float)
    return Feedback(eta, np.linalg.solve(jacobian(eta), eta_dot), eta_dot)


def sig(x, a):
    return np.abs(x) ** a * np.sign(x)


@pytest.mark.parametrize("which", ["000", "001"])
def test_step_is_the_papers_control_law_and_adaptation(odin, which):
    """Three steps against eqs. 26/24, 28, 29 (000) / 21–32 (001), written out in the papers' sign e = η_R − η."""
    v, dt = odin, 0.01
    Lam, k = 5.0, 5.0
    if which == "000":
        ctrl = RNNModelInversionSMC(v, dt, reference_model=False, saturation_aware=False, weight_seed=3)
        lam, lam_h = 0.5, 5.0
    else:
        ctrl = RNNIntegralSMC(v, dt, reference_model=False, weight_seed=3, phi=0.01)
        lam, lam_h = 0.5, 150.0
    n_in = 4 if which == "000" else 6
    W, al, be, ga = (w.copy() for w in initial_weights(n_in, 6, 3, seed=3))
    Qb, yb, h, I = np.zeros(6), np.zeros(3), np.zeros(3), np.zeros(3)
    rng = np.random.default_rng(0)
    for i in range(3):
        t = 5.0 + i * dt
        r = REF(t)
        eta = r.eta + rng.normal(scale=[0.05, 0.05, 0, 0, 0, 0.03]) * [1, 1, 0, 0, 0, 1]
        eta_dot = r.eta_dot + rng.normal(scale=[0.05, 0.05, 0, 0, 0, 0.05]) * [1, 1, 0, 0, 0, 1]
        f = fb(eta, eta_dot)
        if i == 0:
            ctrl.reset(t, f, r)
        u = ctrl.step(t, f, r)
        # by hand, the papers' convention
        e = r.eta[D] - eta[D]
        e[2] = wrap_angle(e[2])
        ed = r.eta_dot[D] - eta_dot[D]
        I = I + dt * e  # ∫e before s (000 recipe §10 step 5)
        s = ed + 2 * Lam * e + Lam**2 * I  # eq. 26 / 24
        psi = wrap_angle(eta[5])
        x = np.r_[psi, eta_dot[D]] if which == "000" else np.r_[eta[0], eta[1], psi, eta_dot[D]]
        z = al @ x + be @ Qb + ga @ yb
        Q = 1 / (1 + np.exp(-z))
        F1 = W @ Q
        F = F1 + h * s  # Ψ̂ = ĥ∘s (000 eq. 12 reading (b); 001 eq. 26)
        reach = k * s if which == "000" else k * sig(s, 5 / 7)
        cmd = r.eta_ddot[D] + Lam**2 * e + 2 * Lam * ed + reach  # eq. 28
        np.testing.assert_allclose(ctrl.diagnostics["s"], -s, rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(ctrl.diagnostics["h_hat"], h, rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(ctrl.diagnostics["F_hat"], F, rtol=1e-12, atol=1e-14)
        # u = G⁺(η̈_cmd − F̂): G u realises it exactly (eq. 29 / 28) ...
        np.testing.assert_allclose(input_gain(v, eta) @ u, cmd - F, rtol=1e-10, atol=1e-10)
        # ... and u is the minimum-norm such command (the Moore–Penrose G⁺)
        G = input_gain(v, eta)
        np.testing.assert_allclose(u, np.linalg.pinv(G) @ (cmd - F), rtol=1e-9, atol=1e-9)
        # on a plant whose drift is the nominal one, η̈ = F_nom + G u
        F_nom = nominal_acceleration(v, eta, eta_dot, np.zeros(4))
        np.testing.assert_allclose(nominal_acceleration(v, eta, eta_dot, u), F_nom + cmd - F, rtol=1e-9, atol=1e-9)
        # adaptation, Euler (000 §10 step 10; 001 eqs. 27, 29–32)
        Dg = Q * (1 - Q)
        g = Dg * (W.T @ s)
        bracket = Q if which == "000" else Q - Dg * z
        W, al, be, ga = (W - lam * dt * np.outer(s, bracket), al - lam * dt * np.outer(g, x),
                         be - lam * dt * np.outer(g, Qb), ga - lam * dt * np.outer(g, yb))
        if which == "000":
            h = h - lam_h * dt * s * s
        else:
            h = h + dt * np.where(np.abs(s) > 0.01, -lam_h * np.abs(s) ** 2.4, 0.0)
        Qb, yb = Q, F1
    assert ctrl.diagnostics["norm_W"] == pytest.approx(np.linalg.norm(W), rel=1e-12)


def test_lumped_estimate_is_what_the_observer_is_fed(odin):
    r = REF(0.0)
    f = fb(ETA0, [0.1, 0.0, 0, 0, 0, 0.02])
    for cls, default in ((RNNModelInversionSMC, "F_hat"), (RNNIntegralSMC, "F_hat_network")):
        c = cls(odin, 0.01)
        c.reset(0.0, f, r)
        assert c.lumped_estimate is None
        c.step(0.0, f, r)
        c.step(0.01, f, REF(0.01))
        np.testing.assert_array_equal(c.lumped_estimate, c.diagnostics[default])
        assert c.lumped_estimate.shape == (3,)
        c.lumped_estimate[:] = 1e9  # a copy: the controller keeps its own
        assert np.all(np.abs(c.lumped_estimate) < 1e6)
    c = RNNModelInversionSMC(odin, 0.01, observer_feed="network")
    c.reset(0.0, f, r)
    c.step(0.0, f, r)
    np.testing.assert_array_equal(c.lumped_estimate, c.diagnostics["F_hat_network"])


def test_saturation_aware_reference_is_the_plain_reference_model_when_nothing_saturates(odin):
    """Closed loop, started at rest on the desired path: no command saturates, η_R is the reference model of ref.eta."""
    dt = 0.01
    r0 = REF(0.0)
    ctrl = RNNModelInversionSMC(odin, dt, saturation_aware=True)
    res = run_loop(plant=odin, controller=ctrl, reference=REF, actuators=Actuators(odin.thrusters),
                   timing=Timing(10.0, dt), eta0=r0.eta, nu0=np.zeros(6))
    assert res.status == "ok"
    assert not np.any(res.diagnostics["saturated"])
    np.testing.assert_array_equal(res.diagnostics["delta_R"], 0.0)
    plain = ReferenceModel(REF, omega_n=3.0, zeta=0.8, eta0=r0.eta)
    expect = np.array([plain(t).eta[D] for t in res.t])
    np.testing.assert_allclose(res.diagnostics["eta_R"], expect, rtol=0, atol=1e-10)


def test_saturation_correction_enters_the_reference_acceleration(odin):
    """A saturated command adds G(η)(sat(u) − u) to η̈_R (000 §5.5 [PH]); δ(t₂) = dt²·G(sat(u₀) − u₀)."""
    dt = 0.01
    r = REF(0.0)
    f = fb(ETA0 + [1.0, -1.0, 0, 0, 0, 0.5], [1.5, -1.0, 0, 0, 0, 0.5])  # far off: saturates
    ctrl = RNNModelInversionSMC(odin, dt)
    plain = RNNModelInversionSMC(odin, dt, saturation_aware=False)
    for c in (ctrl, plain):
        c.reset(0.0, f, r)
    u0 = ctrl.step(0.0, f, r)
    plain.step(0.0, f, r)
    assert ctrl.diagnostics["saturated"] == 1.0
    a_def = input_gain(odin, f.eta) @ (odin.thrusters.saturate(u0) - u0)
    for k in (1, 2):
        ctrl.step(k * dt, f, REF(k * dt))
        plain.step(k * dt, f, REF(k * dt))
    np.testing.assert_allclose(ctrl.diagnostics["delta_R"], dt**2 * a_def, rtol=1e-12)
    np.testing.assert_allclose(ctrl.diagnostics["eta_R"] - plain.diagnostics["eta_R"], dt**2 * a_def, rtol=1e-9, atol=1e-15)
    np.testing.assert_array_equal(plain.diagnostics["delta_R"], 0.0)
    assert np.all(np.abs(a_def) > 0.1)  # a real correction (m/s², rad/s²), not round-off


def _filter_steady_state(t):
    """Steady-state response of η̈_R + 2ζω η̇_R + ω² η_R = ω² η_d (ω = 3, ζ = 0.8) to the figure-8 of 000 eq. 40."""
    w, z = 3.0, 0.8

    def H(om):
        return w**2 / (w**2 - om**2 + 2j * z * w * om)

    hx, hy = H(0.5), H(0.25)
    x = 2 * np.abs(hx) * np.sin(0.5 * t + np.angle(hx))
    y = -2 * np.abs(hy) * np.cos(0.25 * t + np.angle(hy))
    psi = 0.1 * t - 2 * z / w * 0.1  # ramp: lag 2ζ/ω · rate
    return np.stack([x, y, psi], axis=-1)


@pytest.mark.parametrize("cls, kw", [(RNNModelInversionSMC, {}), (RNNIntegralSMC, {"freeze_under_saturation": "all"})])
def test_closed_loop_tracks_the_figure_eight_on_odin(odin, cls, kw):
    """True-state feedback, nominal plant, ±300 N saturation, no fault, no current (000 §6 / 001 §6 initial state)."""
    dt = 0.01
    ctrl = cls(odin, dt, **kw)
    res = run_loop(plant=odin, controller=ctrl, reference=REF, actuators=Actuators(odin.thrusters),
                   timing=Timing(40.0, dt), eta0=ETA0, nu0=np.zeros(6))
    assert res.status == "ok"
    late = res.t >= 15.0
    eR = res.eta[:, D] - res.diagnostics["eta_R"]
    assert np.abs(eR[late]).max() < 5e-3  # tracks its reference η_R
    # and η_R is the reference model's filtered figure-8: after the transients, the closed loop
    # follows the predicted steady state of the filter to within a few mm
    assert np.abs(res.eta[late][:, D] - _filter_steady_state(res.t[late])).max() < 1e-2
    assert np.abs(res.u_applied).max() <= 300.0 + 1e-9


def test_tracks_the_desired_path_itself_without_the_reference_model(odin):
    dt = 0.01
    r0 = REF(0.0)
    ctrl = RNNModelInversionSMC(odin, dt, reference_model=False)
    res = run_loop(plant=odin, controller=ctrl, reference=REF, actuators=Actuators(odin.thrusters),
                   timing=Timing(30.0, dt), eta0=r0.eta, nu0=np.linalg.solve(jacobian(r0.eta), r0.eta_dot))
    assert res.status == "ok"
    e = res.tracking_error()
    assert np.abs(e[res.t >= 5.0]).max() < 5e-3
    assert np.abs(e).max() < 3e-2


def test_batched_gains_equal_single_runs(odin):
    dt = 0.01
    lam = np.array([[5.0, 5.0, 5.0], [3.0, 4.0, 6.0]])
    eta0 = np.stack([ETA0, ETA0 + [0.1, 0, 0, 0, 0, 0]])
    kw = dict(plant=odin, reference=REF, actuators=Actuators(odin.thrusters), timing=Timing(3.0, dt), nu0=np.zeros((2, 6)))
    batch = run_loop(controller=RNNModelInversionSMC(odin, dt, Lambda=lam.tolist()), eta0=eta0, **kw)
    kw["nu0"] = np.zeros(6)
    for i in range(2):
        single = run_loop(controller=RNNModelInversionSMC(odin, dt, Lambda=lam[i].tolist()), eta0=eta0[i], **kw)
        np.testing.assert_allclose(batch.eta[i], single.eta, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(batch.diagnostics["h_hat"][i], single.diagnostics["h_hat"], rtol=1e-9, atol=1e-14)


def test_known_bound_robust_term_of_eq_48(odin):
    c = RNNIntegralSMC(odin, 0.01, robust="known_bound", phi=0.5)
    r = REF(1.0)
    f = fb(r.eta + [0.02, -0.01, 0, 0, 0, 0.004], r.eta_dot + [0.3, -0.002, 0, 0, 0, 0.01])
    c.reset(1.0, f, r)
    for k in range(3):
        c.step(1.0 + 0.01 * k, f, REF(1.0 + 0.01 * k))
        d = c.diagnostics
        np.testing.assert_allclose(d["F_hat"] - d["F_hat_network"], np.array([6.0, 3.0, 7.5]) * np.clip(d["s"] / 0.5, -1, 1),
                                   rtol=1e-12, atol=1e-14)
        np.testing.assert_array_equal(d["h_hat"], 0.0)
    assert np.any(np.abs(d["s"]) > 0.5) and np.any(np.abs(d["s"]) < 0.5)  # both branches of sat exercised


def test_safeguards_freeze_projection_leakage(odin):
    dt = 0.01
    r = REF(0.0)
    far = fb(ETA0 + [1.0, -1.0, 0, 0, 0, 0.5], [1.5, -1.0, 0, 0, 0, 0.5])  # saturating commands
    ref_k = [REF(k * dt) for k in range(4)]
    frozen = RNNModelInversionSMC(odin, dt, freeze_under_saturation="all")
    robust = RNNModelInversionSMC(odin, dt, freeze_under_saturation="robust")
    free = RNNModelInversionSMC(odin, dt, lambda_h=1e4, h_bound=2.0)
    for c in (frozen, robust, free):
        c.reset(0.0, far, r)
        for k in range(4):
            c.step(k * dt, far, ref_k[k])
        assert c.diagnostics["saturated"] == 1.0
    np.testing.assert_array_equal(frozen.h_hat, 0.0)
    np.testing.assert_array_equal(robust.h_hat, 0.0)
    w0 = initial_weights(4, 6, 3, seed=0)
    np.testing.assert_array_equal(frozen.network.weights.W, w0.W)
    assert not np.array_equal(robust.network.weights.W, w0.W)  # "robust" freezes ĥ only
    assert np.all(free.h_hat >= -2.0) and np.any(free.h_hat == -2.0)  # projection onto [−h̄, 0]
    # leakage: at s = 0 (first step, η_R(0) = η, at rest) ĥ decays by the factor (1 − σ_h dt)
    leak = RNNModelInversionSMC(odin, dt, h_leakage=0.5)
    rest = fb(ETA0, np.zeros(6))
    leak.reset(0.0, rest, r)
    leak.h_hat = np.full(3, -1.0)
    leak.step(0.0, rest, r)
    np.testing.assert_array_equal(leak.diagnostics["s"], 0.0)
    np.testing.assert_allclose(leak.h_hat, -1.0 * (1 - 0.5 * dt), rtol=1e-14)


def test_inputs_are_not_mutated(odin):
    r = REF(2.0)
    f = fb(ETA0, [0.2, 0.1, 0, 0, 0, 0.05])
    copies = [a.copy() for a in (*f[:3], r.eta, r.eta_dot, r.eta_ddot)]
    for c in (RNNModelInversionSMC(odin, 0.01), RNNIntegralSMC(odin, 0.01)):
        c.reset(2.0, f, r)
        c.step(2.0, f, r)
        c.step(2.01, f, r)
    for a, b in zip((*f[:3], r.eta, r.eta_dot, r.eta_ddot), copies):
        np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("cls, kw, msg", [
    (RNNModelInversionSMC, {"Lambda": 0.0}, "controller.Lambda"),
    (RNNModelInversionSMC, {"k": [5.0, -1.0, 5.0]}, "controller.k"),
    (RNNModelInversionSMC, {"lambda_W": -0.5}, "controller.lambda_W"),
    (RNNModelInversionSMC, {"freeze_under_saturation": "sometimes"}, "controller.freeze_under_saturation"),
    (RNNModelInversionSMC, {"omega_n": 0.0}, "controller.omega_n"),
    (RNNIntegralSMC, {"K": [6.0, 3.0]}, "controller.K"),
    (RNNIntegralSMC, {"reaching_exponent": 1.5}, "controller.reaching_exponent"),
    (RNNIntegralSMC, {"robust": "known_bound", "phi": 0.0}, "controller.phi"),
    (RNNIntegralSMC, {"observer_feed": "all"}, "controller.observer_feed"),
])
def test_parameters_are_validated(odin, cls, kw, msg):
    with pytest.raises(ValueError, match=msg.replace(".", r"\.")):
        cls(odin, 0.01, **kw)


@pytest.mark.parametrize("name", ["s000_rnn_smo", "s000_rnn_smo_nofault", "s001_asmo", "s001_hgo", "s001_tsmo"])
def test_bundled_scenarios_build_and_run(name):
    from pathlib import Path

    import auvftc.scenario as sc

    text = (Path(sc.__file__).parent / "bundled" / f"{name}.yaml").read_text()
    data = yaml.safe_load(text)
    data["timing"]["duration"] = 0.5
    data["metrics"]["t_start"] = 0.0
    for f in data.get("actuators", {}).get("faults", []):
        f["onset"] = 0.2  # inside the shortened run
    res = simulate(scenario_from_text(yaml.safe_dump(data), f"{name}.yaml"))
    assert res.status == "ok"
    assert {"s", "h_hat", "eta_R", "norm_W"} <= set(res.diagnostics)
    assert np.all(np.isfinite(res.estimates["eta_dot"]))
    assert np.isfinite(res.metrics["est_vel_rms_early"])
