"""mill3: identity kinematics plus the work offset, limits, axis forces from the URDF."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import ik
from ikcheck import line_path, via_points


@pytest.fixture(scope="module")
def mill():
    return ik.load_machine("mill3")


@settings(max_examples=50, deadline=None)
@given(st.tuples(st.floats(-0.2, 0.2), st.floats(-0.15, 0.25), st.floats(-0.05, 0.1)).map(np.array))
def test_joints_are_the_work_point_plus_the_offset(p):
    mill = ik.load_machine("mill3")
    jp = mill.solve(via_points(p))
    np.testing.assert_allclose(jp.q[0], p + mill.base_T_work[:3, 3], atol=1e-15)
    np.testing.assert_allclose(mill.tool_position(jp.q)[0], p, atol=1e-12)


def test_directions_are_the_tangent_and_never_singular(mill):
    pts = line_path([0, 0, 0], [0.1, 0.05, -0.01], 10)
    t = np.tile((pts[-1] - pts[0]) / np.linalg.norm(pts[-1] - pts[0]), (11, 1))
    jp = mill.solve(via_points(pts, tangent=t))
    np.testing.assert_allclose(jp.dq_ds, t, atol=1e-15)
    assert np.all(np.isinf(jp.sigma_min))
    np.testing.assert_allclose(mill.jacobian(jp.q[0]), np.vstack([np.eye(3), np.zeros((3, 3))]))


def test_limits_come_from_urdf_and_toml(mill):
    lim = mill.limits
    np.testing.assert_array_equal(lim.position, [[0, 0.6], [0, 0.4], [-0.15, 0]])
    np.testing.assert_array_equal(lim.velocity, [0.25, 0.25, 0.15])
    np.testing.assert_array_equal(lim.acceleration, [2.0, 2.0, 1.5])
    np.testing.assert_array_equal(lim.torque, [2000, 1500, 1500])


def test_travel_limit_names_axis_and_line(mill):
    with pytest.raises(ik.IKError) as e:
        mill.solve(via_points([[0, 0, 0], [0.1, 0, 0], [0.1, 0.3, 0]], line=[5, 6, 7]))
    assert e.value.line == 7
    assert "joint y" in str(e.value) and "0.45" in str(e.value) and "[0, 0.4]" in str(e.value)


def test_rotary_words_are_refused(mill):
    with pytest.raises(ik.IKError) as e:
        mill.solve(via_points([[0, 0, 0], [0, 0, 0]], rotary=[[0, 0, 0], [0.5, 0, 0]], line=[3, 4]))
    assert e.value.line == 4 and "A axis" in str(e.value)


def test_axis_forces_are_mass_times_acceleration_plus_weight(mill):
    """Newton for a gantry: X drives all three carriages, Y two, Z lifts the spindle carriage."""
    q = mill.home[None, :]
    a = np.array([[1.0, 2.0, 0.5]])
    F = mill.inverse_dynamics(q, np.zeros((1, 3)), a)[0]
    np.testing.assert_allclose(F, [(45 + 14 + 9) * 1.0, (14 + 9) * 2.0, 9 * (0.5 + 9.81)], rtol=1e-3)
