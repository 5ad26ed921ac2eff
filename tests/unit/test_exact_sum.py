"""exact_sum returns math.fsum's float bit for bit (the stream reducer's channel sums use it).

Random arrays over the whole float64 range, cancelling sums, halfway cases, subnormals,
multi-chunk arrays, and what math.fsum refuses (overflow, NaN, infinities).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from inertest_dsl.exact_sum import exact_sum


def _same(x: np.ndarray) -> None:
    try:
        want = math.fsum(x)
    except (OverflowError, ValueError) as e:
        with pytest.raises(type(e)):
            exact_sum(x)
        return
    got = exact_sum(x)
    assert type(got) is float
    assert got == want and math.copysign(1.0, got) == math.copysign(1.0, want) or \
        (math.isnan(got) and math.isnan(want)), (got, want)


def _cases(rng: np.random.Generator):
    for n in (300, 5_000, 40_000):                      # one chunk and several
        yield rng.standard_normal(n)
        yield 9.80665 + 1e-3 * rng.standard_normal(n)   # an accelerometer channel
        yield 7.29e-5 + 1e-6 * rng.standard_normal(n)   # a gyro channel
        yield np.ldexp(rng.standard_normal(n), rng.integers(-1074, 1000, n))  # all scales
        x = rng.standard_normal(n) * 10.0 ** rng.integers(-30, 30, n)
        yield np.concatenate([x, -x[: n // 2], [1e-300]])  # heavy cancellation
        yield rng.integers(-5, 5, n) * 2.0 ** -1074    # subnormals
        yield np.full(n, 298.15)
    yield np.array([1.0, 2.0 ** -53] * 200 + [2.0 ** -106])   # halfway, nudged up
    yield np.array([1.0, 2.0 ** -53] * 200)                   # halfway ties
    yield np.array([1.0, 2.0 ** -53, -2.0 ** -106] * 150)
    yield np.array([1e308, 1e308, -1e308, -1e308] + [1.0] * 300)  # fsum's intermediate overflow
    yield np.array([8.9e307] * 300)                           # the total overflows
    yield np.array([0.0, -0.0] * 200)
    yield np.array([-0.0] * 300)
    yield np.array([1.0, -1.0] * 200)
    yield np.array([1.0] * 299 + [math.inf])
    yield np.array([math.inf, -math.inf] + [1.0] * 298)
    yield np.array([1.0] * 299 + [math.nan])
    yield rng.standard_normal(17)                        # short: math.fsum itself


def test_exact_sum_is_fsum_bit_for_bit():
    rng = np.random.default_rng(20261220)
    for x in _cases(rng):
        _same(x)
        _same(x[::-1].copy())


def test_exact_sum_is_not_the_float_sum():
    # the plain float sum is wrong here; an implementation that fell back to it would fail
    y = np.array([1e16, 1.0, -1e16] * 400)
    assert exact_sum(y) == 400.0 and float(np.sum(y)) != 400.0
