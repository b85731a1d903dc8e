"""Compiled plant step: fixed-step RK4 of the 6-DOF vehicle, batched (numba).

This is the performance path of `VehicleModel.kinematics` + `VehicleModel.acceleration`
(the readable NumPy reference in `vehicle/model.py`); `tests/vehicle/test_kernel.py`
checks that both agree to round-off on random states, and `tests/vehicle/test_plant_fossen.py`
checks both against an independent implementation integrated by `scipy.integrate.solve_ivp`.
The state derivative is Fossen's relative-motion model (Fossen 2021, *Handbook of Marine
Craft Hydrodynamics and Motion Control*, 2nd ed., eqs. 2.53, 3.46, 4.6 and 10.138):

    η̇ = J(η) ν,
    M_RB ν̇ + M_A ν̇_r + C_RB(ν)ν + C_A(ν_r)ν_r + D(ν_r)ν_r + g(η) = τ + τ_d,
    ν_r = ν − ν_c,  ν_c = [Rᵀ(Θ) v_c; 0],  ν̇_c = [−S(ω) Rᵀ(Θ) v_c + Rᵀ(Θ) v̇_c; 0],

solved for ν̇ as ν̇ = M_s⁻¹ [τ + τ_d − C_RB(ν)ν − C_A(ν_r)ν_r − D(ν_r)ν_r − g(η) + M_A ν̇_c]
(M = M_RB + M_A). M_s⁻¹ is the inverse of the active-DOF mass sub-block embedded in a 6×6
zero matrix, so inactive DOFs keep ν̇ = 0. τ + τ_d is held constant over one call
(zero-order hold over the control period). The inertial current is evaluated at the
time of each RK4 stage as v_c(t_k + s) = v_c + s v̇_c with v_c and v̇_c given for the
period (exact for constant and linearly varying currents; a sampled random current is
passed with v̇_c = 0, i.e. held over the period, its rotational term −S(ω)Rᵀv_c kept).
"""

from __future__ import annotations

from typing import NamedTuple

import numba as nb
import numpy as np

from ..divergence import Divergence

__all__ = ["PlantParams", "plant_params", "rk4_steps", "inertial_matrices", "inertial_row", "inertial_scratch"]


class PlantParams(NamedTuple):
    """Vehicle parameters, each with a leading batch axis of length B (may be broadcast)."""

    M_RB: np.ndarray  # (B, 6, 6) symmetrised
    M_A: np.ndarray  # (B, 6, 6) symmetrised
    M_inv: np.ndarray  # (B, 6, 6) active-DOF inverse embedded
    D_L: np.ndarray  # (B, 6, 6)
    D_Q: np.ndarray  # (B, 6)
    W: np.ndarray  # (B,)
    Bf: np.ndarray  # (B,)
    r_g: np.ndarray  # (B, 3)
    r_b: np.ndarray  # (B, 3)


def plant_params(vehicles, batch: int) -> PlantParams:
    """Stack the parameters of one vehicle (broadcast) or a sequence of `batch` vehicles."""
    if not isinstance(vehicles, (list, tuple)):
        vehicles = [vehicles]
    if len(vehicles) not in (1, batch):
        raise ValueError(f"plant: got {len(vehicles)} vehicles for a batch of {batch}")

    def stack(fn, shape):
        a = np.ascontiguousarray(np.stack([np.asarray(fn(v), dtype=float) for v in vehicles]))
        return np.broadcast_to(a, (batch,) + shape) if len(vehicles) == 1 else a

    sym = lambda A: 0.5 * (A + A.T)  # noqa: E731
    return PlantParams(
        stack(lambda v: sym(v.M_RB), (6, 6)),
        stack(lambda v: sym(v.M_A), (6, 6)),
        stack(lambda v: v.M_inv, (6, 6)),
        stack(lambda v: v.D_L, (6, 6)),
        stack(lambda v: v.D_Q, (6,)),
        stack(lambda v: v.W, ()),
        stack(lambda v: v.B, ()),
        stack(lambda v: v.r_g, (3,)),
        stack(lambda v: v.r_b, (3,)),
    )


@nb.njit(cache=True, inline="always")
def _add_restoring(W, Bf, rg, rb, cf, sf, ct, st, out):
    # out += g(η), Fossen 2021 eq. 4.6 (NumPy reference: model.restoring_forces)
    d = W - Bf
    gx = rg[0] * W - rb[0] * Bf
    gy = rg[1] * W - rb[1] * Bf
    gz = rg[2] * W - rb[2] * Bf
    out[0] += d * st
    out[1] += -d * ct * sf
    out[2] += -d * ct * cf
    out[3] += -gy * ct * cf + gz * ct * sf
    out[4] += gz * st + gx * ct * cf
    out[5] += -gx * ct * sf - gy * st


@nb.njit(cache=True, inline="always")
def _momenta(M, x):
    # the six components of M x (the momenta a = M11 x1 + M12 x2, b = M21 x1 + M22 x2 of Fossen's C)
    a0 = a1 = a2 = b0 = b1 = b2 = 0.0
    for j in range(6):
        a0 += M[0, j] * x[j]
        a1 += M[1, j] * x[j]
        a2 += M[2, j] * x[j]
        b0 += M[3, j] * x[j]
        b1 += M[4, j] * x[j]
        b2 += M[5, j] * x[j]
    return a0, a1, a2, b0, b1, b2


@nb.njit(cache=True, inline="always")
def _coriolis_force(M, x, out):
    # out += C(x) x for Fossen's C from mass matrix M (symmetric): with a = M11 x1 + M12 x2,
    # b = M21 x1 + M22 x2, C(x) x = [x2 × a; x1 × a + x2 × b].
    a0, a1, a2, b0, b1, b2 = _momenta(M, x)
    u, v, w, p, q, r = x[0], x[1], x[2], x[3], x[4], x[5]
    out[0] += q * a2 - r * a1
    out[1] += r * a0 - p * a2
    out[2] += p * a1 - q * a0
    out[3] += v * a2 - w * a1 + q * b2 - r * b1
    out[4] += w * a0 - u * a2 + r * b0 - p * b2
    out[5] += u * a1 - v * a0 + p * b1 - q * b0


@nb.njit(cache=True)
def _derivative(eta, nu, tau, vc, vcd, M_RB, M_A, M_inv, D_L, D_Q, W, Bf, rg, rb, deta, dnu, nu_r, f):
    phi, theta, psi = eta[3], eta[4], eta[5]
    cf, sf = np.cos(phi), np.sin(phi)
    ct, st = np.cos(theta), np.sin(theta)
    cp, sp = np.cos(psi), np.sin(psi)
    R00, R01, R02 = cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st
    R10, R11, R12 = sp * ct, cp * cf + sf * st * sp, -cp * sf + st * sp * cf
    R20, R21, R22 = -st, ct * sf, ct * cf
    u, v, w, p, q, r = nu[0], nu[1], nu[2], nu[3], nu[4], nu[5]
    # kinematics η̇ = J(η) ν
    deta[0] = R00 * u + R01 * v + R02 * w
    deta[1] = R10 * u + R11 * v + R12 * w
    deta[2] = R20 * u + R21 * v + R22 * w
    tt = st / ct
    deta[3] = p + sf * tt * q + cf * tt * r
    deta[4] = cf * q - sf * r
    deta[5] = (sf * q + cf * r) / ct
    # relative velocity ν_r = ν − [Rᵀ V_c; 0]
    nu_r[0] = u - (R00 * vc[0] + R10 * vc[1] + R20 * vc[2])
    nu_r[1] = v - (R01 * vc[0] + R11 * vc[1] + R21 * vc[2])
    nu_r[2] = w - (R02 * vc[0] + R12 * vc[1] + R22 * vc[2])
    nu_r[3] = p
    nu_r[4] = q
    nu_r[5] = r
    for i in range(6):
        f[i] = 0.0
    _coriolis_force(M_RB, nu, f)
    _coriolis_force(M_A, nu_r, f)
    for i in range(6):
        acc = D_Q[i] * abs(nu_r[i]) * nu_r[i]
        for j in range(6):
            acc += D_L[i, j] * nu_r[j]
        f[i] += acc
    # restoring forces g(η) (Fossen eq. 4.6)
    _add_restoring(W, Bf, rg, rb, cf, sf, ct, st, f)
    # current acceleration in the body frame: ν̇_c = [Rᵀv_c × ω + Rᵀ v̇_c; 0] (−S(ω)x = x × ω)
    cu = nu_r[0] - u
    cv = nu_r[1] - v
    cw = nu_r[2] - w  # −Rᵀv_c
    ac0 = q * cw - r * cv + (R00 * vcd[0] + R10 * vcd[1] + R20 * vcd[2])
    ac1 = r * cu - p * cw + (R01 * vcd[0] + R11 * vcd[1] + R21 * vcd[2])
    ac2 = p * cv - q * cu + (R02 * vcd[0] + R12 * vcd[1] + R22 * vcd[2])
    for i in range(6):
        f[i] = tau[i] - f[i] + M_A[i, 0] * ac0 + M_A[i, 1] * ac1 + M_A[i, 2] * ac2
    for i in range(6):
        acc = 0.0
        for j in range(6):
            acc += M_inv[i, j] * f[j]
        dnu[i] = acc


@nb.njit(cache=True)
def _kinematics(e, n, out):
    phi, theta, psi = e[3], e[4], e[5]
    cf, sf = np.cos(phi), np.sin(phi)
    ct, st = np.cos(theta), np.sin(theta)
    cp, sp = np.cos(psi), np.sin(psi)
    u, v, w, p, q, r = n[0], n[1], n[2], n[3], n[4], n[5]
    out[0] = cp * ct * u + (-sp * cf + cp * st * sf) * v + (sp * sf + cp * cf * st) * w
    out[1] = sp * ct * u + (cp * cf + sf * st * sp) * v + (-cp * sf + st * sp * cf) * w
    out[2] = -st * u + ct * sf * v + ct * cf * w
    out[3] = p + sf * st / ct * q + cf * st / ct * r
    out[4] = cf * q - sf * r
    out[5] = (sf * q + cf * r) / ct


@nb.njit(cache=True)
def rk4_steps(eta, nu, tau, vc, vcd, dt, nsub, limits, eta_dot, code, M_RB, M_A, M_inv, D_L, D_Q, W, Bf, rg, rb):
    """Advance (η, ν) of shape (B, 6) by `nsub` RK4 steps of `dt`, in place.

    tau (B, 6) is τ + τ_d, held constant; vc (B, 3) and vcd (B, 3) are the inertial current
    v_c (m/s) and its rate v̇_c (m/s²) at the start of the call, the current at a stage
    time t_k + s being v_c + s v̇_c.
    Rows with code[b] != 0 on entry are frozen (not integrated). On exit eta_dot (B, 6)
    holds η̇ = J(η)ν of the new state and code[b] the first violated bound of
    limits = [max_speed, max_rate, max_position, max_pitch], as the value of a
    `auvftc.divergence.Divergence` member (NON_FINITE, SPEED, RATE, POSITION, PITCH,
    tested in that order); a row that violates a bound keeps the state it had before this call.
    """
    nb_ = eta.shape[0]
    k1e = np.empty(6)
    k1n = np.empty(6)
    k2e = np.empty(6)
    k2n = np.empty(6)
    k3e = np.empty(6)
    k3n = np.empty(6)
    k4e = np.empty(6)
    k4n = np.empty(6)
    te = np.empty(6)
    tn = np.empty(6)
    e0 = np.empty(6)
    n0 = np.empty(6)
    nu_r = np.empty(6)
    f = np.empty(6)
    vs = np.empty(3)
    h2 = 0.5 * dt
    h6 = dt / 6.0
    for b in range(nb_):
        if code[b] != 0:
            continue
        e = eta[b]
        n = nu[b]
        for i in range(6):
            e0[i] = e[i]
            n0[i] = n[i]
        vcb, vcdb, taub = vc[b], vcd[b], tau[b]
        args = (M_RB[b], M_A[b], M_inv[b], D_L[b], D_Q[b], W[b], Bf[b], rg[b], rb[b])
        for j in range(nsub):
            s0 = j * dt  # time of this step's start within the call
            for i in range(3):
                vs[i] = vcb[i] + s0 * vcdb[i]
            _derivative(e, n, taub, vs, vcdb, *args, k1e, k1n, nu_r, f)
            for i in range(6):
                te[i] = e[i] + h2 * k1e[i]
                tn[i] = n[i] + h2 * k1n[i]
            for i in range(3):
                vs[i] = vcb[i] + (s0 + h2) * vcdb[i]
            _derivative(te, tn, taub, vs, vcdb, *args, k2e, k2n, nu_r, f)
            for i in range(6):
                te[i] = e[i] + h2 * k2e[i]
                tn[i] = n[i] + h2 * k2n[i]
            _derivative(te, tn, taub, vs, vcdb, *args, k3e, k3n, nu_r, f)
            for i in range(6):
                te[i] = e[i] + dt * k3e[i]
                tn[i] = n[i] + dt * k3n[i]
            for i in range(3):
                vs[i] = vcb[i] + (s0 + dt) * vcdb[i]
            _derivative(te, tn, taub, vs, vcdb, *args, k4e, k4n, nu_r, f)
            for i in range(6):
                e[i] += h6 * (k1e[i] + 2.0 * k2e[i] + 2.0 * k3e[i] + k4e[i])
                n[i] += h6 * (k1n[i] + 2.0 * k2n[i] + 2.0 * k3n[i] + k4n[i])
        c = 0
        for i in range(6):
            if not (np.isfinite(e[i]) and np.isfinite(n[i])):
                c = Divergence.NON_FINITE
        if c == 0:
            for i in range(3):
                if abs(n[i]) > limits[0]:
                    c = Divergence.SPEED
            if c == 0:
                for i in range(3, 6):
                    if abs(n[i]) > limits[1]:
                        c = Divergence.RATE
            if c == 0:
                for i in range(3):
                    if abs(e[i]) > limits[2]:
                        c = Divergence.POSITION
            if c == 0 and abs(e[4]) > limits[3]:
                c = Divergence.PITCH
        if c != 0:
            code[b] = c
            for i in range(6):
                e[i] = e0[i]
                n[i] = n0[i]
        _kinematics(e, n, eta_dot[b])


@nb.njit(cache=True, inline="always")
def _sandwich(A, Jinv, Y, out):
    """out = J⁻ᵀ A J⁻¹ for the block-diagonal J⁻¹ = blockdiag(Rᵀ, T⁻¹) (Y: 6×6 workspace)."""
    for i in range(6):
        for j in range(6):
            k0 = 0 if j < 3 else 3
            acc = 0.0
            for k in range(k0, k0 + 3):
                acc += A[i, k] * Jinv[k, j]
            Y[i, j] = acc
    for i in range(6):
        k0 = 0 if i < 3 else 3
        for j in range(6):
            acc = 0.0
            for k in range(k0, k0 + 3):
                acc += Jinv[k, i] * Y[k, j]
            out[i, j] = acc


@nb.njit(cache=True, inline="always")
def _inverse_jacobian(cf, sf, ct, st, cp, sp, R, Jinv):
    """R (Fossen eq. 2.18) and the 3×3 blocks of J⁻¹ = blockdiag(Rᵀ, T⁻¹) (eq. 2.42); off-block entries untouched."""
    R[0, 0], R[0, 1], R[0, 2] = cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st
    R[1, 0], R[1, 1], R[1, 2] = sp * ct, cp * cf + sf * st * sp, -cp * sf + st * sp * cf
    R[2, 0], R[2, 1], R[2, 2] = -st, ct * sf, ct * cf
    for i in range(3):
        for j in range(3):
            Jinv[i, j] = R[j, i]
    Jinv[3, 3], Jinv[3, 4], Jinv[3, 5] = 1.0, 0.0, -st
    Jinv[4, 3], Jinv[4, 4], Jinv[4, 5] = 0.0, cf, ct * sf
    Jinv[5, 3], Jinv[5, 4], Jinv[5, 5] = 0.0, -sf, ct * cf


@nb.njit(cache=True, inline="always")
def inertial_mass(phi, theta, psi, M, R, Jinv, Y, out):
    """M_η = J⁻ᵀ M J⁻¹ (6×6) at the Euler angles (φ, θ, ψ), as `inertial_matrices` forms it.

    For kernels that need only the inertia: R, Y (3×3, 6×6) are workspaces and Jinv (6×6)
    must be zero outside its two 3×3 diagonal blocks (allocate it with np.zeros once).
    """
    _inverse_jacobian(np.cos(phi), np.sin(phi), np.cos(theta), np.sin(theta), np.cos(psi), np.sin(psi), R, Jinv)
    _sandwich(M, Jinv, Y, out)


@nb.njit(cache=True)
def inertial_row(e, d, M, D_L, D_Q, W, Bf, rg, rb, M_eta, C_eta, D_eta, g_eta, Jinv, Jdot, C, X, Y, Dm, R, S, nu, g):
    """One row of `inertial_matrices`: η = e, η̇ = d (6,) into M_eta, C_eta, D_eta (6, 6), g_eta (6,).

    Jinv and Jdot (6×6, zero off their diagonal 3×3 blocks on entry: only the blocks are written), C, X, Y, Dm
    (6×6), R, S (3×3), nu, g (6,) are workspaces, as `inertial_scratch` allocates them.
    """
    phi, theta, psi = e[3], e[4], e[5]
    cf, sf = np.cos(phi), np.sin(phi)
    ct, st = np.cos(theta), np.sin(theta)
    cp, sp = np.cos(psi), np.sin(psi)
    tt = st / ct
    _inverse_jacobian(cf, sf, ct, st, cp, sp, R, Jinv)  # R and J⁻¹ = blockdiag(Rᵀ, T⁻¹)
    for i in range(6):
        acc = 0.0
        for j in range(6):
            acc += Jinv[i, j] * d[j]
        nu[i] = acc
    p, q, r = nu[3], nu[4], nu[5]
    # J̇ = blockdiag(R S(ω), Ṫ) with Θ̇ = η̇[3:]
    S[0, 0], S[0, 1], S[0, 2] = 0.0, -r, q
    S[1, 0], S[1, 1], S[1, 2] = r, 0.0, -p
    S[2, 0], S[2, 1], S[2, 2] = -q, p, 0.0
    for i in range(3):
        for j in range(3):
            acc = 0.0
            for k in range(3):
                acc += R[i, k] * S[k, j]
            Jdot[i, j] = acc
    dphi, dtheta = d[3], d[4]
    sec2 = 1.0 / ct**2
    Jdot[3, 3], Jdot[3, 4], Jdot[3, 5] = 0.0, cf * tt * dphi + sf * sec2 * dtheta, -sf * tt * dphi + cf * sec2 * dtheta
    Jdot[4, 3], Jdot[4, 4], Jdot[4, 5] = 0.0, -sf * dphi, -cf * dphi
    Jdot[5, 3] = 0.0
    Jdot[5, 4] = cf / ct * dphi + sf * st / ct**2 * dtheta
    Jdot[5, 5] = -sf / ct * dphi + cf * st / ct**2 * dtheta
    # C(ν) from the total mass matrix (Fossen eq. 3.46)
    a0, a1, a2, c0, c1, c2 = _momenta(M, nu)
    for i in range(6):
        for j in range(6):
            C[i, j] = 0.0
    C[0, 4], C[0, 5], C[1, 3], C[1, 5], C[2, 3], C[2, 4] = a2, -a1, -a2, a0, a1, -a0
    for i in range(3):
        for j in range(3):
            C[3 + i, j] = C[i, 3 + j]
    C[3, 4], C[3, 5], C[4, 3], C[4, 5], C[5, 3], C[5, 4] = c2, -c1, -c2, c0, c1, -c0
    # X = C − M J⁻¹ J̇ (J⁻¹ and J̇ are block diagonal, so is their product)
    for i in range(6):
        for j in range(6):
            acc = 0.0
            if (i < 3) == (j < 3):
                k0 = 0 if i < 3 else 3
                for k in range(k0, k0 + 3):
                    acc += Jinv[i, k] * Jdot[k, j]
            Y[i, j] = acc
    for i in range(6):
        for j in range(6):
            k0 = 0 if j < 3 else 3
            acc = C[i, j]
            for k in range(k0, k0 + 3):
                acc -= M[i, k] * Y[k, j]
            X[i, j] = acc
    # sandwiches J⁻ᵀ A J⁻¹; J⁻¹ is block diagonal, so every product sums over one 3-block
    for i in range(6):
        for j in range(6):
            Dm[i, j] = D_L[i, j]
        Dm[i, i] += D_Q[i] * abs(nu[i])
    _sandwich(M, Jinv, Y, M_eta)
    _sandwich(X, Jinv, Y, C_eta)
    _sandwich(Dm, Jinv, Y, D_eta)
    # restoring (Fossen eq. 4.6), then g_η = J⁻ᵀ g
    for i in range(6):
        g[i] = 0.0
    _add_restoring(W, Bf, rg, rb, cf, sf, ct, st, g)
    for i in range(6):
        acc = 0.0
        for k in range(6):
            acc += Jinv[k, i] * g[k]
        g_eta[i] = acc


def inertial_scratch():
    """Workspaces of `inertial_row`: (Jinv, Jdot, C, X, Y, Dm, R, S, nu, g)."""
    return (np.zeros((6, 6)), np.zeros((6, 6)), np.zeros((6, 6)), np.empty((6, 6)), np.empty((6, 6)),
            np.empty((6, 6)), np.empty((3, 3)), np.empty((3, 3)), np.empty(6), np.empty(6))


@nb.njit(cache=True)
def inertial_matrices(eta, eta_dot, M, D_L, D_Q, W, Bf, rg, rb, M_eta, C_eta, D_eta, g_eta):
    """Batched inertial-frame model (compiled twin of `VehicleModel.inertial`).

    For rows b of eta, eta_dot (B, 6): ν = J⁻¹η̇ and
    M_η = J⁻ᵀMJ⁻¹, C_η = J⁻ᵀ(C(ν) − MJ⁻¹J̇)J⁻¹, D_η = J⁻ᵀD(ν)J⁻¹, g_η = J⁻ᵀg(η)
    (Fossen 2021 eqs. 7.190–7.192) as full 6×6 matrices; M is the symmetrised total
    mass matrix. The caller extracts the active-DOF sub-blocks.
    """
    Jinv = np.zeros((6, 6))
    Jdot = np.zeros((6, 6))
    C = np.zeros((6, 6))
    X = np.empty((6, 6))
    Y = np.empty((6, 6))
    Dm = np.empty((6, 6))
    R = np.empty((3, 3))
    S = np.empty((3, 3))
    nu = np.empty(6)
    g = np.empty(6)
    for b in range(eta.shape[0]):
        inertial_row(eta[b], eta_dot[b], M, D_L, D_Q, W, Bf, rg, rb, M_eta[b], C_eta[b], D_eta[b], g_eta[b],
                     Jinv, Jdot, C, X, Y, Dm, R, S, nu, g)
