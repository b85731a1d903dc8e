"""Robustness of the studies' claims: statistics, verdict classification, campaign plans, and the end-to-end section."""

import json
import math

import numpy as np
import pandas as pd
import pytest
import yaml

from auvftc.campaign.runner import load_rows
from auvftc.report import reproduce as rp
from auvftc.report import robustness as rb
from auvftc.report.studies import STUDIES, Row
from auvftc.scenario import load_scenario, scenario_from_text
from auvftc.scenario.build import build
from auvftc.vehicle.library import load_vehicle


def _wilson(k, n, z=1.959963984540054):
    # closed form of the Wilson score interval
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return centre - half, centre + half


@pytest.mark.parametrize("k,n", [(0, 4), (4, 4), (7, 16), (1, 1), (30, 48)])
def test_wilson_interval_matches_the_closed_form(k, n):
    lo, hi = rb.wilson_interval(k, n)
    elo, ehi = _wilson(k, n)
    assert lo == pytest.approx(max(elo, 0.0), abs=1e-12) and hi == pytest.approx(min(ehi, 1.0), abs=1e-12)
    assert rb.wilson_interval(0, 0) is None


def test_cell_classification_names_the_choice_a_verdict_hinges_on():
    B = rb.BUNDLED
    c = rb.cell_robustness({B: ["yes"] * 4, "alt": ["yes", "yes", "yes", "no"]})
    assert c["verdict"] == "holds under every choice" and c["hinges_on"] == []
    assert c["pooled"]["k"] == 7 and c["pooled"]["n"] == 8
    c = rb.cell_robustness({B: ["yes"] * 4, "alt": ["no"] * 4, "other": ["yes"] * 3 + ["no"]})
    assert c["hinges_on"] == ["alt"] and c["verdict"] == "holds as bundled; fails with alt"
    c = rb.cell_robustness({B: ["no"] * 3, "alt": ["yes"] * 3})
    assert c["verdict"] == "fails as bundled; holds with alt"
    c = rb.cell_robustness({B: ["no", "n/a", "no"], "alt": ["no"]})
    assert c["verdict"] == "fails under every choice"
    assert c["choices"][B] == {"k": 0, "n": 2, "na": 1, "p": 0.0, "ci": list(rb.wilson_interval(0, 2))}
    c = rb.cell_robustness({B: ["yes", "no"]})
    assert c["verdict"] == "holds in half the runs under every choice"


def _rows(values, status=None):
    """Campaign-like rows: values[method] = list over runs of the metric rms_x."""
    out = []
    for m, vals in values.items():
        for i, v in enumerate(vals):
            out.append({"run": i, "method": m, "status": (status or {}).get((m, i), "ok"), "m_rms_x": v})
    return pd.DataFrame(out)


def test_run_verdicts_per_run_with_diverged_runs_counted_worst():
    row = Row("rms_x", "RMS X", paper={"A": 1.0, "B": 2.0})
    df = _rows({"A": [0.1, 0.3, 0.1, np.nan], "B": [0.2, 0.2, 0.05, 0.4]}, status={("B", 2): "diverged"})
    # run 2: B diverged → worst → A better → holds; run 3: A's metric missing → worst → fails
    assert rb.run_verdicts(df, row, {"A": "a", "B": "b"}, "A") == ["yes", "no", "yes", "no"]
    bound = Row("rms_x", "RMS X", bound=0.15)
    assert rb.run_verdicts(df, bound, {"A": "a", "B": "b"}, "A") == ["yes", "no", "yes", "no"]
    scaled = Row("rms_x", "RMS X", bound=15.0, scale=100.0)  # the bound is in the row's display unit
    assert rb.run_verdicts(df, scaled, {"A": "a", "B": "b"}, "A") == ["yes", "no", "yes", "no"]


def test_every_choice_applies_to_the_bundled_scenarios(tmp_path):
    """Each choice's keys exist, its scenarios build (quick and full), and vehicle variants carry the new numbers."""
    for key, rob in rb.ROBUSTNESS.items():
        st = STUDIES[key]
        for quick in (False, True):
            def text(name, rob=rob, quick=quick):
                t = load_scenario(name).text
                return rb.quick_scenario_text(t, rob.quick_duration) if quick else t

            plans, tasks = rb.plan_campaigns(st, rob, tmp_path / f"{key}{quick}", quick=quick, runs=None, scenario_text=text)
            n_choices = len(rob.choices) + (0 if plans[0].runs == 1 else 1)
            assert len(plans) == n_choices * len(st.cases)
            # methods a choice does not touch are simulated once, not once per choice
            assert len({k for p in plans for k in p.task_keys.values()}) == len(tasks)
            for p in plans:
                info = json.loads((p.folder / "choice.json").read_text())
                assert info["study"] == key and info["quick"] == quick
                for f in (p.folder / "scenarios").glob("*.yaml"):
                    sc = scenario_from_text(f.read_text(), str(f))
                    build(sc)
                    if quick:
                        assert sc.model.timing.duration == rob.quick_duration
        assert rob.quick_duration > 0 and rob.headline


def test_vehicle_variant_has_the_patched_limits(tmp_path):
    patch = {"thrusters.u_max.value": [1200.0, 1000.0, 1000.0, 150.0, 600.0, 600.0],
             "thrusters.u_min.value": [-1200.0, -1000.0, -1000.0, -150.0, -600.0, -600.0]}
    p = rb._vehicle_variant("torpedo_70kg", patch, tmp_path)
    v, base = load_vehicle(p), load_vehicle("torpedo_70kg")
    assert list(v.thrusters.u_max) == patch["thrusters.u_max.value"]
    assert np.array_equal(v.mass_matrix, base.mass_matrix)  # nothing else changed


def test_robustness_section_end_to_end(tmp_path, fake_study):
    out = tmp_path / "out"
    prov = rp.run_studies(["zz"], out)
    rob = json.loads((out / "robustness.json").read_text())["zz"]
    assert rob["ran"] and rob["runs"] == {rb.BUNDLED: 3, "stiff kp = 5": 3}
    cell = next(c for c in rob["cells"] if c["key"] == "rms_x")
    # stiff beats soft on every seed as bundled; with the stiff gain lowered to 5 the ordering fails
    assert cell["choices"][rb.BUNDLED]["k"] == 3 and cell["choices"]["stiff kp = 5"]["k"] == 0
    assert cell["hinges_on"] == ["stiff kp = 5"] and cell["verdict"].startswith("holds as bundled; fails with")
    assert cell["pooled"]["n"] == 6
    # the soft method is unchanged by the choice: simulated once (2 + 1 batched tasks)
    assert len(prov["robustness_tasks"]) == 3
    # every campaign folder is an ordinary campaign output with all methods on the same seeds
    for f in (out / "robustness" / "zz").glob("*/*/campaign.yaml"):
        df = load_rows(f.parent)
        assert sorted(set(df["method"])) == ["soft", "stiff"]
        seeds = df.groupby("method")["seed"].apply(list)
        assert seeds["soft"] == seeds["stiff"] and len(set(seeds["soft"])) == 3
    html = (out / "report.html").read_text()
    assert "robustness-zz" in html and "stiff kp = 5" in html and "holds as bundled; fails with" in html
    # `auvftc report` rebuilds the same fractions from the stored rows
    before = (out / "robustness.json").read_text()
    rp.write_outputs(out, ["zz"])
    assert (out / "robustness.json").read_text() == before


def test_quick_mode_shortens_runs_and_says_so(tmp_path, fake_study):
    out = tmp_path / "q"
    prov = rp.run_studies(["zz"], out, quick=True)
    for entry in prov["runs"].values():
        assert yaml.safe_load(entry["scenario_yaml"])["timing"]["duration"] == 3.0
    assert json.loads((out / "tables.json").read_text())["quick"] is True
    rob = json.loads((out / "robustness.json").read_text())["zz"]
    assert rob["runs"][rb.BUNDLED] == 2
    import html as html_mod

    html = html_mod.unescape((out / "report.html").read_text())
    assert "id='quick'" in html and "not the papers' settings" in html
    # --runs overrides the seeds per campaign
    prov = rp.run_studies(["zz"], tmp_path / "r", quick=True, runs=1)
    rob = json.loads((tmp_path / "r" / "robustness.json").read_text())["zz"]
    assert rob["runs"] == {rb.BUNDLED: 1, "stiff kp = 5": 1} and len(prov["robustness_tasks"]) == 3
    with pytest.raises(ValueError, match="--runs"):
        rp.run_studies(["zz"], tmp_path / "bad", runs=0)


def test_deterministic_study_takes_its_bundled_reading_from_the_main_run(tmp_path, fake_study, monkeypatch):
    import dataclasses

    det = dataclasses.replace(rb.ROBUSTNESS["zz"], deterministic=True, runs=5)
    monkeypatch.setitem(rb.ROBUSTNESS, "zz", det)
    prov = rp.run_studies(["zz"], tmp_path / "d")
    rob = json.loads((tmp_path / "d" / "robustness.json").read_text())["zz"]
    assert rob["runs"] == {rb.BUNDLED: 1, "stiff kp = 5": 1}  # one run per choice, whatever `runs` says
    assert len(prov["robustness_tasks"]) == 2  # the choice's campaign only: both methods, one run each
    cell = next(c for c in rob["cells"] if c["key"] == "rms_x")
    assert cell["choices"][rb.BUNDLED]["k"] == 1 and cell["choices"]["stiff kp = 5"]["k"] == 0
