"""planar2r and scara: two-link closed forms, their branches, the work box, C words."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import ik
from ikcheck import line_path, via_points

box = st.tuples(st.floats(0, 0.12), st.floats(0, 0.12), st.floats(-0.01, 0.03)).map(np.array)


@settings(max_examples=40, deadline=None)
@given(box, st.sampled_from(["elbow-up", "elbow-down"]))
def test_planar2r_round_trip_on_either_branch(p, config):
    m = ik.load_machine("planar2r", config=config)
    jp = m.solve(via_points(p))
    assert np.linalg.norm(m.tool_position(jp.q)[0] - p) < 1e-9
    assert (jp.q[0, 1] < 0) == (config == "elbow-up")


@settings(max_examples=40, deadline=None)
@given(box, st.floats(-3.0, 3.0))
def test_scara_round_trip_with_a_c_word(p, c):
    m = ik.load_machine("scara")
    jp = m.solve(via_points(p, rotary=[0.0, 0.0, c]))
    T = m.tool_pose(jp.q)[0]
    assert np.linalg.norm(T[:3, 3] - p) < 1e-9
    np.testing.assert_allclose(T[:3, 2], [0, 0, -1], atol=1e-12)  # tool down
    assert np.cos(np.arctan2(T[1, 0], T[0, 0]) - c) > 1 - 1e-15  # tool x turned by C about the vertical


@pytest.mark.parametrize("name", ["planar2r", "scara"])
def test_the_sample_box_is_inside_reach_away_from_singularities(name):
    m = ik.load_machine(name)
    for z in (-0.01, 0.03):
        for x in np.linspace(0, 0.12, 5):
            pts = line_path([x, 0.0, z], [x, 0.12, z], 12)
            jp = m.solve(via_points(pts, tangent=np.tile([0, 1.0, 0], (13, 1))))
            assert np.abs(m.tool_position(jp.q) - pts).max() < 1e-9
            assert jp.sigma_min.min() > 0.05
            assert len(set(m.kin.branch_of(jp.q))) == 1


def test_planar2r_directions_are_the_inverse_jacobian():
    m = ik.load_machine("planar2r")
    pts = line_path([0.0, 0.0, 0.0], [0.12, 0.1, 0.02], 40)
    t = np.tile((pts[-1] - pts[0]) / np.linalg.norm(pts[-1] - pts[0]), (41, 1))
    jp = m.solve(via_points(pts, tangent=t))
    ds = np.linalg.norm(pts[1] - pts[0])
    np.testing.assert_allclose((jp.q[2:] - jp.q[:-2]) / (2 * ds), jp.dq_ds[1:-1], atol=1e-3)


def test_planar2r_out_of_reach_and_through_the_base():
    m = ik.load_machine("planar2r")
    far = m.base_T_work[:3, 3] * 0 + np.array([0.7, 0.0, 0.0]) - m.base_T_work[:3, 3]
    with pytest.raises(ik.IKError) as e:
        m.solve(via_points([[0.06, 0.06, 0.0], far], line=[3, 4]))
    assert e.value.line == 4 and "out of reach" in str(e.value)


def test_scara_refuses_a_tilted_tool():
    m = ik.load_machine("scara")
    with pytest.raises(ik.IKError) as e:
        m.solve(via_points([[0.06, 0.06, 0.0]], rotary=[[0.2, 0.0, 0.0]], line=[12]))
    assert e.value.line == 12 and "A axis" in str(e.value)


def test_unknown_config_names_the_branches():
    with pytest.raises(ik.MachineError) as e:
        ik.load_machine("planar2r", config="elbow-sideways")
    assert "elbow-up, elbow-down" in str(e.value)


def test_planar2r_shoulder_limit_on_elbow_up_needs_a_flip_to_elbow_down():
    """Sweeping round the base at r = 0.3 m: elbow-up's shoulder leads the tool direction by
    atan2(l2 sin|q2|, l1 + l2 cos q2) and meets its 2.8 rad limit first; elbow-down's lags."""
    m = ik.load_machine("planar2r")
    ang = np.linspace(0.0, 2.7, 91)
    base = np.c_[0.3 * np.cos(ang), 0.3 * np.sin(ang), np.zeros(91)]
    work = base - m.base_T_work[:3, 3]
    with pytest.raises(ik.IKError) as e:
        m.solve(via_points(work, line=np.arange(1, 92)))
    c2 = (0.3 ** 2 - 0.3 ** 2 - 0.25 ** 2) / (2 * 0.3 * 0.25)
    lead = np.arctan2(0.25 * np.sqrt(1 - c2 * c2), 0.3 + 0.25 * c2)
    assert e.value.line == 1 + int(np.argmax(ang + lead > 2.8))
    assert "joint shoulder" in str(e.value) and "needs a branch flip to elbow-down" in str(e.value)
    jp = ik.load_machine("planar2r", config="elbow-down").solve(via_points(work))  # that branch does it
    assert np.abs(m.tool_position(jp.q) - work).max() < 1e-9
