"""Adaptive finite-time extended state observer (FTESO) of seed 004, §3 eqs. (21)–(28).

Source: G. Chen, Y. Liu, Z. Zhang, Y. Xu, "Adaptive Disturbance-Observer-Based
Continuous Sliding Mode Control for Small Autonomous Underwater Vehicles in the
TAG Hydrothermal Field ...", J. Mar. Sci. Eng. 10(6):721, 2022 — method note
``docs/methods/fixed-time-fteso.md`` Tags [seed] and
[recon] below are the note's.

Nominal model: the current-free inertial model (its paper's drift F,
`nominal_acceleration`); the current is part of the lumped disturbance it estimates. Only
the true plant uses Fossen's relative-motion model (`auvftc.vehicle.model`).

**Compiled update.** `AdaptiveFiniteTimeESO.update` runs `_fteso_kernel` (numba) over the batch
flattened to B rows, with the parameters broadcast at ``reset`` to (B, n) or (B,) arrays and the
state updated in place. It performs the operations of the NumPy formulation
`AdaptiveFiniteTimeESO._update_reference` in the same order, with NumPy's own summation orders
and power fast paths (`auvftc.kernel_ops`), so both give the same numbers
(tests/observers/test_fteso_kernel.py). The reference runs instead for inputs the kernel does
not cover (a leading shape other than () or the batch's, arrays with the batch axis innermost,
parameters that do not broadcast).
"""

from __future__ import annotations

from typing import Annotated, Literal

import numba as nb
import numpy as np

from ..controllers.sliding.switching import sig, sig_layer_scalar
from ..kernel_ops import batch_rows, dot, dot_row, minimum
from ..parameters import PerRun, number, per_dof
from ..rotations import _j_apply_row, _wrap_scalar, body_to_inertial, wrap_angle
from ..vehicle.kernel import inertial_row, inertial_scratch
from ..vehicle.model import VehicleModel
from .base import Estimate, nominal_acceleration

__all__ = ["AdaptiveFiniteTimeESO", "sig", "gain_conditions", "adaptive_gains", "TABLE1_A"]

#: Table 1 of seed 004: A = 0.1 diag(0.01, 0.1, 1.2, 0.8, 1.9, 0.5) on the six DOFs.
TABLE1_A = (0.001, 0.01, 0.12, 0.08, 0.19, 0.05)


def gain_conditions(beta1, C1, C2, C3, C4) -> dict[str, np.ndarray]:
    """Margins of the gain conditions (28a)–(28d) (signs restored).

    Returns the left side minus the right side of each; the conditions hold when
    ``a > 0``, ``b == 0``, ``c > 0`` and ``d > 0``:

    * (a) 4β1²C2²C3(C1² − C3) + 2β1C2²C3² − ¼C2²C3² + β1C1²C2²(C1² − C1C2) > 0
    * (b) C3 = C1C2
    * (c) (2C3 + C1²)β1 > C3
    * (d) C4(C1 − ½C2) > (3/2 C2 − C1)C2²

    Table 1 (β1 = 0.7, C = 1, 1.2, 1.2, 3): a = 1.5057, b = 0, c = 1.18, d = 0.048.
    """
    b1, c1, c2, c3, c4 = (np.asarray(v, dtype=float) for v in (beta1, C1, C2, C3, C4))
    a = (
        4 * b1**2 * c2**2 * c3 * (c1**2 - c3)
        + 2 * b1 * c2**2 * c3**2
        - 0.25 * c2**2 * c3**2
        + b1 * c1**2 * c2**2 * (c1**2 - c1 * c2)
    )
    return {
        "a": a,
        "b": c3 - c1 * c2,
        "c": (2 * c3 + c1**2) * b1 - c3,
        "d": c4 * (c1 - 0.5 * c2) - (1.5 * c2 - c1) * c2**2,
    }


def adaptive_gains(R, C1, C2, C3, C4, scaling: str = "printed") -> tuple[np.ndarray, ...]:
    """ρ1 … ρ5 of eq. (27) for the adaptive gain R (broadcasting).

    ``"printed"`` (seed text): ρ1 = C1R, ρ2 = C2R, ρ3 = C3R, ρ4 = C4R^(3/2), ρ5 = C4R².
    ``"proof"`` (note G12, the scaling for which the proof's eq. (32) holds):
    ρ1 = C1R, ρ2 = C2R, ρ3 = C3R², ρ4 = C3R², ρ5 = C4R².
    """
    R = np.asarray(R, dtype=float)
    if scaling == "printed":
        return C1 * R, C2 * R, C3 * R, C4 * R**1.5, C4 * R**2
    if scaling == "proof":
        return C1 * R, C2 * R, C3 * R**2, C3 * R**2, C4 * R**2
    raise ValueError(f"gain_scaling: must be 'printed' or 'proof', got {scaling!r}")


def _positive(name: str, value, *, strict: bool = True) -> np.ndarray:
    """A read-only array of a number (> 0, or ≥ 0 without `strict`), or of per-run numbers."""
    a = np.array(number(name, value, **({"gt": 0.0} if strict else {"ge": 0.0})), dtype=float)
    a.setflags(write=False)
    return a


# ----------------------------------------------------------------------------- compiled update


@nb.njit(cache=True, inline="always")
def _row(x, b):
    # row b of an input with 1 (shared) or B rows
    return x[b] if x.shape[0] > 1 else x[0]


@nb.njit(cache=True)
def _fteso_kernel(y, u, h, flags, fast, dofs, active, angle, A, C1, C2, C3, C4, b1, b2, k, eps0, R_max, delta,
                  veh, M_inv, Bthr, x1, y_sel, x2, z1, z2, R, e1, adapting, eta_meas, eta_dot, ws, iws):
    """One `AdaptiveFiniteTimeESO.update` for rows b < B (the compiled twin of ``_update_reference``).

    y (B or 1, 12 or 6) the measurement, u (B or 1, m) the held command, h > 0 or 0 the elapsed
    time; parameters A, δ (B, n) and the per-run C₁…C₄, β₁, β₂, k, ε₀, R_max (B,); the state
    x1, y_sel, x2, ẑ1, ẑ2, e1 (B, n), R and the adaptation flag (B,) updated in place, the
    measured pose (B, 6) and the velocity estimate η̇̂ (B, 6) written. ``flags`` = (velocity
    measured, difference velocity, proof scaling, R capped, strided, B strided): strided = the
    reference's batched DOF-subset arrays have the batch axis innermost, B strided = the thruster
    matrix is not C-ordered; np.einsum then adds left to right (`kernel_ops.dot_row`).
    ``fast``: the size-1 flags of β₁, β₂ (`kernel_ops.power`).
    """
    measured, difference, proof, capped, seq, seq_B = flags[0], flags[1], flags[2], flags[3], flags[4], flags[5]
    fast1, fast2 = fast[0], fast[1]
    M, D_L, D_Q, W, Bf, rg, rb = veh
    es, x1n, x2n, acc, e6, d6, nu6, o6, f6, body, Me, Ce, De, ge, CDs = ws
    Jinv, Jdot, C, X, Y, Dm, Rm, S, nuw, gw = iws
    n = dofs.shape[0]
    m = u.shape[1]
    for b in range(x1.shape[0]):
        yb = _row(y, b)
        # the measured pose (inactive channels zeroed), x2 = J(η)ν, the unwrapped x1 (_split, _unwrap)
        for j in range(6):
            e6[j] = yb[j] if active[j] else 0.0
        for i in range(n):
            es[i] = e6[dofs[i]]
            x1n[i] = x1[b, i] + _wrap_scalar(es[i] - y_sel[b, i]) if angle[i] else es[i]
        if measured:
            for j in range(6):
                nu6[j] = yb[6 + j] if active[j] else 0.0
            _j_apply_row(e6, nu6, o6, False)
            for i in range(n):
                x2n[i] = o6[dofs[i]]
        elif h <= 0.0:
            for i in range(n):
                x2n[i] = x2[b, i]
        if h > 0.0:
            # F + Ĝ sat(u) at the previous sample (observers.base.nominal_acceleration)
            for j in range(6):
                f6[j] = 0.0
                d6[j] = 0.0
            for i in range(n):
                f6[dofs[i]] = x1[b, i]
                d6[dofs[i]] = x2[b, i]
            inertial_row(f6, d6, M, D_L, D_Q, W, Bf, rg, rb, Me, Ce, De, ge, Jinv, Jdot, C, X, Y, Dm, Rm, S, nuw, gw)
            for i in range(n):
                for j in range(n):
                    CDs[i, j] = Ce[dofs[i], dofs[j]] + De[dofs[i], dofs[j]]
            for j in range(6):
                nu6[j] = 0.0
            for i in range(n):
                nu6[dofs[i]] = dot_row(CDs[i], x2[b], n, seq) + ge[dofs[i]]
            _j_apply_row(f6, nu6, o6, True)
            ub = _row(u, b)
            for j in range(6):
                body[j] = dot_row(Bthr[j], ub, m, seq_B) - o6[j]
            for j in range(6):
                nu6[j] = dot(M_inv[j], body, 6)
            _j_apply_row(f6, nu6, o6, False)
            for i in range(n):
                acc[i] = o6[dofs[i]]
            # ρ(R) (27), the injections φ1, φ2 (26) and one Euler step of (25)
            r = R[b]
            if proof:
                r2 = r * r
                rho1, rho2, rho3, rho4, rho5 = C1[b] * r, C2[b] * r, C3[b] * r2, C3[b] * r2, C4[b] * r2
            else:
                rho1, rho2, rho3, rho4, rho5 = C1[b] * r, C2[b] * r, C3[b] * r, C4[b] * r**1.5, C4[b] * (r * r)
            ss = 0.0
            for i in range(n):
                ei = e1[b, i]
                ss += ei * ei
                s1 = sig_layer_scalar(ei, b1[b], delta[b, i], fast1)
                phi1 = rho1 * s1 + rho2 * ei
                phi2 = rho3 * sig_layer_scalar(ei, b2[b], delta[b, i], fast2) + 0.5 * rho4 * s1 + rho5 * ei
                z1[b, i] = z1[b, i] + h * (acc[i] + A[b, i] * x2[b, i] - phi1 + z2[b, i])
                z2[b, i] = z2[b, i] - h * phi2
            ad = 1.0 if np.sqrt(ss) >= eps0[b] else 0.0
            r = r + h * k[b] * ad
            R[b] = minimum(r, R_max[b]) if capped else r
            adapting[b] = ad
            if difference:
                for i in range(n):
                    x2n[i] = (x1n[i] - x1[b, i]) / h
        # the new sample: e1 = ẑ1 − z1, the state, and the outputs
        for j in range(6):
            eta_meas[b, j] = e6[j]
            eta_dot[b, j] = 0.0
        for i in range(n):
            e1[b, i] = z1[b, i] - (x2n[i] + A[b, i] * x1n[i])
            x1[b, i] = x1n[i]
            y_sel[b, i] = es[i]
            x2[b, i] = x2n[i]
            eta_dot[b, dofs[i]] = z1[b, i] - A[b, i] * x1n[i]


class AdaptiveFiniteTimeESO:

    context = ("vehicle", "dt")  # build context (auvftc.contracts)
    r"""Adaptive finite-time ESO of seed 004 (eqs. 21–28), per active DOF, one adaptive gain R.

    Model (eq. 20, [seed]; the dot on J and the hat on M restored by the note, §1.3)::

        ẋ1 = x2,   ẋ2 = F(x1, x2) + J M̂⁻¹(τ_n + Δτ) + D,   D = J M̂⁻¹ N(x1, x2)

    with x1 = η, x2 = η̇ = Jν and F the nominal drift. The observer
    never forms F, J M̂⁻¹ or Δτ itself: F + J M̂⁻¹ B sat(u) is
    ``observers.base.nominal_acceleration(vehicle, η, η̇, sat(u))`` (from
    ``vehicle.inertial``). Equations, on the n active DOFs:

    * (21) z1 = x2 + A x1, A = diag(A_i) ≻ 0;  (23) extended state z2 = D, ż2 = g(t) = Ḋ.
    * (24) e1 = ẑ1 − z1,  e2 = ẑ2 − z2.
    * (25) dẑ1/dt = F1 + J M̂⁻¹ τ_n − φ1 + ẑ2,  dẑ2/dt = −φ2, with F1 + J M̂⁻¹ τ_n =
      F + A x2 + J M̂⁻¹(τ_n + Δτ̂) (eq. 22) and Δτ̂ = sat(τ_n) − τ_n ([recon]:
      the paper's Δτ = τ_υ − τ_c needs the faulted command, which the observer may not
      know), i.e. J M̂⁻¹(τ_n + Δτ̂) = Ĝ sat(u) with the u = sat(u_cmd) the loop passes.
    * (26) φ1i = ρ1 sig^β1(e1i) + ρ2 e1i,  φ2i = ρ3 sig^β2(e1i) + ½ρ4 sig^β1(e1i) + ρ5 e1i,
      2/3 < β1 < 1, β2 = 2β1 − 1 (derived, not a parameter). The seed's
      "sig^β1(e1)" in φ2i is read as e1i [recon].
    * (27) ρ(R) by `adaptive_gains` (``gain_scaling``: "printed" = seed text, "proof" =
      the note's G12 reconstruction ρ3 = ρ4 = C3R², ρ5 = C4R²);
      Ṙ = k if ‖e1‖ ≥ ε0, else 0 (Euclidean norm over the active DOFs, [recon] norm
      restored), R(0) = R0 > 0.
    * (28) gain conditions on β1, C1…C4 (see `gain_conditions`), checked at
      construction unless ``check_conditions=False``.

    **What Estimate.disturbance is** (``disturbance_kind = "lumped_acceleration"``):
    ẑ2 estimates z2 = η̈ − F − Ĝ sat(u), which is exactly H of observers.base
    (η̈ = f̂ + Ĝ sat(u) + H). For seed 004 (generalised-force actuation, B = I, τ_n = u)
    the paper's D = J M̂⁻¹ N relates to it by H = D + J M̂⁻¹(Δτ − Δτ̂) =
    D + J M̂⁻¹(sat(Φ(τ_n)) − Φ(τ_n) − sat(τ_n) + τ_n), Φ the thruster fault (eq. 4);
    H = D whenever the faulted command does not saturate differently from τ_n
    (in particular without faults). Units m/s² and rad/s² (η-acceleration level).

    **Measurements.** The paper's observer uses the measured velocity x2 (eq. 21; the
     uses the true state). ``velocity``:

    * ``"measured"`` (default, the paper): y has shape (..., 12) = [η, ν] (the sensor
      vector layout, ν in the body frame) and x2 = J(η)ν. The instance then declares
      ``measures = "state"``, so `simulation.run_loop` passes it the measured [η_m, ν_m]
      (and gives the controller the measured state plus ẑ2); the scenario needs
      velocity sensors (DVL, gyro). A (..., 6) y raises ValueError.
    * ``"difference"`` (departure, stop-gap for pose-only feedback): x2 is the backward
      difference of the (unwrapped) measured pose over the elapsed time h, and 0 at
      reset (the initial velocity is then assumed zero). y may be (..., 6) or (..., 12)
      (ν ignored). This delays x2 by h/2 and amplifies pose noise by ~√2/h.
      ``measures = "pose"``: the loop passes the pose and the controller uses η̇̂.

    **Discrete time**: one forward-Euler step of (25) and (27) per call
    over the elapsed time h = t − t_last, evaluated at the previous sample (x1, x2,
    e1, ẑ2, R there) with the command u that was held over the interval; then e1 is
    refreshed with the new measurement. ``update`` at h = 0 (the loop's first call)
    does not advance the state. Near e1 = 0 the Euler step of sig^β1 (infinite slope at 0) has
    a limit cycle of order (h ρ1)^(1/(1−β1)) (≈ 2e-7 at h = 0.01 s, R = 1; 5e-5 at h = 0.05 s,
    above Table 1's ε0 = 1e-5, so R then keeps growing); in ẑ2 it shows as chatter (ODIN
    closed loop at h = 0.05 s: ≈ 0.006 m/s² after 20 s, 0.018 after 60 s as R grows), which
    ``sig_delta`` ≈ 3e-3 removes (h = 0.02 s: ten times smaller without it). Angles: the observer integrates an internally
    unwrapped pose (increments of the measured angles are wrapped with
    `rotations.wrap_angle`), so a 2π jump in a measured angle never excites it.

    **Initialisation** (note G13 [recon]): ẑ1(t0) = z1(t0) (e1 = 0), ẑ2(t0) = 0, R = R0.

    **Outputs.** ``eta`` is the measured pose (the FTESO estimates no pose);
    ``eta_dot`` = ẑ1 − A x1 = x2 + e1, the observer's velocity estimate;
    ``disturbance`` = ẑ2 (..., n); ``output_error`` = e1 = ẑ1 − z1 (..., n), the
    injection error of this observer's measured output z1 (η̂ − y would be ≡ 0).

    **Departures / additions** (all off by default): ``sig_delta`` > 0 linearises
    sig^β on |e| < δ (see `sig`; the paper's sig^β is continuous and needs no boundary
    layer, and sig^β(0) = 0 is exact without it); ``R_max`` caps R. The paper's R grows
    without bound while ‖e1‖ ≥ ε0, and with ε0 = 1e-5 discretisation alone keeps it
    growing; forward Euler of the linear part is stable only
    while h·R ≲ 0.4 (printed gains, Table 1 C's), so long runs at a coarse period need
    a cap. There is no oracle Δτ option (it needs fault knowledge, docs/concepts/data-flow.md).

    Parameters (defaults: Table 1): ``A`` (scalar or n values; None = Table
    1's diag on the active DOFs), ``C1``…``C4``, ``beta1``, ``k`` (Ṙ rate), ``eps0``
    (ε0), ``R0`` (R(0), note G13). Gains may carry leading batch dimensions
    (A (..., n), the scalars (...)), which broadcast against the state batch.
    """

    disturbance_kind = "lumped_acceleration"

    def __init__(
        self,
        vehicle: VehicleModel,
        dt: float,
        A: Annotated[float | list[float] | None, PerRun()] = None,
        C1: Annotated[float, PerRun(0)] = 1.0,
        C2: Annotated[float, PerRun(0)] = 1.2,
        C3: Annotated[float, PerRun(0)] = 1.2,
        C4: Annotated[float, PerRun(0)] = 3.0,
        beta1: Annotated[float, PerRun(0)] = 0.7,
        k: Annotated[float, PerRun(0)] = 0.09,
        eps0: Annotated[float, PerRun(0)] = 1e-5,
        R0: Annotated[float, PerRun(0)] = 1.0,
        gain_scaling: Literal["printed", "proof"] = "printed",
        velocity: Literal["measured", "difference"] = "measured",
        sig_delta: Annotated[float, PerRun()] = 0.0,
        R_max: Annotated[float | None, PerRun(0)] = None,
        check_conditions: bool = True,
    ):
        self.vehicle = vehicle
        n = vehicle.n
        self.dt = float(_positive("dt", dt))
        if A is None:
            A = [TABLE1_A[i] for i in vehicle.dofs]
        A_arr = per_dof("A", A, n, gt=0.0)  # (n,), or per run (B, n)
        A_arr.setflags(write=False)
        self.A = A_arr
        self.C1, self.C2, self.C3, self.C4 = (_positive(nm, v) for nm, v in (("C1", C1), ("C2", C2), ("C3", C3), ("C4", C4)))
        self.beta1 = _positive("beta1", beta1)
        if np.any(self.beta1 <= 2.0 / 3.0) or np.any(self.beta1 >= 1.0):
            raise ValueError(f"beta1: must satisfy 2/3 < beta1 < 1 (eq. 26), got {self.beta1.tolist()}")
        self.beta2 = 2.0 * self.beta1 - 1.0
        self.k = _positive("k", k)
        self.eps0 = _positive("eps0", eps0)
        self.R0 = _positive("R0", R0)
        if gain_scaling not in ("printed", "proof"):
            raise ValueError(f"gain_scaling: must be 'printed' or 'proof', got {gain_scaling!r}")
        self.gain_scaling = gain_scaling
        if velocity not in ("measured", "difference"):
            raise ValueError(f"velocity: must be 'measured' or 'difference', got {velocity!r}")
        self.velocity = velocity
        #: what `simulation.run_loop` must pass as y: [η, ν] ("state") or η ("pose")
        self.measures = "state" if velocity == "measured" else "pose"
        self.sig_delta = number("sig_delta", sig_delta, ge=0.0)  # a number, or per run (B, 1)
        if R_max is not None:
            R_max = _positive("R_max", R_max)
            if np.any(R_max < self.R0):
                raise ValueError(f"R_max: must be >= R0 ({self.R0.tolist()}), got {R_max.tolist()}")
        self.R_max = R_max
        self.check_conditions = bool(check_conditions)
        if self.check_conditions:
            self._check_conditions()
        # per-run scalars with a trailing axis, to multiply (..., n) arrays
        self._c = tuple(np.asarray(c)[..., None] for c in (self.C1, self.C2, self.C3, self.C4))
        self._b1 = np.asarray(self.beta1)[..., None]
        self._b2 = np.asarray(self.beta2)[..., None]
        self._angles = vehicle.angle_index
        self._dofs = vehicle.dofs_index
        self._active = np.zeros(6, dtype=bool)
        self._active[list(vehicle.dofs)] = True
        self._state: dict[str, np.ndarray] | None = None
        self._t_last: float | None = None

    def _check_conditions(self) -> None:
        m = gain_conditions(self.beta1, self.C1, self.C2, self.C3, self.C4)
        if not np.allclose(self.C3, self.C1 * self.C2, rtol=1e-9, atol=0.0):
            raise ValueError(
                f"C3: condition (28b) C3 = C1·C2 violated (C3 = {self.C3.tolist()}, C1·C2 = {(self.C1 * self.C2).tolist()}); "
                "pass check_conditions=False to use such gains anyway"
            )
        for key, label, expr in (
            ("a", "C1, C2, C3, beta1", "4β1²C2²C3(C1² − C3) + 2β1C2²C3² − ¼C2²C3² + β1C1²C2²(C1² − C1C2) > 0"),
            ("c", "beta1, C1, C3", "(2C3 + C1²)β1 > C3"),
            ("d", "C4", "C4(C1 − ½C2) > (3/2 C2 − C1)C2²"),
        ):
            if np.any(m[key] <= 0):
                raise ValueError(
                    f"{label}: condition (28{key}) {expr} violated (margin {np.asarray(m[key]).tolist()}); "
                    "pass check_conditions=False to use such gains anyway"
                )

    # ------------------------------------------------------------------ measurements
    def _split(self, y) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        """Masked measured pose (..., 6), its active part (..., n) and, if measured, x2 = J(η)ν (..., n)."""
        y = np.asarray(y, dtype=float)
        if y.ndim == 0 or y.shape[-1] not in (6, 12):
            raise ValueError(f"y: expected the pose (..., 6) or [η, ν] (..., 12), got shape {y.shape}")
        eta = np.where(self._active, y[..., :6], 0.0)  # unmeasured inactive channels may be NaN
        eta_sel = eta[..., self._dofs]
        if self.velocity == "difference":
            return eta, eta_sel, None
        if y.shape[-1] != 12:
            raise ValueError(
                "y: velocity='measured' (the paper's FTESO uses the measured η̇ = Jν) needs y = [η, ν] of shape "
                f"(..., 12), got {y.shape}; with pose-only feedback use velocity='difference'"
            )
        nu = np.where(self._active, y[..., 6:], 0.0)
        return eta, eta_sel, body_to_inertial(eta, nu)[..., self._dofs]

    def _unwrap(self, eta_sel: np.ndarray) -> np.ndarray:
        """The measured pose on the active DOFs, angles continued from the last sample."""
        if not self._angles.size:
            return eta_sel
        st = self._state
        ia = self._angles
        x1 = eta_sel.copy()
        x1[..., ia] = st["x1"][..., ia] + wrap_angle(eta_sel[..., ia] - st["y_sel"][..., ia])
        return x1

    def _full(self, a: np.ndarray) -> np.ndarray:
        """a broadcast to the state shape (a fresh array)."""
        shp = self._state["x1"].shape
        return a.copy() if a.shape == shp else np.broadcast_to(a, shp).copy()

    # ------------------------------------------------------------------ contract
    def reset(self, t0: float, y0: np.ndarray) -> None:
        eta, x1, x2 = self._split(y0)
        batch = np.broadcast_shapes(x1.shape[:-1], self.A.shape[:-1], self.R0.shape, self.k.shape, self.eps0.shape,
                                    self.C1.shape, self.C2.shape, self.C3.shape, self.C4.shape, self.beta1.shape)
        shp = batch + (self.vehicle.n,)
        x1 = np.broadcast_to(x1, shp).copy()
        x2 = np.zeros(shp) if x2 is None else np.broadcast_to(x2, shp).copy()
        z1 = x2 + self.A * x1
        self._state = {
            "x1": x1,
            "y_sel": x1.copy(),
            "x2": x2,
            "z1_hat": z1,
            "z2_hat": np.zeros(shp),
            "R": np.broadcast_to(self.R0, batch).astype(float).copy(),
            "e1": np.zeros(shp),
            "adapting": np.zeros(batch),
        }
        self._eta_meas = np.broadcast_to(eta, batch + (6,)).copy()
        self._t_last = float(t0)
        self._kernel_setup(batch)

    def update(self, t: float, y: np.ndarray, u: np.ndarray) -> Estimate:
        if self._state is None:
            raise RuntimeError("AdaptiveFiniteTimeESO.update called before reset")
        h = float(t) - self._t_last
        if h < 0:
            raise ValueError(f"t: time went backwards (t = {t}, last update at {self._t_last})")
        if getattr(self, "_kernel", None) is not None:
            est = self._update_kernel(t, h, y, u)
            if est is not None:
                return est
        est = self._update_reference(t, y, u)
        self._kviews = None  # the reference path replaced the state arrays: rebind them before the next compiled update
        return est

    # ------------------------------------------------------------------ compiled path
    def _kernel_setup(self, batch: tuple[int, ...]) -> None:
        """Parameters broadcast to the batch, and workspaces, of `_fteso_kernel` (at reset).

        A and the boundary layer δ (used on (..., n)) become (B, n), the per-run scalars C1…C4,
        β1, β2, k, ε0, R_max (B,), whether each was a scalar or carried the batch. A parameter
        that does not broadcast leaves the observer on the reference path.
        """
        self._kernel = None
        self._kviews = None
        v = self.vehicle
        n = v.n
        B = int(np.prod(batch, dtype=int))

        def dof(p):
            return np.ascontiguousarray(np.broadcast_to(np.asarray(p, dtype=float), batch + (n,))).reshape(B, n)

        def run(p):
            return np.ascontiguousarray(np.broadcast_to(np.asarray(p, dtype=float), batch)).reshape(B)

        try:
            params = (dof(self.A), *(run(c) for c in (self.C1, self.C2, self.C3, self.C4, self.beta1, self.beta2,
                                                         self.k, self.eps0)),
                      run(0.0 if self.R_max is None else self.R_max), dof(self.sig_delta))
        except ValueError:
            return
        active = np.zeros(6, dtype=bool)
        active[list(v.dofs)] = True
        angle = np.zeros(n, dtype=bool)
        angle[self._angles] = True
        probe = v.inertial(np.zeros(batch + (6,)), np.zeros(batch + (6,)))  # the layout the reference's einsum sees
        Bthr = np.asarray(v.thrusters.B, dtype=float)
        self._kflags = (self.velocity == "measured", self.velocity == "difference", self.gain_scaling == "proof",
                        self.R_max is not None, not probe.M.flags.c_contiguous, Bthr.strides[-1] != Bthr.itemsize)
        self._kparams = ((self._b1.size == 1, self._b2.size == 1), self._dofs.astype(np.int64), active, angle, *params,
                         (v._mass_sym, v.D_L, v.D_Q, v._W_float, v._B_float, v.r_g, v.r_b), v.M_inv,
                         np.ascontiguousarray(Bthr))
        self._kbatch, self._kB = batch, B
        self._keta_dot = np.zeros((B, 6))
        self._keta_dot_v = self._keta_dot.reshape(batch + (6,))
        self._kws = (np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(6), np.zeros(6), np.zeros(6), np.zeros(6),
                     np.zeros(6), np.zeros(6), np.zeros((6, 6)), np.zeros((6, 6)), np.zeros((6, 6)), np.zeros(6), np.zeros((n, n)))
        self._kiws = inertial_scratch()
        self._kernel = _fteso_kernel

    def _bind(self) -> None:
        """(B, ...) views of the state arrays, which the kernel updates in place."""
        st, B = self._state, self._kB
        for key in ("x1", "y_sel", "x2", "z1_hat", "z2_hat", "R", "e1", "adapting"):
            a = st[key]
            if not (a.flags.c_contiguous and a.flags.writeable and a.dtype == np.float64):
                st[key] = a = np.array(a, dtype=float)
        em = self._eta_meas
        if not (em.flags.c_contiguous and em.flags.writeable and em.dtype == np.float64
                and em.shape == self._kbatch + (6,)):
            self._eta_meas = em = np.array(np.broadcast_to(em, self._kbatch + (6,)), dtype=float)
        n = self.vehicle.n
        self._kviews = tuple(st[k].reshape(B, n) for k in ("x1", "y_sel", "x2", "z1_hat", "z2_hat")) + (
            st["R"].reshape(B), st["e1"].reshape(B, n), st["adapting"].reshape(B), em.reshape(B, 6), self._keta_dot)

    def _rows(self, x, width: int):
        """x (..., width) as kernel rows, or None: the reference path (`kernel_ops.batch_rows`)."""
        return batch_rows(x, width, self._kbatch)

    def _update_kernel(self, t: float, h: float, y, u) -> Estimate | None:
        """The compiled update (same results as `_update_reference`); None if the inputs are not covered."""
        y = np.asarray(y, dtype=float)
        u = np.asarray(u, dtype=float)
        width = y.shape[-1] if y.ndim else 0
        if width not in (6, 12) or (self.velocity == "measured" and width != 12):
            return None  # the reference path says what is wrong
        y2, u2 = self._rows(y, width), self._rows(u, self.vehicle.m)
        if y2 is None or u2 is None:
            return None
        if self._kviews is None:
            self._bind()
        self._kernel(y2, u2, h, self._kflags, *self._kparams, *self._kviews, self._kws, self._kiws)
        self._t_last = float(t)
        st = self._state
        return Estimate(self._eta_meas.copy(), self._keta_dot_v.copy(), st["z2_hat"].copy(), st["e1"].copy())

    def _update_reference(self, t: float, y: np.ndarray, u: np.ndarray) -> Estimate:
        """The NumPy formulation of one update (the reference of the compiled `_fteso_kernel`)."""
        if self._state is None:
            raise RuntimeError("AdaptiveFiniteTimeESO.update called before reset")
        st = self._state
        h = float(t) - self._t_last
        if h < 0:
            raise ValueError(f"t: time went backwards (t = {t}, last update at {self._t_last})")
        eta, eta_sel, x2_meas = self._split(y)
        v = self.vehicle
        x1_new = self._full(self._unwrap(eta_sel))
        if h > 0:
            x1, x2, e1, R = st["x1"], st["x2"], st["e1"], st["R"]
            acc = nominal_acceleration(v, v.embed(x1), v.embed(x2), np.asarray(u, dtype=float))
            rho1, rho2, rho3, rho4, rho5 = adaptive_gains(R[..., None], *self._c, scaling=self.gain_scaling)
            s1 = sig(e1, self._b1, self.sig_delta)
            phi1 = rho1 * s1 + rho2 * e1
            phi2 = rho3 * sig(e1, self._b2, self.sig_delta) + 0.5 * rho4 * s1 + rho5 * e1
            z1_hat = st["z1_hat"] + h * (acc + self.A * x2 - phi1 + st["z2_hat"])
            z2_hat = st["z2_hat"] - h * phi2
            adapting = (np.sqrt(np.sum(e1 * e1, axis=-1)) >= self.eps0).astype(float)
            R = R + h * self.k * adapting
            if self.R_max is not None:
                R = np.minimum(R, self.R_max)
            x2_new = (x1_new - x1) / h if x2_meas is None else self._full(x2_meas)
            st.update(z1_hat=z1_hat, z2_hat=z2_hat, R=R, adapting=adapting)
        else:
            x2_new = st["x2"] if x2_meas is None else self._full(x2_meas)
        e1 = st["z1_hat"] - (x2_new + self.A * x1_new)
        st.update(x1=x1_new, y_sel=self._full(eta_sel), x2=x2_new, e1=e1)
        self._eta_meas = eta if eta.shape[:-1] == x1_new.shape[:-1] else np.broadcast_to(eta, x1_new.shape[:-1] + (6,)).copy()
        self._t_last = float(t)
        return Estimate(self._eta_meas.copy(), v.embed(st["z1_hat"] - self.A * x1_new), st["z2_hat"].copy(), e1.copy())

    @property
    def diagnostics(self) -> dict[str, np.ndarray]:
        """R (...), ‖e1‖ (...), the adaptation flag of the last step (...), e1 and ẑ1 (..., n)."""
        if self._state is None:
            return {}
        st = self._state
        return {
            "R": st["R"].copy(),
            "e1_norm": np.linalg.norm(st["e1"], axis=-1),
            "adapting": st["adapting"].copy(),
            "e1": st["e1"].copy(),
            "z1_hat": st["z1_hat"].copy(),
        }
