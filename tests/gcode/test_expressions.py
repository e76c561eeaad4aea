"""Parameters and [ ] expressions with LinuxCNC's operators, functions and precedence."""
import math

import pytest

import gcode

from .conftest import error_of


def x_of(expr, *pre):
    prog = gcode.parse("\n".join(["G0 X-1", *pre, f"G0 X[{expr}]"]) + "\n")
    return prog.toolpath.end[-1][0] * 1e3


@pytest.mark.parametrize("expr, value", [
    ("1 + 2 * 3", 7), ("[1 + 2] * 3", 9), ("2 ** 3 ** 2", 64),      # left-associative power
    ("2 * 3 ** 2", 18), ("10 - 4 - 3", 3), ("7 / 2", 3.5),
    ("7 MOD 3", 1), ("-7 MOD 3", 2), ("7.5 MOD 2", 1.5),              # LinuxCNC: result >= 0
    ("1 LT 2", 1), ("2 LE 2", 1), ("3 GT 4", 0), ("2 GE 3", 0), ("2 EQ 2", 1), ("2 NE 2", 0),
    ("1 AND 0", 0), ("1 OR 0", 1), ("1 XOR 1", 0), ("1 + 1 EQ 2", 1),
    ("SIN[30]", 0.5), ("COS[60]", 0.5), ("TAN[45]", 1), ("ASIN[1]", 90), ("ACOS[0]", 90),
    ("ATAN[1]/[-1]", 135), ("SQRT[2] * SQRT[2]", 2), ("ABS[-3]", 3), ("EXP[0]", 1), ("LN[1]", 0),
    ("FIX[-2.5]", -3), ("FUP[-2.5]", -2), ("ROUND[2.5]", 3), ("ROUND[-2.5]", -3),
])
def test_operator_and_function_values(expr, value):
    assert x_of(expr) == pytest.approx(value, abs=1e-9)


def test_numbered_named_and_global_parameters():
    assert x_of("#1 + #<depth> + #<_g>", "#1 = 2", "#<depth> = 3", "#<_g> = 5") == 10


def test_unset_numbered_reads_zero_and_indirection():
    assert x_of("#7") == 0
    assert x_of("##1", "#1 = 7", "#7 = 4.5") == pytest.approx(4.5)


def test_values_read_before_the_lines_assignments():
    # LinuxCNC: all reads of a line see the values from before it, assignments then apply in order
    prog = gcode.parse("#1 = 1\n#1 = 2 #2 = #1 G0 X#1\nG0 Y#2\n")
    assert prog.toolpath.end[0][0] == pytest.approx(0.001)
    assert prog.toolpath.end[1][1] == pytest.approx(0.001)


def test_exists():
    assert x_of("EXISTS[#<a>] * 10 + EXISTS[#<b>]", "#<a> = 0") == 10


@pytest.mark.parametrize("src, text", [
    ("G0 X[1/0]", "division by zero"),
    ("G0 X[SQRT[-1]]", "SQRT"),
    ("G0 X[LN[0]]", "LN"),
    ("G0 X[ACOS[2]]", "ACOS"),
    ("G0 X#<nope>", "#<nope> is not defined"),
    ("G0 X[1 + ]", "expected a number"),
    ("G0 X[1 + 2", "unclosed"),
    ("G0 X[FOO[1]]", "unknown function"),
    ("G0 X#6000", "out of range"),
    ("#5221 = 3", "read-only"),
])
def test_expression_errors(src, text):
    e = error_of(src)
    assert text in e.message and e.line == 1


def test_offset_parameters_mirror_the_state():
    # #5221 is the G54 X origin in program units
    prog = gcode.parse("G10 L2 P1 X12.5\nG0 X[#5221]\nG20\nG0 Y[#5221]\n")
    assert prog.toolpath.end[0][0] == pytest.approx(0.0125 + 0.0125)
    # in G20 the same origin reads 12.5/25.4 inch, so Y goes to 12.5 mm (+ no Y origin)
    assert prog.toolpath.end[1][1] == pytest.approx(0.0125)
    assert math.isclose(prog.toolpath.end[1][0], 0.025)
