"""Tracking and effort metrics on sampled time series.

All functions are pure and vectorised (docs/concepts/frames.md):

* ``t`` has shape ``(T,)``, strictly increasing, uniform or not;
* a signal (tracking error ``e`` or command ``u``) has shape ``(..., T, n)``:
  time on the second-to-last axis, channels last, any leading batch dims;
* per-channel metrics return ``(..., n)``; scalar summaries return ``(...,)``.

Sample selection (common keywords)
----------------------------------
``t_start``
    Samples with ``t < t_start`` are ignored. Integration starts at the first
    sample with ``t >= t_start`` (no interpolation onto ``t_start``).
``valid``
    Boolean mask of shape ``(..., T)`` (broadcast against the signal's batch
    dims) marking the samples of a run before it diverged. Only its leading
    run of ``True`` values is used (``np.logical_and.accumulate``): once a run
    is invalid it stays invalid, so every metric equals the same metric on the
    arrays truncated to the valid prefix. Values at invalid samples (NaN, inf)
    never reach a result.

The selected samples always form one contiguous window ``[t_a, t_b]``
(indices ``a..b``); a window with fewer than two samples (zero duration) gives
NaN for every integral and time average, never a misleading 0. Time weights
(ITAE, ITSE) use the absolute time ``|t|`` of the record, not the time since
``t_start``.

Integration rule (keyword ``rule`` of every integral)
-----------------------------------------------------
``"trapezoid"`` (default)
    ``∫ g dt ≈ Σ_{k=a}^{b-1} (g_k + g_{k+1})/2 · (t_{k+1} − t_k)``: exact for a
    linear integrand.
``"rectangle"``
    The left rectangle (forward Riemann) sum
    ``Σ_{k=a}^{b-1} g_k · (t_{k+1} − t_k)``: each sample held until the next,
    as a fixed-step loop accumulates ``g_k·dt``; the last sample carries no
    weight. This is 004's reading (Table 3, integrated at the step dt). On a
    uniform grid it differs from the trapezoid by ``h (g_a − g_b)/2``.

Time averages (RMS, MATE with ``weighting="time"``) divide the integral, by the
same rule, by the window's duration ``t_b − t_a``; ``weighting="samples"``
averages the ``b − a + 1`` samples instead (003's RMS).

Signals and units
-----------------
Tracking error ``e = η − η_d`` on the *true* pose (m for x, y, z; rad for
φ, θ, ψ, angle channels wrapped to [−π, π) by ``rotations.wrap_angle``), or an
estimation error (m/s, rad/s). Effort ``u``: thruster forces (N), either the
*applied* thrust (after saturation and thruster faults) or the controller's
*commanded* thrust before saturation. Integral units follow: IAE m·s, ISE m²·s,
ITAE m·s², ITSE m²·s², energy N²·s (rad instead of m for angles).

Where the metrics come from
---------------------------
* 002 (ARL-NTSMC) Table 2: MATE per DOF (:func:`mate`, time average from
  t = 0), convergence time (:func:`settling_time` with ``all_channels=True,
  tol=0.01``: never reached under the study's sensor noise, so the study also
  reports :func:`first_entry_time` and the settling of the
  :func:`moving_average` of the error), consumption ``∫ Σ u_i² dt``
  (:func:`consumption` = :func:`control_energy`) of the *commanded*, unsaturated
  input: the paper's 4.46·10⁹ N²·s exceeds the ≤ 6.5·10⁸ N²·s that eight
  ±900 N thrusters can apply in 100 s.
* 003 (MIMO-ESO ISMC) Table II: per-channel RMS error, the sample mean
  ``sqrt(1/N Σ e(i)²)`` (:func:`rms` with ``weighting="samples"``); §6.1
  control effort as RMS of U (:func:`rms` applied to ``u``).
* 004 (FTFTARSMC) Table 3, §5.4: ITAE ``∫|e·t|dt`` (:func:`itae`), ITASE
  ``∫ t|e|² dt`` (:func:`itase` = :func:`itse`), IASE ``∫|e|² dt``
  (:func:`iase` = :func:`ise`), each by the rectangle sum at the step dt
  (``rule="rectangle"``).
* 000 §7 (velocity estimate settles in ≈3 s): :func:`settling_time` on the
  estimation error. 003 Fig. 6 / 001 §7 / 000 §7 (control fluctuations,
  chattering, "control output mutation"): :func:`chattering`,
  :func:`control_energy`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Literal

import numba as nb
import numpy as np

__all__ = [
    "iae",
    "ise",
    "itae",
    "itse",
    "iase",
    "itase",
    "rms",
    "mate",
    "max_abs",
    "settling_time",
    "first_entry_time",
    "moving_average",
    "control_energy",
    "consumption",
    "chattering",
    "summarize",
    "summarize_reference",
]

Weighting = Literal["time", "samples"]
Rule = Literal["trapezoid", "rectangle"]


# --------------------------------------------------------------------------
# validation and sample selection
# --------------------------------------------------------------------------


def _check_t(t) -> np.ndarray:
    t = np.asarray(t, dtype=float)
    if t.ndim != 1:
        raise ValueError(f"t: must be 1-D with shape (T,), got shape {t.shape}")
    if t.size == 0:
        raise ValueError("t: must contain at least one sample")
    if not np.all(np.isfinite(t)):
        raise ValueError("t: must be finite")
    bad = np.flatnonzero(np.diff(t) <= 0)
    if bad.size:
        k = int(bad[0])
        raise ValueError(
            f"t: must be strictly increasing, but t[{k}]={t[k]!r} >= t[{k + 1}]={t[k + 1]!r}"
        )
    return t


def _check_signal(x, name: str, n_samples: int) -> np.ndarray:
    x = np.asarray(x, dtype=float)
    if x.ndim < 2:
        raise ValueError(
            f"{name}: must have shape (..., T, n) with time on axis -2, got shape {x.shape}"
        )
    if x.shape[-2] != n_samples:
        raise ValueError(
            f"{name}: time axis (axis -2) has {x.shape[-2]} samples but t has {n_samples}"
        )
    return x


def _check_tol(tol) -> np.ndarray:
    tol = np.asarray(tol, dtype=float)
    if np.any(np.isnan(tol)) or np.any(tol <= 0):
        raise ValueError(f"tol: must be > 0, got {tol.tolist()!r}")
    return tol


def _select(t: np.ndarray, batch_shape: tuple[int, ...], t_start, valid) -> np.ndarray:
    """Boolean mask (*batch_shape, T) of the samples a metric uses."""
    n_samples = t.size
    mask = np.ones(n_samples, dtype=bool)
    if t_start is not None:
        ts = float(t_start)
        if np.isnan(ts) or ts > t[-1]:
            raise ValueError(f"t_start: must be <= t[-1]={t[-1]!r}, got {ts!r}")
        mask = t >= ts
    full_shape = (*batch_shape, n_samples)
    if valid is not None:
        v = np.asarray(valid)
        if v.dtype != bool:
            raise ValueError(f"valid: must be a boolean array, got dtype {v.dtype}")
        if v.ndim < 1 or v.shape[-1] != n_samples:
            raise ValueError(
                f"valid: must have shape (..., T) with T={n_samples}, got shape {v.shape}"
            )
        try:
            v = np.broadcast_to(v, full_shape)
        except ValueError:
            raise ValueError(
                f"valid: shape {v.shape} does not broadcast to the signal's {full_shape}"
            ) from None
        mask = mask & np.logical_and.accumulate(v, axis=-1)
    return np.broadcast_to(mask, full_shape)


def _prepare(t, x, name: str, t_start, valid):
    t = _check_t(t)
    x = _check_signal(x, name, t.size)
    return t, x, _select(t, x.shape[:-2], t_start, valid)


def _check_weighting(weighting: str) -> None:
    if weighting not in ("time", "samples"):
        raise ValueError(f"weighting: must be 'time' or 'samples', got {weighting!r}")


def _check_rule(rule: str) -> None:
    if rule not in ("trapezoid", "rectangle"):
        raise ValueError(f"rule: must be 'trapezoid' or 'rectangle', got {rule!r}")


# --------------------------------------------------------------------------
# integration kernels (vectorised; no loop over time or batch)
# --------------------------------------------------------------------------


def _segments(t: np.ndarray, mask: np.ndarray):
    """Intervals [t_k, t_k+1] with both ends selected, and their total length."""
    seg = mask[..., :-1] & mask[..., 1:]
    duration = np.sum(np.where(seg, np.diff(t), 0.0), axis=-1)
    return seg, duration


def _trapz(t: np.ndarray, g: np.ndarray, mask: np.ndarray, rule: Rule = "trapezoid"):
    """∫ g dt over the selected window by `rule` (trapezoid or left rectangle); g (..., T, n) -> (..., n)."""
    _check_rule(rule)
    seg, duration = _segments(t, mask)
    gm = np.where(mask[..., None], g, 0.0)
    left = gm[..., :-1, :] if rule == "rectangle" else 0.5 * (gm[..., :-1, :] + gm[..., 1:, :])
    area = left * np.diff(t)[:, None]
    total = np.sum(np.where(seg[..., None], area, 0.0), axis=-2)
    return np.where(duration[..., None] > 0, total, np.nan), duration


def _mean(t: np.ndarray, g: np.ndarray, mask: np.ndarray, weighting: str, rule: Rule = "trapezoid") -> np.ndarray:
    """Time average (1/D)∫g dt (integral by `rule`), or the plain mean over the selected samples."""
    _check_weighting(weighting)
    with np.errstate(invalid="ignore", divide="ignore"):
        if weighting == "time":
            total, duration = _trapz(t, g, mask, rule)
            return total / duration[..., None]
        count = np.sum(mask, axis=-1)
        total = np.sum(np.where(mask[..., None], g, 0.0), axis=-2)
        return np.where(count[..., None] > 0, total / count[..., None], np.nan)


# --------------------------------------------------------------------------
# integral error metrics
# --------------------------------------------------------------------------


def iae(t, e, *, t_start=None, valid=None, rule: Rule = "trapezoid") -> np.ndarray:
    """Integral of absolute error, ``IAE_i = ∫ |e_i(t)| dt``; returns (..., n).

    Signal: an error (m or rad), result in m·s (rad·s). Integral by `rule`
    (module docstring: trapezoid, or the left rectangle sum) over the window.
    """
    t, e, m = _prepare(t, e, "e", t_start, valid)
    return _trapz(t, np.abs(e), m, rule)[0]


def ise(t, e, *, t_start=None, valid=None, rule: Rule = "trapezoid") -> np.ndarray:
    """Integral of squared error, ``ISE_i = ∫ e_i(t)² dt``; returns (..., n).

    Signal: an error (m or rad), result in m²·s (rad²·s); integral by `rule`.
    This is also the **IASE** of 004 Table 3 (§5.4: ``IASE = ∫|e_3(t)|² dt``,
    per component, the rectangle sum at dt: ``rule="rectangle"``), exported as
    :func:`iase`.
    """
    t, e, m = _prepare(t, e, "e", t_start, valid)
    return _trapz(t, e * e, m, rule)[0]


def itae(t, e, *, t_start=None, valid=None, rule: Rule = "trapezoid") -> np.ndarray:
    """Integral of time-weighted absolute error, ``ITAE_i = ∫ |t|·|e_i(t)| dt``.

    Returns (..., n), in m·s² (rad·s²); integral by `rule`. 004 Table 3's ITAE
    (§5.4: ``ITAE = ∫|e_3(t)·t| dt``, per component) is ``rule="rectangle"``.
    The weight is the absolute record time, also when ``t_start`` is given.
    """
    t, e, m = _prepare(t, e, "e", t_start, valid)
    return _trapz(t, np.abs(t)[:, None] * np.abs(e), m, rule)[0]


def itse(t, e, *, t_start=None, valid=None, rule: Rule = "trapezoid") -> np.ndarray:
    """Integral of time-weighted squared error, ``ITSE_i = ∫ |t|·e_i(t)² dt``.

    Returns (..., n), in m²·s² (rad²·s²); integral by `rule`. This is also the
    **ITASE** of 004 Table 3 (§5.4: ``ITASE = ∫ t|e_3(t)|² dt``, per component,
    ``rule="rectangle"``), exported as :func:`itase`. The weight is the absolute
    record time, also when ``t_start`` is given.
    """
    t, e, m = _prepare(t, e, "e", t_start, valid)
    return _trapz(t, np.abs(t)[:, None] * (e * e), m, rule)[0]


#: 004 Table 3 IASE = ∫|e|² dt  (same function as :func:`ise`).
iase = ise
#: 004 Table 3 ITASE = ∫ t|e|² dt  (same function as :func:`itse`).
itase = itse


# --------------------------------------------------------------------------
# average / peak error metrics
# --------------------------------------------------------------------------


def rms(t, e, *, t_start=None, valid=None, weighting: Weighting = "time", rule: Rule = "trapezoid") -> np.ndarray:
    """Root-mean-square error per channel; returns (..., n) in the unit of e.

    ``weighting="time"`` (default): ``sqrt( (1/D) ∫ e_i² dt )`` with D the
    window duration and the integral by `rule` (the trapezoid is insensitive to
    non-uniform sampling). ``weighting="samples"``: ``sqrt( (1/N) Σ_k e_i(t_k)² )``
    over the N selected samples (`rule` unused), the literal definition of 003
    Table II (§6, ``‖e‖_RMS = sqrt(1/N Σ ‖e(i)‖²)``, computed per channel as the
    table reports). On a uniform grid the two differ only by the end-point
    weights. Applied to ``u`` it is the "RMS of U" control-effort measure of
    003 §6.1.
    """
    t, e, m = _prepare(t, e, "e", t_start, valid)
    return np.sqrt(_mean(t, e * e, m, weighting, rule))


def mate(t, e, *, t_start=None, valid=None, weighting: Weighting = "time", rule: Rule = "trapezoid") -> np.ndarray:
    """Mean absolute tracking error per channel (002 Table 2, §12); (..., n) in the unit of e.

    002 defines MATE as the mean absolute tracking error from t = 0 to the end
    of the run, per DOF (its averaging is not stated; the study uses the default).
    ``weighting="time"`` (default): ``(1/D) ∫ |e_i| dt`` = IAE / duration, the
    integral by `rule`. ``weighting="samples"``: ``(1/N) Σ_k |e_i(t_k)|``.
    """
    t, e, m = _prepare(t, e, "e", t_start, valid)
    return _mean(t, np.abs(e), m, weighting, rule)


def max_abs(t, e, *, t_start=None, valid=None) -> np.ndarray:
    """Peak absolute value per channel, ``max_k |e_i(t_k)|``; returns (..., n).

    Used for peak error after a disturbance (003 §6.1) and for the extreme
    value of the control input (004 §6.1). NaN if no sample is selected.
    """
    t, e, m = _prepare(t, e, "e", t_start, valid)
    peak = np.max(np.where(m[..., None], np.abs(e), -np.inf), axis=-2)
    return np.where(np.any(m, axis=-1)[..., None], peak, np.nan)


# --------------------------------------------------------------------------
# settling
# --------------------------------------------------------------------------


def settling_time(
    t, e, tol, *, t_start=None, valid=None, all_channels: bool = False
) -> np.ndarray:
    """First sample time after which |e| stays within ``tol`` to the record's end.

    ``T_s = min { t_k : |e(t_j)| <= tol for every selected j >= k }``.

    * ``tol``: scalar or per-channel array broadcastable to (n,); must be > 0.
    * ``all_channels=False``: per channel, returns (..., n).
      ``all_channels=True``: every channel must be within its tol at once,
      returns (...,) -- this is 002's convergence time (Table 2 footnote:
      smallest T with |e_i| <= 0.01 for all t >= T and all i = 1..6).
    * The result is a sample time, so it over-estimates the true crossing by
      less than one sampling step. If the error is within tol from the first
      selected sample, that sample's time (e.g. ``t_start``) is returned.
    * Never settles (the last selected sample is outside tol, or NaN):
      ``np.inf``. No selected sample at all: ``np.nan``.
    * With ``valid`` the "rest of the record" is the valid prefix; whether
      the run diverged afterwards must be read from the run's status.

    Also used for the estimation-error settling of 000 §7 (≈3 s). Signal: an
    error (m, rad; or m/s, rad/s), ``tol`` in its unit; result in s. Under
    measurement noise of the order of ``tol`` an error never stays inside: see
    :func:`first_entry_time` and :func:`moving_average`.
    """
    t, e, m = _prepare(t, e, "e", t_start, valid)
    tol = _check_tol(tol)
    inside = np.abs(e) <= tol  # NaN compares False -> counted outside
    if all_channels:
        inside = np.all(inside, axis=-1)  # (..., T)
        sel = m
    else:
        inside = np.moveaxis(inside, -1, -2)  # (..., n, T)
        sel = m[..., None, :]
    n_samples = t.size
    idx = np.arange(n_samples)
    last_out = np.max(np.where(sel & ~inside, idx, -1), axis=-1)
    first_sel = np.argmax(sel, axis=-1)
    last_sel = n_samples - 1 - np.argmax(sel[..., ::-1], axis=-1)
    k = np.maximum(last_out + 1, first_sel)
    ts = np.where(k > last_sel, np.inf, t[np.minimum(k, n_samples - 1)])
    return np.where(np.any(sel, axis=-1), ts, np.nan)


def first_entry_time(t, e, tol, *, t_start=None, valid=None, all_channels: bool = False) -> np.ndarray:
    """First sample time at which ``|e_i| <= tol_i`` (entry into the band, staying not required).

    ``T_i = min { t_k : |e_i(t_k)| <= tol_i }`` over the selected samples.

    * ``all_channels=False``: per channel, returns (..., n).
      ``all_channels=True``: ``max_i T_i``, the time by which *every* channel
      has entered its band at least once (not necessarily at the same sample),
      returns (...,).
    * Never enters (or a channel never enters): ``np.inf``; no selected
      sample: ``np.nan``. NaN samples count as outside.
    * Measurable under noise, unlike :func:`settling_time`: it dates the end of
      the initial transient, not the steady-state accuracy. Signal and unit as
      in :func:`settling_time`.
    """
    t, e, m = _prepare(t, e, "e", t_start, valid)
    tol = _check_tol(tol)
    inside = np.moveaxis((np.abs(e) <= tol), -1, -2) & m[..., None, :]  # (..., n, T)
    k = np.argmax(inside, axis=-1)
    first = np.where(np.any(inside, axis=-1), t[k], np.inf)
    if all_channels:
        first = np.max(first, axis=-1)
        return np.where(np.any(m, axis=-1), first, np.nan)
    return np.where(np.any(m, axis=-1)[..., None], first, np.nan)


def moving_average(t, x, window: float, *, valid=None) -> np.ndarray:
    """Centered moving average over time: ``x̄(t_k) = mean { x(t_j) : |t_j − t_k| <= window/2 }``.

    Returns (..., T, n) like ``x``, in its unit. ``window`` in s (> 0). The
    average is the plain mean of the samples in the window (zero phase: no
    lag, unlike a causal filter), computed by cumulative sums (one pass);
    near the ends of the record (or of the valid prefix) the window is
    truncated to the samples that exist. Samples outside the valid prefix
    never enter an average, and their own output is NaN. A window shorter
    than the sampling step returns ``x`` unchanged.

    Used to make a settling time measurable under white measurement noise:
    :func:`settling_time` of the moving average dates when the *low-frequency*
    error enters and stays in the band (002's convergence row).
    """
    t = _check_t(t)
    x = _check_signal(x, "x", t.size)
    w = float(window)
    if not (w > 0) or not math.isfinite(w):
        raise ValueError(f"window: must be a finite number of seconds > 0, got {window!r}")
    m = _select(t, x.shape[:-2], None, valid)[..., None]  # (..., T, 1)
    xm = np.where(m, x, 0.0)
    zero = np.zeros((*x.shape[:-2], 1, x.shape[-1]))
    csum = np.concatenate([zero, np.cumsum(xm, axis=-2)], axis=-2)
    cnt = np.concatenate([zero[..., :1], np.cumsum(m, axis=-2)], axis=-2)
    lo = np.searchsorted(t, t - w / 2, side="left")
    hi = np.searchsorted(t, t + w / 2, side="right")
    with np.errstate(invalid="ignore", divide="ignore"):
        avg = (csum[..., hi, :] - csum[..., lo, :]) / (cnt[..., hi, :] - cnt[..., lo, :])
    return np.where(m, avg, np.nan)


# --------------------------------------------------------------------------
# control effort
# --------------------------------------------------------------------------


def control_energy(t, u, *, t_start=None, valid=None, rule: Rule = "trapezoid") -> np.ndarray:
    """Control energy ``∫ Σ_i u_i(t)² dt`` summed over channels; returns (...,) in N²·s.

    Signal: thruster forces u (N), the applied thrust (after saturation and
    faults; summary key ``energy``) or the commanded thrust before saturation
    (``energy_commanded``); integral by `rule`. This is 002's "consumption"
    (Table 2 footnote: ``∫ Σ_i u_i² dt`` over the thrusters, reported in
    10⁹ N²), exported as :func:`consumption`; the study compares it on the
    commanded input (module docstring). For the per-channel values use
    :func:`ise` on ``u``.
    """
    return np.sum(ise(t, u, t_start=t_start, valid=valid, rule=rule), axis=-1)


#: 002 Table 2 consumption = ∫ Σ u_i² dt  (same function as :func:`control_energy`).
consumption = control_energy


def chattering(t, u, *, t_start=None, valid=None) -> np.ndarray:
    """Total variation of ``u`` per unit time, per channel; returns (..., n).

    ``C_i = Σ_k |u_i(t_k+1) - u_i(t_k)| / (t_b - t_a)`` over the selected
    window. A square wave of amplitude A and period P gives 4A/P; a smooth
    signal gives its mean |du/dt|. Quantifies the control "fluctuations" of
    003 Fig. 6, the chattering of the high-gain / terminal-SMO comparison
    designs of 001 §7, and the "control output mutation" of 000 §7.
    """
    t, u, m = _prepare(t, u, "u", t_start, valid)
    seg, duration = _segments(t, m)
    um = np.where(m[..., None], u, 0.0)
    jumps = np.abs(np.diff(um, axis=-2))
    tv = np.sum(np.where(seg[..., None], jumps, 0.0), axis=-2)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(duration[..., None] > 0, tv / duration[..., None], np.nan)


# --------------------------------------------------------------------------
# summary table
# --------------------------------------------------------------------------

_PER_DOF = (
    ("rms", rms),
    ("mate", mate),
    ("max_abs", max_abs),
    ("iae", iae),
    ("ise", ise),
    ("itae", itae),
    ("itse", itse),
)


def summarize(
    t,
    e,
    u=None,
    *,
    dofs_names: Sequence[str],
    t_start: float | None = 0.0,
    tol=0.01,
    valid=None,
    u_cmd=None,
    rule: Rule = "trapezoid",
    weighting: Weighting = "time",
) -> dict[str, np.ndarray]:
    """Flat, deterministically ordered dict of named metrics for a table.

    Keys, in this order (``<d>`` runs over ``dofs_names``):

    ``rms_<d>``, ``mate_<d>``, ``max_abs_<d>``, ``iae_<d>``, ``ise_<d>``,
    ``itae_<d>``, ``itse_<d>`` (metric-major), ``settling_<d>`` (per channel,
    with ``tol``, over the whole record: ``t_start`` does not apply), ``settling_all`` (all channels at once: 002's convergence
    time), ``first_entry_<d>`` and ``first_entry_all`` (:func:`first_entry_time`,
    whole record), then, if ``u`` is given, ``energy`` (:func:`control_energy`
    of ``u``, the applied thrust) and ``chattering`` (:func:`chattering` summed
    over the u channels), then, if ``u_cmd`` is given, ``energy_commanded``
    (:func:`control_energy` of the commanded thrust ``u_cmd``).

    `rule` is the integration rule of every integral and time average (iae,
    ise, itae, itse, energy, energy_commanded, and rms/mate when
    ``weighting="time"``); `weighting` that of rms and mate (module docstring).

    Each value has the batch shape (...,) of ``e``. The 004 names ITASE/IASE
    are ``itse_<d>``/``ise_<d>``. Angle channels of ``e`` must already be
    wrapped (``rotations.wrap_angle``); values are in SI units (rad, not deg).
    """
    t = _check_t(t)
    e = _check_signal(e, "e", t.size)
    names = list(dofs_names)
    if len(names) != e.shape[-1] or len(set(names)) != len(names):
        raise ValueError(
            f"dofs_names: need {e.shape[-1]} distinct names for the channels of e, got {names!r}"
        )
    if u is not None:
        u = _check_signal(u, "u", t.size)
    if u_cmd is not None:
        u_cmd = _check_signal(u_cmd, "u_cmd", t.size)
    _check_rule(rule)
    _check_weighting(weighting)
    tol_a = _check_tol(tol)
    same_batch = all(x is None or x.shape[:-2] == e.shape[:-2] for x in (u, u_cmd))
    if tol_a.ndim <= 1 and tol_a.size in (1, e.shape[-1]) and same_batch:
        return _summarize_compiled(t, e, u, names, t_start, tol_a, valid, u_cmd, rule, weighting)
    return summarize_reference(
        t, e, u, dofs_names=names, t_start=t_start, tol=tol, valid=valid, u_cmd=u_cmd, rule=rule, weighting=weighting
    )


def summarize_reference(
    t, e, u=None, *, dofs_names, t_start=0.0, tol=0.01, valid=None, u_cmd=None, rule: Rule = "trapezoid", weighting: Weighting = "time"
) -> dict[str, np.ndarray]:
    """:func:`summarize` from the metric functions above (the readable reference of the compiled path)."""
    t = _check_t(t)
    e = _check_signal(e, "e", t.size)
    names = list(dofs_names)
    kw = {"t_start": t_start, "valid": valid, "rule": rule}
    out: dict[str, np.ndarray] = {}
    for key, fn in _PER_DOF:
        extra = {"weighting": weighting} if fn in (rms, mate) else {}
        values = fn(t, e, **(kw if fn is not max_abs else {"t_start": t_start, "valid": valid}), **extra)
        for i, name in enumerate(names):
            out[f"{key}_{name}"] = values[..., i]
    # settling is a time measured from the start of the record, so t_start does not apply
    per_channel = settling_time(t, e, tol, valid=valid)
    for i, name in enumerate(names):
        out[f"settling_{name}"] = per_channel[..., i]
    out["settling_all"] = settling_time(t, e, tol, all_channels=True, valid=valid)
    first = first_entry_time(t, e, tol, valid=valid)
    for i, name in enumerate(names):
        out[f"first_entry_{name}"] = first[..., i]
    out["first_entry_all"] = first_entry_time(t, e, tol, all_channels=True, valid=valid)
    if u is not None:
        out["energy"] = control_energy(t, u, **kw)
        out["chattering"] = np.sum(chattering(t, u, t_start=t_start, valid=valid), axis=-1)
    if u_cmd is not None:
        out["energy_commanded"] = control_energy(t, u_cmd, **kw)
    return out


# --------------------------------------------------------------------------
# compiled summary: every metric of `summarize` in one pass per run
# --------------------------------------------------------------------------


def _time_major(x: np.ndarray, n_t: int) -> np.ndarray:
    """x (..., T, c) as a C-contiguous (T, R, c) array: a view when x is the moveaxis view of a
    time-major buffer (the simulation's logs), a copy otherwise."""
    xt = np.moveaxis(x.reshape((-1, n_t, x.shape[-1])), 1, 0)
    return xt if xt.flags.c_contiguous else np.ascontiguousarray(xt)


def _summarize_compiled(t, e, u, names, t_start, tol, valid, u_cmd=None, rule="trapezoid", weighting="time") -> dict[str, np.ndarray]:
    """`summarize` by `_summary_kernel`; equal to `summarize_reference` to round-off.

    The selected samples of a run are one contiguous window (module docstring), so each
    run is described by its first and last selected index: [first, last] for the
    integrals and peaks (t >= t_start within the valid prefix), [0, last] for settling.
    """
    batch = e.shape[:-2]
    n_t, n = e.shape[-2:]
    full = _select(t, batch, None, valid)  # the valid prefix
    last = (n_t - 1 - np.argmax(full[..., ::-1], axis=-1)).reshape(-1)
    has_any = np.any(full, axis=-1).reshape(-1)
    last = np.where(has_any, last, -1)
    first = 0
    if t_start is not None:
        ts = float(t_start)
        if np.isnan(ts) or ts > t[-1]:
            raise ValueError(f"t_start: must be <= t[-1]={t[-1]!r}, got {ts!r}")
        first = int(np.argmax(t >= ts))
    eT = _time_major(e, n_t)
    uT = _time_major(u, n_t) if u is not None else np.zeros((n_t, eT.shape[1], 0))
    ucT = _time_major(u_cmd, n_t) if u_cmd is not None else np.zeros((n_t, eT.shape[1], 0))
    tol_n = np.ascontiguousarray(np.broadcast_to(tol, (n,)), dtype=float)
    per, settle_all, energy, chatter, first_all, energy_cmd = _summary_kernel(
        t, eT, uT, first, np.ascontiguousarray(last), tol_n, ucT, rule == "rectangle", weighting == "samples"
    )
    out: dict[str, np.ndarray] = {}
    for j, (key, _) in enumerate(_PER_DOF):
        for i, name in enumerate(names):
            out[f"{key}_{name}"] = per[:, j, i].reshape(batch)
    for i, name in enumerate(names):
        out[f"settling_{name}"] = per[:, len(_PER_DOF), i].reshape(batch)
    out["settling_all"] = settle_all.reshape(batch)
    for i, name in enumerate(names):
        out[f"first_entry_{name}"] = per[:, len(_PER_DOF) + 1, i].reshape(batch)
    out["first_entry_all"] = first_all.reshape(batch)
    if u is not None:
        out["energy"] = energy.reshape(batch)
        out["chattering"] = chatter.reshape(batch)
    if u_cmd is not None:
        out["energy_commanded"] = energy_cmd.reshape(batch)
    return out


@nb.njit(cache=True)
def _summary_kernel(t, e, u, first, last, tol, uc, rect, samples):
    """Per run r: rms, mate, max_abs, iae, ise, itae, itse, settling, first entry per channel
    (R, 9, n), settling and first entry of all channels (R,), energy of u, summed chattering
    of u and energy of uc (R,).

    e (T, R, n), u (T, R, m) and uc (T, R, mc) are time-major (one pass in memory order).
    Window [first, last[r]]: integrals by the trapezoid, or (rect) the left rectangle sum,
    with time weights |t|; time means over its duration, NaN if it has fewer than two
    samples; (samples) rms/mate as means over its samples, NaN if it has none; peak NaN if
    empty or if a value in it is NaN. Settling on [0, last[r]]: the first sample after the
    last one outside tol (NaN counts as outside), inf if the last is outside, NaN if no
    sample is selected. First entry on [0, last[r]]: the first sample inside tol, inf if
    none; of all channels, the latest of those.
    """
    T, R, n = e.shape
    m = u.shape[2]
    mc = uc.shape[2]
    s_abs = np.zeros((R, n))
    s_sq = np.zeros((R, n))
    s_tabs = np.zeros((R, n))
    s_tsq = np.zeros((R, n))
    n_abs = np.zeros((R, n))
    n_sq = np.zeros((R, n))
    peak = np.full((R, n), -np.inf)
    last_out = np.full((R, n), -1)
    first_in = np.full((R, n), -1)
    u_sq = np.zeros((R, m))
    u_tv = np.zeros((R, m))
    uc_sq = np.zeros((R, mc))
    for k in range(T):
        tk = t[k]
        h = t[k + 1] - tk if k + 1 < T else 0.0
        wk = abs(tk)
        wk1 = abs(t[k + 1]) if k + 1 < T else 0.0
        for r in range(R):
            b = last[r]
            if k > b:
                continue
            in_win = k >= first
            seg = in_win and k < b  # the segment [t_k, t_k+1] lies in the window
            for i in range(n):
                x0 = e[k, r, i]
                a0 = abs(x0)
                if not (a0 <= tol[i]):
                    last_out[r, i] = k
                elif first_in[r, i] < 0:
                    first_in[r, i] = k
                if in_win and (a0 > peak[r, i] or a0 != a0):
                    if peak[r, i] == peak[r, i]:  # NaN, once in, stays (as np.max)
                        peak[r, i] = a0
                if in_win and samples:
                    n_abs[r, i] += a0
                    n_sq[r, i] += x0 * x0
                if seg:
                    q0 = x0 * x0
                    if rect:
                        s_abs[r, i] += a0 * h
                        s_sq[r, i] += q0 * h
                        s_tabs[r, i] += wk * a0 * h
                        s_tsq[r, i] += wk * q0 * h
                    else:
                        x1 = e[k + 1, r, i]
                        a1 = abs(x1)
                        q1 = x1 * x1
                        s_abs[r, i] += 0.5 * (a0 + a1) * h
                        s_sq[r, i] += 0.5 * (q0 + q1) * h
                        s_tabs[r, i] += 0.5 * (wk * a0 + wk1 * a1) * h
                        s_tsq[r, i] += 0.5 * (wk * q0 + wk1 * q1) * h
            if seg:
                for j in range(m):
                    y0, y1 = u[k, r, j], u[k + 1, r, j]
                    u_sq[r, j] += (y0 * y0 * h) if rect else 0.5 * (y0 * y0 + y1 * y1) * h
                    u_tv[r, j] += abs(y1 - y0)
                for j in range(mc):
                    y0, y1 = uc[k, r, j], uc[k + 1, r, j]
                    uc_sq[r, j] += (y0 * y0 * h) if rect else 0.5 * (y0 * y0 + y1 * y1) * h
    per = np.full((R, 9, n), np.nan)
    settle_all = np.full(R, np.nan)
    first_all = np.full(R, np.nan)
    energy = np.full(R, np.nan)
    chatter = np.full(R, np.nan)
    energy_cmd = np.full(R, np.nan)
    for r in range(R):
        b = last[r]
        if b < 0:
            continue
        lo_all = -1
        fi_all = -np.inf
        for i in range(n):
            lo = last_out[r, i]
            per[r, 7, i] = np.inf if lo + 1 > b else t[lo + 1]
            lo_all = max(lo_all, lo)
            fi = np.inf if first_in[r, i] < 0 else t[first_in[r, i]]
            per[r, 8, i] = fi
            fi_all = max(fi_all, fi)
        settle_all[r] = np.inf if lo_all + 1 > b else t[lo_all + 1]
        first_all[r] = fi_all
        a = first
        if a > b:
            continue
        for i in range(n):
            per[r, 2, i] = peak[r, i]
            if samples:
                N = b - a + 1
                per[r, 0, i] = np.sqrt(n_sq[r, i] / N)
                per[r, 1, i] = n_abs[r, i] / N
        D = t[b] - t[a]
        if not (b > a and D > 0):
            continue
        for i in range(n):
            if not samples:
                per[r, 0, i] = np.sqrt(s_sq[r, i] / D)
                per[r, 1, i] = s_abs[r, i] / D
            per[r, 3, i] = s_abs[r, i]
            per[r, 4, i] = s_sq[r, i]
            per[r, 5, i] = s_tabs[r, i]
            per[r, 6, i] = s_tsq[r, i]
        if m > 0:
            en = 0.0
            tv = 0.0
            for j in range(m):
                en += u_sq[r, j]
                tv += u_tv[r, j] / D
            energy[r] = en
            chatter[r] = tv
        if mc > 0:
            en = 0.0
            for j in range(mc):
                en += uc_sq[r, j]
            energy_cmd[r] = en
    return per, settle_all, energy, chatter, first_all, energy_cmd


# ==========================================================================
# fault-tolerance metrics: behaviour after each fault onset
# ==========================================================================
#
# These metrics look at the windows that follow the onsets of the faults (or other
# events) of a run. ``onsets`` has shape (..., k): k event times (s) per run, NaN for
# "no event" (runs of one batch may have different numbers of events), broadcast
# against the signal's batch dims. Equal onsets count once (concurrent faults), and
# the window of an onset ends at the next distinct onset, so windows never overlap:
#
#   window of onset t_f:  W(t_f) = [t_f, min(t_f + T_w, t_next)]   (T_w = `window`, s)
#
# A window starts at the first sample with t >= t_f (no interpolation). A run without
# any event gives NaN. ``valid`` has the meaning of the module docstring.

__all__ += [
    "post_fault_peak",
    "post_fault_iae",
    "post_fault_rms",
    "recovery_time",
    "saturation_fraction",
]


def _distinct_onsets(onsets, batch_shape: tuple[int, ...]) -> np.ndarray:
    """Onsets (*batch, k) sorted, repeated values replaced by NaN (NaN last)."""
    a = np.asarray(onsets, dtype=float)
    if a.ndim == 0:
        a = a[None]
    a = np.sort(np.broadcast_to(a, (*batch_shape, a.shape[-1])), axis=-1)  # NaN sort last
    if a.shape[-1] > 1:
        dup = np.concatenate([np.zeros((*batch_shape, 1), bool), a[..., 1:] == a[..., :-1]], axis=-1)
        a = np.where(dup, np.nan, a)
        a = np.sort(a, axis=-1)
    return a


def _next_onsets(a: np.ndarray) -> np.ndarray:
    """For each distinct onset the next one (inf after the last)."""
    nxt = np.concatenate([a[..., 1:], np.full((*a.shape[:-1], 1), np.nan)], axis=-1)
    return np.where(np.isnan(nxt), np.inf, nxt)


def _onset_windows(t, batch_shape, onsets, window, valid):
    """Masks (*batch, k, T) of the windows [t_f, min(t_f + window, t_next)], the onsets (*batch, k)."""
    if window is not None and not (float(window) > 0):
        raise ValueError(f"window: must be > 0 s, got {window!r}")
    a = _distinct_onsets(onsets, batch_shape)
    end = _next_onsets(a)
    if window is not None:
        end = np.minimum(end, a + float(window))
    base = _select(t, batch_shape, None, valid)  # (*batch, T) valid prefix
    with np.errstate(invalid="ignore"):
        mask = (t >= a[..., None]) & (t <= end[..., None]) & base[..., None, :]
    return mask, a


def _window_span(t, x, mask):
    """t, x (..., T, n) and mask (..., k, T) cut to the samples some window covers (less memory)."""
    cols = np.flatnonzero(np.any(mask.reshape(-1, t.size), axis=0))
    if cols.size == 0:
        return t[:1], x[..., :1, :], mask[..., :1]
    lo, hi = cols[0], cols[-1] + 1
    return t[lo:hi], x[..., lo:hi, :], mask[..., lo:hi]


def post_fault_peak(t, e, onsets, window, *, valid=None) -> np.ndarray:
    """Post-fault peak deviation per channel, ``max_f max_{t ∈ W(t_f)} |e_i(t)|``; (..., n).

    `e` in the channel's unit (m, rad); `onsets` (..., k) in s; `window` T_w in s. The
    largest deviation over the windows after every fault onset. NaN if no onset has
    a sample in its window (e.g. a fault-free run).
    """
    t = _check_t(t)
    e = _check_signal(e, "e", t.size)
    mask, _ = _onset_windows(t, e.shape[:-2], onsets, window, valid)
    t, e, mask = _window_span(t, e, mask)
    sel = np.any(mask, axis=-2)  # union of the windows (*batch, T)
    peak = np.max(np.where(sel[..., None], np.abs(e), -np.inf), axis=-2)
    return np.where(np.any(sel, axis=-1)[..., None], peak, np.nan)


def post_fault_iae(t, e, onsets, window, *, valid=None) -> np.ndarray:
    """Post-fault IAE per channel, ``Σ_f ∫_{W(t_f)} |e_i(t)| dt``; (..., n).

    Units: the channel's unit × s (m·s, rad·s). Trapezoidal rule inside each window;
    windows never overlap, so the sum is the integral over their union. NaN if no
    window has two samples.
    """
    t = _check_t(t)
    e = _check_signal(e, "e", t.size)
    mask, _ = _onset_windows(t, e.shape[:-2], onsets, window, valid)
    t, e, mask = _window_span(t, e, mask)
    per, _ = _trapz(t, np.abs(e)[..., None, :, :], mask)  # (*batch, k, n), NaN for empty windows
    return np.where(np.all(np.isnan(per), axis=-2), np.nan, np.nansum(per, axis=-2))


def post_fault_rms(t, x, onsets, window, *, valid=None) -> np.ndarray:
    """RMS per channel over the post-fault windows, ``sqrt(Σ_f ∫_W x_i² dt / Σ_f |W(t_f)|)``; (..., n).

    Used for the fault (or lumped disturbance) estimation error x = d̂ − d after the
    onsets, in the estimate's unit. NaN if no window has two samples.
    """
    t = _check_t(t)
    x = _check_signal(x, "x", t.size)
    mask, _ = _onset_windows(t, x.shape[:-2], onsets, window, valid)
    t, x, mask = _window_span(t, x, mask)
    per, dur = _trapz(t, (x * x)[..., None, :, :], mask)
    total = np.nansum(per, axis=-2)
    D = np.sum(dur, axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(D[..., None] > 0, np.sqrt(total / D[..., None]), np.nan)


def recovery_time(t, e, onsets, band, *, valid=None) -> np.ndarray:
    """Recovery time after the faults, ``max_f T_rec(t_f)``; returns (...,) in s.

    ``T_rec(t_f) = t_r − t_f`` with t_r the first sample time in [t_f, t_next) after
    which every channel stays in its band, ``|e_i| <= band_i`` for all i, up to (not
    including) the next distinct onset t_next, or to the end of the valid record. `band` is a scalar
    or one value per channel, in the channel's unit (m, rad), > 0. Never back in the
    band (the last sample judged is outside, or NaN): ``inf``. Never out of the band
    after the onset: the first sample's delay after t_f (0 on the sample grid). No
    onset with a sample: NaN. The result is a sample time, late by less than one step.
    """
    t = _check_t(t)
    e = _check_signal(e, "e", t.size)
    band = _check_tol(band)
    mask, a = _onset_windows(t, e.shape[:-2], onsets, None, valid)
    mask = mask & (t < _next_onsets(a)[..., None])  # the next onset's sample belongs to the next fault
    inside = np.all(np.abs(e) <= band, axis=-1)[..., None, :]  # (*batch, 1, T); NaN is outside
    idx = np.arange(t.size)
    last_out = np.max(np.where(mask & ~inside, idx, -1), axis=-1)  # (*batch, k)
    first_sel = np.argmax(mask, axis=-1)
    last_sel = t.size - 1 - np.argmax(mask[..., ::-1], axis=-1)
    k = np.maximum(last_out + 1, first_sel)
    tr = np.where(k > last_sel, np.inf, t[np.minimum(k, t.size - 1)] - np.nan_to_num(a))
    tr = np.where(np.any(mask, axis=-1), tr, np.nan)
    with np.errstate(invalid="ignore"):
        return np.where(np.all(np.isnan(tr), axis=-1), np.nan, np.nanmax(np.where(np.isnan(tr), -np.inf, tr), axis=-1))


def saturation_fraction(t, u, u_min, u_max, *, t_start=None, valid=None) -> np.ndarray:
    """Fraction of time any actuator is saturated; returns (...,), dimensionless in [0, 1].

    ``S = Σ_k h_k · 1[∃j: u_j(t_k) >= u_max_j or u_j(t_k) <= u_min_j] / Σ_k h_k`` over the
    control periods [t_k, t_k+1] of the selected window (h_k = t_k+1 − t_k; the command
    of sample k is held over its period). `u` is the *commanded* thruster force (..., T, m)
    in N, `u_min`/`u_max` (m,) its limits in N. NaN if the window has no period.
    """
    t, u, m = _prepare(t, u, "u", t_start, valid)
    lo, hi = np.asarray(u_min, dtype=float), np.asarray(u_max, dtype=float)
    sat = np.any((u >= hi) | (u <= lo), axis=-1)  # (..., T)
    seg, duration = _segments(t, m)
    h = np.diff(t)
    total = np.sum(np.where(seg & sat[..., :-1], h, 0.0), axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(duration > 0, total / duration, np.nan)
