"""Pieces shared by every controller: gain broadcasting and tracking errors on the active DOFs."""

from __future__ import annotations

import numpy as np

from ..parameters import number, per_dof
from ..rotations import inertial_to_body_force, wrap_angle
from ..vehicle.model import VehicleModel

__all__ = ["gain", "scalar", "tracking_errors", "body_force_from_inertial", "inverse_dynamics"]


def gain(value, n: int, name: str) -> np.ndarray:
    """A per-DOF gain, finite and ≥ 0 (`auvftc.parameters.per_dof`): (n,), or (B, n) per run."""
    return per_dof(name, value, n, ge=0.0)


def scalar(value, name: str, *, positive: bool = False):
    """A finite parameter ≥ 0 (> 0 with `positive`): a float, or an array of per-run values."""
    return number(name, value, **({"gt": 0.0} if positive else {"ge": 0.0}))


def tracking_errors(vehicle: VehicleModel, feedback, ref) -> tuple[np.ndarray, np.ndarray]:
    """e = η − η_d and ė = η̇ − η̇_d on the active DOFs (..., n); angle errors wrapped to [−π, π)."""
    e = vehicle.select(np.asarray(feedback.eta) - ref.eta)
    ang = vehicle.angle_index
    if ang.size:
        e[..., ang] = wrap_angle(e[..., ang])
    e_dot = vehicle.select(np.asarray(feedback.eta_dot) - ref.eta_dot)
    return e, e_dot


def body_force_from_inertial(vehicle: VehicleModel, eta: np.ndarray, tau_eta: np.ndarray) -> np.ndarray:
    """τ_s = J_sᵀ(η) τ_η: the body-frame force on the active DOFs for an inertial-frame force (..., n).

    Valid for DOF subsets because J is block diagonal and inactive angles are zero.
    """
    return vehicle.select(inertial_to_body_force(vehicle.mask(eta), vehicle.embed(tau_eta)))


def inverse_dynamics(vehicle: VehicleModel, eta: np.ndarray, eta_dot: np.ndarray, eta_ddot: np.ndarray,
                     extra: np.ndarray | None = None, model=None) -> np.ndarray:
    """Body-frame force on the active DOFs that gives η̈ = `eta_ddot` on the nominal model.

        τ_η = M̂_η η̈ + Ĉ_η η̇ + D̂_η η̇ + ĝ_η (+ extra),   τ = J_sᵀ τ_η

    (docs/concepts/frames.md: M_η η̈ + C_η η̇ + D_η η̇ + g_η = J⁻ᵀ τ). The one inverse-dynamics
    implementation every model-based controller uses; `extra` (..., n) is an
    inertial-frame force added to τ_η (e.g. a robust or compensation term that a
    paper writes in force units). η, η̇ are 6-vectors (..., 6), η̈ is (..., n).
    `model` is ``vehicle.inertial(eta, eta_dot)`` if the caller already has it.
    """
    if model is None:
        model = vehicle.inertial(eta, eta_dot)
    ed = vehicle.select(eta_dot)
    tau_eta = (
        np.einsum("...ij,...j->...i", model.M, eta_ddot)
        + np.einsum("...ij,...j->...i", model.C + model.D, ed)
        + model.g
    )
    if extra is not None:
        tau_eta = tau_eta + extra
    return body_force_from_inertial(vehicle, eta, tau_eta)
