"""The compiled update of `HighGainObserver` equals its NumPy reference (`_update_reference`).

Single runs bit for bit; batched runs with per-run gains to 1e-12 relative. Non-diagonal
gain matrices are left to the reference (checked).
"""

from __future__ import annotations

import numpy as np
import pytest

from auvftc.observers import kernels
from auvftc.observers.high_gain import HighGainObserver
from auvftc.vehicle import load_vehicle

from _kernel_equality import compare  # noqa: E402

STATES = ("_eta", "_eta_dot", "_y", "_err")
DT = 0.001


@pytest.fixture(scope="module")
def odin():
    return load_vehicle("odin")


@pytest.mark.parametrize("kw", [dict(L1=[2.0, 2.0, 10.0], L2=[2.0, 2.0, 10.0], eps_h=0.05), {}, dict(L1=1.5, L2=3.0, eps_h=0.2)])
def test_single_run_kernel_equals_reference(odin, kw):
    compare(lambda: HighGainObserver(odin, DT, **kw), kernels, "pose_velocity_update", (), STATES, dt=DT)


def test_batched_kernel_equals_reference_with_per_run_gains(odin):
    B = 7
    rng = np.random.default_rng(1)
    L1 = np.stack([np.diag(d) for d in rng.uniform(1.0, 3.0, (B, 3))])  # per-run diagonal matrices (B, 3, 3)
    worst, diag = compare(lambda: HighGainObserver(odin, DT, L1=L1, L2=[2.0, 2.0, 10.0], eps_h=0.05), kernels,
                          "pose_velocity_update", (B,), STATES, steps=100, seed=2, dt=DT, exact=False)
    assert diag["injection_1"].shape == (B, 3)


def test_full_gain_matrices_use_the_reference(odin):
    obs = HighGainObserver(odin, DT, L1=[[2.0, 0.1, 0.0], [0.1, 2.0, 0.0], [0.0, 0.0, 10.0]], L2=[2.0, 2.0, 10.0], eps_h=0.05)
    obs.reset(0.0, np.zeros(6))
    assert obs._kernel is None
