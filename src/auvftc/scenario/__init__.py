"""Scenarios: schema, loader, component registry and the bundled scenario files."""

from __future__ import annotations

from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from .schema import ScenarioModel
from .yamlio import ScenarioError, format_path, line_of, load_yaml_with_lines

__all__ = ["Scenario", "ScenarioError", "load_scenario", "list_scenarios", "scenario_from_text", "scenario_from_data", "simulate"]


@dataclass
class Scenario:
    """A validated scenario: the parsed model, its source text and the line of every key.

    Get one with `load_scenario` (a file or a bundled name) or `scenario_from_text`; change
    parameters with `with_`, which validates the changed scenario at once; run it with
    `auvftc.simulate`. `model` is the `ScenarioModel` (pydantic) of the file, `text` the YAML
    it was read from (saved with every result), `lines` the line of every key (for errors).
    """

    model: ScenarioModel
    file: str
    source: str | None  # the YAML text; None for a scenario made from data (`scenario_from_data`)
    lines: dict = field(default_factory=dict, repr=False)
    folder: str | None = None  # relative file names in the scenario (vehicle, tables) are resolved against it
    data: dict | None = field(default=None, repr=False)  # the mapping it was validated from, without a text

    @property
    def name(self) -> str:
        return self.model.name

    @property
    def text(self) -> str:
        """The scenario as YAML: the text it was read from, or (made from data) that data written out."""
        if self.source is None:
            import yaml

            self.source = yaml.safe_dump(self.data, sort_keys=False, allow_unicode=True)
        return self.source

    def error(self, message: str, path=()) -> ScenarioError:
        return ScenarioError(message, file=self.file, path=tuple(path), line=line_of(self.lines, tuple(path)))

    def with_(self, overrides: dict[str, Any] | None = None, /, **changes: Any) -> "Scenario":
        """A copy with parameters changed by dotted path, validated (and built once) immediately.

        >>> sc = load_scenario("s003_pd")                                     # doctest: +SKIP
        >>> fast = sc.with_({"timing.duration": 10.0, "controller.kp[0]": 40.0})  # doctest: +SKIP
        >>> sc.with_(seed=7)                                                  # doctest: +SKIP

        Keys are paths as in a scenario file (``controller.kp``, ``environment.disturbances[0].start``);
        plain keyword arguments change top-level keys (``name``, ``seed``...). A key whose parent
        does not exist, or a value the schema or the component rejects (a string for a gain, a
        negative duration), raises `ScenarioError` naming the key and the value. A new key may be
        added under an existing mapping (a controller parameter left at its default, say).
        The copy's `text` is the changed YAML, so results record exactly what ran.
        """
        import copy

        import yaml

        from .yamlio import parse_path, set_path

        items = {**(overrides or {}), **changes}
        if not items:
            return self
        data = copy.deepcopy(yaml.safe_load(self.text))
        where = f"{self.name}.with_()"
        for key, value in items.items():
            path = parse_path(key)
            if not path or format_path(path) != key.replace(" ", ""):
                raise ScenarioError(f"not a parameter path (use e.g. 'controller.kp' or 'sensors.suite[0].white_sigma'), got {key!r}", file=where)
            try:
                set_path(data, path, value)
            except KeyError as exc:
                raise ScenarioError(f"no such key in scenario {self.name!r} (missing: {exc.args[0]})", file=where, path=key) from None
        text = yaml.safe_dump(data, sort_keys=False, allow_unicode=True)
        try:
            return scenario_from_text(text, where)
        except ScenarioError as exc:
            key = next((k for k in items if _names(exc.path, parse_path(k))), None)
            if key is None:
                raise ScenarioError(f"{exc.message} (after changing {', '.join(items)})", file=where, path=exc.path) from None
            raise ScenarioError(f"{exc.message} (value {items[key]!r})", file=where, path=key) from None


def _names(error_path: str, key_path: tuple) -> bool:
    """Whether an error at `error_path` is about the value set at `key_path` (or inside it).

    Trailing list indices of the key are ignored: the schema reports an element's error
    on its list (``controller.kp`` for ``controller.kp[0]``).
    """
    while key_path and isinstance(key_path[-1], int):
        key_path = key_path[:-1]
    base = format_path(key_path)
    return bool(base) and (error_path == base or error_path.startswith((base + ".", base + "[")))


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


def scenario_from_text(
    text: str, file: str = "<scenario>", *, check: bool = True, folder: str | None = None, check_memory: bool = True
) -> Scenario:
    """Parse and validate scenario YAML text; with `check`, also build its components once.

    `folder` is where the relative file names in the text are resolved (the scenario
    file's folder; None: the text names no relative files, or they are relative to the
    current directory). With `check` (and `check_memory`), a run whose logs would exceed
    the memory limit (`scenario.build.check_log_size`) is refused before anything is allocated.
    """
    data, lines = load_yaml_with_lines(text, file)
    if not isinstance(data, dict):
        raise ScenarioError("a scenario file must be a mapping of keys to values", file=file, line=1)
    stub = Scenario(ScenarioModel.model_construct(), file, text, lines, folder)
    try:
        model = ScenarioModel.model_validate(data)
    except ValidationError as exc:
        from .build import pydantic_error

        raise pydantic_error(exc, stub) from None
    sc = Scenario(model, file, text, lines, folder)
    if check:
        from .build import build, check_log_size

        built = build(sc)
        if check_memory:
            check_log_size(sc, built.nominal.m)
    return sc


def scenario_from_data(data: dict, file: str = "<scenario>", *, folder: str | None = None) -> Scenario:
    """Validate scenario data (a mapping, as a scenario file would parse to) without a YAML text.

    For programs that make many scenarios from numbers (campaigns): no text is written and
    parsed back; errors name `file` and the key (no line numbers). Components are not built
    here (`scenario.build` does, and reports what it rejects). `Scenario.text` writes the
    data out when something asks for it.
    """
    if not isinstance(data, dict):
        raise ScenarioError("a scenario must be a mapping of keys to values", file=file)
    stub = Scenario(ScenarioModel.model_construct(), file, None, {}, folder, data)
    try:
        model = ScenarioModel.model_validate(data)
    except ValidationError as exc:
        from .build import pydantic_error

        raise pydantic_error(exc, stub) from None
    return Scenario(model, file, None, {}, folder, data)


def load_scenario(path_or_name: str | Path) -> Scenario:
    """Load a scenario file, or a bundled scenario by name (``auvftc list scenarios``).

    ``tuned/<name>`` loads the bundled scenario <name> with the gains tuned by its study's
    bundled tuning spec (``auvftc tune``; not listed by `list_scenarios`).
    """
    p = Path(path_or_name)
    if p.suffix in (".yaml", ".yml") or p.exists():
        if not p.is_file():
            raise ScenarioError("no such scenario file" if not p.exists() else "not a file", file=str(p))
        try:
            text = p.read_text()
        except (OSError, UnicodeDecodeError) as exc:
            raise ScenarioError(f"cannot read the file: {exc}", file=str(p)) from None
        return scenario_from_text(text, str(p), folder=str(p.resolve().parent))
    res = _bundled_dir() / f"{path_or_name}.yaml"
    if not res.is_file():
        raise ScenarioError(
            f"unknown scenario {str(path_or_name)!r}; bundled scenarios: {', '.join(list_scenarios()) or '(none)'}"
        )
    return scenario_from_text(res.read_text(), f"{path_or_name}.yaml", folder=str(res.parent))


def simulate(scenario, *, progress=None):
    """Run a `Scenario` and compute its metrics: a `auvftc.simulation.Result`.

    A list of scenarios that share a structure is simulated as one batch along the leading
    axis (`auvftc.scenario.batch`): the Result's arrays and metrics then have the batch
    axis first, and row i equals the single run of scenario i. `progress`, if given, is
    called with the completed fraction (0–1) during the run.
    """
    if isinstance(scenario, (list, tuple)):
        from .batch import build_batch

        return build_batch(list(scenario)).run(progress=progress)
    from .build import build

    return build(scenario).run(progress=progress)
