"""Sliding-mode velocity observers of seeds 000 and 001 (position-only measurement).

Both observers estimate η̇ from the measured pose η on the active DOFs, using the nominal
inertial-frame model η̈ = F + G(η) sat(u) (000 eqs. 3–4, 001 design form) and, when the
controller has one, its estimate F̂ of the unknown drift F (the recurrent-network output of
000 eq. 12 / 001 eq. 6) passed as ``update(..., lumped=F̂)``. They consume F̂; they do not
estimate a disturbance (``disturbance_kind = None``).

`SlidingModeObserver` — seed 000 §4 (note 000-rnn-smo-ftc.md), equations by number:

    (14)  ζ₁ = η, ζ₂ = η̇ − T₂ η                       (transformation ζ = T ζ̄, T = [[I, 0], [−T₂, I]])
    (15)–(16)  ζ̇ = A ζ + [0; F] + [0; G] sat(u),  A = [[T₂, I], [−T₂², −T₂]]
    (17a) ζ̂̇₁ = T₂ ζ̂₁ + ζ̂₂ − L₁ Δ₁ + P̄₁ ς₁
    (17b) ζ̂̇₂ = −T₂² ζ̂₁ − T₂ ζ̂₂ + F̂(ζ₁, ζ̂₂) + G(ζ₁) sat(u) − L₂ Δ₁ + P̄₃ ς₁
    (18)  ς₁ = −ρ ‖P‖ Δ₁ / ‖Δ₁‖  (0 if Δ₁ = 0),   Δ₁ = ζ̂₁ − η,  P̄ = P⁻¹ = [[P̄₁, P̄₂], [P̄₃, P̄₄]]
    (19)–(20) error matrix A_o = [[T₂ − L₁, I], [−(T₂² + L₂), −T₂]] (must be Hurwitz)
    (21)/(25) design LMI for P, L₁, L₂ (``gains="lmi"``: `observers.lmi.solve_observer_lmi`)
    (27)  η̂̇ = ζ̂₂ + T₂ ζ̂₁

Labelled as note 000 labels them: the minus sign in (18) [R] (the OCR lost it; required by
the Lyapunov bound (24)); F̂ rather than F in (17b) [R]; G sat(u) rather than G u [R] (
item 16); ‖P‖ the spectral norm [S]. Default values are the simulation values of §4.6 [S]:
T₂ = 1.2 I, L₁ = 3.7122 I, L₂ = −2.0383 I, ρ = 0.2 I, P = [[0.9760 I, −0.6078 I], [−0.6078 I,
1.1705 I]]. σ, ε_o are not given in seed 000: the defaults σ = 0.5, ε_o = 1 are the note's
consistency check [CHK] (the published P, L satisfy (21) for σ ≲ 0.82), used only by
``gains="lmi"`` (P of the "full" diagonal-block shape of §4.6).

`AdaptiveSlidingModeObserver` — seed 001 §3 (note 001-asmo-rnn-ismc.md), equations by number
(primary reconstruction of the note; every term [recon] unless marked):

    (8)   z₁ = η, z₂ = η̇ − T₂ η, same A, E, C as seed 000 [src: seed 000 + check]
    (9)   ż₁ᵉ = T₂ z₁ᵉ + z₂ᵉ − L₁ Δ₁ − v₁
          ż₂ᵉ = −T₂² z₁ᵉ − T₂ z₂ᵉ + 𝓕̂(η, η̇ᵉ) + G sat(u) − L₂ Δ₁ − v₂
    (10)  v₁ = ρ₁ P₁⁻¹ sig^ϑ(Δ₁)
          v₂ = ρ₂ sig^(2ϑ−1)(Δ₁) + (α_ϖ + ϖ̂) ∘ sgn(Δ₁),   ϖ̂̇ = κ_α |Δ₁|,  ϖ̂(0) = 0 [PH]
    (11)  error matrix A_o as in seed 000 (must be Hurwitz)
    (13)/(20)  P A_o + A_oᵀ P + (1/ε₀) P P + Q_o ≤ 0, P = diag(P₁, P₂) — the LMI of seed 000 (25)
    (25)  η̇ᵉ = z₂ᵉ + T₂ z₁ᵉ   (= seed 000 (27))

with sig^a(x) = |x|^a sgn(x) elementwise. Default values are the ODIN simulation values of
the paper with their confidence labels: σ = 2 (C), ε₀ = 2 (L), T₂ = I (C), L₁ = 2.5 I (C),
L₂ = −0.222 I (C), P₁ = 1.1546 I (C), P₂ = 1.4845 I (C), ρ₁ = 4 P₁ (H), ρ₂ = 50 I (M),
κ_α = 20.5 I (M), ϑ = 4/5 (M), α_ϖ = 0.125 diag(1, 1, 0.4) (C, roles M). For DOF sets other than
the horizontal plane, α_ϖ defaults to 0.125 on translational and 0.05 on angular DOFs (the
pattern of the published diag(1, 1, 0.4) on [x, y, ψ]; reconstruction). Assumption 2 (12) is read
as a constant bound (note's recommended reading (b), ``sigma_reading="bound"``), so σ does not
enter the LMI; ``sigma_reading="lipschitz"`` uses seed 000's Φ term instead, for which σ = 2 is
infeasible. Q_o is not given: default Q_o = I [PH] (the published P, L satisfy
(13) for Q_o < 1.867 I). The alternative (A) of the note (exponent ϑ instead of 2ϑ − 1 in v₂) is
``v2_exponent="vartheta"``; alternative (C) is `SlidingModeObserver`.

Departures common to both (stated):

* Discrete time: one forward-Euler step per control period of the elapsed time h = t − t_last,
  with the measurement, the command and F̂ of the previous sample (the command u is the one
  held over that period). The step is written in the original coordinates (η̂, η̂̇) =
  (ζ̂₁, ζ̂₂ + T₂ ζ̂₁); Euler commutes with the constant transformation T, so this is exactly the
  Euler step of (17) / (9) while being invariant to the size of the position (no large ζ₂).
* Boundary layer ``delta`` ≥ 0 (default 0 = the paper's discontinuous terms): seed 000's unit
  vector Δ₁/‖Δ₁‖ becomes Δ₁/(‖Δ₁‖ + δ); seed 001's sgn(Δ₁ᵢ) becomes Δ₁ᵢ/(|Δ₁ᵢ| + δ).
* Angle components of Δ₁ are wrapped to [−π, π) (a 2π jump in the measured yaw is no error).
* Initial estimate: ``initial_estimate="measurement"`` (default) starts at η̂(0) = y₀,
  η̂̇(0) = 0; "zero" is the papers' ζ̂₁(0) = ζ̂₂(0) = 0 (their η(0) ≈ 0, so the two agree there).
* Without ``lumped`` the drift is the nominal model's, F̂ = −M̂_η⁻¹(Ĉ_η η̂̇ + D̂_η η̂̇ + ĝ_η) at the
  measured pose and the estimated velocity (`vehicle.inertial`).
* Seed 001 only: optional dead zone ``adaptation_deadzone`` on the ϖ̂ law (default 0 = paper):
  with measurement noise |Δ₁| never vanishes and ϖ̂ would grow without bound.

Compiled update: `AdaptiveSlidingModeObserver` steps by `observers.kernels.asmo_update` (numba)
when the controller's F̂ is given and h > 0; `_update_reference` is the NumPy implementation
(and the path of every other call, and of `SlidingModeObserver`).

Nominal model: the controller's F̂ or the current-free inertial model
(`nominal_acceleration`), as their papers write; the current is part of the lumped term.
Only the true plant uses Fossen's relative-motion model (`auvftc.vehicle.model`).
"""

from __future__ import annotations

from types import SimpleNamespace
from typing import Annotated, Literal

import numpy as np

from ..parameters import PerRun, number, per_dof
from ..rotations import wrap_angle
from ..vehicle.model import VehicleModel
from ..controllers.sliding.switching import sig
from . import kernels as _kern
from .base import Estimate, gain_matrix, input_gain, nominal_acceleration
from .lmi import check_lmi, solve_observer_lmi

__all__ = ["SlidingModeObserver", "AdaptiveSlidingModeObserver", "sig"]


def _mv(A: np.ndarray, x: np.ndarray) -> np.ndarray:
    return np.einsum("...ij,...j->...i", A, x)


def _per_dof(name: str, value, n: int, *, positive: bool = False, nonneg: bool = False) -> np.ndarray:
    """A diagonal gain: a scalar or n values, (n,) or per run (B, n) (`auvftc.parameters.per_dof`)."""
    return per_dof(name, value, n, **({"gt": 0.0} if positive else {"ge": 0.0} if nonneg else {}))


def _matrix(name: str, value, n: int, *, spd: bool = False, nonneg: bool = False) -> np.ndarray:
    """A gain matrix (`base.gain_matrix`), optionally symmetric positive definite or entrywise ≥ 0."""
    g = gain_matrix(name, value, n)
    if not np.all(np.isfinite(g)):
        raise ValueError(f"{name}: entries must be finite")
    if spd:
        if not np.allclose(g, np.swapaxes(g, -1, -2), atol=1e-12):
            raise ValueError(f"{name}: must be symmetric")
        if np.linalg.eigvalsh(g).min() <= 0:
            raise ValueError(f"{name}: must be positive definite (smallest eigenvalue {np.linalg.eigvalsh(g).min():.3g})")
    if nonneg and np.any(g < 0):
        raise ValueError(f"{name}: entries must be >= 0")
    return g


def _check_hurwitz(T2: np.ndarray, L1: np.ndarray, L2: np.ndarray, eq: str) -> None:
    """A_o per axis [[t − l₁, 1], [−(t² + l₂), −t]]: trace −l₁ < 0 and determinant t l₁ + l₂ > 0."""
    T2, L1, L2 = np.broadcast_arrays(T2, L1, L2)
    if np.any(L1 <= 0):
        raise ValueError(f"L1: A_o = [[T2 - L1, I], [-(T2^2 + L2), -T2]] ({eq}) is not Hurwitz: needs L1 > 0, got {L1.tolist()}")
    det = T2 * L1 + L2
    if np.any(det <= 0):
        raise ValueError(
            f"L2: A_o = [[T2 - L1, I], [-(T2^2 + L2), -T2]] ({eq}) is not Hurwitz: needs T2*L1 + L2 > 0, got {det.tolist()}"
        )


def _batch_lmi(T2: np.ndarray, **kw):
    """solve_observer_lmi for T2 (..., n), looping over batch elements (design time, cached)."""
    batch = T2.shape[:-1]
    n = T2.shape[-1]
    L1 = np.empty(batch + (n,))
    L2 = np.empty(batch + (n,))
    P = np.empty(batch + (2 * n, 2 * n))
    worst = np.empty(batch)
    for idx in np.ndindex(*batch):
        sol = solve_observer_lmi(T2[idx], **kw)
        L1[idx], L2[idx], P[idx], worst[idx] = sol.L1, sol.L2, sol.P, sol.max_eig
    return L1, L2, P, worst


class _PositionObserverBase:
    """Bookkeeping shared by both observers: reset, elapsed time, wrapping, output."""

    context = ("vehicle", "dt")  # build context (auvftc.contracts)
    uses_controller_estimate = True  # update(..., lumped=F̂ of the controller, or None)

    disturbance_kind: str | None = None
    measures = "pose"  # y is the measured pose (..., 6); velocity is what is estimated

    def _init_common(self, vehicle: VehicleModel, dt: float, delta: float, initial_estimate: str) -> None:
        if not isinstance(vehicle, VehicleModel):
            raise TypeError("vehicle: must be a VehicleModel (the nominal model)")
        self.vehicle = vehicle
        dt = float(dt)
        if not (np.isfinite(dt) and dt > 0):
            raise ValueError(f"dt: must be > 0, got {dt}")
        self.dt = dt
        self.delta = number("delta", delta, ge=0.0)  # boundary layer: a number, or per run (B, 1)
        if initial_estimate not in ("measurement", "zero"):
            raise ValueError(f"initial_estimate: must be 'measurement' or 'zero', got {initial_estimate!r}")
        self.initial_estimate = initial_estimate
        self._eta_hat = None
        self._eta_dot_hat = None
        self._y_prev = None
        self._t_last = None
        self._diag: dict[str, np.ndarray] = {}

    def _output_error(self, eta_hat: np.ndarray, y: np.ndarray) -> np.ndarray:
        e = eta_hat - self.vehicle.select(y)
        ang = self.vehicle.angle_index
        if ang.size:
            e[..., ang] = wrap_angle(e[..., ang])
        return e

    def _model(self, y: np.ndarray, eta_dot_hat: np.ndarray, u: np.ndarray, lumped) -> np.ndarray:
        """F̂ + Ĝ(η) sat(u) (..., n): the controller's F̂ if given, else the nominal drift."""
        v = self.vehicle
        if lumped is None:
            return nominal_acceleration(v, y, v.embed(eta_dot_hat), u)
        return np.asarray(lumped, dtype=float) + _mv(input_gain(v, y), u)

    def reset(self, t0: float, y0: np.ndarray) -> None:
        """Start at time t0 from the measured pose y0 (..., 6); the state takes y0's batch shape."""
        y0 = np.array(y0, dtype=float)
        if y0.shape[-1:] != (6,):
            raise ValueError(f"y0: expected a pose (..., 6), got shape {y0.shape}")
        n = self.vehicle.n
        batch = np.broadcast_shapes(y0.shape[:-1], self._gain_batch)
        eta0 = self.vehicle.select(y0) if self.initial_estimate == "measurement" else np.zeros(y0.shape[:-1] + (n,))
        self._eta_hat = np.array(np.broadcast_to(eta0, batch + (n,)))
        self._eta_dot_hat = np.zeros(batch + (n,))
        self._y_prev = np.array(np.broadcast_to(y0, batch + (6,)))
        self._t_last = float(t0)
        self._diag = {}
        self._reset_extra(batch)
        self._kernel = self._kernel_plan(batch)

    def update(self, t: float, y: np.ndarray, u: np.ndarray, lumped: np.ndarray | None = None) -> Estimate:
        """Advance one Euler step over h = t − t_last (none if h = 0) and return the estimate at t.

        y (..., 6) measured pose at t; u (..., m) the saturated command held over the elapsed
        period; lumped (..., n) the controller's F̂ over that period (None: nominal drift).
        A compiled kernel takes the step when the class has one and it covers the inputs
        (h > 0 with the controller's F̂); otherwise, and as the reference, `_update_reference`.
        """
        if self._kernel is not None and lumped is not None and self._t_last is not None:
            h = float(t) - self._t_last
            if h > 0:
                est = self._update_kernel(float(t), h, y, u, lumped)
                if est is not None:
                    return est
        return self._update_reference(t, y, u, lumped)

    _kernel = None

    def _kernel_plan(self, batch):
        """Arrays of the compiled update (None: the class has none)."""
        return None

    def _update_reference(self, t: float, y: np.ndarray, u: np.ndarray, lumped: np.ndarray | None = None) -> Estimate:
        """The NumPy implementation of `update` (the reference of the compiled kernel)."""
        if self._t_last is None:
            raise RuntimeError("update() before reset()")
        y = np.asarray(y, dtype=float)
        h = float(t) - self._t_last
        if h < -1e-12:
            raise ValueError(f"t: time went backwards ({t} < {self._t_last})")
        if h > 0:
            u = np.asarray(u, dtype=float)
            d1 = self._output_error(self._eta_hat, self._y_prev)
            model = self._model(self._y_prev, self._eta_dot_hat, u, lumped)
            rate_pos, rate_vel = self._rates(d1, model, h)
            self._eta_hat = self._eta_hat + h * rate_pos
            self._eta_dot_hat = self._eta_dot_hat + h * rate_vel
            self._t_last = float(t)
        batch = np.broadcast_shapes(self._eta_hat.shape[:-1], y.shape[:-1])
        self._y_prev = np.array(np.broadcast_to(y, batch + (6,)))
        err = self._output_error(self._eta_hat, self._y_prev)
        self._diag["output_error"] = err
        v = self.vehicle
        return Estimate(np.array(v.embed(self._eta_hat)), np.array(v.embed(self._eta_dot_hat)), None, err.copy())

    @property
    def diagnostics(self) -> dict[str, np.ndarray]:
        return {k: np.array(a) for k, a in self._diag.items()}

    # subclass hooks
    _gain_batch: tuple[int, ...] = ()

    def _reset_extra(self, batch) -> None:
        pass

    def _rates(self, d1, model, h):  # pragma: no cover - abstract
        raise NotImplementedError


class SlidingModeObserver(_PositionObserverBase):
    """Sliding-mode velocity observer of seed 000 (§4, eqs. 14–27); see the module docstring.

    Parameters (diagonal gains: a scalar or one value per active DOF, may carry batch dims)
    ----------
    vehicle, dt : the nominal vehicle and the control period.
    T2 : transformation gains α_i > 0 (000 eq. 14). Default 1.2 [S].
    L1, L2 : linear output injection (000 eq. 17). Defaults 3.7122, −2.0383 [S]; A_o must be
        Hurwitz. Ignored with ``gains="lmi"``.
    rho : switching gain ρ (000 eq. 18), ≥ 0. Default 0.2 [S].
    P : the LMI matrix, (2n, 2n) or a per-axis 2×2 block [[p₁₁, p₁₂], [p₁₂, p₂₂]] (expanded with
        I_n); symmetric positive definite. Default the §4.6 values [S]. Ignored with "lmi".
    gains : "given" (the values above) or "lmi" (P, L₁, L₂ from 000 eq. 25 with sigma, eps_o, Q_o).
    sigma, eps_o, Q_o : σ of assumption (13), ε_o of (20), Q_o of (21) — used by "lmi" (and by the
        `lmi_max_eig` check of given gains). Defaults 0.5, 1.0 [CHK], 0.0.
    delta : boundary layer δ ≥ 0 of the unit vector (departure; 0 = paper).
    initial_estimate : "measurement" (η̂(0) = y₀) or "zero" (paper), η̂̇(0) = 0 either way.
    """

    disturbance_kind = None

    def __init__(
        self,
        vehicle: VehicleModel,
        dt: float,
        T2: Annotated[float | list[float], PerRun()] = 1.2,
        L1: Annotated[float | list[float], PerRun()] = 3.7122,
        L2: Annotated[float | list[float], PerRun()] = -2.0383,
        rho: Annotated[float | list[float], PerRun()] = 0.2,
        P: Annotated[list[list[float]] | None, PerRun()] = None,
        gains: Literal["given", "lmi"] = "given",
        sigma: float = 0.5,
        eps_o: float = 1.0,
        Q_o: float | list[float] | list[list[float]] = 0.0,
        delta: Annotated[float, PerRun()] = 0.0,
        initial_estimate: Literal["measurement", "zero"] = "measurement",
    ):
        self._init_common(vehicle, dt, delta, initial_estimate)
        n = vehicle.n
        self.T2 = _per_dof("T2", T2, n, positive=True)
        self.rho = _per_dof("rho", rho, n, nonneg=True)
        if gains not in ("given", "lmi"):
            raise ValueError(f"gains: must be 'given' or 'lmi', got {gains!r}")
        self.gains = gains
        self.sigma, self.eps_o, self.Q_o = float(sigma), float(eps_o), Q_o
        if not (np.isfinite(self.sigma) and self.sigma >= 0):
            raise ValueError(f"sigma: must be >= 0, got {sigma}")
        if not (np.isfinite(self.eps_o) and self.eps_o > 0):
            raise ValueError(f"eps_o: must be > 0, got {eps_o}")
        if gains == "lmi":
            self.L1, self.L2, self.P, self.lmi_max_eig = _batch_lmi(
                self.T2, sigma=self.sigma, eps_o=self.eps_o, Q_o=Q_o, structure="full"
            )
        else:
            self.L1 = _per_dof("L1", L1, n)
            self.L2 = _per_dof("L2", L2, n)
            if P is None:
                P = [[0.9760, -0.6078], [-0.6078, 1.1705]]
            Pm = np.array(P, dtype=float)
            if Pm.shape[-2:] == (2, 2) and n > 1:
                # per-axis block [[p11, p12], [p12, p22]] -> [[p11 I, p12 I], [p12 I, p22 I]] (batch dims kept)
                Pm = np.einsum("...ij,kl->...ikjl", Pm, np.eye(n)).reshape(Pm.shape[:-2] + (2 * n, 2 * n))
            if Pm.shape[-2:] != (2 * n, 2 * n):
                raise ValueError(f"P: expected a {2 * n}x{2 * n} matrix or a 2x2 per-axis block, got shape {np.shape(P)}")
            self.P = _matrix("P", Pm, 2 * n, spd=True)
            self.lmi_max_eig = (
                check_lmi(self.T2, self.L1, self.L2, self.P, sigma=self.sigma, eps_o=self.eps_o, Q_o=Q_o)
                if self.T2.ndim == self.L1.ndim == self.L2.ndim == 1 and self.P.ndim == 2
                else np.nan
            )
        _check_hurwitz(self.T2, self.L1, self.L2, "000 eq. 20")
        Pinv = np.linalg.inv(self.P)
        self.P_norm = np.linalg.eigvalsh(self.P)[..., -1]  # spectral norm of the SPD P
        self._Pbar1 = Pinv[..., :n, :n]
        self._Pbar3 = Pinv[..., n:, :n]
        self._gain_batch = np.broadcast_shapes(
            self.T2.shape[:-1], self.L1.shape[:-1], self.L2.shape[:-1], self.rho.shape[:-1], self.P.shape[:-2]
        )

    def _reset_extra(self, batch) -> None:
        self._diag = {"sliding_injection": np.zeros(batch + (self.vehicle.n,))}

    def _rates(self, d1, model, h):
        norm = np.linalg.norm(d1, axis=-1, keepdims=True)
        denom = norm + self.delta
        with np.errstate(invalid="ignore", divide="ignore"):
            unit = np.where(denom > 0, d1 / np.where(denom > 0, denom, 1.0), 0.0)
        vs1 = -self.rho * self.P_norm[..., None] * unit  # (18)
        inj1 = _mv(self._Pbar1, vs1)  # P̄₁ ς₁
        inj3 = _mv(self._Pbar3, vs1)  # P̄₃ ς₁
        # (17a) in original coordinates: d/dt η̂ = η̂̇ − L₁Δ₁ + P̄₁ς₁
        rate_pos = self._eta_dot_hat - self.L1 * d1 + inj1
        # (17b) + T₂·(17a):  d/dt η̂̇ = F̂ + G sat(u) − (L₂ + T₂L₁)Δ₁ + (P̄₃ + T₂P̄₁)ς₁
        rate_vel = model - (self.L2 + self.T2 * self.L1) * d1 + inj3 + self.T2 * inj1
        self._diag["sliding_injection"] = vs1
        return rate_pos, rate_vel


class AdaptiveSlidingModeObserver(_PositionObserverBase):
    """Adaptive sliding-mode observer of seed 001 (§3, eqs. 8–20); see the module docstring.

    Parameters (diagonal gains: a scalar or one value per active DOF, may carry batch dims;
    P₁, P₂, ρ₁ may be n×n matrices)
    ----------
    vehicle, dt : the nominal vehicle and the control period.
    T2 : α_i > 0 (001 eq. 8). Default 1 (C).
    L1, L2 : linear injection (001 eq. 9). Defaults 2.5, −0.222 (C). Ignored with "lmi".
    P1, P2 : blocks of P = diag(P₁, P₂) (001 eqs. 13, 20), SPD. Defaults 1.1546, 1.4845 (C).
        Ignored with "lmi".
    rho1 : ρ₁ of v₁ = ρ₁ P₁⁻¹ sig^ϑ(Δ₁); None = 4 P₁ (H).
    rho2 : fractional gain of v₂. Default 50 (M).
    kappa_alpha : adaptation rate κ_α of ϖ̂ (≥ 0). Default 20.5 (M).
    alpha_varpi : base sign gain α_ϖ (≥ 0); None = 0.125·(1 on translations, 0.4 on angles) (C).
    vartheta : fractional exponent ϑ in [1/2, 1]. Default 4/5 (M).
    v2_exponent : "2vartheta-1" (primary) or "vartheta" (the note's alternative (A)).
    gains : "given" or "lmi" (P₁, P₂, L₁, L₂ from 001 eq. 20 = 000 eq. 25, block-diagonal P).
    sigma, sigma_reading : σ of Assumption 2 (default 2, C) and its reading: "bound" (constant
        bound, recommended; σ not in the LMI) or "lipschitz" (seed 000's Φ = diag(0, ε₀σ²I)).
    eps_o, Q_o : ε₀ (default 2, L) and Q_o (default I, PH) of (13)/(20).
    delta : boundary layer δ ≥ 0 of sgn (departure; 0 = paper).
    adaptation_deadzone : ϖ̂ adapts only where |Δ₁ᵢ| exceeds it (departure; 0 = paper).
    initial_estimate : "measurement" or "zero" (paper), η̂̇(0) = 0 either way.
    """

    disturbance_kind = None

    def __init__(
        self,
        vehicle: VehicleModel,
        dt: float,
        T2: Annotated[float | list[float], PerRun()] = 1.0,
        L1: Annotated[float | list[float], PerRun()] = 2.5,
        L2: Annotated[float | list[float], PerRun()] = -0.222,
        P1: Annotated[float | list[float] | list[list[float]], PerRun()] = 1.1546,
        P2: Annotated[float | list[float] | list[list[float]], PerRun()] = 1.4845,
        rho1: Annotated[float | list[float] | list[list[float]] | None, PerRun()] = None,
        rho2: Annotated[float | list[float], PerRun()] = 50.0,
        kappa_alpha: Annotated[float | list[float], PerRun()] = 20.5,
        alpha_varpi: Annotated[float | list[float] | None, PerRun()] = None,
        vartheta: Annotated[float, PerRun()] = 0.8,
        v2_exponent: Literal["2vartheta-1", "vartheta"] = "2vartheta-1",
        gains: Literal["given", "lmi"] = "given",
        sigma: float = 2.0,
        sigma_reading: Literal["bound", "lipschitz"] = "bound",
        eps_o: float = 2.0,
        Q_o: float | list[float] | list[list[float]] = 1.0,
        delta: Annotated[float, PerRun()] = 0.0,
        adaptation_deadzone: Annotated[float, PerRun()] = 0.0,
        initial_estimate: Literal["measurement", "zero"] = "measurement",
    ):
        self._init_common(vehicle, dt, delta, initial_estimate)
        n = vehicle.n
        self.T2 = _per_dof("T2", T2, n, positive=True)
        if gains not in ("given", "lmi"):
            raise ValueError(f"gains: must be 'given' or 'lmi', got {gains!r}")
        if sigma_reading not in ("bound", "lipschitz"):
            raise ValueError(f"sigma_reading: must be 'bound' or 'lipschitz', got {sigma_reading!r}")
        self.gains, self.sigma_reading = gains, sigma_reading
        self.sigma, self.eps_o, self.Q_o = float(sigma), float(eps_o), Q_o
        if not (np.isfinite(self.sigma) and self.sigma >= 0):
            raise ValueError(f"sigma: must be >= 0, got {sigma}")
        if not (np.isfinite(self.eps_o) and self.eps_o > 0):
            raise ValueError(f"eps_o: must be > 0, got {eps_o}")
        sigma_lmi = self.sigma if sigma_reading == "lipschitz" else 0.0
        if gains == "lmi":
            self.L1, self.L2, P, self.lmi_max_eig = _batch_lmi(
                self.T2, sigma=sigma_lmi, eps_o=self.eps_o, Q_o=Q_o, structure="block_diagonal"
            )
            self.P1, self.P2 = P[..., :n, :n], P[..., n:, n:]
        else:
            self.L1 = _per_dof("L1", L1, n)
            self.L2 = _per_dof("L2", L2, n)
            self.P1 = _matrix("P1", P1, n, spd=True)
            self.P2 = _matrix("P2", P2, n, spd=True)
            if self.T2.ndim == self.L1.ndim == self.L2.ndim == 1 and self.P1.ndim == self.P2.ndim == 2:
                z = np.zeros((n, n))
                Pfull = np.block([[self.P1, z], [z, self.P2]])
                self.lmi_max_eig = check_lmi(self.T2, self.L1, self.L2, Pfull, sigma=sigma_lmi, eps_o=self.eps_o, Q_o=Q_o)
            else:
                self.lmi_max_eig = np.nan
        _check_hurwitz(self.T2, self.L1, self.L2, "001 eq. 11")
        self.rho1 = 4.0 * self.P1 if rho1 is None else _matrix("rho1", rho1, n)
        if rho1 is not None and np.any(np.linalg.eigvals(0.5 * (self.rho1 + np.swapaxes(self.rho1, -1, -2))).real < -1e-12):
            raise ValueError("rho1: must be positive semi-definite")
        self.rho2 = _per_dof("rho2", rho2, n, nonneg=True)
        self.kappa_alpha = _per_dof("kappa_alpha", kappa_alpha, n, nonneg=True)
        if alpha_varpi is None:
            alpha_varpi = [0.125 if d < 3 else 0.05 for d in vehicle.dofs]
        self.alpha_varpi = _per_dof("alpha_varpi", alpha_varpi, n, nonneg=True)
        vartheta = number("vartheta", vartheta)
        if not np.all((0.5 <= np.asarray(vartheta)) & (np.asarray(vartheta) <= 1.0)):
            raise ValueError(f"vartheta: must be in [0.5, 1], got {vartheta}")
        self.vartheta = vartheta
        if v2_exponent not in ("2vartheta-1", "vartheta"):
            raise ValueError(f"v2_exponent: must be '2vartheta-1' or 'vartheta', got {v2_exponent!r}")
        self.v2_exponent = v2_exponent
        self._a2 = 2.0 * vartheta - 1.0 if v2_exponent == "2vartheta-1" else vartheta
        self.adaptation_deadzone = number("adaptation_deadzone", adaptation_deadzone, ge=0.0)
        self._K1 = self.rho1 @ np.linalg.inv(self.P1)  # ρ₁ P₁⁻¹
        self._gain_batch = np.broadcast_shapes(
            self.T2.shape[:-1], self.L1.shape[:-1], self.L2.shape[:-1], self._K1.shape[:-2],
            self.rho2.shape[:-1], self.kappa_alpha.shape[:-1], self.alpha_varpi.shape[:-1],
        )
        self._varpi = None

    def _reset_extra(self, batch) -> None:
        self._varpi = np.zeros(batch + (self.vehicle.n,))
        self._diag = {"varpi_hat": self._varpi, "v1": np.zeros_like(self._varpi), "v2": np.zeros_like(self._varpi)}

    def _sgn(self, x):
        d = self.delta
        if type(d) is float:
            return np.sign(x) if d == 0.0 else x / (np.abs(x) + d)
        # per-run δ (B, 1): the runs with δ = 0 keep sgn
        return np.where(d > 0.0, x / (np.abs(x) + d), np.sign(x))

    def _rates(self, d1, model, h):
        v1 = _mv(self._K1, sig(d1, self.vartheta))  # (10)
        v2 = self.rho2 * sig(d1, self._a2) + (self.alpha_varpi + self._varpi) * self._sgn(d1)
        absd = np.abs(d1)
        if np.any(self.adaptation_deadzone > 0):
            absd = np.where(absd > self.adaptation_deadzone, absd, 0.0)
        self._varpi = self._varpi + h * self.kappa_alpha * absd  # ϖ̂̇ = κ_α |Δ₁|
        # (9) in original coordinates: d/dt η̂ = η̂̇ − L₁Δ₁ − v₁,
        #                              d/dt η̂̇ = 𝓕̂ + G sat(u) − (L₂ + T₂L₁)Δ₁ − v₂ − T₂v₁
        rate_pos = self._eta_dot_hat - self.L1 * d1 - v1
        rate_vel = model - (self.L2 + self.T2 * self.L1) * d1 - v2 - self.T2 * v1
        self._diag.update(varpi_hat=self._varpi, v1=v1, v2=v2)
        return rate_pos, rate_vel

    # ------------------------------------------------------------------ compiled path
    def _kernel_plan(self, batch):
        """Parameters broadcast to (B, ·), input/output buffers and workspaces of `kernels.asmo_update`."""
        v = self.vehicle
        n, m = v.n, v.m
        B = int(np.prod(batch, dtype=int))

        def rows(a, shape=(n,)):
            return np.ascontiguousarray(np.broadcast_to(np.asarray(a, dtype=float), batch + shape)).reshape((B,) + shape)

        is_angle = np.zeros(n, dtype=np.bool_)
        is_angle[v.angle_index] = True
        active6 = np.zeros(6, dtype=np.bool_)
        active6[v.dofs_index] = True
        k = SimpleNamespace(
            batch=batch, owners=(None,) * 4,
            inputs=(np.zeros((B, 6)), np.zeros((B, m)), np.zeros((B, n))),
            config=(v.dofs_index.astype(np.int64), is_angle, active6, np.ascontiguousarray(v._minv_b, dtype=float),
                    bool(np.any(np.asarray(self.adaptation_deadzone) > 0)), np.ndim(self.vartheta) == 0, np.ndim(self._a2) == 0),
            params=(rows(self._K1, (n, n)), rows(self.T2), rows(self.L1), rows(self.L2), rows(self.rho2),
                    rows(self.kappa_alpha), rows(self.alpha_varpi), rows(self.delta), rows(self.adaptation_deadzone),
                    rows(self.vartheta), rows(self._a2)),  # (exponents per run in a merged batch: pow, not the scalar paths)
            outputs=(np.zeros((B, n)), np.zeros((B, 6)), np.zeros((B, 6)), np.zeros((B, n)), np.zeros((B, n))),
            work=(np.zeros(n), np.zeros(n), np.zeros(n), np.zeros((6, 6)), np.zeros((n, m))),
        )
        k.input_views = (k.inputs[0].reshape(batch + (6,)), k.inputs[1].reshape(batch + (m,)), k.inputs[2].reshape(batch + (n,)))
        k.output_views = tuple(o.reshape(batch + o.shape[1:]) for o in k.outputs)
        return k

    def _update_kernel(self, t: float, h: float, y, u, lumped) -> Estimate | None:
        """`update` by `kernels.asmo_update`; None (nothing changed) when an input does not fit the state's batch."""
        k = self._kernel
        vy, vu, vl = k.input_views
        try:
            vy[...] = y
            vu[...] = u
            vl[...] = lumped
        except (ValueError, TypeError):
            return None
        o = k.owners
        if not (o[0] is self._eta_hat and o[1] is self._eta_dot_hat and o[2] is self._y_prev and o[3] is self._varpi):
            batch, B, n = k.batch, k.inputs[0].shape[0], self.vehicle.n
            try:  # contiguous full-batch states (after reset, a reference step, or a state set from outside)
                states = [np.array(np.broadcast_to(a, batch + (w,)), dtype=float)
                          for a, w in ((self._eta_hat, n), (self._eta_dot_hat, n), (self._y_prev, 6), (self._varpi, n))]
            except ValueError:
                return None
            self._eta_hat, self._eta_dot_hat, self._y_prev, self._varpi = states
            k.owners = tuple(states)
            k.states = tuple(a.reshape(B, -1) for a in states)
        _kern.asmo_update(k.states[2], k.inputs[0], k.inputs[1], k.inputs[2], h, *k.config, *k.params,
                          k.states[0], k.states[1], k.states[3], *k.outputs, *k.work)
        self._t_last = t
        err, eta6, eta_dot6, v1, v2 = k.output_views
        self._diag = {"varpi_hat": self._varpi, "v1": v1, "v2": v2, "output_error": err}
        return Estimate(np.array(eta6), np.array(eta_dot6), None, np.array(err))
