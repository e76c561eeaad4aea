"""Look-ahead: per-interval bounds with their reasons, and jerk-aware junction speeds (ruckig as oracle)."""
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from planner.lookahead import (CURVATURE, JOINT_VELOCITY, PROGRAMMED, interval_bounds, junction_speeds,
                               planning_units, reachable)


def test_caps_and_reasons():
    slope = np.array([[1.0, 0.5], [1.0, 0.0], [0.2, 0.0]])
    curv = np.array([[0.0, 0.0], [0.0, 0.0], [50.0, 10.0]])
    curv3 = np.zeros((3, 2))
    prog = np.array([0.02, 0.002, 1.0])
    ib = interval_bounds(slope, curv, curv3, curv3, curv3, prog, vmax=np.array([1.0, 0.004]), amax=np.array([2.0, 2.0]),
                         jmax=np.array([1e6, 1e6]))
    # interval 0: joint 1 at half the path rate, limit 0.004 → ṡ ≤ 0.008 (below the feed)
    assert ib.V[0] == pytest.approx(0.008) and ib.reason[0] == JOINT_VELOCITY and ib.joint[0] == 1
    # interval 1: the programmed feed binds
    assert ib.V[1] == pytest.approx(0.002) and ib.reason[1] == PROGRAMMED and ib.joint[1] == -1
    # interval 2: q''·ṡ² ≤ half of 2 on joint 0 → ṡ ≤ sqrt(1/50)
    assert ib.V[2] == pytest.approx(np.sqrt(1 / 50)) and ib.reason[2] == CURVATURE and ib.joint[2] == 0
    # on a straight interval the whole acceleration bound goes to the path: A = amax/|q'|
    assert ib.A[1] == pytest.approx(2.0)


def test_units_split_where_caps_change():
    from planner.lookahead import IntervalBounds
    row = np.array([0, 0, 0, 0, 1, 1, 1])
    V = np.array([0.02, 0.02, 0.001, 0.021, 0.02, 0.02, 0.02])
    A = np.array([1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.2])
    ib = IntervalBounds(V, A, np.full(7, 10.0), np.zeros(7, int), np.zeros(7, int))
    assert list(planning_units(row, ib)) == [0, 0, 1, 2, 3, 3, 4]


def ruckig_distance(v0, v1, A, J):
    """Distance covered by ruckig's time-optimal velocity change v0 → v1 (velocity interface)."""
    from ruckig import ControlInterface, InputParameter, Ruckig, Trajectory
    inp = InputParameter(1)
    inp.control_interface = ControlInterface.Velocity
    inp.current_position, inp.current_velocity, inp.current_acceleration = [0.0], [v0], [0.0]
    inp.target_velocity, inp.target_acceleration = [v1], [0.0]
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = [10.0], [A], [J]
    tr = Trajectory(1)
    Ruckig(1).calculate(inp, tr)
    return tr.at_time(tr.duration)[0][0]


@settings(max_examples=40, deadline=None)
@given(st.floats(0, 0.05), st.floats(1e-4, 0.05), st.floats(0.2, 5), st.floats(5, 100))
def test_reachable_speed_is_exactly_what_ruckig_can_do(v0, L, A, J):
    v1 = reachable(v0, L, A, J)
    assert v1 >= v0
    assert ruckig_distance(v0, v1, A, J) == pytest.approx(L, rel=1e-6, abs=1e-12)


def test_junction_speeds_stop_and_respect_limits():
    L = np.full(10, 1e-3)
    limit = np.full(11, 1.0); limit[[0, -1]] = 0.0
    v = junction_speeds(limit, L, np.full(10, 2.0), np.full(10, 50.0))
    assert v[0] == 0 and v[-1] == 0 and np.all(v[1:-1] < 1.0)
    for u in range(10):  # every unit can change between its end speeds in its length
        assert ruckig_distance(min(v[u], v[u + 1]), max(v[u], v[u + 1]), 2.0, 50.0) <= L[u] * (1 + 1e-9)


def test_units_run_across_joinable_row_changes_only():
    from planner.lookahead import IntervalBounds
    row = np.array([0, 1, 2, 3, 4, 5, 6])
    V = np.array([0.02, 0.02, 0.02, 0.001, 0.02, 0.02, 0.02])
    ib = IntervalBounds(V, np.ones(7), np.full(7, 10.0), np.zeros(7, int), np.zeros(7, int))
    joinable = np.array([True, True, True, True, False, True])
    # the cap change at interval 3 still splits; the row change at junction 4 is not joinable
    assert list(planning_units(row, ib, joinable)) == [0, 0, 0, 1, 2, 3, 3]
    assert list(planning_units(row, ib)) == [0, 1, 2, 3, 4, 5, 6]


def test_interval_bounds_in_chunks_are_the_bounds_in_one_pass(monkeypatch):
    # every interval's bounds are its own: chunks of 7 give the one pass's bits and types
    from planner import lookahead

    rng = np.random.default_rng(21)
    k, n = 100, 3
    mags = [np.abs(rng.normal(size=(k, n))) * 10.0 ** rng.integers(-3, 3, (k, n)) for _ in range(5)]
    mags[0][rng.random((k, n)) < 0.1] = 0.0  # joints that do not move on an interval
    programmed = np.where(rng.random(k) < 0.2, np.inf, rng.uniform(0.01, 0.1, k))
    args = (*mags, programmed, np.full(n, 1.0), np.full(n, 10.0), np.full(n, 100.0))
    whole = lookahead.interval_bounds(*args)
    monkeypatch.setattr(lookahead, "BOUNDS_CHUNK", 7)
    parts = lookahead.interval_bounds(*args)
    for name in ("V", "A", "J", "reason", "joint"):
        a, b = getattr(whole, name), getattr(parts, name)
        assert a.dtype == b.dtype and a.tobytes() == b.tobytes(), name
    assert set(whole.reason.tolist()) >= {0, 1}  # the programmed feed and a joint limit both bind somewhere
