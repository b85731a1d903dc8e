"""Per-run random streams: batched draws whose values do not depend on the batch.

A Monte Carlo batch simulates B runs at once (docs/concepts/batching.md). For run i to see the
same noise whether it is simulated alone or inside any batch, each run owns its
generator and every random quantity of run i is drawn from that generator only.
Drawing B small arrays per control step would cost a Python call per run, so
`NormalBlocks` draws a block of `block` successive samples per run at once and
serves them one sample per call.

Generator.standard_normal fills an array in C order from successive draws, so a
block of shape (block, *event) gives exactly the values of `block` successive
calls with shape `event`: blocking changes no number, only the call count.
"""

from __future__ import annotations

import numpy as np

__all__ = ["NormalBlocks", "generators", "child_generators"]

#: Samples drawn per refill (the value only trades memory against Python calls).
BLOCK = 256


def generators(rng, batch_shape: tuple[int, ...]) -> np.random.Generator | list[np.random.Generator]:
    """Validate `rng`: one Generator (shared by the whole batch) or one per run of a batch (B,)."""
    if isinstance(rng, np.random.Generator):
        return rng
    if isinstance(rng, (list, tuple)) and rng and all(isinstance(g, np.random.Generator) for g in rng):
        if tuple(batch_shape) != (len(rng),):
            raise ValueError(f"rng: {len(rng)} per-run generators need batch_shape ({len(rng)},), got {tuple(batch_shape)}")
        return list(rng)
    raise ValueError(f"rng: must be a numpy.random.Generator or a list of them (one per run), got {type(rng).__name__}")


def child_generators(rng, n: int):
    """`n` independent child streams of `rng` (a Generator or a per-run list), in a fixed order.

    For a per-run list, child j is itself a per-run list: [child j of run 0, child j of run 1, ...],
    each derived only from its own run's generator.
    """
    def children(g: np.random.Generator) -> list[np.random.Generator]:
        entropy = g.integers(0, 2**32, size=(n, 4), dtype=np.uint64)
        return [np.random.Generator(np.random.PCG64(np.random.SeedSequence([int(e) for e in row]))) for row in entropy]

    if isinstance(rng, np.random.Generator):
        return children(rng)
    per_run = [children(g) for g in rng]
    return [[c[j] for c in per_run] for j in range(n)]


class NormalBlocks:
    """Standard normal arrays of shape ``pre + batch + post``, one per call of :meth:`next`.

    ``rng`` is one Generator (the whole array comes from it, as one
    ``standard_normal(pre + batch + post)`` call per sample would) or a list of B
    Generators for ``batch = (B,)``, run i's slice coming from generator i exactly
    as a single run with batch ``()`` would draw it. The returned array is a view
    into the block: read it, do not modify it.
    """

    __slots__ = ("_rng", "_pre", "_batch", "_post", "_block", "_buf", "_i")

    def __init__(self, rng, batch: tuple[int, ...], pre: tuple[int, ...] = (), post: tuple[int, ...] = (), block: int = BLOCK):
        self._rng = generators(rng, batch)
        self._pre, self._batch, self._post = tuple(pre), tuple(batch), tuple(post)
        self._block = int(block)
        self._buf = None
        self._i = self._block

    def _refill(self) -> None:
        n = self._block
        if isinstance(self._rng, np.random.Generator):
            self._buf = self._rng.standard_normal((n,) + self._pre + self._batch + self._post)
        else:
            per_run = [g.standard_normal((n,) + self._pre + self._post) for g in self._rng]
            self._buf = np.stack(per_run, axis=1 + len(self._pre))
        self._i = 0

    def next(self) -> np.ndarray:
        if self._i == self._block:
            self._refill()
        z = self._buf[self._i]
        self._i += 1
        return z
