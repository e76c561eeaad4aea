"""planner.folds gives numpy's max, min, argmin and argmax along an axis: every combination of
signed zeros, infinities, NaN and subnormals, short and long, on every axis."""
import itertools

import numpy as np
import pytest

from planner.folds import fold_argmax, fold_argmin, fold_max, fold_min

SPECIAL = [-0.0, 0.0, 1.0, -1.0, np.inf, -np.inf, np.nan, -np.nan, 5e-324]


def _same(got, want):
    """Equal bits, or NaN in both (numpy's NaN may carry either sign)."""
    nan = np.isnan(want)
    assert np.array_equal(np.isnan(got), nan)
    assert got[~nan].tobytes() == want[~nan].tobytes()


@pytest.mark.parametrize("n", [1, 2, 3, 4])
@pytest.mark.parametrize("repeat", [1, 40])  # a few rows, and enough for numpy's vector loops
def test_folds_are_numpys_reductions_on_every_special_value(n, repeat):
    rows = np.tile(np.array(list(itertools.product(SPECIAL, repeat=n))), (repeat, 1))
    for axis, x in ((1, rows), (0, np.ascontiguousarray(rows.T))):
        _same(fold_max(x, axis), x.max(axis=axis))
        _same(fold_min(x, axis), x.min(axis=axis))
        _same(fold_max(x, axis, initial=0.0), x.max(axis=axis, initial=0.0))
        assert np.array_equal(fold_argmin(x, axis), x.argmin(axis=axis))
        assert np.array_equal(fold_argmax(x, axis), x.argmax(axis=axis))


def test_folds_on_random_three_dimensional_arrays():
    rng = np.random.default_rng(5)
    x = rng.normal(size=(3000, 4, 6))
    x[rng.random(x.shape) < 0.05] = 0.0
    x[rng.random(x.shape) < 0.01] = np.nan
    for axis in (0, 1, 2):
        _same(fold_max(x, axis), x.max(axis=axis))
        _same(fold_min(x, axis), x.min(axis=axis))
        assert np.array_equal(fold_argmin(x, axis), x.argmin(axis=axis))
        assert np.array_equal(fold_argmax(x, axis), x.argmax(axis=axis))


def test_an_empty_axis_is_refused_like_numpy():
    with pytest.raises(ValueError):
        fold_max(np.zeros((3, 0)), 1)
    assert fold_max(np.zeros((3, 0)), 1, initial=0.0).tolist() == [0.0, 0.0, 0.0]
