"""FrameKinematics.motion's walk, turning about coordinate axes row by row, gives the same bits as
the general Rodrigues walk it replaced (kept here as the oracle) on random chains."""
from __future__ import annotations

import numpy as np
from hypothesis import given, settings, strategies as st

from ik import load_machine
from ik.model import FrameKinematics, _cross, _turn


def general_walk(fk: FrameKinematics, q, qd):
    """The walk as it was before the coordinate-axis shortcut: every joint by _cross and _turn."""
    q, qd = fk._model_rows(q), fk._model_rows(qd)
    k = q.shape[1]
    x = np.repeat(fk.frame_p, k, axis=1)
    u = np.zeros((3, k))
    for R0, p0, axis, revolute, iv in reversed(fk.chain):
        a = axis[:, 0]
        if revolute:
            u = u + _cross(axis, x) * qd[iv]
            c, s = np.cos(q[iv]), np.sin(q[iv])
            x, u = _turn(a, c, s, x), _turn(a, c, s, u)
        else:
            x = x + axis * q[iv]
            u = u + axis * qd[iv]
        x = R0 @ x + p0
        u = R0 @ u
    return (fk.world_R @ x + fk.world_p).T, (fk.world_R @ u).T


def _rotation(rng):
    Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    return Q * np.sign(np.linalg.det(Q))


def _random_chain(fk: FrameKinematics, rng):
    chain = []
    for _, _, _, _, iv in fk.chain:
        kind = rng.integers(0, 3)
        if kind == 0:  # a general unit axis
            axis = rng.normal(size=3)
            axis /= np.linalg.norm(axis)
        else:  # +-e_j
            axis = np.zeros(3)
            axis[rng.integers(0, 3)] = rng.choice([-1.0, 1.0])
        R0 = np.eye(3) if rng.integers(0, 2) else _rotation(rng)
        p0 = rng.normal(size=3) * rng.integers(0, 2, 3)  # some offsets zero
        chain.append((R0, p0[:, None], axis[:, None], bool(rng.integers(0, 4)), iv))
    return chain


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2 ** 32 - 1), st.sampled_from([1, 2, 17, 300]))
def test_the_walk_is_the_general_walk_to_the_bit(seed, k):
    rng = np.random.default_rng(seed)
    m = load_machine("ur5")
    fk = FrameKinematics.of_joints(*m.dynamics(), tuple(m.joint_names), np.linalg.inv(m.base_T_work))
    fk.chain = _random_chain(fk, rng)
    q, qd = rng.normal(size=(2, k, 6)) * 2.0
    qd[:, rng.integers(0, 6)] = 0.0  # a joint at rest: zero rows
    p, v = fk.motion(q, qd)
    p0, v0 = general_walk(fk, q, qd)
    np.testing.assert_array_equal(p, p0)
    np.testing.assert_array_equal(v, v0)


def test_the_sample_machines_walk_their_chains_to_the_same_bits():
    for name in ("ur5", "panda", "mill3", "trunnion5", "head5bc", "scara", "lathe2"):
        m = load_machine(name)
        fk = FrameKinematics.of_joints(*m.dynamics(), tuple(m.joint_names), np.linalg.inv(m.base_T_work))
        rng = np.random.default_rng(len(name))
        q = m.home + rng.normal(size=(500, len(m.joint_names)))
        qd = rng.normal(size=q.shape)
        p, v = fk.motion(q, qd)
        p0, v0 = general_walk(fk, q, qd)
        np.testing.assert_array_equal(p, p0)
        np.testing.assert_array_equal(v, v0)
