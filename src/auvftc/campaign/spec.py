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
generator ``default_rng(SeedSequence(seed).spawn(N)[i])`` — independent of batching and
executor — and every method uses the same draws for run i.
"""

from __future__ import annotations

import ast
import copy
import itertools
import re
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from ..scenario.yamlio import ScenarioError, format_path, line_of, load_yaml_with_lines, parse_path, set_path  # noqa: F401

__all__ = ["CampaignSpec", "Campaign", "load_campaign", "Distribution", "parse_distribution", "set_path"]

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
        return Distribution(kind, (list(args[0]),))
    if len(args) != 2 or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in args):
        raise ValueError(f"{kind}: needs two numbers, got {inner!r}")
    a, b = args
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
    runs: int = Field(default=10, ge=1)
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
            for k, vals in self.grid.items():
                if not vals:
                    raise ValueError(f"grid: {k} has no values")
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

    @property
    def n_runs(self) -> int:
        if self.spec.grid is not None:
            n = 1
            for v in self.spec.grid.values():
                n *= len(v)
            return n
        return self.spec.runs

    @cached_property
    def _run_seeds(self) -> list[np.random.SeedSequence]:
        return np.random.SeedSequence(self.spec.seed).spawn(self.n_runs)

    def run_parameters(self, i: int) -> tuple[dict[str, Any], int]:
        """Parameter values of run i and its scenario seed (the same for every method)."""
        rng = np.random.default_rng(self._run_seeds[i])
        values: dict[str, Any] = {}
        if self.spec.grid is not None:
            keys = list(self.spec.grid)
            combo = list(itertools.product(*(self.spec.grid[k] for k in keys)))[i]
            values = dict(zip(keys, combo))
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


def load_campaign(path: str | Path) -> Campaign:
    """Load and validate a campaign file (errors name the key and the file line)."""
    import yaml

    from ..scenario import load_scenario, scenario_from_text

    path = Path(path)
    if not path.is_file():
        res = Path(__file__).parent / "bundled" / f"{path}.yaml"
        if not res.is_file():
            raise ScenarioError("no such campaign file (or bundled campaign)", file=str(path))
        path = res
    text = path.read_text()
    data, lines = load_yaml_with_lines(text, str(path))

    def err(msg, loc=()):
        return ScenarioError(msg, file=str(path), path=tuple(loc), line=line_of(lines, tuple(loc)))

    if not isinstance(data, dict):
        raise err("a campaign file must be a mapping")
    try:
        spec = CampaignSpec.model_validate(data)
    except ValidationError as exc:
        e = exc.errors()[0]
        msg = {"extra_forbidden": "unknown key", "missing": "missing required key"}.get(e["type"], e["msg"])
        raise err(msg.removeprefix("Value error, "), e["loc"]) from None
    try:
        base_sc = load_scenario(spec.base)
    except ScenarioError as exc:
        raise err(f"base scenario: {exc}", ("base",)) from None
    base_data = yaml.safe_load(base_sc.text)
    dists: dict[tuple, Distribution] = {}
    for key, text_d in spec.parameters.items():
        try:
            dists[parse_path(key)] = parse_distribution(text_d)
        except ValueError as exc:
            raise err(str(exc), ("parameters", key)) from None
    method_data = {}
    for label, overrides in spec.methods.items():
        if isinstance(overrides, str):
            try:
                mdata = yaml.safe_load(load_scenario(overrides).text)
            except ScenarioError as exc:
                raise err(f"method {label!r}: {exc}", ("methods", label)) from None
        else:
            mdata = _merge(base_data, overrides)
        method_data[label] = mdata
        # every randomised path must exist in every method's scenario
        for key in list(spec.parameters) + list(spec.grid or {}):
            try:
                set_path(copy.deepcopy(mdata), parse_path(key), 0)
            except KeyError as exc:
                raise err(f"no such scenario key {exc.args[0]!r} in method {label!r}", ("parameters" if key in spec.parameters else "grid", key)) from None
        try:
            scenario_from_text(yaml.safe_dump(mdata, allow_unicode=True), f"{path}#methods.{label}")
        except ScenarioError as exc:
            raise err(f"method {label!r}: {exc.message if exc.path == '' else exc.path + ': ' + exc.message}", ("methods", label)) from None
    camp = Campaign(spec, str(path), text, base_data, method_data, dists)
    # draw run 0 once so that impossible values (e.g. a negative magnitude) surface now
    for label in spec.methods:
        try:
            scenario_from_text(yaml.safe_dump(camp.scenario_data(label, 0), allow_unicode=True), f"{path}#run0.{label}")
        except ScenarioError as exc:
            raise err(f"run 0 of method {label!r} is invalid: {exc.path + ': ' if exc.path else ''}{exc.message}", ("parameters",)) from None
    return camp
