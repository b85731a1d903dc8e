"""`auvftc reproduce`: run every method of every study, save the results, tabulate against the papers.

Layout of an output folder (also what `auvftc report DIR` reads back)::

    DIR/<study>/<scenario>.nc             time series (netCDF, Result.save)
    DIR/<study>/<scenario>.metrics.json   metrics of that run
    DIR/<study>/tuned/<scenario>.*        the same for the tuned-gain variants, when bundled
    DIR/robustness/<study>/<case>/<choice>/  one paired campaign per reconstruction choice
                                          (campaign.yaml, scenarios/, batches/batch-00000.parquet)
    DIR/tables.json                       every table row: ours, paper, ordering verdict (+ tuned)
    DIR/robustness.json                   per cell: fraction of runs in which the paper's ordering holds
    DIR/figures/<study>_*.png             static figures (matplotlib)
    DIR/report.html                       self-contained interactive report (plotly)
    DIR/provenance.json                   command, git commit, versions, platform, scenarios' YAML, seeds, wall times

With ``quick=True`` every run is shortened (`robustness.ROBUSTNESS[...].quick_duration`)
and the robustness campaigns use fewer seeds; tables, files and the report say so.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from .studies import STUDIES, TUNED_PREFIX, Study, ordering_verdict, run_key

__all__ = ["run_studies", "build_tables", "TableRow", "load_tables", "write_outputs", "tuned_scenario",
           "tuned_for", "provenance_info", "verdict_changes", "markdown_tables"]



@dataclass
class TableRow:
    study: str
    case: str
    label: str
    key: str
    ours: dict[str, float | None]
    paper: dict[str, float]
    order: tuple[str, ...]
    bound: float | None
    verdict: str
    note: str = ""
    tuned: dict[str, float | None] | None = None
    tuned_verdict: str = ""


def _scalar(v) -> float | None:
    try:
        x = float(v)
    except (TypeError, ValueError):
        return None
    return x


def tuned_scenario(name: str) -> str | None:
    """The bundled tuned-gain variant of bundled scenario `name` (``tuned/<name>``), or None."""
    from ..scenario import _bundled_dir

    return f"{TUNED_PREFIX}{name}" if (_bundled_dir() / "tuned" / f"{name}.yaml").is_file() else None


def tuned_for(study: Study) -> dict[str, str] | None:
    """Scenario → tuned scenario for every scenario of a study, or None unless all of them have one."""
    found = {s: tuned_scenario(s) for s in study.scenarios}
    return found if all(found.values()) else None


def _tuned_key(scenario: str) -> str:
    return TUNED_PREFIX + run_key(scenario)


def _row_values(metrics, case, r, key_of) -> dict[str, float | None]:
    ours = {}
    for method, scen in case.methods.items():
        val = _scalar(metrics.get(key_of(scen), {}).get(r.key))
        ours[method] = None if val is None else val * r.scale
    return ours


def _verdict(st, r, ours) -> str:
    if r.bound is not None and st.proposed in ours:
        ours = {st.proposed: ours.get(st.proposed)}
    return ordering_verdict(ours, r)


def build_tables(metrics: dict[str, dict], studies: list[Study], tuned: dict[str, bool] | None = None) -> list[TableRow]:
    """Rows of every study's tables from the metrics of its runs (scenario name → metrics).

    For a study with ``tuned[key]`` true, the tuned-gain runs' metrics (keys
    ``tuned/<scenario>``) fill each row's `tuned` values and `tuned_verdict`.
    """
    rows: list[TableRow] = []
    for st in studies:
        with_tuned = bool((tuned or {}).get(st.key))
        for case in st.cases:
            for r in case.rows:
                ours = _row_values(metrics, case, r, run_key)
                row = TableRow(st.key, case.label, r.label, r.key, ours, dict(r.paper), tuple(r.order), r.bound,
                               _verdict(st, r, ours), r.note)
                if with_tuned:
                    row.tuned = _row_values(metrics, case, r, _tuned_key)
                    row.tuned_verdict = _verdict(st, r, row.tuned)
                rows.append(row)
    return rows


def load_tables(out_dir: Path) -> list[TableRow]:
    data = json.loads((Path(out_dir) / "tables.json").read_text())
    return [TableRow(**{**d, "order": tuple(d["order"])}) for d in data["rows"]]


def load_table_info(out_dir: Path) -> dict:
    """tables.json without its rows: studies, quick flag, tuned status per study."""
    data = json.loads((Path(out_dir) / "tables.json").read_text())
    data.pop("rows", None)
    return data


def verdict_changes(old: list[TableRow], new: list[TableRow]) -> list[dict]:
    """Cells whose ordering verdict differs between two reproductions (e.g. before and after a model change).

    Cells are matched by (study, case, metric key); a cell present in only one of the two
    is listed with verdict None on the other side. Each entry has both verdicts and
    both sets of values.
    """
    def index(rows):
        return {(r.study, r.case, r.key): r for r in rows}

    a, b = index(old), index(new)
    out = []
    for k in list(a) + [k for k in b if k not in a]:
        ra, rb = a.get(k), b.get(k)
        va, vb = (ra.verdict if ra else None), (rb.verdict if rb else None)
        if va != vb:
            r = rb or ra
            out.append({"study": k[0], "case": k[1], "key": k[2], "label": r.label, "old": va, "new": vb,
                        "old_values": ra.ours if ra else None, "new_values": rb.ours if rb else None})
    return out


def markdown_tables(rows: list[TableRow], keys: list[str], quick: bool = False) -> str:
    """Every study's tables as Markdown (ours beside the paper, verdict; tuned when present)."""
    from .html import fmt

    lines = []
    for key in keys:
        st = STUDIES[key]
        for case in st.cases:
            crow = [r for r in rows if r.study == key and r.case == case.label]
            tuned = any(r.tuned is not None for r in crow)
            head = ["metric"]
            for m in case.methods:
                head += [f"{m} ours", f"{m} paper"] + ([f"{m} tuned"] if tuned else [])
            head += ["order ok?"] + (["tuned order ok?"] if tuned else [])
            lines += [f"**Study {key} — {case.label}**" + (" (quick: shortened runs, not the papers' settings)" if quick else ""),
                      "", "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
            for r in crow:
                cells = [r.label]
                for m in case.methods:
                    cells += [fmt(r.ours.get(m)), fmt(r.paper.get(m)) if m in r.paper else ""]
                    if tuned:
                        cells.append(fmt((r.tuned or {}).get(m)))
                cells += [r.verdict] + ([r.tuned_verdict] if tuned else [])
                lines.append("| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |")
            lines.append("")
    return "\n".join(lines)


def _run_one(sk: str, name: str, text: str, out_dir: str, subdir: str = "", stem: str | None = None) -> tuple[str, dict, dict]:
    """Run one study scenario (YAML `text` of `name`), save it as DIR/sk/subdir/stem, return (key, metrics, provenance)."""
    from ..scenario import scenario_from_text
    from ..scenario.build import build
    from ..simulation import _jsonable

    b = build(scenario_from_text(text, f"{name}.yaml"))
    res = b.run()
    stem = stem or run_key(name)
    # keep at most ~20 000 samples per saved run (figures); metrics use the full series
    res.save(Path(out_dir) / sk / subdir / f"{stem}.nc", stride=max(1, res.t.size // 20_000))
    entry = {
        "study": sk,
        "status": str(res.status),
        "reason": str(res.reason),
        "seed": b.scenario.model.seed,
        "wall_time_s": res.wall_time,
        "scenario_yaml": b.scenario.text,
    }
    return (f"{subdir}/{stem}" if subdir else stem), {k: _jsonable(v) for k, v in res.metrics.items()}, entry


def _run_robust(campaign: str, method: str, runs: int):
    from .robustness import run_task

    t0 = time.perf_counter()
    df = run_task(campaign, method, runs)
    return df, time.perf_counter() - t0


def provenance_info(command: str | None = None) -> dict:
    """Command, package version, git commit (if the package is in a git work tree), Python, platform, dependencies."""
    import importlib.metadata as md
    import platform
    import re
    import subprocess
    import sys

    from .. import __version__

    here = Path(__file__).resolve().parent
    commit = dirty = None
    try:
        commit = subprocess.run(["git", "-C", str(here), "rev-parse", "HEAD"], capture_output=True, text=True,
                                timeout=10, check=True).stdout.strip() or None
        st = subprocess.run(["git", "-C", str(here), "status", "--porcelain", "--untracked-files=no"],
                            capture_output=True, text=True, timeout=10, check=True).stdout
        dirty = bool(st.strip())
    except (OSError, subprocess.SubprocessError):
        pass
    deps = {}
    try:
        reqs = md.requires("auvftc") or []
    except md.PackageNotFoundError:
        reqs = []
    for req in reqs:
        if "extra ==" in req:
            continue
        name = re.split(r"[\s\[<>=!~;]", req, maxsplit=1)[0]
        try:
            deps[name] = md.version(name)
        except md.PackageNotFoundError:
            deps[name] = None
    return {
        "version": __version__,
        "command": command or "auvftc.report.reproduce.run_studies (Python)",
        "git_commit": commit,
        "git_dirty": dirty,
        "python": sys.version.split()[0],
        "platform": platform.platform(),
        "machine": platform.machine(),
        "cpu_count": __import__("os").cpu_count(),
        "dependencies": deps,
        "started": time.strftime("%Y-%m-%d %H:%M:%S %Z"),
    }


@dataclass
class _Job:
    kind: str  # "main", "tuned", "robust"
    study: str
    name: str
    cost: float
    args: tuple
    label: str = ""
    extra: dict = field(default_factory=dict)


def _cost(text: str) -> float:
    import yaml

    t = yaml.safe_load(text).get("timing", {})
    return float(t.get("duration", 1.0)) / float(t.get("dt_control", 0.01)) * (1 + float(t.get("substeps", 1)) / 4)


def run_studies(
    keys: list[str],
    out_dir: Path,
    *,
    jobs: int = 1,
    quick: bool = False,
    runs: int | None = None,
    robustness: bool = True,
    command: str | None = None,
    on_start: Callable[[str, str, int], None] | None = None,
    on_progress: Callable[[float], None] | None = None,
    on_done: Callable[[str, str, object], None] | None = None,
) -> dict:
    """Run the studies' scenarios, their tuned variants and robustness campaigns; write tables, figures, report.

    With ``jobs > 1`` the (independent) simulations are spread over that many
    processes, longest first; results are identical to a sequential run. `on_done`
    receives (study, what, info) with ``info.status``, ``info.reason``, ``info.wall_time``
    after every finished simulation. `quick` shortens every run and uses fewer
    seeds; `runs` overrides the number of seeds of every robustness campaign.
    """
    from types import SimpleNamespace

    import yaml

    from ..scenario import load_scenario, scenario_from_text
    from ..scenario.build import build
    from .robustness import ROBUSTNESS, plan_campaigns, quick_scenario_text, store_campaign

    if runs is not None and runs < 1:
        raise ValueError(f"--runs: must be at least 1, got {runs}")
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    studies = [STUDIES[k] for k in keys]

    texts: dict[str, str] = {}

    def text_of(sk: str, name: str) -> str:
        if name not in texts:
            t = load_scenario(name).text
            rob = ROBUSTNESS.get(sk)
            if quick and rob is not None:
                t = quick_scenario_text(t, min(rob.quick_duration, float(yaml.safe_load(t)["timing"]["duration"])))
            texts[name] = t
        return texts[name]

    todo: list[_Job] = []
    tuned_status: dict[str, dict] = {}
    for st in studies:
        for name in st.scenarios:
            todo.append(_Job("main", st.key, name, 0.0, (), extra={"stem": run_key(name), "key": run_key(name)}))
        tmap = tuned_for(st)
        missing = [s for s in st.scenarios if tuned_scenario(s) is None]
        tuned_status[st.key] = {"bundled": tmap is not None, "missing": missing}
        if tmap:
            for name, tname in tmap.items():
                todo.append(_Job("tuned", st.key, tname, 0.0, (), extra={"stem": run_key(name), "key": _tuned_key(name)}))
    for j in todo:  # validate everything before the first run
        t = text_of(j.study, j.name)
        build(scenario_from_text(t, f"{j.name}.yaml"))
        j.cost = _cost(t)
        j.args = (j.study, j.name, t, str(out_dir), "tuned" if j.kind == "tuned" else "", j.extra["stem"])
        j.label = j.name if j.kind == "main" else f"{j.extra['stem']} (tuned gains)"
    plans = []
    import shutil

    shutil.rmtree(out_dir / "robustness", ignore_errors=True)  # never report campaigns of other settings or code
    if robustness:
        for st in studies:
            rob = ROBUSTNESS.get(st.key)
            if rob is None:
                continue
            p, tasks = plan_campaigns(st, rob, out_dir, quick=quick, runs=runs, scenario_text=lambda n, sk=st.key: text_of(sk, n))
            plans += p
            for tk in tasks:
                todo.append(_Job("robust", st.key, tk.key, float(tk.n_steps), (tk.campaign, tk.method, tk.runs), tk.label,
                                 {"runs": tk.runs}))

    t0 = time.perf_counter()
    prov: dict = {**provenance_info(command), "quick": quick, "runs": {}, "robustness_tasks": {}}
    metrics: dict[str, dict] = {}
    robust_rows: dict[str, object] = {}

    def record(job: _Job, out) -> None:
        if job.kind == "robust":
            df, wall = out
            bad = int((df["status"] != "ok").sum())
            status = "ok" if bad == 0 else f"{bad} of {len(df)} diverged"
            robust_rows[job.name] = df
            prov["robustness_tasks"][job.name] = {"label": job.label, "runs": len(df), "wall_time_s": wall,
                                                  "diverged": bad}
            info = SimpleNamespace(status=status, reason="", wall_time=wall)
        else:
            key, m, entry = out
            metrics[key] = m
            entry["tuned"] = job.kind == "tuned"
            prov["runs"][key] = entry
            info = SimpleNamespace(status=entry["status"], reason=entry["reason"], wall_time=entry["wall_time_s"])
        if on_done:
            on_done(job.study, job.label, info)

    if jobs <= 1:
        for i, job in enumerate(todo):
            if on_start:
                on_start(job.study, job.label, i)
            if job.kind == "robust":
                record(job, _run_robust(*job.args))
                continue
            sk, name, text, _, subdir, stem = job.args
            b = build(scenario_from_text(text, f"{name}.yaml"))
            res = b.run(progress=on_progress)
            res.save(out_dir / sk / subdir / f"{stem}.nc", stride=max(1, res.t.size // 20_000))
            from ..simulation import _jsonable

            record(job, ((f"{subdir}/{stem}" if subdir else stem), {k: _jsonable(v) for k, v in res.metrics.items()}, {
                "study": sk, "status": str(res.status), "reason": str(res.reason), "seed": b.scenario.model.seed,
                "wall_time_s": res.wall_time, "scenario_yaml": b.scenario.text,
            }))
    else:
        from concurrent.futures import ProcessPoolExecutor, as_completed

        order = sorted(todo, key=lambda j: -j.cost)
        with ProcessPoolExecutor(max_workers=jobs) as ex:
            futs = {(ex.submit(_run_robust, *j.args) if j.kind == "robust" else ex.submit(_run_one, *j.args)): j
                    for j in order}
            for fut in as_completed(futs):
                record(futs[fut], fut.result())
                if on_progress:
                    on_progress(1.0)
    # keep the studies' own order in the provenance file
    prov["runs"] = {j.extra["key"]: prov["runs"][j.extra["key"]] for j in todo if j.kind != "robust"}
    for plan in plans:
        store_campaign(plan, robust_rows)
    prov["wall_time_s"] = time.perf_counter() - t0
    prov["jobs"] = jobs
    prov["tuned"] = tuned_status
    (out_dir / "provenance.json").write_text(json.dumps(prov, indent=1))
    write_outputs(out_dir, keys, metrics, quick=quick, tuned=tuned_status)
    return prov


def collect_metrics(out_dir: Path) -> dict[str, dict]:
    metrics = {}
    for p in sorted(Path(out_dir).glob("*/*.metrics.json")):
        metrics[p.name[: -len(".metrics.json")]] = json.loads(p.read_text())
    for p in sorted(Path(out_dir).glob("*/tuned/*.metrics.json")):
        metrics[TUNED_PREFIX + p.name[: -len(".metrics.json")]] = json.loads(p.read_text())
    return metrics


def write_outputs(out_dir: Path, keys: list[str], metrics: dict[str, dict] | None = None, *,
                  quick: bool | None = None, tuned: dict | None = None) -> list[TableRow]:
    """Tables, robustness fractions, figures and the HTML report from saved results (no simulation).

    `quick` and `tuned` default to what the folder's tables.json (or provenance.json) says.
    """
    from .figures import study_figures
    from .html import write_report
    from .robustness import robustness_tables

    out_dir = Path(out_dir)
    metrics = collect_metrics(out_dir) if metrics is None else metrics
    prev = {}
    if (out_dir / "tables.json").exists():
        prev = load_table_info(out_dir)
    quick = bool(prev.get("quick", False)) if quick is None else quick
    tuned = prev.get("tuned", {}) if tuned is None else tuned
    studies = [STUDIES[k] for k in keys]
    rows = build_tables(metrics, studies, {k: v.get("bundled", False) for k, v in tuned.items()})
    (out_dir / "tables.json").write_text(
        json.dumps({"studies": keys, "quick": quick, "tuned": tuned, "rows": [r.__dict__ for r in rows]}, indent=1,
                   default=_nan_safe)
    )
    rob = robustness_tables(out_dir, studies, metrics)
    (out_dir / "robustness.json").write_text(json.dumps(rob, indent=1, default=_nan_safe))
    figs = {}
    for st in studies:
        figs[st.key] = study_figures(st, out_dir)
    write_report(out_dir, studies, rows, figs, robustness=rob, quick=quick, tuned=tuned)
    return rows


def _nan_safe(x):
    if isinstance(x, float) and not math.isfinite(x):
        return str(x)
    return x
