"""Running a campaign: batches of runs on local processes or a Dask cluster, stored as they finish.

Work is split into batches of `batch_size` run indices; every batch runs all methods
on the same run indices (paired). A finished batch is written at once, atomically, as
``batches/batch-NNNNN.parquet`` (one row per run × method: parameters drawn, seed,
status, time of divergence, every scalar metric — NaN for a run that did not end
``ok``) and, with ``timeseries: true``, as ``timeseries/batch-NNNNN-<method>.nc``, then
recorded with its checksum in the folder's manifest (`campaign.manifest`). With
``resume`` the batches stored intact are skipped and damaged ones recomputed, after
checking that the campaign is the one that started the folder; since every run's
draws and seed depend only on the campaign seed and the run index, a resumed campaign
yields exactly the rows of an uninterrupted one, for any executor.

Executors: a local process pool (default, one worker per core) or an existing Dask
distributed scheduler (``scheduler="tcp://host:port"``); no home-made distribution layer.
Every task carries the campaign itself (no file is re-read by a worker) and returns
the campaign's fingerprint with its rows, which are checked before storing; Dask task
keys name the folder and the fingerprint, so two campaigns never share a result.
Local workers ignore SIGINT (the main process stops them) and exit by themselves when
the main process is gone, however it ended. A lost Dask scheduler raises `ClusterLost`;
no workers for `wait_workers` seconds raises `NoWorkers` (a `ClusterLost`).

Batching: a batch is the unit of scheduling and storage, and each method's runs of a
batch are simulated together along the leading array axis in one loop
(`auvftc.scenario.batch`); per-run results do not depend on the batch size.
"""

from __future__ import annotations

import hashlib
import os
import signal
import threading
import time
from pathlib import Path
from typing import Callable

import numpy as np
import pandas as pd

from ..storage import atomic_write, check_out_folder, safe_name
from .manifest import JOURNAL, MANIFEST, Manifest, ManifestError, batch_file, determinants, file_record, fingerprint
from .spec import Campaign, load_campaign

__all__ = ["run_batch", "run_campaign", "batch_plan", "load_rows", "ClusterLost", "NoWorkers", "CampaignFolderError"]


class ClusterLost(RuntimeError):
    """The Dask scheduler cannot be reached or went away; the stored batches stay resumable."""


class NoWorkers(ClusterLost):
    """No Dask worker was connected for longer than the allowed wait."""


class CampaignFolderError(ValueError):
    """The output folder cannot be used as asked (holds other batches, a different campaign, ...)."""


def batch_plan(n_runs: int, batch_size: int) -> list[range]:
    """Run indices of every batch (ranges: nothing is materialised per run)."""
    return [range(a, min(a + batch_size, n_runs)) for a in range(0, n_runs, batch_size)]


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


def run_batch(campaign: Campaign, run_indices, with_timeseries: bool = False):
    """Rows (DataFrame) of one batch: every method on every run index; optional time series.

    Each method's runs are simulated together along the batch axis (`scenario.batch`).
    Runs that do not share a structure (a randomised key that is not per run,
    `Campaign.fixed_keys`, or `NotBatchable`) are simulated as batches of one, through the
    same code, so every row is the same for any batch size.
    """
    from ..scenario import scenario_from_data
    from ..scenario.batch import NotBatchable, build_batch

    rows, series = [], {}
    run_indices = list(run_indices)
    params = {i: campaign.run_parameters(i) for i in run_indices}
    for method in campaign.spec.methods:
        # the drawn numbers go straight into the validated scenario model (no YAML text in between)
        scenarios = [scenario_from_data(campaign.scenario_data(method, i), f"run {i} {method}") for i in run_indices]
        groups = None
        if not campaign.fixed_keys:  # every randomised key may differ per run (the components declare it)
            try:
                groups = [(list(run_indices), build_batch(scenarios))]
            except NotBatchable:  # a structural difference the declarations do not show (e.g. a list of another length)
                groups = None
        if groups is None:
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
                metrics = _scalar_metrics(res.metrics, j)
                if row["status"] != "ok":  # metrics of a diverged run are missing, never ordinary-looking numbers
                    metrics = dict.fromkeys(metrics, float("nan"))
                row.update(metrics)
                rows.append(row)
            if with_timeseries:
                ds = res.to_xarray().drop_vars(["status", "reason"])
                datasets.append(ds.assign_coords(run=list(indices)))
        if with_timeseries and datasets:
            import xarray as xr

            series[method] = xr.concat(datasets, dim="run") if len(datasets) > 1 else datasets[0]
    return pd.DataFrame(rows), series


def _write_batch(out: Path, b: int, df: pd.DataFrame, series: dict) -> dict:
    """Store one batch atomically; returns its journal record (files with size and checksum)."""
    bdir = out / "batches"
    bdir.mkdir(parents=True, exist_ok=True)
    ts = {}
    for method, ds in series.items():
        tdir = out / "timeseries"
        tdir.mkdir(exist_ok=True)
        rel = f"timeseries/batch-{b:05d}-{safe_name(method)}.nc"
        tmp = tdir / f".batch-{b:05d}-{safe_name(method)}.nc.tmp"
        ds.to_netcdf(tmp, encoding={v: {"zlib": True, "complevel": 4} for v in ds.data_vars if ds[v].dtype.kind in "fb"})
        _fsync(tmp)
        os.replace(tmp, out / rel)
        ts[method] = file_record(out, rel)
    rel = batch_file(b)
    atomic_write(out / rel, df.to_parquet(index=False))
    rec = {"batch": b, "rows": int(len(df)), "runs": sorted({int(r) for r in df["run"]}) if len(df) else [], **file_record(out, rel)}
    if ts:
        rec["timeseries"] = ts
    return rec


def _fsync(path: Path) -> None:
    with open(path, "rb+") as fh:
        os.fsync(fh.fileno())


def load_rows(out: Path) -> pd.DataFrame:
    files = sorted(Path(out).glob("batches/batch-*.parquet"))
    if not files:
        return pd.DataFrame()
    return pd.concat([pd.read_parquet(f) for f in files], ignore_index=True).sort_values(["run", "method"], ignore_index=True)


def _batch_task(camp: Campaign, fp: str, b: int, indices, with_ts: bool, memory_env: str | None):
    """One batch on a worker: (fingerprint, batch, rows, time series)."""
    if memory_env:
        from ..scenario.build import MEMORY_ENV

        os.environ[MEMORY_ENV] = memory_env
    df, series = run_batch(camp, indices, with_ts)
    return fp, b, df, series


def _worker_init(parent_pid: int, parent_started: float) -> None:
    """Local worker set-up: leave SIGINT to the main process; exit when the main process is gone."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    threading.Thread(target=_watch_parent, args=(parent_pid, parent_started), daemon=True, name="auvftc-parent-watch").start()


def _watch_parent(parent_pid: int, parent_started: float, period: float = 0.25) -> None:
    import psutil

    while True:
        try:
            p = psutil.Process(parent_pid)
            alive = p.create_time() == parent_started and p.status() != psutil.STATUS_ZOMBIE
        except psutil.Error:
            alive = False
        if not alive:
            os._exit(1)  # the parent died (even by SIGKILL): nobody will read this batch
        time.sleep(period)


def _remove_outputs(out: Path) -> None:
    """--force-new: delete what a campaign run writes in `out` (and nothing else)."""
    for sub, pattern in (("batches", "*batch-*.parquet*"), ("timeseries", "*batch-*.nc*")):
        for f in (out / sub).glob(pattern):
            f.unlink()
    for name in (MANIFEST, JOURNAL, "campaign.yaml"):
        (out / name).unlink(missing_ok=True)


def _check_rows(camp: Campaign, fp: str, got_fp: str, b: int, idx, df: pd.DataFrame) -> None:
    if got_fp != fp:
        raise RuntimeError(f"batch {b}: a worker returned the rows of another campaign (fingerprint {got_fp[:12]}, expected {fp[:12]})")
    want = len(idx) * len(camp.spec.methods)
    if len(df) != want or sorted(set(df["run"])) != list(idx):
        raise RuntimeError(f"batch {b}: {len(df)} rows for runs {sorted(set(df['run']))[:5]}..., expected {want} rows for runs {idx}")


def check_folder(camp: Campaign, out: Path, *, resume: bool = False, force_new: bool = False, batch_size: int | None = None):
    """Check, without changing anything, that `out` can take `camp`: (batch plan, determinants, folder already started).

    Raises `storage.OutputError` for an unusable folder and `CampaignFolderError` for a
    folder that holds a campaign when neither `resume` nor `force_new` is given, or
    (with `resume`) a different campaign or an unreadable manifest.
    """
    out = Path(out)
    check_out_folder(out)
    bs = batch_size or camp.spec.batch_size
    if bs < 1:
        raise CampaignFolderError(f"--batch-size: must be at least 1, got {bs}")
    plan = batch_plan(camp.n_runs, bs)
    det = determinants(camp, bs)
    started = (out / MANIFEST).exists() or any(out.glob("batches/batch-*.parquet"))
    if started and not force_new:
        if not resume:
            n = len(list(out.glob("batches/batch-*.parquet")))
            raise CampaignFolderError(
                f"--out {out}: already holds a campaign ({n} stored batches); pass --resume to continue it, "
                "--force-new to start over in this folder, or choose another folder"
            )
        try:
            Manifest.open(out).check_same(det)
        except ManifestError as exc:
            raise CampaignFolderError(str(exc)) from None
    return plan, det, started


def run_campaign(
    campaign_path: str | Path,
    out: str | Path,
    *,
    resume: bool = False,
    force_new: bool = False,
    scheduler: str | None = None,
    workers: int | None = None,
    batch_size: int | None = None,
    wait_workers: float = 60.0,
    on_batch: Callable[[int, int, float], None] | None = None,
    on_note: Callable[[str], None] | None = None,
    stop: threading.Event | None = None,
) -> dict:
    """Run (or resume) a campaign; returns counts.

    ``resume`` skips the batches stored intact, recomputes damaged ones and refuses a
    campaign that differs from the one that started the folder (`CampaignFolderError`
    naming what changed); ``force_new`` deletes the folder's batches and starts again.
    ``on_batch(batch, runs_done, elapsed)`` is called once at the start (batch −1, with the
    runs already on disk) and after every stored batch; `runs_done` counts run × method
    rows including those already on disk. ``on_note(text)`` receives one-line notices
    (damaged batches, waiting for Dask workers). With a scheduler, `wait_workers` bounds
    both the connection and any stretch of time without a worker. Setting `stop` (e.g. from
    a signal handler) raises KeyboardInterrupt within a second: the stored batches stay.
    """
    camp = campaign_path if isinstance(campaign_path, Campaign) else load_campaign(campaign_path)
    out = Path(out)
    note = on_note or (lambda text: None)
    plan, det, started = check_folder(camp, out, resume=resume, force_new=force_new, batch_size=batch_size)
    bs, fp = det["spec"]["batch_size"], fingerprint(det)
    if started and force_new:
        _remove_outputs(out)
        started = False
    out.mkdir(parents=True, exist_ok=True)
    if started:
        man = Manifest.open(out)
    else:
        man = Manifest.create(out, det, name=camp.spec.name, n_runs=camp.n_runs, methods=list(camp.spec.methods))
        atomic_write(out / "campaign.yaml", camp.text.rstrip("\n") + f"\n# written by auvftc campaign run; fingerprint {fp}, batch size {bs}\n")
    n_methods = len(camp.spec.methods)
    done, damaged = man.verify(plan, n_methods, camp.spec.timeseries)
    for b, why in damaged:
        note(f"batch {b}: {why}; recomputing it")
    todo = [(b, idx) for b, idx in enumerate(plan) if b not in done]
    t0 = time.perf_counter()
    already = sum(len(plan[b]) for b in done) * n_methods
    n_done = 0
    if on_batch:
        on_batch(-1, already, 0.0)
    from ..scenario.build import MEMORY_ENV

    memory_env = os.environ.get(MEMORY_ENV)

    def store(b: int, result) -> None:
        nonlocal n_done
        got_fp, _, df, series = result
        _check_rows(camp, fp, got_fp, b, plan[b], df)
        man.append(_write_batch(out, b, df, series))
        n_done += len(plan[b]) * n_methods
        if on_batch:
            on_batch(b, already + n_done, time.perf_counter() - t0)

    stop = stop or threading.Event()
    if scheduler and todo:
        _run_dask(camp, fp, out, todo, scheduler, memory_env, wait_workers, store, note, stop)
    elif todo:
        _run_local(camp, fp, todo, workers, memory_env, store, stop)
    return {"batches": len(plan), "skipped": len(done), "recomputed": [b for b, _ in damaged], "runs": camp.n_runs * n_methods,
            "run_now": n_done, "fingerprint": fp, "wall_time_s": time.perf_counter() - t0}


def _run_local(camp, fp, todo, workers, memory_env, store, stop) -> None:
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

    import psutil

    me = psutil.Process()
    ex = ProcessPoolExecutor(max_workers=min(workers or os.cpu_count() or 1, len(todo)),
                             initializer=_worker_init, initargs=(me.pid, me.create_time()))
    try:
        futs = {ex.submit(_batch_task, camp, fp, b, idx, camp.spec.timeseries, memory_env): b for b, idx in todo}
        pending = set(futs)
        while pending:
            done, pending = wait(pending, timeout=0.5, return_when=FIRST_COMPLETED)
            for fut in done:
                store(futs[fut], fut.result())
            if stop.is_set():
                raise KeyboardInterrupt()
    except BaseException:
        procs = list(getattr(ex, "_processes", {}).values())  # stop the running batches too, not only the queued ones
        ex.shutdown(wait=False, cancel_futures=True)
        for p in procs:
            p.terminate()
        for p in procs:
            p.join(timeout=5)
        raise
    ex.shutdown()


def _run_dask(camp, fp, out, todo, scheduler, memory_env, wait_workers, store, note, stop) -> None:
    import asyncio
    import concurrent.futures
    import queue

    from distributed import Client
    from distributed.comm.core import CommClosedError

    lost = (OSError, CommClosedError, asyncio.TimeoutError, concurrent.futures.CancelledError, asyncio.CancelledError)
    try:
        # not the default client: dask's global configuration is left as it was (other dask work in this process)
        client = Client(scheduler, timeout=max(1.0, wait_workers), set_as_default=False)
    except lost as exc:
        raise ClusterLost(f"cluster lost: cannot reach the Dask scheduler at {scheduler} ({type(exc).__name__}: {exc})") from None
    folder = hashlib.sha256(str(out.resolve()).encode()).hexdigest()[:10]
    prefix = f"{safe_name(camp.spec.name)}-{fp[:16]}-{folder}"
    try:
        with client:
            finished: queue.Queue = queue.Queue()
            futs = {client.submit(_batch_task, camp, fp, b, idx, camp.spec.timeseries, memory_env,
                                  key=f"{prefix}-batch-{b}", retries=3, pure=False): b for b, idx in todo}
            for fut in futs:
                fut.add_done_callback(finished.put)
            left = len(futs)
            idle_since = None
            while left:
                try:
                    fut = finished.get(timeout=1.0)
                except queue.Empty:
                    fut = None
                if fut is not None:
                    left -= 1
                    store(futs[fut], fut.result())
                if stop.is_set():
                    raise KeyboardInterrupt()
                if fut is not None:
                    idle_since = None
                    continue
                if client.status not in ("running", "connecting"):
                    raise ClusterLost(f"cluster lost: the connection to the Dask scheduler at {scheduler} closed")
                if client.nthreads():
                    idle_since = None
                elif idle_since is None:
                    idle_since = time.monotonic()
                    note(f"no Dask workers are connected to {scheduler}; waiting up to {wait_workers:g} s for one (--wait-workers)")
                elif time.monotonic() - idle_since > wait_workers:
                    raise NoWorkers(f"cluster lost: no Dask workers connected to {scheduler} for {wait_workers:g} s; "
                                    "start workers and resume, or raise --wait-workers")
    except ClusterLost:
        raise
    except lost as exc:
        raise ClusterLost(f"cluster lost: the Dask scheduler at {scheduler} went away ({type(exc).__name__})") from None
