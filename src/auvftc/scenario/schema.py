"""Scenario schema (docs/tutorials/write-a-scenario.md): one YAML file names everything a run needs.

Structure checks live here (pydantic, unknown keys rejected); checks that need
the vehicle (gain lengths, active DOFs, thruster indices) are made when the
scenario's components are built, in `scenario.build`. Both report the key path.

Every number must be finite (NaN and ±inf are rejected wherever they appear, also
among a component's parameters), the timing must give a sane number of steps
(`MAX_CONTROL_STEPS`, `MAX_SUBSTEPS`; the memory the logs need is estimated in
`scenario.build.log_bytes`), and the initial state must lie inside the divergence
limits (a run that starts diverged is an input error, not a result).
"""

from __future__ import annotations

import math
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

__all__ = ["ScenarioModel", "ComponentSpec", "TimingSpec", "MAX_CONTROL_STEPS", "MAX_SUBSTEPS"]

MAX_CONTROL_STEPS = 10**9  # duration / dt_control: a billion control steps is far beyond any run
MAX_SUBSTEPS = 10**4  # dt_control / dt_plant


def _first_non_finite(v, path=()):
    """Key path of the first NaN or ±inf float inside nested dicts / lists, else None."""
    if isinstance(v, float) and not math.isfinite(v):
        return path
    if isinstance(v, dict):
        items = v.items()
    elif isinstance(v, (list, tuple)):
        items = enumerate(v)
    else:
        return None
    for k, x in items:
        p = _first_non_finite(x, path + (k,))
        if p is not None:
            return p
    return None


def _reject_non_finite(extra: dict) -> None:
    bad = _first_non_finite(extra)
    if bad is not None:
        from .yamlio import format_path

        value = extra
        for k in bad:
            value = value[k]
        raise ValueError(f"{format_path(bad)}: must be a finite number, got {value}")


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)


class ComponentSpec(BaseModel):
    """``{type: NAME, <parameters of that component>}``; parameters are checked against the registry."""

    model_config = ConfigDict(extra="allow", allow_inf_nan=False)
    type: str

    @model_validator(mode="after")
    def _finite_params(self):
        _reject_non_finite(self.model_extra or {})
        return self

    @property
    def params(self) -> dict[str, Any]:
        return dict(self.model_extra or {})


class ReferenceSpec(ComponentSpec):
    prefilter: "PrefilterSpec | None" = None


class PrefilterSpec(_Strict):
    """Second-order reference model η̈_R = ω_n²(η_d − η_R) − 2ζω_n η̇_R (seed 001 eq. 21)."""

    omega_n: float | list[float]
    zeta: float | list[float]

    @field_validator("omega_n", "zeta")
    @classmethod
    def _signs(cls, v, info):
        # a scalar or one value per DOF (Field(gt=...) cannot constrain the list branch of the union)
        values = v if isinstance(v, list) else [v]
        bad = [x for x in values if x < 0 or (info.field_name == "omega_n" and x <= 0)]
        if bad:
            what = "positive" if info.field_name == "omega_n" else "non-negative"
            raise ValueError(f"must be {what}, got {bad}" if isinstance(v, list) else f"must be {what}")
        return v


class VehicleSpec(_Strict):
    """A bundled vehicle (or vehicle file) and the uncertainty of the true plant.

    Controllers and observers get the nominal vehicle; the plant integrates
    ``uncertainty(nominal)`` (``vehicle/uncertainty.py``: scaled, lumped, randomized).
    """

    name: str
    uncertainty: ComponentSpec | None = None


class EnvironmentSpec(_Strict):
    """Ocean current (inertial frame) and body-frame disturbances (``environment.py``)."""

    current: ComponentSpec | None = None
    disturbances: list[ComponentSpec] = Field(default_factory=list)


class SensorItem(BaseModel):
    """One sensor: ``{kind: position|attitude|dvl|gyro, <noise parameters>}`` (``sensors.Sensor``)."""

    model_config = ConfigDict(extra="allow", allow_inf_nan=False)
    kind: str

    @model_validator(mode="after")
    def _finite_params(self):
        _reject_non_finite(self.model_extra or {})
        return self

    @property
    def params(self) -> dict[str, Any]:
        return {"kind": self.kind, **(self.model_extra or {})}


class SensorsSpec(_Strict):
    """Sensor suite, sensor faults and the measurement filter (``sensors.py``, ``faults.py``, ``filters.py``)."""

    suite: list[SensorItem] = Field(default_factory=list)
    faults: list[ComponentSpec] = Field(default_factory=list)
    filter: ComponentSpec | None = None


class InitialSpec(_Strict):
    """Initial pose η (inertial) and velocity: body ν, or inertial η̇ (then ν = J⁻¹(η) η̇)."""

    eta: list[float] = Field(default_factory=lambda: [0.0] * 6, min_length=6, max_length=6)
    nu: list[float] | None = Field(default=None, min_length=6, max_length=6)
    eta_dot: list[float] | None = Field(default=None, min_length=6, max_length=6)

    @field_validator("eta", "nu", "eta_dot")
    @classmethod
    def _finite(cls, v):
        if v is not None and not all(math.isfinite(x) for x in v):
            raise ValueError(f"must be finite, got {v}")
        return v

    @model_validator(mode="after")
    def _one_velocity(self):
        if self.nu is not None and self.eta_dot is not None:
            raise ValueError("initial.eta_dot: give the initial velocity as nu or as eta_dot, not both")
        return self

    def body_velocity(self) -> list[float]:
        if self.eta_dot is None:
            return list(self.nu) if self.nu is not None else [0.0] * 6
        import numpy as np

        from ..rotations import jacobian_inverse

        return list(jacobian_inverse(np.array(self.eta)) @ np.array(self.eta_dot))


class TimingSpec(_Strict):
    """duration, dt_control, and either substeps (k) or dt_plant = dt_control / k."""

    duration: float = Field(gt=0)
    dt_control: float = Field(gt=0)
    substeps: int | None = Field(default=None, ge=1)
    dt_plant: float | None = Field(default=None, gt=0)

    @model_validator(mode="after")
    def _consistent(self):
        if self.dt_control > self.duration:
            raise ValueError(f"dt_control ({self.dt_control}) is longer than duration ({self.duration})")
        ratio = self.duration / self.dt_control
        if not ratio <= MAX_CONTROL_STEPS:
            raise ValueError(
                f"timing.duration: duration / dt_control = {self.duration:g} / {self.dt_control:g} = {ratio:.3g} control steps, "
                f"above the limit of {MAX_CONTROL_STEPS:.0e}"
            )
        if abs(ratio - round(ratio)) > 1e-6 * max(1.0, ratio):
            raise ValueError(f"duration ({self.duration}) is not an integer multiple of dt_control ({self.dt_control})")
        if self.substeps is not None and self.substeps > MAX_SUBSTEPS:
            raise ValueError(f"timing.substeps: {self.substeps} plant steps per control step, above the limit of {MAX_SUBSTEPS}")
        if self.dt_plant is not None:
            k = self.dt_control / self.dt_plant
            if not k <= MAX_SUBSTEPS:
                raise ValueError(
                    f"timing.dt_plant: dt_control / dt_plant = {self.dt_control:g} / {self.dt_plant:g} = {k:.3g} plant steps per "
                    f"control step, above the limit of {MAX_SUBSTEPS}"
                )
            if abs(k - round(k)) > 1e-9 * max(1.0, k) or round(k) < 1:
                raise ValueError(f"dt_control ({self.dt_control}) is not an integer multiple of dt_plant ({self.dt_plant})")
            if self.substeps is not None and self.substeps != round(k):
                raise ValueError(f"substeps ({self.substeps}) disagrees with dt_control / dt_plant ({round(k)})")
            self.substeps = int(round(k))
        if self.substeps is None:
            self.substeps = 1
        return self


class ActuatorSpec(_Strict):
    """Saturation on/off and thruster faults (``faults.py``), applied in the plant only."""

    saturation: bool = True
    faults: list[ComponentSpec] = Field(default_factory=list)


class MetricsSpec(_Strict):
    """Tracking metrics over t ≥ t_start; settling to ±tol from t = 0.

    Definitions (``metrics.py``): `integral_rule` is the rule of every integral and
    time average — ``trapezoid`` (default) or ``rectangle``, the left rectangle sum at
    the sampling step (004's ITAE/ITASE/IASE); `mean` is how RMS and MATE average —
    ``time`` (default, over the window's duration) or ``samples`` (the plain sample
    mean, 003's RMS). Energy is reported from the applied thrust (``energy``) and from
    the commanded, unsaturated thrust (``energy_commanded``). With `smoothing_window`
    (s), the error's centered moving average over that window is also judged:
    ``settling_all_movavg`` (enters and stays in ±tol, all channels) and
    ``first_entry_all_movavg`` (every channel has entered ±tol once). `tracking_error` is
    the reference of the tracking error e = η − reference: ``desired`` (default), the
    scenario's η_d, or ``reference_model``, the output η_R of the controller's own
    reference model (controllers with one, e.g. ``rnn_smc``: 000 defines e = η_R − η).

    Estimation metrics (observer runs): RMS of the velocity / disturbance estimation
    error over t ≥ estimation_t_start, the RMS of ‖η̇̂ − η̇‖ over the first
    `estimation_early` seconds, and the time the velocity error enters and stays in
    ±estimation_tol (judged up to `estimation_t_end`, e.g. a fault onset; default the
    whole run).

    Fault-tolerance metrics (``metrics.py``, fault-tolerance section), after the onsets
    of the `fault_events` kinds: peak deviation and IAE over `fault_window` seconds
    after each onset, recovery time back into ±`recovery_band` (m for positions, rad
    for angles; one value or one per active DOF), and with a `detector` the detection
    scores of ``detection.ResidualDetector``.
    """

    t_start: float = Field(default=0.0, ge=0)
    tol: float = Field(default=0.05, gt=0)
    integral_rule: Literal["trapezoid", "rectangle"] = "trapezoid"
    mean: Literal["time", "samples"] = "time"
    smoothing_window: float | None = Field(default=None, gt=0)
    tracking_error: Literal["desired", "reference_model"] = "desired"
    estimation_t_start: float = Field(default=0.0, ge=0)
    estimation_tol: float = Field(default=0.05, gt=0)
    estimation_early: float = Field(default=5.0, gt=0)
    estimation_t_end: float | None = Field(default=None, gt=0)
    fault_window: float = Field(default=10.0, gt=0)
    recovery_band: float | list[float] = 0.05
    fault_events: list[Literal["thruster_faults", "sensor_faults", "disturbances"]] = Field(
        default_factory=lambda: ["thruster_faults", "sensor_faults"]
    )
    detector: "DetectorSpec | None" = None

    @field_validator("recovery_band")
    @classmethod
    def _band_positive(cls, v):
        values = v if isinstance(v, list) else [v]
        if not values or any(not x > 0 for x in values):
            raise ValueError(f"must be > 0 (one value, or one per active DOF), got {v}")
        return v


class DetectorSpec(_Strict):
    """Residual-threshold fault detector (``detection.ResidualDetector``).

    residual: the observer's ``output_error`` (‖y − ŷ‖) or its ``disturbance`` estimate
    (‖d̂‖); either a fixed `threshold` (residual's unit) or an adaptive one, mean + k·std
    of the residual over the fault-free `calibration` window [c0, c1] (s); `hold` (s)
    debounce; alarms before `t_start` (s) ignored. The scores (``fdi_*`` metrics) are
    computed for runs whose observer logs the chosen residual, and left out otherwise.
    """

    residual: Literal["output_error", "disturbance"] = "disturbance"
    threshold: float | None = Field(default=None, gt=0)
    k: float = Field(default=3.0, ge=0)
    calibration: list[float] | None = Field(default=None, min_length=2, max_length=2)
    hold: float = Field(default=0.0, ge=0)
    t_start: float = Field(default=0.0, ge=0)

    @model_validator(mode="after")
    def _one_threshold(self):
        if (self.threshold is None) == (self.calibration is None):
            raise ValueError("metrics.detector.threshold: give a fixed threshold or a calibration window [c0, c1], not both or neither")
        if self.calibration is not None and not self.calibration[0] < self.calibration[1]:
            raise ValueError(f"metrics.detector.calibration: needs c0 < c1, got {self.calibration}")
        return self


class LimitsSpec(_Strict):
    """Divergence bounds (simulation.DivergenceLimits)."""

    max_speed: float = Field(default=20.0, gt=0)
    max_rate: float = Field(default=20.0, gt=0)
    max_position: float = Field(default=1.0e5, gt=0)
    max_pitch: float = Field(default=math.radians(85.0), gt=0, le=math.pi / 2)


class TunedSpec(_Strict):
    """Where tuned gains come from (written by ``auvftc tune``; informative, never read by a run).

    `spec` and `fingerprint` (``campaign.tune.study_fingerprint``) name the tuning study,
    `trial` the trial whose gains these are (of `trials` per method), `objective` and `value` what it scored on
    the tuning runs, `gains` the tuned values by scenario path, and `tuning_overrides`
    the settings the tuning campaign applied on top of this file (e.g. a shorter run).
    `applied_from` names the scenario that was tuned when these gains were tuned on a
    sibling scenario of the same method (e.g. the fault case) and copied here; then
    `value` is the sibling's.
    """

    spec: str
    fingerprint: str
    method: str
    trial: int = Field(ge=0)
    trials: int = Field(ge=1)
    objective: list[str]
    value: list[float]
    gains: dict[str, Any]
    tuning_overrides: dict[str, Any] = Field(default_factory=dict)
    applied_from: str | None = None


class ScenarioModel(_Strict):
    """The validated content of one scenario file (every key is documented in docs/tutorials).

    Sections: ``vehicle`` (a bundled name or a vehicle file, plus ``uncertainty`` for the
    true plant), ``initial`` state (η in m and rad; ν or η̇), ``timing`` (``duration`` s,
    ``dt_control`` s, ``substeps`` or ``dt_plant``), ``reference``, ``controller`` and
    optional ``observer`` (a registered ``type`` and its parameters), ``feedback``
    (``true-state``, ``measured`` or ``observer``), ``actuators`` (saturation, thruster
    faults), ``environment`` (current, disturbances), ``sensors`` (suite, faults, filter),
    ``seed``, ``metrics`` settings, divergence ``limits`` and, for files written by
    ``auvftc tune``, the ``tuned`` record of what produced them. Unknown keys and
    impossible values are rejected with the key named; `auvftc.scenario.Scenario.with_`
    changes values of a loaded scenario and validates them at once.
    """

    name: str
    description: str = ""
    paper: str | None = None
    vehicle: VehicleSpec
    initial: InitialSpec = Field(default_factory=InitialSpec)
    timing: TimingSpec
    reference: ReferenceSpec
    controller: ComponentSpec
    feedback: Literal["true-state", "measured", "observer"] = "true-state"
    observer: ComponentSpec | None = None
    actuators: ActuatorSpec = Field(default_factory=ActuatorSpec)
    environment: EnvironmentSpec = Field(default_factory=EnvironmentSpec)
    sensors: SensorsSpec = Field(default_factory=SensorsSpec)
    seed: int = Field(default=0, ge=0)
    metrics: MetricsSpec = Field(default_factory=MetricsSpec)
    limits: LimitsSpec = Field(default_factory=LimitsSpec)
    tuned: TunedSpec | None = None

    @field_validator("vehicle", mode="before")
    @classmethod
    def _vehicle_name(cls, v):
        return {"name": v} if isinstance(v, str) else v

    @model_validator(mode="after")
    def _times_within_run(self):
        lim, ini = self.limits, self.initial  # the bounds the simulation checks (simulation.DivergenceLimits)
        checks = [("eta", range(3), lim.max_position, "m, outside the ±limits.max_position box")]
        for key in ("nu", "eta_dot"):
            checks += [(key, range(3), lim.max_speed, "m/s, beyond limits.max_speed"), (key, range(3, 6), lim.max_rate, "rad/s, beyond limits.max_rate")]
        for key, idx, bound, what in checks:
            v = getattr(ini, key)
            for i in idx if v is not None else ():
                if abs(v[i]) > bound:
                    raise ValueError(f"initial.{key}[{i}]: {v[i]:g} {what} ({bound:g}); the run would start diverged")
        if self.metrics.t_start >= self.timing.duration:
            raise ValueError(
                f"metrics.t_start: must be before the end of the run (timing.duration = {self.timing.duration}), got {self.metrics.t_start}"
            )
        return self


ReferenceSpec.model_rebuild()
MetricsSpec.model_rebuild()
