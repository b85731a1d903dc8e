"""Campaign specification: a base scenario, randomised or swept parameters, methods, N, seed.

A campaign file (YAML, validated; loading it never executes code)::

    name: c002_faults
    base: s002_proposed_faults          # bundled scenario name or path
    methods:                            # label -> overrides of the base scenario,
      proposed: {}                      #   or the name/path of a whole other scenario
      traditional: {controller: {type: ntsmc, reaching: exponential}}
    parameters:                         # path in the scenario -> distribution
      actuators.faults[0].magnitude: uniform(0.1, 0.5)
      actuators.faults[0].onset: choice([20, 40, 60])
      environment.current.w_mean: normal(-0.8, 0.1)
    runs: 100                           # N (ignored with `grid`)
    seed: 1
    batch_size: 8
    timeseries: false                   # also store compressed time series per batch

or, instead of `parameters` and `runs`, a `grid` of lists whose Cartesian product is
swept. Distributions: ``uniform(a, b)``, ``loguniform(a, b)``, ``normal(mean, std)``,
``integers(a, b)`` (inclusive), ``choice([v1, v2, ...])``.

Paired comparison: run i draws its parameter values and its scenario seed from its own
generator ``default_rng(SeedSequence(seed, spawn_key=(i,)))`` (the i-th child of
``SeedSequence(seed).spawn(N)``, made without spawning the others) — independent of
batching, executor and N — and every method uses the same draws for run i. Draws and
grid points are made per run when a batch needs them, so a large N costs nothing at
load time; N and the grid size are bounded by `MAX_RUNS`.

Relative file names (``base:``, a method given as a scenario file) are resolved against
the campaign file's folder, and the relative file names inside a scenario (its vehicle
file, tables) against that scenario file's folder, so a campaign runs the same from any
working directory and on any worker.
"""

from __future__ import annotations

import ast
import copy
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from ..scenario.yamlio import ScenarioError, format_path, line_of, load_yaml_with_lines, parse_path, set_path  # noqa: F401

__all__ = ["CampaignSpec", "Campaign", "load_campaign", "Distribution", "parse_distribution", "set_path", "MAX_RUNS"]

MAX_RUNS = 10**6  # runs of one campaign (or grid points): beyond this the folder alone is unmanageable

_DIST_RE = re.compile(r"^\s*(uniform|loguniform|normal|integers|choice)\s*\((.*)\)\s*$", re.S)


@dataclass(frozen=True)
class Distribution:
    kind: str
    args: tuple

    def draw(self, rng: np.random.Generator):
        k, a = self.kind, self.args
        if k == "uniform":
            return float(rng.uniform(a[0], a[1]))
        if k == "loguniform":
            return float(np.exp(rng.uniform(np.log(a[0]), np.log(a[1]))))
        if k == "normal":
            return float(rng.normal(a[0], a[1]))
        if k == "integers":
            return int(rng.integers(a[0], a[1], endpoint=True))
        values = a[0]
        return values[int(rng.integers(len(values)))]

    def __str__(self) -> str:
        return f"{self.kind}({', '.join(map(repr, self.args))})"


def parse_distribution(text: str) -> Distribution:
    """Parse ``uniform(0.3, 0.9)`` and friends; arguments are literals only (ast.literal_eval)."""
    m = _DIST_RE.match(str(text))
    if not m:
        raise ValueError(f"not a distribution: {text!r}; use uniform(a, b), loguniform(a, b), normal(m, s), integers(a, b) or choice([...])")
    kind, inner = m.group(1), m.group(2)
    try:
        args = ast.literal_eval(f"({inner},)")
    except (ValueError, SyntaxError):
        raise ValueError(f"{kind}: arguments must be numbers (or a list for choice), got {inner!r}") from None
    if kind == "choice":
        if len(args) != 1 or not isinstance(args[0], (list, tuple)) or not args[0]:
            raise ValueError(f"choice: needs one non-empty list, got {inner!r}")
        bad = [x for x in args[0] if isinstance(x, float) and not math.isfinite(x)]
        if bad:
            raise ValueError(f"choice: values must be finite, got {bad[0]}")
        return Distribution(kind, (list(args[0]),))
    if len(args) != 2 or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in args):
        raise ValueError(f"{kind}: needs two numbers, got {inner!r}")
    a, b = args
    if not all(math.isfinite(x) for x in args):
        raise ValueError(f"{kind}: arguments must be finite, got ({a}, {b})")
    if kind == "integers" and not all(isinstance(x, int) and abs(x) < 2**62 for x in args):
        raise ValueError(f"integers: needs two integers (below 2**62 in size), got ({a}, {b})")
    if kind == "uniform" and not math.isfinite(float(b) - float(a)):
        raise ValueError(f"uniform: the range ({a}, {b}) is too wide to draw from (b − a overflows)")
    if kind == "normal" and not math.isfinite(abs(float(a)) + 40.0 * float(b)):
        raise ValueError(f"normal: ({a}, {b}) is too wide: draws could overflow to infinity")
    if kind in ("uniform", "integers") and not a <= b:
        raise ValueError(f"{kind}: lower bound {a} is above upper bound {b}")
    if kind == "loguniform" and not 0 < a <= b:
        raise ValueError(f"loguniform: needs 0 < a ≤ b, got ({a}, {b})")
    if kind == "normal" and b < 0:
        raise ValueError(f"normal: standard deviation must be ≥ 0, got {b}")
    return Distribution(kind, (a, b))


class CampaignSpec(BaseModel):
    model_config = ConfigDict(extra="forbid")
    name: str
    description: str = ""
    base: str
    methods: dict[str, dict[str, Any] | str] = Field(min_length=1)
    parameters: dict[str, str] = Field(default_factory=dict)
    grid: dict[str, list[Any]] | None = None
    runs: int = Field(default=10, ge=1, le=MAX_RUNS)
    seed: int = Field(default=0, ge=0)
    batch_size: int = Field(default=8, ge=1)
    timeseries: bool = False

    @field_validator("methods")
    @classmethod
    def _labels(cls, v):
        for label, ov in v.items():
            if not isinstance(ov, (dict, str)):
                raise ValueError(f"{label}: give overrides of the base (a mapping, {{}} for the base as is) or a scenario name")
        return v

    @model_validator(mode="after")
    def _grid_xor_random(self):
        if self.grid is not None and self.parameters:
            raise ValueError("grid: give either randomised parameters or a grid, not both")
        if self.grid is not None:
            n = 1
            for k, vals in self.grid.items():
                if not vals:
                    raise ValueError(f"grid: {k} has no values")
                bad = [x for x in vals if isinstance(x, float) and not math.isfinite(x)]
                if bad:
                    raise ValueError(f"grid: {k}: values must be finite, got {bad[0]}")
                n *= len(vals)
            if n > MAX_RUNS:
                raise ValueError(f"grid: {n} grid points, above the limit of {MAX_RUNS} runs per campaign")
        return self


def _merge(a: dict, b: dict) -> dict:
    """`a` overridden by `b`, key by key; a component whose ``type`` changes is replaced whole."""
    out = copy.deepcopy(a)
    for k, v in b.items():
        old = out.get(k)
        same_kind = isinstance(v, dict) and isinstance(old, dict) and v.get("type", old.get("type")) == old.get("type")
        out[k] = _merge(old, v) if same_kind else copy.deepcopy(v)
    return out


@dataclass
class Campaign:
    """A loaded campaign: the spec, the base scenario data and per-method scenario data."""

    spec: CampaignSpec
    file: str
    text: str
    base_data: dict
    method_data: dict[str, dict]
    distributions: dict[tuple, Distribution]
    sources: dict[str, str] = field(default_factory=dict)  # every file read to make the rows -> its text

    @property
    def n_runs(self) -> int:
        if self.spec.grid is not None:
            n = 1
            for v in self.spec.grid.values():
                n *= len(v)
            return n
        return self.spec.runs

    @property
    def fixed_keys(self) -> list[str]:
        """The randomised keys that fix a batch's structure: a parameter that its component does
        not declare per run (`auvftc.parameters.PerRun`), or a structural setting. With any,
        every run is simulated as a batch of one (same rows, slower)."""
        from ..scenario.build import varies_per_run

        keys = list(self.spec.parameters) + list(self.spec.grid or {})
        return [k for k in keys if not all(varies_per_run(d, parse_path(k)) for d in self.method_data.values())]

    def run_parameters(self, i: int) -> tuple[dict[str, Any], int]:
        """Parameter values of run i and its scenario seed (the same for every method)."""
        if not 0 <= i < self.n_runs:
            raise IndexError(f"run {i} is not in 0..{self.n_runs - 1}")
        rng = np.random.default_rng(np.random.SeedSequence(self.spec.seed, spawn_key=(i,)))
        values: dict[str, Any] = {}
        if self.spec.grid is not None:
            rest = i  # grid point i of the Cartesian product, last key fastest (itertools.product order)
            for key in reversed(list(self.spec.grid)):
                vals = self.spec.grid[key]
                rest, j = divmod(rest, len(vals))
                values[key] = vals[j]
            values = dict(reversed(values.items()))
        else:
            for key in sorted(self.spec.parameters):
                values[key] = self.distributions[parse_path(key)].draw(rng)
        seed = int(rng.integers(0, 2**31 - 1))
        return values, seed

    def scenario_data(self, method: str, i: int) -> dict:
        data = copy.deepcopy(self.method_data[method])
        values, seed = self.run_parameters(i)
        for key, val in values.items():
            set_path(data, parse_path(key), val)
        data["seed"] = seed
        data["name"] = f"{self.spec.name}-{method}-{i:05d}"
        return data


def _scenario_ref(value: str, folder: Path) -> str:
    """A scenario named in a campaign file: a bundled name as is, a file name relative to `folder`."""
    p = Path(value)
    if p.is_absolute():
        return value
    cand = folder / p
    if p.suffix in (".yaml", ".yml") or "/" in value or cand.exists():
        return str(cand)
    return value


def _referenced_files(data: dict) -> list[str]:
    """Files a scenario's data reads when built: a vehicle file and disturbance tables."""
    out = []
    veh = data.get("vehicle")
    name = veh.get("name") if isinstance(veh, dict) else veh
    if isinstance(name, str) and Path(name).suffix in (".yaml", ".yml"):
        out.append(name)
    for d in (data.get("environment") or {}).get("disturbances") or []:
        if isinstance(d, dict) and isinstance(d.get("path"), str):
            out.append(d["path"])
    return out


def _scenario_data(sc) -> dict:
    """The data of a loaded scenario with its relative file names resolved against its folder."""
    import yaml

    from ..scenario.build import resolve_paths

    data = yaml.load(sc.text, Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))
    return resolve_paths(data, sc.folder) if sc.folder is not None else data


def load_campaign(path: str | Path, *, check_memory: bool = True, batch_size: int | None = None,
                  runs: int | None = None, seed: int | None = None) -> Campaign:
    """Load and validate a campaign file (errors name the key and the file line).

    With `check_memory`, a batch whose logs would exceed the memory limit
    (`scenario.build.check_log_size`, for `batch_size` runs, default the spec's) is
    refused here. `runs` and `seed` override the file's (``campaign run --runs/--seed``);
    the campaign's `text` is then the changed spec, so what is recorded is what ran.
    """
    import yaml

    from ..scenario import load_scenario, scenario_from_data
    from ..scenario.build import build
    from ..scenario.build import check_log_size, resolve_paths

    path = Path(path)
    if not path.is_file():
        res = Path(__file__).parent / "bundled" / f"{path}.yaml"
        if path.exists() or not res.is_file():
            raise ScenarioError("not a file" if path.exists() else "no such campaign file (or bundled campaign)", file=str(path))
        path = res
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as exc:
        raise ScenarioError(f"cannot read the file: {exc}", file=str(path)) from None
    data, lines = load_yaml_with_lines(text, str(path))
    folder = path.resolve().parent

    def err(msg, loc=()):
        return ScenarioError(msg, file=str(path), path=tuple(loc), line=line_of(lines, tuple(loc)))

    if not isinstance(data, dict):
        raise err("a campaign file must be a mapping")
    if runs is not None or seed is not None:
        if runs is not None and data.get("grid") is not None:
            raise err("--runs applies to randomised campaigns; this one is a grid", ("grid",))
        changed = {k: v for k, v in (("runs", runs), ("seed", seed)) if v is not None}
        data = {**data, **changed}
        note = " ".join(f"--{k} {v}" for k, v in changed.items())
        text = f"# {path} with {note} (auvftc campaign run)\n" + yaml.safe_dump(data, sort_keys=False, allow_unicode=True)
    try:
        spec = CampaignSpec.model_validate(data)
    except ValidationError as exc:
        e = exc.errors()[0]
        msg = {"extra_forbidden": "unknown key", "missing": "missing required key"}.get(e["type"], e["msg"])
        if e["type"] not in ("extra_forbidden", "missing") and "input" in e and not isinstance(e["input"], (dict, list)) and "got " not in msg:
            msg += f" (got {e['input']!r})"
        loc = tuple(p for p in e["loc"] if not (isinstance(p, str) and "[" in p))
        raise err(msg.removeprefix("Value error, "), loc) from None
    sources = {str(path.resolve()): text}
    from ..storage import safe_name

    seen: dict[str, str] = {}
    for label in spec.methods:  # method labels name time-series files
        other = seen.setdefault(safe_name(label), label)
        if other != label:
            raise err(f"labels {other!r} and {label!r} give the same file name {safe_name(label)!r}; rename one", ("methods", label))

    def scenario(ref: str, loc: tuple, what: str):
        try:
            sc = load_scenario(_scenario_ref(ref, folder))
        except ScenarioError as exc:
            raise err(f"{what}: {exc}", loc) from None
        sources[sc.file] = sc.text  # an absolute path (resolved against this file's folder), or a bundled name
        return sc

    base_sc = scenario(spec.base, ("base",), "base scenario")
    base_data = _scenario_data(base_sc)
    dists: dict[tuple, Distribution] = {}
    for key, text_d in spec.parameters.items():
        try:
            dists[parse_path(key)] = parse_distribution(text_d)
        except ValueError as exc:
            raise err(str(exc), ("parameters", key)) from None
    method_data = {}
    for label, overrides in spec.methods.items():
        if isinstance(overrides, str):
            mdata = _scenario_data(scenario(overrides, ("methods", label), f"method {label!r}"))
        else:
            mdata = _merge(base_data, resolve_paths(overrides, folder))
        method_data[label] = mdata
        # every randomised path must exist in every method's scenario
        for key in list(spec.parameters) + list(spec.grid or {}):
            try:
                set_path(copy.deepcopy(mdata), parse_path(key), 0)
            except KeyError as exc:
                raise err(f"no such scenario key {exc.args[0]!r} in method {label!r}", ("parameters" if key in spec.parameters else "grid", key)) from None
        try:
            build(scenario_from_data(mdata, f"{path}#methods.{label}"))
        except ScenarioError as exc:
            raise err(f"method {label!r}: {exc.message if exc.path == '' else exc.path + ': ' + exc.message}", ("methods", label)) from None
        for f in _referenced_files(mdata):
            try:
                sources[str(Path(f).resolve())] = Path(f).read_text()
            except (OSError, UnicodeDecodeError):
                pass  # a missing file was reported by the build above, or is not read by this scenario
    camp = Campaign(spec, str(path), text, base_data, method_data, dists, sources)
    # draw run 0 once so that impossible values (e.g. a negative magnitude) surface now
    for label in spec.methods:
        try:
            sc = scenario_from_data(camp.scenario_data(label, 0), f"{path}#run0.{label}")
            built = build(sc)
        except ScenarioError as exc:
            raise err(f"run 0 of method {label!r} is invalid: {exc.path + ': ' if exc.path else ''}{exc.message}", ("parameters",)) from None
        if check_memory:
            n = min(batch_size or spec.batch_size, camp.n_runs)
            try:
                check_log_size(sc, built.nominal.m, batch=n, record="all" if spec.timeseries else "metrics")
            except ScenarioError as exc:
                raise err(f"method {label!r}, a batch of {n} runs: {exc.path}: {exc.message}", ("batch_size",)) from None
    return camp
