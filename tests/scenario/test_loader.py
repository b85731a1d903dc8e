"""Scenario files: valid ones load; malformed ones are rejected naming the key and the line."""

import re
import textwrap

import pytest

from auvftc.scenario import ScenarioError, list_scenarios, load_scenario, scenario_from_text

BASE = """\
name: t
vehicle: pool_robot_60kg
initial:
  eta: [0.1, 0.0, 0.0, 0.0, 0.0, 0.0]
timing:
  duration: 1.0
  dt_control: 0.1
reference:
  type: set_point
  eta: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
controller:
  type: pd
  kp: 10.0
  kd: 10.0
"""


def test_base_is_valid():
    sc = scenario_from_text(BASE, "base.yaml")
    assert sc.model.timing.substeps == 1
    assert sc.model.controller.params == {"kp": 10.0, "kd": 10.0}


def test_every_bundled_scenario_loads():
    names = list_scenarios()
    assert names
    for name in names:
        assert load_scenario(name).name == name


def _replace(old, new):
    assert old in BASE, old
    return BASE.replace(old, new)


# (file text, key path expected in the message, line expected, words expected)
MALFORMED = [
    (BASE + "colour: blue\n", "colour", 15, "unknown key"),
    (_replace("name: t\n", ""), "name", None, "missing"),
    (_replace("  duration: 1.0\n", "  duration: -1.0\n"), "timing.duration", 6, "greater than 0"),
    (_replace("  dt_control: 0.1\n", "  dt_control: 0.0\n"), "timing.dt_control", 7, "greater than 0"),
    (_replace("  dt_control: 0.1\n", "  dt_control: 0.1\n  dt_plant: 0.03\n"), "timing", 5, "not an integer multiple of dt_plant"),
    (_replace("  dt_control: 0.1\n", "  dt_control: 0.3\n"), "timing", 5, "not an integer multiple of dt_control"),
    (_replace("  dt_control: 0.1\n", "  dt_control: 0.1\n  substeps: 0\n"), "timing.substeps", 8, "greater than or equal to 1"),
    (_replace("  eta: [0.1, 0.0, 0.0, 0.0, 0.0, 0.0]\n", "  eta: [0.1, 0.0]\n"), "initial.eta", 4, "at least 6"),
    (_replace("vehicle: pool_robot_60kg", "vehicle: submarine_x"), "vehicle.name", 2, "unknown vehicle"),
    (_replace("  type: pd", "  type: lqr"), "controller.type", 12, "unknown controller type"),
    (_replace("  kp: 10.0", "  kp: [1.0, 2.0]"), "controller.kp", 13, "expected a scalar or 6 values"),
    (_replace("  kd: 10.0", "  kd: -3.0"), "controller.kd", 14, "non-negative"),
    (_replace("  kd: 10.0", "  kd: 10.0\n  gain_typo: 1.0"), "controller.gain_typo", 15, "unknown key"),
    (_replace("  type: set_point", "  type: spiral"), "reference.type", 9, "unknown reference type"),
    (_replace("  eta: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]\n", ""), "reference.eta", 8, "missing"),
    (BASE + "seed: -4\n", "seed", 15, "greater than or equal to 0"),
    (BASE + "feedback: telepathy\n", "feedback", 15, "true-state"),
    (BASE + "metrics:\n  tol: 0\n", "metrics.tol", 16, "greater than 0"),
    (BASE + "limits:\n  max_pitch: 2.0\n", "limits.max_pitch", 16, "less than or equal"),
    (_replace("vehicle: pool_robot_60kg", "vehicle: odin").replace("[0.1, 0.0, 0.0, 0.0, 0.0, 0.0]", "[0.1, 0.0, 0.5, 0.0, 0.0, 0.0]").replace("kp: 10.0", "kp: 1.0"), "initial.eta[2]", 4, "not active"),
    ("name: [unclosed\n", "", 2, "invalid YAML"),
    ("- just\n- a list\n", "", 1, "mapping"),
    (BASE + "metrics:\n  t_start: 5.0\n", "metrics.t_start", 16, "before the end of the run"),
    (BASE + "metrics:\n  integration: rectangle\n", "metrics.integration", 16, "unknown key"),
    (BASE + "metrics:\n  integral_rule: simpson\n", "metrics.integral_rule", 16, "'trapezoid' or 'rectangle' (got 'simpson')"),
    (BASE + "metrics:\n  mean: median\n", "metrics.mean", 16, "'time' or 'samples' (got 'median')"),
    (BASE + "metrics:\n  smoothing_window: 0\n", "metrics.smoothing_window", 16, "greater than 0"),
    (BASE + "reference_prefilter: 1\n", "reference_prefilter", 15, "unknown key"),
    (_replace("  eta: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]\n", "  eta: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]\n  prefilter:\n    omega_n: -3\n    zeta: 0.8\n"), "reference.prefilter.omega_n", 12, "must be positive"),
    (_replace("  eta: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]\n", "  eta: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]\n  prefilter:\n    omega_n: [3, 3, 0, 3, 3, 3]\n    zeta: 0.8\n"), "reference.prefilter.omega_n", 12, "must be positive, got [0"),
]


@pytest.mark.parametrize("text,path,line,words", MALFORMED, ids=[m[1] or m[3] for m in MALFORMED])
def test_malformed_rejected_with_key_and_line(text, path, line, words):
    with pytest.raises(ScenarioError) as info:
        scenario_from_text(text, "bad.yaml")
    msg = str(info.value)
    assert "\n" not in msg
    assert msg.startswith("bad.yaml")
    if path:
        assert re.search(rf"(^|\s){re.escape(path)}:", msg), msg
    if line is not None:
        assert msg.startswith(f"bad.yaml:{line}:"), msg
    assert words in msg, msg


def test_loading_never_executes_code(tmp_path):
    evil = BASE + "description: !!python/object/apply:os.system ['echo pwned']\n"
    with pytest.raises(ScenarioError, match="invalid YAML"):
        scenario_from_text(evil, "evil.yaml")


def test_unknown_bundled_name_lists_choices():
    with pytest.raises(ScenarioError, match="bundled scenarios:"):
        load_scenario("no_such_scenario")


def test_missing_file_is_reported(tmp_path):
    with pytest.raises(ScenarioError, match="no such scenario file"):
        load_scenario(tmp_path / "absent.yaml")


def test_dt_plant_sets_substeps():
    sc = scenario_from_text(_replace("  dt_control: 0.1\n", "  dt_control: 0.1\n  dt_plant: 0.025\n"))
    assert sc.model.timing.substeps == 4
