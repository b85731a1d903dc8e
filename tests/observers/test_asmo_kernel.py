"""The compiled update of `AdaptiveSlidingModeObserver` equals its NumPy reference (`_update_reference`).

Single runs bit for bit; batched runs with per-run parameters to 1e-12 relative.
"""

from __future__ import annotations

import numpy as np
import pytest

from auvftc.observers import kernels
from auvftc.observers.sliding_mode import AdaptiveSlidingModeObserver
from auvftc.vehicle import load_vehicle

from _kernel_equality import compare, inputs  # noqa: E402

STATES = ("_eta_hat", "_eta_dot_hat", "_varpi", "_y_prev")
DT = 0.01


@pytest.fixture(scope="module")
def odin():
    return load_vehicle("odin")


CASES = {
    "paper": {},
    "square_root_exponent": dict(vartheta=0.75),  # 2ϑ − 1 = ½: NumPy's x ** 0.5 is √x
    "vartheta_alt_deadzone": dict(v2_exponent="vartheta", vartheta=0.6, adaptation_deadzone=0.01),
    "boundary_layer_full_rho1": dict(delta=0.02, rho1=[[4.0, 0.5, 0.0], [0.5, 3.0, 0.2], [0.0, 0.2, 5.0]], T2=[1.0, 1.5, 0.8]),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_single_run_kernel_equals_reference(odin, case):
    compare(lambda: AdaptiveSlidingModeObserver(odin, DT, **CASES[case]), kernels, "asmo_update", (), STATES)


def test_batched_kernel_equals_reference_with_per_run_parameters(odin):
    B = 7
    rng = np.random.default_rng(4)
    kw = dict(rho2=rng.uniform(10.0, 60.0, (B, 3)), kappa_alpha=rng.uniform(1.0, 30.0, (B, 3)),
              T2=rng.uniform(0.8, 1.5, (B, 3)))
    worst, diag = compare(lambda: AdaptiveSlidingModeObserver(odin, DT, **kw), kernels, "asmo_update", (B,), STATES,
                          steps=60, seed=2, exact=False)
    assert diag["v2"].shape == (B, 3)


def test_per_run_boundary_layer_mixes_sign_and_layer(odin):
    """A per-run δ of shape (B, 1) (a merged batch): δ = 0 lanes keep sgn, the others x/(|x| + δ)."""
    obs = lambda: AdaptiveSlidingModeObserver(odin, DT)
    def make():
        o = obs()
        o.delta = np.array([[0.0], [0.05], [0.0], [0.2]])
        return o
    compare(make, kernels, "asmo_update", (4,), STATES, steps=60, seed=3, exact=False)


def test_without_the_controllers_estimate_the_reference_runs(odin):
    rng = np.random.default_rng(0)
    a, b = AdaptiveSlidingModeObserver(odin, DT), AdaptiveSlidingModeObserver(odin, DT)
    y, u, _ = inputs(rng, (), odin.m, odin.n, 0, DT)
    a.reset(0.0, y)
    b.reset(0.0, y)
    y, u, _ = inputs(rng, (), odin.m, odin.n, 1, DT)
    ea, eb = a.update(DT, y, u), b._update_reference(DT, y, u)
    np.testing.assert_array_equal(ea.eta_dot, eb.eta_dot)


def test_per_run_exponents_of_a_merged_batch(odin):
    def make():
        o = AdaptiveSlidingModeObserver(odin, DT)
        o.vartheta = np.array([[0.8], [0.75], [1.0], [0.6]])
        o._a2 = 2.0 * o.vartheta - 1.0
        return o
    compare(make, kernels, "asmo_update", (4,), STATES, steps=60, seed=6, exact=False)
