"""smooth_runs writes each fitted row through the curve at the row's start and middle, read off the fit's
data points (CHECK holds 0 and 1/2) instead of evaluating the curve again there: the same parameters,
so the same points bit for bit (the rows written before took them from a second evaluation)."""
import numpy as np

import planner.prepare.smooth as smooth


def _bits(x):
    return np.ascontiguousarray(x).view(np.uint64)


def test_data_points_at_zero_and_half_are_the_rows_start_and_middle():
    rng = np.random.default_rng(0)
    for _ in range(20):
        r = int(rng.integers(1, 6))
        K = rng.integers(1, 9, r)
        m = np.maximum(4, K * smooth.KNOT_STEPS + rng.integers(-2, 3, r))  # rows per run
        run_of = np.repeat(np.arange(r), m)
        h = rng.uniform(1e-6, 2e-3, run_of.size) * (rng.random(run_of.size) < 0.98)  # (zero-length rows too)
        first = np.concatenate([[0], np.cumsum(m)[:-1]])
        cum = np.cumsum(np.concatenate([[rng.uniform(0, 5)], h]))[1:]
        u0 = cum - h - np.repeat((cum - h)[first], m)  # as _fit_chunk: exact 0 at each run's start
        L = np.bincount(run_of, weights=h, minlength=r)
        delta = L / K
        offset = np.concatenate([[0], np.cumsum(K + 3)[:-1]])
        c = rng.normal(size=(int(np.sum(K + 3)), 3))
        # the data points as _fit_chunk makes them, and the rows' start and middle as evaluated before
        f = np.tile(smooth.CHECK, run_of.size)
        drow = np.repeat(np.arange(run_of.size), smooth.CHECK.size)
        span, t = smooth._span(u0[drow] + f * h[drow], run_of[drow], delta, K)
        curve = smooth._combine(smooth._basis(t), c, offset[run_of[drow]] + span)
        for u, at in ((u0, smooth._AT_START), (u0 + 0.5 * h, smooth._AT_MIDDLE)):  # (as they were: u0, u0 + h/2)
            sp, tp = smooth._span(u, run_of, delta, K)
            before = smooth._combine(smooth._basis(tp), c, offset[run_of] + sp)
            assert np.array_equal(_bits(curve[at::smooth.CHECK.size]), _bits(before))
