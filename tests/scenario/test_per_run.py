"""Per-run parameters (`auvftc.parameters`): the declaration, the stacking, the one number
validator, and how the builder and campaigns read the declaration."""

from __future__ import annotations

import math
from typing import Annotated

import numpy as np
import pytest

from auvftc.parameters import PerRun, is_per_run, number, per_dof, per_run_declarations, stack_values
from auvftc.scenario import load_scenario, scenario_from_data
from auvftc.scenario.build import varies_per_run
from auvftc.scenario.registry import REGISTRIES


# ----------------------------------------------------------------------------- declaration


def test_declarations_are_read_from_the_annotations():
    class C:
        def __init__(self, vehicle, k: Annotated[float, PerRun()] = 1.0, onset: Annotated[float, PerRun(0)] = 0.0,
                     rate: float = 10.0, name: str = "x"):
            pass

    decl = per_run_declarations(C.__init__)
    assert decl == {"k": PerRun(1), "onset": PerRun(0)}


@pytest.mark.parametrize("kind, name, param, per_run", [
    ("controller", "pd", "kp", True),
    ("controller", "pd", "compensate_restoring", False),
    ("sensor", "sensor", "rate", False),  # fixes each run's noise-stream position
    ("sensor", "sensor", "white_sigma", True),
    ("thruster_fault", "loss_of_effectiveness", "onset", True),
    ("thruster_fault", "loss_of_effectiveness", "thrusters", False),
    ("reference", "waypoints", "times", True),  # one spline per run
    ("reference", "waypoints", "bc_type", False),
    ("observer", "smo", "eps_o", False),  # a design parameter of the observer's LMI
    ("current", "gauss_markov", "w_mean", True),
])
def test_param_info_shows_the_declaration(kind, name, param, per_run):
    info = {p.name: p for p in REGISTRIES[kind].entry(name).param_info()}
    assert info[param].per_run is per_run


# ----------------------------------------------------------------------------- stacking


def test_numbers_stack_with_the_declared_rank_and_lists_keep_their_shape():
    assert stack_values([1.0, 2.0, 3.0], PerRun(0), "k").shape == (3,)
    assert stack_values([1.0, 2.0, 3.0], PerRun(1), "k").shape == (3, 1)
    assert stack_values([1.0, 2.0], PerRun(2), "k").shape == (2, 1, 1)
    a = stack_values([[1.0, 2.0], [3.0, 4.0], [5.0, 6.0]], PerRun(1), "k")
    assert a.shape == (3, 2) and is_per_run(a)
    np.testing.assert_array_equal(a[1], [3.0, 4.0])
    assert stack_values([[[1.0] * 6] * 2] * 4, PerRun(), "amp").shape == (4, 2, 6)


@pytest.mark.parametrize("values, match", [
    ([1.0, [1.0, 2.0]], r"^controller\.k: has a different form in different runs"),
    ([[1.0, 2.0], [1.0, 2.0, 3.0]], r"^controller\.k: has a different form in different runs"),
    ([1.0, "fast"], r"^controller\.k: only numbers"),
    ([None, 1.0], r"^controller\.k: only numbers"),
])
def test_values_of_different_forms_are_refused_naming_the_key(values, match):
    with pytest.raises(ValueError, match=match):
        stack_values(values, PerRun(), "controller.k")


def test_per_dof_reads_stacked_scalars_and_vectors_unambiguously():
    n = 3
    np.testing.assert_array_equal(per_dof("k", 2.0, n), [2.0, 2.0, 2.0])
    np.testing.assert_array_equal(per_dof("k", [1.0, 2.0, 3.0], n), [1.0, 2.0, 3.0])
    # three runs of one number each: (3, 1) -> one row per run, not one per DOF
    runs = stack_values([1.0, 2.0, 3.0], PerRun(1), "k")
    np.testing.assert_array_equal(per_dof("k", runs, n), [[1.0] * 3, [2.0] * 3, [3.0] * 3])
    with pytest.raises(ValueError, match=r"^k: expected a scalar or 3 values"):
        per_dof("k", [1.0, 2.0], n)


# ----------------------------------------------------------------------------- number


@pytest.mark.parametrize("value, kw, match", [
    (True, {}, r"^k: must be a number, got True"),
    ("1", {}, r"^k: must be a number"),
    (None, {}, r"^k: must be a number"),
    (math.nan, {}, r"^k: must be finite"),
    ([1.0, math.inf], {}, r"^k: must be finite"),
    (0.0, {"gt": 0.0}, r"^k: must be > 0, got 0.0"),
    ([1.0, -1.0], {"ge": 0.0}, r"^k: must be ≥ 0, got \[1.0, -1.0\]"),
    (2.0, {"le": 1.0}, r"^k: must be ≤ 1"),
    ([[1.0], ["a"]], {}, r"^k: must be a number or a list of numbers"),
])
def test_number_refuses_naming_the_parameter(value, kw, match):
    with pytest.raises(ValueError, match=match):
        number("k", value, **kw)


def test_number_returns_floats_for_numbers_and_arrays_otherwise():
    assert type(number("k", 3)) is float and number("k", 3) == 3.0
    assert type(number("k", np.float32(0.5))) is float
    a = number("k", [1, 2])
    assert isinstance(a, np.ndarray) and a.dtype == float and a.tolist() == [1.0, 2.0]
    assert not is_per_run(number("k", stack_values([1.0, 2.0], PerRun(0), "k")))


# ----------------------------------------------------------------------------- builder and campaigns


@pytest.mark.parametrize("key, expected", [
    (("seed",), True),
    (("initial", "eta", 0), True),
    (("vehicle", "uncertainty", "mass"), True),
    (("controller", "kp"), True),
    (("controller", "kp", 2), True),
    (("controller", "compensate_restoring"), False),
    (("controller", "type"), False),
    (("timing", "duration"), False),
    (("sensors", "suite", 0, "rate"), False),
    (("sensors", "suite", 0, "white_sigma"), True),
    (("environment", "current", "speed"), True),
    (("no_such", "key"), False),
])
def test_which_scenario_keys_may_differ_within_a_batch(key, expected):
    data = {"controller": {"type": "pd", "kp": 1.0}, "sensors": {"suite": [{"kind": "position", "rate": 10.0}]},
            "environment": {"current": {"type": "constant", "speed": 0.1}}, "timing": {"duration": 1.0}}
    assert varies_per_run(data, key) is expected


def test_scenario_from_data_validates_without_a_text_and_writes_one_on_request():
    import yaml

    data = yaml.safe_load(load_scenario("pd_bluerov2_helix").text)
    sc = scenario_from_data(data, "run 3 pd")
    assert sc.source is None and sc.model.name == data["name"]
    assert yaml.safe_load(sc.text) == data  # written out only when asked for
    bad = dict(data, timing={**data["timing"], "duration": "long"})
    with pytest.raises(Exception, match=r"^run 3 pd: timing\.duration: "):
        scenario_from_data(bad, "run 3 pd")


def test_campaign_batches_never_go_through_yaml(monkeypatch, tmp_path):
    """The drawn numbers reach the validated scenarios directly: a run that writes or parses
    YAML fails here."""
    import yaml

    from auvftc.campaign.runner import run_batch
    from auvftc.campaign.spec import load_campaign

    spec = tmp_path / "c.yaml"
    spec.write_text(
        "name: c\nbase: pd_bluerov2_helix\nmethods: {pd: {timing: {duration: 0.5}, metrics: {t_start: 0.0}}}\n"
        "parameters:\n  controller.kd: uniform(40.0, 80.0)\nruns: 4\nseed: 1\nbatch_size: 4\n"
    )
    camp = load_campaign(spec)
    assert camp.fixed_keys == []

    def refuse(*a, **k):
        raise AssertionError("YAML used inside a campaign batch")

    for name in ("dump", "safe_dump", "load", "safe_load"):
        monkeypatch.setattr(yaml, name, refuse)
    rows, _ = run_batch(camp, range(4))
    assert len(rows) == 4 and (rows["status"] == "ok").all()
    assert rows["m_energy"].nunique() == 4  # the drawn gains differ, so do the runs


def test_a_campaign_varying_a_structural_key_runs_each_run_alone(tmp_path):
    from auvftc.campaign.runner import run_batch
    from auvftc.campaign.spec import load_campaign

    spec = tmp_path / "c.yaml"
    spec.write_text(
        "name: c\nbase: s003_pd\nmethods: {pd: {timing: {duration: 0.5}, metrics: {t_start: 0.0}, environment: {disturbances: []}}}\n"
        "parameters:\n  sensors.suite[0].rate: choice([10.0, 20.0])\n  controller.kp[0]: uniform(20.0, 40.0)\n"
        "runs: 3\nseed: 1\nbatch_size: 3\n"
    )
    camp = load_campaign(spec)
    assert camp.fixed_keys == ["sensors.suite[0].rate"]
    rows, _ = run_batch(camp, range(3))
    one = [run_batch(camp, [i])[0] for i in range(3)]
    for i in range(3):
        assert rows.iloc[i]["m_energy"] == one[i].iloc[0]["m_energy"]
