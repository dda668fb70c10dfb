"""Seeded joint samples: any block of rows drawn on its own equals the same rows of one draw."""

import math

import numpy as np
import pytest

from amdesign.errors import AmdesignError
from amdesign.sampling import block_within_limits, joint_sample_block, joint_samples

LOWER = np.array([-math.pi, -0.5, -2.0])
UPPER = np.array([math.pi, 1.5, 0.3])


@pytest.mark.parametrize("method", ["uniform", "sobol"])
def test_blocks_are_the_rows_of_one_draw(method):
    whole = joint_samples(LOWER, UPPER, 5000, seed=11, method=method)
    for start, count in [(0, 5000), (0, 1), (1024, 1024), (777, 3333), (4999, 1)]:
        block = joint_sample_block(LOWER, UPPER, 11, method, start, count)
        assert np.array_equal(block, whole[start:start + count]), (start, count)
    out = np.full((100, 3), np.nan)
    assert joint_sample_block(LOWER, UPPER, 11, method, 200, 100, out=out) is out
    assert np.array_equal(out, whole[200:300])


def test_blocks_depend_on_the_seed_and_stay_within_limits():
    a = joint_sample_block(LOWER, UPPER, 1, "uniform", 0, 2000)
    b = joint_sample_block(LOWER, UPPER, 2, "uniform", 0, 2000)
    assert not np.array_equal(a, b)
    assert np.all(a >= LOWER) and np.all(a <= UPPER)


def test_within_limits_is_decided_once():
    assert block_within_limits(LOWER, UPPER)
    assert not block_within_limits([0.0, -np.inf], [1.0, np.inf])  # no box to draw from
    assert not block_within_limits([1.0], [0.0])  # an empty range
    # the largest draw below u = 1 is the largest sample; it lies within the limits
    top = LOWER + np.nextafter(1.0, 0.0) * (UPPER - LOWER)
    assert np.all(top <= UPPER + 1e-12)


def test_bad_block_arguments_are_one_line_errors():
    with pytest.raises(AmdesignError, match="sampler"):
        joint_sample_block(LOWER, UPPER, 0, "halton", 0, 10)
    with pytest.raises(AmdesignError, match="seed"):
        joint_sample_block(LOWER, UPPER, -1, "uniform", 0, 10)
