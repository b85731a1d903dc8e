"""Ocean currents and external disturbances (docs/concepts/data-flow.md, the plant's environment).

An :class:`Environment` is sampled by the simulation loop once per control
period, at increasing times ``t``:

    v_c, tau_d = environment.sample(t, eta)

* ``v_c`` (..., 3) is the **inertial-frame** (NED) current velocity. The plant
  turns it into the body-frame current ν_c = [R(Θ)ᵀ v_c; 0₃] and uses the
  relative velocity ν_r = ν − ν_c (docs/concepts/frames.md; [002], [000]
  §8 item 6). This module never rotates the current.
* ``tau_d`` (..., 6) is the **body-frame** generalised disturbance force
  [X, Y, Z, K, M, N] (N, N m) added to τ in M ν̇ + … = τ + τ_d.

The current also gives its rate ``current.rate(t)`` (inertial v̇_c, m/s²): the plant's
relative-motion model needs ν̇_c = [−S(ω) Rᵀ v_c + Rᵀ v̇_c; 0] (`auvftc.vehicle.model`).
τ_d is held constant by the plant over the period; the current is evaluated at each RK4
stage as v_c + s·v̇_c (s the time since the sample), so a constant current is exact and a
sampled random current (rate 0) is held over the period while the rotational term of ν̇_c
follows the vehicle's motion. Output shapes are
``broadcast(batch_shape, eta.shape[:-1]) + (3,)`` and ``+ (6,)``, where
``batch_shape`` is given to :meth:`Environment.reset`.

Every component has ``reset(t0, rng, batch_shape)`` and ``sample(t, eta)``.
Stateful components (:class:`GaussMarkovCurrent`) advance exactly from their
last sample time to ``t``: calls must be non-decreasing in ``t`` (a repeated
``t`` returns the same value, an earlier ``t`` raises ``ValueError``). All
randomness comes from the ``numpy.random.Generator`` given to ``reset``;
nothing here touches numpy's global random state or seeds anything.

Constructor parameters are plain YAML-friendly values (float, str, lists);
the scenario schema is derived from the ``__init__`` signatures. Invalid
values raise ``ValueError`` with a one-line message that starts with the
parameter name.

Study settings (method notes in ``docs/methods/``):

* [002] Eqs. (21)–(22): Gauss–Markov current, μ = 3, ω white with
  mean −0.8 and variance 0.5, α_c = π/4, β_c = π/6 ->
  ``GaussMarkovCurrent(mu=3, w_mean=-0.8, w_variance=0.5, alpha=pi/4,
  beta=pi/6)``. The note's default discretisation is the per-step Euler
  reading [recon] (``noise="per_step"``); ``noise="continuous"`` is the exact
  discretisation of the continuous-time model.
* [000] Eq. (36): μ = 3, ω with mean −1.5 [S?] and variance 1,
  horizontal direction π/4 (from [001]) -> ``GaussMarkovCurrent(mu=3,
  w_mean=-1.5, w_variance=1, beta=pi/4)`` (α = 0 gives the note's [STD] form
  [V cos β, V sin β, 0]).
* [003] (R7) [recon]: body force d = [10, 10, 0, 0, 0, 0] N from
  t = 87 s for 0.2 s (experiment) or 3 s (Fig. 8) ->
  ``PulseDisturbance([10, 10, 0, 0, 0, 0], start=87, duration=0.2)``.
* [004] : τ_dη = [4 + 3 sin 0.3t, 5 sin 0.2t, 2 + 4 sin 0.1t,
  3 + 2 cos 0.1t, 4 cos 0.2t, 4 + cos 0.3t], body frame as printed (G22)
  [recon] -> :data:`TORPEDO_SURVEY_SINUSOIDS` (keyword arguments of
  :class:`SinusoidalDisturbance`).
* [004] Eq. (88) (numbered "(93≈)" there; reconstruction (R7)):
  the hydrothermal-plume inflow -> :class:`PlumeDisturbance` with its
  defaults.
"""

from __future__ import annotations

import functools
import math
from pathlib import Path
from typing import Annotated, Literal

import numpy as np

from auvftc.contracts import Current, Disturbance  # the contracts (re-exported here)
from auvftc.rotations import inertial_to_body_force
from auvftc.streams import NormalBlocks, generators
from auvftc.parameters import PerRun, is_per_run, number

__all__ = [
    "Current",
    "Disturbance",
    "ConstantCurrent",
    "GaussMarkovCurrent",
    "SinusoidalDisturbance",
    "PulseDisturbance",
    "PlumeDisturbance",
    "TabulatedDisturbance",
    "Environment",
    "current_direction",
    "TORPEDO_SURVEY_SINUSOIDS",
]

_NDOF = 6
#: Time tolerance (s) for switching edges (pulse edges, table rows): a control-grid
#: time k·dt that rounds to just below an edge still counts as on the edge.
_T_EPS = 1e-9

#: [004] disturbance set as ``SinusoidalDisturbance(**TORPEDO_SURVEY_SINUSOIDS)``:
#: cos(x) = sin(x + π/2).
TORPEDO_SURVEY_SINUSOIDS: dict[str, list[float]] = {
    "offset": [4.0, 0.0, 2.0, 3.0, 0.0, 4.0],
    "amplitude": [3.0, 5.0, 4.0, 2.0, 4.0, 1.0],
    "omega": [0.3, 0.2, 0.1, 0.1, 0.2, 0.3],
    "phase": [0.0, 0.0, 0.0, math.pi / 2, math.pi / 2, math.pi / 2],
}


# --------------------------------------------------------------------------
# protocols
# --------------------------------------------------------------------------


# --------------------------------------------------------------------------
# validation helpers
# --------------------------------------------------------------------------


def _float(name: str, value: object, *, gt: float | None = None, ge: float | None = None):
    """A finite number within bounds, or per-run numbers (`auvftc.parameters.number`)."""
    return number(name, value, gt=gt, ge=ge)


def _array(name: str, value: object) -> np.ndarray:
    return np.asarray(number(name, value), dtype=float)


def _dof_vector(name: str, value: object) -> np.ndarray:
    """A per-DOF list of exactly 6 numbers -> read-only array (6,), or (B, 6) per run."""
    a = _array(name, value)
    if a.shape != (_NDOF,) and not (is_per_run(value) and a.ndim == 2 and a.shape[-1] == _NDOF):
        raise ValueError(f"{name}: must be a list of 6 numbers (X, Y, Z, K, M, N), got shape {a.shape}")
    a.setflags(write=False)
    return a


def _dof_rows(name: str, value: object) -> np.ndarray:
    """A per-DOF list of 6 numbers, or k such lists -> array (k, 6)."""
    batched = is_per_run(value)  # per-run values: (B, 6) or (B, k, 6)
    a = _array(name, value)
    if a.ndim == 1 + batched:
        a = a[..., None, :]
    if a.ndim != 2 + batched or a.shape[-1] != _NDOF or a.shape[-2] < 1:
        raise ValueError(f"{name}: must be 6 numbers per DOF or a list of such rows (k, 6), got shape {a.shape}")
    return a


def _literal(name: str, value: object, allowed: tuple[str, ...]) -> str:
    if value not in allowed:
        raise ValueError(f"{name}: must be one of {', '.join(map(repr, allowed))}, got {value!r}")
    return str(value)


def _batch_shape(batch_shape: object) -> tuple[int, ...]:
    try:
        shape = tuple(int(n) for n in batch_shape)  # type: ignore[union-attr]
    except TypeError:
        raise ValueError(f"batch_shape: must be a tuple of ints, got {batch_shape!r}") from None
    if any(n < 0 for n in shape):
        raise ValueError(f"batch_shape: sizes must be ≥ 0, got {batch_shape!r}")
    return shape


def _time(t: object) -> float:
    return _float("t", t)


def _eta(eta: object) -> np.ndarray | None:
    if eta is None:
        return None
    e = np.asarray(eta, dtype=float)
    if e.ndim == 0 or e.shape[-1] != _NDOF:
        raise ValueError(f"eta: last axis must have length 6, got shape {e.shape}")
    return e


@functools.lru_cache(maxsize=256)
def _broadcast_shapes(a: tuple[int, ...], b: tuple[int, ...]) -> tuple[int, ...]:
    """np.broadcast_shapes(a, b), memoised (called with the same shapes at every control step)."""
    return np.broadcast_shapes(a, b)


def _out_shape(batch_shape: tuple[int, ...], eta: np.ndarray | None) -> tuple[int, ...]:
    if eta is None:
        return batch_shape
    try:
        return _broadcast_shapes(batch_shape, eta.shape[:-1])
    except ValueError:
        raise ValueError(
            f"eta: batch shape {eta.shape[:-1]} does not broadcast with batch_shape {batch_shape}"
        ) from None


def current_direction(alpha: float | np.ndarray, beta: float | np.ndarray) -> np.ndarray:
    """Unit vector [cos α cos β, sin β, sin α cos β] (..., 3) of [002] Eq. (21).

    Its norm is 1 for every α, β (cos²β (cos²α + sin²α) + sin²β), so
    v_c = V_c · current_direction(α, β) has magnitude |V_c|.
    """
    a = np.asarray(alpha, dtype=float)
    b = np.asarray(beta, dtype=float)
    ca, sa = np.cos(a), np.sin(a)
    cb, sb = np.cos(b), np.sin(b)
    shape = np.broadcast_shapes(a.shape, b.shape)
    parts = (ca * cb, sb, sa * cb)
    return np.stack([np.broadcast_to(c, shape) for c in parts], axis=-1)


def _broadcast_copy(a: np.ndarray, shape: tuple[int, ...]) -> np.ndarray:
    """np.broadcast_to(a, shape).copy(), without the broadcast when a already has that shape."""
    if a.shape == shape:
        return a.copy()
    return np.broadcast_to(a, shape).copy()


class _Stateless:
    """reset() only records the batch shape; the value depends on (t, eta) alone."""

    batch_shape: tuple[int, ...] = ()

    def reset(self, t0: float = 0.0, rng: np.random.Generator | None = None, batch_shape: tuple = ()) -> None:
        """Record ``batch_shape`` (``t0`` and ``rng`` are unused: no state, no randomness)."""
        _float("t0", t0)
        self.batch_shape = _batch_shape(batch_shape)


# --------------------------------------------------------------------------
# currents (inertial-frame velocity, (..., 3))
# --------------------------------------------------------------------------


class ConstantCurrent(_Stateless):
    """Constant inertial current v_c = V_c [cos α cos β, sin β, sin α cos β] ([002] Eq. (21)).

    This is Fossen's 3-D current with a fixed amplitude. Angle meaning in NED
    (x north, y east, z down):

    * ``beta`` (β_c, Fossen's "sideslip" angle of the current): the angle out of
      the x–z plane towards +y. With α = 0 it is the horizontal direction the
      current flows towards, measured from north (x) towards east (y):
      β = 0 -> [V, 0, 0], β = π/2 -> [0, V, 0]. [000] writes this
      horizontal case as [V cos β_c, V sin β_c, 0].
    * ``alpha`` (α_c, Fossen's "angle of attack" of the current): the rotation
      of the direction within the x–z plane towards +z (down):
      α = π/2, β = 0 -> [0, 0, V].

    The direction vector has unit norm for all α, β, so |v_c| = |speed|. A
    negative ``speed`` is a current flowing against the direction (the
    Gauss–Markov means of [000] and [002] are negative). [002] prose also says
    "30° with the lateral and 60° with the vertical direction"; the note (§16
    item 9) uses the parameters α_c = π/4, β_c = π/6 instead.

    Parameters
    ----------
    speed : float
        Amplitude V_c (m/s).
    alpha, beta : float, optional
        Direction angles α_c, β_c (rad). Default 0 (current towards north).
    """

    def __init__(self, speed: Annotated[float, PerRun()], alpha: Annotated[float, PerRun(0)] = 0.0, beta: Annotated[float, PerRun(0)] = 0.0) -> None:
        self.speed = _float("speed", speed)
        self.alpha = _float("alpha", alpha)
        self.beta = _float("beta", beta)
        v = self.speed * current_direction(self.alpha, self.beta)
        v.setflags(write=False)
        self.velocity = v

    def sample(self, t: float, eta: np.ndarray | None = None) -> np.ndarray:
        """v_c (..., 3), the same at every time and position."""
        _time(t)
        shape = _out_shape(self.batch_shape, _eta(eta))
        return _broadcast_copy(self.velocity, shape + (3,))

    def rate(self, t: float) -> float:
        """v̇_c = 0: the current is constant."""
        return 0.0

    def __repr__(self) -> str:
        return f"ConstantCurrent(speed={self.speed!r}, alpha={self.alpha!r}, beta={self.beta!r})"


class GaussMarkovCurrent:
    """First-order Gauss–Markov current amplitude ([002] Eq. (22), [000] Eq. (36)).

        V̇_c + μ V_c = ω,      v_c = V_c [cos α cos β, sin β, sin α cos β]   ([002] Eq. (21))

    The direction convention is that of :class:`ConstantCurrent`. Two readings
    of the noise ω (both notes leave the discretisation open: [002],
    [000]):

    * ``noise="continuous"`` (default): ω is continuous-time white noise with
      mean ``w_mean`` and intensity (two-sided power spectral density)
      ``w_variance``, E[(ω(t) − m)(ω(s) − m)] = q δ(t − s). The linear SDE is
      propagated **exactly** over any step h = t − t_prev:

          V_{k+1} = e^{−μh} V_k + (1 − e^{−μh}) m/μ + sqrt(q (1 − e^{−2μh}) / (2μ)) ξ_k,

      ξ_k ~ N(0, 1). The stationary mean m/μ and variance q/(2μ) and the
      autocorrelation e^{−μ|τ|} do not depend on the step or the call pattern.
    * ``noise="per_step"``: the literal Euler reading of the notes [recon],
      V_{k+1} = V_k + h (−μ V_k + w_k), w_k ~ N(m, q) drawn once per call.
      The stationary mean is still m/μ, but the variance h q / (2μ − μ² h)
      and the lag-one correlation 1 − μh **depend on the step h** (and the
      recursion is unstable for μh > 2). Kept to reproduce the papers'
      likely implementation.

    Optional clamping ``v_min ≤ V_c ≤ v_max`` (Fossen's saturation of the
    current amplitude, [000], [STD]) is applied after every update;
    with clamping the "continuous" statistics are no longer exact.

    Optional slowly varying direction [recon; not in the papers]: with
    ``direction_sigma > 0``, β_c follows its own stationary first-order
    Gauss–Markov process about ``beta`` with standard deviation
    ``direction_sigma`` (rad) and time constant ``direction_tau`` (s),
    propagated exactly like the amplitude; β_c(t0) = ``beta``. ``alpha`` stays
    fixed. With ``direction_sigma = 0`` (default) the direction is constant.

    Randomness comes only from the generator passed to :meth:`reset`; per
    update the amplitude draws ``batch_shape`` normals from it, and (if enabled)
    the direction draws ``batch_shape`` normals from a child spawned from it.
    Every element of the batch is an independent stream; with a list of
    generators (one per run) run i draws only from generator i, so it gets the
    same current alone or inside any batch (`auvftc.streams`).

    Parameters
    ----------
    mu : float
        μ > 0 (1/s), inverse time constant. [000], [002]: 3.
    w_mean : float
        Mean m of ω (m/s²). [002]: −0.8; [000]: −1.5 [S?].
    w_variance : float
        q ≥ 0: intensity of ω ("continuous", m²/s³) or variance of w_k
        ("per_step", m²/s⁴). [002]: 0.5; [000]: 1.
    v0 : float, optional
        V_c(t0) (m/s). Default: the stationary mean m/μ (clamped to the bounds).
    v_min, v_max : float, optional
        Clamping bounds (m/s); ``None`` = unbounded.
    alpha, beta : float, optional
        Direction angles α_c, β_c (rad); see :class:`ConstantCurrent`.
        [002]: π/4, π/6; [000]: 0, π/4.
    noise : {"continuous", "per_step"}, optional
        Discretisation of ω (see above). Default "continuous".
    direction_sigma : float, optional
        Stationary std of β_c (rad), ≥ 0. Default 0 (fixed direction).
    direction_tau : float, optional
        Time constant of β_c (s), > 0. Default 100 s [placeholder].
    """


    def __init__(
        self,
        mu: Annotated[float, PerRun(0)],
        w_mean: Annotated[float, PerRun(0)],
        w_variance: Annotated[float, PerRun(0)],
        v0: Annotated[float | None, PerRun(0)] = None,
        v_min: Annotated[float | None, PerRun(0)] = None,
        v_max: Annotated[float | None, PerRun(0)] = None,
        alpha: Annotated[float, PerRun(0)] = 0.0,
        beta: Annotated[float, PerRun(0)] = 0.0,
        noise: Literal["continuous", "per_step"] = "continuous",
        direction_sigma: Annotated[float, PerRun(0)] = 0.0,
        direction_tau: Annotated[float, PerRun(0)] = 100.0,
    ) -> None:
        self.mu = _float("mu", mu, gt=0.0)
        self.w_mean = _float("w_mean", w_mean)
        self.w_variance = _float("w_variance", w_variance, ge=0.0)
        self.v_min = None if v_min is None else _float("v_min", v_min)
        self.v_max = None if v_max is None else _float("v_max", v_max)
        if self.v_min is not None and self.v_max is not None and np.any(np.asarray(self.v_min) > self.v_max):
            raise ValueError(f"v_min: must be ≤ v_max ({self.v_max!r}), got {self.v_min!r}")
        if v0 is None:
            self.v0 = self._clamp_scalar(self.w_mean / self.mu)
        else:
            self.v0 = _float("v0", v0)
            if np.any(self._clamp_scalar(self.v0) != self.v0):
                raise ValueError(f"v0: must lie in [v_min, v_max] = [{self.v_min}, {self.v_max}], got {v0!r}")
        self.alpha = _float("alpha", alpha)
        self.beta = _float("beta", beta)
        self.noise = _literal("noise", noise, ("continuous", "per_step"))
        self.direction_sigma = _float("direction_sigma", direction_sigma, ge=0.0)
        self.direction_tau = _float("direction_tau", direction_tau, gt=0.0)
        self.batch_shape: tuple[int, ...] = ()
        self._t: float | None = None
        self._rng: np.random.Generator | None = None

    def _clamp_scalar(self, v):
        """v within [v_min, v_max]: a float, or per-run values."""
        if np.ndim(v) or np.ndim(self.v_min) or np.ndim(self.v_max):
            lo = -np.inf if self.v_min is None else self.v_min
            hi = np.inf if self.v_max is None else self.v_max
            return np.minimum(np.maximum(v, lo), hi)
        if self.v_min is not None:
            v = max(v, self.v_min)
        if self.v_max is not None:
            v = min(v, self.v_max)
        return v

    @property
    def stationary_mean(self) -> float:
        """m/μ (m/s): the stationary mean of V_c for both noise readings (no clamping)."""
        return self.w_mean / self.mu

    @property
    def stationary_variance(self) -> float:
        """q/(2μ) (m²/s²): the stationary variance of V_c for ``noise="continuous"`` (no clamping).

        For ``noise="per_step"`` with step h it is h q / (2μ − μ² h) instead.
        """
        return self.w_variance / (2.0 * self.mu)

    @property
    def t(self) -> float | None:
        """Time of the current state (s), ``None`` before :meth:`reset`."""
        return self._t

    @property
    def magnitude(self) -> np.ndarray:
        """Current amplitude V_c, shape ``batch_shape`` (copy)."""
        self._require_reset()
        return self._v.copy()

    @property
    def direction(self) -> np.ndarray:
        """Current direction angle β_c (rad), shape ``batch_shape`` (copy)."""
        self._require_reset()
        return self._beta.copy()

    def reset(self, t0: float, rng: np.random.Generator, batch_shape: tuple = ()) -> None:
        """Restart at ``t0`` with V_c = ``v0`` and β_c = ``beta`` for every run of ``batch_shape``.

        ``rng`` is kept and used for every later draw (it is not copied or reseeded).
        """
        t0 = _float("t0", t0)
        self.batch_shape = _batch_shape(batch_shape)
        rng = generators(rng, self.batch_shape)
        self._rng = rng
        # amplitude noise from the generator itself, direction noise from a spawned child
        # (Generator.spawn does not advance the parent); per-run lists do the same per run
        self._xi = NormalBlocks(rng, self.batch_shape)
        self._xi_b = None
        if np.any(self.direction_sigma > 0.0):
            child = rng.spawn(1)[0] if isinstance(rng, np.random.Generator) else [g.spawn(1)[0] for g in rng]
            self._xi_b = NormalBlocks(child, self.batch_shape)
        self._t = t0
        self._v = np.full(self.batch_shape, self.v0)
        self._beta = np.full(self.batch_shape, self.beta)
        # With a fixed direction, current_direction(alpha, beta_c) is the same at every update:
        # cached with the (alpha, beta_c array) it was computed from.
        self._dir = (self.alpha, self._beta, current_direction(self.alpha, self._beta))
        self._step_consts: tuple | None = None  # (h, noise, mu, m, q, constants) of the last step
        self._vc = self._velocity()

    def _require_reset(self) -> None:
        if self._t is None:
            raise RuntimeError("GaussMarkovCurrent: call reset(t0, rng, batch_shape) before sampling")

    def _velocity(self) -> np.ndarray:
        alpha, beta, d = self._dir
        if beta is not self._beta or alpha is not self.alpha:
            d = current_direction(self.alpha, self._beta)
            self._dir = (self.alpha, self._beta, d)
        return self._v[..., None] * d

    def _advance(self, h: float) -> None:
        rng = self._rng
        assert rng is not None
        mu, m, q = self.mu, self.w_mean, self.w_variance
        xi = self._xi.next()
        noise = self.noise
        # parameters are floats, or (B,) arrays when a batch merges runs (see batch_rank)
        key = (h, noise, id(mu), id(m), id(q))
        consts = self._step_consts
        if consts is None or consts[0] != key:
            if noise == "continuous":
                one_minus_a = -np.expm1(-mu * h)  # 1 − e^{−μh}, accurate for small μh
                a = 1.0 - one_minus_a
                std = np.sqrt(q * -np.expm1(-2.0 * mu * h) / (2.0 * mu))
                consts = (key, (a, one_minus_a * (m / mu), std))
            else:
                consts = (key, (np.sqrt(q),))
            self._step_consts = consts
        if noise == "continuous":
            a, mean_term, std = consts[1]
            v = a * self._v + mean_term + std * xi
        else:
            w = m + consts[1][0] * xi
            v = self._v + h * (-mu * self._v + w)
        if self.v_min is not None or self.v_max is not None:
            v = np.clip(v, self.v_min, self.v_max)
        self._v = np.asarray(v, dtype=float)
        if self._xi_b is not None:
            xi_b = self._xi_b.next()
            b = np.exp(-h / self.direction_tau)
            std_b = self.direction_sigma * np.sqrt(-np.expm1(-2.0 * h / self.direction_tau))
            self._beta = self.beta + b * (self._beta - self.beta) + std_b * xi_b

    def sample(self, t: float, eta: np.ndarray | None = None) -> np.ndarray:
        """Advance from the last sample time to ``t`` and return v_c(t) (..., 3), inertial frame."""
        self._require_reset()
        t = _time(t)
        assert self._t is not None
        if t < self._t:
            raise ValueError(f"t: must be non-decreasing, got t={t!r} after t={self._t!r}")
        if t > self._t:
            self._advance(t - self._t)
            self._t = t
            self._vc = self._velocity()
        shape = _out_shape(self.batch_shape, _eta(eta))
        return _broadcast_copy(self._vc, shape + (3,))

    def rate(self, t: float) -> float:
        """v̇_c = 0 over the coming period: the sampled current is held (zero-order hold).

        The Gauss–Markov amplitude is driven by white noise, so its derivative does not
        exist as a function; holding the sample over the control period (the plant still
        sees the rotational part −S(ω)Rᵀv_c of ν̇_c) is the consistent discrete reading.
        """
        return 0.0

    def __repr__(self) -> str:
        return (
            f"GaussMarkovCurrent(mu={self.mu!r}, w_mean={self.w_mean!r}, w_variance={self.w_variance!r}, "
            f"v0={self.v0!r}, v_min={self.v_min!r}, v_max={self.v_max!r}, alpha={self.alpha!r}, "
            f"beta={self.beta!r}, noise={self.noise!r}, direction_sigma={self.direction_sigma!r}, "
            f"direction_tau={self.direction_tau!r})"
        )


# --------------------------------------------------------------------------
# disturbances (body-frame generalised force, (..., 6))
# --------------------------------------------------------------------------


class SinusoidalDisturbance(_Stateless):
    """Per-DOF offset plus a sum of k sinusoids ([004]).

        τ_i(t) = offset_i + Σ_{j=1..k} amplitude_{ji} sin(omega_{ji} t + phase_{ji}),  i = 1..6

    ``amplitude``, ``omega`` and ``phase`` are 6 numbers (k = 1) or k rows of
    6 numbers; a cosine is a sine with phase π/2. [004]'s set ("τ_dη",
    4 + 3 sin 0.3t, …) is ``SinusoidalDisturbance(**TORPEDO_SURVEY_SINUSOIDS)``.

    Frame: [004] adds it beside the body control force in its Eq. (2), so the
    note takes it in the body frame (G22) [recon], the default. With
    ``frame="inertial"`` the values are an η-frame force τ_η and are mapped to
    the body as τ = J(η)ᵀ τ_η (:func:`auvftc.rotations.inertial_to_body_force`),
    which needs ``eta`` in :meth:`sample`.

    Parameters
    ----------
    amplitude : list of 6 floats, or k lists of 6
        Amplitudes (N for X, Y, Z; N m for K, M, N).
    omega : list of 6 floats, or k lists of 6
        Angular frequencies (rad/s), ≥ 0; same shape as ``amplitude`` (a single
        row is repeated for every sinusoid).
    phase : list of 6 floats, or k lists of 6, optional
        Phases (rad); default 0.
    offset : list of 6 floats, optional
        Constant part (N, N m); default 0.
    frame : {"body", "inertial"}, optional
        Frame of the values (see above). Default "body".
    """

    def __init__(
        self,
        amplitude: Annotated[list[float] | list[list[float]], PerRun()],
        omega: Annotated[list[float] | list[list[float]], PerRun()],
        phase: Annotated[list[float] | list[list[float]] | None, PerRun()] = None,
        offset: Annotated[list[float] | None, PerRun()] = None,
        frame: Literal["body", "inertial"] = "body",
    ) -> None:
        amp = _dof_rows("amplitude", amplitude)
        k = amp.shape[0]

        def rows(name: str, value: object) -> np.ndarray:
            a = _dof_rows(name, value)
            if a.shape[0] not in (1, k):
                raise ValueError(f"{name}: must have 1 or {k} rows like amplitude, got {a.shape[0]}")
            a = np.array(np.broadcast_to(a, amp.shape))
            a.setflags(write=False)
            return a

        amp.setflags(write=False)
        self.amplitude = amp
        self.omega = rows("omega", omega)
        if np.any(self.omega < 0):
            raise ValueError(f"omega: must be ≥ 0, got {self.omega.tolist()}")
        self.phase = rows("phase", [0.0] * _NDOF if phase is None else phase)
        self.offset = _dof_vector("offset", [0.0] * _NDOF if offset is None else offset)
        self.frame = _literal("frame", frame, ("body", "inertial"))

    def value(self, t: float) -> np.ndarray:
        """τ(t) (6,) in the frame of the parameters (before any rotation)."""
        t = _time(t)
        # sum over the k sinusoids (axis −2: the parameters may carry a leading batch axis)
        return self.offset + np.sum(self.amplitude * np.sin(self.omega * t + self.phase), axis=-2)

    def sample(self, t: float, eta: np.ndarray | None = None) -> np.ndarray:
        """Body-frame τ_d(t) (..., 6)."""
        tau = self.value(t)
        eta = _eta(eta)
        shape = _out_shape(self.batch_shape, eta)
        if self.frame == "inertial":
            if eta is None:
                raise ValueError("eta: required by SinusoidalDisturbance with frame='inertial'")
            tau = inertial_to_body_force(eta, tau)
        return _broadcast_copy(tau, shape + (_NDOF,))


class PulseDisturbance(_Stateless):
    """Rectangular body-frame force pulse ([003], reconstruction (R7)).

        τ_d(t) = force  for start ≤ t < start + duration,   0 otherwise

    [003]: ``force=[10, 10, 0, 0, 0, 0]`` N (magnitude and direction [recon]),
    ``start=87`` s, ``duration=0.2`` s (experiment) or 3 s (Fig. 8 simulation).
    The edges are compared with a tolerance of 1e-9 s, so a control-grid time
    k·dt that rounds to just below an edge counts as on it.

    Parameters
    ----------
    force : list of 6 floats
        Body-frame generalised force during the pulse (N, N m).
    start : float
        Onset time (s).
    duration : float
        Length of the pulse (s), > 0.

    Attributes
    ----------
    onset, end : float
        ``start`` and ``start + duration`` (s).
    """


    def __init__(self, force: Annotated[list[float], PerRun(0)], start: Annotated[float, PerRun(0)], duration: Annotated[float, PerRun(0)]) -> None:
        self.force = _dof_vector("force", force)
        self.start = _float("start", start)
        self.duration = _float("duration", duration, gt=0.0)
        self.onset = self.start
        self.end = self.start + self.duration

    def active(self, t: float) -> bool | np.ndarray:
        """Whether the pulse is on at ``t`` (one flag per run for the per-run times of a merged batch)."""
        t = _time(t)
        if type(self.start) is float and type(self.end) is float:
            return self.start - _T_EPS <= t < self.end - _T_EPS
        return (self.start - _T_EPS <= t) & (t < self.end - _T_EPS)

    def sample(self, t: float, eta: np.ndarray | None = None) -> np.ndarray:
        """τ_d(t) (..., 6)."""
        shape = _out_shape(self.batch_shape, _eta(eta))
        on = self.active(t)
        if isinstance(on, bool):
            tau = self.force if on else np.zeros(_NDOF)
        else:
            tau = np.where(on[..., None], self.force, 0.0)
        return _broadcast_copy(tau, shape + (_NDOF,))


class PlumeDisturbance(_Stateless):
    """Hydrothermal-plume inflow force near a vent ([004] Eq. (88), reconstruction (R7)).

    [004] prints τ_df = F_df J(η) (D − L₁)/D for L₁ ≤ D, with
    L₁ = sqrt((x_c − x)² + (y_c − y)² + (z_c − z)²), "modeled on the
    earth-fixed frame" [seed]; the literal product is dimensionally
    inconsistent, so the note reconstructs it [recon] as a horizontal inflow
    towards the vent axis, in the earth frame,

        f_n = F_df (D − L₁)/D · n_h,   n_h = [x_c − x, y_c − y, 0] / ‖[x_c − x, y_c − y]‖,

    mapped to the body as τ_df = J(η)ᵀ [f_n; 0₃] = [R(Θ)ᵀ f_n; 0₃]. It acts
    only when L₁ ≤ D **and** the vehicle is above the vent ("only … when
    sailing above the vent" [seed]), i.e. z ≥ z_c in the paper's numbers,
    whose z axis points **up**. The magnitude falls linearly
    from F_df at the vent to 0 at L₁ = D, so the force is continuous at the
    boundary; on the vent axis (n_h undefined) it is zero.

    D is called the "diameter" of the region in [004] (D ≤ 30 m), but the
    printed condition L₁ ≤ D is used as is (D acts as a radius of the sphere).

    Parameters (defaults: the note's (R7) values)
    ----------
    force : float
        F_df (N), ≥ 0. Default 20 N [recon: 0.87 N cross-flow drag × ~20].
    diameter : float
        D (m), > 0. Default 30 m (the seed's upper bound).
    x_c, y_c : float
        Vent position (m). Default 210.54724 m, 19.00057 m [seed, given in mm].
    z_c : float
        Vent height (m) in the scenario's z numbers. Default 57.3737 m
        [recon: 3 m below the start of the encircle].
    z_axis : {"up", "down"}, optional
        Direction of positive η₃ in the scenario's numbers: "up" (default,
        [004]'s numbers) makes "above the vent" z ≥ z_c; "down" (NED depth)
        makes it z ≤ z_c.
    above_only : bool, optional
        Apply the "above the vent" condition (default True); False uses L₁ ≤ D alone.
    """


    def __init__(
        self,
        force: Annotated[float, PerRun(0)] = 20.0,
        diameter: Annotated[float, PerRun(0)] = 30.0,
        x_c: Annotated[float, PerRun(0)] = 210.54724,
        y_c: Annotated[float, PerRun(0)] = 19.00057,
        z_c: Annotated[float, PerRun(0)] = 57.3737,
        z_axis: Literal["up", "down"] = "up",
        above_only: bool = True,
    ) -> None:
        self.force = _float("force", force, ge=0.0)
        self.diameter = _float("diameter", diameter, gt=0.0)
        self.x_c = _float("x_c", x_c)
        self.y_c = _float("y_c", y_c)
        self.z_c = _float("z_c", z_c)
        self.z_axis = _literal("z_axis", z_axis, ("up", "down"))
        if not isinstance(above_only, (bool, np.bool_)):
            raise ValueError(f"above_only: must be true or false, got {above_only!r}")
        self.above_only = bool(above_only)
        self.vent = np.stack(np.broadcast_arrays(np.asarray(self.x_c), self.y_c, self.z_c), axis=-1)  # (3,) or per run (B, 3)
        self.vent.setflags(write=False)

    def inertial_force(self, eta: np.ndarray) -> np.ndarray:
        """Earth-frame inflow force f_n (..., 3) at pose(s) ``eta`` (..., 6)."""
        eta = _eta(eta)
        if eta is None:
            raise ValueError("eta: PlumeDisturbance depends on the position, eta is required")
        f = np.zeros(eta.shape[:-1] + (3,))
        self._fill_force(eta, f)
        return f

    def _fill_force(self, eta: np.ndarray, f: np.ndarray) -> None:
        """Write f_n into f[..., 0] and f[..., 1] (f[..., 2] is left as is: zero)."""
        d = self.vent - eta[..., :3]  # vector from the vehicle to the vent
        L1 = np.sqrt(np.add.reduce(d * d, axis=-1))  # = np.linalg.norm(d, axis=-1), same operations
        rho = np.hypot(d[..., 0], d[..., 1])
        dz = eta[..., 2] - self.z_c
        above = (dz >= 0.0) if self.z_axis == "up" else (dz <= 0.0)
        on = (L1 <= self.diameter) & (rho > 0.0)
        if self.above_only:
            on &= above
        gain = np.where(on, self.force * (self.diameter - L1) / self.diameter / np.where(rho > 0.0, rho, 1.0), 0.0)
        f[..., 0] = gain * d[..., 0]
        f[..., 1] = gain * d[..., 1]

    def sample(self, t: float, eta: np.ndarray | None = None) -> np.ndarray:
        """Body-frame τ_df (..., 6) = [R(Θ)ᵀ f_n; 0]."""
        _time(t)
        eta = _eta(eta)
        if eta is None:
            raise ValueError("eta: PlumeDisturbance depends on the position, eta is required")
        shape = _out_shape(self.batch_shape, eta)
        f_eta = np.zeros(eta.shape[:-1] + (_NDOF,))
        self._fill_force(eta, f_eta)
        tau = inertial_to_body_force(eta, f_eta)
        if tau.shape == shape + (_NDOF,):
            return tau  # a new array already
        return np.broadcast_to(tau, shape + (_NDOF,)).copy()


class TabulatedDisturbance(_Stateless):
    """Body-frame disturbance force read from a CSV table (t, X, Y, Z, K, M, N).

    The file has a column ``t`` (s, strictly increasing) and six force columns
    (default ``X, Y, Z, K, M, N``, in N and N m; other columns are ignored). It
    is read once, with pandas, at construction. Between rows:

    * ``interpolation="linear"``: linear interpolation between the two rows;
    * ``interpolation="previous"``: the last row at or before t (zero-order hold).

    Outside the table's time span [t_first, t_last] (edges included, with a
    1e-9 s tolerance): ``outside="zero"`` (default) gives no disturbance — a
    recorded or designed episode, with nothing known outside it —, and
    ``outside="hold"`` holds the first row before and the last row after.

    Parameters
    ----------
    path : str
        CSV file.
    columns : list of 6 str, optional
        Names of the X, Y, Z, K, M, N columns. Default ``["X", "Y", "Z", "K", "M", "N"]``.
    interpolation : {"linear", "previous"}, optional
        Default "linear".
    outside : {"zero", "hold"}, optional
        Value outside the time span. Default "zero".

    Attributes
    ----------
    onset, end : float
        First and last time of the table (s).
    """

    def __init__(
        self,
        path: str,
        columns: list[str] | None = None,
        interpolation: Literal["linear", "previous"] = "linear",
        outside: Literal["zero", "hold"] = "zero",
    ) -> None:
        import pandas as pd

        self.path = str(path)
        cols = ["X", "Y", "Z", "K", "M", "N"] if columns is None else list(columns)
        if len(cols) != _NDOF or not all(isinstance(c, str) for c in cols):
            raise ValueError(f"columns: must be 6 column names (X, Y, Z, K, M, N), got {columns!r}")
        if len(set(cols)) != _NDOF:
            raise ValueError(f"columns: names must be distinct, got {cols!r}")
        self.columns = cols
        self.interpolation = _literal("interpolation", interpolation, ("linear", "previous"))
        self.outside = _literal("outside", outside, ("zero", "hold"))
        if not Path(self.path).is_file():
            raise ValueError(f"path: no such file {self.path!r}")
        try:
            df = pd.read_csv(self.path, skipinitialspace=True)
        except Exception as exc:  # pandas raises several parser error types
            detail = f"{type(exc).__name__}: {exc}".replace("\n", " ")
            raise ValueError(f"path: cannot read CSV {self.path!r} ({detail})") from None
        df.columns = [str(c).strip() for c in df.columns]
        if "t" not in df.columns:
            raise ValueError(f"path: {self.path!r} has no 't' column (columns: {list(df.columns)})")
        missing = [c for c in cols if c not in df.columns]
        if missing:
            raise ValueError(f"columns: {missing} not in {self.path!r} (columns: {list(df.columns)})")
        if len(df) == 0:
            raise ValueError(f"path: {self.path!r} has no data rows")
        try:
            times = df["t"].to_numpy(dtype=float)
            values = df[cols].to_numpy(dtype=float)
        except (TypeError, ValueError):
            raise ValueError(f"path: {self.path!r} has non-numeric values in 't' or {cols}") from None
        if not (np.all(np.isfinite(times)) and np.all(np.isfinite(values))):
            raise ValueError(f"path: {self.path!r} has missing or non-finite values in 't' or {cols}")
        if np.any(np.diff(times) <= 0):
            raise ValueError(f"path: the 't' column of {self.path!r} must be strictly increasing")
        times.setflags(write=False)
        values.setflags(write=False)
        self.times = times
        self.values = values
        self.onset = float(times[0])
        self.end = float(times[-1])

    def value(self, t: float) -> np.ndarray:
        """τ_d(t) (6,)."""
        t = _time(t)
        ts, vs = self.times, self.values
        if t < ts[0] - _T_EPS or t > ts[-1] + _T_EPS:
            if self.outside == "zero":
                return np.zeros(_NDOF)
            return (vs[0] if t < ts[0] else vs[-1]).copy()
        if self.interpolation == "previous":
            i = int(np.searchsorted(ts, t + _T_EPS, side="right")) - 1
            return vs[max(i, 0)].copy()
        t = min(max(t, ts[0]), ts[-1])
        i = int(np.clip(np.searchsorted(ts, t, side="right") - 1, 0, max(len(ts) - 2, 0)))
        if len(ts) == 1:
            return vs[0].copy()
        w = (t - ts[i]) / (ts[i + 1] - ts[i])
        return (1.0 - w) * vs[i] + w * vs[i + 1]

    def sample(self, t: float, eta: np.ndarray | None = None) -> np.ndarray:
        """τ_d(t) (..., 6)."""
        shape = _out_shape(self.batch_shape, _eta(eta))
        return _broadcast_copy(self.value(t), shape + (_NDOF,))


# --------------------------------------------------------------------------
# composition
# --------------------------------------------------------------------------


class Environment:
    """Current plus a sum of disturbances, sampled once per control period (docs/concepts/data-flow.md).

        v_c = current.sample(t, eta)                  (inertial, (..., 3); 0 without a current)
        τ_d = Σ_j disturbances[j].sample(t, eta)      (body, (..., 6); 0 without disturbances)

    Output shapes are ``broadcast(batch_shape, eta.shape[:-1]) + (3,)`` and
    ``+ (6,)``. Calls must be non-decreasing in ``t``; a repeated ``t``
    returns the same values (stateful components do not advance).

    Parameters
    ----------
    current : Current, optional
        E.g. :class:`ConstantCurrent` or :class:`GaussMarkovCurrent`.
    disturbances : sequence of Disturbance, optional
        Summed body-frame forces.
    """

    def __init__(self, current: Current | None = None, disturbances=()) -> None:
        self.current = current
        self.disturbances = tuple(disturbances)
        for i, d in enumerate(self.disturbances):
            if not (hasattr(d, "sample") and hasattr(d, "reset")):
                raise ValueError(f"disturbances: item {i} ({type(d).__name__}) has no sample/reset")
        if current is not None and not (hasattr(current, "sample") and hasattr(current, "reset")):
            raise ValueError(f"current: {type(current).__name__} has no sample/reset")
        self.batch_shape: tuple[int, ...] = ()
        self._t: float | None = None

    def components(self) -> tuple:
        """The current (if any) followed by the disturbances."""
        return ((self.current,) if self.current is not None else ()) + self.disturbances

    def reset(self, t0: float = 0.0, rng: np.random.Generator | None = None, batch_shape: tuple = ()) -> None:
        """Reset every component at ``t0`` with the shared generator and batch shape.

        Components are reset in order (current first); stateful ones keep ``rng``
        and draw from it in that order at every new sample time.
        """
        t0 = _float("t0", t0)
        self.batch_shape = _batch_shape(batch_shape)
        for c in self.components():
            c.reset(t0, rng, self.batch_shape)
        self._t = t0

    def current_rate(self, t: float) -> np.ndarray | float:
        """v̇_c (m/s², inertial) of the current over the period starting at ``t`` (0 without one)."""
        return 0.0 if self.current is None else self.current.rate(t)

    def sample(self, t: float, eta: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(v_c (..., 3) inertial, τ_d (..., 6) body) at time ``t`` and pose(s) ``eta``."""
        t = _time(t)
        if self._t is not None and t < self._t:
            raise ValueError(f"t: must be non-decreasing, got t={t!r} after t={self._t!r}")
        self._t = t
        eta = _eta(eta)
        shape = _out_shape(self.batch_shape, eta)
        if self.current is None:
            vc = np.zeros(shape + (3,))
        else:
            v = self.current.sample(t, eta)
            if isinstance(v, np.ndarray):
                vc = _broadcast_copy(v, shape + (3,))
            else:
                vc = np.broadcast_to(v, shape + (3,)).copy()
        tau = np.zeros(shape + (_NDOF,))
        for d in self.disturbances:
            tau = tau + d.sample(t, eta)
        return vc, tau

    def __repr__(self) -> str:
        return f"Environment(current={self.current!r}, disturbances={list(self.disturbances)!r})"
