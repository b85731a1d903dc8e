"""Kinematics of a marine craft: rotation matrices, Euler-angle rates and the 6-DOF Jacobian.

Conventions (Fossen, *Handbook of Marine Craft Hydrodynamics and Motion Control*,
2nd ed., 2021, §2.2): NED inertial frame, body frame at CO, zyx Euler angles
Θ = [φ, θ, ψ]. With η = [x, y, z, φ, θ, ψ] and ν = [u, v, w, p, q, r],

    η̇ = J(η) ν,   J(η) = blockdiag(R(Θ), T(Θ))            (Fossen eq. 2.53)

R(Θ) = R_z(ψ) R_y(θ) R_x(φ) (eq. 2.18) and T(Θ) maps body rates to Euler-angle
rates (eq. 2.41); T is singular at θ = ±π/2.

Every function accepts arbitrary leading batch dimensions: vectors are
``(..., 6)`` or ``(..., 3)``, matrices ``(..., k, k)``.
"""

from __future__ import annotations

import numba as nb
import numpy as np

__all__ = [
    "skew",
    "wrap_angle",
    "rotation",
    "euler_rate_matrix",
    "euler_rate_matrix_inverse",
    "jacobian",
    "jacobian_inverse",
    "jacobian_dot",
    "body_to_inertial",
    "inertial_to_body_force",
    "body_to_inertial_reference",
    "inertial_to_body_force_reference",
]


def skew(a: np.ndarray) -> np.ndarray:
    """S(a) with S(a) b = a × b, for a of shape (..., 3) -> (..., 3, 3) (Fossen eq. 2.10)."""
    a = np.asarray(a, dtype=float)
    z = np.zeros_like(a[..., 0])
    a1, a2, a3 = a[..., 0], a[..., 1], a[..., 2]
    return np.stack(
        [
            np.stack([z, -a3, a2], axis=-1),
            np.stack([a3, z, -a1], axis=-1),
            np.stack([-a2, a1, z], axis=-1),
        ],
        axis=-2,
    )


def wrap_angle(a: np.ndarray) -> np.ndarray:
    """Wrap angles (rad, any shape) to the half-open interval [-π, π): both +π and −π map to −π.

    The package's one angle wrap: every angle error and angle increment (controllers,
    observers, filters, sensors, references, tracking metrics, report) goes through it;
    compiled kernels use its scalar twin `_wrap_scalar`, tested bit for bit against it.
    """
    w = (np.asarray(a, dtype=float) + np.pi) % (2.0 * np.pi) - np.pi
    # (a + π) mod 2π can round up to 2π for a just below −π: keep the interval half open
    return np.where(w >= np.pi, w - 2.0 * np.pi, w)


_TWO_PI = 2.0 * np.pi


@nb.njit(cache=True, inline="always")
def _wrap_scalar(a):
    # `wrap_angle` for one float, for compiled kernels: ((a + pi) mod 2 pi) - pi, the remainder
    # as numpy's (fmod, then shifted into [0, 2 pi)), and a result rounded up to pi moved to -pi
    r = np.fmod(a + np.pi, _TWO_PI)
    if r != 0.0:
        if r < 0.0:
            r += _TWO_PI
    else:
        r = 0.0
    w = r - np.pi
    return w - _TWO_PI if w >= np.pi else w


def _angles(eta: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    eta = np.asarray(eta, dtype=float)
    if eta.shape[-1] == 6:
        return eta[..., 3], eta[..., 4], eta[..., 5]
    if eta.shape[-1] == 3:
        return eta[..., 0], eta[..., 1], eta[..., 2]
    raise ValueError(f"eta: last axis must have length 6 (η) or 3 (Θ), got shape {eta.shape}")


def _empty33(like: np.ndarray) -> np.ndarray:
    return np.empty(np.shape(like) + (3, 3))


def rotation(eta: np.ndarray) -> np.ndarray:
    """R_b^n(Θ) = R_z(ψ) R_y(θ) R_x(φ) (Fossen eq. 2.18); eta is η (..., 6) or Θ (..., 3)."""
    phi, theta, psi = _angles(eta)
    cf, sf = np.cos(phi), np.sin(phi)
    ct, st = np.cos(theta), np.sin(theta)
    cp, sp = np.cos(psi), np.sin(psi)
    R = _empty33(phi)
    R[..., 0, 0] = cp * ct
    R[..., 0, 1] = -sp * cf + cp * st * sf
    R[..., 0, 2] = sp * sf + cp * cf * st
    R[..., 1, 0] = sp * ct
    R[..., 1, 1] = cp * cf + sf * st * sp
    R[..., 1, 2] = -cp * sf + st * sp * cf
    R[..., 2, 0] = -st
    R[..., 2, 1] = ct * sf
    R[..., 2, 2] = ct * cf
    return R


def euler_rate_matrix(eta: np.ndarray) -> np.ndarray:
    """T(Θ) with Θ̇ = T(Θ) ω_b (Fossen eq. 2.41); singular at θ = ±π/2."""
    phi, theta, _ = _angles(eta)
    cf, sf = np.cos(phi), np.sin(phi)
    ct, tt = np.cos(theta), np.tan(theta)
    T = _empty33(phi)
    T[..., 0, 0] = 1.0
    T[..., 0, 1] = sf * tt
    T[..., 0, 2] = cf * tt
    T[..., 1, 0] = 0.0
    T[..., 1, 1] = cf
    T[..., 1, 2] = -sf
    T[..., 2, 0] = 0.0
    T[..., 2, 1] = sf / ct
    T[..., 2, 2] = cf / ct
    return T


def euler_rate_matrix_inverse(eta: np.ndarray) -> np.ndarray:
    """T(Θ)⁻¹ (Fossen eq. 2.42), defined for every θ."""
    phi, theta, _ = _angles(eta)
    cf, sf = np.cos(phi), np.sin(phi)
    ct, st = np.cos(theta), np.sin(theta)
    T = _empty33(phi)
    T[..., 0, 0] = 1.0
    T[..., 0, 1] = 0.0
    T[..., 0, 2] = -st
    T[..., 1, 0] = 0.0
    T[..., 1, 1] = cf
    T[..., 1, 2] = ct * sf
    T[..., 2, 0] = 0.0
    T[..., 2, 1] = -sf
    T[..., 2, 2] = ct * cf
    return T


def _blockdiag(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    shape = np.broadcast_shapes(a.shape[:-2], b.shape[:-2])
    out = np.zeros(shape + (6, 6))
    out[..., :3, :3] = a
    out[..., 3:, 3:] = b
    return out


def jacobian(eta: np.ndarray) -> np.ndarray:
    """J(η) = blockdiag(R(Θ), T(Θ)) of shape (..., 6, 6) (Fossen eq. 2.53)."""
    return _blockdiag(rotation(eta), euler_rate_matrix(eta))


def jacobian_inverse(eta: np.ndarray) -> np.ndarray:
    """J(η)⁻¹ = blockdiag(Rᵀ, T⁻¹), computed in closed form."""
    return _blockdiag(np.swapaxes(rotation(eta), -1, -2), euler_rate_matrix_inverse(eta))


def jacobian_dot(eta: np.ndarray, nu: np.ndarray) -> np.ndarray:
    """J̇(η, ν) = d/dt J(η(t)) along η̇ = J(η)ν, shape (..., 6, 6).

    Ṙ = R S(ω) with ω = [p, q, r] (Fossen eq. 2.56); Ṫ follows from
    differentiating eq. 2.41 with Θ̇ = T(Θ) ω.
    """
    eta = np.asarray(eta, dtype=float)
    nu = np.asarray(nu, dtype=float)
    batch = np.broadcast_shapes(eta.shape[:-1], nu.shape[:-1])
    eta = np.broadcast_to(eta, batch + (6,))
    nu = np.broadcast_to(nu, batch + (6,))
    R = rotation(eta)
    T = euler_rate_matrix(eta)
    omega = nu[..., 3:]
    R_dot = R @ skew(omega)
    theta_dot = np.einsum("...ij,...j->...i", T, omega)
    phi, theta = eta[..., 3], eta[..., 4]
    dphi, dtheta = theta_dot[..., 0], theta_dot[..., 1]
    cf, sf = np.cos(phi), np.sin(phi)
    ct, st, tt = np.cos(theta), np.sin(theta), np.tan(theta)
    sec2 = 1.0 / ct**2
    zero = np.zeros_like(phi)
    T_dot = np.stack(
        [
            np.stack([zero, cf * tt * dphi + sf * sec2 * dtheta, -sf * tt * dphi + cf * sec2 * dtheta], axis=-1),
            np.stack([zero, -sf * dphi, -cf * dphi], axis=-1),
            np.stack(
                [zero, cf / ct * dphi + sf * st / ct**2 * dtheta, -sf / ct * dphi + cf * st / ct**2 * dtheta],
                axis=-1,
            ),
        ],
        axis=-2,
    )
    return _blockdiag(R_dot, T_dot)


def body_to_inertial_reference(eta: np.ndarray, nu: np.ndarray) -> np.ndarray:
    """NumPy reference of `body_to_inertial`: η̇ = J(η) ν, blockwise."""
    nu = np.asarray(nu, dtype=float)
    out = np.empty(np.broadcast_shapes(np.shape(eta), nu.shape))
    out[..., :3] = np.einsum("...ij,...j->...i", rotation(eta), nu[..., :3])
    out[..., 3:] = np.einsum("...ij,...j->...i", euler_rate_matrix(eta), nu[..., 3:])
    return out


def inertial_to_body_force_reference(eta: np.ndarray, tau_eta: np.ndarray) -> np.ndarray:
    """NumPy reference of `inertial_to_body_force`: τ = Jᵀ(η) τ_η, blockwise."""
    tau_eta = np.asarray(tau_eta, dtype=float)
    out = np.empty(np.broadcast_shapes(np.shape(eta), tau_eta.shape))
    out[..., :3] = np.einsum("...ji,...j->...i", rotation(eta), tau_eta[..., :3])
    out[..., 3:] = np.einsum("...ji,...j->...i", euler_rate_matrix(eta), tau_eta[..., 3:])
    return out


@nb.njit(cache=True, inline="always")
def _j_apply_row(e, x, out, transpose):
    # one row: out = J(η) x, or Jᵀ(η) x with transpose (Fossen eqs. 2.18, 2.41); e, x, out (6,)
    phi, theta, psi = e[3], e[4], e[5]
    cf, sf = np.cos(phi), np.sin(phi)
    ct, st = np.cos(theta), np.sin(theta)
    cp, sp = np.cos(psi), np.sin(psi)
    r00, r01, r02 = cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st
    r10, r11, r12 = sp * ct, cp * cf + sf * st * sp, -cp * sf + st * sp * cf
    r20, r21, r22 = -st, ct * sf, ct * cf
    tt = st / ct
    t01, t02, t21, t22 = sf * tt, cf * tt, sf / ct, cf / ct
    x0, x1, x2, x3, x4, x5 = x[0], x[1], x[2], x[3], x[4], x[5]
    if transpose:
        out[0] = r00 * x0 + r10 * x1 + r20 * x2
        out[1] = r01 * x0 + r11 * x1 + r21 * x2
        out[2] = r02 * x0 + r12 * x1 + r22 * x2
        out[3] = x3
        out[4] = t01 * x3 + cf * x4 + t21 * x5
        out[5] = t02 * x3 - sf * x4 + t22 * x5
    else:
        out[0] = r00 * x0 + r01 * x1 + r02 * x2
        out[1] = r10 * x0 + r11 * x1 + r12 * x2
        out[2] = r20 * x0 + r21 * x1 + r22 * x2
        out[3] = x3 + t01 * x4 + t02 * x5
        out[4] = cf * x4 - sf * x5
        out[5] = t21 * x4 + t22 * x5


@nb.njit(cache=True)
def _j_apply(eta, x, out, transpose):
    # rows b: out = J(η) x, or Jᵀ(η) x with transpose
    for b in range(eta.shape[0]):
        _j_apply_row(eta[b], x[b], out[b], transpose)


def _apply(eta, x, transpose: bool) -> np.ndarray:
    eta = np.asarray(eta, dtype=float)
    x = np.asarray(x, dtype=float)
    shape = eta.shape if eta.shape == x.shape else np.broadcast_shapes(eta.shape, x.shape)
    if shape[-1:] != (6,):
        raise ValueError(f"eta and the vector must end in an axis of length 6, got {eta.shape} and {x.shape}")
    e2 = np.ascontiguousarray(np.broadcast_to(eta, shape)).reshape(-1, 6)
    x2 = np.ascontiguousarray(np.broadcast_to(x, shape)).reshape(-1, 6)
    out = np.empty_like(e2)
    _j_apply(e2, x2, out, transpose)
    return out.reshape(shape)


def body_to_inertial(eta: np.ndarray, nu: np.ndarray) -> np.ndarray:
    """η̇ = J(η) ν (..., 6) without forming J (compiled; NumPy reference `body_to_inertial_reference`)."""
    return _apply(eta, nu, False)


def inertial_to_body_force(eta: np.ndarray, tau_eta: np.ndarray) -> np.ndarray:
    """τ = J(η)ᵀ τ_η (..., 6): the body-frame force equivalent to an inertial-frame one.

    J⁻ᵀ τ is the inertial-frame force of a body force τ (Fossen 2021, eq. 7.190), so a
    controller that designs τ_η in η-coordinates applies τ = Jᵀ τ_η. Compiled; NumPy
    reference `inertial_to_body_force_reference`.
    """
    return _apply(eta, tau_eta, True)
