"""The compiled update of `TerminalSlidingModeObserver` equals its NumPy reference (`_update_reference`).

Single runs bit for bit; batched runs with per-run gains to 1e-12 relative. A boundary layer
or non-diagonal gain matrices are left to the reference (checked).
"""

from __future__ import annotations

import numpy as np
import pytest

from auvftc.observers import kernels
from auvftc.observers.terminal_smo import TerminalSlidingModeObserver
from auvftc.vehicle import load_vehicle

from _kernel_equality import compare  # noqa: E402

STATES = ("_eta", "_eta_dot", "_y", "_err")
DT = 0.001


@pytest.fixture(scope="module")
def odin():
    return load_vehicle("odin")


@pytest.mark.parametrize("kw", [dict(T2=1.0, L1=2.5, L2=-0.222, a=0.5, b=2.5, c=0.1), dict(a=0.8),
                                dict(T2=[1.0, 1.2, 0.8], L1=[2.5, 3.0, 2.0], a=0.7, b=[1.0, 2.0, 3.0], c=[0.1, 0.2, 0.05])])
def test_single_run_kernel_equals_reference(odin, kw):
    compare(lambda: TerminalSlidingModeObserver(odin, DT, **kw), kernels, "pose_velocity_update", (), STATES, dt=DT)


def test_batched_kernel_equals_reference_with_per_run_gains(odin):
    B = 7
    rng = np.random.default_rng(1)
    b = rng.uniform(1.0, 3.0, (B, 3))
    c = rng.uniform(0.05, 0.2, (B, 3))
    worst, diag = compare(lambda: TerminalSlidingModeObserver(odin, DT, b=b, c=c), kernels, "pose_velocity_update", (B,),
                          STATES, steps=100, seed=2, dt=DT, exact=False)
    assert diag["v1"].shape == (B, 3)


def test_boundary_layer_uses_the_reference(odin):
    obs = TerminalSlidingModeObserver(odin, DT, boundary_layer=0.05)
    obs.reset(0.0, np.zeros(6))
    assert obs._kernel is None


def test_per_run_exponent_of_a_merged_batch(odin):
    def make():
        o = TerminalSlidingModeObserver(odin, DT)
        o.a = np.array([[0.5], [0.8], [1.0]])
        return o
    compare(make, kernels, "pose_velocity_update", (3,), STATES, steps=60, seed=6, dt=DT, exact=False)
