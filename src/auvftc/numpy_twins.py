"""Scalar twins of NumPy operations, for compiled kernels that must match their NumPy reference.

A component's compiled step (numba) is checked against its NumPy reference, and gives the same
floating-point numbers when it performs the same operations in the same order. Most float64
ufuncs are the C library's functions applied element by element (``pow``, ``sin``, ``sqrt``,
``fmod``), which numba calls too, so ``x ** a``, ``np.sin`` and ``np.sqrt`` need no twin. What
does, on the x86-64 NumPy 2 wheels this package is tested with:

* `power`: ``x ** a`` with an exponent of size 1 (a Python float, a 0-d or a one-element array)
  takes NumPy's fast paths a = 2 → x·x, 0.5 → √x, −1 → 1/x, 1 → x, 0 → 1; with an exponent
  array of more than one element (a per-run column) every element goes through ``pow``. The
  caller passes ``fast`` = (the reference's exponent has size 1).
* `einsum_dot`: ``np.einsum("ij,...j->...i", A, x)`` (and ``"...ij,...j->...i"``) forms each
  row · vector product in two interleaved partial sums (even and odd j; SIMD lanes of two
  doubles, blocks of eight taken last pair first), then adds the two — when the rows of A are
  contiguous. When they are not (a batched sub-block taken by fancy indexing, such as
  `VehicleModel.inertial` of a DOF subset returns, has the batch axis innermost), it adds the
  products left to right: `sequential_dot`.
* `sign`, `maximum`, `minimum`: ``np.sign`` (0 at ±0, NaN kept), ``np.maximum`` /
  ``np.minimum`` (NaN in either argument gives NaN; Python's ``max``/``min`` do not).

``np.sum`` over a last axis of fewer than eight elements adds left to right (pairwise summation
starts at eight), which a plain loop reproduces. `tests/test_numpy_twins.py` checks each twin
bit for bit against NumPy; a NumPy build with other SIMD widths would change only the order of
additions in `einsum_dot` (round-off, ≤ a few ulp).
"""

from __future__ import annotations

import numba as nb
import numpy as np

__all__ = ["power", "sign", "maximum", "minimum", "einsum_dot", "sequential_dot", "einsum_row"]


@nb.njit(cache=True, inline="always")
def power(x, a, fast):
    """x ** a as NumPy computes it; ``fast``: the exponent had size 1 in the reference."""
    if fast:
        if a == 2.0:
            return x * x
        if a == 0.5:
            return np.sqrt(x)
        if a == 1.0:
            return x
        if a == -1.0:
            return 1.0 / x
        if a == 0.0:
            return 1.0
    return x**a


@nb.njit(cache=True, inline="always")
def sign(x):
    """np.sign for one float: ±1, 0 at ±0, NaN for NaN."""
    if x > 0.0:
        return 1.0
    if x < 0.0:
        return -1.0
    if x == 0.0:
        return 0.0
    return x


@nb.njit(cache=True, inline="always")
def maximum(a, b):
    """np.maximum for two floats (NaN in either gives NaN)."""
    if a >= b or a != a:
        return a
    return b


@nb.njit(cache=True, inline="always")
def minimum(a, b):
    """np.minimum for two floats (NaN in either gives NaN)."""
    if a <= b or a != a:
        return a
    return b


@nb.njit(cache=True, inline="always")
def einsum_dot(a, x, n):
    """Σⱼ a[j] x[j] over j < n in np.einsum's order (see the module docstring)."""
    l0 = 0.0
    l1 = 0.0
    i = 0
    count = n
    while count >= 8:
        l0 = a[i + 6] * x[i + 6] + l0
        l1 = a[i + 7] * x[i + 7] + l1
        l0 = a[i + 4] * x[i + 4] + l0
        l1 = a[i + 5] * x[i + 5] + l1
        l0 = a[i + 2] * x[i + 2] + l0
        l1 = a[i + 3] * x[i + 3] + l1
        l0 = a[i] * x[i] + l0
        l1 = a[i + 1] * x[i + 1] + l1
        i += 8
        count -= 8
    while count > 0:
        l0 = a[i] * x[i] + l0
        if count > 1:
            l1 = a[i + 1] * x[i + 1] + l1
        i += 2
        count -= 2
    return l0 + l1


@nb.njit(cache=True, inline="always")
def sequential_dot(a, x, n):
    """Σⱼ a[j] x[j] over j < n, left to right from 0 (np.einsum over non-contiguous rows)."""
    acc = 0.0
    for j in range(n):
        acc += a[j] * x[j]
    return acc


@nb.njit(cache=True, inline="always")
def einsum_row(a, x, n, sequential):
    """`sequential_dot` if ``sequential`` (the reference's rows are strided), else `einsum_dot`."""
    if sequential:
        return sequential_dot(a, x, n)
    return einsum_dot(a, x, n)
