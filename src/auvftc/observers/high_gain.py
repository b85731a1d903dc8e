"""High-gain observer of η and η̇ from the measured pose — the first comparison design of seed 001.

Seed 001 (Liu et al., "Design and experimental validation of an adaptive sliding mode
observer based fault tolerant control for underwater vehicles", note
docs/methods/asmo-rnn-ismc.md) compares its adaptive SMO with "a high-gain
observer" (eq. 48) and "a terminal sliding mode observer" (eq. 50, in
`observers.terminal_smo`). The printed equations are lost; the forms below are the
note's reconstructions.

This module also holds the explicit one-step machinery shared by the two comparison
observers (`_PoseVelocityObserver`, `_gain_matrix`); they are private to the
`observers` package.

Nominal model: the controller's F̂ or the current-free inertial model
(`nominal_acceleration`); the current is part of the lumped term. Only the true plant uses
Fossen's relative-motion model (`auvftc.vehicle.model`).
"""

from __future__ import annotations

from types import SimpleNamespace
from typing import Annotated, Literal

import numpy as np

from ..parameters import PerRun, number, per_dof
from ..rotations import wrap_angle
from ..vehicle.model import VehicleModel
from . import kernels as _kern
from .base import Estimate, gain_matrix, input_gain, nominal_acceleration

__all__ = ["HighGainObserver"]

# seed 001 §7: L1 = L2 = diag(2, 2, 10) on ODIN's (x, y, ψ)
_HGO_LINEAR_DEFAULT = 2.0
_HGO_ANGULAR_DEFAULT = 10.0


def _mv(A: np.ndarray, x: np.ndarray) -> np.ndarray:
    """A x for A (..., n, n), x (..., n), with broadcasting over the batch dims."""
    return np.matmul(A, x[..., None])[..., 0]


def _gain_matrix(value, n: int, name: str) -> np.ndarray:
    """A gain matrix (..., n, n) from a scalar (g I), n values (diag) or an n×n matrix (`base.gain_matrix`)."""
    return gain_matrix(name, value, n)


def _dof_vector(value, n: int, name: str, *, positive: bool = False) -> np.ndarray:
    """A per-DOF parameter (..., n) from a scalar or n values, finite and ≥ 0 (> 0) (`parameters.per_dof`)."""
    return per_dof(name, value, n, **({"gt": 0.0} if positive else {"ge": 0.0}))


def _is_diagonal(A: np.ndarray) -> bool:
    n = A.shape[-1]
    return not np.any(A * (1.0 - np.eye(n)))


def _block2(A11, A12, A21, A22) -> np.ndarray:
    """[[A11, A12], [A21, A22]] for blocks (..., n, n) with broadcasting batch dims."""
    A11, A12, A21, A22 = np.broadcast_arrays(A11, A12, A21, A22)
    top = np.concatenate([A11, A12], axis=-1)
    bottom = np.concatenate([A21, A22], axis=-1)
    return np.concatenate([top, bottom], axis=-2)


def _check_error_matrix(A: np.ndarray, dt: float, names: str, what: str, step_name: str = "dt") -> None:
    """Raise if A (..., 2n, 2n) is not Hurwitz, or if its forward-Euler step at dt is unstable.

    The first message starts with `names`, the second with `step_name`.
    """
    eig = np.linalg.eigvals(A)
    worst = float(np.max(eig.real))
    if worst >= 0:
        raise ValueError(f"{names}: {what} is not Hurwitz (largest eigenvalue real part {worst:.4g} ≥ 0)")
    rho = float(np.max(np.abs(1.0 + dt * eig)))
    if rho >= 1:
        raise ValueError(
            f"{step_name}: the forward-Euler step of {what} is unstable at dt = {dt:g} s "
            f"(spectral radius of I + dt·A = {rho:.4g} ≥ 1, fastest eigenvalue {eig.flat[np.argmax(np.abs(eig))]:.4g}); "
            f"reduce dt or the gains {names}"
        )


class _PoseVelocityObserver:
    """One explicit Euler step per control period of a pose/velocity observer on the active DOFs.

    In the original coordinates x̂₁ = η̂, x̂₂ = η̇̂ (active DOFs), every observer here reads

        η̂̇  = η̇̂ − k₁(Δ₁)
        η̇̂̇ = F̂(η, η̇̂) + Ĝ(η) sat(u) − k₂(Δ₁),     Δ₁ = η̂ − η (angles wrapped)

    with the injections k₁, k₂ supplied by the subclass (`_injection`). F̂ + Ĝ sat(u)
    is `nominal_acceleration` of the nominal vehicle at the measured pose and the
    estimated velocity (``drift="nominal"``), or Ĝ(η) sat(u) alone (``drift="none"``).
    The step from t_last to t uses the measurement, state and input at the start of
    the interval (forward Euler; u is the command held over [t_last, t]).
    """

    context = ("vehicle", "dt")  # build context (auvftc.contracts)
    uses_controller_estimate = True  # update(..., lumped=F̂ of the controller, or None)

    disturbance_kind: str | None = None

    def _setup(self, vehicle: VehicleModel, dt: float, drift: str) -> None:
        if not isinstance(vehicle, VehicleModel):
            raise TypeError("vehicle: must be a VehicleModel (the nominal model)")
        try:
            dt = float(dt)
        except (TypeError, ValueError):
            raise ValueError(f"dt: must be a number (s), got {dt!r}") from None
        if not (np.isfinite(dt) and dt > 0):
            raise ValueError(f"dt: must be > 0 (s), got {dt}")
        if drift not in ("nominal", "none"):
            raise ValueError(f"drift: must be 'nominal' or 'none', got {drift!r}")
        self.vehicle = vehicle
        self.dt = dt
        self.drift = drift
        self._ang = vehicle.angle_index
        self._t = None
        self._eta = None
        self._eta_dot = None
        self._y = None
        self._err = None
        self._diag: dict[str, np.ndarray] = {}

    # subclasses: gains' batch shape and the injections
    _gain_batch: tuple[int, ...] = ()

    def _injection(self, delta: np.ndarray) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray]]:
        raise NotImplementedError

    def reset(self, t0: float, y0: np.ndarray) -> None:
        """Start at η̂(t0) = y0 (active DOFs) and η̇̂(t0) = 0; y0 may be (..., 6)."""
        y = np.array(self.vehicle.select(np.asarray(y0, dtype=float)), dtype=float)
        batch = np.broadcast_shapes(y.shape[:-1], self._gain_batch)
        self._y = np.broadcast_to(y, batch + (self.vehicle.n,)).copy()
        self._eta = self._y.copy()
        self._eta_dot = np.zeros_like(self._eta)
        self._err = np.zeros_like(self._eta)  # Δ₁ = η̂ − y (angles wrapped) at t_last
        self._t = float(t0)
        _, _, diag = self._injection(self._err)
        self._diag = {k: np.zeros_like(v) for k, v in diag.items()}
        self._diag_kernel = False
        self._kernel = self._kernel_plan(batch)

    def update(self, t: float, y: np.ndarray, u: np.ndarray, lumped: np.ndarray | None = None) -> Estimate:
        """Advance from the previous call to t (h = t − t_last; h = 0 does not advance) and return the estimate at t.

        `lumped` (..., n), when given, is the controller's estimate F̂ of the drift (the
        recurrent network of seeds 000/001): the model term becomes F̂ + Ĝ sat(u), as
        001 eqs. 48–50 prescribe, instead of the `drift` setting. A compiled kernel
        (`observers.kernels.pose_velocity_update`) takes the step when it covers the inputs
        (h > 0 with F̂ given, diagonal gains); otherwise, and as the reference, `_update_reference`.
        """
        if self._kernel is not None and lumped is not None and self._t is not None:
            h = float(t) - self._t
            if h > 0:
                est = self._update_kernel(float(t), h, y, u, lumped)
                if est is not None:
                    return est
        return self._update_reference(t, y, u, lumped)

    _kernel = None
    _diag_kernel = False

    def _kernel_gains(self):
        """(kind, a, K₁, K₂, T₂, b, c) diagonals for `kernels.pose_velocity_update`, or None (not covered)."""
        return None

    def _kernel_plan(self, batch):
        """Parameters broadcast to (B, n), input/output buffers and workspaces of the compiled update."""
        gains = self._kernel_gains()
        if gains is None:
            return None
        v = self.vehicle
        n, m = v.n, v.m
        B = int(np.prod(batch, dtype=int))

        def rows(a):
            return np.ascontiguousarray(np.broadcast_to(np.asarray(a, dtype=float), batch + (n,))).reshape(B, n)

        kind, a, *diagonals = gains
        is_angle = np.zeros(n, dtype=np.bool_)
        is_angle[self._ang] = True
        active6 = np.zeros(6, dtype=np.bool_)
        active6[v.dofs_index] = True
        k = SimpleNamespace(
            batch=batch, owners=(None,) * 4,
            inputs=(np.zeros((B, 6)), np.zeros((B, m)), np.zeros((B, n))),
            config=(v.dofs_index.astype(np.int64), is_angle, active6, np.ascontiguousarray(v._minv_b, dtype=float), kind,
                    np.ndim(a) == 0),  # a per-run exponent (merged batch) is NumPy's pow, a scalar one its scalar paths
            params=(rows(a),) + tuple(rows(g) for g in diagonals),
            outputs=(np.zeros((B, 6)), np.zeros((B, 6)), np.zeros((B, n)), np.zeros((B, n))),
            work=(np.zeros(n), np.zeros(n), np.zeros(n), np.zeros((1, 6)), np.zeros((6, 6)), np.zeros((n, m))),
        )
        k.input_views = (k.inputs[0].reshape(batch + (6,)), k.inputs[1].reshape(batch + (m,)), k.inputs[2].reshape(batch + (n,)))
        k.output_views = tuple(o.reshape(batch + o.shape[1:]) for o in k.outputs)
        k.diag_names = tuple(self._diag)
        return k

    def _update_kernel(self, t: float, h: float, y, u, lumped) -> Estimate | None:
        """`update` by `kernels.pose_velocity_update`; None (nothing changed) when an input does not fit the batch."""
        k = self._kernel
        vy, vu, vl = k.input_views
        try:
            vy[...] = y
            vu[...] = u
            vl[...] = lumped
        except (ValueError, TypeError):
            return None
        o = k.owners
        if not (o[0] is self._y and o[1] is self._eta and o[2] is self._eta_dot and o[3] is self._err):
            batch, B, n = k.batch, k.inputs[0].shape[0], self.vehicle.n
            try:  # contiguous full-batch states (after reset, a reference step, or a state set from outside)
                states = [np.array(np.broadcast_to(a, batch + (n,)), dtype=float) for a in (self._y, self._eta, self._eta_dot, self._err)]
            except ValueError:
                return None
            self._y, self._eta, self._eta_dot, self._err = states
            k.owners = tuple(states)
            k.states = tuple(a.reshape(B, n) for a in states)
        _kern.pose_velocity_update(k.inputs[0], k.states[0], k.inputs[1], k.inputs[2], h, *k.config, *k.params,
                                   k.states[1], k.states[2], k.states[3], *k.outputs, *k.work)
        self._t = t
        eta6, eta_dot6, d1, d2 = k.output_views
        self._diag = dict(zip(k.diag_names, (d1, d2)))
        self._diag_kernel = True
        return Estimate(np.array(eta6), np.array(eta_dot6), None, np.array(self._err))

    def _update_reference(self, t: float, y: np.ndarray, u: np.ndarray, lumped: np.ndarray | None = None) -> Estimate:
        """The NumPy implementation of `update` (the reference of the compiled kernel)."""
        self._diag_kernel = False
        if self._t is None:
            raise RuntimeError("update() called before reset()")
        t = float(t)
        h = t - self._t
        if h < 0:
            raise ValueError(f"t: time went backwards ({t} < {self._t})")
        v = self.vehicle
        y_s = v.select(np.asarray(y, dtype=float))
        if h > 0:
            u = np.asarray(u, dtype=float)
            pose = v.embed(self._y)
            if lumped is not None:
                acc = np.asarray(lumped, dtype=float) + _mv(input_gain(v, pose), u)
            elif self.drift == "nominal":
                acc = nominal_acceleration(v, pose, v.embed(self._eta_dot), u)
            else:
                acc = _mv(input_gain(v, pose), u)
            k1, k2, self._diag = self._injection(self._err)
            eta = self._eta + h * (self._eta_dot - k1)
            eta_dot = self._eta_dot + h * (acc - k2)
            if eta.shape != eta_dot.shape:
                eta, eta_dot = (x.copy() for x in np.broadcast_arrays(eta, eta_dot))
            self._eta, self._eta_dot = eta, eta_dot
        if y_s.shape != self._eta.shape:
            y_s = np.broadcast_to(y_s, self._eta.shape)
        self._y = np.array(y_s, dtype=float)  # a private copy: the caller's array is never kept or mutated
        err = self._eta - self._y
        if self._ang.size:
            # wrap the angle errors and keep the estimated angles on the measurement's 2π branch
            # (a wrapped measurement may jump by 2π; this changes η̂ only by multiples of 2π)
            err[..., self._ang] = wrap_angle(err[..., self._ang])
            eta = self._eta.copy() if h == 0 else self._eta
            eta[..., self._ang] = self._y[..., self._ang] + err[..., self._ang]
            self._eta = eta
        self._err = err
        self._t = t
        # copies: the caller may keep or modify the estimate without touching the observer state
        return Estimate(np.array(v.embed(self._eta)), np.array(v.embed(self._eta_dot)), None, err.copy())

    @property
    def diagnostics(self) -> dict[str, np.ndarray]:
        if self._diag_kernel:  # copies: the kernel overwrites its buffers next period
            return {k: np.array(v) for k, v in self._diag.items()}
        return dict(self._diag)


class HighGainObserver(_PoseVelocityObserver):
    """High-gain observer of η and η̇ from η, seed 001 eq. (48) (reconstruction).

    Equations, on the n active DOFs (x̂₁ = η̂, x̂₂ = η̇̂; , [recon]):

        (48)  x̂̇₁ = x̂₂ + (1/ε_h) L₁ (η − x̂₁)
              x̂̇₂ = F̂(η, x̂₂) + Ĝ(η) sat(u) + (1/ε_h²) L₂ (η − x̂₁)

    with η − x̂₁ = −Δ₁ (angles wrapped to [−π, π)). For the double integrator the
    estimation error (e₁, e₂) = (η̂ − η, η̇̂ − η̇) obeys ė = A_e e with

        A_e = [[−L₁/ε_h, I], [−L₂/ε_h², 0]]             (`error_matrix`)

    Hurwitz for any positive diagonal L₁, L₂ (per DOF: s² + (l₁/ε_h)s + l₂/ε_h²).

    Parameters (values: seed 001 ODIN simulation):

    * ``L1``, ``L2`` — "L₁ = L₂ = diag(2, 2, 10)" on (x, y, ψ) [seed; symbols printed].
      Default ``None``: 2 on every translational DOF and 10 on every angular one,
      which is exactly diag(2, 2, 10) on ODIN's horizontal plane (the per-kind
      extension to other DOF sets is a placeholder). Scalar, n values, or an n×n
      matrix (batched (..., n, n) allowed).
    * ``eps_h`` — ε_h is **not given**; 1 if L₁, L₂ are the final gains,
      the note's placeholder [PH] 0.05 ("high gain") is the default.
    * The "[K] = [6, 3, 7.5]ᵀ" and the boundary-layer sat(s) of eq. (49) belong to the
      comparison *controller* (the robust term K∘sat(s) replacing ĥ∘s in eq. 28,
      ), not to this observer; they are not parameters here.

    Departures from the paper (stated):

    * F̂: the paper feeds the recurrent-NN estimate of the unknown drift; this class
      uses the nominal inertial-frame model, F̂ + Ĝ sat(u) = `nominal_acceleration`
      at the measured pose and the estimated velocity (``drift="nominal"``), or no
      drift model at all, Ĝ(η) sat(u) only (``drift="none"``). It estimates no
      disturbance (``disturbance_kind = None``).
    * Discretisation: one forward-Euler step per control period of the elapsed time
      h = t − t_last, using the measurement, state and input at the start of the
      interval. The constructor rejects gains whose Euler step is unstable at ``dt``.
    * Initial state: η̂(t₀) = y₀, η̇̂(t₀) = 0 (not given in the seed).
    """

    disturbance_kind = None

    def __init__(
        self,
        vehicle: VehicleModel,
        dt: float,
        L1: Annotated[float | list[float] | list[list[float]] | None, PerRun()] = None,
        L2: Annotated[float | list[float] | list[list[float]] | None, PerRun()] = None,
        eps_h: Annotated[float, PerRun(2)] = 0.05,
        drift: Literal["nominal", "none"] = "nominal",
    ):
        self._setup(vehicle, dt, drift)
        n = vehicle.n
        default = [(_HGO_ANGULAR_DEFAULT if d >= 3 else _HGO_LINEAR_DEFAULT) for d in vehicle.dofs]
        self.L1 = _gain_matrix(default if L1 is None else L1, n, "L1")
        self.L2 = _gain_matrix(default if L2 is None else L2, n, "L2")
        self.eps_h = number("eps_h", eps_h, gt=0.0)  # a number, or per run (B, 1, 1) against L (..., n, n)
        for name, g in (("L1", self.L1), ("L2", self.L2)):
            if _is_diagonal(g) and np.any(np.diagonal(g, axis1=-2, axis2=-1) <= 0):
                raise ValueError(f"{name}: diagonal gains must be > 0 (A_e Hurwitz needs l₁, l₂ > 0 per DOF), got {np.diagonal(g, axis1=-2, axis2=-1).tolist()}")
        self._K1 = self.L1 / self.eps_h
        self._K2 = self.L2 / self.eps_h**2
        self._gain_batch = np.broadcast_shapes(self.L1.shape[:-2], self.L2.shape[:-2])
        _check_error_matrix(self.error_matrix, self.dt, "L1, L2", "the error matrix A_e = [[−L1/eps_h, I], [−L2/eps_h², 0]]")

    @property
    def error_matrix(self) -> np.ndarray:
        """A_e (..., 2n, 2n): the estimation-error dynamics ė = A_e e on the double integrator (e = [η̂ − η, η̇̂ − η̇])."""
        n = self.vehicle.n
        eye = np.eye(n)
        return _block2(-self._K1, eye, -self._K2, np.zeros((n, n)))

    def _injection(self, delta):
        k1 = _mv(self._K1, delta)
        k2 = _mv(self._K2, delta)
        return k1, k2, {"injection_1": -k1, "injection_2": -k2}

    def _kernel_gains(self):
        if not (_is_diagonal(self._K1) and _is_diagonal(self._K2)):
            return None
        d = lambda A: np.diagonal(A, axis1=-2, axis2=-1)  # noqa: E731
        return 0, 1.0, d(self._K1), d(self._K2), 0.0, 0.0, 0.0

    def __repr__(self) -> str:
        return f"HighGainObserver(vehicle={self.vehicle.name!r}, dt={self.dt}, eps_h={self.eps_h}, drift={self.drift!r})"
