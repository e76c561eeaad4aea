"""trunnion5: XYZ + A tilt + C rotary table, G-code frame on the table."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import ik
from ikcheck import via_points


@pytest.fixture(scope="module")
def mill():
    return ik.load_machine("trunnion5")


@settings(max_examples=40, deadline=None)
@given(st.tuples(st.floats(0, 0.12), st.floats(0, 0.12), st.floats(-0.01, 0.03)),
       st.floats(-1.5, 1.5), st.floats(-20.0, 20.0))
def test_fk_of_ik_is_the_programmed_point_and_angles(p, a, c):
    mill = ik.load_machine("trunnion5")
    jp = mill.solve(via_points(np.array(p), rotary=[a, 0.0, c]))
    assert jp.q[0, 0] == a and jp.q[0, 1] == c  # the rotary joints are the words, unwrapped as written
    T = mill.tool_pose(jp.q)[0]
    assert np.linalg.norm(T[:3, 3] - np.array(p)) < 1e-9
    # the tool axis (spindle, machine +Z) seen from the part: (Rx(A) Rz(C))^T z
    ca, sa, cc, sc = np.cos(a), np.sin(a), np.cos(c), np.sin(c)
    np.testing.assert_allclose(T[:3, 2], [sa * sc, sa * cc, ca], atol=1e-12)


def test_a_tilt_of_a_right_angle_moves_the_spindle_around_the_a_axis(mill):
    """A = 90°: a part point h above the table lies, in the machine, on the circle about the A axis."""
    p = np.array([0.06, 0.06, 0.02])  # the table centre, 0.02 above the surface
    jp = mill.solve(via_points(p, rotary=[np.pi / 2, 0, 0]))
    # relative to the A axis (z = 0.05) the point is at (0, 0, -0.03); Rx(90°) takes it to
    # (0, 0.03, 0), so in the machine it is at (0, 0.03, 0.05)
    np.testing.assert_allclose(jp.q[0, 2:], [0.0, 0.03, 0.05], atol=1e-12)


def test_c_moves_stay_as_programmed_across_turns(mill):
    c = np.deg2rad([350.0, 10.0, 370.0, 730.0])
    jp = mill.solve(via_points(np.tile([0.06, 0.06, 0.01], (4, 1)), rotary=np.c_[np.zeros(4), np.zeros(4), c]))
    np.testing.assert_array_equal(jp.q[:, 1], c)


def test_joint_directions_of_a_five_axis_move_match_the_solved_path(mill):
    k = 41
    s = np.linspace(0, 1, k)
    p = np.c_[0.02 + 0.08 * s, 0.03 + 0.05 * s, 0.01 + 0.01 * s]
    rot = np.c_[0.6 * s, np.zeros(k), 1.5 * s]
    length = np.linalg.norm(p[-1] - p[0])
    t = np.tile((p[-1] - p[0]) / length, (k, 1))
    rate = np.tile([0.6 / length, 0.0, 1.5 / length], (k, 1))
    jp = mill.solve(via_points(p, rotary=rot, tangent=t, rotary_rate=rate))
    ds = length / (k - 1)
    np.testing.assert_allclose((jp.q[2:] - jp.q[:-2]) / (2 * ds), jp.dq_ds[1:-1], atol=2e-3)
    assert np.all(np.isinf(jp.sigma_min))


def test_limits_and_unknown_words(mill):
    with pytest.raises(ik.IKError) as e:
        mill.solve(via_points([[0, 0, 0], [0, 0, 0]], rotary=[[0, 0, 0], [2.0, 0, 0]], line=[4, 5]))
    assert e.value.line == 5 and "joint a" in str(e.value) and "1.75" in str(e.value)
    with pytest.raises(ik.IKError) as e:
        mill.solve(via_points([[0, 0, 0]], rotary=[[0, 0.3, 0]], line=[9]))
    assert e.value.line == 9 and "B axis" in str(e.value)


def test_a_pure_rotary_move_turns_c_and_compensates_xyz(mill):
    """Tool tip fixed on the part while C turns (the path parameter is then the angle, rad)."""
    k = 31
    c = np.linspace(0.0, 1.5, k)
    p = np.tile([0.1, 0.02, 0.01], (k, 1))
    rot = np.c_[np.full(k, 0.4), np.zeros(k), c]
    jp = mill.solve(via_points(p, rotary=rot, rotary_rate=np.tile([0.0, 0.0, 1.0], (k, 1))))
    np.testing.assert_allclose(jp.dq_ds[:, 1], 1.0, atol=1e-12)  # dC/ds
    np.testing.assert_allclose(jp.dq_ds[:, 0], 0.0, atol=1e-12)  # A stays
    dc = c[1] - c[0]
    np.testing.assert_allclose((jp.q[2:, 2:] - jp.q[:-2, 2:]) / (2 * dc), jp.dq_ds[1:-1, 2:], atol=1e-3)
    # XYZ run on a circle about the C axis: through (0, 0, 0.05) + Rx(A) (0, 0, -0.05), along Rx(A) z
    ca, sa = np.cos(0.4), np.sin(0.4)
    d = np.array([0.0, -sa, ca])
    rel = jp.q[:, 2:] - (np.array([0.0, 0.0, 0.05]) - 0.05 * d)
    radius = np.linalg.norm(rel - np.outer(rel @ d, d), axis=1)
    assert np.ptp(radius) < 1e-12 and np.ptp(rel @ d) < 1e-12
    assert radius[0] == pytest.approx(np.hypot(0.1 - 0.06, 0.02 - 0.06))  # the part point's distance from C
