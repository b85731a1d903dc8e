"""Recurrent (Elman-type, output-feedback) neural network of seeds 000/001 and its adaptation laws.

The network estimates the unknown drift F in η̈ = F + G(η) sat(u) (seed 000 eqs. 3–4;
seed 001 design form). It has one sigmoid hidden layer whose pre-activation sees the
input x, the previous hidden output Q̄ = Q(N−1) (context layer, 000's "semantic layer")
and the previous network output ȳ = F̂₁(N−1) (output feedback):

    z   = α x + β Q̄ + γ ȳ                  (pre-activation, one row per hidden neuron)
    Q   = f(z),  f(z) = 1/(1 + e^{−z})     (000 eq. 5 [R], "activation = 1/(1+…)" [S]; 001 eq. 4 [recon])
    F̂₁  = W Q                              (000 eqs. 6, 8 [S]; 001 eq. 3 writes Wᵀ Q [recon])

Shapes (batch dims allowed on everything): x (..., n_in), Q (..., n_h), F̂₁ (..., n_out),
W (..., n_out, n_h), α (..., n_h, n_in), β (..., n_h, n_h), γ (..., n_h, n_out).
W is stored as 000 writes it (F̂₁ = W Q, W ∈ ℝ^{3×6}); seed 001's Ŵ ∈ ℝ^{6×3} (ŷ = ŴᵀQ̂)
is its transpose, and its laws are transposed accordingly. Seeds 000/001: 6 hidden
neurons, 3 outputs; 000 has 4 inputs [ψ, η̂̇], 001 has 6 inputs [η, η̂̇]; every initial
weight is drawn from U(0, 0.5) [S].

Jacobians (000 §3.2 [R], 001 eq. 7): all three hidden arguments enter the same z, so
Q_α = Q_β = Q_γ = D = diag(Q̂ ∘ (1 − Q̂)); Q̄ and ȳ are treated as exogenous inputs
(their dependence on the weights is neglected, as the papers do).

Adaptation laws — written in the papers' sign convention, **s = s_paper** with
e = η_R − η (the controllers of this package use e = η − η_d and pass s_paper = −s):

* seed 000 eq. 29 / recipe §10 step 10 (`gradient_weight_laws`):

      Ŵ̇ = −λ_W s Q̂ᵀ,   α̂̇ = −λ_α D Ŵᵀ s xᵀ,   β̂̇ = −λ_β D Ŵᵀ s Q̄ᵀ,   γ̂̇ = −λ_γ D Ŵᵀ s ȳᵀ

  These are exactly gradient descent on sᵀF̂₁(θ) (with Q̄, ȳ exogenous): each law is
  θ̇ = −λ_θ ∂(sᵀF̂₁)/∂θ, which the tests check by finite differences.
* seed 001 eqs. 29–32 (`taylor_weight_laws`, [recon]): the same α̂, β̂, γ̂ laws and the
  Taylor-corrected output law Ŵ̇ = −Γ_W s [Q̂ − D ẑ]ᵀ, ẑ = α̂x + β̂Q̄ + γ̂ȳ (001 eq. 7).

Both laws cancel the weight-error terms of the Lyapunov functions 000 eq. 30 / 001 eq. 33
on the linearised approximation error (000 eq. 10, 001 eq. 7),

    F − F̂₁ = W̃ b + Ŵ D (α̃ x + β̃ Q̄ + γ̃ ȳ)  (+ ψ),    b = Q̂ (000),  b = Q̂ − D ẑ (001),

so that with ṡ = −k s − (F − F̂₁) the function V = ½ sᵀs + Σ ½ tr(θ̃ᵀ λ_θ⁻¹ θ̃) obeys
V̇ = −k sᵀs ≤ 0 (tested). The learning rates are scalars (the papers' λ I, Γ I),
optionally with batch dims (one per run); `check_rate` validates them
(the laws themselves do not, they run every control period).

The robust-term gain laws that accompany the network (000 §5.4, 001 eqs. 26–27) are
here too (`robust_gain_rate`, `robust_gain_rate_fractional`), in the same sign convention.

`RecurrentNetwork` holds weights and context for a batch of runs: `forward` evaluates one
pass without changing anything, `commit` stores its Q, F̂₁ as the next context, `adapt`
takes one forward-Euler step of given weight rates (with an optional per-run freeze mask).
"""

from __future__ import annotations

from typing import Literal, NamedTuple

import numpy as np
from scipy.special import expit

__all__ = [
    "RNNWeights",
    "RNNPass",
    "sigmoid",
    "initial_weights",
    "forward",
    "gradient_weight_laws",
    "taylor_weight_laws",
    "euler_step",
    "robust_gain_rate",
    "robust_gain_rate_fractional",
    "RecurrentNetwork",
    "check_rate",
]


class RNNWeights(NamedTuple):
    """Weights (or their rates of change): W (..., n_out, n_h), α (..., n_h, n_in), β (..., n_h, n_h), γ (..., n_h, n_out)."""

    W: np.ndarray
    alpha: np.ndarray
    beta: np.ndarray
    gamma: np.ndarray


class RNNPass(NamedTuple):
    """One forward pass: input x, context (Q̄, ȳ), pre-activation z, hidden Q and output y = F̂₁."""

    x: np.ndarray
    Q_prev: np.ndarray
    y_prev: np.ndarray
    z: np.ndarray
    Q: np.ndarray
    y: np.ndarray

    @property
    def slope(self) -> np.ndarray:
        """D = Q ∘ (1 − Q) (..., n_h): the diagonal of Q_α = Q_β = Q_γ."""
        return self.Q * (1.0 - self.Q)


def _mv(A: np.ndarray, x: np.ndarray) -> np.ndarray:
    return np.einsum("...ij,...j->...i", A, x)


def _outer(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return a[..., :, None] * b[..., None, :]


def _rate(lam) -> np.ndarray:
    """A learning rate (scalar, optional batch dims) broadcast against (..., rows, cols); not validated here."""
    return np.asarray(lam, dtype=float)[..., None, None]


def check_rate(lam, name: str) -> np.ndarray:
    """Validate a learning rate: finite and ≥ 0 (a scalar with optional batch dims)."""
    a = np.asarray(lam, dtype=float)
    if not np.all(np.isfinite(a)) or np.any(a < 0):
        raise ValueError(f"{name}: learning rates must be finite and ≥ 0, got {a.tolist()}")
    return a


def sigmoid(z: np.ndarray) -> np.ndarray:
    """f(z) = 1/(1 + e^{−z}) elementwise (`scipy.special.expit`: accurate, no overflow for large |z|)."""
    return expit(np.asarray(z, dtype=float))


def initial_weights(n_in: int, n_hidden: int, n_out: int, seed: int = 0, low: float = 0.0, high: float = 0.5) -> RNNWeights:
    """Initial weights drawn uniformly from [low, high) (the papers: U[0, 0.5]), deterministic in `seed`.

    One `numpy.random.default_rng(seed)` stream draws W, α, β, γ in that order, so the
    same seed always gives the same network.
    """
    for name, v in (("n_in", n_in), ("n_hidden", n_hidden), ("n_out", n_out)):
        if int(v) != v or v < 1:
            raise ValueError(f"{name}: must be a positive integer, got {v!r}")
    if not (np.isfinite(low) and np.isfinite(high) and high >= low):
        raise ValueError(f"weight range: need finite low ≤ high, got [{low}, {high}]")
    rng = np.random.default_rng(seed)
    W = rng.uniform(low, high, (n_out, n_hidden))
    alpha = rng.uniform(low, high, (n_hidden, n_in))
    beta = rng.uniform(low, high, (n_hidden, n_hidden))
    gamma = rng.uniform(low, high, (n_hidden, n_out))
    return RNNWeights(W, alpha, beta, gamma)


def forward(weights: RNNWeights, x: np.ndarray, Q_prev: np.ndarray, y_prev: np.ndarray) -> RNNPass:
    """z = αx + βQ̄ + γȳ, Q = f(z), y = WQ (000 eqs. 5, 6, 8; 001 eqs. 3–4). Nothing is mutated."""
    x = np.asarray(x, dtype=float)
    z = _mv(weights.alpha, x) + _mv(weights.beta, Q_prev) + _mv(weights.gamma, y_prev)
    Q = sigmoid(z)
    return RNNPass(x, np.asarray(Q_prev), np.asarray(y_prev), z, Q, _mv(weights.W, Q))


def _hidden_laws(weights: RNNWeights, p: RNNPass, s: np.ndarray, lam_alpha, lam_beta, lam_gamma):
    g = p.slope * _mv(np.swapaxes(weights.W, -1, -2), s)  # D Ŵᵀ s  (..., n_h)
    return (
        -_rate(lam_alpha) * _outer(g, p.x),
        -_rate(lam_beta) * _outer(g, p.Q_prev),
        -_rate(lam_gamma) * _outer(g, p.y_prev),
    )


def gradient_weight_laws(weights: RNNWeights, p: RNNPass, s_paper: np.ndarray, lam_W, lam_alpha, lam_beta, lam_gamma) -> RNNWeights:
    """Weight rates of seed 000 eq. 29 (recipe §10 step 10), for the paper's s (e = η_R − η).

    Ŵ̇ = −λ_W s Q̂ᵀ;  α̂̇ = −λ_α D Ŵᵀ s xᵀ;  β̂̇ = −λ_β D Ŵᵀ s Q̄ᵀ;  γ̂̇ = −λ_γ D Ŵᵀ s ȳᵀ, D = diag(Q̂(1 − Q̂)).
    The seed writes ζᵀ for the input in the α̂ law; it is the network input x.
    """
    s = np.asarray(s_paper, dtype=float)
    dW = -_rate(lam_W) * _outer(s, p.Q)
    return RNNWeights(dW, *_hidden_laws(weights, p, s, lam_alpha, lam_beta, lam_gamma))


def taylor_weight_laws(weights: RNNWeights, p: RNNPass, s_paper: np.ndarray, Gamma_W, Gamma_alpha, Gamma_beta, Gamma_gamma) -> RNNWeights:
    """Weight rates of seed 001 eqs. 29–32 [recon], for the paper's s (e = η_r − η).

    (29) Ŵ̇ = −Γ_W s [Q̂ − D ẑ]ᵀ with ẑ = α̂x + β̂Q̄ + γ̂ȳ (001 writes Ŵ ∈ ℝ^{n_h×3} and
    Ŵ̇ = −Γ_W [Q̂ − Dẑ] sᵀ; stored transposed here); (30)–(32) as seed 000.
    """
    s = np.asarray(s_paper, dtype=float)
    dW = -_rate(Gamma_W) * _outer(s, p.Q - p.slope * p.z)
    return RNNWeights(dW, *_hidden_laws(weights, p, s, Gamma_alpha, Gamma_beta, Gamma_gamma))


def euler_step(weights: RNNWeights, rates: RNNWeights, dt: float, active: np.ndarray | None = None) -> RNNWeights:
    """θ + dt θ̇ for every weight matrix; where `active` (batch shape) is False the weights are kept."""
    if active is None:
        return RNNWeights(*(w + dt * r for w, r in zip(weights, rates)))
    a = np.asarray(active, dtype=float)[..., None, None]
    return RNNWeights(*(w + (a * dt) * r for w, r in zip(weights, rates)))


def robust_gain_rate(s_paper: np.ndarray, lam_h, reading: Literal["b", "a"] = "b") -> np.ndarray:
    """ĥ̇ of seed 000's robust term (§5.4), for the paper's s.

    Reading (b) (the note's recommendation): Ψ̂ = ĥ ∘ s with ĥ̇ = −λ_h (s ∘ s), which cancels
    −h̃ᵀ(s∘s) in V̇₂ (eq. 30); ĥ(0) = 0 gives ĥ ≤ 0, non-increasing.
    Reading (a): Ψ̂ = ĥ (a bias estimate) with ĥ̇ = −λ_h s (as printed; diverged in the note's check).
    """
    s = np.asarray(s_paper, dtype=float)
    if reading == "b":
        return -lam_h * s * s
    if reading == "a":
        return -lam_h * s
    raise ValueError(f"reading: must be 'b' or 'a', got {reading!r}")


def robust_gain_rate_fractional(s_paper: np.ndarray, Gamma_h, exponent: float = 12.0 / 5.0, phi=0.01) -> np.ndarray:
    """ĥ̇ of seed 001 eq. 27 [recon]: −Γ_h |s|^{12/5} where |s_i| > φ_i, 0 inside the boundary layer.

    The fractional-order law with the boundary technique; ĥ(0) = 0 gives ĥ ≤ 0 (non-increasing).
    `exponent` 12/5 is the note's low-confidence assignment (alternatives 2, 5/7).
    """
    s = np.asarray(s_paper, dtype=float)
    a = np.abs(s)
    return np.where(a > phi, -Gamma_h * a**exponent, 0.0)


class RecurrentNetwork:
    """The recurrent network of seeds 000/001 with its weights and context for a batch of runs.

    Parameters
    ----------
    n_in, n_hidden, n_out : int
        Layer sizes (000: 4-6-3, 001: 6-6-3).
    seed : int
        Seed of the initial weights U[low, high) (`initial_weights`): deterministic. All
        runs of a batch start from the same network.
    low, high : float
        Initial-weight range; the papers: [0, 0.5].

    Attributes
    ----------
    weights : RNNWeights
        Current weights, (batch..., ·, ·) after `reset`.
    Q_prev, y_prev : ndarray
        Context: the previous hidden output and network output (zero after `reset` [PH]).
    """

    def __init__(self, n_in: int, n_hidden: int = 6, n_out: int = 3, seed: int = 0, low: float = 0.0, high: float = 0.5):
        self.n_in, self.n_hidden, self.n_out = int(n_in), int(n_hidden), int(n_out)
        self.seed = int(seed)
        self.initial = initial_weights(self.n_in, self.n_hidden, self.n_out, self.seed, low, high)
        for w in self.initial:
            w.setflags(write=False)
        self.weights: RNNWeights | None = None
        self.Q_prev = self.y_prev = None

    def reset(self, batch_shape: tuple[int, ...] = ()) -> None:
        """Initial weights (copied to every run of the batch) and a zero context."""
        b = tuple(batch_shape)
        self.weights = RNNWeights(*(np.array(np.broadcast_to(w, b + w.shape)) for w in self.initial))
        self.Q_prev = np.zeros(b + (self.n_hidden,))
        self.y_prev = np.zeros(b + (self.n_out,))

    def forward(self, x: np.ndarray) -> RNNPass:
        """One pass at input x (..., n_in) with the current weights and context (nothing changes)."""
        if self.weights is None:
            raise RuntimeError("RecurrentNetwork: call reset() before forward()")
        x = np.asarray(x, dtype=float)
        if x.shape[-1] != self.n_in:
            raise ValueError(f"x: expected {self.n_in} network inputs, got shape {x.shape}")
        return forward(self.weights, x, self.Q_prev, self.y_prev)

    def commit(self, p: RNNPass) -> None:
        """Store the pass's Q, F̂₁ as the context of the next pass (Q̄ ← Q, ȳ ← F̂₁; 000 §10 step 11)."""
        self.Q_prev = np.array(p.Q)
        self.y_prev = np.array(p.y)

    def adapt(self, rates: RNNWeights, dt: float, active: np.ndarray | None = None) -> None:
        """One forward-Euler step of the weights with the given rates (frozen where `active` is False)."""
        self.weights = euler_step(self.weights, rates, dt, active)

    def norms(self) -> dict[str, np.ndarray]:
        """Frobenius norms of W, α, β, γ (batch shape each)."""
        return {f"norm_{k}": np.sqrt(np.sum(w * w, axis=(-2, -1))) for k, w in zip(RNNWeights._fields, self.weights)}
