"""Look-ahead path speeds: caps by joint velocity, curvature and reachability, with reasons."""
import numpy as np
import pytest

from planner.lookahead import CURVATURE, JOINT_VELOCITY, LOOKAHEAD, via_speeds


def line(m, ds):
    q = np.zeros((m, 2)); q[:, 0] = ds * np.arange(m)
    d = np.tile([1.0, 0.0], (m, 1))
    return q, d, np.full(m - 1, ds)


def test_joint_velocity_cap_names_the_joint():
    q, d, ds = line(50, 1e-3)
    d[:, 1] = 0.5  # joint 1 moves half as fast as the path, limit 0.004 → ṡ ≤ 0.008
    q[:, 1] = 0.5 * q[:, 0]
    prog = np.full(50, 0.02); prog[0] = prog[-1] = 0
    sp = via_speeds(q, d, prog, ds, vmax=np.array([1.0, 0.004]), amax=np.array([100.0, 100.0]))
    assert sp.speed[25] == pytest.approx(0.008)
    assert sp.reason[25] == JOINT_VELOCITY and sp.joint[25] == 1


def test_lookahead_is_v_squared_rule_with_the_reserved_share():
    q, d, ds = line(101, 1e-3)
    prog = np.full(101, 10.0); prog[0] = prog[-1] = 0
    sp = via_speeds(q, d, prog, ds, vmax=np.array([10.0, 10.0]), amax=np.array([2.0, 2.0]))
    k = np.arange(101)
    expected = np.sqrt(2 * 1.0 * 1e-3 * np.minimum(k, 100 - k))  # path acceleration = 0.5 · 2
    assert np.allclose(sp.speed, expected)
    assert sp.reason[50] == LOOKAHEAD


def test_curvature_cap_on_a_circle():
    r, m = 0.01, 721
    phi = np.linspace(0, 2 * np.pi, m)
    q = np.column_stack([r * np.sin(phi), -r * np.cos(phi)])   # starts at the bottom moving +x
    d = np.column_stack([np.cos(phi), np.sin(phi)])
    ds = np.full(m - 1, r * (phi[1] - phi[0]))
    prog = np.full(m, 1.0)
    sp = via_speeds(q, d, prog, ds, vmax=np.array([10.0, 10.0]), amax=np.array([2.0, 2.0]))
    # at φ = π/2 the tangent is +y and d²q/ds² = (-1/r, 0): ṡ ≤ sqrt(0.5 · 2 · r)
    i = (m - 1) // 4
    assert sp.speed[i] == pytest.approx(np.sqrt(r), rel=1e-3)
    assert sp.reason[i] == CURVATURE and sp.joint[i] == 0
