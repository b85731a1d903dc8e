"""Seed 003's ESO-based integral SMC (controllers/ismc.py) on the 60 kg pool robot."""

from __future__ import annotations


import numpy as np
import pytest
from scipy.linalg import expm

from auvftc.controllers.ismc import TABLE_I, ESOIntegralSMC
from auvftc.environment import Environment, SinusoidalDisturbance
from auvftc.references import Sinusoid
from auvftc.rotations import body_to_inertial, jacobian, jacobian_dot, wrap_angle
from auvftc.actuators import Actuators
from auvftc.simulation import Feedback, Timing, run_loop
from auvftc.vehicle import load_vehicle

DT = 0.1  # seed 003 control sampling interval
REF_003 = Sinusoid(  # note 003 §5: x_r = 0.6 sin(t/20) + 1.2, y_r = 0.4 cos(t/20) + 1.2, z_r = 0.0025 t + 0.5
    offset=[1.2, 1.2, 0.5, 0, 0, 0], rate=[0, 0, 0.0025, 0, 0, 0], amplitude=[0.6, 0.4, 0, 0, 0, 0],
    omega=[1 / 20, 1 / 20, 0, 0, 0, 0], phase=[0, np.pi / 2, 0, 0, 0, 0],
)
K_P = np.array(TABLE_I["K_p"])
K_I = np.array(TABLE_I["K_i"])
K_SW = np.array(TABLE_I["K_sw"])
K_D, K_S = 0.1, 0.3


@pytest.fixture(scope="module")
def robot():
    return load_vehicle("pool_robot_60kg")


def r14(v, y, x2, x3, ref, s, rho, e):
    """(R14) in seed 003's own matrices (R2), built from the body-frame model — not from inverse_dynamics.

    U = L⁻¹ M* J⁻¹ {η̈_r − φ̂_c − x̂₃ − K_d⁻¹[K_p ê + K_i e + K_s s + (K_sw + λ_max(K_d) ρ̂₁) sgn(s)]}
    """
    J = jacobian(y)
    Jinv = np.linalg.inv(J)
    nu = Jinv @ x2
    Ms = v.mass_matrix
    JMi = J @ np.linalg.inv(Ms)
    C_eta = JMi @ v.coriolis_matrix(nu) @ Jinv - jacobian_dot(y, nu) @ Jinv
    D_eta = JMi @ v.damping(nu) @ Jinv
    G_eta = JMi @ v.restoring(y)
    phi_c = -C_eta @ x2 - D_eta @ x2 - G_eta
    e_hat = x2 - ref.eta_dot
    brace = ref.eta_ddot - phi_c - x3 - (K_P * e_hat + K_I * e + K_S * s + (K_SW + K_D * rho) * np.sign(s)) / K_D
    return np.linalg.solve(v.thrusters.B, Ms @ Jinv @ brace)


def test_step_is_eqs_32_34_in_the_note_form_r14(robot):
    """Three observer-mode steps; the third command equals (R14) with the integral and ρ̂₁ the paper prescribes."""
    v = robot
    rng = np.random.default_rng(3)
    ctrl = ESOIntegralSMC(v, DT, rho_1_0=0.2)
    s_prev, integ, rho = None, np.zeros(6), 0.2
    for k in range(3):
        t = 5.0 + k * DT
        ref = REF_003(t)
        y = ref.eta + rng.normal(scale=[0.05, 0.05, 0.05, 0.1, 0.1, 0.1])
        x2 = ref.eta_dot + rng.normal(scale=0.05, size=6)
        x3 = rng.normal(scale=0.02, size=6)
        fb = Feedback(y, np.linalg.solve(jacobian(y), x2), x2, x3)
        e = y - ref.eta
        e[3:] = wrap_angle(e[3:])
        e_hat = x2 - ref.eta_dot
        if k == 0:
            ctrl.reset(t, fb, ref)
            e0, ed0 = e, e_hat
        s = K_P * e + K_I * integ + K_D * e_hat - K_P * e0 - K_D * ed0  # eq. (27), s(0) = 0
        u = ctrl.step(t, fb, ref)
        np.testing.assert_allclose(ctrl.diagnostics["s"], s, atol=1e-13)
        if k == 0:
            np.testing.assert_array_equal(ctrl.diagnostics["s"], 0.0)  # exactly: sgn(s(0)) = 0
        assert ctrl.diagnostics["rho_1"] == pytest.approx(rho, rel=1e-13)
        s = ctrl.diagnostics["s"]  # its signs, where round-off leaves |s| ~ 1e-19
        np.testing.assert_allclose(u, r14(v, y, x2, x3, ref, s, rho, e), rtol=1e-10, atol=1e-10)
        integ = integ + DT * e  # rectangle rule
        rho = rho + DT * 1.0 * K_D * np.linalg.norm(s)  # eq. (35)
    assert np.linalg.norm(s) > 0 and rho > 0.2


def test_disturbance_none_means_no_compensation(robot):
    v = robot
    ref = REF_003(1.0)
    fb = Feedback(ref.eta + 0.01, np.zeros(6), np.zeros(6))
    H = np.array([0.02, -0.01, 0.03, 0.0, 0.01, -0.02])
    outs = {}
    for name, fbk, comp in (("none", fb, True), ("H", fb._replace(disturbance=H), True), ("H_off", fb._replace(disturbance=H), False)):
        c = ESOIntegralSMC(v, DT, compensate_disturbance=comp)
        c.reset(0.0, fbk, ref)
        outs[name] = c.step(0.0, fbk, ref)
    np.testing.assert_array_equal(outs["none"], outs["H_off"])
    # −Ĥ in the acceleration command: ΔU = −L⁻¹ M* J⁻¹ H
    dU = -np.linalg.solve(v.thrusters.B, v.mass_matrix @ np.linalg.solve(jacobian(fb.eta), H))
    np.testing.assert_allclose(outs["H"] - outs["none"], dU, rtol=1e-10, atol=1e-12)


def run(v, ctrl, eta0, duration=130.0, dt=DT, substeps=10, environment=None, saturation=True):
    return run_loop(
        plant=v, controller=ctrl, reference=REF_003, actuators=Actuators(v.thrusters, saturation=saturation),
        timing=Timing(duration, dt, substeps), eta0=eta0, nu0=np.zeros(6), environment=environment,
    )


def test_closed_loop_tracks_the_003_reference_nominal_true_state(robot):
    v = robot
    res = run(v, ESOIntegralSMC(v, DT), REF_003(0.0).eta)  # η(0) = η_r(0), ν(0) = 0
    assert res.status == "ok"
    e = res.tracking_error()
    steady = res.t >= 30.0
    assert np.abs(e).max() < 5e-3  # the initial ė(0) = −η̇_r(0) transient
    assert np.abs(e[steady]).max() < 1e-4  # m and rad
    assert np.all(np.abs(res.u_cmd) <= 20.0)  # never asked for more than the thrusters give
    rho = res.diagnostics["rho_1"]
    assert np.all(np.diff(rho) >= 0) and rho[-1] > 0  # eq. (35) is non-decreasing
    assert res.diagnostics["s"].shape == (res.t.size, 6)


def test_error_follows_the_sliding_surface_second_order_response(robot):
    """On s ≡ 0 each channel obeys K_d ë + K_p ė + K_i e = 0, from an initial offset.

    Nominal plant, true state, no saturation, dt = 0.01 s so the continuous-time prediction applies.
    """
    v = robot
    dt = 0.01
    e0 = np.array([0.03, -0.02, 0.02, 0.04, -0.03, 0.05])
    eta0 = REF_003(0.0).eta + e0
    res = run(v, ESOIntegralSMC(v, dt), eta0, duration=12.0, dt=dt, substeps=1, saturation=False)
    e = res.tracking_error()
    ed0 = -REF_003(0.0).eta_dot  # ν(0) = 0
    pred = np.empty_like(e)
    for i in range(6):
        E = expm(np.array([[0.0, 1.0], [-K_I[i] / K_D, -K_P[i] / K_D]]) * dt)  # exact transition over dt
        x = np.array([e0[i], ed0[i]])
        for k in range(res.t.size):
            pred[k, i] = x[0]
            x = E @ x
    scale = np.abs(e0) + np.abs(ed0)
    # sampling (zero-order hold, rectangle rule) leaves an O(dt) error: 0.2–2.8 % here, halving with dt
    assert np.all(np.abs(e - pred).max(axis=0) < 0.04 * scale)
    # the lightly damped ψ channel (ζ = 0.106, note G19) really oscillates, and so does the prediction
    assert e[:, 5].min() < -0.02


class InjectH:
    """Wraps the controller and hands it the true lumped acceleration H = J M⁻¹ d in Feedback.disturbance."""

    def __init__(self, ctrl, v, d_body):
        self.ctrl, self.v, self.d = ctrl, v, np.asarray(d_body, float)

    def _fb(self, fb):
        H = self.v.select(jacobian(fb.eta) @ (self.v.M_inv @ self.d))
        return fb._replace(disturbance=H)

    def reset(self, t0, fb, ref):
        self.ctrl.reset(t0, self._fb(fb), ref)

    def step(self, t, fb, ref):
        return self.ctrl.step(t, self._fb(fb), ref)

    @property
    def diagnostics(self):
        return self.ctrl.diagnostics


def test_closed_loop_with_constant_disturbance_and_its_known_estimate_still_tracks(robot):
    v = robot
    d = np.array([6.0, -4.0, 3.0, 0.8, -0.8, 0.5])  # N, N m, body frame
    env = lambda: Environment(disturbances=[SinusoidalDisturbance(amplitude=[0.0] * 6, omega=[0.0] * 6, offset=d.tolist())])
    eta0 = REF_003(0.0).eta
    with_H = run(v, InjectH(ESOIntegralSMC(v, DT), v, d), eta0, environment=env())
    without = run(v, ESOIntegralSMC(v, DT), eta0, environment=env())
    assert with_H.status == "ok" and without.status == "ok"
    e_H, e_0 = with_H.tracking_error(), without.tracking_error()
    steady = with_H.t >= 30.0
    assert np.abs(e_H).max() < 5e-3
    assert np.abs(e_H[steady]).max() < 1e-4
    # the compensation is what does it: without Ĥ the steady error is two orders of magnitude larger
    assert np.abs(e_0[steady]).max() > 100 * np.abs(e_H[steady]).max()


def test_boundary_layer_variant_tracks(robot):
    v = robot
    res = run(v, ESOIntegralSMC(v, DT, switching="saturation", boundary_layer=0.01), REF_003(0.0).eta, duration=60.0)
    assert res.status == "ok"
    assert np.abs(res.tracking_error()[res.t >= 30.0]).max() < 1e-4


def test_batched_feedback_and_gains_match_single_runs_and_inputs_untouched(robot):
    v = robot
    rng = np.random.default_rng(11)
    refs = [REF_003(2.0)] * 3
    ref = REF_003(2.0)
    eta = ref.eta + rng.normal(scale=0.02, size=(3, 6))
    nu = rng.normal(scale=0.02, size=(3, 6))
    fb = Feedback(eta, nu, body_to_inertial(eta, nu), rng.normal(scale=0.01, size=(3, 6)))
    for a in fb[:4]:
        a.setflags(write=False)
    K_s = np.array([[0.3] * 6, [0.5] * 6, [1.0] * 6])  # one gain set per run
    batch = ESOIntegralSMC(v, DT, K_s=K_s)
    batch.reset(0.0, fb, ref)
    ub = [batch.step(k * DT, fb, ref) for k in range(3)]
    for b in range(3):
        one = ESOIntegralSMC(v, DT, K_s=K_s[b].tolist())
        fb1 = Feedback(*(x[b] for x in fb[:4]))
        one.reset(0.0, fb1, refs[b])
        for k in range(3):
            np.testing.assert_allclose(ub[k][b], one.step(k * DT, fb1, refs[b]), rtol=1e-12, atol=1e-12)
    assert batch.diagnostics["rho_1"].shape == (3,)


def test_defaults_are_table_i_on_the_active_dofs_and_validation():
    odin = load_vehicle("odin")  # x, y, ψ
    c = ESOIntegralSMC(odin, DT)
    np.testing.assert_array_equal(c.K_p, K_P[[0, 1, 5]])
    np.testing.assert_array_equal(c.K_sw, K_SW[[0, 1, 5]])
    for kwargs, key in (
        ({"K_d": 0.0}, "controller.K_d"),
        ({"K_p": [1.0, 2.0]}, "controller.K_p"),
        ({"K_sw": -1.0}, "controller.K_sw"),
        ({"gamma_1": -1.0}, "controller.gamma_1"),
        ({"switching": "bang"}, "controller.switching"),
        ({"switching": "tanh", "boundary_layer": 0.0}, "controller.boundary_layer"),
    ):
        with pytest.raises(ValueError, match=f"^{key}:"):
            ESOIntegralSMC(odin, DT, **kwargs)




def test_table_i_satisfies_the_checkable_theorem_1_conditions():
    """Note 003 §4 / G20: λ_min(K_s) > λ_max(K_d)/2, K_sw ≻ 0, and K_d p² + K_p p + K_i Hurwitz per channel."""
    c = ESOIntegralSMC(load_vehicle("pool_robot_60kg"), DT)
    assert np.min(c.K_s) > np.max(c.K_d) / 2
    assert np.all(c.K_sw > 0)
    for kd, kp, ki in zip(c.K_d, c.K_p, c.K_i):
        assert np.all(np.roots([kd, kp, ki]).real < 0)
