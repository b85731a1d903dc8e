"""The `auvftc` command line.

Exit status: 0 success, 1 a run diverged, 2 bad input (malformed scenario, unknown
name, unreadable file). Bad input is reported as one line on stderr, never a traceback.
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path
from typing import Optional

import numpy as np
import typer
from rich.console import Console
from rich.table import Table

app = typer.Typer(add_completion=False, no_args_is_help=True, help="Fault-tolerant control of underwater vehicles.")
list_app = typer.Typer(no_args_is_help=True, help="List bundled scenarios, vehicles and components.")
app.add_typer(list_app, name="list")
console = Console()
err_console = Console(stderr=True)


def _fail(msg: str, code: int = 2):
    err_console.print(f"[red]error:[/red] {msg}", highlight=False, soft_wrap=True)
    raise typer.Exit(code)


def _fmt(x) -> str:
    x = float(x)
    if not np.isfinite(x):
        return str(x)
    if x == 0 or 1e-2 <= abs(x) < 1e5:
        return f"{x:.4g}"
    return f"{x:.2e}"


def metrics_table(title: str, metrics: dict, columns: list[str] | None = None) -> Table:
    """A rich table of scalar metrics: one row per metric family, one column per DOF."""
    table = Table(title=title, title_justify="left")
    per_dof: dict[str, dict[str, float]] = {}
    scalars: dict[str, float] = {}
    dof_names = ("x", "y", "z", "phi", "theta", "psi")
    for k, v in metrics.items():
        if k == "status":
            continue
        base, _, dof = k.rpartition("_")
        if base and dof in dof_names:
            per_dof.setdefault(base, {})[dof] = v
        else:
            scalars[k] = v
    dofs = [d for d in dof_names if any(d in row for row in per_dof.values())]
    table.add_column("metric")
    for d in dofs:
        table.add_column(d, justify="right")
    for base, row in per_dof.items():
        table.add_row(base, *[_fmt(row[d]) if d in row else "" for d in dofs])
    for k, v in scalars.items():
        table.add_row(k, _fmt(v), *[""] * (len(dofs) - 1))
    return table


def _without_faults(sc):
    """The same scenario with every thruster and sensor fault removed."""
    from dataclasses import replace

    model = sc.model.model_copy(deep=True)
    model.actuators.faults = []
    model.sensors.faults = []
    model.name = f"{model.name} (no faults)"
    return replace(sc, model=model)


def comparison_table(title: str, runs: list[tuple[str, dict]]) -> Table:
    """Metrics of several runs side by side (one column per run)."""
    table = Table(title=title, title_justify="left")
    table.add_column("metric")
    for label, _ in runs:
        table.add_column(label, justify="right")
    # the headline metrics; the integral ones (iae, ise, itae, itse) are in the saved JSON
    skip = ("iae_", "ise_", "itae_", "itse_", "settling_", "first_entry_")
    keep = ("settling_all", "settling_all_movavg", "first_entry_all", "first_entry_all_movavg")
    keys = [k for k in runs[0][1] if k != "status" and (k in keep or not k.startswith(skip))]
    for k in keys:
        table.add_row(k, *[_fmt(m[k]) if k in m else "" for _, m in runs])
    table.add_row("status", *[str(m.get("status", "")) for _, m in runs])
    return table


@app.command()
def run(
    scenarios: list[str] = typer.Argument(..., help="bundled scenario names or paths to scenario YAML files"),
    out: Optional[Path] = typer.Option(None, "--out", "-o", help="write each run's time series (netCDF) and metrics (JSON) here"),
    fault_effect: bool = typer.Option(False, "--fault-effect", help="also run each scenario without its faults and compare"),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="no progress bar"),
):
    """Simulate scenarios and print their metrics (side by side when there are several)."""
    from rich.progress import Progress

    from .scenario import ScenarioError, load_scenario
    from .scenario.build import build

    jobs = []
    try:
        for name in scenarios:
            sc = load_scenario(name)
            jobs.append((sc, build(sc)))
            if fault_effect:
                nf = _without_faults(sc)
                jobs.append((nf, build(nf)))
    except (ScenarioError, ValueError, OSError) as exc:
        _fail(str(exc))
    results = []
    for sc, built in jobs:
        if quiet:
            res = built.run()
        else:
            with Progress(console=err_console, transient=True) as prog:
                task = prog.add_task(f"simulating {sc.name}", total=1.0)
                res = built.run(progress=lambda f: prog.update(task, completed=f))
        steps = res.t.size - 1
        console.print(
            f"[bold]{sc.name}[/bold]: status {res.status}, {res.t[-1]:g} s simulated in {res.wall_time:.2f} s "
            f"({1e6 * res.wall_time / max(steps, 1):.1f} µs per control step)",
            highlight=False,
        )
        if str(res.status) != "ok":
            console.print(f"[yellow]{res.reason}[/yellow]; metrics cover the valid span only", highlight=False)
        if out is not None:
            path = res.save(Path(out) / f"{sc.name.replace(' ', '_').replace('(', '').replace(')', '')}.nc")
            console.print(f"saved {path}")
        results.append((sc, res))
    if len(results) == 1:
        sc, res = results[0]
        console.print(metrics_table(f"metrics (t ≥ {sc.model.metrics.t_start:g} s)", res.metrics))
    else:
        console.print(comparison_table("metrics", [(sc.name, res.metrics) for sc, res in results]))
    if any(str(res.status) != "ok" for _, res in results):
        raise typer.Exit(1)


@app.command()
def validate(scenarios: list[str] = typer.Argument(..., help="scenario files or bundled names")):
    """Check scenario files without running them."""
    from .scenario import ScenarioError, load_scenario

    bad = 0
    for s in scenarios:
        try:
            load_scenario(s)
            console.print(f"{s}: ok")
        except (ScenarioError, ValueError, OSError) as exc:
            err_console.print(f"[red]error:[/red] {exc}", highlight=False, soft_wrap=True)
            bad += 1
    if bad:
        raise typer.Exit(2)


def _study_keys(paper: str) -> list[str]:
    from .report.studies import STUDIES

    if paper == "all":
        return list(STUDIES)
    keys = [k.strip() for k in paper.split(",")]
    bad = [k for k in keys if k not in STUDIES]
    if bad:
        _fail(f"unknown study {bad[0]!r}; choose from: all, {', '.join(STUDIES)}")
    return keys


def print_study_tables(rows, keys) -> None:
    from .report.studies import STUDIES

    for key in keys:
        st = STUDIES[key]
        for case in st.cases:
            crow = [r for r in rows if r.study == key and r.case == case.label]
            table = Table(title=f"study {key} — {case.label}", title_justify="left")
            table.add_column("metric")
            for m in case.methods:
                table.add_column(f"{m}\nours", justify="right")
                table.add_column("paper", justify="right")
            table.add_column("order ok?", justify="center")
            for r in crow:
                cells = []
                for m in case.methods:
                    cells += [_fmt(r.ours[m]) if r.ours.get(m) is not None else "—", _fmt(r.paper[m]) if m in r.paper else ""]
                table.add_row(r.label, *cells, r.verdict)
            console.print(table)
        console.print("[dim]reconstructed: " + "; ".join(st.reconstructions) + "[/dim]", highlight=False)


@app.command()
def reproduce(
    paper: str = typer.Argument("all", help="study key (000, 001, 002, 003, 004), a comma list, or 'all'"),
    out: Path = typer.Option(Path("results/reproduce"), "--out", "-o", help="output folder"),
    jobs: int = typer.Option(0, "--jobs", "-j", help="parallel processes for the runs (0: one per core; 1: sequential)"),
):
    """Run the bundled studies, print tables beside the papers' numbers, write figures and the HTML report."""
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    from .report.reproduce import load_tables, run_studies
    from .report.studies import STUDIES
    from .scenario import ScenarioError

    keys = _study_keys(paper)
    n_runs = sum(len(STUDIES[k].scenarios) for k in keys)
    t0 = time.perf_counter()
    with Progress(TextColumn("{task.description}"), BarColumn(), TextColumn("{task.completed:.1f}/{task.total} runs"),
                  TimeElapsedColumn(), console=err_console, transient=True) as prog:
        task = prog.add_task("reproducing", total=n_runs)
        state = {"i": 0}

        n_jobs = jobs if jobs > 0 else (os.cpu_count() or 1)
        state["done"] = 0

        def on_start(sk, name, i):
            state["i"] = i
            prog.update(task, description=f"study {sk}: {name}", completed=i)

        def on_progress(f):
            if n_jobs == 1:
                prog.update(task, completed=state["i"] + f)

        def on_done(sk, name, res):
            state["done"] += 1
            if n_jobs > 1:
                prog.update(task, description=f"{n_jobs} processes", completed=state["done"])
            line = f"study {sk}: {name}: {res.status} ({res.wall_time:.1f} s)"
            if str(res.status) != "ok":
                line += f" — {res.reason}"
            prog.console.print(line, highlight=False)

        try:
            prov = run_studies(keys, out, jobs=n_jobs, on_start=on_start, on_progress=on_progress, on_done=on_done)
        except (ScenarioError, ValueError, OSError) as exc:
            _fail(str(exc))
    print_study_tables(load_tables(out), keys)
    console.print(
        f"total wall time {time.perf_counter() - t0:.1f} s (simulation {prov['wall_time_s']:.1f} s); "
        f"report: {out / 'report.html'}",
        highlight=False,
    )


@app.command()
def report(result_dir: Path = typer.Argument(..., help="a folder written by `auvftc reproduce`")):
    """Rebuild tables, figures and the HTML report from saved results, without simulating."""
    import json

    from .report.reproduce import load_tables, write_outputs

    tables = result_dir / "tables.json"
    if not tables.exists():
        _fail(f"{result_dir}: no tables.json here; run `auvftc reproduce --out {result_dir}` first")
    keys = json.loads(tables.read_text())["studies"]
    write_outputs(result_dir, keys)
    print_study_tables(load_tables(result_dir), keys)
    console.print(f"report: {result_dir / 'report.html'}")


campaign_app = typer.Typer(no_args_is_help=True, help="Monte Carlo campaigns: run (local or Dask), resume, summarize.")
app.add_typer(campaign_app, name="campaign")


@campaign_app.command("run")
def campaign_run(
    spec: str = typer.Argument(..., help="campaign YAML file or bundled campaign name"),
    out: Optional[Path] = typer.Option(None, "--out", "-o", help="output folder (default results/<campaign name>)"),
    resume: bool = typer.Option(False, "--resume", help="skip batches already on disk"),
    scheduler: Optional[str] = typer.Option(None, "--scheduler", help="Dask scheduler address, e.g. tcp://127.0.0.1:8786"),
    workers: Optional[int] = typer.Option(None, "--workers", help="local worker processes (default: all cores)"),
    batch_size: Optional[int] = typer.Option(None, "--batch-size", help="override the spec's batch size"),
):
    """Run a campaign; every finished batch is stored at once, so Ctrl-C loses at most the running batches."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

    from .campaign.runner import run_campaign
    from .campaign.spec import load_campaign
    from .scenario import ScenarioError

    try:
        camp = load_campaign(spec)
    except (ScenarioError, ValueError, OSError) as exc:
        _fail(str(exc))
    out = out or Path("results") / camp.spec.name
    total = camp.n_runs * len(camp.spec.methods)
    with Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TextColumn("{task.fields[rate]}"),
                  TimeElapsedColumn(), TimeRemainingColumn(), console=err_console) as prog:
        task = prog.add_task(camp.spec.name, total=total, rate="")
        start = {"done": 0}

        def on_batch(b, done, elapsed):
            if b < 0:
                start["done"] = done
            rate = (done - start["done"]) / elapsed if elapsed > 0 else 0.0
            prog.update(task, completed=done, rate=f"{rate:.2f} runs/s")

        try:
            info = run_campaign(camp.file, out, resume=resume, scheduler=scheduler, workers=workers,
                                batch_size=batch_size, on_batch=on_batch)
        except KeyboardInterrupt:
            prog.stop()
            err_console.print(f"interrupted: finished batches are in {out}; continue with --resume")
            raise typer.Exit(130)
        except (ScenarioError, ValueError, OSError) as exc:
            prog.stop()
            _fail(str(exc))
    console.print(
        f"{camp.spec.name}: {info['run_now']} runs in {info['wall_time_s']:.1f} s "
        f"({info['run_now'] / max(info['wall_time_s'], 1e-9):.2f} runs/s); {info['skipped']} of {info['batches']} batches were already done; "
        f"results in {out}",
        highlight=False,
    )


@campaign_app.command("summarize")
def campaign_summarize(result_dir: Path = typer.Argument(..., help="a campaign output folder")):
    """Per-method metric distributions, divergence rates, paired comparisons (bootstrap CI, Wilcoxon)."""
    from .campaign.summary import summarize

    try:
        dist, pairs, figs = summarize(result_dir)
    except ValueError as exc:
        _fail(str(exc))
    table = Table("method", "metric", "n", "mean", "median", "p5", "p95", "diverged", title="distributions (runs that did not diverge)", title_justify="left")
    for r in dist.itertuples():
        table.add_row(r.method, r.metric, str(r.n), _fmt(r.mean), _fmt(r.median), _fmt(r.p5), _fmt(r.p95), f"{100 * r.diverged:.1f} %")
    console.print(table)
    table = Table("A − B", "metric", "n", "median diff", "95 % CI", "Wilcoxon p", title="paired comparisons (same random draws)", title_justify="left")
    for r in pairs.itertuples():
        table.add_row(f"{r.a} − {r.b}", r.metric, str(r.n), _fmt(r.median_diff), f"[{_fmt(r.ci_low)}, {_fmt(r.ci_high)}]", _fmt(r.wilcoxon_p))
    console.print(table)
    dist.to_csv(result_dir / "summary_distributions.csv", index=False)
    pairs.to_csv(result_dir / "summary_paired.csv", index=False)
    console.print(f"figures: {', '.join(figs)}; tables: summary_distributions.csv, summary_paired.csv")


@list_app.command("scenarios")
def list_scenarios_cmd():
    """Bundled scenarios."""
    from .scenario import list_scenarios

    table = Table("scenario", "description")
    for name, desc in list_scenarios().items():
        table.add_row(name, desc)
    console.print(table)


@list_app.command("vehicles")
def list_vehicles_cmd():
    """Bundled vehicles, with how many of their numbers are published."""
    from collections import Counter

    from .vehicle import list_vehicles, load_vehicle

    table = Table("vehicle", "name", "DOFs", "thrusters", "published / derived / reconstructed / placeholder")
    for key in list_vehicles():
        v = load_vehicle(key)
        c = Counter(item["tag"] for item in v.provenance["items"].values())
        table.add_row(
            key,
            v.name,
            ",".join(("x", "y", "z", "phi", "theta", "psi")[i] for i in v.dofs),
            str(v.m),
            f"{c['published']} / {c['derived']} / {c['reconstructed']} / {c['placeholder']}",
        )
    console.print(table)


@list_app.command("components")
def list_components_cmd():
    """Component types a scenario may name, by kind."""
    from .scenario.registry import REGISTRIES

    table = Table("kind", "type", "summary")
    for kind, reg in sorted(REGISTRIES.items()):
        for name in reg.names():
            table.add_row(kind, name, reg.entry(name).summary)
    console.print(table)


def main(argv: list[str] | None = None) -> int:
    try:
        app(args=argv, standalone_mode=True)
    except SystemExit as exc:
        return int(exc.code or 0)
    except KeyboardInterrupt:
        err_console.print("interrupted")
        return 130
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
