"""The compiled update of AdaptiveFiniteTimeESO equals its NumPy reference (`_update_reference`).

Two observers with the same parameters get the same random measurements [η, ν] (a random walk
with ±2π jumps of the measured angles, so the unwrapping acts), commands and elapsed times
(including repeated calls at h = 0), one through `update` (the kernel), one through
`_update_reference`; the estimates, the diagnostics and the whole state must agree to ≤ 1e-12
relative over many steps (they are bit-identical on this platform). Batched observers get
per-run parameter arrays of shape (B,) and (B, 1), as stacked parameters of a merged batch.
"""

from __future__ import annotations

import numpy as np
import pytest

from auvftc.observers.fteso import AdaptiveFiniteTimeESO
from auvftc.vehicle import load_vehicle

B = 7
H = 0.001


def _rel(a, b) -> float:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    assert a.shape == b.shape
    den = np.maximum(np.maximum(np.abs(a), np.abs(b)), 1e-300)
    d = np.where((a == b) | (np.isnan(a) & np.isnan(b)), 0.0, np.abs(a - b) / den)
    return float(np.max(d)) if d.size else 0.0


def _stacked(rng, n):
    """Per-run observer parameters (C3 = C1·C2 is not required with check_conditions=False)."""
    run = lambda lo, hi: rng.uniform(lo, hi, B)  # noqa: E731
    return dict(A=rng.uniform(0.001, 0.2, (B, n)), C1=run(0.8, 1.2), C2=run(1.0, 1.4), C3=run(1.0, 1.4),
                C4=run(2.5, 3.5), beta1=run(0.7, 0.95), k=run(0.05, 0.2), eps0=run(1e-6, 1e-4), R0=run(0.5, 2.0),
                check_conditions=False)


def _drive(v, batch, steps=400, seed=0, stacked=False, sig_delta=None, pose_only=False, **kw):
    rng = np.random.default_rng(seed)
    if stacked:
        kw = dict(_stacked(rng, v.n), **kw)
    a, r = AdaptiveFiniteTimeESO(v, H, **kw), AdaptiveFiniteTimeESO(v, H, **kw)
    if sig_delta is not None:  # a per-run boundary layer arrives as a (B, 1) column
        a.sig_delta = r.sig_delta = sig_delta
    width = 6 if pose_only else 12
    eta = np.array([126.0, 0.0, 35.0, 0.1, -0.1, 3.0]) + rng.normal(0, 0.1, batch + (6,))
    nu = rng.normal(0, 0.2, batch + (6,))
    y0 = np.concatenate([eta, nu], axis=-1)[..., :width]
    a.reset(0.0, y0)
    r.reset(0.0, y0)
    assert a._kernel is not None
    t, worst = 0.0, 0.0
    for k in range(steps):
        if rng.random() > 0.05:  # else: a second call at the same time (h = 0)
            t += H * rng.choice([1.0, 1.0, 3.0])
        eta = eta + rng.normal(0, 0.01, eta.shape) * rng.choice([0.1, 1.0, 30.0])
        nu = nu + rng.normal(0, 0.05, nu.shape)
        jump = 2 * np.pi * rng.integers(-1, 2, eta.shape[:-1] + (3,))
        y = np.concatenate([eta[..., :3], eta[..., 3:] + jump, nu], axis=-1)[..., :width]
        u = rng.normal(0, 200.0, batch + (v.m,))
        ea, er = a.update(t, y, u), r._update_reference(t, y, u)
        for x, z in zip(ea, er):
            worst = max(worst, _rel(x, z))
        da, dr = a.diagnostics, r.diagnostics
        worst = max(worst, *(_rel(da[n], dr[n]) for n in dr))
        worst = max(worst, *(_rel(a._state[n], r._state[n]) for n in r._state))
    return worst, r


@pytest.mark.parametrize("kw", [{}, {"gain_scaling": "proof"}, {"R_max": 1.05}, {"velocity": "difference"},
                                {"sig_delta": 3e-3}, {"A": 0.5, "R0": 4.0}])
def test_single_run_kernel_equals_reference(kw):
    worst, r = _drive(load_vehicle("torpedo_70kg"), (), **kw)
    assert worst <= 1e-12
    assert float(r._state["R"]) > r.R0  # the adaptive gain moved


def test_pose_only_measurement():
    worst, _ = _drive(load_vehicle("torpedo_70kg"), (), velocity="difference", pose_only=True)
    assert worst <= 1e-12


@pytest.mark.parametrize("stacked", [False, True])
@pytest.mark.parametrize("kw", [{}, {"gain_scaling": "proof"}, {"velocity": "difference"}])
def test_batched_kernel_equals_reference(stacked, kw):
    worst, r = _drive(load_vehicle("torpedo_70kg"), (B,), steps=250, seed=3, stacked=stacked, **kw)
    assert worst <= 1e-12


def test_batched_per_run_boundary_layer_and_cap():
    rng = np.random.default_rng(4)
    worst, _ = _drive(load_vehicle("torpedo_70kg"), (B,), steps=250, seed=4, stacked=True,
                      sig_delta=rng.uniform(0.0, 5e-3, (B, 1)), R_max=rng.uniform(2.0, 3.0, B))
    assert worst <= 1e-12


def test_two_leading_batch_dimensions():
    worst, _ = _drive(load_vehicle("torpedo_70kg"), (2, 3), steps=100, seed=5)
    assert worst <= 1e-12


@pytest.mark.parametrize("name", ["odin", "beaver2", "bluerov2_heavy"])
def test_other_vehicles(name):
    """DOF subsets (x, y, ψ; ψ) and thruster matrices B ≠ I (4, 2 and 8 thrusters)."""
    v = load_vehicle(name)
    worst, _ = _drive(v, (), steps=200, seed=8)
    assert worst <= 1e-12
    worst, _ = _drive(v, (B,), steps=100, seed=9, stacked=True)
    assert worst <= 1e-12


def test_update_takes_the_compiled_path(monkeypatch):
    obs = AdaptiveFiniteTimeESO(load_vehicle("torpedo_70kg"), H)
    y = np.concatenate([np.array([1.0, 2.0, 3.0, 0.1, 0.2, 0.3]), np.zeros(6)])
    obs.reset(0.0, y)

    def refuse(*a, **k):
        raise AssertionError("the reference path ran")

    monkeypatch.setattr(obs, "_update_reference", refuse)
    for k in range(3):
        obs.update(H * (k + 1), y, np.zeros(6))


def test_uncovered_input_layout_falls_back_to_the_reference(monkeypatch):
    """A command with the batch axis innermost (Fortran order) goes to the reference path, whose
    einsum adds in another order; the compiled path resumes from the state the reference left."""
    v = load_vehicle("torpedo_70kg")
    rng = np.random.default_rng(6)
    kw = _stacked(rng, v.n)
    a, r = AdaptiveFiniteTimeESO(v, H, **kw), AdaptiveFiniteTimeESO(v, H, **kw)
    y = np.concatenate([np.array([126.0, 0.0, 35.0, 0.1, -0.1, 3.0]) + rng.normal(0, 0.1, (B, 6)),
                        rng.normal(0, 0.2, (B, 6))], axis=-1)
    a.reset(0.0, y)
    r.reset(0.0, y)
    calls = []
    reference = a._update_reference
    monkeypatch.setattr(a, "_update_reference", lambda *args: calls.append(1) or reference(*args))
    for k in range(1, 10):
        u = rng.normal(0, 100.0, (B, 6))
        if k < 5:
            u = np.asfortranarray(u)
        ea, er = a.update(k * H, y, u), r._update_reference(k * H, y, u)
        for x, z in zip(ea, er):
            np.testing.assert_array_equal(x, z)
    assert len(calls) == 4
