"""Fault-tolerance metrics and the residual detector on synthetic signals with hand-computed answers."""

import numpy as np
import pytest

from auvftc import metrics as M
from auvftc.detection import ResidualDetector, residual_from

T = np.arange(0.0, 10.0 + 1e-9, 0.5)  # 21 samples, h = 0.5 s


def _box(lo, hi, amp=1.0):
    """e(t) = amp on [lo, hi], 0 elsewhere (one channel)."""
    e = np.zeros((T.size, 1))
    e[(T >= lo - 1e-12) & (T <= hi + 1e-12), 0] = amp
    return e


def test_post_fault_peak_iae_rms_by_hand():
    e = _box(4.0, 6.0)
    # window [4, 7]: ∫|e| = 2 (flat 4..6) + 0.25 (trapezoid 6..6.5) = 2.25 m·s; peak 1
    assert M.post_fault_iae(T, e, [4.0], 3.0)[0] == pytest.approx(2.25)
    assert M.post_fault_peak(T, e, [4.0], 3.0)[0] == 1.0
    # window [4, 8]: ∫e² = 2.25 over 4 s -> RMS 0.75
    assert M.post_fault_rms(T, e, [4.0], 4.0)[0] == pytest.approx(0.75)
    # a window that ends before the box: [1, 3] holds zeros only
    assert M.post_fault_peak(T, e, [1.0], 2.0)[0] == 0.0 and M.post_fault_iae(T, e, [1.0], 2.0)[0] == 0.0


def test_two_onsets_windows_end_at_the_next_onset_and_duplicates_count_once():
    e = _box(4.0, 6.0)
    # onsets 4 and 5 with window 3: windows [4, 5] and [5, 8]; IAE = 1 + (1 + 0.25) = 2.25 (no double counting)
    assert M.post_fault_iae(T, e, [5.0, 4.0], 3.0)[0] == pytest.approx(2.25)
    assert M.post_fault_iae(T, e, [4.0, 4.0, np.nan], 3.0)[0] == pytest.approx(2.25)


def test_recovery_time_by_hand():
    e = _box(4.0, 6.0)
    # last sample out of the ±0.5 band is t = 6, so back in (and staying) at 6.5: T_rec = 6.5 − 4 = 2.5 s
    assert M.recovery_time(T, e, [4.0], 0.5) == pytest.approx(2.5)
    assert M.recovery_time(T, e, [3.2], 0.5) == pytest.approx(6.5 - 3.2)  # onset between samples
    assert M.recovery_time(T, e, [4.0], 2.0) == pytest.approx(0.0)       # never out of a wide band
    assert M.recovery_time(T, _box(4.0, 10.0), [4.0], 0.5) == np.inf    # never back
    assert np.isnan(M.recovery_time(T, e, [np.nan], 0.5))                 # fault-free run
    # two channels: both must be inside; the second leaves its band until t = 7
    e2 = np.concatenate([e, _box(4.0, 7.0, 0.3)], axis=1)
    assert M.recovery_time(T, e2, [4.0], [0.5, 0.2]) == pytest.approx(3.5)
    # two onsets: after 1 s the error stays in the band until the second onset (whose sample is not
    # judged for the first), T_rec(1) = 0.0; after 4 s it is 2.5; the metric is the worst: 2.5
    assert M.recovery_time(T, e, [1.0, 4.0], 0.5) == pytest.approx(2.5)
    assert M.recovery_time(T, e, [1.0, 4.0], 0.5) == M.recovery_time(T, e, [4.0], 0.5)


def test_batch_of_runs_with_different_onsets_and_a_fault_free_run():
    e = np.stack([_box(4.0, 6.0), _box(2.0, 3.0, 2.0), _box(4.0, 6.0)])  # (3, T, 1)
    on = np.array([[4.0], [2.0], [np.nan]])
    peak = M.post_fault_peak(T, e, on, 3.0)[:, 0]
    assert peak[0] == 1.0 and peak[1] == 2.0 and np.isnan(peak[2])
    rec = M.recovery_time(T, e, on, 0.5)
    assert rec[0] == pytest.approx(2.5) and rec[1] == pytest.approx(1.5) and np.isnan(rec[2])
    # the batch result equals the runs one by one
    for i in range(2):
        assert M.post_fault_iae(T, e[i], on[i], 3.0) == pytest.approx(M.post_fault_iae(T, e, on, 3.0)[i])


def test_valid_prefix_cuts_the_windows():
    e = _box(4.0, 6.0)
    valid = T <= 5.0
    # only [4, 5] is valid: IAE 1, and the recovery is judged on the valid part (out until its end): inf
    assert M.post_fault_iae(T, e, [4.0], 3.0, valid=valid)[0] == pytest.approx(1.0)
    assert M.recovery_time(T, e, [4.0], 0.5, valid=valid) == np.inf


def test_saturation_fraction_by_hand():
    u = np.zeros((T.size, 2))
    u[(T >= 4) & (T < 6), 0] = 10.0   # samples 4, 4.5, 5, 5.5 at the upper limit of thruster 0
    u[(T >= 5) & (T < 7), 1] = -10.0  # 5 .. 6.5 at the lower limit of thruster 1
    # saturated periods start at 4, 4.5, 5, 5.5, 6, 6.5: 6 × 0.5 s of 10 s
    assert M.saturation_fraction(T, u, [-10.0, -10.0], [10.0, 10.0]) == pytest.approx(0.3)
    assert M.saturation_fraction(T, u, [-20.0, -20.0], [20.0, 20.0]) == 0.0
    assert M.saturation_fraction(T, u, [-10.0, -10.0], [10.0, 10.0], t_start=5.0) == pytest.approx(2.0 / 5.0)


def test_fixed_threshold_detector_delay_false_alarm_missed():
    r = np.zeros(T.size)
    r[T >= 5.5] = 2.0                    # fault at 5 s shows in the residual from 5.5 s
    det = ResidualDetector(threshold=1.0)
    sc = det.scores(T, r, [5.0], 3.0)
    assert sc["delay"] == pytest.approx(0.5) and sc["missed"] == 0.0 and sc["false_alarm"] == 0.0
    # with a 1 s hold the alarm comes at 6.5 s
    assert ResidualDetector(threshold=1.0, hold=1.0).scores(T, r, [5.0], 3.0)["delay"] == pytest.approx(1.5)
    # too short a window: missed, no delay
    sc = det.scores(T, r, [5.0], 0.25)
    assert sc["missed"] == 1.0 and np.isnan(sc["delay"])
    # a spike before the fault is a false alarm; an alarm on a fault-free run too
    r2 = r.copy()
    r2[T == 2.0] = 5.0
    assert det.scores(T, r2, [5.0], 3.0)["false_alarm"] == 1.0
    ff = det.scores(T, r2, [np.nan], 3.0)
    assert ff["false_alarm"] == 1.0 and np.isnan(ff["missed"]) and np.isnan(ff["delay"])
    # ignored before t_start
    assert ResidualDetector(threshold=1.0, t_start=3.0).scores(T, r2, [5.0], 3.0)["false_alarm"] == 0.0


def test_adaptive_threshold_is_mean_plus_k_std_of_the_calibration_window():
    r = np.where(np.arange(T.size) % 2 == 0, 1.0, 3.0)  # alternating 1, 3: mean 2, std 1
    r[T >= 7.0] = 4.5
    det = ResidualDetector(k=2.0, calibration=(0.0, 4.5))
    assert det.thresholds(T, r) == pytest.approx(4.0)
    sc = det.scores(T, r, [6.8], 2.0)
    assert sc["delay"] == pytest.approx(0.2) and sc["false_alarm"] == 0.0
    # batch: two runs, their own thresholds
    rb = np.stack([r, np.where(T >= 7.0, 3.5, r) * np.where(T <= 4.5, 2.0, 1.0)])  # run 1: mean 4, std 2 -> J = 8
    assert det.thresholds(T, rb) == pytest.approx([4.0, 8.0])
    assert det.scores(T, rb, [[6.8], [6.8]], 2.0)["missed"].tolist() == [0.0, 1.0]


def test_residual_is_the_norm_and_the_detector_rejects_bad_settings():
    assert residual_from(np.array([[3.0, 4.0]]))[0] == 5.0
    for kw in ({}, {"threshold": 1.0, "calibration": (0, 1)}, {"threshold": -1.0}, {"calibration": (2, 1)}, {"threshold": 1.0, "hold": -1}):
        with pytest.raises(ValueError):
            ResidualDetector(**kw)


def test_scenario_metrics_include_the_fault_tolerance_metrics(tmp_path):
    """A faulty run has the ft_* and saturated_fraction keys; the detector's scores with a detector section."""
    from auvftc.scenario import scenario_from_text
    from auvftc.scenario.batch import build_batch
    from auvftc.scenario.build import build

    text = """\
name: ftc
vehicle: pool_robot_60kg
initial: {eta: [0.2, 0.0, 0.0, 0.0, 0.0, 0.0]}
timing: {duration: 4.0, dt_control: 0.05}
reference: {type: set_point, eta: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]}
controller: {type: pd, kp: 40.0, kd: 120.0}
actuators:
  faults:
    - {type: loss_of_effectiveness, thrusters: [0], magnitude: 0.5, onset: 2.0}
metrics: {fault_window: 1.5, recovery_band: 0.02}
"""
    sc = scenario_from_text(text)
    res = build(sc).run()
    m = res.metrics
    e = res.tracking_error()
    assert m["ft_peak_x"] == pytest.approx(np.max(np.abs(e[(res.t >= 2.0) & (res.t <= 3.5), 0])))
    assert m["ft_recovery"] == pytest.approx(M.recovery_time(res.t, e, [2.0], 0.02))
    assert m["saturated_fraction"] == pytest.approx(M.saturation_fraction(res.t, res.u_cmd, *(build(sc).actuators.thrusters.u_min, build(sc).actuators.thrusters.u_max)))
    # batched: the same numbers per run
    rb = build_batch([sc, sc]).run(record="metrics")
    assert rb.metrics["ft_iae_x"][1] == pytest.approx(m["ft_iae_x"])
    with pytest.raises(Exception, match="recovery_band"):
        scenario_from_text(text.replace("recovery_band: 0.02", "recovery_band: -1"))


def test_detector_scores_of_an_observer_run_equal_the_detector_on_its_logged_residual():
    import yaml

    from auvftc.scenario import load_scenario, scenario_from_text
    from auvftc.scenario.build import build

    data = yaml.safe_load(load_scenario("s003_ismc").text)
    data["timing"]["duration"] = 20.0
    data["environment"]["disturbances"][0].update(start=12.0, duration=3.0)
    data["metrics"].update(fault_events=["disturbances"], fault_window=5.0,
                           detector={"residual": "disturbance", "calibration": [4.0, 11.0], "k": 4.0})
    res = build(scenario_from_text(yaml.safe_dump(data))).run()
    m = res.metrics
    det = ResidualDetector(k=4.0, calibration=(4.0, 11.0))
    want = det.scores(res.t, residual_from(res.estimates["disturbance"]), [12.0], 5.0, valid=res.valid)
    for k in ("false_alarm", "delay", "missed"):
        np.testing.assert_equal(m[f"fdi_{k}"], want[k])
    assert m["ft_peak_x"] >= 0 and "ft_est_rms_x" in m  # the ESO estimates the lumped disturbance
