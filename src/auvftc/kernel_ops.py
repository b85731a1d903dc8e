"""Scalar building blocks of the compiled component kernels, in NumPy's order of operations.

The controllers and observers keep a NumPy implementation as their reference and run a
numba kernel on the hot path; the kernels are tested to reproduce the reference bit for bit
(or to a stated round-off). These inline helpers are what makes that possible:

* `dot` — the inner product of ``np.einsum("...ij,...j->...i", A, x)`` for a contiguous row
  of A: NumPy's einsum accumulates contiguous products in two interleaved lanes (its 128-bit
  SIMD baseline), lane 0 taking the even and lane 1 the odd positions, with blocks of eight
  added in reverse pair order, and returns 0 + (lane 0 + lane 1). A plain sequential sum
  differs from it in the last bit in most rows.
* `fma`, `dot_fma` — x·y + z rounded once, and the sum ((a₀b₀ + 0) + a₁b₁ …) with one fused
  multiply–add per term in index order: how the BLAS behind ``np.matmul`` (OpenBLAS on
  x86-64 with FMA) forms each entry of a small matrix product.
* `dot_seq` — the sequential sum (((0 + a₀b₀) + a₁b₁) + …) that einsum uses when the summed
  axis is not contiguous (e.g. ``np.swapaxes(W, -1, -2)`` times a vector, or a batched
  sub-block taken by fancy indexing, whose batch axis is innermost); `dot_row` picks one of
  the two by a flag the caller computes from the reference's strides.
* `sign` — ``np.sign``: sign(±0) = +0, NaN stays NaN.
* `power` — ``x ** a``: with an array exponent NumPy calls pow; with a scalar one (a Python
  float, a NumPy scalar or a 0-d array) it takes its fast paths a = 2 → x·x, ½ → √x,
  −1 → 1/x, which differ from pow in the last bit (``scalar`` selects the semantics).
* `sig` — ``np.abs(x) ** a * np.sign(x)`` (`controllers.sliding.switching.sig`), with `power`.
* `clip`, `maximum`, `minimum` — ``np.minimum(np.maximum(x, lo), hi)``, ``np.maximum``,
  ``np.minimum`` with NaN propagated (Python's ``max``/``min`` do not).
* `wrap_angle` — `rotations.wrap_angle` for one float (the filters' scalar twin).

`tests/test_kernel_ops.py` checks each against the NumPy expression it replaces. The kernels
compile with ``error_model="numpy"``: a division by zero gives ±inf or NaN as in NumPy, not
an exception.
"""

from __future__ import annotations

import numba as nb
import numpy as np
from llvmlite import ir
from numba import types
from numba.extending import intrinsic

from .filters import _wrap_scalar as wrap_angle

__all__ = ["batch_rows", "dot", "dot_seq", "dot_row", "dot_fma", "fma", "sign", "power", "sig", "clip", "maximum", "minimum", "wrap_angle"]


@nb.njit(cache=True, inline="always", error_model="numpy")
def dot(a, b, n):
    """Σ aᵢbᵢ (i < n) as ``np.einsum`` sums a contiguous axis (module docstring)."""
    l0 = 0.0
    l1 = 0.0
    i = 0
    while i + 8 <= n:
        for k in (6, 4, 2, 0):
            l0 = a[i + k] * b[i + k] + l0
            l1 = a[i + k + 1] * b[i + k + 1] + l1
        i += 8
    while i < n:
        l0 = a[i] * b[i] + l0
        if i + 1 < n:
            l1 = a[i + 1] * b[i + 1] + l1
        else:
            l1 = l1 + 0.0
        i += 2
    return 0.0 + (l0 + l1)


@intrinsic
def fma(typingctx, x, y, z):
    """x·y + z with a single rounding (LLVM's llvm.fma: the FMA instruction, or libm's fma)."""
    sig_ = types.float64(types.float64, types.float64, types.float64)

    def codegen(context, builder, signature, args):
        d = ir.DoubleType()
        fn = builder.module.declare_intrinsic("llvm.fma", [d], ir.FunctionType(d, [d, d, d]))
        return builder.call(fn, args)

    return sig_, codegen


@nb.njit(cache=True, inline="always", error_model="numpy")
def dot_fma(a, b, n):
    """Σ aᵢbᵢ (i < n), one fused multiply–add per term from i = 0 (an entry of ``np.matmul``)."""
    acc = 0.0
    for i in range(n):
        acc = fma(a[i], b[i], acc)
    return acc


@nb.njit(cache=True, inline="always", error_model="numpy")
def dot_seq(a, b, n):
    """Σ aᵢbᵢ (i < n) summed in order from 0 (einsum over a strided axis)."""
    acc = 0.0
    for i in range(n):
        acc = acc + a[i] * b[i]
    return acc


@nb.njit(cache=True, inline="always", error_model="numpy")
def dot_row(a, b, n, sequential):
    """`dot_seq` if ``sequential`` (the reference sums a strided axis), else `dot`."""
    if sequential:
        return dot_seq(a, b, n)
    return dot(a, b, n)


@nb.njit(cache=True, inline="always", error_model="numpy")
def maximum(a, b):
    """np.maximum for two floats (NaN in either gives NaN)."""
    if a >= b or a != a:
        return a
    return b


@nb.njit(cache=True, inline="always", error_model="numpy")
def minimum(a, b):
    """np.minimum for two floats (NaN in either gives NaN)."""
    if a <= b or a != a:
        return a
    return b


@nb.njit(cache=True, inline="always", error_model="numpy")
def sign(x):
    """np.sign for one float."""
    if x > 0.0:
        return 1.0
    if x < 0.0:
        return -1.0
    if x == 0.0:
        return 0.0
    return x


@nb.njit(cache=True, inline="always", error_model="numpy")
def power(x, a, scalar):
    """x ** a as NumPy evaluates it for an array x and a scalar (``scalar``) or array exponent a."""
    if scalar:
        if a == 2.0:
            return x * x
        if a == 0.5:
            return np.sqrt(x)
        if a == -1.0:
            return 1.0 / x
    return x**a


@nb.njit(cache=True, inline="always", error_model="numpy")
def sig(x, a, scalar):
    """sig^a(x) = |x|^a sign(x), as ``np.abs(x) ** a * np.sign(x)`` (`power` semantics)."""
    return power(abs(x), a, scalar) * sign(x)


@nb.njit(cache=True, inline="always", error_model="numpy")
def clip(x, lo, hi):
    """np.minimum(np.maximum(x, lo), hi) for one float (NaN anywhere gives NaN)."""
    if x != x or lo != lo:
        y = x + lo
    else:
        y = x if x >= lo else lo
    if y != y or hi != hi:
        return y + hi
    return y if y <= hi else hi


def batch_rows(x, width: int, batch: tuple):
    """An input x (..., width) as the (1 or B, width) rows a kernel reads, or None (not covered).

    Covered: a leading shape () or `batch` (B = prod(batch)) with C-ordered rows; an array with
    the batch axis innermost is not, because the NumPy reference's einsums sum it in another
    order (the caller then takes its reference path).
    """
    x = np.asarray(x, dtype=float)
    if x.shape == (width,):
        return x.reshape(1, width)
    if x.shape == tuple(batch) + (width,):
        x2 = x.reshape(-1, width)
        if x2.shape[0] == 1 or x2.strides[0] >= x2.strides[1]:
            return x2
    return None
