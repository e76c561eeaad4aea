"""Lexing: comments, messages, block delete, %, number forms, spaces, case."""
import numpy as np
import pytest

from gcode.errors import LineError
from gcode.lexer import lex_line
from gcode.dialects import LINUXCNC

from .conftest import error_of


def lex(s):
    return lex_line(s, LINUXCNC.letters)


def test_words_without_spaces_and_number_forms(run):
    tp = run("g1x100.y.75z-2.f60").toolpath
    np.testing.assert_allclose(tp.end[0], [0.1, 0.00075, -0.002])


def test_spaces_inside_numbers_are_ignored_like_linuxcnc(run):
    tp = run("G 1 X 1 0 . 5 F 6 0").toolpath
    np.testing.assert_allclose(tp.end[0], [0.0105, 0, 0])


def test_comment_words_are_not_executed(run):
    tp = run("G1 X1 (G0 X99 Y99) F60 ; G0 Y5").toolpath
    np.testing.assert_allclose(tp.end[0], [0.001, 0, 0])
    assert len(tp) == 1


def test_msg_comment_becomes_an_event(run):
    prog = run("(MSG, change to the 3 mm cutter)", "G0 X1")
    assert [(e.code, e.text, e.line) for e in prog.events] == [("MSG", "change to the 3 mm cutter", 1)]


def test_block_delete_skips_lines_when_switch_is_on(run):
    assert len(run("/G0 X1", "G0 X2").toolpath) == 1
    assert len(run("/G0 X1", "G0 X2", block_delete=False).toolpath) == 2


def test_percent_delimits_the_program(run):
    tp = run("%", "G0 X1", "%", "G0 X2").toolpath
    assert len(tp) == 1


def test_line_numbers_and_case(run):
    tp = run("n10 g0 x1", "N20 G0 Y1").toolpath
    assert list(tp.line) == [1, 2]


def test_columns_point_at_the_word():
    b = lex("G1 X1  Y2")
    assert b.words["y"][1] == 8
    assert b.g[0][1] == 1


@pytest.mark.parametrize("src, col, text", [
    ("G0 X1 (open", 7, "not closed"),
    ("G0 (a (b) c)", 7, "nested"),
    ("G0 X1 X2", 7, "two X words"),
    ("G0 X1 N5", 7, "N line number must start"),
    ("G0 X", 5, "expected a number"),
    ("G0 X1 $", 7, "unexpected character"),
])
def test_lex_errors_carry_the_column(src, col, text):
    with pytest.raises(LineError) as info:
        lex(src)
    assert info.value.col == col and text in info.value.message


def test_unknown_letter_is_a_lex_error_with_its_column():
    # grbl has no E word (LinuxCNC has: G76 and G70 take E)
    from gcode.dialects import GRBL
    with pytest.raises(LineError) as info:
        lex_line("G0 E1", GRBL.letters)
    assert info.value.col == 4 and "unknown word letter 'E'" in info.value.message


def test_linuxcnc_e_word_without_a_use_is_refused_at_its_column():
    e = error_of("G0 E1")
    assert (e.line, e.col) == (1, 4) and "E word is not used" in e.message


def test_lex_error_becomes_located_gcode_error():
    e = error_of("G0 X1", "G0 X1 X2")
    assert (e.line, e.col) == (2, 7)


def test_line_numbers_count_only_real_line_breaks(run):
    # a form feed or \x1c inside a line is whitespace, not a new line; \r\n and \r are breaks
    prog = run("\ufeffG0 X1\f Y2", "G0 X2\x1c", "G0 X3\r\nG0 X4\rG0 X5")
    assert list(prog.toolpath.line) == [1, 2, 3, 4, 5]
    assert len(prog.source_lines) == 5


def test_a_line_past_the_longest_read_is_refused_at_the_column_past_it(run):
    # a 1,000,000-digit number and a 5e5-term sum: (was 2.4 GB for 50 MB of digits, a column kept per
    # character, and 17 s evaluating a 10 MB sum); a line at the limit is read as any other
    from gcode.lexer import MAX_LINE_LENGTH
    assert MAX_LINE_LENGTH == 100_000
    for long in ("G1 X" + "1" * 1_000_000, "G1 X[" + "1+" * 500_000 + "1]"):
        e = error_of("G0 X1", long, "M2")
        assert (e.line, e.col) == (2, 100_001) and e.message == (
            f"the line is {len(long):,} characters long, more than the 100,000 nctraj reads (LinuxCNC reads at "
            "most 256): split it into blocks")
    comment = "G1 X10 F300 (" + "a" * (MAX_LINE_LENGTH - 14) + ")"
    assert len(comment) == MAX_LINE_LENGTH
    tp = run("G0 X1", comment).toolpath
    assert tp.end[-1, 0] * 1e3 == pytest.approx(10.0)
