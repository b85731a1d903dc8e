"""The `auvftc` command line.

Exit status: 0 success, 1 a run diverged, 2 bad input (malformed scenario, unknown
name, unreadable file, unusable output folder), 3 the Dask cluster was lost (or had
no workers for too long), 130 interrupted by SIGINT (Ctrl-C), 143 by SIGTERM. Bad input
is reported as one line on stderr, never a traceback, before anything is simulated or
written.

Tables go to stdout. ``--format`` chooses how: ``auto`` (the default) draws boxed tables
on a terminal and plain fixed-width columns otherwise (redirected or piped output);
``table``, ``plain``, ``csv``, ``json`` and ``markdown`` force one. Every format except the
boxed table prints numbers in full (shortest round-trip form, e.g. ``0.0030812449104177``);
with ``csv`` and ``json`` the progress and status lines go to stderr so stdout parses.
Tables carry units; angles are in rad, or in deg with ``--degrees``.

Heavy modules (numpy, the simulation) are imported inside the commands, so ``--help``
starts quickly.
"""

from __future__ import annotations

import contextlib
import math
import os
import signal
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Optional

import typer
from rich.console import Console
from rich.table import Table

app = typer.Typer(add_completion=False, no_args_is_help=True, help="Fault-tolerant control of underwater vehicles.")
list_app = typer.Typer(no_args_is_help=True, help="List bundled scenarios, vehicles, campaigns and components.")
app.add_typer(list_app, name="list")
console = Console()
err_console = Console(stderr=True)

FORMATS = ("auto", "table", "plain", "csv", "json", "markdown")
FORMAT_HELP = "output: auto (boxed on a terminal, plain otherwise), table, plain, csv, json, markdown"
DEGREES_HELP = "angles (and angle metrics) in degrees instead of radians"


def _fail(msg: str, code: int = 2):
    from rich.markup import escape

    err_console.print(f"[red]error:[/red] {escape(str(msg))}", highlight=False, soft_wrap=True)
    raise typer.Exit(code)


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised in the main thread like Ctrl-C's KeyboardInterrupt."""


# set by SIGINT / SIGTERM while a command runs: long loops poll it, in case the exception raised by the
# handler is swallowed (Python drops exceptions raised while a finaliser or callback is running)
STOP = threading.Event()


@contextlib.contextmanager
def _stop_on_signals(message: str):
    """SIGINT and SIGTERM stop the command with `message` on stderr and exit status 130 / 143."""
    received: list[int] = []
    previous = {}
    if threading.current_thread() is threading.main_thread():
        def on_signal(signum, frame):
            received.append(signum)
            STOP.set()
            raise Terminated() if signum == signal.SIGTERM else KeyboardInterrupt()

        for sig in (signal.SIGINT, signal.SIGTERM):
            previous[sig] = signal.signal(sig, on_signal)
    STOP.clear()
    try:
        yield
    except KeyboardInterrupt as exc:
        from rich.markup import escape

        err_console.print(f"interrupted: {escape(message)}", highlight=False, soft_wrap=True)
        term = isinstance(exc, Terminated) or (received and received[0] == signal.SIGTERM)
        raise typer.Exit(143 if term else 130) from None
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


def _set_memory_limit(gb: Optional[float]) -> None:
    """--max-memory: the limit for this command (and its local campaign workers), restored after it."""
    if gb is None:
        return
    if not (math.isfinite(gb) and gb > 0):
        _fail(f"--max-memory: must be a positive number of GB, got {gb}")
    from .scenario.build import MEMORY_ENV

    previous = os.environ.get(MEMORY_ENV)
    os.environ[MEMORY_ENV] = repr(float(gb))  # also read by local campaign workers

    def restore():
        if previous is None:
            os.environ.pop(MEMORY_ENV, None)
        else:
            os.environ[MEMORY_ENV] = previous

    _ON_EXIT.append(restore)


_ON_EXIT: list = []  # what a command changed in the process (e.g. the memory limit), undone when it ends


def _restoring(command):
    """Decorator: undo the command's process-wide changes (`_ON_EXIT`) however it ends."""
    import functools

    @functools.wraps(command)
    def wrapper(*args, **kwargs):
        try:
            return command(*args, **kwargs)
        finally:
            while _ON_EXIT:
                _ON_EXIT.pop()()

    return wrapper


def _fmt(x) -> str:
    x = float(x)
    if not math.isfinite(x):
        return str(x)
    if x == 0 or 1e-2 <= abs(x) < 1e5:
        return f"{x:.4g}"
    return f"{x:.2e}"


def _full(x) -> str:
    """A cell in full: floats in their shortest round-trip form (never rounded or cut)."""
    if x is None:
        return ""
    if isinstance(x, bool):
        return str(x)
    if isinstance(x, int):
        return str(x)
    if isinstance(x, float) or hasattr(x, "dtype"):
        try:
            return repr(float(x))
        except (TypeError, ValueError):
            return str(x)
    return str(x)


@dataclass
class TableData:
    """A table to print: title, column names, rows of cells (numbers or text), an optional note."""

    title: str
    columns: list[str]
    rows: list[list] = field(default_factory=list)
    note: str = ""

    def numeric(self, j: int) -> bool:
        return any(isinstance(r[j], (int, float)) and not isinstance(r[j], bool) or hasattr(r[j], "dtype") for r in self.rows)


def _check_format(fmt: str) -> str:
    if fmt not in FORMATS:
        _fail(f"--format: unknown format {fmt!r}; choose from: {', '.join(FORMATS)}")
    if fmt == "auto":
        return "table" if console.is_terminal else "plain"
    return fmt


def _info(msg: str, fmt: str) -> None:
    """A status line: stdout for the human formats, stderr with csv/json (stdout stays parseable)."""
    print(msg, file=sys.stderr if fmt in ("csv", "json") else sys.stdout, flush=True)


def emit(tables: list[TableData], fmt: str) -> None:
    """Print tables in `fmt` (already resolved by `_check_format`)."""
    import csv
    import io
    import json

    if fmt == "json":
        def cell(v):
            if isinstance(v, (int, float)) and not isinstance(v, bool) or hasattr(v, "dtype"):
                try:
                    f = float(v)
                except (TypeError, ValueError):
                    return str(v)
                return f if math.isfinite(f) else str(f)
            return v
        doc = {t.title: [dict(zip(t.columns, map(cell, r))) for r in t.rows] for t in tables}
        sys.stdout.write(json.dumps(doc, indent=2, ensure_ascii=False) + "\n")
        return
    for k, t in enumerate(tables):
        if fmt == "table":
            table = Table(title=t.title, title_justify="left")
            for j, c in enumerate(t.columns):
                table.add_column(c, justify="right" if t.numeric(j) else "left", overflow="fold")
            for r in t.rows:
                table.add_row(*[_fmt(v) if (isinstance(v, float) or hasattr(v, "dtype")) else ("" if v is None else str(v)) for v in r])
            console.print(table)
            if t.note:
                console.print(f"[dim]{t.note}[/dim]", highlight=False, soft_wrap=True)
            continue
        cells = [[_full(v) for v in r] for r in t.rows]
        out = sys.stdout
        if fmt == "csv":
            if len(tables) > 1:
                out.write(("\n" if k else "") + f"# {t.title}\n")
            buf = io.StringIO()
            w = csv.writer(buf, lineterminator="\n")
            w.writerow(t.columns)
            w.writerows(cells)
            out.write(buf.getvalue())
        elif fmt == "markdown":
            esc = lambda x: x.replace("|", "\\|")  # noqa: E731
            out.write(("\n" if k else "") + f"### {t.title}\n\n")
            out.write("| " + " | ".join(map(esc, t.columns)) + " |\n")
            out.write("|" + "|".join("---:" if t.numeric(j) else "---" for j in range(len(t.columns))) + "|\n")
            for r in cells:
                out.write("| " + " | ".join(map(esc, r)) + " |\n")
            if t.note:
                out.write(f"\n{t.note}\n")
        else:  # plain: fixed-width columns, every cell in full
            widths = [max([len(c)] + [len(r[j]) for r in cells]) for j, c in enumerate(t.columns)]
            num = [t.numeric(j) for j in range(len(t.columns))]

            def line(vals):
                return "  ".join(v.rjust(w) if n else v.ljust(w) for v, w, n in zip(vals, widths, num)).rstrip()

            out.write(("\n" if k else "") + t.title + "\n")
            out.write(line(t.columns) + "\n")
            out.write("  ".join("-" * w for w in widths) + "\n")
            for r in cells:
                out.write(line(r) + "\n")
            if t.note:
                out.write(t.note + "\n")
    sys.stdout.flush()


_DOFS = ("x", "y", "z", "phi", "theta", "psi")


def metrics_table(title: str, metrics: dict, degrees: bool = False) -> TableData:
    """Scalar metrics: one row per metric family, one column per DOF, the unit of each row.

    A row mixing linear and angular DOFs gives both units, ``linear | angular``.
    """
    from .units import metric_unit

    per_dof: dict[str, dict[str, float]] = {}
    scalars: dict[str, float] = {}
    for k, v in metrics.items():
        if k == "status":
            continue
        base, _, dof = k.rpartition("_")
        if base and dof in _DOFS:
            per_dof.setdefault(base, {})[dof] = v
        else:
            scalars[k] = v
    dofs = [d for d in _DOFS if any(d in row for row in per_dof.values())]
    rows = []
    for base, row in per_dof.items():
        units = list(dict.fromkeys(metric_unit(f"{base}_{d}", degrees)[0] for d in dofs if d in row))
        cells = [float(row[d]) * metric_unit(f"{base}_{d}", degrees)[1] if d in row else None for d in dofs]
        rows.append([base, " | ".join(units), *cells])
    for k, v in scalars.items():
        unit, factor = metric_unit(k, degrees)
        rows.append([k, unit, float(v) * factor, *[None] * (len(dofs) - 1)])
    return TableData(title, ["metric", "unit", *dofs], rows,
                     note="unit: linear DOFs | angular DOFs" if any(d in dofs for d in _DOFS[3:]) and any(d in dofs for d in _DOFS[:3]) else "")


def _without_faults(sc):
    """The same scenario with every thruster and sensor fault removed."""
    from dataclasses import replace

    model = sc.model.model_copy(deep=True)
    model.actuators.faults = []
    model.sensors.faults = []
    model.name = f"{model.name} (no faults)"
    return replace(sc, model=model)


def comparison_table(title: str, runs: list[tuple[str, dict]], degrees: bool = False) -> TableData:
    """Metrics of several runs side by side (one column per run), with the unit of each row."""
    from .units import metric_unit

    # the headline metrics; the integral ones (iae, ise, itae, itse) are in the saved JSON
    skip = ("iae_", "ise_", "itae_", "itse_", "settling_", "first_entry_")
    keep = ("settling_all", "settling_all_movavg", "first_entry_all", "first_entry_all_movavg")
    keys = [k for k in runs[0][1] if k != "status" and (k in keep or not k.startswith(skip))]
    rows = []
    for k in keys:
        unit, factor = metric_unit(k, degrees)
        rows.append([k, unit, *[float(m[k]) * factor if k in m else None for _, m in runs]])
    rows.append(["status", "", *[str(m.get("status", "")) for _, m in runs]])
    return TableData(title, ["metric", "unit", *[label for label, _ in runs]], rows)


@app.command()
@_restoring
def run(
    scenarios: list[str] = typer.Argument(..., help="bundled scenario names or paths to scenario YAML files"),
    out: Optional[Path] = typer.Option(None, "--out", "-o", help="write each run's time series (netCDF) and metrics (JSON) here"),
    fault_effect: bool = typer.Option(False, "--fault-effect", help="also run each scenario without its faults and compare"),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="no progress bar"),
    fmt: str = typer.Option("auto", "--format", "-f", help=FORMAT_HELP),
    degrees: bool = typer.Option(False, "--degrees", help=DEGREES_HELP),
    max_memory: Optional[float] = typer.Option(None, "--max-memory", help="largest log allocation allowed, GB (default 8)"),
):
    """Simulate scenarios and print their metrics (side by side when there are several)."""
    with _stop_on_signals("nothing more was simulated or saved"):
        _run(scenarios, out, fault_effect, quiet, max_memory, fmt, degrees)


def _run(scenarios, out, fault_effect, quiet, max_memory, fmt, degrees):
    from rich.progress import Progress

    from .scenario import ScenarioError, load_scenario
    from .scenario.build import build
    from .storage import OutputError, check_out_folder, inside, safe_name

    fmt = _check_format(fmt)
    _set_memory_limit(max_memory)
    jobs = []
    try:
        if out is not None:
            check_out_folder(out)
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
        if quiet or not err_console.is_terminal:
            res = built.run()
        else:
            with Progress(console=err_console, transient=True) as prog:
                task = prog.add_task(f"simulating {sc.name}", total=1.0)
                res = built.run(progress=lambda f: prog.update(task, completed=f))
        steps = res.t.size - 1
        _info(
            f"{sc.name}: status {res.status}, {res.t[-1]:g} s simulated in {res.wall_time:.2f} s "
            f"({1e6 * res.wall_time / max(steps, 1):.1f} µs per control step)", fmt,
        )
        if str(res.status) != "ok":
            _info(f"{res.reason}; metrics cover the valid span only", fmt)
        if out is not None:
            try:
                path = res.save(inside(Path(out), safe_name(sc.name) + ".nc"))
            except (OutputError, OSError) as exc:
                _fail(f"--out {out}: {exc}")
            _info(f"saved {path}", fmt)
        results.append((sc, res))
    if len(results) == 1:
        sc, res = results[0]
        emit([metrics_table(f"metrics (t ≥ {sc.model.metrics.t_start:g} s)", res.metrics, degrees)], fmt)
    else:
        emit([comparison_table("metrics", [(sc.name, res.metrics) for sc, res in results], degrees)], fmt)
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
            from rich.markup import escape

            err_console.print(f"[red]error:[/red] {escape(str(exc))}", highlight=False, soft_wrap=True)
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


def print_study_tables(rows, keys, info: dict | None = None, robustness: dict | None = None) -> None:
    """The study tables (ours beside the paper, tuned column when bundled), then each study's robustness."""
    from rich.markup import escape as esc

    from .report.studies import STUDIES

    info = info or {}
    quick = " [quick: shortened runs, not the papers' settings]" if info.get("quick") else ""
    tuned = info.get("tuned", {})
    for key in keys:
        st = STUDIES[key]
        with_tuned = bool(tuned.get(key, {}).get("bundled"))
        for case in st.cases:
            crow = [r for r in rows if r.study == key and r.case == case.label]
            table = Table(title=esc(f"study {key} — {case.label}{quick}"), title_justify="left")
            table.add_column("metric")
            for m in case.methods:
                table.add_column(esc(f"{m}\nours"), justify="right")
                table.add_column("paper", justify="right")
                if with_tuned:
                    table.add_column("tuned", justify="right")
            table.add_column("order ok?", justify="center")
            if with_tuned:
                table.add_column("tuned\norder ok?", justify="center")
            for r in crow:
                cells = []
                for m in case.methods:
                    cells += [_fmt(r.ours[m]) if r.ours.get(m) is not None else "—", _fmt(r.paper[m]) if m in r.paper else ""]
                    if with_tuned:
                        v = (r.tuned or {}).get(m)
                        cells.append(_fmt(v) if v is not None else "—")
                table.add_row(esc(r.label), *cells, r.verdict, *([r.tuned_verdict] if with_tuned else []))
            console.print(table)
        if tuned and not with_tuned:
            console.print(f"[dim]study {key}: no tuned gains are bundled[/dim]", highlight=False)
        console.print("[dim]reconstructed: " + "; ".join(st.reconstructions) + "[/dim]", highlight=False)
        rob = (robustness or {}).get(key)
        if rob and rob.get("ran"):
            labels = [c["label"] for c in rob["choices"]]
            table = Table(title=esc(f"study {key} — robustness: runs in which the paper's ordering holds, k/n [95 % Wilson]{quick}"),
                          title_justify="left")
            table.add_column("metric")
            for i, lab in enumerate(labels):
                table.add_column(esc(f"{lab}\n({rob['runs'].get(lab, 0)} runs{', seeds only' if i == 0 else ''})"), justify="right")
            table.add_column("seeds × choices", justify="right")
            table.add_column("verdict")
            for c in rob["cells"]:
                table.add_row(esc(f"{c['case']}: {c['label']}" if len(st.cases) > 1 else c["label"]),
                              *[esc(_frac_text(c["choices"].get(lab))) for lab in labels],
                              esc(_frac_text(c["pooled"])), esc(c["verdict"]))
            console.print(table)


def _frac_text(f: dict | None) -> str:
    if not f or not f.get("n"):
        return "—"
    ci = f.get("ci")
    return f"{f['k']}/{f['n']}" + (f" [{ci[0]:.2f}, {ci[1]:.2f}]" if ci else "")


@app.command()
def reproduce(
    paper: str = typer.Argument("all", help="study key (000, 001, 002, 003, 004), a comma list, or 'all'"),
    out: Path = typer.Option(Path("results/reproduce"), "--out", "-o", help="output folder"),
    jobs: int = typer.Option(0, "--jobs", "-j", help="parallel processes for the runs (0: one per core; 1: sequential)"),
    quick: bool = typer.Option(False, "--quick", help="shortened runs and fewer seeds (not the papers' settings; a first look)"),
    runs: Optional[int] = typer.Option(None, "--runs", help="seeds per robustness campaign (default: each study's own)"),
    robustness: bool = typer.Option(True, "--robustness/--no-robustness", help="run the robustness campaigns"),
    log: Optional[Path] = typer.Option(None, "--log", help="also append a line per finished simulation to this file"),
):
    """Run the bundled studies, print tables beside the papers' numbers, write figures and the HTML report.

    Besides each method's run, every study's comparison is repeated as paired campaigns over
    seeds and the reconstruction choices its documentation flags as uncertain; the report
    gives, per table cell, the fraction of runs in which the paper's ordering holds.
    """
    import json
    import shlex

    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    from .report.reproduce import load_table_info, load_tables, run_studies
    from .scenario import ScenarioError

    keys = _study_keys(paper)
    if runs is not None and runs < 1:
        _fail(f"--runs: must be at least 1, got {runs}")
    log_file = None
    if log is not None:
        try:
            log_file = open(log, "a", buffering=1)
        except OSError as exc:
            _fail(f"--log {log}: {exc.strerror}")
    command = " ".join(shlex.quote(a) for a in ["auvftc"] + sys.argv[1:])
    t0 = time.perf_counter()

    def emit(line: str) -> None:
        if log_file is not None:
            log_file.write(f"{time.strftime('%H:%M:%S')} {line}\n")

    emit(f"start: {command}")
    with Progress(TextColumn("{task.description}"), BarColumn(), TextColumn("{task.completed:.0f} simulations done"),
                  TimeElapsedColumn(), console=err_console, transient=True) as prog:
        task = prog.add_task("reproducing", total=None)
        n_jobs = jobs if jobs > 0 else (os.cpu_count() or 1)
        state = {"i": 0, "done": 0}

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
            line = f"[{time.perf_counter() - t0:6.1f} s] study {sk}: {name}: {res.status} ({res.wall_time:.1f} s)"
            if str(res.status) != "ok" and res.reason:
                line += f" — {res.reason}"
            prog.console.print(line, highlight=False, soft_wrap=True, markup=False)
            emit(line)

        try:
            prov = run_studies(keys, out, jobs=n_jobs, quick=quick, runs=runs, robustness=robustness, command=command,
                               on_start=on_start, on_progress=on_progress, on_done=on_done)
        except (ScenarioError, ValueError, OSError) as exc:
            emit(f"error: {exc}")
            _fail(str(exc))
    rob_path = out / "robustness.json"
    rob = json.loads(rob_path.read_text()) if rob_path.exists() else {}
    print_study_tables(load_tables(out), keys, load_table_info(out), rob)
    total = time.perf_counter() - t0
    line = f"total wall time {total:.1f} s (simulation {prov['wall_time_s']:.1f} s); report: {out / 'report.html'}"
    if quick:
        line += " [quick: shortened runs, not the papers' settings]"
    console.print(line, highlight=False, soft_wrap=True, markup=False)
    emit(line)
    if log_file is not None:
        log_file.close()


@app.command()
def report(
    result_dir: Path = typer.Argument(..., help="a folder written by `auvftc reproduce`"),
    compare: Optional[Path] = typer.Option(None, "--compare", help="an older reproduce folder: list the cells whose verdict changed"),
    markdown: Optional[Path] = typer.Option(None, "--markdown", help="also write the tables as Markdown to this file"),
):
    """Rebuild tables, robustness fractions, figures and the HTML report from saved results, without simulating."""
    import json

    from rich.markup import escape as esc

    from .report.reproduce import load_table_info, load_tables, markdown_tables, verdict_changes, write_outputs

    tables = result_dir / "tables.json"
    if not tables.exists():
        _fail(f"{result_dir}: no tables.json here; run `auvftc reproduce --out {result_dir}` first")
    if compare is not None and not (compare / "tables.json").exists():
        _fail(f"--compare {compare}: no tables.json here (not a folder written by `auvftc reproduce`)")
    keys = json.loads(tables.read_text())["studies"]
    write_outputs(result_dir, keys)
    rob_path = result_dir / "robustness.json"
    rob = json.loads(rob_path.read_text()) if rob_path.exists() else {}
    rows, info = load_tables(result_dir), load_table_info(result_dir)
    print_study_tables(rows, keys, info, rob)
    if markdown is not None:
        markdown.write_text(markdown_tables(rows, keys, bool(info.get("quick"))))
        console.print(f"markdown tables: {markdown}", highlight=False, markup=False)
    if compare is not None:
        changes = verdict_changes(load_tables(compare), rows)
        (result_dir / "verdict_changes.json").write_text(json.dumps({"against": str(compare), "changes": changes}, indent=1))
        table = Table(title=esc(f"cells whose verdict changed against {compare} ({len(changes)})"), title_justify="left")
        for col in ("study", "case", "metric", "old", "new", "old values", "new values"):
            table.add_column(col)

        def vals(v):
            return "—" if v is None else ", ".join(f"{m} {_fmt(x) if x is not None else '—'}" for m, x in v.items())

        for c in changes:
            table.add_row(*(esc(str(x)) for x in (c["study"], c["case"], c["label"], c["old"], c["new"],
                                                   vals(c["old_values"]), vals(c["new_values"]))))
        console.print(table)
    console.print(f"report: {result_dir / 'report.html'}", highlight=False, markup=False)


campaign_app = typer.Typer(no_args_is_help=True, help="Monte Carlo campaigns: run (local or Dask), resume, summarize.")
app.add_typer(campaign_app, name="campaign")


def _check_campaign_name(spec: str) -> None:
    """An argument that is neither a file nor a bundled campaign: fail, listing the bundled ones."""
    from .catalog import list_campaigns

    p = Path(spec)
    if p.is_file() or spec in list_campaigns():
        return
    if p.suffix in (".yaml", ".yml") or os.sep in spec:
        _fail(f"{spec}: no such campaign file")
    _fail(f"unknown campaign {spec!r}; bundled campaigns: {', '.join(list_campaigns())} (or give a campaign YAML file)")


@campaign_app.command("run")
@_restoring
def campaign_run(
    spec: str = typer.Argument(..., help="campaign YAML file or bundled campaign name"),
    out: Optional[Path] = typer.Option(None, "--out", "-o", help="output folder (default results/<campaign name>)"),
    resume: bool = typer.Option(False, "--resume", help="continue the campaign in --out: skip intact batches, recompute damaged ones"),
    force_new: bool = typer.Option(False, "--force-new", help="delete the batches already in --out and start over"),
    scheduler: Optional[str] = typer.Option(None, "--scheduler", help="Dask scheduler address, e.g. tcp://127.0.0.1:8786"),
    workers: Optional[int] = typer.Option(None, "--workers", min=1, help="local worker processes (default: all cores)"),
    batch_size: Optional[int] = typer.Option(None, "--batch-size", min=1, help="override the spec's batch size"),
    runs: Optional[int] = typer.Option(None, "--runs", "-n", help="override the spec's number of runs N (randomised campaigns)"),
    seed: Optional[int] = typer.Option(None, "--seed", help="override the spec's campaign seed"),
    wait_workers: float = typer.Option(60.0, "--wait-workers", min=0.0, help="with --scheduler: seconds to wait for the scheduler and for a worker before giving up (exit 3)"),
    max_memory: Optional[float] = typer.Option(None, "--max-memory", help="largest log allocation allowed per batch, GB (default 8)"),
):
    """Run a campaign; every finished batch is stored at once, so Ctrl-C loses at most the running batches."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

    from .campaign.runner import ClusterLost, check_folder, run_campaign
    from .campaign.spec import load_campaign
    from .scenario import ScenarioError
    from .storage import safe_name

    if resume and force_new:
        _fail("--resume and --force-new: choose one")
    _check_campaign_name(spec)
    _set_memory_limit(max_memory)
    try:
        camp = load_campaign(spec, batch_size=batch_size, runs=runs, seed=seed)
        out = out or Path("results") / safe_name(camp.spec.name)
        check_folder(camp, out, resume=resume, force_new=force_new, batch_size=batch_size)
    except (ScenarioError, ValueError, OSError) as exc:
        _fail(str(exc))
    if scheduler:  # a lost scheduler is one line (exit 3), not pages of logged tracebacks
        import logging

        import distributed  # noqa: F401 - configures its loggers, which are then silenced

        for name in [n for n in logging.root.manager.loggerDict if n == "distributed" or n.startswith("distributed.")]:
            logging.getLogger(name).setLevel(logging.CRITICAL)
    total = camp.n_runs * len(camp.spec.methods)
    fixed = camp.fixed_keys
    if fixed:
        from rich.markup import escape

        err_console.print(f"note: {escape(', '.join(fixed))} cannot differ within a batch (not declared per run by the component; "
                          "auvftc list components --params): each run is simulated alone", highlight=False, soft_wrap=True)
    with _stop_on_signals(f"finished batches are in {out}; continue with --resume"):
        with Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TextColumn("{task.fields[rate]}"),
                      TimeElapsedColumn(), TimeRemainingColumn(), console=err_console) as prog:
            task = prog.add_task(camp.spec.name, total=total, rate="")
            start = {"done": 0}

            def on_batch(b, done, elapsed):
                if b < 0:
                    start["done"] = done
                rate = (done - start["done"]) / elapsed if elapsed > 0 else 0.0
                prog.update(task, completed=done, rate=f"{rate:.2f} runs/s")

            def on_note(text):
                from rich.markup import escape

                prog.console.print(escape(text), highlight=False, soft_wrap=True)

            try:
                info = run_campaign(camp, out, resume=resume, force_new=force_new, scheduler=scheduler, workers=workers,
                                    batch_size=batch_size, wait_workers=wait_workers, on_batch=on_batch, on_note=on_note,
                                    stop=STOP)
            except ClusterLost as exc:
                prog.stop()
                _fail(f"{exc}; finished batches are in {out}; continue with --resume", code=3)
            except (ScenarioError, ValueError, OSError) as exc:
                prog.stop()
                _fail(str(exc))
    redo = f", {len(info['recomputed'])} damaged batches recomputed" if info["recomputed"] else ""
    console.print(
        f"{camp.spec.name}: {info['run_now']} runs in {info['wall_time_s']:.1f} s "
        f"({info['run_now'] / max(info['wall_time_s'], 1e-9):.2f} runs/s); {info['skipped']} of {info['batches']} batches were already done{redo}; "
        f"results in {out}",
        highlight=False,
    )


@campaign_app.command("summarize")
def campaign_summarize(
    result_dir: Path = typer.Argument(..., help="a campaign output folder"),
    fmt: str = typer.Option("auto", "--format", "-f", help=FORMAT_HELP),
    degrees: bool = typer.Option(False, "--degrees", help=DEGREES_HELP),
    html: Optional[Path] = typer.Option(None, "--html", help="HTML summary file (default RESULT_DIR/summary.html)"),
):
    """Runs per status, per-method metric distributions, paired comparisons (bootstrap CI, Wilcoxon); writes CSV and HTML."""
    from .campaign.summary import summarize, write_html

    fmt = _check_format(fmt)
    if not result_dir.is_dir():
        _fail(f"{result_dir}: no such folder")
    try:
        counts, dist, pairs, figs = summarize(result_dir, degrees=degrees)
    except (ValueError, OSError) as exc:
        _fail(str(exc))
    ang = "deg" if degrees else "rad"
    tables = [
        TableData("runs per status", list(counts.columns), counts.values.tolist()),
        TableData(
            f"distributions (finite values of the runs that ended ok; angles in {ang})",
            ["method", "metric", "unit", "runs", "ok", "nan", "inf", "n", "mean", "median", "p5", "p95", "diverged %"],
            [[r.method, r.metric, r.unit, int(r.runs), int(r.ok), int(r.nan), int(r.inf), int(r.n), r.mean, r.median, r.p5, r.p95,
              100 * r.diverged] for r in dist.itertuples()],
            note="nan/inf: ok runs whose value is not finite (not in n); diverged %: of all runs",
        ),
        TableData(
            f"paired comparisons (same random draws; angles in {ang})",
            ["A − B", "metric", "unit", "pairs", "non-finite", "n", "median diff", "CI 2.5 %", "CI 97.5 %", "Wilcoxon p"],
            [[f"{r.a} − {r.b}", r.metric, r.unit, int(r.pairs), int(r.non_finite), int(r.n), r.median_diff, r.ci_low, r.ci_high,
              r.wilcoxon_p] for r in pairs.itertuples()],
            note="pairs: runs both methods completed; non-finite: pairs with a non-finite value (not in n)",
        ),
    ]
    emit(tables, fmt)
    counts.to_csv(result_dir / "summary_status.csv", index=False)
    dist.to_csv(result_dir / "summary_distributions.csv", index=False)
    pairs.to_csv(result_dir / "summary_paired.csv", index=False)
    page = write_html(html or result_dir / "summary.html", f"campaign summary: {result_dir.name}", counts, dist, pairs, figs,
                      note=f"{result_dir.resolve()}; angles in {ang}; values in SI units otherwise")
    _info(f"figures: {', '.join(figs)}; tables: summary_status.csv, summary_distributions.csv, summary_paired.csv; "
          f"HTML: {page}", fmt)


@app.command()
def tune(
    spec: str = typer.Argument(..., help="tuning spec YAML file or bundled tuning spec name (t000_rnn … t004_faults)"),
    out: Optional[Path] = typer.Option(None, "--out", "-o", help="output folder (default results/tune/<spec name>)"),
    resume: bool = typer.Option(False, "--resume", help="continue a stopped study without repeating its complete trials"),
    scheduler: Optional[str] = typer.Option(None, "--scheduler", help="Dask scheduler address, e.g. tcp://127.0.0.1:8786"),
    storage: Optional[str] = typer.Option(None, "--storage", help="any Optuna storage URL (default: a journal file in --out)"),
    trials: Optional[int] = typer.Option(None, "--trials", help="trials per method (overrides the spec; equal for every method)"),
    workers: Optional[int] = typer.Option(None, "--workers", help="local processes (default: one per method, at most the cores)"),
):
    """Tune the gains of every method of a spec with an equal budget (Optuna); write tuned scenarios, a held-out check and an HTML page."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    from .campaign.tune import load_tuning
    from .campaign.tune import tune as run_tune
    from .scenario import ScenarioError

    try:
        tun = load_tuning(spec)
    except (ScenarioError, ValueError, OSError) as exc:
        _fail(str(exc))
    out = out or Path("results") / "tune" / tun.spec.name
    n = trials if trials is not None else tun.spec.trials
    with Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TextColumn("best {task.fields[best]}"),
                  TimeElapsedColumn(), console=err_console) as prog:
        tasks = {m: prog.add_task(m, total=n, best="—") for m in tun.spec.methods}

        def on_trial(method, index, values, best):
            txt = ", ".join(_fmt(v) for v in best) if best else "—"
            prog.update(tasks[method], completed=min(n, index + 1), best=txt)

        try:
            summary = run_tune(tun.file, out, resume=resume, scheduler=scheduler, storage=storage, trials=trials,
                               workers=workers, on_trial=on_trial)
        except KeyboardInterrupt:
            prog.stop()
            err_console.print(f"interrupted: complete trials are stored in {out}; continue with --resume")
            raise typer.Exit(130)
        except (ScenarioError, ValueError, OSError) as exc:
            prog.stop()
            _fail(str(exc))
    table = Table("method", *[f"{o} start" for o in summary["objectives"]], *[f"{o} tuned" for o in summary["objectives"]],
                  "best trial", title=f"{tun.spec.name}: tuning runs ({summary['runs_per_trial']} per trial)", title_justify="left")
    for m, r in summary["methods"].items():
        best = r["best_values"] or [float("nan")] * len(summary["objectives"])
        table.add_row(m, *[_fmt(v) for v in r["start_values"]], *[_fmt(v) for v in best], str(r["best_trial"]))
    console.print(table)
    if "holdout" in summary:
        ho = summary["holdout"]
        table = Table("objective", "ranking, paper gains", "ranking, tuned gains", "same?",
                      title=f"held-out runs ({ho['runs']}, seed {ho['seed']})", title_justify="left")
        for k, v in ho["orderings"].items():
            table.add_row(k, v["paper"], v["tuned"], "yes" if v["same"] else "no")
        console.print(table)
    console.print(f"{summary['trials_per_method']} trials in {summary['wall_time_tuning_s']:.1f} s; tuned scenarios in {out / 'tuned'}; "
                  f"report: {summary['report']}", highlight=False)


@list_app.command("scenarios")
def list_scenarios_cmd(fmt: str = typer.Option("auto", "--format", "-f", help=FORMAT_HELP)):
    """Bundled scenarios."""
    from .catalog import list_scenarios

    fmt = _check_format(fmt)
    emit([TableData("scenarios", ["scenario", "description"], [[k, v] for k, v in list_scenarios().items()])], fmt)


@list_app.command("vehicles")
def list_vehicles_cmd(fmt: str = typer.Option("auto", "--format", "-f", help=FORMAT_HELP)):
    """Bundled vehicles, with how many of their numbers are published."""
    from .catalog import list_vehicles

    fmt = _check_format(fmt)
    rows = [[k, v["name"], ",".join(v["dofs"]), v["thrusters"], *v["provenance"].values()] for k, v in list_vehicles().items()]
    emit([TableData("vehicles", ["vehicle", "name", "DOFs", "thrusters", "published", "derived", "reconstructed", "placeholder"], rows)], fmt)


@list_app.command("campaigns")
def list_campaigns_cmd(fmt: str = typer.Option("auto", "--format", "-f", help=FORMAT_HELP)):
    """Bundled Monte Carlo campaigns."""
    from .catalog import list_campaigns

    fmt = _check_format(fmt)
    emit([TableData("campaigns", ["campaign", "description"], [[k, v] for k, v in list_campaigns().items()])], fmt)


@list_app.command("components")
def list_components_cmd(
    select: Optional[str] = typer.Argument(None, help="a kind (e.g. controller) or kind.type (e.g. controller.ntsmc)"),
    params: bool = typer.Option(False, "--params", help="every parameter: type, default, unit, per-run, description"),
    fmt: str = typer.Option("auto", "--format", "-f", help=FORMAT_HELP),
):
    """Component types a scenario may name, by kind (built-in and from installed plug-ins)."""
    from .scenario.registry import PLUGIN_ERRORS, PLUGIN_VEHICLES, REGISTRIES, REQUIRED

    fmt = _check_format(fmt)
    kind_sel, _, type_sel = (select or "").partition(".")
    if kind_sel and kind_sel not in REGISTRIES:
        _fail(f"unknown component kind {kind_sel!r}; kinds: {', '.join(sorted(REGISTRIES))}")
    if type_sel and type_sel not in REGISTRIES[kind_sel]:
        _fail(f"unknown {kind_sel} type {type_sel!r}; choose one of: {', '.join(REGISTRIES[kind_sel].names())}")
    overview = TableData("components", ["kind", "type", "from", "summary"])
    tables = []
    for kind, reg in sorted(REGISTRIES.items()):
        if kind_sel and kind != kind_sel:
            continue
        for name in reg.names():
            if type_sel and name != type_sel:
                continue
            entry = reg.entry(name)
            overview.rows.append([kind, name, entry.origin, entry.summary])
            if params:
                rows = [[p.name, p.type, "(required)" if p.default is REQUIRED else repr(p.default), p.unit,
                         "yes" if p.per_run else "no", p.doc] for p in entry.param_info()]
                tables.append(TableData(f"{kind} {name} ({entry.origin}): {entry.summary}",
                                        ["parameter", "type", "default", "unit", "per run", "description"], rows))
    emit(tables if params else [overview], fmt)
    if PLUGIN_VEHICLES and not select:
        _info("vehicles from plug-ins: " + ", ".join(f"{k} ({d})" for k, (_, d) in sorted(PLUGIN_VEHICLES.items())), fmt)
    for key, why in sorted(PLUGIN_ERRORS.items()):
        err_console.print(f"plug-in not registered: {why}", highlight=False, soft_wrap=True, markup=False)


def __getattr__(name: str):
    """``click_command``: the Click command behind the Typer app (used to document the CLI)."""
    if name == "click_command":
        return typer.main.get_command(app)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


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
