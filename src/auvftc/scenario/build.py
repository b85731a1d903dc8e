"""From a validated scenario to runnable components, with errors that name the key and line."""

from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

import numpy as np
from pydantic import ValidationError

from .. import metrics as _metrics
from ..references import ReferenceModel
from ..environment import Environment
from ..sensors import CHANNELS, SensorSuite
from ..actuators import Actuators
from ..simulation import DivergenceLimits, Result, Timing, run_loop
from ..vehicle import DOF_NAMES, VehicleModel, load_vehicle
from ..contracts import BuildContext, ContractError, check_instance, declared
from .registry import PLUGIN_ERRORS, REGISTRIES
from ..parameters import per_run_declarations, stack_values
from .yamlio import ScenarioError, format_path, parse_path

__all__ = ["Built", "build", "assemble", "merge_parameters", "NotBatchable", "varies_per_run", "pydantic_error", "compute_metrics", "event_onsets", "log_bytes", "check_log_size", "memory_limit",
           "resolve_file", "resolve_paths", "kept_diagnostics"]

MEMORY_ENV = "AUVFTC_MAX_MEMORY"  # GB; the CLI's --max-memory sets it (also for local campaign workers)
DEFAULT_MEMORY_LIMIT = 8 * 2**30


def memory_limit() -> int:
    """Largest log allocation allowed, in bytes: $AUVFTC_MAX_MEMORY (GB) or 8 GiB."""
    text = os.environ.get(MEMORY_ENV)
    if not text:
        return DEFAULT_MEMORY_LIMIT
    try:
        gb = float(text)
    except ValueError:
        raise ValueError(f"${MEMORY_ENV}: must be a number of GB, got {text!r}") from None
    if not (math.isfinite(gb) and gb > 0):
        raise ValueError(f"${MEMORY_ENV}: must be a positive number of GB, got {text!r}")
    return int(gb * 2**30)


def log_bytes(model, n_thrusters: int, batch: int = 1, record: str = "all") -> tuple[int, int, int]:
    """Estimate of the memory the logs of `batch` runs of `model` take: (bytes, samples, values per sample).

    Samples = duration / dt_control + 1. Values per sample (float64) count the series
    `simulation.run_loop` keeps: with ``record="all"`` η, ν, η_d, η̇_d, τ (6 each), u_cmd and
    u_applied (m each), the environment (9), sensor readings raw and filtered (12 each),
    observer estimates (18) and controller diagnostics (12, an allowance); with
    ``record="metrics"`` η, η_d and u_applied, plus ν, u_cmd, τ, the environment and the
    estimates for observer runs. An upper estimate, made before anything is allocated.
    """
    samples = int(round(model.timing.duration / model.timing.dt_control)) + 1
    m = int(n_thrusters)
    observer = model.observer is not None
    if record == "all":
        values = 30 + 2 * m + 9 + (24 if model.sensors.suite else 0) + (18 if observer else 0) + 12
    else:
        values = 12 + m + ((12 + m + 9 + 18) if observer else 0)
    return samples * int(batch) * values * 8, samples, values


def _human(n: float) -> str:
    for unit in ("bytes", "KiB", "MiB", "GiB", "TiB", "PiB"):
        if n < 1024 or unit == "PiB":
            return f"{n:.0f} {unit}" if unit == "bytes" else f"{n:.1f} {unit}"
        n /= 1024
    return f"{n:.1f} EiB"  # pragma: no cover


def check_log_size(scenario, n_thrusters: int, batch: int = 1, record: str = "all", limit: int | None = None) -> None:
    """Refuse, before allocating, a run (or batch) whose logs would exceed the memory limit."""
    limit = memory_limit() if limit is None else limit
    need, samples, values = log_bytes(scenario.model, n_thrusters, batch, record)
    if need > limit:
        runs = f" × {batch} runs" if batch > 1 else ""
        raise scenario.error(
            f"the logs need about {_human(need)} ({samples} samples{runs} × {values} values × 8 bytes; "
            f"duration {scenario.model.timing.duration:g} s, dt_control {scenario.model.timing.dt_control:g} s), "
            f"above the limit of {_human(limit)}; shorten the run, or raise the limit with --max-memory GB",
            ("timing", "duration"),
        )


def resolve_file(value: str, folder) -> str:
    """A file name relative to `folder` (the folder of the file that names it); names without a
    suffix or a separator (bundled vehicles, scenarios) and absolute paths are returned as they are."""
    p = Path(value)
    if folder is None or p.is_absolute() or not (p.suffix in (".yaml", ".yml", ".csv", ".txt", ".nc") or "/" in value or os.sep in value):
        return value
    return str(Path(folder) / p)


def resolve_paths(data: dict, folder) -> dict:
    """Scenario data (or a partial override of it) with its file names resolved against `folder`:
    the vehicle file and every disturbance's `path`."""
    import copy

    out = copy.deepcopy(data)
    veh = out.get("vehicle")
    if isinstance(veh, str):
        out["vehicle"] = resolve_file(veh, folder)
    elif isinstance(veh, dict) and isinstance(veh.get("name"), str):
        veh["name"] = resolve_file(veh["name"], folder)
    env = out.get("environment")
    if isinstance(env, dict) and isinstance(env.get("disturbances"), list):
        for d in env["disturbances"]:
            if isinstance(d, dict) and isinstance(d.get("path"), str) and not Path(d["path"]).is_absolute():
                d["path"] = str(Path(folder) / d["path"])
    return out

#: the controller diagnostic holding the reference-model output η_R (active DOFs) that
#: ``metrics.tracking_error: reference_model`` measures the error against
REFERENCE_MODEL_DIAGNOSTIC = "eta_R"


def kept_diagnostics(settings) -> tuple[str, ...]:
    """Controller diagnostics the metrics read, logged also with ``record="metrics"``."""
    return (REFERENCE_MODEL_DIAGNOSTIC,) if settings.tracking_error == "reference_model" else ()

_MSG = {
    "extra_forbidden": "unknown key",
    "missing": "missing required key",
}
_PATH_PREFIX = re.compile(r"^([A-Za-z_][A-Za-z_0-9]*(?:\.[A-Za-z_][A-Za-z_0-9]*|\[\d+\])*): (.*)$")


def pydantic_error(exc: ValidationError, scenario, prefix: tuple = ()) -> ScenarioError:
    """The first error of a pydantic ValidationError as a one-line ScenarioError."""
    err = exc.errors()[0]
    loc = prefix + tuple(p for p in err["loc"] if not (isinstance(p, str) and "[" in p))
    msg = _MSG.get(err["type"], err["msg"])
    if msg.startswith("Value error, "):
        msg = msg[len("Value error, "):]
    if err["type"] not in _MSG and "input" in err and not isinstance(err["input"], (dict, list)) and "got " not in msg:
        msg += f" (got {err['input']!r})"
    m = _PATH_PREFIX.match(msg)
    if m:  # a model-level check that names its own key path: from the top, or within its section
        sub = parse_path(m.group(1))
        loc, msg = (prefix + sub if not loc or sub[0] == loc[0] else loc + sub), m.group(2)
    return scenario.error(msg, loc)


@dataclass
class Built:
    """The components of one scenario, ready to run."""

    scenario: Any
    nominal: VehicleModel
    plant: VehicleModel
    controller: Any
    reference: Callable
    actuators: Actuators
    timing: Timing
    limits: DivergenceLimits
    eta0: np.ndarray
    nu0: np.ndarray
    environment: Environment | None = None
    sensors: SensorSuite | None = None
    measurement_filter: Any = None
    feedback: str = "true-state"
    observer: Any = None
    runs: list = None  # the scenarios built together (B of a batch; [scenario] for a single run)

    def __post_init__(self):
        if self.runs is None:
            self.runs = [self.scenario]

    def run(self, progress=None) -> Result:
        m = self.scenario.model
        res = run_loop(
            plant=self.plant,
            controller=self.controller,
            reference=self.reference,
            actuators=self.actuators,
            timing=self.timing,
            eta0=self.eta0,
            nu0=self.nu0,
            environment=self.environment,
            sensors=self.sensors,
            measurement_filter=self.measurement_filter,
            feedback=self.feedback,
            observer=self.observer,
            nominal=self.nominal,
            seed=m.seed,
            limits=self.limits,
            progress=progress,
            keep_diagnostics=kept_diagnostics(m.metrics),
        )
        if self.observer is not None:
            res.attrs["observer"] = m.observer.type
            res.attrs["disturbance_kind"] = str(getattr(self.observer, "disturbance_kind", None))
        res.metrics = compute_metrics(res, m.metrics, onsets=event_onsets(self, m.metrics.fault_events),
                                      u_limits=(self.actuators.thrusters.u_min, self.actuators.thrusters.u_max))
        res.attrs.update(
            scenario=m.name,
            vehicle=self.plant.key,
            controller=m.controller.type,
            feedback=self.feedback,
            seed=m.seed,
            scenario_yaml=self.scenario.text,
            actuators="generalized" if self.actuators.thrusters.generalized else "thrusters",
        )
        return res


def compute_metrics(res: Result, settings, onsets=None, u_limits=None) -> dict[str, Any]:
    """Tracking, effort, (observer runs) estimation and fault-tolerance metrics on the valid span.

    The fault-tolerance metrics (`fault_tolerance_metrics`) are added when the event
    `onsets` (s) or the thrusters' `u_limits` (N) are given.

    Tracking errors always use the true state, whatever the feedback mode, against η_d or
    (``tracking_error: reference_model``) the controller's logged reference-model output
    ``eta_R``. Energy is
    computed from the applied thrust (``energy``) and from the commanded thrust
    (``energy_commanded``), both with the scenario's `integral_rule`; RMS and MATE
    average by its `mean`. With `smoothing_window`, ``settling_all_movavg`` and
    ``first_entry_all_movavg`` judge the error's centered moving average over that
    window (`metrics.moving_average`) against ±tol. The
    estimation errors compare the logged estimates with the logged truth
    (`simulation._estimation_truth`): η̇̂ − η̇, and the disturbance estimate against
    the true quantity of the observer's `disturbance_kind`.
    """
    names = [DOF_NAMES[i] for i in res.dofs]
    e = res.tracking_error(res.diagnostics[REFERENCE_MODEL_DIAGNOSTIC] if settings.tracking_error == "reference_model" else None)
    out = _metrics.summarize(
        res.t, e, res.u_applied, dofs_names=names, t_start=settings.t_start, tol=settings.tol, valid=res.valid,
        u_cmd=res.u_cmd, rule=settings.integral_rule, weighting=settings.mean,
    )
    if settings.smoothing_window is not None:
        smooth = _metrics.moving_average(res.t, e, settings.smoothing_window, valid=res.valid)
        out["settling_all_movavg"] = _metrics.settling_time(res.t, smooth, settings.tol, all_channels=True, valid=res.valid)
        out["first_entry_all_movavg"] = _metrics.first_entry_time(res.t, smooth, settings.tol, all_channels=True, valid=res.valid)
    if "eta_dot" in res.estimates:
        kw = {"t_start": settings.estimation_t_start, "valid": res.valid}
        d = list(res.dofs)
        ev = res.estimates["eta_dot"][..., d] - res.signals["eta_dot"][..., d]
        for name, v in zip(names, np.moveaxis(_metrics.rms(res.t, ev, **kw), -1, 0)):
            out[f"est_vel_rms_{name}"] = v
        win = res.t <= (settings.estimation_t_end if settings.estimation_t_end is not None else np.inf)
        out["est_vel_settling"] = _metrics.settling_time(
            res.t[win], ev[..., win, :], settings.estimation_tol, all_channels=True, valid=res.valid[..., win]
        )
        early = res.t <= settings.estimation_early
        norm = np.linalg.norm(ev, axis=-1, keepdims=True)
        out["est_vel_rms_early"] = _metrics.rms(res.t[early], norm[..., early, :], valid=res.valid[..., early])[..., 0]
        kind = res.attrs.get("disturbance_kind")
        if "disturbance" in res.estimates and kind in res.signals:
            ed = res.estimates["disturbance"] - res.signals[kind]
            for name, v in zip(names, np.moveaxis(_metrics.rms(res.t, ed, **kw), -1, 0)):
                out[f"est_dist_rms_{name}"] = v
    if onsets is not None or u_limits is not None:
        out.update(fault_tolerance_metrics(res, settings, onsets, u_limits, names))
    out["status"] = res.status
    return out


def event_onsets(built: "Built", kinds) -> np.ndarray:
    """Onset times (s) of the events of the given kinds (``metrics.fault_events``): (k,) for a
    single run, (B, k) for a batch."""
    out: list = []
    if "thruster_faults" in kinds:
        out += [f.onset for f in built.actuators.faults]
    if "sensor_faults" in kinds and built.sensors is not None:
        out += [f.onset for f in built.sensors.faults]
    if "disturbances" in kinds and built.environment is not None:
        out += [d.onset for d in built.environment.disturbances if getattr(d, "onset", None) is not None]
    B = len(built.runs)
    cols = [np.broadcast_to(np.asarray(x, dtype=float).reshape(-1), (B,)) for x in out]
    a = np.stack(cols, axis=-1) if cols else np.zeros((B, 0))
    return a[0] if B == 1 and not isinstance(built.plant, list) else a


def fault_tolerance_metrics(res: Result, settings, onsets, u_limits, names) -> dict[str, Any]:
    """Post-fault peak and IAE per DOF, recovery time, saturated fraction, post-fault
    estimation error and detection scores (``metrics.py`` fault-tolerance section,
    ``detection.py``); see ``MetricsSpec`` for the settings.

    `onsets`: a list of onset times (one run) or an array (B, k) padded with NaN (a
    batch); `u_limits`: the thrusters' (u_min, u_max) in N.
    """
    from ..detection import ResidualDetector, residual_from

    out: dict[str, Any] = {}
    if u_limits is not None and res.u_cmd is not None:
        out["saturated_fraction"] = _metrics.saturation_fraction(res.t, res.u_cmd, *u_limits, valid=res.valid)
    a = np.asarray(onsets if onsets is not None else [], dtype=float)
    if a.size == 0:
        a = np.full(res.batch_shape + (1,), np.nan)
    has_events = bool(np.any(np.isfinite(a)))
    e = res.tracking_error()
    win = settings.fault_window
    if has_events:
        kw = {"valid": res.valid}
        for key, fn in (("ft_peak", _metrics.post_fault_peak), ("ft_iae", _metrics.post_fault_iae)):
            for name, v in zip(names, np.moveaxis(fn(res.t, e, a, win, **kw), -1, 0)):
                out[f"{key}_{name}"] = v
        band = np.asarray(settings.recovery_band, dtype=float)
        if band.ndim and band.size != len(names):
            raise ValueError(f"metrics.recovery_band: needs one value or {len(names)} (one per active DOF), got {band.size}")
        out["ft_recovery"] = _metrics.recovery_time(res.t, e, a, band, **kw)
        kind = res.attrs.get("disturbance_kind")
        if "disturbance" in res.estimates and kind in res.signals:
            ed = res.estimates["disturbance"] - res.signals[kind]
            for name, v in zip(names, np.moveaxis(_metrics.post_fault_rms(res.t, ed, a, win, **kw), -1, 0)):
                out[f"ft_est_rms_{name}"] = v
    det = settings.detector
    if det is not None and det.residual in res.estimates:
        detector = ResidualDetector(det.threshold, det.k, tuple(det.calibration) if det.calibration else None, det.hold, det.t_start)
        sc = detector.scores(res.t, residual_from(res.estimates[det.residual]), a, win, valid=res.valid)
        out.update({f"fdi_{k}": v for k, v in sc.items()})
    return out


class NotBatchable(ValueError):
    """The runs of a batch differ in structure (the named key), not only in per-run numbers."""


def _where(path: tuple) -> str:
    return format_path(path) if path else "scenario"


def _equal(a, b) -> bool:
    """Equality of validated parameter values (plain numbers, strings, lists, None; NaN equals NaN)."""
    if type(a) is not type(b):
        return False
    if isinstance(a, float):
        return a == b or (a != a and b != b)
    if isinstance(a, (list, tuple)):
        return len(a) == len(b) and all(_equal(x, y) for x, y in zip(a, b))
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(_equal(a[k], b[k]) for k in a)
    if isinstance(a, np.ndarray):
        return a.shape == b.shape and bool(np.array_equal(a, b, equal_nan=a.dtype.kind in "fc"))
    return bool(a == b)


def merge_parameters(cls, values: list[dict], path: tuple) -> dict:
    """One set of constructor arguments for the B runs' validated `values` of class `cls`.

    A parameter equal in every run is passed as it is; one that differs is stacked along a
    leading batch axis (`auvftc.parameters.stack_values`) if `cls` declares it `PerRun`,
    otherwise the runs cannot share a batch (`NotBatchable` naming the key).
    """
    first = values[0]
    if len(values) == 1:
        return dict(first)
    decls = per_run_declarations(cls.__init__ if isinstance(cls, type) else cls)
    out = {}
    for name, v in first.items():
        vals = [kw[name] for kw in values]
        if all(_equal(v, x) for x in vals[1:]):
            out[name] = v
            continue
        where = _where(path + (name,))
        if name not in decls:
            shown = next(x for x in vals if not _equal(v, x))
            raise NotBatchable(f"{where}: differs between runs ({v!r} vs {shown!r}); "
                               f"{getattr(cls, '__name__', cls)} needs one {name} for the whole batch")
        try:
            out[name] = stack_values(vals, decls[name], where)
        except ValueError as exc:
            raise NotBatchable(str(exc)) from None
    return out


#: where each kind of component sits in a scenario: key path prefix -> kind (a list index follows "[]")
_COMPONENT_AT = {
    ("controller",): "controller", ("observer",): "observer", ("reference",): "reference",
    ("environment", "current"): "current", ("environment", "disturbances", "[]"): "disturbance",
    ("actuators", "faults", "[]"): "thruster_fault", ("sensors", "suite", "[]"): "sensor",
    ("sensors", "faults", "[]"): "sensor_fault", ("sensors", "filter"): "filter",
}
#: scenario keys every run of a batch has of its own, whatever their value
_OWN_PER_RUN = (("seed",), ("name",), ("description",), ("initial",), ("vehicle", "uncertainty"))


def varies_per_run(data: dict, path: tuple) -> bool:
    """May the scenario key `path` (a parsed key path) differ between the runs of one batch?

    True for a run's own keys (seed, initial state, model uncertainty, which each run draws
    itself) and for a component parameter its class declares `PerRun`
    (`auvftc.parameters`), read from the component type named in `data` (the scenario as a
    mapping); False for everything else (structure: timing, limits, types, flags, and
    parameters not declared per run).
    """
    path = tuple(path)
    if any(path[: len(k)] == k for k in _OWN_PER_RUN):
        return True
    if path[:2] == ("reference", "prefilter") and len(path) >= 3:
        return path[2] in per_run_declarations(ReferenceModel.__init__)
    for where, kind in _COMPONENT_AT.items():
        n = len(where)
        if len(path) > n and all(w == p or (w == "[]" and isinstance(p, int)) for w, p in zip(where, path)):
            node = data
            try:
                for p in path[:n]:
                    node = node[p]
            except (KeyError, IndexError, TypeError):
                return False
            name = node.get("type", kind) if isinstance(node, dict) else None
            if name not in REGISTRIES[kind]:
                return False
            entry = REGISTRIES[kind].entry(name)
            fn = entry.cls.__init__ if isinstance(entry.cls, type) else entry.cls
            return path[n] in per_run_declarations(fn)
    return False


def _construct(runs: list, kind: str, specs: list, path: tuple, **context):
    """Build one registered component from the spec of each run; errors name the key path and line.

    `runs` are the B scenarios of a batch (one for a single run) and `specs` their specs of
    this component. Each run's parameters are validated against the schema with its own
    file and lines; the component is then built once (`merge_parameters`). `context` holds
    the `BuildContext` parts this kind of component can have (the nominal vehicle, dt, a
    random stream); the component receives exactly those its class declares.
    """
    reg = REGISTRIES[kind]
    names = [getattr(spec, "type", None) or kind for spec in specs]
    scenario, name = runs[0], names[0]
    if any(n != name for n in names[1:]):
        raise NotBatchable(f"{_where(path + ('type',))}: differs between runs ({name!r} vs {next(n for n in names if n != name)!r})")
    try:
        entry = reg.entry(name)
    except KeyError:
        why = PLUGIN_ERRORS.get(f"{kind}.{name}")
        if why:  # an installed plug-in claims this name but could not be registered
            raise scenario.error(f"{kind.replace('_', ' ')} type {name!r} is not available: {why}", path + ("type",)) from None
        raise scenario.error(f"unknown {kind.replace('_', ' ')} type {name!r}; choose one of: {', '.join(reg.names())}", path + ("type",)) from None
    values = []
    for sc, spec in zip(runs, specs):
        try:
            values.append(reg.validate(name, spec.params))
        except ValidationError as exc:
            raise pydantic_error(exc, sc, path) from None
    kwargs = merge_parameters(entry.cls, values, path)
    ctx = BuildContext(**context)
    inject = {k: getattr(ctx, k) for k in entry.context}
    absent = [k for k, v in inject.items() if v is None]
    if absent:
        raise scenario.error(f"{kind.replace('_', ' ')} {name!r} declares the build context {', '.join(absent)}, "
                             f"which a {kind.replace('_', ' ')} is not given", path + ("type",))
    obj = _call(runs, values, entry.cls, inject, kwargs, path)
    if isinstance(entry.cls, type):
        try:
            check_instance(kind, obj)
        except ContractError as exc:
            raise scenario.error(str(exc), path + ("type",)) from None
    return obj


def _call(runs: list, values: list[dict], cls, inject: dict, kwargs: dict, path: tuple):
    """``cls(**inject, **kwargs)``; a rejected value is reported in the first run that gives it."""
    try:
        return cls(**inject, **kwargs)
    except (ValueError, TypeError) as exc:
        if len(runs) > 1:  # find the run whose value the component refuses, for its file and line
            for sc, kw in zip(runs, values):
                try:
                    cls(**inject, **kw)
                except (ValueError, TypeError) as single:
                    raise _component_error(sc, single, path) from None
        raise _component_error(runs[0], exc, path) from None


def _component_error(scenario, exc: Exception, path: tuple) -> ScenarioError:
    text = str(exc).splitlines()[0]
    m = _PATH_PREFIX.match(text)
    if m:
        sub = parse_path(m.group(1))
        # a component names its own parameter ("kp: ...") or its kind ("controller.kp: ...")
        if sub and isinstance(path[-1 if isinstance(path[-1], str) else -2], str) and sub[0] in (path[0], path[-1]):
            sub = sub[1:]
        return scenario.error(m.group(2), path + sub)
    return scenario.error(text, path)


def _check_onset(runs: list, obj, path: tuple, duration: float) -> None:
    """Reject a fault or event that starts at or after the end of the run (in the first run that does)."""
    onset = getattr(obj, "onset", None)
    if onset is None:
        return
    per_run = np.broadcast_to(np.asarray(onset, dtype=float).reshape(-1), (len(runs),)) if np.ndim(onset) else [float(onset)] * len(runs)
    for sc, t0 in zip(runs, per_run):
        if t0 >= duration:
            key = "start" if hasattr(obj, "start") else "onset"
            raise sc.error(f"starts at {t0:g} s, at or after the end of the run ({duration:g} s)", path + (key,))


def _resolve_path(scenario, params: dict) -> dict:
    """Make a relative `path` parameter relative to the scenario file's folder."""
    folder = getattr(scenario, "folder", None)
    if "path" in params and isinstance(params["path"], str) and folder is not None and not Path(params["path"]).is_absolute():
        params = {**params, "path": str(Path(folder) / params["path"])}
    return params


def build(scenario) -> Built:
    """Components of `scenario` (a `Scenario`); raises `ScenarioError` naming key and line."""
    return assemble([scenario])


def _shared(runs: list, get, path: tuple):
    """A setting that every run of a batch must share (`NotBatchable` naming it if not)."""
    first = get(runs[0].model)
    for sc in runs[1:]:
        if get(sc.model) != first:
            raise NotBatchable(f"{_where(path)}: differs between runs; a batch shares its {_where(path)}")
    return first


def _each(runs: list, get, path: tuple) -> list:
    """The list setting `get` of every run, which must have the same length in each."""
    lists = [list(get(sc.model)) for sc in runs]
    if any(len(x) != len(lists[0]) for x in lists[1:]):
        raise NotBatchable(f"{_where(path)}: has a different number of entries in different runs")
    return [[x[i] for x in lists] for i in range(len(lists[0]))]


def assemble(runs: list) -> Built:
    """The components of B scenarios that share a structure, each built once (B = 1: `build`).

    Settings that fix the structure (vehicle file, timing, limits, feedback, component
    types, list lengths, parameters not declared `PerRun`) must be equal in every run
    (`NotBatchable` names the key otherwise); per-run parameters are stacked along the
    leading batch axis (`merge_parameters`). Each run keeps its own plant (model
    uncertainty drawn from its own seed), initial state and seed.
    """
    scenario, m, B = runs[0], runs[0].model, len(runs)
    vpath = ("vehicle", "name")
    vname = _shared(runs, lambda x: x.vehicle.name, vpath)
    try:
        nominal = load_vehicle(resolve_file(vname, getattr(scenario, "folder", None)))
    except ScenarioError as exc:  # the vehicle file itself is malformed: its own file, line and key
        raise scenario.error(f"in vehicle file {exc}", vpath) from None
    except (ValueError, OSError) as exc:
        raise scenario.error(str(exc), vpath) from None
    plants = []
    for sc in runs:
        seeds = np.random.SeedSequence(sc.model.seed).spawn(2)  # [plant uncertainty, run noise]
        plant = nominal
        if sc.model.vehicle.uncertainty is not None:
            plant = _construct([sc], "uncertainty", [sc.model.vehicle.uncertainty], ("vehicle", "uncertainty"),
                               vehicle=nominal, rng=np.random.default_rng(seeds[0]))
        plants.append(plant)
    if B > 1 and any(p.thrusters is not plants[0].thrusters for p in plants[1:]):
        raise NotBatchable("vehicle.uncertainty: changes the thrusters between runs; a batch shares its thrusters")
    t = _shared(runs, lambda x: x.timing, ("timing",))
    timing = Timing(t.duration, t.dt_control, t.substeps)
    lim = _shared(runs, lambda x: x.limits, ("limits",))
    feedback = _shared(runs, lambda x: x.feedback, ("feedback",))
    eta0s, nu0s = [], []
    for sc in runs:
        eta0 = np.array(sc.model.initial.eta, dtype=float)
        nu0 = np.array(sc.model.initial.body_velocity(), dtype=float)
        for name, x in (("eta", eta0), ("nu" if sc.model.initial.eta_dot is None else "eta_dot", nu0)):
            for i in range(6):
                if i not in nominal.dofs and x[i] != 0:
                    active = ", ".join(DOF_NAMES[d] for d in nominal.dofs)
                    raise sc.error(
                        f"DOF {DOF_NAMES[i]} is not active for vehicle {nominal.key} (active: {active}); set it to 0",
                        ("initial", name, i),
                    )
        if abs(eta0[4]) >= lim.max_pitch:
            raise sc.error("initial pitch is beyond limits.max_pitch", ("initial", "eta", 4))
        eta0s.append(eta0)
        nu0s.append(nu0)
    eta0, nu0 = (eta0s[0], nu0s[0]) if B == 1 else (np.stack(eta0s), np.stack(nu0s))
    models = [sc.model for sc in runs]

    reference = _construct(runs, "reference", [x.reference for x in models], ("reference",))
    if m.reference.prefilter is not None:
        pfs = [x.reference.prefilter for x in models]
        if any(p is None for p in pfs):
            raise NotBatchable("reference.prefilter: present in some runs only")
        values = [{"omega_n": p.omega_n, "zeta": p.zeta, "eta0": list(e)} for p, e in zip(pfs, eta0s)]
        kw = merge_parameters(ReferenceModel, values, ("reference", "prefilter"))
        reference = _call(runs, values, ReferenceModel, {"inner": reference}, kw, ("reference", "prefilter"))
    controller = _construct(runs, "controller", [x.controller for x in models], ("controller",), vehicle=nominal, dt=timing.dt_control)
    settings = _shared(runs, lambda x: x.metrics, ("metrics",))
    if settings.tracking_error == "reference_model" and not declared("controller", controller, "has_reference_model"):
        raise scenario.error(
            f"controller {m.controller.type!r} has no reference model (its tracking error can only be against η_d: use 'desired')",
            ("metrics", "tracking_error"),
        )

    # actuators and their faults
    thruster_faults = []
    for i, specs in enumerate(_each(runs, lambda x: x.actuators.faults, ("actuators", "faults"))):
        path = ("actuators", "faults", i)
        f = _construct(runs, "thruster_fault", specs, path)
        bad = [k for k in f.thrusters if k >= nominal.m]
        if bad:
            raise scenario.error(f"thruster index {bad[0]} does not exist: {nominal.key} has {nominal.m} thrusters (0-based indices 0..{nominal.m - 1})", path + ("thrusters",))
        _check_onset(runs, f, path, timing.duration)
        thruster_faults.append(f)
    saturation = _shared(runs, lambda x: x.actuators.saturation, ("actuators", "saturation"))
    actuators = Actuators(plants[0].thrusters, faults=thruster_faults, saturation=saturation)

    # environment
    environment = None
    has_current = [x.environment.current is not None for x in models]
    if any(h != has_current[0] for h in has_current[1:]):
        raise NotBatchable("environment.current: present in some runs only")
    dist_specs = _each(runs, lambda x: x.environment.disturbances, ("environment", "disturbances"))
    if has_current[0] or dist_specs:
        current = None
        if has_current[0]:
            current = _construct(runs, "current", [x.environment.current for x in models], ("environment", "current"))
        dists = []
        for i, specs in enumerate(dist_specs):
            path = ("environment", "disturbances", i)
            specs = [type(sp).model_validate({"type": sp.type, **_resolve_path(sc, sp.params)}) if sp.type == "table" else sp
                     for sc, sp in zip(runs, specs)]
            d = _construct(runs, "disturbance", specs, path)
            _check_onset(runs, d, path, timing.duration)
            dists.append(d)
        environment = Environment(current, dists)

    # sensors, sensor faults, filter
    sensors = None
    sm = m.sensors
    suite_specs = _each(runs, lambda x: x.sensors.suite, ("sensors", "suite"))
    fault_specs = _each(runs, lambda x: x.sensors.faults, ("sensors", "faults"))
    if suite_specs:
        suite = [_construct(runs, "sensor", specs, ("sensors", "suite", i)) for i, specs in enumerate(suite_specs)]
        sfaults = []
        for i, specs in enumerate(fault_specs):
            path = ("sensors", "faults", i)
            f = _construct(runs, "sensor_fault", specs, path)
            _check_onset(runs, f, path, timing.duration)
            sfaults.append(f)
        try:
            sensors = SensorSuite(suite, sfaults)
        except ValueError as exc:
            raise _component_error(scenario, exc, ("sensors",)) from None
    elif fault_specs:
        raise scenario.error("sensor faults need a sensor suite (sensors.suite is empty)", ("sensors", "faults"))
    mfilter = None
    has_filter = [x.sensors.filter is not None for x in models]
    if any(h != has_filter[0] for h in has_filter[1:]):
        raise NotBatchable("sensors.filter: present in some runs only")
    if sm.filter is not None:
        if sensors is None:
            raise scenario.error("a measurement filter needs a sensor suite (sensors.suite is empty)", ("sensors", "filter"))
        mfilter = _construct(runs, "filter", [x.sensors.filter for x in models], ("sensors", "filter"), dt=timing.dt_control)
    if feedback == "measured":
        if sensors is None:
            raise scenario.error("feedback 'measured' needs a sensor suite (sensors.suite)", ("feedback",))
        need = [CHANNELS[i] for i in nominal.dofs] + [CHANNELS[6 + i] for i in nominal.dofs]
        missing = [c for c in need if not sensors.measured[CHANNELS.index(c)]]
        if missing:
            raise scenario.error(
                f"feedback 'measured' needs every active channel measured; no sensor measures {', '.join(missing)} "
                "(add sensors, or use an observer)",
                ("feedback",),
            )
    observer = None
    if m.observer is not None:
        if feedback != "observer":
            raise scenario.error("an observer is configured but feedback is not 'observer'", ("observer",))
        observer = _construct(runs, "observer", [x.observer for x in models], ("observer",), vehicle=nominal, dt=timing.dt_control)
    if feedback == "observer":
        if observer is None:
            raise scenario.error("feedback 'observer' needs an observer (add an observer section)", ("feedback",))
        if sensors is None:
            raise scenario.error("feedback 'observer' needs a sensor suite measuring the pose (sensors.suite)", ("feedback",))
        need = list(nominal.dofs)
        if declared("observer", observer, "measures") == "state":
            need += [6 + i for i in nominal.dofs]
        missing = [CHANNELS[i] for i in need if not sensors.measured[i]]
        if missing:
            what = "the whole state" if len(need) > nominal.n else "the pose"
            raise scenario.error(f"the observer needs {what} measured; no sensor measures {', '.join(missing)}", ("feedback",))
    limits = DivergenceLimits(lim.max_speed, lim.max_rate, lim.max_position, lim.max_pitch)
    return Built(
        scenario, nominal, plants[0] if B == 1 else plants, controller, reference, actuators, timing, limits, eta0, nu0,
        environment, sensors, mfilter, feedback, observer, runs=list(runs),
    )
