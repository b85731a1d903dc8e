"""Causal measurement filters: wavelet denoising, moving average, low-pass.

A filter sits between the sensors and the controller/observer
(docs/concepts/data-flow.md): ``y_f = filt(y)`` is called once per control sample with the newest
measurement ``y`` of shape ``(..., n)`` and returns the filtered sample of the
same shape. Every filter is causal: its output at sample k depends only on
samples 0..k. ``reset()`` forgets the history; the batch shape and width of
``y`` are fixed by the first call after a reset.

Channel selection (all filters): with ``channels=None`` every column of ``y``
is filtered; if ``y`` has 12 columns they are taken to be the standard
measurement channels ``auvftc.sensors.CHANNELS`` (so phi, theta, psi are
treated as angles), otherwise no column is an angle. With ``channels`` a list
of channel names, ``y`` must have the 12 standard columns, only the named ones
are filtered and the others pass through unchanged.

Angle channels are filtered on their unwrapped history (unwrapped along time
like ``np.unwrap`` for the buffered filters, wrapped innovations for the low-pass), and the
output is wrapped back to [-pi, pi) with ``auvftc.rotations.wrap_angle``, so a
heading crossing +-pi is not smeared across the circle.

NaN samples (unmeasured channels) pass through as NaN; a buffered filter
outputs the raw sample of a channel while its window holds a NaN.
"""

from __future__ import annotations

from typing import Annotated, Literal

import numba as nb
import numpy as np
import pywt
from numba.np.unsafe.ndarray import to_fixed_tuple

from auvftc.rotations import _wrap_scalar, wrap_angle
from auvftc.sensors import ANGLE_CHANNELS, CHANNEL_INDEX, CHANNELS
from auvftc.parameters import PerRun

__all__ = ["WaveletDenoiser", "MovingAverage", "FirstOrderLowPass"]

_MAD_TO_SIGMA = 0.6745  # median(|N(0,1)|)


def _unwrap_time(a: np.ndarray) -> np.ndarray:
    """Unwrap angles along the time axis -2 (as ``np.unwrap``, period 2 pi, cheaper for short windows)."""
    out = np.empty_like(a)
    out[..., :1, :] = a[..., :1, :]
    np.cumsum(wrap_angle(np.diff(a, axis=-2)), axis=-2, out=out[..., 1:, :])
    out[..., 1:, :] += a[..., :1, :]
    return out


def _unwrap_last(a: np.ndarray) -> np.ndarray:
    """:func:`_unwrap_time` along the last axis (the same operations, time last)."""
    out = np.empty_like(a)
    out[..., :1] = a[..., :1]
    np.cumsum(wrap_angle(np.diff(a, axis=-1)), axis=-1, out=out[..., 1:])
    out[..., 1:] += a[..., :1]
    return out


def _median_last(a: np.ndarray) -> np.ndarray:
    """:func:`_median_time` along the last axis, keepdims."""
    m = a.shape[-1]
    s = np.sort(a, axis=-1)
    if m % 2:
        return s[..., m // 2 : m // 2 + 1]
    return 0.5 * (s[..., m // 2 - 1 : m // 2] + s[..., m // 2 : m // 2 + 1])


# Extension modes whose right edge reads only the last samples of the signal. For the others
# (periodic, periodization) the right edge wraps around to the start.
_WRAPPING_MODES = ("periodic", "periodization")


def _median_time(a: np.ndarray) -> np.ndarray:
    """Median along the time axis -2, keepdims (cheaper than np.median here; NaN sorts last)."""
    m = a.shape[-2]
    s = np.sort(a, axis=-2)
    if m % 2:
        return s[..., m // 2 : m // 2 + 1, :]
    return 0.5 * (s[..., m // 2 - 1 : m // 2, :] + s[..., m // 2 : m // 2 + 1, :])


# --------------------------------------------------------------------------
# Compiled path of WaveletDenoiser (numba)
# --------------------------------------------------------------------------
#
# The kernel computes the last reconstructed sample of steps 1-4 of WaveletDenoiser for every
# (run, channel) from tables built once in __init__: each dwt coefficient it needs is a list of
# F (filter value, row) terms summed in pywt's order, each reconstructed sample a sum over F/2
# coefficients of a and of d (pywt's valid upsampling convolution). The NumPy/pywt path of
# WaveletDenoiser is the reference; tests/test_speed_equivalence.py checks the two agree.
#
# Lanes without angle slide level 1 across calls (bit for bit the same sums): an interior
# coefficient of a_1 / d_1 (all F taps inside the window) is the streaming filter
# sum_j filt[j] x[tau - j] at a fixed sample tau, so it is computed once, when x[tau] arrives,
# and kept in a ring; per call only the coefficients near the window's ends are computed. The
# median of |d_1| merges those few with a per-lane sorted list of the interior |d_1| (one per
# parity of t: the window two samples later holds the same interior coefficients but the
# oldest, plus one). Angle lanes are unwrapped from the window's first sample, so their
# window values change with every shift: they recompute everything (from a ring of wrapped
# differences) and take the median with a comparator network.

# Extension modes the kernel implements: each reads samples inside the signal ("zero" reads
# none), so every coefficient is a fixed list of (tap, sample) terms.
_KERNEL_MODES = ("symmetric", "reflect", "periodic", "constant", "zero")
_LANES = 64  # (channel, run) lanes per block in the kernel (its loops over a block vectorise)
_TWO_PI = 2.0 * np.pi
_FOUR_PI = 4.0 * np.pi
_KEY_MAX = np.int64(np.iinfo(np.int64).max)  # above every |value| key; also the sign-bit mask


def _extension_index(e: int, n: int, mode: str) -> int:
    """Index of the sample that position e outside 0..n-1 of a length-n signal reads."""
    if mode == "symmetric":  # half-sample symmetric, period 2n
        m = e % (2 * n)
        return m if m < n else 2 * n - 1 - m
    if mode == "reflect":  # whole-sample symmetric, period 2n - 2
        m = e % (2 * n - 2)
        return m if m < n else 2 * n - 2 - m
    if mode == "periodic":
        return e % n
    if mode == "constant":
        return 0 if e < 0 else n - 1
    raise ValueError(f"mode: no sample index for {mode!r}")


def _dwt_terms(n: int, F: int, mode: str, k: int) -> list[tuple[int, int]]:
    """(tap, sample) terms of output k of pywt.dwt on a length-n signal, in pywt's summation order.

    Output k is the full convolution at i = 2k + 1, sum_j filt[j] x_ext[i - j]. pywt's
    downsampling convolution first adds the taps that read past the right end (descending tap
    index; ascending for "constant"), then those inside the signal (ascending), then those
    before its start (ascending); "zero" leaves the outside taps out.
    """
    i = 2 * k + 1
    right = [j for j in range(F) if i - j >= n]
    inside = [j for j in range(F) if 0 <= i - j < n]
    left = [j for j in range(F) if i - j < 0]
    if mode == "zero":
        return [(j, i - j) for j in inside]
    if mode != "constant":
        right.reverse()
    outside = lambda js: [(j, _extension_index(i - j, n, mode)) for j in js]  # noqa: E731
    return outside(right) + [(j, i - j) for j in inside] + outside(left)


def _sorting_network(n: int) -> np.ndarray:
    """Comparators (i, j), i < j, that sort n values ascending (min to i, max to j).

    Batcher's odd-even merge sort (Knuth, TAOCP vol. 3, §5.3.4) on the next power of two,
    without the comparators that touch the padding (padding with +inf leaves them idle).
    """
    P = 1
    while P < n:
        P *= 2
    pairs = []
    p = 1
    while p < P:
        k = p
        while k >= 1:
            for j in range(k % p, P - k, 2 * k):
                for i in range(min(k, P - j - k)):
                    if (i + j) // (2 * p) == (i + j + k) // (2 * p) and i + j + k < n:
                        pairs.append((i + j, i + j + k))
            k //= 2
        p *= 2
    return np.array(pairs, dtype=np.int64).reshape(-1, 2)


def _median_network(n: int) -> np.ndarray:
    """Comparators (i, j), i < j, that bring the median of n values to positions n//2 (and n//2 - 1):
    :func:`_sorting_network` without the comparators the median positions do not depend on."""
    live = {n // 2, n // 2 - 1} if n % 2 == 0 else {n // 2}
    kept = []
    for a, b in reversed(_sorting_network(n).tolist()):
        if a in live or b in live:
            kept.append((a, b))
            live.update((a, b))
    return np.array(kept[::-1], dtype=np.int64).reshape(-1, 2)


def _compiled_plan(
    w: pywt.Wavelet, N: int, L: int, mode: str, rec: list | None, soft: bool, root: float
) -> tuple | None:
    """The tables of :func:`_wavelet_kernel` (its arguments after the state), or None if it does not apply.

    Row layout: V holds the window (rows 0..N-1), a zero row (N), a_1..a_L, the reconstructed
    a_{L-1}..a_1 and the output row; D holds d_1..d_L. Only the coefficients the output depends
    on are computed (rec, see WaveletDenoiser._read_plan), plus all of d_1 for the median.

    Sliding level 1 (lanes without angle): the interior coefficients k0..k1 of a_1 and d_1 (all
    F taps inside the window, summed in ascending tap order) are the outputs of the streaming
    filters c(tau) = sum_j filt[j] x[tau - j] at tau = window start + 2k + 1, i.e. of age
    N - 2 - 2k at the newest sample; those lanes keep them in rings and compute only the other
    rows (sdec, a subset of dec), reading the window rows win_rows. With fewer than 2 interior
    coefficients there is no sliding (M = 0).

    Returns ((dec_lo, dec_hi), rec_phase, dec, sdec, slide, rec_rows, thr_rows, net, ints,
    root): dec = (rows, sources, lo taps, hi taps) of the full decomposition; slide = (a_1
    rows from the ring as (row, age), d_1 rows from the ring that the output reads, the other
    d_1 rows, win_rows, sorting networks of the interior and the other |d_1|); ints = [V rows,
    D rows, n_1, first d_1 row, output row, soft, M, k0, k1, ring length R].
    """
    if mode not in _KERNEL_MODES or rec is None:
        return None
    F = w.dec_len
    n = [N]
    for _ in range(L):
        n.append(pywt.dwt_coeff_len(n[-1], F, mode))
    if mode == "reflect" and min(n[:L]) < 2:
        return None
    zero_row = N
    va, vr, vd = [0] * (L + 1), [0] * (L + 1), [0] * (L + 1)
    nv = N + 1
    for lev in range(1, L + 1):
        va[lev], nv = nv, nv + n[lev]
    for lev in range(L - 1, 0, -1):
        vr[lev], nv = nv - rec[lev][0], nv + rec[lev][1] - rec[lev][0] + 1
    final, nv = nv, nv + 1
    nd = 0
    for lev in range(1, L + 1):
        vd[lev], nd = nd, nd + n[lev]
    span = lambda lev: set(range(rec[lev][0], rec[lev][1] + 1))  # noqa: E731
    need_a = [set() for _ in range(L + 1)]
    need_d = [set()] + [span(lev) for lev in range(1, L + 1)]
    need_a[L] = span(L)
    need_d[1] = set(range(n[1]))  # all of d_1: its median sets the threshold
    terms = {}
    for lev in range(L, 0, -1):  # what each level reads of the one below
        for k in need_a[lev] | need_d[lev]:
            terms[lev, k] = _dwt_terms(n[lev - 1], F, mode, k)
            if lev > 1:
                need_a[lev - 1].update(s for _, s in terms[lev, k])
    # level-1 coefficients taken from the streaming filters: 2k + 1 - (F - 1) >= 0, 2k + 1 <= N - 1
    # (their terms are then the F taps in ascending order, checked)
    k0, k1 = (F - 1) // 2, (N - 2) // 2
    inner = {k for k in range(k0, k1 + 1) if terms[1, k] == [(j, 2 * k + 1 - j) for j in range(F)]}
    if len(inner) < 2 or len(inner) != k1 - k0 + 1:
        inner = set()
    lo, hi = np.array(w.dec_lo), np.array(w.dec_hi)
    dec_rows, dec_src, dec_clo, dec_chi, plain_rows = [], [], [], [], []
    for lev in range(1, L + 1):
        base = 0 if lev == 1 else va[lev - 1]
        for k in sorted(need_a[lev] | need_d[lev]):
            taps = [j for j, _ in terms[lev, k]]
            pad = F - len(taps)  # "zero" mode: the outside taps add exact zeros
            if not (lev == 1 and k in inner):
                plain_rows.append(len(dec_rows))  # computed per call on the sliding lanes too
            dec_rows.append((va[lev] + k if k in need_a[lev] else -1, vd[lev] + k if k in need_d[lev] else -1))
            dec_src.append([base + s for _, s in terms[lev, k]] + [zero_row] * pad)
            dec_clo.append(list(lo[taps]) + [0.0] * pad)
            dec_chi.append(list(hi[taps]) + [0.0] * pad)
    # reconstructed a_{l-1}[o] = (0 + sum_j rec_lo[2j + p] a_l[i - j]) + sum_j rec_hi[2j + p] d_l[i - j],
    # p = o % 2, i = o // 2 + F/2 - 1, j = 0..F/2-1 (pywt.idwt: the a pass, then the d pass)
    rec_rows = []
    for lev in range(L, 0, -1):
        outs = range(rec[lev - 1][0], rec[lev - 1][1] + 1) if lev > 1 else [N - 1]
        a_base = va[L] if lev == L else vr[lev]
        for o in outs:
            i = o // 2 + F // 2 - 1
            rec_rows.append((vr[lev - 1] + o if lev > 1 else final, a_base + i, vd[lev] + i, o % 2))
    thr_rows = [vd[lev] + k for lev in range(1, L + 1) for k in sorted(span(lev))]
    rl, rh = w.rec_lo, w.rec_hi
    rec_phase = (tuple(rl[0::2]), tuple(rl[1::2]), tuple(rh[0::2]), tuple(rh[1::2]))
    i64 = lambda a, *shape: np.array(a, dtype=np.int64).reshape(-1, *shape)  # noqa: E731
    dec = (i64(dec_rows, 2), i64(dec_src, F), np.array(dec_clo).reshape(-1, F), np.array(dec_chi).reshape(-1, F))
    sel = np.array(plain_rows, dtype=np.int64)
    sdec = tuple(a[sel] for a in dec)
    # what the sliding lanes read of the window: the samples of the level-1 rows they compute
    win_rows = sorted({s for i in plain_rows for s in dec_src[i] if s < N})
    slide = (
        i64([(va[1] + k, N - 2 - 2 * k) for k in sorted(need_a[1] & inner)], 2),  # a_1 rows: (row, age)
        i64([(vd[1] + k, N - 2 - 2 * k) for k in sorted(span(1) & inner)], 2),  # d_1 rows the output reads
        i64([vd[1] + k for k in range(n[1]) if k not in inner]),  # d_1 rows computed per call
        i64(win_rows),
        _sorting_network(len(inner)),  # of the interior keys (the first two windows)
        _sorting_network(n[1] - len(inner)),  # of the other d_1 keys
    )
    ints = [nv, nd, n[1], vd[1], final, soft, len(inner), k0, k1, N + 1]
    return (
        (tuple(w.dec_lo), tuple(w.dec_hi)), rec_phase, dec, sdec, slide,
        i64(rec_rows, 4), i64(thr_rows), _median_network(n[1]), i64(ints), float(root),
    )  # fmt: skip


@nb.njit(cache=True)
def _wrapped_diff(tile, row, m, dw):
    # dw[bb] = wrap_angle(x[row] - x[row - 1]) for the block's lanes (tile (2N, W)): a remainder
    # without fmod for differences in (-3 pi, 3 pi), the general one for the others
    slow = 0
    for bb in range(m):
        v = (tile[row, bb] - tile[row - 1, bb]) + np.pi
        # v mod 2 pi for v in (-2 pi, 4 pi): exact for v >= 0, v + 2 pi below (as fmod + shift)
        r = v - _TWO_PI if v >= _TWO_PI else (v if v >= 0.0 else v + _TWO_PI)
        w = r - np.pi
        dw[bb] = w - _TWO_PI if w >= np.pi else w
        slow += (v <= -_TWO_PI) | (v >= _FOUR_PI) | (v != v)
    if slow:  # an angle difference outside (-3 pi, 3 pi), inf or NaN
        for bb in range(m):
            d = tile[row, bb] - tile[row - 1, bb]
            v = d + np.pi
            if (v <= -_TWO_PI) | (v >= _FOUR_PI) | (v != v):
                dw[bb] = _wrap_scalar(d)


@nb.njit(cache=True)
def _unwrap_window(tile, dw, pos, m, V, cum):
    # V[i] = the window tile[pos + i] (tile (2N, W)) of the block's lanes, oldest first,
    # unwrapped along time as _unwrap_last does, from the wrapped differences dw[pos + i]
    # (rows as tile): u[0] = x[0], u[i] = (w[1] + ... + w[i]) + x[0]
    N = tile.shape[0] // 2
    for bb in range(m):
        V[0, bb] = tile[pos, bb]
        cum[bb] = 0.0  # 0 + w[1] = w[1]: w is never -0.0
    for i in range(1, N):
        for bb in range(m):
            cum[bb] += dw[pos + i, bb]
            V[i, bb] = cum[bb] + V[0, bb]


@nb.njit(cache=True)
def _load_window(tile, pos, m, ang, V, cum):
    # V[i] = the window tile[pos + i] (tile (2N, W)), oldest first, the angle lanes (ang)
    # unwrapped: _unwrap_window on the differences _wrapped_diff (which the kernel keeps in a
    # ring for its blocks of angles, one row per sample)
    N = tile.shape[0] // 2
    dw = np.empty_like(tile)
    for i in range(1, N):
        _wrapped_diff(tile, pos + i, m, dw[pos + i])
    _unwrap_window(tile, dw, pos, m, V, cum)
    for i in range(N):
        for bb in range(m):
            V[i, bb] = V[i, bb] if ang[bb] else tile[pos + i, bb]


@nb.njit(cache=True)
def _decompose(V, D, m, dec_lo, dec_rows, dec_src, dec_clo, dec_chi):
    # each needed a_l[k] -> V[ra], d_l[k] -> D[rd]: sum_j c[j] V[src[j]], terms in pywt's order
    F = len(dec_lo)  # a compile-time constant: the tap loops unroll and the lane loops vectorise
    for jb in range(dec_rows.shape[0]):
        ra, rd = dec_rows[jb, 0], dec_rows[jb, 1]
        src = to_fixed_tuple(dec_src[jb], F)
        cl = to_fixed_tuple(dec_clo[jb], F)
        ch = to_fixed_tuple(dec_chi[jb], F)
        if ra >= 0 and rd >= 0:
            for bb in range(m):
                sa = 0.0
                sd = 0.0
                for j in range(F):
                    x = V[src[j], bb]
                    sa += cl[j] * x
                    sd += ch[j] * x
                V[ra, bb] = sa
                D[rd, bb] = sd
        elif ra >= 0:
            for bb in range(m):
                sa = 0.0
                for j in range(F):
                    sa += cl[j] * V[src[j], bb]
                V[ra, bb] = sa
        else:
            for bb in range(m):
                sd = 0.0
                for j in range(F):
                    sd += ch[j] * V[src[j], bb]
                D[rd, bb] = sd


@nb.njit(cache=True)
def _universal_threshold(D, T, m, net, dims, root, lam):
    # lam = median(|d_1|) / 0.6745 * sqrt(2 ln N) per lane (step 2); the median by a comparator
    # network with NaN sorted last, as np.sort
    n1, d1 = dims[2], dims[3]
    for k in range(n1):
        for bb in range(m):
            T[k, bb] = abs(D[d1 + k, bb])
    for p in range(net.shape[0]):
        i, j = net[p, 0], net[p, 1]
        for bb in range(m):
            a = T[i, bb]
            b = T[j, bb]
            swap = (b < a) | (a != a)
            T[i, bb] = b if swap else a
            T[j, bb] = a if swap else b
    h = n1 // 2
    for bb in range(m):
        med = T[h, bb] if n1 % 2 else 0.5 * (T[h - 1, bb] + T[h, bb])
        lam[bb] = med / _MAD_TO_SIGMA * root


@nb.njit(cache=True)
def _shrink(D, m, thr_rows, lam, soft):
    # step 3 on the rows the output reads: soft sign(d) max(|d| - lam, 0), hard d 1{|d| > lam}
    # (np.sign and np.maximum semantics: NaN propagates)
    for r in thr_rows:
        if soft:
            for bb in range(m):
                d = D[r, bb]
                t = abs(d) - lam[bb]
                t = t if (t >= 0.0) | (t != t) else 0.0
                s = 1.0 if d > 0.0 else (-1.0 if d < 0.0 else (0.0 if d == 0.0 else d))
                D[r, bb] = s * t
        else:
            for bb in range(m):
                d = D[r, bb]
                D[r, bb] = d if abs(d) > lam[bb] else 0.0


@nb.njit(cache=True)
def _reconstruct(V, D, m, rec_phase, rec_rows):
    # step 4 at the samples the output reads, level L down to the output row
    F2 = len(rec_phase[0])
    for jr in range(rec_rows.shape[0]):
        ro, ra, rd = rec_rows[jr, 0], rec_rows[jr, 1], rec_rows[jr, 2]
        if rec_rows[jr, 3] == 0:
            ga, gd = rec_phase[0], rec_phase[2]
        else:
            ga, gd = rec_phase[1], rec_phase[3]
        for bb in range(m):
            sa = 0.0
            sd = 0.0
            for j in range(F2):
                sa += ga[j] * V[ra - j, bb]
                sd += gd[j] * D[rd - j, bb]
            V[ro, bb] = (0.0 + sa) + sd


@nb.njit(cache=True)
def _slide_push(tile, at, m, dec_lo, dec_hi, ring_lo, ring_hi, rt):
    # the streaming filters at the newest sample x[t] (tile rows at, at + N): ring[rt] =
    # sum_j filt[j] x[t - j], ascending j (the terms of an interior coefficient in pywt's order)
    N = tile.shape[0] // 2
    F = len(dec_lo)
    for bb in range(m):
        sl = 0.0
        sh = 0.0
        for j in range(F):
            x = tile[at + N - j, bb]
            sl += dec_lo[j] * x
            sh += dec_hi[j] * x
        ring_lo[rt, bb] = sl
        ring_hi[rt, bb] = sh


@nb.njit(cache=True)
def _sort_keys(S, m, net):
    # sort the int64 keys S[:, bb] ascending with the comparators net
    for p in range(net.shape[0]):
        i, j = net[p, 0], net[p, 1]
        for bb in range(m):
            a = S[i, bb]
            b = S[j, bb]
            S[i, bb] = a if a < b else b
            S[j, bb] = b if a < b else a


@nb.njit(cache=True)
def _replace_key(S, E, M, m, r, x):
    # in the ascending keys S[0..M-1, bb] (S[M] = _KEY_MAX), replace one key equal to r[bb]
    # by x[bb]: E[1..M] = S without r (e[i] = S[i] if S[i] < r else S[i + 1]), E[0] = -1 (below
    # every key), then the insertion of x, new[i] = min(max(e[i - 1], x), e[i])
    for i in range(M):
        for bb in range(m):
            s = S[i, bb]
            E[i + 1, bb] = s if s < r[bb] else S[i + 1, bb]
    for bb in range(m):
        E[0, bb] = -1
    for i in range(M):
        for bb in range(m):
            p = E[i, bb]
            v = p if p > x[bb] else x[bb]
            e = E[i + 1, bb]
            S[i, bb] = v if v < e else e


@nb.njit(cache=True)
def _merge_median(S, M, Dk, bnd_rows, bnd_net, Bk, m, n1, root, lam, kb):
    # lam = median(|d_1|) / 0.6745 * sqrt(2 ln N) from the ascending keys S (the M interior
    # |d_1|) and the d_1 rows bnd_rows of D (keys Dk), sorted into Bk: the r-th smallest
    # (1-based) of the union is min over i + j = r of max(S_i, B_j) (S_0 = B_0 = -1, below all)
    nb_ = bnd_rows.size
    for i in range(nb_):
        row = bnd_rows[i]
        for bb in range(m):
            Bk[i, bb] = Dk[row, bb] & _KEY_MAX
    _sort_keys(Bk, m, bnd_net)
    h = n1 // 2
    for q in range(1 if n1 % 2 else 2):  # kb[0] = sorted[h], kb[1] = sorted[h - 1]
        rank = h + 1 - q
        for bb in range(m):
            kb[q, bb] = _KEY_MAX
        for j in range(max(0, rank - M), min(nb_, rank) + 1):
            i = rank - j
            for bb in range(m):
                a = S[i - 1, bb] if i > 0 else -1
                b = Bk[j - 1, bb] if j > 0 else -1
                c = a if a > b else b
                kb[q, bb] = c if c < kb[q, bb] else kb[q, bb]
    f = kb.view(np.float64)
    for bb in range(m):
        med = f[0, bb] if n1 % 2 else 0.5 * (f[1, bb] + f[0, bb])
        lam[bb] = med / _MAD_TO_SIGMA * root


@nb.njit(cache=True)
def _wavelet_kernel(
    y, src, bm, nplain, nslide, ang, buf, dwr, nancnt, ring_lo, ring_hi, srt, state,
    filt, rec_phase, dec, sdec, slide, rec_rows, thr_rows, net, dims, root,
):  # fmt: skip
    """One WaveletDenoiser step ([002] §12 reconstruction, steps 1-4) for the flat sample y
    (runs x columns): push the sample, return the output (same shape).

    Lanes (a selected channel of one run) go in blocks of at most W: lane bb of block k reads
    y[src[k, bb]] (bm[k] lanes); the first nplain blocks hold the channels that are not
    angles, the others the angles. buf (blocks, 2N, W) is the ring buffer of the samples (each
    at k and k + N), dwr (blocks - nplain, 2N, W) that of the wrapped differences of the angle
    blocks, nancnt and ang (blocks, W) the NaN count of each window and the angle lanes,
    state = [next write position, samples since reset]. The first nslide blocks (nplain, or
    0 if the plan has no sliding level 1) slide level 1: ring_lo / ring_hi (nslide, R, W) hold
    the streaming filters at the last R samples (row t mod R), srt (nslide, 2, M + 1, W) the
    M interior |d_1| of the last windows ending at an even / odd t, ascending, as int64 keys
    (the bits of a |value|: the order of np.sort, NaN last), then a padding row. The other
    arguments are the tables of _compiled_plan.
    """
    out = y.copy()
    nblk = buf.shape[0]
    N = buf.shape[1] // 2
    W = buf.shape[2]
    pos, count = state[0], state[1]
    for k in range(nblk):
        for bb in range(bm[k]):
            v = y[src[k, bb]]
            if count >= N and np.isnan(buf[k, pos, bb]):
                nancnt[k, bb] -= 1
            if np.isnan(v):
                nancnt[k, bb] += 1
            buf[k, pos, bb] = v
            buf[k, pos + N, bb] = v
    t = count  # index of the new sample since reset
    M, k0, k1, R = dims[6], dims[7], dims[8], dims[9]
    for k in range(nslide):
        _slide_push(buf[k], pos, bm[k], filt[0], filt[1], ring_lo[k], ring_hi[k], t % R)
    for k in range(nplain, nblk):
        dw = dwr[k - nplain]
        _wrapped_diff(buf[k], pos + N, bm[k], dw[pos])
        dw[pos + N, : bm[k]] = dw[pos, : bm[k]]
    pos = pos + 1 if pos + 1 < N else 0
    count += 1
    state[0] = pos
    state[1] = count
    if count < N or nblk == 0:
        return out
    copy_a, copy_d, bnd_rows, win_rows, int_net, bnd_net = slide
    xk = np.empty(W, dtype=np.int64)
    rk = np.empty(W, dtype=np.int64)
    E = np.empty((M + 1, W), dtype=np.int64)
    if nslide:
        # this window's sorted interior |d_1|: those of the window two samples ago without the
        # oldest coefficient (now of age N - 2 k0), with the newest (age N - 2 - 2 k1); sorted
        # in full on the first two windows
        keys = ring_hi.view(np.int64)
        par = t % 2
        for k in range(nslide):
            m = bm[k]
            S = srt[k, par]
            if count - N < 2:
                for kk in range(k0, k1 + 1):
                    row = (t - (N - 2 - 2 * kk) + R) % R
                    for bb in range(m):
                        S[kk - k0, bb] = keys[k, row, bb] & _KEY_MAX
                _sort_keys(S, m, int_net)
            else:
                r_old = (t - (N - 2 * k0) + R) % R
                r_new = (t - (N - 2 - 2 * k1) + R) % R
                for bb in range(m):
                    rk[bb] = keys[k, r_old, bb] & _KEY_MAX
                    xk[bb] = keys[k, r_new, bb] & _KEY_MAX
                _replace_key(S, E, M, m, rk, xk)
    V = np.empty((dims[0], W))
    V[N] = 0.0  # the zero row ("zero" mode padding); every other row is written before it is read
    D = np.empty((dims[1], W))
    Dk = D.view(np.int64)
    T = np.empty((dims[2], W))
    Bk = np.empty((max(1, bnd_rows.size), W), dtype=np.int64)
    kb = np.empty((2, W), dtype=np.int64)
    lam = np.empty(W)
    cum = np.empty(W)
    bad = np.empty(W, dtype=np.bool_)
    final, soft = dims[4], dims[5] != 0
    for k in range(nblk):
        m = bm[k]
        nbad = 0
        for bb in range(m):
            bad[bb] = nancnt[k, bb] > 0
            nbad += bad[bb]
        if nbad == m:
            continue  # every window holds a NaN: raw samples, already in out
        tile = buf[k]
        if k < nslide:  # level 1 from the rings, but for the rows near the window's ends
            for r in win_rows:
                for bb in range(m):
                    V[r, bb] = tile[pos + r, bb]
            for jc in range(copy_a.shape[0]):
                row, rr = copy_a[jc, 0], (t - copy_a[jc, 1] + R) % R
                for bb in range(m):
                    V[row, bb] = ring_lo[k, rr, bb]
            for jc in range(copy_d.shape[0]):
                row, rr = copy_d[jc, 0], (t - copy_d[jc, 1] + R) % R
                for bb in range(m):
                    D[row, bb] = ring_hi[k, rr, bb]
            _decompose(V, D, m, filt[0], sdec[0], sdec[1], sdec[2], sdec[3])
            _merge_median(srt[k, t % 2], M, Dk, bnd_rows, bnd_net, Bk, m, dims[2], root, lam, kb)
        else:
            if k < nplain:
                for i in range(N):
                    for bb in range(m):
                        V[i, bb] = tile[pos + i, bb]
            else:
                _unwrap_window(tile, dwr[k - nplain], pos, m, V, cum)
                for bb in range(m):  # a NaN anywhere in an unwrapped window reaches its last sample
                    bad[bb] = np.isnan(V[N - 1, bb])
            _decompose(V, D, m, filt[0], dec[0], dec[1], dec[2], dec[3])
            _universal_threshold(D, T, m, net, dims, root, lam)
        _shrink(D, m, thr_rows, lam, soft)
        _reconstruct(V, D, m, rec_phase, rec_rows)
        for bb in range(m):
            if not bad[bb]:
                v = V[final, bb]
                out[src[k, bb]] = _wrap_scalar(v) if ang[k, bb] else v
    return out


class _ChannelFilter:
    """Column selection, angle handling and shape bookkeeping shared by the filters."""

    def __init__(self, channels: list[str] | None) -> None:
        if channels is None:
            self.channels: tuple[str, ...] | None = None
        else:
            if isinstance(channels, str):
                raise ValueError(f"channels: must be a list of channel names, got the string {channels!r}")
            names = tuple(channels)
            for c in names:
                if c not in CHANNEL_INDEX:
                    raise ValueError(f"channels: unknown channel {c!r}; expected names from {list(CHANNELS)}")
            if len(set(names)) != len(names):
                raise ValueError(f"channels: duplicate channel names in {list(names)}")
            if not names:
                raise ValueError("channels: must name at least one channel (or be None)")
            self.channels = names
        self._shape: tuple[int, ...] | None = None
        self._cols: np.ndarray | None = None
        self._ang: np.ndarray | None = None  # indices into the selected columns

    def _prepare(self, y: np.ndarray) -> np.ndarray:
        """Validate y, fix shapes on the first call; return the selected columns (a copy)."""
        if y.ndim == 0:
            raise ValueError("y: expected an array of shape (..., n), got a scalar")
        if self._shape is None:
            n = y.shape[-1]
            if self.channels is not None:
                if n != len(CHANNELS):
                    raise ValueError(
                        f"y: with channels given, y must have the {len(CHANNELS)} standard columns, got shape {y.shape}"
                    )
                names = self.channels
                cols = np.array([CHANNEL_INDEX[c] for c in names])
            else:
                cols = np.arange(n)
                names = CHANNELS if n == len(CHANNELS) else ()
            self._cols = cols
            self._ang = np.array([i for i, c in enumerate(names) if c in ANGLE_CHANNELS], dtype=int)
            self._shape = y.shape
            self._allocate(y.shape[:-1], cols.size)
        elif y.shape != self._shape:
            raise ValueError(f"y: shape {y.shape} differs from {self._shape} of the first call since reset()")
        return y[..., self._cols]

    def _allocate(self, batch: tuple[int, ...], n: int) -> None:  # pragma: no cover - overridden
        pass

    def reset(self) -> None:
        """Forget the history; the next call starts a new signal (any shape)."""
        self._shape = None
        self._cols = None
        self._ang = None


class _Buffered(_ChannelFilter):
    """A ring buffer of the last ``window`` samples, shape (..., window, n)."""

    def __init__(self, window: int, channels: list[str] | None, *, min_window: int = 1) -> None:
        if isinstance(window, bool) or not isinstance(window, (int, np.integer)):
            raise ValueError(f"window: must be an integer number of samples, got {window!r}")
        if window < min_window:
            raise ValueError(f"window: must be >= {min_window}, got {window}")
        self.window = int(window)
        super().__init__(channels)
        self._buf: np.ndarray | None = None
        self._pos = 0  # next write position
        self._count = 0  # samples received since reset

    def _allocate(self, batch: tuple[int, ...], n: int) -> None:
        self._buf = np.empty(batch + (self.window, n))
        self._pos = 0
        self._count = 0
        self._order = np.arange(self.window)

    def reset(self) -> None:
        super().reset()
        self._buf = None
        self._pos = 0
        self._count = 0

    def _push(self, x: np.ndarray) -> None:
        self._buf[..., self._pos, :] = x
        self._pos = (self._pos + 1) % self.window
        self._count += 1

    def _history(self) -> np.ndarray:
        """Buffered samples, oldest first, angle columns unwrapped: (..., m, n), m = min(count, window)."""
        m = min(self._count, self.window)
        if self._count <= self.window:
            seq = self._buf[..., :m, :].copy()
        else:
            seq = np.take(self._buf, (self._pos + self._order) % self.window, axis=-2)
        if self._ang.size:
            seq[..., self._ang] = _unwrap_time(seq[..., self._ang])
        return seq

    def _finish(self, y: np.ndarray, x: np.ndarray, out_sel: np.ndarray, seq: np.ndarray) -> np.ndarray:
        """Wrap angles, keep raw values where the window holds NaN, write into a copy of y."""
        if self._ang.size:
            out_sel[..., self._ang] = wrap_angle(out_sel[..., self._ang])
        bad = np.isnan(seq).any(axis=-2)
        out_sel = np.where(bad, x, out_sel)
        out = y.copy()
        out[..., self._cols] = out_sel
        return out


class WaveletDenoiser(_Buffered):
    """Causal sliding-window wavelet denoising ([002] §12, reconstruction).

    [002] denoises the sensor signals by a "three-layer Daubechies wavelet
    reconstruction"; order and thresholding are not given, and its note
    reconstructs it as db4, level 3, soft universal threshold on a causal
    sliding window. At each new sample, on the last N = ``window`` samples of
    each channel (oldest first; angle channels unwrapped):

    1. ``c = [a_L, d_L, ..., d_1] = pywt.wavedec(seq, wavelet, mode, level)``
       along time;
    2. sigma = median(|d_1|) / 0.6745 (noise scale from the finest details,
       per channel), lambda = sigma sqrt(2 ln N) (universal threshold);
    3. every detail d_j is thresholded: soft ``sign(d) max(|d| - lambda, 0)``
       or hard ``d 1{|d| > lambda}``; the approximation a_L is kept;
    4. ``pywt.waverec`` reconstructs the window; the output is its LAST
       sample (the one at the current time), so the filter is causal.

    Until ``window`` samples have arrived the raw sample is output.
    The output sample sits at the window edge, where the boundary extension
    (``mode``) matters; "symmetric" (the PyWavelets default) is the default
    here. For a slowly varying signal (well below fs / 2^(level+1)) in white
    noise it removes about 40 % of the noise RMS with the defaults (an offline,
    non-causal reconstruction removes more).

    Parameters
    ----------
    wavelet : str, optional
        A discrete wavelet name from ``pywt.wavelist(kind="discrete")``.
        Default "db4".
    level : int, optional
        Decomposition level, 1 <= level <= ``pywt.dwt_max_level(window,
        wavelet)``. Default 3.
    threshold : {"soft", "hard"}, optional
        Thresholding rule. Default "soft".
    window : int, optional
        Sliding-window length N in samples (>= 2). Default 64.
    channels : list of str, optional
        Channels to filter (module docstring). Default None (all columns).
    mode : str, optional
        PyWavelets signal-extension mode (``pywt.Modes.modes``). Default
        "symmetric".
    """

    def __init__(
        self,
        wavelet: str = "db4",
        level: int = 3,
        threshold: Literal["soft", "hard"] = "soft",
        window: int = 64,
        channels: list[str] | None = None,
        mode: str = "symmetric",
    ) -> None:
        super().__init__(window, channels, min_window=2)
        if wavelet not in pywt.wavelist(kind="discrete"):
            raise ValueError(f"wavelet: {wavelet!r} is not a discrete wavelet in pywt.wavelist(kind='discrete')")
        self.wavelet = wavelet
        self._wavelet = pywt.Wavelet(wavelet)
        if isinstance(level, bool) or not isinstance(level, (int, np.integer)):
            raise ValueError(f"level: must be an integer, got {level!r}")
        max_level = pywt.dwt_max_level(self.window, self._wavelet.dec_len)
        if not 1 <= level <= max_level:
            raise ValueError(
                f"level: must be between 1 and pywt.dwt_max_level({self.window}, {wavelet!r}) = {max_level}, got {level}"
            )
        self.level = int(level)
        if threshold not in ("soft", "hard"):
            raise ValueError(f"threshold: must be 'soft' or 'hard', got {threshold!r}")
        self.threshold = threshold
        if mode not in pywt.Modes.modes:
            raise ValueError(f"mode: must be one of {pywt.Modes.modes}, got {mode!r}")
        self.mode = mode
        self._root = np.sqrt(2.0 * np.log(self.window))
        self._plan = self._tail_plan()
        # tables of the compiled path, or None: the pywt path
        self._compiled = _compiled_plan(
            self._wavelet, self.window, self.level, mode, self._read_plan(), threshold == "soft", self._root
        )

    # Implementation notes (speed; the result is bit-identical to steps 1-4 with
    # pywt.wavedec / pywt.waverec on the (..., N, n) history, except possibly the sign bit of a
    # NaN output, e.g. from an inf input, which numpy's vector and scalar loops may propagate
    # differently; tests/test_speed_equivalence.py checks this against that reference):
    #
    # * The history is kept time-last, (..., n, 2N), every sample written twice (at k and
    #   k + N), so the window oldest-first is the slice [pos, pos + N). pywt.dwt / pywt.idwt
    #   are called per level (what wavedec / waverec do, without their per-call checks);
    #   each 1-D signal goes through the same convolution whatever the axis.
    # * Only the last sample of the reconstruction is output. pywt's reconstruction of a
    #   sample is a plain sum over F/2 consecutive coefficients of each input (no boundary
    #   extension), so idwt on the coefficient slices it reads gives that sample with the
    #   same operations. For a non-wrapping extension mode, the last outputs of dwt depend
    #   only on the end of its input, through the same operations (the centre loop, then the
    #   right-edge loop indexed from the end), once an even number of leading samples is
    #   dropped and at least F samples remain: levels >= 2 are computed on such tails. d_1 is
    #   always computed in full (its median sets the threshold). See _tail_plan.
    # * NaN bookkeeping: a per-column count of NaN samples in the window replaces
    #   np.isnan(history).any(); angle columns are checked on their unwrapped history.
    # * Compiled path (_wavelet_kernel, for the modes in _KERNEL_MODES, the default): the same
    #   steps in numba, the (channel, run) pairs as lanes of its vectorised loops, computing
    #   all of d_1 and only the coefficients the output reads (_read_plan), each summed term
    #   by term in pywt's order (bit for bit equal to this path on x86-64, where neither pywt
    #   nor numba fuses multiply-adds; tests/test_speed_equivalence.py checks agreement to
    #   round-off). Setting _compiled = None on a new filter selects this path. The channels
    #   that are not angles slide level 1 across calls (see the comment above _KERNEL_MODES):
    #   only the level-1 coefficients near the window's ends are computed per call.

    def _read_plan(self) -> list | None:
        """rec[l] = (lo, hi), the indices of the level-l coefficients that the output sample
        reads (l = 1..level; rec[0] = None), or None if the reconstruction does not fit."""
        F = self._wavelet.dec_len
        R = self._wavelet.rec_len
        if R % 2 or R != F:
            return None
        N, L = self.window, self.level
        n = [N]
        for _ in range(L):
            n.append(pywt.dwt_coeff_len(n[-1], F, self.mode))
        rec: list[tuple[int, int] | None] = [None] * (L + 1)
        lo = hi = N - 1
        for lev in range(1, L + 1):
            # output o of idwt reads inputs o // 2 .. o // 2 + R/2 - 1
            lo, hi = lo // 2, hi // 2 + R // 2 - 1
            if hi > n[lev] - 1 or hi - lo + 1 < R // 2:
                return None
            rec[lev] = (lo, hi)
        return rec

    def _tail_plan(self) -> tuple | None:
        """Index plan of the tail computation, or None for the full transform (wrapping modes).

        Returns (rec, starts): rec as :meth:`_read_plan`; starts[l] = the even index of a_{l-1}
        from which level l's dwt input is taken (0 = the whole signal).
        """
        if self.mode in _WRAPPING_MODES:
            return None
        rec = self._read_plan()
        if rec is None:
            return None
        F = self._wavelet.dec_len
        N, L = self.window, self.level
        n = [N]
        for _ in range(L):
            n.append(pywt.dwt_coeff_len(n[-1], F, self.mode))
        starts = [0] * (L + 1)
        need = rec[L][0]  # first output of level L that is needed (a_L and d_L)
        for lev in range(L, 1, -1):
            # outputs k >= need must come from the centre or right-edge loop of the tail:
            # 2 (k - s/2) + 1 >= F, and the tail must keep >= F samples
            cand = min(2 * need + 1 - F, n[lev - 1] - F)
            start = cand - (cand % 2) if cand > 0 else 0
            starts[lev] = start
            need = min(rec[lev - 1][0], start)
        return rec, starts

    def _allocate(self, batch: tuple[int, ...], n: int) -> None:
        self._pos = 0
        self._count = 0
        self._all_cols = self.channels is None
        if self._compiled is not None:
            runs = int(np.prod(batch, dtype=np.int64))
            ints = self._compiled[-2]
            M, R = int(ints[6]), int(ints[9])
            width = self._shape[-1]
            # lanes: selected channel c of run b reads y[b, cols[c]]; the channels without angle go first, in
            # blocks of their own (the sliding path when the plan has one), then the angles
            is_ang = np.isin(np.arange(n), self._ang)
            groups = [np.flatnonzero(~is_ang), np.flatnonzero(is_ang)]
            W = max(1, min(_LANES, max(g.size for g in groups) * runs))
            src, bang = [], []
            for g in groups:
                flat = (np.arange(runs)[None, :] * width + self._cols[g][:, None]).ravel()  # channel-major
                for i in range(0, flat.size, W):
                    src.append(flat[i : i + W])
                    bang.append(bool(is_ang[g[0]]))
            blocks = len(src)
            nplain = sum(not a for a in bang)
            nslide = nplain if M else 0
            bm = np.array([b.size for b in src], dtype=np.int64)
            src_arr = np.zeros((blocks, W), dtype=np.int64)
            ang = np.zeros((blocks, W), dtype=np.bool_)
            for k, b in enumerate(src):
                src_arr[k, : b.size] = b
                ang[k, : b.size] = bang[k]
            buf = np.zeros((blocks, 2 * self.window, W))
            nancnt = np.zeros((blocks, W), dtype=np.int64)
            dwr = np.zeros((blocks - nplain, 2 * self.window, W))
            ring_lo = np.zeros((nslide, R, W))
            ring_hi = np.zeros((nslide, R, W))
            srt = np.full((nslide, 2, M + 1, W), _KEY_MAX, dtype=np.int64)
            state = np.zeros(2, dtype=np.int64)
            self._kargs = (src_arr, bm, nplain, nslide, ang, buf, dwr, nancnt, ring_lo, ring_hi, srt, state)
            self._kargs += self._compiled
            return
        self._tbuf = np.empty(batch + (n, 2 * self.window))
        self._nanbuf = np.zeros(batch + (n, self.window), dtype=bool)
        self._nancount = np.zeros(batch + (n,), dtype=np.intp)

    def reset(self) -> None:
        super().reset()
        self._tbuf = None
        self._nanbuf = None
        self._nancount = None
        self._kargs = None

    def _push(self, x: np.ndarray) -> None:
        pos, w = self._pos, self.window
        self._tbuf[..., pos] = x
        self._tbuf[..., pos + w] = x
        nan = np.isnan(x)
        if self._count >= w:
            self._nancount -= self._nanbuf[..., pos]
        self._nancount += nan
        self._nanbuf[..., pos] = nan
        self._pos = (pos + 1) % w
        self._count += 1

    def _threshold(self, d: np.ndarray, lam: np.ndarray) -> np.ndarray:
        if self.threshold == "soft":
            return np.sign(d) * np.maximum(np.abs(d) - lam, 0.0)
        return np.where(np.abs(d) > lam, d, 0.0)

    def _last_full(self, seq: np.ndarray) -> np.ndarray:
        """The last reconstructed sample by the full multilevel transform (as wavedec/waverec)."""
        w, mode = self._wavelet, self.mode
        a = seq
        details = []
        for _ in range(self.level):
            a, d = pywt.dwt(a, w, mode, axis=-1)
            details.append(d)
        lam = _median_last(np.abs(details[0])) / _MAD_TO_SIGMA * self._root
        rec = a
        for d in reversed(details):
            d = self._threshold(d, lam)
            if rec.shape[-1] == d.shape[-1] + 1:
                rec = rec[..., : d.shape[-1]]
            rec = pywt.idwt(rec, d, w, mode, axis=-1)
        return rec[..., self.window - 1]

    def _last_tail(self, seq: np.ndarray) -> np.ndarray:
        """The last reconstructed sample, from the coefficients it depends on (see _tail_plan)."""
        rec, starts = self._plan
        w, mode, L = self._wavelet, self.mode, self.level
        a, d = pywt.dwt(seq, w, mode, axis=-1)
        lam = _median_last(np.abs(d)) / _MAD_TO_SIGMA * self._root
        details = [None, (d, 0)]  # (coefficients, index of their first element)
        base = 0
        for lev in range(2, L + 1):
            st = starts[lev]
            a, d = pywt.dwt(a[..., st - base :], w, mode, axis=-1)
            base = st // 2
            details.append((d, base))
        lo, hi = rec[L]
        r = a[..., lo - base : hi - base + 1]
        for lev in range(L, 0, -1):
            lo, hi = rec[lev]
            d, b = details[lev]
            out = pywt.idwt(r, self._threshold(d[..., lo - b : hi - b + 1], lam), w, mode, axis=-1)
            if lev > 1:  # out[..., j] is the level-(lev-1) coefficient 2 lo + j
                lo1, hi1 = rec[lev - 1]
                r = out[..., lo1 - 2 * lo : hi1 - 2 * lo + 1]
            else:
                return out[..., self.window - 1 - 2 * lo]
        raise AssertionError("unreachable")

    def __call__(self, y: np.ndarray) -> np.ndarray:
        """Push the newest sample ``y`` (..., n) and return the denoised sample (..., n)."""
        y = np.asarray(y, dtype=float)
        if self._compiled is None:
            return self._call_reference(y)
        if y.shape != self._shape:
            self._prepare(y)  # first call since reset (allocates), else raises
        out = _wavelet_kernel(np.ascontiguousarray(y).reshape(-1), *self._kargs)
        return out.reshape(y.shape)

    def _call_reference(self, y: np.ndarray) -> np.ndarray:
        """:meth:`__call__` with pywt (the reference of the compiled path)."""
        x = self._prepare(y)
        self._push(x)
        if self._count < self.window:
            return y.copy()
        pos, ang = self._pos, self._ang
        seq = self._tbuf[..., pos : pos + self.window]  # (..., n, N), oldest first
        bad = self._nancount > 0
        if ang.size:
            seq = seq.copy()
            u = _unwrap_last(seq[..., ang, :])
            seq[..., ang, :] = u
            bad[..., ang] = np.isnan(u).any(axis=-1)
        with np.errstate(invalid="ignore"):
            last = self._last_full(seq) if self._plan is None else self._last_tail(seq)
        if ang.size:
            last[..., ang] = wrap_angle(last[..., ang])
        out_sel = np.where(bad, x, last)
        if self._all_cols:
            return out_sel  # every column filtered: the same values as y.copy() with them written in
        out = y.copy()
        out[..., self._cols] = out_sel
        return out


class MovingAverage(_Buffered):
    """Causal moving average of the last ``window`` samples.

    y_f[k] = (1 / m) sum_{i = k-m+1}^{k} y[i],  m = min(k + 1, window),

    i.e. the mean of the samples received so far until the window is full.
    Angle channels are averaged on their unwrapped history and re-wrapped.

    Parameters
    ----------
    window : int
        Number of samples averaged (>= 1; 1 is the identity).
    channels : list of str, optional
        Channels to filter (module docstring). Default None (all columns).
    """

    def __init__(self, window: int, channels: list[str] | None = None) -> None:
        super().__init__(window, channels, min_window=1)

    def __call__(self, y: np.ndarray) -> np.ndarray:
        """Push the newest sample ``y`` (..., n) and return the average (..., n)."""
        y = np.asarray(y, dtype=float)
        x = self._prepare(y)
        self._push(x)
        seq = self._history()
        return self._finish(y, x, seq.mean(axis=-2), seq)


class FirstOrderLowPass(_ChannelFilter):
    """First-order low-pass filter T y_f' = y - y_f, discretised exactly (ZOH).

    y_f[0] = y[0];  y_f[k] = y_f[k-1] + alpha (y[k] - y_f[k-1]),
    alpha = 1 - exp(-dt / T).

    For angle channels the innovation y[k] - y_f[k-1] is wrapped to [-pi, pi)
    and the output re-wrapped. A NaN sample gives a NaN output and leaves the
    state unchanged (the next finite sample continues from it; a channel
    whose state is still NaN starts at its first finite sample).

    Parameters
    ----------
    time_constant : float or array_like
        T (s), > 0; may be per column / batched (broadcast with the selected
        columns, shape (..., n_selected)).
    dt : float
        Sample period (s), > 0.
    channels : list of str, optional
        Channels to filter (module docstring). Default None (all columns).
    """

    context = ("dt",)  # build context (auvftc.contracts)

    def __init__(
        self,
        time_constant: Annotated[float | np.ndarray, PerRun()],
        dt: float,
        channels: list[str] | None = None,
    ) -> None:
        try:
            tc = np.array(time_constant, dtype=float)
        except (TypeError, ValueError):
            raise ValueError(f"time_constant: must be a number (s), got {time_constant!r}") from None
        if not (np.all(np.isfinite(tc)) and np.all(tc > 0)):
            raise ValueError(f"time_constant: must be finite and > 0, got {time_constant!r}")
        try:
            dt = float(dt)
        except (TypeError, ValueError):
            raise ValueError(f"dt: must be a number (s), got {dt!r}") from None
        if not (np.isfinite(dt) and dt > 0):
            raise ValueError(f"dt: must be finite and > 0, got {dt}")
        super().__init__(channels)
        tc.setflags(write=False)
        self.time_constant = tc
        self.dt = dt
        self.alpha = -np.expm1(-dt / tc)
        self._state: np.ndarray | None = None

    def _allocate(self, batch: tuple[int, ...], n: int) -> None:
        self._state = None

    def reset(self) -> None:
        super().reset()
        self._state = None

    def __call__(self, y: np.ndarray) -> np.ndarray:
        """Filter the newest sample ``y`` (..., n); returns y_f (..., n)."""
        y = np.asarray(y, dtype=float)
        x = self._prepare(y)
        if self._state is None:
            new = x.copy()
        else:
            innov = x - self._state
            if self._ang.size:
                innov[..., self._ang] = wrap_angle(innov[..., self._ang])
            new = self._state + self.alpha * innov
            new = np.where(np.isnan(self._state), x, new)  # first finite sample initialises
            new = np.where(np.isnan(x), self._state, new)
        if self._ang.size:
            new[..., self._ang] = wrap_angle(new[..., self._ang])
        self._state = new
        out_sel = np.where(np.isnan(x), np.nan, new)
        out = y.copy()
        out[..., self._cols] = out_sel
        return out
