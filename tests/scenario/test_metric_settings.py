"""The scenario's `metrics:` settings choose the metric definitions (integral rule, mean, smoothing)."""

import numpy as np
import pytest

from auvftc import metrics as M
from auvftc import simulate
from auvftc.scenario import scenario_from_text

BASE = """\
name: t
vehicle: pool_robot_60kg
initial:
  eta: [0.3, 0.0, 0.0, 0.0, 0.0, 0.2]
timing:
  duration: 4.0
  dt_control: 0.05
reference:
  type: set_point
  eta: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
controller:
  type: pd
  kp: 200.0
  kd: 100.0
"""


def _run(extra: str = ""):
    return simulate(scenario_from_text(BASE + extra, "t.yaml"))


def test_default_definitions_are_trapezoid_time_mean_and_both_energies():
    res = _run()
    t, e = res.t, res.tracking_error()
    np.testing.assert_allclose(res.metrics["itae_x"], M.itae(t, e)[..., 0], rtol=1e-12)
    np.testing.assert_allclose(res.metrics["rms_psi"], M.rms(t, e)[..., -1], rtol=1e-12)
    np.testing.assert_allclose(res.metrics["energy"], M.control_energy(t, res.u_applied), rtol=1e-12)
    np.testing.assert_allclose(res.metrics["energy_commanded"], M.control_energy(t, res.u_cmd), rtol=1e-12)
    # the PD saturates the ±20 N thrusters at the start: the commanded energy is the larger
    assert np.abs(res.u_cmd).max() > np.abs(res.u_applied).max()
    assert res.metrics["energy_commanded"] > res.metrics["energy"]
    assert "settling_all_movavg" not in res.metrics


def test_rectangle_rule_sample_mean_and_smoothing_are_applied():
    res = _run("metrics:\n  tol: 0.05\n  integral_rule: rectangle\n  mean: samples\n  smoothing_window: 0.5\n")
    t, e = res.t, res.tracking_error()
    for key, fn in (("itae", M.itae), ("itse", M.itse), ("ise", M.ise), ("iae", M.iae)):
        np.testing.assert_allclose(res.metrics[f"{key}_x"], fn(t, e, rule="rectangle")[..., 0], rtol=1e-12, err_msg=key)
        assert res.metrics[f"{key}_x"] != pytest.approx(fn(t, e)[..., 0], rel=1e-6), key  # not the trapezoid
    np.testing.assert_allclose(res.metrics["rms_x"], M.rms(t, e, weighting="samples")[..., 0], rtol=1e-12)
    np.testing.assert_allclose(res.metrics["mate_psi"], M.mate(t, e, weighting="samples")[..., -1], rtol=1e-12)
    np.testing.assert_allclose(res.metrics["energy_commanded"], M.control_energy(t, res.u_cmd, rule="rectangle"), rtol=1e-12)
    smooth = M.moving_average(t, e, 0.5)
    assert res.metrics["settling_all_movavg"] == M.settling_time(t, smooth, 0.05, all_channels=True)
    assert res.metrics["first_entry_all_movavg"] == M.first_entry_time(t, smooth, 0.05, all_channels=True)
    assert np.isfinite(res.metrics["settling_all_movavg"])


def test_tracking_error_against_the_reference_model_needs_one():
    from auvftc.scenario import ScenarioError

    with pytest.raises(ScenarioError, match=r"t\.yaml:\d+: metrics\.tracking_error: controller 'pd' has no reference model"):
        _run("metrics:\n  tracking_error: reference_model\n")


def test_tracking_error_against_the_reference_model():
    import yaml

    from auvftc.rotations import wrap_angle
    from auvftc.scenario import load_scenario
    from auvftc.scenario.batch import build_batch

    d = yaml.safe_load(load_scenario("s000_rnn_smo").text)
    d["timing"]["duration"] = 2.0
    d["actuators"]["faults"] = []
    d["metrics"] = {"t_start": 0.0, "tol": 0.05, "tracking_error": "reference_model"}
    sc = scenario_from_text(yaml.safe_dump(d), "s000.yaml")
    res = simulate(sc)
    eta_R = res.diagnostics["eta_R"]
    e = res.eta[..., list(res.dofs)] - eta_R
    e[..., 2] = wrap_angle(e[..., 2])
    np.testing.assert_allclose(res.metrics["rms_x"], M.rms(res.t, e)[0], rtol=1e-12)
    np.testing.assert_allclose(res.metrics["itae_psi"], M.itae(res.t, e)[2], rtol=1e-12)
    # not the error against η_d (the reference model lags the figure-8)
    assert res.metrics["rms_y"] < 0.5 * M.rms(res.t, res.tracking_error())[1]
    # a campaign recording only the metrics still logs η_R and gets the same values
    lean = build_batch([sc, sc]).run(record="metrics")
    assert set(lean.diagnostics) == {"eta_R"}
    np.testing.assert_allclose(np.asarray(lean.metrics["rms_x"]), res.metrics["rms_x"], rtol=1e-12)
