"""The numba plant kernel (vehicle/kernel.py) against its readable NumPy reference.

The reference is VehicleModel.kinematics + VehicleModel.acceleration with the body-frame
current VehicleModel.current_body and its rate VehicleModel.current_body_rate, integrated by
a plain NumPy RK4 written here (a compiled kernel must agree with the NumPy functions to
round-off on random states).
"""

from __future__ import annotations

import numpy as np
import pytest

from auvftc.actuators import ThrusterConfig
from auvftc.divergence import Divergence
from auvftc.rotations import skew
from auvftc.vehicle import VehicleModel, load_vehicle, rigid_body_mass
from auvftc.vehicle.kernel import _derivative, plant_params, rk4_steps

NO_LIMITS = np.array([1e300, 1e300, 1e300, 10.0])
RTOL = 1e-12


def random_vehicle(rng, dofs=(0, 1, 2, 3, 4, 5)) -> VehicleModel:
    m = rng.uniform(10.0, 100.0)
    r_g = rng.uniform(-0.15, 0.15, 3)
    A = rng.normal(size=(3, 3))
    S = skew(r_g)
    M_RB = rigid_body_mass(m, A @ A.T + np.eye(3) - m * S @ S, r_g)
    G = rng.normal(size=(6, 6))
    M_A = 0.2 * m * (G @ G.T) / 6 + 0.5 * np.eye(6)  # random SPD, fully coupled
    L, K = rng.normal(size=(6, 6)), rng.normal(size=(6, 6))
    return VehicleModel(
        name="random", dofs=dofs, M_RB=M_RB, M_A=M_A,
        D_L=5.0 * (L @ L.T + K - K.T) + np.eye(6), D_Q=rng.uniform(0, 20, 6),
        W=9.81 * m, B=9.81 * m * rng.uniform(0.9, 1.1), r_g=r_g, r_b=rng.uniform(-0.15, 0.15, 3),
        thrusters=ThrusterConfig.generalized_force(-1e4, 1e4),
    )


def random_state(rng):
    eta = np.concatenate([rng.normal(size=3) * 5, rng.uniform(-1.2, 1.2, 3)])
    eta[5] *= 2.5
    nu = rng.normal(size=6) * np.array([1, 1, 1, 0.5, 0.5, 0.5])
    return eta, nu


def reference_f(veh, eta, nu, tau, vc, vcd=0.0):
    """(η̇, ν̇) from the NumPy model, current v_c and its rate v̇_c given in the inertial frame."""
    nu_c = veh.current_body(eta, vc)
    nu_c_dot = veh.current_body_rate(eta, nu, vc, vcd)
    return veh.kinematics(eta, nu), veh.acceleration(eta, nu, tau, nu_c=nu_c, nu_c_dot=nu_c_dot)


def reference_rk4(veh, eta, nu, tau, vc, dt, nsteps=1, vcd=np.zeros(3)):
    for j in range(nsteps):
        s0 = j * dt
        k1 = reference_f(veh, eta, nu, tau, vc + s0 * vcd, vcd)
        k2 = reference_f(veh, eta + 0.5 * dt * k1[0], nu + 0.5 * dt * k1[1], tau, vc + (s0 + dt / 2) * vcd, vcd)
        k3 = reference_f(veh, eta + 0.5 * dt * k2[0], nu + 0.5 * dt * k2[1], tau, vc + (s0 + dt / 2) * vcd, vcd)
        k4 = reference_f(veh, eta + dt * k3[0], nu + dt * k3[1], tau, vc + (s0 + dt) * vcd, vcd)
        eta = eta + dt / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
        nu = nu + dt / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
    return eta, nu


def force_scale(veh, eta, nu, tau, vc, vcd=0.0):
    """Magnitude of the terms summed in ν̇, mapped through |M⁻¹|: the round-off yardstick."""
    nu_r = nu - veh.current_body(eta, vc)
    terms = (
        np.abs(tau)
        + np.abs(veh.M_A) @ np.abs(veh.current_body_rate(eta, nu, vc, vcd))
        + np.abs(veh.coriolis(nu, nu_r))
        + np.abs(veh.damping(nu_r)) @ np.abs(nu_r)
        + np.abs(veh.restoring(eta))
        + veh.W + veh.B
    )
    return np.abs(veh.M_inv) @ terms


def kernel_derivative(veh, eta, nu, tau, vc, vcd=np.zeros(3)):
    p = plant_params(veh, 1)
    deta, dnu, nu_r, f = np.empty(6), np.empty(6), np.empty(6), np.empty(6)
    _derivative(
        np.array(eta), np.array(nu), np.array(tau), np.array(vc), np.array(vcd, dtype=float),
        p.M_RB[0], p.M_A[0], p.M_inv[0], p.D_L[0], p.D_Q[0], float(p.W[0]), float(p.Bf[0]), p.r_g[0], p.r_b[0],
        deta, dnu, nu_r, f,
    )
    return deta, dnu


def kernel_step(vehicles, eta, nu, tau, vc, dt, nsub=1, limits=NO_LIMITS, code=None, vcd=None):
    eta = np.array(eta, dtype=float)
    nu = np.array(nu, dtype=float)
    B = eta.shape[0]
    eta_dot = np.zeros((B, 6))
    code = np.zeros(B, dtype=np.int64) if code is None else np.array(code, dtype=np.int64)
    p = plant_params(vehicles, B)
    vc = np.array(vc, dtype=float)
    vcd = np.zeros_like(vc) if vcd is None else np.array(vcd, dtype=float)
    rk4_steps(eta, nu, np.array(tau, dtype=float), vc, vcd, dt, nsub, np.asarray(limits, dtype=float),
              eta_dot, code, *p)
    return eta, nu, eta_dot, code


CASES = [(seed, dofs) for seed in range(6) for dofs in [(0, 1, 2, 3, 4, 5)]] + [
    (50, (0, 1, 5)), (51, (5,)), (52, (0, 1, 2, 5)),
]


@pytest.mark.parametrize("seed, dofs", CASES)
def test_derivative_matches_numpy_model(seed, dofs):
    rng = np.random.default_rng(seed)
    veh = random_vehicle(rng, dofs)
    for _ in range(10):
        eta, nu = random_state(rng)
        eta, nu = veh.mask(eta), veh.mask(nu)
        tau = rng.normal(size=6) * 100
        vc = rng.normal(size=3) * 0.5
        vcd = rng.normal(size=3) * 0.2
        deta_ref, dnu_ref = reference_f(veh, eta, nu, tau, vc, vcd)
        deta, dnu = kernel_derivative(veh, eta, nu, tau, vc, vcd)
        np.testing.assert_allclose(deta, deta_ref, rtol=RTOL, atol=RTOL * np.abs(nu).max() / np.cos(eta[4]))
        np.testing.assert_allclose(dnu, dnu_ref, rtol=RTOL, atol=RTOL * force_scale(veh, eta, nu, tau, vc, vcd).max())
        inactive = [i for i in range(6) if i not in dofs]
        np.testing.assert_array_equal(dnu[inactive], 0.0)


@pytest.mark.parametrize("name", ["pool_robot_60kg", "bluerov2_heavy", "odin", "beaver2", "rexrov_ropos", "torpedo_70kg"])
def test_derivative_matches_numpy_model_bundled(name):
    veh = load_vehicle(name)
    rng = np.random.default_rng(7)
    for _ in range(10):
        eta, nu = random_state(rng)
        eta, nu = veh.mask(eta), veh.mask(nu)
        tau, vc = rng.normal(size=6) * 20, rng.normal(size=3) * 0.3
        deta_ref, dnu_ref = reference_f(veh, eta, nu, tau, vc)
        deta, dnu = kernel_derivative(veh, eta, nu, tau, vc)
        np.testing.assert_allclose(deta, deta_ref, rtol=RTOL, atol=RTOL * np.abs(nu).max() / np.cos(eta[4]))
        np.testing.assert_allclose(dnu, dnu_ref, rtol=RTOL, atol=RTOL * force_scale(veh, eta, nu, tau, vc).max())


@pytest.mark.parametrize("seed, dofs", CASES)
@pytest.mark.parametrize("nsub", [1, 3])
def test_rk4_steps_match_numpy_rk4(seed, dofs, nsub):
    rng = np.random.default_rng(1000 + seed)
    veh = random_vehicle(rng, dofs)
    dt = 0.01
    for _ in range(3):
        eta0, nu0 = random_state(rng)
        eta0, nu0 = veh.mask(eta0), veh.mask(nu0)
        tau, vc, vcd = rng.normal(size=6) * 100, rng.normal(size=3) * 0.5, rng.normal(size=3) * 0.2
        eta_ref, nu_ref = reference_rk4(veh, eta0, nu0, tau, vc, dt, nsub, vcd)
        eta, nu, eta_dot, code = kernel_step(veh, eta0[None], nu0[None], tau[None], vc[None], dt, nsub, vcd=vcd[None])
        assert code[0] == 0
        scale = dt * nsub * force_scale(veh, eta0, nu0, tau, vc, vcd).max()
        np.testing.assert_allclose(nu[0], nu_ref, rtol=RTOL, atol=RTOL * (np.abs(nu0).max() + scale))
        np.testing.assert_allclose(eta[0], eta_ref, rtol=RTOL, atol=RTOL * (np.abs(eta0).max() + 1.0))
        # η̇ returned is J(η)ν of the new state
        np.testing.assert_allclose(eta_dot[0], veh.kinematics(eta[0], nu[0]), rtol=RTOL, atol=RTOL * (1 + np.abs(nu[0]).max()))


def test_batched_rows_equal_single_rows():
    rng = np.random.default_rng(77)
    vehicles = [random_vehicle(rng) for _ in range(5)]
    states = [random_state(rng) for _ in range(5)]
    eta = np.array([s[0] for s in states])
    nu = np.array([s[1] for s in states])
    tau = rng.normal(size=(5, 6)) * 50
    vc = rng.normal(size=(5, 3)) * 0.4
    eb, nb, edb, cb = kernel_step(vehicles, eta, nu, tau, vc, 0.02, 4)
    for i in range(5):
        e1, n1, ed1, c1 = kernel_step(vehicles[i], eta[i : i + 1], nu[i : i + 1], tau[i : i + 1], vc[i : i + 1], 0.02, 4)
        np.testing.assert_array_equal(eb[i], e1[0])
        np.testing.assert_array_equal(nb[i], n1[0])
        np.testing.assert_array_equal(edb[i], ed1[0])
        assert cb[i] == c1[0] == 0
    # one vehicle broadcast over the batch equals the list of that vehicle repeated
    e_bc, n_bc, _, _ = kernel_step(vehicles[0], eta, nu, tau, vc, 0.02, 4)
    e_ls, n_ls, _, _ = kernel_step([vehicles[0]] * 5, eta, nu, tau, vc, 0.02, 4)
    np.testing.assert_array_equal(e_bc, e_ls)
    np.testing.assert_array_equal(n_bc, n_ls)


def test_plant_params_rejects_wrong_vehicle_count():
    rng = np.random.default_rng(1)
    with pytest.raises(ValueError, match="vehicles"):
        plant_params([random_vehicle(rng), random_vehicle(rng)], 3)


# ---------------------------------------------------------------- limits
def _limit_batch():
    """Five rows of a neutral, undamped, restoring-free vehicle with known motion.

    With τ = 0 and no rotation, ν stays constant and η moves in a straight line, so which
    row crosses which bound within one step of dt = 0.1 is known by hand.
    """
    veh = VehicleModel(
        name="plain", dofs=(0, 1, 2, 3, 4, 5), M_RB=np.diag([10.0] * 3 + [1.0] * 3), M_A=np.zeros((6, 6)),
        D_L=np.zeros((6, 6)), D_Q=np.zeros(6), W=0.0, B=0.0, r_g=np.zeros(3), r_b=np.zeros(3),
        thrusters=ThrusterConfig.generalized_force(-1, 1),
    )
    limits = np.array([2.0, 1.0, 100.0, np.radians(85.0)])
    eta = np.zeros((6, 6))
    nu = np.zeros((6, 6))
    nu[0, 0] = 0.5  # row 0: fine
    nu[1, 1] = 2.5  # row 1: speed 2.5 > 2 m/s                      -> SPEED
    nu[2, 3] = 1.5  # row 2: roll rate 1.5 > 1 rad/s                -> RATE
    eta[3, 0], nu[3, 0] = 99.99, 1.0  # row 3: x = 100.09 > 100 m     -> POSITION
    eta[4, 4], nu[4, 4] = np.radians(84.0), 0.5  # row 4: θ = 84° + 2.9° > 85° -> PITCH
    nu[5, 0], eta[5, 0] = 3.0, 500.0  # row 5: speed and position both violated: first bound (speed) -> SPEED
    return veh, eta, nu, limits


def test_rows_exceeding_limits_get_code_and_keep_pre_step_state():
    veh, eta0, nu0, limits = _limit_batch()
    tau = np.zeros((6, 6))
    vc = np.zeros((6, 3))
    eta, nu, eta_dot, code = kernel_step(veh, eta0, nu0, tau, vc, 0.1, 1, limits)
    D = Divergence
    assert code.tolist() == [0, D.SPEED, D.RATE, D.POSITION, D.PITCH, D.SPEED]
    np.testing.assert_array_equal(eta[1:], eta0[1:])
    np.testing.assert_array_equal(nu[1:], nu0[1:])
    # the good row moved
    assert eta[0, 0] == pytest.approx(0.05, rel=1e-12)
    np.testing.assert_allclose(nu[0], nu0[0], atol=1e-15)
    # η̇ of a stopped row is J(η)ν of its (restored) state
    np.testing.assert_allclose(eta_dot[3], veh.kinematics(eta0[3], nu0[3]), atol=1e-15)


def test_non_finite_row_gets_its_code_and_frozen_rows_are_skipped():
    veh, eta0, nu0, limits = _limit_batch()
    tau = np.zeros((6, 6))
    tau[0, 0] = np.nan  # row 0 becomes non-finite
    eta, nu, _, code = kernel_step(veh, eta0, nu0, tau, np.zeros((6, 3)), 0.1, 1, limits)
    assert code[0] == Divergence.NON_FINITE
    np.testing.assert_array_equal(eta[0], eta0[0])
    np.testing.assert_array_equal(nu[0], nu0[0])
    # rows flagged on entry are not integrated and keep their code
    code_in = np.array([7, 0, 0, 0, 0, 0])
    nu_ok = np.zeros((6, 6))
    nu_ok[:, 0] = 0.5
    eta, nu, _, code = kernel_step(veh, np.zeros((6, 6)), nu_ok, np.zeros((6, 6)), np.zeros((6, 3)), 0.1, 1, limits, code_in)
    assert code.tolist() == [7, 0, 0, 0, 0, 0]
    assert eta[0, 0] == 0.0
    np.testing.assert_allclose(eta[1:, 0], 0.05, rtol=1e-12)


# ------------------------------------------------ compiled inertial-frame model
@pytest.mark.parametrize("seed, dofs", CASES)
def test_compiled_inertial_model_matches_numpy_reference(seed, dofs):
    """VehicleModel.inertial (numba `inertial_matrices`) against VehicleModel.inertial_reference."""
    rng = np.random.default_rng(2000 + seed)
    veh = random_vehicle(rng, dofs)
    eta = np.array([veh.mask(random_state(rng)[0]) for _ in range(8)]).reshape(2, 4, 6)
    nu = np.array([veh.mask(random_state(rng)[1]) for _ in range(8)]).reshape(2, 4, 6)
    eta_dot = nu  # any η̇
    got = veh.inertial(eta, eta_dot)
    ref = veh.inertial_reference(eta, eta_dot)
    n = veh.n
    for name, a, b in zip(("M", "C", "D", "g"), got, ref):
        assert a.shape == b.shape == ((2, 4, n, n) if name != "g" else (2, 4, n)), name
        axes = (-1,) if name == "g" else (-2, -1)
        scale = np.abs(b).max(axis=axes, keepdims=True) + 1.0  # per state
        bad = np.abs(a - b) > RTOL * np.abs(b) + 1e-12 * scale
        assert not bad.any(), (name, np.max(np.abs(a - b) / scale))
    # a single state and a broadcast pose give the same numbers as the batch
    one = veh.inertial(eta[1, 2], eta_dot[1, 2])
    for a, b in zip(one, got):
        np.testing.assert_allclose(a, b[1, 2], rtol=1e-14, atol=1e-14)
    bc = veh.inertial(eta[0, 0], eta_dot[0])
    for a, b in zip(bc, veh.inertial_reference(np.broadcast_to(eta[0, 0], (4, 6)), eta_dot[0])):
        np.testing.assert_allclose(a, b, rtol=RTOL, atol=1e-11 * (1 + np.abs(b).max()))
