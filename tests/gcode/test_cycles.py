"""Canned cycles expanded into rapid/feed/dwell moves (numbers by hand, mm)."""
import numpy as np
import pytest

from gcode import DWELL, LINEAR, RAPID

from .conftest import error_of


def moves(run, *lines, **opt):
    prog = run(*lines, **opt)
    tp = prog.toolpath
    return [(int(k), tuple(np.round(e * 1e3, 6))) for k, e in zip(tp.kind, tp.end)], tp, prog


def test_g81_g98_returns_to_the_start_height(run):
    m, _, _ = moves(run, "G0 Z10", "G98 G81 X1 Y2 Z-3 R2 F60", "X4")
    assert m[1:] == [(RAPID, (1, 2, 10)), (RAPID, (1, 2, 2)), (LINEAR, (1, 2, -3)), (RAPID, (1, 2, 10)),
                     (RAPID, (4, 2, 10)), (RAPID, (4, 2, 2)), (LINEAR, (4, 2, -3)), (RAPID, (4, 2, 10))]


def test_g81_g99_returns_to_r(run):
    m, _, _ = moves(run, "G0 Z10", "G99 G81 X1 Z-3 R2 F60")
    assert m[-1] == (RAPID, (1, 0, 2))


def test_start_below_r_rises_to_r_first(run):
    m, _, _ = moves(run, "G0 Z-1", "G98 G81 X1 Z-3 R2 F60")
    assert m[1] == (RAPID, (0, 0, 2))
    assert m[-1] == (RAPID, (1, 0, 2))      # clear height is max(R, start) = R


def test_incremental_with_repeats(run):
    # G91: R is from the start height (10 - 8 = 2), Z from R (2 - 3 = -1); L3 steps X by 2
    m, _, _ = moves(run, "G0 Z10", "G91 G99 G81 X2 Z-3 R-8 L3 F60")
    bottoms = [e for k, e in m if k == LINEAR]
    assert bottoms == [(2, 0, -1), (4, 0, -1), (6, 0, -1)]


def test_g83_peck_drilling_retracts_to_r(run):
    m, _, _ = moves(run, "G0 Z1", "G83 X0 Z-2.5 R0.5 Q1 F60")
    assert [e[2] for _, e in m[1:]] == pytest.approx(
        [0.5, -0.5, 0.5, -0.246, -1.5, 0.5, -1.246, -2.5, 1])


def test_g73_chip_break_backs_off_a_little(run):
    m, _, _ = moves(run, "G0 Z1", "G73 X0 Z-2 R0 Q1 F60")
    assert [e[2] for _, e in m[1:]] == pytest.approx([0, -1, -0.746, -2, 1])


def test_g82_and_g89_dwell_at_the_bottom(run):
    _, tp, _ = moves(run, "G0 Z1", "G82 X0 Z-1 R0.5 P2 F60", "G80", "G89 X1 Z-1 R0.5 P0.5")
    dw = tp.kind == DWELL
    assert list(tp.duration[dw]) == [2, 0.5]
    np.testing.assert_allclose(tp.start[dw] * 1e3, [[0, 0, -1], [1, 0, -1]])
    # G89 feeds back out to R before the rapid to the clear height
    assert tp.kind[-2] == LINEAR and tp.end[-2][2] == pytest.approx(0.0005)


def test_g84_tapping_reverses_the_spindle(run):
    _, tp, prog = moves(run, "M3 S500", "G0 Z1", "G84 X0 Z-1 R0.5 F50")
    assert [e.code for e in prog.events if e.line == 3] == ["M4", "M3"]
    assert tp.kind[-1] == RAPID and tp.kind[-2] == LINEAR


def test_g86_stops_the_spindle_and_rapids_out(run):
    _, tp, prog = moves(run, "G0 Z1", "G86 X0 Z-1 R0.5 P0 F50")
    assert [e.code for e in prog.events] == ["M5", "M3"]


def test_drilling_in_g18_goes_along_y(run):
    m, _, _ = moves(run, "G18 G0 Y10", "G81 X1 Z2 Y-3 R2 F60")
    assert m[-2] == (LINEAR, (1, -3, 2))


def test_modal_cycle_repeats_on_axis_words_until_g80(run):
    m, _, _ = moves(run, "G0 Z5", "G81 X0 Z-1 R1 F60", "X1", "X2", "G80", "G0 X5")
    assert sum(k == LINEAR for k, _ in m) == 3


@pytest.mark.parametrize("lines, text", [
    (("G81 X1 Z-1 F60",), "needs R"),
    (("G81 X1 R1 F60",), "needs Z"),
    (("G81 X1 Z2 R1 F60",), "above the R plane"),
    (("G83 X1 Z-1 R1 F60",), "needs Q"),
    (("G82 X1 Z-1 R1 F60",), "needs P"),
    (("G81 X1 Z-1 R1 A5 F60",), "rotary axis words"),
    (("G81 X1 Z-1 R1",), "feed rate"),
    (("G81 X1 Z-1 R1 L0 F10",), "positive integer"),
    (("G87 X1 Z-1 R1 F10",), "G87 back boring is not supported"),
    (("G76 X1 Z-1 F10",), "G76 lathe threading is not supported"),
])
def test_cycle_errors(lines, text):
    assert text in error_of(*lines).message
