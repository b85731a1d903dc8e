"""VehicleModel (vehicle/model.py) and the bundled vehicle library.

Properties of every term (C skew-symmetric, damping dissipative, restoring from first
principles), energy balance of simulated trajectories, agreement of the inertial-frame
model with the body-frame one, DOF subsets, validation and the library's provenance.
"""

from __future__ import annotations

import dataclasses
from importlib import resources

import numpy as np
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from auvftc.actuators import ThrusterConfig
from auvftc.references import SetPoint
from auvftc.rotations import jacobian, jacobian_dot, rotation, skew
from auvftc.actuators import Actuators
from auvftc.simulation import Timing, run_loop
from auvftc.vehicle import (
    VehicleModel,
    coriolis_from_mass,
    list_vehicles,
    load_vehicle,
    restoring_forces,
    rigid_body_mass,
)

FAST = settings(max_examples=50, deadline=None)
ALL = (0, 1, 2, 3, 4, 5)
finite = st.floats(-3.0, 3.0, allow_nan=False, allow_infinity=False)
mat6 = arrays(np.float64, (6, 6), elements=finite)
vec6 = arrays(np.float64, (6,), elements=finite)
vec3 = arrays(np.float64, (3,), elements=st.floats(-0.5, 0.5))


# ---------------------------------------------------------------- helpers
def random_vehicle(rng, dofs=ALL, damping=True, neutral=False, **override) -> VehicleModel:
    """A physically consistent random vehicle: SPD M_RB (from I_g > 0), SPD M_A, dissipative D."""
    m = rng.uniform(10.0, 100.0)
    r_g = rng.uniform(-0.1, 0.1, 3)
    A = rng.normal(size=(3, 3))
    I_g = A @ A.T + np.eye(3)
    S = skew(r_g)
    I_o = I_g - m * S @ S  # parallel-axis theorem (Fossen eq. 3.37)
    M_RB = rigid_body_mass(m, I_o, r_g)
    G = rng.normal(size=(6, 6))
    M_A = 0.2 * m * (G @ G.T) / 6 + 0.5 * np.eye(6)
    if damping:
        L, K = rng.normal(size=(6, 6)), rng.normal(size=(6, 6))
        D_L = 5.0 * (L @ L.T + (K - K.T)) + np.eye(6)
        D_Q = rng.uniform(0.0, 20.0, 6)
    else:
        D_L, D_Q = np.zeros((6, 6)), np.zeros(6)
    W = 9.81 * m
    if neutral:
        B, r_b = W, r_g.copy()
    else:
        B, r_b = W * rng.uniform(0.95, 1.05), rng.uniform(-0.1, 0.1, 3)
    kw = dict(
        name="random", dofs=dofs, M_RB=M_RB, M_A=M_A, D_L=D_L, D_Q=D_Q, W=W, B=B, r_g=r_g, r_b=r_b,
        thrusters=ThrusterConfig.generalized_force(-1e4, 1e4),
    )
    kw.update(override)
    return VehicleModel(**kw)


def random_state(rng, n=None, pitch=1.2):
    shape = () if n is None else (n,)
    eta = np.concatenate([rng.normal(size=shape + (3,)), rng.uniform(-pitch, pitch, shape + (3,))], axis=-1)
    eta[..., 5] *= 2.5
    nu = rng.normal(size=shape + (6,)) * np.array([1, 1, 1, 0.5, 0.5, 0.5])
    return eta, nu


class ZeroController:
    def __init__(self, m):
        self.m = m

    def reset(self, t0, feedback, ref):
        pass

    def step(self, t, feedback, ref):
        return np.zeros(np.shape(feedback.eta)[:-1] + (self.m,))

    @property
    def diagnostics(self):
        return {}


class ConstantController(ZeroController):
    def __init__(self, u):
        self.u = np.asarray(u, dtype=float)

    def step(self, t, feedback, ref):
        return self.u.copy()


def spd(A):
    return A @ A.T + 0.1 * np.eye(A.shape[0])


def mv(A, x):
    return np.einsum("...ij,...j->...i", A, x)


# ---------------------------------------------------------------- Coriolis
@FAST
@given(mat6, vec6)
def test_coriolis_from_mass_is_skew_symmetric(A, nu):
    M = spd(A)
    C = coriolis_from_mass(M, nu)
    np.testing.assert_allclose(C, -C.T, atol=1e-12)
    assert nu @ C @ nu == pytest.approx(0.0, abs=1e-9 * (1 + np.abs(M).max() * (nu @ nu)))


@FAST
@given(mat6, mat6, vec6, st.floats(-2, 2), st.floats(-2, 2))
def test_coriolis_from_mass_is_linear_in_mass_and_symmetrises(A, Bm, nu, a, b):
    """C is linear in M, so C_RB(ν) + C_A(ν) = C(M_RB + M_A)(ν); only the symmetric part of M counts."""
    np.testing.assert_allclose(
        coriolis_from_mass(a * A + b * Bm, nu),
        a * coriolis_from_mass(A, nu) + b * coriolis_from_mass(Bm, nu),
        atol=1e-10,
    )
    np.testing.assert_allclose(coriolis_from_mass(A, nu), coriolis_from_mass(0.5 * (A + A.T), nu), atol=1e-12)


@FAST
@given(st.floats(1.0, 200.0), arrays(np.float64, (3, 3), elements=finite), vec3, vec6)
def test_rigid_body_coriolis_matches_newton_euler(m, A, r_g, nu):
    """C_RB(ν)ν = [m(ω×v + ω×(ω×r_g)); ω×(I_o ω) + m r_g×(ω×v)] (Newton–Euler about CO, Fossen eq. 3.29–3.30),
    independent of the matrix parametrisation."""
    I_o = spd(A)
    M_RB = rigid_body_mass(m, I_o, r_g)
    v, w = nu[:3], nu[3:]
    expected = np.concatenate([
        m * (np.cross(w, v) + np.cross(w, np.cross(w, r_g))),
        np.cross(w, I_o @ w) + m * np.cross(r_g, np.cross(w, v)),
    ])
    got = coriolis_from_mass(M_RB, nu) @ nu
    np.testing.assert_allclose(got, expected, atol=1e-9 * (1 + m) * (1 + np.abs(nu).max()) ** 2 * (1 + np.abs(I_o).max()))
    # M_RB ν̇ reproduces the inertial terms m(v̇ + ω̇×r_g), I_o ω̇ + m r_g×v̇
    nd = nu[::-1]
    np.testing.assert_allclose(
        M_RB @ nd,
        np.concatenate([m * (nd[:3] + np.cross(nd[3:], r_g)), I_o @ nd[3:] + m * np.cross(r_g, nd[:3])]),
        atol=1e-9 * (1 + m) * (1 + np.abs(I_o).max()) * (1 + np.abs(nd).max()),
    )


def test_rigid_body_mass_diagonal_inertia_and_symmetry():
    M = rigid_body_mass(10.0, [1.0, 2.0, 3.0], [0.1, -0.2, 0.3])
    np.testing.assert_allclose(M, M.T, atol=0)
    np.testing.assert_allclose(M[:3, :3], 10 * np.eye(3))
    np.testing.assert_allclose(np.diag(M)[3:], [1.0, 2.0, 3.0])
    # upper-right block −m S(r_g) with S([x, y, z]) = [[0, −z, y], [z, 0, −x], [−y, x, 0]]
    np.testing.assert_allclose(M[:3, 3:], -10 * np.array([[0, -0.3, -0.2], [0.3, 0, -0.1], [0.2, 0.1, 0]]))


def test_added_mass_coriolis_hand_form_diagonal():
    """Fossen 2021 eq. 6.51 for a diagonal added mass (positive magnitudes a_i = −X_u̇, …)."""
    a1, a2, a3, a4, a5, a6 = 6.0, 7.0, 18.0, 0.2, 0.15, 0.25
    u, v, w, p, q, r = 0.3, -0.4, 0.5, 0.1, -0.2, 0.7
    expected = np.array([
        [0, 0, 0, 0, a3 * w, -a2 * v],
        [0, 0, 0, -a3 * w, 0, a1 * u],
        [0, 0, 0, a2 * v, -a1 * u, 0],
        [0, a3 * w, -a2 * v, 0, a6 * r, -a5 * q],
        [-a3 * w, 0, a1 * u, -a6 * r, 0, a4 * p],
        [a2 * v, -a1 * u, 0, a5 * q, -a4 * p, 0],
    ])
    C = coriolis_from_mass(np.diag([a1, a2, a3, a4, a5, a6]), np.array([u, v, w, p, q, r]))
    np.testing.assert_allclose(C, expected, atol=1e-15)


def test_coriolis_batch_shape():
    rng = np.random.default_rng(3)
    M = spd(rng.normal(size=(6, 6)))
    nu = rng.normal(size=(4, 2, 6))
    C = coriolis_from_mass(M, nu)
    assert C.shape == (4, 2, 6, 6)
    np.testing.assert_allclose(C[3, 1], coriolis_from_mass(M, nu[3, 1]), atol=1e-14)


def test_vehicle_coriolis_force_energy_neutral_and_relative_to_current():
    rng = np.random.default_rng(4)
    veh = random_vehicle(rng)
    for _ in range(20):
        _, nu = random_state(rng)
        assert nu @ veh.coriolis(nu) == pytest.approx(0.0, abs=1e-10 * (1 + np.abs(veh.coriolis(nu)).max()))
        nu_r = nu - np.array([0.3, -0.2, 0.1, 0, 0, 0])
        expected = coriolis_from_mass(veh.M_RB, nu) @ nu + coriolis_from_mass(veh.M_A, nu_r) @ nu_r
        np.testing.assert_allclose(veh.coriolis(nu, nu_r), expected, atol=1e-10)
        np.testing.assert_allclose(veh.coriolis_matrix(nu) @ nu, veh.coriolis(nu), atol=1e-10)


# ----------------------------------------------------------------- damping
@FAST
@given(st.integers(0, 2**31 - 1), arrays(np.float64, (6,), elements=st.floats(-10, 10)))
def test_damping_is_dissipative(seed, nu_r):
    veh = random_vehicle(np.random.default_rng(seed))
    D = veh.damping(nu_r)
    assert nu_r @ D @ nu_r >= -1e-12 * (1 + nu_r @ nu_r)
    # D(ν_r) = D_L + diag(D_Q |ν_r|)
    np.testing.assert_allclose(D, veh.D_L + np.diag(veh.D_Q * np.abs(nu_r)), atol=1e-12)


def test_damping_batch_shape():
    veh = random_vehicle(np.random.default_rng(5))
    nu = np.random.default_rng(6).normal(size=(3, 4, 6))
    D = veh.damping(nu)
    assert D.shape == (3, 4, 6, 6)
    np.testing.assert_allclose(D[2, 3], veh.damping(nu[2, 3]), atol=0)


# --------------------------------------------------------------- restoring
@FAST
@given(arrays(np.float64, (6,), elements=st.floats(-3, 3)), st.floats(0, 1e4))
def test_restoring_zero_when_neutral_and_centred(eta, W):
    np.testing.assert_allclose(restoring_forces(W, W, np.zeros(3), np.zeros(3), eta), 0.0, atol=1e-9)


@FAST
@given(
    arrays(np.float64, (6,), elements=st.floats(-3, 3)),
    st.floats(0, 1e3), st.floats(0, 1e3), vec3, vec3,
)
def test_restoring_from_first_principles(eta, W, B, r_g, r_b):
    """g(η) = −[f_g + f_b; r_g × f_g + r_b × f_b], f_g = Rᵀ[0,0,W], f_b = −Rᵀ[0,0,B] (Fossen eq. 4.5)."""
    R = rotation(eta)
    f_g = R.T @ [0, 0, W]
    f_b = -R.T @ [0, 0, B]
    expected = -np.concatenate([f_g + f_b, np.cross(r_g, f_g) + np.cross(r_b, f_b)])
    np.testing.assert_allclose(restoring_forces(W, B, r_g, r_b, eta), expected, atol=1e-9 * (1 + W + B))


def test_restoring_hand_value_pitched_vehicle():
    """θ = 30°, W = 100 N, B = 90 N, r_g = [0.2, 0, 0.1], r_b = 0 in Fossen eq. 4.6, by hand."""
    eta = np.array([1.0, 2.0, 3.0, 0.0, np.radians(30.0), 0.4])
    c30 = np.sqrt(3) / 2
    expected = [
        10 * 0.5,  # (W − B) sin θ
        0.0,  # −(W − B) cos θ sin φ
        -10 * c30,  # −(W − B) cos θ cos φ
        0.0,  # −(y_g W − y_b B) cθ cφ + (z_g W − z_b B) cθ sφ
        10 * 0.5 + 20 * c30,  # (z_g W − z_b B) sθ + (x_g W − x_b B) cθ cφ
        0.0,  # −(x_g W − x_b B) cθ sφ − (y_g W − y_b B) sθ
    ]
    np.testing.assert_allclose(restoring_forces(100.0, 90.0, [0.2, 0, 0.1], [0, 0, 0], eta), expected, atol=1e-12)
    # bottom-heavy, neutrally buoyant, rolled 30°: righting roll moment z_g W sin φ only
    g = restoring_forces(100.0, 100.0, [0, 0, 0.1], [0, 0, 0], np.array([0, 0, 0, np.radians(30), 0, 0]))
    np.testing.assert_allclose(g, [0, 0, 0, 10 * 0.5, 0, 0], atol=1e-12)


def test_restoring_batch_shapes():
    eta = np.random.default_rng(7).uniform(-1, 1, size=(5, 6))
    W = np.linspace(90, 110, 5)
    g = restoring_forces(W, 100.0, [0, 0, 0.1], [0, 0, 0], eta)
    assert g.shape == (5, 6)
    for i in range(5):
        np.testing.assert_allclose(g[i], restoring_forces(W[i], 100.0, [0, 0, 0.1], [0, 0, 0], eta[i]), atol=0)


# ------------------------------------------------------------------ energy
def _simulate_free(veh, eta0, nu0, duration=3.0, dt=0.02, substeps=2):
    res = run_loop(
        plant=veh, controller=ZeroController(veh.m), reference=SetPoint(np.zeros(6)),
        actuators=Actuators(veh.thrusters), timing=Timing(duration, dt, substeps), eta0=eta0, nu0=nu0,
    )
    assert res.status == "ok", res.reason
    M = veh.mass_matrix
    return 0.5 * np.einsum("ti,ij,tj->t", res.nu, M, res.nu), res


@pytest.mark.parametrize("seed", [11, 12])
def test_kinetic_energy_conserved_without_damping(seed):
    """τ = 0, no current, W = B, r_g = r_b, D = 0: ½νᵀMν is a first integral (C skew-symmetric)."""
    rng = np.random.default_rng(seed)
    veh = random_vehicle(rng, damping=False, neutral=True)
    np.testing.assert_allclose(veh.restoring(rng.uniform(-1, 1, 6)), 0.0, atol=1e-9)
    nu0 = np.array([0.8, -0.5, 0.3, 0.25, -0.2, 0.3])
    E, res = _simulate_free(veh, np.array([0, 0, 0, 0.1, -0.1, 0.2]), nu0)
    assert np.max(np.abs(res.nu - nu0)) > 0.01  # the velocity does change (energy is exchanged)
    np.testing.assert_allclose(E, E[0], rtol=1e-9)


@pytest.mark.parametrize("seed", [21, 22])
def test_kinetic_energy_non_increasing_with_damping(seed):
    rng = np.random.default_rng(seed)
    veh = random_vehicle(rng, damping=True, neutral=True)
    E, _ = _simulate_free(veh, np.zeros(6), np.array([0.8, -0.5, 0.3, 0.25, -0.2, 0.3]))
    assert np.all(np.diff(E) <= 1e-12 * E[0])
    assert E[-1] < 0.9 * E[0]


def test_kinetic_energy_method():
    veh = random_vehicle(np.random.default_rng(8))
    nu = np.random.default_rng(9).normal(size=(3, 6))
    np.testing.assert_allclose(veh.kinetic_energy(nu), 0.5 * np.einsum("bi,ij,bj->b", nu, veh.mass_matrix, nu))


# -------------------------------------------------- inertial-frame model
def _check_inertial(veh, eta, nu, tau):
    _check_inertial_with(veh, eta, nu, tau, veh.inertial)
    _check_inertial_with(veh, eta, nu, tau, veh.inertial_reference)


def _check_inertial_with(veh, eta, nu, tau, inertial):
    d = list(veh.dofs)
    eta = veh.mask(eta)
    nu = veh.mask(nu)
    J = jacobian(eta)
    eta_dot = J @ nu
    nu_dot = veh.acceleration(eta, nu, tau)
    eta_ddot = J @ nu_dot + jacobian_dot(eta, nu) @ nu
    im = inertial(eta, eta_dot)
    Js = J[np.ix_(d, d)]
    lhs = im.M @ eta_ddot[d] + im.C @ eta_dot[d] + im.D @ eta_dot[d] + im.g
    rhs = np.linalg.solve(Js.T, tau[d])
    scale = np.abs(im.M @ eta_ddot[d]).max() + np.abs(im.C @ eta_dot[d]).max() + np.abs(im.D @ eta_dot[d]).max() + np.abs(im.g).max() + np.abs(rhs).max()
    np.testing.assert_allclose(lhs, rhs, atol=1e-10 * scale)
    # M_η symmetric positive definite
    np.testing.assert_allclose(im.M, im.M.T, atol=1e-10 * np.abs(im.M).max())
    assert np.linalg.eigvalsh(0.5 * (im.M + im.M.T)).min() > 0
    # η̇ᵀ (Ṁ_η − 2 C_η) η̇ = 0 is implied by skew C; check the quadratic form of D_η is dissipative
    assert eta_dot[d] @ im.D @ eta_dot[d] >= -1e-10 * scale


@pytest.mark.parametrize("seed", range(4))
def test_inertial_model_matches_body_model_random_vehicle(seed):
    rng = np.random.default_rng(100 + seed)
    veh = random_vehicle(rng)
    for _ in range(10):
        eta, nu = random_state(rng)
        _check_inertial(veh, eta, nu, rng.normal(size=6) * 50)


@pytest.mark.parametrize("name", ["pool_robot_60kg", "bluerov2_heavy", "odin", "beaver2", "rexrov_ropos", "torpedo_70kg"])
def test_inertial_model_matches_body_model_bundled(name):
    veh = load_vehicle(name)
    rng = np.random.default_rng(200)
    for _ in range(10):
        eta, nu = random_state(rng)
        _check_inertial(veh, eta, nu, rng.normal(size=6) * 20)


def test_inertial_model_batched_equals_single():
    veh = random_vehicle(np.random.default_rng(300))
    rng = np.random.default_rng(301)
    eta, nu = random_state(rng, n=4)
    eta_dot = mv(jacobian(eta), nu)
    im = veh.inertial(eta, eta_dot)
    assert im.M.shape == (4, 6, 6) and im.g.shape == (4, 6)
    for i in range(4):
        one = veh.inertial(eta[i], eta_dot[i])
        for a, b in zip(im, one):
            np.testing.assert_allclose(a[i], b, rtol=1e-12, atol=1e-12)


# --------------------------------------------------------------- DOF subsets
def test_horizontal_subset_is_constrained_six_dof_model():
    """Reduced model = 6-DOF equations on the active rows with the inactive DOFs held at zero."""
    rng = np.random.default_rng(400)
    v6 = random_vehicle(rng)
    fields = {f.name: getattr(v6, f.name) for f in dataclasses.fields(v6) if f.init}
    v3 = VehicleModel(**{**fields, "dofs": (0, 1, 5)})
    s = [0, 1, 5]
    for _ in range(10):
        eta, nu = random_state(rng)
        eta[[2, 3, 4]] = 0.0
        nu[[2, 3, 4]] = 0.0
        tau = rng.normal(size=6) * 30
        rhs = tau - v6.coriolis(nu) - v6.damping(nu) @ nu - v6.restoring(eta)
        expected = np.zeros(6)
        expected[s] = np.linalg.solve(v6.mass_matrix[np.ix_(s, s)], rhs[s])
        np.testing.assert_allclose(v3.acceleration(eta, nu, tau), expected, rtol=1e-10, atol=1e-10)
    assert v3.n == 3 and v3.input_matrix.shape == (3, v3.m)


def _decoupled_vehicle(dofs):
    return VehicleModel(
        name="decoupled", dofs=dofs,
        M_RB=rigid_body_mass(50.0, [4.0, 5.0, 6.0], [0, 0, 0]), M_A=np.diag([10.0, 20.0, 30.0, 1.0, 2.0, 3.0]),
        D_L=np.diag([10.0, 15.0, 20.0, 3.0, 4.0, 5.0]), D_Q=np.array([20.0, 30.0, 40.0, 1.0, 2.0, 3.0]),
        W=490.5, B=490.5, r_g=np.zeros(3), r_b=np.zeros(3),
        thrusters=ThrusterConfig.generalized_force(-100.0, 100.0),
    )


def test_horizontal_subset_equals_six_dof_in_plane_motion():
    """A vehicle with decoupled matrices and no restoring moments stays in the horizontal plane,
    and its 6-DOF trajectory equals the 3-DOF [x, y, ψ] model's."""
    v6, v3 = _decoupled_vehicle(ALL), _decoupled_vehicle((0, 1, 5))
    eta0 = np.array([1.0, -2.0, 0.0, 0.0, 0.0, 0.3])
    nu0 = np.array([0.5, -0.2, 0.0, 0.0, 0.0, 0.1])
    u = np.array([20.0, -10.0, 0.0, 0.0, 0.0, 3.0])
    kw = dict(reference=SetPoint(np.zeros(6)), timing=Timing(3.0, 0.05, 2), eta0=eta0, nu0=nu0)
    r6 = run_loop(plant=v6, controller=ConstantController(u), actuators=Actuators(v6.thrusters), **kw)
    r3 = run_loop(plant=v3, controller=ConstantController(u), actuators=Actuators(v3.thrusters), **kw)
    np.testing.assert_allclose(r6.eta[:, [2, 3, 4]], 0.0, atol=1e-14)
    np.testing.assert_allclose(r6.nu[:, [2, 3, 4]], 0.0, atol=1e-14)
    np.testing.assert_allclose(r6.eta, r3.eta, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(r6.nu, r3.nu, rtol=1e-12, atol=1e-12)
    assert np.abs(r3.eta[-1] - eta0).max() > 0.5  # it did move


def _closed_under_J(dofs, rng):
    """Inactive DOFs held at zero stay at zero: η̇_inactive = J[inactive, active](η) ν_active = 0."""
    inactive = [i for i in range(6) if i not in dofs]
    for _ in range(5):
        eta = np.zeros(6)
        eta[list(dofs)] = rng.uniform(-1.2, 1.2, len(dofs))
        if np.any(jacobian(eta)[np.ix_(inactive, dofs)] != 0.0):
            return False
    return True


def _accepted_subsets():
    out = []
    for mask in range(1, 64):
        dofs = tuple(i for i in range(6) if mask >> i & 1)
        try:
            VehicleModel(**{**_base_kwargs(), "dofs": dofs})
        except ValueError as exc:
            assert "dofs" in str(exc)
            continue
        out.append(dofs)
    return out


def test_named_dof_sets_are_closed_and_accepted():
    rng = np.random.default_rng(500)
    for dofs in [(0, 1, 2, 3, 4, 5), (0, 1, 5), (5,), (0, 1, 2, 5), (2, 5), (3, 4, 5), (0, 1, 2, 3), (0, 1, 2, 4), (3,), (0, 1, 2)]:
        assert _closed_under_J(dofs, rng), dofs
        VehicleModel(**{**_base_kwargs(), "dofs": dofs})


def test_accepted_dof_subsets_are_closed_under_J():
    """Every DOF subset a vehicle accepts is one in which the inactive DOFs, held at zero, stay
    at zero under η̇ = J(η)ν; otherwise "inactive DOFs stay zero" is not a model."""
    rng = np.random.default_rng(501)
    not_closed = [d for d in _accepted_subsets() if not _closed_under_J(d, rng)]
    assert not_closed == []


@pytest.mark.parametrize("dofs", [(0, 5), (1, 5), (0, 2, 5), (0, 1, 3), (2, 4), (1, 2, 5)])
def test_coupled_dof_subsets_rejected(dofs):
    assert not _closed_under_J(dofs, np.random.default_rng(502))
    with pytest.raises(ValueError, match="dofs"):
        VehicleModel(**{**_base_kwargs(), "dofs": dofs})


def test_reduced_model_inactive_accelerations_are_zero():
    v1 = _decoupled_vehicle((5,))
    a = v1.acceleration(np.array([0, 0, 0, 0.3, 0.2, 0.1]), np.ones(6), np.ones(6) * 10)
    np.testing.assert_array_equal(a[:5], 0.0)
    # yaw only: m_66 ṙ = N − d_r r − d_rr |r| r with the decoupled matrices
    nu = np.zeros(6)
    nu[5] = 0.5
    a = v1.acceleration(np.zeros(6), nu, np.array([0, 0, 0, 0, 0, 4.0]))
    assert a[5] == pytest.approx((4.0 - 5.0 * 0.5 - 3.0 * 0.25) / (6.0 + 3.0), rel=1e-13)


def test_select_embed_mask_roundtrip():
    v3 = _decoupled_vehicle((0, 1, 5))
    x = np.arange(12.0).reshape(2, 6)
    np.testing.assert_array_equal(v3.select(x), x[:, [0, 1, 5]])
    np.testing.assert_array_equal(v3.embed(v3.select(x)), v3.mask(x))
    np.testing.assert_array_equal(v3.mask(x)[:, [2, 3, 4]], 0.0)
    assert list(v3.angle_index) == [2]


# --------------------------------------------------------------- library
VEHICLES = list_vehicles()
TAGS = {"published", "derived", "reconstructed", "placeholder"}


def test_library_is_not_empty():
    assert {"pool_robot_60kg", "bluerov2_heavy"} <= set(VEHICLES)


@pytest.mark.parametrize("name", VEHICLES)
def test_bundled_vehicle_mass_spd_and_damping_dissipative(name):
    veh = load_vehicle(name)
    d = list(veh.dofs)
    M = veh.mass_matrix[np.ix_(d, d)]
    np.testing.assert_allclose(M, M.T, atol=1e-9 * np.abs(M).max())
    assert np.linalg.eigvalsh(M).min() > 0
    np.testing.assert_allclose(veh.M_inv[np.ix_(d, d)] @ M, np.eye(len(d)), atol=1e-9)
    DL = veh.D_L[np.ix_(d, d)]
    assert np.linalg.eigvalsh(0.5 * (DL + DL.T)).min() >= -1e-12
    assert np.all(veh.D_Q[d] >= 0)
    rng = np.random.default_rng(0)
    for _ in range(50):
        nu_r = veh.mask(rng.normal(size=6) * rng.uniform(0.01, 3.0))
        assert nu_r @ veh.damping(nu_r) @ nu_r >= 0
    assert veh.W > 0 and veh.B > 0
    assert veh.input_matrix.shape == (veh.n, veh.m)
    assert np.linalg.matrix_rank(veh.input_matrix) == veh.n  # fully actuated on its active DOFs


def _walk_numbers(node, path, sources, found):
    """Every number in a vehicle file must sit inside a {value, tag, source, note} item."""
    if isinstance(node, dict):
        if "value" in node:
            assert set(node) <= {"value", "tag", "source", "note"}, path
            assert node.get("tag") in TAGS, f"{path}: tag {node.get('tag')!r}"
            assert node.get("source") in sources, f"{path}: source {node.get('source')!r}"
            found[path] = node["tag"]
            return
        for k, v in node.items():
            if path == "" and k in ("dofs", "sources", "key", "name", "description"):
                continue
            _walk_numbers(v, f"{path}.{k}" if path else k, sources, found)
    elif isinstance(node, list):
        for i, v in enumerate(node):
            _walk_numbers(v, f"{path}[{i}]", sources, found)
    else:
        assert not isinstance(node, (int, float)) or isinstance(node, bool), f"{path}: untagged number {node!r}"


@pytest.mark.parametrize("name", VEHICLES)
def test_bundled_vehicle_every_number_has_provenance(name):
    text = (resources.files("auvftc.vehicle.library") / f"{name}.yaml").read_text()
    data = yaml.safe_load(text)
    found: dict[str, str] = {}
    _walk_numbers(data, "", data["sources"], found)
    assert found, "no numeric items"
    veh = load_vehicle(name)
    items = veh.provenance["items"]
    for path, tag in found.items():
        assert items[path]["tag"] == tag, path
    assert set(veh.provenance["sources"]) == set(data["sources"])


def test_load_vehicle_unknown_name():
    with pytest.raises(ValueError, match="unknown vehicle"):
        load_vehicle("no_such_vehicle")


# ------------------------------------------------------------- validation
def _base_kwargs():
    return dict(
        name="v", dofs=ALL, M_RB=np.diag([10.0] * 3 + [1.0] * 3), M_A=np.zeros((6, 6)), D_L=np.eye(6), D_Q=np.zeros(6),
        W=98.1, B=98.1, r_g=np.zeros(3), r_b=np.zeros(3), thrusters=ThrusterConfig.generalized_force(-10, 10),
    )


@pytest.mark.parametrize(
    "change, pattern",
    [
        ({"M_A": -20.0 * np.eye(6)}, "positive definite"),
        ({"M_A": np.diag([0, 0, 0, 0, 0, -1.0])}, "positive definite"),
        ({"M_A": np.triu(np.ones((6, 6)), 1)}, "not symmetric"),
        ({"D_L": -np.eye(6)}, "damping"),
        ({"D_L": np.diag([1, 1, 1, 1, 1, -0.5])}, "dissipative"),
        ({"D_Q": -np.ones(6)}, "quadratic damping"),
        ({"M_RB": np.eye(5)}, r"M_RB.*shape"),
        ({"M_A": np.zeros((6, 5))}, r"M_A.*shape"),
        ({"D_L": np.eye(3)}, r"D_L.*shape"),
        ({"D_Q": np.zeros(5)}, r"D_Q.*shape"),
        ({"r_g": np.zeros(2)}, r"r_g.*shape"),
        ({"r_b": np.zeros(4)}, r"r_b.*shape"),
        ({"dofs": (0, 6)}, "dofs"),
        ({"dofs": (1, 0)}, "dofs"),
        ({"dofs": ()}, "dofs"),
        ({"W": -1.0}, "weight"),
        ({"M_RB": np.full((6, 6), np.nan)}, "non-finite"),
    ],
)
def test_construction_rejects_bad_parameters(change, pattern):
    with pytest.raises(ValueError, match=pattern):
        VehicleModel(**{**_base_kwargs(), **change})


def test_inactive_blocks_are_not_validated():
    # a yaw-only vehicle only needs an SPD yaw sub-block
    M_RB = np.diag([-1.0, 0, 0, 0, 0, 2.0])
    v = VehicleModel(**{**_base_kwargs(), "dofs": (5,), "M_RB": M_RB, "D_L": np.diag([-1.0, 0, 0, 0, 0, 1.0])})
    assert v.M_inv[5, 5] == pytest.approx(0.5)
    np.testing.assert_array_equal(v.M_inv[:5], 0.0)


def test_arrays_are_read_only_and_instance_frozen():
    user = _base_kwargs()
    M_RB = user["M_RB"].copy()
    veh = VehicleModel(**user)
    for attr in ("M_RB", "M_A", "D_L", "D_Q", "r_g", "r_b", "M_inv"):
        arr = getattr(veh, attr)
        assert not arr.flags.writeable, attr
        with pytest.raises(ValueError):
            arr[..., 0] = 1.0
    for arr in (veh.thrusters.B, veh.thrusters.u_min, veh.thrusters.u_max):
        with pytest.raises(ValueError):
            arr[0] = 1.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        veh.W = 1.0
    # the model copied the caller's arrays
    user["M_RB"][0, 0] = 1e6
    np.testing.assert_array_equal(veh.M_RB, M_RB)
    # derived matrices handed out do not alias the model
    Mm = veh.mass_matrix
    Mm[0, 0] = -5.0
    assert veh.mass_matrix[0, 0] == M_RB[0, 0]
    bundled = load_vehicle("pool_robot_60kg")
    with pytest.raises(ValueError):
        bundled.M_RB[0, 0] = 0.0
