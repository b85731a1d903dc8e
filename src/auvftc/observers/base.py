"""The observer contract (docs/concepts/data-flow.md) and helpers shared by every observer.

An observer receives, once per control period, the measured pose y = η_m (..., 6)
— or the measured state y = [η_m, ν_m] (..., 12) if its class declares
``measures = "state"`` (seed 004's FTESO) — and the thruster command u the controller
sent over the previous period after saturation, sat(u_cmd) (..., m): what the
controller knows it commanded, never the faulty force the plant actually received.
It returns an `Estimate`. An observer that declares ``uses_controller_estimate`` also
gets the controller's current lumped-dynamics estimate (seeds 000/001) as ``lumped=``
(the contract: `auvftc.contracts.Observer`).

Conventions for `Estimate.disturbance` (declared by each observer class as
``disturbance_kind``):

* ``"lumped_acceleration"``: H in η̈ = f̂(η, η̇) + Ĝ(η) sat(u) + H, i.e. everything the
  nominal inertial-frame model does not explain (uncertainty, current, external
  disturbance, faults), in acceleration units on the active DOFs (seeds 003 eq. R1 H,
  004 eq. 20 D). `simulation` logs the true value so estimation errors can be scored.
* ``"drift"``: F in η̈ = F + G(η) sat(u) (seed 000 eqs. 3–4), the whole unknown drift.
* ``None``: the observer estimates no disturbance.

Observers advance their internal state by one explicit step per control period;
discontinuous injections may use a boundary layer, documented per class.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..contracts import Observer  # the contract (re-exported here)
from ..parameters import is_per_run, number
from ..vehicle.model import VehicleModel

__all__ = ["Estimate", "Observer", "nominal_acceleration", "input_gain", "gain_matrix"]


class Estimate(NamedTuple):
    """η̂, η̇̂ (..., 6); disturbance estimate (..., n) or None; output error η̂ − y (..., n)."""

    eta: np.ndarray
    eta_dot: np.ndarray
    disturbance: np.ndarray | None
    output_error: np.ndarray


def input_gain(vehicle: VehicleModel, eta: np.ndarray) -> np.ndarray:
    """Ĝ(η) = M̂_η⁻¹ J⁻ᵀ B on the active DOFs (..., n, m): η̈ per unit thruster command.

    Equal to J_s M̂_s⁻¹ B_s (seed 000 §2.4; seed 003 M_η L), using the nominal model.
    """
    from ..rotations import jacobian

    d = list(vehicle.dofs)
    Js = jacobian(vehicle.mask(eta))[..., d, :][..., :, d]
    return Js @ vehicle._minv_b


def nominal_acceleration(vehicle: VehicleModel, eta: np.ndarray, eta_dot: np.ndarray, u: np.ndarray) -> np.ndarray:
    """η̈ predicted by the nominal inertial-frame model for commands u, active DOFs (..., n).

    M̂_η η̈ = J⁻ᵀ B u − Ĉ_η η̇ − D̂_η η̇ − ĝ_η (docs/concepts/frames.md), no current, no disturbance.
    Evaluated as η̈ = J M̂⁻¹ (B u − Jᵀ(Ĉ_η η̇ + D̂_η η̇ + ĝ_η)), using M̂_η⁻¹ = J M̂⁻¹ Jᵀ.
    """
    from ..rotations import body_to_inertial, inertial_to_body_force

    eta = vehicle.mask(eta)
    model = vehicle.inertial(eta, eta_dot)
    f_eta = np.einsum("...ij,...j->...i", model.C + model.D, vehicle.select(eta_dot)) + model.g
    body = np.einsum("ij,...j->...i", vehicle.thrusters.B, u) - inertial_to_body_force(eta, vehicle.embed(f_eta))
    nu_dot = np.einsum("ij,...j->...i", vehicle.M_inv, body)
    return vehicle.select(body_to_inertial(eta, nu_dot))


def gain_matrix(name: str, value, n: int) -> np.ndarray:
    """An observer gain matrix (..., n, n): a scalar (g I), n values (diagonal) or an n×n matrix.

    Per-run values (`auvftc.parameters`, batch axis first) may take any of the three
    forms: (B, 1) scalars, (B, n) diagonals or (B, n, n) matrices; they give (B, n, n).
    Otherwise a 2-D array is always one n×n matrix (a batch of per-DOF gains is given
    as batched diagonal matrices). Finite entries; the input is never mutated.
    """
    batched = is_per_run(value)
    try:
        g = np.array(number(name, value), dtype=float)
    except ValueError:
        raise ValueError(f"{name}: expected a number, {n} numbers or an {n}×{n} matrix, got {value!r}") from None
    core = g.shape[1:] if batched else g.shape
    if core in ((), (1,)):
        return g.reshape(g.shape[:1] + (1, 1) if batched else ()) * np.eye(n)
    if len(core) == 1:
        if core != (n,):
            raise ValueError(f"{name}: expected a scalar, {n} values (one per active DOF) or an {n}×{n} matrix, got {core[0]} values")
        out = np.zeros(g.shape + (n,))  # diag(g), per run
        out[..., np.arange(n), np.arange(n)] = g
        return out
    if g.shape[-2:] != (n, n):
        raise ValueError(f"{name}: expected a scalar, {n} values (one per active DOF) or an {n}×{n} matrix (..., {n}, {n}), got shape {g.shape}")
    return g
