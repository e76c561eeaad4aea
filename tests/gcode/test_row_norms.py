"""gcode.geometry.row_norms: numpy.linalg.norm along the last axis, bit for bit, by columns."""
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from hypothesis.extra import numpy as hnp

from gcode.geometry import row_norms, unit


@settings(max_examples=300, deadline=None)
@given(hnp.arrays(np.float64, hnp.array_shapes(min_dims=1, max_dims=3, min_side=1, max_side=9),
                  elements=st.floats(allow_nan=True, allow_infinity=True, width=64)))
def test_equals_numpys_norm_bit_for_bit(v):
    with np.errstate(over="ignore", invalid="ignore"):
        got, want = row_norms(v), np.linalg.norm(v, axis=-1)
    assert got.shape == want.shape
    assert np.array_equal(got.view(np.int64), want.view(np.int64)) or np.array_equal(got, want, equal_nan=True)


@pytest.mark.parametrize("n", [1, 2, 3, 6])
def test_long_columns_of_every_scale(n):
    rng = np.random.default_rng(n)
    for scale in (1e-300, 1e-9, 1.0, 1e150):
        v = rng.normal(size=(50_001, n)) * scale
        v[::97] = 0.0
        with np.errstate(over="ignore"):
            assert np.array_equal(row_norms(v), np.linalg.norm(v, axis=-1))
    assert row_norms(np.array([3.0, 4.0])) == 5.0  # one vector: its length


def test_unit_of_zero_rows_is_zero():
    u = unit(np.array([[3.0, 0.0, 4.0], [0.0, 0.0, 0.0]]))
    assert np.array_equal(u, [[0.6, 0.0, 0.8], [0.0, 0.0, 0.0]])


def test_a_length_past_1e154_is_inf_without_a_warning():
    # G92 X1e300 on mill3: numpy's "overflow encountered in multiply" reached the user's terminal
    import warnings
    v = np.array([[1e200, 0.0, 0.0], [3.0, 4.0, 0.0]])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert row_norms(v).tolist() == [np.inf, 5.0]
        assert row_norms(np.full((2, 8), 1e300)).tolist() == [np.inf, np.inf]
