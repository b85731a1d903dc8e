"""Every malformed file of this folder, run through the CLI, exits 2 naming the key, in one line, writing nothing.

``s_*.yaml`` are scenarios (``auvftc run FILE --out OUT``), ``c_*.yaml`` campaigns
(``auvftc campaign run FILE --out OUT``); ``support/`` holds the valid base scenario
and vehicle file they start from and the malformed vehicle files some scenarios name.
Each file says what is wrong with it on its first line and, on a ``# expect:`` line, the
key (or the words) the error must name. The commands run from an empty working
directory, so relative file names can only resolve against the files' own folder.
"""

import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from auvftc.cli import app

HERE = Path(__file__).parent
CORPUS = sorted(HERE.glob("s_*.yaml")) + sorted(HERE.glob("c_*.yaml"))


def _expect(f: Path) -> str:
    for line in f.read_text().splitlines():
        if line.startswith("# expect:"):
            return line.split(":", 1)[1].strip()
    raise AssertionError(f"{f.name} has no '# expect:' line")


def _snapshot(folder: Path) -> dict:
    return {p.relative_to(folder): p.stat().st_mtime_ns for p in folder.rglob("*")}


def _command(f: Path, out: str) -> list[str]:
    return (["run", str(f), "-q"] if f.name.startswith("s_") else ["campaign", "run", str(f)]) + ["--out", out]


def test_the_corpus_is_large_and_covers_both_kinds():
    assert len(CORPUS) >= 40
    assert sum(f.name.startswith("s_") for f in CORPUS) >= 20 and sum(f.name.startswith("c_") for f in CORPUS) >= 20


@pytest.fixture(scope="module")
def corpus_before():
    return _snapshot(HERE)


@pytest.mark.parametrize("f", CORPUS, ids=[f.stem for f in CORPUS])
def test_malformed_file_exits_2_naming_the_key_and_writes_nothing(f, tmp_path, monkeypatch, corpus_before):
    monkeypatch.chdir(tmp_path)
    res = CliRunner().invoke(app, _command(f, "out"))
    err = res.stderr
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert res.exit_code == 2, (res.exit_code, err, res.exception)
    assert len(lines) == 1 and lines[0].startswith("error: "), err
    assert lines[0].startswith(f"error: {f}:"), lines[0]  # the file and the line
    assert _expect(f) in lines[0], lines[0]
    assert "Traceback" not in err and not res.stdout.strip()
    assert list(tmp_path.iterdir()) == [], "something was written"
    assert _snapshot(HERE) == corpus_before, "something was written next to the corpus"


@pytest.mark.parametrize("name", ["s_python_payload.yaml", "c_code_in_distribution.yaml", "s_alias_bomb.yaml", "s_deep_nesting.yaml"])
def test_as_a_process_one_line_and_no_payload_runs(name, tmp_path):
    f = HERE / name
    proc = subprocess.run([sys.executable, "-m", "auvftc.cli", *_command(f, str(tmp_path / "out"))],
                          capture_output=True, text=True, cwd=tmp_path, timeout=300)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert len([ln for ln in proc.stderr.splitlines() if ln.strip()]) == 1, proc.stderr
    assert _expect(f) in proc.stderr
    assert list(tmp_path.iterdir()) == [] and not (HERE / "PAYLOAD_RAN").exists()


@pytest.mark.parametrize("kind", ["huge_list", "huge_file"])
def test_huge_inputs_are_refused_before_parsing_them_all(kind, tmp_path, monkeypatch):
    base = (HERE / "support" / "base.yaml").read_text().replace("vehicle: vehicle_ok.yaml", "vehicle: pool_robot_60kg")
    if kind == "huge_list":  # ten million points would take gigabytes once parsed; 200 000 are enough to show the limit
        text = base + "waypoints: [" + ", ".join(["0"] * 200_000) + "]\n"
        words = "waypoints"
    else:
        text = base + "description: '" + "x" * (2 << 20) + "'\n"
        words = "above the limit"
    f = tmp_path / "in" / f"{kind}.yaml"
    f.parent.mkdir()
    f.write_text(text)
    monkeypatch.chdir(tmp_path)
    res = CliRunner().invoke(app, ["run", str(f), "-q", "--out", "out"])
    assert res.exit_code == 2 and words in res.stderr and len(res.stderr.strip().splitlines()) == 1, res.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["in"]
