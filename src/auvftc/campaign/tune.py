"""Equal-budget gain tuning of several methods on one campaign (Optuna).

A tuning spec (YAML, validated; loading it never executes code)::

    name: t003_pulse
    description: "..."
    campaign: c003_pulse            # optional: its randomised parameters and seed are the defaults
    parameters:                     # path in the scenario -> distribution (as in campaigns)
      environment.disturbances[0].force[0]: uniform(0.0, 20.0)
    runs: 8                         # tuning runs per trial: the same paired draws for every trial and method
    draw_seed: 2003                 # seed of the tuning draws (default: the campaign's seed)
    holdout: {runs: 16, seed: 92003}  # fresh draws for the paper-vs-tuned evaluation
    methods:
      ismc:
        scenario: s003_ismc         # the method's scenario (bundled name or file)
        overrides: {timing: {duration: 100.0}}   # applied while tuning only (e.g. a shorter run)
        gains:                      # path -> search range
          controller.k1: {low: 0.1, high: 10.0, log: true}
          controller.kp: {low: 0.3, high: 3.0, log: true, scale: true}  # a factor on the current value(s)
    objectives:                     # campaign statistics of per-run metrics (summed if a list)
      - {metric: [rms_x, rms_y], stat: median, direction: minimize}
    max_divergence: 0.0             # constraint: largest admissible fraction of diverged runs
    trials: 12                      # per method (equal budget)
    sampler: tpe                    # tpe | cmaes; NSGA-II whenever there is more than one objective
    startup_trials: 4               # random trials before the model-based sampler starts
    seed: 0

**Equal budget.** Every method has its own Optuna study with exactly `trials` complete
trials, and every trial of every method is evaluated on the same `runs` draws (run i's
parameter values and scenario seed come from ``SeedSequence(draw_seed).spawn(runs)[i]``,
`campaign.spec`). Trial 0 of every method is its start point (the scenario's own gains,
factor 1 for ``scale`` gains).

**One batch per trial.** A trial is a one-method campaign (`campaign.spec.Campaign`) run
as one batch by `campaign.runner.run_batch`: its runs are simulated together. The
trials of one round (one per method) run in parallel on local processes or on a Dask
cluster (`scheduler`).

**Determinism and resume.** The sampler of trial n of method j is created afresh with
the seed ``SeedSequence([seed, j, n])``, where n counts that method's complete trials.
A model-based sampler's proposal depends only on the study's complete trials and its
seed, so the same spec gives the same trials and the same best, and a study killed and
continued with `resume` (the interrupted trial is marked failed and not counted) ends
with the same complete trials as an uninterrupted one. (CMA-ES also mixes the Optuna
trial number into its seed, so with ``sampler: cmaes`` a resumed study after a kill in
mid-trial may differ from an uninterrupted one.)

**Statistics.** Per trial: the divergence rate (fraction of runs not ``ok``) and, for
each objective, the statistic (median, mean, p95, max) of the per-run metric over the
runs that did not diverge (inf when none completed: the worst value). A trial whose
divergence rate exceeds `max_divergence` is infeasible (a constraint TPE and NSGA-II
sample with; CMA-ES ignores it while sampling, the choice of the best still does not).
Best per method: the feasible trial with the best value (single objective), or the
member of the feasible Pareto front with the smallest Σ_i f_i / |f_i(start)| (several).
"""

from __future__ import annotations

import copy
import hashlib
import json
import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Literal

import numpy as np
import pandas as pd
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from ..scenario.yamlio import ScenarioError, format_path, line_of, load_yaml_with_lines, parse_path
from .spec import Campaign, CampaignSpec, Distribution, _merge, parse_distribution, set_path

__all__ = ["TuneSpec", "Tuning", "load_tuning", "tune", "list_tunings", "trial_statistics"]

_STATS = {
    "median": np.median,
    "mean": np.mean,
    "p95": lambda x: np.percentile(x, 95),
    "max": np.max,
}
_PER_DOF = ("rms", "mate", "max_abs", "iae", "ise", "itae", "itse", "settling", "est_vel_rms", "est_dist_rms",
            "ft_peak", "ft_iae", "ft_est_rms")
_SCALAR = ("settling_all", "energy", "chattering", "est_vel_settling", "est_vel_rms_early", "ft_recovery",
           "saturated_fraction", "fdi_false_alarm", "fdi_delay", "fdi_missed")
_DOFS = ("x", "y", "z", "phi", "theta", "psi")


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid")


class GainSpec(_Strict):
    """Search range of one gain: [low, high], log scale, or a factor on the current value(s) (`scale`)."""

    low: float
    high: float
    log: bool = False
    scale: bool = False

    @model_validator(mode="after")
    def _range(self):
        if not self.low < self.high:
            raise ValueError(f"the range needs low < high, got low = {self.low}, high = {self.high}")
        if self.log and not self.low > 0:
            raise ValueError(f"a log range needs low > 0, got low = {self.low}")
        if self.scale and not self.low <= 1.0 <= self.high:
            raise ValueError(f"a factor range must contain 1 (the start point), got [{self.low}, {self.high}]")
        return self


class TuneMethod(_Strict):
    """A method: its scenario, tuning-only overrides, the gains to tune, and (`also`) other
    scenarios of the same method that get the tuned gains too (e.g. a study's fault-free case)."""

    scenario: str
    overrides: dict[str, Any] = Field(default_factory=dict)
    gains: dict[str, GainSpec] = Field(min_length=1)
    also: list[str] = Field(default_factory=list)


class Objective(_Strict):
    metric: str | list[str]
    stat: Literal["median", "mean", "p95", "max"] = "median"
    direction: Literal["minimize", "maximize"] = "minimize"

    @field_validator("metric")
    @classmethod
    def _known(cls, v):
        for name in [v] if isinstance(v, str) else v:
            base, _, dof = name.rpartition("_")
            if not (name in _SCALAR or (base in _PER_DOF and dof in _DOFS)):
                raise ValueError(f"unknown metric {name!r}; per-DOF metrics are <family>_<dof> with family in "
                                 f"{', '.join(_PER_DOF)} and dof in {', '.join(_DOFS)}; scalar ones: {', '.join(_SCALAR)}")
        if isinstance(v, list) and not v:
            raise ValueError("needs at least one metric name")
        return v

    @property
    def metrics(self) -> list[str]:
        return [self.metric] if isinstance(self.metric, str) else list(self.metric)

    @property
    def label(self) -> str:
        return f"{self.stat}({' + '.join(self.metrics)})"


class Holdout(_Strict):
    runs: int = Field(ge=1)
    seed: int = Field(ge=0)


class TuneSpec(_Strict):
    name: str
    description: str = ""
    campaign: str | None = None
    parameters: dict[str, str] = Field(default_factory=dict)
    runs: int = Field(default=8, ge=1)
    draw_seed: int | None = Field(default=None, ge=0)
    holdout: Holdout
    methods: dict[str, TuneMethod] = Field(min_length=1)
    objectives: list[Objective] = Field(min_length=1)
    max_divergence: float = Field(default=0.0, ge=0.0, le=1.0)
    trials: int = Field(ge=1)
    sampler: Literal["tpe", "cmaes"] = "tpe"
    startup_trials: int = Field(default=4, ge=1)
    seed: int = Field(default=0, ge=0)

    @model_validator(mode="after")
    def _cmaes_single(self):
        if self.sampler == "cmaes" and len(self.objectives) > 1:
            raise ValueError("sampler: CMA-ES optimises one objective; several objectives use NSGA-II (leave sampler as tpe)")
        return self


@dataclass
class Tuning:
    """A loaded tuning spec: the spec, its text and fingerprint, and per method the scenario data."""

    spec: TuneSpec
    file: str
    text: str
    fingerprint: str                    # `study_fingerprint`
    parameters: dict[str, str]
    draw_seed: int
    distributions: dict[tuple, Distribution]
    scenario_data: dict[str, dict]      # the method's scenario as given (the tuned file starts from it)
    tuning_data: dict[str, dict]        # ... with the tuning-only overrides
    start: dict[str, dict[str, float]]  # start point (Optuna parameters) per method
    lines: dict = field(default_factory=dict, repr=False)
    also_data: dict[str, dict[str, dict]] = field(default_factory=dict)  # method -> other scenario stem -> data

    def error(self, msg: str, loc=()) -> ScenarioError:
        return ScenarioError(msg, file=self.file, path=tuple(loc), line=line_of(self.lines, tuple(loc)))

    @property
    def multi(self) -> bool:
        return len(self.spec.objectives) > 1

    def gains_data(self, method: str, params: dict[str, float], *, tuning: bool = True, scenario: dict | None = None) -> dict:
        """The method's scenario data (or `scenario`) with the gains `params` (Optuna parameters) applied."""
        if scenario is not None:
            data = copy.deepcopy(scenario)
        else:
            data = copy.deepcopy(self.tuning_data[method] if tuning else self.scenario_data[method])
        for path_s, g in self.spec.methods[method].gains.items():
            path = parse_path(path_s)
            value = float(params[path_s])
            if g.scale:
                cur = current_value(data, path)
                value = [float(c) * value for c in cur] if isinstance(cur, list) else float(cur) * value
            set_path(data, path, value)
        return data

    def campaign(self, method: str, data: dict, *, holdout: bool = False) -> Campaign:
        """A one-method campaign over the tuning draws (or the held-out ones) for scenario `data`."""
        runs, seed = (self.spec.holdout.runs, self.spec.holdout.seed) if holdout else (self.spec.runs, self.draw_seed)
        cs = CampaignSpec(name=f"{self.spec.name}-{method}{'-holdout' if holdout else ''}", base=str(data.get("name", method)),
                          methods={method: {}}, parameters=self.parameters, runs=runs, seed=seed, batch_size=runs)
        return Campaign(cs, self.file, self.text, data, {method: data}, self.distributions)


def current_value(data: dict, path: tuple):
    """The value at `path` in scenario data, or the component's default when the file leaves it out."""
    from ..scenario.registry import REGISTRIES

    cur: Any = data
    for i, p in enumerate(path):
        try:
            cur = cur[p]
            continue
        except (KeyError, IndexError, TypeError):
            pass
        if i == 1 and isinstance(cur, dict) and "type" in cur and path[0] in REGISTRIES:
            fields = REGISTRIES[path[0]].entry(cur["type"]).params.model_fields
            if p in fields and fields[p].default is not None and not callable(fields[p].default):
                cur = copy.deepcopy(fields[p].default)
                continue
        raise KeyError(format_path(path[: i + 1]))
    return cur


_TUNING_DIR = Path(__file__).parent / "tuning"


def list_tunings() -> list[str]:
    """Bundled tuning spec names."""
    return sorted(p.stem for p in _TUNING_DIR.glob("*.yaml"))


def load_tuning(path: str | Path) -> Tuning:
    """Load and validate a tuning spec (errors name the key and the file line)."""
    import yaml

    from ..scenario import load_scenario, scenario_from_text
    from .spec import load_campaign

    path = Path(path)
    if not path.is_file():
        res = _TUNING_DIR / f"{path}.yaml"
        if not res.is_file():
            raise ScenarioError(f"no such tuning spec file (or bundled tuning spec; bundled: {', '.join(list_tunings())})", file=str(path))
        path = res
    text = path.read_text()
    data, lines = load_yaml_with_lines(text, str(path))
    tun = Tuning(None, str(path), text, "", {}, 0, {}, {}, {}, {}, lines)  # type: ignore[arg-type]
    err = tun.error
    if not isinstance(data, dict):
        raise err("a tuning spec must be a mapping")
    try:
        spec = TuneSpec.model_validate(data)
    except ValidationError as exc:
        from ..scenario.build import pydantic_error

        raise pydantic_error(exc, tun) from None
    tun.spec = spec
    params, draw_seed = {}, spec.draw_seed
    if spec.campaign is not None:
        try:
            camp = load_campaign(spec.campaign)
        except ScenarioError as exc:
            raise err(f"campaign: {exc}", ("campaign",)) from None
        if camp.spec.grid is not None:
            raise err("a tuning campaign needs randomised parameters, not a grid", ("campaign",))
        params.update(camp.spec.parameters)
        draw_seed = camp.spec.seed if draw_seed is None else draw_seed
    params.update(spec.parameters)
    tun.parameters, tun.draw_seed = params, (0 if draw_seed is None else draw_seed)
    if spec.holdout.seed == tun.draw_seed:
        raise err(f"the held-out draws need a seed other than the tuning draws' ({tun.draw_seed})", ("holdout", "seed"))
    for key, text_d in params.items():
        try:
            tun.distributions[parse_path(key)] = parse_distribution(text_d)
        except ValueError as exc:
            raise err(str(exc), ("parameters", key) if key in spec.parameters else ("campaign",)) from None
    for label, m in spec.methods.items():
        try:
            sdata = yaml.safe_load(load_scenario(m.scenario).text)
        except ScenarioError as exc:
            raise err(f"{exc}", ("methods", label, "scenario")) from None
        sdata.pop("tuned", None)
        tun.scenario_data[label] = sdata
        tun.tuning_data[label] = _merge(sdata, m.overrides)
        start = {}
        for path_s, g in m.gains.items():
            loc = ("methods", label, "gains", path_s)
            try:
                cur = current_value(sdata, parse_path(path_s))
            except KeyError as exc:
                raise err(f"no such scenario key {exc.args[0]!r} in {m.scenario} (and no component default)", loc) from None
            if g.scale:
                if not (isinstance(cur, (int, float)) or (isinstance(cur, list) and all(isinstance(c, (int, float)) for c in cur))):
                    raise err(f"scale: the current value must be a number or a list of numbers, got {cur!r}", loc)
                start[path_s] = 1.0
            else:
                if not isinstance(cur, (int, float)) or isinstance(cur, bool):
                    raise err(f"the current value is {cur!r}, not a number; tune a list with scale: true, or one element (key[i])", loc)
                if not g.low <= cur <= g.high:
                    raise err(f"the start point {cur!r} lies outside [low, high] = [{g.low}, {g.high}]", loc)
                start[path_s] = float(cur)
        tun.start[label] = start
        tun.also_data[label] = {}
        for i, other in enumerate(m.also):
            try:
                odata = yaml.safe_load(load_scenario(other).text)
            except ScenarioError as exc:
                raise err(f"{exc}", ("methods", label, "also", i)) from None
            odata.pop("tuned", None)
            for path_s, g in m.gains.items():
                try:
                    ocur = current_value(odata, parse_path(path_s))
                except KeyError as exc:
                    raise err(f"no such scenario key {exc.args[0]!r} in {other}", ("methods", label, "also", i)) from None
                if g.scale and ocur != current_value(sdata, parse_path(path_s)):
                    raise err(f"{path_s}: a factor gain needs the same start value in {other} as in {m.scenario}", ("methods", label, "also", i))
            tun.also_data[label][Path(other).stem] = odata
        for key in params:
            try:
                set_path(copy.deepcopy(tun.tuning_data[label]), parse_path(key), 0)
            except KeyError as exc:
                raise err(f"no such scenario key {exc.args[0]!r} in method {label!r}", ("parameters", key) if key in spec.parameters else ("campaign",)) from None
        # the start point and both corners of the search box must make valid scenarios (run 0's draws)
        corners = {"start point": start,
                   "low corner": {k: g.low for k, g in m.gains.items()}, "high corner": {k: g.high for k, g in m.gains.items()}}
        for what, p in corners.items():
            camp = tun.campaign(label, tun.gains_data(label, p))
            try:
                scenario_from_text(yaml.safe_dump(camp.scenario_data(label, 0), allow_unicode=True), f"{path}#methods.{label}")
            except ScenarioError as exc:
                raise err(f"{what} of the gains gives an invalid scenario: {exc.path + ': ' if exc.path else ''}{exc.message}",
                          ("methods", label)) from None
    tun.fingerprint = study_fingerprint(tun)
    return tun


def study_fingerprint(tun: Tuning) -> str:
    """SHA-256 (16 hex digits) of everything that defines the study's trials: the validated spec
    without its description, `also` lists and trial budget (a longer study extends a shorter one
    trial for trial), the resolved campaign parameters and draw seed, and each method's scenario
    data with its tuning overrides. Comments, layout and a campaign file's unused parts do not count;
    an edited method scenario does."""
    spec = tun.spec.model_dump(mode="json", exclude={"description": True, "trials": True,
                                                     "methods": {m: {"also"} for m in tun.spec.methods}})
    blob = {"spec": spec, "parameters": tun.parameters, "draw_seed": tun.draw_seed, "scenarios": tun.tuning_data}
    return hashlib.sha256(json.dumps(blob, sort_keys=True, default=str).encode()).hexdigest()[:16]


# --------------------------------------------------------------------------
# evaluation
# --------------------------------------------------------------------------


def _evaluate(campaign: Campaign, runs: int) -> pd.DataFrame:
    """Rows of one trial: the campaign's runs as one batch (`campaign.runner.run_batch`)."""
    from .runner import run_batch

    with np.errstate(all="ignore"):  # candidates that diverge overflow on their way out: expected while tuning
        return run_batch(campaign, list(range(runs)))[0]


def trial_statistics(rows: pd.DataFrame, objectives: list[Objective]) -> tuple[list[float], float]:
    """Objective values and divergence rate of a trial's rows (module docstring)."""
    ok = rows[rows["status"] == "ok"]
    values = []
    for obj in objectives:
        missing = [m for m in obj.metrics if f"m_{m}" not in rows.columns]
        if missing:
            have = sorted(c[2:] for c in rows.columns if c.startswith("m_"))
            raise KeyError(f"metric {missing[0]!r} is not computed for this method; it has: {', '.join(have)}")
        x = ok[[f"m_{m}" for m in obj.metrics]].to_numpy(dtype=float).sum(axis=1)
        x = x[~np.isnan(x)]
        worst = np.inf if obj.direction == "minimize" else -np.inf
        values.append(float(_STATS[obj.stat](x)) if len(x) else worst)
    return values, float((rows["status"] != "ok").mean())


class _Executor:
    """Runs the trials of a round: in process (workers=1), on local processes, or on Dask."""

    def __init__(self, scheduler: str | None, workers: int | None, n_methods: int):
        self.client = self.pool = None
        if scheduler:
            from distributed import Client

            self.client = Client(scheduler)
        else:
            n = min(workers or os.cpu_count() or 1, n_methods)
            if n > 1:
                from concurrent.futures import ProcessPoolExecutor

                self.pool = ProcessPoolExecutor(max_workers=n)

    def map(self, jobs: list[tuple[Campaign, int]]) -> list[pd.DataFrame]:
        if self.client is not None:
            return self.client.gather([self.client.submit(_evaluate, c, n, pure=False) for c, n in jobs])
        if self.pool is not None:
            return [f.result() for f in [self.pool.submit(_evaluate, c, n) for c, n in jobs]]
        return [_evaluate(c, n) for c, n in jobs]

    def close(self, cancel: bool = False):
        if self.client is not None:
            self.client.close()
        if self.pool is not None:
            self.pool.shutdown(wait=not cancel, cancel_futures=cancel)


# --------------------------------------------------------------------------
# the studies
# --------------------------------------------------------------------------


def _sampler(tun: Tuning, method_index: int, n: int):
    import optuna

    seed = int(np.random.SeedSequence([tun.spec.seed, method_index, n]).generate_state(1)[0])
    # the divergence constraint is stored on each trial (Trial.set_constraint); TPE and NSGA-II read it
    if tun.multi:
        return optuna.samplers.NSGAIISampler(population_size=max(2, tun.spec.startup_trials), seed=seed)
    if tun.spec.sampler == "cmaes":
        return optuna.samplers.CmaEsSampler(seed=seed, n_startup_trials=tun.spec.startup_trials)
    return optuna.samplers.TPESampler(seed=seed, n_startup_trials=tun.spec.startup_trials)


def _storage(out: Path, storage: str | None):
    import optuna
    from optuna.storages.journal import JournalFileBackend

    if storage:
        return optuna.storages.get_storage(storage), storage
    path = out / "study.journal"
    return optuna.storages.JournalStorage(JournalFileBackend(str(path))), str(path)


def _complete(study) -> list:
    from optuna.trial import TrialState

    return sorted(study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,)), key=lambda t: t.user_attrs["index"])


def _is_better(tun: Tuning, a: list[float], b: list[float] | None) -> bool:
    if b is None:
        return True
    d = tun.spec.objectives[0].direction
    return a[0] < b[0] if d == "minimize" else a[0] > b[0]


def best_trial(tun: Tuning, trials: list):
    """The best feasible trial of one method (module docstring); None if none is feasible."""
    feas = [t for t in trials if t.user_attrs["divergence_rate"] <= tun.spec.max_divergence]
    if not feas:
        return None
    sign = np.array([1.0 if o.direction == "minimize" else -1.0 for o in tun.spec.objectives])
    if not tun.multi:
        return min(feas, key=lambda t: (sign[0] * t.values[0], t.user_attrs["index"]))
    front = pareto_front(tun, feas)
    start = next((t for t in trials if t.user_attrs.get("start")), front[0])
    scale = np.maximum(np.abs(np.asarray(start.values, dtype=float)), 1e-300)
    return min(front, key=lambda t: (float(np.sum(sign * np.asarray(t.values) / scale)), t.user_attrs["index"]))


def pareto_front(tun: Tuning, trials: list) -> list:
    """Non-dominated trials (all objectives as minimised after the direction's sign)."""
    sign = np.array([1.0 if o.direction == "minimize" else -1.0 for o in tun.spec.objectives])
    F = np.array([sign * np.asarray(t.values, dtype=float) for t in trials])
    keep = [i for i in range(len(trials)) if not any(np.all(F[j] <= F[i]) and np.any(F[j] < F[i]) for j in range(len(trials)))]
    return [trials[i] for i in keep]


def tune(
    spec_path: str | Path,
    out: str | Path,
    *,
    resume: bool = False,
    scheduler: str | None = None,
    storage: str | None = None,
    trials: int | None = None,
    workers: int | None = None,
    on_trial: Callable[[str, int, list[float], list[float] | None], None] | None = None,
    holdout: bool = True,
) -> dict:
    """Tune every method of the spec with an equal budget; write the results to `out`.

    Returns a summary (also written as ``summary.json``). ``on_trial(method, index,
    values, best_values)`` is called after every stored trial, and once per method at
    the start with the index of its last trial already stored (−1 for none) and no values.
    """
    import optuna
    from optuna.trial import TrialState

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    tun = load_tuning(spec_path)
    spec = tun.spec
    n_trials = trials if trials is not None else spec.trials
    if n_trials < 1:
        raise ValueError(f"--trials: must be ≥ 1, got {n_trials}")
    out = Path(out)
    existing: list[str] = []
    if storage is not None or (out / "study.journal").exists():  # look before creating anything
        st, st_name = _storage(out, storage)
        existing = [s.study_name for s in optuna.get_all_study_summaries(st) if s.study_name.startswith(f"{spec.name}.")]
    if existing and not resume:
        raise ValueError(f"{st_name}: already holds the study {existing[0]!r}; pass --resume to continue it, or choose another --out")
    out.mkdir(parents=True, exist_ok=True)
    st, st_name = _storage(out, storage)
    (out / "tune.yaml").write_text(tun.text)
    directions = [o.direction for o in spec.objectives]
    studies = {}
    for label in spec.methods:
        name = f"{spec.name}.{label}"
        study = optuna.create_study(study_name=name, storage=st, directions=directions, load_if_exists=True)
        fp = study.user_attrs.get("fingerprint")
        if fp is None:
            study.set_user_attr("fingerprint", tun.fingerprint)
        elif fp != tun.fingerprint:
            raise ValueError(f"--resume: the study {name!r} was started from a different spec (fingerprint {fp}, now {tun.fingerprint})")
        for t in study.get_trials(deepcopy=False, states=(TrialState.RUNNING,)):
            study.tell(t.number, state=TrialState.FAIL)  # killed in mid-trial: not counted, redone
        studies[label] = study
    best: dict[str, list[float] | None] = {}
    for label, study in studies.items():
        done = _complete(study)
        b = best_trial(tun, done) if done else None
        best[label] = list(b.values) if b is not None else None
        if on_trial:
            on_trial(label, len(done) - 1, [], best[label])
    t0 = time.perf_counter()
    ex = _Executor(scheduler, workers, len(spec.methods))
    try:
        while True:
            asked = []
            for j, (label, study) in enumerate(studies.items()):
                n = len(_complete(study))
                if n >= n_trials:
                    continue
                study.sampler = _sampler(tun, j, n)
                if n == 0 and not study.get_trials(deepcopy=False, states=(TrialState.WAITING,)):
                    study.enqueue_trial(tun.start[label], user_attrs={"start": True})
                trial = study.ask()
                params = {k: trial.suggest_float(k, g.low, g.high, log=g.log) for k, g in spec.methods[label].gains.items()}
                trial.set_user_attr("index", n)
                asked.append((label, n, trial, tun.campaign(label, tun.gains_data(label, params))))
            if not asked:
                break
            results = ex.map([(c, spec.runs) for *_, c in asked])
            for (label, n, trial, _), rows in zip(asked, results):
                try:
                    values, div = trial_statistics(rows, spec.objectives)
                except KeyError as exc:
                    raise tun.error(f"{exc.args[0]} (method {label!r})", ("objectives",)) from None
                trial.set_user_attr("divergence_rate", div)
                if tun.multi or spec.sampler != "cmaes":  # CMA-ES has no constraint handling (the best is still feasible)
                    trial.set_constraint("divergence_rate", div - spec.max_divergence)  # feasible when ≤ 0
                trial.set_user_attr("start", bool(trial.user_attrs.get("start", False)))
                studies[label].tell(trial, values if tun.multi else values[0])
                b = best_trial(tun, _complete(studies[label]))
                best[label] = list(b.values) if b is not None else None
                if on_trial:
                    on_trial(label, n, values, best[label])
        first = next(iter(studies.values()))  # the wall time of every session so far (a resumed study adds to it)
        wall = float(first.user_attrs.get("wall_time_s", 0.0)) + time.perf_counter() - t0
        first.set_user_attr("wall_time_s", wall)
        done = {label: _complete(study) for label, study in studies.items()}
        counts = {label: len(v) for label, v in done.items()}
        if len(set(counts.values())) != 1:
            raise RuntimeError(f"equal budget violated: complete trials per method {counts}")
        summary = _write_results(tun, out, studies, done, ex if holdout else None, st_name)
    except BaseException:
        ex.close(cancel=True)
        raise
    ex.close()
    summary.update(wall_time_tuning_s=wall, trials_per_method=counts)
    (out / "summary.json").write_text(json.dumps(summary, indent=2, default=float))
    return summary


# --------------------------------------------------------------------------
# results
# --------------------------------------------------------------------------


def tuned_file_stem(tun: Tuning, method: str) -> str:
    """``<scenario name>``, or ``<scenario name>_<method>`` when several methods tune the same scenario."""
    stems = [Path(m.scenario).stem for m in tun.spec.methods.values()]
    stem = Path(tun.spec.methods[method].scenario).stem
    return stem if stems.count(stem) == 1 else f"{stem}_{method}"


def tuned_scenario(tun: Tuning, method: str, trial, scenario: dict | None = None, trials: int | None = None) -> dict:
    """Scenario data of `method` (or its other scenario `scenario`, see ``also``) with the
    gains of `trial`, recording what produced it."""
    data = tun.gains_data(method, trial.params, tuning=False, scenario=scenario)
    m = tun.spec.methods[method]
    objs = [o.label for o in tun.spec.objectives]
    vals = ", ".join(f"{o} = {v:.6g}" for o, v in zip(objs, trial.values))
    gains = {}
    for k in m.gains:
        cur: Any = data
        for p in parse_path(k):
            cur = cur[p]
        gains[k] = copy.deepcopy(cur)  # its own object: no YAML alias in the written file
    data["name"] = f"{data['name']}_tuned"
    data["description"] = (f"{data.get('description', '')} — gains tuned with an equal budget by `auvftc tune {tun.spec.name}` "
                           f"(trial {trial.user_attrs['index']} of {len(tun.spec.methods)} × {trials or tun.spec.trials}; {vals} on the tuning runs)").strip(" —")
    data["tuned"] = {
        "spec": tun.spec.name,
        "fingerprint": tun.fingerprint,
        "method": method,
        "trial": int(trial.user_attrs["index"]),
        "trials": int(trials or tun.spec.trials),
        "objective": objs,
        "value": [float(v) for v in trial.values],
        "gains": gains,
        "tuning_overrides": copy.deepcopy(m.overrides),
    }
    return data


def _write_results(tun: Tuning, out: Path, studies: dict, done: dict, ex: _Executor | None, storage_name: str) -> dict:
    import yaml

    from ..scenario import scenario_from_text

    spec = tun.spec
    from .tune_report import trials_frame

    frame = trials_frame(tun, done)
    frame.to_csv(out / "trials.csv", index=False)
    tdir = out / "tuned"
    tdir.mkdir(exist_ok=True)
    bests, files = {}, {}
    for label, trials in done.items():
        b = best_trial(tun, trials)
        bests[label] = b
        if b is None:
            continue
        targets = [(tuned_file_stem(tun, label), None)] + list(tun.also_data[label].items())
        for i, (stem, other) in enumerate(targets):
            data = tuned_scenario(tun, label, b, other, trials=len(trials))
            if other is not None:
                data["tuned"]["tuning_overrides"] = {}
                data["tuned"]["applied_from"] = Path(spec.methods[label].scenario).stem
                data["description"] += f"; the gains were tuned on {data['tuned']['applied_from']} and copied here"
            text = f"# written by auvftc tune {spec.name} (spec fingerprint {tun.fingerprint})\n" + yaml.safe_dump(data, sort_keys=False, allow_unicode=True, width=120)
            fname = tdir / f"{stem}.yaml"
            scenario_from_text(text, str(fname))  # what is written must validate
            fname.write_text(text)
            if i == 0:
                files[label] = str(fname)
            else:
                files[f"{label} ({stem})"] = str(fname)
    summary: dict[str, Any] = {
        "spec": spec.name, "fingerprint": tun.fingerprint, "storage": storage_name,
        "objectives": [o.label for o in spec.objectives], "runs_per_trial": spec.runs,
        "methods": {}, "tuned_files": files,
    }
    for label, trials in done.items():
        start = next(t for t in trials if t.user_attrs.get("start"))
        b = bests[label]
        summary["methods"][label] = {
            "start_values": list(start.values), "start_divergence": start.user_attrs["divergence_rate"],
            "best_trial": None if b is None else b.user_attrs["index"],
            "best_values": None if b is None else list(b.values),
            "best_params": None if b is None else dict(b.params),
            "pareto_front": [t.user_attrs["index"] for t in pareto_front(tun, trials)] if tun.multi else None,
        }
    if ex is not None:
        t0 = time.perf_counter()
        ho = holdout_evaluation(tun, bests, ex)
        ho.to_csv(out / "holdout.csv", index=False)
        summary["holdout"] = {"runs": spec.holdout.runs, "seed": spec.holdout.seed, "wall_time_s": time.perf_counter() - t0,
                              "orderings": orderings(tun, ho), "table": ho.to_dict(orient="records")}
    from .tune_report import write_report

    summary["report"] = str(write_report(tun, out, studies, done, summary))
    return summary


def holdout_evaluation(tun: Tuning, bests: dict, ex: _Executor) -> pd.DataFrame:
    """Paper (start) gains vs tuned gains of every method on the held-out draws (one batch each)."""
    jobs, keys = [], []
    for label in tun.spec.methods:
        sets = {"paper": tun.start[label]}
        if bests[label] is not None:
            sets["tuned"] = bests[label].params
        for which, params in sets.items():
            jobs.append((tun.campaign(label, tun.gains_data(label, params), holdout=True), tun.spec.holdout.runs))
            keys.append((label, which))
    rows = []
    for (label, which), df in zip(keys, ex.map(jobs)):
        values, div = trial_statistics(df, tun.spec.objectives)
        row = {"method": label, "gains": which, "divergence_rate": div}
        row.update({o.label: v for o, v in zip(tun.spec.objectives, values)})
        rows.append(row)
    return pd.DataFrame(rows)


def orderings(tun: Tuning, ho: pd.DataFrame) -> dict[str, dict[str, str]]:
    """Per objective: the methods ranked best first under paper gains and under tuned gains."""
    out = {}
    for o in tun.spec.objectives:
        res = {}
        for which in ("paper", "tuned"):
            g = ho[ho["gains"] == which]
            g = g.sort_values(o.label, ascending=o.direction == "minimize", kind="stable")
            res[which] = " < ".join(g["method"]) if o.direction == "minimize" else " > ".join(g["method"])
        res["same"] = res["paper"] == res["tuned"]
        out[o.label] = res
    return out
