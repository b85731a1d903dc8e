"""Conventional PD (optionally PID) tracking controller — the baseline of seed 003 (§4.1 of its note).

Inertial-frame PD on the active DOFs, mapped to the body frame and allocated:

    τ_η = −K_p e − K_d ė − K_i ∫e dt,     e = η − η_d,  ė = η̇ − η̇_d
    τ   = J_sᵀ(η) τ_η + ĝ_s(η)            (restoring compensation on the nominal model, optional)
    u   = B_s⁺ τ                          (weighted pseudo-inverse allocation, Fossen 2021 eq. 11.35)

With ``feedforward: true`` the nominal inertial-frame model is added (computed-torque
PD, Fossen 2021 §12.2): τ_η ← τ_η + M_η η̈_d + C_η η̇ + D_η η̇ + g_η, which replaces
the separate restoring compensation.

The PD structure and gains are not given in seed 003 (reconstruction, note 003 §4.1);
they are scenario parameters. The integral state is advanced by forward Euler
once per control period.

Nominal model: with `feedforward`, the current-free inertial model
M̂_η η̈ + Ĉ_η η̇ + D̂_η η̇ + ĝ_η = J⁻ᵀτ; otherwise at most its restoring term ĝ. Only the true plant uses Fossen's relative-motion model
(`auvftc.vehicle.model`).
"""

from __future__ import annotations

from typing import Annotated

import numpy as np

from ..parameters import PerRun
from ..actuators import Allocator
from ..vehicle.model import VehicleModel
from .base import body_force_from_inertial, gain, inverse_dynamics, tracking_errors

__all__ = ["PDController"]


class PDController:
    """PD/PID baseline. Gains are scalars or one value per active DOF (may carry batch dims)."""

    context = ("vehicle", "dt")  # build context (auvftc.contracts)

    def __init__(
        self,
        vehicle: VehicleModel,
        dt: float,
        kp: Annotated[float | list[float], PerRun()] = 1.0,
        kd: Annotated[float | list[float], PerRun()] = 1.0,
        ki: Annotated[float | list[float], PerRun()] = 0.0,
        compensate_restoring: bool = True,
        feedforward: bool = False,
        allocation_weights: Annotated[list[float] | None, PerRun()] = None,
    ):
        self.vehicle = vehicle
        self.dt = float(dt)
        n = vehicle.n
        self.kp = gain(kp, n, "controller.kp")
        self.kd = gain(kd, n, "controller.kd")
        self.ki = gain(ki, n, "controller.ki")
        self.compensate_restoring = bool(compensate_restoring)
        self.feedforward = bool(feedforward)
        self.allocate = Allocator(vehicle.thrusters, vehicle.dofs, allocation_weights)
        self._int = None
        self._diag: dict[str, np.ndarray] = {}

    def reset(self, t0, feedback, ref) -> None:
        e, _ = tracking_errors(self.vehicle, feedback, ref)
        self._int = np.zeros_like(e)

    def step(self, t, feedback, ref) -> np.ndarray:
        e, e_dot = tracking_errors(self.vehicle, feedback, ref)
        tau_eta = -self.kp * e - self.kd * e_dot - self.ki * self._int
        v = self.vehicle
        if self.feedforward:
            tau = inverse_dynamics(v, feedback.eta, feedback.eta_dot, v.select(ref.eta_ddot), extra=tau_eta)
        else:
            tau = body_force_from_inertial(v, feedback.eta, tau_eta)
            if self.compensate_restoring:
                tau = tau + v.select(v.restoring(v.mask(feedback.eta)))
        self._int = self._int + self.dt * e
        self._diag = {"tau_desired": tau}
        return self.allocate(tau)

    @property
    def diagnostics(self) -> dict[str, np.ndarray]:
        return self._diag
