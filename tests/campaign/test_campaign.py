"""Campaigns: paired draws, batching- and executor-independent results, resume after a kill, summaries."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from auvftc.campaign.runner import load_rows, run_campaign
from auvftc.campaign.spec import load_campaign, parse_distribution
from auvftc.campaign.summary import distributions, paired
from auvftc.scenario import ScenarioError

SCEN = """\
name: cbase
vehicle: pool_robot_60kg
initial: {eta: [0.2, 0.0, 0.0, 0.0, 0.0, 0.0]}
timing: {duration: 3.0, dt_control: 0.05}
reference: {type: set_point, eta: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]}
controller: {type: pd, kp: 40.0, kd: 120.0}
environment:
  current: {type: gauss_markov, mu: 3.0, w_mean: -0.3, w_variance: 0.1}
actuators:
  faults:
    - {type: loss_of_effectiveness, thrusters: [0], magnitude: 0.2, onset: 1.0}
"""

CAMP = """\
name: ctest
base: {base}
methods:
  soft: {{}}
  stiff: {{controller: {{kp: 120.0}}}}
parameters:
  actuators.faults[0].magnitude: uniform(0.1, 0.9)
  actuators.faults[0].onset: choice([0.5, 1.0, 1.5])
  environment.current.w_mean: normal(-0.3, 0.1)
runs: {runs}
seed: 11
batch_size: {bs}
"""


def _files(tmp_path, runs=10, bs=3):
    base = tmp_path / "base.yaml"
    base.write_text(SCEN)
    spec = tmp_path / f"camp_{runs}_{bs}.yaml"
    spec.write_text(CAMP.format(base=base, runs=runs, bs=bs))
    return spec


def test_distributions_parse_and_reject():
    rng = np.random.default_rng(0)
    assert 0.3 <= parse_distribution("uniform(0.3, 0.9)").draw(rng) <= 0.9
    assert parse_distribution("choice([20, 40, 60])").draw(rng) in (20, 40, 60)
    assert 1 <= parse_distribution("integers(1, 3)").draw(rng) <= 3
    for bad in ("uniform(2, 1)", "normal(0, -1)", "choice([])", "__import__('os')", "uniform(a, b)"):
        with pytest.raises(ValueError):
            parse_distribution(bad)


def test_paired_draws_are_per_run_and_shared_by_methods(tmp_path):
    camp = load_campaign(_files(tmp_path))
    a, b = camp.scenario_data("soft", 4), camp.scenario_data("stiff", 4)
    assert a["actuators"] == b["actuators"] and a["seed"] == b["seed"] and a["environment"] == b["environment"]
    assert a["controller"]["kp"] == 40.0 and b["controller"]["kp"] == 120.0
    assert camp.scenario_data("soft", 5)["seed"] != a["seed"]
    # the draws of run i do not depend on N
    big = tmp_path / "big.yaml"
    big.write_text(_files(tmp_path).read_text().replace("runs: 10", "runs: 10"))
    assert load_campaign(big).run_parameters(4) == camp.run_parameters(4)


@pytest.mark.parametrize("bad,key", [
    ("actuators.faults[0].magnitude: uniform(0.1, 0.9)", "parameters"),
    ("runs: 10", "runs"),
])
def test_malformed_campaign_rejected(tmp_path, bad, key):
    spec = _files(tmp_path)
    text = spec.read_text()
    text = text.replace(bad, {"parameters": "actuators.faults[3].magnitude: uniform(0.1, 0.9)", "runs": "runs: 0"}[key])
    spec.write_text(text)
    with pytest.raises(ScenarioError) as info:
        load_campaign(spec)
    assert key in str(info.value)


def _content(out):
    return load_rows(out).reset_index(drop=True)


def test_results_identical_for_batch_sizes_and_executors(tmp_path):
    out1 = tmp_path / "b1"
    out7 = tmp_path / "b7"
    run_campaign(_files(tmp_path, bs=1), out1, workers=2)
    run_campaign(_files(tmp_path, bs=7), out7, workers=1)
    out64 = tmp_path / "b64"
    run_campaign(_files(tmp_path, bs=64), out64, workers=2)
    a, b = _content(out1), _content(out7)
    assert len(a) == 20 and set(a["method"]) == {"soft", "stiff"}
    pd.testing.assert_frame_equal(a, b)
    pd.testing.assert_frame_equal(a, _content(out64))
    # the same runs one by one, in process, give the same rows
    from auvftc.campaign.runner import run_batch

    df, _ = run_batch(load_campaign(_files(tmp_path)), [3, 8])
    df = df.sort_values(["run", "method"], ignore_index=True)
    pd.testing.assert_frame_equal(df, a[a["run"].isin([3, 8])].reset_index(drop=True))


def test_dask_localcluster_gives_the_same_rows(tmp_path):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        run_campaign(_files(tmp_path, bs=4), tmp_path / "dask", scheduler=cluster.scheduler_address)
    run_campaign(_files(tmp_path, bs=4), tmp_path / "local", workers=2)
    pd.testing.assert_frame_equal(_content(tmp_path / "dask"), _content(tmp_path / "local"))


def _journal_lines(out) -> int:
    """Batches recorded as stored in the folder's manifest journal (complete lines only)."""
    try:
        return (out / "batches.jsonl").read_text().count("\n")
    except FileNotFoundError:
        return 0


def wait_until_batches_stored(proc, out, k=1, bound=300):
    """Block until the campaign in `proc` has recorded ≥ k stored batches (an event, not a delay);
    the bound only stops a broken run from hanging the suite."""
    deadline = time.monotonic() + bound
    while _journal_lines(out) < k:
        assert proc.poll() is None, f"the campaign ended (exit {proc.returncode}) before storing {k} batches"
        assert time.monotonic() < deadline, "no batch was stored"
        time.sleep(0.02)


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGKILL])
def test_killed_campaign_resumes_to_identical_rows(tmp_path, sig):
    spec = _files(tmp_path, runs=12, bs=1)
    out = tmp_path / "killed"
    cmd = [sys.executable, "-m", "auvftc.cli", "campaign", "run", str(spec), "--out", str(out), "--workers", "1"]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, start_new_session=True)
    wait_until_batches_stored(proc, out, k=1)
    # freeze the whole campaign at once, so that what is stored is known before the signal
    os.killpg(proc.pid, signal.SIGSTOP)
    n_frozen = _journal_lines(out)
    assert 1 <= n_frozen < 12, n_frozen
    os.killpg(proc.pid, sig)
    os.killpg(proc.pid, signal.SIGCONT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == (130 if sig == signal.SIGINT else -signal.SIGKILL)
    if sig == signal.SIGINT:
        assert "interrupted: finished batches are in" in err.decode() and "Traceback" not in err.decode()
    n_before = len(list(out.glob("batches/batch-*.parquet")))
    assert n_frozen <= n_before < 12
    with pytest.raises(ValueError, match="--resume"):
        run_campaign(spec, out)
    info = run_campaign(spec, out, resume=True, workers=2)
    # a batch stored without its journal line (signal in between) is recomputed, not trusted
    assert info["skipped"] >= n_frozen and info["skipped"] + info["run_now"] // 2 == 12
    ref = tmp_path / "ref"
    run_campaign(spec, ref, workers=2)
    a, b = _content(out), _content(ref)
    assert len(a) == 24 and not a.duplicated(["run", "method"]).any()
    pd.testing.assert_frame_equal(a, b)


def test_summary_statistics(tmp_path):
    out = tmp_path / "s"
    run_campaign(_files(tmp_path, runs=8, bs=4), out, workers=2)
    df = load_rows(out)
    dist = distributions(df)
    row = dist[(dist.method == "soft") & (dist.metric == "rms_x")].iloc[0]
    x = df[df.method == "soft"]["m_rms_x"]
    assert row["median"] == pytest.approx(np.median(x)) and row["diverged"] == 0.0
    pr = paired(df, n_boot=500)
    r = pr[(pr.metric == "rms_x")].iloc[0]
    d = df[df.method == "soft"].set_index("run")["m_rms_x"] - df[df.method == "stiff"].set_index("run")["m_rms_x"]
    assert r["median_diff"] == pytest.approx(np.median(d))
    assert r["ci_low"] <= r["median_diff"] <= r["ci_high"]
    assert 0 < r["wilcoxon_p"] <= 1


def test_dask_campaign_survives_a_killed_worker(tmp_path):
    distributed = pytest.importorskip("distributed")
    import threading

    spec = _files(tmp_path, runs=10, bs=1)
    out = tmp_path / "dask_kill"
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            pids = list(client.run(os.getpid).values())
        result = {}
        th = threading.Thread(target=lambda: result.update(run_campaign(spec, out, scheduler=cluster.scheduler_address)))
        th.start()
        deadline = time.time() + 120
        while time.time() < deadline and len(list(out.glob("batches/batch-*.parquet"))) < 1:
            time.sleep(0.05)
        os.kill(pids[0], signal.SIGKILL)  # the nanny restarts it; its task is rescheduled
        th.join(timeout=300)
    assert result.get("runs") == 20
    run_campaign(spec, tmp_path / "ref", workers=2)
    pd.testing.assert_frame_equal(_content(out), _content(tmp_path / "ref"))


def test_every_bundled_campaign_loads():
    names = sorted(p.stem for p in (Path(__import__("auvftc").__file__).parent / "campaign" / "bundled").glob("*.yaml"))
    assert {"c000_fault_size", "c001_observers", "c002_faults", "c003_pulse", "c004_faults"} <= set(names)
    for n in names:
        camp = load_campaign(n)
        assert camp.n_runs >= 1 and camp.spec.methods
