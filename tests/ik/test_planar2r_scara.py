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
