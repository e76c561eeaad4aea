"""The per-line peaks of the path check (verify.program._by_line) are np.maximum.at's, to the bit."""
from __future__ import annotations

import numpy as np
from hypothesis import given, settings, strategies as st

from verify.program import _by_line


def _peak_by_at(inv, L, x):
    out = np.full(L, -np.inf)
    with np.errstate(invalid="ignore"):
        np.maximum.at(out, inv, x)
    return out


@settings(max_examples=80, deadline=None)
@given(st.integers(0, 400), st.integers(1, 40), st.booleans(), st.integers(0, 2 ** 32 - 1))
def test_peak_is_maximum_at(k, L, ordered, seed):
    rng = np.random.default_rng(seed)
    inv = rng.integers(0, L, k)
    if ordered:
        inv = np.sort(inv)
    x = rng.normal(size=k)
    x[rng.random(k) < 0.05] = np.nan
    x[rng.random(k) < 0.05] = 0.0
    x[rng.random(k) < 0.05] = -0.0
    total, peak = _by_line(inv, L)
    for col in (x, x > 0, np.abs(x)):
        with np.errstate(invalid="ignore"):
            want, got = _peak_by_at(inv, L, col), peak(col)
        np.testing.assert_array_equal(got, want)
        assert np.array_equal(np.signbit(got), np.signbit(want))
    np.testing.assert_array_equal(total(np.nan_to_num(x)), np.bincount(inv, weights=np.nan_to_num(x), minlength=L))
