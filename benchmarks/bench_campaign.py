"""Campaign throughput and memory: study 002's proposed controller, 200 s at 100 Hz, every fault on.

The bundled campaign `c002_faults` (random thruster-fault size and onset, random current
mean; the two sensor faults at 50 s) with N runs of the proposed method, on this machine:

1. batched, local process pool (`--workers`, default one per core; the pool never has more
   workers than batches): wall time, runs/s, vehicle-steps/s, and the peak resident memory
   (RSS) of each worker process, sampled every 0.2 s with psutil while the campaign runs, beside
   the largest child's ru_maxrss (resource.getrusage(RUSAGE_CHILDREN), read when the pool has
   ended; the workers are forked, so pages shared with this process count in both);
2. the same kind of runs one by one (batch size 1) on the same pool, for `--singles` runs:
   the speed-up of batching per run;
3. with ``--dask``: a Dask LocalCluster with 1 and then 2 worker processes on `--dask-runs`
   runs, the 2-worker speed-up.

The project's target is 1 000 runs in ≤ 20 s on 2 cores with ≤ 1 GB per worker. Wall time
counts `run_campaign` from its call to its return (spec checks, manifest and stored batches
included). A quick look (100 runs in two batches, no one-by-one runs):

    python benchmarks/bench_campaign.py --runs 100 --batch-size 50 --singles 0

The full one:

    python benchmarks/bench_campaign.py [--runs 1000] [--batch-size 500] [--workers 2] [--singles 8] [--dask]
"""

from __future__ import annotations

import argparse
import os
import resource
import tempfile
import threading
import time
from pathlib import Path

import psutil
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


class PeakRss:
    """Largest RSS (bytes) of every descendant process of this one, sampled while the block runs."""

    def __init__(self, every: float = 0.2):
        self.every, self.peak = every, {}
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._sample, daemon=True)

    def _sample(self) -> None:
        me = psutil.Process()
        while True:
            for p in me.children(recursive=True):
                try:
                    rss = p.memory_info().rss
                except psutil.Error:  # ended between the listing and the read
                    continue
                self.peak[p.pid] = max(self.peak.get(p.pid, 0), rss)
            if self._stop.wait(self.every):
                return

    def __enter__(self):
        self._thread.start()
        return self

    def __exit__(self, *exc):
        self._stop.set()
        self._thread.join()

    def describe(self) -> str:
        if not self.peak:
            return "no worker process seen"
        return ", ".join(f"{v / 2**30:.2f} GiB" for v in sorted(self.peak.values(), reverse=True))


def timed(spec: Path, out: Path, **kw) -> tuple[float, PeakRss]:
    with PeakRss() as rss:
        t0 = time.perf_counter()
        run_campaign(spec, out, **kw)
        wall = time.perf_counter() - t0
    return wall, rss


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=1000, help="runs of the proposed method (default 1000)")
    ap.add_argument("--duration", type=float, default=200.0, help="simulated seconds per run (default 200 s at 100 Hz)")
    ap.add_argument("--batch-size", type=int, default=500, help="runs per batch (default 500)")
    ap.add_argument("--workers", type=int, default=os.cpu_count(), help="local worker processes (default: one per core)")
    ap.add_argument("--singles", type=int, default=8, help="runs simulated one by one for the batching speed-up (0: skip)")
    ap.add_argument("--dask", action="store_true", help="also time a Dask LocalCluster with 1 and 2 workers")
    ap.add_argument("--dask-runs", type=int, default=250)
    args = ap.parse_args()
    if min(args.runs, args.batch_size, args.workers) < 1 or args.duration <= 0:
        ap.error("--runs, --batch-size and --workers must be at least 1, --duration positive")
    steps = round(args.duration / 0.01)
    workers = args.workers
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        spec = make_spec(tmp, "batched", args.runs, args.duration, args.batch_size)
        wall, rss = timed(spec, tmp / "batched", workers=workers)
        maxrss = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss * 1024  # KiB on Linux
        per_run = wall / args.runs
        n_batches = -(-args.runs // args.batch_size)
        print(f"batched ({n_batches} batch(es) of ≤ {args.batch_size}), local pool of {min(workers, n_batches)}: "
              f"{args.runs} runs × {steps} steps in {wall:.1f} s "
              f"= {args.runs / wall:.2f} runs/s, {args.runs * steps / wall:,.0f} vehicle-steps/s")
        print(f"peak RSS per worker process (sampled every 0.2 s): {rss.describe()}; "
              f"largest child's ru_maxrss: {maxrss / 2**30:.2f} GiB", flush=True)
        if args.singles:
            spec1 = make_spec(tmp, "singles", args.singles, args.duration, 1)
            wall1, _ = timed(spec1, tmp / "singles", workers=workers)
            print(f"one by one (batch size 1), local pool of {workers}: {args.singles} runs in {wall1:.1f} s "
                  f"= {args.singles / wall1:.3f} runs/s; batching speed-up {wall1 / args.singles / per_run:.1f}×")
        if args.dask:
            from distributed import LocalCluster

            bs = -(-args.dask_runs // 4)  # four batches: two per worker with 2 workers
            specd = make_spec(tmp, "dask", args.dask_runs, args.duration, bs)
            walls, peaks = {}, {}
            for n in (1, 2):
                with LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
                    walls[n], peaks[n] = timed(specd, tmp / f"dask{n}", scheduler=cluster.scheduler_address)
            print(f"Dask LocalCluster, {args.dask_runs} runs in batches of {bs}: 1 worker {walls[1]:.1f} s, "
                  f"2 workers {walls[2]:.1f} s, speed-up {walls[1] / walls[2]:.2f}×; peak RSS of the child processes "
                  f"(the Dask workers) with 2 workers: {peaks[2].describe()}")


if __name__ == "__main__":
    main()
