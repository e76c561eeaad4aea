"""O-word subroutines and control flow."""
import numpy as np
import pytest

from .conftest import error_of


def xs(run, *lines):
    return list(np.round(run(*lines).toolpath.end[:, 0] * 1e3, 9))


def test_sub_call_with_arguments_and_local_numbered_parameters(run):
    out = xs(run,
             "#1 = 100",
             "o10 sub", "  G0 X[#1 + #2]", "  #1 = 0", "o10 endsub",
             "o10 call [1] [2]", "o10 call [5] [5]", "G0 X#1")
    assert out == [3, 10, 100]          # #1 is restored after each call


def test_named_locals_are_scoped_and_globals_shared(run):
    out = xs(run, "#<_g> = 1", "o<s> sub", "  #<loc> = 7", "  #<_g> = [#<_g> + 1]", "o<s> endsub",
             "o<s> call", "G0 X#<_g>")
    assert out == [2]
    assert "#<loc> is not defined" in error_of("o<s> sub", "#<loc> = 7", "o<s> endsub",
                                               "o<s> call", "G0 X#<loc>").message


def test_if_elseif_else(run):
    prog = ["#1 = {v}", "o1 if [#1 LT 0]", "G0 X1", "o1 elseif [#1 EQ 0]", "G0 X2",
            "o1 else", "G0 X3", "o1 endif", "G0 X9"]
    for v, x in ((-1, 1), (0, 2), (5, 3)):
        assert xs(run, *[p.format(v=v) for p in prog]) == [x, 9]


def test_while_loop(run):
    assert xs(run, "#1 = 1", "o2 while [#1 LE 3]", "G0 X#1", "#1 = [#1 + 1]", "o2 endwhile") == [1, 2, 3]


def test_do_while_runs_at_least_once(run):
    assert xs(run, "#1 = 10", "o3 do", "G0 X#1", "#1 = [#1 + 1]", "o3 while [#1 LT 5]") == [10]


def test_repeat(run):
    assert xs(run, "#1 = 0", "o4 repeat [3]", "#1 = [#1 + 2]", "G0 X#1", "o4 endrepeat") == [2, 4, 6]


def test_break_and_continue(run):
    out = xs(run, "#1 = 0", "o5 while [1]", "#1 = [#1 + 1]", "o6 if [#1 EQ 2]", "o5 continue",
             "o6 endif", "o7 if [#1 GT 4]", "o5 break", "o7 endif", "G0 X#1", "o5 endwhile", "G0 X99")
    assert out == [1, 3, 4, 99]


def test_return_value(run):
    assert xs(run, "o8 sub", "o8 return [2 * #1]", "G0 X99", "o8 endsub", "o8 call [21]",
              "G0 X#<_value>") == [42]


def test_recursion_depth_and_endless_loops_are_reported():
    assert "deeper than" in error_of("o9 sub", "o9 call", "o9 endsub", "o9 call").message
    assert "endless loop" in error_of("o1 while [1]", "o1 endwhile", max_blocks=500).message
    # a condition that reads a parameter is not known to hold forever: the block budget stops it
    assert "endless loop" in error_of("#1 = 1", "o1 while [#1]", "o1 endwhile", max_blocks=500).message


@pytest.mark.parametrize("lines, line", [
    (("o1 while [1]", "G1 X1 F100", "G1 X0", "o1 endwhile"), 1),
    (("G0 X0", "o1 do", "G1 X1 F100", "o2 if [1]", "G1 X0", "o2 endif", "o1 while [2]", "M2"), 7),
    (("o1 while [1]", "o2 while [1]", "o2 break", "o2 endwhile", "o1 endwhile"), 1),  # o2's break leaves o2 only
])
def test_a_constant_loop_nothing_leaves_is_refused_at_once(lines, line):
    """Not after the motion budget (10 M segments, minutes of interpreting): at its first pass."""
    e = error_of(*lines)
    assert e.line == line and "endless loop" in e.message and "constant" in e.message


def test_a_constant_loop_left_by_break_or_program_end_runs(run):
    brk = ("#1 = 0", "o1 while [1]", "#1 = [#1 + 1]", "G0 X#1", "o2 if [#1 GE 3]", "o1 break", "o2 endif",
           "o1 endwhile", "G0 X9")
    assert xs(run, *brk) == [1, 2, 3, 9]
    end = ("#1 = 0", "o1 do", "#1 = [#1 + 1]", "G0 X#1", "o2 if [#1 GE 2]", "M2", "o2 endif", "o1 while [1]")
    assert xs(run, *end) == [1, 2]
    sub = ("o9 sub", "#100 = [#100 + 1]", "o8 if [#100 GE 2]", "M30", "o8 endif", "o9 endsub",
           "#100 = 0", "G0 X0", "o1 while [1]", "G91 G0 X1", "o9 call", "o1 endwhile")
    assert xs(run, *sub) == [1, 2]  # (a call may end the program: not refused)


@pytest.mark.parametrize("lines, line, per_pass, total", [
    (("G0 X0", "G91", "o1 repeat [1000000000]", "G1 X0.001 F100", "o1 endrepeat"), 3, 1, 1_000_000_000),
    (("G0 X0", "o7 repeat [40000]", "G1 X1 F100", "G2 X0 I-0.5", "(MSG, pass)", "o7 endrepeat"), 2, 2, 80_000),
])
def test_a_repeat_past_the_motion_budget_is_refused_at_once(lines, line, per_pass, total):
    """A repeat whose passes all do the same (no parameter set, no O-word inside) is refused
    after two passes when the passes left would go past the budget, not when it is reached.
    (G0 X0 from X0 makes no segment: the passes make them all.)"""
    e = error_of(*lines, max_segments=50_000)
    assert e.line == line and "repeat would make" in e.message, e.message
    assert f"{total:,} toolpath segments ({per_pass:,} in each" in e.message


def test_a_repeat_within_the_budget_or_unlike_passes_runs_to_it(run):
    # at the budget exactly: it runs
    import gcode

    text = "G0 X1\nG91\no1 repeat [99]\nG1 X0.001 F100\no1 endrepeat\n"
    assert len(gcode.parse(text, options=gcode.ParseOptions(max_segments=100)).toolpath) == 100
    # passes that set a parameter may differ: the budget itself stops them, at the line that reached it
    e = error_of("#1 = 0", "o1 repeat [1000]", "#1 = [#1 + 1]", "G1 X#1 F100", "o1 endrepeat", max_segments=50)
    assert "made more than 50 toolpath segments" in e.message and e.line == 2
    # a break may leave it: not predicted either
    e = error_of("o1 repeat [1000]", "G1 X1 F100", "G1 X0", "o2 if [#5400 LT 0]", "o1 break", "o2 endif",
                 "o1 endrepeat", max_segments=50)
    assert "made more than 50 toolpath segments" in e.message


@pytest.mark.parametrize("lines, total", [
    # #1 is 3 after the third pass, 3 segments made: 99,997 passes more of one segment each
    (("#1 = 0", "o1 while [#1 LT 100000]", "#1 = [#1 + 1]", "G1 X[#1 * 0.001] F100", "o1 endwhile"), 100_000),
    # down by 0.5 from 10 while above 0: 20 passes (x 10, 9.5, ... 0.5 when tested)
    (("#1 = 10", "o1 while [#1 GT 0]", "#1 = [#1 - 0.5]", "G1 X#1 F100", "o1 endwhile"), 20),
    # LE, a named counter: 0, 0.25, ... 50 tested true, 201 passes of three segments (but the
    # first pass's G1 X0, from X0, makes none)
    (("#<i> = 0", "o1 while [#<i> LE 50]", "G1 X#<i> F100", "G0 Y1", "G0 Y0", "#<i> = [#<i> + 0.25]",
      "o1 endwhile"), 3 * 201 - 1),
])
def test_a_counted_while_loop_past_the_budget_is_refused_at_once(run, lines, total):
    """``while [#1 LT n]`` whose passes make the same segments and step #1 alike: the passes left
    are foretold after three, at the while line; with the budget at the total it runs them all."""
    e = error_of(*lines, max_segments=total - 1)
    assert e.line == 2 and f"while loop would make about {total:,} toolpath segments" in e.message, e.message
    assert len(run(*lines, max_segments=total).toolpath) == total


def test_loops_not_counted_run_to_the_budget():
    # a step that grows, an if inside, a do loop: not foretold, the budget stops them where it is reached
    for lines in (("#1 = 1", "o1 while [#1 LT 1000000]", "#1 = [#1 * 1.01 + 1]", "G1 X#1 F100", "o1 endwhile"),
                  ("#1 = 0", "o1 while [#1 LT 1000000]", "#1 = [#1 + 1]", "o2 if [#1 GT 0]", "G1 X#1 F100",
                   "o2 endif", "o1 endwhile"),
                  ("#1 = 0", "o1 do", "#1 = [#1 + 1]", "G1 X#1 F100", "o1 while [#1 LT 1000000]")):
        e = error_of(*lines, max_segments=50)
        assert "made more than 50 toolpath segments" in e.message, (lines, e.message)


@pytest.mark.parametrize("lines, line, text", [
    (("o1 if [1]", "o2 endif"), 2, "does not match"),
    (("o1 if [1]",), 1, "never closed"),
    (("o1 while [1]", "o1 endif"), 2, "does not match"),
    (("o1 break",), 1, "not inside"),
    (("o1 return",), 1, "not inside subroutine"),
    (("o<missing> call",), 1, "not defined in this file"),
    (("o1 sub", "o2 sub", "o2 endsub", "o1 endsub"), 2, "inside another"),
    (("o1 frobnicate",), 1, "unknown O-word keyword"),
    (("o1 if",), 1, "needs one [condition]"),
])
def test_structure_errors(lines, line, text):
    e = error_of(*lines)
    assert e.line == line and text in e.message


def test_sub_defined_after_its_call(run):
    assert xs(run, "o1 call [4]", "M2", "o1 sub", "G0 X#1", "o1 endsub") == [4]


def test_o_words_after_comments_and_line_numbers(run):
    """The lexer reads a line without its comments, so ``(note) o1 if`` is an O-word line: the
    scan for control lines sees it too (it had left the flow unbuilt: an AttributeError)."""
    assert xs(run, "N10 (x) o1 if [1]", "G0 X1", "(y)o1 endif", "G0 X2") == [1, 2]
    assert xs(run, "(c1)(c2) o2 sub", "G0 X#1", "o2 endsub", "(z) o2 call [3]") == [3]
    e = error_of("(MSG,hi)o1 endwhile")
    assert e.line == 1 and "does not match an open o1 while" in e.message


@pytest.mark.parametrize("pick", [0, 1, 2998, 2999, 3000])
def test_a_long_elseif_chain_takes_its_true_branch(run, pick):
    """3,000 branches (a generated program's lookup table) run as LinuxCNC's: the first true one,
    else the else; each false elseif once went one Python call deeper (RecursionError)."""
    lines = [f"#1 = {pick}", "o1 if [#1 EQ 0]", "G0 X1000"]
    for i in range(1, 3000):
        lines += [f"o1 elseif [#1 EQ {i}]", f"G0 X{i}"]
    lines += ["o1 else", "G0 X-1", "o1 endif"]
    assert xs(run, *lines) == [1000 if pick == 0 else -1 if pick >= 3000 else pick]
