"""The command line: runs, lists, and bad input reported as one line with exit status 2."""

import subprocess
from pathlib import Path
import sys

from typer.testing import CliRunner

from auvftc.cli import app

runner = CliRunner()

GOOD = """\
name: cli_t
vehicle: pool_robot_60kg
initial:
  eta: [0.3, 0.0, 0.0, 0.0, 0.0, 0.0]
timing:
  duration: 20.0
  dt_control: 0.05
reference:
  type: set_point
  eta: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
controller:
  type: pd
  kp: 60.0
  kd: 120.0
metrics:
  t_start: 15.0
  tol: 0.01
"""


def test_run_prints_metrics_and_saves(tmp_path):
    f = tmp_path / "s.yaml"
    f.write_text(GOOD)
    res = runner.invoke(app, ["run", str(f), "-q", "--out", str(tmp_path / "out")])
    assert res.exit_code == 0, res.output
    assert "status ok" in res.output
    assert "rms" in res.output and "energy" in res.output
    import xarray as xr

    ds = xr.load_dataset(tmp_path / "out" / "cli_t.nc")
    assert ds["eta"].shape == (401, 6)
    assert abs(float(ds["eta"][-1, 0])) < 0.01  # converged to the set-point
    assert (tmp_path / "out" / "cli_t.metrics.json").exists()


def test_malformed_file_exit_2_one_line_no_traceback(tmp_path):
    f = tmp_path / "bad.yaml"
    f.write_text(GOOD.replace("kp: 60.0", "kp: [1, 2]"))
    proc = subprocess.run([sys.executable, "-m", "auvftc.cli", "run", str(f)], capture_output=True, text=True)
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    lines = [ln for ln in proc.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, proc.stderr
    assert "bad.yaml:13: controller.kp:" in lines[0]


def test_unknown_scenario_exit_2():
    res = runner.invoke(app, ["run", "nope_not_here"])
    assert res.exit_code == 2
    assert "unknown scenario" in res.output


def test_diverged_run_exit_1(tmp_path):
    f = tmp_path / "div.yaml"
    # positive feedback through a negative-gain trick is impossible (gains ≥ 0), so
    # diverge by a tight speed bound that the transient must exceed
    f.write_text(GOOD + "limits:\n  max_speed: 0.001\n")
    res = runner.invoke(app, ["run", str(f), "-q"])
    assert res.exit_code == 1, res.output
    assert "diverged at t =" in res.output and "linear speed" in res.output


def test_validate_and_lists(tmp_path):
    f = tmp_path / "ok.yaml"
    f.write_text(GOOD)
    assert runner.invoke(app, ["validate", str(f)]).exit_code == 0
    res = runner.invoke(app, ["list", "vehicles"])
    assert res.exit_code == 0 and "bluerov2_heavy" in res.output
    res = runner.invoke(app, ["list", "scenarios"])
    assert res.exit_code == 0 and "pd_bluerov2_helix" in res.output
    res = runner.invoke(app, ["list", "components"])
    assert res.exit_code == 0 and "figure_eight" in res.output


def test_out_that_is_a_file_is_refused_before_simulating(tmp_path):
    f = tmp_path / "s.yaml"
    f.write_text(GOOD)
    taken = tmp_path / "taken"
    taken.write_text("keep me")
    res = runner.invoke(app, ["run", str(f), "-q", "--out", str(taken)])
    assert res.exit_code == 2 and "exists and is not a folder" in res.stderr
    assert "status" not in res.stdout  # nothing was simulated
    assert taken.read_text() == "keep me"
    res = runner.invoke(app, ["run", str(f), "-q", "--out", str(taken / "below")])
    assert res.exit_code == 2 and "is a file, not a folder" in res.stderr


def test_out_without_permission_is_refused_before_simulating(tmp_path):
    import os

    import pytest

    if os.geteuid() == 0:
        pytest.skip("root may write anywhere")
    f = tmp_path / "s.yaml"
    f.write_text(GOOD)
    locked = tmp_path / "locked"
    locked.mkdir(mode=0o500)
    res = runner.invoke(app, ["run", str(f), "-q", "--out", str(locked / "o")])
    assert res.exit_code == 2 and "no permission" in res.stderr and "status" not in res.stdout


def test_names_written_to_disk_stay_inside_out(tmp_path):
    f = tmp_path / "s.yaml"
    f.write_text(GOOD.replace("name: cli_t", "name: ../../escaped/x y"))
    out = tmp_path / "a" / "out"
    res = runner.invoke(app, ["run", str(f), "-q", "--out", str(out)])
    assert res.exit_code == 0, res.output
    written = sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*") if p.is_file())
    assert written == [Path("a/out/escaped_x_y.metrics.json"), Path("a/out/escaped_x_y.nc"), Path("s.yaml")]


def test_error_messages_show_bracketed_values(tmp_path):
    # rich would swallow "[...]" as markup: a value list must reach the terminal as written
    f = tmp_path / "s.yaml"
    f.write_text(GOOD.replace("kp: 60.0", "kp: [-1.0, 1.0, 1.0, 1.0, 1.0, 1.0]"))
    res = runner.invoke(app, ["run", str(f), "-q"])
    assert res.exit_code == 2 and "got [-1.0, 1.0, 1.0, 1.0, 1.0, 1.0]" in res.stderr, res.stderr


def test_max_memory_limit(tmp_path):
    f = tmp_path / "s.yaml"
    f.write_text(GOOD)
    res = runner.invoke(app, ["run", str(f), "-q", "--max-memory", "0.00001"])  # ≈ 10 kB: the 401-sample logs need more
    assert res.exit_code == 2 and "timing.duration: the logs need about" in res.stderr and "--max-memory" in res.stderr
    res = runner.invoke(app, ["run", str(f), "-q", "--max-memory", "0"])
    assert res.exit_code == 2 and "--max-memory: must be a positive number" in res.stderr


def test_relative_paths_in_a_scenario_resolve_from_its_folder(tmp_path, monkeypatch):
    from auvftc.vehicle.library import _library_dir

    (tmp_path / "proj" / "veh").mkdir(parents=True)
    (tmp_path / "proj" / "veh" / "robot.yaml").write_text((_library_dir() / "pool_robot_60kg.yaml").read_text())
    f = tmp_path / "proj" / "s.yaml"
    f.write_text(GOOD.replace("vehicle: pool_robot_60kg", "vehicle: veh/robot.yaml").replace("duration: 20.0", "duration: 1.0").replace("t_start: 15.0", "t_start: 0.5"))
    (tmp_path / "other").mkdir()
    monkeypatch.chdir(tmp_path / "other")
    res = runner.invoke(app, ["run", "../proj/s.yaml", "-q"])
    assert res.exit_code == 0 and "status ok" in res.stdout, res.output


def test_run_stops_on_sigint_and_sigterm_with_one_message(monkeypatch):
    import os
    import signal
    import time

    import pytest

    import auvftc.cli as cli

    for sig, code in ((signal.SIGINT, 130), (signal.SIGTERM, 143)):
        def fake_run(*args, sig=sig):
            os.kill(os.getpid(), sig)  # arrives while "simulating"
            time.sleep(30)
            pytest.fail("the signal did not stop the command")

        monkeypatch.setattr(cli, "_run", fake_run)
        before = signal.getsignal(signal.SIGTERM)
        res = runner.invoke(app, ["run", "pd_bluerov2_helix", "-q"])
        assert res.exit_code == code, res.output
        assert res.stderr.strip() == "interrupted: nothing more was simulated or saved"
        assert signal.getsignal(signal.SIGTERM) is before  # the handler is restored afterwards
