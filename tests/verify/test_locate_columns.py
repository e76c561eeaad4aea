"""locate keeps a chunk's few candidate columns for its second pass: the same matches as making them again."""
from __future__ import annotations

import numpy as np
import pytest

import nctraj
import verify.program as vp

PROGRAM = """G21 G90 G17 G64 P0.01
G0 X0 Y0 Z5
G1 Z-1 F600
G1 X20 Y0
G2 X30 Y10 I0 J10
G1 X30 Y20
G81 X10 Y20 Z-3 R2 F300
X15
G80
G0 Z5
M2
"""


@pytest.mark.parametrize("machine", ["mill3", "ur5"])
def test_kept_columns_match_as_made_again(monkeypatch, machine):
    c = nctraj.compile(PROGRAM, machine)
    tp, traj = c.program.toolpath, c.trajectory
    t = vp.sample_times(traj, 500.0)
    m = nctraj.load_machine(machine)
    q, qd = traj.states(t, (0, 1))
    n = len(m.joint_names)
    pos, vel = vp.tool_motion(m, q[:, :n], qd[:, :n])
    line = traj.line_at(t).astype(np.int64)
    kept = vp.locate(tp, pos, line, velocity=vel)
    monkeypatch.setattr(vp, "KEPT_COLUMNS", 0)
    again = vp.locate(tp, pos, line, velocity=vel)
    for a, b in zip(kept, again):
        np.testing.assert_array_equal(a, b)
    assert np.isfinite(kept[1]).all()
