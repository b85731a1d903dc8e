"""Scenarios: schema, loader, component registry and the bundled scenario files."""

from __future__ import annotations

from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from .schema import ScenarioModel
from .yamlio import ScenarioError, line_of, load_yaml_with_lines

__all__ = ["Scenario", "ScenarioError", "load_scenario", "list_scenarios", "scenario_from_text"]


@dataclass
class Scenario:
    """A validated scenario: the parsed model, its source text and the line of every key."""

    model: ScenarioModel
    file: str
    text: str
    lines: dict = field(default_factory=dict, repr=False)

    @property
    def name(self) -> str:
        return self.model.name

    def error(self, message: str, path=()) -> ScenarioError:
        return ScenarioError(message, file=self.file, path=tuple(path), line=line_of(self.lines, tuple(path)))


def _bundled_dir():
    return resources.files(__name__) / "bundled"


def list_scenarios() -> dict[str, str]:
    """Bundled scenario names with their one-line descriptions."""
    import yaml

    out = {}
    for p in sorted(_bundled_dir().iterdir(), key=lambda p: p.name):
        if p.name.endswith(".yaml"):
            data = yaml.safe_load(p.read_text()) or {}
            out[p.name[:-5]] = str(data.get("description", "")).strip().splitlines()[0] if data.get("description") else ""
    return out


def scenario_from_text(text: str, file: str = "<scenario>", *, check: bool = True) -> Scenario:
    """Parse and validate scenario YAML text; with `check`, also build its components once."""
    data, lines = load_yaml_with_lines(text, file)
    if not isinstance(data, dict):
        raise ScenarioError("a scenario file must be a mapping of keys to values", file=file, line=1)
    stub = Scenario(ScenarioModel.model_construct(), file, text, lines)
    try:
        model = ScenarioModel.model_validate(data)
    except ValidationError as exc:
        from .build import pydantic_error

        raise pydantic_error(exc, stub) from None
    sc = Scenario(model, file, text, lines)
    if check:
        from .build import build

        build(sc)
    return sc


def load_scenario(path_or_name: str | Path) -> Scenario:
    """Load a scenario file, or a bundled scenario by name (``auvftc list scenarios``).

    ``tuned/<name>`` loads the bundled scenario <name> with the gains tuned by its study's
    bundled tuning spec (``auvftc tune``; not listed by `list_scenarios`).
    """
    p = Path(path_or_name)
    if p.suffix in (".yaml", ".yml") or p.exists():
        if not p.is_file():
            raise ScenarioError("no such scenario file", file=str(p))
        return scenario_from_text(p.read_text(), str(p))
    res = _bundled_dir() / f"{path_or_name}.yaml"
    if not res.is_file():
        raise ScenarioError(
            f"unknown scenario {str(path_or_name)!r}; bundled scenarios: {', '.join(list_scenarios()) or '(none)'}"
        )
    return scenario_from_text(res.read_text(), f"{path_or_name}.yaml")
