"""The tool table: LinuxCNC's .tbl format, G43/G43.1/G43.2/G49, T/M6/M61, G10 L1/L10/L11, and
the tool of every toolpath row (hand-worked numbers, mm unless said)."""
import math

import numpy as np
import pytest

import gcode
from gcode.tools import Tool, ToolTable, ToolTableError, parse_tool_table, tools_from_entries

from .conftest import error_of

TABLE = """\
;Tool  Pocket  X  Y  Z  Diameter  Remark
T1 P1 Z+50.0 D6.0 ;6 mm end mill
T2 P7 X1.5 Y-0.5 Z20 D10 I0 J0 Q0 ; offset in X and Y too
  t3 p3 z-2.5 d3.175 c90
"""


def table(units="mm"):
    return parse_tool_table(TABLE, "tool.tbl", units)


def ends(*lines, **opt):
    return gcode.parse("\n".join(lines) + "\n", options=gcode.ParseOptions(**opt)).toolpath.end * 1e3


def test_tbl_lines_in_any_order_case_and_spacing():
    t = table()
    assert sorted(t) == [1, 2, 3]
    assert t[1] == Tool(1, 1, (0, 0, 0.05, 0, 0, 0, 0, 0, 0), 0.006, 0.0, 0.0, 0, "6 mm end mill")
    assert t[2].pocket == 7 and t[2].offset[:3] == pytest.approx((0.0015, -0.0005, 0.02))
    assert t[3].offset[2] == pytest.approx(-0.0025) and t[3].offset[5] == pytest.approx(math.pi / 2)
    assert t[3].diameter == pytest.approx(0.003175)


def test_tbl_in_inch():
    assert table("inch")[1].length == pytest.approx(50 * 0.0254)


@pytest.mark.parametrize("text, line, col, words", [
    ("T1 Z1\nT2 Q1.5\n", 2, 4, "Q needs an integer"),
    ("T1 Z1\n\nT2 K4\n", 3, 4, "not a tool table word"),
    ("T1 Z1 Z2\n", 1, 7, "Z given twice"),
    ("Z1 D2\n", 1, 1, "no T"),
    ("T1 Z1\nT1 Z2\n", 2, 1, "listed twice"),
    ("T1 Zabc\n", 1, 4, "Z needs a number"),
    ("T0 Z1\n", 1, 1, "at least 1"),
])
def test_tbl_errors_name_line_and_column(text, line, col, words):
    with pytest.raises(ToolTableError) as info:
        parse_tool_table(text, "t.tbl")
    e = info.value
    assert (e.file, e.line, e.col) == ("t.tbl", line, col) and words in e.message
    assert str(e).startswith(f"t.tbl:{line}:{col}: error: tool table")


def test_machine_file_entries():
    t = tools_from_entries([{"number": 4, "z": 0.03, "diameter": 0.008, "comment": "drill"}], "m.toml")
    assert t[4].length == 0.03 and t[4].diameter == 0.008 and t[4].pocket == 4
    with pytest.raises(ValueError, match="unknown key"):
        tools_from_entries([{"number": 4, "length": 1}], "m.toml")
    with pytest.raises(ValueError, match="needs number"):
        tools_from_entries([{"z": 1}], "m.toml")


def test_g43_applies_every_offset_of_the_tool():
    e = ends("T2 M6 G43 H2", "G0 X0 Y0 Z0", tool_table=table())
    np.testing.assert_allclose(e[-1], [1.5, -0.5, 20])


def test_g43_without_h_and_h0_use_the_tool_in_the_spindle():
    # LinuxCNC: G43 alone and H0 take pocket 0, the spindle's tool
    e = ends("T1 M6", "G43", "G0 Z0", "G49", "G0 Z0", "G43 H0", "G0 Z1", tool_table=table())
    np.testing.assert_allclose(e[:, 2], [50, 0, 51])


def test_g43_h_with_a_tool_not_in_the_table():
    e = error_of("G43 H9", tool_table=table())
    assert "tool 9 is not in the tool table" in e.message and e.line == 1


def test_g43_1_sets_the_named_axes_and_keeps_the_others():
    # LinuxCNC convert_tool_length_offset: G43.1 starts from the offsets in effect
    e = ends("G43 H1", "G43.1 X2", "G0 X0 Y0 Z0", tool_table=table())
    np.testing.assert_allclose(e[-1], [2, 0, 50])


def test_g43_2_adds_a_tool_and_axis_words():
    e = ends("G43 H1", "G43.2 H2", "G0 X0 Y0 Z0", "G43.2 Z1", "G0 X1 Z0", tool_table=table())
    np.testing.assert_allclose(e[-2:], [[1.5, -0.5, 70], [2.5, -0.5, 71]])
    assert "G43.2 needs H" in error_of("G43.2", tool_table=table()).message


def test_rotary_tool_offset_moves_c():
    prog = gcode.parse("G43 H3\nG0 C0\n", options=gcode.ParseOptions(tool_table=table()))
    assert prog.toolpath.rotary_end[-1][2] == pytest.approx(math.pi / 2)


def test_t_and_m61_check_the_table_when_there_is_one():
    assert "tool 8 is not in the tool table" in error_of("T8", tool_table=table()).message
    assert "tool 8 is not in the tool table" in error_of("M61 Q8", tool_table=table()).message
    gcode.parse("T8 M6\nM61 Q9\nT0 M6\n")          # without a table any tool may be selected


def test_a_tool_number_beyond_a_c_int_is_refused_at_its_word():
    # the toolpath keeps the tool as int32: T99999999999 M6 cast to garbage with a numpy warning
    for lines, col, word in ((("G0 X1", "T99999999999 M6", "G1 X2 F100"), 1, "T99999999999"),
                             (("G0 X1", "M61 Q2147483648", "G1 X2 F100"), 5, "M61 Q2147483648")):
        e = error_of(*lines)
        assert (e.line, e.col) == (2, col) and e.message == f"{word}: tool numbers go up to 2147483647 " \
            "(LinuxCNC keeps them as C ints)"
    tp = gcode.parse("G0 X1\nM61 Q2147483647\nG1 X2 F100\n").toolpath   # the largest is kept as it is
    assert tp.tool[-1] == 2147483647


def test_g10_l1_edits_the_table_for_the_rest_of_the_program():
    e = ends("G10 L1 P1 Z25 R2", "T1 M6 G43 H1", "G0 Z0", tool_table=table())
    np.testing.assert_allclose(e[-1], [0, 0, 25])
    # the edit reaches the tool already in the spindle: #5410 (its diameter) reads 2 R = 8
    e = ends("T1 M6", "G10 L1 P1 R4 Q3", "G0 X#5410 Y#5413", tool_table=table())
    np.testing.assert_allclose(e[-1], [8, 3, 0])
    assert "without offsets has no effect" in error_of("G10 L1 P1", tool_table=table()).message


def test_g10_l10_makes_the_current_position_read_the_value():
    # G54 Z origin -100; the spindle at machine Z50 reads Z150 with no tool offset: L10 Z0 sets
    # the tool's length to 150, and after G43 the position reads Z0; G0 Z10 -> machine Z60
    e = ends("G10 L2 P1 Z-100", "G53 G0 Z50", "G10 L10 P1 Z0", "G43 H1", "G0 Z10", tool_table=table())
    np.testing.assert_allclose(e[-1], [0, 0, 60])


def test_g10_l10_in_a_rotated_system_keeps_the_other_component():
    # R90; tool 2 offset (1.5, -0.5) rotated-frame components (-0.5, -1.5); at machine (10, 0) the
    # position without offset reads (0, -10); L10 X3 sets the rotated-X part to 0 - 3 = -3 and
    # keeps the rotated-Y part -1.5: offset = Rz(90)(-3, -1.5) = (1.5, -3)
    e = ends("G10 L2 P1 R90", "G53 G0 X10 Y0", "G10 L10 P2 X3", "G43 H2", "G0 X0 Y0", tool_table=table())
    np.testing.assert_allclose(e[-1], [1.5, -3, 0], atol=1e-12)


def test_g10_l11_measures_in_g59_3_without_g92():
    # G59.3 Z origin -200: at machine Z50 the spindle reads 250 there, whatever G92 says
    for g92 in ("", "G92 Z10"):
        lines = [x for x in ("G10 L2 P9 Z-200", "G53 G0 Z50", g92, "G10 L11 P1 Z0", "G92.1", "G43 H1",
                             "G0 Z0") if x]
        np.testing.assert_allclose(ends(*lines, tool_table=table())[-1], [0, 0, 250])


def test_every_row_names_the_tool_in_the_spindle():
    lines = ["G0 X0 Y0 Z5", "T1 M6", *[f"G1 X{k} F100" for k in range(1, 11)], "T2", "G0 Z9", "M6", "G0 Z10",
             "M61 Q3", "G2 X0 Y0 I-5 J0"]
    for fast in (False, True):
        tp = gcode.parse("\n".join(lines) + "\n", options=gcode.ParseOptions(fast=fast)).toolpath
        # the T2 line only selects: the rapid before M6 still has tool 1
        assert tp.tool.tolist() == [0] + [1] * 10 + [1, 2, 3]


def test_tool_parameters_5400_to_5413():
    prog = gcode.parse("T2 M6\n#<a> = #5400\n#<b> = #5401\n#<c> = #5403\n#<d> = #5410\nG0 X#<b>\n",
                       options=gcode.ParseOptions(tool_table=table()))
    np.testing.assert_allclose(prog.toolpath.end[-1] * 1e3, [1.5, 0, 0])


def test_old_dict_form_still_works():
    t = ToolTable.coerce({2: (0.05, 0.006)})
    assert t[2].length == 0.05 and t[2].diameter == 0.006


def test_linuxcnc_old_column_formats():
    t = parse_tool_table("1 1 -1.1901 0.250 3/4 center drill\n2 5 0.5 0.1 0.2 80 10 3\n", "old.tbl", "inch")
    assert t[1].length == pytest.approx(-1.1901 * 0.0254) and t[1].diameter == pytest.approx(0.25 * 0.0254)
    assert t[1].comment == "3/4 center drill" and t[1].pocket == 1
    assert t[2].offset[0] == pytest.approx(0.1 * 0.0254) and t[2].diameter == pytest.approx(0.2 * 0.0254)
    assert (t[2].frontangle, t[2].backangle, t[2].orientation, t[2].pocket) == (80, 10, 3, 5)
