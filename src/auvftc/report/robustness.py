"""How robust each study's claimed ordering is: paired campaigns over seeds and reconstruction choices.

For every study, `ROBUSTNESS` names

* the random inputs its seeds draw (sensor noise, current), and how many seeds a
  choice is run with (`runs`; `quick_runs` under ``auvftc reproduce --quick``);
* the reconstruction choices the method's documentation flags as uncertain, each
  a labelled alternative to the bundled reading (`Choice`): scenario keys set for
  some or all methods, and/or numbers of the vehicle file changed (a vehicle variant
  is written beside the campaign).

Choices are varied one at a time against the bundled reading ("as bundled"), so a
cell whose verdict changes under one choice names that choice. Each (case, choice)
is a paired campaign (`auvftc.campaign`): every method runs on the same seeds
(``SeedSequence(seed).spawn(runs)``), simulated as one batch per method
(`auvftc.campaign.runner.run_batch`). The campaign folder is an ordinary campaign
output (``campaign.yaml`` + ``batches/batch-00000.parquet``, and ``choice.json`` naming the
case and choice), so
``auvftc campaign summarize`` reads it too. A method whose scenario a choice does
not change is simulated once and its rows are shared.

Per metric cell (a row of the study's table), a run *holds* when the paper's
ordering holds between the methods' values of that run (`ordering_verdict`, a
diverged run or a non-finite value counting as the worst). We report the fraction
of runs that hold with a 95 % Wilson score interval, for the bundled reading alone
(seeds only), for each choice, and pooled over all of them (seeds × choices), and
classify the cell by the majority (more than half the runs hold, fewer than half,
or exactly half) under each choice: *holds under every choice*, *fails under every
choice*, or e.g. "holds as bundled; fails with <choice>", naming the choices under
which the majority verdict differs from the bundled reading's.
"""

from __future__ import annotations

import copy
import hashlib
import json
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

__all__ = [
    "Choice",
    "StudyRobustness",
    "ROBUSTNESS",
    "BUNDLED",
    "wilson_interval",
    "run_verdicts",
    "cell_robustness",
    "plan_campaigns",
    "collect_rows",
    "robustness_tables",
    "quick_scenario_text",
]

BUNDLED = "as bundled"


@dataclass(frozen=True)
class Choice:
    """One labelled alternative reading of a reconstruction.

    `set` maps a scenario key path (``controller.K_p``) to its value, for the methods
    in `methods` (None: every method of the study); `vehicle` maps a path in the
    vehicle file (``thrusters.u_max.value``) to its value, for every method.
    """

    label: str
    why: str
    set: dict[str, Any] = field(default_factory=dict)
    methods: tuple[str, ...] | None = None
    vehicle: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class StudyRobustness:
    """The robustness campaign of one study.

    `randomness` says what the seeds draw; a `deterministic` study (no random input)
    runs one seed per choice, and its bundled reading is the main reproduction's run
    (not simulated again). Otherwise every choice, the bundled reading included, is
    a campaign on the same seeds, so that runs are paired across methods and choices. `quick_duration` (s) shortens every run under ``--quick``; it is
    after every fault onset and event of the study's scenarios. `headline` is the
    paper's main claim in words, for the report's summary.
    """

    study: str
    randomness: str
    runs: int
    quick_runs: int
    seed: int
    quick_duration: float
    choices: tuple[Choice, ...]
    headline: str = ""
    deterministic: bool = False


_C_DC_BUNDLED, _C_DC_ALT = 0.5, 1.2
_TORPEDO_QUAD = [6.769, 87.21, 87.21, 0.0, 13.389, 13.389]  # vehicle file, at C_dc = 0.5
# sway/heave/pitch/yaw quadratic drag are proportional to C_dc; surge (C_D) and roll are not
_TORPEDO_QUAD_ALT = [v * (_C_DC_ALT / _C_DC_BUNDLED) if i in (1, 2, 4, 5) else v for i, v in enumerate(_TORPEDO_QUAD)]

ROBUSTNESS: dict[str, StudyRobustness] = {
    r.study: r
    for r in (
        StudyRobustness(
            study="000",
            headline="the fault degrades tracking but the path is kept, and the velocity estimate settles in about 3 s",
            randomness="the current's Gauss–Markov noise",
            runs=16, quick_runs=3, seed=1000, quick_duration=30.0,
            choices=(
                Choice("current noise: continuous", "the current model's noise reading is not stated: per control step "
                       "(bundled) or a continuous-time white noise", set={"environment.current.noise": "continuous"}),
            ),
        ),
        StudyRobustness(
            study="001",
            headline="the adaptive SMO estimates velocity best early on, the high-gain observer worst, with the least chattering",
            randomness="the current's Gauss–Markov noise",
            runs=6, quick_runs=2, seed=1001, quick_duration=22.0,
            choices=(
                Choice("HGO ε_h = 1", "the high-gain observer's ε_h is not given: 0.05 (bundled, 'high gain') or 1 "
                       "(L1, L2 read as the final gains)", set={"observer.eps_h": 1.0}, methods=("HGO",)),
            ),
        ),
        StudyRobustness(
            study="002",
            headline="the adaptive reaching law beats the exponential one in every error, convergence and consumption cell, with and without faults",
            randomness="sensor noise (DVL, gyro) and the current's Gauss–Markov noise",
            runs=16, quick_runs=3, seed=1002, quick_duration=55.0,
            choices=(
                Choice("σ4 = σ5 = 1e6", "the exponent sign of σ4 = σ5 = 10^±6 is lost: 1e-6 (bundled) or 1e6",
                       set={"controller.sigma4": 1e6, "controller.sigma5": 1e6}),
                Choice("q4 = 1e5", "the exponent sign of q4 = 10^±5 is lost: 1e-5 (bundled) or 1e5",
                       set={"controller.q4": 1e5}),
            ),
        ),
        StudyRobustness(
            study="003",
            headline="MIMO-ESO ISMC has a smaller RMS error than PD in every DOF",
            randomness="position and attitude sensor noise",
            runs=16, quick_runs=3, seed=1003, quick_duration=95.0,
            choices=(
                Choice("K_p,ψ = 0.6", "Table I's K_p,ψ = 0.06 (bundled) gives a lightly damped yaw surface (ζ ≈ 0.1); "
                       "0.6 (ζ ≈ 1.06) may be what was meant",
                       set={"controller.K_p": [0.55, 1.2, 1.5, 0.5, 0.8, 0.6]}, methods=("MIMO-ESO ISMC",)),
            ),
        ),
        StudyRobustness(
            study="004",
            headline="FTFTARSMC is best overall (the paper's Table 3 is compared cell by cell)",
            randomness="nothing (noise-free sensors, deterministic environment): one run per choice",
            runs=1, quick_runs=1, seed=1004, quick_duration=17.0, deterministic=True,
            choices=(
                Choice("limits [1200, 1000, 1000, 150, 600, 600]", "the mapping of the three thruster limits to six "
                       "DOF limits is not given: one thruster per DOF (bundled [600, 500, 500, 150, 150, 150]) or two",
                       vehicle={"thrusters.u_max.value": [1200.0, 1000.0, 1000.0, 150.0, 600.0, 600.0],
                                "thrusters.u_min.value": [-1200.0, -1000.0, -1000.0, -150.0, -600.0, -600.0]}),
                Choice("C_dc = 1.2", "the hull's cross-flow drag coefficient is not given: 0.5 (bundled) or the "
                       "textbook cylinder value 1.2", vehicle={"damping.quadratic.value": _TORPEDO_QUAD_ALT}),
            ),
        ),
    )
}


# --------------------------------------------------------------------------- statistics
def wilson_interval(k: int, n: int, confidence: float = 0.95) -> tuple[float, float] | None:
    """Wilson score interval of a binomial proportion k/n (`scipy.stats.binomtest`); None for n = 0."""
    if n <= 0:
        return None
    from scipy.stats import binomtest

    ci = binomtest(int(k), int(n)).proportion_ci(confidence_level=confidence, method="wilson")
    return float(ci.low), float(ci.high)


def run_verdicts(df, row, methods: dict[str, str], proposed: str) -> list[str]:
    """Per run of a campaign's rows: 'yes' / 'no' / 'n/a' — does the paper's ordering of `row` hold?

    `methods` are the case's method labels (the campaign's); a run whose method
    diverged, or whose metric is missing or non-finite, gives that method the worst
    value. Rows with a `bound` judge the proposed method alone.
    """
    from .studies import ordering_verdict

    col = f"m_{row.key}"
    out = []
    for _, g in df.groupby("run", sort=True):
        vals = {}
        for m in methods:
            r = g[g["method"] == m]
            if r.empty:
                continue
            v = float(r[col].iloc[0]) if col in r and r[col].notna().iloc[0] else math.inf
            if str(r["status"].iloc[0]) != "ok" or not math.isfinite(v):
                v = math.inf
            vals[m] = v * row.scale
        if row.bound is not None:
            vals = {proposed: vals[proposed]} if proposed in vals else {}
        out.append(ordering_verdict(vals, row, nonfinite="worst"))
    return out


def _fraction(verdicts: list[str]) -> dict:
    k = sum(v == "yes" for v in verdicts)
    n = sum(v in ("yes", "no") for v in verdicts)
    ci = wilson_interval(k, n)
    return {"k": k, "n": n, "na": len(verdicts) - n, "p": (k / n) if n else None, "ci": list(ci) if ci else None}


def cell_robustness(per_choice: dict[str, list[str]]) -> dict:
    """Fractions per choice (BUNDLED first), pooled over all, and the classification of one cell."""
    fr = {c: _fraction(v) for c, v in per_choice.items()}
    pooled = _fraction([x for v in per_choice.values() for x in v])
    state = {c: ("holds" if f["p"] > 0.5 else "fails" if f["p"] < 0.5 else "half the runs")
             for c, f in fr.items() if f["p"] is not None}
    hinge: list[str] = []
    if not state:
        verdict = "no runs"
    elif len(set(state.values())) == 1:
        verdict = {"holds": "holds under every choice", "fails": "fails under every choice"}.get(
            next(iter(state.values())), "holds in half the runs under every choice")
    else:
        base = state.get(BUNDLED)
        hinge = [c for c, st in state.items() if c != BUNDLED and st != base]
        if base is None:
            verdict = "; ".join(f"{st} with {c}" for c, st in state.items())
        else:
            verdict = f"{base} as bundled; " + "; ".join(f"{state[c]} with {c}" for c in hinge)
    return {"choices": fr, "pooled": pooled, "verdict": verdict, "hinges_on": hinge}


# --------------------------------------------------------------------------- campaigns
def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9]+", "-", text).strip("-").lower() or "x"


def quick_scenario_text(text: str, duration: float) -> str:
    """A scenario's YAML with its duration shortened (the ``--quick`` runs); the rest unchanged."""
    import yaml

    data = yaml.safe_load(text)
    data["timing"]["duration"] = float(duration)
    data["description"] = f"[quick: {duration:g} s, not the paper's setting] " + str(data.get("description", ""))
    return yaml.safe_dump(data, allow_unicode=True, sort_keys=False)


def _vehicle_variant(name: str, patch: dict[str, Any], folder: Path) -> str:
    """Write the vehicle file `name` with `patch` applied under `folder`; returns its path."""
    import yaml

    from ..campaign.spec import set_path
    from ..scenario.yamlio import parse_path
    from ..vehicle.library import __file__ as lib_init

    src = Path(name) if Path(name).suffix in (".yaml", ".yml") else Path(lib_init).parent / f"{name}.yaml"
    data = yaml.safe_load(src.read_text())
    for path, value in patch.items():
        set_path(data, parse_path(path), value)
    digest = hashlib.sha1(json.dumps(patch, sort_keys=True).encode()).hexdigest()[:8]
    folder.mkdir(parents=True, exist_ok=True)
    out = folder / f"{src.stem}-{digest}.yaml"
    header = f"# {src.stem} with {', '.join(f'{k} = {v}' for k, v in patch.items())} (written by auvftc reproduce)\n"
    out.write_text(header + yaml.safe_dump(data, allow_unicode=True, sort_keys=False))
    return str(out.resolve())


@dataclass
class CampaignPlan:
    """One (case, choice) campaign of a study: where it lives and which method runs it needs."""

    study: str
    case: str
    choice: str
    folder: Path
    methods: list[str]
    runs: int
    task_keys: dict[str, str]  # method -> key of the (shared) simulation task


@dataclass
class Task:
    key: str
    campaign: str  # campaign file
    method: str
    runs: int
    n_steps: int
    label: str


def plan_campaigns(study, rob: StudyRobustness, out_dir: Path, *, quick: bool, runs: int | None,
                   scenario_text) -> tuple[list[CampaignPlan], list[Task]]:
    """Write the campaign files of a study's robustness and return them with the simulations to run.

    `scenario_text(name)` gives a method's scenario YAML (already shortened under
    --quick). A deterministic study's bundled reading is not planned (it is the main
    run). Tasks whose method scenario and seeds are identical are planned once.
    """
    import yaml

    from ..scenario import scenario_from_text

    n = 1 if rob.deterministic else (runs or (rob.quick_runs if quick else rob.runs))
    root = Path(out_dir) / "robustness" / study.key
    plans: list[CampaignPlan] = []
    tasks: dict[str, Task] = {}
    for c in rob.choices:
        if c.label == BUNDLED:
            raise ValueError(f"robustness of study {study.key}: a choice cannot be labelled {BUNDLED!r}")
        for m in c.methods or ():
            if not any(m in case.methods for case in study.cases):
                raise ValueError(f"robustness of study {study.key}: choice {c.label!r} names no method {m!r}")
    for case in study.cases:
        for choice in (None,) + tuple(rob.choices):
            if choice is None and rob.deterministic:
                continue
            label = BUNDLED if choice is None else choice.label
            folder = root / _slug(case.label) / _slug(label)
            sdir = folder / "scenarios"
            sdir.mkdir(parents=True, exist_ok=True)
            method_files = {}
            task_keys = {}
            for method, scen in case.methods.items():
                data = yaml.safe_load(scenario_text(scen))
                if choice is not None and (choice.methods is None or method in choice.methods):
                    from ..campaign.spec import set_path
                    from ..scenario.yamlio import parse_path

                    for path, value in choice.set.items():
                        set_path(data, parse_path(path), copy.deepcopy(value))
                    if choice.vehicle:
                        veh = data["vehicle"] if isinstance(data["vehicle"], dict) else {"name": data["vehicle"]}
                        veh["name"] = _vehicle_variant(veh["name"], choice.vehicle, root / "vehicles")
                        data["vehicle"] = veh
                data["name"] = f"{Path(scen).stem}"
                text = yaml.safe_dump(data, allow_unicode=True, sort_keys=False)
                sc = scenario_from_text(text, str(sdir / f"{_slug(method)}.yaml"))  # validates now, names the file
                p = sdir / f"{_slug(method)}.yaml"
                p.write_text(text)
                method_files[method] = str(p.resolve())
                key = hashlib.sha1((text + f"|{n}|{rob.seed}").encode()).hexdigest()[:16]
                task_keys[method] = key
                m = sc.model
                steps = int(m.timing.duration / m.timing.dt_control * (1 + m.timing.substeps / 4) * (1 + 0.1 * (n - 1)))
                tasks.setdefault(key, Task(key, str((folder / "campaign.yaml").resolve()), method, n, steps,
                                           f"robustness {study.key} [{case.label} | {label}] {method} × {n}"))
            first = next(iter(method_files.values()))
            spec = {
                "name": f"r{study.key}-{_slug(case.label)}-{_slug(label)}",
                "description": f"Study {study.key}, {case.label}: paired robustness campaign, {label}"
                               + (" [quick: shortened runs, not the paper's setting]" if quick else ""),
                "base": first,
                "methods": method_files,
                "runs": n,
                "seed": rob.seed,
                "batch_size": n,
            }
            (folder / "campaign.yaml").write_text(yaml.safe_dump(spec, allow_unicode=True, sort_keys=False))
            (folder / "choice.json").write_text(json.dumps({"study": study.key, "case": case.label, "choice": label,
                                                            "quick": quick, "runs": n, "seed": rob.seed}, indent=1))
            plans.append(CampaignPlan(study.key, case.label, label, folder, list(case.methods), n, task_keys))
    return plans, list(tasks.values())


def run_task(campaign_file: str, method: str, runs: int):
    """Simulate one method of a campaign on runs 0..runs-1 as one batch; returns its rows (DataFrame)."""
    from ..campaign.runner import run_batch
    from ..campaign.spec import load_campaign

    camp = load_campaign(campaign_file)
    camp.spec = camp.spec.model_copy(update={"methods": {method: camp.spec.methods[method]}})
    df, _ = run_batch(camp, list(range(runs)))
    return df


def store_campaign(plan: CampaignPlan, results: dict[str, Any]) -> None:
    """Write a finished campaign's rows (all methods) as its one batch file, like `auvftc campaign run`."""
    import os

    import pandas as pd

    parts = []
    for method in plan.methods:
        df = results[plan.task_keys[method]].copy()
        df["method"] = method
        parts.append(df)
    df = pd.concat(parts, ignore_index=True).sort_values(["run", "method"], ignore_index=True)
    bdir = plan.folder / "batches"
    bdir.mkdir(parents=True, exist_ok=True)
    tmp = bdir / ".batch-00000.parquet.tmp"
    df.to_parquet(tmp, index=False)
    os.replace(tmp, bdir / "batch-00000.parquet")


def collect_rows(out_dir: Path, study_key: str) -> dict[tuple[str, str], Any]:
    """(case label, choice label) → rows of every stored robustness campaign of a study."""
    from ..campaign.runner import load_rows

    out = {}
    for f in sorted((Path(out_dir) / "robustness" / study_key).glob("*/*/choice.json")):
        df = load_rows(f.parent)
        if df.empty:
            continue
        info = json.loads(f.read_text())
        out[(info["case"], info["choice"])] = df
    return out


def main_rows(metrics: dict[str, dict], case) -> Any:
    """The main reproduction's runs of a case as campaign-like rows (one run, index 0)."""
    import pandas as pd

    from .studies import run_key

    rows = []
    for method, scen in case.methods.items():
        m = metrics.get(run_key(scen))
        if m is None:
            continue
        row = {"run": 0, "method": method, "status": str(m.get("status", "ok"))}
        for k, v in m.items():
            try:
                row[f"m_{k}"] = float(v)
            except (TypeError, ValueError):
                pass
        rows.append(row)
    return pd.DataFrame(rows)


def robustness_tables(out_dir: Path, studies, metrics: dict[str, dict]) -> dict:
    """Per study, per cell: fractions of runs in which the paper's ordering holds (see the module doc)."""
    result = {}
    for st in studies:
        rob = ROBUSTNESS.get(st.key)
        if rob is None:
            result[st.key] = {"defined": False}
            continue
        stored = collect_rows(out_dir, st.key)
        if not stored:
            result[st.key] = {"defined": True, "ran": False}
            continue
        cells = []
        labels = [BUNDLED] + [c.label for c in rob.choices]
        n_runs = {}
        for case in st.cases:
            frames = {}
            for label in labels:
                df = stored.get((case.label, label))
                if df is None and label == BUNDLED and rob.deterministic:
                    df = main_rows(metrics, case)  # no random input: the main run is the bundled reading
                if df is not None and not df.empty:
                    frames[label] = df
                    n_runs[label] = int(df["run"].nunique())
            for row in case.rows:
                if not (row.paper or row.order or row.bound is not None):
                    continue
                per_choice = {lab: run_verdicts(df, row, case.methods, st.proposed) for lab, df in frames.items()}
                cells.append({"case": case.label, "label": row.label, "key": row.key, **cell_robustness(per_choice)})
        result[st.key] = {
            "defined": True, "ran": True, "randomness": rob.randomness, "deterministic": rob.deterministic,
            "choices": [{"label": BUNDLED, "why": "the reading the bundled scenarios use"}]
            + [{"label": c.label, "why": c.why} for c in rob.choices],
            "runs": n_runs, "seed": rob.seed, "cells": cells,
        }
    return result
