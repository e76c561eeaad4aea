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


def test_the_ur_base_identity_is_skipped_to_the_same_bits():
    """With base_yaw 0 the UR's poses and Jacobians are the DH chain's + 0.0: what the product
    with the identity (with its -0.0 entries) gave, zero signs included, also at right angles
    and signed-zero joint values where the chain has exact zeros."""
    from ik import load_machine
    from ik.kinematics.dh import frame_matrix

    m = load_machine("ur5")
    kin = m.kin
    assert kin._base_is_identity
    rng = np.random.default_rng(5)
    for q in (m.home + rng.normal(size=(300, 6)), np.round(rng.normal(size=(300, 6)) * 2) * (np.pi / 2),
              np.where(rng.random((300, 6)) < 0.5, 0.0, -0.0)):
        chain = dh_chain(q, kin.d, kin.a, kin.alpha)
        J = stacked_jacobian(chain)
        R = kin.base_T_dh[:3, :3]
        T_want = kin.base_T_dh @ frame_matrix(chain[-1])
        J_want = np.concatenate([R @ J[:, :3], R @ J[:, 3:]], axis=1)
        T, Jg = kin.fk_jacobian(q)
        for got, want in ((T, T_want), (Jg, J_want), (kin.fk(q), T_want)):
            np.testing.assert_array_equal(got, want)
            assert np.array_equal(np.signbit(got), np.signbit(want)) and got.flags.c_contiguous
