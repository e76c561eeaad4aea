"""The shortcuts of Machine.solve change no result: the predicted joint steps are skipped only where
no step can be a jump, and the positions-only solve gives the same q and refuses the same points."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from ik.consistency import JUMP_FLOOR, check_jumps, may_jump
from ik.errors import PointError
from ik.inverse_jacobian import rates_and_steps


@settings(max_examples=60, deadline=None)
@given(st.integers(2, 30), st.integers(1, 7), st.floats(0.0, 2 * JUMP_FLOOR), st.integers(0, 2 ** 32 - 1))
def test_check_jumps_finds_nothing_where_may_jump_says_no(k, n, scale, seed):
    rng = np.random.default_rng(seed)
    q = np.cumsum(rng.uniform(-scale, scale, (k, n)), axis=0)
    predicted = np.abs(rng.normal(0.0, 1e-3, (k - 1, n))) * rng.integers(0, 2, (k - 1, n))
    try:
        check_jumps(q, predicted, np.ones(k), [f"j{i}" for i in range(n)])
        raised = False
    except PointError:
        raised = True
    assert not raised or may_jump(q)
    if not may_jump(q):
        assert np.abs(np.diff(q, axis=0)).max() <= JUMP_FLOOR


@pytest.mark.parametrize("m_", [3, 6])
def test_rates_without_steps_are_the_same_bits(m_):
    rng = np.random.default_rng(m_)
    k = 300
    J = rng.normal(size=(k, m_, m_))
    J[::7, :, 0] *= 1e-4  # some near-singular: the damped branch
    V, dx = rng.normal(size=(k, m_)), rng.normal(size=(k - 1, m_))
    dq, sigma, steps = rates_and_steps(J, V, dx)
    dq2, sigma2, none = rates_and_steps(J, V, dx, steps=False)
    assert none is None and steps.shape == (k - 1, m_)
    np.testing.assert_array_equal(dq2, dq)
    np.testing.assert_array_equal(sigma2, sigma)

