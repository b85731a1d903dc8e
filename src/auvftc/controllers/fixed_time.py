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

**Compiled step.** `FixedTimeFTSMC.step` runs `_ftsmc_kernel` (numba) over the batch flattened
to B rows, with the parameters broadcast at ``reset`` to (B, n) or (B,) arrays and preallocated
state, output and work buffers (ξ and â double-buffered). It performs the operations of the
NumPy formulation `FixedTimeFTSMC._step_reference` in the same order, with NumPy's own summation
orders and power fast paths (`auvftc.kernel_ops`), so both give the same numbers
(tests/controllers/test_fixed_time_kernel.py). The reference runs instead for inputs the kernel
does not cover (a leading shape other than () or the batch's, arrays with the batch axis
innermost, parameters that do not broadcast).
"""

from __future__ import annotations

from typing import Annotated, Literal

import numba as nb
import numpy as np

from ..parameters import PerRun, column
from ..actuators import Allocator
from ..kernel_ops import batch_rows, dot_row, maximum, minimum, power
from ..rotations import _j_apply_row, _wrap_scalar
from ..vehicle.kernel import inertial_row, inertial_scratch
from ..vehicle.model import VehicleModel
from .base import body_force_from_inertial, gain, scalar, tracking_errors
from .sliding import BiPowerFixedTime, FixedTimeSurface, equivalent_control, sig
from .sliding.switching import sig_scalar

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


# ----------------------------------------------------------------------------- compiled step


@nb.njit(cache=True, inline="always")
def _row(x, b):
    # row b of an input with 1 (shared) or B rows
    return x[b] if x.shape[0] > 1 else x[0]


@nb.njit(cache=True)
def _ftsmc_kernel(eta, eta_dot, H, r_eta, r_eta_dot, r_eta_ddot, flags, fast, dofs, active, angle, dt,
                  b3, b4, r1, r2, eps1, r0, l1, l2, k3, k4, lam1r, lam2r, k5, k1, k2, lam1a, lam2a,
                  kA, eps2, varpi, lam2c, mu1, mu2, veh, MinvT, P, umin, umax, Bs,
                  xi, a_hat, xi_new, a_hat_new, s, tau_n, dtau, u, ws, iws):
    """One step of `FixedTimeFTSMC` for rows b < B (the compiled twin of ``_step_reference``).

    Inputs η, η̇ (B or 1, 6), Ĥ (B or 1, n), the reference η_d, η̇_d, η̈_d (B or 1, 6); parameters
    (B, n) or (B,) (see ``FixedTimeFTSMC._kernel_setup``); state ξ (B, n), â (B,) read, ξ⁺, â⁺
    written, with the diagnostics s, τ_n, Δτ̂ (B, n) and the command u (B, m). ``flags`` =
    (κ-switched, ADS, use Ĥ, radial clamp, generalized actuator, strided: the reference's batched
    DOF-subset arrays have the batch axis innermost, so its einsums add left to right,
    `kernel_ops.dot_row`); ``fast`` the size-1 flags of the
    exponents r₁, r₂, r₀, λ₁, λ₂ (reaching law), λ₁, λ₂ (ADS) and λ₂ (c), `kernel_ops.power`.
    """
    kappa, ads, use_H, clamp, generalized, seq = flags[0], flags[1], flags[2], flags[3], flags[4], flags[5]
    f_r1, f_r2, f_r0, f_l1r, f_l2r, f_l1a, f_l2a, f_l2c = fast[0], fast[1], fast[2], fast[3], fast[4], fast[5], fast[6], fast[7]
    M, D_L, D_Q, W, Bf, rg, rb = veh
    e, ed, sd, acc, ex, m6, d6, t6, o6, Me, Ce, De, ge, Ms, CDs = ws
    Jinv, Jdot, C, X, Y, Dm, R, S, nu6, g6 = iws
    n = dofs.shape[0]
    m = u.shape[1]
    for b in range(xi.shape[0]):
        et, edt, rt, rdt, rddt = _row(eta, b), _row(eta_dot, b), _row(r_eta, b), _row(r_eta_dot, b), _row(r_eta_ddot, b)
        # tracking errors, angle errors wrapped (controllers.base.tracking_errors)
        for i in range(n):
            d = dofs[i]
            x = et[d] - rt[d]
            e[i] = _wrap_scalar(x) if angle[i] else x
            ed[i] = edt[d] - rdt[d]
        # surface (57)-(58) and its drift (FixedTimeSurface.terms), reaching law (73)
        for i in range(n):
            x = e[i]
            ae = abs(x)
            if kappa and not ae > 1.0:
                pw = x
                dp = 1.0
            else:
                pw = sig_scalar(x, r2[b, i], f_r2)
                dp = r2[b, i] * power(ae, r2[b, i] - 1.0, f_r2)
            if ae < eps1[b, i]:
                F = l1[b, i] * x + l2[b, i] * sig_scalar(x, r0[b, i], f_r0)
                Fp = l1[b, i] + r0[b, i] * l2[b, i] * power(ae, r0[b, i] - 1.0, f_r0)
            else:
                F = sig_scalar(x, r1[b, i], f_r1)
                Fp = r1[b, i] * power(maximum(ae, eps1[b, i]), r1[b, i] - 1.0, f_r1)
            si = ed[i] + b3[b, i] * F + b4[b, i] * pw + 2.0 * b4[b, i] * x
            s[b, i] = si
            slope = b3[b, i] * Fp + b4[b, i] * dp + 2.0 * b4[b, i]
            acc[i] = slope * ed[i]  # the drift ṡ₀ (gain 1)
            sd[i] = -k3[b, i] * sig_scalar(si, lam1r[b, i], f_l1r) - k4[b, i] * sig_scalar(si, lam2r[b, i], f_l2r)
        # τ₃'s acceleration a₃ (75), + k₅ξ, then η̈* (equivalent_acceleration)
        ss = 0.0
        for i in range(n):
            ss += s[b, i] * s[b, i]
        rs = np.sqrt(ss)
        coef = 0.0
        if rs > eps2[b]:
            coef = a_hat[b] * ((kA[b] - 1.0) / rs + 1.0 / (rs * rs))
        Hb = _row(H, b)
        for i in range(n):
            v = sd[i] + coef * s[b, i]
            if ads:
                v = v + k5[b, i] * xi[b, i]
            a = rddt[dofs[i]] + (v - acc[i])
            if use_H:
                a = a - Hb[i]
            acc[i] = a
        # inverse dynamics on the nominal model (controllers.base.inverse_dynamics)
        for j in range(6):
            m6[j] = et[j] if active[j] else 0.0
            d6[j] = edt[j] if active[j] else 0.0
            t6[j] = 0.0
        inertial_row(m6, d6, M, D_L, D_Q, W, Bf, rg, rb, Me, Ce, De, ge, Jinv, Jdot, C, X, Y, Dm, R, S, nu6, g6)
        for i in range(n):
            for j in range(n):
                Ms[i, j] = Me[dofs[i], dofs[j]]
                CDs[i, j] = Ce[dofs[i], dofs[j]] + De[dofs[i], dofs[j]]
            ex[i] = edt[dofs[i]]
        for i in range(n):
            t6[dofs[i]] = dot_row(Ms[i], acc, n, seq) + dot_row(CDs[i], ex, n, seq) + ge[dofs[i]]
        _j_apply_row(m6, t6, o6, True)
        for i in range(n):
            tau_n[b, i] = o6[dofs[i]]
        # allocation, and the saturation excess Δτ̂ = B_s(sat(u) − u)
        Pb = _row(P, b)
        for k in range(m):
            uk = dot_row(Pb[k], tau_n[b], n, seq)
            u[b, k] = uk
            ex[k] = minimum(maximum(uk, umin[k]), umax[k]) - uk
        any_dtau = False
        for i in range(n):
            v = ex[i] if generalized else dot_row(Bs[i], ex, m, seq)
            dtau[b, i] = v
            if v != 0.0:
                any_dtau = True
        # ADS (70)-(71), one forward-Euler step (FixedTimeFTSMC._ads_step), and â (76)
        if ads:
            sx = 0.0
            for i in range(n):
                sx += xi[b, i] * xi[b, i]
            rx = np.sqrt(sx)
            gamma = 0.0
            if rx >= mu1[b] and any_dtau:
                for j in range(6):
                    t6[j] = 0.0
                for i in range(n):
                    t6[dofs[i]] = s[b, i]
                _j_apply_row(m6, t6, o6, True)
                for i in range(n):
                    sd[i] = o6[dofs[i]]
                cs = 0.0
                nd = 0.0
                for i in range(n):
                    cs += abs(dot_row(MinvT[i], sd, n, seq) * dtau[b, i])
                    nd += dtau[b, i] * dtau[b, i]
                c = cs + varpi[b] * power(np.sqrt(nd), lam2c[b] + 1.0, f_l2c)
                if rx < mu1[b]:
                    hw = 0.0
                elif rx > mu2[b]:
                    hw = 1.0
                else:
                    L = 0.5 * np.pi * (2.0 * rx - mu1[b] - mu2[b]) / (mu2[b] - mu1[b])
                    hw = 0.5 + 0.5 * np.sin(L)
                gamma = dt * c * hw / (rx * rx if rx > 0 else 1.0)
                if clamp:
                    gamma = minimum(gamma, 1.0)
            for i in range(n):
                x = xi[b, i]
                drift = -k1[b, i] * sig_scalar(x, lam1a[b, i], f_l1a) - k2[b, i] * sig_scalar(x, lam2a[b, i], f_l2a) + dtau[b, i]
                xi_new[b, i] = x + dt * drift - gamma * x
        else:
            for i in range(n):
                xi_new[b, i] = xi[b, i]
        a_hat_new[b] = a_hat[b] + dt * kA[b] * rs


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
        self._kernel_setup(shape[:-1])

    def step(self, t, feedback, ref) -> np.ndarray:
        if self.xi is None:
            raise RuntimeError("FixedTimeFTSMC.step called before reset")
        if getattr(self, "_kernel", None) is not None:
            u = self._step_kernel(feedback, ref)
            if u is not None:
                return u
        return self._step_reference(t, feedback, ref)

    # ------------------------------------------------------------------ compiled path
    def _kernel_setup(self, batch: tuple[int, ...]) -> None:
        """Parameters broadcast to the batch, state and output buffers of `_ftsmc_kernel` (at reset).

        Every parameter is broadcast as the reference uses it: per-DOF gains and the exponents
        applied elementwise to (..., n) to (B, n), the per-run scalars used on norms to (B,), so a
        parameter may be a scalar or carry the batch. A parameter that does not broadcast leaves
        the controller on the reference path.
        """
        self._kernel = None
        self._diag_live = False
        v, sf, rl = self.vehicle, self.surface, self.reaching
        n, m = v.n, v.m
        B = int(np.prod(batch, dtype=int))

        def dof(p):
            return np.ascontiguousarray(np.broadcast_to(np.asarray(p, dtype=float), batch + (n,))).reshape(B, n)

        def run(p):
            return np.ascontiguousarray(np.broadcast_to(np.asarray(p, dtype=float), batch)).reshape(B)

        lam1a, lam2a = self._ads_exponents
        try:
            elementwise = tuple(dof(p) for p in (
                sf.beta_3, sf.beta_4, sf.r_1, sf.r_2, sf.epsilon_1, sf.r_0, sf.l_1, sf.l_2,
                rl.k3, rl.k4, rl.lambda1, rl.lambda2, self.k_5, self.k_1, self.k_2, lam1a, lam2a))
            per_run = tuple(run(p) for p in (self.k_A, self.epsilon_2, self.varpi, self.lambda_2, self.mu_1, self.mu_2))
            P = np.asarray(self.allocate.matrix, dtype=float)
            if P.strides[-1] != P.itemsize or self._Bs.strides[-1] != self._Bs.itemsize:
                return  # strided matrices: the reference's einsums add in another order (kernel_ops)
            P = np.ascontiguousarray(P[None] if P.ndim == 2 else np.broadcast_to(P, batch + P.shape[-2:]).reshape((B,) + P.shape[-2:]))
        except ValueError:
            return  # parameters that do not broadcast to the state: the reference path reports or handles it
        fast = tuple(bool(np.size(p) == 1) for p in (sf.r_1, sf.r_2, sf.r_0, rl.lambda1, rl.lambda2, lam1a, lam2a, self.lambda_2))
        active = np.zeros(6, dtype=bool)
        active[list(v.dofs)] = True
        angle = np.zeros(n, dtype=bool)
        angle[v.angle_index] = True
        self._kparams = (
            fast, v.dofs_index.astype(np.int64), active, angle, float(self.dt), *elementwise, *per_run,
            (v._mass_sym, v.D_L, v.D_Q, v._W_float, v._B_float, v.r_g, v.r_b), self._MinvT, P,
            np.ascontiguousarray(v.thrusters.u_min, dtype=float), np.ascontiguousarray(v.thrusters.u_max, dtype=float),
            np.ascontiguousarray(self._Bs, dtype=float),
        )
        probe = v.inertial(np.zeros(batch + (6,)), np.zeros(batch + (6,)))  # the layout the reference's einsum sees
        self._kflags = (self.surface.kappa_switched, self.ads, self.use_observer, self.ads_radial_clamp, self._generalized,
                        not probe.M.flags.c_contiguous)
        self._kbatch, self._kB = batch, B
        # ξ and â are double-buffered: the step reads one buffer and writes the other
        xi2, ah2 = np.zeros((2, B, n)), np.zeros((2, B))
        xi2[0], ah2[0] = self.xi.reshape(B, n), self.a_hat.reshape(B)
        self._kxi, self._kah = xi2, ah2
        self._kxi_v = [xi2[i].reshape(batch + (n,)) for i in (0, 1)]
        self._kah_v = [ah2[i].reshape(batch) for i in (0, 1)]
        self._kcur = 0
        self.xi, self.a_hat = self._kxi_v[0], self._kah_v[0]
        self._ks, self._ktau, self._kdtau, self._ku = np.zeros((B, n)), np.zeros((B, n)), np.zeros((B, n)), np.zeros((B, m))
        w = max(n, m)
        self._kws = (np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(w), np.zeros(6), np.zeros(6), np.zeros(6),
                     np.zeros(6), np.zeros((6, 6)), np.zeros((6, 6)), np.zeros((6, 6)), np.zeros(6), np.zeros((n, n)), np.zeros((n, n)))
        self._kiws = inertial_scratch()
        self._kH0 = np.zeros((1, n))
        self._kdiag = {"s": self._ks.reshape(batch + (n,)), "tau_n": self._ktau.reshape(batch + (n,)),
                       "delta_tau": self._kdtau.reshape(batch + (n,))}
        self._ku_v = self._ku.reshape(batch + (m,))
        self._kernel = _ftsmc_kernel

    def _rows(self, x, width: int):
        """x (..., width) as kernel rows, or None: the reference path (`kernel_ops.batch_rows`)."""
        return batch_rows(x, width, self._kbatch)

    def _step_kernel(self, feedback, ref) -> np.ndarray | None:
        """The compiled step (same results as `_step_reference`); None if the inputs are not covered."""
        n = self.vehicle.n
        H = feedback.disturbance if self.use_observer else None
        rows = [self._rows(x, 6) for x in (feedback.eta, feedback.eta_dot, ref.eta, ref.eta_dot, ref.eta_ddot)]
        Hr = self._kH0 if H is None else self._rows(H, n)
        if Hr is None or any(r is None for r in rows):
            return None
        cur = self._kcur
        xi, ah = self._kxi_v[cur], self._kah_v[cur]
        if self.xi is not xi or self.a_hat is not ah:  # the state was set from outside (or by the reference path)
            try:
                np.copyto(xi, self.xi)
                np.copyto(ah, self.a_hat)
            except (ValueError, TypeError):
                return None
        nxt = 1 - cur
        flags = self._kflags[:2] + (H is not None,) + self._kflags[3:]
        self._kernel(*rows[:2], Hr, *rows[2:], flags, *self._kparams, self._kxi[cur], self._kah[cur], self._kxi[nxt],
                     self._kah[nxt], self._ks, self._ktau, self._kdtau, self._ku, self._kws, self._kiws)
        self._diag = dict(self._kdiag, xi=xi, a_hat=ah)  # buffers: `diagnostics` hands out copies
        self._diag_live = True
        self.xi, self.a_hat, self._kcur = self._kxi_v[nxt], self._kah_v[nxt], nxt
        return self._ku_v.copy()

    def _step_reference(self, t, feedback, ref) -> np.ndarray:
        """The NumPy formulation of one step (the reference of the compiled `_ftsmc_kernel`)."""
        self._diag_live = False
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
        if getattr(self, "_diag_live", False):  # the compiled step's buffers, rewritten at the next step
            return {k: v.copy() for k, v in self._diag.items()}
        return self._diag
