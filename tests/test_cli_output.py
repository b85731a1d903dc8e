"""Command-line output without a terminal: full numbers, parseable formats, units, quick start-up."""

import csv
import io
import json
import math
import subprocess
import sys

import pytest

SCEN = """\
name: out_t
vehicle: pool_robot_60kg
initial:
  eta: [0.3, 0.1, 0.0, 0.0, 0.0, 0.05]
timing: {duration: 6.0, dt_control: 0.05}
reference: {type: set_point, eta: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]}
controller: {type: pd, kp: 60.0, kd: 120.0}
"""


def _cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "auvftc.cli", *args], capture_output=True, text=True, cwd=cwd)


@pytest.fixture(scope="module")
def saved(tmp_path_factory):
    d = tmp_path_factory.mktemp("cli")
    f = d / "s.yaml"
    f.write_text(SCEN)
    proc = _cli("run", str(f), "--out", str(d / "out"))
    assert proc.returncode == 0, proc.stderr
    metrics = json.loads((d / "out" / "out_t.metrics.json").read_text())
    return f, proc.stdout, metrics


def test_piped_table_has_full_precision_numbers(saved):
    _, out, metrics = saved
    # a redirected run prints plain fixed-width columns: every value as its shortest round-trip repr
    for key in ("rms_x", "rms_psi", "max_abs_y", "energy"):
        assert repr(float(metrics[key])) in out, (key, out)
    assert "…" not in out and "..." not in out
    assert "µs per control step" in out  # status lines are not cut either
    assert "rms_x" not in out  # per-DOF layout: a row per family with a unit column
    header = next(ln for ln in out.splitlines() if ln.startswith("metric "))
    assert header.split()[:3] == ["metric", "unit", "x"]
    row = next(ln for ln in out.splitlines() if ln.startswith("rms "))
    assert "m | rad" in row


def test_csv_and_json_round_trip_exactly(saved):
    f, _, metrics = saved
    proc = _cli("run", str(f), "--format", "csv")
    assert proc.returncode == 0, proc.stderr
    rows = list(csv.DictReader(io.StringIO(proc.stdout)))  # status lines went to stderr
    assert "status ok" in proc.stderr
    rms = next(r for r in rows if r["metric"] == "rms")
    assert float(rms["x"]) == metrics["rms_x"] and float(rms["psi"]) == metrics["rms_psi"]
    proc = _cli("run", str(f), "--format", "json", "--degrees")
    doc = json.loads(proc.stdout)
    rows = next(iter(doc.values()))
    rms = next(r for r in rows if r["metric"] == "rms")
    assert rms["unit"] == "m | deg"
    assert rms["psi"] == pytest.approx(math.degrees(metrics["rms_psi"]), rel=1e-15)
    assert rms["x"] == metrics["rms_x"]


def test_markdown_and_bad_format(saved):
    f, _, metrics = saved
    proc = _cli("run", str(f), "-f", "markdown")
    assert "| metric | unit |" in proc.stdout and repr(float(metrics["rms_y"])) in proc.stdout
    proc = _cli("run", str(f), "-f", "xml")
    assert proc.returncode == 2 and "--format" in proc.stderr and "Traceback" not in proc.stderr


def test_lists_are_full_when_piped():
    proc = _cli("list", "scenarios")
    assert proc.returncode == 0
    from auvftc import list_scenarios

    for name, desc in list_scenarios().items():
        assert f"{name}  " in proc.stdout and desc in proc.stdout  # never cut to 80 columns
    proc = _cli("list", "campaigns", "-f", "json")
    from auvftc import list_campaigns

    assert [r["campaign"] for r in json.loads(proc.stdout)["campaigns"]] == list(list_campaigns())
    proc = _cli("list", "components", "-f", "csv")
    from auvftc import list_components

    n = sum(len(v) for v in list_components().values())
    assert len(list(csv.DictReader(io.StringIO(proc.stdout)))) == n


def test_help_imports_no_heavy_module():
    code = ("import sys, auvftc.cli as c\n"
            "heavy = [m for m in ('numpy', 'numba', 'pandas', 'xarray', 'scipy', 'matplotlib', 'auvftc.simulation') if m in sys.modules]\n"
            "print(','.join(heavy))")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert proc.returncode == 0 and proc.stdout.strip() == "", proc.stdout + proc.stderr
    proc = _cli("--help")
    assert proc.returncode == 0 and "campaign" in proc.stdout
