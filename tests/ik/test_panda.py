"""panda: the URDF against Franka's modified DH, redundant numerical IK, the work box."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import ik
from ikcheck import line_path, rotary_words, via_points

A = [0, 0, 0, 0.0825, -0.0825, 0, 0.088]
D = [0.333, 0, 0.316, 0, 0.384, 0, 0]
ALPHA = [0, -np.pi / 2, np.pi / 2, np.pi / 2, -np.pi / 2, np.pi / 2, np.pi / 2]


def craig_fk(q):
    """Modified DH: Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(q_i) Tz(d_i), then the 0.107 m flange."""
    T = np.eye(4)
    for qi, a, d, al in zip(q, A, D, ALPHA):
        ca, sa, c, s = np.cos(al), np.sin(al), np.cos(qi), np.sin(qi)
        T = T @ np.array([[c, -s, 0, a], [s * ca, c * ca, -sa, -d * sa], [s * sa, c * sa, ca, d * ca], [0, 0, 0, 1]])
    return T @ np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0.107], [0, 0, 0, 1.0]])


@pytest.fixture(scope="module")
def panda():
    return ik.load_machine("panda")


def test_pinocchio_fk_of_the_urdf_is_the_dh_chain(panda):
    rng = np.random.default_rng(5)
    lo, hi = panda.limits.position.T
    for q in rng.uniform(lo, hi, (20, 7)):
        np.testing.assert_allclose(panda.kin.fk(q)[0], craig_fk(q), atol=1e-12)


@settings(max_examples=20, deadline=None)
@given(st.lists(st.floats(-0.4, 0.4), min_size=7, max_size=7).map(np.array))
def test_fk_of_ik_is_the_pose(dq):
    panda = ik.load_machine("panda")
    T = panda.tool_pose(panda.home + dq)[0]
    jp = panda.solve(via_points(T[:3, 3], rotary=rotary_words(T[:3, :3], panda.spec.tool_orientation)))
    T2 = panda.tool_pose(jp.q)[0]
    assert np.linalg.norm(T2[:3, 3] - T[:3, 3]) < 1e-9
    assert np.abs(T2[:3, :3] - T[:3, :3]).max() < 1e-9


def test_the_box_is_reached_and_the_redundancy_stays_near_home(panda):
    for z in (-0.01, 0.03):
        pts = np.vstack([line_path([0, 0, z], [0.12, 0, z], 12), line_path([0.12, 0.12, z], [0, 0.12, z], 12)])
        jp = panda.solve(via_points(pts))
        assert np.abs(panda.tool_position(jp.q) - pts).max() < 1e-9
        assert jp.sigma_min.min() > 0.1
        assert np.abs(jp.q - panda.home).max() < 0.8


def test_a_closed_loop_returns_to_its_configuration(panda):
    """Null-space pull towards home: going round a square twice ends where the first round ended."""
    sq = np.array([[0, 0, 0], [0.12, 0, 0], [0.12, 0.12, 0], [0, 0.12, 0], [0, 0, 0]])
    pts = np.vstack([line_path(a, b, 20)[:-1] for a, b in zip(sq[:-1], sq[1:])] * 2 + [sq[:1]])
    jp = panda.solve(via_points(pts))
    np.testing.assert_allclose(jp.q[80], jp.q[-1], atol=1e-4)
    t = np.zeros_like(pts)
    t[1:20] = [1, 0, 0]
    jp = panda.solve(via_points(pts, tangent=t))
    for q, dq, ti in zip(jp.q[1:20], jp.dq_ds[1:20], t[1:20]):
        np.testing.assert_allclose(panda.jacobian(q) @ dq, np.r_[ti, 0, 0, 0], atol=1e-9)
