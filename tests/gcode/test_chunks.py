"""parse_chunks (bounded memory) gives the same toolpath and events as parse_file."""
import numpy as np
import pytest

import gcode

from .test_corpus import FILES, REFUSED, _options

FIELDS = ("kind", "line", "start", "end", "center", "axis", "angle", "feed", "duration",
          "tolerance", "rotary_start", "rotary_end")


def _joined(chunks):
    progs = list(chunks)
    cols = {k: np.concatenate([getattr(p.toolpath, k) for p in progs]) for k in FIELDS}
    return cols, [e for p in progs for e in p.events], progs


def _same(path, opts, chunk_lines):
    whole = gcode.parse_file(path, opts)
    cols, events, progs = _joined(gcode.parse_chunks(path, opts, chunk_lines=chunk_lines))
    for k in FIELDS:
        np.testing.assert_allclose(cols[k], getattr(whole.toolpath, k), rtol=1e-12, atol=1e-12, err_msg=k)
    assert [(e.line, e.code, e.value) for e in events] == [(e.line, e.code, e.value) for e in whole.events]
    return progs, whole


def test_chunks_of_a_generated_program(tmp_path):
    p = tmp_path / "p.nc"
    body = ["G21 G90 G64 P0.01", "G10 L2 P1 X5 R10", "G1 F600"]
    body += [f"G1 X{i % 17} Y{i % 5}" if i % 7 else f"G2 X{i % 17} Y{i % 5} R30 (arc)" for i in range(1, 400)]
    body += ["G91 G1", "X1", "M30", "G0 X99"]
    p.write_text("\n".join(body) + "\n")
    progs, whole = _same(p, gcode.ParseOptions(), 37)
    assert len(progs) == 11 and progs[3].first_line == 112
    line = int(progs[3].toolpath.line[0])
    assert progs[3].quote(line) == whole.quote(line)


def test_chunks_refuse_owords(tmp_path):
    p = tmp_path / "o.nc"
    p.write_text("G0 X1\n" * 5 + "o1 if [1]\nG0 X2\no1 endif\n")
    with pytest.raises(gcode.GCodeError) as info:
        list(gcode.parse_chunks(p, chunk_lines=3))
    assert info.value.line == 6 and "parse_file" in info.value.message


@pytest.mark.parametrize("path", [f for f in FILES if f.name not in REFUSED and "mmount" not in f.name],
                         ids=lambda p: p.name)
def test_chunks_of_corpus_programs(path):
    _same(path, _options(path, extra_mcodes=frozenset({428, 429})), 997)
