"""Wall time and CPU time of `auvftc reproduce` (all studies by default), run as a subprocess.

Runs ``python -m auvftc.cli reproduce PAPER [--quick] --jobs J --out DIR`` with this
interpreter (so the `auvftc` of this environment, or of PYTHONPATH), into a temporary
folder unless --out is given, and prints its wall time, the CPU time (user + system) of the
command and every process it waited for (its worker pool; resource.getrusage(RUSAGE_CHILDREN)
before and after), the CPU/wall ratio and the largest ru_maxrss among them. The command's
own output is discarded unless --show-output. The full run takes tens of minutes; --quick
(shortened runs, fewer seeds; not the papers' settings) a few.

    python benchmarks/bench_reproduce.py [--quick] [--paper all] [--jobs 0] [--out DIR] [--show-output]
"""

from __future__ import annotations

import argparse
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--paper", default="all", help="study key, comma list or 'all' (default all)")
    ap.add_argument("--quick", action="store_true", help="time `reproduce --quick` (shortened runs, fewer seeds)")
    ap.add_argument("--jobs", type=int, default=0, help="the command's --jobs (default 0: one process per core)")
    ap.add_argument("--out", type=Path, help="output folder to keep (default: a temporary folder, removed)")
    ap.add_argument("--show-output", action="store_true", help="let the command print to this terminal")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        out = args.out or Path(tmp) / "reproduce"
        cmd = [sys.executable, "-m", "auvftc.cli", "reproduce", args.paper, "--jobs", str(args.jobs), "--out", str(out)]
        if args.quick:
            cmd.append("--quick")
        sink = None if args.show_output else subprocess.DEVNULL
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        proc = subprocess.run(cmd, stdout=sink, stderr=None if args.show_output else subprocess.PIPE, text=True)
        wall = time.perf_counter() - t0
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode != 0:
        tail = (proc.stderr or "").strip().splitlines()[-1:] or [""]
        sys.exit(f"`{' '.join(cmd[1:])}` exited with status {proc.returncode}: {tail[0]}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    label = f"auvftc reproduce {args.paper}" + (" --quick" if args.quick else "") + f" --jobs {args.jobs}"
    print(f"{label}: wall {wall:.1f} s ({wall / 60:.1f} min), CPU {cpu:.1f} s (user + system of the command and its "
          f"workers), CPU/wall {cpu / wall:.2f}; largest ru_maxrss among them {after.ru_maxrss / 2**20:.2f} GiB")


if __name__ == "__main__":
    main()
