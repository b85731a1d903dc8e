"""Reaching laws ṡ = law(s): the commanded dynamics of the sliding variable.

A reaching law is called on s of shape (..., n) and returns the commanded ṡ of the
same shape; gains are scalars or per-DOF arrays (batch dims allowed) that
broadcast against s. Every law is odd in s and makes s·law(s) < 0 for s ≠ 0 (gains
> 0), so each channel of ṡ = law(s) decays monotonically to 0.

``reaching_time(s0)`` is an upper bound, per element, on the time in which the
scalar system ṡ = law(s), s(0) = s0, reaches s = 0 (with sign switching; with a
continuous switching function the law only converges asymptotically and the bound
is +∞ unless s0 = 0). Fixed-time laws also have ``fixed_time_bound()``, a bound
independent of s0.

=============================  ===========================================================  ==================
class                          ṡ =                                                          source
=============================  ===========================================================  ==================
`ConstantExponential`          −k_s s − k_sw φ(s)                                           seed 003 eq. 30
`PowerRate`                    −k1 sig^α(s) − k2 s,   0 < α < 1                             Gao & Hung 1993
`BiPowerFixedTime`             −k3 sig^λ1(s) − k4 sig^λ2(s),   λ1 > 1 > λ2 > 0              seed 004 eq. 73
`AdaptivePowerVariableRate`    −k1|s|^α φ1(s) − k2[μ + (1−μ)e^{−δ s²}] φ2(s)                seed 002 eq. 15/20
=============================  ===========================================================  ==================
"""

from __future__ import annotations

import numpy as np

from .switching import param_array, Sign, Switching, sig

__all__ = [
    "ReachingLaw",
    "ConstantExponential",
    "PowerRate",
    "BiPowerFixedTime",
    "AdaptivePowerVariableRate",
]


def _g(value, name: str, *, positive: bool = False) -> np.ndarray:
    return param_array(value, name, positive=positive)


def _interval(a: np.ndarray, name: str, lo: float, hi: float) -> None:
    if np.any(a <= lo) or np.any(a >= hi):
        raise ValueError(f"{name}: must lie in ({lo:g}, {hi:g}), got {a.tolist()}")


class ReachingLaw:
    """Base of the reaching laws (see the module docstring)."""

    switching: Switching | None = None

    def __call__(self, s: np.ndarray) -> np.ndarray:  # pragma: no cover - interface
        raise NotImplementedError

    def reaching_time(self, s0) -> np.ndarray:  # pragma: no cover - interface
        raise NotImplementedError

    def _finite_time(self) -> bool:
        return self.switching is None or isinstance(self.switching, Sign)


class ConstantExponential(ReachingLaw):
    """Constant plus exponential reaching law, seed 003 eq. (30):

        ṡ = −K_s s − K_sw φ(s),      K_s, K_sw ≥ 0 diagonal (one value per DOF)

    with φ = sign in the paper (a boundary layer is the optional departure of note
    003 §4, "saturation function to replace sgn").

    Reaching time with φ = sign (exact, per channel): d|s|/dt = −K_s|s| − K_sw gives
    T = ln(1 + K_s|s0|/K_sw)/K_s, or |s0|/K_sw when K_s = 0; +∞ when K_sw = 0.
    """

    def __init__(self, k_s, k_sw, switching: Switching | None = None):
        self.k_s = _g(k_s, "reaching.k_s")
        self.k_sw = _g(k_sw, "reaching.k_sw")
        self.switching = Sign() if switching is None else switching

    def __call__(self, s: np.ndarray) -> np.ndarray:
        return -self.k_s * s - self.k_sw * self.switching(s)

    def reaching_time(self, s0) -> np.ndarray:
        a = np.abs(np.asarray(s0, dtype=float))
        ks, ksw = self.k_s, self.k_sw
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.where(ks > 0, np.log1p(ks * a / ksw) / np.where(ks > 0, ks, 1.0), a / ksw)
        t = np.where(ksw > 0, t, np.inf)
        if not self._finite_time():
            t = np.full(np.shape(t), np.inf)
        return np.where(a == 0, 0.0, t)


class PowerRate(ReachingLaw):
    """Power-rate reaching law (Gao & Hung 1993), with an optional linear term (docs/concepts/frames.md):

        ṡ = −k1 sig^α(s) − k2 s,      k1 > 0, k2 ≥ 0, 0 < α < 1

    Continuous (no switching function); finite-time because α < 1. Exact reaching
    time per channel (y = |s|^{1−α} obeys ẏ = −(1−α)(k1 + k2 y)):
    T = ln(1 + k2|s0|^{1−α}/k1)/((1−α) k2), or |s0|^{1−α}/((1−α) k1) when k2 = 0.
    """

    def __init__(self, k1, alpha, k2=0.0):
        self.k1 = _g(k1, "reaching.k1", positive=True)
        self.k2 = _g(k2, "reaching.k2")
        self.alpha = _g(alpha, "reaching.alpha")
        _interval(self.alpha, "reaching.alpha", 0.0, 1.0)

    def __call__(self, s: np.ndarray) -> np.ndarray:
        return -self.k1 * sig(s, self.alpha) - self.k2 * s

    def reaching_time(self, s0) -> np.ndarray:
        y = np.abs(np.asarray(s0, dtype=float)) ** (1.0 - self.alpha)
        c = 1.0 - self.alpha
        k1, k2 = self.k1, self.k2
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(k2 > 0, np.log1p(k2 * y / k1) / (c * np.where(k2 > 0, k2, 1.0)), y / (c * k1))


class BiPowerFixedTime(ReachingLaw):
    """Bi-power fixed-time reaching law of seed 004 eq. (73):

        ṡ = −k3 sig^λ1(s) − k4 sig^λ2(s),      k3, k4 > 0,  λ1 > 1,  0 < λ2 < 1

    (seed 004 writes s^λ for sig^λ(s)). The λ1 term dominates far from 0
    and the λ2 term near it, so the reaching time is bounded independently of s0
    (Polyakov 2012):

        T(s0) ≤ (1 − |s0|^{1−λ1})⁺ / (k3(λ1 − 1)) + min(|s0|, 1)^{1−λ2} / (k4(1 − λ2))
              ≤ 1/(k3(λ1 − 1)) + 1/(k4(1 − λ2))       (`fixed_time_bound`)

    (on |s| ≥ 1 the rate is at least k3|s|^λ1, on |s| ≤ 1 at least k4|s|^λ2). This
    is the per-channel bound of the reaching law alone; seed 004's Theorem 3 bound
    T₂ is for the whole closed loop (with the ADS and the adaptive term).
    """

    def __init__(self, k3, k4, lambda1, lambda2):
        self.k3 = _g(k3, "reaching.k3", positive=True)
        self.k4 = _g(k4, "reaching.k4", positive=True)
        self.lambda1 = _g(lambda1, "reaching.lambda1")
        self.lambda2 = _g(lambda2, "reaching.lambda2")
        if np.any(self.lambda1 <= 1.0):
            raise ValueError(f"reaching.lambda1: must be > 1, got {self.lambda1.tolist()}")
        _interval(self.lambda2, "reaching.lambda2", 0.0, 1.0)

    def __call__(self, s: np.ndarray) -> np.ndarray:
        return -self.k3 * sig(s, self.lambda1) - self.k4 * sig(s, self.lambda2)

    def fixed_time_bound(self) -> np.ndarray:
        """1/(k3(λ1 − 1)) + 1/(k4(1 − λ2)): a reaching-time bound valid for every s0."""
        return 1.0 / (self.k3 * (self.lambda1 - 1.0)) + 1.0 / (self.k4 * (1.0 - self.lambda2))

    def reaching_time(self, s0) -> np.ndarray:
        a = np.abs(np.asarray(s0, dtype=float))
        far = np.where(a > 1.0, (1.0 - np.maximum(a, 1.0) ** (1.0 - self.lambda1)) / (self.k3 * (self.lambda1 - 1.0)), 0.0)
        near = np.minimum(a, 1.0) ** (1.0 - self.lambda2) / (self.k4 * (1.0 - self.lambda2))
        return far + near


class AdaptivePowerVariableRate(ReachingLaw):
    """Adaptive power + variable-rate reaching law of seed 002 eq. (15), and its eq. (20) form:

        ṡ = −k1 |s|^α φ1(s) − k2 [μ + (1 − μ) e^{−δ s²}] φ2(s)

    k1 > 0, 0 < k2 < 1, 0 < α < 1, 0 < μ < 1, δ > 0 (Table 1: k1 = 8, k2 = 0.8,
    α = 0.45, μ = 0.5, δ = 0.9). Eq. (15) has φ1 = φ2 = sign; the simulated law
    (20) uses the weighted tanh φ1 = tanh(σ1 s), φ2 = tanh(σ2 s) (σ1 per DOF,
    σ2 = 4). The power term dominates far from 0; the variable-rate term tends to
    k2 as s → 0 and to μ k2 as |s| → ∞ ("adaptive": its rate changes with |s|).

    Reaching time with sign switching, the two-stage bound of seed 002 Appendix A:
    t1 = (|s0|^{1−α} − 1)/(k1(1 − α)) from |s0| > 1 down to 1 under
    the power term, then t2 for |s| ≤ 1 under the variable-rate term. The paper
    prints t2 = 1/(k2(μ + (1−μ)e^{−δs²})) without saying at which s; it is read at
    s = 1, where the rate is smallest on [0, 1], which makes it a bound [recon]:
    t2 = min(|s0|, 1)/(k2(μ + (1 − μ)e^{−δ})) (1.78 s for Table 1, against the exact
    1.43 s of the reconstruction).
    """

    def __init__(self, k1, k2, alpha, mu, delta, switching_power: Switching | None = None,
                 switching_rate: Switching | None = None):
        self.k1 = _g(k1, "reaching.k1", positive=True)
        self.k2 = _g(k2, "reaching.k2", positive=True)
        self.alpha = _g(alpha, "reaching.alpha")
        self.mu = _g(mu, "reaching.mu")
        self.delta = _g(delta, "reaching.delta", positive=True)
        _interval(self.alpha, "reaching.alpha", 0.0, 1.0)
        _interval(self.mu, "reaching.mu", 0.0, 1.0)
        self.switching_power = Sign() if switching_power is None else switching_power
        self.switching_rate = Sign() if switching_rate is None else switching_rate

    def rate(self, s: np.ndarray) -> np.ndarray:
        """The variable rate k2[μ + (1 − μ)e^{−δ s²}] (elementwise)."""
        s = np.asarray(s)
        return self.k2 * (self.mu + (1.0 - self.mu) * np.exp(-self.delta * s * s))

    def __call__(self, s: np.ndarray) -> np.ndarray:
        s = np.asarray(s)
        return -self.k1 * np.abs(s) ** self.alpha * self.switching_power(s) - self.rate(s) * self.switching_rate(s)

    def _finite_time(self) -> bool:
        return isinstance(self.switching_power, Sign) and isinstance(self.switching_rate, Sign)

    def reaching_time(self, s0) -> np.ndarray:
        a = np.abs(np.asarray(s0, dtype=float))
        t1 = np.where(a > 1.0, (np.maximum(a, 1.0) ** (1.0 - self.alpha) - 1.0) / (self.k1 * (1.0 - self.alpha)), 0.0)
        t2 = np.minimum(a, 1.0) / (self.k2 * (self.mu + (1.0 - self.mu) * np.exp(-self.delta)))
        t = t1 + t2
        if not self._finite_time():
            t = np.where(a == 0, 0.0, np.inf)
        return t
