"""Toolpath.discretize: via points on the path within the chord tolerance, tangents and speeds."""
import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import gcode


def via(src, **kw):
    return gcode.parse(src).toolpath.discretize(**kw)


@settings(max_examples=30, deadline=None)
@given(st.floats(0.5, 50).map(lambda x: round(x, 4)), st.floats(-30, 30).map(lambda x: round(x, 4)),
       st.integers(1, 3), st.floats(1e-6, 1e-4))
def test_arc_points_lie_on_the_helix_and_chords_stay_within_tolerance(r, dz, turns, tol):
    v = via(f"G0 X{r}\nG3 X{r} Y0 Z{dz:.4f} I{-r} P{turns} F100\n", chord_tol=tol)
    p = v.position[1:]                                   # point 0 is the rapid's start
    on = v.segment == 1
    q = np.vstack([v.position[np.flatnonzero(on)[0] - 1], v.position[on]])
    rad = np.hypot(q[:, 0], q[:, 1])
    np.testing.assert_allclose(rad, r * 1e-3, rtol=1e-9)
    # chord sagitta: r (1 - cos(dphi/2)) <= tol for the in-plane step angle
    phi = np.unwrap(np.arctan2(q[:, 1], q[:, 0]))
    dphi = np.diff(phi)
    assert np.all(r * 1e-3 * (1 - np.cos(dphi / 2)) <= tol * (1 + 1e-9))
    assert phi[-1] - phi[0] == pytest.approx(2 * math.pi * turns)
    np.testing.assert_allclose(q[:, 2], np.linspace(0, dz * 1e-3, q.shape[0]), atol=1e-12)
    assert p.shape[0] == len(v) - 1


def test_corner_stops_smooth_junction_keeps_speed():
    # line into a tangent arc (smooth), then a 90 degree corner
    v = via("G1 X10 F600\nG3 X20 Y10 I0 J10\nG1 X30\n", chord_tol=1e-6)
    end_line = np.flatnonzero(v.segment == 0)[-1]
    assert v.speed[end_line] == pytest.approx(0.01)             # tangent junction: the feed
    np.testing.assert_allclose(v.tangent[end_line], [1, 0, 0], atol=1e-12)
    end_arc = np.flatnonzero(v.segment == 1)[-1]
    assert v.speed[end_arc] == 0 and not v.tangent[end_arc].any()   # arc ends going +Y, line goes +X
    assert v.speed[-1] == 0 and v.speed[0] == 0


def test_dwell_attaches_to_the_point_it_stops_at():
    v = via("G1 X10 F600\nG4 P1.5\nG1 X20\n")
    assert v.dwell.sum() == 1.5
    k = int(np.flatnonzero(v.dwell)[0])
    np.testing.assert_allclose(v.position[k], [0.01, 0, 0])
    assert v.speed[k] == 0


def test_max_step_splits_long_lines():
    v = via("G1 X10 F600\n", max_step=0.001)
    assert len(v) == 11
    np.testing.assert_allclose(np.diff(v.position[:, 0]), 0.001)
    assert list(v.line) == [1] * 11


def test_more_via_points_than_the_budget_is_an_error_naming_the_line(monkeypatch):
    """G2 ... P100000000 is refused before any array of its points is made: 1e8 turns of 10 mm
    radius in chords within 10 µm are ceil(2π·1e8 / 2 acos(1 − 1e-3)) = 7,024,229,247 steps, with
    the G1's one and point 0 7,024,229,249 via points.  At the budget itself it discretises."""
    import nctraj
    from gcode import toolpath

    with pytest.raises(gcode.GCodeError, match=r"needs 7,024,229,249 via points, more than the 5,000,000") as e:
        via("G21 G90 G17\nG1 X10 F600\nG2 X10 Y0 I-10 J0 P100000000\n")
    assert e.value.line == 3 and e.value.file is None  # (the front door names the file)
    with pytest.raises(nctraj.Error, match=r"^far\.nc:2:1: error: .*this line's linear move alone needs 500,000,000"):
        nctraj.compile(nctraj.parse("G21 G90\nG1 X1000000000 F1000\nM2\n", name="far.nc"), "ur5", topp_bound=False)
    monkeypatch.setattr(toolpath, "MAX_VIA_POINTS", 11)      # G1 X10 in 1 mm steps: point 0 and 10 more
    assert len(via("G1 X10 F600\n", max_step=0.001)) == 11
    with pytest.raises(gcode.GCodeError, match="needs 12 via points"):
        via("G1 X10 F600\nG1 X10.5\n", max_step=0.001)


def test_a_move_beyond_measure_is_an_error_naming_the_line_not_a_vanished_move():
    """G92 X[10**300] then G1 X10: the move is 1e297 m, its length (a sum of squares) overflows to
    inf and its steps inf / max_step cast to int64 were garbage: on ur5 the move silently vanished
    and the trajectory was written with a numpy warning.  A rotary turn of 1e300° the same."""
    import warnings

    import nctraj
    with warnings.catch_warnings():
        warnings.simplefilter("error")   # (no numpy RuntimeWarning on the way)
        for prog, text in (("G21 G90\nG92 X[10**300]\nG1 X10 F600\nM2\n", "is too long to measure"),
                           ("G21 G90\nG92 X[10**150]\nG1 X10 F600\nM2\n", "needs 5e+149 via points"),
                           ("G21 G90\nG92 A[10**300]\nG1 A10 F600\nM2\n", "turns too far to measure")):
            with pytest.raises(gcode.GCodeError) as e:
                via(prog, max_step=0.002, max_rot_step=0.01)
            assert e.value.line == 3 and text in e.value.message, e.value.message
        with pytest.raises(nctraj.Error, match=r"^far\.nc:3:1: error: this line's linear move is too long to "
                           r"measure, beyond any machine's reach: check its coordinates and the offsets in effect"):
            nctraj.compile(nctraj.parse("G21 G90\nG92 X[10**300]\nG1 X10 F600\nM2\n", name="far.nc"), "ur5",
                           topp_bound=False)
