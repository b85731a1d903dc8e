"""The written contract of every kind of component a scenario can name.

A component is a plain class. What it gets and what it must provide is stated here, in
one place, for every kind; nothing else is expected of it, and the simulation never
inspects a signature to decide what to pass.

**Construction.** The scenario's parameters of the component, validated by the schema
derived from its constructor's typed signature, plus the parts of the `BuildContext` it
declares in its class attribute ``context`` (a tuple of `BuildContext` field names,
default ``()``): e.g. ``context = ("vehicle", "dt")`` for a controller that needs the
nominal model and the control period. The builder passes exactly those as keyword
arguments; they are not scenario keys.

**Each step.** The methods of the kind's Protocol below, called by the closed loop once
per control period (time t in s, arrays with arbitrary leading batch dimensions).

**Declarations.** What a component says about itself, as class (or, where noted,
instance) attributes, each with the default that applies when it is not declared
(`DECLARATIONS`, read through `declared`):

* every kind: ``context`` — the build-context parts it takes (default ``()``);
* observer: ``measures`` — ``"pose"`` (y = η_m) or ``"state"`` (y = [η_m, ν_m]), may be
  set per instance (default ``"pose"``); ``disturbance_kind`` — what
  `Estimate.disturbance` carries, ``"lumped_acceleration"``, ``"drift"`` or None (default
  None); ``uses_controller_estimate`` — ``update`` is then called with the keyword
  ``lumped=`` carrying the controller's lumped-dynamics estimate, or None when the
  controller provides none (default False);
* controller: ``provides_lumped_estimate`` — it exposes ``lumped_estimate`` (..., n) for
  such observers (default False); ``has_reference_model`` — it logs the reference it
  actually tracks, η_R, as its diagnostic ``eta_R``, so the metrics can measure e = η − η_R
  (``metrics.tracking_error: reference_model``; default False);
* thruster fault: ``before_saturation`` — applied to the command before the thrust limits
  (default False: to the saturated thrust).

`check_contract` refuses a class that lacks a piece of its kind's contract or declares
an impossible value, with the class and the piece named; the registry applies it to
every built-in and plug-in component when it is registered, and the builder applies
`check_instance` to what it built.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any, ClassVar, Literal, Protocol, runtime_checkable

import numpy as np

__all__ = [
    "BuildContext", "Controller", "Observer", "Reference", "Current", "Disturbance", "ThrusterFault",
    "SensorFault", "Filter", "Sensor", "Allocation", "CONTRACTS", "DECLARATIONS", "ContractError", "check_contract",
    "check_instance", "context_of", "declared", "CONTEXT_FIELDS",
]


@dataclass(frozen=True)
class BuildContext:
    """What the builder can give a component besides its own parameters.

    vehicle : VehicleModel
        The **nominal** vehicle (what the method may know; never the true plant). For a
        model-uncertainty component (kind ``uncertainty``) it is the vehicle to perturb.
    dt : float
        The control period dt_control (s).
    rng : numpy.random.Generator or None
        A random stream of the component's own (only components that draw at build time).
    """

    vehicle: Any = None
    dt: float | None = None
    rng: np.random.Generator | None = None


CONTEXT_FIELDS = tuple(f.name for f in fields(BuildContext))


class ContractError(TypeError):
    """A component class lacks a piece of the contract of its kind."""


@runtime_checkable
class Controller(Protocol):
    """Thruster commands from feedback and the reference sample.

    ``reset(t0, feedback, ref)`` before the first step; ``step(t, feedback, ref)`` returns
    u_cmd (..., m) and advances the controller's own states by one control period;
    ``diagnostics`` is a dict of arrays logged each step (sliding variables, adaptive
    gains, ...). ``feedback`` is `simulation.Feedback` (η, ν, η̇ and, with an observer,
    its disturbance estimate); ``ref`` is `references.RefSample`. Arrays passed in are
    never modified.
    """

    context: ClassVar[tuple[str, ...]]
    provides_lumped_estimate: ClassVar[bool]

    def reset(self, t0: float, feedback, ref) -> None: ...
    def step(self, t: float, feedback, ref) -> np.ndarray: ...
    @property
    def diagnostics(self) -> dict[str, np.ndarray]: ...


@runtime_checkable
class Observer(Protocol):
    """State and disturbance estimates from measurements (`observers.base` has the conventions).

    y is the measured pose (..., 6) or, with ``measures = "state"``, [η_m, ν_m] (..., 12);
    ``update(t, y, u)`` gets sat(u_cmd) of the previous period (and ``lumped=`` if the
    class declares ``uses_controller_estimate``) and returns an `observers.base.Estimate`.
    """

    context: ClassVar[tuple[str, ...]]
    measures: Literal["pose", "state"]
    disturbance_kind: ClassVar[str | None]
    uses_controller_estimate: ClassVar[bool]

    def reset(self, t0: float, y0: np.ndarray) -> None: ...
    def update(self, t: float, y: np.ndarray, u: np.ndarray, **kw) -> Any: ...
    @property
    def diagnostics(self) -> dict[str, np.ndarray]: ...


@runtime_checkable
class Reference(Protocol):
    """A desired trajectory: ``ref(t)`` returns `references.RefSample` (η_d, η̇_d, η̈_d), (..., 6)."""

    def __call__(self, t: float) -> Any: ...


@runtime_checkable
class Current(Protocol):
    """An inertial current: ``sample(t, eta)`` v_c (..., 3) in m/s, ``rate(t)`` v̇_c in m/s².

    ``reset(t0, rng, batch_shape)`` before the first sample; calls are non-decreasing in t.
    """

    def reset(self, t0: float, rng, batch_shape: tuple = ()) -> None: ...
    def sample(self, t: float, eta: np.ndarray | None = None) -> np.ndarray: ...
    def rate(self, t: float) -> np.ndarray | float: ...


@runtime_checkable
class Disturbance(Protocol):
    """A body-frame generalised force: ``sample(t, eta)`` τ_d (..., 6) in N and N m."""

    def reset(self, t0: float, rng, batch_shape: tuple = ()) -> None: ...
    def sample(self, t: float, eta: np.ndarray | None = None) -> np.ndarray: ...


@runtime_checkable
class ThrusterFault(Protocol):
    """A thruster fault: ``apply(t, u)`` maps commands (..., m) to what the thrusters deliver.

    ``fault_active(t)`` says whether it acts at t (bool or batch-shaped bools);
    ``reset()`` clears captured state (e.g. a stuck value) before a run. Attributes read by
    the actuators and the builder: ``thrusters`` (0-based indices it acts on),
    ``before_saturation`` (bool: applied to the command before the limits, else to the
    saturated thrust; a declaration, default False), ``onset`` (s).
    """

    def reset(self) -> None: ...
    def apply(self, t: float, u: np.ndarray) -> np.ndarray: ...
    def fault_active(self, t: float) -> Any: ...


@runtime_checkable
class SensorFault(Protocol):
    """A sensor fault on one channel: ``apply(t, value)`` maps the true channel value to the faulted one.

    Attributes read by the sensor suite and the builder: ``channel`` (a channel name of
    `sensors.CHANNELS`), ``onset`` (s). ``fault_active(t)``: bool or batch-shaped bools.
    """

    def reset(self) -> None: ...
    def apply(self, t: float, value: np.ndarray) -> np.ndarray: ...
    def fault_active(self, t: float) -> Any: ...


@runtime_checkable
class Filter(Protocol):
    """A causal measurement filter: ``filter(y)`` returns the filtered y (..., 12), one sample per call."""

    context: ClassVar[tuple[str, ...]]

    def reset(self) -> None: ...
    def __call__(self, y: np.ndarray) -> np.ndarray: ...


@runtime_checkable
class Sensor(Protocol):
    """One measured quantity of the sensor suite (`sensors.Sensor`): its ``kind`` and noise settings."""

    kind: str


@runtime_checkable
class Allocation(Protocol):
    """Thruster allocation: ``allocate(tau)`` maps a body force (..., n) to commands (..., m)."""

    def __call__(self, tau: np.ndarray) -> np.ndarray: ...


#: kind -> (Protocol, members every class of that kind must have)
CONTRACTS: dict[str, tuple[type, tuple[str, ...]]] = {
    "controller": (Controller, ("reset", "step", "diagnostics")),
    "observer": (Observer, ("reset", "update", "diagnostics")),
    "reference": (Reference, ("__call__",)),
    "current": (Current, ("reset", "sample", "rate")),
    "disturbance": (Disturbance, ("reset", "sample")),
    "thruster_fault": (ThrusterFault, ("reset", "apply", "fault_active")),
    "sensor_fault": (SensorFault, ("reset", "apply", "fault_active")),
    "filter": (Filter, ("reset", "__call__")),
}

#: kind -> declaration -> (default, allowed values or None for any)
DECLARATIONS: dict[str, dict[str, tuple[Any, tuple | None]]] = {
    "observer": {
        "measures": ("pose", ("pose", "state")),
        "disturbance_kind": (None, ("lumped_acceleration", "drift", None)),
        "uses_controller_estimate": (False, (True, False)),
    },
    "controller": {"provides_lumped_estimate": (False, (True, False)), "has_reference_model": (False, (True, False))},
    "thruster_fault": {"before_saturation": (False, (True, False))},
}


def declared(kind: str, obj, name: str):
    """The value `obj` (a class or an instance) declares for `name`, or the contract's default."""
    default, _ = DECLARATIONS[kind][name]
    return getattr(obj, name, default)


def context_of(cls) -> tuple[str, ...]:
    """The `BuildContext` fields a component class declares in ``context`` (checked)."""
    ctx = getattr(cls, "context", ())
    if isinstance(ctx, str) or not all(isinstance(c, str) for c in ctx):
        raise ContractError(f"{getattr(cls, '__qualname__', cls)}.context must be a tuple of names, got {ctx!r}")
    unknown = [c for c in ctx if c not in CONTEXT_FIELDS]
    if unknown:
        raise ContractError(
            f"{getattr(cls, '__qualname__', cls)}.context names {', '.join(unknown)}; the build context has {', '.join(CONTEXT_FIELDS)}"
        )
    return tuple(ctx)


def _check_declarations(kind: str, obj, name: str) -> None:
    for attr, (_, allowed) in DECLARATIONS.get(kind, {}).items():
        value = declared(kind, obj, attr)
        if allowed is not None and not any(value is a or (value == a and type(value) is type(a)) for a in allowed):
            raise ContractError(f"{kind} {name}: {attr} must be one of {', '.join(map(repr, allowed))}, got {value!r}")
    if kind == "controller" and declared(kind, obj, "provides_lumped_estimate") and not hasattr(obj, "lumped_estimate"):
        raise ContractError(f"controller {name} declares provides_lumped_estimate but has no lumped_estimate")


def check_contract(kind: str, cls) -> None:
    """Raise `ContractError` naming the class and the missing piece if `cls` breaks its kind's contract."""
    name = getattr(cls, "__qualname__", repr(cls))
    _, need = CONTRACTS.get(kind, (None, ()))
    missing = [m for m in need if not hasattr(cls, m)]
    if missing:
        raise ContractError(f"{kind} {name} does not meet the {kind} contract: missing {', '.join(missing)}")
    context_of(cls)
    _check_declarations(kind, cls, name)


def check_instance(kind: str, obj) -> None:
    """`check_contract` for a built component (declarations may be set per instance)."""
    name = type(obj).__qualname__
    _check_declarations(kind, obj, name)
