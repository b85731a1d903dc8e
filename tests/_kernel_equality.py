"""Shared driver of the observer kernel-equality tests: kernel path vs `_update_reference`."""

from __future__ import annotations

import numpy as np

RTOL = 1e-12


def close(a, b, what, worst, exact):
    """Equal to RTOL relative to the largest magnitude of the quantity (bit for bit when ``exact``)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    assert a.shape == b.shape, f"{what}: {a.shape} != {b.shape}"
    assert np.array_equal(np.isnan(a), np.isnan(b)), what
    if exact:
        np.testing.assert_array_equal(a, b, err_msg=what)
        return
    with np.errstate(invalid="ignore"):
        d = np.where(a == b, 0.0, np.abs(a - b))
    rel = np.nanmax(d, initial=0.0) / max(np.nanmax(np.abs(a), initial=0.0), 1e-300)
    worst[0] = max(worst[0], rel)
    assert rel <= RTOL, f"{what}: relative difference {rel:.3g}"


def inputs(rng, batch, m, n, k, dt):
    """A measured pose moving along a slow curve with noise (angles crossing ±π), a thruster
    command and a drift estimate."""
    t = k * dt
    y = np.zeros(batch + (6,))
    y[..., 0] = np.sin(0.5 * t) + 0.01 * rng.normal(size=batch)
    y[..., 1] = np.cos(0.3 * t) + 0.01 * rng.normal(size=batch)
    y[..., 5] = (3.0 + 2.0 * t + 0.01 * rng.normal(size=batch) + np.pi) % (2 * np.pi) - np.pi
    u = rng.uniform(-300.0, 300.0, batch + (m,))
    lumped = rng.normal(0.0, 0.5, batch + (n,))
    return y, u, lumped


def compare(make, module, name, batch, state_names, steps=200, seed=0, dt=0.01, exact=True):
    """Drive two observers alike, one by `update` (kernel), one by `_update_reference`; every output
    and state must agree. Returns the worst relative difference and the last diagnostics."""
    rng = np.random.default_rng(seed)
    a, b = make(), make()
    v = a.vehicle
    y0, _, _ = inputs(rng, batch, v.m, v.n, 0, dt)
    a.reset(0.0, y0)
    b.reset(0.0, y0)
    assert a._kernel is not None, "the kernel does not cover this configuration"
    calls = []
    real = getattr(module, name)
    worst = [0.0]
    try:
        setattr(module, name, lambda *x: (calls.append(1), real(*x))[1])
        for k in range(steps + 1):
            y, u, lumped = inputs(rng, batch, v.m, v.n, k, dt)
            ea = a.update(k * dt, y, u, lumped=lumped)
            eb = b._update_reference(k * dt, y, u, lumped=lumped)
            for f in ("eta", "eta_dot", "output_error"):
                close(getattr(ea, f), getattr(eb, f), f, worst, exact)
            assert ea.disturbance is None and eb.disturbance is None
            da, db = a.diagnostics, b.diagnostics
            assert list(da) == list(db)
            for key in db:
                close(da[key], db[key], key, worst, exact)
            for s in state_names:
                close(getattr(a, s), getattr(b, s), s, worst, exact)
    finally:
        setattr(module, name, real)
    assert len(calls) == steps  # every step after the first (h = 0) went through the kernel
    assert np.all(np.isfinite(ea.eta_dot))
    return worst[0], da
