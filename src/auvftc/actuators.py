"""Thrusters: configuration matrix, limits, saturation and control allocation.

The generalized force produced by m thrusters with forces u ∈ R^m is

    τ = B u,     B ∈ R^{6×m}                                  (Fossen 2021, eq. 11.2)

where column i of B is [d_i; r_i × d_i] for a thruster at r_i (from CO, body
frame) pushing along the unit vector d_i (Fossen eq. 11.6). A *generalized-force*
actuator (B = I_6, one "thruster" per DOF) models studies that saturate and
fault the total force per DOF (seed 004, eqs. 3–7).

Saturation (seed 000 eq. 2; seed 004 eq. 3) clips each command to
[u_min_i, u_max_i]. Allocation maps a desired generalized force on the active
DOFs to thruster commands with the (weighted) Moore–Penrose pseudo-inverse
(Fossen eq. 11.35): u = W⁻¹Bᵀ(BW⁻¹Bᵀ)⁻¹ τ, which reproduces τ exactly whenever
B has full row rank and no command saturates.

Actuator order in the plant (documented contract, used by `simulation`):
``u_cmd -> saturate -> faults -> τ = B u_applied``; see `faults.py` for the
fault models (a study that needs another order says so in its scenario).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .contracts import declared

__all__ = ["ThrusterConfig", "thruster_matrix", "saturate", "Allocator", "Actuators"]


def thruster_matrix(positions: np.ndarray, directions: np.ndarray) -> np.ndarray:
    """B (6×m) from thruster positions r_i (m×3, m) and unit directions d_i (m×3): B[:, i] = [d_i; r_i × d_i]."""
    r = np.asarray(positions, dtype=float)
    d = np.asarray(directions, dtype=float)
    if r.ndim != 2 or r.shape[-1] != 3 or d.shape != r.shape:
        raise ValueError(f"thrusters: positions and directions must both be m×3, got {r.shape} and {d.shape}")
    norms = np.linalg.norm(d, axis=-1)
    if np.any(np.abs(norms - 1.0) > 1e-6):
        raise ValueError(f"thrusters.directions: each direction must be a unit vector, norms are {np.round(norms, 6).tolist()}")
    return np.concatenate([d.T, np.cross(r, d).T], axis=0)


def saturate(u: np.ndarray, u_min: np.ndarray, u_max: np.ndarray) -> np.ndarray:
    """sat(u)_i = min(max(u_i, u_min_i), u_max_i), elementwise; any shape (seed 000 eq. 2)."""
    return np.minimum(np.maximum(u, u_min), u_max)


def _readonly(a) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.flags.writeable = False
    return a


@dataclass(frozen=True, eq=False)
class ThrusterConfig:
    """Thruster configuration matrix B (6×m) with per-thruster limits u_min, u_max (m,).

    `generalized` marks a per-DOF generalized-force actuator (B = I_6).
    """

    B: np.ndarray
    u_min: np.ndarray
    u_max: np.ndarray
    names: tuple[str, ...] = ()
    generalized: bool = False

    def __post_init__(self):
        B = _readonly(self.B)
        if B.ndim != 2 or B.shape[0] != 6 or B.shape[1] < 1:
            raise ValueError(f"thrusters.B must be 6×m with m ≥ 1, got shape {B.shape}")
        m = B.shape[1]
        u_min = _readonly(np.broadcast_to(np.asarray(self.u_min, dtype=float), (m,)))
        u_max = _readonly(np.broadcast_to(np.asarray(self.u_max, dtype=float), (m,)))
        if not (np.all(np.isfinite(u_min)) and np.all(np.isfinite(u_max))):
            raise ValueError("thrusters: u_min and u_max must be finite")
        if np.any(u_min > 0) or np.any(u_max < 0) or np.any(u_max <= u_min):
            raise ValueError(
                f"thrusters: limits must satisfy u_min ≤ 0 ≤ u_max and u_min < u_max, got u_min={u_min.tolist()}, u_max={u_max.tolist()}"
            )
        names = tuple(self.names) if self.names else tuple(f"T{i + 1}" for i in range(m))
        if len(names) != m:
            raise ValueError(f"thrusters.names: expected {m} names, got {len(names)}")
        object.__setattr__(self, "B", B)
        object.__setattr__(self, "u_min", u_min)
        object.__setattr__(self, "u_max", u_max)
        object.__setattr__(self, "names", names)

    @property
    def m(self) -> int:
        return self.B.shape[1]

    @classmethod
    def generalized_force(cls, tau_min, tau_max) -> "ThrusterConfig":
        """B = I_6, one actuator per DOF with limits tau_min, tau_max (seed 004 eq. 3)."""
        return cls(np.eye(6), tau_min, tau_max, names=("X", "Y", "Z", "K", "M", "N"), generalized=True)

    def saturate(self, u: np.ndarray) -> np.ndarray:
        return saturate(u, self.u_min, self.u_max)

    def force(self, u: np.ndarray) -> np.ndarray:
        """τ = B u for u of shape (..., m) -> (..., 6)."""
        return np.einsum("ij,...j->...i", self.B, u)


@dataclass(frozen=True, eq=False)
class Allocator:
    """Weighted pseudo-inverse allocation on the active DOFs (Fossen 2021, eq. 11.35).

    u = W⁻¹ B_sᵀ (B_s W⁻¹ B_sᵀ)⁻¹ τ_s, with B_s the rows of B for the active DOFs
    `dofs` and W = diag(weights) > 0 (W = I gives the Moore–Penrose inverse).
    A rank-deficient B_s falls back to the least-squares pseudo-inverse.
    """

    thrusters: ThrusterConfig
    dofs: tuple[int, ...]
    weights: np.ndarray | None = None
    matrix: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        Bs = self.thrusters.B[list(self.dofs), :]
        m = Bs.shape[1]
        w = np.ones(m) if self.weights is None else np.asarray(self.weights, dtype=float)
        w = np.broadcast_to(w, w.shape[:-1] + (m,)) if w.ndim > 1 else np.broadcast_to(w, (m,))  # (m,) or per run (B, m)
        if np.any(w <= 0):
            raise ValueError(f"allocation.weights must be positive, got {np.asarray(w).tolist()}")
        # W^{-1/2} (B_s W^{-1/2})^+ equals the weighted inverse for full row rank and
        # is the minimum weighted-norm least-squares solution otherwise.
        if w.ndim == 1:
            Wh = np.diag(np.sqrt(1.0 / w))
            P = Wh @ np.linalg.pinv(Bs @ Wh)
        else:  # one weighting per run: W^{-1/2} as a column/row scaling of each run's matrix
            wh = np.sqrt(1.0 / w)
            P = wh[..., :, None] * np.linalg.pinv(Bs * wh[..., None, :])
        object.__setattr__(self, "matrix", _readonly(P))

    def __call__(self, tau_s: np.ndarray) -> np.ndarray:
        """Thruster commands (..., m) for a desired force on the active DOFs (..., n)."""
        if self.matrix.ndim > 2:  # one weighting per run (per-run allocation weights): (B, m, n)
            return np.einsum("...ij,...j->...i", self.matrix, tau_s)
        return np.einsum("ij,...j->...i", self.matrix, tau_s)


class Actuators:
    """Thruster faults and saturation in the plant (order documented in `faults.py`).

    u_applied = Φ_after(t, sat(Φ_before(t, u_cmd))): faults whose class sets
    ``before_saturation`` (seed 004's actuator model, eqs. 3–7: the fault acts on
    the commanded force, then the limit applies) run first, then saturation, then
    every other fault (the default order saturate → fault of seeds 000–002, where
    B(I − K) sat(u) is delivered). Within each group faults run in list order.
    """

    def __init__(self, thrusters: ThrusterConfig, faults=(), saturation: bool = True):
        self.thrusters = thrusters
        self.faults = tuple(faults)
        self.before = tuple(f for f in self.faults if declared("thruster_fault", f, "before_saturation"))
        self.after = tuple(f for f in self.faults if not declared("thruster_fault", f, "before_saturation"))
        self.saturation = saturation

    def reset(self) -> None:
        for f in self.faults:
            f.reset()

    def __call__(self, t: float, u_cmd: np.ndarray) -> np.ndarray:
        u = np.asarray(u_cmd, dtype=float)
        for fault in self.before:
            u = fault.apply(t, u)
        if self.saturation:
            u = self.thrusters.saturate(u)
        for fault in self.after:
            u = fault.apply(t, u)
        return u

    def active(self, t: float, batch: int | None = None) -> np.ndarray:
        """Activation flag of each fault at t: (n_faults,), or (batch, n_faults) per run.

        A fault whose parameters carry the batch axis (one onset per run, shape (B, 1, ...))
        is active for run i when it is active on every element of row i.
        """
        if batch is None:
            return np.array([bool(np.all(f.fault_active(t))) for f in self.faults], dtype=bool)
        out = np.empty((batch, len(self.faults)), dtype=bool)
        for j, f in enumerate(self.faults):
            a = np.asarray(f.fault_active(t), dtype=bool)
            out[:, j] = a.reshape(batch, -1).all(axis=1) if a.ndim else a
        return out
