"""Real programs (../shared/corpus): the IK stage either solves them or names a line with a sentence."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import gcode
import ik

CORPUS = Path(__file__).resolve().parents[3] / "shared" / "corpus"
FILES = sorted(p for p in CORPUS.glob("*") if p.suffix not in (".md", ".tsv") and p.stat().st_size < 60_000) \
    if CORPUS.is_dir() else []


@pytest.mark.skipif(not FILES, reason="../shared/corpus is not here")
@pytest.mark.parametrize("path", FILES, ids=lambda p: p.name)
@pytest.mark.parametrize("machine", ["mill3", "trunnion5"])
def test_corpus_program_solves_or_names_its_line(path, machine):
    text = path.read_text(errors="replace")
    try:
        program = gcode.parse(text, str(path))
    except gcode.GCodeError:
        pytest.skip("the interpreter rejects it (its own tests judge that)")
    via = program.toolpath.discretize(1e-5)
    m = ik.load_machine(machine)
    try:
        jp = m.solve(via)
    except ik.IKError as e:
        assert 1 <= e.line <= text.count("\n") + 1
        assert any(w in str(e) for w in ("outside its position limits", "rotary", "reach"))
        return
    assert np.abs(m.tool_position(jp.q) - via.position).max() < 1e-9
