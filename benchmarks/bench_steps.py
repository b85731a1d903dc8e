"""Wall time per control step of `auvftc.simulate` for every bundled scenario, beside PythonVehicleSimulator.

Each bundled scenario (`auvftc list scenarios`, or those named with --scenarios) is run
with its duration set to N control steps (``--steps``, default 20 000: duration =
N × dt_control, so a 1 ms scenario covers 20 s and a 0.1 s one 2 000 s); the metric
windows start at 0, and faults or events that would start at or after the shortened
end are left out (the table says so). The time of ``auvftc.simulate(scenario)`` (build,
loop and metrics) is divided by N; the "loop" column is the loop alone (`Result.wall_time`).

In the same process, between our repeats, Fossen's PythonVehicleSimulator runs
``simulate(N, 0.02, vehicle)`` for the REMUS 100 depth + heading autopilot
(``remus100('depthHeadingAutopilot', 30, 50, 1525, 0.5, 170)``, the vehicle of its main
program's option 9) and its time is divided by N too; "ratio" is ours / theirs. It is not
installed with auvftc and never copied into it: point the environment variable
``AUVFTC_PVS_PATH`` to a local copy of https://github.com/cybergalactic/PythonVehicleSimulator
(the repository folder, which holds ``src/python_vehicle_simulator``, or that ``src`` folder).
Its package imports matplotlib (nothing is plotted; the Agg backend is selected). Without
the variable, that column is skipped. Its loop appends each sample to its log with
``np.vstack``, so its cost per step grows with N: compare at the same N.

Before timing, every scenario runs once for 50 steps (numba kernels compiled or loaded
from their cache, imports done); each figure is the best of ``--repeat`` runs. The
linearity check runs one scenario (``--linearity``) at N and 2N steps. Absolute times
move by 2× with the machine and its load: compare ratios measured in one run. Run:

    AUVFTC_PVS_PATH=/path/to/PythonVehicleSimulator python benchmarks/bench_steps.py \\
        [--steps 20000] [--repeat 3] [--scenarios pd_bluerov2_helix s002_proposed_faults] \\
        [--linearity pd_bluerov2_helix]
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import auvftc
from auvftc.scenario import list_scenarios, load_scenario

PVS_ENV = "AUVFTC_PVS_PATH"
PVS_DT = 0.02  # s, the sample time of the reference run


def shortened(name: str, steps: int):
    """Bundled scenario `name` cut (or stretched) to `steps` control steps, metric windows from 0.

    Returns (scenario, dropped): the faults and events starting at or after the new end
    are removed (a build refuses them), `dropped` counts them.
    """
    sc = load_scenario(name)
    m = sc.model
    duration = steps * m.timing.dt_control
    m.timing.duration = duration
    m.metrics.t_start = 0.0
    m.metrics.estimation_t_end = None
    dropped = 0
    for owner, key in ((m.actuators, "faults"), (m.sensors, "faults"), (m.environment, "disturbances")):
        items = getattr(owner, key)
        kept = [s for s in items if _start(s) is None or _start(s) < duration]
        dropped += len(items) - len(kept)
        setattr(owner, key, kept)
    return sc, dropped


def _start(spec):
    for key in ("onset", "start"):
        v = getattr(spec, key, None)
        if v is not None:
            return float(v)
    return None


def time_ours(sc) -> tuple[float, float]:
    """(simulate wall time, loop wall time) of one run, s."""
    t0 = time.perf_counter()
    res = auvftc.simulate(sc)
    wall = time.perf_counter() - t0
    if not bool(res.ok):
        raise SystemExit(f"{sc.model.name}: the run did not finish ({res.reason}); its time would not be a per-step cost")
    return wall, float(res.wall_time)


def _bad_input(msg: str) -> None:
    print(msg, file=sys.stderr)
    sys.exit(2)


class Theirs:
    """PythonVehicleSimulator's `simulate` for the REMUS 100 depth + heading autopilot, from a local copy."""

    def __init__(self, path: str):
        root = Path(path).expanduser()
        src = root / "src" if (root / "src" / "python_vehicle_simulator").is_dir() else root
        if not (src / "python_vehicle_simulator" / "lib" / "mainLoop.py").is_file():
            _bad_input(
                f"{PVS_ENV}={path}: no python_vehicle_simulator/lib/mainLoop.py there or under src/ "
                "(point it to a copy of github.com/cybergalactic/PythonVehicleSimulator)"
            )
        os.environ.setdefault("MPLBACKEND", "Agg")
        sys.path.insert(0, str(src))
        try:
            from python_vehicle_simulator.lib.mainLoop import simulate
            from python_vehicle_simulator.vehicles.remus100 import remus100
        except ImportError as exc:
            _bad_input(f"{PVS_ENV}={path}: cannot import PythonVehicleSimulator ({exc})")
        self._simulate, self._vehicle = simulate, remus100
        self.source = src

    def time(self, steps: int) -> float:
        """Wall time (s) of simulate(steps, 0.02, vehicle) on a fresh vehicle (built untimed)."""
        vehicle = self._vehicle("depthHeadingAutopilot", 30, 50, 1525, 0.5, 170)
        t0 = time.perf_counter()
        self._simulate(steps, PVS_DT, vehicle)
        return time.perf_counter() - t0


def measure(name: str, steps: int, repeat: int, theirs: Theirs | None) -> dict:
    """Best-of-`repeat` µs per step of ours (simulate, loop) and theirs, interleaved run by run."""
    warm, _ = shortened(name, 50)
    time_ours(warm)
    sc, dropped = shortened(name, steps)
    best_sim = best_loop = best_theirs = float("inf")
    for _ in range(repeat):
        sim, loop = time_ours(sc)
        best_sim, best_loop = min(best_sim, sim), min(best_loop, loop)
        if theirs is not None:
            best_theirs = min(best_theirs, theirs.time(steps))
    us = 1e6 / steps
    return {
        "sim": best_sim * us,
        "loop": best_loop * us,
        "theirs": best_theirs * us if theirs is not None else None,
        "dropped": dropped,
        "dt": sc.model.timing.dt_control,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], epilog=f"environment: {PVS_ENV} = local copy of PythonVehicleSimulator")
    ap.add_argument("--steps", type=int, default=20_000, help="control steps per run (default 20000)")
    ap.add_argument("--repeat", type=int, default=3, help="runs per figure, the best is kept (default 3)")
    ap.add_argument("--scenarios", nargs="+", metavar="NAME", help="bundled scenarios to time (default: all)")
    ap.add_argument("--linearity", metavar="NAME", default="pd_bluerov2_helix",
                    help="scenario timed at N and 2N steps (default pd_bluerov2_helix; 'none' to skip)")
    args = ap.parse_args()
    if args.steps < 1 or args.repeat < 1:
        ap.error("--steps and --repeat must be at least 1")
    known = list(list_scenarios())
    names = args.scenarios or known
    for n in names + ([] if args.linearity == "none" else [args.linearity]):
        if n not in known:
            ap.error(f"unknown scenario {n!r}; bundled: {', '.join(known)}")
    pvs = os.environ.get(PVS_ENV)
    theirs = Theirs(pvs) if pvs else None
    if theirs is None:
        print(f"PythonVehicleSimulator column skipped: {PVS_ENV} is not set (a local copy of "
              "github.com/cybergalactic/PythonVehicleSimulator; see --help)\n")
    else:
        theirs.time(50)  # imports, first calls
    n = args.steps
    print(f"wall time per control step, N = {n} steps, best of {args.repeat}, after a 50-step warm-up run per scenario; "
          f"ours: auvftc.simulate (build + loop + metrics) / N, loop: the loop alone / N; "
          + ("theirs: PythonVehicleSimulator simulate(N, 0.02, remus100 depthHeadingAutopilot) / N, "
             f"timed between our repeats ({theirs.source})" if theirs else "theirs: not run")
          + "\n", flush=True)
    print("| scenario | dt_control [s] | ours µs/step | loop µs/step | theirs µs/step | ratio |")
    print("|---|---|---|---|---|---|")
    notes = []
    for name in names:
        r = measure(name, n, args.repeat, theirs)
        mark = ""
        if r["dropped"]:
            notes.append(f"{name}: {r['dropped']} fault(s)/event(s) starting at or after {n * r['dt']:g} s left out")
            mark = f" [{len(notes)}]"
        th = f"{r['theirs']:.1f}" if r["theirs"] is not None else "–"
        ratio = f"{r['sim'] / r['theirs']:.2f}" if r["theirs"] is not None else "–"
        print(f"| {name}{mark} | {r['dt']:g} | {r['sim']:.1f} | {r['loop']:.1f} | {th} | {ratio} |", flush=True)
    for i, text in enumerate(notes, 1):
        print(f"[{i}] {text}")
    if args.linearity != "none":
        print(f"\nlinearity, {args.linearity}: µs/step at N and 2N (best of {args.repeat})\n")
        print("| steps | ours µs/step | loop µs/step | theirs µs/step |")
        print("|---|---|---|---|")
        for steps in (n, 2 * n):
            r = measure(args.linearity, steps, args.repeat, theirs)
            th = f"{r['theirs']:.1f}" if r["theirs"] is not None else "–"
            print(f"| {steps} | {r['sim']:.1f} | {r['loop']:.1f} | {th} |", flush=True)


if __name__ == "__main__":
    main()
