"""What differs between LinuxCNC (default), grbl and Marlin."""
import numpy as np
import pytest

import gcode

from .conftest import error_of


def test_g4_p_is_seconds_on_linuxcnc_and_grbl_milliseconds_on_marlin(run):
    assert run("G4 P500").toolpath.duration[0] == 500
    assert run("G4 P500", dialect="grbl").toolpath.duration[0] == 500
    assert run("G4 P500", dialect="marlin").toolpath.duration[0] == 0.5
    assert run("G4 S2", dialect="marlin").toolpath.duration[0] == 2


def test_g28_homes_on_marlin_returns_to_stored_position_elsewhere(run):
    tp = run("G0 X5 Y5 Z5", "G28 X Y", dialect="marlin").toolpath
    np.testing.assert_allclose(tp.end[-1], [0, 0, 0.005])
    tp = run("G0 X5 Y5 Z5", "G28 X1", "G0 Z9").toolpath   # LinuxCNC: via X1, then stored X (0)
    np.testing.assert_allclose(tp.end[1:3] * 1e3, [[1, 5, 5], [0, 5, 5]])


def test_m30_ends_linuxcnc_but_not_marlin(run):
    assert len(run("M30", "G0 X1").toolpath) == 0
    assert len(run("M30", "G0 X1", dialect="marlin").toolpath) == 1


def test_marlin_extruder_words_flags_and_messages(run):
    prog = run("G1 X10 E2.5 F1200", "G92 E0", "M104 S210", "M84 X Y E", "M117 Printing (layer 1)",
               dialect="marlin")
    assert len(prog.toolpath) == 1 and prog.toolpath.feed[0] == pytest.approx(0.02)
    assert [(e.code, e.value, e.text) for e in prog.events] == [
        ("M104", 210, ""), ("M84", None, ""), ("M117", None, "Printing (layer 1)")]


def test_marlin_motion_lines_start_in_g0_mode(run):
    assert len(run("X1", dialect="marlin").toolpath) == 1
    assert len(run("X1", dialect="grbl").toolpath) == 1


def test_grbl_has_no_parameters_cycles_or_owords():
    assert "not part of the grbl dialect" in error_of("#1 = 2", dialect="grbl").message
    assert "not part of the grbl dialect" in error_of("G0 X[1+1]", dialect="grbl").message
    assert "not part of the grbl dialect" in error_of("o1 if [1]", dialect="grbl").message
    assert "G81 is not part of the grbl dialect" in error_of("G81 X1 Z-1 R1 F1", dialect="grbl").message


def test_unknown_dialect():
    with pytest.raises(gcode.GCodeError):
        gcode.parse("G0 X1", options=gcode.ParseOptions(dialect="fanuc"))


@pytest.mark.parametrize("opts", [dict(units="cm"), dict(tool_table={1: 5}), dict(tool_table={0: (1, 2)}),
                                  dict(work_offsets={12: (0, 0, 0)}), dict(work_offsets={1: ("a",)})])
def test_bad_options_are_gcode_errors(opts):
    with pytest.raises(gcode.GCodeError) as info:
        gcode.parse("G0 X1", options=gcode.ParseOptions(**opts))
    assert "invalid parse option" in info.value.message
