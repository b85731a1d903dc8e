"""The closed loop of docs/concepts/data-flow.md: reference → feedback → controller → actuators → plant.

One control period of length dt_control, for k = 0 … N−1 (t_k = k·dt_control), runs these
phases in order (`PHASES`, one method each of `_Loop`):

1. reference: the sample r(t_k) = (η_d, η̇_d, η̈_d);
2. sense: the sensors measure y_k = [η, ν] from the plant state (if there are sensors);
3. filter: the measurement filter filters y_k (if there is one);
4. observe: the controller's feedback — the true state η, ν (``true-state``), the filtered
   measurement (``measured``) or the observer's estimates (``observer``);
5. control: u_cmd = controller.step(t_k, feedback, r(t_k)) (the controller advances its own states);
6. actuate: u_applied = actuators(t_k, u_cmd) (saturation, then thruster faults), τ = B u_applied;
7. log: sample k of the state, reference, commands and forces;
8. integrate: the plant (true vehicle) is integrated with `substeps` fixed RK4 steps of
   dt_plant = dt_control / substeps, with τ, τ_d and the current held over the period;
9. check: the runs that left their bounds in this period are marked diverged.

At the last sample t_N only phases 1–7 run.

Runs are batched along a leading axis (a single run is a batch of one, reported
with batch shape ``()``). After every period each run is checked for divergence
(`auvftc.divergence.Divergence`): non-finite state, a linear speed or angular rate beyond
the configured bound, a position beyond its bound or |θ| too close to ±90° (where J(η) is
singular); a non-finite controller command is checked in the control phase. A
diverged run is frozen from then on; its status becomes ``"diverged"`` with the
time and the reason, and its `valid` mask ends at its last good sample.
"""

from __future__ import annotations

import math
import time as _time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, NamedTuple

import numpy as np

from .actuators import Actuators, ThrusterConfig  # noqa: F401  (Actuators re-exported for callers of run_loop)
from .contracts import Controller, declared  # noqa: F401  (Controller: the contract, re-exported)
from .divergence import Divergence, DivergenceLimits
from .rotations import body_to_inertial, jacobian_inverse
from .vehicle.kernel import plant_params, rk4_steps
from .vehicle.model import DOF_NAMES, VehicleModel

__all__ = [
    "Feedback",
    "Timing",
    "Divergence",
    "DivergenceLimits",
    "Actuators",
    "Result",
    "run_loop",
]


class Feedback(NamedTuple):
    """What a controller sees, each (..., 6) in full 6-DOF coordinates.

    ``true-state``: the plant's η, ν and η̇ = J(η)ν. ``measured``: the (filtered)
    sensor outputs, η̇ = J(η_m)ν_m. ``observer``: η is the measured pose, η̇ the
    observer's estimate and ν = J⁻¹(η)η̇; `disturbance` is the observer's estimate
    (active DOFs, see `observers.base`) and `estimate` the full `Estimate`.
    """

    eta: np.ndarray
    nu: np.ndarray
    eta_dot: np.ndarray
    disturbance: np.ndarray | None = None
    estimate: Any = None


@dataclass(frozen=True)
class Timing:
    """Duration, controller period and RK4 substeps per period (dt_plant = dt_control / substeps)."""

    duration: float
    dt_control: float
    substeps: int = 1

    def __post_init__(self):
        if not (self.duration > 0 and self.dt_control > 0 and self.substeps >= 1):
            raise ValueError(f"timing: need duration > 0, dt_control > 0, substeps ≥ 1, got {self}")
        if self.dt_control > self.duration:
            raise ValueError(f"timing: dt_control ({self.dt_control}) exceeds duration ({self.duration})")

    @property
    def dt_plant(self) -> float:
        return self.dt_control / self.substeps

    @property
    def n_steps(self) -> int:
        """Number of control periods N (the last sample is at N·dt_control ≈ duration)."""
        return int(math.floor(self.duration / self.dt_control + 1e-9))


@dataclass
class Result:
    """Time series of one run or a batch of runs (arrays are (..., T, n), time second to last).

    `status` and `reason` are per run (arrays of the batch shape); `valid` (..., T)
    marks samples before divergence; `t_diverged` is NaN for runs that did not diverge.
    A result recorded with ``record="metrics"`` (see `run_loop`) has None for the series
    the metrics do not read.
    """

    t: np.ndarray
    eta: np.ndarray
    nu: np.ndarray
    eta_ref: np.ndarray
    eta_dot_ref: np.ndarray
    u_cmd: np.ndarray
    u_applied: np.ndarray
    tau: np.ndarray
    valid: np.ndarray
    status: np.ndarray
    reason: np.ndarray
    t_diverged: np.ndarray
    dofs: tuple[int, ...]
    thruster_names: tuple[str, ...]
    estimates: dict[str, np.ndarray] = field(default_factory=dict)
    diagnostics: dict[str, np.ndarray] = field(default_factory=dict)
    signals: dict[str, np.ndarray] = field(default_factory=dict)
    metrics: dict[str, Any] = field(default_factory=dict)
    attrs: dict[str, Any] = field(default_factory=dict)
    wall_time: float = float("nan")

    @property
    def batch_shape(self) -> tuple[int, ...]:
        return self.status.shape

    @property
    def ok(self) -> bool:
        return bool(np.all(self.status == "ok"))

    def tracking_error(self, reference: np.ndarray | None = None) -> np.ndarray:
        """e = η − η_d on the active DOFs (..., T, n), angles wrapped to [−π, π).

        `reference` (..., T, n) on the active DOFs replaces η_d, e.g. the reference-model
        output η_R a controller tracks (its ``eta_R`` diagnostic).
        """
        from .rotations import wrap_angle

        if reference is not None:
            e = np.moveaxis(self.eta[..., list(self.dofs)], -2, 0) - np.moveaxis(np.asarray(reference, dtype=float), -2, 0)
        else:
            # computed in the logs' memory order (time first) and returned as a (..., T, n) view
            e = np.moveaxis(self.eta, -2, 0) - np.moveaxis(self.eta_ref, -2, 0)
            e = e[..., list(self.dofs)] if len(self.dofs) < 6 else e
        ang = [i for i, d in enumerate(self.dofs) if d >= 3]
        if ang:
            e[..., ang] = wrap_angle(e[..., ang])
        return np.moveaxis(e, 0, -2)

    def to_xarray(self):
        """An `xarray.Dataset` with dims (*batch, time, channel), following the CF conventions.

        Every series has ``long_name`` and (where known) ``units`` (`auvftc.units`); its channel
        axis is a named coordinate: ``dof`` (x … psi), ``dof_active`` (the active DOFs),
        ``state`` (η then ν: x … psi, u … r), ``axis`` (north, east, down) or ``thruster``.
        Global attributes: ``Conventions``, ``title``, ``source`` (package version),
        ``history`` (time and command), the scenario's name, seed and YAML, and the git commit
        of the source tree when it is a git checkout.
        """
        import xarray as xr

        from .units import AXIS_NAMES, STATE_NAMES, series_metadata

        missing = [name for name in _CORE_LOGS if getattr(self, name) is None]
        if missing:
            raise ValueError(f"this result was recorded with record='metrics': no time series of {', '.join(missing)}")

        batch_dims = tuple(f"run{i}" if i else "run" for i in range(len(self.batch_shape)))
        td = batch_dims + ("time",)
        active = [DOF_NAMES[i] for i in self.dofs]
        meta_kw = {
            "active_dofs": active,
            "thruster_names": self.thruster_names,
            "generalized_thrusters": self.attrs.get("actuators") == "generalized",
            "disturbance_kind": self.attrs.get("disturbance_kind"),
        }
        coords = {
            "time": ("time", self.t, {"units": "s", "long_name": "time since the start of the run", "axis": "T"}),
            "dof": ("dof", list(DOF_NAMES), {"long_name": "degree of freedom (generalised coordinate)"}),
            "thruster": ("thruster", list(self.thruster_names), {"long_name": "thruster"}),
        }
        optional_coords = {
            "dof_active": ("dof_active", active, {"long_name": "active degree of freedom"}),
            "state": ("state", list(STATE_NAMES), {"long_name": "state channel: pose η then body velocity ν"}),
            "axis": ("axis", list(AXIS_NAMES), {"long_name": "earth-frame axis (NED)"}),
        }
        data = {}
        for name in _CORE_LOGS:
            dim, attrs = series_metadata("core", name, getattr(self, name).shape[-1], **meta_kw)
            data[name] = (td + (dim,), getattr(self, name), attrs)
        data["valid"] = (td, self.valid, {"long_name": "sample taken before the run diverged", "units": "1",
                                          "flag_values": [0, 1], "flag_meanings": "after_divergence valid"})
        data["status"] = (batch_dims, self.status.astype(str), {"long_name": "run status (ok or diverged)"})
        data["reason"] = (batch_dims, self.reason.astype(str), {"long_name": "why the run diverged (empty if it did not)"})
        data["t_diverged"] = (batch_dims, self.t_diverged, {"units": "s", "long_name": "time of divergence (NaN if none)"})
        for group, store in (("est", self.estimates), ("diag", self.diagnostics), ("sig", self.signals)):
            for k, v in store.items():
                v = np.asarray(v)
                n_extra = v.ndim - len(td)
                dim, attrs = series_metadata(group, k, v.shape[-1] if n_extra else None, **meta_kw)
                extra = [f"{group}_{k}_{i}" for i in range(n_extra)]
                if n_extra and dim is not None:
                    extra[-1] = dim
                    if dim in optional_coords:
                        coords[dim] = optional_coords[dim]
                data[f"{group}_{k}"] = (td + tuple(extra), v, attrs)
        attrs = {k: (v if isinstance(v, (int, float, str)) else repr(v)) for k, v in self.attrs.items()}
        attrs["active_dofs"] = ",".join(active)
        attrs.update(_provenance_attrs(attrs.get("scenario")))
        return xr.Dataset(data, coords=coords, attrs=attrs)

    PLOTS = ("overview", "path", "pose", "error", "thrusters", "estimates")

    def plot(self, kind: str = "overview", *, run: int = 0, degrees: bool = False, fig=None):
        """The common figures of one run (matplotlib); returns the `Figure`.

        `kind`: ``"overview"`` (path, tracking errors and thruster forces), ``"path"`` (the
        horizontal path, north up, equal aspect), ``"pose"`` (η and η_d per active DOF),
        ``"error"`` (η − η_d per active DOF, angles wrapped), ``"thrusters"`` (commanded and
        delivered thruster forces) or ``"estimates"`` (the observer's η̇̂ against the true η̇).
        `run` picks the run of a batch; `degrees` shows angles in degrees. Axes carry units.
        A result recorded with ``record="metrics"`` has no such series (ValueError).
        """
        import matplotlib.pyplot as plt

        from .units import dof_units

        if kind not in self.PLOTS:
            raise ValueError(f"plot: kind must be one of {', '.join(self.PLOTS)}, got {kind!r}")
        if self.eta is None or self.u_applied is None:
            raise ValueError("plot: this result was recorded with record='metrics' and has no time series")

        def pick(a):
            a = np.asarray(a)
            return a[np.unravel_index(run, self.batch_shape)] if self.batch_shape else a

        t, valid = self.t, pick(self.valid)
        names = [DOF_NAMES[i] for i in self.dofs]
        scale = [math.degrees(1.0) if (degrees and i >= 3) else 1.0 for i in self.dofs]
        ang_unit = "deg" if degrees else "rad"

        def unit(q, i):
            u = dof_units(q, [DOF_NAMES[i]])[0].replace(" s-1", "/s").replace(" s-2", "/s²")
            return u.replace("rad", ang_unit) if i >= 3 else u

        def masked(a):
            a = np.array(a, dtype=float)
            a[~valid] = np.nan
            return a

        fig = fig or plt.figure(figsize=(11, 7) if kind == "overview" else (10, 6), layout="constrained")
        title = str(self.attrs.get("scenario", ""))
        if kind in ("pose", "error", "estimates"):
            if kind == "estimates" and ("eta_dot" not in self.estimates or "eta_dot" not in self.signals):
                raise ValueError("plot: 'estimates' needs an observer run (estimates and true η̇ logged)")
            axes = fig.subplots(len(names), 1, sharex=True, squeeze=False)[:, 0]
            e = masked(pick(self.tracking_error())) if kind == "error" else None
            for j, (i, ax) in enumerate(zip(self.dofs, axes)):
                if kind == "pose":
                    ax.plot(t, masked(pick(self.eta_ref))[:, i] * scale[j], "k--", lw=1, label="reference η_d")
                    ax.plot(t, masked(pick(self.eta))[:, i] * scale[j], lw=1, label="η")
                    ax.set_ylabel(f"{names[j]} ({unit('pose', i)})")
                elif kind == "error":
                    ax.plot(t, e[:, j] * scale[j], lw=1)
                    ax.axhline(0.0, color="k", lw=0.5)
                    ax.set_ylabel(f"e_{names[j]} ({unit('pose', i)})")
                else:
                    ax.plot(t, masked(pick(self.signals["eta_dot"]))[:, i] * scale[j], "k", lw=1, label="true η̇")
                    ax.plot(t, masked(pick(self.estimates["eta_dot"]))[:, i] * scale[j], lw=1, label="estimate")
                    ax.set_ylabel(f"d{names[j]}/dt ({unit('rate', i)})")
            axes[0].set_title(f"{title}: {kind}")
            if kind != "error":
                axes[0].legend(fontsize=8, loc="upper right")
            axes[-1].set_xlabel("time (s)")
            return fig
        if kind == "path":
            ax = fig.subplots()
            self._plot_path(ax, pick, masked)
            ax.set_title(f"{title}: path")
            return fig
        if kind == "thrusters":
            ax = fig.subplots()
            self._plot_thrusters(ax, t, pick, masked)
            ax.set_title(f"{title}: thrusters")
            return fig
        grid = fig.subplots(2, 2)
        self._plot_path(grid[0, 0], pick, masked)
        grid[0, 0].set_title("path")
        e = masked(pick(self.tracking_error()))
        lin = [j for j, i in enumerate(self.dofs) if i < 3]
        ang = [j for j, i in enumerate(self.dofs) if i >= 3]
        for ax, js, u in ((grid[0, 1], lin, "m"), (grid[1, 0], ang, ang_unit)):
            for j in js:
                ax.plot(t, e[:, j] * scale[j], lw=1, label=names[j])
            ax.set_xlabel("time (s)")
            ax.set_ylabel(f"tracking error ({u})")
            ax.set_title("linear errors" if u == "m" else "angular errors")
            if js:
                ax.legend(fontsize=8)
        self._plot_thrusters(grid[1, 1], t, pick, masked)
        grid[1, 1].set_title("thrusters (delivered)")
        fig.suptitle(title)
        return fig

    def _plot_path(self, ax, pick, masked) -> None:
        ax.plot(masked(pick(self.eta_ref))[:, 1], masked(pick(self.eta_ref))[:, 0], "k--", lw=1, label="reference")
        ax.plot(masked(pick(self.eta))[:, 1], masked(pick(self.eta))[:, 0], lw=1, label="vehicle")
        ax.set_xlabel("y, east (m)")
        ax.set_ylabel("x, north (m)")
        ax.set_aspect("equal", adjustable="datalim")
        ax.legend(fontsize=8)

    def _plot_thrusters(self, ax, t, pick, masked) -> None:
        from .units import _thrust_units

        units = set(_thrust_units(self.thruster_names, self.attrs.get("actuators") == "generalized"))
        u = masked(pick(self.u_applied))
        for k, name in enumerate(self.thruster_names):
            ax.plot(t, u[:, k], lw=0.8, label=name)
        ax.set_xlabel("time (s)")
        ax.set_ylabel(f"force ({', '.join(sorted(units))})")
        ax.legend(fontsize=7, ncol=2)

    def save(self, path: str | Path, stride: int = 1) -> Path:
        """Write the time series as compressed netCDF (and metrics alongside as JSON).

        `stride` keeps every stride-th sample (the metrics, computed on the full
        series, are unaffected); long 1 ms runs are saved at a coarser step this way.
        """
        import json

        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        ds = self.to_xarray()
        if stride > 1:
            ds = ds.isel(time=slice(None, None, int(stride)))
        enc = {v: {"zlib": True, "complevel": 4} for v in ds.data_vars if ds[v].dtype.kind in "fb"}
        ds.to_netcdf(path, encoding=enc)
        if self.metrics:
            path.with_suffix(".metrics.json").write_text(json.dumps(_jsonable(self.metrics), indent=2))
        return path


def _provenance_attrs(scenario: str | None) -> dict[str, str]:
    """CF global attributes naming what produced a dataset: conventions, version, command, commit."""
    import datetime
    import sys

    from . import __version__

    now = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
    argv0 = sys.argv[0] if sys.argv and sys.argv[0] else ""
    command = " ".join([Path(argv0).name if argv0 not in ("", "-c", "-m") else f"python {argv0}".strip(), *sys.argv[1:]])
    out = {
        "Conventions": "CF-1.10",
        "title": f"auvftc simulation of scenario {scenario}" if scenario else "auvftc simulation",
        "source": f"auvftc {__version__}",
        "auvftc_version": __version__,
        "history": f"{now}: {command}",
    }
    commit = _git_commit()
    if commit:
        out["git_commit"] = commit
    return out


def _git_commit() -> str | None:
    """The commit of the source tree this package was imported from (with "-dirty" if modified), if a git checkout."""
    global _GIT_COMMIT
    if _GIT_COMMIT is None:
        import subprocess

        here = Path(__file__).resolve().parent
        try:
            head = subprocess.run(["git", "-C", str(here), "rev-parse", "HEAD"], capture_output=True, text=True, timeout=5)
            dirty = subprocess.run(["git", "-C", str(here), "status", "--porcelain", "--untracked-files=no"],
                                   capture_output=True, text=True, timeout=5)
            _GIT_COMMIT = head.stdout.strip() + ("-dirty" if dirty.stdout.strip() else "") if head.returncode == 0 else ""
        except (OSError, subprocess.SubprocessError):
            _GIT_COMMIT = ""
    return _GIT_COMMIT or None


_GIT_COMMIT: str | None = None


def _jsonable(obj):
    if isinstance(obj, dict):
        return {k: _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, (np.floating, np.integer)):
        return obj.item()
    return obj


#: The phases of one control period, in order (methods of `_Loop`; the names `phase_times` uses).
PHASES = ("reference", "sense", "filter", "observe", "control", "actuate", "log", "integrate", "check")


def run_loop(
    *,
    plant: VehicleModel | list[VehicleModel],
    controller,
    reference: Callable[[float], Any],
    actuators: Actuators,
    timing: Timing,
    eta0: np.ndarray,
    nu0: np.ndarray,
    environment=None,
    sensors=None,
    measurement_filter=None,
    feedback: str = "true-state",
    observer=None,
    nominal: VehicleModel | None = None,
    seed: int | np.random.SeedSequence | list = 0,
    limits: DivergenceLimits = DivergenceLimits(),
    progress: Callable[[float], None] | None = None,
    record: str = "all",
    keep_diagnostics: tuple[str, ...] = (),
    phase_times: dict[str, float] | None = None,
) -> Result:
    """Simulate the closed loop for a batch of runs (eta0, nu0 of shape (B, 6) or (6,)).

    `plant` is the *true* vehicle (one, or one per run). `environment`, if given,
    has ``reset(t0, rng, batch_shape)`` and ``sample(t, eta) -> (v_c, tau_d)``
    (inertial current, body-frame disturbance); otherwise there is none.
    `sensors` (a `sensors.SensorSuite`) measures the true state every control
    period, `measurement_filter` filters the measurement y = [η, ν]; with
    ``feedback="measured"`` the controller gets the (filtered) measurement
    instead of the true state; with ``feedback="observer"`` the `observer` gets
    the measured pose (or the whole measured state [η, ν] if it declares
    ``measures = "state"``) and the saturated command of the previous period, and
    the controller gets its estimates (velocity and disturbance; or the measured
    state plus the disturbance estimate). `nominal` (the controllers' vehicle) is used
    only to log the true values of what observers estimate. Random streams (environment, sensors) derive from
    `seed` with `numpy.random.SeedSequence`; a list gives one seed per run of the batch, and run i's
    streams then derive from seed i alone (the same as a single run with that seed). The controller only ever receives
    `Feedback` and the reference sample, never the plant, current or faults. With
    ``record="metrics"`` only what the metrics read is logged: η, η_d, u_cmd, u_applied and the
    estimates (with an observer also ν, τ and the environment, for the estimation
    truth); the Result's other series (e.g. ``nu``, ``eta_dot_ref``) are None, and there are
    no controller diagnostics (except those named in `keep_diagnostics`, e.g. the reference-model
    output ``eta_R`` a metric reads), measurements or fault flags. A campaign that keeps only
    metrics saves a (T, B, ...) array for each.

    Each control period runs the phases of `_Loop` in the order of `PHASES`: reference, sense,
    filter, observe, control, actuate, log, then (except after the last sample) integrate and
    check. `phase_times`, if given a dict, accumulates the wall time in seconds spent in each
    phase under its name (`time.perf_counter`; the controller's reset before the first period
    is not counted); without it the phases are not timed.
    """
    loop = _Loop(plant, controller, reference, actuators, timing, eta0, nu0, environment, sensors, measurement_filter,
                 feedback, observer, nominal, seed, limits, record, keep_diagnostics)
    for phase in ("reference", "sense", "filter", "observe"):  # the feedback at t = 0 the controller starts from
        getattr(loop, phase)(0, 0.0)
    controller.reset(0.0, loop.fb, loop.ref)
    per_sample = [getattr(loop, name) for name in PHASES[:-2]]
    integrate, check = loop.integrate, loop.check
    if phase_times is not None:
        per_sample = [_timed(name, phase, phase_times) for name, phase in zip(PHASES, per_sample)]
        integrate, check = _timed("integrate", integrate, phase_times), _timed("check", check, phase_times)
    N, t_grid, code = loop.N, loop.t_grid, loop.code
    report_every = max(1, N // 100)
    t_start = _time.perf_counter()
    with np.errstate(all="ignore"):
        for k in range(N + 1):
            t = t_grid[k]
            for phase in per_sample:
                phase(k, t)
            if k == N or code.all():
                break
            integrate(k, t)
            if check(k, t):
                break
            if progress is not None and (k % report_every == 0):
                progress((k + 1) / N)
    wall = _time.perf_counter() - t_start
    if progress is not None:
        progress(1.0)
    return loop.result(wall)


def _timed(name: str, phase: Callable, times: dict[str, float]) -> Callable:
    """`phase` that adds its wall time (s) to times[name]."""
    times.setdefault(name, 0.0)
    clock = _time.perf_counter

    def run(k, t):
        t0 = clock()
        out = phase(k, t)
        times[name] += clock() - t0
        return out

    return run


class _Loop:
    """One closed-loop simulation of a batch of B runs: components, per-run state, logs and phases.

    The state is kept (B, ...) (a single run is a batch of one, reported without the batch
    axis); the logs are preallocated (T, B, ...) arrays, T = N + 1 samples. Each phase is a
    method ``phase(k, t)`` for the sample k at time t = k·dt_control; phases pass what they
    produce on through attributes: `ref` (reference), `y` (sense, filter), `fb` (observe),
    `u_cmd` (control), `u_app`, `u_prev` and `tau` (actuate).
    """

    def __init__(self, plant, controller, reference, actuators, timing, eta0, nu0, environment, sensors,
                 measurement_filter, feedback, observer, nominal, seed, limits, record, keep_diagnostics):
        self.single = np.ndim(eta0) == 1
        self.eta = np.array(np.atleast_2d(eta0), dtype=float)
        self.nu = np.array(np.atleast_2d(nu0), dtype=float)
        self.B = B = self.eta.shape[0]
        if self.nu.shape != (B, 6) or self.eta.shape != (B, 6):
            raise ValueError(f"initial state: eta and nu must be (B, 6), got {self.eta.shape} and {self.nu.shape}")
        self.vehicles = plant if isinstance(plant, (list, tuple)) else [plant]
        self.dofs = self.vehicles[0].dofs
        inactive = [i for i in range(6) if i not in self.dofs]
        self.eta[:, inactive] = 0.0
        self.nu[:, inactive] = 0.0
        self.params = plant_params(self.vehicles, B)
        self.limits = limits
        self.lim = np.array([limits.max_speed, limits.max_rate, limits.max_position, limits.max_pitch])
        self.timing, self.N = timing, timing.n_steps
        self.t_grid = np.arange(self.N + 1) * timing.dt_control
        _check_options(record, feedback, sensors, observer)
        self.controller, self._reference, self.actuators, self.environment = controller, reference, actuators, environment
        self.sensors, self.measurement_filter, self.feedback, self.observer = sensors, measurement_filter, feedback, observer
        self.nominal, self.keep_diagnostics = nominal, keep_diagnostics
        self.full_record = record == "all"
        self.active_mask = np.zeros(6, dtype=bool)
        self.active_mask[list(self.dofs)] = True
        # what the observer and the controller declare (auvftc.contracts): y = [η, ν] for observers
        # that measure the whole state (e.g. seed 004's FTESO); the controller's lumped-dynamics
        # estimate for observers that use it (seeds 000/001)
        self.observes_state = observer is not None and declared("observer", observer, "measures") == "state"
        self.passes_lumped = observer is not None and declared("observer", observer, "uses_controller_estimate")
        self.controller_lumped = declared("controller", controller, "provides_lumped_estimate")
        self._reset_components(seed)
        self._allocate_logs()
        self.u_prev = np.zeros(((B,) if not self.single else ()) + (self.vehicles[0].m,))
        # per run: the Divergence value (0 while it runs), its last good sample, time and reason
        self.code = np.zeros(B, dtype=np.int64)
        self.last_valid = np.full(B, self.N)
        self.t_div = np.full(B, np.nan)
        self.reasons = np.array([""] * B, dtype=object)
        # the plant step's inputs and output: current, its rate, τ + τ_d and η̇ = J(η)ν
        self.vc = np.zeros((B, 3))
        self.vc_dot = np.zeros((B, 3))
        self.tau_total = np.zeros((B, 6))
        self.eta_dot = body_to_inertial(self.eta, self.nu)

    def _allocate_logs(self) -> None:
        """The (T, B, ...) logs, NaN-filled: all of them, or with record="metrics" what the metrics read."""
        T, B, m = self.N + 1, self.B, self.vehicles[0].m
        with_observer = self.observer is not None
        # record="metrics": the tracking and effort metrics read η, η_d, u_cmd (commanded energy) and
        # u_applied; the estimation metrics also read what `_estimation_truth` needs (ν, τ and the environment)
        keep = set(_CORE_LOGS) if self.full_record else {"eta", "eta_ref", "u_cmd", "u_applied"} | ({"nu", "tau"} if with_observer else set())
        widths = {"eta": 6, "nu": 6, "eta_ref": 6, "eta_dot_ref": 6, "u_cmd": m, "u_applied": m, "tau": 6}
        self.logs = logs = {name: np.full((T, B, width), np.nan) for name, width in widths.items() if name in keep}
        self.log_env = self.environment is not None and (self.full_record or with_observer)
        if self.sensors is not None and self.full_record:
            logs["y"] = np.full((T, B, 12), np.nan)
            if self.measurement_filter is not None:
                logs["y_filtered"] = np.full((T, B, 12), np.nan)
            logs["sensor_faults_active"] = np.zeros((T, B, len(self.sensors.faults)), dtype=bool)
        if self.log_env:
            logs["v_c"] = np.full((T, B, 3), np.nan)
            logs["tau_d"] = np.full((T, B, 6), np.nan)
        if self.actuators.faults and self.full_record:
            logs["thruster_faults_active"] = np.zeros((T, B, len(self.actuators.faults)), dtype=bool)
        self.est_logs: dict[str, np.ndarray] = {}  # allocated at the first estimate (its shape)
        self.diag_logs: dict[str, np.ndarray] = {}  # allocated at the first diagnostic of each name
        self.log_eta, self.log_eta_ref, self.log_u_applied, self.log_u_cmd = (logs[n] for n in ("eta", "eta_ref", "u_applied", "u_cmd"))
        self.log_nu, self.log_tau, self.log_eta_dot_ref = (logs.get(n) for n in ("nu", "tau", "eta_dot_ref"))
        self.log_thruster_faults = logs.get("thruster_faults_active")

    def _reset_components(self, seed) -> None:
        """Reset the environment and the sensors with their random streams, the filter and the actuators."""
        rng_env, rng_sens = _random_streams(seed, self.single, self.B)
        batch_shape = () if self.single else (self.B,)
        if self.environment is not None:
            self.environment.reset(0.0, rng_env, batch_shape)
        if self.sensors is not None:
            self.sensors.reset(0.0, rng_sens, batch_shape)
            if self.measurement_filter is not None:
                self.measurement_filter.reset()
        self.actuators.reset()

    def _view(self, x):
        """x without the batch axis for a single run."""
        return x[0] if self.single else x

    # ------------------------------------------------------------------ phases
    def reference(self, k, t) -> None:
        """r(t_k) = (η_d, η̇_d, η̈_d)."""
        self.ref = self._reference(t)

    def sense(self, k, t) -> None:
        """y_k = [η, ν] measured by the sensors (noise, faults) from the true state; None without sensors."""
        if self.sensors is None:
            self.y = None
            return
        meas = self.sensors.measure(t, self._view(self.eta), self._view(self.nu))
        self.y = meas.y
        if self.full_record:
            self.logs["y"][k] = meas.y
            self.logs["sensor_faults_active"][k] = meas.faults_active

    def filter(self, k, t) -> None:
        """y_k filtered by the measurement filter, if there is one."""
        if self.y is None or self.measurement_filter is None:
            return
        self.y = self.measurement_filter(self.y)
        if self.full_record:
            self.logs["y_filtered"][k] = self.y

    def observe(self, k, t) -> None:
        """The controller's `Feedback`: the true state, the (filtered) measurement or the observer's estimates.

        The controller gets copies: it must not be able to touch the plant state.
        """
        if self.y is None or self.feedback == "true-state":
            self.fb = Feedback(self._view(self.eta).copy(), self._view(self.nu).copy(), self._view(self.eta_dot).copy())
            return
        # channels of inactive DOFs are not measured (NaN): they are zero by construction
        eta_m = np.where(self.active_mask, self.y[..., :6], 0.0)
        if self.feedback == "measured" or self.observes_state:
            nu_m = np.where(self.active_mask, self.y[..., 6:], 0.0)
        if self.feedback == "measured":
            self.fb = Feedback(eta_m, nu_m, body_to_inertial(eta_m, nu_m))
            return
        est = self._estimate(k, t, np.concatenate([eta_m, nu_m], axis=-1) if self.observes_state else eta_m)
        if self.observes_state:  # the observer only adds its disturbance estimate to the measured state
            self.fb = Feedback(eta_m, nu_m, body_to_inertial(eta_m, nu_m), est.disturbance, est)
        else:
            nu_hat = np.einsum("...ij,...j->...i", jacobian_inverse(eta_m), est.eta_dot)
            self.fb = Feedback(eta_m, nu_hat, np.asarray(est.eta_dot).copy(), est.disturbance, est)

    def _estimate(self, k, t, y_obs):
        """The observer's `Estimate` from y_obs and the previous saturated command (reset at k = 0), logged."""
        observer = self.observer
        if k == 0:
            observer.reset(t, y_obs)
        if self.passes_lumped:
            est = observer.update(t, y_obs, self.u_prev, lumped=self.controller.lumped_estimate if self.controller_lumped else None)
        else:
            est = observer.update(t, y_obs, self.u_prev)
        for name, val in (("eta", est.eta), ("eta_dot", est.eta_dot), ("disturbance", est.disturbance), ("output_error", est.output_error)):
            if val is None:
                continue
            buf = self.est_logs.get(name)
            if buf is None:
                buf = self.est_logs[name] = np.full((self.N + 1, self.B) + np.shape(val)[0 if self.single else 1 :], np.nan)
            buf[k] = val
        return est

    def control(self, k, t) -> None:
        """u_cmd = controller.step(t, feedback, r(t)); a non-finite command stops its run (Divergence.COMMAND).

        Saturation would hide an overflowing controller, hence the check before the actuators.
        """
        self.u_cmd = u_cmd = np.asarray(self.controller.step(t, self.fb, self.ref), dtype=float)
        if not np.isfinite(u_cmd).all():
            bad = np.broadcast_to(~np.isfinite(u_cmd).all(axis=-1), (self.B,)) & (self.code == 0)
            for i in np.flatnonzero(bad):
                self.code[i] = Divergence.COMMAND
                self._diverged(i, t, k)

    def actuate(self, k, t) -> None:
        """u_applied = actuators(t, u_cmd) (saturation, then thruster faults); τ = B u_applied.

        The observer of the next period gets the saturated command sat(u_cmd).
        """
        self.u_app = self.actuators(t, self.u_cmd)
        self.u_prev = self.actuators.thrusters.saturate(self.u_cmd)
        self.tau = self.actuators.thrusters.force(self.u_app)

    def log(self, k, t) -> None:
        """Sample k of the state, reference, commands, forces, thruster-fault flags and diagnostics."""
        self.log_eta[k] = self.eta
        self.log_eta_ref[k] = self.ref.eta
        self.log_u_applied[k] = self.u_app
        self.log_u_cmd[k] = self.u_cmd
        if self.log_nu is not None:
            self.log_nu[k] = self.nu
            self.log_tau[k] = self.tau
        if self.log_eta_dot_ref is not None:
            self.log_eta_dot_ref[k] = self.ref.eta_dot
        if self.log_thruster_faults is not None:
            self.log_thruster_faults[k] = self.actuators.active(t, self.B)
        if self.full_record or self.keep_diagnostics:  # record="metrics" keeps only the named ones (none in most campaigns)
            diag = self.controller.diagnostics
            items = diag.items() if self.full_record else ((n, diag[n]) for n in self.keep_diagnostics if n in diag)
            for name, val in items:
                buf = self.diag_logs.get(name)
                if buf is None:
                    shape = np.shape(val)[0 if self.single else 1 :]
                    buf = self.diag_logs[name] = np.full((self.N + 1, self.B) + shape, np.nan)
                buf[k] = val

    def integrate(self, k, t) -> None:
        """The plant over [t_k, t_k+1]: `substeps` RK4 steps with τ + τ_d and the current held (logged here).

        The compiled step also checks the new state against the limits (`rk4_steps`).
        """
        if self.environment is not None:
            vc_k, tau_d = self.environment.sample(t, self._view(self.eta))
            self.vc[:] = vc_k
            self.vc_dot[:] = self.environment.current_rate(t)
            self.tau_total[:] = self.tau + tau_d
            if self.log_env:
                self.logs["v_c"][k] = self.vc
                self.logs["tau_d"][k] = tau_d
        else:
            self.tau_total[:] = self.tau
        timing = self.timing
        rk4_steps(self.eta, self.nu, self.tau_total, self.vc, self.vc_dot, timing.dt_plant, timing.substeps,
                  self.lim, self.eta_dot, self.code, *self.params)

    def check(self, k, t) -> bool:
        """Record the runs the plant step stopped in this period (diverged at t_k+1); True if no run is left."""
        newly = (self.code != 0) & np.isnan(self.t_div)
        if not newly.any():
            return False
        for i in np.flatnonzero(newly):
            self._diverged(i, self.t_grid[k + 1], k)
        return bool(self.code.all())

    def _diverged(self, i, t, k) -> None:
        """Run i diverged at time t (reason in code[i]); its last good sample is k."""
        self.reasons[i] = f"diverged at t = {t:.3f} s: {Divergence(self.code[i]).message(self.limits)}"
        self.t_div[i] = t
        self.last_valid[i] = k

    # ------------------------------------------------------------------ result
    def result(self, wall: float) -> Result:
        """The logs as a `Result` ((B, T, ...), or (T, ...) for a single run) with status and reasons."""
        N, logs, view = self.N, self.logs, self._view
        if self.log_env and N > 0:  # the last sample has no period after it: hold the last values
            logs["v_c"][N] = logs["v_c"][N - 1]
            logs["tau_d"][N] = logs["tau_d"][N - 1]
        valid = np.arange(N + 1)[None, :] <= self.last_valid[:, None]  # (B, T)
        status = np.where(self.code == 0, "ok", "diverged").astype(object)

        def out(buf):  # (T, B, ...) -> (B, T, ...), or (T, ...) for a single run
            a = np.moveaxis(buf, 0, 1)
            return a[0] if self.single else a

        signals = {name: out(buf) for name, buf in logs.items() if name not in _CORE_LOGS}
        core = {name: (out(logs[name]) if name in logs else None) for name in _CORE_LOGS}
        if self.observer is not None:
            thrusters = self.actuators.thrusters
            signals.update(_estimation_truth(self.vehicles, self.nominal or self.vehicles[0], core, signals, thrusters, self.single))
        return Result(
            t=self.t_grid,
            **core,
            signals=signals,
            estimates={name: out(buf) for name, buf in self.est_logs.items()},
            valid=view(valid),
            status=np.asarray(view(status), dtype=object),
            reason=np.asarray(view(self.reasons), dtype=object),
            t_diverged=np.asarray(view(self.t_div)),
            dofs=tuple(self.dofs),
            thruster_names=tuple(self.actuators.thrusters.names),
            diagnostics={k: out(v) for k, v in self.diag_logs.items()},
            wall_time=wall,
        )


def _check_options(record, feedback, sensors, observer) -> None:
    if record not in ("all", "metrics"):
        raise ValueError(f"record: must be 'all' or 'metrics', got {record!r}")
    if feedback not in ("true-state", "measured", "observer"):
        raise ValueError(f"feedback: must be 'true-state', 'measured' or 'observer', got {feedback!r}")
    if feedback in ("measured", "observer") and sensors is None:
        raise ValueError(f"feedback: {feedback!r} needs sensors")
    if feedback == "observer" and observer is None:
        raise ValueError("feedback: 'observer' needs an observer")


def _random_streams(seed, single: bool, B: int):
    """The environment's and the sensors' generators: one pair, or one pair per run for a list of seeds."""
    if isinstance(seed, (list, tuple)):  # one seed per run: run i's streams come from seed i only
        if single or len(seed) != B:
            raise ValueError(f"seed: {len(seed)} per-run seeds for a batch of {B if not single else 'one run'}")
        pairs = [_seed_sequence(s).spawn(2) for s in seed]
        return [np.random.default_rng(p[0]) for p in pairs], [np.random.default_rng(p[1]) for p in pairs]
    ss_env, ss_sens = _seed_sequence(seed).spawn(2)
    return np.random.default_rng(ss_env), np.random.default_rng(ss_sens)


_CORE_LOGS = ("eta", "nu", "eta_ref", "eta_dot_ref", "u_cmd", "u_applied", "tau")


def _estimation_truth(vehicles, nominal, core, signals, thrusters, single) -> dict[str, np.ndarray]:
    """True values of what observers estimate, from the logged plant state (vectorised over time).

    ``eta_dot``: η̇ = J(η)ν. ``eta_ddot``: η̈ = Jν̇ + J̇ν of the true plant at each sample
    (with that period's force, current and disturbance). ``lumped_acceleration``: η̈ minus
    the nominal model's prediction for sat(u_cmd); ``drift``: η̈ − Ĝ(η) sat(u_cmd)
    (observers.base). Active DOFs only for the last three.
    """
    from .observers.base import input_gain, nominal_acceleration
    from .rotations import jacobian, jacobian_dot

    eta, nu = core["eta"], core["nu"]
    if len(vehicles) != 1 and len({id(v) for v in vehicles}) > 1:  # per-run plants: run by run
        rows = [
            _estimation_truth([v], nominal, {k: a[i] for k, a in core.items() if a is not None}, {k: a[i] for k, a in signals.items()}, thrusters, True)
            for i, v in enumerate(vehicles)
        ]
        return {k: np.stack([r[k] for r in rows]) for k in rows[0]}
    plant = vehicles[0]
    tau = core["tau"] + (signals["tau_d"] if "tau_d" in signals else 0.0)
    nu_c = plant.current_body(eta, signals["v_c"]) if "v_c" in signals else 0.0
    nu_c_dot = plant.current_body_rate(eta, nu, signals["v_c"]) if "v_c" in signals else 0.0  # v̇_c is not logged: the truth assumes a held current (rate 0, every bundled current)
    with np.errstate(all="ignore"):
        nu_dot = plant.acceleration(eta, nu, tau, nu_c, nu_c_dot=nu_c_dot)
        eta_dot = body_to_inertial(eta, nu)
        eta_ddot = plant.select(np.einsum("...ij,...j->...i", jacobian(eta), nu_dot) + np.einsum("...ij,...j->...i", jacobian_dot(eta, nu), nu))
        u_sat = thrusters.saturate(core["u_cmd"])
        lumped = eta_ddot - nominal_acceleration(nominal, eta, eta_dot, u_sat)
        drift = eta_ddot - np.einsum("...ij,...j->...i", input_gain(nominal, eta), u_sat)
    return {"eta_dot": eta_dot, "eta_ddot": eta_ddot, "lumped_acceleration": lumped, "drift": drift}


def _seed_sequence(seed) -> np.random.SeedSequence:
    return seed if isinstance(seed, np.random.SeedSequence) else np.random.SeedSequence(seed)
