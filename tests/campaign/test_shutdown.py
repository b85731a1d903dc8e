"""Stopping a campaign: SIGINT / SIGTERM exit cleanly (130 / 143), and no worker outlives the main process."""

import os
import signal
import subprocess
import sys

import psutil
import pytest

from test_campaign import _files, _journal_lines, wait_until_batches_stored


def _start(tmp_path, workers=2, runs=8):
    spec = _files(tmp_path, runs=runs, bs=1)
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "auvftc.cli", "campaign", "run", str(spec), "--out", str(out), "--workers", str(workers)]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, start_new_session=True)
    return proc, out


def _freeze_with_workers(proc, out, n_workers, runs):
    """Wait for a stored batch (an event), freeze the group, and return the pool's worker processes."""
    wait_until_batches_stored(proc, out, k=1)
    os.killpg(proc.pid, signal.SIGSTOP)
    assert _journal_lines(out) < runs, "every batch was stored before the signal"
    kids = psutil.Process(proc.pid).children(recursive=True)
    assert len(kids) >= n_workers, kids
    return kids


def _all_gone(procs, bound=30):
    """The processes that are still alive after waiting (bounded) for them to exit."""
    _, alive = psutil.wait_procs(procs, timeout=bound)
    return alive


@pytest.mark.parametrize("sig,code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_sigint_and_sigterm_stop_with_one_message_and_no_child_left(tmp_path, sig, code):
    proc, out = _start(tmp_path)
    kids = _freeze_with_workers(proc, out, 2, 8)
    os.kill(proc.pid, sig)  # the main process only, as a service manager or a shell would
    os.killpg(proc.pid, signal.SIGCONT)
    _, err = proc.communicate(timeout=120)
    err = err.decode()
    assert proc.returncode == code, err
    assert f"interrupted: finished batches are in {out}; continue with --resume" in err
    assert "Traceback" not in err
    alive = _all_gone(kids)
    try:
        assert not alive, f"{len(alive)} worker processes outlived the main process"
    finally:
        for p in alive:
            p.kill()


def test_sigkill_of_the_main_process_leaves_no_worker_alive(tmp_path):
    proc, out = _start(tmp_path)
    kids = _freeze_with_workers(proc, out, 2, 8)
    os.kill(proc.pid, signal.SIGKILL)  # nothing in the main process runs after this
    proc.wait(timeout=60)
    os.killpg(proc.pid, signal.SIGCONT)  # the workers run on, and must notice that their parent is gone
    alive = _all_gone(kids)
    try:
        assert not alive, f"{len(alive)} worker processes outlived the killed main process"
    finally:
        for p in alive:
            p.kill()
    assert _journal_lines(out) < 8


def test_workers_ignore_sigint_sent_to_the_whole_group(tmp_path):
    # Ctrl-C in a terminal reaches every process of the group: the workers leave it to the main process
    proc, out = _start(tmp_path)
    kids = _freeze_with_workers(proc, out, 2, 8)
    os.killpg(proc.pid, signal.SIGINT)
    os.killpg(proc.pid, signal.SIGCONT)
    _, err = proc.communicate(timeout=120)
    err = err.decode()
    assert proc.returncode == 130 and "Traceback" not in err and "KeyboardInterrupt" not in err, err
    assert not _all_gone(kids)


def test_scheduler_lost_mid_run_is_exit_3_in_one_line_and_resumable(tmp_path):
    import socket

    pytest.importorskip("distributed")
    from test_campaign import _content

    from auvftc.campaign.runner import run_campaign

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    addr = f"tcp://127.0.0.1:{port}"
    procs = []
    try:
        sched = subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1", "--port", str(port),
                                  "--no-dashboard"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        procs.append(sched)
        procs.append(subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_worker", addr, "--nthreads", "1", "--nworkers", "1",
                                       "--no-dashboard"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        spec = _files(tmp_path, runs=6, bs=1)
        out = tmp_path / "out"
        camp = subprocess.Popen([sys.executable, "-m", "auvftc.cli", "campaign", "run", str(spec), "--out", str(out), "--scheduler", addr,
                                 "--wait-workers", "60"], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        procs.append(camp)
        wait_until_batches_stored(camp, out, k=1)
        sched.kill()
        _, err = camp.communicate(timeout=240)
        err = err.decode()
    finally:
        for p in procs:
            if p.poll() is None:
                p.kill()
    assert camp.returncode == 3, err
    errors = [ln for ln in err.splitlines() if ln.startswith("error:")]
    assert len(errors) == 1 and "cluster lost" in errors[0] and "--resume" in errors[0], err
    assert "Traceback" not in err
    n = _journal_lines(out)
    assert 1 <= n < 6
    info = run_campaign(spec, out, resume=True, workers=2)  # resumable, here on local processes
    assert info["skipped"] >= n
    run_campaign(spec, tmp_path / "ref", workers=2)
    import pandas as pd

    pd.testing.assert_frame_equal(_content(out), _content(tmp_path / "ref"))
