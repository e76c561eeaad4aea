"""The block interpreter's general path against a straightforward reference: a program with
O-word loops, subroutines, parameters and expressions gives, bit for bit, the toolpath, events
and spindle log of its unrolled twin (every value computed in Python, the control flow resolved,
tests/gcode/interp_programs.py), run as straight-line blocks.  Plus the per-block shortcuts the
general path takes (kept constant blocks, the reused spindle state, the modal copy) against the
plain computations they replace."""
from __future__ import annotations

import math
from dataclasses import fields
from unittest import mock

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import gcode
from gcode.lathe import Lathe
from gcode.modal import ModalState
from gcode.spindle import SpindleState

from .interp_programs import TOOLS, program

COLUMNS = ("kind", "start", "end", "center", "axis", "angle", "rotary_start", "rotary_end",
           "feed", "duration", "tolerance", "tool", "identity", "spline")


def _plain_mark_spindle(self, s, off, **changes):
    """Lathe._mark_spindle by its definition: build the state of the block's moves, log it."""
    self.spindle_rec.set(self._next_row(), self._spindle_state(s, off, **changes))


def _same(looped: str, flat: str, **kw) -> int:
    """Assert the two programs give the same output except for line numbers; rows compared.
    The twin runs with the spindle state built afresh at every block (no reuse)."""
    a = gcode.parse(looped, options=gcode.ParseOptions(**kw))
    with mock.patch.object(Lathe, "_mark_spindle", _plain_mark_spindle):
        b = gcode.parse(flat, options=gcode.ParseOptions(fast=False, **kw))
    ta, tb = a.toolpath, b.toolpath
    for name in COLUMNS:
        x, y = getattr(ta, name), getattr(tb, name)
        assert x.dtype == y.dtype and x.shape == y.shape and x.tobytes() == y.tobytes(), name
    assert [(e.code, e.value, e.text, e.segment) for e in a.events] == \
        [(e.code, e.value, e.text, e.segment) for e in b.events]
    if tb.spindle is None:
        assert ta.spindle is None
    else:
        assert ta.spindle.rows.tolist() == tb.spindle.rows.tolist()
        assert [s.key() for s in ta.spindle.states] == [s.key() for s in tb.spindle.states]
        assert all(repr(p) == repr(q) for p, q in zip(ta.spindle.states, tb.spindle.states))
    assert (a.end_code, a.uses_rotary) == (b.end_code, b.uses_rotary)
    assert [(n["code"], n["text"]) for n in a.notes()] == [(n["code"], n["text"]) for n in b.notes()]
    return len(ta.kind)


@pytest.mark.parametrize("seed", range(120))
def test_generated_program_matches_its_unrolled_twin(seed):
    looped, flat = program(seed)
    assert "o" in looped and looped != flat
    _same(looped, flat, tool_table=TOOLS)


def test_the_campaign_moves():
    """The generated programs are not trivial: together they make many rows of every kind."""
    kinds = np.concatenate([gcode.parse(program(s)[0], options=gcode.ParseOptions(tool_table=TOOLS))
                            .toolpath.kind for s in range(40)])
    assert len(kinds) > 500 and set(np.unique(kinds)) >= {0, 1, 2, 3}


def test_while_loop_matches_straight_lines():
    n = 300
    looped = f"#1=0\no100 while [#1 lt {n}]\nG91 G1 X0.001 F100\n#1=[#1+1]\no100 endwhile\nM2\n"
    flat = "G91 G1 X0.001 F100\n" * n + "M2\n"
    assert _same(looped, flat) == n


@pytest.mark.parametrize("body,flat_body", [
    # a constant block run under modes that change between its runs: G7 halves X, G43.1 takes Z
    ("o1 if [#2 EQ 0]\nG7\no1 else\nG8\no1 endif\nG1 X4 Z1\nG43.1 Z0.5\nG1 X1\nG49\n",
     ["G7\nG1 X4 Z1\nG43.1 Z0.5\nG1 X1\nG49\n", "G8\nG1 X4 Z1\nG43.1 Z0.5\nG1 X1\nG49\n"]),
    # the spindle state reused while its inputs hold, rebuilt when they change, G96 from offsets
    ("o1 if [#2 EQ 0]\nM3 S500\no1 else\nG96 S100 D2000\nG92 X1\no1 endif\nG1 X2 Z-1\nG1 X1\nS700\nG1 X1.5\n"
     "G97 M4 S800\nG92.1\nG1 X3\nG1 F0.1 X3.2\nG95\nG1 Z-2\nG94 F200\nM19 R30\nG0 X0\nM19 R30 P1\nG0 X0.5\nM5\n",
     ["M3 S500\nG1 X2 Z-1\nG1 X1\nS700\nG1 X1.5\nG97 M4 S800\nG92.1\nG1 X3\nG1 F0.1 X3.2\nG95\nG1 Z-2\nG94 F200\n"
      "M19 R30\nG0 X0\nM19 R30 P1\nG0 X0.5\nM5\n",
      "G96 S100 D2000\nG92 X1\nG1 X2 Z-1\nG1 X1\nS700\nG1 X1.5\nG97 M4 S800\nG92.1\nG1 X3\nG1 F0.1 X3.2\nG95\nG1 Z-2\n"
      "G94 F200\nM19 R30\nG0 X0\nM19 R30 P1\nG0 X0.5\nM5\n"]),
    # a synchronised move logs its own state: the next move logs the free one again
    ("o1 if [#2 EQ 0]\nM3 S300\no1 else\nM3 S400\no1 endif\nG0 X1 Z0\nG33 Z-1 K0.1\nG0 X2\nG0 Z0\n",
     ["M3 S300\nG0 X1 Z0\nG33 Z-1 K0.1\nG0 X2\nG0 Z0\n", "M3 S400\nG0 X1 Z0\nG33 Z-1 K0.1\nG0 X2\nG0 Z0\n"]),
])
def test_kept_blocks_under_changing_modes(body, flat_body):
    head = "G18 G21 G90 G94 F200\n"
    looped = head + "#1=0\no9 while [#1 LT 6]\n#2=[#1 MOD 2]\n" + body + "#1=[#1+1]\no9 endwhile\nM2\n"
    flat = head + "".join(flat_body[k % 2] for k in range(6)) + "M2\n"
    assert _same(looped, flat) >= 12


_FLOATS = st.one_of(st.floats(allow_nan=True), st.sampled_from([0.0, -0.0, math.nan, 1.0]))


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(st.integers(-1, 1), _FLOATS, _FLOATS, _FLOATS, _FLOATS, _FLOATS,
                          st.integers(0, 2), _FLOATS, st.integers(0, 2), st.integers(-1, 3)),
                min_size=2, max_size=2))
def test_spindle_key_is_the_fields_with_nan_as_none(vals):
    """SpindleState.key and == against the plain definition: every field, nan read as None."""
    a, b = (SpindleState(*v) for v in vals)

    def ref(s):
        return tuple(None if isinstance(v, float) and math.isnan(v) else v
                     for v in (getattr(s, f.name) for f in fields(SpindleState)))

    assert a.key() == ref(a) and b.key() == ref(b)
    assert (a == b) == (ref(a) == ref(b)) and a == a and a == SpindleState(*vals[0])


def test_modal_copy_copies_every_slot():
    s = ModalState(10, 0.001)
    marks = {k: object() for k in ModalState.__slots__}
    for k, v in marks.items():
        setattr(s, k, v)
    c = s.copy()
    assert c is not s and all(getattr(c, k) is marks[k] for k in ModalState.__slots__)
    c.motion = 0
    assert s.motion is marks["motion"]
