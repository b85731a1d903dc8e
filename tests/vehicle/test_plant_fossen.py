"""The true plant against an independent implementation of Fossen's relative-motion model.

    M_RB ν̇ + M_A ν̇_r + C_RB(ν)ν + C_A(ν_r)ν_r + D(ν_r)ν_r + g(η) = τ,   ν_r = ν − ν_c,
    ν_c = [Rᵀ v_c; 0],   ν̇_c = [−S(ω) Rᵀ v_c; 0]   (constant inertial current v_c)

The reference here shares no code with the package: the rotation comes from
`scipy.spatial.transform.Rotation`, the Coriolis forces from Kirchhoff's equations
(p = Mν; force [ω × p₁; ω × p₂ + v × p₁]), the restoring forces from the weight and
buoyancy vectors rotated into the body frame, and ν̇_c from a central difference of
Rᵀ(Θ(t)) v_c along the motion. It is integrated by `scipy.integrate.solve_ivp`
(DOP853, rtol 1e-12) and compared with the compiled RK4 plant: the error must be
integration error (falling ≈ 16× when the step halves), and far below the effect of
the added-mass current term that the plant previously left out.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.spatial.transform import Rotation

from auvftc.vehicle import load_vehicle
from auvftc.vehicle.kernel import plant_params, rk4_steps

V_C = np.array([0.5, -0.3, 0.1])  # inertial current (m/s)


def _rot(eta):
    phi, theta, psi = eta[3:]
    return Rotation.from_euler("ZYX", [psi, theta, phi]).as_matrix()  # R_b^n = Rz Ry Rx


def _euler_rates(eta, omega):
    phi, theta = eta[3], eta[4]
    sf, cf, ct, tt = np.sin(phi), np.cos(phi), np.cos(theta), np.tan(theta)
    T = np.array([[1, sf * tt, cf * tt], [0, cf, -sf], [0, sf / ct, cf / ct]])
    return T @ omega


def _kirchhoff(M, x):
    """C(x) x from Kirchhoff's equations with momentum p = M x."""
    p = M @ x
    v, w = x[:3], x[3:]
    return np.concatenate([np.cross(w, p[:3]), np.cross(w, p[3:]) + np.cross(v, p[:3])])


class Reference:
    """Fossen's relative-motion model written from scratch for one vehicle."""

    def __init__(self, veh, v_c, added_mass_on_relative=True):
        self.M_RB = 0.5 * (veh.M_RB + veh.M_RB.T)
        self.M_A = 0.5 * (veh.M_A + veh.M_A.T)
        self.D_L, self.D_Q = np.array(veh.D_L), np.array(veh.D_Q)
        self.W, self.B = float(veh.W), float(veh.B)
        self.r_g, self.r_b = np.array(veh.r_g), np.array(veh.r_b)
        self.v_c = v_c
        self.relative = added_mass_on_relative

    def nu_c(self, eta):
        return np.concatenate([_rot(eta).T @ self.v_c, np.zeros(3)])

    def rhs(self, t, x, tau):
        eta, nu = x[:6], x[6:]
        R = _rot(eta)
        nu_r = nu - self.nu_c(eta)
        f_g = R.T @ np.array([0.0, 0.0, self.W])
        f_b = R.T @ np.array([0.0, 0.0, -self.B])
        g = -np.concatenate([f_g + f_b, np.cross(self.r_g, f_g) + np.cross(self.r_b, f_b)])
        damping = self.D_L @ nu_r + self.D_Q * np.abs(nu_r) * nu_r
        force = tau - _kirchhoff(self.M_RB, nu) - _kirchhoff(self.M_A, nu_r) - damping - g
        eta_dot = np.concatenate([R @ nu[:3], _euler_rates(eta, nu[3:])])
        if self.relative:
            # ν̇_c along the motion, by a central difference of ν_c(η(t)) with η̇ fixed
            h = 1e-6
            nu_c_dot = (self.nu_c(eta + h * eta_dot) - self.nu_c(eta - h * eta_dot)) / (2 * h)
            force = force + self.M_A @ nu_c_dot
        nu_dot = np.linalg.solve(self.M_RB + self.M_A, force)
        return np.concatenate([eta_dot, nu_dot])

    def solve(self, x0, tau, T):
        sol = solve_ivp(self.rhs, (0.0, T), x0, args=(tau,), method="DOP853", rtol=1e-12, atol=1e-12)
        assert sol.success
        return sol.y[:, -1]


def _ours(veh, x0, tau, T, dt):
    eta, nu = x0[None, :6].copy(), x0[None, 6:].copy()
    n = int(round(T / dt))
    code = np.zeros(1, dtype=np.int64)
    eta_dot = np.zeros((1, 6))
    rk4_steps(eta, nu, tau[None], V_C[None], np.zeros((1, 3)), dt, n, np.array([1e9, 1e9, 1e9, 1.5]), eta_dot, code, *plant_params(veh, 1))
    assert code[0] == 0
    return np.concatenate([eta[0], nu[0]])


CASES = {
    # (vehicle, initial ν, constant τ): a body starting at rest, and one rotating about all axes
    "rexrov_ropos-at-rest": ("rexrov_ropos", np.zeros(6), np.array([300.0, -200.0, 100.0, 0.0, 0.0, 50.0])),
    "rexrov_ropos-rotating": ("rexrov_ropos", np.array([0.2, 0.1, 0.0, 0.15, -0.1, 0.3]), np.array([200.0, 100.0, 0.0, 40.0, 30.0, 100.0])),
    "bluerov2_heavy-at-rest": ("bluerov2_heavy", np.zeros(6), np.array([20.0, -10.0, 5.0, 0.0, 0.0, 2.0])),
    "bluerov2_heavy-rotating": ("bluerov2_heavy", np.array([0.1, 0.0, 0.05, 0.3, -0.2, 0.5]), np.array([10.0, 5.0, 0.0, 1.0, 1.0, 2.0])),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_plant_matches_solve_ivp_with_current(case):
    name, nu0, tau = CASES[case]
    veh = load_vehicle(name)
    x0 = np.concatenate([np.array([0.0, 0.0, 5.0, 0.05, -0.05, 0.3]), nu0])
    T = 4.0
    exact = Reference(veh, V_C).solve(x0, tau, T)
    errors = [np.abs(_ours(veh, x0, tau, T, dt) - exact).max() for dt in (0.08, 0.04)]
    # fourth order: halving the step divides the error by about 16
    assert 10.0 < errors[0] / errors[1] < 24.0, errors
    # the fine-step error is integration error only, far below the M_A ν̇_c effect itself
    simplified = Reference(veh, V_C, added_mass_on_relative=False).solve(x0, tau, T)
    effect = np.abs(simplified - exact).max()
    assert errors[1] < 1e-3 * effect, (errors, effect)


@pytest.mark.parametrize("name", ["rexrov_ropos", "bluerov2_heavy", "pool_robot_60kg", "torpedo_70kg"])
def test_numpy_model_term_by_term(name):
    """VehicleModel.acceleration with current_body_rate equals the independent right-hand side."""
    veh = load_vehicle(name)
    ref = Reference(veh, V_C)
    rng = np.random.default_rng(3)
    for _ in range(20):
        eta = np.concatenate([rng.normal(size=3), rng.uniform(-1.0, 1.0, 3)])
        nu = rng.normal(size=6) * 0.5
        tau = rng.normal(size=6) * 50
        expected = ref.rhs(0.0, np.concatenate([eta, nu]), tau)[6:]
        nu_c = veh.current_body(eta, V_C)
        got = veh.acceleration(eta, nu, tau, nu_c=nu_c, nu_c_dot=veh.current_body_rate(eta, nu, V_C))
        np.testing.assert_allclose(got, expected, rtol=1e-7, atol=1e-8 * np.abs(expected).max())
