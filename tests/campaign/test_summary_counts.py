"""Campaign summaries never drop a run silently: status and non-finite counts, HTML page, CLI overrides."""

import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from auvftc.campaign.summary import distributions, paired, status_counts, write_html
from auvftc.cli import app

runner = CliRunner()

SCEN = """\
name: sbase
vehicle: pool_robot_60kg
initial: {eta: [0.2, 0.0, 0.0, 0.0, 0.0, 0.0]}
timing: {duration: 1.0, dt_control: 0.05}
reference: {type: set_point, eta: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]}
controller: {type: pd, kp: 40.0, kd: 120.0}
"""

CAMP = """\
name: stest
base: {base}
methods:
  soft: {{}}
  stiff: {{controller: {{kp: 120.0}}}}
parameters:
  initial.eta[0]: uniform(0.1, 0.5)
runs: {runs}
seed: {seed}
batch_size: 2
"""


def _files(tmp_path, runs, seed=11, name="camp.yaml"):
    base = tmp_path / "base.yaml"
    base.write_text(SCEN)
    spec = tmp_path / name
    spec.write_text(CAMP.format(base=base, runs=runs, seed=seed))
    return spec


def _rows():
    # method a: 6 runs, one diverged, among the ok ones one NaN and one +inf settling time
    # method b: 6 runs all ok, one NaN rms
    rms_a = [0.1, 0.2, np.nan, 0.4, 0.5, 9.0]
    rms_b = [0.2, 0.1, 0.3, np.nan, 0.6, 0.7]
    set_a = [1.0, np.inf, 2.0, 3.0, 4.0, 5.0]
    rows = []
    for i in range(6):
        rows.append({"run": i, "method": "a", "seed": i, "status": "diverged" if i == 5 else "ok", "reason": "",
                     "t_diverged": 1.0 if i == 5 else np.nan, "m_rms_x": rms_a[i], "m_rms_psi": 0.01 * (i + 1),
                     "m_settling_all": set_a[i]})
        rows.append({"run": i, "method": "b", "seed": i, "status": "ok", "reason": "", "t_diverged": np.nan,
                     "m_rms_x": rms_b[i], "m_rms_psi": 0.02 * (i + 1), "m_settling_all": 2.0})
    return pd.DataFrame(rows)


def test_status_counts():
    c = status_counts(_rows()).set_index("method")
    assert c.loc["a", "runs"] == 6 and c.loc["a", "ok"] == 5 and c.loc["a", "diverged"] == 1
    assert c.loc["b", "runs"] == 6 and c.loc["b", "ok"] == 6 and c.loc["b", "diverged"] == 0


def test_distribution_counts_non_finite_explicitly():
    d = distributions(_rows()).set_index(["method", "metric"])
    r = d.loc[("a", "rms_x")]
    assert (r["runs"], r["ok"], r["nan"], r["inf"], r["n"]) == (6, 5, 1, 0, 4)
    assert r["median"] == pytest.approx(np.median([0.1, 0.2, 0.4, 0.5]))  # the diverged run's 9.0 is not in it
    assert r["diverged"] == pytest.approx(1 / 6)
    r = d.loc[("a", "settling_all")]
    assert (r["nan"], r["inf"], r["n"]) == (0, 1, 4)
    assert d.loc[("b", "rms_x"), "nan"] == 1 and d.loc[("b", "rms_x"), "n"] == 5
    assert d.loc[("a", "rms_x"), "unit"] == "m" and d.loc[("a", "rms_psi"), "unit"] == "rad"
    deg = distributions(_rows(), degrees=True).set_index(["method", "metric"])
    assert deg.loc[("a", "rms_psi"), "unit"] == "deg"
    assert deg.loc[("a", "rms_psi"), "mean"] == pytest.approx(math.degrees(d.loc[("a", "rms_psi"), "mean"]))


def test_paired_counts_pairs_and_non_finite():
    p = paired(_rows(), n_boot=200).set_index(["a", "b", "metric"])
    r = p.loc[("a", "b", "rms_x")]
    # both ok on runs 0–4; run 2 (a NaN) and run 3 (b NaN) are non-finite pairs
    assert (r["pairs"], r["non_finite"], r["n"]) == (5, 2, 3)
    assert r["median_diff"] == pytest.approx(np.median([0.1 - 0.2, 0.2 - 0.1, 0.5 - 0.6]))
    r = p.loc[("a", "b", "settling_all")]
    assert (r["pairs"], r["non_finite"], r["n"]) == (5, 1, 4)


def test_html_is_self_contained(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots()
    ax.plot([0, 1])
    png = tmp_path / "f.png"
    fig.savefig(png)
    plt.close(fig)
    df = _rows()
    page = write_html(tmp_path / "s.html", "t", status_counts(df), distributions(df), paired(df, n_boot=100), [str(png)])
    text = page.read_text()
    assert "data:image/png;base64," in text and "src=\"http" not in text and "<script" not in text
    assert "Runs per status" in text and "non_finite" in text and "diverged" in text


def _write_batches(out: Path, df: pd.DataFrame) -> None:
    (out / "batches").mkdir(parents=True)
    df.to_parquet(out / "batches" / "batch-00000.parquet")


def test_cli_summarize_reports_counts_and_writes_html(tmp_path):
    out = tmp_path / "camp"
    _write_batches(out, _rows())
    res = runner.invoke(app, ["campaign", "summarize", str(out), "--format", "json"])
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    status = {r["method"]: r for r in doc["runs per status"]}
    assert status["a"]["diverged"] == 1 and status["a"]["ok"] == 5
    dist = next(v for k, v in doc.items() if k.startswith("distributions"))
    ra = next(r for r in dist if r["method"] == "a" and r["metric"] == "rms_x")
    assert (ra["nan"], ra["n"], ra["runs"]) == (1, 4, 6)
    assert (out / "summary.html").is_file() and (out / "summary_status.csv").is_file()


def test_cli_summarize_missing_folder():
    res = runner.invoke(app, ["campaign", "summarize", "/no/such/folder"])
    assert res.exit_code == 2 and "no such folder" in res.output


def test_campaign_run_overrides_and_unknown_name(tmp_path):
    spec = _files(tmp_path, runs=10)
    out = tmp_path / "o"
    res = runner.invoke(app, ["campaign", "run", str(spec), "--runs", "3", "--seed", "5", "--workers", "1", "--out", str(out)])
    assert res.exit_code == 0, res.output
    rows = pd.concat([pd.read_parquet(f) for f in sorted(out.glob("batches/*.parquet"))])
    assert sorted(rows["run"].unique()) == [0, 1, 2] and len(rows) == 6  # 3 runs × 2 methods
    import yaml

    used = yaml.safe_load((out / "campaign.yaml").read_text())
    assert used["runs"] == 3 and used["seed"] == 5  # the record says what ran
    # the same draws as a spec file that says runs: 3, seed: 5
    from auvftc.campaign.spec import load_campaign

    ref = load_campaign(_files(tmp_path, runs=3, seed=5, name="by_hand.yaml"))
    for i in range(3):
        assert set(rows[rows.run == i]["seed"]) == {ref.run_parameters(i)[1]}
    res = runner.invoke(app, ["campaign", "run", "no_such_campaign"])
    assert res.exit_code == 2 and "c003_pulse" in res.output and "bundled campaigns" in res.output
    res = runner.invoke(app, ["campaign", "run", str(spec), "--runs", "0", "--out", str(tmp_path / "bad")])
    assert res.exit_code == 2 and "runs" in res.output
    assert not (tmp_path / "bad").exists()  # nothing written on bad input
