"""The HTML page of a tuning study: history, importance, Pareto front, held-out table.

One self-contained file (plotly.js embedded once, inline; no network access needed to
view it). Figures come from `optuna.visualization` (plotly).
"""

from __future__ import annotations

import html
import warnings
from pathlib import Path

__all__ = ["write_report"]


def _figures(tun, studies, done) -> list[tuple[str, object | str]]:
    import optuna
    from optuna import visualization as vis

    optuna.logging.set_verbosity(optuna.logging.ERROR)  # "trial omitted (inf)": the trials table lists them all

    figs: list[tuple[str, object | str]] = []
    for label, study in studies.items():
        if tun.multi:
            names = [o.label for o in tun.spec.objectives]
            if len(names) in (2, 3):
                figs.append((f"{label}: Pareto front", vis.plot_pareto_front(study, target_names=names)))
            targets = [(i, n) for i, n in enumerate(names)]
        else:
            figs.append((f"{label}: optimisation history", vis.plot_optimization_history(study, target_name=tun.spec.objectives[0].label)))
            targets = [(None, tun.spec.objectives[0].label)]
        for i, name in targets:
            title = f"{label}: parameter importance for {name}"
            try:
                kw = {} if i is None else {"target": (lambda t, i=i: t.values[i])}
                with warnings.catch_warnings():  # the evaluator's note that it ranks for low target values
                    warnings.simplefilter("ignore", UserWarning)
                    figs.append((title, vis.plot_param_importances(study, target_name=name, **kw)))
            except (ValueError, RuntimeError, ZeroDivisionError) as exc:  # e.g. one gain, or too few distinct trials
                figs.append((title, f"not available: {exc}"))
    return figs


def _table(records: list[dict]) -> str:
    if not records:
        return "<p>(none)</p>"
    cols = list(records[0])
    head = "".join(f"<th>{html.escape(str(c))}</th>" for c in cols)

    def cell(v):
        return f"{v:.6g}" if isinstance(v, float) else html.escape(str(v))

    body = "".join("<tr>" + "".join(f"<td>{cell(r.get(c, ''))}</td>" for c in cols) + "</tr>" for r in records)
    return f"<table><tr>{head}</tr>{body}</table>"


def write_report(tun, out: Path, studies, done, summary: dict) -> Path:
    """Write ``report.html`` in `out`; returns its path."""

    spec = tun.spec
    parts = [f"<h1>Tuning study {html.escape(spec.name)}</h1>",
             f"<p>{html.escape(spec.description)}</p>",
             f"<p>spec fingerprint {tun.fingerprint}; {len(spec.methods)} methods × {len(next(iter(done.values())))} "
             f"complete trials each (equal budget), {spec.runs} paired tuning runs per trial (draw seed {tun.draw_seed}); "
             f"objectives: {html.escape(', '.join(summary['objectives']))}; admissible divergence rate ≤ {spec.max_divergence:g}.</p>"]
    if "holdout" in summary:
        ho = summary["holdout"]
        parts.append(f"<h2>Held-out evaluation ({ho['runs']} fresh runs, seed {ho['seed']})</h2>")
        parts.append(_table(ho["table"]))
        rows = [{"objective": k, "ranking, paper gains": v["paper"], "ranking, tuned gains": v["tuned"],
                 "same ranking": "yes" if v["same"] else "no"} for k, v in ho["orderings"].items()]
        parts.append(_table(rows))
    parts.append("<h2>Best trial per method (tuning runs)</h2>")
    parts.append(_table([{"method": k, "start values": v["start_values"], "best trial": v["best_trial"], "best values": v["best_values"],
                          "best gains": v["best_params"], "tuned file": summary["tuned_files"].get(k, "—")}
                         for k, v in summary["methods"].items()]))
    first = True
    for title, fig in _figures(tun, studies, done):
        parts.append(f"<h2>{html.escape(title)}</h2>")
        if isinstance(fig, str):
            parts.append(f"<p>{html.escape(fig)}</p>")
        else:
            parts.append(fig.to_html(full_html=False, include_plotlyjs=True if first else False))
            first = False
    parts.append("<h2>All trials</h2>")
    parts.append(_table(trials_frame(tun, done).to_dict(orient="records")))
    page = ("<!DOCTYPE html><html><head><meta charset='utf-8'><title>auvftc tune " + html.escape(spec.name) + "</title>"
            "<style>body{font-family:sans-serif;margin:2em}table{border-collapse:collapse;font-size:12px}"
            "td,th{border:1px solid #ccc;padding:2px 6px}</style></head><body>" + "\n".join(parts) + "</body></html>")
    path = Path(out) / "report.html"
    path.write_text(page)
    return path


def trials_frame(tun, done: dict):
    """One row per trial of every method: index, objective values, divergence rate, feasibility, gains."""
    import pandas as pd

    rows = []
    for label, trials in done.items():
        for t in trials:
            row = {"method": label, "index": t.user_attrs["index"], "optuna_number": t.number, "start": t.user_attrs.get("start", False),
                   "divergence_rate": t.user_attrs["divergence_rate"],
                   "feasible": t.user_attrs["divergence_rate"] <= tun.spec.max_divergence}
            row.update({o.label: v for o, v in zip(tun.spec.objectives, t.values)})
            row.update({f"gain {k}": v for k, v in t.params.items()})
            rows.append(row)
    return pd.DataFrame(rows)
