"""Cost per call of the causal wavelet filter: the compiled kernel against the pywt reference path.

WaveletDenoiser with the defaults (db4, 3 levels, soft universal threshold, 64 samples,
"symmetric") on the 12 standard measurement channels (phi, theta, psi wrapped angles; three
channels unmeasured = NaN), called once per control step for B runs at once. Run:

    python benchmarks/bench_filters.py [--steps 500] [--batch 1 64 128 256] [--pressure 8]

--pressure MB touches that much other memory between calls, as the other components of the
simulation loop do (the filter's state then comes from the outer caches); the default 0 times
the filter alone.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from auvftc.filters import WaveletDenoiser
from auvftc.sensors import CHANNEL_INDEX


def samples(batch: int, steps: int, seed: int = 0) -> np.ndarray:
    """Noisy sinusoids (steps, B, 12), headings wrapped, w/q/r unmeasured (batch 1: shape (steps, 12))."""
    rng = np.random.default_rng(seed)
    k = np.arange(steps)[:, None, None]
    ys = np.sin(0.05 * k + rng.uniform(0, 6, size=(1, batch, 12))) + 0.05 * rng.standard_normal((steps, batch, 12))
    ang = [CHANNEL_INDEX[c] for c in ("phi", "theta", "psi")]
    ys[..., ang] = (3.0 * ys[..., ang] + 0.02 * k + np.pi) % (2 * np.pi) - np.pi
    ys[..., [CHANNEL_INDEX[c] for c in ("w", "q", "r")]] = np.nan
    return ys[:, 0] if batch == 1 else ys


def per_call(filt: WaveletDenoiser, ys: np.ndarray, repeat: int, junk: np.ndarray | None = None) -> float:
    """Best mean time per call (s) over `repeat` passes, after the window has filled; with junk,
    that array is rewritten before each call (not timed)."""
    w = filt.window
    for y in ys[: w + 1]:
        filt(y)  # fill the window (and compile / load the numba cache)
    best = np.inf
    for _ in range(repeat):
        total = 0.0
        for y in ys[w + 1 :]:
            if junk is not None:
                np.multiply(junk, 1.0, out=junk)
            t0 = time.perf_counter()
            filt(y)
            total += time.perf_counter() - t0
        best = min(best, total / (len(ys) - w - 1))
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=500)
    ap.add_argument("--batch", type=int, nargs="+", default=[1, 64, 128, 256])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--pressure", type=float, default=0.0, help="MB of other memory touched between calls")
    args = ap.parse_args()
    junk = np.ones(int(args.pressure * 2**20 / 8)) if args.pressure > 0 else None
    print(f"{'B':>5} {'pywt µs/call':>13} {'µs/run':>8} {'kernel µs/call':>15} {'µs/run':>8} {'speed-up':>9}")
    for b in args.batch:
        ys = samples(b, args.steps + 65)
        ref = WaveletDenoiser()
        ref._compiled = None  # the pywt reference path
        t_ref = per_call(ref, ys, args.repeat, junk)
        t_ker = per_call(WaveletDenoiser(), ys, args.repeat, junk)
        print(f"{b:5d} {1e6 * t_ref:13.1f} {1e6 * t_ref / b:8.2f} {1e6 * t_ker:15.1f} {1e6 * t_ker / b:8.2f} {t_ref / t_ker:8.1f}x")


if __name__ == "__main__":
    main()
