"""Adaptive nonsingular terminal sliding-mode FTC with an adaptive reaching law — seed 002.

Seed 002, Li, Wang, Li, Liu, Chen, "Sliding Mode Control with Adaptive-Reaching-Law-Based
Fault-Tolerant Control for AUV Sensors and Thrusters", J. Mar. Sci. Eng. 11 (2023) 2170,
eqs. (13)–(20), as a composition of the sliding-mode parts (`controllers.sliding`):

* surface — `NTSMSurface`, eq. (13): s = z₁ + β sig^γ(z₂), z₁ = η − η_d,
  z₂ = η̇ − η̇_d − α₁, α₁ = −λ₁z₁; eq. (14): ṡ = ż₁ + βγ|z₂|^{γ−1} ż₂ (gain G = βγ|z₂|^{γ−1});
* reaching law — `AdaptivePowerVariableRate`, eq. (15):
  ℓ(s) = −k₁|s|^α φ₁(s) − k₂[μ + (1 − μ)e^{−δs²}] φ₂(s);
* switching — sgn (eq. 17, the stability-proof form, ``switching="sign"``) or the
  weighted tanh φᵢ(s) = tanh(σᵢ s) of eqs. (19)–(20) (``switching="tanh"``, the form the
  paper simulates, default);
* equivalent control u₁ — eqs. (17)/(20) through `equivalent_acceleration` and the shared
  `inverse_dynamics` on the nominal model, allocation u = B⁺τ;
* adaptive compensation u₂, u₃, u₄ with the bounds ρ̂₀…ρ̂₄ of eq. (18).

In acceleration form (everything inside B⁺Jᵀ[…] of eq. 20 is M̂_η times an acceleration,
plus Ĉ_η η̇ + D̂_η η̇ + ĝ_η, i.e. exactly `inverse_dynamics`):

    η̈* = η̈_d + α̇₁ − sig^{2−γ}(z₂)/(γβ) + |z₂|^{1−γ}/(γβ) ℓ(s)                       (u₁)
          − (ρ̂₀ + ρ̂₁‖η‖ + ρ̂₂‖η̇‖²) ∘ φ₃(s)                                          (u₂)
          − ρ̂₃ ‖Ĉ_η η̇ + D̂_η η̇‖ ∘ φ₄(s)                                              (u₃)
          − ρ̂₄ ‖Ĉ_η η̇ + D̂_η η̇ + ĝ_η + M̂_η(α̇₁ + η̈_d) − M̂_η sig^{2−γ}(z₂)/(γβ)‖ ∘ φ₅(s)   (u₄)
    τ = Jᵀ(M̂_η η̈* + Ĉ_η η̇ + D̂_η η̇ + ĝ_η),   u = B⁺ τ

with α̇₁ = −λ₁ ż₁ = −λ₁ ė, φ₃…φ₅ = tanh(σ₃…₅ s) or sgn, and eq. (18) advanced by
forward Euler once per control period (ρ̂ᵢ ∈ ℝⁿ, elementwise):

    ρ̂̇ᵢ = qᵢ βγ|z₂|^{γ−1} |s| Yᵢ,   Y = (1, ‖η‖, ‖η̇‖², ‖Ĉ_η η̇ + D̂_η η̇‖, ‖…u₄ argument…‖).

**The printed u₁ is a composition with ṡ* = ℓ(s) − λ₁z₁** (derivation check,
§16.7): u₁ cancels ż₁ only up to −λ₁z₁ (it subtracts sig^{2−γ}(z₂)/(γβ) = z₂/G instead of
ė/G), so on the nominal model ṡ = ℓ(s) − λ₁z₁ − G∘(u₂…u₄ accelerations). That is what
``paper_u1=True`` (default) commands: `equivalent_acceleration` with ṡ* = ℓ(s) − λ₁z₁
gives η̈_d − λ₁ė + (ℓ(s) − z₂)/G, which is the printed u₁ term for term.
``paper_u1=False`` commands the exact ṡ* = ℓ(s) (departure, off by default).

**"Traditional method"** (Table 2, Figs. 6–7) is undefined in the seed ([18] in
one place, conventional-reaching-law NTSMC [26, 27] elsewhere). Reconstruction [recon, note
§16.19]: the same controller (surface, u₂…u₄, adaptation) with the reaching law replaced by
the exponential law ṡ = −k sgn(s) − q s (`ConstantExponential`; ``reaching="exponential"``,
gains ``k_exp`` = k, ``q_exp`` = q), the sgn being tanh(σ₂ s) under ``switching="tanh"``
(σ₂ is the weight of the constant-rate term it replaces). The seed gives no k, q; the
defaults reuse Table 1's numbers, k = k₂ = 0.8 (the constant rate) and q = k₁ = 8 (the
leading reaching gain) [recon], so neither variant is tuned against the other.

Reconstructions and departures, labelled as in note 002:

* ρ̂ᵢ(0) not given: ``rho_init`` = 0 [recon]; q₄ = 10⁻⁵ (Table 1 prints "q₀ = 10 5",
  the missing q₄ with its exponent sign lost); σ₄ = σ₅ = 10⁻⁶ (printed
  "10 6", sign lost) [recon]. Both were tested: σ = 10⁶ makes
  tanh(σs) ≈ sgn(s), and with the ρ̂₃‖Ĉη̇ + D̂η̇‖, ρ̂₄‖…‖ of (17) (10³–10⁴ m/s² once ρ̂
  has grown) the thrusters bang between ±900 N at every control period even on the
  nominal, noise-free loop (100 % saturation, roll error 0.04 rad after 30 s); σ = 10⁻⁶
  leaves u₃, u₄ as weak linear terms ≈ −ρ̂ Y σ s and the nominal loop settles in ≈ 3 s.
  That the paper reports low chattering and ≤ 1 cm errors fits only 10⁻⁶.
* ‖·‖ is the 2-norm over the active DOFs; η, η̇ are the feedback (measured, wavelet-filtered
  in study 002: J(η_m)ν_m); Ĉ_η, D̂_η at η̇, not η̇_r.
* **Regularisation.** |z₂|^{1−γ} (γ = 1.01) is singular at z₂ = 0: G is
  βγ max(|z₂|, ε)^{γ−1} (`NTSMSurface`, ε = ``eps`` = 1e-9), exact for |z₂| ≥ ε, so
  1/G ≤ ε^{1−γ}/(βγ) ≈ 0.61 for Table 1. The same regularised G multiplies eq. (18) and
  z₂/G stands for sig^{2−γ}(z₂)/(γβ); both differ from the paper only where |z₂| < ε.
* **Unbounded adaptation.** Eq. (18) only grows (ρ̂̇ᵢ ≥ 0); with noisy
  feedback |s| never vanishes and the ρ̂ᵢ drift upwards for ever. Optional, not in the
  paper, both OFF by default: ``dead_zone`` d ≥ 0 stops the adaptation of the channels with
  |sⱼ| ≤ d, and ``leakage`` ℓ ≥ 0 adds the σ-modification −ℓ(ρ̂ᵢ − ρ̂ᵢ(0)) (then ρ̂ᵢ is no
  longer monotone but stays ≥ ρ̂ᵢ(0) since ℓ·dt < 1 is required).
* Saturation is the plant's (±900 N); the controller keeps the healthy B⁺
  (fault-diagnosis-free).

Parameters are the paper's Table 1 by default. Per-DOF parameters are scalars,
n values, or carry batch dims (..., n).

Nominal model: the current-free inertial model of its paper, M̂_η η̈ + Ĉ_η η̇ + D̂_η η̇ +
ĝ_η = J⁻ᵀτ, with Ĉ_η, D̂_η evaluated at η̇ (not at the relative velocity); the current, the
uncertainty and the faults are left to the adaptive bounds. Only the true plant uses
Fossen's relative-motion model (`auvftc.vehicle.model`).
"""

from __future__ import annotations

from typing import Annotated, Literal

import numpy as np

from ..parameters import PerRun, is_per_run
from ..actuators import Allocator
from ..vehicle.model import VehicleModel
from .base import gain, inverse_dynamics, scalar, tracking_errors
from .sliding import (
    SIG_EPS,
    AdaptivePowerVariableRate,
    ConstantExponential,
    NTSMSurface,
    Sign,
    WeightedTanh,
    equivalent_acceleration,
)

__all__ = ["AdaptiveNTSMC", "TABLE_1"]

TABLE_1 = {
    "beta": 2.0, "gamma": 1.01, "lambda_1": 15.0,
    "k1": 8.0, "k2": 0.8, "alpha": 0.45, "mu": 0.5, "delta": 0.9,
    "q": (0.1, 0.1, 0.01, 1e-4, 1e-5),
    "sigma1": (0.05, 0.05, 0.05, 0.5, 0.5, 0.15), "sigma2": 4.0, "sigma3": 0.01, "sigma4": 1e-6, "sigma5": 1e-6,
}
"""Seed 002 Table 1; q₄ = 1e-5 and σ₄ = σ₅ = 1e-6 are [recon] (lost exponent signs)."""

N_RHO = 5


def _scalar(value, name: str, *, positive: bool = False) -> float:
    return scalar(value, f"controller.{name}", positive=positive)


def _per_dof(value, n: int, name: str, lo: float | None = None, hi: float | None = None,
             positive: bool = False) -> np.ndarray:
    """`gain` plus an open interval (lo, hi) and/or > 0, with 'controller.<name>: ...' messages."""
    g = gain(value, n, f"controller.{name}")
    if positive and np.any(g <= 0):
        raise ValueError(f"controller.{name}: must be > 0, got {g.tolist()}")
    if (lo is not None and np.any(g <= lo)) or (hi is not None and np.any(g >= hi)):
        raise ValueError(f"controller.{name}: must lie in ({lo:g}, {hi:g}), got {g.tolist()}")
    g.setflags(write=False)
    return g


class AdaptiveNTSMC:
    """Seed 002's adaptive-reaching-law NTSMC with adaptive bounds ρ̂₀…ρ̂₄ (eqs. 13–20; see the module docstring).

    Parameters
    ----------
    vehicle : VehicleModel
        The nominal vehicle.
    dt : float
        Control period (s); the ρ̂ᵢ are advanced once per period (forward Euler).
    beta, gamma, lambda_1 : float or list of float
        Surface (13): β > 0, 1 < γ < 2, λ₁ > 0 (Table 1: 2, 1.01, 15).
    k1, k2, alpha, mu, delta : float or list of float
        Reaching law (15): k₁ > 0, 0 < k₂ < 1, 0 < α < 1, 0 < μ < 1, δ > 0
        (Table 1: 8, 0.8, 0.45, 0.5, 0.9).
    q0, q1, q2, q3, q4 : float or list of float
        Adaptation gains of (18), ≥ 0 (Table 1: 0.1, 0.1, 0.01, 1e-4; q₄ = 1e-5 [recon]).
    sigma1 : float, list of float or None
        Weight of the power term, per DOF; None gives Table 1 [0.05, 0.05, 0.05, 0.5, 0.5, 0.15]
        on the active DOFs.
    sigma2, sigma3, sigma4, sigma5 : float or list of float
        Weights of the variable-rate term and of u₂, u₃, u₄ (Table 1: 4, 0.01; σ₄ = σ₅ = 1e-6 [recon]).
    switching : {"tanh", "sign"}
        Weighted tanh of eq. (20) (the paper's simulations) or sgn of eq. (17).
    reaching : {"adaptive", "exponential"}
        Eq. (15), or the exponential law ṡ = −k_exp φ₂(s) − q_exp s of the reconstructed
        "traditional method".
    k_exp, q_exp : float or list of float
        Gains of the exponential law, ≥ 0 (not in the seed; k₂ and k₁ reused [recon]).
    rho_init : float or list of float
        ρ̂ᵢ(0) ≥ 0: one value for all, or 5 values (ρ̂₀…ρ̂₄), each shared by the DOFs (not given: 0).
    leakage : float
        σ-modification rate ℓ ≥ 0 (departure, 0 = off = the paper); needs ℓ·dt < 1.
    dead_zone : float
        No adaptation of channel j while |sⱼ| ≤ dead_zone (departure, 0 = off = the paper).
    paper_u1 : bool
        True: u₁ as printed (ṡ* = ℓ(s) − λ₁z₁); False: the exact equivalent control (ṡ* = ℓ(s)).
    eps : float
        Regularisation ε of |z₂|^{γ−1} (see the module docstring).
    allocation_weights : list of float or None
        Thruster weights of the allocation (None: Moore–Penrose B⁺, the paper's).
    """

    context = ("vehicle", "dt")  # build context (auvftc.contracts)


    def __init__(
        self,
        vehicle: VehicleModel,
        dt: float,
        beta: Annotated[float | list[float], PerRun()] = 2.0,
        gamma: Annotated[float | list[float], PerRun()] = 1.01,
        lambda_1: Annotated[float | list[float], PerRun()] = 15.0,
        k1: Annotated[float | list[float], PerRun()] = 8.0,
        k2: Annotated[float | list[float], PerRun()] = 0.8,
        alpha: Annotated[float | list[float], PerRun()] = 0.45,
        mu: Annotated[float | list[float], PerRun()] = 0.5,
        delta: Annotated[float | list[float], PerRun()] = 0.9,
        q0: Annotated[float | list[float], PerRun()] = 0.1,
        q1: Annotated[float | list[float], PerRun()] = 0.1,
        q2: Annotated[float | list[float], PerRun()] = 0.01,
        q3: Annotated[float | list[float], PerRun()] = 1e-4,
        q4: Annotated[float | list[float], PerRun()] = 1e-5,
        sigma1: Annotated[float | list[float] | None, PerRun()] = None,
        sigma2: Annotated[float | list[float], PerRun()] = 4.0,
        sigma3: Annotated[float | list[float], PerRun()] = 0.01,
        sigma4: Annotated[float | list[float], PerRun()] = 1e-6,
        sigma5: Annotated[float | list[float], PerRun()] = 1e-6,
        switching: Literal["tanh", "sign"] = "tanh",
        reaching: Literal["adaptive", "exponential"] = "adaptive",
        k_exp: Annotated[float | list[float], PerRun()] = 0.8,
        q_exp: Annotated[float | list[float], PerRun()] = 8.0,
        rho_init: Annotated[float | list[float], PerRun(2)] = 0.0,
        leakage: Annotated[float, PerRun(2)] = 0.0,
        dead_zone: Annotated[float, PerRun()] = 0.0,
        paper_u1: bool = True,
        eps: Annotated[float, PerRun()] = SIG_EPS,
        allocation_weights: Annotated[list[float] | None, PerRun()] = None,
    ):
        self.vehicle = vehicle
        self.dt = _scalar(dt, "dt", positive=True)
        n = vehicle.n
        self.beta = _per_dof(beta, n, "beta", positive=True)
        self.gamma = _per_dof(gamma, n, "gamma", 1.0, 2.0)
        self.lambda_1 = _per_dof(lambda_1, n, "lambda_1", positive=True)
        k1 = _per_dof(k1, n, "k1", positive=True)
        k2 = _per_dof(k2, n, "k2", 0.0, 1.0)
        alpha = _per_dof(alpha, n, "alpha", 0.0, 1.0)
        mu = _per_dof(mu, n, "mu", 0.0, 1.0)
        delta = _per_dof(delta, n, "delta", positive=True)
        qs = [_per_dof(q, n, f"q{i}") for i, q in enumerate((q0, q1, q2, q3, q4))]
        self.q = np.stack(np.broadcast_arrays(*qs), axis=-2)  # (..., 5, n)
        if sigma1 is None:
            sigma1 = np.asarray(TABLE_1["sigma1"])[list(vehicle.dofs)]
        sig = [_per_dof(v, n, f"sigma{i + 1}") for i, v in enumerate((sigma1, sigma2, sigma3, sigma4, sigma5))]
        if switching == "tanh":
            self.phi = tuple(WeightedTanh(v) for v in sig)
        elif switching == "sign":
            self.phi = (Sign(),) * 5
        else:
            raise ValueError(f"controller.switching: must be 'tanh' or 'sign', got {switching!r}")
        self.switching = switching
        if reaching == "adaptive":
            self.reaching_law = AdaptivePowerVariableRate(k1, k2, alpha, mu, delta, self.phi[0], self.phi[1])
        elif reaching == "exponential":
            k_e = _per_dof(k_exp, n, "k_exp")
            q_e = _per_dof(q_exp, n, "q_exp")
            self.reaching_law = ConstantExponential(q_e, k_e, self.phi[1])
        else:
            raise ValueError(f"controller.reaching: must be 'adaptive' or 'exponential', got {reaching!r}")
        self.reaching = reaching
        r0 = np.asarray(rho_init, dtype=float)
        core = r0.shape[1:] if is_per_run(rho_init) else r0.shape  # per run: (B, 1, 1) or (B, 5)
        if core not in ((), (1, 1), (N_RHO,)):
            raise ValueError(f"controller.rho_init: expected one value or {N_RHO} (ρ̂₀…ρ̂₄), got shape {r0.shape}")
        if not np.all(np.isfinite(r0)) or np.any(r0 < 0):
            raise ValueError(f"controller.rho_init: must be finite and ≥ 0, got {r0.tolist()}")
        self.rho_init = r0[..., None] if core == (N_RHO,) else r0  # (..., 5, 1) against ρ̂ (..., 5, n)
        self.leakage = _scalar(leakage, "leakage")
        if np.any(self.leakage * self.dt >= 1.0):
            raise ValueError(f"controller.leakage: need leakage·dt < 1 (Euler stays ≥ ρ̂(0)), got {leakage!r}·{dt!r}")
        self.dead_zone = _scalar(dead_zone, "dead_zone")
        self.paper_u1 = bool(paper_u1)
        eps = _scalar(eps, "eps", positive=True)
        self.surface = NTSMSurface(self.beta, self.gamma, self.lambda_1, eps=eps)
        self.allocate = Allocator(vehicle.thrusters, vehicle.dofs, allocation_weights)
        self.rho_hat: np.ndarray | None = None
        self._rho0: np.ndarray | None = None
        self._diag: dict[str, np.ndarray] = {}

    def reset(self, t0, feedback, ref) -> None:
        e, _ = tracking_errors(self.vehicle, feedback, ref)
        shape = np.broadcast_shapes(e.shape[:-1] + (N_RHO, self.vehicle.n), self.q.shape)
        self._rho0 = np.broadcast_to(self.rho_init, shape)
        self.rho_hat = np.array(self._rho0, dtype=float)
        self._diag = {}

    def regressors(self, feedback, z2: np.ndarray, G: np.ndarray, e_dot: np.ndarray, eta_ddot_d: np.ndarray,
                   model=None) -> np.ndarray:
        """Y = (1, ‖η‖, ‖η̇‖², ‖Ĉη̇ + D̂η̇‖, ‖Ĉη̇ + D̂η̇ + ĝ + M̂(α̇₁ + η̈_d) − M̂ z₂/G‖), shape (..., 5).

        The bound regressors of eqs. (11)/(17)/(18), on the nominal inertial model at the feedback.
        """
        v = self.vehicle
        eta_s, ed = v.select(np.asarray(feedback.eta)), v.select(np.asarray(feedback.eta_dot))
        if model is None:
            model = v.inertial(feedback.eta, feedback.eta_dot)
        cd = np.einsum("...ij,...j->...i", model.C + model.D, ed)
        a4 = eta_ddot_d - self.lambda_1 * e_dot - z2 / G  # α̇₁ + η̈_d − sig^{2−γ}(z₂)/(γβ)
        f4 = cd + model.g + np.einsum("...ij,...j->...i", model.M, a4)
        Y = np.empty(np.broadcast_shapes(eta_s.shape, f4.shape)[:-1] + (N_RHO,))
        Y[..., 0] = 1.0
        Y[..., 1] = np.sqrt(np.einsum("...i,...i->...", eta_s, eta_s))
        Y[..., 2] = np.einsum("...i,...i->...", ed, ed)
        Y[..., 3] = np.sqrt(np.einsum("...i,...i->...", cd, cd))
        Y[..., 4] = np.sqrt(np.einsum("...i,...i->...", f4, f4))
        return Y

    def step(self, t, feedback, ref) -> np.ndarray:
        v = self.vehicle
        e, e_dot = tracking_errors(v, feedback, ref)
        terms = self.surface.terms(e, e_dot)
        s, G = terms.s, terms.gain
        z1, z2 = self.surface.z(e, e_dot)
        eta_ddot_d = v.select(ref.eta_ddot)
        # u₁: eq. (15)/(20) through the surface; the printed u₁ realises ṡ = ℓ(s) − λ₁z₁
        s_dot = self.reaching_law(s)
        if self.paper_u1:
            s_dot = s_dot - self.lambda_1 * z1
        a = equivalent_acceleration(terms, s_dot, eta_ddot_d)
        # u₂…u₄: adaptive bounds, eq. (17)/(20)
        model = v.inertial(feedback.eta, feedback.eta_dot)  # the nominal model at the feedback, once per step
        Y = self.regressors(feedback, z2, G, e_dot, eta_ddot_d, model)  # (..., 5)
        rho = self.rho_hat
        bound2 = rho[..., 0, :] + rho[..., 1, :] * Y[..., 1, None] + rho[..., 2, :] * Y[..., 2, None]
        phi3, phi4, phi5 = self.phi[2:]
        a = a - bound2 * phi3(s) - rho[..., 3, :] * Y[..., 3, None] * phi4(s) - rho[..., 4, :] * Y[..., 4, None] * phi5(s)
        tau = inverse_dynamics(v, feedback.eta, feedback.eta_dot, a, model=model)
        # eq. (18), forward Euler: ρ̂̇ᵢ = qᵢ βγ|z₂|^{γ−1} |s| Yᵢ (+ optional dead zone / leakage)
        w = G * np.abs(s)
        if np.any(self.dead_zone > 0.0):
            w = np.where(np.abs(s) > self.dead_zone, w, 0.0)
        rate = self.q * Y[..., :, None] * w[..., None, :]
        if np.any(self.leakage > 0.0):
            rate = rate - self.leakage * (rho - self._rho0)
        self.rho_hat = rho + self.dt * rate
        self._diag = {"s": s, "z1": z1, "z2": z2, "rho_hat": rho, "tau_desired": tau}
        return self.allocate(tau)

    @property
    def diagnostics(self) -> dict[str, np.ndarray]:
        return self._diag
