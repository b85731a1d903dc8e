"""Summaries of a finished (or partly finished) campaign: counts, distributions and paired comparisons.

Nothing is dropped silently. Per method: how many runs ended with each status
(`status_counts`). Per method and metric (`distributions`): the number of runs, how many
ended ``ok``, how many of those gave a non-finite value (NaN: no valid window; ±inf:
e.g. a settling time never reached) — and the mean, median, 5th and 95th percentiles
over the finite values of the ``ok`` runs (``n`` of them), plus the fraction of runs
that diverged. Between every pair of methods, per metric, on the runs both completed
(paired by run index, i.e. the same random draws): the number of such pairs, how many
had a non-finite value on either side, and on the finite ones the median of the
differences A − B with a percentile-bootstrap 95 % confidence interval
(`scipy.stats.bootstrap`) and the Wilcoxon signed-rank p-value (`scipy.stats.wilcoxon`).
`write_html` writes all of it, with the figures, as one self-contained HTML page.

Values are in SI units (angles in rad); ``degrees=True`` converts the angle metrics to
degrees (`auvftc.units.metric_unit`); the ``unit`` column names the unit of every row.
"""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pandas as pd
from scipy import stats

from ..units import metric_unit
from .runner import load_rows

__all__ = ["distributions", "paired", "status_counts", "summary_figures", "summarize", "write_html", "HEADLINE"]

HEADLINE = ("rms_", "mate_", "settling_all", "energy", "chattering", "est_vel_rms_early")


def _metric_columns(df: pd.DataFrame, headline: bool = True) -> list[str]:
    cols = [c for c in df.columns if c.startswith("m_")]
    if headline:
        cols = [c for c in cols if c[2:].startswith(HEADLINE)]
    return cols


def status_counts(df: pd.DataFrame) -> pd.DataFrame:
    """Runs per method and status (one column per status seen, plus ``runs``, the total)."""
    counts = pd.crosstab(df["method"], df["status"]).reindex(list(dict.fromkeys(df["method"])))
    counts.columns = [str(c) for c in counts.columns]
    if "ok" not in counts.columns:
        counts["ok"] = 0
    counts = counts[["ok"] + sorted(c for c in counts.columns if c != "ok")]
    counts.insert(0, "runs", counts.sum(axis=1))
    return counts.rename_axis("method").reset_index()


def distributions(df: pd.DataFrame, headline: bool = True, degrees: bool = False) -> pd.DataFrame:
    """Per method and metric: counts (runs, ok, non-finite among ok, used) and the statistics of the used values."""
    rows = []
    for method, g in df.groupby("method", sort=False):
        ok = g[g["status"] == "ok"]
        for c in _metric_columns(df, headline):
            unit, factor = metric_unit(c[2:], degrees)
            x = ok[c].to_numpy(dtype=float)
            finite = np.isfinite(x)
            x = x[finite] * factor
            rows.append({
                "method": method, "metric": c[2:], "unit": unit,
                "runs": len(g), "ok": len(ok), "nan": int(np.isnan(ok[c].to_numpy(dtype=float)).sum()),
                "inf": int(np.isinf(ok[c].to_numpy(dtype=float)).sum()), "n": len(x),
                "mean": x.mean() if len(x) else np.nan, "median": np.median(x) if len(x) else np.nan,
                "p5": np.percentile(x, 5) if len(x) else np.nan, "p95": np.percentile(x, 95) if len(x) else np.nan,
                "diverged": float((g["status"] != "ok").mean()),
            })
    return pd.DataFrame(rows)


def paired(df: pd.DataFrame, headline: bool = True, n_boot: int = 2000, seed: int = 0, degrees: bool = False) -> pd.DataFrame:
    """Per pair of methods and metric: pairs both completed, pairs with a non-finite side, and the paired statistics."""
    rows = []
    methods = list(dict.fromkeys(df["method"]))
    for a, b in itertools.combinations(methods, 2):
        A = df[(df["method"] == a) & (df["status"] == "ok")].set_index("run")
        B = df[(df["method"] == b) & (df["status"] == "ok")].set_index("run")
        common = A.index.intersection(B.index)
        for c in _metric_columns(df, headline):
            unit, factor = metric_unit(c[2:], degrees)
            xa, xb = A.loc[common, c].to_numpy(dtype=float), B.loc[common, c].to_numpy(dtype=float)
            finite = np.isfinite(xa) & np.isfinite(xb)
            d = (xa[finite] - xb[finite]) * factor
            row = {"a": a, "b": b, "metric": c[2:], "unit": unit, "pairs": len(common), "non_finite": int((~finite).sum()),
                   "n": len(d), "median_diff": np.median(d) if len(d) else np.nan,
                   "ci_low": np.nan, "ci_high": np.nan, "wilcoxon_p": np.nan}
            if len(d) >= 2 and np.ptp(d) > 0:
                res = stats.bootstrap((d,), np.median, n_resamples=n_boot, method="percentile",
                                      random_state=np.random.default_rng(seed))
                row["ci_low"], row["ci_high"] = res.confidence_interval.low, res.confidence_interval.high
            if len(d) >= 1 and np.any(d != 0):
                row["wilcoxon_p"] = stats.wilcoxon(d).pvalue
            rows.append(row)
    return pd.DataFrame(rows)


def summary_figures(df: pd.DataFrame, out: Path, degrees: bool = False) -> list[str]:
    """Box plots of the headline metrics per method (ok runs, finite values) and metric-vs-parameter scatters."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out) / "figures"
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    cols = _metric_columns(df)[:9]
    methods = list(dict.fromkeys(df["method"]))
    ok = df[df["status"] == "ok"]
    if cols:
        n = len(cols)
        fig, axes = plt.subplots((n + 2) // 3, 3, figsize=(12, 3 * ((n + 2) // 3)), squeeze=False)
        for ax, c in zip(axes.flat, cols):
            unit, factor = metric_unit(c[2:], degrees)
            vals = [ok[ok["method"] == m][c].to_numpy(dtype=float) for m in methods]
            n_bad = sum(int((~np.isfinite(v)).sum()) for v in vals)
            ax.boxplot([v[np.isfinite(v)] * factor for v in vals], tick_labels=methods)
            ax.set_title(c[2:] + (f" ({n_bad} non-finite not shown)" if n_bad else ""), fontsize=9)
            ax.set_ylabel(unit, fontsize=8)
        for ax in list(axes.flat)[n:]:
            ax.axis("off")
        fig.tight_layout()
        p = out / "metrics_box.png"
        fig.savefig(p, dpi=100)
        plt.close(fig)
        paths.append(str(p))
    params = [c for c in df.columns if c.startswith("p_") and pd.api.types.is_numeric_dtype(df[c])]
    if params and cols:
        c = cols[0]
        fig, axes = plt.subplots(1, len(params), figsize=(4 * len(params), 3.2), squeeze=False)
        for ax, p_ in zip(axes[0], params):
            for m in methods:
                g = ok[ok["method"] == m]
                ax.scatter(g[p_], g[c] * metric_unit(c[2:], degrees)[1], s=10, label=m)
            ax.set_xlabel(p_[2:], fontsize=8)
            unit, _ = metric_unit(c[2:], degrees)
            ax.set_ylabel(f"{c[2:]} ({unit})" if unit else c[2:], fontsize=8)
        axes[0, 0].legend(fontsize=7)
        fig.tight_layout()
        p = out / "metric_vs_parameters.png"
        fig.savefig(p, dpi=100)
        plt.close(fig)
        paths.append(str(p))
    return paths


def summarize(out: Path, degrees: bool = False) -> tuple[pd.DataFrame, pd.DataFrame, pd.DataFrame, list[str]]:
    """(status counts, distributions, paired comparisons, figure paths) of the rows stored in `out`."""
    df = load_rows(out)
    if df.empty:
        raise ValueError(f"{out}: no finished batches (batches/batch-*.parquet)")
    if "status" not in df.columns:
        raise ValueError(f"{out}: the stored rows have no 'status' column")
    return status_counts(df), distributions(df, degrees=degrees), paired(df, degrees=degrees), summary_figures(df, out, degrees)


def write_html(path: Path, title: str, counts: pd.DataFrame, dist: pd.DataFrame, pairs: pd.DataFrame,
               figures: list[str], note: str = "") -> Path:
    """One self-contained HTML page (figures embedded as PNG data) with the counts and both tables."""
    import base64
    import html

    def table(df: pd.DataFrame) -> str:
        return df.to_html(index=False, border=0, na_rep="NaN", float_format=lambda x: f"{x:.6g}", classes="t", escape=True)

    imgs = "".join(
        f'<figure><img alt="{html.escape(Path(f).stem)}" src="data:image/png;base64,'
        f'{base64.b64encode(Path(f).read_bytes()).decode()}"><figcaption>{html.escape(Path(f).stem)}</figcaption></figure>'
        for f in figures
    )
    page = f"""<!doctype html><html lang="en"><head><meta charset="utf-8"><title>{html.escape(title)}</title>
<style>body{{font-family:system-ui,sans-serif;margin:2em;max-width:80em}}table.t{{border-collapse:collapse;font-size:90%;
font-variant-numeric:tabular-nums}}table.t td,table.t th{{padding:2px 8px;border-bottom:1px solid #ddd;text-align:right;white-space:nowrap}}
img{{max-width:100%}}figure{{margin:1em 0}}</style></head><body>
<h1>{html.escape(title)}</h1><p>{html.escape(note)}</p>
<h2>Runs per status</h2>{table(counts)}
<h2>Distributions</h2><p>Statistics over the finite values of the runs that ended ok (<code>n</code> of them);
<code>nan</code> and <code>inf</code> count the ok runs whose value was not finite; <code>diverged</code> is the fraction of all runs.</p>
{table(dist)}
<h2>Paired comparisons (same random draws)</h2><p>On the runs both methods completed (<code>pairs</code>); <code>non_finite</code>
pairs had a non-finite value on either side and are not in <code>n</code>. Median of A − B, percentile-bootstrap 95 % CI, Wilcoxon signed-rank p.</p>
{table(pairs)}
<h2>Figures</h2>{imgs or "<p>none</p>"}
</body></html>"""
    path = Path(path)
    path.write_text(page, encoding="utf-8")
    return path
