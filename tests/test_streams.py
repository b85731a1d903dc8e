"""Per-run random streams: blocked draws equal successive draws; a run's slice is its own stream."""

import numpy as np
import pytest

from auvftc.streams import NormalBlocks, child_generators


def test_blocks_give_the_values_of_successive_draws_across_refills():
    g = np.random.default_rng(4)
    expect = [g.standard_normal((2, 3)) for _ in range(600)]  # more than two blocks of 256
    blocks = NormalBlocks(np.random.default_rng(4), (), pre=(2,), post=(3,))
    for k, e in enumerate(expect):
        np.testing.assert_array_equal(blocks.next(), e, err_msg=str(k))


def test_run_i_of_a_per_run_batch_draws_what_a_single_run_with_its_generator_draws():
    seeds = [11, 12, 13]
    batch = NormalBlocks([np.random.default_rng(s) for s in seeds], (3,), pre=(2,), post=(3,))
    singles = [NormalBlocks(np.random.default_rng(s), (), pre=(2,), post=(3,)) for s in seeds]
    for _ in range(300):
        z = batch.next()
        assert z.shape == (2, 3, 3)
        for i, one in enumerate(singles):
            np.testing.assert_array_equal(z[:, i, :], one.next())


def test_child_streams_of_a_run_depend_only_on_that_run():
    per_run = child_generators([np.random.default_rng(1), np.random.default_rng(2)], 3)
    alone = child_generators(np.random.default_rng(2), 3)
    for j in range(3):
        np.testing.assert_array_equal(per_run[j][1].standard_normal(5), alone[j].standard_normal(5))
    assert not np.array_equal(child_generators(np.random.default_rng(1), 3)[0].standard_normal(5), alone[0].standard_normal(5))


def test_a_per_run_list_must_match_the_batch():
    with pytest.raises(ValueError, match="^rng: 2 per-run generators need batch_shape"):
        NormalBlocks([np.random.default_rng(0)] * 2, (3,))
    with pytest.raises(ValueError, match="^rng: must be"):
        NormalBlocks(7, ())
