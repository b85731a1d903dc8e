"""Sliding surfaces s(e, ė), and the equivalent control that realises a commanded ṡ.

Errors follow `controllers.base.tracking_errors`: e = η − η_d and ė = η̇ − η̇_d on
the active DOFs (..., n), angle errors wrapped. In observer mode ė is built from the
observer's η̇̂, which is how "the estimation error" of seeds 000/001/003 enters.

Every surface gives, through ``terms(e, e_dot)``, what the equivalent control
needs (`SurfaceTerms`): the value s, the diagonal gain Λ = ∂s/∂ė and the drift
ṡ₀ (everything in ṡ that does not depend on the acceleration), so that along
any motion

    ṡ = ṡ₀ + Λ ∘ (η̈ − η̈_d)                                                (★)

(elementwise; every surface here is decoupled per DOF). `equivalent_acceleration`
inverts (★) for a commanded ṡ* (a reaching law plus compensation terms),

    η̈* = η̈_d + (ṡ* − ṡ₀) / Λ,

and `equivalent_control` maps η̈* to the body force with the one shared
`controllers.base.inverse_dynamics` on the nominal inertial-frame model (minus a
lumped-acceleration disturbance estimate Ĥ when one is given: η̈ = f̂ + Ĝu + H).

Integral surfaces hold their integral state ∫e; the controller advances it
once per control period with ``advance(e, dt)`` (forward Euler / rectangle rule)
and initialises it with ``reset(e0, e_dot0)``. Stateless surfaces accept both calls
and do nothing, so a controller can treat every surface alike.

=====================  ===============================================================  ===================
class                  s =                                                              source
=====================  ===============================================================  ===================
`LinearSurface`        ė + Λ e                                                          Slotine & Li 1991
`PIDSurface`           K_p e + K_i ∫e + K_d ė − K_p e(0) − K_d ė(0)                     seed 003 eq. 27
`IntegralSurface`      ė + 2Λ e + Λ² ∫e                                                 seeds 000 eq. 26, 001 eq. 24
`NTSMSurface`          z₁ + β sig^γ(z₂),  z₁ = e,  z₂ = ė + λ₁ e                        seed 002 eq. 13
`FixedTimeSurface`     ė + β₃ F(e) + β₄ sig^{r₂}(e) + 2β₄ e  (F piecewise, eq. 58)      seed 004 eq. 57
=====================  ===============================================================  ===================
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ...parameters import number
from ..base import inverse_dynamics
from .switching import param_array, SIG_EPS, sig

__all__ = [
    "SurfaceTerms",
    "Surface",
    "LinearSurface",
    "PIDSurface",
    "IntegralSurface",
    "NTSMSurface",
    "FixedTimeSurface",
    "equivalent_acceleration",
    "equivalent_control",
]


class SurfaceTerms(NamedTuple):
    """s, the gain Λ = ∂s/∂ė and the drift ṡ₀ of (★), each (..., n)."""

    s: np.ndarray
    gain: np.ndarray
    drift: np.ndarray


def _g(value, name: str, *, positive: bool = True) -> np.ndarray:
    return param_array(value, name, positive=positive)


class Surface:
    """Base of the sliding surfaces: ``terms``, ``value``, and no-op ``reset``/``advance``."""

    def reset(self, e: np.ndarray, e_dot: np.ndarray) -> None:
        """Initialise internal states from the first errors (stateless surfaces: nothing)."""

    def advance(self, e: np.ndarray, dt: float) -> None:
        """Advance internal states by one control period (stateless surfaces: nothing)."""

    def terms(self, e: np.ndarray, e_dot: np.ndarray) -> SurfaceTerms:  # pragma: no cover - interface
        raise NotImplementedError

    def value(self, e: np.ndarray, e_dot: np.ndarray) -> np.ndarray:
        """s(e, ė) (..., n)."""
        return self.terms(e, e_dot).s


class LinearSurface(Surface):
    """s = ė + Λ e (Slotine & Li 1991, eq. 7.3 for a second-order system); ṡ₀ = Λ ė, gain 1.

    Parameters
    ----------
    lam : float or array_like (..., n)
        Λ > 0 per DOF (the error decays as e^{−Λt} on s = 0).
    """

    def __init__(self, lam):
        self.lam = _g(lam, "surface.lam")

    def terms(self, e, e_dot) -> SurfaceTerms:
        e_dot = np.asarray(e_dot)
        s = e_dot + self.lam * e
        return SurfaceTerms(s, np.ones(s.shape), self.lam * e_dot + np.zeros(s.shape))


class PIDSurface(Surface):
    """PID-type integral sliding surface of seed 003 eq. (27):

        s = K_p e + K_i ∫₀ᵗ e dτ + K_d ê − K_p e(0) − K_d ê(0),     ê = η̇̂ − η̇_d   (eq. 28, typo fixed G9)

    with ṡ = K_p ê + K_i e + K_d ê̇ (eq. 29: the paper uses K_p ê in place of K_p ė),
    so gain K_d and drift K_p ė + K_i e, ė being whatever velocity error the
    controller has (ê in observer mode). On s ≡ 0 each channel obeys
    K_d ë + K_p ė + K_i e = 0.

    The integral uses a rectangle rule at the control rate [recon]:
    ``advance(e, dt)`` adds dt·e after the step, and ``reset(e0, ė0)`` freezes e(0),
    ê(0) so that s(0) = 0 (with ``zero_initial=True``, the paper's form).

    Parameters
    ----------
    K_p, K_i : float or array_like (..., n)
        Proportional and integral gains ≥ 0.
    K_d : float or array_like (..., n)
        Derivative gain > 0 (it is Λ = ∂s/∂ė and is divided by).
    zero_initial : bool
        Subtract K_p e(0) + K_d ė(0) (seed 003); False gives s = K_p e + K_i ∫e + K_d ė.

    Attributes
    ----------
    integral : ndarray (..., n)
        ∫e so far (set by ``reset``, advanced by ``advance``).
    e0, e_dot0 : ndarray (..., n)
        The frozen e(0), ė(0) (0 when ``zero_initial`` is False).
    """

    def __init__(self, K_p, K_i, K_d, zero_initial: bool = True):
        self.K_p = _g(K_p, "surface.K_p", positive=False)
        self.K_i = _g(K_i, "surface.K_i", positive=False)
        self.K_d = _g(K_d, "surface.K_d")
        self.zero_initial = bool(zero_initial)
        self.integral = None
        self.e0 = self.e_dot0 = 0.0

    def reset(self, e, e_dot) -> None:
        e = np.asarray(e, dtype=float)
        self.integral = np.zeros(e.shape)
        if self.zero_initial:
            self.e0, self.e_dot0 = e.copy(), np.array(e_dot, dtype=float)

    def advance(self, e, dt: float) -> None:
        self.integral = self.integral + dt * np.asarray(e)

    def terms(self, e, e_dot) -> SurfaceTerms:
        if self.integral is None:
            raise RuntimeError("PIDSurface: call reset(e0, e_dot0) before terms()")
        e, e_dot = np.asarray(e), np.asarray(e_dot)
        # K_p(e − e(0)) + K_d(ė − ė(0)): exactly 0 at the first step (no round-off left for sign(s))
        s = self.K_p * (e - self.e0) + self.K_i * self.integral + self.K_d * (e_dot - self.e_dot0)
        return SurfaceTerms(s, np.broadcast_to(self.K_d, s.shape), self.K_p * e_dot + self.K_i * e)


class IntegralSurface(PIDSurface):
    """Integral sliding surface with the estimation error, seeds 000 eq. (26) and 001 eq. (24):

        s = ê̇ + 2Λ e + Λ² ∫₀ᵗ e dτ,      ê̇ = η̇̂ − η̇_d

    The velocity error is built from the observer's
    estimate η̇̂ (eq. 27), which puts the estimation error Ξ into s. ṡ₀ = 2Λ ė + Λ² e,
    gain 1; on s ≡ 0, ë + 2Λė + Λ²e = 0 (a double pole at −Λ).

    **Sign convention (departure).** The papers use e = η_R − η; here e = η − η_d
    (`tracking_errors`), so this s is the negative of theirs: the same surface,
    with ṡ = −k s (their η̈_cmd = η̈_R + Λ²e + 2Λê̇ + k s, eq. 28) unchanged.
    The integral is advanced by forward Euler in ``advance``; seed 000's recipe (§10)
    adds dt·e before forming s — call ``advance`` before ``terms`` for that order.
    The papers do not subtract initial values (``zero_initial`` is False).

    Parameters
    ----------
    lam : float or array_like (..., n)
        Λ > 0 (seed 000: Λ = 5).
    """

    def __init__(self, lam):
        self.lam = _g(lam, "surface.lam")
        super().__init__(2.0 * self.lam, self.lam**2, 1.0, zero_initial=False)


class NTSMSurface(Surface):
    """Nonsingular terminal sliding surface on a backstepping error, seed 002 eq. (13):

        s = z₁ + β sig^γ(z₂),   z₁ = e,   z₂ = ė − α₁ = ė + λ₁ e   (α₁ = −λ₁ z₁),

    β > 0, λ₁ > 0, 1 < γ < 2 (Table 1: β = 2, γ = 1.01, λ₁ = 15). Eq. (14):
    ṡ = ż₁ + βγ|z₂|^{γ−1} ż₂ with ż₁ = ė, ż₂ = ë + λ₁ ė, hence

        gain = βγ |z₂|^{γ−1},    drift = ė + gain · λ₁ ė.

    **Singularity (regularisation).** The gain vanishes at z₂ = 0, so the equivalent
    control divides by it (seed 002's |z₂|^{1−γ}/(γβ)). The gain is
    computed as βγ max(|z₂|, ε)^{γ−1} (ε = ``eps``, default 1e-9): exact for
    |z₂| ≥ ε, and 1/gain ≤ ε^{1−γ}/(βγ) inside (≈ 1.23/(βγ) for γ = 1.01). Inside
    |z₂| < ε, (★) then holds with this regularised gain.

    **Seed 002's printed u₁** omits one term of the exact equivalent control: it
    realises ṡ = law(s) − λ₁ z₁. To build
    that law from these parts, command ṡ* = law(s) − λ₁ z₁.

    Parameters
    ----------
    beta, lambda_1 : float or array_like (..., n)
        β > 0 and λ₁ > 0.
    gamma : float or array_like (..., n)
        1 < γ < 2.
    eps : float
        Regularisation ε > 0 of |z₂|^{γ−1} (see above).
    """

    def __init__(self, beta, gamma, lambda_1, eps: float = SIG_EPS):
        self.beta = _g(beta, "surface.beta")
        self.gamma = _g(gamma, "surface.gamma")
        self.lambda_1 = _g(lambda_1, "surface.lambda_1")
        if np.any(self.gamma <= 1.0) or np.any(self.gamma >= 2.0):
            raise ValueError(f"surface.gamma: must lie in (1, 2), got {self.gamma.tolist()}")
        if not (np.isfinite(eps) and eps > 0):
            raise ValueError(f"surface.eps: must be > 0, got {eps!r}")
        self.eps = float(eps)

    def z(self, e, e_dot) -> tuple[np.ndarray, np.ndarray]:
        """The backstepping errors (z₁, z₂) = (e, ė + λ₁ e)."""
        e = np.asarray(e)
        return e, np.asarray(e_dot) + self.lambda_1 * e

    def terms(self, e, e_dot) -> SurfaceTerms:
        e_dot = np.asarray(e_dot)
        z1, z2 = self.z(e, e_dot)
        s = z1 + self.beta * sig(z2, self.gamma)
        gain = self.beta * self.gamma * np.maximum(np.abs(z2), self.eps) ** (self.gamma - 1.0)
        return SurfaceTerms(s, gain, e_dot + gain * self.lambda_1 * e_dot)


class FixedTimeSurface(Surface):
    """Fixed-time nonsingular fast terminal surface (NCFTSM) of seed 004 eq. (57):

        s = e₄ + β₃ F(e₃) + β₄ sig^{r₂}(e₃) + 2β₄ e₃,      e₃ = e,  e₄ = ė

    with the piecewise, nonsingular F of eq. (58):

        F(e) = sig^{r₁}(e)                   for |e| ≥ ε₁
        F(e) = l₁ e + l₂ sig^{r₀}(e)         for |e| < ε₁,
        l₁ = (2 − r₁) ε₁^{r₁−1},  l₂ = (r₁ − 1) ε₁^{r₁−r₀},

    0 < r₁ < 1, 1 < r₂ < r₀ ≤ 2, 0 < ε₁ < 1; r₀ = 2 [recon: the only
    value for which F is C¹ at ±ε₁]. ṡ = ë + (β₃ F'(e) + r₂β₄|e|^{r₂−1} + 2β₄) ė, so
    gain 1 and that drift; F'(e) = r₁|e|^{r₁−1} outside, l₁ + r₀ l₂ |e|^{r₀−1} inside
    (finite everywhere: F'(0) = l₁).

    **Departure.** Eq. (58) also takes the sig^{r₁} branch when s̄ = 0 exactly; in
    floating point that happens only at rest on the reference (e = ė = 0), where
    that branch's F' = r₁·0^{r₁−1} would make ṡ₀ = ∞·0. The branch is chosen on
    |e| alone.

    ``kappa_switched=True`` is Remark 4's variant (69): r₂ replaced by
    κ = r₂ for |e| > 1 and 1 otherwise (discontinuous ∂s/∂e at |e| = 1, which the
    paper says causes chattering).

    Parameters
    ----------
    beta_3, beta_4 : float or array_like (..., n)
        β₃, β₄ > 0.
    r_1, r_2, epsilon_1, r_0 : float
        Exponents and the switching band (see above).
    kappa_switched : bool
        Use the κ-switched variant (69).
    """

    def __init__(self, beta_3, beta_4, r_1: float, r_2: float, epsilon_1: float, r_0: float = 2.0,
                 kappa_switched: bool = False):
        self.beta_3 = _g(beta_3, "surface.beta_3")
        self.beta_4 = _g(beta_4, "surface.beta_4")
        # numbers, or per-run values (B, 1) (auvftc.parameters)
        r_1, r_2, epsilon_1, r_0 = (number(f"surface.{k}", v) for k, v in
                                    (("r_1", r_1), ("r_2", r_2), ("epsilon_1", epsilon_1), ("r_0", r_0)))
        if not np.all((0.0 < np.asarray(r_1)) & (np.asarray(r_1) < 1.0)):
            raise ValueError(f"surface.r_1: must lie in (0, 1), got {r_1!r}")
        if not np.all((1.0 < np.asarray(r_2)) & (np.asarray(r_2) < r_0) & (np.asarray(r_0) <= 2.0)):
            raise ValueError(f"surface.r_2, surface.r_0: need 1 < r_2 < r_0 ≤ 2, got r_2={r_2!r}, r_0={r_0!r}")
        if not np.all((0.0 < np.asarray(epsilon_1)) & (np.asarray(epsilon_1) < 1.0)):
            raise ValueError(f"surface.epsilon_1: must lie in (0, 1), got {epsilon_1!r}")
        self.r_1, self.r_2, self.epsilon_1, self.r_0 = r_1, r_2, epsilon_1, r_0
        self.l_1 = (2.0 - r_1) * epsilon_1 ** (r_1 - 1.0)
        self.l_2 = (r_1 - 1.0) * epsilon_1 ** (r_1 - r_0)
        self.kappa_switched = bool(kappa_switched)

    def F(self, e) -> np.ndarray:
        """F(e) of eq. (58), elementwise."""
        e = np.asarray(e, dtype=float)
        inside = np.abs(e) < self.epsilon_1
        return np.where(inside, self.l_1 * e + self.l_2 * sig(e, self.r_0), sig(e, self.r_1))

    def F_prime(self, e) -> np.ndarray:
        """dF/de, elementwise (finite everywhere; F'(0) = l₁)."""
        ae = np.abs(np.asarray(e, dtype=float))
        inside = ae < self.epsilon_1
        outside = self.r_1 * np.maximum(ae, self.epsilon_1) ** (self.r_1 - 1.0)
        return np.where(inside, self.l_1 + self.r_0 * self.l_2 * ae ** (self.r_0 - 1.0), outside)

    def terms(self, e, e_dot) -> SurfaceTerms:
        e, e_dot = np.asarray(e, dtype=float), np.asarray(e_dot)
        ae = np.abs(e)
        if self.kappa_switched:
            far = ae > 1.0
            power = np.where(far, sig(e, self.r_2), e)
            dpower = np.where(far, self.r_2 * ae ** (self.r_2 - 1.0), 1.0)
        else:
            power = sig(e, self.r_2)
            dpower = self.r_2 * ae ** (self.r_2 - 1.0)
        s = e_dot + self.beta_3 * self.F(e) + self.beta_4 * power + 2.0 * self.beta_4 * e
        slope = self.beta_3 * self.F_prime(e) + self.beta_4 * dpower + 2.0 * self.beta_4
        return SurfaceTerms(s, np.ones(s.shape), slope * e_dot)

    def convergence_time_bound(self, n: int, log_factor: float = 3.0) -> np.ndarray:
        """Theorem 2's fixed-time bound T₁ on s = 0, for n channels:

            T₁ ≤ 2 n^{(r₂−1)/2} / (λ_min(β₄)(r₂−1)) + ln(c λ_min(β₄)/λ_min(β₃) + 1) / ((1−r₁) λ_min(β₄))

        with c = 3 as the theorem states (the proof's (68≈) has c = 2; the larger
        c is the conservative reading). λ_min over the last axis (batch dims kept).
        Table 1 gives 722.2 s (c = 3) or 720.0 s (c = 2) for n = 6.
        """
        b3 = np.min(np.broadcast_to(self.beta_3, np.broadcast_shapes(self.beta_3.shape, (n,))), axis=-1)
        b4 = np.min(np.broadcast_to(self.beta_4, np.broadcast_shapes(self.beta_4.shape, (n,))), axis=-1)
        r1, r2 = self.r_1, self.r_2
        return 2.0 * n ** ((r2 - 1.0) / 2.0) / (b4 * (r2 - 1.0)) + np.log(log_factor * b4 / b3 + 1.0) / ((1.0 - r1) * b4)


# ----------------------------------------------------------------------------- equivalent control


def equivalent_acceleration(terms: SurfaceTerms, s_dot: np.ndarray, eta_ddot_d: np.ndarray,
                            disturbance: np.ndarray | None = None) -> np.ndarray:
    """The nominal acceleration command that makes ṡ = ``s_dot`` by (★), (..., n):

        η̈* = η̈_d + (ṡ* − ṡ₀)/Λ   (− Ĥ, a lumped-acceleration disturbance estimate)

    ``eta_ddot_d`` is η̈_d on the active DOFs. With Ĥ, the nominal model is asked for
    η̈* − Ĥ so that the plant, η̈ = f̂ + Ĝu + H, gets η̈* when Ĥ = H.
    """
    a = eta_ddot_d + (s_dot - terms.drift) / terms.gain
    if disturbance is not None:
        a = a - disturbance
    return a


def equivalent_control(vehicle, feedback, ref, terms: SurfaceTerms, s_dot: np.ndarray,
                       disturbance: np.ndarray | None = None, extra: np.ndarray | None = None) -> np.ndarray:
    """Body force on the active DOFs (..., n) that realises ṡ = ``s_dot`` on the nominal model.

    `equivalent_acceleration` with η̈_d from ``ref``, then
    `controllers.base.inverse_dynamics` at the feedback (η, η̇):
    τ = J_sᵀ(M̂_η η̈* + Ĉ_η η̇ + D̂_η η̇ + ĝ_η + extra). ``extra`` is an inertial-frame
    force added to τ_η (a robust term a paper writes in force units).
    """
    a = equivalent_acceleration(terms, s_dot, vehicle.select(ref.eta_ddot), disturbance)
    return inverse_dynamics(vehicle, feedback.eta, feedback.eta_dot, a, extra)
