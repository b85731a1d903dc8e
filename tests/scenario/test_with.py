"""Scenario.with_: parameter changes by path, validated at once, errors naming the key."""

import pytest

from auvftc import ScenarioError, load_scenario


@pytest.fixture(scope="module")
def sc():
    return load_scenario("s003_pd")


def test_changes_apply_and_are_recorded(sc):
    new = sc.with_({"controller.kp[0]": 2.0, "timing.duration": 100.0}, seed=9)
    assert new.model.controller.kp[0] == 2.0 and new.model.controller.kp[1] == sc.model.controller.kp[1]
    assert new.model.timing.duration == 100.0 and new.model.seed == 9
    assert sc.model.timing.duration == 130.0  # the original is untouched
    assert "duration: 100.0" in new.text  # what is saved with a result describes what ran


def test_whole_list_and_new_key_under_existing_mapping(sc):
    new = sc.with_({"controller.kp": 2.0})  # a scalar gain broadcasts (the schema accepts it)
    assert new.model.controller.kp == 2.0
    new = sc.with_({"controller.compensate_restoring": True})
    assert new.model.controller.compensate_restoring is True


@pytest.mark.parametrize(
    "change, key, words",
    [
        ({"controller.kp": "abc"}, "controller.kp", "valid number"),
        ({"controller.kp[0]": "abc"}, "controller.kp[0]", "valid number"),
        ({"timing.duration": -1.0}, "timing.duration", "greater than 0"),
        ({"controller.bogus": 1.0}, "controller.bogus", "unknown key"),
        ({"controler.kp": 1.0}, "controler.kp", "no such key"),
        ({"seed": "x"}, "seed", "integer"),
    ],
)
def test_bad_values_name_the_key(sc, change, key, words):
    with pytest.raises(ScenarioError) as info:
        sc.with_(change)
    msg = str(info.value)
    assert msg.startswith(f"s003_pd.with_(): {key}: "), msg
    assert words in msg
    assert "\n" not in msg


def test_a_consequence_elsewhere_names_where_and_what_changed(sc):
    with pytest.raises(ScenarioError) as info:
        sc.with_({"timing.duration": 50.0})  # the disturbance pulse starts at 87 s
    msg = str(info.value)
    assert "environment.disturbances[0].start" in msg and "after changing timing.duration" in msg


def test_malformed_path(sc):
    with pytest.raises(ScenarioError, match="not a parameter path"):
        sc.with_({"a..b": 1})
