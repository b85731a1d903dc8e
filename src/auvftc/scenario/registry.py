"""Component registry: the names a scenario may use for each kind of component.

A component is a plain class with explicit, typed constructor parameters. The
scenario schema for its parameters is derived from that signature (pydantic,
unknown keys rejected), so a component never needs a second hand-written schema.
The constructor parameters a class declares in ``context`` (parts of
`auvftc.contracts.BuildContext`: the nominal vehicle, the control period, a random
stream) are supplied by the builder, never read from the file; every class is checked
against its kind's contract (`auvftc.contracts`) when it is registered.

Installed packages add components through the entry-point group ``auvftc.components``
(`ENTRY_POINT_GROUP`): an entry point named ``<kind>.<name>`` whose value is the class,
e.g. in the package's ``pyproject.toml``::

    [project.entry-points."auvftc.components"]
    "controller.my_smc" = "my_package.control:MySMC"
    "vehicle.my_rov" = "my_package:MY_ROV_YAML"        # a path to a vehicle YAML file

They are loaded when this module is imported, checked against the contract of their kind
(`auvftc.contracts`), and then usable by name exactly like the built-in ones. A plug-in that fails to import, breaks its contract or reuses a taken name
is not registered; the reason is kept in `PLUGIN_ERRORS` and shown by
``auvftc list components`` and by any scenario that names it. Scenario files still never
execute code: only installed, registered names resolve.
"""

from __future__ import annotations

import inspect
import re
import typing
from dataclasses import dataclass
from importlib import metadata
from typing import Any

from pydantic import BaseModel, ConfigDict, create_model

from ..contracts import CONTEXT_FIELDS, ContractError, check_contract, context_of
from ..parameters import per_run_declarations

__all__ = [
    "Registry", "REGISTRIES", "register", "ENTRY_POINT_GROUP", "PLUGIN_ERRORS", "PLUGIN_VEHICLES", "ParamInfo",
    "load_plugins",
]

ENTRY_POINT_GROUP = "auvftc.components"

#: Entry points that could not be registered: entry-point name -> one-line reason.
PLUGIN_ERRORS: dict[str, str] = {}
#: Vehicles from plug-ins: name -> (path of the vehicle YAML file, distribution name).
PLUGIN_VEHICLES: dict[str, tuple[str, str]] = {}


@dataclass(frozen=True)
class ParamInfo:
    """One constructor parameter as a scenario sees it."""

    name: str
    type: str
    default: Any  # `REQUIRED` when the scenario must give it
    unit: str
    per_run: bool  # may differ between the runs of one batch (a campaign may randomise it)
    doc: str


REQUIRED = object()

# units as docstrings write them in parentheses, e.g. "(m/s)", "(N m)", "(rad)", "(1/s)"
_UNIT = re.compile(r"\(([^()]*?(?:\b(?:m|s|rad|N|kg|Hz|deg|W)\b|°|m/s|1/s)[^()]*?)\)")


def _param_docs(cls) -> dict[str, str]:
    """Parameter descriptions from a numpydoc ``Parameters`` section: name -> text."""
    doc = inspect.getdoc(cls) or ""
    m = re.search(r"^Parameters\n-+\n(.*?)(?:^\S.*\n-+\n|\Z)", doc, re.S | re.M)
    if not m:
        return {}
    out: dict[str, str] = {}
    current: list[str] = []
    for line in m.group(1).splitlines():
        if line and not line.startswith(" "):
            names = line.split(":")[0]
            current = [n.strip() for n in names.split(",") if n.strip()]
            for n in current:
                out[n] = ""
        elif line.strip():
            for n in current:
                out[n] = (out[n] + " " + line.strip()).strip()
    return out


@dataclass
class Entry:
    name: str
    cls: type
    params: type[BaseModel]
    summary: str
    origin: str = "auvftc"  # the distribution that registered it
    context: tuple[str, ...] = ()  # the BuildContext fields passed to the constructor

    def param_info(self) -> list[ParamInfo]:
        """Every scenario parameter: type, default, unit (from the docstring), per-run, description."""
        docs = _param_docs(self.cls)
        per_run_names = per_run_declarations(self.cls.__init__ if isinstance(self.cls, type) else self.cls)
        out = []
        for pname, field in self.params.model_fields.items():
            ann = field.annotation
            tname = getattr(ann, "__name__", None) if isinstance(ann, type) else None
            tname = tname or str(ann).replace("typing.", "")
            text = docs.get(pname, "")
            unit = _UNIT.search(text)
            per_run = pname in per_run_names  # declared with the parameter (auvftc.parameters.PerRun)
            default = REQUIRED if field.is_required() else field.default
            first = re.split(r"(?<=\.)\s", text, maxsplit=1)[0] if text else ""
            out.append(ParamInfo(pname, tname, default, unit.group(1) if unit else "", per_run, first))
        return out


class Registry:
    """Named classes of one component kind (``controller``, ``reference``, ...)."""

    def __init__(self, kind: str):
        self.kind = kind
        self._entries: dict[str, Entry] = {}

    def add(self, name: str, cls, origin: str = "auvftc", context: tuple[str, ...] | None = None) -> None:
        """Register a class (schema from ``__init__``) or a factory function (from its signature).

        A class declares its build context in its ``context`` attribute; a factory function
        gets it here. Raises `ContractError` if the class breaks its kind's contract or a
        declared context part is not a parameter of the constructor.
        """
        if isinstance(cls, type):
            check_contract(self.kind, cls)
        ctx = context_of(cls) if context is None else tuple(context)
        fn = cls.__init__ if isinstance(cls, type) else cls
        sig = inspect.signature(fn)
        absent = [c for c in ctx if c not in sig.parameters]
        if absent:
            raise ContractError(f"{self.kind} {getattr(cls, '__qualname__', cls)} declares context {', '.join(absent)} "
                                "but its constructor has no such parameter")
        hints = typing.get_type_hints(fn)
        fields: dict[str, Any] = {}
        for pname, p in sig.parameters.items():
            if pname == "self" or pname in ctx or p.kind in (p.VAR_POSITIONAL, p.VAR_KEYWORD):
                continue
            if pname in CONTEXT_FIELDS and p.default is inspect.Parameter.empty:
                raise ContractError(f"{self.kind} {getattr(cls, '__qualname__', cls)}: required parameter {pname!r} is a "
                                    f"build-context name; declare it in context = (...) to receive it")
            ann = hints.get(pname, Any)
            fields[pname] = (ann, ... if p.default is inspect.Parameter.empty else p.default)
        model = create_model(
            f"{name}_{self.kind}_params", __config__=ConfigDict(extra="forbid", arbitrary_types_allowed=True), **fields
        )
        doc = (inspect.getdoc(cls) or "").strip().splitlines()
        self._entries[name] = Entry(name, cls, model, doc[0] if doc else "", origin, ctx)

    def names(self) -> list[str]:
        return sorted(self._entries)

    def entry(self, name: str) -> Entry:
        if name not in self._entries:
            raise KeyError(name)
        return self._entries[name]

    def __contains__(self, name: str) -> bool:
        return name in self._entries

    def validate(self, name: str, params: dict[str, Any]) -> dict[str, Any]:
        """Validated constructor keyword arguments; raises `ValidationError` (pydantic)."""
        model = self.entry(name).params.model_validate(params)
        return {k: getattr(model, k) for k in type(model).model_fields}


REGISTRIES: dict[str, Registry] = {}


def register(kind: str, name: str, context: tuple[str, ...] | None = None):
    """Register a class under `name` for component `kind`: ``register("controller", "pd")(PDController)``."""

    def deco(cls):
        REGISTRIES.setdefault(kind, Registry(kind)).add(name, cls, context=context)
        return cls

    return deco


def _populate() -> None:
    from .. import environment as env
    from .. import faults, filters
    from ..controllers import PDController
    from ..controllers.ismc import ESOIntegralSMC
    from ..controllers.ntsmc import AdaptiveNTSMC
    from ..controllers.fixed_time import FixedTimeFTSMC
    from ..observers.fteso import AdaptiveFiniteTimeESO
    from ..observers.eso import AdaptiveMIMOESO
    from ..observers.difference import BackwardDifference
    from ..controllers.rnn_smc import RNNIntegralSMC, RNNModelInversionSMC
    from ..observers.high_gain import HighGainObserver
    from ..observers.sliding_mode import AdaptiveSlidingModeObserver, SlidingModeObserver
    from ..observers.terminal_smo import TerminalSlidingModeObserver
    from ..references import FigureEight, HydrothermalSurvey, Line, SetPoint, Sinusoid, Waypoints
    from ..sensors import Sensor
    from ..vehicle import uncertainty

    table = {
        "reference": {
            "set_point": SetPoint,
            "sinusoid": Sinusoid,
            "figure_eight": FigureEight,
            "line": Line,
            "waypoints": Waypoints,
            "hydrothermal_survey": HydrothermalSurvey,
        },
        "controller": {"pd": PDController, "ntsmc": AdaptiveNTSMC, "fixed_time_smc": FixedTimeFTSMC, "eso_ismc": ESOIntegralSMC,
                       "rnn_smc": RNNModelInversionSMC, "rnn_ismc": RNNIntegralSMC},
        "observer": {"backward_difference": BackwardDifference, "fteso": AdaptiveFiniteTimeESO, "mimo_eso": AdaptiveMIMOESO,
                     "smo": SlidingModeObserver, "asmo": AdaptiveSlidingModeObserver,
                     "high_gain": HighGainObserver, "terminal_smo": TerminalSlidingModeObserver},
        "current": {"constant": env.ConstantCurrent, "gauss_markov": env.GaussMarkovCurrent},
        "disturbance": {
            "sinusoid": env.SinusoidalDisturbance,
            "pulse": env.PulseDisturbance,
            "plume": env.PlumeDisturbance,
            "table": env.TabulatedDisturbance,
        },
        "thruster_fault": {
            "loss_of_effectiveness": faults.LossOfEffectiveness,
            "stuck": faults.StuckThruster,
            "bias": faults.ThrusterBias,
            "generalized": faults.GeneralizedActuatorFault,
        },
        "sensor_fault": {
            "gain": faults.SensorGain,
            "bias": faults.SensorBias,
            "freeze": faults.SensorFreeze,
            "dropout": faults.SensorDropout,
        },
        "sensor": {"sensor": Sensor},
        "filter": {
            "wavelet": filters.WaveletDenoiser,
            "moving_average": filters.MovingAverage,
            "low_pass": filters.FirstOrderLowPass,
        },
        "uncertainty": {"scaled": uncertainty.scaled, "lumped": uncertainty.lumped, "randomized": uncertainty.randomized},
    }
    # factory functions state their build context here (classes declare theirs in `context`)
    function_context = {uncertainty.scaled: ("vehicle",), uncertainty.lumped: ("vehicle",), uncertainty.randomized: ("vehicle", "rng")}
    for kind, entries in table.items():
        REGISTRIES.setdefault(kind, Registry(kind))
        for name, cls in entries.items():
            register(kind, name, context=function_context.get(cls))(cls)


def _distribution(ep) -> str:
    dist = getattr(ep, "dist", None)
    return getattr(dist, "name", None) or ep.value.split(":")[0].split(".")[0]


def load_plugins(entry_points=None) -> None:
    """Register the components of installed packages (entry-point group `ENTRY_POINT_GROUP`).

    `entry_points` (for tests) replaces the installed ones. Each failure is recorded in
    `PLUGIN_ERRORS` under the entry point's name; the others still register.
    """
    from pathlib import Path

    eps = metadata.entry_points(group=ENTRY_POINT_GROUP) if entry_points is None else entry_points
    for ep in eps:
        kind, _, name = ep.name.partition(".")
        where = f"entry point {ep.name!r} ({ep.value})"
        if not name or (kind not in REGISTRIES and kind != "vehicle"):
            kinds = ", ".join(sorted([*REGISTRIES, "vehicle"]))
            PLUGIN_ERRORS[ep.name] = f"{where}: the name must be <kind>.<name> with kind one of {kinds}"
            continue
        if (kind == "vehicle" and name in PLUGIN_VEHICLES) or (kind != "vehicle" and name in REGISTRIES[kind]):
            PLUGIN_ERRORS[ep.name] = f"{where}: {kind} {name!r} is already registered"
            continue
        try:
            obj = ep.load()
        except Exception as exc:  # a broken plug-in must not break the toolkit
            PLUGIN_ERRORS[ep.name] = f"{where}: cannot be loaded: {type(exc).__name__}: {exc}"
            continue
        if kind == "vehicle":
            path = Path(str(obj))
            if not path.is_file():
                PLUGIN_ERRORS[ep.name] = f"{where}: must name the path of a vehicle YAML file, got {obj!r}"
                continue
            PLUGIN_VEHICLES[name] = (str(path), _distribution(ep))
            continue
        try:
            REGISTRIES[kind].add(name, obj, origin=_distribution(ep))
        except Exception as exc:
            PLUGIN_ERRORS[ep.name] = f"{where}: {exc}"


_populate()
load_plugins()
