"""Recurrent-neural-network sliding-mode controllers of seeds 000 and 001 (model inversion u = G⁺(η̈_cmd − F̂)).

Both are compositions of the sliding-mode parts (`controllers.sliding`) and the recurrent
network (`controllers.rnn`):

* **reference** η_R — the second-order reference model η̈_R = ω_n²(η_d − η_R) − 2ζω_n η̇_R
  (001 eq. 21; 000 §5.5 [001]; ω_n = 3, ζ = 0.8) filtering ``ref.eta`` inside the
  controller (the shared `references.ReferenceModel`, exact first-order-hold
  discretisation), started at the first measured pose with η̇_R(0) = 0 ([PH]
  (46)); optionally **saturation-aware** (000 §5.5, the note's [PH]): the
  term G(η)(sat(u) − u) of the previous command is added to η̈_R. The system is linear, so
  η_R = η_R,plain + δ with δ̈ = −ω_n²δ − 2ζω_n δ̇ + G(η)(sat(u) − u), δ(0) = δ̇(0) = 0,
  advanced by forward Euler once per period: when nothing saturates, δ ≡ 0 and η_R is
  exactly the plain reference model.
* **surface** — `IntegralSurface` (000 eq. 26 = 001 eq. 24): s = ê̇ + 2Λe + Λ²∫e on
  e = η − η_R, ê̇ = η̇̂ − η̇_R (η̇̂ is the observer's estimate, eq. 27 / 25, in observer
  mode); the integral is advanced before s is formed (000 recipe §10 step 5).
* **reaching law** — ṡ* = −k s (000 eq. 28, `ConstantExponential` with no switching
  gain) or −k sig^{5/7}(s) (001 eq. 28 [recon], `PowerRate`).
* **model inversion** — η̈_cmd = η̈_R − Λ²e − 2Λê̇ + ṡ* (`equivalent_acceleration`; the
  papers' η̈_R + Λ²e + 2Λê̇ + k s in their sign), then u = G(η)⁺(η̈_cmd − F̂) (000 eq. 29,
  001 eq. 28) with G = M̂_η⁻¹J⁻ᵀB. G⁺ = Gᵀ(GGᵀ)⁻¹ = B⁺ M̂ J⁻¹ = B⁺ J_sᵀ M̂_η, computed as
  the nominal M̂_η (`vehicle.inertial`, the one source), `body_force_from_inertial`, and the
  Moore–Penrose `Allocator` (a weighted right inverse of G with ``allocation_weights``).
  The whole drift is the estimate F̂: the nominal C_η, D_η, g_η are not used (the papers:
  "M_η is known while F is unknown").
* **estimate of the drift** F̂ = F̂₁ + Ψ̂: F̂₁ = the recurrent network's output (000 eq. 8,
  001 eq. 6) and Ψ̂ the robust term; exposed as `lumped_estimate` for the observers whose
  update() takes ``lumped`` (000 eq. 17b, 001 eq. 9; `simulation.observe`).

**Sign convention.** The papers use e = η_R − η; here e = η − η_R (`tracking_errors`),
so s = −s_paper. The network and robust-gain laws are written in the papers' sign
(`controllers.rnn`) and receive s_paper = −s; ĥ is the papers' quantity (ĥ ≤ 0) and
Ψ̂ = ĥ ∘ s_paper = −ĥ ∘ s.

Safeguards (departures, off by default — the papers have none; a [CHK] check and a
001 §4 [check] found the loop diverges under ±300 N saturation without them). On ODIN with
±300 N (the reference model alone asks for ≈ 3.5 kN at start-up): seed 000's loop with the
saturation-aware reference stays bounded without any of them (without that reference it
diverges within 0.5 s); seed 001's loop (no saturation-aware reference) needs
``freeze_under_saturation="all"`` — freezing ĥ alone still lets the weights wind up.

* ``freeze_under_saturation``: "robust" freezes ĥ, "all" freezes ĥ and the network weights,
  in every period whose command u saturates at least one thruster (per run).
* ``h_leakage`` σ_h ≥ 0: σ-modification ĥ̇ = law − σ_h ĥ (ĥ decays back towards 0).
* ``h_bound`` h̄: projection ĥ ∈ [−h̄, 0] (000 reading (b), 001) or [−h̄, h̄] (000 reading (a)).
* ``observer_feed``: what `lumped_estimate` carries, "full" F̂ = F̂₁ + Ψ̂ or "network" F̂₁ only.

All internal states (∫e, δ, network weights and context, ĥ) are advanced once per control
period by forward Euler; the reference model by its exact discretisation. Per step the
network and ĥ laws use the s of that step and the pass that produced F̂₁, then the context
(Q̄, ȳ) becomes that pass's (Q, F̂₁) (000 recipe §10 steps 10–11).

Diagnostics (logged every period): ``s`` (this package's sign), ``h_hat`` (the ĥ used in the
step), ``F_hat`` (F̂₁ + Ψ̂), ``F_hat_network`` (F̂₁), ``eta_R`` (active DOFs), ``delta_R`` (the
saturation correction δ of η_R), ``saturated`` (1 if the command saturated a thruster) and
the Frobenius norms ``norm_W``, ``norm_alpha``, ``norm_beta``, ``norm_gamma``.

Compiled step: `step` runs `controllers.rnn_smc_kernel.rnn_smc_step` (numba) over the states
and the parameters broadcast to (B, ·) at `reset`, after the reference model; the NumPy
implementation is `_step_reference`, which also takes any step whose inputs do not fit the
batch of `reset`. Both give the same commands, states and diagnostics.

Nominal model: only the nominal inertia M̂_η of the current-free inertial model (the drift,
current included, is the network's estimate F̂), as its papers write. Only the true plant
uses Fossen's relative-motion model (`auvftc.vehicle.model`).
"""

from __future__ import annotations

from types import SimpleNamespace
from typing import Annotated, Literal

import numpy as np

from ..parameters import PerRun, number
from ..actuators import Allocator
from ..observers.base import input_gain
from ..references import ReferenceModel, RefSample
from ..rotations import wrap_angle
from ..vehicle.model import VehicleModel
from .base import body_force_from_inertial, gain, tracking_errors
from .rnn import RecurrentNetwork, check_rate, gradient_weight_laws, taylor_weight_laws, robust_gain_rate, robust_gain_rate_fractional
from . import rnn_smc_kernel as _kern
from .rnn import RNNWeights
from .sliding import ConstantExponential, IntegralSurface, PowerRate, Saturation, Sign, equivalent_acceleration

__all__ = ["RNNModelInversionSMC", "RNNIntegralSMC"]

NNInput = Literal["attitude_velocity", "pose_velocity"]
AngleInput = Literal["wrapped", "sin_cos"]
Freeze = Literal["none", "robust", "all"]
Feed = Literal["full", "network"]


def _scalar(value, name: str, *, positive: bool = False) -> np.ndarray:
    """A scalar gain (batch dims allowed), finite and ≥ 0 (> 0)."""
    a = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(a)) or np.any(a < 0) or (positive and np.any(a == 0)):
        raise ValueError(f"{name}: must be finite and {'> 0' if positive else '≥ 0'}, got {a.tolist()}")
    return a


class _ReferenceStates:
    """η_R of the controllers: the reference model of ref.eta plus the saturation correction δ (module docstring).

    The `ReferenceModel` runs on a clock counted in control periods, τ = (t − t0)/dt
    (rounded to the integer when within 1e-6 of it), with ω_n dt in place of ω_n: the same
    linear system in rescaled time (η̇ = dη/dτ / dt, η̈ = d²η/dτ² / dt²), whose transition
    matrix is then computed once (every step is exactly Δτ = 1) instead of at every
    round-off variation of t_k − t_{k−1}. Irregular call times remain exact (one expm each).
    """

    def __init__(self, vehicle: VehicleModel, dt: float, omega_n: np.ndarray, zeta: np.ndarray, filtered: bool, aware: bool):
        self.vehicle = vehicle
        self.dt = dt
        self.omega_n, self.zeta = omega_n, zeta  # (..., n)
        self.filtered, self.aware = filtered, aware
        self._latest = None
        self._model = None

    def _inner(self, tau):
        return self._latest

    def _six(self, x: np.ndarray) -> np.ndarray:
        out = np.ones(x.shape[:-1] + (6,))
        out[..., self.vehicle.dofs_index] = x
        return out

    def _clock(self, t: float) -> float:
        tau = (float(t) - self.t0) / self.dt
        k = round(tau)
        return float(k) if abs(tau - k) < 1e-6 else tau

    def reset(self, t0: float, feedback, ref) -> None:
        v = self.vehicle
        self._latest = ref
        self.t0 = float(t0)
        if self.filtered:
            # start at the measured pose (angles on the reference's 2π branch), at rest
            eta0 = np.array(np.broadcast_to(ref.eta, np.broadcast_shapes(np.shape(ref.eta), np.shape(feedback.eta))), dtype=float)
            start = np.array(v.select(np.asarray(feedback.eta, dtype=float)))
            ang = v.angle_index
            if ang.size:
                r_ang = v.select(np.asarray(ref.eta, dtype=float))[..., ang]
                start[..., ang] = r_ang + wrap_angle(start[..., ang] - r_ang)
            eta0[..., v.dofs_index] = start
            self._model = ReferenceModel(self._inner, self._six(self.omega_n * self.dt), self._six(self.zeta), eta0=eta0, t0=0.0)
        batch = np.broadcast_shapes(np.shape(feedback.eta)[:-1], self.omega_n.shape[:-1], self.zeta.shape[:-1])
        self.delta = np.zeros(batch + (v.n,))
        self.delta_dot = np.zeros(batch + (v.n,))
        self.a_defect = np.zeros(batch + (v.n,))
        self._active = False
        self.t = float(t0)

    def __call__(self, t: float, ref) -> RefSample:
        v = self.vehicle
        h = float(t) - self.t
        w, z = self.omega_n, self.zeta
        if h > 0 and self.aware and (self._active or np.any(self.a_defect)):
            # (skipped while δ = δ̇ = 0 and nothing saturated: the Euler step would give zeros)
            acc = -w * w * self.delta - 2.0 * z * w * self.delta_dot + self.a_defect
            self.delta, self.delta_dot = self.delta + h * self.delta_dot, self.delta_dot + h * acc
            self._active = bool(np.any(self.delta) or np.any(self.delta_dot))
        self.t = float(t)
        self._latest = ref
        if self.filtered:
            r = self._model(self._clock(t))
            base = RefSample(r.eta, r.eta_dot / self.dt, r.eta_ddot / self.dt**2)
        else:
            base = ref
        if not self.aware:
            return base
        dd = -w * w * self.delta - 2.0 * z * w * self.delta_dot + self.a_defect
        return RefSample(base.eta + v.embed(self.delta), base.eta_dot + v.embed(self.delta_dot), base.eta_ddot + v.embed(dd))

    def record(self, eta: np.ndarray, u: np.ndarray, u_sat: np.ndarray) -> None:
        """Store G(η)(sat(u) − u) of this period's command for the next period (000 §5.5 [PH])."""
        if not self.aware:
            return
        if np.array_equal(u_sat, u):
            self.a_defect = np.zeros(self.a_defect.shape)
        else:
            self.a_defect = np.einsum("...ij,...j->...i", input_gain(self.vehicle, eta), u_sat - u)


class _RNNSMC:
    """Shared machinery of the two controllers (see the module docstring)."""

    context = ("vehicle", "dt")  # build context (auvftc.contracts)
    provides_lumped_estimate = True  # `lumped_estimate` feeds the 000/001 observers

    _law = None  # "gradient" | "taylor": the output-weight law (controllers.rnn)
    #: logs the reference it tracks, η_R (diagnostic ``eta_R``): metrics can measure e = η − η_R
    has_reference_model = True

    def _setup(self, vehicle, dt, Lambda, reaching, rates, n_hidden, weight_seed, nn_input, angle_input,
               omega_n, zeta, reference_model, saturation_aware, freeze_under_saturation, h_leakage, h_bound,
               observer_feed, allocation_weights):
        if not isinstance(vehicle, VehicleModel):
            raise TypeError("controller.vehicle: must be a VehicleModel (the nominal model)")
        self.vehicle = vehicle
        self.dt = float(_scalar(dt, "controller.dt", positive=True))
        n = vehicle.n
        self.Lambda = gain(Lambda, n, "controller.Lambda")
        if np.any(self.Lambda <= 0):
            raise ValueError(f"controller.Lambda: must be > 0, got {self.Lambda.tolist()}")
        self.surface = IntegralSurface(self.Lambda)
        self.reaching = reaching
        self.rates = {k: check_rate(r, f"controller.{k}") for k, r in rates.items()}
        if nn_input not in ("attitude_velocity", "pose_velocity"):
            raise ValueError(f"controller.nn_input: must be 'attitude_velocity' or 'pose_velocity', got {nn_input!r}")
        if angle_input not in ("wrapped", "sin_cos"):
            raise ValueError(f"controller.angle_input: must be 'wrapped' or 'sin_cos', got {angle_input!r}")
        self.nn_input, self.angle_input = nn_input, angle_input
        ang = vehicle.angle_index
        n_ang = ang.size * (2 if angle_input == "sin_cos" else 1)
        n_in = (n_ang if nn_input == "attitude_velocity" else n - ang.size + n_ang) + n
        if int(n_hidden) != n_hidden or n_hidden < 1:
            raise ValueError(f"controller.n_hidden: must be a positive integer, got {n_hidden!r}")
        if int(weight_seed) != weight_seed or weight_seed < 0:
            raise ValueError(f"controller.weight_seed: must be an integer ≥ 0, got {weight_seed!r}")
        self.network = RecurrentNetwork(n_in, int(n_hidden), n, seed=int(weight_seed))
        w = gain(omega_n, n, "controller.omega_n")
        if np.any(w <= 0):
            raise ValueError(f"controller.omega_n: must be > 0, got {w.tolist()}")
        self.omega_n, self.zeta = w, gain(zeta, n, "controller.zeta")
        self.reference_model, self.saturation_aware = bool(reference_model), bool(saturation_aware)
        self._ref = _ReferenceStates(vehicle, self.dt, self.omega_n, self.zeta, self.reference_model, self.saturation_aware)
        if freeze_under_saturation not in ("none", "robust", "all"):
            raise ValueError(f"controller.freeze_under_saturation: must be 'none', 'robust' or 'all', got {freeze_under_saturation!r}")
        self.freeze_under_saturation = freeze_under_saturation
        self.h_leakage = gain(h_leakage, n, "controller.h_leakage")
        self.h_bound = None if h_bound is None else gain(h_bound, n, "controller.h_bound")
        if observer_feed not in ("full", "network"):
            raise ValueError(f"controller.observer_feed: must be 'full' or 'network', got {observer_feed!r}")
        self.observer_feed = observer_feed
        self.allocate = Allocator(vehicle.thrusters, vehicle.dofs, allocation_weights)
        self.h_hat = None
        self._lumped = None
        self._diag: dict[str, np.ndarray] = {}

    # ------------------------------------------------------------------ pieces
    def network_input(self, feedback) -> np.ndarray:
        """x = [attitude or pose, η̇̂] on the active DOFs (angles wrapped, or as (sin, cos) pairs)."""
        v = self.vehicle
        eta = v.select(np.asarray(feedback.eta, dtype=float))
        ang = v.angle_index
        angles = wrap_angle(eta[..., ang])
        parts = []
        if self.nn_input == "pose_velocity":
            lin = np.setdiff1d(np.arange(v.n), ang)
            parts.append(eta[..., lin])
        if self.angle_input == "sin_cos":
            parts += [np.sin(angles), np.cos(angles)]
        else:
            parts.append(angles)
        parts.append(v.select(np.asarray(feedback.eta_dot, dtype=float)))
        batch = np.broadcast_shapes(*(p.shape[:-1] for p in parts))
        return np.concatenate([p if p.shape[:-1] == batch else np.broadcast_to(p, batch + p.shape[-1:]) for p in parts], axis=-1)

    def invert(self, feedback, eta_ddot_minus_F: np.ndarray) -> np.ndarray:
        """u = G(η)⁺ a with G = M̂_η⁻¹J⁻ᵀB: τ = J_sᵀ M̂_η a, u = B_s⁺ τ (module docstring)."""
        v = self.vehicle
        M = v.inertial(feedback.eta, feedback.eta_dot).M
        tau = body_force_from_inertial(v, feedback.eta, np.einsum("...ij,...j->...i", M, eta_ddot_minus_F))
        return self.allocate(tau)

    def _robust(self, s):  # pragma: no cover - per class
        raise NotImplementedError

    def _h_rate(self, s_paper):  # pragma: no cover - per class
        raise NotImplementedError

    def _h_interval(self):
        return (-self.h_bound, 0.0)

    # ------------------------------------------------------------------ contract
    def reset(self, t0, feedback, ref) -> None:
        self._ref.reset(t0, feedback, ref)
        ref_R = self._ref(t0, ref)
        e, e_dot = tracking_errors(self.vehicle, feedback, ref_R)
        self.surface.reset(e, e_dot)
        gains = [self.Lambda, self.omega_n, self.zeta, self.h_leakage] + [np.asarray(r)[..., None] for r in self.rates.values()]
        batch = np.broadcast_shapes(e.shape[:-1], *(g.shape[:-1] for g in gains))
        self.network.reset(batch)
        self.h_hat = np.zeros(batch + (self.vehicle.n,))
        self._lumped = None
        self._diag = {}
        self._diag_kernel = False
        self._kernel = self._kernel_plan(batch)

    def step(self, t, feedback, ref) -> np.ndarray:
        """u (..., m) for this control period; the compiled kernel when it covers the inputs, else the reference."""
        ref_R = self._ref(t, ref)
        if self._kernel is not None:
            u = self._step_kernel(feedback, ref_R)
            if u is not None:
                return u
        return self._step_reference(t, feedback, ref, ref_R)

    def _step_reference(self, t, feedback, ref, ref_R: RefSample | None = None) -> np.ndarray:
        """The NumPy implementation of `step` (the reference of the compiled kernel).

        ``ref_R`` is the reference-model sample of this period when the caller has already
        advanced the reference model (`step`); None advances it here.
        """
        v = self.vehicle
        self._diag_kernel = False
        if ref_R is None:
            ref_R = self._ref(t, ref)
        e, e_dot = tracking_errors(v, feedback, ref_R)
        self.surface.advance(e, self.dt)  # ∫e += e dt before s (000 recipe §10 step 5)
        terms = self.surface.terms(e, e_dot)
        s = terms.s
        p = self.network.forward(self.network_input(feedback))
        psi = self._robust(s)
        F_hat = p.y + psi  # F̂ = F̂₁ + Ψ̂ (000 eq. 12; 001 eqs. 26, 28)
        a = equivalent_acceleration(terms, self.reaching(s), v.select(ref_R.eta_ddot), disturbance=F_hat)
        u = self.invert(feedback, a)
        u_sat = v.thrusters.saturate(u)
        saturated = np.any(u_sat != u, axis=-1)
        # adaptation (forward Euler), with the optional freeze under saturation
        s_paper = -s
        free = ~saturated
        nn_active = free if self.freeze_under_saturation == "all" else None
        law = gradient_weight_laws if self._law == "gradient" else taylor_weight_laws
        r = self.rates
        rates = law(self.network.weights, p, s_paper, r[self._rate_names[0]], r[self._rate_names[1]],
                    r[self._rate_names[2]], r[self._rate_names[3]])
        self.network.adapt(rates, self.dt, nn_active)
        self.network.commit(p)
        h_rate = self._h_rate(s_paper)
        if h_rate is not None:
            h_rate = h_rate - self.h_leakage * self.h_hat
            if self.freeze_under_saturation != "none":
                h_rate = np.where(free[..., None], h_rate, 0.0)
            h = self.h_hat + self.dt * h_rate
            if self.h_bound is not None:
                lo, hi = self._h_interval()
                h = np.clip(h, lo, hi)
            h_used, self.h_hat = self.h_hat, h
        else:
            h_used = self.h_hat
        self._ref.record(feedback.eta, u, u_sat)
        self._lumped = F_hat if self.observer_feed == "full" else p.y
        self._diag = {
            "s": s,
            "h_hat": h_used,
            "F_hat": F_hat,
            "F_hat_network": p.y,
            "eta_R": v.select(ref_R.eta),
            "delta_R": np.array(self._ref.delta),
            "saturated": saturated.astype(float),
            **self.network.norms(),
        }
        return u

    # ------------------------------------------------------------------ compiled path
    def _kernel_modes(self):  # pragma: no cover - per class
        """(robust mode, ĥ-rate mode, rate gain, φ, K) of `rnn_smc_kernel.MODE` for this controller."""
        raise NotImplementedError

    def _kernel_plan(self, batch: tuple[int, ...]):
        """Configuration, parameters broadcast to (B, ·), outputs and workspaces of `rnn_smc_step`; None if not covered."""
        v, net = self.vehicle, self.network
        n, n_in, n_h, n_out = v.n, net.n_in, net.n_hidden, net.n_out
        r = self.reaching
        if isinstance(r, ConstantExponential) and isinstance(r.switching, Sign):
            reaching, rk1, rk2, ralpha = 0, r.k_s, r.k_sw, 0.0
        elif isinstance(r, PowerRate):
            reaching, rk1, rk2, ralpha = 1, r.k1, r.k2, r.alpha
        else:
            return None
        if max(n_out * n_h, n_h * n_in, n_h * n_h, n_h * n_out) > 128 or np.ndim(v._mass_sym) != 2:
            return None  # (the kernel's pairwise sum of the norms covers up to 128 terms)
        B = int(np.prod(batch, dtype=int))
        m = v.m

        def rows(a, width):
            return np.ascontiguousarray(np.broadcast_to(np.asarray(a, dtype=float), batch + (width,))).reshape(B, width)

        robust, h_mode, lam_h, phi, K = self._kernel_modes()
        h_exp = getattr(self, "h_exponent", 1.0)
        bound = 0 if self.h_bound is None else (1 if isinstance(self._h_interval()[1], float) else 2)  # [−h̄, 0] or [−h̄, h̄]
        mode = np.zeros(6, dtype=np.int64)
        mode[:] = (1 if self._law == "taylor" else 0, robust, h_mode, reaching,
                   ("none", "robust", "all").index(self.freeze_under_saturation), bound)
        ang = v.angle_index
        dofs = v.dofs_index.astype(np.int64)
        plan = []
        if self.nn_input == "pose_velocity":
            plan += [(_kern.X_POSE, dofs[i]) for i in np.setdiff1d(np.arange(n), ang)]
        if self.angle_input == "sin_cos":
            plan += [(_kern.X_SIN, dofs[i]) for i in ang] + [(_kern.X_COS, dofs[i]) for i in ang]
        else:
            plan += [(_kern.X_ANGLE, dofs[i]) for i in ang]
        plan += [(_kern.X_VELOCITY, dofs[i]) for i in range(n)]
        is_angle = np.zeros(n, dtype=np.bool_)
        is_angle[ang] = True
        active6 = np.zeros(6, dtype=np.bool_)
        active6[dofs] = True
        P = np.asarray(self.allocate.matrix, dtype=float)
        layout = _kern.diag_layout(n, n_out)
        k = SimpleNamespace(
            batch=batch, B=B, owners=(None,) * 5, layout=layout, width=3 * n + n_out + 5,
            config=(dofs, is_angle, active6, np.array([p[0] for p in plan], dtype=np.int64),
                    np.array([p[1] for p in plan], dtype=np.int64), mode, self.dt,
                    # a scalar exponent takes NumPy's scalar-power paths, a per-run one (merged batch) pow
                    rows(h_exp, n), np.ndim(h_exp) == 0, np.ndim(ralpha) == 0),
            params=(rows(self.surface.K_p, n), rows(self.surface.K_i, n), rows(self.surface.K_d, n), rows(rk1, n),
                    rows(rk2, n), rows(ralpha, n),
                    np.concatenate([rows(np.asarray(self.rates[name], dtype=float)[..., None], 1) for name in self._rate_names], axis=1),
                    rows(lam_h, n), rows(phi, n), rows(K, n), rows(self.h_leakage, n),
                    rows(0.0 if self.h_bound is None else self.h_bound, n), np.ascontiguousarray(v._mass_sym, dtype=float),
                    np.ascontiguousarray(np.broadcast_to(P, batch + P.shape[-2:])).reshape(B, m, n),
                    rows(v.thrusters.u_min, m), rows(v.thrusters.u_max, m)),
            inputs=tuple(np.zeros((B, 6)) for _ in range(5)),
            u=np.zeros((B, m)), u_sat=np.zeros((B, m)), diag=np.zeros((B, 3 * n + n_out + 5)),
            work=(np.zeros(n), np.zeros(n), np.zeros(n_in), np.zeros(n_h), np.zeros(n_h), np.zeros(n_h), np.zeros(n_h),
                  np.zeros(n), np.zeros((6, 6)), np.zeros((3, 3)), np.zeros((6, 6)), np.zeros((6, 6)), np.zeros((n, n)),
                  np.zeros(n), np.zeros((1, 6)), np.zeros((1, 6)), np.zeros((1, 6))),
        )
        k.input_views = tuple(a.reshape(batch + (6,)) for a in k.inputs)
        k.u_view, k.u_sat_view = k.u.reshape(batch + (m,)), k.u_sat.reshape(batch + (m,))
        k.diag_view = k.diag.reshape(batch + (k.width,))
        feed = layout["F_hat"] if self.observer_feed == "full" else layout["F_hat_network"]
        k.lumped_view = k.diag_view[..., feed]
        return k

    def _bind_states(self) -> bool:
        """Make every state a contiguous full-batch array (kept by the reference objects) and take (B, ·) views of it."""
        k, net = self._kernel, self.network
        batch, B = k.batch, k.B

        try:
            np.broadcast_shapes(*(np.shape(a)[:-1] for a in (self.surface.integral, net.Q_prev, net.y_prev, self.h_hat)),
                                *(np.shape(w)[:-2] for w in net.weights), batch)
        except ValueError:
            return False
        if any(np.ndim(a) - 1 > len(batch) for a in (self.surface.integral, net.Q_prev, net.y_prev, self.h_hat)):
            return False  # states of a larger batch (a reference step broadcast them): the reference keeps them
        self.surface.integral = np.array(np.broadcast_to(self.surface.integral, batch + (self.vehicle.n,)))
        net.weights = RNNWeights(*(np.array(np.broadcast_to(w, batch + w.shape[-2:])) for w in net.weights))
        net.Q_prev = np.array(np.broadcast_to(net.Q_prev, batch + (net.n_hidden,)))
        net.y_prev = np.array(np.broadcast_to(net.y_prev, batch + (net.n_out,)))
        self.h_hat = np.array(np.broadcast_to(self.h_hat, batch + (self.vehicle.n,)))
        w = net.weights
        k.states = (self.surface.integral.reshape(B, -1), w.W.reshape((B,) + w.W.shape[-2:]),
                    w.alpha.reshape((B,) + w.alpha.shape[-2:]), w.beta.reshape((B,) + w.beta.shape[-2:]),
                    w.gamma.reshape((B,) + w.gamma.shape[-2:]), net.Q_prev.reshape(B, -1), net.y_prev.reshape(B, -1),
                    self.h_hat.reshape(B, -1))
        k.owners = (self.surface.integral, net.weights, net.Q_prev, net.y_prev, self.h_hat)
        return True

    def _step_kernel(self, feedback, ref_R: RefSample) -> np.ndarray | None:
        """`step` by `rnn_smc_kernel.rnn_smc_step`; None (nothing changed) when an input does not fit the batch."""
        k = self._kernel
        ve, vd, vr, vrd, vrdd = k.input_views
        try:
            ve[...] = feedback.eta
            vd[...] = feedback.eta_dot
            vr[...] = ref_R.eta
            vrd[...] = ref_R.eta_dot
            vrdd[...] = ref_R.eta_ddot
        except ValueError:
            return None
        net = self.network
        if not (k.owners[0] is self.surface.integral and k.owners[1] is net.weights and k.owners[2] is net.Q_prev
                and k.owners[3] is net.y_prev and k.owners[4] is self.h_hat):
            if not self._bind_states():  # after reset, a reference step, or a state set from outside
                return None
        _kern.rnn_smc_step(*k.inputs, *k.config, *k.params, *k.states, k.u, k.u_sat, k.diag, *k.work)
        self._ref.record(feedback.eta, k.u_view, k.u_sat_view)
        self._lumped = k.lumped_view
        self._diag = {"eta_R": self.vehicle.select(ref_R.eta), "delta_R": np.array(self._ref.delta)}
        self._diag_kernel = True
        return np.array(k.u_view)

    @property
    def lumped_estimate(self) -> np.ndarray | None:
        """F̂ (..., n) of the last step, in η̈ = F + G sat(u) (000 eq. 3); None before the first step.

        F̂₁ + Ψ̂ with ``observer_feed="full"``, F̂₁ (the network output) with "network".
        """
        return None if self._lumped is None else np.array(self._lumped)

    @property
    def diagnostics(self) -> dict[str, np.ndarray]:
        if not self._diag_kernel:
            return self._diag
        c = np.array(self._kernel.diag_view)  # one copy: the kernel overwrites its buffer next period
        L = self._kernel.layout
        out = {name: c[..., L[name]] for name in ("s", "h_hat", "F_hat", "F_hat_network")}
        out.update(self._diag)
        out.update((name, c[..., L[name]]) for name in ("saturated", "norm_W", "norm_alpha", "norm_beta", "norm_gamma"))
        return out


class RNNModelInversionSMC(_RNNSMC):
    """Seed 000's recurrent-NN model-inversion SMC with the saturation-aware reference (000 §5, recipe §10).

    Composition (module docstring): reference model + saturation correction (§5.5, [001] +
    [PH]) → `IntegralSurface` (eq. 26) → ṡ* = −k s (eq. 28) → u = G⁺(η̈_cmd − F̂) (eq. 29),
    F̂ = F̂₁ + Ψ̂ (eq. 12), the network laws of eq. 29 (`rnn.gradient_weight_laws`) and the robust
    term of §5.4: reading (b) Ψ̂ = ĥ∘s_paper, ĥ̇ = −λ_h s∘s (default, the note's
    recommendation; `rnn.robust_gain_rate`) or reading (a) Ψ̂ = ĥ, ĥ̇ = −λ_h s_paper.

    Parameters (defaults: seed 000 §6.6, eq. 37 [S?], with the note's choices)
    ----------
    Lambda : Λ of eq. 26, diag(5, 5, 5) [S?].
    k : reaching gain of eq. 28; illegible in 000, 5 from [001].
    lambda_W, lambda_alpha, lambda_beta, lambda_gamma : network rates, 0.5 [S?].
    lambda_h : λ_Ψ = λ_h, 5 [S?] (low confidence; "15" in one OCR variant).
    robust_reading : "b" (default) or "a".
    n_hidden : 6 hidden neurons [S]; weight_seed: seed of the U[0, 0.5] initial weights [S].
    nn_input : "attitude_velocity" — x = [ψ, η̂̇] (4 inputs on ODIN, [S]/[R]); "pose_velocity"
        — x = [η, η̂̇] (seed 001's input).
    angle_input : "wrapped" — angles wrapped to [−π, π) (as a compass reads them; 
        item 18); "sin_cos" — each angle as (sin, cos) (departure, one more input per angle).
    omega_n, zeta : reference model, 3 and 0.8 ([001]).
    reference_model : filter ref.eta into η_R (True) or use η_R = η_d (False).
    saturation_aware : add G(sat(u) − u) of the previous command to η̈_R (§5.5 [PH]).
    freeze_under_saturation, h_leakage, h_bound, observer_feed : safeguards (module docstring).
        The papers: "none", 0, None, "full" (000 eq. 17b uses F̂ = F̂₁ + Ψ̂ [R]).
    allocation_weights : thruster weights of the right inverse (None: G⁺ = Moore–Penrose).
    """

    _law = "gradient"
    _rate_names = ("lambda_W", "lambda_alpha", "lambda_beta", "lambda_gamma")

    def __init__(
        self,
        vehicle: VehicleModel,
        dt: float,
        Lambda: Annotated[float | list[float], PerRun()] = 5.0,
        k: Annotated[float | list[float], PerRun()] = 5.0,
        lambda_W: Annotated[float, PerRun(0)] = 0.5,
        lambda_alpha: Annotated[float, PerRun(0)] = 0.5,
        lambda_beta: Annotated[float, PerRun(0)] = 0.5,
        lambda_gamma: Annotated[float, PerRun(0)] = 0.5,
        lambda_h: Annotated[float | list[float], PerRun()] = 5.0,
        robust_reading: Literal["b", "a"] = "b",
        n_hidden: int = 6,
        weight_seed: int = 0,
        nn_input: NNInput = "attitude_velocity",
        angle_input: AngleInput = "wrapped",
        omega_n: Annotated[float | list[float], PerRun()] = 3.0,
        zeta: Annotated[float | list[float], PerRun()] = 0.8,
        reference_model: bool = True,
        saturation_aware: bool = True,
        freeze_under_saturation: Freeze = "none",
        h_leakage: Annotated[float | list[float], PerRun()] = 0.0,
        h_bound: Annotated[float | list[float] | None, PerRun()] = None,
        observer_feed: Feed = "full",
        allocation_weights: Annotated[list[float] | None, PerRun()] = None,
    ):
        n = vehicle.n
        self.k = gain(k, n, "controller.k")
        if np.any(self.k <= 0):
            raise ValueError(f"controller.k: must be > 0, got {self.k.tolist()}")
        self.lambda_h = gain(lambda_h, n, "controller.lambda_h")
        if robust_reading not in ("a", "b"):
            raise ValueError(f"controller.robust_reading: must be 'b' or 'a', got {robust_reading!r}")
        self.robust_reading = robust_reading
        rates = {"lambda_W": lambda_W, "lambda_alpha": lambda_alpha, "lambda_beta": lambda_beta, "lambda_gamma": lambda_gamma}
        self._setup(vehicle, dt, Lambda, ConstantExponential(self.k, 0.0), rates, n_hidden, weight_seed, nn_input,
                    angle_input, omega_n, zeta, reference_model, saturation_aware, freeze_under_saturation, h_leakage,
                    h_bound, observer_feed, allocation_weights)

    def _robust(self, s):
        # Ψ̂ = ĥ∘s_paper = −ĥ∘s (b), or ĥ (a)
        return -self.h_hat * s if self.robust_reading == "b" else np.broadcast_to(self.h_hat, np.shape(s))

    def _h_rate(self, s_paper):
        return robust_gain_rate(s_paper, self.lambda_h, self.robust_reading)

    def _h_interval(self):
        return (-self.h_bound, 0.0) if self.robust_reading == "b" else (-self.h_bound, self.h_bound)

    def _kernel_modes(self):
        b = self.robust_reading == "b"
        return (0 if b else 1), (1 if b else 2), self.lambda_h, 0.0, 0.0


class RNNIntegralSMC(_RNNSMC):
    """Seed 001's RNN + integral SMC with the split compensation (001 §4, eqs. 21–32).

    Composition (module docstring): reference model (21) → `IntegralSurface` (24) with the
    estimated velocity (25) → ṡ* = −k sig^{5/7}(s) (28 [recon], `PowerRate`; exponent 1 gives
    −k s) → u = G⁺(η̈_cmd − ŴᵀQ̂ − Ψ̂) (28), the network laws (29)–(32) (`rnn.taylor_weight_laws`), and
    the robust term:

    * ``robust="adaptive"`` — the split ψ = h(s)∘s (26), Ψ̂ = ĥ∘s_paper with the
      fractional-order law with boundary layer (27): ĥ̇_i = −Γ_h |s_i|^{12/5} for |s_i| > φ_i,
      0 inside (`rnn.robust_gain_rate_fractional`);
    * ``robust="known_bound"`` — the comparison design of eq. 48: Ψ̂ replaced by
      the a-priori bound K∘sat(s_paper/φ) of eq. 49, K = [6, 3, 7.5]ᵀ, width φ [PH: the φ of
      (27)], i.e. the term −K∘sat(s/φ) in η̈_cmd (`sliding.Saturation`).

    Parameters (defaults: the ODIN simulation values with their confidence)
    ----------
    Lambda : Λ = 5 (C). k : 5 (C). reaching_exponent : 5/7 (L; 1 = linear k s).
    Gamma_W, Gamma_alpha, Gamma_beta, Gamma_gamma : 0.5 (H).
    Gamma_h : 150 (M). h_exponent : 12/5 (L). phi : boundary φ = 0.01 (C).
    robust : "adaptive" (the paper's method) or "known_bound" (eq. 48's comparison design).
    K : the known bound of eq. 48, [6, 3, 7.5] (C/H; one value per active DOF).
    n_hidden, weight_seed : 6 hidden neurons, U[0, 0.5] initial weights (C).
    nn_input : "pose_velocity" — x = [η, η̇ᵉ] (6 inputs, C); angle_input as in seed 000's class.
    omega_n, zeta : 3 (H), 0.8 (C) (eq. 21). reference_model : True (eq. 21).
    saturation_aware : seed 000's [PH] correction (off: not in seed 001).
    freeze_under_saturation, h_leakage, h_bound : safeguards (module docstring; the paper: none).
    observer_feed : "network" — the observer's 𝓕̂ is "the estimate of 𝓕 by this recurrent neural
        network" (note 001 (6), and the note's recommendation §4 [check]); "full" adds Ψ̂.
    allocation_weights : thruster weights of the right inverse (None: G⁺ = Moore–Penrose).
    """

    _law = "taylor"
    _rate_names = ("Gamma_W", "Gamma_alpha", "Gamma_beta", "Gamma_gamma")

    def __init__(
        self,
        vehicle: VehicleModel,
        dt: float,
        Lambda: Annotated[float | list[float], PerRun()] = 5.0,
        k: Annotated[float | list[float], PerRun()] = 5.0,
        reaching_exponent: Annotated[float, PerRun()] = 5.0 / 7.0,
        Gamma_W: Annotated[float, PerRun(0)] = 0.5,
        Gamma_alpha: Annotated[float, PerRun(0)] = 0.5,
        Gamma_beta: Annotated[float, PerRun(0)] = 0.5,
        Gamma_gamma: Annotated[float, PerRun(0)] = 0.5,
        Gamma_h: Annotated[float | list[float], PerRun()] = 150.0,
        h_exponent: Annotated[float, PerRun()] = 12.0 / 5.0,
        phi: Annotated[float | list[float], PerRun()] = 0.01,
        robust: Literal["adaptive", "known_bound"] = "adaptive",
        K: Annotated[float | list[float], PerRun()] = [6.0, 3.0, 7.5],  # noqa: B006 - read-only default, copied by gain()
        n_hidden: int = 6,
        weight_seed: int = 0,
        nn_input: NNInput = "pose_velocity",
        angle_input: AngleInput = "wrapped",
        omega_n: Annotated[float | list[float], PerRun()] = 3.0,
        zeta: Annotated[float | list[float], PerRun()] = 0.8,
        reference_model: bool = True,
        saturation_aware: bool = False,
        freeze_under_saturation: Freeze = "none",
        h_leakage: Annotated[float | list[float], PerRun()] = 0.0,
        h_bound: Annotated[float | list[float] | None, PerRun()] = None,
        observer_feed: Feed = "network",
        allocation_weights: Annotated[list[float] | None, PerRun()] = None,
    ):
        n = vehicle.n
        self.k = gain(k, n, "controller.k")
        if np.any(self.k <= 0):
            raise ValueError(f"controller.k: must be > 0, got {self.k.tolist()}")
        self.reaching_exponent = number("controller.reaching_exponent", reaching_exponent, gt=0.0, le=1.0)  # or per run (B, 1)
        linear = np.asarray(self.reaching_exponent) == 1.0
        if linear.any() and not linear.all():
            raise ValueError("controller.reaching_exponent: the runs of one batch must all be 1 (linear law) or all below 1")
        reaching = ConstantExponential(self.k, 0.0) if linear.all() else PowerRate(self.k, self.reaching_exponent)
        self.Gamma_h = gain(Gamma_h, n, "controller.Gamma_h")
        self.h_exponent = number("controller.h_exponent", h_exponent, gt=0.0)
        self.phi = gain(phi, n, "controller.phi")
        if robust not in ("adaptive", "known_bound"):
            raise ValueError(f"controller.robust: must be 'adaptive' or 'known_bound', got {robust!r}")
        self.robust = robust
        self.K = gain(K, n, "controller.K")
        if robust == "known_bound":
            if np.any(self.phi <= 0):
                raise ValueError(f"controller.phi: the boundary layer of sat(s) must be > 0, got {self.phi.tolist()}")
            self._sat = Saturation(self.phi)
        rates = {"Gamma_W": Gamma_W, "Gamma_alpha": Gamma_alpha, "Gamma_beta": Gamma_beta, "Gamma_gamma": Gamma_gamma}
        self._setup(vehicle, dt, Lambda, reaching, rates, n_hidden, weight_seed, nn_input, angle_input, omega_n, zeta,
                    reference_model, saturation_aware, freeze_under_saturation, h_leakage, h_bound, observer_feed,
                    allocation_weights)

    def _robust(self, s):
        if self.robust == "known_bound":
            return self.K * self._sat(s)  # Ψ̂ = −K∘sat(s_paper/φ) = K∘sat(s/φ)
        return -self.h_hat * s  # Ψ̂ = ĥ∘s_paper

    def _h_rate(self, s_paper):
        if self.robust == "known_bound":
            return None
        return robust_gain_rate_fractional(s_paper, self.Gamma_h, self.h_exponent, self.phi)

    def _kernel_modes(self):
        if self.robust == "known_bound":
            return 2, 0, 0.0, self.phi, self.K
        return 0, 3, self.Gamma_h, self.phi, 0.0
