"""Closed-form solves run in blocks: the result and the errors do not depend on the block size."""
from __future__ import annotations

import re

import numpy as np
import pytest

import ik
import ik.machine
from ikcheck import line_path, rotary_words, via_points


def wrist_crossing(m, k=41):
    q = np.tile(m.home, (k, 1))
    q[:, 4] = np.linspace(0.3, -0.3, k)
    q[:, 3] += np.linspace(0.0, 0.2, k)
    T = m.tool_pose(q)
    return via_points(T[:, :3, 3], rotary=rotary_words(T[:, :3, :3], m.spec.tool_orientation), line=np.arange(1, k + 1))


@pytest.mark.parametrize("block", [1, 2, 7, 20, 21])
def test_blocks_give_the_same_path_and_the_same_errors(monkeypatch, block):
    m = ik.load_machine("ur5")
    pts = np.vstack([line_path([0, 0, 0], [0.12, 0.03, 0.02], 20), line_path([0.12, 0.03, 0.02], [0.0, 0.12, 0.0], 20)])
    t = np.gradient(pts, axis=0)
    t /= np.linalg.norm(t, axis=1, keepdims=True)
    whole = m.solve(via_points(pts, tangent=t))
    with pytest.raises(ik.IKError) as whole_err:
        m.solve(wrist_crossing(m))
    monkeypatch.setattr(ik.machine, "BLOCK", block)
    part = m.solve(via_points(pts, tangent=t))
    np.testing.assert_array_equal(part.q, whole.q)
    np.testing.assert_array_equal(part.dq_ds, whole.dq_ds)
    np.testing.assert_array_equal(part.sigma_min, whole.sigma_min)
    with pytest.raises(ik.IKError) as part_err:  # the jump at the singularity, whichever block it straddles
        m.solve(wrist_crossing(m))
    assert part_err.value.line == whole_err.value.line
    # the same sentence; the singular value at the singular point is 0 up to rounding, which may differ
    number = re.compile(r"at these points ([0-9.e+-]+)")
    a, b = str(part_err.value), str(whole_err.value)
    assert number.sub("", a) == number.sub("", b)
    assert float(number.search(a).group(1)) < 1e-12 and float(number.search(b).group(1)) < 1e-12
