"""6-DOF vehicle model: mass, Coriolis, damping, restoring; body- and inertial-frame dynamics.

Body-frame kinetics of the true plant with an irrotational ocean current: Fossen's
relative-motion model (Fossen 2021, *Handbook of Marine Craft Hydrodynamics and Motion
Control*, 2nd ed., eq. 10.138 in 6 DOF):

    M_RB ν̇ + M_A ν̇_r + C_RB(ν) ν + C_A(ν_r) ν_r + D(ν_r) ν_r + g(η) = τ + τ_d,
    ν_r = ν − ν_c,   ν_c = [Rᵀ(Θ) v_c; 0],   ν̇_c = [−S(ω) Rᵀ(Θ) v_c + Rᵀ(Θ) v̇_c; 0],

with v_c the inertial (NED) current velocity, C(·) from `coriolis_from_mass` (Fossen eq.
3.46 / 6.43), D(ν_r) = D_L + diag(D_Q ∘ |ν_r|) and g(η) from `restoring_forces` (Fossen
eq. 4.6). With M = M_RB + M_A it reads M ν̇ = τ + τ_d − C_RB(ν)ν − C_A(ν_r)ν_r −
D(ν_r)ν_r − g(η) + M_A ν̇_c. Without a current (ν_c = 0) it is the usual
M ν̇ + C(ν)ν + D(ν)ν + g(η) = τ + τ_d, which is the nominal model the controllers and
observers of the five studies write (each method's docstring says which form it uses).

Inertial-frame model (Fossen eq. 7.190–7.192, docs/concepts/frames.md):

    M_η = J⁻ᵀ M J⁻¹,  C_η = J⁻ᵀ (C(ν) − M J⁻¹ J̇) J⁻¹,  D_η = J⁻ᵀ D(ν) J⁻¹,  g_η = J⁻ᵀ g,
    M_η η̈ + C_η η̇ + D_η η̇ + g_η = J⁻ᵀ τ.

Reduced models (horizontal plane, yaw only) are DOF selections of the same core:
the matrices are the sub-blocks of the active DOFs and the inactive DOFs are held
at zero (their accelerations are zero). Every method accepts leading batch
dimensions on its state arguments.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import NamedTuple

import numpy as np

from ..actuators import ThrusterConfig
from ..rotations import body_to_inertial, jacobian_dot, jacobian_inverse, rotation, skew

__all__ = [
    "VehicleModel",
    "InertialModel",
    "coriolis_from_mass",
    "restoring_forces",
    "rigid_body_mass",
    "DOF_NAMES",
    "DOF_SETS",
]

GRAVITY = 9.81
DOF_NAMES = ("x", "y", "z", "phi", "theta", "psi")
DOF_SETS = {"6dof": (0, 1, 2, 3, 4, 5), "horizontal": (0, 1, 5), "yaw": (5,)}


def _mv(A: np.ndarray, x: np.ndarray) -> np.ndarray:
    return np.einsum("...ij,...j->...i", A, x)


def coriolis_from_mass(M: np.ndarray, nu: np.ndarray) -> np.ndarray:
    """Fossen's C(ν) for a 6×6 mass matrix (Fossen 2021, eq. 3.46; Thm 3.2 / eq. 6.43).

        C(ν) = [[0, −S(M11 ν1 + M12 ν2)], [−S(M11 ν1 + M12 ν2), −S(M21 ν1 + M22 ν2)]]

    with M symmetrised first; C(ν) = −C(ν)ᵀ for every ν. M (..., 6, 6), ν (..., 6).
    """
    M = np.asarray(M, dtype=float)
    nu = np.asarray(nu, dtype=float)
    Ms = 0.5 * (M + np.swapaxes(M, -1, -2))
    a = _mv(Ms[..., :3, :3], nu[..., :3]) + _mv(Ms[..., :3, 3:], nu[..., 3:])
    b = _mv(Ms[..., 3:, :3], nu[..., :3]) + _mv(Ms[..., 3:, 3:], nu[..., 3:])
    Sa, Sb = skew(a), skew(b)
    out = np.zeros(Sa.shape[:-2] + (6, 6))
    out[..., :3, 3:] = -Sa
    out[..., 3:, :3] = -Sa
    out[..., 3:, 3:] = -Sb
    return out


def restoring_forces(W, B, r_g, r_b, eta) -> np.ndarray:
    """g(η) of a submerged body, weight W at r_g and buoyancy B at r_b (Fossen 2021, eq. 4.6).

    Returns (..., 6); W, B broadcast, r_g and r_b (..., 3).
    """
    eta = np.asarray(eta, dtype=float)
    W = np.asarray(W, dtype=float)
    B = np.asarray(B, dtype=float)
    r_g = np.asarray(r_g, dtype=float)
    r_b = np.asarray(r_b, dtype=float)
    phi, theta = eta[..., 3], eta[..., 4]
    cf, sf, ct, st = np.cos(phi), np.sin(phi), np.cos(theta), np.sin(theta)
    xg, yg, zg = r_g[..., 0], r_g[..., 1], r_g[..., 2]
    xb, yb, zb = r_b[..., 0], r_b[..., 1], r_b[..., 2]
    d = W - B
    gx, gy, gz = xg * W - xb * B, yg * W - yb * B, zg * W - zb * B
    shape = np.broadcast_shapes(phi.shape, d.shape, gx.shape, gy.shape, gz.shape)
    g = np.empty(shape + (6,))
    g[..., 0] = d * st
    g[..., 1] = -d * ct * sf
    g[..., 2] = -d * ct * cf
    g[..., 3] = -gy * ct * cf + gz * ct * sf
    g[..., 4] = gz * st + gx * ct * cf
    g[..., 5] = -gx * ct * sf - gy * st
    return g


def rigid_body_mass(m: float, inertia: np.ndarray, r_g: np.ndarray) -> np.ndarray:
    """M_RB = [[m I, −m S(r_g)], [m S(r_g), I_o]] with I_o = I_g − m S(r_g)² (Fossen 2021, eq. 3.44).

    `inertia` is the inertia tensor about CO (3×3, or a 3-vector for a diagonal one).
    """
    Io = np.asarray(inertia, dtype=float)
    if Io.shape == (3,):
        Io = np.diag(Io)
    S = skew(np.asarray(r_g, dtype=float))
    out = np.zeros((6, 6))
    out[:3, :3] = m * np.eye(3)
    out[:3, 3:] = -m * S
    out[3:, :3] = m * S
    out[3:, 3:] = Io
    return out


def _closed_under_jacobian(dofs: tuple[int, ...]) -> bool:
    """True if J(η), with the inactive angles at zero, never couples active and inactive DOFs."""
    from ..rotations import jacobian

    inactive = [i for i in range(6) if i not in dofs]
    if not inactive:
        return True
    eta = np.zeros((3, 6))
    eta[:, list(dofs)] = np.array([[0.3, -0.7, 1.1, 0.4, -0.5, 0.9], [-1.2, 0.2, 0.6, -0.3, 0.8, 2.1], [0.5, 0.5, -0.9, 1.0, 0.1, -2.5]])[
        :, list(dofs)
    ]
    J = jacobian(eta)
    return not (np.any(J[:, dofs][:, :, inactive]) or np.any(J[:, inactive][:, :, dofs]))


class InertialModel(NamedTuple):
    """Inertial-frame model on the active DOFs: M_η, C_η, D_η (..., n, n), g_η (..., n)."""

    M: np.ndarray
    C: np.ndarray
    D: np.ndarray
    g: np.ndarray


def _frozen(a) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.flags.writeable = False
    return a


@dataclass(frozen=True, eq=False)
class VehicleModel:
    """A rigid underwater vehicle (Fossen 2021, ch. 3–7) restricted to the DOFs `dofs`.

    Parameters are the 6-DOF rigid-body and added mass M_RB, M_A (6×6), linear
    damping D_L (6×6, positive convention D_L = −diag(X_u, …)), quadratic damping
    D_Q (6,), weight W and buoyancy B (N), centres r_g and r_b (m, from CO), and the
    thruster configuration. Arrays are read-only; instances are immutable.

    Validation at construction: the active sub-block of M is symmetric positive
    definite, D_L + D_Lᵀ is positive semi-definite and D_Q ≥ 0 on it (so damping is
    dissipative), and every shape is consistent.
    """

    name: str
    dofs: tuple[int, ...]
    M_RB: np.ndarray
    M_A: np.ndarray
    D_L: np.ndarray
    D_Q: np.ndarray
    W: float
    B: float
    r_g: np.ndarray
    r_b: np.ndarray
    thrusters: ThrusterConfig
    key: str = ""
    description: str = ""
    provenance: dict = field(default_factory=dict, repr=False)
    # derived, read-only
    M_inv: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        where = f"vehicle {self.key or self.name!r}"
        dofs = tuple(int(i) for i in self.dofs)
        if not dofs or len(set(dofs)) != len(dofs) or any(i < 0 or i > 5 for i in dofs) or list(dofs) != sorted(dofs):
            raise ValueError(f"{where}: dofs must be distinct increasing indices in 0..5, got {list(self.dofs)}")
        object.__setattr__(self, "dofs", dofs)
        if not _closed_under_jacobian(dofs):
            # J(η) must not couple active and inactive DOFs, or "inactive DOFs held at zero" is not a model
            raise ValueError(
                f"{where}: dofs {list(dofs)} is not a closed DOF subset: J(η) couples it to inactive DOFs "
                "(e.g. yaw needs both x and y, roll needs y and z, pitch needs x and z)"
            )
        for attr, shape in (("M_RB", (6, 6)), ("M_A", (6, 6)), ("D_L", (6, 6)), ("D_Q", (6,)), ("r_g", (3,)), ("r_b", (3,))):
            arr = _frozen(getattr(self, attr))
            if arr.shape != shape:
                raise ValueError(f"{where}: {attr} must have shape {shape}, got {arr.shape}")
            if not np.all(np.isfinite(arr)):
                raise ValueError(f"{where}: {attr} has non-finite entries")
            object.__setattr__(self, attr, arr)
        if not isinstance(self.thrusters, ThrusterConfig):
            raise TypeError(f"{where}: thrusters must be a ThrusterConfig")
        idx = np.ix_(dofs, dofs)
        M = self.M_RB + self.M_A
        Ms = M[idx]
        if not np.allclose(Ms, Ms.T, rtol=1e-9, atol=1e-9 * max(1.0, np.abs(Ms).max())):
            raise ValueError(f"{where}: mass matrix M_RB + M_A is not symmetric on the active DOFs {list(dofs)}")
        eig = np.linalg.eigvalsh(0.5 * (Ms + Ms.T))
        if eig.min() <= 0:
            raise ValueError(f"{where}: mass matrix is not positive definite on the active DOFs (smallest eigenvalue {eig.min():.3g})")
        DLs = self.D_L[idx]
        deig = np.linalg.eigvalsh(0.5 * (DLs + DLs.T))
        if deig.min() < -1e-9 * max(1.0, np.abs(DLs).max()):
            raise ValueError(f"{where}: linear damping is not dissipative (D_L + D_Lᵀ has eigenvalue {deig.min():.3g} < 0)")
        if np.any(self.D_Q[list(dofs)] < 0):
            raise ValueError(f"{where}: quadratic damping D_Q must be non-negative, got {self.D_Q.tolist()}")
        if not (np.isfinite(self.W) and np.isfinite(self.B) and self.W >= 0 and self.B >= 0):
            raise ValueError(f"{where}: weight W and buoyancy B must be finite and non-negative")
        Minv = np.zeros((6, 6))
        Minv[idx] = np.linalg.inv(Ms)
        object.__setattr__(self, "M_inv", _frozen(Minv))

    # ----------------------------------------------------------------- structure
    @property
    def n(self) -> int:
        """Number of active DOFs."""
        return len(self.dofs)

    @property
    def m(self) -> int:
        """Number of thrusters."""
        return self.thrusters.m

    @property
    def mass_matrix(self) -> np.ndarray:
        """M = M_RB + M_A (6×6)."""
        return self.M_RB + self.M_A

    @property
    def input_matrix(self) -> np.ndarray:
        """B restricted to the active DOFs (n×m)."""
        return self.thrusters.B[list(self.dofs), :]

    def select(self, x: np.ndarray) -> np.ndarray:
        """The active-DOF components (..., n) of a 6-vector (..., 6)."""
        x = np.asarray(x)
        return x if self.n == 6 else x[..., self.dofs_index]

    def embed(self, x_s: np.ndarray) -> np.ndarray:
        """A 6-vector (..., 6) with the active components x_s (..., n) and zeros elsewhere."""
        x_s = np.asarray(x_s, dtype=float)
        if self.n == 6:
            return x_s
        out = np.zeros(x_s.shape[:-1] + (6,))
        out[..., self.dofs_index] = x_s
        return out

    def mask(self, x: np.ndarray) -> np.ndarray:
        """x with its inactive DOFs set to zero."""
        return np.asarray(x, dtype=float) if self.n == 6 else self.embed(self.select(x))

    @cached_property
    def dofs_index(self) -> np.ndarray:
        """Active DOF indices as an integer array."""
        return np.asarray(self.dofs)

    @cached_property
    def angle_index(self) -> np.ndarray:
        """Positions, within the active DOFs, of the Euler angles (whose errors are wrapped)."""
        return np.asarray([i for i, d in enumerate(self.dofs) if d >= 3], dtype=int)

    # ------------------------------------------------------------------- terms
    def coriolis(self, nu: np.ndarray, nu_r: np.ndarray | None = None) -> np.ndarray:
        """Coriolis–centripetal force C_RB(ν) ν + C_A(ν_r) ν_r (..., 6); ν_r = ν without current."""
        nu = np.asarray(nu, dtype=float)
        nu_r = nu if nu_r is None else np.asarray(nu_r, dtype=float)
        return _mv(coriolis_from_mass(self.M_RB, nu), nu) + _mv(coriolis_from_mass(self.M_A, nu_r), nu_r)

    def coriolis_matrix(self, nu: np.ndarray) -> np.ndarray:
        """C(ν) = C_RB(ν) + C_A(ν) of the total mass matrix (no current), (..., 6, 6)."""
        return coriolis_from_mass(self.mass_matrix, nu)

    def damping(self, nu_r: np.ndarray) -> np.ndarray:
        """D(ν_r) = D_L + diag(D_Q ∘ |ν_r|), (..., 6, 6)."""
        nu_r = np.asarray(nu_r, dtype=float)
        return self.D_L + np.abs(nu_r)[..., :, None] * np.eye(6) * self.D_Q

    def restoring(self, eta: np.ndarray) -> np.ndarray:
        """g(η) (..., 6) (Fossen eq. 4.6)."""
        return restoring_forces(self.W, self.B, self.r_g, self.r_b, eta)

    # --------------------------------------------------------------- dynamics
    def acceleration(self, eta, nu, tau, nu_c=0.0, tau_d=0.0, nu_c_dot=0.0) -> np.ndarray:
        """ν̇ from the relative-motion kinetics above (m/s², rad/s²).

        ν_c is the body-frame current velocity [Rᵀv_c; 0] (`current_body`) and ν̇_c its
        time derivative (`current_body_rate`); the added mass acts on ν̇_r = ν̇ − ν̇_c.
        All arguments (..., 6) (ν_c, τ_d, ν̇_c may be scalars 0). Inactive DOFs get ν̇ = 0.
        """
        nu = np.asarray(nu, dtype=float)
        nu_r = nu - nu_c
        rhs = (
            np.asarray(tau, dtype=float)
            + tau_d
            - self.coriolis(nu, nu_r)
            - _mv(self.damping(nu_r), nu_r)
            - self.restoring(eta)
            + _mv(self.M_A, np.broadcast_to(np.asarray(nu_c_dot, dtype=float), np.shape(nu)))
        )
        return _mv(self.M_inv, rhs)

    def kinetic_energy(self, nu: np.ndarray) -> np.ndarray:
        """½ νᵀ M ν on the active DOFs, (...)."""
        nu = self.mask(nu)
        return 0.5 * np.einsum("...i,ij,...j->...", nu, self.mass_matrix, nu)

    def inertial(self, eta: np.ndarray, eta_dot: np.ndarray) -> InertialModel:
        """M_η, C_η, D_η, g_η on the active DOFs at (η, η̇), no current (docs/concepts/frames.md).

        η and η̇ are 6-vectors (..., 6) (inactive components ignored). The one place
        where the inertial-frame matrices are formed; every controller and observer
        calls this rather than re-deriving them. Evaluated by the compiled twin in
        `vehicle.kernel.inertial_matrices`; `inertial_reference` is the NumPy original.
        """
        from .kernel import inertial_matrices

        eta = self.mask(eta)
        eta_dot = self.mask(eta_dot)
        batch = np.broadcast_shapes(eta.shape[:-1], eta_dot.shape[:-1])
        if batch == ():  # the single-run hot path: no broadcasting or reshaping
            e2, d2 = eta[None], eta_dot[None]
        else:
            e2 = np.ascontiguousarray(np.broadcast_to(eta, batch + (6,)).reshape(-1, 6))
            d2 = np.ascontiguousarray(np.broadcast_to(eta_dot, batch + (6,)).reshape(-1, 6))
        B = e2.shape[0]
        M = np.empty((B, 6, 6))
        C = np.empty((B, 6, 6))
        D = np.empty((B, 6, 6))
        g = np.empty((B, 6))
        inertial_matrices(e2, d2, self._mass_sym, self.D_L, self.D_Q, self._W_float, self._B_float, self.r_g, self.r_b, M, C, D, g)
        if self.n != 6:
            r, c = self._block_index
            M, C, D, g = M[:, r, c], C[:, r, c], D[:, r, c], g[:, self.dofs_index]
        if batch == ():
            return InertialModel(M[0], C[0], D[0], g[0])
        n = self.n
        return InertialModel(
            M.reshape(batch + (n, n)), C.reshape(batch + (n, n)), D.reshape(batch + (n, n)), g.reshape(batch + (n,))
        )

    @cached_property
    def _block_index(self):
        d = self.dofs_index
        return d[:, None], d[None, :]

    @cached_property
    def _W_float(self) -> float:
        return float(self.W)

    @cached_property
    def _B_float(self) -> float:
        return float(self.B)

    @cached_property
    def _minv_b(self) -> np.ndarray:
        """M_s⁻¹ B_s (n×m): body acceleration of the active DOFs per unit thruster command."""
        d = list(self.dofs)
        return self.M_inv[np.ix_(d, d)] @ self.input_matrix

    @cached_property
    def _mass_sym(self) -> np.ndarray:
        M = self.mass_matrix
        return np.ascontiguousarray(0.5 * (M + M.T))

    def inertial_reference(self, eta: np.ndarray, eta_dot: np.ndarray) -> InertialModel:
        """NumPy reference of `inertial` (same result, written out from the definitions)."""
        d = list(self.dofs)
        eta = self.mask(eta)
        Jinv = jacobian_inverse(eta)[..., d, :][..., :, d]
        nu = self.embed(_mv(Jinv, self.select(eta_dot)))
        JinvT = np.swapaxes(Jinv, -1, -2)
        M = self.mass_matrix[np.ix_(d, d)]
        C = self.coriolis_matrix(nu)[..., d, :][..., :, d]
        D = self.damping(nu)[..., d, :][..., :, d]
        Jdot = jacobian_dot(eta, nu)[..., d, :][..., :, d]
        M_eta = JinvT @ M @ Jinv
        C_eta = JinvT @ (C - M @ Jinv @ Jdot) @ Jinv
        D_eta = JinvT @ D @ Jinv
        g_eta = _mv(JinvT, self.select(self.restoring(eta)))
        return InertialModel(M_eta, C_eta, D_eta, g_eta)

    def kinematics(self, eta: np.ndarray, nu: np.ndarray) -> np.ndarray:
        """η̇ = J(η) ν (..., 6)."""
        return body_to_inertial(eta, nu)

    def current_body(self, eta: np.ndarray, v_c: np.ndarray) -> np.ndarray:
        """Body-frame current ν_c = [Rᵀ(Θ) V_c; 0] for an inertial current velocity V_c (..., 3)."""
        v = np.einsum("...ji,...j->...i", rotation(eta), np.asarray(v_c, dtype=float))
        return np.concatenate([v, np.zeros_like(v)], axis=-1)

    def current_body_rate(self, eta: np.ndarray, nu: np.ndarray, v_c: np.ndarray, v_c_dot=0.0) -> np.ndarray:
        """ν̇_c = [−S(ω) Rᵀ(Θ) v_c + Rᵀ(Θ) v̇_c; 0] (..., 6), ω = ν[3:] (Fossen 2021, eq. 10.138).

        The time derivative of `current_body` along the motion: d/dt Rᵀ = −S(ω) Rᵀ.
        v_c (m/s) and v̇_c (m/s²) are inertial, (..., 3).
        """
        Rt = np.swapaxes(rotation(eta), -1, -2)
        v_b = _mv(Rt, np.asarray(v_c, dtype=float))
        omega = np.asarray(nu, dtype=float)[..., 3:]
        a = -np.cross(omega, v_b) + _mv(Rt, np.broadcast_to(np.asarray(v_c_dot, dtype=float), v_b.shape))
        return np.concatenate([a, np.zeros_like(a)], axis=-1)
