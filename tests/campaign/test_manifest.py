"""Campaign folders describe exactly what produced them: fingerprinted manifest, verified batches, own Dask keys."""

import json
import threading
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from auvftc.campaign.manifest import MANIFEST, Manifest
from auvftc.campaign.runner import CampaignFolderError, ClusterLost, NoWorkers, load_rows, run_batch, run_campaign
from auvftc.campaign.spec import load_campaign
from auvftc.cli import app

SCEN = """\
name: mbase
vehicle: {vehicle}
initial: {{eta: [0.2, 0.0, 0.0, 0.0, 0.0, 0.0]}}
timing: {{duration: 1.0, dt_control: 0.05}}
reference: {{type: set_point, eta: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]}}
controller: {{type: pd, kp: 40.0, kd: 120.0}}
actuators:
  faults:
    - {{type: loss_of_effectiveness, thrusters: [0], magnitude: 0.2, onset: 0.5}}
"""

CAMP = """\
name: mtest
base: {base}
methods:
  soft: {{}}
  stiff: {{controller: {{kp: 120.0}}}}
parameters:
  actuators.faults[0].magnitude: uniform(0.1, 0.9)
runs: {runs}
seed: {seed}
batch_size: 2
"""


def _write(folder: Path, runs=6, seed=3, base="base.yaml", vehicle="pool_robot_60kg", name="camp.yaml") -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "base.yaml").write_text(SCEN.format(vehicle=vehicle))
    spec = folder / name
    spec.write_text(CAMP.format(base=base, runs=runs, seed=seed))
    return spec


def _rows(out):
    return load_rows(out).reset_index(drop=True)


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    """One finished campaign folder (6 runs × 2 methods, 3 batches) and its spec."""
    d = tmp_path_factory.mktemp("finished")
    spec = _write(d)
    run_campaign(spec, d / "out", workers=1)
    return spec, d / "out"


def _copy(src: Path, dst: Path) -> Path:
    import shutil

    shutil.copytree(src, dst)
    return dst


def test_manifest_records_fingerprint_and_every_batch(finished):
    spec, out = finished
    man = Manifest.open(out)
    assert man.data["n_runs"] == 6 and man.data["methods"] == ["soft", "stiff"]
    assert len(man.fingerprint) == 64
    recs = man.records()
    assert sorted(recs) == [0, 1, 2]
    for b, rec in recs.items():
        df = pd.read_parquet(out / rec["file"])
        assert rec["rows"] == len(df) == 4 and rec["runs"] == sorted(set(df["run"])) == [2 * b, 2 * b + 1]
        import hashlib

        assert rec["sha256"] == hashlib.sha256((out / rec["file"]).read_bytes()).hexdigest()
    assert f"fingerprint {man.fingerprint}" in (out / "campaign.yaml").read_text()


@pytest.mark.parametrize("change,named", [
    (("seed: 3", "seed: 4"), "seed (3 → 4)"),
    (("runs: 6", "runs: 8"), "runs (6 → 8)"),
    (("uniform(0.1, 0.9)", "uniform(0.2, 0.9)"), "parameters.actuators.faults[0].magnitude"),
    (("kp: 120.0", "kp: 130.0"), "methods.stiff.controller.kp (120.0 → 130.0)"),
])
def test_resume_refuses_a_changed_spec_naming_the_field(finished, tmp_path, change, named):
    spec, out = finished
    out2 = _copy(out, tmp_path / "out")
    before = {p: p.read_bytes() for p in out2.rglob("*") if p.is_file()}
    changed = spec.parent / "changed.yaml"
    changed.write_text(spec.read_text().replace(*change))
    with pytest.raises(CampaignFolderError) as info:
        run_campaign(changed, out2, resume=True, workers=1)
    assert named in str(info.value) and "--force-new" in str(info.value)
    # nothing in the folder was touched: not the manifest, not campaign.yaml, not a batch
    assert {p: p.read_bytes() for p in out2.rglob("*") if p.is_file()} == before
    # through the CLI: exit 2, one line naming the field, before any progress output
    res = CliRunner().invoke(app, ["campaign", "run", str(changed), "--out", str(out2), "--resume"])
    assert res.exit_code == 2 and named in res.stderr and len(res.stderr.strip().splitlines()) == 1, res.stderr


def test_resume_refuses_a_changed_base_scenario_file(tmp_path):
    spec = _write(tmp_path, runs=2)
    out = tmp_path / "out"
    run_campaign(spec, out, workers=1)
    base = tmp_path / "base.yaml"
    base.write_text(base.read_text().replace("kd: 120.0", "kd: 110.0"))
    with pytest.raises(CampaignFolderError, match="methods.soft.controller.kd|base.yaml"):
        run_campaign(spec, out, resume=True, workers=1)
    # --force-new starts over: the rows are those of the new campaign
    info = run_campaign(spec, out, force_new=True, workers=1)
    assert info["skipped"] == 0 and info["run_now"] == 4
    pd.testing.assert_frame_equal(_rows(out), run_batch(load_campaign(spec), [0, 1])[0].sort_values(["run", "method"], ignore_index=True))


def test_same_spec_resumes_and_description_is_not_a_determinant(finished, tmp_path):
    spec, out = finished
    out2 = _copy(out, tmp_path / "out")
    other = spec.parent / "described.yaml"
    other.write_text(spec.read_text() + "description: the same campaign, described\n")
    info = run_campaign(other, out2, resume=True, workers=1)
    assert info["skipped"] == 3 and info["run_now"] == 0


@pytest.mark.parametrize("damage", ["truncate", "flip", "delete", "unrecorded"])
def test_damaged_batch_is_detected_and_recomputed(finished, tmp_path, damage):
    spec, out = finished
    out2 = _copy(out, tmp_path / "out")
    f = out2 / "batches" / "batch-00001.parquet"
    data = f.read_bytes()
    if damage == "truncate":
        f.write_bytes(data[: len(data) // 2])
    elif damage == "flip":  # same size, one byte different
        i = len(data) // 2
        f.write_bytes(data[:i] + bytes([data[i] ^ 0xFF]) + data[i + 1:])
    elif damage == "delete":
        f.unlink()
    else:  # stored, but killed before its journal line was written
        lines = (out2 / "batches.jsonl").read_text().splitlines(keepends=True)
        (out2 / "batches.jsonl").write_text("".join(ln for ln in lines if json.loads(ln)["batch"] != 1))
    notes = []
    info = run_campaign(spec, out2, resume=True, workers=1, on_note=notes.append)
    assert info["skipped"] == 2 and info["run_now"] == 4
    if damage != "delete":
        assert info["recomputed"] == [1] and len(notes) == 1 and "batch 1" in notes[0] and "recomputing" in notes[0]
    pd.testing.assert_frame_equal(_rows(out2), _rows(out))
    assert Manifest.open(out2).verify(
        [range(0, 2), range(2, 4), range(4, 6)], 2, False
    ) == ({0, 1, 2}, [])


def test_half_written_journal_line_is_ignored(finished, tmp_path):
    spec, out = finished
    out2 = _copy(out, tmp_path / "out")
    text = (out2 / "batches.jsonl").read_text()
    (out2 / "batches.jsonl").write_text(text[: len(text) - 30])  # the last line lost its end
    info = run_campaign(spec, out2, resume=True, workers=1)
    assert info["skipped"] == 2 and info["run_now"] == 4
    pd.testing.assert_frame_equal(_rows(out2), _rows(out))


@pytest.mark.parametrize("content", ["", "{\"format\": \"auvftc-campaign-1\", \"fing", "[1, 2]"])
def test_empty_or_half_written_manifest_is_refused_in_one_line(finished, tmp_path, content):
    spec, out = finished
    out2 = _copy(out, tmp_path / "out")
    (out2 / MANIFEST).write_text(content)
    with pytest.raises(CampaignFolderError, match="manifest.json: unreadable"):
        run_campaign(spec, out2, resume=True, workers=1)
    res = CliRunner().invoke(app, ["campaign", "run", str(spec), "--out", str(out2), "--resume"])
    assert res.exit_code == 2 and "manifest.json: unreadable" in res.stderr and "Traceback" not in res.output + res.stderr


def test_existing_folder_needs_resume_or_force_new(finished, tmp_path):
    spec, out = finished
    out2 = _copy(out, tmp_path / "out")
    with pytest.raises(CampaignFolderError, match="--resume"):
        run_campaign(spec, out2, workers=1)
    res = CliRunner().invoke(app, ["campaign", "run", str(spec), "--out", str(out2), "--resume", "--force-new"])
    assert res.exit_code == 2 and "choose one" in res.stderr


def test_out_is_an_existing_file_refused_before_running(tmp_path):
    spec = _write(tmp_path, runs=2)
    f = tmp_path / "taken"
    f.write_text("x")
    res = CliRunner().invoke(app, ["campaign", "run", str(spec), "--out", str(f)])
    assert res.exit_code == 2 and "exists and is not a folder" in res.stderr
    assert f.read_text() == "x"


def test_relative_paths_resolve_from_the_files_folder_not_the_working_directory(tmp_path, monkeypatch):
    # the campaign names its base relatively; the base names a vehicle file relatively
    import shutil

    from auvftc.vehicle.library import _library_dir

    proj = tmp_path / "project"
    (proj / "scen" / "vehicles").mkdir(parents=True)
    shutil.copy(_library_dir() / "pool_robot_60kg.yaml", proj / "scen" / "vehicles" / "robot.yaml")
    (proj / "scen" / "base.yaml").write_text(SCEN.format(vehicle="vehicles/robot.yaml"))
    spec = proj / "camp.yaml"
    spec.write_text(CAMP.format(base="scen/base.yaml", runs=2, seed=5))
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    out = Path("rel_out")
    run_campaign(spec, out, workers=1)
    assert (elsewhere / "rel_out" / MANIFEST).is_file()
    # the same rows as the bundled vehicle by name: the relative file was the one read
    ref = tmp_path / "ref"
    ref.mkdir()
    spec2 = _write(ref, runs=2, seed=5)
    run_campaign(spec2, ref / "out", workers=1)
    pd.testing.assert_frame_equal(_rows(out), _rows(ref / "out"))
    # the manifest fingerprints the vehicle file that was read
    files = Manifest.open(out).data["determinants"]["files"]
    assert any(p.endswith("scen/vehicles/robot.yaml") for p in files)


def test_diverged_runs_have_missing_metrics_with_status_and_time(tmp_path):
    spec = _write(tmp_path, runs=4)
    # a speed bound the initial transient must exceed: every run of this method diverges part-way
    spec.write_text(spec.read_text().replace("stiff: {controller: {kp: 120.0}}", "wild: {limits: {max_speed: 0.001}}"))
    df, _ = run_batch(load_campaign(spec), [0, 1])
    metric_cols = [c for c in df.columns if c.startswith("m_")]
    assert metric_cols
    wild, soft = df[df.method == "wild"], df[df.method == "soft"]
    assert (wild["status"] == "diverged").all() and np.isfinite(wild["t_diverged"]).all()
    assert wild[metric_cols].isna().all().all()
    assert (soft["status"] == "ok").all() and soft["t_diverged"].isna().all() and np.isfinite(soft[metric_cols].to_numpy(float)).any()


def test_lazy_draws_equal_the_spawned_children_and_grid_order(tmp_path):
    spec = _write(tmp_path, runs=5)
    small = load_campaign(spec)
    kids = np.random.SeedSequence(3).spawn(5)
    for i in range(5):
        rng = np.random.default_rng(kids[i])
        value = 0.1 + 0.8 * rng.random()  # uniform(0.1, 0.9) by the same generator
        vals, seed = small.run_parameters(i)
        assert vals["actuators.faults[0].magnitude"] == pytest.approx(value, rel=1e-15)
        assert seed == int(rng.integers(0, 2**31 - 1))
    big_spec = tmp_path / "big.yaml"
    big_spec.write_text(spec.read_text().replace("runs: 5", "runs: 1000000"))
    big = load_campaign(big_spec)  # nothing is drawn per run at load time
    assert big.run_parameters(3) == small.run_parameters(3)
    assert big.run_parameters(999_999)[0]["actuators.faults[0].magnitude"] > 0
    import itertools

    grid_spec = tmp_path / "grid.yaml"
    grid_spec.write_text(spec.read_text().replace(
        "parameters:\n  actuators.faults[0].magnitude: uniform(0.1, 0.9)\n",
        "grid:\n  actuators.faults[0].magnitude: [0.1, 0.2, 0.3]\n  controller.kd: [100.0, 120.0]\n"))
    g = load_campaign(grid_spec)
    want = list(itertools.product([0.1, 0.2, 0.3], [100.0, 120.0]))
    assert [tuple(g.run_parameters(i)[0].values()) for i in range(g.n_runs)] == want


def test_two_same_named_campaigns_on_one_cluster_keep_their_own_rows(tmp_path):
    distributed = pytest.importorskip("distributed")
    a = _write(tmp_path / "a", runs=4, seed=1)
    b = _write(tmp_path / "b", runs=4, seed=2)  # same name "mtest", other draws
    results, errors = {}, []

    def go(spec, out):
        try:
            results[out] = run_campaign(spec, out, scheduler=addr)
        except BaseException as exc:  # noqa: BLE001 - reported by the assertion below
            errors.append(exc)

    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None) as cluster:
        addr = cluster.scheduler_address
        threads = [threading.Thread(target=go, args=(a, tmp_path / "a" / "out")), threading.Thread(target=go, args=(b, tmp_path / "b" / "out"))]
        for t in threads:
            t.start()
        for t in threads:
            t.join(timeout=300)
    assert not errors, errors
    import dask

    assert dask.config.get("scheduler", None) is None  # the campaign's client did not become dask's default
    for spec, out in ((a, tmp_path / "a" / "out"), (b, tmp_path / "b" / "out")):
        want = run_batch(load_campaign(spec), range(4))[0].sort_values(["run", "method"], ignore_index=True)
        pd.testing.assert_frame_equal(_rows(out), want)
    assert not _rows(tmp_path / "a" / "out").equals(_rows(tmp_path / "b" / "out"))


def test_unreachable_scheduler_is_cluster_lost_exit_3_one_line(tmp_path):
    import socket

    spec = _write(tmp_path, runs=2)
    with socket.socket() as s:  # a port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    with pytest.raises(ClusterLost, match="cluster lost"):
        run_campaign(spec, tmp_path / "o1", scheduler=f"tcp://127.0.0.1:{port}", wait_workers=1)
    res = CliRunner().invoke(app, ["campaign", "run", str(spec), "--out", str(tmp_path / "o2"), "--scheduler",
                                   f"tcp://127.0.0.1:{port}", "--wait-workers", "1"])
    assert res.exit_code == 3, res.output
    lines = [ln for ln in res.stderr.splitlines() if ln.strip() and "━" not in ln and "/" not in ln.split()[0]]
    assert any("cluster lost" in ln and "--resume" in ln for ln in res.stderr.splitlines())
    assert "Traceback" not in res.stderr and len([ln for ln in res.stderr.splitlines() if "error" in ln]) == 1, lines


def test_no_workers_is_reported_and_bounded_by_wait_workers(tmp_path):
    distributed = pytest.importorskip("distributed")
    spec = _write(tmp_path, runs=2)
    notes = []
    with distributed.LocalCluster(n_workers=0, processes=False, dashboard_address=None) as cluster:
        with pytest.raises(NoWorkers, match="no Dask workers connected .* for 1 s"):
            run_campaign(spec, tmp_path / "o", scheduler=cluster.scheduler_address, wait_workers=1, on_note=notes.append)
    assert any("no Dask workers are connected" in n and "--wait-workers" in n for n in notes)
    # the folder stays resumable: started, nothing stored
    assert Manifest.open(tmp_path / "o").records() == {}


def test_task_keys_name_the_folder_and_fingerprint(tmp_path, monkeypatch):
    distributed = pytest.importorskip("distributed")
    spec = _write(tmp_path, runs=2)
    keys = []
    real_submit = distributed.Client.submit

    def spy(self, *args, **kw):
        keys.append(kw.get("key"))
        return real_submit(self, *args, **kw)

    monkeypatch.setattr(distributed.Client, "submit", spy)
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None) as cluster:
        i1 = run_campaign(spec, tmp_path / "o1", scheduler=cluster.scheduler_address)
        run_campaign(spec, tmp_path / "o2", scheduler=cluster.scheduler_address)
    assert len(keys) == 2 and keys[0] != keys[1]
    assert i1["fingerprint"][:16] in keys[0] and keys[0].startswith("mtest-")
    pd.testing.assert_frame_equal(_rows(tmp_path / "o1"), _rows(tmp_path / "o2"))
