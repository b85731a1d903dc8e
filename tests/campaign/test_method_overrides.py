"""A campaign method's overrides: keys merge into the base, a changed component type replaces it."""

from auvftc.campaign.spec import _merge


def test_same_type_merges_keys():
    base = {"controller": {"type": "pd", "kp": 1.0, "kd": 2.0}, "seed": 1}
    out = _merge(base, {"controller": {"kd": 5.0}})
    assert out == {"controller": {"type": "pd", "kp": 1.0, "kd": 5.0}, "seed": 1}
    assert base["controller"]["kd"] == 2.0  # the base is not modified


def test_changed_type_replaces_the_component():
    base = {"controller": {"type": "super_twisting", "lam": 1.0, "k1": 5.0}, "observer": {"type": "a", "x": 1}}
    out = _merge(base, {"controller": {"type": "pd", "kp": 3.0}})
    assert out["controller"] == {"type": "pd", "kp": 3.0}  # no k1 left over from the base's controller
    assert out["observer"] == {"type": "a", "x": 1}


def test_untyped_mappings_merge_recursively():
    out = _merge({"timing": {"duration": 10.0, "dt_control": 0.01}}, {"timing": {"duration": 5.0}})
    assert out == {"timing": {"duration": 5.0, "dt_control": 0.01}}
