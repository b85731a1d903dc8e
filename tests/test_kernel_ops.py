"""The scalar helpers of the compiled kernels reproduce the NumPy expressions they replace, bit for bit."""

from __future__ import annotations

import numba as nb
import numpy as np
import pytest

from auvftc import kernel_ops as ko


@nb.njit(error_model="numpy")
def _rows(A, x, out, which):
    for b in range(A.shape[0]):
        for i in range(A.shape[1]):
            if which == 0:
                out[b, i] = ko.dot(A[b, i], x[b], A.shape[2])
            else:
                out[b, i] = ko.dot_fma(A[b, i], x[b], A.shape[2])


@nb.njit(error_model="numpy")
def _elementwise(x, a, scalar, out_pow, out_sig, out_sign):
    for i in range(x.shape[0]):
        out_pow[i] = ko.power(abs(x[i]), a[i], scalar)
        out_sig[i] = ko.sig(x[i], a[i], scalar)
        out_sign[i] = ko.sign(x[i])


@nb.njit(error_model="numpy")
def _clip(x, lo, hi, out):
    for i in range(x.shape[0]):
        out[i] = ko.clip(x[i], lo[i], hi[i])


@pytest.mark.parametrize("rows, cols", [(3, 3), (6, 4), (3, 6), (6, 9), (4, 17)])
def test_dot_is_einsums_sum_over_a_contiguous_axis(rows, cols):
    rng = np.random.default_rng(cols)
    A = rng.normal(size=(200, rows, cols)) * 10.0 ** rng.uniform(-3, 3, (200, rows, cols))
    x = rng.normal(size=(200, cols))
    out = np.empty((200, rows))
    _rows(A, x, out, 0)
    np.testing.assert_array_equal(out, np.einsum("...ij,...j->...i", A, x))
    # and a plain sequential sum is not (the test can tell the orders apart)
    seq = np.zeros((200, rows))
    for j in range(cols):
        seq = seq + A[..., j] * x[:, None, j]
    assert cols < 3 or np.any(seq != out)


def test_dot_fma_is_an_entry_of_matmul():
    rng = np.random.default_rng(1)
    A = rng.normal(size=(300, 3, 3))
    Bm = rng.normal(size=(3, 4))
    ref = A @ Bm
    out = np.empty((300, 3))
    for j in range(4):
        _rows(A, np.ascontiguousarray(np.broadcast_to(Bm[:, j], (300, 3))), out, 1)
        np.testing.assert_array_equal(out, ref[..., j])


@pytest.mark.parametrize("a", [0.5, 2.0, -1.0, 0.8, 2.4, 5.0 / 7.0, 1.0, 0.0])
def test_power_and_sig_follow_numpys_scalar_and_array_exponents(a):
    rng = np.random.default_rng(2)
    x = rng.normal(size=20000) * 10.0 ** rng.uniform(-6, 4, 20000)
    x[:4] = [0.0, -0.0, np.inf, -np.inf]
    av = np.full(x.shape, a)
    with np.errstate(all="ignore"):
        for scalar, expo in ((True, a), (False, av)):
            p, s, g = (np.empty_like(x) for _ in range(3))
            _elementwise(x, av, scalar, p, s, g)
            np.testing.assert_array_equal(p, np.abs(x) ** expo)
            np.testing.assert_array_equal(s, np.abs(x) ** expo * np.sign(x))


def test_sign_and_clip_match_numpy_with_zeros_and_nan():
    x = np.array([1.5, -2.0, 0.0, -0.0, np.nan, np.inf, -np.inf, 0.3])
    p, s, g = (np.empty_like(x) for _ in range(3))
    _elementwise(x, np.ones_like(x), True, p, s, g)
    np.testing.assert_array_equal(g, np.sign(x))
    assert not np.signbit(g[3])  # sign(−0) = +0, as NumPy
    lo, hi = np.full(x.shape, -1.0), np.full(x.shape, 1.0)
    lo[7] = np.nan
    out = np.empty_like(x)
    _clip(x, lo, hi, out)
    np.testing.assert_array_equal(out, np.minimum(np.maximum(x, lo), hi))
