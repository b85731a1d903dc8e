"""Switching functions φ(s) of sliding-mode control, and the signed power sig^a(x).

Every switching function is applied elementwise to s of any shape (..., n) and
has the same interface (`Switching`): ``phi(s)`` returns φ(s) ∈ [−1, 1] and
``phi.derivative(s)`` returns dφ/ds. All are odd, non-decreasing, bounded by 1
and tend to sign(s) in their sharp limit:

=================  ====================================  =========================================
class              φ(s)                                  notes
=================  ====================================  =========================================
`Sign`             sign(s)                               the discontinuous law of the proofs
`Saturation`       sat(s/Φ) = min(max(s/Φ, −1), 1)       boundary layer of width Φ > 0
`Tanh`             tanh(s/k)                             smooth boundary layer of width k > 0
`WeightedTanh`     tanh(σ∘s)  (seed 002 eq. 19)          weighting factor σ ≥ 0; σ = 0 gives φ ≡ 0
=================  ====================================  =========================================

`Tanh` and `WeightedTanh` are the same curve for k = 1/σ; they differ in their
parameter. A width k → 0 gives sign(s), and a weight σ → 0 switches the term off,
which seed 002 needs for its ambiguous σ₄ = σ₅ = 10^{±6}. Seed 002
eq. 19 writes tanh(σs) = (e^{σs} − e^{−σs})/(e^{σs} + e^{−σs}); it is evaluated
with `numpy.tanh`, which equals that ratio and does not overflow for large σs.

Parameters (Φ, k, σ) are scalars or per-DOF arrays with optional batch dims; they
broadcast against s. Functional forms with the same names in lower case
(`sign`, `saturation`, `tanh`, `weighted_tanh`) are provided for one-off use.

`sig(x, a) = |x|^a sign(x)` is the signed power of terminal and fixed-time
sliding modes. Its derivative a|x|^{a−1} is singular at 0 for a < 1, and the
companion |x|^p with p < 0 (seed 002's |z₂|^{1−γ}) is singular too; `sig_derivative`
and `abs_pow` regularise with max(|x|, ε), which is exact for |x| ≥ ε and bounded
by a ε^{a−1} (resp. ε^p) inside (issue 5 item 7).
"""

from __future__ import annotations

from typing import Literal, Protocol, runtime_checkable

import numba as nb
import numpy as np

from ...kernel_ops import maximum, power, sign as _sign

__all__ = [
    "Switching",
    "Sign",
    "Saturation",
    "Tanh",
    "WeightedTanh",
    "make_switching",
    "sign",
    "saturation",
    "tanh",
    "weighted_tanh",
    "sig",
    "sig_derivative",
    "abs_pow",
    "SIG_EPS",
]

SIG_EPS = 1e-9
"""Default regularisation ε of `sig_derivative` and `abs_pow`."""


def param_array(value, name: str, *, positive: bool) -> np.ndarray:
    """A read-only finite float array, > 0 (positive) or ≥ 0; ValueError naming `name`."""
    a = np.array(value, dtype=float)
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name}: must be finite, got {a.tolist()}")
    if positive and np.any(a <= 0):
        raise ValueError(f"{name}: must be > 0, got {a.tolist()}")
    if not positive and np.any(a < 0):
        raise ValueError(f"{name}: must be ≥ 0, got {a.tolist()}")
    a.setflags(write=False)
    return a


# ----------------------------------------------------------------------------- functions


def sign(s: np.ndarray) -> np.ndarray:
    """sign(s) elementwise, with sign(0) = 0."""
    return np.sign(s)


def saturation(s: np.ndarray, phi) -> np.ndarray:
    """sat(s/Φ) = min(max(s/Φ, −1), 1) elementwise (boundary layer of width Φ > 0)."""
    return np.minimum(np.maximum(np.asarray(s) / phi, -1.0), 1.0)


def tanh(s: np.ndarray, k) -> np.ndarray:
    """tanh(s/k) elementwise (smooth boundary layer of width k > 0; slope 1/k at 0)."""
    return np.tanh(np.asarray(s) / k)


def weighted_tanh(s: np.ndarray, sigma) -> np.ndarray:
    """tanh(σ∘s) elementwise, seed 002 eq. 19 (weighting factor σ ≥ 0; slope σ at 0)."""
    return np.tanh(sigma * np.asarray(s))


def sig(x: np.ndarray, a, delta=None) -> np.ndarray:
    """sig^a(x) = |x|^a sign(x) elementwise, a ≥ 0 (any shape; a and δ broadcast).

    Continuous for a > 0 and sig^a(0) = 0; sig^1 is the identity and sig^0 = sign. The one
    definition every controller and observer uses. With a boundary layer ``delta`` δ > 0
    (a departure some observers offer, not in the papers) it is x · max(|x|, δ)^(a−1):
    the chord δ^(a−1) x on |x| < δ, continuous at |x| = δ, with a finite slope at 0;
    lanes with δ = 0 (or ``delta=None``) keep the plain power.
    """
    x = np.asarray(x, dtype=float)
    plain = np.abs(x) ** a * np.sign(x)
    if delta is None:
        return plain
    d = np.asarray(delta, dtype=float)
    if not np.any(d > 0):
        return plain
    return np.where(d > 0, x * np.maximum(np.abs(x), np.where(d > 0, d, 1.0)) ** (np.asarray(a, dtype=float) - 1.0), plain)


@nb.njit(cache=True, inline="always")
def sig_scalar(x, a, fast):
    """`sig` for one float in a compiled kernel, bit for bit: |x|^a sign(x).

    ``fast``: the reference's exponent had size 1 (NumPy's power fast paths, `kernel_ops.power`).
    """
    return power(abs(x), a, fast) * _sign(x)


@nb.njit(cache=True, inline="always")
def sig_layer_scalar(x, a, delta, fast):
    """`sig` with the boundary layer δ = ``delta`` for one float: x·max(|x|, δ)^(a−1) if δ > 0, else sig^a(x)."""
    if delta > 0.0:
        return x * power(maximum(abs(x), delta), a - 1.0, fast)
    return power(abs(x), a, fast) * _sign(x)


def sig_derivative(x: np.ndarray, a, eps: float = SIG_EPS) -> np.ndarray:
    """d sig^a(x)/dx = a|x|^{a−1}, regularised where it is singular.

    For a ≥ 1 the value is exact (a|x|^{a−1} → 0 at x = 0 for a > 1, and 1 for a = 1).
    For a < 1 it is a·max(|x|, ε)^{a−1}: exact for |x| ≥ ε, continuous, and bounded
    by a ε^{a−1} (instead of +∞) at x = 0.
    """
    ax = np.abs(np.asarray(x, dtype=float))
    a = np.asarray(a, dtype=float)
    base = np.where(a < 1.0, np.maximum(ax, eps), ax)
    return a * base ** (a - 1.0)


def abs_pow(x: np.ndarray, p, eps: float = SIG_EPS) -> np.ndarray:
    """|x|^p elementwise, regularised as max(|x|, ε)^p where p < 0 (singular at 0).

    Exact for p ≥ 0 (0^0 = 1) and, for p < 0, exact for |x| ≥ ε and bounded by ε^p.
    Seed 002 needs |z₂|^{1−γ} with γ = 1.01.
    """
    ax = np.abs(np.asarray(x, dtype=float))
    p = np.asarray(p, dtype=float)
    return np.where(p < 0.0, np.maximum(ax, eps), ax) ** p


# ----------------------------------------------------------------------------- classes


@runtime_checkable
class Switching(Protocol):
    """φ(s) elementwise: odd, non-decreasing, |φ| ≤ 1; ``derivative`` gives dφ/ds."""

    name: str

    def __call__(self, s: np.ndarray) -> np.ndarray: ...

    def derivative(self, s: np.ndarray) -> np.ndarray: ...


class Sign:
    """φ(s) = sign(s), sign(0) = 0 — the discontinuous switching of the stability proofs.

    ``derivative`` is 0 (the Dirac mass at s = 0 is not represented).
    """

    name = "sign"

    def __call__(self, s: np.ndarray) -> np.ndarray:
        return np.sign(s)

    def derivative(self, s: np.ndarray) -> np.ndarray:
        return np.zeros(np.shape(s))

    def __repr__(self) -> str:
        return "Sign()"


class Saturation:
    """φ(s) = sat(s/Φ): linear inside the boundary layer |s| < Φ, ±1 outside (Slotine & Li 1991 §7.2).

    Parameters
    ----------
    phi : float or array_like (..., n)
        Boundary-layer width Φ > 0 (per DOF and batch dims allowed).
    """

    name = "saturation"

    def __init__(self, phi):
        self.phi = param_array(phi, "saturation.phi", positive=True)

    def __call__(self, s: np.ndarray) -> np.ndarray:
        return np.minimum(np.maximum(np.asarray(s) / self.phi, -1.0), 1.0)

    def derivative(self, s: np.ndarray) -> np.ndarray:
        s = np.asarray(s)
        return np.where(np.abs(s) < self.phi, 1.0 / self.phi, 0.0)

    def __repr__(self) -> str:
        return f"Saturation(phi={self.phi.tolist()})"


class Tanh:
    """φ(s) = tanh(s/k): a smooth boundary layer of width k > 0 (slope 1/k at s = 0).

    Parameters
    ----------
    k : float or array_like (..., n)
        Width k > 0 (per DOF and batch dims allowed); k → 0 gives sign(s).
    """

    name = "tanh"

    def __init__(self, k):
        self.k = param_array(k, "tanh.k", positive=True)

    def __call__(self, s: np.ndarray) -> np.ndarray:
        return np.tanh(np.asarray(s) / self.k)

    def derivative(self, s: np.ndarray) -> np.ndarray:
        return (1.0 - np.tanh(np.asarray(s) / self.k) ** 2) / self.k

    def __repr__(self) -> str:
        return f"Tanh(k={self.k.tolist()})"


class WeightedTanh:
    """φ(s) = tanh(σ∘s), the weighted hyperbolic tangent of seed 002 eq. 19.

    Seed 002 replaces every sign(s) of its law (17) by tanh(σᵢ s) with its own
    weight per term (eq. 20; σ₁ per DOF, σ₂…σ₅ scalars, Table 1). Large σ
    approaches sign(s) (robust, chattering); small σ smooths (σ = 0 switches the
    term off).

    Parameters
    ----------
    sigma : float or array_like (..., n)
        Weighting factor σ ≥ 0 (per DOF and batch dims allowed).
    """

    name = "weighted_tanh"

    def __init__(self, sigma):
        self.sigma = param_array(sigma, "weighted_tanh.sigma", positive=False)

    def __call__(self, s: np.ndarray) -> np.ndarray:
        return np.tanh(self.sigma * np.asarray(s))

    def derivative(self, s: np.ndarray) -> np.ndarray:
        return self.sigma * (1.0 - np.tanh(self.sigma * np.asarray(s)) ** 2)

    def __repr__(self) -> str:
        return f"WeightedTanh(sigma={self.sigma.tolist()})"


SwitchingKind = Literal["sign", "saturation", "tanh", "weighted_tanh"]


def make_switching(kind: SwitchingKind, param=None) -> Switching:
    """A switching function by name, as a scenario names it.

    ``param`` is Φ for "saturation", k for "tanh", σ for "weighted_tanh" (required
    for those) and must be None for "sign".
    """
    if kind == "sign":
        if param is not None:
            raise ValueError(f"switching: 'sign' takes no parameter, got {param!r}")
        return Sign()
    if param is None:
        raise ValueError(f"switching: {kind!r} needs its parameter (width or weight)")
    if kind == "saturation":
        return Saturation(param)
    if kind == "tanh":
        return Tanh(param)
    if kind == "weighted_tanh":
        return WeightedTanh(param)
    raise ValueError(f"switching: must be 'sign', 'saturation', 'tanh' or 'weighted_tanh', got {kind!r}")
