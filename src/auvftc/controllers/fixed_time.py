"""Fixed-time fault-tolerant adaptive robust SMC with an auxiliary anti-saturation system — seed 004.

Seed 004: G. Chen, Y. Liu, Z. Zhang, Y. Xu, "Adaptive Disturbance-Observer-Based
Continuous Sliding Mode Control for Small Autonomous Underwater Vehicles in the
Trans-Atlantic Geotraverse Hydrothermal Field with Trajectory Modeling Based on the
Path", J. Mar. Sci. Eng. 10(6):721, 2022 — method note
``docs/methods/fixed-time-fteso.md`` (eqs. 55–76), Table 1 (§5.1), §7.
Tags [seed] / [recon] are the note's.

The FTFTARSMC law as a composition of the sliding-mode parts (`controllers.sliding`):

* errors (55)–(56): e₃ = η − η_d, e₄ = η̇ − η̇_d (`tracking_errors`, yaw wrapped);
* surface — `FixedTimeSurface`, the NCFTSM of eq. (57) with the piecewise F(e₃) of
  (58) (r₀ = 2 [recon, G14]; branch chosen on |e₃| [recon]); ``surface="kappa-switched"``
  is Remark 4's (69) (G19). Its gain is 1 and its drift is
  ṡ₀ = (β₃F'(e₃) + r₂β₄|e₃|^{r₂−1} + 2β₄) e₄, the Ḟ and power terms of τ₁;
* reaching law — `BiPowerFixedTime`, the −k₃ sig^λ₁(s) − k₄ sig^λ₂(s) of τ₁ (eq. 73;
  s^λ read as sig^λ(s));
* ADS compensation +k₅ξ in τ₁, with the auxiliary dynamic system (70)–(71) (`ads_h`,
  `ads_c`, `ads_rate`), ξ(0) = 0 [recon, G13];
* observer compensation τ₂ = ẑ₂ (74): ``feedback.disturbance``, the FTESO's estimate
  (`observers.fteso.AdaptiveFiniteTimeESO`, ``disturbance_kind = "lumped_acceleration"``);
* adaptive robust term τ₃ (75) with â̇ = k_A‖s‖ (76) (`tau3_acceleration`);
* equivalent control (72): τ_n = M̂J⁻¹(τ₁ − τ₂) + τ₃ through the shared nominal inverse
  dynamics. Since M̂J⁻¹ = (JM̂⁻¹)⁻¹ is the linear part of `inverse_dynamics`, and
  τ₃ = M̂J⁻¹ a₃ with the acceleration a₃ of `tau3_acceleration`, (72) is exactly
  `equivalent_control` for the commanded

      ṡ* = −k₃ sig^λ₁(s) − k₄ sig^λ₂(s) + k₅ξ + a₃,     Ĥ = ẑ₂,

  i.e. τ_n = J_sᵀ(M̂_η η̈* + Ĉ_η η̇ + D̂_η η̇ + ĝ_η) with η̈* = η̈_d + ṡ* − ṡ₀ − ẑ₂
  (F(x₁, x₂) of eq. 20 is the nominal drift of η̈). Then allocation
  (B = I for the 004 vehicle: u = τ_n).

Closed loop on the nominal model, ‖s‖ > ε₂:

    ṡ = −k₃ sig^λ₁(s) − k₄ sig^λ₂(s) + k₅ξ + (D − ẑ₂) + JM̂⁻¹Δτ + â[(k_A − 1) + 1/‖s‖] s/‖s‖.

Reconstructions and departures (each labelled as in the note):

* **Δτ̂ (G10, [recon])**: the paper's Δτ = τ_υ − τ_c needs the faulted command; the ADS
  uses the controller-side saturation excess Δτ̂ = B_s(sat(u) − u) (= sat(τ_n) − τ_n for
  the generalized-force actuator B = I), via ``vehicle.thrusters.saturate``. It is
  exactly 0 whenever no command saturates, so ξ stays exactly 0 then.
* **signs** of (70), (71), (73), (75) restored as in  [recon]; ĥ = 0.5 + 0.5 sin L
  (G15, the only continuous choice).
* **ε₂ = 1/(1 − k_A)** by default (G16, [recon]): the only value for which τ₃ is continuous
  at ‖s‖ = ε₂ and never points outward (s·a₃ ≤ 0); needs k_A < 1 (Table 1: 0.1), else
  ``epsilon_2`` must be given.
* â(0) = 1 (G13 [recon]); ξ, â advanced by forward Euler once per control period,
  evaluated at this step's s and Δτ̂.
* **ADS step safeguard (departure: limit the per-step radial decrement to ‖ξ‖)**: the h-term of one Euler step is dt·h = γξ with γ = dt c ĥ/‖ξ‖²; with
  ``ads_radial_clamp`` (default) γ is capped at 1 so that a stiff h never carries ξ
  through the origin. It changes nothing while dt·c·ĥ ≤ ‖ξ‖².
* **Norms** ‖s‖, ‖ξ‖, ‖Δτ‖: Euclidean over the active DOFs (mixed units, as the paper).
* ‖s‖ = 0 or ‖ξ‖ = 0 never divides: a₃ = 0 on ‖s‖ ≤ ε₂ (ε₂ > 0) and h = 0 on ‖ξ‖ < μ₁ (μ₁ > 0),
  the divisions are guarded with np.where.

Comparison controllers: **CWA** = ``ads=False`` (no ADS state, no k₅ξ term);
**CWO** = ``use_observer=False`` (τ₂ = 0, ``feedback.disturbance`` ignored; pair it with
``feedback: true-state``). With ``use_observer=True`` and a feedback without a disturbance
estimate, τ₂ = 0 as well.

Table 1 violates Theorem 3's conditions (G17); `theorem3_conditions` computes the margins,
and the fixed-time bounds are `FixedTimeSurface.convergence_time_bound` (T₁ of Theorem 2)
and `BiPowerFixedTime.fixed_time_bound` (the reaching law alone).

Nominal model: the current-free inertial model M̂_η η̈ + Ĉ_η η̇ + D̂_η η̇ + ĝ_η = J⁻ᵀτ that
its paper writes (its drift F); the current and faults are in the lumped disturbance the
FTESO estimates. Only the true plant uses Fossen's relative-motion model
(`auvftc.vehicle.model`).
"""

from __future__ import annotations

from typing import Annotated, Literal

import numpy as np

from ..parameters import PerRun, column
from ..actuators import Allocator
from ..vehicle.model import VehicleModel
from .base import body_force_from_inertial, gain, scalar, tracking_errors
from .sliding import BiPowerFixedTime, FixedTimeSurface, equivalent_control, sig

__all__ = [
    "FixedTimeFTSMC",
    "TABLE_1",
    "ads_c",
    "ads_h",
    "ads_rate",
    "tau3_acceleration",
    "theorem3_conditions",
]

TABLE_1 = {
    "beta_3": (12.0, 1.5, 52.5, 75.0, 36.0, 0.75),
    "beta_4": (0.01, 150.0, 0.01, 62.0, 58.0, 0.1),
    "k_1": (0.02, 0.0002, 0.02, 0.16, 0.18, 0.2),
    "k_2": (0.0462, 0.0572, 0.0594, 0.0396, 0.0572, 0.0616),
    "k_3": (2e-5, 2e-7, 2e-5, 1.6e-4, 1.8e-4, 2e-4),
    "k_4": (0.3, 2e-5, 0.1, 0.01, 0.01, 0.01),
    "k_5": (0.02, 0.023, 0.0201, 0.0231, 0.019, 0.001),
}
"""Seed 004 Table 1 per-DOF gains (x, y, z, φ, θ, ψ), scalar × diag expanded."""


def _norm(x: np.ndarray) -> np.ndarray:
    return np.sqrt(np.sum(x * x, axis=-1))


def _scalar(value, name: str, *, positive: bool = True) -> float:
    return scalar(value, name, positive=positive)


# ----------------------------------------------------------------------------- the 004 terms


def ads_c(sJM: np.ndarray, delta_tau: np.ndarray, varpi, lambda_2) -> np.ndarray:
    """c(s, Δτ) of eq. (71): Σᵢ |(sᵀJM̂⁻¹)ᵢ Δτᵢ| + ϖ‖Δτ‖^{λ₂+1}, shape (...).

    ``sJM`` is the row vector sᵀJM̂⁻¹ (..., n), ``delta_tau`` Δτ (..., n).
    """
    return np.sum(np.abs(sJM * delta_tau), axis=-1) + varpi * _norm(delta_tau) ** (lambda_2 + 1.0)


def ads_h(xi: np.ndarray, c, mu_1: float, mu_2: float) -> np.ndarray:
    """h(ξ) of eq. (71), shape (..., n):

        h = 0                   for ‖ξ‖ < μ₁
        h = c ĥ(ξ) ξ/‖ξ‖²        for μ₁ ≤ ‖ξ‖ ≤ μ₂,   ĥ = ½ + ½ sin L,  L = (π/2)(2‖ξ‖ − μ₁ − μ₂)/(μ₂ − μ₁)
        h = c ξ/‖ξ‖²             for ‖ξ‖ > μ₂

    Continuous in ξ (ĥ(μ₁) = 0, ĥ(μ₂) = 1) and ξᵀh = c ĥ (or c). ``c`` is (...).
    """
    xi = np.asarray(xi, dtype=float)
    r = _norm(xi)
    return (np.asarray(c) * _h_weight(r, mu_1, mu_2) / np.where(r > 0, r * r, 1.0))[..., None] * xi


def _h_weight(r: np.ndarray, mu_1: float, mu_2: float) -> np.ndarray:
    """ĥ on μ₁ ≤ r ≤ μ₂, 0 below, 1 above."""
    L = 0.5 * np.pi * (2.0 * r - mu_1 - mu_2) / (mu_2 - mu_1)
    return np.where(r < mu_1, 0.0, np.where(r > mu_2, 1.0, 0.5 + 0.5 * np.sin(L)))


def ads_rate(xi: np.ndarray, delta_tau: np.ndarray, c, k_1, k_2, lambda_1: float, lambda_2: float,
             mu_1: float, mu_2: float) -> np.ndarray:
    """ξ̇ of eq. (70): −k₁ sig^λ₁(ξ) − k₂ sig^λ₂(ξ) − h(ξ) + Δτ, shape (..., n)."""
    return -k_1 * sig(xi, lambda_1) - k_2 * sig(xi, lambda_2) - ads_h(xi, c, mu_1, mu_2) + delta_tau


def tau3_acceleration(s: np.ndarray, a_hat, k_A: float, epsilon_2: float) -> np.ndarray:
    """a₃ = JM̂⁻¹τ₃ of eq. (75) (signs restored), shape (..., n):

        a₃ = 0                                          for ‖s‖ ≤ ε₂
        a₃ = â[(k_A − 1) s/‖s‖ + s/‖s‖²]                 for ‖s‖ > ε₂

    so that τ₃ = M̂J⁻¹a₃. With ε₂ = 1/(1 − k_A) (k_A < 1) it is continuous at ‖s‖ = ε₂ and
    sᵀa₃ = â‖s‖[(k_A − 1) + 1/‖s‖] ≤ 0 everywhere. ``a_hat`` is (...).
    """
    s = np.asarray(s, dtype=float)
    r = _norm(s)
    on = r > epsilon_2
    safe = np.where(on, r, 1.0)
    coef = np.where(on, np.asarray(a_hat) * ((k_A - 1.0) / safe + 1.0 / (safe * safe)), 0.0)
    return coef[..., None] * s


def theorem3_conditions(k_2, k_3, k_4, k_5, lambda_1: float, lambda_2: float, k_A: float, varpi: float,
                        n: int = 6) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Theorem 3's gain conditions and the text's side conditions: {name: (left, right)}.

    Each holds iff left > right (λ over the last axis, batch dims kept):

    * ``k4``:  λ_min(k₄) > λ_max(k₅)^{λ₂+1}/(λ₂+1)
    * ``k2``:  λ_min(k₂) > 1/(λ₂+1)
    * ``k3``:  λ_min(k₃) > n^{(λ₁−1)/2}(λ_max(k₅)^{λ₁+1} + 1)/(λ₁+1)     (n = 6 in the paper)
    * ``k_A``: k_A > 1 (text after eq. 76)
    * ``varpi``: ϖ > 1/(λ₂+1) (text after eq. 71)

    Table 1 violates all five (2e-5 vs 9.13e-4, 0.0396 vs 0.5833, 2e-7 vs 0.5963, 0.1 vs 1,
    0.5 vs 0.5833).
    """
    def lam(x, f):
        return f(np.asarray(x, dtype=float), axis=-1)

    k5max = lam(k_5, np.max)
    return {
        "k4": (lam(k_4, np.min), k5max ** (lambda_2 + 1.0) / (lambda_2 + 1.0)),
        "k2": (lam(k_2, np.min), np.asarray(1.0 / (lambda_2 + 1.0))),
        "k3": (lam(k_3, np.min), n ** ((lambda_1 - 1.0) / 2.0) * (k5max ** (lambda_1 + 1.0) + 1.0) / (lambda_1 + 1.0)),
        "k_A": (np.asarray(k_A, dtype=float), np.asarray(1.0)),
        "varpi": (np.asarray(varpi, dtype=float), np.asarray(1.0 / (lambda_2 + 1.0))),
    }


# ----------------------------------------------------------------------------- the controller


class FixedTimeFTSMC:
    """Seed 004's FTFTARSMC (eqs. 57–76) and its ablations CWA/CWO; see the module docstring.

    Parameters
    ----------
    vehicle : VehicleModel
        The nominal vehicle.
    dt : float
        Control period (s); ξ and â are advanced once per period (forward Euler).
    beta_3, beta_4 : float, list of float, or None
        Surface gains β₃, β₄ > 0 (eq. 57); None gives Table 1 on the active DOFs.
    r_1, r_2, epsilon_1 : float
        Surface exponents and switching band, Table 1: 0.42, 1.4, 0.01.
    r_0 : float
        Exponent of F's inner branch, 2 (not in Table 1, [recon] G14: the only C¹ choice).
    surface : {"ncftsm", "kappa-switched"}
        Eq. (57) (default) or Remark 4's κ-switched (69) (G19).
    k_1, k_2 : float, list of float, or None
        ADS gains (eq. 70) > 0; None gives Table 1.
    lambda_1, lambda_2 : float
        Exponents λ₁ > 1, 0 < λ₂ < 1 of the ADS and the reaching law, Table 1: 7/5, 5/7.
    varpi, mu_1, mu_2 : float
        ϖ > 0 and 0 < μ₁ < μ₂ of h(ξ) (eq. 71), Table 1: 0.5, 0.001, 4.
    k_3, k_4, k_5 : float, list of float, or None
        Reaching gains k₃, k₄ > 0 and ADS gain k₅ ≥ 0 (eq. 73); None gives Table 1.
    k_A : float
        Adaptation rate of â (eq. 76), Table 1: 0.1.
    a_hat_0 : float
        â(0) > 0, 1 [recon, G13].
    epsilon_2 : float or None
        Dead zone of τ₃ (eq. 75); None gives 1/(1 − k_A) [recon, G16] (needs k_A < 1).
    ads : bool
        Run the ADS (False: the CWA ablation, ξ ≡ 0 and no k₅ξ).
    use_observer : bool
        Compensate τ₂ = ``feedback.disturbance`` (False: the CWO ablation).
    ads_radial_clamp : bool
        Cap the h-part of one ADS Euler step at ‖ξ‖ (departure; see the module docstring).
    allocation_weights : list of float or None
        Thruster weights of the allocation (None: Moore–Penrose, = I for B = I).
    """

    context = ("vehicle", "dt")  # build context (auvftc.contracts)


    def __init__(
        self,
        vehicle: VehicleModel,
        dt: float,
        beta_3: Annotated[float | list[float] | None, PerRun()] = None,
        beta_4: Annotated[float | list[float] | None, PerRun()] = None,
        r_1: Annotated[float, PerRun()] = 0.42,
        r_2: Annotated[float, PerRun()] = 1.4,
        epsilon_1: Annotated[float, PerRun()] = 0.01,
        r_0: Annotated[float, PerRun()] = 2.0,
        surface: Literal["ncftsm", "kappa-switched"] = "ncftsm",
        k_1: Annotated[float | list[float] | None, PerRun()] = None,
        k_2: Annotated[float | list[float] | None, PerRun()] = None,
        lambda_1: Annotated[float, PerRun(0)] = 7.0 / 5.0,
        lambda_2: Annotated[float, PerRun(0)] = 5.0 / 7.0,
        varpi: Annotated[float, PerRun(0)] = 0.5,
        mu_1: Annotated[float, PerRun(0)] = 0.001,
        mu_2: Annotated[float, PerRun(0)] = 4.0,
        k_3: Annotated[float | list[float] | None, PerRun()] = None,
        k_4: Annotated[float | list[float] | None, PerRun()] = None,
        k_5: Annotated[float | list[float] | None, PerRun()] = None,
        k_A: Annotated[float, PerRun(0)] = 0.1,
        a_hat_0: Annotated[float, PerRun(0)] = 1.0,
        epsilon_2: Annotated[float | None, PerRun(0)] = None,
        ads: bool = True,
        use_observer: bool = True,
        ads_radial_clamp: bool = True,
        allocation_weights: Annotated[list[float] | None, PerRun()] = None,
    ):
        self.vehicle = vehicle
        self.dt = _scalar(dt, "controller.dt")
        n = vehicle.n
        dofs = list(vehicle.dofs)

        def table(value, name, positive=True):
            g = gain(np.asarray(TABLE_1[name])[dofs] if value is None else value, n, f"controller.{name}")
            if positive and np.any(g <= 0):
                raise ValueError(f"controller.{name}: must be > 0, got {g.tolist()}")
            return g

        self.beta_3 = table(beta_3, "beta_3")
        self.beta_4 = table(beta_4, "beta_4")
        self.k_1 = table(k_1, "k_1")
        self.k_2 = table(k_2, "k_2")
        self.k_3 = table(k_3, "k_3")
        self.k_4 = table(k_4, "k_4")
        self.k_5 = table(k_5, "k_5", positive=False)
        if surface not in ("ncftsm", "kappa-switched"):
            raise ValueError(f"controller.surface: must be 'ncftsm' or 'kappa-switched', got {surface!r}")
        try:
            self.surface = FixedTimeSurface(self.beta_3, self.beta_4, r_1, r_2, epsilon_1, r_0,
                                            kappa_switched=surface == "kappa-switched")
        except ValueError as exc:  # "surface.r_1: ..." -> "controller.r_1: ..."
            raise ValueError(f"controller.{str(exc).removeprefix('surface.')}") from None
        self.lambda_1 = _scalar(lambda_1, "controller.lambda_1")
        self.lambda_2 = _scalar(lambda_2, "controller.lambda_2")
        if np.any(np.asarray(self.lambda_1) <= 1.0):
            raise ValueError(f"controller.lambda_1: must be > 1, got {lambda_1!r}")
        if not np.all(np.asarray(self.lambda_2) < 1.0):
            raise ValueError(f"controller.lambda_2: must lie in (0, 1), got {lambda_2!r}")
        # λ₁, λ₂ are one number per run (B,) against the norms; as columns against ξ, s (..., n)
        self.reaching = BiPowerFixedTime(self.k_3, self.k_4, column(self.lambda_1), column(self.lambda_2))
        self._ads_exponents = tuple(np.asarray(lam, dtype=float).reshape(np.shape(lam) + (1,))
                                    for lam in (self.lambda_1, self.lambda_2))  # (1,) or (B, 1), against ξ (..., n)
        self.varpi = _scalar(varpi, "controller.varpi")
        self.mu_1 = _scalar(mu_1, "controller.mu_1")
        self.mu_2 = _scalar(mu_2, "controller.mu_2")
        if not np.all(np.asarray(self.mu_1) < self.mu_2):
            raise ValueError(f"controller.mu_2: need 0 < mu_1 < mu_2, got mu_1={mu_1!r}, mu_2={mu_2!r}")
        self.k_A = _scalar(k_A, "controller.k_A", positive=False)
        self.a_hat_0 = _scalar(a_hat_0, "controller.a_hat_0")
        if epsilon_2 is None:
            if np.any(np.asarray(self.k_A) >= 1.0):
                raise ValueError(
                    f"controller.epsilon_2: the default 1/(1 − k_A) needs k_A < 1 (got k_A = {k_A!r}); give epsilon_2"
                )
            epsilon_2 = 1.0 / (1.0 - self.k_A)
        self.epsilon_2 = _scalar(epsilon_2, "controller.epsilon_2")
        self.ads = bool(ads)
        self.use_observer = bool(use_observer)
        self.ads_radial_clamp = bool(ads_radial_clamp)
        self.allocate = Allocator(vehicle.thrusters, vehicle.dofs, allocation_weights)
        self._Bs = vehicle.input_matrix
        self._generalized = self._Bs.shape[0] == self._Bs.shape[1] and np.array_equal(self._Bs, np.eye(n))
        d = list(vehicle.dofs)
        self._MinvT = np.ascontiguousarray(vehicle.M_inv[np.ix_(d, d)].T)
        self.xi = None
        self.a_hat = None
        self._diag: dict[str, np.ndarray] = {}

    # ------------------------------------------------------------------ contract
    def reset(self, t0, feedback, ref) -> None:
        e, _ = tracking_errors(self.vehicle, feedback, ref)
        gshape = np.broadcast_shapes(*(g.shape for g in (self.beta_3, self.beta_4, self.k_1, self.k_2,
                                                         self.k_3, self.k_4, self.k_5)))
        shape = np.broadcast_shapes(e.shape, gshape)
        self.xi = np.zeros(shape)
        self.a_hat = np.full(shape[:-1], self.a_hat_0)
        self._diag = {}

    def step(self, t, feedback, ref) -> np.ndarray:
        if self.xi is None:
            raise RuntimeError("FixedTimeFTSMC.step called before reset")
        v = self.vehicle
        e, e_dot = tracking_errors(v, feedback, ref)
        terms = self.surface.terms(e, e_dot)
        s = terms.s
        xi, a_hat = self.xi, self.a_hat
        # τ₁'s reaching part (73), + k₅ξ, + the acceleration a₃ of τ₃ (75)
        s_dot = self.reaching(s) + tau3_acceleration(s, a_hat, self.k_A, self.epsilon_2)
        if self.ads:
            s_dot = s_dot + self.k_5 * xi
        H = feedback.disturbance if self.use_observer else None
        tau_n = equivalent_control(v, feedback, ref, terms, s_dot, disturbance=H)   # (72)
        u = self.allocate(tau_n)
        # Δτ̂ = B_s(sat(u) − u): exactly 0 without saturation (G10)
        excess = v.thrusters.saturate(u) - u
        delta_tau = excess if self._generalized else np.einsum("ij,...j->...i", self._Bs, excess)
        if self.ads:
            self.xi = self._ads_step(xi, s, delta_tau, feedback.eta)
        self.a_hat = a_hat + self.dt * self.k_A * _norm(s)                                # (76)
        self._diag = {"s": s, "xi": xi, "a_hat": a_hat, "tau_n": tau_n, "delta_tau": delta_tau}
        return u

    def _ads_step(self, xi, s, delta_tau, eta) -> np.ndarray:
        """One forward-Euler step of the ADS (70)–(71) (with the optional radial clamp)."""
        r = _norm(xi)
        if not np.any(r >= self.mu_1) or not np.any(delta_tau):
            h_step = 0.0  # h ≡ 0 (‖ξ‖ < μ₁, or c = 0 since Δτ̂ = 0): result-identical shortcut
        else:
            # (sᵀJ_sM̂_s⁻¹)ᵢ = (M̂_s⁻ᵀ J_sᵀ s)ᵢ
            sJM = np.einsum("ij,...j->...i", self._MinvT, body_force_from_inertial(self.vehicle, eta, s))
            c = ads_c(sJM, delta_tau, self.varpi, self.lambda_2)
            gamma = self.dt * c * _h_weight(r, self.mu_1, self.mu_2) / np.where(r > 0, r * r, 1.0)
            if self.ads_radial_clamp:
                gamma = np.minimum(gamma, 1.0)
            h_step = gamma[..., None] * xi
        lam1, lam2 = self._ads_exponents
        drift = -self.k_1 * sig(xi, lam1) - self.k_2 * sig(xi, lam2) + delta_tau
        return xi + self.dt * drift - h_step

    @property
    def diagnostics(self) -> dict[str, np.ndarray]:
        """s, ξ and â used at the last step, τ_n (body force, active DOFs) and the excess Δτ̂."""
        return self._diag
