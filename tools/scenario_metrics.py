"""Dump or compare the metrics of every bundled scenario (a refactoring check, not a test).

    python tools/scenario_metrics.py dump OUT.json [NAME ...]   # simulate, write {name: metrics}
    python tools/scenario_metrics.py compare OLD.json NEW.json  # list every metric that differs

`compare` prints each differing metric with its relative difference and exits 1 if any
differ by more than --rtol (default 0: bit-identical).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from concurrent.futures import ProcessPoolExecutor


def _one(name: str):
    import numpy as np

    from auvftc import load_scenario, simulate

    res = simulate(load_scenario(name))
    out = {}
    for k, v in res.metrics.items():
        a = np.asarray(v)
        if a.dtype.kind in "USO":  # status strings (a 0-d array for one run)
            out[k] = a.astype(str).tolist()
        else:
            out[k] = a.astype(float).tolist()
    out["_status"] = str(res.status)
    return name, out


def dump(path: str, names: list[str], jobs: int) -> None:
    from auvftc import list_scenarios

    names = names or sorted(list_scenarios())
    with ProcessPoolExecutor(jobs) as ex:
        results = dict(ex.map(_one, names))
    with open(path, "w") as f:
        json.dump(results, f, indent=1, sort_keys=True)
    print(f"wrote {len(results)} scenarios to {path}")


def _flat(x, key=""):
    if isinstance(x, list):
        for i, v in enumerate(x):
            yield from _flat(v, f"{key}[{i}]")
    else:
        yield key, x


def compare(old: str, new: str, rtol: float) -> int:
    a, b = json.load(open(old)), json.load(open(new))
    worst = 0.0
    n_diff = 0
    for name in sorted(set(a) | set(b)):
        if name not in a or name not in b:
            print(f"{name}: only in {'new' if name in b else 'old'}")
            n_diff += 1
            continue
        for k in sorted(set(a[name]) | set(b[name])):
            va, vb = a[name].get(k), b[name].get(k)
            if va is None or vb is None:
                print(f"{name}.{k}: only in {'new' if va is None else 'old'}")
                n_diff += 1
                continue
            fa, fb = dict(_flat(va)), dict(_flat(vb))
            for sub in fa:
                x, y = fa[sub], fb.get(sub)
                if x == y or (isinstance(x, float) and isinstance(y, float) and math.isnan(x) and math.isnan(y)):
                    continue
                if isinstance(x, str) or isinstance(y, str) or y is None:
                    print(f"{name}.{k}{sub}: {x!r} -> {y!r}")
                    n_diff += 1
                    continue
                rel = abs(x - y) / max(abs(x), abs(y), 1e-300)
                worst = max(worst, rel)
                n_diff += 1
                print(f"{name}.{k}{sub}: {x!r} -> {y!r} (rel {rel:.3g})")
    print(f"{n_diff} differing values, worst relative difference {worst:.3g}")
    return 1 if worst > rtol or (n_diff and rtol == 0) else 0


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="cmd", required=True)
    d = sub.add_parser("dump")
    d.add_argument("out")
    d.add_argument("names", nargs="*")
    d.add_argument("--jobs", type=int, default=2)
    c = sub.add_parser("compare")
    c.add_argument("old")
    c.add_argument("new")
    c.add_argument("--rtol", type=float, default=0.0)
    args = p.parse_args()
    if args.cmd == "dump":
        dump(args.out, args.names, args.jobs)
        return 0
    return compare(args.old, args.new, args.rtol)


if __name__ == "__main__":
    sys.exit(main())
