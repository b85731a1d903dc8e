"""Adaptive MIMO extended state observer (seed 003; ``docs/methods/eso-ismc.md``).

The observer estimates the pose η, its rate η̇ and the lumped disturbance H of

    η̈ = φ(η, η̇) + Ĝ(η) sat(u) + H                                  (003 eq. R1 / 26)

on the active DOFs, where φ = −M̂_η⁻¹(Ĉ_η η̇ + D̂_η η̇ + ĝ_η) and Ĝ = M̂_η⁻¹J⁻ᵀB are the
NOMINAL model's drift and input gain in the (Fossen) inertial-frame matrices.
Seed 003 writes them as φ = −C_η η̇ − D_η η̇ − G_η and M_η L (eqs. 7, 9, R2); the two are
the same quantities, so they are taken from `VehicleModel.inertial` and
`observers.base.input_gain`, never re-derived here.

See `AdaptiveMIMOESO` for the equations, reconstructions and departures.

Nominal model: the current-free inertial model M̂_η η̈ + Ĉ_η η̇ + D̂_η η̇ + ĝ_η = J⁻ᵀτ that
its paper writes; the current is part of the extended state. Only the true plant uses
Fossen's relative-motion model (`auvftc.vehicle.model`).
"""

from __future__ import annotations

import math
from functools import lru_cache
from typing import Annotated, Literal

import numpy as np
import scipy.linalg

from ..parameters import PerRun, number, per_dof
from ..rotations import wrap_angle
from ..vehicle.model import VehicleModel
from .base import Estimate, input_gain

__all__ = [
    "AdaptiveMIMOESO",
    "A_EPSILON",
    "lyapunov_matrix",
    "bandwidth_gains",
    "error_dynamics_matrix",
    "adaptive_injection",
]

#: (17) A_ε per channel: the scaled error dynamics are ε̇ = −w0 A_ε ε + … (blocks 3×3 ⊗ I_n).
A_EPSILON = np.array([[3.0, -1.0, 0.0], [3.0, 0.0, -1.0], [1.0, 0.0, 0.0]])
A_EPSILON.flags.writeable = False


@lru_cache(maxsize=1)
def lyapunov_matrix() -> np.ndarray:
    """P (per channel, 3×3) of Lemma 1: the solution of (18) A_εᵀ P + P A_ε = I.

    Solved once with `scipy.linalg.solve_continuous_lyapunov` (which solves a X + X aᴴ = q,
    here a = A_εᵀ, q = I). The result is the matrix printed as (19),
    [[1, −½, −1], [−½, 1, −½], [−1, −½, 4]]; the full 18×18 (or 3n×3n) P is P ⊗ I_n.
    Read-only.
    """
    P = scipy.linalg.solve_continuous_lyapunov(A_EPSILON.T, np.eye(3))
    P = 0.5 * (P + P.T)
    P.flags.writeable = False
    return P


@lru_cache(maxsize=1)
def _pinv_ct() -> np.ndarray:
    """P⁻¹Cᵀ per channel (3,): the first column of P⁻¹, = [3, 2, 1] (note R12)."""
    v = np.linalg.inv(lyapunov_matrix())[:, 0].copy()
    v.flags.writeable = False
    return v


def bandwidth_gains(w0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(11) κ = [3 w0 I, 3 w0² I, w0³ I]ᵀ: the three per-DOF gains (each shaped like w0)."""
    w0 = np.asarray(w0, dtype=float)
    return 3.0 * w0, 3.0 * w0**2, w0**3


def error_dynamics_matrix(w0, n: int | None = None) -> np.ndarray:
    """Linear part of the estimation-error dynamics of (10) with ϖ = 0 and φ̃ = 0.

    For X̃ = X̂ − X ordered [x̃1 (n), x̃2 (n), x̃3 (n)], X̃' = (A − κC) X̃ + …, with
    A − κC = [[−3w0, I, 0], [−3w0², 0, I], [−w0³, 0, 0]] (per-DOF w0 on the diagonal
    blocks). Similar, through ε_i = x̃_i / w0^{i−1}, to −w0 A_ε of (16)–(17); its
    characteristic polynomial is (λ + w0_j)³ per DOF j. `w0` is a scalar (then `n`
    gives the number of DOFs, default 1) or (..., n); returns (..., 3n, 3n).
    """
    w0 = np.asarray(w0, dtype=float)
    if w0.ndim == 0:
        w0 = np.full(1 if n is None else int(n), float(w0))
    n = w0.shape[-1]
    k1, k2, k3 = bandwidth_gains(w0)
    out = np.zeros(w0.shape[:-1] + (3 * n, 3 * n))
    idx = np.arange(n)
    out[..., idx, idx] = -k1
    out[..., n + idx, idx] = -k2
    out[..., 2 * n + idx, idx] = -k3
    out[..., idx, n + idx] = 1.0
    out[..., n + idx, 2 * n + idx] = 1.0
    return out


def adaptive_injection(y_tilde, rho2, c1, h1_dot, boundary_layer=0.0, norm=None) -> np.ndarray:
    """(13) ϖ(Ỹ, ρ̂2), implemented literally, as blocks (..., 3, n) of the 3n-vector.

        ϖ = [P⁻¹CᵀỸ ρ̂2 − c1 P⁻¹CᵀỸ ḣ1 ρ̂2² / ‖Ỹ‖] / (‖Ỹ‖ − c1 ḣ1 ρ̂2)   if ‖Ỹ‖ ≠ 0,   0 otherwise,

    which equals ρ̂2 P⁻¹Cᵀ Ỹ/‖Ỹ‖ (note R11: c1 and h1 cancel) whenever the denominator is
    positive (guaranteed by ḣ1 < 0, c1 > 0, ρ̂2 ≥ 0). y_tilde (..., n); rho2, c1, h1_dot
    broadcast over the batch dims. P⁻¹Cᵀ = [3, 2, 1] ⊗ I_n (R12).

    Regularisation of the ‖Ỹ‖ = 0 singularity (departure, documented): with
    ``boundary_layer`` δ = 0 the paper's case split is kept, with ‖Ỹ‖ < 1e-12 (or a
    non-positive denominator) treated as the ‖Ỹ‖ = 0 case (ϖ = 0); with δ > 0 every
    ‖Ỹ‖ in (13) is replaced by max(‖Ỹ‖, δ), so that ϖ = ρ̂2 P⁻¹Cᵀ Ỹ / max(‖Ỹ‖, δ): the
    unit vector becomes a continuous saturation inside the ball ‖Ỹ‖ < δ. ``norm`` may pass
    a precomputed ‖Ỹ‖ (...).
    """
    y_tilde = np.asarray(y_tilde, dtype=float)
    norm = np.linalg.norm(y_tilde, axis=-1) if norm is None else np.asarray(norm, dtype=float)
    scale = _injection_scale(norm, np.asarray(rho2, dtype=float), np.asarray(c1, dtype=float), np.asarray(h1_dot, dtype=float), boundary_layer)
    return _pinv_ct()[:, None] * (scale[..., None] * y_tilde)[..., None, :]


def _injection_scale(norm, rho2, c1, h1_dot, boundary_layer) -> np.ndarray:
    """The scalar s (...) with ϖ = P⁻¹CᵀỸ s in (13), evaluated literally (see `adaptive_injection`).

    Every ‖Ỹ‖ of (13) is max(‖Ỹ‖, δ) (δ = boundary_layer, may be an array); s = 0 in the
    ‖Ỹ‖ = 0 case (max(‖Ỹ‖, δ) < 1e-12) and if the denominator is not positive.
    """
    nrm = np.maximum(norm, boundary_layer)
    ok = nrm >= 1e-12
    nrm = np.where(ok, nrm, 1.0)
    den = nrm - c1 * h1_dot * rho2
    ok = ok & (den > 0.0)
    den = np.where(ok, den, 1.0)
    return np.where(ok, (rho2 - c1 * h1_dot * rho2**2 / nrm) / den, 0.0)


def _per_dof(value, n: int, name: str, *, positive: bool) -> np.ndarray:
    g = per_dof(name, value, n, **({"gt": 0.0} if positive else {"ge": 0.0}))
    g.flags.writeable = False
    return g


def _scalar(value, name: str, *, positive: bool) -> np.ndarray:
    g = np.array(number(name, value, **({"gt": 0.0} if positive else {"ge": 0.0})), dtype=float)
    g.flags.writeable = False
    return g


class AdaptiveMIMOESO:
    """Adaptive MIMO extended state observer of seed 003 (eqs. 6–15).

    Extended state, model and observer (n active DOFs instead of the paper's 6):

    * (6)–(8) X = [x1; x2; x3] = [η; η̇; H], Ẋ = AX + f(X) + BU + χ, Y = Cx = x1, with
      A = [[0, I, 0], [0, 0, I], [0, 0, 0]] (7), f = [0; φ; 0] (8, 9), B = [0; M_η L; 0] (7).
    * (10) dX̂/dt = AX̂ + f(X̂) + BU − κ(x̂1 − y) − Qϖ, with (11) κ = [3w0; 3w0²; w0³]
      (bandwidth parametrisation) and (12) Q = blockdiag(I, w0 I, w0² I). In blocks
      (note R13a–c), with Ỹ = x̂1 − y:

        x̂1' = x̂2 − 3w0 Ỹ − ϖ1
        x̂2' = x̂3 + φ(x̂1, x̂2) + Ĝ(y) sat(u) − 3w0² Ỹ − w0 ϖ2
        x̂3' = −w0³ Ỹ − w0² ϖ3

    * (13) ϖ(Ỹ, ρ̂2) implemented literally (`adaptive_injection`), with P from (19)
      computed once as the solution of (18) A_εᵀP + PA_ε = I (`lyapunov_matrix`);
      algebraically ϖ = ρ̂2 P⁻¹CᵀỸ/‖Ỹ‖ = ρ̂2 [3; 2; 1] Ỹ/‖Ỹ‖ (R11, R12).
      h1(t) = 1/(t − t0 + 1) (§5; t0 = reset time), so ḣ1 = −1/(t − t0 + 1)².
    * (15) ρ̂2' = γ2 ‖Ỹ‖, ρ̂2(0) = 0.
    * Error dynamics (16)–(17): linear part A − κC (`error_dynamics_matrix`), similar to
      −w0 A_ε, characteristic polynomial (λ + w0)³ per DOF.

    With ``adaptive=False`` ϖ ≡ 0 and ρ̂2 is not adapted: the plain linear (bandwidth
    parametrised) ESO, a baseline.

    Reconstructions (labelled [recon] in the note):

    * (R1)–(R3): the η-frame model; φ and M_η L from the nominal `VehicleModel` (§1.4).
    * G22/§3.2: φ̂ = φ(x̂1, x̂2) (literal f(X̂)); the input gain Ĝ = M_η L at the measured y.
    * (R10) G2 = [0; I; 0], G3 = [0; 0; I] (only in the analysis).
    * (R11)–(R12) the unit-vector form of (13) (used only to test the literal form).
    * §3.2 initialisation: x̂1 = y(t0), x̂2 = 0, x̂3 = 0, ρ̂2 = 0 (the last is seed).
    * §3.2/§5 discretisation: Euler with ``substeps`` sub-steps per control period
      (default 10, i.e. 0.01 s at the paper's 0.1 s), sat(u) held over the period.

    Departures and choices not in the paper:

    * What x̂3 estimates. The paper's x3 is the external disturbance H_d and H_un is left
      to the controller (Remark 2), but the ESO equations cannot tell the two apart:
      x̂3 converges to everything in η̈ the nominal model does not explain, the
      ``lumped_acceleration`` H = H_d + H_un of `observers.base` (eq. R3 H). It is
      reported as such.
    * Measurement between samples: over (t_last, t] the sub-steps see y interpolated
      linearly between the previous and the current sample (both known at t; causal).
      Holding either sample instead biases x̂1 by ±η̇·h/2 (0.035 rad at 0.7 rad/s and
      h = 0.1 s in a prototype), which a sliding injection turns into chattering. The
      command u is the one applied over that period, as `simulation` passes it. The
      sub-step length is at most dt/substeps (an elapsed h ≠ dt gets
      ceil(h/(dt/substeps)) sub-steps).
    * ``injection_scheme`` (discretisation of the unit vector of (13)). "explicit": Ỹ/‖Ỹ‖
      at the sub-step start, the literal Euler of the note. Its discrete chattering keeps
      ‖Ỹ‖ ≈ 1.5 ρ̂2 hs, so the literal law (15) makes ρ̂2 grow like exp(≈1.5 γ2 hs t)
      EVEN WITHOUT NOISE (Table I gains, hs = 0.01 s: ρ̂2 ≈ 0.4 at 100 s, 41 at 300 s,
      then the estimates degrade; with 0.05 rad noise they diverge within 300 s).
      "implicit" (default, departure): the set-valued unit vector is selected at the
      sub-step end (implicit Euler of the discontinuity, Acary & Brogliato, Syst. Control
      Lett. 59 (2010) 284–293), which in closed form is (13) evaluated at the predicted
      error Ỹ⁺ (without ϖ) with ‖Ỹ⁺‖ replaced by max(‖Ỹ⁺‖, 3 hs ρ̂2, δ): x̂1 lands exactly
      on y whenever the injection can achieve it, as in the continuous sliding mode, and
      ρ̂2 converges noise-free. Same cost; identical to "explicit" while ‖Ỹ⁺‖ > 3 hs ρ̂2.
    * ‖Ỹ‖ = 0 singularity of (13): see `adaptive_injection` (ϖ = 0 below 1e-12; with
      ``boundary_layer`` δ > 0 every ‖Ỹ‖ of (13) becomes max(‖Ỹ‖, δ), a continuous
      saturation of the unit vector; off by default).
    * Angles: the angle components of Ỹ (and of the sample increment) are wrapped to
      [−π, π), so a 2π jump of the measured yaw does not excite the observer.
    * ``rho2_leakage`` σ ≥ 0 (default 0 = the paper): σ-modification ρ̂2' = γ2‖Ỹ‖ − σρ̂2;
      ``rho2_dead_zone`` d0 ≥ 0 (default 0 = the paper): ρ̂2 adapts only while ‖Ỹ‖ > d0.
      Explicit non-default options (note G23): under measurement noise ‖Ỹ‖ never
      vanishes and the literal law (15) integrates it without bound.
    * Gains: w0 may be one value per active DOF (the paper has one scalar); κ and Q are
      then applied per DOF. All gains may carry leading batch dimensions.

    `diagnostics`: ρ̂2 (...) and ‖Ỹ‖ (...) at the last update.

    Parameters
    ----------
    vehicle : the NOMINAL vehicle model.   dt : control period (s).
    w0 : observer bandwidth (rad/s), > 0, scalar or one per active DOF (Table I: 1.5).
    gamma2 : adaptation rate γ2 of (15), ≥ 0 (Table I: 1.5).
    c1 : c1 > 0 of (13) (Table I: 0.8; cancels algebraically, kept for the literal form).
    adaptive : include ϖ and the ρ̂2 law (True, the paper) or not (linear ESO).
    substeps : Euler sub-steps per control period, ≥ 1 (note: 10).
    boundary_layer : δ ≥ 0 (m/rad, on ‖Ỹ‖) of the unit-vector term (0 = paper).
    rho2_leakage : σ ≥ 0 (1/s), σ-modification of (15) (0 = paper).
    rho2_dead_zone : d0 ≥ 0 (m/rad, on ‖Ỹ‖), dead zone of (15) (0 = paper).
    injection_scheme : "implicit" (default) or "explicit" (the note's literal Euler).
    """

    context = ("vehicle", "dt")  # build context (auvftc.contracts)

    disturbance_kind = "lumped_acceleration"

    def __init__(
        self,
        vehicle: VehicleModel,
        dt: float,
        w0: Annotated[float | list[float], PerRun()] = 1.5,
        gamma2: Annotated[float, PerRun(0)] = 1.5,
        c1: Annotated[float, PerRun(0)] = 0.8,
        adaptive: bool = True,
        substeps: int = 10,
        boundary_layer: Annotated[float, PerRun(0)] = 0.0,
        rho2_leakage: Annotated[float, PerRun(0)] = 0.0,
        rho2_dead_zone: Annotated[float, PerRun(0)] = 0.0,
        injection_scheme: Literal["explicit", "implicit"] = "implicit",
    ):
        self.vehicle = vehicle
        n = vehicle.n
        if not (isinstance(dt, (int, float, np.floating, np.integer)) and math.isfinite(dt) and dt > 0):
            raise ValueError(f"dt: the control period must be finite and positive, got {dt!r}")
        self.dt = float(dt)
        self.w0 = _per_dof(w0, n, "w0", positive=True)
        self.k1, self.k2, self.k3 = bandwidth_gains(self.w0)
        self.gamma2 = _scalar(gamma2, "gamma2", positive=False)
        self.c1 = _scalar(c1, "c1", positive=True)
        self.adaptive = bool(adaptive)
        if isinstance(substeps, bool) or int(substeps) != substeps or substeps < 1:
            raise ValueError(f"substeps: must be an integer ≥ 1, got {substeps!r}")
        self.substeps = int(substeps)
        self.boundary_layer = number("boundary_layer", boundary_layer, ge=0.0)
        self.rho2_leakage = _scalar(rho2_leakage, "rho2_leakage", positive=False)
        self.rho2_dead_zone = _scalar(rho2_dead_zone, "rho2_dead_zone", positive=False)
        if injection_scheme not in ("explicit", "implicit"):
            raise ValueError(f"injection_scheme: must be 'explicit' or 'implicit', got {injection_scheme!r}")
        self.injection_scheme = injection_scheme
        self._implicit = injection_scheme == "implicit"
        self.P = lyapunov_matrix()
        self._angles = vehicle.angle_index
        # Q = blockdiag(I, w0 I, w0² I) of (12), as per-block factors (3, ..., n) -> stacked (..., 3, n)
        self._q = np.stack([np.ones_like(self.w0), self.w0, self.w0**2], axis=-2)
        self._qp = self._q * _pinv_ct()[:, None]  # Q P⁻¹Cᵀ, (..., 3, n)
        self._kappa = np.stack([self.k1, self.k2, self.k3], axis=-2)  # κ of (11), (..., 3, n)
        self._X = None

    # ------------------------------------------------------------------ helpers
    def _output_error(self, x1: np.ndarray, y_s: np.ndarray) -> np.ndarray:
        e = x1 - y_s
        if self._angles.size:
            e[..., self._angles] = wrap_angle(e[..., self._angles])
        return e

    def _drift(self, x1: np.ndarray, x2: np.ndarray) -> np.ndarray:
        """φ(x̂1, x̂2) = −M̂_η⁻¹(Ĉ_η x̂2 + D̂_η x̂2 + ĝ_η) (eq. 9), (..., n)."""
        v = self.vehicle
        model = v.inertial(v.embed(x1), v.embed(x2))
        rhs = np.einsum("...ij,...j->...i", model.C + model.D, x2) + model.g
        return -np.linalg.solve(model.M, rhs[..., None])[..., 0]

    def _estimate(self, y_s: np.ndarray) -> Estimate:
        X = self._X
        e = self._output_error(X[..., 0, :], y_s)
        self._diag = {"rho2": self._rho2.copy(), "output_error_norm": np.linalg.norm(e, axis=-1)}
        v = self.vehicle
        return Estimate(v.embed(X[..., 0, :].copy()), v.embed(X[..., 1, :].copy()), X[..., 2, :].copy(), e)

    # ------------------------------------------------------------------ contract
    def reset(self, t0: float, y0: np.ndarray) -> None:
        """x̂1 = y0 (active DOFs), x̂2 = x̂3 = 0, ρ̂2 = 0; batch shape from y0 and the gains."""
        y_s = np.asarray(self.vehicle.select(np.asarray(y0, dtype=float)), dtype=float)
        batch = np.broadcast_shapes(
            y_s.shape[:-1],
            self.w0.shape[:-1],
            self.gamma2.shape,
            self.c1.shape,
            self.rho2_leakage.shape,
            self.rho2_dead_zone.shape,
        )
        n = self.vehicle.n
        self._X = np.zeros(batch + (3, n))  # [x̂1; x̂2; x̂3] stacked on axis −2
        self._X[..., 0, :] = y_s
        self._rho2 = np.zeros(batch)
        self._y = self._X[..., 0, :].copy()  # last measurement (active DOFs)
        self._t0 = float(t0)
        self._t = float(t0)
        self._diag = {"rho2": np.zeros(batch), "output_error_norm": np.zeros(batch)}

    def update(self, t: float, y: np.ndarray, u: np.ndarray) -> Estimate:
        """Advance from the last call to t (y interpolated, sat(u) held); return the estimate at t.

        y (..., 6) is the measured pose at t, u (..., m) the saturated command applied since
        the last call. At t equal to the last time (e.g. right after `reset`) the state is
        not advanced.
        """
        if self._X is None:
            raise RuntimeError("AdaptiveMIMOESO.update called before reset")
        v = self.vehicle
        y = np.asarray(y, dtype=float)
        y_s = v.select(y)
        h = float(t) - self._t
        if h < -1e-12:
            raise ValueError(f"update: time went backwards (t = {t}, last update at {self._t})")
        if h > 0:
            n_sub = max(1, math.ceil(h / (self.dt / self.substeps) - 1e-9))
            hs = h / n_sub
            Gu = np.einsum("...ij,...j->...i", input_gain(v, v.mask(y)), np.asarray(u, dtype=float))
            X = np.array(self._X)
            rho2 = self._rho2
            y_prev = self._y
            dy = self._output_error(y_s, y_prev)  # y − y_prev, angle components wrapped
            for i in range(n_sub):
                e = self._output_error(X[..., 0, :], y_prev + (i / n_sub) * dy)  # Ỹ at the sub-step start
                dX = -(self._kappa * e[..., None, :])  # −κ Ỹ
                dX[..., 0, :] += X[..., 1, :]
                dX[..., 1, :] += X[..., 2, :] + self._drift(X[..., 0, :], X[..., 1, :]) + Gu
                if self.adaptive:
                    nrm = np.linalg.norm(e, axis=-1)
                    h1_dot = -1.0 / (self._t + i * hs - self._t0 + 1.0) ** 2
                    if self._implicit:
                        # (13) with its unit vector selected at the sub-step END: Ỹ⁺ predicted without ϖ
                        # and the boundary layer max(3 hs ρ̂2, δ), so that x̂1 lands on y when it can
                        e_inj = self._output_error(X[..., 0, :] + hs * dX[..., 0, :], y_prev + ((i + 1) / n_sub) * dy)
                        delta = np.maximum(_pinv_ct()[0] * hs * rho2, self.boundary_layer)
                        n_inj = np.linalg.norm(e_inj, axis=-1)
                    else:
                        e_inj, delta, n_inj = e, self.boundary_layer, nrm
                    scale = _injection_scale(n_inj, rho2, self.c1, h1_dot, delta)  # ϖ = P⁻¹CᵀỸ·scale (13)
                    dX -= self._qp * (scale[..., None] * e_inj)[..., None, :]  # −Qϖ
                    dz = self.rho2_dead_zone
                    drho = self.gamma2 * (np.where(nrm > dz, nrm, 0.0) if np.any(dz > 0) else nrm)
                    rho2 = np.maximum(rho2 + hs * (drho - self.rho2_leakage * rho2), 0.0)
                X += hs * dX
            self._X = X
            self._rho2 = rho2
            self._t = float(t)
            self._y = np.array(y_s, dtype=float)
        return self._estimate(y_s)

    @property
    def diagnostics(self) -> dict[str, np.ndarray]:
        """ρ̂2 (...,) and ‖Ỹ‖ (...,) after the last update."""
        return dict(self._diag)
