"""Many scenarios of one structure as one batched simulation (docs/concepts/frames.md and docs/concepts/batching.md).

A Monte Carlo batch is B scenarios that share their structure (vehicle, component
types, timing, feedback) and differ in numbers: fault sizes and onsets, current
statistics, gains, initial states, model errors, seeds. `build_batch` builds each
scenario as usual (so each is validated with its own file and line numbers), then
merges the B component objects of each role into one whose differing numeric
attributes carry a leading batch axis:

* a float (or 0-d array) that differs between runs becomes an array of shape
  ``(B,) + (1,) * r``, where ``r`` is the component class's ``batch_ranks[name]``
  or else its ``batch_rank`` (default 1: the value broadcasts against per-run
  vectors such as thruster commands ``(B, m)``; 0 where it acts on one number per
  run, e.g. a current's speed or a fault onset compared with the time);
* a float array of shape ``s`` that differs becomes ``(B,) + s``;
* anything else (strings, integers, index lists, flags, types), and the floats a
  class lists in ``batch_fixed`` (e.g. a sensor's sample rate), must be equal in
  every run, or the scenarios do not share a structure and `NotBatchable` names
  the attribute.

A sub-object whose class declares no ``batch_rank`` gets the rank its holder gives
that attribute (the holder's ``batch_ranks[name]``, else its ``batch_rank``), e.g.
the reaching law inside a controller: a class that sets ``batch_rank`` should mean
it for the parts it owns too. After merging, only what the simulation calls is
meaningful: derived objects a component keeps for other uses (e.g. a reference's
spline objects) may describe run 0 only. Diverged runs are frozen but their
controller keeps stepping; their logs are meaningful up to ``valid`` only.

Equal attributes are kept as they are, so a batch of identical runs is simulated
with the components of the first. Every run keeps its own plant (uncertainty), its
own initial state and its own random streams (one seed per run, `auvftc.streams`):
run i of a batch gives the results of run i simulated alone, to round-off.
"""

from __future__ import annotations

import copy
import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..simulation import Result, run_loop
from .build import Built, build, compute_metrics, event_onsets, kept_diagnostics

__all__ = ["NotBatchable", "stack", "build_batch", "BatchBuilt"]


class NotBatchable(ValueError):
    """The runs of a batch differ in structure (named attribute), not only in numbers."""


_FLOAT_SCALARS = (float, np.floating)


def _is_float_array(x) -> bool:
    return isinstance(x, np.ndarray) and x.dtype.kind == "f"


def same(a, b) -> bool:
    """Deep equality of component attributes (arrays by value, NaN equal to NaN)."""
    if a is b:
        return True
    if type(a) is not type(b):
        return False
    if isinstance(a, np.ndarray):
        return a.shape == b.shape and a.dtype == b.dtype and bool(np.array_equal(a, b, equal_nan=a.dtype.kind in "fc"))
    if isinstance(a, _FLOAT_SCALARS):
        return a == b or (a != a and b != b)
    if isinstance(a, (list, tuple)):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
    state_a, state_b = _state(a), _state(b)
    if state_a is not None:
        return state_a.keys() == state_b.keys() and all(same(state_a[k], state_b[k]) for k in state_a)
    try:
        return bool(a == b)
    except Exception:  # noqa: BLE001 - an object without a usable equality is not equal
        return False


def _state(obj) -> dict | None:
    """The attributes of a plain Python object (instance dict and slots), or None."""
    if isinstance(obj, (str, bytes, int, float, complex, bool, type(None), np.generic, np.ndarray, type)):
        return None
    if callable(obj) and not hasattr(obj, "__dict__"):
        return None
    out = dict(getattr(obj, "__dict__", {}))
    for cls in type(obj).__mro__:
        for name in getattr(cls, "__slots__", ()):
            if name not in ("__dict__", "__weakref__") and hasattr(obj, name):
                out[name] = getattr(obj, name)
    if not out and not hasattr(obj, "__dict__"):
        return None
    return out


def stack(objs: list, *, rank: int = 1, where: str = "component", memo: dict | None = None):
    """One object standing for the B objects `objs` (see the module docstring)."""
    memo = {} if memo is None else memo
    key = tuple(id(o) for o in objs)
    if key in memo:
        return memo[key]
    first = objs[0]
    if all(same(first, o) for o in objs[1:]):
        memo[key] = first
        return first
    kinds = {type(o) for o in objs}
    if len(kinds) > 1:
        raise NotBatchable(f"{where}: differs in type between runs ({', '.join(sorted(k.__name__ for k in kinds))})")
    if isinstance(first, bool) or isinstance(first, (int, np.integer, str, bytes)) or first is None:
        raise NotBatchable(f"{where}: differs between runs ({objs[0]!r} vs {next(o for o in objs if not same(o, first))!r}); only real numbers can vary within a batch")
    if isinstance(first, _FLOAT_SCALARS) or (_is_float_array(first) and first.ndim == 0):
        out = np.array(objs, dtype=float).reshape((len(objs),) + (1,) * rank)
    elif _is_float_array(first):
        shapes = {o.shape for o in objs}
        if len(shapes) > 1:
            raise NotBatchable(f"{where}: array shapes differ between runs ({sorted(shapes)})")
        out = np.stack(objs)
        out.setflags(write=first.flags.writeable)
    elif isinstance(first, (list, tuple)):
        if len({len(o) for o in objs}) > 1:
            raise NotBatchable(f"{where}: lengths differ between runs")
        items = [stack([o[i] for o in objs], rank=rank, where=f"{where}[{i}]", memo=memo) for i in range(len(first))]
        out = type(first)(items) if not hasattr(first, "_fields") else type(first)(*items)
    elif isinstance(first, dict):
        if any(o.keys() != first.keys() for o in objs):
            raise NotBatchable(f"{where}: keys differ between runs")
        out = {k: stack([o[k] for o in objs], rank=rank, where=f"{where}.{k}", memo=memo) for k in first}
    else:
        states = [_state(o) for o in objs]
        if states[0] is None or any(s is None or s.keys() != states[0].keys() for s in states):
            raise NotBatchable(f"{where}: {type(first).__name__} objects differ between runs and cannot be merged")
        r = getattr(type(first), "batch_rank", rank)
        ranks = getattr(type(first), "batch_ranks", {})
        for name in getattr(type(first), "batch_fixed", ()):
            if not all(same(s.get(name), states[0].get(name)) for s in states[1:]):
                raise NotBatchable(f"{where}.{name}: differs between runs; {type(first).__name__} needs one {name} for the whole batch")
        out = copy.copy(first)
        memo[key] = out
        for name in states[0]:
            value = stack([s[name] for s in states], rank=ranks.get(name, r), where=f"{where}.{name.lstrip('_')}", memo=memo)
            if dataclasses.is_dataclass(out) and getattr(type(out), "__dataclass_params__").frozen:
                object.__setattr__(out, name, value)
            else:
                setattr(out, name, value)
        return out
    memo[key] = out
    return out


@dataclass
class BatchBuilt:
    """The components of B scenarios merged along the batch axis, ready to run as one loop."""

    builts: list[Built]
    plants: list
    merged: dict[str, Any]
    eta0: np.ndarray
    nu0: np.ndarray
    seeds: list[int]

    @property
    def size(self) -> int:
        return len(self.builts)

    def run(self, progress=None, record: str = "all") -> Result:
        first = self.builts[0]
        m = first.scenario.model
        res = run_loop(
            plant=self.plants,
            eta0=self.eta0,
            nu0=self.nu0,
            timing=first.timing,
            limits=first.limits,
            feedback=first.feedback,
            nominal=first.nominal,
            seed=[np.random.SeedSequence(s) for s in self.seeds],
            progress=progress,
            record=record,
            keep_diagnostics=kept_diagnostics(m.metrics),
            **self.merged,
        )
        if first.observer is not None:
            res.attrs["observer"] = m.observer.type
            res.attrs["disturbance_kind"] = str(getattr(first.observer, "disturbance_kind", None))
        onsets = [event_onsets(b, m.metrics.fault_events) for b in self.builts]
        k = max((len(o) for o in onsets), default=0)
        padded = np.array([o + [np.nan] * (k - len(o)) for o in onsets], dtype=float).reshape(self.size, k)
        th = first.actuators.thrusters
        res.metrics = compute_metrics(res, m.metrics, onsets=padded, u_limits=(th.u_min, th.u_max))
        res.attrs.update(scenario=m.name, controller=m.controller.type, feedback=first.feedback, batch=self.size)
        return res


_ROLES = ("controller", "reference", "actuators", "environment", "sensors", "measurement_filter", "observer")
_SHARED = ("timing", "limits", "feedback")


def _role_specs(m) -> dict[str, Any]:
    """The scenario settings each merged component is built from (equal settings: equal objects)."""
    dump = lambda x: None if x is None else x.model_dump(mode="json")  # noqa: E731
    ref = dump(m.reference)
    if m.reference.prefilter is not None:  # the reference model starts at the initial pose
        ref = (ref, list(m.initial.eta))
    return {
        "controller": dump(m.controller),
        "reference": ref,
        "actuators": dump(m.actuators),
        "environment": dump(m.environment),
        "sensors": (dump(m.sensors.model_copy(update={"filter": None}))),
        "measurement_filter": dump(m.sensors.filter),
        "observer": dump(m.observer),
    }


def build_batch(scenarios: list) -> BatchBuilt:
    """Build B scenarios and merge them into one batched run; `NotBatchable` if their structures differ."""
    if not scenarios:
        raise ValueError("build_batch: no scenarios")
    builts = [build(s) for s in scenarios]
    first = builts[0]
    for name in _SHARED:
        for b in builts[1:]:
            if not same(getattr(first, name), getattr(b, name)):
                raise NotBatchable(f"{name}: differs between runs; a batch shares its {name}")
    for b in builts[1:]:
        if not same(first.nominal, b.nominal):
            raise NotBatchable("vehicle: the nominal vehicle differs between runs")
        if b.plant.dofs != first.plant.dofs or b.plant.m != first.plant.m:
            raise NotBatchable("vehicle: active DOFs or thruster count differ between runs")
    memo: dict = {}
    merged = {}
    specs = [_role_specs(b.scenario.model) for b in builts]
    for role in _ROLES:
        objs = [getattr(b, role) for b in builts]
        if all(sp[role] == specs[0][role] for sp in specs[1:]):
            merged[role] = objs[0]  # built from the same settings: the first run's object serves all
        else:
            merged[role] = stack(objs, where=role, memo=memo)
    return BatchBuilt(
        builts=builts,
        plants=[b.plant for b in builts],
        merged=merged,
        eta0=np.stack([b.eta0 for b in builts]),
        nu0=np.stack([b.nu0 for b in builts]),
        seeds=[int(b.scenario.model.seed) for b in builts],
    )
