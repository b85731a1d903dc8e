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

The selected samples always form one contiguous window ``[t_a, t_b]``.
Integrals use the trapezoidal rule over that window; a window with fewer than
two samples (zero duration) gives NaN, never a misleading 0. Time weights
(ITAE, ITSE) use the absolute time ``|t|`` of the record, not the time since
``t_start``.

Where the metrics come from
---------------------------
* 002 (ARL-NTSMC) Table 2: MATE per DOF (:func:`mate`), convergence time
  (:func:`settling_time` with ``all_channels=True, tol=0.01``), consumption
  ``∫ Σ u_i² dt`` (:func:`consumption` = :func:`control_energy`).
* 003 (MIMO-ESO ISMC) Table II: per-channel RMS error (:func:`rms`); §6.1
  control effort as RMS of U (:func:`rms` applied to ``u``).
* 004 (FTFTARSMC) Table 3, §5.4: ITAE ``∫|e·t|dt`` (:func:`itae`), ITASE
  ``∫ t|e|² dt`` (:func:`itase` = :func:`itse`), IASE ``∫|e|² dt``
  (:func:`iase` = :func:`ise`).
* 000 §7 (velocity estimate settles in ≈3 s): :func:`settling_time` on the
  estimation error. 003 Fig. 6 / 001 §7 / 000 §7 (control fluctuations,
  chattering, "control output mutation"): :func:`chattering`,
  :func:`control_energy`.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Literal

import numba as nb
import numpy as np

__all__ = [
    "angle_error",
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
    "control_energy",
    "consumption",
    "chattering",
    "summarize",
    "summarize_reference",
]

Weighting = Literal["time", "samples"]

_TWO_PI = 2.0 * np.pi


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


# --------------------------------------------------------------------------
# integration kernels (vectorised; no loop over time or batch)
# --------------------------------------------------------------------------


def _segments(t: np.ndarray, mask: np.ndarray):
    """Intervals [t_k, t_k+1] with both ends selected, and their total length."""
    seg = mask[..., :-1] & mask[..., 1:]
    duration = np.sum(np.where(seg, np.diff(t), 0.0), axis=-1)
    return seg, duration


def _trapz(t: np.ndarray, g: np.ndarray, mask: np.ndarray):
    """Trapezoidal ∫ g dt over the selected window; g (..., T, n) -> (..., n)."""
    seg, duration = _segments(t, mask)
    gm = np.where(mask[..., None], g, 0.0)
    area = 0.5 * (gm[..., :-1, :] + gm[..., 1:, :]) * np.diff(t)[:, None]
    total = np.sum(np.where(seg[..., None], area, 0.0), axis=-2)
    return np.where(duration[..., None] > 0, total, np.nan), duration


def _mean(t: np.ndarray, g: np.ndarray, mask: np.ndarray, weighting: str) -> np.ndarray:
    """Time average (1/D)∫g dt, or the plain mean over the selected samples."""
    _check_weighting(weighting)
    with np.errstate(invalid="ignore", divide="ignore"):
        if weighting == "time":
            total, duration = _trapz(t, g, mask)
            return total / duration[..., None]
        count = np.sum(mask, axis=-1)
        total = np.sum(np.where(mask[..., None], g, 0.0), axis=-2)
        return np.where(count[..., None] > 0, total / count[..., None], np.nan)


# --------------------------------------------------------------------------
# angles
# --------------------------------------------------------------------------


def angle_error(a, b) -> np.ndarray:
    """Angle difference ``a - b`` wrapped to (-π, π], elementwise; any shape.

    Use it for roll/pitch/yaw tracking errors, so that 179° against -179° is
    an error of -2° (magnitude 2°), not 358°. Exact (no rounding) whenever
    |a - b| < π.
    """
    d = np.subtract(np.asarray(a, dtype=float), np.asarray(b, dtype=float))
    w = d - _TWO_PI * np.round(d / _TWO_PI)
    return np.where(w <= -np.pi, w + _TWO_PI, w)


# --------------------------------------------------------------------------
# integral error metrics
# --------------------------------------------------------------------------


def iae(t, e, *, t_start=None, valid=None) -> np.ndarray:
    """Integral of absolute error, ``IAE_i = ∫ |e_i(t)| dt``; returns (..., n).

    Generic metric (trapezoidal rule over the selected window).
    """
    t, e, m = _prepare(t, e, "e", t_start, valid)
    return _trapz(t, np.abs(e), m)[0]


def ise(t, e, *, t_start=None, valid=None) -> np.ndarray:
    """Integral of squared error, ``ISE_i = ∫ e_i(t)² dt``; returns (..., n).

    This is also the **IASE** of 004 Table 3 (§5.4: ``IASE = ∫|e_3(t)|² dt``,
    per component), exported as :func:`iase`.
    """
    t, e, m = _prepare(t, e, "e", t_start, valid)
    return _trapz(t, e * e, m)[0]


def itae(t, e, *, t_start=None, valid=None) -> np.ndarray:
    """Integral of time-weighted absolute error, ``ITAE_i = ∫ |t|·|e_i(t)| dt``.

    Returns (..., n). Identical to 004 Table 3's ITAE (§5.4:
    ``ITAE = ∫|e_3(t)·t| dt``, per component). The weight is the absolute
    record time, also when ``t_start`` is given.
    """
    t, e, m = _prepare(t, e, "e", t_start, valid)
    return _trapz(t, np.abs(t)[:, None] * np.abs(e), m)[0]


def itse(t, e, *, t_start=None, valid=None) -> np.ndarray:
    """Integral of time-weighted squared error, ``ITSE_i = ∫ |t|·e_i(t)² dt``.

    Returns (..., n). This is also the **ITASE** of 004 Table 3 (§5.4:
    ``ITASE = ∫ t|e_3(t)|² dt``, per component), exported as :func:`itase`.
    The weight is the absolute record time, also when ``t_start`` is given.
    """
    t, e, m = _prepare(t, e, "e", t_start, valid)
    return _trapz(t, np.abs(t)[:, None] * (e * e), m)[0]


#: 004 Table 3 IASE = ∫|e|² dt  (same function as :func:`ise`).
iase = ise
#: 004 Table 3 ITASE = ∫ t|e|² dt  (same function as :func:`itse`).
itase = itse


# --------------------------------------------------------------------------
# average / peak error metrics
# --------------------------------------------------------------------------


def rms(t, e, *, t_start=None, valid=None, weighting: Weighting = "time") -> np.ndarray:
    """Root-mean-square error per channel; returns (..., n).

    ``weighting="time"`` (default): ``sqrt( (1/D) ∫ e_i² dt )`` with D the
    window duration (trapezoidal; insensitive to non-uniform sampling).
    ``weighting="samples"``: ``sqrt( (1/N) Σ_k e_i(t_k)² )`` over the N
    selected samples, the literal definition of 003 Table II (§6,
    ``‖e‖_RMS = sqrt(1/N Σ ‖e(i)‖²)``, computed per channel as the table
    reports). On a uniform grid the two differ only by the end-point weights.
    Applied to ``u`` it is the "RMS of U" control-effort measure of 003 §6.1.
    """
    t, e, m = _prepare(t, e, "e", t_start, valid)
    return np.sqrt(_mean(t, e * e, m, weighting))


def mate(t, e, *, t_start=None, valid=None, weighting: Weighting = "time") -> np.ndarray:
    """Mean absolute tracking error per channel (002 Table 2, §12); (..., n).

    002 defines MATE as the mean absolute tracking error from t = 0 to the end
    of the run, per DOF. ``weighting="time"`` (default): ``(1/D) ∫ |e_i| dt``
    = IAE / duration. ``weighting="samples"``: ``(1/N) Σ_k |e_i(t_k)|``.
    """
    t, e, m = _prepare(t, e, "e", t_start, valid)
    return _mean(t, np.abs(e), m, weighting)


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

    Also used for the estimation-error settling of 000 §7 (≈3 s).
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


# --------------------------------------------------------------------------
# control effort
# --------------------------------------------------------------------------


def control_energy(t, u, *, t_start=None, valid=None) -> np.ndarray:
    """Control energy ``∫ Σ_i u_i(t)² dt`` summed over channels; returns (...,).

    This is 002's "consumption" (Table 2 footnote: ``∫ Σ_i u_i² dt`` over the
    thrusters, reported in 10⁹ N²), exported as :func:`consumption`. For the
    per-channel values use :func:`ise` on ``u``.
    """
    return np.sum(ise(t, u, t_start=t_start, valid=valid), axis=-1)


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
) -> dict[str, np.ndarray]:
    """Flat, deterministically ordered dict of named metrics for a table.

    Keys, in this order (``<d>`` runs over ``dofs_names``):

    ``rms_<d>``, ``mate_<d>``, ``max_abs_<d>``, ``iae_<d>``, ``ise_<d>``,
    ``itae_<d>``, ``itse_<d>`` (metric-major), ``settling_<d>`` (per channel,
    with ``tol``, over the whole record: ``t_start`` does not apply), ``settling_all`` (all channels at once: 002's convergence
    time), then, if ``u`` is given, ``energy`` (:func:`control_energy`) and
    ``chattering`` (:func:`chattering` summed over the u channels).

    Each value has the batch shape (...,) of ``e``. The 004 names ITASE/IASE
    are ``itse_<d>``/``ise_<d>``. Angle channels of ``e`` must already be
    wrapped (:func:`angle_error`); values are in SI units (rad, not deg).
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
    tol_a = _check_tol(tol)
    if tol_a.ndim <= 1 and tol_a.size in (1, e.shape[-1]) and (u is None or u.shape[:-2] == e.shape[:-2]):
        return _summarize_compiled(t, e, u, names, t_start, tol_a, valid)
    return summarize_reference(t, e, u, dofs_names=names, t_start=t_start, tol=tol, valid=valid)


def summarize_reference(t, e, u=None, *, dofs_names, t_start=0.0, tol=0.01, valid=None) -> dict[str, np.ndarray]:
    """:func:`summarize` from the metric functions above (the readable reference of the compiled path)."""
    t = _check_t(t)
    e = _check_signal(e, "e", t.size)
    names = list(dofs_names)
    kw = {"t_start": t_start, "valid": valid}
    out: dict[str, np.ndarray] = {}
    for key, fn in _PER_DOF:
        values = fn(t, e, **kw)
        for i, name in enumerate(names):
            out[f"{key}_{name}"] = values[..., i]
    # settling is a time measured from the start of the record, so t_start does not apply
    per_channel = settling_time(t, e, tol, valid=valid)
    for i, name in enumerate(names):
        out[f"settling_{name}"] = per_channel[..., i]
    out["settling_all"] = settling_time(t, e, tol, all_channels=True, valid=valid)
    if u is not None:
        out["energy"] = control_energy(t, u, **kw)
        out["chattering"] = np.sum(chattering(t, u, **kw), axis=-1)
    return out


# --------------------------------------------------------------------------
# compiled summary: every metric of `summarize` in one pass per run
# --------------------------------------------------------------------------


def _time_major(x: np.ndarray, n_t: int) -> np.ndarray:
    """x (..., T, c) as a C-contiguous (T, R, c) array: a view when x is the moveaxis view of a
    time-major buffer (the simulation's logs), a copy otherwise."""
    xt = np.moveaxis(x.reshape((-1, n_t, x.shape[-1])), 1, 0)
    return xt if xt.flags.c_contiguous else np.ascontiguousarray(xt)


def _summarize_compiled(t, e, u, names, t_start, tol, valid) -> dict[str, np.ndarray]:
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
    tol_n = np.ascontiguousarray(np.broadcast_to(tol, (n,)), dtype=float)
    per, settle_all, energy, chatter = _summary_kernel(t, eT, uT, first, np.ascontiguousarray(last), tol_n)
    out: dict[str, np.ndarray] = {}
    for j, (key, _) in enumerate(_PER_DOF):
        for i, name in enumerate(names):
            out[f"{key}_{name}"] = per[:, j, i].reshape(batch)
    for i, name in enumerate(names):
        out[f"settling_{name}"] = per[:, len(_PER_DOF), i].reshape(batch)
    out["settling_all"] = settle_all.reshape(batch)
    if u is not None:
        out["energy"] = energy.reshape(batch)
        out["chattering"] = chatter.reshape(batch)
    return out


@nb.njit(cache=True)
def _summary_kernel(t, e, u, first, last, tol):
    """Per run r: rms, mate, max_abs, iae, ise, itae, itse, settling per channel (R, 8, n),
    settling of all channels (R,), energy and summed chattering of u (R,).

    e (T, R, n) and u (T, R, m) are time-major (one pass in memory order). Window
    [first, last[r]]: trapezoidal integrals with time weights |t|, means over its
    duration, NaN if it has fewer than two samples; peak NaN if empty or if a value in it
    is NaN. Settling on [0, last[r]]: the first sample after the last one outside tol (NaN
    counts as outside), inf if the last is outside, NaN if no sample is selected.
    """
    T, R, n = e.shape
    m = u.shape[2]
    s_abs = np.zeros((R, n))
    s_sq = np.zeros((R, n))
    s_tabs = np.zeros((R, n))
    s_tsq = np.zeros((R, n))
    peak = np.full((R, n), -np.inf)
    last_out = np.full((R, n), -1)
    u_sq = np.zeros((R, m))
    u_tv = np.zeros((R, m))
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
                if in_win and (a0 > peak[r, i] or a0 != a0):
                    if peak[r, i] == peak[r, i]:  # NaN, once in, stays (as np.max)
                        peak[r, i] = a0
                if seg:
                    x1 = e[k + 1, r, i]
                    a1 = abs(x1)
                    q0, q1 = x0 * x0, x1 * x1
                    s_abs[r, i] += 0.5 * (a0 + a1) * h
                    s_sq[r, i] += 0.5 * (q0 + q1) * h
                    s_tabs[r, i] += 0.5 * (wk * a0 + wk1 * a1) * h
                    s_tsq[r, i] += 0.5 * (wk * q0 + wk1 * q1) * h
            if seg:
                for j in range(m):
                    y0, y1 = u[k, r, j], u[k + 1, r, j]
                    u_sq[r, j] += 0.5 * (y0 * y0 + y1 * y1) * h
                    u_tv[r, j] += abs(y1 - y0)
    per = np.full((R, 8, n), np.nan)
    settle_all = np.full(R, np.nan)
    energy = np.full(R, np.nan)
    chatter = np.full(R, np.nan)
    for r in range(R):
        b = last[r]
        if b < 0:
            continue
        lo_all = -1
        for i in range(n):
            lo = last_out[r, i]
            per[r, 7, i] = np.inf if lo + 1 > b else t[lo + 1]
            lo_all = max(lo_all, lo)
        settle_all[r] = np.inf if lo_all + 1 > b else t[lo_all + 1]
        a = first
        if a > b:
            continue
        for i in range(n):
            per[r, 2, i] = peak[r, i]
        D = t[b] - t[a]
        if not (b > a and D > 0):
            continue
        for i in range(n):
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
    return per, settle_all, energy, chatter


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
