"""Time profiles of thruster and sensor faults, and the fault objects built on them.

Time profiles
-------------
Pure, vectorised functions of time ``t`` (a scalar or any array; the result has
the shape of ``t``). A fault is *active* on the half-open window
``onset <= t < end`` (``end=None``: until the end of the run).

* :func:`abrupt` — step: 1 on the window, 0 elsewhere.
* :func:`incipient` — ``1 - exp(-(t - t0)/T)`` for ``t >= t0`` ([000] Eq. (41),
  T = 4 s; [001] Eq. (43) with lambda_f = 1/T).
* :func:`ramp` — ``(t - t0)/duration`` clipped to [0, 1].
* :func:`slow` — [002] Eq. (24), ramp with ripple::

      p(t) = 0                                      t < t0
           = a (t - t0)/(t1 - t0) + b sin(w1 (t - t0))   t0 <= t < t1
           = a + b sin(w2 (t - t1))                 t >= t1

  with the note's values t0 = 50, t1 = 70, w1 = pi/5, w2 = pi/10, b = 0.01 and
  its reconstruction a = 0.1 (the printed a = A%/(t1 - t0) would divide the ramp
  twice; note 002 §16 item 11).

Thruster faults
---------------
``apply(t, u)`` acts on thruster commands ``u`` of shape ``(..., m)`` and returns
a new array (the input is never modified). ``thrusters`` are 0-based indices;
magnitudes may carry batch dimensions ``(..., len(thrusters))`` (or be scalars,
or have a trailing axis of 1), so one fault object can describe a whole Monte
Carlo batch; the output has shape ``broadcast(u.shape[:-1], batch) + (m,)``.
``t`` is a scalar (the simulation clock) or an array broadcastable against the
batch dimensions of ``u``.

* :class:`LossOfEffectiveness` — ``u_i <- (1 - k_i(t)) u_i`` with
  ``k_i(t) = magnitude_i * profile(t)``; k = 0 healthy, k = 1 dead ([000] §2.3
  K = diag(k_ii), [001] Eq. (2), [002] Eq. (9) L = diag(l_ii)).
* :class:`StuckThruster` — output frozen at a value, or at the command it had
  at onset.
* :class:`ThrusterBias` — additive offset.
* :class:`GeneralizedActuatorFault` — [004] Eqs. (4)–(5):
  ``tau_c = tau_n + b(t - t0) ((e - 1) tau_n + tau_bar)``,
  ``b = 1 - exp(-a (t - t0))``, applied **before** saturation (Eq. (3)).

Actuator order: :class:`auvftc.actuators.Actuators` computes
``u_applied = faults(t, sat(u_cmd))``. Every fault class has a class attribute
``before_saturation``: ``False`` for all thruster faults except
:class:`GeneralizedActuatorFault` (``True``), whose model in [004] is
``sat(Phi(t, tau_n))``. ``Actuators`` must apply the faults with
``before_saturation = True`` to ``u_cmd`` first, then saturate, then apply the
others.

Sensor faults
-------------
Each has a ``channel`` (one of :data:`CHANNELS`: x, y, z, phi, theta, psi of
eta and u, v, w, p, q, r of nu) and ``apply(t, y)``, where ``y`` is the value of
that channel (a scalar or any array of batch shape), returning the faulted
measurement (a new array).

* :class:`SensorGain` — loss of accuracy ``y_m = k y`` ([002] Eq. (5) with
  f = 0; Eq. (23), "A% fault" means k = A/100).
* :class:`SensorBias` — ``y_m = y + bias * profile(t)`` (abrupt or the slow
  profile of Eq. (24)). Sign convention: the bias is *added*, so [002]'s "IMU's
  measured value is 0.1 less than the actual yaw rate" is ``bias = -0.1``.
* :class:`SensorFreeze` — invalidation: stuck at a value ([002]: DVL surge
  stuck at 0.2) or at the last value before onset.
* :class:`SensorDropout` — the measurement is missing: the output is NaN. The
  sensor suite (``sensors.py``) holds the last good value for its consumers;
  a fault never does.

Every fault has ``onset``, ``end`` and ``fault_active(t) -> bool array`` (shape
of ``t``) for logging activation flags. Constructors take only YAML-friendly
typed parameters, validated at construction: a bad value raises ``ValueError``
whose one-line message starts with the parameter name.

Stateful faults (:class:`StuckThruster` and :class:`SensorFreeze` without a
``value``) remember what they saw; call ``reset()`` before reusing the object
for a new run (every fault has a ``reset()``, a no-op for the stateless ones).
"""

from __future__ import annotations

import math
from typing import Annotated, Literal

import numpy as np

from auvftc.parameters import PerRun, number

__all__ = [
    "CHANNELS",
    "abrupt",
    "incipient",
    "ramp",
    "slow",
    "LossOfEffectiveness",
    "StuckThruster",
    "ThrusterBias",
    "GeneralizedActuatorFault",
    "SensorGain",
    "SensorBias",
    "SensorFreeze",
    "SensorDropout",
]

#: Measured channels a sensor fault may name: eta = [x, y, z, phi, theta, psi], nu = [u, v, w, p, q, r].
CHANNELS = ("x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r")

# [002] §11, Eq. (24) defaults (note 002): t1 - t0 = 70 - 50 s, w1 = pi/5, w2 = pi/10, b = 0.01, a = 0.1 [recon].
_SLOW_RISE = 20.0
_SLOW_A = 0.1
_SLOW_B = 0.01
_SLOW_W1 = math.pi / 5.0
_SLOW_W2 = math.pi / 10.0


# --------------------------------------------------------------------------
# time profiles
# --------------------------------------------------------------------------


_SCALAR_TIME = (float, int, np.float64)


def _scalar_active(t: float, onset: float, end: float | None) -> bool:
    """onset <= t < end for a python float t (the same comparisons as :func:`_window`)."""
    return t >= onset and (end is None or t < end)


def _plain(onset, end) -> bool:
    """True when the window bounds are python floats (not per-run arrays of a merged batch)."""
    return type(onset) is float and (end is None or type(end) is float)


def _window(t, onset: float, end: float | None) -> np.ndarray:
    """Boolean mask of onset <= t < end (end None: no end); shape of broadcast(t, onset, end)."""
    if type(t) in _SCALAR_TIME and _plain(onset, end):
        return np.bool_(_scalar_active(float(t), onset, end))
    t = np.asarray(t, dtype=float)
    on = t >= onset
    return on if end is None else on & (t < end)


def abrupt(t, onset: float, end: float | None = None) -> np.ndarray:
    """Step profile: 1.0 for ``onset <= t < end``, 0.0 otherwise (shape of ``t``)."""
    return _window(t, onset, end).astype(float)


def incipient(t, onset: float, time_constant: float, end: float | None = None) -> np.ndarray:
    """Incipient profile ``1 - exp(-(t - onset)/T)`` on the window, 0 elsewhere.

    [000] Eq. (41): k11(t) = 0.5 (1 - e^{-(t-20)/4}); [001] Eq. (43) with
    lambda_f = 1/T. ``time_constant`` T > 0 (s).
    """
    number("time_constant", time_constant, gt=0.0)
    t = np.asarray(t, dtype=float)
    x = np.maximum(t - onset, 0.0) / time_constant
    return np.where(_window(t, onset, end), -np.expm1(-x), 0.0)


def ramp(t, onset: float, duration: float, end: float | None = None) -> np.ndarray:
    """Linear ramp from 0 at ``onset`` to 1 at ``onset + duration``, then 1; 0 outside the window.

    ``duration`` > 0 (s); for a step use :func:`abrupt`.
    """
    number("duration", duration, gt=0.0)
    t = np.asarray(t, dtype=float)
    x = np.clip((t - onset) / duration, 0.0, 1.0)
    return np.where(_window(t, onset, end), x, 0.0)


def slow(
    t,
    onset: float,
    t1: float | None = None,
    a: float = _SLOW_A,
    b: float = _SLOW_B,
    w1: float = _SLOW_W1,
    w2: float = _SLOW_W2,
    end: float | None = None,
) -> np.ndarray:
    """[002] Eq. (24): slow fault, a ramp with ripple (see the module docstring).

    ``t1`` is the end of the ramp (default ``onset + 20`` s, i.e. the note's t1 = 70
    for t0 = 50). ``a`` is the final level: the note's reconstruction a = 0.1
    (final bias 0.1), not the printed a = A%/(t1 - t0). ``b`` is the ripple
    amplitude, ``w1``, ``w2`` (rad/s) its frequencies on the ramp and after it.
    All parameters are scalars or arrays broadcastable against ``t``.
    """
    t1 = onset + _SLOW_RISE if t1 is None else t1
    if not np.all(np.asarray(t1) > onset):
        raise ValueError(f"t1: end of the ramp must be after onset ({onset}), got {t1}")
    t = np.asarray(t, dtype=float)
    a, b, w1, w2 = (np.asarray(p, dtype=float) for p in (a, b, w1, w2))
    rising = a * (t - onset) / (t1 - onset) + b * np.sin(w1 * (t - onset))
    settled = a + b * np.sin(w2 * (t - t1))
    p = np.where(t < t1, rising, settled)
    return np.where(_window(t, onset, end), p, 0.0)


# --------------------------------------------------------------------------
# validation helpers (messages start with the parameter name)
# --------------------------------------------------------------------------


def _onset_end(onset, end):
    """Onset (s, ≥ 0) and end (s, after the onset, or None): numbers, or per-run arrays."""
    t0 = number("onset", onset, ge=0.0)
    if end is None:
        return t0, None
    t1 = number("end", end)
    if not np.all(np.asarray(t1) > np.asarray(t0)):
        raise ValueError(f"end: must be after onset ({t0}), got {end!r}")
    return t0, t1


def _indices(value) -> tuple[int, ...]:
    if isinstance(value, (int, np.integer)) and not isinstance(value, bool):
        value = [value]
    try:
        items = list(value)
    except TypeError:
        raise ValueError(f"thrusters: must be a list of 0-based thruster indices, got {value!r}") from None
    if not items:
        raise ValueError("thrusters: must name at least one thruster")
    out = []
    for i in items:
        if isinstance(i, bool) or not isinstance(i, (int, np.integer)):
            raise ValueError(f"thrusters: indices must be integers, got {i!r}")
        if i < 0:
            raise ValueError(f"thrusters: indices are 0-based and must be >= 0, got {int(i)}")
        out.append(int(i))
    if len(set(out)) != len(out):
        raise ValueError(f"thrusters: duplicate index in {out}")
    return tuple(out)


def _array(name: str, value, n: int | None = None) -> np.ndarray:
    """A finite float array; with `n`, a scalar or a trailing axis of length 1 or n (leading dims = batch)."""
    try:
        a = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: must be a number or a list of numbers, got {value!r}") from None
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name}: must be finite, got {value!r}")
    if n is not None and a.ndim > 0 and a.shape[-1] not in (1, n):
        raise ValueError(f"{name}: expected a scalar or a trailing axis of length {n} (one per thruster), got shape {a.shape}")
    a.setflags(write=False)
    return a


def _channel(value) -> str:
    if not isinstance(value, str) or value not in CHANNELS:
        raise ValueError(f"channel: must be one of {', '.join(CHANNELS)}; got {value!r}")
    return value


def _scalar_time(t, cls: str) -> float:
    if np.ndim(t) != 0:
        raise ValueError(f"t: {cls} holding a captured value needs a scalar time, got shape {np.shape(t)}")
    return float(t)


# --------------------------------------------------------------------------
# common base
# --------------------------------------------------------------------------


class _Fault:
    """Onset/end window, activation flags and a readable repr shared by all faults."""

    before_saturation = False
    onset: float
    end: float | None

    def _fast(self, t) -> bool:
        """Scalar fast path: a python-float time and float window bounds."""
        return type(t) in _SCALAR_TIME and _plain(self.onset, self.end)

    def fault_active(self, t) -> np.ndarray:
        """Boolean activation flag(s) ``onset <= t < end`` (shape of ``t``)."""
        return _window(t, self.onset, self.end)

    def reset(self) -> None:
        """Forget any state captured during a run (no-op for stateless faults)."""

    def __repr__(self) -> str:
        params = ", ".join(f"{k}={v!r}" for k, v in self._params().items())
        return f"{type(self).__name__}({params})"

    def _params(self) -> dict:
        return {}


class _ThrusterFault(_Fault):
    thrusters: tuple[int, ...]

    def _index(self):
        """(thrusters, max index, column index for u[..., idx]) cached for the current ``thrusters``."""
        cache = getattr(self, "_index_cache", None)
        if cache is None or cache[0] is not self.thrusters:
            th = self.thrusters
            lo = th[0]
            # a slice selects the same columns as the list when the indices are consecutive
            idx = slice(lo, lo + len(th)) if th == tuple(range(lo, lo + len(th))) else list(th)
            cache = (th, max(th), idx)
            self._index_cache = cache
        return cache

    def _select(self, u) -> np.ndarray:
        u = np.asarray(u, dtype=float)
        if u.ndim == 0:
            raise ValueError("u: thruster commands must have a trailing thruster axis, got a scalar")
        m = u.shape[-1]
        if self._index()[1] >= m:
            bad = [i for i in self.thrusters if i >= m]
            raise ValueError(f"thrusters: index {bad[0]} out of range for {m} thrusters")
        return u

    def _cols(self, u: np.ndarray) -> np.ndarray:
        """u[..., thrusters] (a new array or a view; never written to)."""
        return u[..., self._index()[2]]

    def _put(self, u: np.ndarray, new: np.ndarray) -> np.ndarray:
        """A copy of u (broadcast to the batch of `new`) with the faulted columns replaced by `new`."""
        nb = np.shape(new)[:-1]
        if nb == u.shape[:-1]:
            out = np.array(u, dtype=float)
        else:
            batch = np.broadcast_shapes(u.shape[:-1], nb)
            out = np.array(np.broadcast_to(u, batch + u.shape[-1:]), dtype=float)
        out[..., self._index()[2]] = new
        return out


def _col(t) -> np.ndarray:
    """t as an array with a trailing axis of 1 (to broadcast against the thruster axis)."""
    return np.asarray(t, dtype=float)[..., None]


# --------------------------------------------------------------------------
# thruster faults
# --------------------------------------------------------------------------


class LossOfEffectiveness(_ThrusterFault):
    """Partial or total loss of thruster effectiveness: ``u_i <- (1 - k_i(t)) u_i``.

    ``k_i(t) = magnitude_i * p(t)`` with p the chosen profile; k = 0 is healthy,
    k = 1 a dead thruster ([000] §2.3 and Eq. (41); [001] Eq. (2), (43); [002]
    Eq. (9), l_ii). Thruster i then delivers the fraction 1 - k_i of its
    (saturated) command. [002]'s "failed abruptly by 75 %" is ambiguous
    (note 002 §11): k = 0.25 by the paper's "A %" convention, 0.75 literally.

    Parameters
    ----------
    thrusters : list[int]
        0-based indices of the faulted thrusters.
    magnitude : float or list[float]
        Final loss fraction(s) in [0, 1]; scalar, one per thruster, or with
        leading batch dimensions ``(..., len(thrusters))``.
    onset : float
        Fault onset t0 (s), >= 0.
    profile : {"abrupt", "incipient", "ramp"}
        ``abrupt``: k = magnitude from onset; ``incipient``: magnitude
        (1 - e^{-(t - t0)/T}) (needs ``time_constant`` T); ``ramp``: linear
        from 0 to magnitude over ``ramp_duration``.
    time_constant : float, optional
        T > 0 (s) of the incipient profile ([000]: 4 s). Only with ``incipient``.
    ramp_duration : float, optional
        Duration > 0 (s) of the ramp. Only with ``ramp``.
    end : float, optional
        Time (> onset) at which the thruster recovers; default never.
    """

    def __init__(
        self,
        thrusters: list[int],
        magnitude: Annotated[float | list[float], PerRun()],
        onset: Annotated[float, PerRun(0)],
        profile: Literal["abrupt", "incipient", "ramp"] = "abrupt",
        time_constant: Annotated[float | None, PerRun(0)] = None,
        ramp_duration: Annotated[float | None, PerRun(0)] = None,
        end: Annotated[float | None, PerRun(0)] = None,
    ) -> None:
        self.thrusters = _indices(thrusters)
        self.magnitude = _array("magnitude", magnitude, len(self.thrusters))
        if np.any(self.magnitude < 0) or np.any(self.magnitude > 1):
            raise ValueError(f"magnitude: loss of effectiveness must be in [0, 1] (0 healthy, 1 dead), got {magnitude!r}")
        self.onset, self.end = _onset_end(onset, end)
        if profile not in ("abrupt", "incipient", "ramp"):
            raise ValueError(f"profile: must be 'abrupt', 'incipient' or 'ramp', got {profile!r}")
        self.profile = profile
        if profile == "incipient":
            if time_constant is None:
                raise ValueError("time_constant: required for profile='incipient'")
            self.time_constant = number("time_constant", time_constant, gt=0.0)
        elif time_constant is not None:
            raise ValueError(f"time_constant: only used with profile='incipient' (profile is {profile!r})")
        else:
            self.time_constant = None
        if profile == "ramp":
            if ramp_duration is None:
                raise ValueError("ramp_duration: required for profile='ramp'")
            self.ramp_duration = number("ramp_duration", ramp_duration, gt=0.0)
        elif ramp_duration is not None:
            raise ValueError(f"ramp_duration: only used with profile='ramp' (profile is {profile!r})")
        else:
            self.ramp_duration = None

    def profile_value(self, t) -> np.ndarray:
        """p(t) in [0, 1], shape of ``t``."""
        if self.profile == "incipient":
            return incipient(t, self.onset, self.time_constant, self.end)
        if self.profile == "ramp":
            return ramp(t, self.onset, self.ramp_duration, self.end)
        return abrupt(t, self.onset, self.end)

    def loss(self, t) -> np.ndarray:
        """k(t) = magnitude * p(t), shape ``broadcast(t.shape + (1,), magnitude.shape)``."""
        return self.magnitude * _col(self.profile_value(t))

    def _fast(self, t) -> bool:
        """The scalar path also needs a float time constant and ramp duration (not per-run arrays)."""
        return (super()._fast(t) and not isinstance(self.time_constant, np.ndarray)
                and not isinstance(self.ramp_duration, np.ndarray))

    def _scalar_profile(self, t: float) -> float:
        """profile_value(t) for a python float t: the same operations, without array overhead."""
        if not _scalar_active(t, self.onset, self.end):
            return 0.0
        if self.profile == "incipient":
            return -np.expm1(-(max(t - self.onset, 0.0) / self.time_constant))
        if self.profile == "ramp":
            return min(max((t - self.onset) / self.ramp_duration, 0.0), 1.0)
        return 1.0

    def apply(self, t, u) -> np.ndarray:
        u = self._select(u)
        if self._fast(t):
            # (1 - magnitude * p) * u_i, p a scalar: the values of (1 - loss(t)) * u_i
            p = self._scalar_profile(float(t))
            return self._put(u, (1.0 - self.magnitude * p) * self._cols(u))
        return self._put(u, (1.0 - self.loss(t)) * self._cols(u))

    def _params(self):
        return dict(thrusters=list(self.thrusters), magnitude=self.magnitude.tolist(), onset=self.onset,
                    profile=self.profile, time_constant=self.time_constant, ramp_duration=self.ramp_duration, end=self.end)


class StuckThruster(_ThrusterFault):
    """Thruster stuck from ``onset`` on: its output no longer follows the command.

    With ``value`` given the output is frozen at that value (N; scalar, one per
    thruster, or batched ``(..., len(thrusters))``). With ``value=None`` it is
    frozen at the command it received at the first call with ``t >= onset``
    (in `Actuators` this is the saturated command of that control period, after
    any preceding faults). That mode is stateful: it needs a scalar ``t`` and
    ``reset()`` before the object is reused for another run.

    Parameters
    ----------
    thrusters : list[int]
        0-based indices of the stuck thrusters.
    onset : float
        Time (s), >= 0, from which the thrusters are stuck (no recovery).
    value : float or list[float], optional
        Output while stuck; default: hold the command at onset.
    """

    def __init__(self, thrusters: list[int], onset: Annotated[float, PerRun(0)], value: Annotated[float | list[float] | None, PerRun()] = None) -> None:
        self.thrusters = _indices(thrusters)
        self.onset, self.end = _onset_end(onset, None)
        self.value = None if value is None else _array("value", value, len(self.thrusters))
        self._held: np.ndarray | None = None
        self._captured: np.ndarray | None = None  # per run: held already (per-run onsets only)

    def reset(self) -> None:
        self._held = None
        self._captured = None

    def apply(self, t, u) -> np.ndarray:
        u = self._select(u)
        sel = u[..., list(self.thrusters)]
        if self.value is not None and self._fast(t):
            stuck = np.broadcast_to(self.value, np.broadcast_shapes(self.value.shape, (len(self.thrusters),)))
            return self._put(u, np.where(_scalar_active(float(t), self.onset, self.end), stuck, sel))
        if self.value is not None:
            stuck = np.broadcast_to(self.value, np.broadcast_shapes(self.value.shape, (len(self.thrusters),)))
            return self._put(u, np.where(_col(self.fault_active(t)), stuck, sel))
        ts = _scalar_time(t, "StuckThruster")
        if not _plain(self.onset, self.end):
            # per-run onsets of a merged batch (B,): each run holds the command of its first call at or after onset
            on = np.asarray(self.fault_active(ts))[..., None]
            if self._held is None:
                self._held, self._captured = sel.copy(), on
            else:
                self._held = np.where(on & ~self._captured, sel, self._held)
                self._captured = self._captured | on
            return self._put(u, np.where(on, self._held, sel))
        if ts < self.onset:
            return u.copy()
        if self._held is None:
            self._held = sel.copy()
        return self._put(u, self._held)

    def _params(self):
        return dict(thrusters=list(self.thrusters), onset=self.onset,
                    value=None if self.value is None else self.value.tolist())


class ThrusterBias(_ThrusterFault):
    """Additive thruster fault: ``u_i <- u_i + bias_i`` on ``onset <= t < end``.

    ``bias`` (N) is a scalar, one per thruster, or batched ``(..., len(thrusters))``.
    """

    def __init__(self, thrusters: list[int], bias: Annotated[float | list[float], PerRun()], onset: Annotated[float, PerRun(0)], end: Annotated[float | None, PerRun(0)] = None) -> None:
        self.thrusters = _indices(thrusters)
        self.bias = _array("bias", bias, len(self.thrusters))
        self.onset, self.end = _onset_end(onset, end)

    def apply(self, t, u) -> np.ndarray:
        u = self._select(u)
        if self._fast(t):
            on = 1.0 if _scalar_active(float(t), self.onset, self.end) else 0.0
            # bias * [on]: the values and shape of bias * _col(fault_active(t))
            return self._put(u, self._cols(u) + self.bias * np.full(1, on))
        return self._put(u, self._cols(u) + self.bias * _col(self.fault_active(t)))

    def _params(self):
        return dict(thrusters=list(self.thrusters), bias=self.bias.tolist(), onset=self.onset, end=self.end)


class GeneralizedActuatorFault(_ThrusterFault):
    """[004] Eqs. (4)–(5): combined multiplicative and additive actuator fault, before saturation.

        tau_c,i = tau_n,i + b_i(t - t0) ((e_ii - 1) tau_n,i + tau_bar_i)
        b_i(t - t0) = 0 for t < t0,   1 - exp(-a_i (t - t0)) for t >= t0

    so the faulted command tends to ``e_ii tau_n,i + tau_bar_i`` with rate a_i.
    In [004] the actuator is per-DOF (B = I_6) and saturation (Eq. (3)) acts on
    the faulted command: tau = sat(tau_c). Hence ``before_saturation = True``:
    `Actuators` must apply this fault to ``u_cmd`` and saturate afterwards.
    [004] Table 2: e = [0.5, 0.7, 0.7, 0.5, 0.6, 0.7], t0 = 15 s,
    a = [20, 10, 5, 5, 5, 15] 1/s, tau_bar = 30 (N or N m).

    Parameters
    ----------
    thrusters : list[int]
        0-based actuator indices; for a generalized-force actuator these are the
        DOF indices 0..5 (the name ``dofs`` is reserved by the scenario builder).
    effectiveness : float or list[float]
        e_ii in (0, 1]; scalar, per actuator, or batched.
    offset : float or list[float]
        Additive fault tau_bar_i (N or N m).
    rate : float or list[float]
        a_i > 0 (1/s).
    onset : float
        t0 (s), >= 0.
    """

    before_saturation = True

    def __init__(
        self,
        thrusters: list[int],
        effectiveness: Annotated[float | list[float], PerRun()],
        offset: Annotated[float | list[float], PerRun()],
        rate: Annotated[float | list[float], PerRun()],
        onset: Annotated[float, PerRun(0)],
    ) -> None:
        self.thrusters = _indices(thrusters)
        n = len(self.thrusters)
        self.effectiveness = _array("effectiveness", effectiveness, n)
        if np.any(self.effectiveness <= 0) or np.any(self.effectiveness > 1):
            raise ValueError(f"effectiveness: must be in (0, 1], got {effectiveness!r}")
        self.offset = _array("offset", offset, n)
        self.rate = _array("rate", rate, n)
        if np.any(self.rate <= 0):
            raise ValueError(f"rate: must be > 0, got {rate!r}")
        self.onset, self.end = _onset_end(onset, None)

    def development(self, t) -> np.ndarray:
        """b_i(t - t0) of Eq. (5), shape ``broadcast(t.shape + (1,), rate.shape)``."""
        dt = _col(np.maximum(np.asarray(t, dtype=float) - self.onset, 0.0))
        return np.where(_col(self.fault_active(t)), -np.expm1(-self.rate * dt), 0.0)

    def apply(self, t, u) -> np.ndarray:
        u = self._select(u)
        tau_n = self._cols(u)
        if self._fast(t):
            ts = float(t)
            if _scalar_active(ts, self.onset, self.end):
                dev = -np.expm1(-self.rate * np.full(1, max(ts - self.onset, 0.0)))
            else:
                dev = np.zeros(np.broadcast_shapes(self.rate.shape, (1,)))
        else:
            dev = self.development(t)
        return self._put(u, tau_n + dev * ((self.effectiveness - 1.0) * tau_n + self.offset))

    def _params(self):
        return dict(thrusters=list(self.thrusters), effectiveness=self.effectiveness.tolist(),
                    offset=self.offset.tolist(), rate=self.rate.tolist(), onset=self.onset)


# --------------------------------------------------------------------------
# sensor faults
# --------------------------------------------------------------------------


class _SensorFault(_Fault):
    channel: str

    @property
    def channel_index(self) -> int:
        """Index of the channel in the 12-vector [eta, nu]."""
        return CHANNELS.index(self.channel)


class SensorGain(_SensorFault):
    """Loss of accuracy: ``y_m = gain * y`` on ``onset <= t < end`` ([002] Eq. (5), (23)).

    ``gain`` k in (0, 1] (k = 1 no fault); [002]'s "A % fault" is k = A/100.
    May carry batch dimensions.
    """

    def __init__(self, channel: str, gain: Annotated[float | list[float], PerRun(0)], onset: Annotated[float, PerRun(0)], end: Annotated[float | None, PerRun(0)] = None) -> None:
        self.channel = _channel(channel)
        self.gain = _array("gain", gain)
        if np.any(self.gain <= 0) or np.any(self.gain > 1):
            raise ValueError(f"gain: must be in (0, 1] (1 = healthy), got {gain!r}")
        self.onset, self.end = _onset_end(onset, end)

    def apply(self, t, y) -> np.ndarray:
        y = np.asarray(y, dtype=float)
        if self._fast(t):
            return np.where(_scalar_active(float(t), self.onset, self.end), self.gain * y, y)
        return np.where(self.fault_active(t), self.gain * y, y)

    def _params(self):
        return dict(channel=self.channel, gain=self.gain.tolist(), onset=self.onset, end=self.end)


class SensorBias(_SensorFault):
    """Additive sensor bias: ``y_m = y + bias * p(t)`` ([002] Eq. (5), f(t); Eq. (24)).

    Sign convention: the bias is added to the true value, so [002]'s "measured
    value is 0.1 less than the actual yaw rate" is ``bias = -0.1``.

    ``profile="abrupt"``: p = 1 on ``onset <= t < end``.
    ``profile="slow"``: [002] Eq. (24) with a = |bias| and the ripple signed like
    the bias, i.e. ``y_m = y + sign(bias) * slow(t; a=|bias|, b=ripple)``:
    ``y + bias (t - t0)/(t1 - t0) + sign(bias) ripple sin(w1 (t - t0))`` on the
    ramp and ``y + bias + sign(bias) ripple sin(w2 (t - t1))`` after it. With
    bias = -0.1, onset = 50 and the defaults this is the note's r_m = r - p11(t).

    Parameters
    ----------
    channel : str
        Measured channel (see :data:`CHANNELS`).
    bias : float or list[float]
        Final bias (channel units); may carry batch dimensions.
    onset, end : float
        Active window (s).
    profile : {"abrupt", "slow"}
        Time profile.
    t1 : float, optional
        End of the slow ramp (s), default onset + 20 (the note's t1 = 70 for t0 = 50).
    ripple : float
        Ripple amplitude b of Eq. (24) (channel units), >= 0; default 0.01.
    w1, w2 : float
        Ripple frequencies (rad/s) on and after the ramp; defaults pi/5, pi/10.
    """

    def __init__(
        self,
        channel: str,
        bias: Annotated[float | list[float], PerRun(0)],
        onset: Annotated[float, PerRun(0)],
        end: Annotated[float | None, PerRun(0)] = None,
        profile: Literal["abrupt", "slow"] = "abrupt",
        t1: Annotated[float | None, PerRun(0)] = None,
        ripple: Annotated[float, PerRun(0)] = _SLOW_B,
        w1: Annotated[float, PerRun(0)] = _SLOW_W1,
        w2: Annotated[float, PerRun(0)] = _SLOW_W2,
    ) -> None:
        self.channel = _channel(channel)
        self.bias = _array("bias", bias)
        self.onset, self.end = _onset_end(onset, end)
        if profile not in ("abrupt", "slow"):
            raise ValueError(f"profile: must be 'abrupt' or 'slow', got {profile!r}")
        self.profile = profile
        if t1 is None:
            self.t1 = self.onset + _SLOW_RISE
        else:
            self.t1 = number("t1", t1)
            if np.any(np.asarray(self.t1) <= self.onset):
                raise ValueError(f"t1: end of the slow ramp must be after onset ({self.onset}), got {t1!r}")
        self.ripple = number("ripple", ripple, ge=0.0)
        self.w1 = number("w1", w1)
        self.w2 = number("w2", w2)

    def offset(self, t) -> np.ndarray:
        """The additive fault y_m - y at time(s) t, shape ``broadcast(t, bias)``."""
        if self.profile == "abrupt":
            return self.bias * abrupt(t, self.onset, self.end)
        p = slow(t, self.onset, self.t1, np.abs(self.bias), self.ripple, self.w1, self.w2, self.end)
        return np.sign(self.bias) * p

    def _fast(self, t) -> bool:
        """The scalar path also needs a float end of the slow ramp t1 (not per-run arrays)."""
        return super()._fast(t) and not isinstance(self.t1, np.ndarray)

    def _scalar_offset(self, t: float):
        """offset(t) for a python float t: the same operations on the same values, without the
        array overhead of :func:`slow` (sign and magnitude of the bias cached per ``bias``)."""
        cache = getattr(self, "_bias_cache", None)
        if cache is None or cache[0] is not self.bias:
            cache = (self.bias, np.abs(self.bias), np.sign(self.bias))
            self._bias_cache = cache
        _, a, sign = cache
        onset = self.onset
        if not _scalar_active(t, onset, self.end):
            return (self.bias if self.profile == "abrupt" else sign) * 0.0
        if self.profile == "abrupt":
            return self.bias * 1.0
        t1 = self.t1
        if t < t1:
            p = a * (t - onset) / (t1 - onset) + self.ripple * np.sin(self.w1 * (t - onset))
        else:
            p = a + self.ripple * np.sin(self.w2 * (t - t1))
        return sign * p

    def apply(self, t, y) -> np.ndarray:
        if self._fast(t):
            return np.asarray(y, dtype=float) + self._scalar_offset(float(t))
        return np.asarray(y, dtype=float) + self.offset(t)

    def _params(self):
        return dict(channel=self.channel, bias=self.bias.tolist(), onset=self.onset, end=self.end, profile=self.profile,
                    t1=self.t1, ripple=self.ripple, w1=self.w1, w2=self.w2)


class SensorFreeze(_SensorFault):
    """Invalidation (stuck) fault: ``y_m = value`` on ``onset <= t < end``.

    [002] §11: the DVL surge velocity reads 0.2 from t = 50 s
    (``SensorFreeze("u", onset=50, value=0.2)``). With ``value=None`` the output
    is held at the last value seen before onset (the last call with
    ``t < onset``; if there was none, the first value seen at onset). That mode
    is stateful: it needs a scalar ``t`` and ``reset()`` between runs. After
    ``end`` the sensor reads the true value again.
    """

    def __init__(self, channel: str, onset: Annotated[float, PerRun(0)], value: Annotated[float | list[float] | None, PerRun(0)] = None, end: Annotated[float | None, PerRun(0)] = None) -> None:
        self.channel = _channel(channel)
        self.onset, self.end = _onset_end(onset, end)
        self.value = None if value is None else _array("value", value)
        self._last: np.ndarray | None = None
        self._held: np.ndarray | None = None

    def reset(self) -> None:
        self._last = None
        self._held = None

    def apply(self, t, y) -> np.ndarray:
        y = np.asarray(y, dtype=float)
        if self.value is not None:
            if self._fast(t):
                return np.where(_scalar_active(float(t), self.onset, self.end), self.value, y)
            return np.where(self.fault_active(t), self.value, y)
        ts = _scalar_time(t, "SensorFreeze")
        if not _plain(self.onset, self.end):
            # per-run windows of a merged batch (B,): the same rule run by run. The last value
            # before onset is kept (the first value seen, if every call was at or after onset).
            last = y.copy() if self._last is None else np.where(ts < self.onset, y, self._last)
            self._last = last
            return np.where(self.fault_active(ts), last, y)
        if ts < self.onset:
            self._last = y.copy()
            return y.copy()
        if self.end is not None and ts >= self.end:
            return y.copy()
        if self._held is None:
            self._held = (y if self._last is None else self._last).copy()
        return np.array(np.broadcast_to(self._held, np.broadcast_shapes(self._held.shape, y.shape)))

    def _params(self):
        return dict(channel=self.channel, onset=self.onset,
                    value=None if self.value is None else self.value.tolist(), end=self.end)


class SensorDropout(_SensorFault):
    """Missing measurement: ``y_m = NaN`` on ``onset <= t < end``.

    The fault only marks the sample as missing; the sensor suite holds the last
    good value for the observer/controller (a fault never does).
    """

    def __init__(self, channel: str, onset: Annotated[float, PerRun(0)], end: Annotated[float | None, PerRun(0)] = None) -> None:
        self.channel = _channel(channel)
        self.onset, self.end = _onset_end(onset, end)

    def apply(self, t, y) -> np.ndarray:
        y = np.asarray(y, dtype=float)
        if self._fast(t):
            return np.where(_scalar_active(float(t), self.onset, self.end), np.nan, y)
        return np.where(self.fault_active(t), np.nan, y)

    def _params(self):
        return dict(channel=self.channel, onset=self.onset, end=self.end)
