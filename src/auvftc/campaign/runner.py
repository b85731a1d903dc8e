"""Running a campaign: batches of runs on local processes or a Dask cluster, stored as they finish.

Work is split into batches of `batch_size` run indices; every batch runs all methods
on the same run indices (paired). A finished batch is written at once, atomically, as
``batches/batch-NNNNN.parquet`` (one row per run × method: parameters drawn, seed,
status, every scalar metric) and, with ``timeseries: true``, as
``timeseries/batch-NNNNN-<method>.nc``. With ``resume`` the batches already on disk are
skipped; since every run's draws and seed depend only on the campaign seed and the
run index, a resumed campaign yields exactly the rows of an uninterrupted one, for any
batch size or executor.

Executors: a local process pool (default, one worker per core) or an existing Dask
distributed scheduler (``scheduler="tcp://host:port"``); no home-made distribution layer.

Batching: a batch is the unit of scheduling and storage, and each method's runs of a
batch are simulated together along the leading array axis in one loop
(`auvftc.scenario.batch`); per-run results do not depend on the batch size.
"""

from __future__ import annotations

import os
import time
from pathlib import Path
from typing import Callable

import numpy as np
import pandas as pd

from .spec import Campaign, load_campaign

__all__ = ["run_batch", "run_campaign", "batch_plan", "load_rows"]


def batch_plan(n_runs: int, batch_size: int) -> list[list[int]]:
    return [list(range(a, min(a + batch_size, n_runs))) for a in range(0, n_runs, batch_size)]


def _scalar_metrics(metrics: dict, j: int) -> dict:
    """Run j's scalar metrics of a batched result (metric arrays have the batch axis first)."""
    out = {}
    for k, v in metrics.items():
        if k == "status":
            continue
        try:
            out[f"m_{k}"] = float(np.asarray(v)[j])
        except (TypeError, ValueError, IndexError):
            pass
    return out


def run_batch(campaign: Campaign, run_indices: list[int], with_timeseries: bool = False):
    """Rows (DataFrame) of one batch: every method on every run index; optional time series.

    Each method's runs are simulated together along the batch axis (`scenario.batch`).
    Runs that do not share a structure (`NotBatchable`, e.g. a randomised integer) are
    simulated as batches of one, through the same code, so every row is the same for any
    batch size.
    """
    import yaml

    from ..scenario import scenario_from_text
    from ..scenario.batch import NotBatchable, build_batch

    rows, series = [], {}
    params = {i: campaign.run_parameters(i) for i in run_indices}
    for method in campaign.spec.methods:
        dumper = getattr(yaml, "CSafeDumper", yaml.SafeDumper)
        scenarios = [
            scenario_from_text(yaml.dump(campaign.scenario_data(method, i), Dumper=dumper, allow_unicode=True), f"run {i} {method}", check=False)
            for i in run_indices
        ]
        try:
            groups = [(list(run_indices), build_batch(scenarios))]
        except NotBatchable:
            groups = [([i], build_batch([sc])) for i, sc in zip(run_indices, scenarios)]
        datasets = []
        for indices, batch in groups:
            res = batch.run(record="all" if with_timeseries else "metrics")  # rows need only the metrics
            for j, i in enumerate(indices):
                values, seed = params[i]
                # no wall times in the rows: the stored content must not depend on the machine's load
                row = {"run": i, "method": method, "seed": seed, "status": str(res.status[j]), "reason": str(res.reason[j]),
                       "t_diverged": float(res.t_diverged[j])}
                row.update({f"p_{k}": (float(v) if isinstance(v, (int, float)) else str(v)) for k, v in values.items()})
                row.update(_scalar_metrics(res.metrics, j))
                rows.append(row)
            if with_timeseries:
                ds = res.to_xarray().drop_vars(["status", "reason"])
                datasets.append(ds.assign_coords(run=list(indices)))
        if with_timeseries and datasets:
            import xarray as xr

            series[method] = xr.concat(datasets, dim="run") if len(datasets) > 1 else datasets[0]
    return pd.DataFrame(rows), series


def _write_batch(out: Path, b: int, df: pd.DataFrame, series: dict) -> None:
    bdir = out / "batches"
    bdir.mkdir(parents=True, exist_ok=True)
    for method, ds in series.items():
        tdir = out / "timeseries"
        tdir.mkdir(exist_ok=True)
        tmp = tdir / f".batch-{b:05d}-{method}.nc.tmp"
        ds.to_netcdf(tmp, encoding={v: {"zlib": True, "complevel": 4} for v in ds.data_vars if ds[v].dtype.kind in "fb"})
        os.replace(tmp, tdir / f"batch-{b:05d}-{method}.nc")
    tmp = bdir / f".batch-{b:05d}.parquet.tmp"
    df.to_parquet(tmp, index=False)
    os.replace(tmp, bdir / f"batch-{b:05d}.parquet")  # the parquet file marks the batch as done


def load_rows(out: Path) -> pd.DataFrame:
    files = sorted(Path(out).glob("batches/batch-*.parquet"))
    if not files:
        return pd.DataFrame()
    return pd.concat([pd.read_parquet(f) for f in files], ignore_index=True).sort_values(["run", "method"], ignore_index=True)


def _batch_task(campaign_path: str, indices: list[int], with_ts: bool):
    camp = load_campaign(campaign_path)
    return run_batch(camp, indices, with_ts)


def run_campaign(
    campaign_path: str | Path,
    out: str | Path,
    *,
    resume: bool = False,
    scheduler: str | None = None,
    workers: int | None = None,
    batch_size: int | None = None,
    on_batch: Callable[[int, int, float], None] | None = None,
) -> dict:
    """Run (or resume) a campaign; returns counts. Batches already on disk are skipped with `resume`.

    ``on_batch(batch, runs_done, elapsed)`` is called once at the start (batch −1, with the
    runs already on disk) and after every stored batch; `runs_done` counts run × method
    rows including those already on disk.
    """
    camp = load_campaign(campaign_path)
    out = Path(out)
    done_files = sorted(out.glob("batches/batch-*.parquet"))
    if done_files and not resume:
        raise ValueError(f"--out {out}: already holds {len(done_files)} finished batches; pass --resume to continue, or choose another folder")
    out.mkdir(parents=True, exist_ok=True)
    bs = batch_size or camp.spec.batch_size
    plan = batch_plan(camp.n_runs, bs)
    spec_copy = out / "campaign.yaml"
    if spec_copy.exists() and resume:
        import yaml

        prev = yaml.safe_load(spec_copy.read_text()).get("_batch_size")
        if prev is not None and prev != bs:
            raise ValueError(f"--resume: the folder was started with batch size {prev}, not {bs}")
    spec_copy.write_text(camp.text + f"\n# written by auvftc campaign run\n_batch_size: {bs}\n")
    todo = [(b, idx) for b, idx in enumerate(plan) if not (out / "batches" / f"batch-{b:05d}.parquet").exists()]
    runs_per_batch = len(camp.spec.methods)
    t0 = time.perf_counter()
    already = (camp.n_runs - sum(len(idx) for _, idx in todo)) * runs_per_batch
    n_done = 0
    if on_batch:
        on_batch(-1, already, 0.0)
    path = str(Path(camp.file).resolve())

    def store(futs, as_completed) -> None:
        """Write every batch as soon as its future completes (the same for both executors)."""
        nonlocal n_done
        for fut in as_completed(futs):
            b = futs[fut]
            df, series = fut.result()
            _write_batch(out, b, df, series)
            n_done += len(plan[b]) * runs_per_batch
            if on_batch:
                on_batch(b, already + n_done, time.perf_counter() - t0)

    if scheduler:
        from distributed import Client, as_completed

        with Client(scheduler) as client:
            store({client.submit(_batch_task, path, idx, camp.spec.timeseries, key=f"{camp.spec.name}-batch-{b}", retries=3): b
                   for b, idx in todo}, as_completed)
    else:
        from concurrent.futures import ProcessPoolExecutor, as_completed

        ex = ProcessPoolExecutor(max_workers=workers or os.cpu_count())
        try:
            store({ex.submit(_batch_task, path, idx, camp.spec.timeseries): b for b, idx in todo}, as_completed)
        except BaseException:
            ex.shutdown(wait=False, cancel_futures=True)
            raise
        ex.shutdown()
    total = camp.n_runs * runs_per_batch
    return {"batches": len(plan), "skipped": len(plan) - len(todo), "runs": total, "run_now": n_done,
            "wall_time_s": time.perf_counter() - t0}
