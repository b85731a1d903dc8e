"""The reproduction pipeline: tables against paper values, verdicts, saved results, the HTML report."""

import json
import math
import re
import shutil
import subprocess

import pytest

from auvftc.report import reproduce as rp
from auvftc.report.studies import STUDIES, Row, ordering_verdict


def test_ordering_verdicts():
    row = Row("rms_x", "RMS X", paper={"A": 1.0, "B": 2.0, "C": 2.0})
    assert ordering_verdict({"A": 0.1, "B": 0.3, "C": 0.2}, row) == "yes"  # B = C in the paper: either order
    assert ordering_verdict({"A": 0.4, "B": 0.3, "C": 0.5}, row) == "no"
    assert ordering_verdict({"A": 0.1}, row) == "n/a"
    claim = Row("x", "x", order=("A", "B"))
    assert ordering_verdict({"A": 1.0, "B": 2.0}, claim) == "yes"
    assert ordering_verdict({"A": 3.0, "B": 2.0}, claim) == "no"
    bound = Row("t", "t", bound=3.0)
    assert ordering_verdict({"A": 2.5}, bound) == "yes"
    assert ordering_verdict({"A": 3.5}, bound) == "no"
    assert ordering_verdict({"A": float("inf")}, bound) == "n/a"


def test_ordering_verdict_counts_non_finite_as_worst_on_request():
    row = Row("rms_x", "RMS X", paper={"A": 1.0, "B": 2.0})
    inf = math.inf
    assert ordering_verdict({"A": 0.1, "B": inf}, row) == "n/a"  # skipped by default
    assert ordering_verdict({"A": 0.1, "B": inf}, row, nonfinite="worst") == "yes"
    assert ordering_verdict({"A": inf, "B": 0.1}, row, nonfinite="worst") == "no"
    assert ordering_verdict({"A": inf, "B": inf}, row, nonfinite="worst") == "n/a"
    assert ordering_verdict({"A": None, "B": 3.0}, row, nonfinite="worst") == "no"
    assert ordering_verdict({"A": inf}, Row("t", "t", bound=3.0), nonfinite="worst") == "no"
    with pytest.raises(ValueError, match="nonfinite"):
        ordering_verdict({"A": 1.0}, row, nonfinite="drop")


def test_every_study_names_bundled_scenarios_and_known_metrics():
    for st in STUDIES.values():
        assert st.reconstructions, st.key
        for case in st.cases:
            assert case.rows
            for row in case.rows:
                if row.paper:
                    assert set(row.paper) <= set(case.methods), (st.key, row.label)


def test_run_studies_writes_results_tables_and_report(tmp_path, fake_study):
    out = tmp_path / "out"
    prov = rp.run_studies(["zz"], out, robustness=False, command="pytest run")
    assert set(prov["runs"]) == {"stiff", "soft"}
    assert prov["command"] == "pytest run"
    rows = rp.load_tables(out)
    rms = next(r for r in rows if r.key == "rms_x")
    assert rms.ours["stiff"] < rms.ours["soft"] and rms.verdict == "yes"
    assert rms.paper == {"stiff": 0.01, "soft": 0.02}
    energy = next(r for r in rows if r.key == "energy")
    assert energy.verdict in ("yes", "no")
    html = (out / "report.html").read_text()
    assert "Study zz" in html and 'id="fig-zz-path"' in html and "id='summary'" in html and "id='toc'" in html
    assert "<img src='data:image/png" not in html  # one figure set: static PNGs are exported and linked, not repeated
    assert (out / "figures" / "zz_path.png").exists() and "figures/zz_path.png" in html
    # rebuilding from saved results gives the same tables without simulating
    before = json.loads((out / "tables.json").read_text())
    (out / "report.html").unlink()
    rp.write_outputs(out, ["zz"])
    assert json.loads((out / "tables.json").read_text()) == before
    assert (out / "report.html").exists()


_PROBE = """
<script>window.addEventListener('load',()=>{
  const figs=[...document.querySelectorAll('.js-plotly-plot')];
  const missing=[];
  for(const f of figs){
    for(const [k,ax] of Object.entries(f.layout||{})){
      if(!/^[xy]axis[0-9]*$/.test(k)) continue;
      const t=ax.title&&(typeof ax.title==='string'?ax.title:ax.title.text);
      if(!t && !ax.matches) missing.push(f.id+'.'+k);
    }
  }
  // numbers must not wrap mid-token: every cell holding a number (not a label) keeps to one line
  const wrapping=[...document.querySelectorAll('td')].filter(td=>/[0-9]/.test(td.textContent)
      && !td.classList.contains('label') && getComputedStyle(td).whiteSpace!=='nowrap').length;
  if(wrapping) missing.push('wrapping-cells:'+wrapping);
  const s=document.getElementById('summary');
  const rows=s?s.querySelectorAll('tbody tr').length:0;
  document.title='FIGS='+figs.length+';ERRS='+window.__errs.length+';NOTITLE='+missing.join(',')+';SUMMARY='+rows+';'+window.__errs.join('|');
});</script></body>"""


@pytest.mark.skipif(shutil.which("chromium") is None, reason="Debian chromium not installed (.ci/run installs it)")
def test_report_renders_in_headless_chromium_with_titled_axes_and_a_summary(tmp_path, fake_study):
    out = tmp_path / "out"
    rp.run_studies(["zz"], out)
    page = out / "report.html"
    probe = out / "probe.html"
    # wrap the report: collect JS errors; then report figures, axes without a title, summary rows and errors
    probe.write_text(
        "<script>window.__errs=[];window.addEventListener('error',e=>window.__errs.push(String(e.message)));</script>"
        + page.read_text().replace("</body>", _PROBE)
    )
    cmd = [
        "chromium", "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
        "--disable-component-update", "--no-first-run", f"--user-data-dir={tmp_path / 'chrome'}",
        "--window-size=420,900", "--virtual-time-budget=5000", "--dump-dom", probe.as_uri(),
    ]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr[-2000:]
    m = re.search(r"<title>FIGS=(\d+);ERRS=(\d+);NOTITLE=(.*?);SUMMARY=(\d+);(.*?)</title>", proc.stdout)
    assert m, proc.stdout[:500]
    assert int(m.group(2)) == 0, m.group(5)
    assert int(m.group(1)) >= 3  # path, errors, thruster load (+ states)
    assert m.group(3) == "", f"axes without a title, or number cells that wrap: {m.group(3)}"
    assert int(m.group(4)) == 1  # one summary row per study


def test_parallel_runs_give_the_same_tables(tmp_path, fake_study):
    rp.run_studies(["zz"], tmp_path / "seq", jobs=1)
    rp.run_studies(["zz"], tmp_path / "par", jobs=2)
    for name in ("tables.json", "robustness.json"):
        seq = json.loads((tmp_path / "seq" / name).read_text())
        par = json.loads((tmp_path / "par" / name).read_text())
        assert seq == par, name


def test_tuned_column_when_every_method_has_tuned_gains(tmp_path, fake_study, monkeypatch):
    from conftest import write_scenario

    tdir = tmp_path / "tuned"
    tdir.mkdir()
    # "tuned" gains that swap the ordering: the stiff method made the softest
    tuned = {"stiff": write_scenario(tdir, "stiff", 5.0), "soft": write_scenario(tdir, "soft", 20.0)}
    monkeypatch.setattr(rp, "tuned_scenario", lambda name: tuned.get(rp.run_key(name)))
    out = tmp_path / "out"
    rp.run_studies(["zz"], out, robustness=False)
    rows = rp.load_tables(out)
    rms = next(r for r in rows if r.key == "rms_x")
    assert rms.verdict == "yes" and rms.tuned_verdict == "no"
    assert rms.tuned["soft"] < rms.tuned["stiff"] and rms.tuned["soft"] == pytest.approx(rms.ours["soft"])
    assert (out / "zz" / "tuned" / "soft.metrics.json").exists()
    info = json.loads((out / "tables.json").read_text())["tuned"]["zz"]
    assert info == {"bundled": True, "missing": []}
    html = (out / "report.html").read_text()
    assert "reproduced? (tuned)" in html
    # rebuilt from the saved results, the tuned column stays
    rp.write_outputs(out, ["zz"])
    assert next(r for r in rp.load_tables(out) if r.key == "rms_x").tuned_verdict == "no"


def test_no_tuned_column_unless_every_method_has_tuned_gains(tmp_path, fake_study, monkeypatch):
    from conftest import write_scenario

    only = write_scenario(tmp_path / "..", "stiff_tuned", 300.0)
    monkeypatch.setattr(rp, "tuned_scenario", lambda name: only if rp.run_key(name) == "stiff" else None)
    out = tmp_path / "out"
    prov = rp.run_studies(["zz"], out, robustness=False)
    assert all(not e["tuned"] for e in prov["runs"].values())
    assert all(r.tuned is None and r.tuned_verdict == "" for r in rp.load_tables(out))
    assert json.loads((out / "tables.json").read_text())["tuned"]["zz"]["bundled"] is False
    assert "No tuned gains are bundled for this study" in (out / "report.html").read_text()


def test_bundled_tuned_lookup(tmp_path, monkeypatch):
    import auvftc.scenario as scen

    (tmp_path / "tuned").mkdir()
    (tmp_path / "tuned" / "s003_pd.yaml").write_text("name: x\n")
    monkeypatch.setattr(scen, "_bundled_dir", lambda: tmp_path)
    assert rp.tuned_scenario("s003_pd") == "tuned/s003_pd"
    assert rp.tuned_scenario("s003_ismc") is None
    assert rp.tuned_for(STUDIES["003"]) is None


def test_provenance_names_command_commit_versions_and_platform():
    import importlib.metadata as md
    import platform

    p = rp.provenance_info("auvftc reproduce 003")
    assert p["command"] == "auvftc reproduce 003"
    assert p["dependencies"]["numpy"] == md.version("numpy") and "plotly" in p["dependencies"]
    assert p["platform"] == platform.platform()
    assert p["git_commit"] is None or re.fullmatch(r"[0-9a-f]{40}", p["git_commit"])


def test_cli_quick_reproduce_logs_every_finished_simulation(tmp_path, fake_study, monkeypatch):
    import sys

    from typer.testing import CliRunner

    from auvftc.cli import app

    log = tmp_path / "run.log"
    args = ["reproduce", "zz", "--quick", "--jobs", "1", "--out", str(tmp_path / "o"), "--log", str(log)]
    monkeypatch.setattr(sys, "argv", ["auvftc"] + args)  # the command recorded is the one typed
    res = CliRunner().invoke(app, args)
    assert res.exit_code == 0, res.output
    lines = log.read_text().splitlines()
    prov = json.loads((tmp_path / "o" / "provenance.json").read_text())
    n_sim = len(prov["runs"]) + len(prov["robustness_tasks"])
    assert sum(": ok (" in ln for ln in lines) == n_sim
    assert lines[0].endswith("start: auvftc reproduce zz --quick --jobs 1 --out " + str(tmp_path / "o") + " --log " + str(log))
    assert "quick" in lines[-1] and "total wall time" in lines[-1]
    text = " ".join(res.output.split())  # rich wraps long lines without a terminal
    assert "[quick: shortened runs, not the papers' settings]" in text and "robustness" in text
    assert "[case | stiff kp = 5]" in text  # labels in brackets are printed, not taken as markup
    bad = CliRunner().invoke(app, ["reproduce", "zz", "--runs", "0", "--out", str(tmp_path / "b")])
    assert bad.exit_code == 2 and "--runs" in bad.output and "Traceback" not in bad.output
    assert not (tmp_path / "b").exists()


def test_verdict_changes_and_markdown_between_two_reproductions(tmp_path, fake_study, monkeypatch):
    from typer.testing import CliRunner

    from auvftc.cli import app
    from conftest import write_scenario

    rp.run_studies(["zz"], tmp_path / "old", robustness=False)
    # the "new" code makes the stiff method soft: its RMS verdict changes, the claim-free energy row too
    write_scenario(tmp_path, "stiff", 5.0)
    rp.run_studies(["zz"], tmp_path / "new", robustness=False)
    changes = rp.verdict_changes(rp.load_tables(tmp_path / "old"), rp.load_tables(tmp_path / "new"))
    rms = next(c for c in changes if c["key"] == "rms_x")
    assert (rms["old"], rms["new"]) == ("yes", "no") and rms["new_values"]["stiff"] > rms["old_values"]["stiff"]
    assert rp.verdict_changes(rp.load_tables(tmp_path / "old"), rp.load_tables(tmp_path / "old")) == []
    md = tmp_path / "tables.md"
    res = CliRunner().invoke(app, ["report", str(tmp_path / "new"), "--compare", str(tmp_path / "old"), "--markdown", str(md)])
    assert res.exit_code == 0, res.output
    saved = json.loads((tmp_path / "new" / "verdict_changes.json").read_text())["changes"]
    assert saved == json.loads(json.dumps(changes))
    text = md.read_text()
    assert "| metric | stiff ours | stiff paper | soft ours | soft paper | order ok? |" in text
    assert "| RMS X (m) |" in text and "| no |" in text
    bad = CliRunner().invoke(app, ["report", str(tmp_path / "new"), "--compare", str(tmp_path / "nowhere")])
    assert bad.exit_code == 2 and "--compare" in bad.output
