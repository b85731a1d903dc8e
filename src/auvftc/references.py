"""Reference trajectories and reference models (prefilters).

A reference is a callable ``ref(t) -> RefSample(eta, eta_dot, eta_ddot)`` that
returns the desired pose and its first two time derivatives in the full 6-DOF
inertial coordinates eta = [x, y, z, phi, theta, psi] (NED, SI units, radians;
docs/concepts/frames.md). DOFs that a reference does not drive are zero. All derivatives
are analytic (closed form, spline derivative polynomials, or the prefilter's
own ODE), never finite differences.

Batching (docs/concepts/frames.md): ``t`` is a scalar time, but every parameter may carry
leading batch dimensions, and the outputs have shape ``broadcast(batch, (6,))``.
One reference object can therefore describe hundreds of Monte Carlo runs.

Trajectories of the five studies (method notes in ``docs/methods/``):

* [000] Eq. (40): figure-8 ``x_d = 2 sin(0.5 t)``,
  ``y_d = -2 cos(0.25 t)``, ``psi_d = 0.1 t`` -> :class:`FigureEight` with its
  defaults.
* [001] Eq. (47); the note's
  candidate is [000] Eq. (40) (the :class:`FigureEight` defaults). Its
  placeholder alternative ``x_d = 2 sin(0.2 t)``, ``y_d = 2 sin(0.1 t)``,
  ``psi_d = atan2(y_d', x_d')`` is ``FigureEight(wx=0.2, wy=0.1,
  phase_y=pi/2, heading="tangent")``. [001] Eq. (21) (and [000] §5.5): the
  second-order reference model with ``omega = 3``, ``xi = 0.8`` ->
  :class:`ReferenceModel`. [001] Eq. (42) (Beaver 2 yaw, lost; placeholders)
  -> :class:`SetPoint` (step) and :class:`Sinusoid` (yaw sinusoid).
* [002] §12: ``eta_1 = 0.4 t``, ``eta_2 = 0.4 + 0.4 sin(0.2 t)``,
  ``eta_3 = 0.1 t``, angles zero -> :class:`Sinusoid` with ``rate`` terms.
* [003] §5: ``x_r = 0.6 sin(t/20) + 1.2``, ``y_r = 0.4 cos(t/20) + 1.2``,
  ``z_r = 0.0025 t + 0.5``, angles zero -> :class:`Sinusoid` (the cosine is a
  sine with phase pi/2).
* [004] (81)-(87): the TAG hydrothermal-field survey, a spline
  approach through the note's reconstructed 38-point table (splines in time
  for x and yaw, splines *in x* for y and z, chain rule through ``x(t)``) on
  [0, 120] s, then an encircle of the vent (radius 10 m, pi/20 rad/s, climbing
  0.1 m/s, nose on the vent) to 200 s -> :class:`HydrothermalSurvey` with its
  defaults (table: :data:`HYDROTHERMAL_SURVEY_POINTS`).
"""

from __future__ import annotations

import bisect
from typing import Annotated, Literal, NamedTuple

import numpy as np
import scipy.linalg
from scipy.interpolate import CubicSpline

from auvftc.contracts import Reference  # the contract (re-exported here)
from auvftc.rotations import wrap_angle
from auvftc.parameters import PerRun, is_per_run, number

__all__ = [
    "RefSample",
    "Reference",
    "SetPoint",
    "Sinusoid",
    "FigureEight",
    "Line",
    "Waypoints",
    "HydrothermalSurvey",
    "HYDROTHERMAL_SURVEY_POINTS",
    "ReferenceModel",
]

_NDOF = 6


class RefSample(NamedTuple):
    """Desired pose and its derivatives, each an array of shape ``(..., 6)``.

    Attributes
    ----------
    eta : ndarray
        Desired pose eta_d = [x, y, z, phi, theta, psi] (m, rad).
    eta_dot : ndarray
        First time derivative of ``eta`` (m/s, rad/s).
    eta_ddot : ndarray
        Second time derivative of ``eta`` (m/s^2, rad/s^2).
    """

    eta: np.ndarray
    eta_dot: np.ndarray
    eta_ddot: np.ndarray


# --------------------------------------------------------------------------
# helpers
# --------------------------------------------------------------------------


def _as_float_array(name: str, value: object) -> np.ndarray:
    """A finite numeric array (a copy) (`auvftc.parameters.number`)."""
    return np.array(number(name, value), dtype=float)


def _dof_param(name: str, value: object, *, allow_scalar: bool = False) -> np.ndarray:
    """Validate a per-DOF parameter with trailing axis 6 (leading dims = batch).

    With ``allow_scalar`` a scalar, or a trailing axis of length 1, is also
    accepted (the same value for every DOF).
    """
    a = _as_float_array(name, value)
    if a.ndim == 0:
        if not allow_scalar:
            raise ValueError(f"{name}: expected a trailing axis of length 6, got a scalar")
    elif a.shape[-1] != _NDOF and not (allow_scalar and a.shape[-1] == 1):
        raise ValueError(f"{name}: expected a trailing axis of length 6, got shape {a.shape}")
    a.setflags(write=False)
    return a


def _scalar_param(name: str, value: object) -> np.ndarray:
    """Validate a scalar parameter that may carry batch dimensions."""
    a = _as_float_array(name, value)
    a.setflags(write=False)
    return a


def _broadcast_shape(name: str, *arrays: np.ndarray) -> tuple[int, ...]:
    try:
        return np.broadcast_shapes(*(a.shape for a in arrays))
    except ValueError:
        shapes = ", ".join(str(a.shape) for a in arrays)
        raise ValueError(f"{name}: batch shapes do not broadcast: {shapes}") from None


# --------------------------------------------------------------------------
# cubic pieces (splines), evaluated as scipy's PPoly evaluates them
# --------------------------------------------------------------------------


def _cubic_terms(c3, c2, c1, c0, s):
    """Value, first and second derivative of c3 s³ + c2 s² + c1 s + c0 (numbers or arrays, elementwise).

    The floating-point operations of scipy's ``evaluate_poly1`` in its order
    (``res = res + c[k] * s**(k-nu) * prefactor``, powers of s built by repeated
    products), so the results are bit-identical to ``spline(x, nu)``.
    """
    ss = s * s
    f0 = (((0.0 + c0) + c1 * s) + c2 * ss) + c3 * (ss * s)
    f1 = ((0.0 + c1) + (c2 * s) * 2.0) + (c3 * ss) * 3.0
    f2 = (0.0 + c2 * 2.0) + (c3 * s) * 6.0
    return f0, f1, f2


def _piece(knots: np.ndarray, x) -> np.ndarray:
    """Index of the piece of x for breakpoints ``knots`` (..., m+1), as scipy's PPoly finds it.

    ``knots[i] <= x < knots[i+1]``, the last piece closed and the end pieces extended
    (extrapolation); shape ``broadcast(x, knots[..., 0])``. Leading dims are batch dims.
    """
    m = knots.shape[-1] - 1
    return np.clip(np.sum(knots <= np.asarray(x)[..., None], axis=-1) - 1, 0, m - 1)


def _take(a: np.ndarray, i: np.ndarray, axis: int) -> np.ndarray:
    """a at index i along the negative `axis`, i broadcast against the (batch) dims before that axis."""
    nd = a.ndim + axis
    lead = np.broadcast_shapes(np.shape(i), a.shape[:nd])
    a = np.broadcast_to(a, lead + a.shape[nd:])
    idx = np.broadcast_to(i, lead).reshape(lead + (1,) * -axis)
    return np.take_along_axis(a, idx, axis=axis).squeeze(axis)


# --------------------------------------------------------------------------
# trajectories
# --------------------------------------------------------------------------


class SetPoint:
    """Constant desired pose: eta_d(t) = eta, eta_d' = eta_d'' = 0.

    Used for regulation tasks, e.g. the yaw step of [001] Eq. (42) (placeholder
    value).

    Parameters
    ----------
    eta : array_like, shape (..., 6)
        The set-point; leading dimensions are batch dimensions.
    """

    def __init__(self, eta: Annotated[list[float] | np.ndarray, PerRun()]) -> None:
        self.eta = _dof_param("eta", eta)

    def __call__(self, t: float) -> RefSample:
        float(t)
        zero = np.zeros(self.eta.shape)
        return RefSample(self.eta.copy(), zero, zero.copy())

    def __repr__(self) -> str:
        return f"SetPoint(eta={self.eta.tolist()})"


class Sinusoid:
    """Per-DOF sinusoid plus ramp.

    eta_i(t)    = offset_i + rate_i t + amplitude_i sin(omega_i t + phase_i)
    eta_i'(t)   = rate_i + amplitude_i omega_i cos(omega_i t + phase_i)
    eta_i''(t)  = -amplitude_i omega_i^2 sin(omega_i t + phase_i)

    Covers the trajectories of [002] §12 (``offset=[0, 0.4, 0, 0, 0, 0]``,
    ``rate=[0.4, 0, 0.1, 0, 0, 0]``, ``amplitude=[0, 0.4, 0, 0, 0, 0]``,
    ``omega=[0, 0.2, 0, 0, 0, 0]``) and [003] §5 (``offset=[1.2, 1.2, 0.5, 0,
    0, 0]``, ``rate=[0, 0, 0.0025, 0, 0, 0]``, ``amplitude=[0.6, 0.4, 0, 0, 0,
    0]``, ``omega=[1/20, 1/20, 0, 0, 0, 0]``, ``phase=[0, pi/2, 0, 0, 0, 0]``),
    and the yaw sinusoid placeholder of [001] Eq. (42).

    Parameters
    ----------
    offset, amplitude, omega, phase, rate : array_like, shape (..., 6), optional
        Per-DOF constants (m or rad; rad/s for ``omega``; m/s or rad/s for
        ``rate``); default zeros. Leading dimensions are batch dimensions and
        must broadcast together. ``omega`` must be >= 0.
    """

    def __init__(
        self,
        offset: Annotated[list[float] | np.ndarray | None, PerRun()] = None,
        amplitude: Annotated[list[float] | np.ndarray | None, PerRun()] = None,
        omega: Annotated[list[float] | np.ndarray | None, PerRun()] = None,
        phase: Annotated[list[float] | np.ndarray | None, PerRun()] = None,
        rate: Annotated[list[float] | np.ndarray | None, PerRun()] = None,
    ) -> None:
        zeros = [0.0] * _NDOF
        self.offset = _dof_param("offset", zeros if offset is None else offset)
        self.amplitude = _dof_param("amplitude", zeros if amplitude is None else amplitude)
        self.omega = _dof_param("omega", zeros if omega is None else omega)
        self.phase = _dof_param("phase", zeros if phase is None else phase)
        self.rate = _dof_param("rate", zeros if rate is None else rate)
        if np.any(self.omega < 0):
            raise ValueError("omega: frequencies must be >= 0")
        _broadcast_shape("Sinusoid", self.offset, self.amplitude, self.omega, self.phase, self.rate)

    def __call__(self, t: float) -> RefSample:
        t = float(t)
        arg = self.omega * t + self.phase
        s, c = np.sin(arg), np.cos(arg)
        eta = self.offset + self.rate * t + self.amplitude * s
        eta_dot = self.rate + self.amplitude * self.omega * c
        eta_ddot = -self.amplitude * self.omega**2 * s
        shape = eta.shape  # eta involves every parameter: their broadcast shape (batch..., 6)
        return RefSample(
            eta,
            np.broadcast_to(eta_dot, shape).copy(),
            np.broadcast_to(eta_ddot, shape).copy(),
        )


class Line:
    """Straight line at constant velocity: eta_d(t) = start + velocity (t - t0).

    eta_d' = velocity, eta_d'' = 0. Defined for all t (also t < t0).

    Parameters
    ----------
    start : array_like, shape (..., 6)
        Pose at ``t = t0``.
    velocity : array_like, shape (..., 6)
        Constant rate of every DOF (m/s, rad/s).
    t0 : float, optional
        Time at which the line passes through ``start`` (default 0).
    """

    def __init__(
        self,
        start: Annotated[list[float] | np.ndarray, PerRun()],
        velocity: Annotated[list[float] | np.ndarray, PerRun()],
        t0: Annotated[float, PerRun()] = 0.0,
    ) -> None:
        self.start = _dof_param("start", start)
        self.velocity = _dof_param("velocity", velocity)
        self.t0 = number("t0", t0)
        _broadcast_shape("Line", self.start, self.velocity)

    def __call__(self, t: float) -> RefSample:
        t = float(t)
        eta = self.start + self.velocity * (t - self.t0)
        shape = eta.shape  # broadcast(start, velocity, t0): (batch..., 6)
        return RefSample(eta, np.broadcast_to(self.velocity, shape).copy(), np.zeros(shape))


class FigureEight:
    """Horizontal-plane figure-8 (1:2 Lissajous curve) with a yaw law.

    x_d(t) = x0 + ax sin(wx t + phase_x)
    y_d(t) = y0 - ay cos(wy t + phase_y)
    z_d(t) = z0,  phi_d = theta_d = 0
    psi_d(t) = yaw0 + yaw_rate t                    (heading="rate")
    psi_d(t) = wrap(yaw0 + atan2(y_d', x_d'))       (heading="tangent")

    The defaults are [000] Eq. (40): ``x_d = 2 sin(0.5 t)``,
    ``y_d = -2 cos(0.25 t)``, ``psi_d = 0.1 t``; this is also the note's
    candidate for the lost [001] Eq. (47). The [001] placeholder
    alternative starting at the origin, ``x_d = 2 sin(0.2 t)``,
    ``y_d = 2 sin(0.1 t)``, ``psi_d = atan2(y_d', x_d')``, is
    ``FigureEight(wx=0.2, wy=0.1, phase_y=pi/2, heading="tangent")``.
    The curve is closed with period 2 pi / gcd(wx, wy) (8 pi for the defaults)
    and is a figure-8 when wx = 2 wy.

    With ``heading="tangent"`` the analytic yaw derivatives are
    psi' = (x'y'' - y'x'') / (x'^2 + y'^2) and
    psi'' = [(x'y''' - y'x''')(x'^2 + y'^2) - 2 (x'y'' - y'x'')(x'x'' + y'y'')]
    / (x'^2 + y'^2)^2; psi is wrapped to [-pi, pi) (so it may jump by 2 pi;
    use wrapped heading errors), and it is undefined (nan) where the
    horizontal speed is zero.

    Parameters
    ----------
    ax, ay : float or array_like, optional
        Amplitudes in x and y (m). Defaults 2.0, 2.0.
    wx, wy : float or array_like, optional
        Angular frequencies (rad/s), >= 0. Defaults 0.5, 0.25.
    yaw_rate : float or array_like, optional
        Yaw rate for ``heading="rate"`` (rad/s). Default 0.1.
    x0, y0, z0 : float or array_like, optional
        Centre offsets and constant depth (m). Default 0.
    yaw0 : float or array_like, optional
        Yaw offset (rad). Default 0.
    phase_x, phase_y : float or array_like, optional
        Phases of the x and y terms (rad). Default 0.
    heading : {"rate", "tangent"}, optional
        Yaw law. Default "rate".

    All numeric parameters may carry the same (broadcastable) batch shape;
    the outputs then have shape ``batch + (6,)``.
    """


    def __init__(
        self,
        ax: Annotated[float | np.ndarray, PerRun(0)] = 2.0,
        ay: Annotated[float | np.ndarray, PerRun(0)] = 2.0,
        wx: Annotated[float | np.ndarray, PerRun(0)] = 0.5,
        wy: Annotated[float | np.ndarray, PerRun(0)] = 0.25,
        yaw_rate: Annotated[float | np.ndarray, PerRun(0)] = 0.1,
        x0: Annotated[float | np.ndarray, PerRun(0)] = 0.0,
        y0: Annotated[float | np.ndarray, PerRun(0)] = 0.0,
        z0: Annotated[float | np.ndarray, PerRun(0)] = 0.0,
        yaw0: Annotated[float | np.ndarray, PerRun(0)] = 0.0,
        phase_x: Annotated[float | np.ndarray, PerRun(0)] = 0.0,
        phase_y: Annotated[float | np.ndarray, PerRun(0)] = 0.0,
        heading: Literal["rate", "tangent"] = "rate",
    ) -> None:
        self.ax = _scalar_param("ax", ax)
        self.ay = _scalar_param("ay", ay)
        self.wx = _scalar_param("wx", wx)
        self.wy = _scalar_param("wy", wy)
        self.yaw_rate = _scalar_param("yaw_rate", yaw_rate)
        self.x0 = _scalar_param("x0", x0)
        self.y0 = _scalar_param("y0", y0)
        self.z0 = _scalar_param("z0", z0)
        self.yaw0 = _scalar_param("yaw0", yaw0)
        self.phase_x = _scalar_param("phase_x", phase_x)
        self.phase_y = _scalar_param("phase_y", phase_y)
        if np.any(self.wx < 0):
            raise ValueError("wx: frequency must be >= 0")
        if np.any(self.wy < 0):
            raise ValueError("wy: frequency must be >= 0")
        if heading not in ("rate", "tangent"):
            raise ValueError(f"heading: must be 'rate' or 'tangent', got {heading!r}")
        self.heading = heading
        _broadcast_shape(
            "FigureEight",
            self.ax, self.ay, self.wx, self.wy, self.yaw_rate, self.x0, self.y0,
            self.z0, self.yaw0, self.phase_x, self.phase_y,
        )

    def __call__(self, t: float) -> RefSample:
        t = float(t)
        ax, ay, wx, wy = self.ax, self.ay, self.wx, self.wy
        sx, cx = np.sin(wx * t + self.phase_x), np.cos(wx * t + self.phase_x)
        sy, cy = np.sin(wy * t + self.phase_y), np.cos(wy * t + self.phase_y)
        x = self.x0 + ax * sx
        xd = ax * wx * cx
        xdd = -ax * wx**2 * sx
        y = self.y0 - ay * cy
        yd = ay * wy * sy
        ydd = ay * wy**2 * cy
        if self.heading == "rate":
            psi = self.yaw0 + self.yaw_rate * t
            psid = self.yaw_rate
            psidd = 0.0
        else:
            xddd = -ax * wx**3 * cx
            yddd = -ay * wy**3 * sy
            speed2 = xd**2 + yd**2
            cross = xd * ydd - yd * xdd
            with np.errstate(divide="ignore", invalid="ignore"):
                psi = np.where(speed2 > 0, wrap_angle(self.yaw0 + np.arctan2(yd, xd)), np.nan)
                psid = cross / speed2
                psidd = ((xd * yddd - yd * xddd) * speed2 - 2.0 * cross * (xd * xdd + yd * ydd)) / speed2**2
        # the batch shape of the outputs: that of every parameter, broadcast
        batch = np.broadcast_shapes(np.shape(x), np.shape(y), self.z0.shape, np.shape(psi), np.shape(psid))
        shape = batch + (_NDOF,)
        eta = np.zeros(shape)
        eta_dot = np.zeros(shape)
        eta_ddot = np.zeros(shape)
        eta[..., 0], eta_dot[..., 0], eta_ddot[..., 0] = x, xd, xdd
        eta[..., 1], eta_dot[..., 1], eta_ddot[..., 1] = y, yd, ydd
        eta[..., 2] = self.z0
        eta[..., 5], eta_dot[..., 5], eta_ddot[..., 5] = psi, psid, psidd
        return RefSample(eta, eta_dot, eta_ddot)


class Waypoints:
    """Cubic spline through timed waypoints (scipy ``CubicSpline``).

    eta_d(t) = S(t) for times[0] <= t <= times[-1], where S is the C2 cubic
    spline with S(times[j]) = points[j]; eta_d' = S'(t), eta_d'' = S''(t) from
    the spline's derivative polynomials. Before ``times[0]`` the first point is
    held, after ``times[-1]`` the last point is held, with zero rates. With the
    default ``bc_type="clamped"`` (zero end velocities) the velocity is
    continuous at both ends; the acceleration generally is not.

    Parameters
    ----------
    times : sequence of float, shape (N,)
        Waypoint times (s), strictly increasing, N >= 2.
    points : array_like, shape (N, ..., 6)
        Waypoints; ``points[j]`` is reached at ``times[j]``. Dimensions between
        the first and the last are batch dimensions.
    bc_type : str or tuple, optional
        Boundary condition passed to ``scipy.interpolate.CubicSpline``
        ("clamped", "natural", "not-a-knot", or ``((order, value), (order,
        value))`` with values of shape ``(..., 6)``). Default "clamped".

    Per-run waypoints (`auvftc.parameters`: times (B, N), points (B, N, 6)) give one spline
    per run; each run then follows its own spline and holds its own end points.
    """

    def __init__(
        self,
        times: Annotated[list[float] | np.ndarray, PerRun()],
        points: Annotated[list[list[float]] | np.ndarray, PerRun()],
        bc_type: str | tuple = "clamped",
    ) -> None:
        if is_per_run(times):  # one spline per run, from each run's own times
            pts = np.asarray(points, dtype=float)
            pts = pts if is_per_run(points) else np.broadcast_to(pts, (len(times),) + pts.shape)
            runs = [Waypoints(list(tr), pr, bc_type) for tr, pr in zip(np.asarray(times), pts)]
            self.times = np.stack([r.times for r in runs])  # (B, N)
            self.points = np.stack([r.points for r in runs])  # (B, N, 6)
            self.bc_type = bc_type
            self._coef = np.stack([r._coef for r in runs])  # (B, N-1, 4, 6)
            self._first, self._last = np.stack([r._first for r in runs]), np.stack([r._last for r in runs])
            return
        if is_per_run(points):  # one set of times: the runs' points as batch dims of one spline, (N, B, 6)
            points = np.moveaxis(np.asarray(points, dtype=float), 0, 1)
        times_a = _as_float_array("times", times)
        if times_a.ndim != 1:
            raise ValueError(f"times: must be one-dimensional, got shape {times_a.shape}")
        if times_a.size < 2:
            raise ValueError(f"times: need at least 2 waypoints, got {times_a.size}")
        if np.any(np.diff(times_a) <= 0):
            raise ValueError("times: must be strictly increasing")
        try:
            points_a = np.array(points, dtype=float)
        except (TypeError, ValueError):
            raise ValueError("points: each waypoint must be a sequence of 6 numbers (all the same shape)") from None
        if points_a.ndim < 2 or points_a.shape[-1] != _NDOF:
            raise ValueError(f"points: each waypoint must have length 6, got array of shape {points_a.shape}")
        if points_a.shape[0] != times_a.size:
            raise ValueError(
                f"points: need one waypoint per time, got {points_a.shape[0]} points for {times_a.size} times"
            )
        if not np.all(np.isfinite(points_a)):
            raise ValueError("points: must be finite")
        try:
            spline = CubicSpline(times_a, points_a, axis=0, bc_type=bc_type, extrapolate=False)
        except ValueError as exc:
            raise ValueError(f"bc_type: invalid boundary condition {bc_type!r} ({exc})") from None
        times_a.setflags(write=False)
        points_a.setflags(write=False)
        self.times = times_a
        self.points = points_a
        self.bc_type = bc_type
        # batch-first: the spline's pieces (..., N-1, 4, 6) (highest degree first) and the held end points (..., 6)
        coef = np.ascontiguousarray(np.moveaxis(spline.c, (0, 1), (-2, -3)))
        coef.setflags(write=False)
        self._coef = coef
        self._first, self._last = points_a[0], points_a[-1]

    @staticmethod
    def _pieces(c: np.ndarray, s) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """S, S', S'' from the coefficients c (..., 4, 6) of the current piece at s = t − t_i."""
        return _cubic_terms(c[..., 0, :], c[..., 1, :], c[..., 2, :], c[..., 3, :], s)

    def __call__(self, t: float) -> RefSample:
        t = float(t)
        ts = self.times
        if ts.ndim == 1:  # one set of times (a single run, or a batch of waypoint sets)
            if t < ts[0] or t > ts[-1]:
                p = self._first if t < ts[0] else self._last
                zero = np.zeros(p.shape)
                return RefSample(p.copy(), zero, zero.copy())
            i = min(int(np.searchsorted(ts, t, side="right")) - 1, ts.size - 2)
            return RefSample(*self._pieces(self._coef[..., i, :, :], t - ts[i]))
        # per-run times: times (B, N), pieces (B, N-1, 4, 6)
        i = _piece(ts, t)
        eta, eta_dot, eta_ddot = self._pieces(_take(self._coef, i, -3), (t - _take(ts, i, -1))[..., None])
        before, after = t < ts[..., :1], t > ts[..., -1:]
        hold = before | after
        eta = np.where(before, self._first, np.where(after, self._last, eta))
        return RefSample(eta, np.where(hold, 0.0, eta_dot), np.where(hold, 0.0, eta_ddot))


# --------------------------------------------------------------------------
# [004] hydrothermal-field survey
# --------------------------------------------------------------------------

# [004] "Reconstruction of the 38 points" [recon]: a synthetic table.
# The seed gives only the start P_1 = (125.623, 0, 35.729) m, the end point
# P_335 = (210.54724, 9.00057, 60.3737) m (= P_38 here), the vent
# (x_c, y_c) = (210.54724, 19.00057) m and the character of the path; the other
# 36 points, every T_j (T_38 = 120 s) and every Yaw_j are the note's
# reconstruction. Copied exactly as tabulated ("The table is
# authoritative"). Z_j is the paper's up-positive z, unchanged.
# Columns: T_j (s), X_j (m), Y_j (m), Z_j (m), Yaw_j (rad); the comment is j.
HYDROTHERMAL_SURVEY_POINTS: tuple[tuple[float, float, float, float, float], ...] = (
    (0.00, 125.62300, 0.00000, 35.7290, 0.000000),  # 1
    (2.02, 126.41200, 0.00500, 35.7420, 0.012429),  # 2
    (8.27, 129.50000, 0.11500, 36.5650, 0.058227),  # 3
    (13.25, 132.60000, 0.36100, 38.3360, 0.098918),  # 4
    (18.50, 135.70000, 0.72100, 40.5710, 0.130446),  # 5
    (23.74, 138.80000, 1.16400, 42.7870, 0.151912),  # 6
    (28.77, 142.00000, 1.67500, 44.5410, 0.162492),  # 7
    (33.24, 145.15300, 2.19300, 45.2290, 0.161690),  # 8
    (36.78, 147.70000, 2.60000, 45.5060, 0.154107),  # 9
    (40.26, 150.20000, 2.97300, 45.2190, 0.141464),  # 10
    (43.72, 152.70000, 3.30900, 45.4800, 0.125143),  # 11
    (47.23, 155.20000, 3.60100, 45.9900, 0.107567),  # 12
    (50.67, 157.70000, 3.84900, 45.7860, 0.090022),  # 13
    (54.10, 160.20000, 4.05300, 45.8130, 0.073220),  # 14
    (56.05, 161.60000, 4.15000, 46.0850, 0.065446),  # 15
    (57.76, 162.74700, 4.22200, 45.6000, 0.059972),  # 16
    (61.36, 164.20000, 4.30500, 43.4000, 0.054634),  # 17
    (64.44, 166.41700, 4.42000, 43.0000, 0.049171),  # 18
    (67.87, 168.90000, 4.53900, 43.3040, 0.048124),  # 19
    (71.39, 171.40000, 4.66500, 43.9300, 0.053061),  # 20
    (74.88, 173.90000, 4.80800, 44.4320, 0.133671),  # 21
    (78.43, 176.40000, 4.98000, 45.1130, 0.331499),  # 22
    (83.46, 178.90000, 5.19100, 47.8070, 0.700725),  # 23
    (87.60, 181.40000, 5.44600, 49.5000, 0.996846),  # 24
    (91.09, 183.90000, 5.74700, 49.9290, 1.179639),  # 25
    (94.83, 186.40000, 6.09000, 50.9930, 1.256637),  # 26
    (98.76, 188.90000, 6.46800, 52.3630, 1.256637),  # 27
    (102.51, 191.40000, 6.87000, 53.7060, 1.256637),  # 28
    (105.73, 193.90000, 7.28200, 54.6910, 1.256637),  # 29
    (108.02, 196.00000, 7.62200, 55.0000, 1.256637),  # 30
    (110.32, 198.00000, 7.93200, 56.3120, 1.256637),  # 31
    (112.30, 200.00000, 8.21700, 57.4420, 1.256637),  # 32
    (114.04, 202.00000, 8.47000, 58.3880, 1.256637),  # 33
    (115.60, 204.00000, 8.68100, 59.1520, 1.256637),  # 34
    (117.03, 206.00000, 8.84300, 59.7330, 1.277468),  # 35
    (118.23, 207.80000, 8.94200, 60.1000, 1.354280),  # 36
    (119.21, 209.30000, 8.98800, 60.2920, 1.458958),  # 37
    (120.00, 210.54724, 9.00057, 60.3737, 1.570796),  # 38
)


class _CubicEval:
    """Scalar value, first and second derivative of a 1-D cubic ``PPoly`` (e.g. a ``CubicSpline``).

    Bit-identical to ``float(spline(x, nu))`` for nu = 0, 1, 2 with extrapolation: the same
    interval (``x[i] <= xv < x[i+1]``, the last interval closed, the end intervals
    extended) and, in that interval, the same floating-point operations in the same order
    as scipy's ``evaluate_poly1`` (``res = res + c[k] * s**(k-nu) * prefactor``, powers of
    s built by repeated products). It only avoids the per-call array overhead.

    The same numbers for an array of points (one per run) come from `at`, which reads the
    breakpoints ``knots`` (..., m+1) and pieces ``coef`` (..., m, 4); leading dims are those
    of a batch where every run has its own spline (`stacked`).
    """

    @classmethod
    def stacked(cls, evals: list["_CubicEval"]) -> "_CubicEval":
        """One evaluator for B splines with the same number of pieces (knots (B, m+1), coef (B, m, 4))."""
        out = cls.__new__(cls)
        out.spline, out.x, out.c, out.last = None, None, None, evals[0].last
        out.knots = np.stack([e.knots for e in evals])
        out.coef = np.stack([e.coef for e in evals])
        return out

    def __init__(self, spline: CubicSpline) -> None:
        if spline.c.ndim != 2 or spline.c.shape[0] != 4:
            raise ValueError("expected a 1-D cubic spline")
        self.spline = spline
        self.x = [float(v) for v in spline.x]
        self.c = [tuple(float(v) for v in spline.c[:, i]) for i in range(spline.c.shape[1])]
        self.last = len(self.x) - 2
        self.knots = np.array(spline.x, dtype=float)
        self.coef = np.ascontiguousarray(spline.c.T, dtype=float)  # (m, 4), highest degree first

    def __call__(self, xv: float) -> tuple[float, float, float]:
        if not isinstance(xv, float) or self.coef.ndim > 2:  # arrays, or a batch of splines
            return self.at(xv)
        if xv != xv:  # NaN: scipy's own handling
            return tuple(float(self.spline(xv, nu)) for nu in range(3))  # type: ignore[return-value]
        i = bisect.bisect_right(self.x, xv) - 1
        if i < 0:
            i = 0
        elif i > self.last:
            i = self.last
        s = xv - self.x[i]
        c3, c2, c1, c0 = self.c[i]  # highest degree first, as in PPoly.c
        return _cubic_terms(c3, c2, c1, c0, s)

    def at(self, xv) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Value, first and second derivative at xv (...) (broadcast with the batch dims of the spline)."""
        i = _piece(self.knots, xv)
        c = _take(self.coef, i, -2)
        return _cubic_terms(c[..., 0], c[..., 1], c[..., 2], c[..., 3], xv - _take(self.knots, i, -1))


class HydrothermalSurvey:
    """[004] TAG hydrothermal-field survey: spline approach, then encircle the vent.

    **Approach**, T_1 <= t < T_N ([004] (81)-(85); N = 38 points
    P_j = (X_j, Y_j, Z_j) @ T_j with yaw Yaw_j, default
    :data:`HYDROTHERMAL_SURVEY_POINTS`, T_1 = 0, T_38 = 120 s)::

        x_d(t)   = Sx(t),          Sx   = CubicSpline(T, X)     (82) [seed]
        y_d(t)   = Sy(x_d(t)),     Sy   = CubicSpline(X, Y)     (82) [seed]
        z_d(t)   = Sz(x_d(t)),     Sz   = CubicSpline(X, Z)     (82) [seed]
        psi_d(t) = Spsi(t),        Spsi = CubicSpline(T, Yaw)   (85) [seed]
        phi_d = theta_d = 0                                     (84) [seed]

    y and z are splines *in x*, evaluated at x_d(t) (the seed's MATLAB argument
    order is read as spline(T, X, t), spline(X, Y, x), spline(X, Z, x)
    [recon]); their time derivatives follow from the chain rule [recon]::

        y_d'  = Sy'(x) x_d',   y_d'' = Sy''(x) x_d'^2 + Sy'(x) x_d''   (same for z)

    Spline end conditions [recon], written with the encircle
    parameters so that the junction stays C1 for any of them (the note's
    numbers are the defaults): Sx clamped, x_d'(T_1) = 0 (start from rest) and
    x_d'(T_N) = encircle_rate * radius (= pi/2); Sy not-a-knot at X_1 and
    clamped Sy'(X_N) = 0; Sz not-a-knot at X_1 and clamped
    Sz'(X_N) = climb_rate / (encircle_rate * radius) (= 0.0636620); Spsi
    clamped, psi_d'(T_1) = 0 and psi_d'(T_N) = encircle_rate (= pi/20).

    **Encircle**, t >= T_N, local time tau = t - T_N ((86)-(87) as
    reconstructed in  [recon]: the printed (86) disagrees with P_335
    and reverses x_d' at the junction)::

        x_d = x_c + r sin(w tau),   y_d = y_c - r cos(w tau),   z_d = Z_N + c tau
        psi_d = Yaw_N + w tau,      phi_d = theta_d = 0

    with r = ``radius``, w = ``encircle_rate``, c = ``climb_rate`` and the vent
    centre (x_c, y_c) = (X_N, Y_N + r), so that the circle starts at P_N moving
    along +x. The defaults give the note's (x_c, y_c) = (210.54724, 19.00057) m
    [seed], radius 10 m, one lap per 40 s at the tangential speed
    r w = pi/2 = 1.571 m/s, and a climb of 0.1 m/s from 60.3737 m. The nose
    points at the vent, psi_d = atan2(y_c - y_d, x_c - x_d) ((87), whose four
    arcsin cases are this atan2 [recon]), here unwrapped. The note writes
    psi_d = pi/2 + pi tau/20; the table's Yaw_38 = 1.570796 is pi/2 rounded
    (3.3e-7 rad below it), and the encircle starts from Yaw_N so that eta_d is
    exactly continuous.

    **Continuity.** On (T_1, T_N) the approach is C2 (cubic splines, and C2
    splines in x composed with the C2 x_d(t)). At T_N eta_d and eta_d' are
    continuous (the seed's "boundary conditions are guaranteed" at P_38) but
    eta_d'' is not, as in the paper: the reference is only C1 there. Before
    T_1 the start pose (P_1, Yaw_1) is held with zero rates, also C1 at T_1
    (every rate vanishes there; eta_d'' jumps). The note defines the reference
    on [T_1, t_final] = [0, 200] s (two full laps, rising 8 m);
    after ``t_final`` the encircle is continued unchanged (a choice, so that a
    run past ``t_final`` sees no velocity jump).

    **Conventions.** eta_d[2] is the paper's up-positive z,
    kept unchanged rather than converted to NED depth. psi_d is not wrapped
    (it reaches pi/2 + 4 pi at 200 s); use wrapped heading errors. The
    reference is not batched: the outputs have shape (6,). All derivatives are
    analytic (spline derivative polynomials and closed forms).

    Parameters
    ----------
    points : array_like, shape (N, 5), optional
        Rows (T_j, X_j, Y_j, Z_j, Yaw_j) in s, m, m, m, rad. Default
        :data:`HYDROTHERMAL_SURVEY_POINTS`. N >= 4; T and X
        strictly increasing, and x_d(t) must not decrease on [T_1, T_N].
    radius : float, optional
        Encircle radius r around the vent (m), > 0. Default 10.0.
    encircle_rate : float, optional
        Angular rate w of the encircle (rad/s), > 0; it is also the yaw rate.
        Default pi/20 (one lap per 40 s).
    climb_rate : float, optional
        Rate c of z_d during the encircle (m/s, up-positive). Default 0.1.
    t_final : float, optional
        End of the survey (s), >= T_N; sets :attr:`duration` and :attr:`laps`
        only. Default 200.0.

    Attributes
    ----------
    vent_xy : ndarray, shape (2,)
        Encircle centre (x_c, y_c) (m).
    t_encircle : float
        Start of the encircle, T_N (s).
    duration : float
        t_final - T_1 (s).
    laps : float
        Number of laps flown by ``t_final``.

    Per-run parameters (`auvftc.parameters`: numbers (B,), points (B, N, 5)) give one survey
    per run, built alone and held as (B, ...) arrays; the outputs are then (B, 6), each run's
    own survey.
    """

    _PER_RUN = ("radius", "encircle_rate", "climb_rate", "t_final", "points", "t_encircle", "vent_xy",
                "duration", "laps", "_start", "_end", "_t_start")

    def __init__(
        self,
        points: Annotated[list[list[float]] | np.ndarray | None, PerRun()] = None,
        radius: Annotated[float, PerRun(0)] = 10.0,
        encircle_rate: Annotated[float, PerRun(0)] = np.pi / 20.0,
        climb_rate: Annotated[float, PerRun(0)] = 0.1,
        t_final: Annotated[float, PerRun(0)] = 200.0,
    ) -> None:
        args = {"points": points, "radius": radius, "encircle_rate": encircle_rate, "climb_rate": climb_rate, "t_final": t_final}
        per_run = [k for k, v in args.items() if is_per_run(v)]
        if per_run:  # each run's survey alone, then its numbers stacked run by run
            B = len(args[per_run[0]])
            runs = [HydrothermalSurvey(**{k: (np.asarray(v)[i] if k in per_run else v) for k, v in args.items()}) for i in range(B)]
            for name in self._PER_RUN:
                setattr(self, name, np.stack([np.asarray(getattr(r, name), dtype=float) for r in runs]))
            self.points.setflags(write=False)
            self._eval = tuple(_CubicEval.stacked([r._eval[k] for r in runs]) for k in range(4))
            return
        pts = _as_float_array("points", HYDROTHERMAL_SURVEY_POINTS if points is None else points)
        if pts.ndim != 2 or pts.shape[1] != 5:
            raise ValueError(
                f"points: expected shape (N, 5) with rows (T, X, Y, Z, Yaw), got shape {pts.shape}"
            )
        if pts.shape[0] < 4:
            raise ValueError(f"points: need at least 4 points, got {pts.shape[0]}")
        T, X, Y, Z, W = pts.T
        if np.any(np.diff(T) <= 0):
            raise ValueError("points: times T must be strictly increasing")
        if np.any(np.diff(X) <= 0):
            raise ValueError("points: X must be strictly increasing (y and z are splines in x)")
        for name, value in (("radius", radius), ("encircle_rate", encircle_rate),
                            ("climb_rate", climb_rate), ("t_final", t_final)):
            if not np.isfinite(value):
                raise ValueError(f"{name}: must be finite, got {value!r}")
        if radius <= 0:
            raise ValueError(f"radius: must be > 0, got {radius!r}")
        if encircle_rate <= 0:
            raise ValueError(f"encircle_rate: must be > 0, got {encircle_rate!r}")
        if t_final < T[-1]:
            raise ValueError(f"t_final: must be >= the last point time {T[-1]}, got {t_final!r}")
        self.radius = float(radius)
        self.encircle_rate = float(encircle_rate)
        self.climb_rate = float(climb_rate)
        self.t_final = float(t_final)
        speed = self.radius * self.encircle_rate  # tangential speed = x_d'(T_N)

        self._sx = CubicSpline(T, X, bc_type=((1, 0.0), (1, speed)))
        self._sy = CubicSpline(X, Y, bc_type=("not-a-knot", (1, 0.0)))
        self._sz = CubicSpline(X, Z, bc_type=("not-a-knot", (1, self.climb_rate / speed)))
        self._spsi = CubicSpline(T, W, bc_type=((1, 0.0), (1, self.encircle_rate)))
        if self._min_x_rate() < -1e-9 * speed:
            raise ValueError(
                "points: x_d(t) = CubicSpline(T, X) decreases somewhere; space T and X more evenly"
            )

        pts.setflags(write=False)
        self.points = pts
        self.t_encircle = float(T[-1])
        self.vent_xy = np.array([X[-1], Y[-1] + self.radius])
        self.vent_xy.setflags(write=False)
        self.duration = self.t_final - float(T[0])
        self.laps = self.encircle_rate * (self.t_final - self.t_encircle) / (2.0 * np.pi)
        self._start = np.array([X[0], Y[0], Z[0], 0.0, 0.0, W[0]])
        self._end = np.array([X[-1], Y[-1], Z[-1], 0.0, 0.0, W[-1]])
        self._t_start = float(self._sx.x[0])
        self._eval = tuple(_CubicEval(sp) for sp in (self._sx, self._sy, self._sz, self._spsi))

    def _per_run(self, t: float) -> RefSample:
        """The samples of the B surveys of a merged batch, (B, 6): every phase evaluated, then chosen per run.

        The same operations as the single-survey branches of `__call__`, on arrays.
        """
        ex, ey, ez, epsi = self._eval
        x, xd, xdd = ex.at(t)
        fy, fy1, fy2 = ey.at(x)
        fz, fz1, fz2 = ez.at(x)
        p, pd, pdd = epsi.at(t)
        r, w, climb = self.radius, self.encircle_rate, self.climb_rate
        tau = t - self.t_encircle
        s, c = np.sin(w * tau), np.cos(w * tau)
        end = self._end
        batch = np.broadcast_shapes(np.shape(x), np.shape(fy), np.shape(fz), np.shape(p), np.shape(s), np.shape(r),
                                    np.shape(climb), end.shape[:-1], self._start.shape[:-1])

        def six(x_, y_, z_, psi_):
            out = np.zeros(batch + (_NDOF,))
            out[..., 0], out[..., 1], out[..., 2], out[..., 5] = x_, y_, z_, psi_
            return out

        xd2 = xd**2
        approach = (six(x, fy, fz, p), six(xd, fy1 * xd, fz1 * xd, pd),
                    six(xdd, fy2 * xd2 + fy1 * xdd, fz2 * xd2 + fz1 * xdd, pdd))
        encircle = (six(end[..., 0] + r * s, end[..., 1] + r * (1.0 - c), end[..., 2] + climb * tau, end[..., 5] + w * tau),
                    six(r * w * c, r * w * s, climb, w),
                    six(-r * w**2 * s, r * w**2 * c, 0.0, 0.0))
        start = (self._start, 0.0, 0.0)
        before = (t < np.asarray(self._t_start))[..., None]
        on_approach = (t < np.asarray(self.t_encircle))[..., None]
        return RefSample(*(np.where(before, h, np.where(on_approach, a, e)) for h, a, e in zip(start, approach, encircle)))

    def _min_x_rate(self) -> float:
        """Exact minimum of x_d'(t) on [T_1, T_N] (a quadratic on each piece)."""
        c = self._sx.derivative(1).c  # q(s) = a s^2 + b s + c0 on [0, h_k]
        a, b, c0 = c
        h = np.diff(self._sx.x)
        candidates = [c0, a * h**2 + b * h + c0]
        with np.errstate(divide="ignore", invalid="ignore"):
            s = np.where(a > 0, -b / (2.0 * a), 0.0)
        inside = (s > 0) & (s < h)
        candidates.append(np.where(inside, a * s**2 + b * s + c0, np.inf))
        return float(np.min(candidates))

    def __call__(self, t: float) -> RefSample:
        t = float(t)
        if not np.isfinite(t):
            raise ValueError(f"t: must be finite, got {t!r}")
        if not (self.points.ndim == 2 and type(self.radius) is float and type(self.encircle_rate) is float
                and type(self.climb_rate) is float):
            return self._per_run(t)
        if t < self._t_start:
            return RefSample(self._start.copy(), np.zeros(_NDOF), np.zeros(_NDOF))
        if t < self.t_encircle:
            # x_d(t), y_d = Sy(x_d), z_d = Sz(x_d) (chain rule), psi_d(t); values, first and
            # second derivatives evaluated exactly as float(spline(., nu)) would
            ex, ey, ez, epsi = self._eval
            x, xd, xdd = ex(t)
            fy, fy1, fy2 = ey(x)
            fz, fz1, fz2 = ez(x)
            p, pd, pdd = epsi(t)
            xd2 = xd**2
            eta = np.array([x, fy, fz, 0.0, 0.0, p])
            eta_dot = np.array([xd, fy1 * xd, fz1 * xd, 0.0, 0.0, pd])
            eta_ddot = np.array([xdd, fy2 * xd2 + fy1 * xdd, fz2 * xd2 + fz1 * xdd, 0.0, 0.0, pdd])
            return RefSample(eta, eta_dot, eta_ddot)
        eta, eta_dot, eta_ddot = np.zeros(_NDOF), np.zeros(_NDOF), np.zeros(_NDOF)
        tau = t - self.t_encircle
        r, w = self.radius, self.encircle_rate
        s, c = np.sin(w * tau), np.cos(w * tau)
        x0, y0, z0 = self._end[0], self._end[1], self._end[2]
        # x_c + r sin, y_c - r cos with (x_c, y_c) = (X_N, Y_N + r): exact at tau = 0
        eta[0], eta_dot[0], eta_ddot[0] = x0 + r * s, r * w * c, -r * w**2 * s
        eta[1], eta_dot[1], eta_ddot[1] = y0 + r * (1.0 - c), r * w * s, r * w**2 * c
        eta[2], eta_dot[2] = z0 + self.climb_rate * tau, self.climb_rate
        eta[5], eta_dot[5] = self._end[5] + w * tau, w
        return RefSample(eta, eta_dot, eta_ddot)


# --------------------------------------------------------------------------
# reference model (prefilter)
# --------------------------------------------------------------------------


class ReferenceModel:
    """Second-order reference model (prefilter) driven by another reference.

    Per DOF ([001] Eq. (21), standard Fossen form; also [000] §5.5):

        eta_R'' = omega_n^2 (eta_d - eta_R) - 2 zeta omega_n eta_R'

    with eta_d = ``inner(t).eta``. The papers use omega_n = 3, zeta = 0.8.

    The object is stateful: every call advances the state (eta_R, eta_R')
    from the previous call time to ``t`` with the exact discretisation of the
    linear system x' = A x + b u, A = [[0, 1], [-omega_n^2, -2 zeta omega_n]],
    b = [0, omega_n^2], computed with ``scipy.linalg.expm`` of the augmented
    4x4 matrix [[A, b, 0], [0, 0, 1], [0, 0, 0]] (Van Loan), with the input
    held between calls:

    * ``hold="foh"`` (default): first-order hold, eta_d linear between the
      previous and the current call time. Exact when eta_d is piecewise linear
      between call times (set-points, ramps, :class:`Line`); O(h^3) per step
      otherwise.
    * ``hold="zoh"``: zero-order hold of eta_d at the previous call time.
      Exact for constant eta_d; O(h^2) per step otherwise.

    For a constant ``inner`` both are exact, so the result does not depend
    on the call pattern. The returned eta_R'' is evaluated from the ODE at
    ``t`` with eta_d(t). Calls must be non-decreasing in ``t``; a repeated
    ``t`` returns the same sample.

    Parameters
    ----------
    inner : Reference
        The desired trajectory eta_d(t) to be smoothed.
    omega_n : float or array_like, shape (..., 6)
        Natural frequency (rad/s), > 0; scalar or per DOF, may be batched.
    zeta : float or array_like, shape (..., 6)
        Relative damping, >= 0; scalar or per DOF, may be batched.
    eta0 : array_like, shape (..., 6), optional
        Initial eta_R(t0). Default ``inner(t0).eta`` (start on the reference).
    eta_dot0 : array_like, shape (..., 6), optional
        Initial eta_R'(t0). Default zero (start at rest, [001] (46)).
    t0 : float, optional
        Initial time (s). Default 0.
    hold : {"foh", "zoh"}, optional
        Input hold between calls (see above). Default "foh".
    """

    def __init__(
        self,
        inner: Reference,
        omega_n: Annotated[float | list[float] | np.ndarray, PerRun()],
        zeta: Annotated[float | list[float] | np.ndarray, PerRun()],
        eta0: Annotated[list[float] | np.ndarray | None, PerRun()] = None,
        eta_dot0: Annotated[list[float] | np.ndarray | None, PerRun()] = None,
        t0: Annotated[float, PerRun()] = 0.0,
        hold: Literal["foh", "zoh"] = "foh",
    ) -> None:
        if not callable(inner):
            raise ValueError("inner: must be a Reference (callable t -> RefSample)")
        self.inner = inner
        self.omega_n = _dof_param("omega_n", omega_n, allow_scalar=True)
        self.zeta = _dof_param("zeta", zeta, allow_scalar=True)
        if np.any(self.omega_n <= 0):
            raise ValueError("omega_n: natural frequency must be > 0")
        if np.any(self.zeta < 0):
            raise ValueError("zeta: damping ratio must be >= 0")
        if hold not in ("foh", "zoh"):
            raise ValueError(f"hold: must be 'foh' or 'zoh', got {hold!r}")
        self.hold = hold
        _broadcast_shape("omega_n/zeta", self.omega_n, self.zeta, np.empty(_NDOF))
        self._h_cached: float | None = None
        self._E: np.ndarray | None = None
        self.reset(t0, eta0, eta_dot0)

    # -- state handling -----------------------------------------------------

    def reset(
        self,
        t0: float,
        eta0: list[float] | np.ndarray | None = None,
        eta_dot0: list[float] | np.ndarray | None = None,
    ) -> None:
        """Restart the filter at time ``t0``.

        Parameters
        ----------
        t0 : float
            New initial time (s).
        eta0 : array_like, shape (..., 6), optional
            eta_R(t0); default ``inner(t0).eta``.
        eta_dot0 : array_like, shape (..., 6), optional
            eta_R'(t0); default zero.
        """
        t0 = float(t0)
        if not np.isfinite(t0):
            raise ValueError("t0: must be finite")
        u0 = np.asarray(self.inner(t0).eta, dtype=float)
        x0 = u0 if eta0 is None else _dof_param("eta0", eta0)
        v0 = np.zeros(()) if eta_dot0 is None else _dof_param("eta_dot0", eta_dot0)
        shape = _broadcast_shape(
            "ReferenceModel", u0, x0, v0, np.empty(self._gain_shape)
        )
        self._t = t0
        self._u = np.broadcast_to(u0, shape).copy()
        self._x = np.broadcast_to(x0, shape).copy()
        self._v = np.broadcast_to(v0, shape).copy()
        self._a = self._accel(self._u, self._x, self._v)

    @property
    def t(self) -> float:
        """Time of the current state (s)."""
        return self._t

    @property
    def _gain_shape(self) -> tuple[int, ...]:
        """broadcast(omega_n, zeta, (6,)): (..., 6) (from the gains as they are: a merged batch stacks them)."""
        return _broadcast_shape("omega_n/zeta", self.omega_n, self.zeta, np.empty(_NDOF))

    def _accel(self, u: np.ndarray, x: np.ndarray, v: np.ndarray) -> np.ndarray:
        wn, z = self.omega_n, self.zeta
        return wn**2 * (u - x) - 2.0 * z * wn * v

    def _transition(self, h: float) -> np.ndarray:
        """exp(M h) for M = [[A, b, 0], [0, 0, 1], [0, 0, 0]], shape (..., 6, 4, 4)."""
        # control-grid steps t_k − t_{k−1} differ by round-off: reuse the transition for those
        if self._E is not None and self._h_cached is not None and abs(h - self._h_cached) <= 1e-12 * max(h, 1e-300):
            return self._E
        wn = np.broadcast_to(self.omega_n, self._gain_shape)
        z = np.broadcast_to(self.zeta, self._gain_shape)
        M = np.zeros(wn.shape + (4, 4))
        M[..., 0, 1] = 1.0
        M[..., 1, 0] = -(wn**2)
        M[..., 1, 1] = -2.0 * z * wn
        M[..., 1, 2] = wn**2
        M[..., 2, 3] = 1.0
        E = scipy.linalg.expm(M * h)
        self._h_cached, self._E = h, E
        return E

    def __call__(self, t: float) -> RefSample:
        t = float(t)
        if not t >= self._t:
            raise ValueError(
                f"t: ReferenceModel must be called with non-decreasing time (got t={t} after t={self._t})"
            )
        if t > self._t:
            h = t - self._t
            u1 = np.asarray(self.inner(t).eta, dtype=float)
            u0 = self._u
            slope = (u1 - u0) / h if self.hold == "foh" else 0.0
            E = self._transition(h)
            x, v = self._x, self._v
            x_new = E[..., 0, 0] * x + E[..., 0, 1] * v + E[..., 0, 2] * u0 + E[..., 0, 3] * slope
            v_new = E[..., 1, 0] * x + E[..., 1, 1] * v + E[..., 1, 2] * u0 + E[..., 1, 3] * slope
            self._t = t
            self._u = np.broadcast_to(u1, x_new.shape).copy()
            self._x = x_new
            self._v = v_new
            self._a = self._accel(self._u, x_new, v_new)
        return RefSample(self._x.copy(), self._v.copy(), self._a.copy())
