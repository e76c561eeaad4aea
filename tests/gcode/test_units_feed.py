"""Units (G20/G21, rotary never scaled), feed modes G93/G94/G95, dwell, path control."""
import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import gcode

from .conftest import error_of


def test_rotary_axes_are_degrees_in_both_unit_modes(run):
    for units in ("G20", "G21"):
        tp = run(f"{units} G0 A90 B-45 C360").toolpath
        np.testing.assert_allclose(tp.rotary_end[0], [math.pi / 2, -math.pi / 4, 2 * math.pi])


def test_pure_rotary_feed_is_degrees_per_minute(run):
    tp = run("G20 G1 A90 F180").toolpath     # 180 deg/min = pi/60 rad/s whatever the units
    assert tp.feed[0] == pytest.approx(math.pi / 60)
    assert run("G1 X1 A90 F180").toolpath.feed[0] == pytest.approx(0.003)  # linear axes move: mm/min


def test_feed_in_effect_keeps_its_speed_across_a_unit_change(run):
    tp = run("G21 G1 X1 F254", "G20", "X1", "G20 F10 X2").toolpath
    assert tp.feed[1] == pytest.approx(tp.feed[0])           # 254 mm/min = 10 in/min
    assert tp.feed[2] == pytest.approx(10 * 0.0254 / 60)     # an F with the G20 is in inches


def test_inverse_time_feed(run):
    tp = run("G93 G1 X30 F2", "G2 X0 Y0 I-15 F0.5").toolpath
    assert tp.duration[0] == pytest.approx(30.0)          # F2: the move takes 1/2 minute
    assert tp.feed[0] == pytest.approx(0.030 / 30)
    assert tp.duration[1] == pytest.approx(120.0)
    assert tp.feed[1] == pytest.approx(math.pi * 0.015 / 120)


def test_inverse_time_needs_f_on_every_feed_move():
    assert "needs an F word on every feed move" in error_of("G93 G1 X1 F2", "X2").message


def test_feed_per_revolution(run):
    tp = run("S1200 M3", "G95 G1 X10 F0.05").toolpath     # 0.05 mm/rev * 1200 rpm = 60 mm/min
    assert tp.feed[0] == pytest.approx(0.001)
    assert "spindle speed" in error_of("G95 G1 X10 F0.05").message


def test_dwell_seconds(run):
    tp = run("G0 X1", "G4 P2.5").toolpath
    assert tp.kind[1] == gcode.DWELL and tp.duration[1] == 2.5
    np.testing.assert_allclose(tp.start[1], [0.001, 0, 0])


def test_path_control_tolerance_per_segment(run):
    tp = run("G1 X1 F60", "G61 X2", "G64 P0.05 X3", "G64 X4", "G61.1 X5", "G20 G64 P0.001 X1").toolpath
    assert math.isnan(tp.tolerance[0])
    assert tp.tolerance[1] == 0.0
    assert tp.tolerance[2] == pytest.approx(5e-5)
    assert math.isnan(tp.tolerance[3])
    assert tp.tolerance[4] == 0.0
    assert tp.tolerance[5] == pytest.approx(2.54e-5)


_num = st.decimals(min_value=-50, max_value=50, places=3, allow_nan=False).map(lambda d: float(d))


@st.composite
def _program(draw):
    """A random program of moves with numbers in 'units' (abstract): lines of (code, numbers)."""
    lines = []
    x = y = 0.0
    for _ in range(draw(st.integers(1, 12))):
        kind = draw(st.sampled_from(["G0", "G1", "G2", "G3", "G91G1", "G90G1", "G4"]))
        if kind in ("G2", "G3"):
            # an exact half circle from the current point: centre offset (dx, dy), end = start + 2*(dx, dy)
            dx, dy = draw(_num), draw(_num)
            if abs(dx) + abs(dy) < 0.01:
                continue
            lines.append((kind, {"X": x + 2 * dx, "Y": y + 2 * dy, "I": dx, "J": dy, "Z": draw(_num), "F": 100.0}))
            x, y = x + 2 * dx, y + 2 * dy
        elif kind == "G4":
            lines.append((kind, {"P": abs(draw(_num))}))
        else:
            w = {"X": draw(_num), "Y": draw(_num), "F": abs(draw(_num)) + 1}
            if kind == "G91G1":
                x, y = x + w["X"], y + w["Y"]
            else:
                x, y = w["X"], w["Y"]
            lines.append((kind, w))
        if kind == "G91G1":
            lines.append(("G90", {}))
    return lines


def _render(lines, units, scale):
    out = [units]
    for code, w in lines:
        words = " ".join(f"{k}{v if k == 'P' else v * scale:.6f}" for k, v in w.items())
        out.append(f"{code} {words}")
    return "\n".join(out) + "\n"


@settings(max_examples=40, deadline=None)
@given(_program())
def test_inch_program_equals_metric_twin(lines):
    """The same numbers in inches give the metric twin's toolpath scaled by 25.4."""
    inch = gcode.parse(_render(lines, "G20", 1.0)).toolpath
    mm = gcode.parse(_render(lines, "G21", 25.4)).toolpath
    assert len(inch) == len(mm)
    for k in ("start", "end", "center", "feed"):
        np.testing.assert_allclose(getattr(inch, k), getattr(mm, k), rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(inch.angle, mm.angle, rtol=1e-9, atol=1e-9)
    np.testing.assert_array_equal(inch.kind, mm.kind)
    np.testing.assert_allclose(inch.duration, mm.duration)


def test_initial_units_option(run):
    assert run("G0 X1", units="inch").toolpath.end[0][0] == pytest.approx(0.0254)
