"""Where a control step's time goes: µs per step in each component call of one scenario.

The scenario (default s002_proposed_faults) is cut to N control steps as in
bench_steps.py, built with `auvftc.scenario.build.build`, and the built components' calls
are wrapped with timers from outside — nothing in the loop changes:

    reference     the reference's __call__
    environment   environment.sample and environment.current_rate
    sensors       sensors.measure
    filter        the measurement filter's __call__
    observer      observer.reset and observer.update
    controller    controller.step
    actuators     the actuators' __call__ and active, the thrusters' saturate and force
    integrate     the plant's RK4 substeps (auvftc.simulation.rk4_steps)
    loop / rest   the rest of the loop's wall time: logging, feedback assembly, checks

Times are exclusive (a wrapped call made inside another one counts only for itself) and
cover the loop's timed span only: the counts restart when controller.reset, the last call
before that span, returns. Every
wrapped call costs a little itself; the table shows the loop's time with and without the
wrappers, and the timer cost per wrapped call, measured on a no-op. Each figure is the
best of --repeat runs after a 50-step warm-up run (numba kernels compiled or loaded). Run
it before and after a change to see which phase moved:

    python benchmarks/bench_phases.py [--scenario s002_proposed_faults] [--steps 20000] [--repeat 3]
"""

from __future__ import annotations

import argparse
import time
from contextlib import ExitStack, contextmanager

import auvftc.simulation as simulation
from auvftc.scenario import list_scenarios
from auvftc.scenario.build import build

from bench_steps import shortened

PHASES = ("reference", "environment", "sensors", "filter", "observer", "controller", "actuators", "integrate")


class Timers:
    """Exclusive wall time per phase: nested timed calls are subtracted from their caller."""

    def __init__(self):
        self.total = dict.fromkeys(PHASES, 0.0)
        self.calls = dict.fromkeys(PHASES, 0)
        self._stack: list[float] = []  # time spent in timed children of each open call

    def zero(self) -> None:
        """Forget what was counted so far (call outside any timed call)."""
        for p in PHASES:
            self.total[p], self.calls[p] = 0.0, 0

    def wrap(self, phase: str, fn):
        clock, stack, total, calls = time.perf_counter, self._stack, self.total, self.calls

        def timed(*args, **kwargs):
            stack.append(0.0)
            t0 = clock()
            try:
                return fn(*args, **kwargs)
            finally:
                dt = clock() - t0
                inner = stack.pop()
                total[phase] += dt - inner
                calls[phase] += 1
                if stack:
                    stack[-1] += dt

        return timed


class _Timed:
    """Stands in for a component called as a function (its __call__ is looked up on the type,
    so it cannot be wrapped on the instance); `attrs` replace some of its attributes."""

    def __init__(self, obj, call=None, **attrs):
        self._obj, self._call = obj, call
        vars(self).update(attrs)

    def __call__(self, *args, **kwargs):
        return self._call(*args, **kwargs)

    def __getattr__(self, name):
        return getattr(self._obj, name)


@contextmanager
def _patched(obj, name: str, value):
    """Set attribute `name` of `obj` (a fresh component, or a module) to `value` for the block, then restore it."""
    had = name in vars(obj)
    old = vars(obj).get(name)
    setattr(obj, name, value)
    try:
        yield
    finally:
        if had:
            setattr(obj, name, old)
        else:
            delattr(obj, name)


def instrument(built, timers: Timers, stack: ExitStack) -> None:
    """Wrap the built components' calls with `timers` (undone when `stack` closes)."""
    w = timers.wrap

    def method(obj, name, phase):
        if obj is not None and hasattr(obj, name):
            stack.enter_context(_patched(obj, name, w(phase, getattr(obj, name))))

    built.reference = _Timed(built.reference, w("reference", built.reference))
    if built.measurement_filter is not None:
        built.measurement_filter = _Timed(built.measurement_filter, w("filter", built.measurement_filter))
    method(built.environment, "sample", "environment")
    method(built.environment, "current_rate", "environment")
    method(built.sensors, "measure", "sensors")
    method(built.observer, "reset", "observer")
    method(built.observer, "update", "observer")
    ctrl_reset = built.controller.reset

    def reset_then_zero(*args, **kwargs):  # the loop's timed span starts when this returns
        out = ctrl_reset(*args, **kwargs)
        timers.zero()
        return out

    stack.enter_context(_patched(built.controller, "reset", reset_then_zero))
    method(built.controller, "step", "controller")
    # the loop's own calls of the thrusters (a frozen object shared with the plant) go through a stand-in
    act, thr = built.actuators, built.actuators.thrusters
    thrusters = _Timed(thr, saturate=w("actuators", thr.saturate), force=w("actuators", thr.force))
    built.actuators = _Timed(act, w("actuators", act), thrusters=thrusters, active=w("actuators", act.active))
    stack.enter_context(_patched(simulation, "rk4_steps", w("integrate", simulation.rk4_steps)))


def run_once(sc, timed: bool):
    """(loop wall time s, Timers or None) of one run of scenario `sc`."""
    built = build(sc)
    timers = Timers() if timed else None
    with ExitStack() as stack:
        if timed:
            instrument(built, timers, stack)
        res = built.run()
    if not bool(res.ok):
        raise SystemExit(f"{sc.model.name}: the run did not finish ({res.reason})")
    return float(res.wall_time), timers


def timer_cost(n: int = 100_000) -> float:
    """Seconds a wrapped no-op call costs more than the bare call."""
    t = Timers()

    def noop():
        return None

    f = t.wrap("reference", noop)
    best = float("inf")
    for _ in range(3):
        t0 = time.perf_counter()
        for _ in range(n):
            f()
        t1 = time.perf_counter()
        for _ in range(n):
            noop()
        t2 = time.perf_counter()
        best = min(best, ((t1 - t0) - (t2 - t1)) / n)
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scenario", default="s002_proposed_faults", help="bundled scenario (default s002_proposed_faults)")
    ap.add_argument("--steps", type=int, default=20_000, help="control steps (default 20000)")
    ap.add_argument("--repeat", type=int, default=3, help="runs, the best is kept (default 3)")
    args = ap.parse_args()
    if args.steps < 1 or args.repeat < 1:
        ap.error("--steps and --repeat must be at least 1")
    if args.scenario not in list_scenarios():
        ap.error(f"unknown scenario {args.scenario!r}; bundled: {', '.join(list_scenarios())}")
    warm, _ = shortened(args.scenario, 50)
    run_once(warm, True)
    sc, dropped = shortened(args.scenario, args.steps)
    bare = min(run_once(sc, False)[0] for _ in range(args.repeat))
    best = None
    for _ in range(args.repeat):
        wall, timers = run_once(sc, True)
        if best is None or wall < best[0]:
            best = (wall, timers)
    wall, timers = best
    n = args.steps
    us = 1e6 / n
    cost = timer_cost()
    note = f"; {dropped} fault(s)/event(s) starting after the cut end left out" if dropped else ""
    print(f"{args.scenario}, N = {n} control steps (dt_control {sc.model.timing.dt_control:g} s, "
          f"{sc.model.timing.substeps} plant substep(s)), best of {args.repeat}{note}\n")
    print("| phase | µs/step | share | calls/step |")
    print("|---|---|---|---|")
    for p in PHASES:
        if timers.calls[p] == 0:
            print(f"| {p} | – | – | 0 |")
            continue
        print(f"| {p} | {timers.total[p] * us:.1f} | {timers.total[p] / wall:.0%} | {timers.calls[p] / n:.2f} |")
    rest = wall - sum(timers.total.values())
    print(f"| loop / rest | {rest * us:.1f} | {rest / wall:.0%} | |")
    print(f"| **loop, timed** | {wall * us:.1f} | 100% | |")
    calls = sum(timers.calls.values()) / n
    print(f"\nloop without the timers: {bare * us:.1f} µs/step; timer cost {1e6 * cost:.2f} µs per wrapped call × "
          f"{calls:.1f} calls/step ≈ {1e6 * cost * calls:.1f} µs/step, inside the phases")


if __name__ == "__main__":
    main()
