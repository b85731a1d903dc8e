"""ESO-based integral sliding-mode control with adaptive switching gain — seed 003.

Seed 003, "Extended State Observer-Based Integral Sliding Mode Control for an
Underwater Robot with Unknown Disturbances and Uncertain Nonlinearities", eqs. (27)–(36),
as a composition of the sliding-mode parts (`controllers.sliding`):

* surface — `PIDSurface`, eq. (27): s = K_p e + K_i ∫e + K_d ê − K_p e(0) − K_d ê(0),
  ê = η̇̂ − η̇_r (eq. 28, typo fixed: note G9); ṡ = K_p ê + K_i e + K_d ê̇ (eq. 29);
* reaching law — `ConstantExponential`, eq. (30): ṡ* = −K_s s − K_sw sgn(s);
* adaptive switching gain — eqs. (34)–(35): the extra term −λ_max(K_d) ρ̂₁ sgn(s) in ṡ*
  for the unmodelled part H_un, with ρ̂̇₁ = γ₁ λ_max(K_d) ‖s‖, ρ̂₁(0) = ``rho_1_0``;
* disturbance compensation — the −Ĥ_d of eq. (32): ``feedback.disturbance``, the
  observer's lumped-acceleration estimate (the MIMO-ESO's x̂₃, `disturbance_kind`
  ``"lumped_acceleration"``); when it is None there is no compensation;
* equivalent control — eq. (32) through the shared nominal inverse dynamics.

With U = U_eq + U_sw (eq. 36), eqs. (32) + (34) are, in the note's implementable form (R14),

    U = L⁻¹ M* J(y)⁻¹ { η̈_r − φ̂_c − x̂₃ − K_d⁻¹ [K_p ê + K_i e + K_s s + (K_sw + λ_max(K_d) ρ̂₁) sgn(s)] }

with φ̂_c = −C_η η̇̂ − D_η η̇̂ − G_η, the paper's drift (eq. 9) at (y, ν̂). Seed 003's M_η is the input
matrix J M*⁻¹, not Fossen's, so (M_η L)⁻¹ = L⁻¹ J^T M^F_η and the braces
are exactly the η̈* of `sliding.equivalent_acceleration` (gain K_d, drift
K_p ê + K_i e): U = L⁻¹ J^T (M^F_η η̈* + C^F_η η̇̂ + D^F_η η̇̂ + g^F_η), i.e.
`inverse_dynamics` followed by the allocation (L⁻¹ = B⁺ for the square L).

Reconstructions, labelled as in note 003: (R14) for (32)+(34) (G8: (K_d M_η L)⁻¹ =
L⁻¹ M* J⁻¹ K_d⁻¹); ê from the estimated velocity (G9); J, g_η at the measured pose
and C_η, D_η, J̇ at (y, η̇̂) (G22 — what `inverse_dynamics` does with the feedback in
observer mode); ∫e by the rectangle rule at the control rate with e(0), ê(0) frozen
at the first step so s(0) = 0, ρ̂₁ by forward Euler, ρ̂₁(0) = 0 [recon, §4];
saturation only in the plant (G21). λ_max(K_d) is the largest diagonal entry.

Departures: ``switching="saturation"`` (or ``"tanh"``) with ``boundary_layer`` Φ
replaces sgn(s) by sat(s/Φ) (tanh(s/Φ)) in both switching terms — the seed's remark
(iii), off by default. No leakage on ρ̂₁ (note G23: the law only grows).

Gains are the paper's Table I restricted to the vehicle's active DOFs
when left at None; each may be a scalar, one value per active DOF, or carry batch dims.

Nominal model: the current-free inertial model M̂_η η̈ + Ĉ_η η̇ + D̂_η η̇ + ĝ_η = J⁻ᵀτ that
its paper writes; the current is part of the lumped disturbance the MIMO-ESO estimates. Only
the true plant uses Fossen's relative-motion model (`auvftc.vehicle.model`).
"""

from __future__ import annotations

from typing import Annotated, Literal

import numpy as np

from ..parameters import PerRun
from ..actuators import Allocator
from ..vehicle.model import VehicleModel
from .base import gain, scalar, tracking_errors
from .sliding import ConstantExponential, PIDSurface, equivalent_control, make_switching

__all__ = ["ESOIntegralSMC", "TABLE_I"]

TABLE_I = {
    "K_p": (0.55, 1.2, 1.5, 0.5, 0.8, 0.06),
    "K_i": (3.0, 0.8, 0.8, 0.6, 0.4, 0.8),
    "K_sw": (0.003, 0.0024, 0.002, 0.0025, 0.003, 0.0026),
}
"""Seed 003 Table I per-DOF gains (x, y, z, φ, θ, ψ); K_d = 0.1, K_s = 0.3, γ₁ = 1 are uniform."""


def _scalar(value, name: str, *, positive: bool = False) -> float:
    return scalar(value, name, positive=positive)


class ESOIntegralSMC:
    """Seed 003's ESO-based integral SMC with adaptive switching gain (eqs. 27–36; see the module docstring).

    Parameters
    ----------
    vehicle : VehicleModel
        The nominal vehicle.
    dt : float
        Control period (s); the integral and ρ̂₁ are advanced once per period.
    K_p, K_i, K_sw : float, list of float, or None
        Surface and switching gains (≥ 0); None gives Table I on the active DOFs.
    K_d : float or list of float
        Derivative gain of the surface (> 0), Table I: 0.1.
    K_s : float or list of float
        Exponential reaching gain (≥ 0), Table I: 0.3.
    gamma_1 : float
        Adaptation rate γ₁ ≥ 0 of eq. (35), Table I: 1.
    rho_1_0 : float
        Initial adaptive gain ρ̂₁(0) ≥ 0 (not given; 0 [recon]).
    switching : {"sign", "saturation", "tanh"}
        sgn(s) of the paper, or a boundary layer of width ``boundary_layer`` (departure).
    boundary_layer : float or list of float
        Φ > 0, used only by "saturation" and "tanh".
    compensate_disturbance : bool
        Subtract ``feedback.disturbance`` (Ĥ) when the feedback carries one.
    allocation_weights : list of float or None
        Thruster weights of the allocation (None: Moore–Penrose, = L⁻¹ for seed 003).
    """

    context = ("vehicle", "dt")  # build context (auvftc.contracts)


    def __init__(
        self,
        vehicle: VehicleModel,
        dt: float,
        K_p: Annotated[float | list[float] | None, PerRun()] = None,
        K_i: Annotated[float | list[float] | None, PerRun()] = None,
        K_d: Annotated[float | list[float], PerRun()] = 0.1,
        K_s: Annotated[float | list[float], PerRun()] = 0.3,
        K_sw: Annotated[float | list[float] | None, PerRun()] = None,
        gamma_1: Annotated[float, PerRun(0)] = 1.0,
        rho_1_0: Annotated[float, PerRun(0)] = 0.0,
        switching: Literal["sign", "saturation", "tanh"] = "sign",
        boundary_layer: Annotated[float | list[float], PerRun()] = 0.01,
        compensate_disturbance: bool = True,
        allocation_weights: Annotated[list[float] | None, PerRun()] = None,
    ):
        self.vehicle = vehicle
        self.dt = _scalar(dt, "controller.dt", positive=True)
        n = vehicle.n
        dofs = list(vehicle.dofs)

        def table(value, name):
            return gain(np.asarray(TABLE_I[name])[dofs] if value is None else value, n, f"controller.{name}")

        self.K_p = table(K_p, "K_p")
        self.K_i = table(K_i, "K_i")
        self.K_sw = table(K_sw, "K_sw")
        self.K_d = gain(K_d, n, "controller.K_d")
        if np.any(self.K_d <= 0):
            raise ValueError(f"controller.K_d: must be > 0 (s is divided by it), got {self.K_d.tolist()}")
        self.K_s = gain(K_s, n, "controller.K_s")
        self.gamma_1 = _scalar(gamma_1, "controller.gamma_1")
        self.rho_1_0 = _scalar(rho_1_0, "controller.rho_1_0")
        if switching == "sign":
            phi = make_switching("sign")
        elif switching in ("saturation", "tanh"):
            bl = gain(boundary_layer, n, "controller.boundary_layer")
            if np.any(bl <= 0):
                raise ValueError(f"controller.boundary_layer: must be > 0, got {bl.tolist()}")
            phi = make_switching(switching, bl)
        else:
            raise ValueError(f"controller.switching: must be 'sign', 'saturation' or 'tanh', got {switching!r}")
        self.switching = phi
        self.compensate_disturbance = bool(compensate_disturbance)
        self.lambda_max_K_d = np.max(self.K_d, axis=-1)
        self.surface = PIDSurface(self.K_p, self.K_i, self.K_d, zero_initial=True)
        self.reaching = ConstantExponential(self.K_s, self.K_sw, phi)
        self.allocate = Allocator(vehicle.thrusters, vehicle.dofs, allocation_weights)
        self.rho_1 = None
        self._diag: dict[str, np.ndarray] = {}

    def reset(self, t0, feedback, ref) -> None:
        e, e_dot = tracking_errors(self.vehicle, feedback, ref)
        self.surface.reset(e, e_dot)
        shape = np.broadcast_shapes(e.shape[:-1], np.shape(self.lambda_max_K_d))
        self.rho_1 = np.full(shape, self.rho_1_0)
        self._diag = {}

    def step(self, t, feedback, ref) -> np.ndarray:
        v = self.vehicle
        e, e_dot = tracking_errors(v, feedback, ref)
        terms = self.surface.terms(e, e_dot)
        s = terms.s
        rho = self.rho_1
        # eq. (30) + the adaptive part of eq. (34): ṡ* = −K_s s − (K_sw + λ_max(K_d) ρ̂₁) sgn(s)
        s_dot = self.reaching(s) - (self.lambda_max_K_d * rho)[..., None] * self.switching(s)
        H = feedback.disturbance if self.compensate_disturbance else None
        tau = equivalent_control(v, feedback, ref, terms, s_dot, disturbance=H)
        # states for the next period: rectangle rule for ∫e, Euler for eq. (35)
        self.surface.advance(e, self.dt)
        self.rho_1 = rho + self.dt * self.gamma_1 * self.lambda_max_K_d * np.sqrt(np.sum(s * s, axis=-1))
        self._diag = {"s": s, "rho_1": rho, "tau_desired": tau}
        return self.allocate(tau)

    @property
    def diagnostics(self) -> dict[str, np.ndarray]:
        return self._diag
