"""Machine.jacobian (TCP, G-code frame) against finite differences of Machine.tool_pose, every machine."""
from __future__ import annotations

import numpy as np
import pytest

import ik


@pytest.mark.parametrize("name", ik.builtin_machines())
def test_jacobian_at_an_offset_tcp_matches_finite_differences(name):
    m = ik.load_machine(name, tool="0.01,-0.02,0.05,0.1,0.2,0.3")
    rng = np.random.default_rng(11)
    lo, hi = m.limits.position.T
    lo, hi = np.maximum(lo, -3.0), np.minimum(hi, 3.0)
    h = 1e-6
    for q in rng.uniform(lo, hi, (4, len(lo))):
        J = m.jacobian(q)
        T0 = m.tool_pose(q)[0]
        for j in range(len(q)):
            e = np.zeros(len(q))
            e[j] = h
            Tp, Tm = m.tool_pose(q + e)[0], m.tool_pose(q - e)[0]
            dR = (Tp[:3, :3] - Tm[:3, :3]) / (2 * h) @ T0[:3, :3].T
            np.testing.assert_allclose(J[:3, j], (Tp[:3, 3] - Tm[:3, 3]) / (2 * h), atol=1e-8)
            np.testing.assert_allclose(J[3:, j], [dR[2, 1], dR[0, 2], dR[1, 0]], atol=1e-8)
