"""Campaign throughput: study 002's proposed controller, 200 s at 100 Hz, every fault on.

The bundled campaign `c002_faults` (random thruster-fault size and onset, random current
mean; the two sensor faults at 50 s) with N runs of the proposed method, on this machine:

1. batched, local process pool (one worker per core): wall time, runs/s, vehicle-steps/s;
2. the same kind of runs one by one (batch size 1) on the same pool, for `--singles` runs:
   the speed-up of batching per run;
3. with ``--dask``: a Dask LocalCluster with 1 and then 2 worker processes on `--dask-runs`
   runs, the 2-worker speed-up.

The issue's target is 1 000 runs in ≤ 60 s on 2 cores.

    python benchmarks/bench_campaign.py [--runs 1000] [--batch-size 500] [--singles 8] [--dask]
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import yaml

from auvftc.campaign.runner import run_campaign
from auvftc.campaign.spec import load_campaign


def make_spec(tmp: Path, name: str, runs: int, duration: float, batch_size: int) -> Path:
    camp = load_campaign("c002_faults")
    spec = yaml.safe_load(Path(camp.file).read_text())
    spec.update(name=name, runs=runs, batch_size=batch_size)
    spec["methods"] = {"proposed": {"timing": {"duration": duration, "dt_control": 0.01}}}
    p = tmp / f"{name}.yaml"
    p.write_text(yaml.safe_dump(spec, allow_unicode=True))
    return p


def timed(spec: Path, out: Path, **kw) -> float:
    t0 = time.perf_counter()
    run_campaign(spec, out, **kw)
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=1000)
    ap.add_argument("--duration", type=float, default=200.0, help="simulated seconds per run (issue: 200 s at 100 Hz)")
    ap.add_argument("--batch-size", type=int, default=500)
    ap.add_argument("--singles", type=int, default=8, help="runs simulated one by one for the batching speed-up (0: skip)")
    ap.add_argument("--dask", action="store_true", help="also time a Dask LocalCluster with 1 and 2 workers")
    ap.add_argument("--dask-runs", type=int, default=250)
    args = ap.parse_args()
    steps = round(args.duration / 0.01)
    workers = os.cpu_count()
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        spec = make_spec(tmp, "batched", args.runs, args.duration, args.batch_size)
        wall = timed(spec, tmp / "batched", workers=workers)
        per_run = wall / args.runs
        print(f"batched (batch size {args.batch_size}), local pool of {workers}: {args.runs} runs × {steps} steps in {wall:.1f} s "
              f"= {args.runs / wall:.2f} runs/s, {args.runs * steps / wall:,.0f} vehicle-steps/s")
        if args.singles:
            spec1 = make_spec(tmp, "singles", args.singles, args.duration, 1)
            wall1 = timed(spec1, tmp / "singles", workers=workers)
            print(f"one by one (batch size 1), local pool of {workers}: {args.singles} runs in {wall1:.1f} s "
                  f"= {args.singles / wall1:.3f} runs/s; batching speed-up {wall1 / args.singles / per_run:.1f}×")
        if args.dask:
            from distributed import LocalCluster

            bs = -(-args.dask_runs // 4)  # four batches: two per worker with 2 workers
            specd = make_spec(tmp, "dask", args.dask_runs, args.duration, bs)
            walls = {}
            for n in (1, 2):
                with LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
                    walls[n] = timed(specd, tmp / f"dask{n}", scheduler=cluster.scheduler_address)
            print(f"Dask LocalCluster, {args.dask_runs} runs in batches of {bs}: 1 worker {walls[1]:.1f} s, "
                  f"2 workers {walls[2]:.1f} s, speed-up {walls[1] / walls[2]:.2f}×")


if __name__ == "__main__":
    main()
