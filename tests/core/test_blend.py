"""G64 P corner blending: tangent arcs within the tolerance; G61 (0) keeps the corner."""
import numpy as np
import pytest

from gcode.toolpath import ARC, LINEAR, Toolpath
from planner.blend import blend_corners

NAN3 = [np.nan] * 3


def square_corner(tol):
    rows = dict(kind=[LINEAR, LINEAR], start=[[0, 0, 0], [0.01, 0, 0]], end=[[0.01, 0, 0], [0.01, 0.01, 0]],
                center=[NAN3, NAN3], axis=[NAN3, NAN3], angle=[0, 0], rotary_start=[[0] * 3] * 2,
                rotary_end=[[0] * 3] * 2, feed=[0.02, 0.02], duration=[np.nan] * 2, tolerance=[tol, tol], line=[5, 6])
    return Toolpath.from_rows(rows)


def test_right_angle_blend_by_hand():
    tp = blend_corners(square_corner(1e-4), default_tolerance=0.0)
    assert list(tp.kind) == [LINEAR, ARC, LINEAR] and list(tp.line) == [5, 5, 6]
    # θ = 90°: R = P cos45 / (1 - cos45) = 1e-4 · 2.41421 ; d = R
    R = 1e-4 * np.cos(np.pi / 4) / (1 - np.cos(np.pi / 4))
    assert tp.end[0] == pytest.approx([0.01 - R, 0, 0])
    assert tp.start[2] == pytest.approx([0.01, R, 0])
    assert tp.center[1] == pytest.approx([0.01 - R, R, 0])
    assert tp.axis[1] == pytest.approx([0, 0, 1]) and tp.angle[1] == pytest.approx(np.pi / 2)
    # the arc's midpoint passes the corner at exactly the tolerance
    mid = tp.center[1] + R * np.array([np.cos(-np.pi / 4), np.sin(-np.pi / 4), 0])
    assert np.linalg.norm(mid - [0.01, 0, 0]) == pytest.approx(1e-4)
    via = tp.discretize(1e-7)
    assert np.all(via.speed[1:-1] > 0)  # no stop at the blended corner


def test_exact_stop_and_default_tolerance():
    assert len(blend_corners(square_corner(0.0), default_tolerance=1e-4)) == 2  # G61
    assert len(blend_corners(square_corner(np.nan), default_tolerance=1e-4)) == 3  # machine default


def test_blend_takes_at_most_half_a_line():
    tp = blend_corners(square_corner(1.0), default_tolerance=0.0)  # huge P
    assert tp.end[0] == pytest.approx([0.005, 0, 0]) and tp.start[2] == pytest.approx([0.01, 0.005, 0])
