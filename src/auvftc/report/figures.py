"""Figures of a study: interactive (plotly, for the report) and static exports (matplotlib, PNG).

Per study: the path in the horizontal plane with the reference (equal axis scales),
tracking errors per DOF, the thrusters' load (peak |u| and the share of thruster
samples at their limits, per time window — readable where raw commands are
bang-bang), observer estimates against the truth, and the controllers' logged states
under their names and units. One colour per method throughout (`method_colors`);
the cases of a study (e.g. with and without faults) differ by line dash.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..rotations import wrap_angle
from ..vehicle.model import DOF_NAMES
from .studies import run_key

__all__ = ["study_figures", "load_runs", "method_colors", "interactive_figures", "figure_objects", "thruster_load", "STATE_LABELS",
           "PALETTE"]

PALETTE = ("#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf")
_DASHES = ("solid", "dash", "dot", "dashdot")
_MPL_DASH = {"solid": "-", "dash": "--", "dot": ":", "dashdot": "-."}
_DOF_LABEL = {"x": "x (north)", "y": "y (east)", "z": "z (down)", "phi": "roll φ", "theta": "pitch θ", "psi": "yaw ψ"}
_UNIT = {"x": "m", "y": "m", "z": "m", "phi": "rad", "theta": "rad", "psi": "rad"}
_RATE_UNIT = {"x": "m/s", "y": "m/s", "z": "m/s", "phi": "rad/s", "theta": "rad/s", "psi": "rad/s"}

# controller and observer states (``diag_<name>`` in the saved results): human name, unit
STATE_LABELS: dict[str, tuple[str, str]] = {
    "s": ("sliding variable s", "surface units, per DOF"),
    "z1": ("NTSMC surface term z₁", "per DOF"),
    "z2": ("NTSMC surface term z₂", "per DOF"),
    "rho_hat": ("adaptive bound estimates ρ̂", "per term and DOF"),
    "rho_1": ("adaptive switching gain ρ̂₁", "surface units"),
    "h_hat": ("adaptive robust gain ĥ", "per DOF"),
    "F_hat": ("lumped-dynamics estimate F̂", "m/s², rad/s²"),
    "F_hat_network": ("network part of F̂", "m/s², rad/s²"),
    "eta_R": ("filtered reference η_R", "m, rad"),
    "delta_R": ("saturation-aware reference correction δ_R", "m, rad"),
    "saturated": ("command saturated (1 = yes)", "per thruster"),
    "norm_W": ("network weight norm ‖Ŵ‖", "-"),
    "norm_alpha": ("network weight norm ‖α̂‖", "-"),
    "norm_beta": ("network weight norm ‖β̂‖", "-"),
    "norm_gamma": ("network weight norm ‖γ̂‖", "-"),
    "xi": ("anti-saturation state ξ", "per DOF"),
    "a_hat": ("adaptive gain â", "-"),
    "tau_n": ("nominal control force τ_n", "N, N m"),
    "delta_tau": ("saturation excess Δτ̂", "N, N m"),
}
_SKIP_STATES = ("tau_desired",)


@dataclass
class Run:
    label: str
    method: str
    case: str
    ds: object


def load_run_list(study, out_dir: Path) -> list[Run]:
    """Every saved run of the study (main runs, not tuned ones), in the study's order."""
    import xarray as xr

    runs: list[Run] = []
    seen = set()
    for case in study.cases:
        for method, scen in case.methods.items():
            p = Path(out_dir) / study.key / f"{run_key(scen)}.nc"
            if p.exists() and scen not in seen:
                seen.add(scen)
                label = method if len(study.cases) == 1 else f"{method} [{case.label}]"
                runs.append(Run(label, method, case.label, xr.load_dataset(p)))
    return runs


def load_runs(study, out_dir: Path) -> dict:
    """method label → xarray.Dataset of every run of the study that was saved."""
    return {r.label: r.ds for r in load_run_list(study, out_dir)}


def method_colors(studies=()) -> dict[str, str]:
    """One colour per method label: over every bundled study, then the given ones (first appearance order).

    The bundled studies come first so a method keeps its colour whichever studies a
    report shows.
    """
    from .studies import STUDIES

    out: dict[str, str] = {}
    for st in list(STUDIES.values()) + list(studies):
        for case in st.cases:
            for m in case.methods:
                if m not in out:
                    out[m] = PALETTE[len(out) % len(PALETTE)]
    return out


def _dash(study, run: Run) -> str:
    cases = [c.label for c in study.cases if run.method in c.methods]
    return _DASHES[cases.index(run.case) % len(_DASHES)] if run.case in cases else "solid"


def _active(ds) -> list[int]:
    names = ds.attrs.get("active_dofs", ",".join(DOF_NAMES)).split(",")
    return [DOF_NAMES.index(n) for n in names]


def _error(ds, i):
    e = ds["eta"].values[:, i] - ds["eta_ref"].values[:, i]
    return wrap_angle(e) if i >= 3 else e


def _limits(ds) -> tuple[np.ndarray, np.ndarray, bool] | None:
    """Thruster limits (u_min, u_max) and the generalized flag of the run's vehicle, from its scenario."""
    import yaml

    from ..vehicle.library import load_vehicle

    try:
        data = yaml.safe_load(ds.attrs.get("scenario_yaml", "")) or {}
        veh = data.get("vehicle")
        name = veh.get("name") if isinstance(veh, dict) else veh
        th = load_vehicle(name).thrusters
    except Exception:  # noqa: BLE001 - a run without a loadable vehicle gets no saturation share
        return None
    return np.asarray(th.u_min), np.asarray(th.u_max), bool(th.generalized)


def thruster_load(t: np.ndarray, u: np.ndarray, u_min=None, u_max=None, n_windows: int = 200, rel_tol: float = 1e-3):
    """Per time window: window centre (s), peak |u| over thrusters and samples, share (%) of samples at a limit.

    `u` is (T, m); a sample is at a limit when within ``rel_tol`` · range of u_min or
    u_max (the share is NaN without limits).
    """
    t = np.asarray(t, dtype=float)
    u = np.asarray(u, dtype=float)
    edges = np.linspace(0, t.size, min(n_windows, t.size) + 1).astype(int)
    centre, peak, share = [], [], []
    if u_min is not None:
        tol = rel_tol * (np.asarray(u_max) - np.asarray(u_min))
        at = (u <= np.asarray(u_min) + tol) | (u >= np.asarray(u_max) - tol)
    for a, b in zip(edges[:-1], edges[1:]):
        if b <= a:
            continue
        centre.append(0.5 * (t[a] + t[b - 1]))
        peak.append(float(np.nanmax(np.abs(u[a:b]))) if np.isfinite(u[a:b]).any() else np.nan)
        share.append(100.0 * float(at[a:b].mean()) if u_min is not None else np.nan)
    return np.array(centre), np.array(peak), np.array(share)


def _states(runs: list[Run]) -> list[str]:
    names = []
    for r in runs:
        for v in r.ds.data_vars:
            if v.startswith("diag_") and v[5:] not in _SKIP_STATES and v[5:] not in names:
                names.append(v[5:])
    return names[:8]


def _state_title(name: str) -> str:
    human, unit = STATE_LABELS.get(name, (name.replace("_", " "), "-"))
    return f"{human} ({unit})"


# --------------------------------------------------------------------------- interactive (plotly)
def interactive_figures(study, out_dir: Path, colors: dict[str, str], max_points: int = 1200) -> list[tuple[str, str]]:
    """(title, HTML div) of every interactive figure of a study (plotly.js is not included)."""
    cfg = dict(full_html=False, include_plotlyjs=False, config={"responsive": True})
    return [(title, fig.to_html(div_id=div_id, **cfg)) for title, div_id, fig in figure_objects(study, out_dir, colors, max_points)]


def figure_objects(study, out_dir: Path, colors: dict[str, str], max_points: int = 1200) -> list[tuple[str, str, object]]:
    """(title, element id, plotly Figure) of every interactive figure of a study."""
    import plotly.graph_objects as go
    from plotly.subplots import make_subplots

    runs = load_run_list(study, out_dir)
    if not runs:
        return []
    out = []
    first = runs[0].ds
    dofs = _active(first)
    stride = max(1, first["time"].size // max_points)

    def style(r: Run) -> dict:
        return dict(color=colors.get(r.method, "#444"), dash=_dash(study, r))

    # path, equal axis scales
    fig = go.Figure()
    ref = first["eta_ref"].values[::stride]
    fig.add_trace(go.Scatter(x=ref[:, 1], y=ref[:, 0], name="reference", line=dict(dash="dash", color="black", width=1)))
    for r in runs:
        e = r.ds["eta"].values[::stride]
        fig.add_trace(go.Scatter(x=e[:, 1], y=e[:, 0], name=r.label, line=style(r)))
    fig.update_layout(title="horizontal path", height=520, margin=dict(l=60, r=20, t=50, b=50),
                      xaxis_title="y, east (m)", yaxis_title="x, north (m)")
    fig.update_yaxes(scaleanchor="x", scaleratio=1)
    out.append(("horizontal path", f"fig-{study.key}-path", fig))

    # tracking errors
    fig = make_subplots(rows=len(dofs), cols=1, shared_xaxes=True, vertical_spacing=0.02)
    for j, r in enumerate(runs):
        t = r.ds["time"].values[::stride]
        for row, i in enumerate(dofs, start=1):
            fig.add_trace(go.Scatter(x=t, y=_error(r.ds, i)[::stride], name=r.label, legendgroup=r.label,
                                     showlegend=row == 1, line=style(r)), row, 1)
    for row, i in enumerate(dofs, start=1):
        d = DOF_NAMES[i]
        fig.update_yaxes(title_text=f"{_DOF_LABEL[d]} ({_UNIT[d]})", row=row, col=1)
    fig.update_xaxes(title_text="time (s)", row=len(dofs), col=1)
    fig.update_layout(title="tracking error η − η_d", height=140 + 150 * len(dofs), margin=dict(l=70, r=20, t=50, b=50))
    out.append(("tracking errors", f"fig-{study.key}-errors", fig))

    # thrusters: peak |u| and share at the limits per window
    fig = make_subplots(rows=2, cols=1, shared_xaxes=True, vertical_spacing=0.06)
    generalized = False
    for r in runs:
        lim = _limits(r.ds)
        if lim is not None:
            generalized = generalized or lim[2]
        c, peak, share = thruster_load(r.ds["time"].values, r.ds["u_applied"].values, *(lim[:2] if lim else (None, None)))
        fig.add_trace(go.Scatter(x=c, y=peak, name=r.label, legendgroup=r.label, line=style(r)), 1, 1)
        fig.add_trace(go.Scatter(x=c, y=share, name=r.label, legendgroup=r.label, showlegend=False, line=style(r)), 2, 1)
    fig.update_yaxes(title_text="peak |u| per window (" + ("N, N m" if generalized else "N") + ")", row=1, col=1)
    fig.update_yaxes(title_text="samples at a limit (%)", range=[-2, 102], row=2, col=1)
    fig.update_xaxes(title_text="time (s)", row=2, col=1)
    fig.update_layout(title="thruster load (applied commands, 200 windows)", height=520, margin=dict(l=70, r=20, t=50, b=50))
    out.append(("thruster load", f"fig-{study.key}-thrusters", fig))

    # observer: velocity estimates against the truth
    est = [r for r in runs if "est_eta_dot" in r.ds and "sig_eta_dot" in r.ds]
    if est:
        fig = make_subplots(rows=len(dofs), cols=1, shared_xaxes=True, vertical_spacing=0.02)
        truth = est[0].ds
        t0 = truth["time"].values[::stride]
        for row, i in enumerate(dofs, start=1):
            for r in est:
                fig.add_trace(go.Scatter(x=r.ds["time"].values[::stride], y=r.ds["est_eta_dot"].values[::stride, i],
                                         name=r.label, legendgroup=r.label, showlegend=row == 1, line=style(r)), row, 1)
            fig.add_trace(go.Scatter(x=t0, y=truth["sig_eta_dot"].values[::stride, i], name=f"true ({est[0].label})",
                                     legendgroup="true", showlegend=row == 1, line=dict(color="black", width=1.5)), row, 1)
            d = DOF_NAMES[i]
            fig.update_yaxes(title_text=f"{_DOF_LABEL[d]} rate ({_RATE_UNIT[d]})", row=row, col=1)
        fig.update_xaxes(title_text="time (s)", row=len(dofs), col=1)
        fig.update_layout(title="observer: velocity estimate η̇̂ against the truth η̇", height=140 + 150 * len(dofs),
                          margin=dict(l=70, r=20, t=50, b=50))
        out.append(("observer estimates", f"fig-{study.key}-estimates", fig))

    # controller states
    names = _states(runs)
    if names:
        fig = make_subplots(rows=len(names), cols=1, shared_xaxes=True, vertical_spacing=0.03)
        shown = set()
        for row, n in enumerate(names, start=1):
            for r in runs:
                v = f"diag_{n}"
                if v not in r.ds:
                    continue
                # many-component states (e.g. 5 × 6 adaptive bounds) at a coarser step: the page stays light
                st_stride = stride * max(1, int(np.ceil(np.prod(r.ds[v].shape[1:]) / 6)))
                a = r.ds[v].values.reshape(r.ds[v].shape[0], -1)[::st_stride]
                t = r.ds["time"].values[::st_stride]
                for k in range(a.shape[1]):
                    fig.add_trace(go.Scatter(x=t, y=a[:, k], name=r.label, legendgroup=r.label,
                                             showlegend=r.label not in shown, line=dict(**style(r), width=1),
                                             hovertemplate=f"{r.label}, component {k}: %{{y}}<extra></extra>"), row, 1)
                    shown.add(r.label)
            fig.update_yaxes(title_text=_state_title(n), title_font=dict(size=10), row=row, col=1)
        fig.update_xaxes(title_text="time (s)", row=len(names), col=1)
        fig.update_layout(title="controller states", height=140 + 170 * len(names), margin=dict(l=90, r=20, t=50, b=50))
        out.append(("controller states", f"fig-{study.key}-states", fig))
    return out


# --------------------------------------------------------------------------- static exports (matplotlib)
def study_figures(study, out_dir: Path, colors: dict[str, str] | None = None) -> list[str]:
    """Static PNG copies of the main figures under DIR/figures/ (same colours as the report)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    runs = load_run_list(study, out_dir)
    if not runs:
        return []
    colors = colors or method_colors([study])  # the same colours as the report's
    fig_dir = Path(out_dir) / "figures"
    fig_dir.mkdir(parents=True, exist_ok=True)
    paths: list[str] = []
    first = runs[0].ds
    dofs = _active(first)

    def kw(r: Run) -> dict:
        return dict(color=colors.get(r.method, "#444"), ls=_MPL_DASH[_dash(study, r)], lw=1, label=r.label)

    fig, ax = plt.subplots(figsize=(6.5, 5.5))
    ax.plot(first["eta_ref"].values[:, 1], first["eta_ref"].values[:, 0], "k--", lw=1.0, label="reference")
    for r in runs:
        ax.plot(r.ds["eta"].values[:, 1], r.ds["eta"].values[:, 0], **kw(r))
    ax.set_xlabel("y, east (m)")
    ax.set_ylabel("x, north (m)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_title(f"study {study.key}: horizontal path", fontsize=9)
    ax.legend(fontsize=7)
    fig.tight_layout()
    paths.append(_save(fig, fig_dir / f"{study.key}_path.png"))

    fig, axes = plt.subplots(len(dofs), 1, figsize=(10, 1.6 * len(dofs) + 0.8), sharex=True, squeeze=False)
    for ax, i in zip(axes[:, 0], dofs):
        for r in runs:
            ax.plot(r.ds["time"].values, _error(r.ds, i), **kw(r))
        d = DOF_NAMES[i]
        ax.set_ylabel(f"{_DOF_LABEL[d]} ({_UNIT[d]})", fontsize=8)
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=7, ncol=3)
    axes[-1, 0].set_xlabel("time (s)")
    fig.suptitle(f"study {study.key}: tracking error η − η_d", fontsize=9)
    fig.tight_layout()
    paths.append(_save(fig, fig_dir / f"{study.key}_errors.png"))

    fig, axes = plt.subplots(2, 1, figsize=(10, 5), sharex=True)
    for r in runs:
        lim = _limits(r.ds)
        c, peak, share = thruster_load(r.ds["time"].values, r.ds["u_applied"].values, *(lim[:2] if lim else (None, None)))
        axes[0].plot(c, peak, **kw(r))
        axes[1].plot(c, share, **kw(r))
    axes[0].set_ylabel("peak |u| per window (N)")
    axes[1].set_ylabel("samples at a limit (%)")
    axes[1].set_xlabel("time (s)")
    axes[0].legend(fontsize=7)
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.suptitle(f"study {study.key}: thruster load", fontsize=9)
    fig.tight_layout()
    paths.append(_save(fig, fig_dir / f"{study.key}_thrusters.png"))
    return paths


def _save(fig, path: Path) -> str:
    import matplotlib.pyplot as plt

    fig.savefig(path, dpi=110)
    plt.close(fig)
    return str(path)
