"""The scalar twins of NumPy operations (auvftc.kernel_ops) give NumPy's results bit for bit."""

from __future__ import annotations

import numba as nb
import numpy as np
import pytest

from auvftc.kernel_ops import dot, maximum, minimum, power, dot_seq, sign


@nb.njit
def _powers(x, a, fast, out):
    for i in range(x.size):
        out[i] = power(x[i], a, fast)


@nb.njit
def _elementwise(x, y, out):
    for i in range(x.size):
        out[0, i] = sign(x[i])
        out[1, i] = maximum(x[i], y[i])
        out[2, i] = minimum(x[i], y[i])


@nb.njit
def _matvec(A, x, out):
    for b in range(A.shape[0]):
        for i in range(A.shape[1]):
            out[b, i] = dot(A[b, i], x[b], A.shape[2])


@nb.njit
def _matvec_sequential(A, x, out):
    for b in range(A.shape[0]):
        for i in range(A.shape[1]):
            out[b, i] = dot_seq(A[b, i], x[b], A.shape[2])


@pytest.fixture(scope="module")
def magnitudes():
    rng = np.random.default_rng(7)
    return np.abs(rng.standard_normal(50_000)) * 10.0 ** rng.uniform(-8, 4, 50_000)


@pytest.mark.parametrize("a", [2.0, 0.5, -1.0, 1.0, 0.0, 1.4, 5 / 7, 1.5, -0.58, 2.0 / 7.0])
def test_power_matches_scalar_and_array_exponents(magnitudes, a):
    x = magnitudes
    out = np.empty_like(x)
    _powers(x, a, True, out)                      # reference exponent of size 1: NumPy's fast paths
    assert np.array_equal(out, x**a) and np.array_equal(out, x ** np.array([a]))
    _powers(x, a, False, out)                     # a per-run exponent column: pow everywhere
    col = np.full((x.size, 1), a)
    assert np.array_equal(out, (x[:, None] ** col)[:, 0])


def test_power_fast_paths_differ_from_pow_somewhere(magnitudes):
    # the reason for the flag: x*x and pow(x, 2) are not the same function on this libm
    x = magnitudes
    fast, slow = np.empty_like(x), np.empty_like(x)
    _powers(x, 2.0, True, fast)
    _powers(x, 2.0, False, slow)
    assert np.array_equal(fast, x * x)
    assert np.array_equal(slow, (x[:, None] ** np.full((x.size, 1), 2.0))[:, 0])


def test_sign_maximum_minimum_with_zeros_and_nans():
    rng = np.random.default_rng(3)
    x = np.concatenate([rng.normal(size=200), [0.0, -0.0, np.nan, np.inf, -np.inf, 1.0, np.nan]])
    y = np.concatenate([rng.normal(size=200), [-0.0, 0.0, 1.0, np.nan, 2.0, np.nan, np.nan]])
    out = np.empty((3, x.size))
    _elementwise(x, y, out)
    np.testing.assert_array_equal(out[0], np.sign(x))
    np.testing.assert_array_equal(out[1], np.maximum(x, y))
    np.testing.assert_array_equal(out[2], np.minimum(x, y))


@pytest.mark.parametrize("n", [1, 2, 3, 5, 6, 7, 8, 9, 12, 16, 19])
def test_einsum_dot_is_einsums_summation_order(n):
    rng = np.random.default_rng(n)
    A = rng.standard_normal((400, n, n)) * 10.0 ** rng.uniform(-6, 6, (400, n, n))
    x = rng.standard_normal((400, n)) * 10.0 ** rng.uniform(-3, 3, (400, n))
    out = np.empty((400, n))
    _matvec(A, x, out)
    assert np.array_equal(out, np.einsum("...ij,...j->...i", A, x))
    _matvec(np.broadcast_to(A[:1], A.shape).copy(), x, out)
    assert np.array_equal(out, np.einsum("ij,...j->...i", A[0], x))
    naive = np.array([[sum(A[b, i, j] * x[b, j] for j in range(n)) for i in range(n)] for b in range(400)])
    if n > 2:  # the order matters: a left-to-right sum differs somewhere
        assert not np.array_equal(naive, out)


@pytest.mark.parametrize("n", [2, 3, 5])
def test_sequential_dot_is_einsums_order_over_a_batched_sub_block(n):
    """A batched sub-block from fancy indexing (batch axis innermost): np.einsum adds left to right."""
    rng = np.random.default_rng(10 + n)
    full = rng.standard_normal((300, 6, 6)) * 10.0 ** rng.uniform(-6, 6, (300, 6, 6))
    idx = np.arange(n)
    A = full[:, idx[:, None], idx[None, :]]
    assert not A.flags.c_contiguous
    x = rng.standard_normal((300, n)) * 10.0 ** rng.uniform(-3, 3, (300, n))
    out = np.empty((300, n))
    _matvec_sequential(np.ascontiguousarray(A), x, out)
    assert np.array_equal(out, np.einsum("...ij,...j->...i", A, x))
