"""PD/PID baseline controller (controllers/pd.py) on the seed-003 pool robot."""

from __future__ import annotations

import numpy as np
import pytest

from auvftc.controllers.pd import PDController
from auvftc.references import SetPoint
from auvftc.rotations import jacobian, rotation, wrap_angle
from auvftc.actuators import Actuators
from auvftc.simulation import Feedback, Timing, run_loop
from auvftc.vehicle import load_vehicle


def g_first_principles(veh, eta):
    """g(η) = −[f_g + f_b; r_g × f_g + r_b × f_b] with f_g = Rᵀ[0, 0, W], f_b = −Rᵀ[0, 0, B] (Fossen eq. 4.5)."""
    R = rotation(eta)
    f_g = R.T @ [0, 0, veh.W]
    f_b = -R.T @ [0, 0, veh.B]
    return -np.concatenate([f_g + f_b, np.cross(veh.r_g, f_g) + np.cross(veh.r_b, f_b)])


def feedback(eta, nu):
    eta, nu = np.asarray(eta, float), np.asarray(nu, float)
    return Feedback(eta, nu, jacobian(eta) @ nu)


def test_pd_closed_loop_converges_to_set_point():
    veh = load_vehicle("pool_robot_60kg")
    eta_d = np.array([0.5, -0.3, 0.4, 0.0, 0.0, 0.6])
    dt = 0.05
    ctrl = PDController(veh, dt, kp=[40, 40, 40, 20, 20, 20], kd=[80, 80, 80, 30, 30, 30])
    res = run_loop(
        plant=veh, controller=ctrl, reference=SetPoint(eta_d), actuators=Actuators(veh.thrusters),
        timing=Timing(40.0, dt, 2), eta0=np.zeros(6), nu0=np.zeros(6),
    )
    assert res.status == "ok"
    err = res.eta - eta_d
    err[:, 3:] = wrap_angle(err[:, 3:])
    # started 0.5 m / 0.6 rad away; ends within 5 mm / 5 mrad, at rest
    assert np.abs(err[0]).max() == pytest.approx(0.6)
    final = res.t >= 35.0
    assert np.abs(err[final]).max() < 5e-3
    assert np.abs(res.nu[final]).max() < 5e-3
    # commands stayed within the thruster limits (saturation is applied, and PD never blew up)
    assert np.all(np.abs(res.u_applied) <= 20.0 + 1e-12)
    np.testing.assert_allclose(res.tracking_error()[-1], err[-1], atol=1e-12)


@pytest.mark.parametrize(
    "eta",
    [
        [1.0, 2.0, 0.5, 0.2, -0.15, 0.3],
        [0.0, 0.0, 0.0, -0.4, 0.3, -2.0],
        [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    ],
)
def test_zero_error_output_is_allocated_restoring_compensation(eta):
    veh = load_vehicle("pool_robot_60kg")
    eta = np.array(eta)
    ctrl = PDController(veh, 0.05, kp=30.0, kd=50.0, ki=2.0)
    ref = SetPoint(eta)(0.0)
    fb = feedback(eta, np.zeros(6))
    ctrl.reset(0.0, fb, ref)
    u = ctrl.step(0.0, fb, ref)
    g = g_first_principles(veh, eta)
    # B is square and invertible for the pool robot: u = B⁻¹ g(η)
    np.testing.assert_allclose(u, np.linalg.solve(veh.thrusters.B, g), atol=1e-10)
    np.testing.assert_allclose(veh.thrusters.B @ u, g, atol=1e-10)
    # the integral of a zero error stays zero
    np.testing.assert_allclose(ctrl.step(0.05, fb, ref), u, atol=1e-12)
    # without compensation the output is zero
    ctrl0 = PDController(veh, 0.05, kp=30.0, kd=50.0, compensate_restoring=False)
    ctrl0.reset(0.0, fb, ref)
    np.testing.assert_allclose(ctrl0.step(0.0, fb, ref), 0.0, atol=1e-12)


def test_zero_error_output_overactuated_vehicle_is_minimum_norm_compensation():
    veh = load_vehicle("bluerov2_heavy")  # W ≠ B, 8 thrusters
    eta = np.array([0.0, 0.0, 2.0, 0.1, -0.2, 1.0])
    ctrl = PDController(veh, 0.05, kp=10.0, kd=10.0)
    ref = SetPoint(eta)(0.0)
    fb = feedback(eta, np.zeros(6))
    ctrl.reset(0.0, fb, ref)
    u = ctrl.step(0.0, fb, ref)
    g = g_first_principles(veh, eta)
    np.testing.assert_allclose(veh.input_matrix @ u, g, atol=1e-10)
    np.testing.assert_allclose(u, np.linalg.pinv(veh.input_matrix) @ g, atol=1e-10)


def test_pd_force_is_inertial_pd_mapped_to_body_frame():
    """τ = J(η)ᵀ(−K_p e − K_d ė) + g(η): a position error along North at heading ψ becomes a
    body force Rᵀ(ψ)[−k_p e_x, 0, 0]."""
    veh = load_vehicle("pool_robot_60kg")
    psi = 0.7
    eta = np.array([0.2, 0.0, 0.0, 0.0, 0.0, psi])
    nu = np.array([0.1, 0.0, 0.0, 0.0, 0.0, 0.05])
    kp, kd = 30.0, 50.0
    ctrl = PDController(veh, 0.05, kp=kp, kd=kd, compensate_restoring=False)
    ref = SetPoint(np.array([0, 0, 0, 0, 0, psi]))(0.0)
    fb = feedback(eta, nu)
    ctrl.reset(0.0, fb, ref)
    u = ctrl.step(0.0, fb, ref)
    e = eta - ref.eta
    e_dot = jacobian(eta) @ nu
    tau_expected = jacobian(eta).T @ (-kp * e - kd * e_dot)
    np.testing.assert_allclose(veh.thrusters.B @ u, tau_expected, atol=1e-10)
    np.testing.assert_allclose(tau_expected[:3], rotation(eta).T @ (-kp * e[:3] - kd * e_dot[:3]), atol=1e-12)


def test_pd_does_not_mutate_inputs_and_rejects_bad_gains():
    veh = load_vehicle("pool_robot_60kg")
    eta = np.array([0.3, -0.2, 0.1, 0.05, 0.02, 3.1])
    fb = feedback(eta, np.full(6, 0.1))
    ref = SetPoint(np.array([0, 0, 0, 0, 0, -3.1]))(0.0)
    arrays = (fb.eta, fb.nu, fb.eta_dot, *ref)
    copies = [a.copy() for a in arrays]
    ctrl = PDController(veh, 0.05, kp=10.0, kd=5.0, ki=1.0)
    ctrl.reset(0.0, fb, ref)
    ctrl.step(0.0, fb, ref)
    for a, c in zip(arrays, copies):
        np.testing.assert_array_equal(a, c)
    # the yaw error 3.1 − (−3.1) is wrapped to 6.2 − 2π (≈ −0.083 rad), not 6.2 rad
    level = np.array([0, 0, 0, 0, 0, 3.1])
    fb = feedback(level, np.zeros(6))
    c = PDController(veh, 0.05, kp=10.0, kd=0.0, compensate_restoring=False)
    c.reset(0.0, fb, ref)
    tau = veh.thrusters.B @ c.step(0.0, fb, ref)
    np.testing.assert_allclose(tau, [0, 0, 0, 0, 0, -10.0 * (6.2 - 2 * np.pi)], atol=1e-10)
    with pytest.raises(ValueError, match="kp"):
        PDController(veh, 0.05, kp=-1.0)
    with pytest.raises(ValueError, match="kd"):
        PDController(veh, 0.05, kd=[1.0, 2.0])
