"""The DH chain's revolute Jacobian, written into its rows, is the np.cross / np.stack one to the bit."""
from __future__ import annotations

import numpy as np
from hypothesis import given, settings, strategies as st

from ik.kinematics.dh import dh_chain, revolute_jacobian


def stacked_jacobian(chain):
    """The Jacobian as it was built before: one np.cross column per joint, stacked."""
    tip = chain[-1][3]
    cols = [np.concatenate([np.cross(z, tip - o, axis=0), z]) for _, _, z, o in chain[:-1]]
    return np.stack(cols, axis=2).transpose(1, 0, 2)


@settings(max_examples=40, deadline=None)
@given(st.integers(1, 8), st.sampled_from([1, 3, 250]), st.integers(0, 2 ** 32 - 1))
def test_revolute_jacobian_is_the_stacked_cross_products(n, k, seed):
    rng = np.random.default_rng(seed)
    d, a = rng.normal(size=n) * rng.integers(0, 2, n), rng.normal(size=n) * rng.integers(0, 2, n)
    alpha = rng.choice([0.0, np.pi / 2, -np.pi / 2, 1.0], n)
    chain = dh_chain(rng.normal(size=(k, n)) * 3, d, a, alpha)
    J, ref = revolute_jacobian(chain), stacked_jacobian(chain)
    np.testing.assert_array_equal(J, ref)
    assert np.array_equal(np.signbit(J), np.signbit(ref)) and J.strides == ref.strides
