"""Many scenarios of one structure as one batched simulation (docs/concepts/batching.md).

A Monte Carlo batch is B scenarios that share their structure (vehicle, component
types, timing, feedback, metric settings) and differ in numbers: fault sizes and onsets,
current statistics, gains, initial states, model errors, seeds. `build_batch` validates
every run's parameters with its own file and line numbers, then builds each component
**once** from the runs' parameters (`scenario.build.assemble`): a parameter its
component declares `PerRun` (`auvftc.parameters`) and that differs between runs arrives
stacked along a leading batch axis; any other difference is structural and raises
`NotBatchable` naming the key.

Every run keeps its own plant (model uncertainty), its own initial state and its own
random streams (one seed per run, `auvftc.streams`): run i of a batch gives the results
of run i simulated alone, to round-off. Diverged runs are frozen but their controller
keeps stepping; their logs are meaningful up to ``valid`` only.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..simulation import Result, run_loop
from .build import Built, NotBatchable, assemble, compute_metrics, event_onsets, kept_diagnostics

__all__ = ["NotBatchable", "build_batch", "BatchBuilt"]


@dataclass
class BatchBuilt:
    """The components of B scenarios, built once along the batch axis, ready to run as one loop."""

    built: Built

    @property
    def size(self) -> int:
        return len(self.built.runs)

    @property
    def seeds(self) -> list[int]:
        return [int(sc.model.seed) for sc in self.built.runs]

    def run(self, progress=None, record: str = "all") -> Result:
        b = self.built
        m = b.scenario.model
        plants = b.plant if isinstance(b.plant, list) else [b.plant]
        eta0 = b.eta0 if b.eta0.ndim == 2 else b.eta0[None]
        nu0 = b.nu0 if b.nu0.ndim == 2 else b.nu0[None]
        res = run_loop(
            plant=plants,
            controller=b.controller,
            reference=b.reference,
            actuators=b.actuators,
            timing=b.timing,
            eta0=eta0,
            nu0=nu0,
            environment=b.environment,
            sensors=b.sensors,
            measurement_filter=b.measurement_filter,
            feedback=b.feedback,
            observer=b.observer,
            nominal=b.nominal,
            seed=[np.random.SeedSequence(s) for s in self.seeds],
            limits=b.limits,
            progress=progress,
            record=record,
            keep_diagnostics=kept_diagnostics(m.metrics),
        )
        if b.observer is not None:
            res.attrs["observer"] = m.observer.type
            res.attrs["disturbance_kind"] = str(getattr(b.observer, "disturbance_kind", None))
        onsets = event_onsets(b, m.metrics.fault_events)
        onsets = onsets if onsets.ndim == 2 else onsets[None]
        th = b.actuators.thrusters
        res.metrics = compute_metrics(res, m.metrics, onsets=onsets, u_limits=(th.u_min, th.u_max))
        res.attrs.update(scenario=m.name, controller=m.controller.type, feedback=b.feedback, batch=self.size)
        return res


def build_batch(scenarios: list) -> BatchBuilt:
    """Build B scenarios as one batched run; `NotBatchable` if their structures differ."""
    if not scenarios:
        raise ValueError("build_batch: no scenarios")
    return BatchBuilt(assemble(list(scenarios)))
