"""LMI design of the sliding-mode observer gains (seed 000 eq. 25 = seed 001 eq. 20).

Notation (note 000 §4, note 001 §3). In the transformed coordinates ζ₁ = η, ζ₂ = η̇ − T₂η
(000 eq. 14) the observer error Δ = ζ̂ − ζ has the linear part A_o = A − L C with

    A = [[T₂, I], [−T₂², −T₂]]  (000 eq. 16),   C = [I, 0],   L = [L₁; L₂]  (L₁, L₂ diagonal)
    A_o = [[T₂ − L₁, I], [−(T₂² + L₂), −T₂]]    (000 eq. 20, 001 eq. 11)

The design condition is the Riccati inequality (000 eq. 21, 001 eq. 13)

    P A_o + A_oᵀ P + (1/ε_o) P P + Φ + Q_o ≤ 0,    Φ = diag(0, ε_o σ² I)        (000 eq. 20)

which, with M = P L (M₁, M₂ diagonal) and the Schur complement, is the LMI in (P, M)

    [[P A + Aᵀ P − M C − Cᵀ Mᵀ + Φ + Q_o,  P    ],
     [P,                                  −ε_o I]]  < 0                          (000 eq. 25)

and L = P⁻¹ M. Seed 000's (25) carries Φ (its Lipschitz assumption (13), ‖F − F̂‖ ≤ σ‖velocity
error‖, with the note's Δ₂ᵀΔ₂ reading of Φ) and no Q_o; seed 001's (20) carries Q_o and, in the
note's recommended constant-bound reading of its Assumption 2 (001 §3 (12b)), no Φ (σ = 0 here).
Both are this one function: pass ``sigma=0`` for 001's reading (b), ``Q_o=0`` for 000.

Structure of P (reconstruction, labelled): the gains must stay diagonal (L₁ = diag(l₁ᵢ), L₂ =
diag(l₂ᵢ), both papers), so P is restricted to diagonal blocks, P = [[D₁₁, D₁₂], [D₁₂, D₂₂]]
with D diagonal ("full", the shape of seed 000's published P, §4.6) or D₁₂ = 0
("block_diagonal", seed 001's P = diag(P₁, P₂)). Then L = P⁻¹M is again of that form.

Which feasible point (departure, stated): the papers solved a feasibility problem with an LMI
toolbox and report one point; a feasibility solve has no unique answer and, left alone, an
interior-point solver can return very large gains (the LMI only bounds M from one side). The
point returned here is fixed by two convex problems, both with the strict LMI imposed with a
small margin (LMI ≤ −margin·I):

1. λ* = max λ such that P ≥ λ I (the largest Lyapunov matrix the inequality admits; bounded,
   because the (1/ε_o) P P term bounds P). If this is infeasible the LMI is infeasible and a
   one-line ValueError names it.
2. the least output injection: minimise ‖M‖_F² subject to P ≥ p_fraction · λ* · I.

With the published T₂ this gives gains of the published size (e.g. T₂ = I, Q_o = I, ε_o = 2,
block-diagonal: L₁ ≈ 1.72, L₂ ≈ 0 against 001's 2.5, −0.222); it does not reproduce the
published numbers exactly (note 001 §3 (20): they also satisfy an extra equality).

Feasibility facts useful for choosing σ (derivable by hand, per axis, with Q_o = 0; ε_o then
only scales P): the full structure is feasible iff σ² < 1 + T₂², the block-diagonal one iff
σ < T₂ (note 001 §3 (12a): σ = 2 with T₂ = I is infeasible under the Lipschitz reading).

Results are cached per argument tuple (functools.lru_cache), so a scenario solves once; the
returned arrays are read-only.
"""

from __future__ import annotations

from functools import lru_cache
from typing import Literal, NamedTuple

import numpy as np

from ..parameters import number

__all__ = ["ObserverLMISolution", "solve_observer_lmi", "check_lmi", "observer_matrices", "expand_p"]

Structure = Literal["full", "block_diagonal"]


class ObserverLMISolution(NamedTuple):
    """Gains from the observer LMI: L₁, L₂ (n,), P (2n, 2n), M₁ = diag part of P L (n,), M₂ (n,).

    ``max_eig`` is `check_lmi` at the returned point (< 0), ``solver`` the cvxpy solver used.
    """

    L1: np.ndarray
    L2: np.ndarray
    P: np.ndarray
    M1: np.ndarray
    M2: np.ndarray
    max_eig: float
    solver: str


def _frozen(a) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.flags.writeable = False
    return a


def _vector(name: str, value, n: int | None = None) -> np.ndarray:
    """A scalar or one value per DOF (one run: the LMI is designed per run), finite (`parameters.number`)."""
    v = np.atleast_1d(np.asarray(number(name, value), dtype=float))
    if v.ndim != 1:
        raise ValueError(f"{name}: expected a scalar or one value per DOF, got shape {v.shape}")
    if n is not None and v.shape[0] != n:
        if v.shape[0] == 1:
            v = np.full(n, v[0])
        else:
            raise ValueError(f"{name}: expected a scalar or {n} values, got {v.shape[0]}")
    return v


def _q_matrix(Q_o, n: int) -> np.ndarray:
    """Q_o as a symmetric PSD (2n, 2n) matrix from a scalar, 2n diagonal values or a matrix."""
    Q = np.asarray(Q_o, dtype=float)
    if Q.ndim == 0:
        Q = float(Q) * np.eye(2 * n)
    elif Q.ndim == 1 and Q.shape[0] == 2 * n:
        Q = np.diag(Q)
    elif Q.shape != (2 * n, 2 * n):
        raise ValueError(f"Q_o: expected a scalar, {2 * n} diagonal values or a {2 * n}x{2 * n} matrix, got shape {Q.shape}")
    if not np.all(np.isfinite(Q)) or not np.allclose(Q, Q.T, atol=1e-12):
        raise ValueError("Q_o: must be a finite symmetric matrix")
    if np.linalg.eigvalsh(Q).min() < -1e-12:
        raise ValueError(f"Q_o: must be positive semi-definite (smallest eigenvalue {np.linalg.eigvalsh(Q).min():.3g})")
    return 0.5 * (Q + Q.T)


def observer_matrices(T2) -> tuple[np.ndarray, np.ndarray]:
    """A = [[T₂, I], [−T₂², −T₂]] (2n, 2n) and C = [I, 0] (n, 2n) of 000 eq. 16 for diagonal T₂ (n,)."""
    t = _vector("T2", T2)
    n = t.shape[0]
    I = np.eye(n)
    A = np.block([[np.diag(t), I], [-np.diag(t**2), -np.diag(t)]])
    C = np.hstack([I, np.zeros((n, n))])
    return A, C


def _check_common(sigma, eps_o):
    sigma = float(sigma)
    eps_o = float(eps_o)
    if not (np.isfinite(sigma) and sigma >= 0):
        raise ValueError(f"sigma: must be finite and >= 0, got {sigma}")
    if not (np.isfinite(eps_o) and eps_o > 0):
        raise ValueError(f"eps_o: must be finite and > 0, got {eps_o}")
    return sigma, eps_o


def check_lmi(T2, L1, L2, P, *, sigma: float = 0.0, eps_o: float = 1.0, Q_o=0.0) -> float:
    """Largest eigenvalue of the 000 eq. 25 matrix at given gains (≤ 0: satisfied, < 0: strictly).

    [[P A_o + A_oᵀ P + Φ + Q_o, P], [P, −ε_o I]] with A_o = A − [diag L₁; diag L₂] C and
    Φ = diag(0, ε_o σ² I). T₂, L₁, L₂ are scalars or n values (n from the longest; a scalar with
    n > 1 is broadcast), P is (2n, 2n) or a per-axis 2×2 block [[p₁₁, p₁₂], [p₁₂, p₂₂]]
    (expanded as P ⊗-block with I_n). By the Schur complement the value is negative exactly
    when the Riccati inequality (000 eq. 21 / 001 eq. 13) holds strictly.
    """
    sigma, eps_o = _check_common(sigma, eps_o)
    P = np.asarray(P, dtype=float)
    sizes = [np.size(T2), np.size(L1), np.size(L2)]
    n = max(sizes + [P.shape[-1] // 2 if P.ndim == 2 else 1])
    t, l1, l2 = _vector("T2", T2, n), _vector("L1", L1, n), _vector("L2", L2, n)
    P = expand_p(P, n)
    A, C = observer_matrices(t)
    L = np.vstack([np.diag(l1), np.diag(l2)])
    Ao = A - L @ C
    Phi = np.zeros((2 * n, 2 * n))
    Phi[n:, n:] = eps_o * sigma**2 * np.eye(n)
    X = P @ Ao + Ao.T @ P + Phi + _q_matrix(Q_o, n)
    big = np.block([[X, P], [P, -eps_o * np.eye(2 * n)]])
    return float(np.linalg.eigvalsh(0.5 * (big + big.T)).max())


def expand_p(P, n: int) -> np.ndarray:
    """P as (2n, 2n): given so, or a per-axis 2×2 [[p₁₁, p₁₂], [p₁₂, p₂₂]] expanded to [[p₁₁I, p₁₂I], [p₁₂I, p₂₂I]].

    Raises ValueError "P: ..." for any other shape.
    """
    P = np.asarray(P, dtype=float)
    if P.shape == (2 * n, 2 * n):
        return P
    if P.shape == (2, 2):
        return np.kron(P, np.eye(n))
    raise ValueError(f"P: expected a {2 * n}x{2 * n} matrix or a 2x2 per-axis block, got shape {P.shape}")


def solve_observer_lmi(
    T2,
    *,
    sigma: float = 0.0,
    eps_o: float = 1.0,
    Q_o=0.0,
    structure: Structure = "full",
    margin: float = 1e-6,
    p_fraction: float = 0.5,
) -> ObserverLMISolution:
    """Solve 000 eq. 25 (= 001 eq. 20) for P and the diagonal gains L₁, L₂ (see the module notes).

    T₂: diagonal of the transformation (n values, > 0; a scalar means n = 1). σ ≥ 0 (0: 001's
    constant-bound reading, no Φ), ε_o > 0, Q_o ≥ 0 (scalar, 2n values or a 2n×2n matrix),
    ``structure`` "full" (000) or "block_diagonal" (001), ``margin`` > 0 the strictness of the
    inequality, ``p_fraction`` in (0, 1] the normalisation of step 2. Raises ValueError
    "observer LMI (000 eq. 25) infeasible for sigma=..." when no P, L exist. Cached.
    """
    t = _vector("T2", T2)
    if np.any(t <= 0):
        raise ValueError(f"T2: entries must be > 0, got {t.tolist()}")
    sigma, eps_o = _check_common(sigma, eps_o)
    Q = _q_matrix(Q_o, t.shape[0])
    if structure not in ("full", "block_diagonal"):
        raise ValueError(f"structure: must be 'full' or 'block_diagonal', got {structure!r}")
    if not (np.isfinite(margin) and margin > 0):
        raise ValueError(f"margin: must be > 0, got {margin}")
    if not (0 < p_fraction <= 1):
        raise ValueError(f"p_fraction: must be in (0, 1], got {p_fraction}")
    return _solve_cached(
        tuple(float(x) for x in t), sigma, eps_o, tuple(map(tuple, Q.tolist())), structure, float(margin), float(p_fraction)
    )


def _solvers() -> list[str]:
    import cvxpy as cp

    have = set(cp.installed_solvers())
    return [s for s in ("CLARABEL", "SCS") if s in have]


@lru_cache(maxsize=256)
def _solve_cached(t: tuple, sigma: float, eps_o: float, Q: tuple, structure: str, margin: float, p_fraction: float):
    import cvxpy as cp

    tv = np.asarray(t)
    n = tv.shape[0]
    A, C = observer_matrices(tv)
    Qm = np.asarray(Q)
    Phi = np.zeros((2 * n, 2 * n))
    Phi[n:, n:] = eps_o * sigma**2 * np.eye(n)
    p11, p22, m1, m2 = (cp.Variable(n) for _ in range(4))
    p12 = cp.Variable(n) if structure == "full" else np.zeros(n)
    P = cp.bmat([[cp.diag(p11), cp.diag(p12)], [cp.diag(p12), cp.diag(p22)]])
    M = cp.vstack([cp.diag(m1), cp.diag(m2)])
    X = P @ A + A.T @ P - M @ C - C.T @ M.T + Phi + Qm
    big = cp.bmat([[X, P], [P, -eps_o * np.eye(2 * n)]])
    # the expression is symmetric by construction; symmetrise so cvxpy accepts it as an LMI
    lmi = 0.5 * (big + big.T) << -margin * np.eye(4 * n)
    lam = cp.Variable()
    where = f"sigma={sigma:g}, eps_o={eps_o:g}, T2={list(t)}, structure={structure!r}"
    last_error = "no solver (CLARABEL or SCS) installed"
    for solver in _solvers():
        try:
            stage1 = cp.Problem(cp.Maximize(lam), [lmi, P >> lam * np.eye(2 * n)])
            stage1.solve(solver=solver)
            if stage1.status in ("infeasible", "infeasible_inaccurate"):
                raise ValueError(f"observer LMI (000 eq. 25) infeasible for {where}")
            if stage1.status not in ("optimal", "optimal_inaccurate") or lam.value is None or lam.value <= 0:
                last_error = f"{solver}: stage 1 status {stage1.status}"
                continue
            stage2 = cp.Problem(cp.Minimize(cp.sum_squares(cp.hstack([m1, m2]))), [lmi, P >> p_fraction * float(lam.value) * np.eye(2 * n)])
            stage2.solve(solver=solver)
            if stage2.status not in ("optimal", "optimal_inaccurate"):
                last_error = f"{solver}: stage 2 status {stage2.status}"
                continue
        except cp.error.SolverError as exc:  # pragma: no cover - solver-specific failures
            last_error = f"{solver}: {exc}"
            continue
        Pv = np.asarray(P.value, dtype=float)
        Pv = 0.5 * (Pv + Pv.T)
        M1 = np.asarray(m1.value, dtype=float)
        M2 = np.asarray(m2.value, dtype=float)
        L = np.linalg.solve(Pv, np.vstack([np.diag(M1), np.diag(M2)]))
        L1, L2 = np.diag(L[:n]).copy(), np.diag(L[n:]).copy()
        worst = check_lmi(tv, L1, L2, Pv, sigma=sigma, eps_o=eps_o, Q_o=Qm)
        if worst >= 0:
            last_error = f"{solver}: returned point violates the LMI (max eigenvalue {worst:.3g})"
            continue
        return ObserverLMISolution(_frozen(L1), _frozen(L2), _frozen(Pv), _frozen(M1), _frozen(M2), worst, solver)
    raise ValueError(f"observer LMI (000 eq. 25) could not be solved for {where}: {last_error}")
