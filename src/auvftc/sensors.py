"""Sensors: what is measured, measurement noise, sensor faults.

Data flow (docs/concepts/data-flow.md): plant state (eta, nu) -> :class:`SensorSuite`
(faults, noise, sample-and-hold) -> measurement y -> [filter] -> controller /
observer. A measurement vector always has the 12 channels, in this order::

    y = [x, y, z, phi, theta, psi, u, v, w, p, q, r] = [eta, nu]

Channels that no sensor measures are NaN (and ``Measurement.measured`` is
False for them).

Measurement model per channel j and sample k, [002] Eqs. (5)-(6)::

    y_j = fault_j(t, x_j) + n_j + b_j          (true value -> fault -> + noise)
    n_j ~ N(0, sigma_j^2)                      white, one draw per sensor sample
    b_j(t_k) = b_j(t_{k-1}) + sigma_rw_j sqrt(t_k - t_{k-1}) xi,  b_j(t0) = bias_j

``fault_j`` is the composition, in list order, of the faults on channel j;
[002] writes the faulted value as ``k y + f(t)`` (gain and bias), but any
profile (stuck value, dropout, ...) is accepted. The noise comes after the
fault, as in [002] Eq. (5) ``y_m = k y + f + rho``. Angle channels (phi,
theta, psi) are wrapped to [-pi, pi) after the noise is added (values
already in that interval are left bit-exact).

Noise units
-----------
* ``white_sigma`` is the standard deviation *per sensor sample* (not a
  spectral density), so the noise level does not depend on the sample period.
  [002] §12 "variance 0.01" is ``white_variance=0.01`` (sigma = 0.1); [003]
  (R9) is ``white_sigma=0.05`` on position (m) and attitude (rad), drawn once
  per control sample.
* ``random_walk`` sigma_rw is in channel-unit / sqrt(s), so that
  ``std(b(t)) = sigma_rw sqrt(t - t0)`` whatever the sample period (the
  increments are exact Brownian increments over the elapsed time).
  Converters for the figures printed in [002] §12, as read by its note:

  - gyro "angular random walk 0.1 deg/h", read as 0.1 deg/sqrt(h), i.e. the
    random walk reaches a standard deviation of 0.1 (deg, in the channel's
    angular unit) after one hour: ``random_walk=0.1,
    random_walk_unit="deg_per_sqrt_hour"`` -> sigma_rw = 0.1 (pi/180) / 60 =
    2.909e-5 rad/sqrt(s) (:func:`deg_per_sqrt_hour_to_si`). On a gyro
    channel the walk is a rate bias (rad/s), so std(b(1 h)) = 0.1 deg/s. The
    textbook meaning of an ARW (white rate noise whose *integral* drifts by
    0.1 deg after 1 h) is instead white noise with per-sample sigma
    :func:`angle_random_walk_white_sigma` (N / sqrt(dt)); both are small
    beside [002]'s white sigma = 0.1.
  - DVL "accumulated deviation 0.5 m/s per hour", read as a random walk of
    the velocity bias with std(b(1 h)) = 0.5 m/s: ``random_walk=0.5,
    random_walk_unit="m_per_s_per_sqrt_hour"`` -> sigma_rw = 0.5 / 60 =
    8.33e-3 (m/s)/sqrt(s) (:func:`m_per_s_per_sqrt_hour_to_si`).

Sampling
--------
A sensor with ``rate`` (Hz) samples at t0 + i / rate; at each ``measure``
call on or after a new sample instant it takes one sample of the current
state (faults evaluated at that call time) and draws its noise; between
samples its output is held exactly (sample-and-hold). ``rate=None`` samples
at every ``measure`` call (every control sample). A rate faster than the
control rate therefore also gives one sample per call.

Dropouts
--------
A fault that returns NaN for a channel (dropout) makes the suite HOLD the
last good measured value of that channel (noise included, as it was
output). Before the first good value the channel reads NaN. Noise streams
are drawn whether or not a channel drops out, so a dropout does not shift
the noise of later samples.

Random numbers
--------------
All randomness comes from the ``numpy.random.Generator`` passed to
:meth:`SensorSuite.reset`: it is used once to seed one child stream per
sensor (in list order), and each sensor draws, at each of its samples, one
standard-normal array for the white noise and one for the random-walk
increment (always both, even when one sigma is zero; a sensor with no noise at
all draws nothing, which changes no value). The same seed therefore
gives bit-identical measurements, and changing one sensor's parameters or
rate does not change the other sensors' noise. With one generator per run
(a list, for a batch ``(B,)``), run i's streams derive from generator i only,
so a run gets the same noise alone or inside any batch.

Batching (docs/concepts/frames.md): the state arrays ``eta``, ``nu`` have shape
``(..., 6)``; noise parameters may be scalars, per-channel ``(3,)`` or
batched ``(..., 3)`` arrays; measurements have shape ``batch + (12,)`` with
``batch = broadcast(batch_shape, parameter batch shapes)``. Each batch
element gets independent noise.
"""

from __future__ import annotations

import math
from typing import Annotated, Literal, NamedTuple, Sequence

import numpy as np

from auvftc.contracts import SensorFault  # the contract (re-exported here)
from auvftc.rotations import wrap_angle
from auvftc.streams import NormalBlocks, child_generators, generators
from auvftc.parameters import PerRun

__all__ = [
    "CHANNELS",
    "CHANNEL_INDEX",
    "ANGLE_CHANNELS",
    "SENSOR_KINDS",
    "Measurement",
    "SensorFault",
    "Sensor",
    "SensorSuite",
    "deg_per_sqrt_hour_to_si",
    "m_per_s_per_sqrt_hour_to_si",
    "angle_random_walk_white_sigma",
]

CHANNELS: tuple[str, ...] = ("x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r")
"""Names of the 12 measurement channels, in the order of y = [eta, nu]."""

CHANNEL_INDEX: dict[str, int] = {name: i for i, name in enumerate(CHANNELS)}
"""Channel name -> index into a measurement vector y (..., 12)."""

ANGLE_CHANNELS: tuple[str, ...] = ("phi", "theta", "psi")
"""Channels that hold angles (wrapped to [-pi, pi))."""

SENSOR_KINDS: dict[str, tuple[int, int, int]] = {
    "position": (0, 1, 2),
    "attitude": (3, 4, 5),
    "dvl": (6, 7, 8),
    "gyro": (9, 10, 11),
}
"""Sensor kind -> the indices of its three channels in y."""

_N_CHANNELS = len(CHANNELS)
_SQRT_HOUR = 60.0  # sqrt(3600 s)
_ANGULAR_KINDS = ("attitude", "gyro")


def _wrap_out_of_range(a: np.ndarray) -> np.ndarray:
    """``wrap_angle`` applied only where a is outside [-pi, pi) (in-range values stay bit-exact)."""
    out = (a < -np.pi) | (a >= np.pi)
    return np.where(out, wrap_angle(a), a) if out.any() else a


# --------------------------------------------------------------------------
# unit converters
# --------------------------------------------------------------------------


def deg_per_sqrt_hour_to_si(value: float | np.ndarray) -> np.ndarray:
    """Random-walk intensity in deg/sqrt(h) -> rad/sqrt(s) (value * pi/180 / 60).

    A walk with this intensity has a standard deviation of ``value`` degrees
    (of the channel's angular unit: rad or rad/s) after one hour. [002] §12:
    the gyro's "0.1 deg/h" read as 0.1 deg/sqrt(h) gives 2.909e-5.
    """
    return np.asarray(value, dtype=float) * (np.pi / 180.0) / _SQRT_HOUR


def m_per_s_per_sqrt_hour_to_si(value: float | np.ndarray) -> np.ndarray:
    """Velocity random walk "value m/s after 1 h" -> (m/s)/sqrt(s) (value / 60).

    [002] §12: the DVL's accumulated deviation of 0.5 m/s per hour, read as
    std(b(1 h)) = 0.5 m/s, gives 8.33e-3.
    """
    return np.asarray(value, dtype=float) / _SQRT_HOUR


def angle_random_walk_white_sigma(arw_deg_per_sqrt_hour: float | np.ndarray, dt: float) -> np.ndarray:
    """Per-sample white-noise sigma (rad/s) of a gyro with the textbook ARW.

    An angle random walk N (deg/sqrt(h)) is white rate noise of spectral
    density N; sampled every ``dt`` seconds its per-sample standard deviation
    is N_si / sqrt(dt) with N_si = N pi/180/60 rad/sqrt(s), and its integral
    (the angle) has std N sqrt(t). Pass the result as ``white_sigma`` of a
    gyro sampled every ``dt`` (the alternative reading of [002] §12).
    """
    dt = float(dt)
    if not dt > 0:
        raise ValueError(f"dt: must be > 0, got {dt}")
    return deg_per_sqrt_hour_to_si(arw_deg_per_sqrt_hour) / np.sqrt(dt)


# --------------------------------------------------------------------------
# measurement and fault interface
# --------------------------------------------------------------------------


class Measurement(NamedTuple):
    """One output of :meth:`SensorSuite.measure`.

    Attributes
    ----------
    y : ndarray, shape (..., 12)
        Measured [eta, nu] (m, rad, m/s, rad/s); NaN where not measured.
    measured : ndarray of bool, shape (12,)
        Which channels some sensor measures (read-only).
    faults_active : ndarray of bool, shape (..., n_faults)
        ``fault.fault_active(t)`` of each fault, in the suite's order.
    """

    y: np.ndarray
    measured: np.ndarray
    faults_active: np.ndarray


# --------------------------------------------------------------------------
# sensors
# --------------------------------------------------------------------------


def _channel_param(name: str, value: object, *, nonnegative: bool) -> np.ndarray:
    """A per-channel parameter: scalar, (3,), (..., 1) or (..., 3); returned (..., 3)."""
    try:
        a = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: must be a number or a list of 3 numbers, got {value!r}") from None
    if a.ndim == 0:
        a = np.full(3, float(a))
    elif a.shape[-1] == 1:
        a = np.repeat(a, 3, axis=-1)
    elif a.shape[-1] != 3:
        raise ValueError(f"{name}: expected a scalar or a trailing axis of length 3, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name}: must be finite")
    if nonnegative and np.any(a < 0):
        raise ValueError(f"{name}: must be >= 0, got {value!r}")
    a.setflags(write=False)
    return a


class Sensor:
    """One three-channel sensor: which channels, noise, sample rate.

    Parameters
    ----------
    kind : {"position", "attitude", "dvl", "gyro"}
        Channels measured: position (x, y, z) m; attitude (phi, theta, psi)
        rad; DVL body velocity (u, v, w) m/s; gyro body rates (p, q, r) rad/s.
    rate : float or None, optional
        Sample rate (Hz, > 0); output held between samples. None (default):
        one sample per ``measure`` call (every control sample).
    white_sigma : float or array_like (..., 3), optional
        Standard deviation of the white noise per sample (channel unit), >= 0.
        Default 0.
    white_variance : float or array_like (..., 3), optional
        Alternatively the variance (>= 0), e.g. 0.01 for [002] §12. Giving it
        together with a nonzero ``white_sigma`` is an error.
    random_walk : float or array_like (..., 3), optional
        Random-walk intensity sigma_rw (>= 0) in ``random_walk_unit``.
        Default 0.
    random_walk_unit : {"si", "deg_per_sqrt_hour", "m_per_s_per_sqrt_hour"}
        "si": channel-unit/sqrt(s). "deg_per_sqrt_hour": std after 1 h in
        degrees (attitude and gyro only). "m_per_s_per_sqrt_hour": std after
        1 h in m/s (DVL only). See the module notes for the readings of
        [002] §12.
    bias : float or array_like (..., 3), optional
        Constant initial value b(t0) of the random-walk term (channel unit);
        with ``random_walk=0`` a constant bias. Default 0.

    Attributes ``white_sigma``, ``random_walk`` (SI) and ``bias`` are
    read-only arrays of shape (..., 3).
    """


    def __init__(
        self,
        kind: Literal["position", "attitude", "dvl", "gyro"],
        rate: float | None = None,
        white_sigma: Annotated[float | list[float] | np.ndarray, PerRun()] = 0.0,
        white_variance: Annotated[float | list[float] | np.ndarray | None, PerRun()] = None,
        random_walk: Annotated[float | list[float] | np.ndarray, PerRun()] = 0.0,
        random_walk_unit: Literal["si", "deg_per_sqrt_hour", "m_per_s_per_sqrt_hour"] = "si",
        bias: Annotated[float | list[float] | np.ndarray, PerRun()] = 0.0,
    ) -> None:
        if kind not in SENSOR_KINDS:
            raise ValueError(f"kind: must be one of {sorted(SENSOR_KINDS)}, got {kind!r}")
        self.kind = kind
        if rate is not None:
            try:
                rate = float(rate)
            except (TypeError, ValueError):
                raise ValueError(f"rate: must be a number (Hz) or None, got {rate!r}") from None
            if not (np.isfinite(rate) and rate > 0):
                raise ValueError(f"rate: must be > 0 (Hz) or None, got {rate}")
        self.rate = rate
        sigma = _channel_param("white_sigma", white_sigma, nonnegative=True)
        if white_variance is not None:
            if np.any(sigma != 0):
                raise ValueError("white_sigma, white_variance: give one of them, not both")
            var = _channel_param("white_variance", white_variance, nonnegative=True)
            sigma = np.sqrt(var)
            sigma.setflags(write=False)
        self.white_sigma = sigma
        rw = _channel_param("random_walk", random_walk, nonnegative=True)
        if random_walk_unit == "si":
            pass
        elif random_walk_unit == "deg_per_sqrt_hour":
            if kind not in _ANGULAR_KINDS:
                raise ValueError(
                    f"random_walk_unit: 'deg_per_sqrt_hour' is for attitude and gyro sensors, not {kind!r}"
                )
            rw = deg_per_sqrt_hour_to_si(rw)
        elif random_walk_unit == "m_per_s_per_sqrt_hour":
            if kind != "dvl":
                raise ValueError(f"random_walk_unit: 'm_per_s_per_sqrt_hour' is for dvl sensors, not {kind!r}")
            rw = m_per_s_per_sqrt_hour_to_si(rw)
        else:
            raise ValueError(
                "random_walk_unit: must be 'si', 'deg_per_sqrt_hour' or 'm_per_s_per_sqrt_hour', "
                f"got {random_walk_unit!r}"
            )
        rw.setflags(write=False)
        self.random_walk = rw
        self.bias = _channel_param("bias", bias, nonnegative=False)

    @property
    def channels(self) -> tuple[str, str, str]:
        """Names of the three channels this sensor measures."""
        return tuple(CHANNELS[i] for i in SENSOR_KINDS[self.kind])  # type: ignore[return-value]

    @property
    def batch_shape(self) -> tuple[int, ...]:
        """Batch shape carried by the noise parameters."""
        return np.broadcast_shapes(
            self.white_sigma.shape[:-1], self.random_walk.shape[:-1], self.bias.shape[:-1]
        )

    def __repr__(self) -> str:
        return (
            f"Sensor(kind={self.kind!r}, rate={self.rate!r}, white_sigma={self.white_sigma.tolist()}, "
            f"random_walk={self.random_walk.tolist()}, bias={self.bias.tolist()})"
        )


class _SensorState:
    """Per-sensor run state (owned by the suite)."""

    __slots__ = ("noise", "k", "t_sample", "b", "held", "faults", "b_fixed_for", "white_off")

    def __init__(self, noise: NormalBlocks, b: np.ndarray, held: np.ndarray, t0: float) -> None:
        self.noise = noise
        self.k = -1  # index of the last sample taken (rate-limited sensors)
        self.t_sample = t0  # time of the last sample (t0 before the first)
        self.b = b
        self.held = held
        self.faults: list[tuple[int, object]] = []  # (column 0..2, fault)
        # The random_walk array for which b provably never changes (all zero, and no -0.0 in b,
        # so that b + (+-0) == b bit for bit); None: update b at every sample.
        self.b_fixed_for: np.ndarray | None = None
        self.white_off = False  # white_sigma is zero for every run: no white noise is added


class SensorSuite:
    """The vehicle's sensors and sensor faults; produces measurements y.

    Parameters
    ----------
    sensors : list of Sensor
        At most one sensor per kind.
    faults : sequence of fault objects, optional
        Each has ``.channel`` (a name in :data:`CHANNELS`, measured by one of
        the sensors), ``apply(t, value) -> value`` and ``fault_active(t)``
        (:class:`SensorFault`). Faults on the same channel are composed in
        sequence order. A fault with a ``reset()`` method is reset by
        :meth:`reset`. Faults are evaluated only when their sensor takes a
        sample.

    Call :meth:`reset` before the first :meth:`measure`. See the module
    docstring for the measurement model, sampling, dropout hold and random
    numbers.
    """

    def __init__(self, sensors: list[Sensor], faults: Sequence[object] = ()) -> None:
        sensors = list(sensors)
        kinds: set[str] = set()
        for s in sensors:
            if not isinstance(s, Sensor):
                raise ValueError(f"sensors: expected Sensor objects, got {type(s).__name__}")
            if s.kind in kinds:
                raise ValueError(f"sensors: duplicate sensor kind {s.kind!r}")
            kinds.add(s.kind)
        self.sensors = sensors
        measured = np.zeros(_N_CHANNELS, dtype=bool)
        for s in sensors:
            measured[list(SENSOR_KINDS[s.kind])] = True
        measured.setflags(write=False)
        self._measured = measured
        self.faults = tuple(faults)
        self._fault_slots: list[tuple[int, int]] = []  # (sensor index, column)
        for f in self.faults:
            ch = getattr(f, "channel", None)
            if not all(callable(getattr(f, m, None)) for m in ("apply", "fault_active")):
                raise ValueError(f"faults: {f!r} lacks apply(t, value) or fault_active(t)")
            if ch not in CHANNEL_INDEX:
                raise ValueError(f"faults: unknown channel {ch!r}; expected one of {list(CHANNELS)}")
            idx = CHANNEL_INDEX[ch]
            if not measured[idx]:
                raise ValueError(f"faults: channel {ch!r} is not measured by any sensor")
            for i, s in enumerate(sensors):
                if idx in SENSOR_KINDS[s.kind]:
                    self._fault_slots.append((i, SENSOR_KINDS[s.kind].index(idx)))
        self._states: list[_SensorState] | None = None
        self._batch: tuple[int, ...] = ()
        self._t0 = 0.0
        self._t_last = -np.inf
        self._checked_shapes: tuple | None = None  # (eta.shape, nu.shape) validated since reset
        self._plan: list[tuple] = []  # per sensor: (sensor, state, lo, hi, src, off, is_attitude)

    @property
    def measured(self) -> np.ndarray:
        """Bool mask (12,) of the channels some sensor measures (read-only)."""
        return self._measured

    @property
    def batch_shape(self) -> tuple[int, ...]:
        """Batch shape fixed by the last :meth:`reset`."""
        return self._batch

    def reset(self, t0: float, rng, batch_shape: tuple[int, ...] = ()) -> None:
        """Start a run at time ``t0``.

        Parameters
        ----------
        t0 : float
            Initial time (s); sensors with a ``rate`` sample at t0 + i / rate.
        rng : numpy.random.Generator, or a list of them
            The only source of randomness; one child stream per sensor is
            seeded from it, in sensor order. A list gives one generator per
            run of a batch ``(B,)``: run i's noise then comes from generator i
            alone, the same as a single run seeded with it (`auvftc.streams`).
        batch_shape : tuple of int, optional
            Batch shape of the runs (broadcast with the sensors' parameter
            batch shapes). Default () (one run).
        """
        t0 = float(t0)
        if not np.isfinite(t0):
            raise ValueError("t0: must be finite")
        try:
            batch = tuple(int(n) for n in batch_shape)
        except TypeError:
            raise ValueError(f"batch_shape: must be a tuple of ints, got {batch_shape!r}") from None
        try:
            batch = np.broadcast_shapes(batch, *(s.batch_shape for s in self.sensors))
        except ValueError:
            raise ValueError(
                f"batch_shape: {batch} does not broadcast with the sensor parameters' batch shapes "
                f"{[s.batch_shape for s in self.sensors]}"
            ) from None
        self._batch = batch
        self._t0 = t0
        self._t_last = -np.inf
        children = child_generators(generators(rng, batch), len(self.sensors))
        states = []
        for i, s in enumerate(self.sensors):
            b = np.broadcast_to(s.bias, batch + (3,)).copy()
            held = np.full(batch + (3,), np.nan)
            # white and step noise drawn together: (2,) + batch + (3,) per sample
            states.append(_SensorState(NormalBlocks(children[i], batch, pre=(2,), post=(3,)), b, held, t0))
        for (i, col), f in zip(self._fault_slots, self.faults):
            states[i].faults.append((col, f))
            if callable(getattr(f, "reset", None)):
                f.reset()  # stateful faults (e.g. freeze-at-last-value) start afresh
        for s, st in zip(self.sensors, states):
            rw = s.random_walk
            if not np.any(rw) and not np.any(np.signbit(st.b) & (st.b == 0)):
                st.b_fixed_for = rw
            st.white_off = not np.any(s.white_sigma)
        self._states = states
        self._checked_shapes = None
        self._plan = [
            (
                s,
                st,
                SENSOR_KINDS[s.kind][0],
                SENSOR_KINDS[s.kind][2] + 1,
                0 if s.kind in ("position", "attitude") else 1,
                0 if s.kind in ("position", "dvl") else 3,
                s.kind == "attitude",
            )
            for s, st in zip(self.sensors, states)
        ]

    def _sample_index(self, sensor: Sensor, t: float) -> int:
        if sensor.rate is None:
            return -1  # marker: sample at every call
        return int(np.floor((t - self._t0) * sensor.rate + 1e-9))

    def measure(self, t: float, eta: np.ndarray, nu: np.ndarray) -> Measurement:
        """Measure the true state at time ``t`` (non-decreasing between calls).

        Parameters
        ----------
        t : float
            Time (s), >= the previous call's. A repeated ``t`` returns the
            same measurement without new noise.
        eta, nu : array_like, shape (..., 6)
            True pose and body velocity; batch dimensions must broadcast to
            the suite's batch shape.

        Returns
        -------
        Measurement
            ``y`` (batch + (12,)), ``measured`` (12,), ``faults_active``
            (batch + (n_faults,)).
        """
        if self._states is None:
            raise RuntimeError("SensorSuite.measure called before reset()")
        t = float(t)
        if not t >= self._t_last:
            raise ValueError(f"t: measure must be called with non-decreasing time (got {t} after {self._t_last})")
        if t < self._t0:
            raise ValueError(f"t: must be >= t0 = {self._t0} given to reset, got {t}")
        eta = np.asarray(eta, dtype=float)
        nu = np.asarray(nu, dtype=float)
        batch = self._batch
        shapes = (eta.shape, nu.shape)
        if shapes != self._checked_shapes:  # validate each new pair of shapes once per reset
            if eta.shape[-1:] != (6,):
                raise ValueError(f"eta: expected a trailing axis of length 6, got shape {eta.shape}")
            if nu.shape[-1:] != (6,):
                raise ValueError(f"nu: expected a trailing axis of length 6, got shape {nu.shape}")
            try:
                ok = np.broadcast_shapes(batch, eta.shape[:-1], nu.shape[:-1]) == batch
            except ValueError:
                ok = False
            if not ok:
                raise ValueError(
                    f"eta: batch shapes of eta {eta.shape[:-1]} and nu {nu.shape[:-1]} must broadcast to "
                    f"the batch shape {batch} given to reset"
                )
            self._checked_shapes = shapes
        repeated = t == self._t_last
        self._t_last = t
        state_true = (eta, nu)
        y = np.full(batch + (_N_CHANNELS,), np.nan)
        t0 = self._t0
        for s, st, lo, hi, src, off, is_att in self._plan:
            rate = s.rate
            if rate is None:
                if not repeated:
                    self._take_sample_fast(s, st, t, state_true[src], off, is_att)
                    st.k = -1
            else:
                k = math.floor((t - t0) * rate + 1e-9)
                if not repeated and k > st.k:
                    self._take_sample_fast(s, st, t, state_true[src], off, is_att)
                    st.k = k
            y[..., lo:hi] = st.held
        if self.faults:
            fa = np.empty(batch + (len(self.faults),), dtype=bool)
            for i, f in enumerate(self.faults):
                a = np.asarray(f.fault_active(t), dtype=bool)
                if a.shape != () and a.shape != batch:
                    # one onset per run (shape batch + (1, ...)): active on the whole row
                    fits = batch and a.shape[: len(batch)] == batch
                    a = a.reshape(batch + (-1,)).all(axis=-1) if fits else np.broadcast_to(a, batch)
                fa[..., i] = a
        else:
            fa = np.zeros(batch + (0,), dtype=bool)
        return Measurement(y, self._measured, fa)

    def _take_sample(self, s: Sensor, st: _SensorState, t: float, state_true: tuple[np.ndarray, np.ndarray]) -> None:
        src = state_true[0] if s.kind in ("position", "attitude") else state_true[1]
        off = 0 if s.kind in ("position", "dvl") else 3
        self._take_sample_fast(s, st, t, src, off, s.kind == "attitude")

    def _take_sample_fast(
        self, s: Sensor, st: _SensorState, t: float, src: np.ndarray, off: int, is_attitude: bool
    ) -> None:
        # Draw both normal arrays at every sample, in a fixed order: one call of shape
        # (2,) + batch + (3,) gives exactly the white draw then the step draw. A sensor
        # without any noise draws nothing (its stream is its own, so no other value changes).
        rw = s.random_walk
        noiseless = rw is st.b_fixed_for and st.white_off
        if not noiseless:
            z = st.noise.next()
            white = z[0]
            h = t - st.t_sample  # st.t_sample starts at t0, so std(b(t)) = sigma_rw sqrt(t - t0)
            if rw is not st.b_fixed_for:  # otherwise b + 0 * step == b exactly
                st.b = st.b + rw * math.sqrt(max(h, 0.0)) * z[1]
        st.t_sample = t
        if st.faults:
            batch = self._batch
            value = np.empty(batch + (3,))
            value[...] = src[..., off : off + 3]
            for col, f in st.faults:
                out = np.asarray(f.apply(t, value[..., col].copy()), dtype=float)
                if out.shape != () and out.shape != batch:
                    out = np.broadcast_to(out, batch)
                value[..., col] = out
        else:
            value = src[..., off : off + 3]  # broadcast to batch + (3,) by the noise term below
        meas = value + st.b if noiseless else value + s.white_sigma * white + st.b
        if is_attitude:
            meas = _wrap_out_of_range(meas)
        bad = np.isnan(meas)
        st.held = np.where(bad, st.held, meas) if bad.any() else meas
