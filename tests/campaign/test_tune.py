"""`auvftc tune`: improvement over the start point, determinism, resume after a kill, equal budget,
tuned scenario files that validate and reproduce their metric, malformed specs rejected."""

import json

import numpy as np
import pandas as pd
import pytest
import yaml

from auvftc.campaign import tune as tune_mod
from auvftc.campaign.spec import _merge
from auvftc.campaign.tune import load_tuning, trial_statistics, tune
from auvftc.cli import main
from auvftc.scenario import ScenarioError, load_scenario

SCEN = """\
name: {name}
vehicle: pool_robot_60kg
initial: {{eta: [0.2, 0.1, 0.0, 0.0, 0.0, 0.0]}}
timing: {{duration: 3.0, dt_control: 0.05}}
reference: {{type: set_point, eta: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]}}
controller: {{type: pd, kp: 10.0, kd: {kd}}}
environment:
  current: {{type: gauss_markov, mu: 3.0, w_mean: -0.3, w_variance: 0.1}}
actuators:
  faults:
    - {{type: loss_of_effectiveness, thrusters: [0], magnitude: 0.2, onset: 1.0}}
"""

SPEC = """\
name: tquick
parameters:
  actuators.faults[0].magnitude: uniform(0.1, 0.9)
  environment.current.w_mean: normal(-0.3, 0.1)
runs: 4
draw_seed: 5
holdout: {{runs: 3, seed: 6}}
methods:
  soft:
    scenario: {soft}
    gains:
      controller.kp: {{low: 1.0, high: 200.0, log: true}}
      controller.kd: {{low: 0.2, high: 5.0, log: true, scale: true}}
  stiff:
    scenario: {stiff}
    overrides: {{timing: {{duration: 2.5}}}}
    gains:
      controller.kp: {{low: 1.0, high: 200.0, log: true}}
objectives:
  - {{metric: [iae_x, iae_y], stat: median}}
trials: {trials}
startup_trials: 2
seed: 1
"""


def _spec(tmp_path, trials=6, extra=""):
    soft, stiff = tmp_path / "soft.yaml", tmp_path / "stiff.yaml"
    soft.write_text(SCEN.format(name="soft", kd=60.0))
    stiff.write_text(SCEN.format(name="stiff", kd=150.0))
    p = tmp_path / f"tune_{trials}.yaml"
    p.write_text(SPEC.format(soft=soft, stiff=stiff, trials=trials) + extra)
    return p


def _trials(out):
    df = pd.read_csv(out / "trials.csv").drop(columns=["optuna_number"])
    return df.sort_values(["method", "index"], ignore_index=True)


def test_tuning_improves_on_the_start_point_and_is_deterministic(tmp_path):
    spec = _spec(tmp_path)
    s1 = tune(spec, tmp_path / "a", workers=1)
    s2 = tune(spec, tmp_path / "b", workers=1)
    pd.testing.assert_frame_equal(_trials(tmp_path / "a"), _trials(tmp_path / "b"))
    for m, r in s1["methods"].items():
        assert r["best_values"][0] < r["start_values"][0], m  # the start point is trial 0, so never worse; here strictly better
        assert r["best_params"] == s2["methods"][m]["best_params"]
    t = _trials(tmp_path / "a")
    start = t[t["start"]]
    assert set(start["index"]) == {0} and (start["gain controller.kp"] == 10.0).all()
    # the held-out check ranks both gain sets of both methods; the page embeds plotly.js (no network)
    assert {r["gains"] for r in s1["holdout"]["table"]} == {"paper", "tuned"}
    page = (tmp_path / "a" / "report.html").read_text()
    assert "Plotly.newPlot" in page and 'src="http' not in page and len(page) > 1_000_000  # plotly.js inline


def test_a_different_seed_gives_different_trials(tmp_path):
    spec = _spec(tmp_path)
    tune(spec, tmp_path / "a", workers=1)
    spec.write_text(spec.read_text().replace("seed: 1\n", "seed: 2\n"))
    tune(spec, tmp_path / "b", workers=1)
    a, b = _trials(tmp_path / "a"), _trials(tmp_path / "b")
    assert not np.allclose(a["gain controller.kp"].iloc[1:].to_numpy(), b["gain controller.kp"].iloc[1:].to_numpy())


def test_kill_in_mid_trial_then_resume_equals_an_uninterrupted_study(tmp_path, monkeypatch):
    spec = _spec(tmp_path, trials=5)
    full = tune(spec, tmp_path / "full", workers=1, holdout=False)
    calls = {"n": 0}
    real = tune_mod._evaluate

    def killed(camp, runs):
        calls["n"] += 1
        if calls["n"] == 6:  # the 6th evaluation (trial 2 of the first method) never returns
            raise KeyboardInterrupt
        return real(camp, runs)

    monkeypatch.setattr(tune_mod, "_evaluate", killed)
    with pytest.raises(KeyboardInterrupt):
        tune(spec, tmp_path / "killed", workers=1, holdout=False)
    monkeypatch.setattr(tune_mod, "_evaluate", real)
    with pytest.raises(ValueError, match="--resume"):
        tune(spec, tmp_path / "killed", workers=1, holdout=False)
    resumed = tune(spec, tmp_path / "killed", workers=1, holdout=False, resume=True)
    pd.testing.assert_frame_equal(_trials(tmp_path / "full"), _trials(tmp_path / "killed"))
    assert resumed["methods"] == full["methods"]
    # the interrupted trial is in the storage as failed, not counted
    import optuna

    st = optuna.storages.JournalStorage(optuna.storages.journal.JournalFileBackend(str(tmp_path / "killed" / "study.journal")))
    states = [t.state.name for t in optuna.load_study(study_name="tquick.soft", storage=st).trials]
    assert states.count("FAIL") == 1 and states.count("COMPLETE") == 5


def test_equal_budget_same_trial_count_and_same_draws(tmp_path, monkeypatch):
    seen = []
    real = tune_mod._evaluate

    def spy(camp, runs):
        seen.append((camp.spec.name, [camp.run_parameters(i) for i in range(runs)]))
        return real(camp, runs)

    monkeypatch.setattr(tune_mod, "_evaluate", spy)
    s = tune(_spec(tmp_path, trials=4), tmp_path / "o", workers=1)
    assert s["trials_per_method"] == {"soft": 4, "stiff": 4}
    tuning = [d for name, d in seen if not name.endswith("holdout")]
    held = [d for name, d in seen if name.endswith("holdout")]
    assert len(tuning) == 8 and all(d == tuning[0] for d in tuning)  # every trial of every method: the same draws
    assert len(held) == 4 and all(d == held[0] for d in held)
    assert {seed for _, seed in held[0]}.isdisjoint({seed for _, seed in tuning[0]})  # fresh runs
    t = _trials(tmp_path / "o")
    assert t.groupby("method").size().to_dict() == {"soft": 4, "stiff": 4}


def test_tuned_files_validate_and_reproduce_the_tuned_metric(tmp_path):
    spec = _spec(tmp_path)
    s = tune(spec, tmp_path / "o", workers=1, holdout=False)
    tun = load_tuning(spec)
    for method, path in s["tuned_files"].items():
        assert main(["validate", path]) == 0
        sc = load_scenario(path)
        rec = sc.model.tuned
        assert rec.spec == "tquick" and rec.fingerprint == tun.fingerprint and rec.method == method
        assert rec.trial == s["methods"][method]["best_trial"] and "tuned" in sc.model.description
        # the file plus the tuning-only overrides, on the tuning draws, gives the tuned value again
        data = _merge(yaml.safe_load(sc.text), rec.tuning_overrides)
        rows = tune_mod._evaluate(tun.campaign(method, data), tun.spec.runs)
        values, div = trial_statistics(rows, tun.spec.objectives)
        assert values == rec.value == s["methods"][method]["best_values"] and div == 0.0
    stiff = load_scenario(s["tuned_files"]["stiff"])
    assert stiff.model.timing.duration == 3.0  # the tuning-only shorter run is not in the tuned file


def test_several_objectives_use_nsga2_and_give_a_pareto_front(tmp_path):
    spec = _spec(tmp_path, trials=5)
    spec.write_text(spec.read_text().replace("  - {metric: [iae_x, iae_y], stat: median}\n",
                                             "  - {metric: [iae_x, iae_y], stat: median}\n  - {metric: energy, stat: mean}\n"))
    s = tune(spec, tmp_path / "o", workers=1, holdout=False)
    for m, r in s["methods"].items():
        assert r["pareto_front"] and r["best_trial"] in r["pareto_front"]
    t = _trials(tmp_path / "o")
    # no complete trial of the front is dominated by another trial of its method
    for m, r in s["methods"].items():
        g = t[t["method"] == m].set_index("index")[["median(iae_x + iae_y)", "mean(energy)"]].to_numpy()
        for i in r["pareto_front"]:
            assert not any(np.all(g[j] <= g[i]) and np.any(g[j] < g[i]) for j in range(len(g)))


@pytest.mark.parametrize("bad,key", [
    ("runs: 4", "runs"),
    ("controller.kd: {low: 0.2, high: 5.0,", "methods.soft.gains.controller.kd"),
    ("  - {metric: [iae_x, iae_y], stat: median}", "objectives[0].metric"),
    ("holdout: {runs: 3, seed: 6}", "holdout.seed"),
    ("trials: 6", "bogus"),
])
def test_cli_rejects_a_malformed_spec_naming_the_key(tmp_path, capsys, bad, key):
    spec = _spec(tmp_path)
    text = spec.read_text()
    repl = {
        "runs": "runs: 0",
        "methods.soft.gains.controller.kd": "controller.kd: {low: 6.0, high: 5.0,",
        "objectives[0].metric": "  - {metric: [iae_x, iae_q], stat: median}",
        "holdout.seed": "holdout: {runs: 3, seed: 5}",
        "bogus": "trials: 6\nbogus: 1",
    }[key]
    assert bad in text
    spec.write_text(text.replace(bad, repl, 1))
    out = tmp_path / "out"
    assert main(["tune", str(spec), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert key in err and f"{spec}:" in err and "Traceback" not in err
    assert not out.exists()


def test_start_point_outside_the_range_is_rejected(tmp_path):
    spec = _spec(tmp_path)
    spec.write_text(spec.read_text().replace("controller.kp: {low: 1.0, high: 200.0, log: true}", "controller.kp: {low: 20.0, high: 200.0, log: true}", 1))
    with pytest.raises(ScenarioError, match="start point 10.0 lies outside"):
        load_tuning(spec)


def test_bundled_tuning_specs_load():
    for name in tune_mod.list_tunings():
        tun = load_tuning(name)
        assert len({len(m.gains) > 0 for m in tun.spec.methods.values()}) == 1
        assert tun.spec.holdout.seed != tun.draw_seed


def test_shipped_tuned_scenarios_come_from_the_bundled_specs():
    import importlib.resources as res

    folder = res.files("auvftc.scenario") / "bundled" / "tuned"
    files = sorted(p.name for p in folder.iterdir() if p.name.endswith(".yaml"))
    assert files, "no shipped tuned scenarios"
    from auvftc.scenario import list_scenarios

    assert not any(n.startswith("tuned") for n in list_scenarios())  # `auvftc list scenarios`: top-level ones only
    for f in files:
        sc = load_scenario(f"tuned/{f[:-5]}")
        rec = sc.model.tuned
        tun = load_tuning(rec.spec)
        assert rec.fingerprint == tun.fingerprint, f"{f}: produced by an older version of {rec.spec}"
        if rec.applied_from is None:
            assert tune_mod.tuned_file_stem(tun, rec.method) == f[:-5]
        else:  # a sibling scenario of the method (`also`) with the same gains
            assert f[:-5] in tun.also_data[rec.method] and rec.applied_from == tune_mod.tuned_file_stem(tun, rec.method)
            assert rec.gains == load_scenario(f"tuned/{rec.applied_from}").model.tuned.gains


def test_cmaes_sampler_is_deterministic_and_keeps_the_budget(tmp_path):
    spec = _spec(tmp_path, trials=4)
    spec.write_text(spec.read_text() + "sampler: cmaes\n")
    a = tune(spec, tmp_path / "a", workers=1, holdout=False)
    tune(spec, tmp_path / "b", workers=1, holdout=False)
    assert a["trials_per_method"] == {"soft": 4, "stiff": 4}
    pd.testing.assert_frame_equal(_trials(tmp_path / "a"), _trials(tmp_path / "b"))


def test_dask_cluster_gives_the_same_study(tmp_path):
    distributed = pytest.importorskip("distributed")
    spec = _spec(tmp_path, trials=3)
    tune(spec, tmp_path / "local", workers=1, holdout=False)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        tune(spec, tmp_path / "dask", scheduler=cluster.scheduler_address, holdout=False)
    pd.testing.assert_frame_equal(_trials(tmp_path / "local"), _trials(tmp_path / "dask"))


def test_storage_url_sqlite(tmp_path):
    spec = _spec(tmp_path, trials=2)
    url = f"sqlite:///{tmp_path / 'study.db'}"
    s = tune(spec, tmp_path / "o", workers=1, holdout=False, storage=url)
    assert s["storage"] == url and (tmp_path / "study.db").exists() and not (tmp_path / "o" / "study.journal").exists()
    with pytest.raises(ValueError, match="--resume"):
        tune(spec, tmp_path / "o2", workers=1, holdout=False, storage=url)


def test_also_scenarios_get_the_same_tuned_gains(tmp_path):
    spec = _spec(tmp_path, trials=3)
    calm = tmp_path / "soft_calm.yaml"
    calm.write_text(SCEN.format(name="soft_calm", kd=60.0).split("actuators:")[0])  # the fault-free case
    spec.write_text(spec.read_text().replace("    scenario: " + str(tmp_path / "soft.yaml") + "\n",
                                             "    scenario: " + str(tmp_path / "soft.yaml") + f"\n    also: [{calm}]\n"))
    s = tune(spec, tmp_path / "o", workers=1, holdout=False)
    other = load_scenario(s["tuned_files"]["soft (soft_calm)"])
    tuned = load_scenario(s["tuned_files"]["soft"])
    assert other.model.tuned.applied_from == "soft" and other.model.actuators.faults == []
    assert other.model.controller.params == tuned.model.controller.params
    assert other.model.tuned.gains == tuned.model.tuned.gains


def test_also_scenario_with_a_different_start_for_a_factor_gain_is_rejected(tmp_path):
    spec = _spec(tmp_path, trials=3)
    other = tmp_path / "soft_other.yaml"
    other.write_text(SCEN.format(name="soft_other", kd=99.0))
    spec.write_text(spec.read_text().replace("    scenario: " + str(tmp_path / "soft.yaml") + "\n",
                                             "    scenario: " + str(tmp_path / "soft.yaml") + f"\n    also: [{other}]\n"))
    with pytest.raises(ScenarioError, match=r"methods\.soft\.also\[0\].*same start value"):
        load_tuning(spec)


def test_shipped_tuned_pd_of_study_003_reproduces_its_tuned_metric():
    sc = load_scenario("tuned/s003_pd")
    rec = sc.model.tuned
    tun = load_tuning(rec.spec)
    data = _merge(yaml.safe_load(sc.text), rec.tuning_overrides)
    values, div = trial_statistics(tune_mod._evaluate(tun.campaign(rec.method, data), tun.spec.runs), tun.spec.objectives)
    assert values == rec.value and div == 0.0


def test_cli_tune_runs_and_refuses_to_overwrite_without_resume(tmp_path, capsys):
    spec = _spec(tmp_path, trials=2)
    out = tmp_path / "cli"
    assert main(["tune", str(spec), "--out", str(out), "--workers", "1"]) == 0
    text = capsys.readouterr().out
    assert "held-out runs" in text and (out / "tuned" / "soft.yaml").exists() and (out / "report.html").exists()
    assert main(["tune", str(spec), "--out", str(out), "--workers", "1"]) == 2
    assert "--resume" in capsys.readouterr().err
    assert main(["tune", str(spec), "--out", str(out), "--workers", "1", "--resume", "--trials", "3"]) == 0
    assert json.loads((out / "summary.json").read_text())["trials_per_method"] == {"soft": 3, "stiff": 3}
    # a study extended from 2 to 3 trials per method equals a 3-trial study from the start
    tune(_spec(tmp_path, trials=3), tmp_path / "three", workers=1, holdout=False)
    pd.testing.assert_frame_equal(_trials(out), _trials(tmp_path / "three"))
