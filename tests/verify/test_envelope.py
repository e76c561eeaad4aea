"""The report's envelope reduced run by run is np.minimum.at / np.maximum.at's, to the bit."""
from __future__ import annotations

import numpy as np
from hypothesis import example, given, settings, strategies as st

from verify.report import Envelope


def _by_at(t0, t1, m, columns, chunks):
    lo, hi = np.full((columns, m), np.inf), np.full((columns, m), -np.inf)
    for t, y in chunks:
        col = np.clip(((t - t0) / max(t1 - t0, 1e-12) * columns).astype(int), 0, columns - 1)
        np.minimum.at(lo, col, y)
        np.maximum.at(hi, col, y)
    return lo, hi


@settings(max_examples=60, deadline=None)
@example(1, 14, 1, False, 3)  # a run of nine 0, -0 and negatives: reduceat's unrolled maximum kept +0
@given(st.integers(1, 4), st.integers(1, 30), st.integers(1, 5), st.booleans(), st.integers(0, 2 ** 32 - 1))
def test_envelope_is_the_at_reduction(nchunks, columns, m, shuffled, seed):
    rng = np.random.default_rng(seed)
    t = np.sort(rng.uniform(-0.1, 2.1, rng.integers(1, 200)))
    if shuffled:
        rng.shuffle(t)
    y = rng.normal(size=(t.size, m))
    y[rng.random(y.shape) < 0.1] = 0.0
    y[rng.random(y.shape) < 0.1] = -0.0
    y[rng.random(y.shape) < 0.03] = np.nan
    cuts = np.sort(rng.integers(0, t.size + 1, nchunks - 1))
    chunks = [(a, b) for a, b in zip(np.split(t, cuts), np.split(y, cuts))]
    env = Envelope(0.0, 2.0, m, columns)
    with np.errstate(invalid="ignore"):
        for a, b in chunks:
            env.add(a, b)
        lo, hi = _by_at(0.0, 2.0, m, columns, chunks)
    for got, want in ((env.lo, lo), (env.hi, hi)):
        np.testing.assert_array_equal(got, want)
        assert np.array_equal(np.signbit(got), np.signbit(want))
