"""The self-contained HTML report (plotly, works offline: plotly.js is inlined once).

Layout: a summary (per study: what was compared, how many cells reproduced, the
headline claim and whether it holds), a table of contents, then one section per
study — the reconstructions a reader must know, its tables (ours beside the paper,
with the ordering verdict, and the tuned-gain column when bundled), the robustness
of every cell over seeds and reconstruction choices, and the interactive figures —
and finally the provenance (command, git commit, versions, platform, every run's
scenario YAML). Static PNG copies of the main figures are written to DIR/figures/
and linked, not repeated in the page.
"""

from __future__ import annotations

import html
import json
import math
from pathlib import Path

__all__ = ["write_report", "fmt"]

QUICK_NOTE = "quick mode: shortened runs and fewer seeds — not the papers' settings; for a first look only"


def fmt(v) -> str:
    """A number for a table cell: 4 significant digits, scientific outside [1e-3, 1e5)."""
    if v is None:
        return "—"
    try:
        x = float(v)
    except (TypeError, ValueError):
        return html.escape(str(v))
    if not math.isfinite(x):
        return str(x)
    if x == 0 or 1e-3 <= abs(x) < 1e5:
        return f"{x:.4g}"
    return f"{x:.3e}"


e = html.escape


def _order_text(r) -> str:
    if r.paper:
        return " < ".join(sorted(r.paper, key=lambda m: r.paper[m]))
    if r.order:
        return " < ".join(r.order)
    if r.bound is not None:
        return f"≤ {r.bound:g}"
    return "—"


def _vcell(v: str) -> str:
    cls = {"yes": "ok", "no": "bad"}.get(v, "na")
    return f"<td class='{cls}'>{e(v or '—')}</td>"


def _table(rows, methods: list[str], tuned: bool) -> str:
    head = "".join(f"<th>{e(m)}<br>ours</th><th>{e(m)}<br>paper</th>" for m in methods)
    if tuned:
        head += "".join(f"<th>{e(m)}<br>tuned</th>" for m in methods)
    tail = "<th>paper's ordering</th><th>reproduced? (paper gains)</th>" + ("<th>reproduced? (tuned)</th>" if tuned else "")
    out = [f"<div class='scroll'><table><thead><tr><th>metric</th>{head}{tail}</tr></thead><tbody>"]
    for r in rows:
        cells = "".join(f"<td class='num'>{fmt(r.ours.get(m))}</td><td class='num'>{fmt(r.paper.get(m))}</td>" for m in methods)
        if tuned:
            cells += "".join(f"<td class='num'>{fmt((r.tuned or {}).get(m))}</td>" for m in methods)
        note = f"<div class='note'>{e(r.note)}</div>" if r.note else ""
        ver = _vcell(r.verdict) + (_vcell(r.tuned_verdict) if tuned else "")
        out.append(f"<tr><td class='label'>{e(r.label)}{note}</td>{cells}<td>{e(_order_text(r))}</td>{ver}</tr>")
    out.append("</tbody></table></div>")
    return "\n".join(out)


def _frac(f: dict | None) -> str:
    if not f or not f.get("n"):
        return "<td class='na'>no runs</td>"
    ci = f.get("ci")
    p = f["p"]
    cls = "ok" if p > 0.5 else "bad" if p < 0.5 else "mid"
    cis = f" [{ci[0]:.2f}, {ci[1]:.2f}]" if ci else ""
    na = f", {f['na']} n/a" if f.get("na") else ""
    return f"<td class='{cls} num'>{f['k']}/{f['n']} = {p:.2f}{cis}{na}</td>"


def _robust_section(st, rob: dict | None) -> str:
    if not rob or not rob.get("defined"):
        return "<p>No robustness campaign is defined for this study.</p>"
    if not rob.get("ran"):
        return "<p>The robustness campaigns were not run (<code>--no-robustness</code>).</p>"
    labels = [c["label"] for c in rob["choices"]]
    n = rob.get("runs", {})
    parts = [
        f"<p>Seeds draw {e(rob['randomness'])}. Each column is a paired campaign (every method on the same seeds); "
        "the reconstruction choices are varied one at a time against the bundled reading. A cell gives the runs in "
        "which the paper's ordering holds, k/n, with a 95 % Wilson interval; a diverged run counts as the worst.</p>",
        "<ul>" + "".join(f"<li><b>{e(c['label'])}</b> ({n.get(c['label'], 0)} runs): {e(c['why'])}</li>" for c in rob["choices"]) + "</ul>",
        "<div class='scroll'><table><thead><tr><th>case</th><th>metric</th>"
        + "".join(f"<th>{e(lab)}{'<br>(seeds only)' if i == 0 else ''}</th>" for i, lab in enumerate(labels))
        + "<th>seeds × choices</th><th>verdict</th></tr></thead><tbody>",
    ]
    for c in rob["cells"]:
        cls = "ok" if c["verdict"].startswith("holds under") else "bad" if c["verdict"].startswith("fails under") else "mid"
        parts.append(f"<tr><td class='label'>{e(c['case'])}</td><td class='label'>{e(c['label'])}</td>"
                     + "".join(_frac(c["choices"].get(lab)) for lab in labels)
                     + _frac(c["pooled"]) + f"<td class='{cls} label'>{e(c['verdict'])}</td></tr>")
    parts.append("</tbody></table></div>")
    return "\n".join(parts)


def _headline(st, rows, rob: dict | None) -> tuple[str, str, str]:
    """(cells reproduced text, headline verdict, robustness text) of a study for the summary."""
    judged = [r for r in rows if r.verdict in ("yes", "no")]
    k = sum(r.verdict == "yes" for r in judged)
    cells = f"{k} of {len(judged)}"
    if not judged:
        verdict = "not judged"
    elif k == len(judged):
        verdict = "holds in every cell"
    elif k == 0:
        verdict = "does not hold in any cell"
    else:
        verdict = f"holds in {k} of {len(judged)} cells"
    rtext = "—"
    if rob and rob.get("ran"):
        cs = rob["cells"]
        robust = sum(c["verdict"].startswith("holds under") for c in cs)
        fails = sum(c["verdict"].startswith("fails under") for c in cs)
        hinge = sum(bool(c["hinges_on"]) for c in cs)
        rest = len(cs) - robust - fails - hinge
        rtext = (f"{robust} hold under every choice, {hinge} depend on a choice, {fails} fail under every choice"
                 + (f", {rest} undecided (half the runs)" if rest else "") + f" (of {len(cs)} cells)")
    return cells, verdict, rtext


_CSS = """
body{font-family:system-ui,sans-serif;margin:1.5em auto;max-width:1250px;padding:0 1em;color:#222;line-height:1.4}
table{border-collapse:collapse;margin:0.5em 0 1.2em;font-size:13px}
th,td{border:1px solid #ccc;padding:3px 7px;text-align:right;vertical-align:top}
th{background:#f3f3f3}
td{white-space:nowrap}th{white-space:normal}
td.label{white-space:normal}
td.label,th:first-child,td:first-child{text-align:left;min-width:12em}
td.ok{background:#d8f5d0}td.bad{background:#f9d3d0}td.mid{background:#fcefc7}td.na{color:#888}
.scroll{overflow-x:auto;max-width:100%}
.note{font-size:11px;color:#666;white-space:normal}
.banner{background:#fff3c4;border:1px solid #e0c060;padding:0.5em 1em;font-weight:600}
nav ul{columns:2;font-size:14px}
pre{background:#f6f6f6;padding:0.6em;overflow:auto;font-size:12px;max-height:300px}
code{white-space:nowrap}
"""


def write_report(out_dir: Path, studies, rows, figures: dict[str, list[str]], *, robustness: dict | None = None,
                 quick: bool = False, tuned: dict | None = None) -> Path:
    import plotly.offline

    from .figures import interactive_figures, method_colors
    from .studies import TUNED_PREFIX
    from .robustness import ROBUSTNESS

    out_dir = Path(out_dir)
    prov_path = out_dir / "provenance.json"
    prov = json.loads(prov_path.read_text()) if prov_path.exists() else {"runs": {}}
    robustness = robustness or {}
    tuned = tuned or {}
    colors = method_colors(studies)
    quick_tag = e(" [quick: shortened runs, not the papers' settings]") if quick else ""
    parts = [
        "<!DOCTYPE html><html><head><meta charset='utf-8'><meta name='viewport' content='width=device-width'>"
        "<title>auvftc reproduction report</title>",
        f"<style>{_CSS}</style>",
        f"<script type='text/javascript'>{plotly.offline.get_plotlyjs()}</script>",
        "</head><body>",
        "<h1>auvftc: reproduction of the studies</h1>",
    ]
    if quick:
        parts.append(f"<p class='banner' id='quick'>{e(QUICK_NOTE)}</p>")
    commit = prov.get("git_commit")
    parts.append(
        f"<p>auvftc {e(str(prov.get('version', '?')))}"
        + (f", commit <code>{e(commit[:12])}</code>{' (with uncommitted changes)' if prov.get('git_dirty') else ''}" if commit else "")
        + f"; command <code>{e(str(prov.get('command', '?')))}</code>; simulation wall time {fmt(prov.get('wall_time_s'))} s. "
        "Each study's methods ran on identical scenarios and seeds; verdicts compare our ordering of methods with "
        "the paper's table, cell by cell. Full provenance at the <a href='#provenance'>end</a>.</p>"
    )
    # summary
    parts.append("<section id='summary'><h2>Summary</h2><div class='scroll'><table><thead><tr><th>study</th>"
                 "<th>compared</th><th>cells reproduced (paper gains)</th><th>headline claim</th><th>holds?</th>"
                 "<th>robustness over seeds × choices</th><th>tuned gains</th></tr></thead><tbody>")
    for st in studies:
        srows = [r for r in rows if r.study == st.key]
        cells, verdict, rtext = _headline(st, srows, robustness.get(st.key))
        methods = list(dict.fromkeys(m for c in st.cases for m in c.methods))
        rdef = ROBUSTNESS.get(st.key)
        claim = rdef.headline if rdef is not None else f"the paper's ordering of {', '.join(methods)} holds in every cell"
        tinfo = tuned.get(st.key, {})
        if tinfo.get("bundled"):
            tj = [r for r in srows if r.tuned_verdict in ("yes", "no")]
            ttext = f"{sum(r.tuned_verdict == 'yes' for r in tj)} of {len(tj)} cells"
        else:
            ttext = "not bundled"
        cls = "ok" if verdict == "holds in every cell" else "bad" if verdict.startswith("does not") else "mid"
        parts.append(f"<tr><td class='label'><a href='#study-{e(st.key)}'>{e(st.key)}</a></td>"
                     f"<td class='label'>{e(', '.join(methods))} — {e(st.title)}</td><td>{cells}</td>"
                     f"<td class='label'>{e(claim)}</td><td class='{cls}'>{e(verdict)}</td><td class='label'>{e(rtext)}</td>"
                     f"<td>{e(ttext)}</td></tr>")
    parts.append("</tbody></table></div></section>")
    # table of contents
    toc = ["<nav id='toc'><h2>Contents</h2><ul>", "<li><a href='#summary'>Summary</a></li>"]
    for st in studies:
        toc.append(f"<li><a href='#study-{e(st.key)}'>Study {e(st.key)}</a>: "
                   f"<a href='#tables-{e(st.key)}'>tables</a> · <a href='#robustness-{e(st.key)}'>robustness</a> · "
                   f"<a href='#figures-{e(st.key)}'>figures</a></li>")
    toc.append("<li><a href='#provenance'>Provenance</a></li></ul></nav>")
    parts += toc
    for st in studies:
        tinfo = tuned.get(st.key, {})
        with_tuned = bool(tinfo.get("bundled"))
        parts.append(f"<section class='study' id='study-{e(st.key)}'><h2>Study {e(st.key)}: {e(st.title)}</h2>")
        parts.append("<p><b>Reconstructions:</b></p><ul>" + "".join(f"<li>{e(r)}</li>" for r in st.reconstructions) + "</ul>")
        parts.append(f"<h3 id='tables-{e(st.key)}'>Tables{quick_tag}</h3>")
        if not with_tuned:
            miss = tinfo.get("missing") or []
            parts.append("<p class='note'>No tuned gains are bundled for this study"
                         + (f" (missing: {e(', '.join(TUNED_PREFIX + m for m in miss))})" if miss else "") + ".</p>")
        else:
            parts.append("<p class='note'>“tuned”: every method with gains tuned under an equal budget (bundled "
                         "<code>tuned/&lt;scenario&gt;</code> files), same conditions and seeds.</p>")
        for case in st.cases:
            crow = [r for r in rows if r.study == st.key and r.case == case.label]
            parts.append(f"<h4>{e(case.label)}</h4>")
            parts.append(_table(crow, list(case.methods), with_tuned))
        parts.append(f"<h3 id='robustness-{e(st.key)}'>Robustness of the claims</h3>")
        parts.append(_robust_section(st, robustness.get(st.key)))
        parts.append(f"<h3 id='figures-{e(st.key)}'>Figures</h3>")
        figs = interactive_figures(st, out_dir, colors)
        if not figs:
            parts.append("<p>no saved runs</p>")
        for title, div in figs:
            parts.append(f"<div class='figure' title='{e(title)}'>{div}</div>")
        if figures.get(st.key):
            parts.append("<p class='note'>Static copies: " + ", ".join(
                f"<a href='figures/{e(Path(p).name)}'>{e(Path(p).name)}</a>" for p in figures[st.key]) + "</p>")
        parts.append("</section>")
    # provenance
    parts.append("<section id='provenance'><h2>Provenance</h2><table><tbody>")
    for k in ("command", "version", "git_commit", "git_dirty", "python", "platform", "machine", "cpu_count", "started", "jobs",
              "wall_time_s", "quick"):
        if k in prov:
            parts.append(f"<tr><td class='label'>{e(k)}</td><td class='label'><code>{e(str(prov[k]))}</code></td></tr>")
    deps = prov.get("dependencies") or {}
    if deps:
        parts.append("<tr><td class='label'>dependencies</td><td class='label'>"
                     + ", ".join(f"<code>{e(k)} {e(str(v))}</code>" for k, v in deps.items()) + "</td></tr>")
    parts.append("</tbody></table>")
    tasks = prov.get("robustness_tasks") or {}
    if tasks:
        parts.append("<details><summary>robustness simulations</summary><ul>" + "".join(
            f"<li>{e(t['label'])}: {t['runs']} runs, {t['diverged']} diverged, {fmt(t['wall_time_s'])} s</li>"
            for t in tasks.values()) + "</ul></details>")
    for st in studies:
        parts.append(f"<details><summary>study {e(st.key)}: scenarios</summary>")
        for key, info in prov.get("runs", {}).items():
            if info.get("study") != st.key:
                continue
            parts.append(
                f"<p><b>{e(key)}</b>: status {e(str(info.get('status', '?')))}, seed {info.get('seed', '?')}, "
                f"wall time {fmt(info.get('wall_time_s'))} s</p><pre>{e(info.get('scenario_yaml', ''))}</pre>"
            )
        parts.append("</details>")
    parts.append("</section></body></html>")
    path = out_dir / "report.html"
    path.write_text("\n".join(parts))
    return path

