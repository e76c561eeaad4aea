"""check_order's node tests from the node maxima and minima are the elementwise ones, to the bit."""
from __future__ import annotations

import numpy as np
from hypothesis import given, settings, strategies as st

from verify.pieces import _bound, _over_at_nodes, over_limit


@settings(max_examples=80, deadline=None)
@given(st.integers(1, 50), st.integers(2, 9), st.integers(1, 7), st.booleans(), st.integers(0, 2 ** 32 - 1))
def test_node_extrema_give_the_elementwise_results(p, nodes, n, with_nan, seed):
    rng = np.random.default_rng(seed)
    x = rng.normal(size=(p, nodes, n)) * 10.0 ** rng.integers(-6, 3)
    x[rng.random(x.shape) < 0.1] = 0.0
    if with_nan:
        x[rng.random(x.shape) < 0.05] = np.nan
    lo, hi = -np.abs(rng.normal(size=n)), np.abs(rng.normal(size=n))
    hi[rng.random(n) < 0.2] = np.inf
    centre = rng.normal(size=n) * rng.integers(0, 2)
    with np.errstate(invalid="ignore"):
        node_max = np.abs(x - centre).max(axis=1)
        x_max, x_min = x.max(axis=1), x.min(axis=1)
        np.testing.assert_array_equal(_over_at_nodes(x, x_max, x_min, lo, hi), over_limit(x, lo, hi).any(axis=1))
        old = _bound(x, centre, node_max)
        new = _bound(x, centre, node_max, x_max, x_min)
    np.testing.assert_array_equal(new, old)
    assert np.array_equal(np.signbit(new), np.signbit(old))
