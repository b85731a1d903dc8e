"""Fault detection from an observer residual: a threshold test and its scores.

The residual is a non-negative signal r(t) (..., T) that stays small while the plant
behaves as the observer's model predicts and grows when a fault acts, e.g. the norm of
the observer's output error ``r = ‖y − ŷ‖`` or of its disturbance estimate ``r = ‖d̂‖``
(`residual_from`). The detector raises an alarm at the first sample t_k ≥ t_from at
which r has stayed above the threshold J for at least `hold` seconds::

    alarm(t_k)  ⇔  r(t_j) > J  for every sample t_j ∈ [t_s, t_k],  t_k − t_s ≥ hold,

with t_s the first sample of the current run of exceedances (counted from t_from).
The threshold is either fixed (``threshold=J``, in the residual's unit) or adaptive,
learned per run from a fault-free calibration window [c0, c1] (s)::

    J = mean(r on [c0, c1]) + k · std(r on [c0, c1])        (population std)

Scores against the first fault onset t_f of a run (NaN when the run has no fault):

* false alarm: an alarm in [t_start, t_f) (any alarm at all on a fault-free run), 0/1;
* detection delay: t_alarm − t_f (s) of the first alarm at or after t_f, counting the
  exceedance runs from t_f; NaN when missed;
* missed detection: no alarm in [t_f, t_f + window], 0/1 (NaN on a fault-free run).

Averaged over a campaign's runs the 0/1 scores are the false-alarm rate (on fault-free
runs) and the missed-detection rate.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["ResidualDetector", "residual_from"]


def residual_from(x) -> np.ndarray:
    """Residual r = ‖x‖₂ over the last axis of x (..., T, n) → (..., T); NaN stays NaN."""
    return np.linalg.norm(np.asarray(x, dtype=float), axis=-1)


@dataclass(frozen=True)
class ResidualDetector:
    """Threshold test on a residual (module docstring).

    threshold : float or None
        Fixed threshold J (residual's unit). None: adaptive, from `calibration`.
    k : float
        Adaptive threshold J = mean + k·std over the calibration window (dimensionless).
    calibration : (float, float) or None
        Fault-free window [c0, c1] (s) the adaptive threshold is learned on.
    hold : float
        Seconds the residual must stay above J before the alarm (debounce), ≥ 0.
    t_start : float
        Alarms before t_start (s) are ignored (observer start-up transient).
    """

    threshold: float | None = None
    k: float = 3.0
    calibration: tuple[float, float] | None = None
    hold: float = 0.0
    t_start: float = 0.0

    def __post_init__(self):
        if (self.threshold is None) == (self.calibration is None):
            raise ValueError("detector: give either a fixed threshold or a calibration window [c0, c1] for an adaptive one")
        if self.threshold is not None and not self.threshold > 0:
            raise ValueError(f"threshold: must be > 0, got {self.threshold!r}")
        if self.calibration is not None and not (len(self.calibration) == 2 and self.calibration[0] < self.calibration[1]):
            raise ValueError(f"calibration: needs [c0, c1] with c0 < c1, got {self.calibration!r}")
        if not self.hold >= 0:
            raise ValueError(f"hold: must be >= 0 s, got {self.hold!r}")
        if not self.k >= 0:
            raise ValueError(f"k: must be >= 0, got {self.k!r}")

    def thresholds(self, t, r) -> np.ndarray:
        """Threshold J per run (...,)."""
        t, r = np.asarray(t, dtype=float), np.asarray(r, dtype=float)
        if self.threshold is not None:
            return np.full(r.shape[:-1], float(self.threshold))
        c0, c1 = self.calibration
        w = (t >= c0) & (t <= c1)
        if not w.any():
            raise ValueError(f"calibration: no sample in [{c0}, {c1}] s")
        rw = r[..., w]
        return np.mean(rw, axis=-1) + self.k * np.std(rw, axis=-1)

    def alarm_time(self, t, r, *, t_from=None, valid=None) -> np.ndarray:
        """First alarm time (...,) at or after t_from (s; scalar or per run), NaN if none."""
        t, r = np.asarray(t, dtype=float), np.asarray(r, dtype=float)
        J = self.thresholds(t, r)
        t_from = np.maximum(self.t_start, np.asarray(self.t_start if t_from is None else t_from, dtype=float))
        sel = t >= t_from[..., None]
        if valid is not None:
            sel = sel & np.logical_and.accumulate(np.asarray(valid, dtype=bool), axis=-1)
        above = sel & (r > J[..., None])  # NaN residual compares False
        idx = np.arange(t.size)
        last_below = np.maximum.accumulate(np.where(~above, idx, -1), axis=-1)
        run_start = t[np.minimum(last_below + 1, t.size - 1)]
        fire = above & (t - run_start >= self.hold - 1e-12)
        first = np.argmax(fire, axis=-1)
        return np.where(np.any(fire, axis=-1), t[first], np.nan)

    def scores(self, t, r, onsets, window: float, *, valid=None) -> dict[str, np.ndarray]:
        """False alarm (0/1), detection delay (s) and missed detection (0/1) per run (module docstring).

        `onsets` (..., k) are the fault onsets (s), NaN for none; `window` (s) is how long
        after the first onset a detection still counts.
        """
        r = np.asarray(r, dtype=float)
        a = np.asarray(onsets, dtype=float)
        a = np.broadcast_to(a if a.ndim else a[None], (*r.shape[:-1], a.shape[-1] if a.ndim else 1))
        with np.errstate(invalid="ignore"):
            t_f = np.where(np.all(np.isnan(a), axis=-1), np.nan, np.nanmin(np.where(np.isnan(a), np.inf, a), axis=-1))
        faulty = np.isfinite(t_f)
        first = self.alarm_time(t, r, valid=valid)
        false_alarm = np.where(faulty, first < t_f, np.isfinite(first)).astype(float)
        after = self.alarm_time(t, r, t_from=np.where(faulty, t_f, np.inf), valid=valid)
        delay = after - t_f
        missed = ~(delay <= window)
        return {
            "false_alarm": false_alarm,
            "delay": np.where(faulty & ~missed, delay, np.nan),
            "missed": np.where(faulty, missed.astype(float), np.nan),
        }
