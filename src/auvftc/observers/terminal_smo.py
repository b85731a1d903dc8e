"""Terminal sliding-mode observer of η and η̇ — the second comparison design of seed 001.

Seed 001 (Liu et al.; docs/methods/asmo-rnn-ismc.md) compares its adaptive
SMO with "a terminal sliding mode observer" (eq. 50). The printed equation is lost; the
form below is the note's reconstruction: the adaptive SMO (eqs. 8, 9, 25, in the
coordinates of seed 000) with its nonlinear injections replaced by a terminal-sliding
(fractional power + sign) pair.

Nominal model: the controller's F̂ or the current-free inertial model
(`nominal_acceleration`); the current is part of the lumped term. Only the true plant uses
Fossen's relative-motion model (`auvftc.vehicle.model`).
"""

from __future__ import annotations

from typing import Annotated, Literal

import numpy as np

from ..parameters import PerRun, number
from ..controllers.sliding.switching import sig
from ..vehicle.model import VehicleModel
from .high_gain import _block2, _check_error_matrix, _dof_vector, _gain_matrix, _is_diagonal, _mv, _PoseVelocityObserver

__all__ = ["TerminalSlidingModeObserver"]


def _sgn(x: np.ndarray, delta) -> np.ndarray:
    """sgn(x); with a boundary layer δ: sat(x/δ)."""
    if delta is None:
        return np.sign(x)
    return x / np.maximum(np.abs(x), delta)


class TerminalSlidingModeObserver(_PoseVelocityObserver):
    """Terminal sliding-mode observer, seed 001 eq. (50) (reconstruction).

    Coordinates (eq. 8, [src: seed 000] + [check]): z₁ = η, z₂ = η̇ − T₂η.
    Observer (eq. 9 structure [recon]; injections of eq. 50 [recon]):

        ż₁ᵉ = T₂z₁ᵉ + z₂ᵉ − L₁Δ₁ − v₁,                    v₁ = b ∘ sig^a(Δ₁)
        ż₂ᵉ = −T₂²z₁ᵉ − T₂z₂ᵉ + F̂ + Ĝ(η) sat(u) − L₂Δ₁ − v₂,   v₂ = c ∘ sgn(Δ₁)
        (25)  η̇ᵉ = z₂ᵉ + T₂z₁ᵉ,     Δ₁ = z₁ᵉ − η (estimate minus measurement, angles wrapped)

    sig^a(x) = |x|^a sgn(x) elementwise. The linear part of the error dynamics (eq. 11,
    [src: seed 000]) is

        A_o = [[T₂ − L₁, I], [−(T₂² + L₂), −T₂]]          (`error_matrix`)

    whose eigenvalues for the defaults are −1.25 ± 0.846j.

    Implemented in the original coordinates, which is the same observer (z = Tx with a
    constant T, so even the Euler step commutes with the change of coordinates):

        η̂̇  = η̇̂ − L₁Δ₁ − v₁
        η̇̂̇ = F̂ + Ĝ sat(u) − (L₂ + T₂L₁)Δ₁ − v₂ − T₂v₁

    Parameters (values: seed 001 ODIN simulation):

    * ``T2`` = I, ``L1`` = 2.5 I, ``L2`` = −0.222 I [seed; symbols printed]. Scalar, n
      values or an n×n matrix (batched (..., n, n) allowed). T₂ must have positive
      eigenvalues ("diagonal with positive entries" [seed]); A_o must be Hurwitz.
    * ``a`` = 0.5, ``b`` = 2.5, ``c`` = 0.1 — the three constants printed without their
      symbols. The roles (a the fractional exponent, b the gain of the fractional
      term in the first equation, c the gain of the sign term in the second) are the
      note's **guess** ([recon]). b, c: scalar or per DOF.
    * ``boundary_layer`` δ (departure, default None = the paper's discontinuous
      form): sgn(x) → sat(x/δ) and sig^a(x) → x·max(|x|, δ)^(a−1), i.e. linear with
      the same value at |x| = δ. Scalar or per DOF, > 0. Inside the layer the
      injections are linear with gains L₁ + bδ^(a−1) and L₂ + T₂L₁ + c/δ + T₂bδ^(a−1);
      the constructor rejects a layer whose explicit step at ``dt`` is unstable.

    Departures from the paper (stated):

    * F̂: the paper feeds the recurrent-NN estimate of the unknown drift; here
      F̂ + Ĝ sat(u) is the nominal model's `nominal_acceleration` at the measured pose
      and the estimated velocity (``drift="nominal"``), or Ĝ(η) sat(u) only
      (``drift="none"``). No disturbance is estimated (``disturbance_kind = None``).
    * Discretisation: one forward-Euler step per control period of the elapsed time
      h = t − t_last, with the measurement, state and input at the start of the
      interval; with a pure sign the estimate chatters by about c·h per step.
    * Initial state: η̂(t₀) = y₀ and η̇̂(t₀) = 0, i.e. z₂ᵉ(t₀) = −T₂y₀ (the note's
      placeholder z₂ᵉ(0) = 0 would start the velocity estimate at T₂η(0)).
    """

    disturbance_kind = None

    def __init__(
        self,
        vehicle: VehicleModel,
        dt: float,
        T2: Annotated[float | list[float] | list[list[float]], PerRun()] = 1.0,
        L1: Annotated[float | list[float] | list[list[float]], PerRun()] = 2.5,
        L2: Annotated[float | list[float] | list[list[float]], PerRun()] = -0.222,
        a: Annotated[float, PerRun()] = 0.5,
        b: Annotated[float | list[float], PerRun()] = 2.5,
        c: Annotated[float | list[float], PerRun()] = 0.1,
        boundary_layer: Annotated[float | list[float] | None, PerRun()] = None,
        drift: Literal["nominal", "none"] = "nominal",
    ):
        self._setup(vehicle, dt, drift)
        n = vehicle.n
        self.T2 = _gain_matrix(T2, n, "T2")
        self.L1 = _gain_matrix(L1, n, "L1")
        self.L2 = _gain_matrix(L2, n, "L2")
        ev = np.linalg.eigvals(self.T2)
        if _is_diagonal(self.T2):
            if np.any(np.diagonal(self.T2, axis1=-2, axis2=-1) <= 0):
                raise ValueError(f"T2: entries must be > 0, got {np.diagonal(self.T2, axis1=-2, axis2=-1).tolist()}")
        elif np.any(ev.real <= 0) or np.any(np.abs(ev.imag) > 1e-12 * np.maximum(1.0, np.abs(ev))):
            raise ValueError(f"T2: eigenvalues must be real and > 0, got {ev.tolist()}")
        self.a = number("a", a, gt=0.0, le=1.0)  # the fractional exponent: a number, or per run (B, 1)
        self.b = _dof_vector(b, n, "b")
        self.c = _dof_vector(c, n, "c")
        self.boundary_layer = None if boundary_layer is None else _dof_vector(boundary_layer, n, "boundary_layer", positive=True)
        self._L2p = self.L2 + self.T2 @ self.L1  # L₂ + T₂L₁, the velocity injection in original coordinates
        self._gain_batch = np.broadcast_shapes(
            self.T2.shape[:-2], self.L1.shape[:-2], self.L2.shape[:-2], self.b.shape[:-1], self.c.shape[:-1],
            () if self.boundary_layer is None else self.boundary_layer.shape[:-1],
        )
        _check_error_matrix(self.error_matrix, self.dt, "L1, L2", "the error matrix A_o = [[T2 − L1, I], [−(T2² + L2), −T2]]")
        if self.boundary_layer is not None:
            # inside the layer the injections are linear: k₁ = K₁Δ₁, k₂ = K₂Δ₁ with the gains below;
            # a layer so thin that its explicit step is unstable would chatter like the pure sign
            g1 = self.b * self.boundary_layer ** (self.a - 1.0)
            K1 = self.L1 + g1[..., None] * np.eye(n)
            K2 = self._L2p + (self.c / self.boundary_layer)[..., None] * np.eye(n) + self.T2 * g1[..., None, :]
            _check_error_matrix(
                _block2(-K1, np.eye(n), -K2, np.zeros((n, n))), self.dt, "boundary_layer",
                "the error dynamics inside the boundary layer", step_name="boundary_layer",
            )

    @property
    def error_matrix(self) -> np.ndarray:
        """A_o (..., 2n, 2n) of eq. (11): linear part of the error dynamics in z-coordinates, Δ = zᵉ − z."""
        n = self.vehicle.n
        return _block2(self.T2 - self.L1, np.eye(n), -(self.T2 @ self.T2 + self.L2), -self.T2)

    def _injection(self, delta):
        v1 = self.b * sig(delta, self.a, self.boundary_layer)
        v2 = self.c * _sgn(delta, self.boundary_layer)
        k1 = _mv(self.L1, delta) + v1
        k2 = _mv(self._L2p, delta) + v2 + _mv(self.T2, v1)
        return k1, k2, {"v1": v1, "v2": v2}

    def _kernel_gains(self):
        if self.boundary_layer is not None or not all(_is_diagonal(A) for A in (self.L1, self._L2p, self.T2)):
            return None
        d = lambda A: np.diagonal(A, axis1=-2, axis2=-1)  # noqa: E731
        return 1, self.a, d(self.L1), d(self._L2p), d(self.T2), self.b, self.c

    def __repr__(self) -> str:
        return (
            f"TerminalSlidingModeObserver(vehicle={self.vehicle.name!r}, dt={self.dt}, a={self.a}, "
            f"b={self.b.tolist()}, c={self.c.tolist()}, drift={self.drift!r})"
        )
