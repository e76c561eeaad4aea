"""The vectorised path gives exactly the block interpreter's toolpath (or its very error)."""
import math

import numpy as np
from hypothesis import given, settings, strategies as st

import gcode
from gcode.fastpath import MIN_RUN

FIELDS = ("kind", "line", "start", "end", "center", "axis", "angle", "feed", "duration",
          "tolerance", "rotary_start", "rotary_end")

_n = st.integers(-3000, 3000).map(lambda v: f"{v / 100:g}")

PREAMBLES = st.sampled_from([
    "", "G20", "G91", "G18", "G19", "G93", "G10 L2 P1 X3 Y-2 Z1 R30", "G92 X1 Y2 A10",
    "G64 P0.02", "G61", "T1 M6 G43 H1", "G55", "G10 L2 P2 X5 R-45\nG55 G91",
])


@st.composite
def plain_line(draw):
    words = []
    if draw(st.booleans()):
        words.append(draw(st.sampled_from(["G0", "G1", "G01", "G2", "G3", "G02", "G00"])))
    for letter in draw(st.lists(st.sampled_from("XYZABCIJKRF"), unique=True, max_size=5)):
        v = draw(_n)
        words.append(f"{letter}{v.lstrip('-') if letter == 'F' else v}")
    if draw(st.integers(0, 9)) == 0:
        words.insert(0, f"N{draw(st.integers(1, 999))}")
    if draw(st.integers(0, 5)) == 0:    # comments: dropped, or a message, or malformed
        words.insert(draw(st.integers(0, len(words))),
                     draw(st.sampled_from(["(note)", "(MSG, hi)", "(x (y) z)", "(open", "()"])))
    if draw(st.integers(0, 7)) == 0:
        words.append(draw(st.sampled_from(["; done", ";(MSG,x)", ";"])))
    return draw(st.sampled_from([" ", "", "  "])).join(words)


def both(text):
    out = []
    for fast in (False, True):
        try:
            opts = gcode.ParseOptions(fast=fast, tool_table={1: (0.02, 0.006)})
            out.append(gcode.parse(text, options=opts).toolpath)
        except gcode.GCodeError as e:
            out.append(str(e))
    return out


@settings(max_examples=150, deadline=None)
@given(PREAMBLES, st.lists(plain_line(), min_size=MIN_RUN, max_size=40))
def test_fast_equals_slow(preamble, lines):
    text = "\n".join(["G1 F100", preamble, *lines]) + "\n"
    slow, fast = both(text)
    if isinstance(slow, str) or isinstance(fast, str):
        assert slow == fast
        return
    assert len(slow) == len(fast)
    for k in FIELDS:
        np.testing.assert_allclose(getattr(fast, k), getattr(slow, k), rtol=1e-9, atol=1e-12, err_msg=k)


def test_plain_arcs_take_the_fast_path_and_match():
    lines = ["G21 G17 G0 X0 Y0", "G1 F600"] + [f"G{2 + i % 2} X{2 * (i + 1)} Y0 I1 J0" for i in range(50)]
    slow, fast = both("\n".join(lines))
    np.testing.assert_allclose(fast.angle, slow.angle)
    np.testing.assert_allclose(fast.center, slow.center, atol=1e-15)
    assert len(fast) == 50          # G0 X0 Y0 from the origin moves nothing


def test_a_bad_arc_inside_a_plain_run_reports_the_block_interpreters_error():
    lines = ["G1 F100"] + [f"X{i}" for i in range(20)] + ["G2 X30 I1"] + [f"X{i}" for i in range(20)]
    slow, fast = both("\n".join(lines))
    assert isinstance(slow, str) and slow == fast and ":22:" in slow


def test_runs_across_classification_windows(monkeypatch):
    from gcode import fastpath
    monkeypatch.setattr(fastpath, "WINDOW", 16)
    lines = ["G10 L2 P1 X2 R15", "G1 F300"] + [
        f"G{2 + i % 2} X{2 * (i % 9) + 2} Y0 R{20 + i % 9}" if i % 11 == 5 else
        f"G1 X{i % 9} Y{(i * 7) % 5} Z-{i % 3}" if i % 13 else "(comment line)" for i in range(300)]
    slow, fast = both("\n".join(lines))
    assert not isinstance(slow, str)
    for k in FIELDS:
        np.testing.assert_allclose(getattr(fast, k), getattr(slow, k), rtol=1e-9, atol=1e-12, err_msg=k)


@st.composite
def r_arcs(draw):
    x = y = 0.0
    out = []
    for _ in range(draw(st.integers(MIN_RUN, 30))):
        ex, ey = float(draw(_n)), float(draw(_n))
        half = math.hypot(ex - x, ey - y) / 2
        if half < 0.01:
            continue
        r = round(half * draw(st.floats(1.01, 3.0)), 3) * draw(st.sampled_from([1, -1]))
        out.append(f"G{draw(st.sampled_from([2, 3]))} X{ex:g} Y{ey:g} R{r:g}")
        x, y = ex, ey
    return out


@settings(max_examples=60, deadline=None)
@given(st.sampled_from(["", "G20", "G10 L2 P1 X1 R20", "G18", "G19"]), r_arcs())
def test_radius_arcs_fast_equals_slow(preamble, arcs):
    slow, fast = both("\n".join(["G1 F100", preamble, *arcs]) + "\n")
    if isinstance(slow, str) or isinstance(fast, str):
        assert slow == fast
        return
    for k in FIELDS:
        np.testing.assert_allclose(getattr(fast, k), getattr(slow, k), rtol=1e-9, atol=1e-12, err_msg=k)
