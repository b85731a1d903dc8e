"""Scenario files: valid ones load; malformed ones are rejected naming the key and the line."""

import re
from pathlib import Path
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
    (_replace("  kd: 10.0", "  kd: -3.0"), "controller.kd", 14, "must be ≥ 0"),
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


# ---- hardened input: limits, duplicates, non-finite values, vehicle files, relative paths, size estimates

HARDENED = [
    (BASE + "timing:\n  duration: 2.0\n  dt_control: 0.1\n", "timing", 15, "duplicate key 'timing' (first at line 5, again at line 15)"),
    (_replace("  kd: 10.0", "  kd: 10.0\n  kp: 11.0"), "controller.kp", 15, "(first at line 13, again at line 15)"),
    (_replace("  duration: 1.0", "  duration: .inf"), "timing.duration", 6, "finite number (got inf)"),
    (_replace("  duration: 1.0", "  duration: 1.0e308"), "timing.duration", 6, "inf control steps, above the limit"),
    (_replace("  dt_control: 0.1", "  dt_control: 1.0e-300"), "timing.duration", 6, "1e+300 control steps"),
    (_replace("  dt_control: 0.1", "  dt_control: 0.1\n  dt_plant: 1.0e-300"), "timing.dt_plant", 8, "1e+299 plant steps per control step"),
    (_replace("[0.1, 0.0, 0.0, 0.0, 0.0, 0.0]", "[1.0e308, 0.0, 0.0, 0.0, 0.0, 0.0]"), "initial.eta[0]", 4, "1e+308 m, outside"),
    (_replace("[0.1, 0.0, 0.0, 0.0, 0.0, 0.0]", "[0.1, .nan, 0.0, 0.0, 0.0, 0.0]"), "initial.eta[1]", 4, "got nan"),
    (_replace("  kp: 10.0", "  kp: .nan"), "controller.kp", 13, "must be a finite number, got nan"),
    (_replace("  kp: 10.0", "  kp: [1.0, 1.0, -.inf, 1.0, 1.0, 1.0]"), "controller.kp[2]", 13, "got -inf"),
    (_replace("  kp: 10.0", "  kp: " + "[" * 40 + "]" * 40), "controller.kp[0][0]", 13, "nesting deeper than 32"),
    (BASE + "x: &a [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]\n" + "".join(
        f"{k}: &{k} [" + ", ".join([f"*{p}"] * 10) + "]\n" for p, k in zip("abcde", "bcdef")), "e[7]", 19, "expands to more than"),
    (BASE + "? [a, b]\n: 1\n", "", 15, "a key must be a plain name"),
]


@pytest.mark.parametrize("text,path,line,words", HARDENED, ids=[m[3][:30] for m in HARDENED])
def test_hardened_input_rejected_with_key_line_and_value(text, path, line, words):
    test_malformed_rejected_with_key_and_line(text, path, line, words)


def test_size_limit_checked_before_parsing():
    from auvftc.scenario.yamlio import MAX_BYTES

    with pytest.raises(ScenarioError, match=f"above the limit of {MAX_BYTES} bytes"):
        scenario_from_text(BASE + "description: '" + "x" * MAX_BYTES + "'\n", "big.yaml")


def _vehicle_text():
    from auvftc.vehicle.library import _library_dir

    return (_library_dir() / "pool_robot_60kg.yaml").read_text()


@pytest.mark.parametrize("old,new,key,words", [
    ("    value: 60.0\n", "    value: .nan\n", "rigid_body.mass.value", "must be finite, got nan"),
    ("    value: 60.0\n", "    value: -60.0\n", "rigid_body.mass.value", "positive"),
    ("      - [1.0, 0.0, 0.0, 0.0, 1.0, 0.0]\n", "      - [1.0, 0.0, 0.0, 1.0, 0.0]\n", "thrusters.matrix.value", "rectangular"),
    ("dofs: [0, 1, 2, 3, 4, 5]\n", "dofs: [0, 1, 2, 3, 4, 5]\ndofs: [0, 1]\n", "dofs", "duplicate key"),
    ("dofs: [0, 1, 2, 3, 4, 5]\n", "dofs: [0, 1, 2, 3, 4, 5\n", "", "invalid YAML"),
    ("key: pool_robot_60kg\n", "key: !!python/name:os.system\n", "key", "invalid YAML"),
])
def test_vehicle_file_errors_name_file_line_and_key(tmp_path, old, new, key, words):
    text = _vehicle_text()
    assert old in text
    veh = tmp_path / "robot.yaml"
    veh.write_text(text.replace(old, new, 1))
    with pytest.raises(ScenarioError) as info:
        scenario_from_text(_replace("vehicle: pool_robot_60kg", f"vehicle: {veh}"), "s.yaml")
    msg = str(info.value)
    assert msg.startswith("s.yaml:2: vehicle.name: in vehicle file ") and f"{veh}:" in msg, msg
    assert (f": {key}: " in msg if key else True) and words in msg, msg
    assert "\n" not in msg


def test_vehicle_file_that_is_a_directory(tmp_path):
    (tmp_path / "robot.yaml").mkdir()
    with pytest.raises(ScenarioError, match="vehicle.name: .*not a file"):
        scenario_from_text(_replace("vehicle: pool_robot_60kg", f"vehicle: {tmp_path / 'robot.yaml'}"), "s.yaml")


def test_relative_vehicle_path_resolves_from_the_scenario_folder(tmp_path, monkeypatch):
    (tmp_path / "scen" / "veh").mkdir(parents=True)
    (tmp_path / "scen" / "veh" / "robot.yaml").write_text(_vehicle_text())
    f = tmp_path / "scen" / "s.yaml"
    f.write_text(_replace("vehicle: pool_robot_60kg", "vehicle: veh/robot.yaml"))
    (tmp_path / "elsewhere").mkdir()
    monkeypatch.chdir(tmp_path / "elsewhere")
    from auvftc.scenario.build import build

    built = build(load_scenario(Path("..") / "scen" / "s.yaml"))
    assert built.nominal.key == "pool_robot_60kg"


def test_log_size_estimate_bounds_what_a_run_allocates():
    from auvftc.scenario.build import build, log_bytes

    sc = scenario_from_text(BASE, "t.yaml")
    res = build(sc).run()
    logged = sum(a.nbytes for a in (res.eta, res.nu, res.eta_ref, res.u_cmd, res.u_applied, res.tau) if a is not None)
    need, samples, values = log_bytes(sc.model, 6)
    assert samples == res.t.size == 11
    # the hand count for a PD run without sensors or observer: 30 + 2·6 + 9 + 12 values per sample
    assert values == 63 and need == 11 * 63 * 8
    assert logged <= need


def test_memory_limit_refuses_before_allocating_and_can_be_raised(monkeypatch):
    from auvftc.scenario.build import MEMORY_ENV

    long = _replace("  duration: 1.0", "  duration: 1000.0").replace("  dt_control: 0.1", "  dt_control: 0.001")
    monkeypatch.setenv(MEMORY_ENV, "0.01")  # 10 MiB; the logs need 1e6 samples × 63 × 8 bytes ≈ 481 MiB
    with pytest.raises(ScenarioError, match=r"timing.duration: the logs need about 480\.7 MiB .* above the limit of 10\.2 MiB"):
        scenario_from_text(long, "long.yaml")
    monkeypatch.setenv(MEMORY_ENV, "1")
    scenario_from_text(long, "long.yaml")  # allowed with a higher limit (nothing is simulated here)
