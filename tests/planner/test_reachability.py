"""planner.reachability (TOPP-RA in numpy) against toppra, the independent oracle, on the same spline,
grid and constraints; its wave scheme against the plain sequential recursion, bit for bit; its spline
against scipy's CubicSpline, bit for bit.

Tolerance against toppra: toppra solves each stage's two-variable LP with its seidel solver, which
accepts a row as satisfied up to 1e-10 (its TINY) and tilts the objective by 1e-9·u; the projection
here is exact elimination.  Row terms are ~amax ≥ 0.5 and x ≥ ~1e-5 on these paths, so a stage's
x may move by ~1e-10 / 1e-5 relative at worst, and the duration (a sum of positive terms) no more:
1e-8 relative.  Observed: ≤ 1e-12 on the samples and the serpentine (bench/bench_topp.py).
"""
import types

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import nctraj
from ik.jointpath import JointLimits
from planner import reachability
from planner.topp import (RETRIES, UNBOUNDED, _feed_constraint, _grid, _reachability_times, _stretches,
                          _uniform_grid, import_toppra, topp_bound, topp_pieces)
from toppkit import LIMITS, straight

RTOL = 1e-8


def toppra_duration(q, s, feed, limits, refined):
    """toppra's TOPPRA + ParametrizeConstAccel on one stretch exactly as planner.topp.topp_pieces
    sets it up (scale 1), or None where it finds none."""
    toppra = import_toppra()
    import toppra.algorithm as algo
    import toppra.constraint as constraint

    vlim = np.vstack([np.column_stack([-limits.velocity, limits.velocity]), [[-UNBOUNDED, UNBOUNDED]]])
    alim = np.vstack([np.column_stack([-limits.acceleration, limits.acceleration]), [[-UNBOUNDED, UNBOUNDED]]])
    path = toppra.SplineInterpolator(s, np.column_stack([q, s]), bc_type="not-a-knot" if s.size > 3 else "natural")
    cons = [constraint.JointVelocityConstraint(vlim), _feed_constraint(s, feed),
            constraint.JointAccelerationConstraint(alim)]
    grid = _grid(s, feed) if refined else _uniform_grid(s)
    with np.errstate(divide="ignore", invalid="ignore"):
        traj = algo.TOPPRA(cons, path, gridpoints=grid, parametrizer="ParametrizeConstAccel").compute_trajectory(0, 0)
    return None if traj is None else float(traj.duration)


def toppra_bound(jp, limits):
    """The bound as it was computed before planner.reachability: toppra on every stretch."""
    return float(sum(p.duration for p in topp_pieces(jp, limits, fallback=True, straight=True))
                 + np.sum(jp.via.dwell))


@st.composite
def stretches(draw):
    """A smooth random joint path q(s) through m via points (sums of sinusoids over unevenly spaced
    path positions), random joint limits and a feed per via point (some rapid: no feed)."""
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    n, m = draw(st.integers(1, 6)), draw(st.integers(3, 60))
    steps = np.exp(rng.uniform(np.log(2e-5), np.log(3e-3), m - 1))
    s = np.concatenate([[0.0], np.cumsum(steps)])
    k = rng.uniform(0.5, 40.0, (3, n)) / max(s[-1], 1e-3)
    amp = rng.uniform(0.0, 0.05, (3, n)) * (rng.random((3, n)) < 0.8)
    q = rng.normal(0, 0.3, n) * s[:, None] + (amp * np.sin(s[:, None, None] * k + rng.uniform(0, 6, (3, n)))).sum(1)
    feeds = rng.choice([0.004, 0.02, 0.05, 0.2, np.inf], m)
    feed = np.where(np.isfinite(feeds), feeds, UNBOUNDED)
    limits = JointLimits(np.array([[-9, 9]] * n), rng.uniform(0.05, 2.0, n), rng.uniform(0.5, 20.0, n),
                         np.full(n, 50.0), np.full(n, np.nan))
    return q, s, feed, limits


@settings(max_examples=60, deadline=None)
@given(stretches(), st.booleans())
def test_the_bound_is_toppras_on_random_smooth_paths(case, refined):
    q, s, feed, limits = case
    jp = types.SimpleNamespace(q=q)
    (mine,) = _reachability_times(jp, limits, [(0, np.arange(s.size), s, feed)], 1.0, refined)
    theirs = toppra_duration(q, s, feed, limits, refined)
    if theirs is None:  # toppra's LP solver fails now and then (planner.topp.RETRIES)
        return
    if np.isfinite(theirs):
        assert mine == pytest.approx(theirs, rel=RTOL)
    else:  # a grid of one interval: rest at both its points, never arriving
        assert np.isnan(mine)


def _stages(q, s, feed, limits, refined=True):
    grid = _grid(s, feed) if refined else _uniform_grid(s)
    y = np.column_stack([q, s])
    last = np.zeros(s.size, bool)
    last[-1] = True
    m = reachability.spline_slopes(s, y, last, np.array([s.size <= 3]))
    k = np.clip(np.searchsorted(s, grid, side="right") - 1, 0, s.size - 2)
    q1, q2 = reachability.spline_derivatives(s, y, m, k, grid)
    cap = feed[np.clip(np.searchsorted(s, grid, side="left"), 1, s.size - 1)] ** 2 / q1[:, -1] ** 2
    glast = np.zeros(grid.size, bool)
    glast[-1] = True
    return reachability.stages(grid, glast, q1, q2, np.append(limits.velocity, UNBOUNDED),
                               np.append(limits.acceleration, UNBOUNDED), cap)


def _same_recursions(st_):
    h = reachability.controllable(st_)
    assert np.array_equal(h, reachability.controllable(st_, sequential=True))
    x, ok = reachability.forward(st_, h)
    xs, oks = reachability.forward(st_, h, sequential=True)
    assert np.array_equal(x, xs) and np.array_equal(ok, oks)
    return h, x


@settings(max_examples=60, deadline=None)
@given(stretches())
def test_the_waves_are_the_sequential_recursion_bit_for_bit(case):
    h, x = _same_recursions(_stages(*case))
    assert h[-1] == 0 and x[0] == 0 and np.all(x <= h)


def test_the_waves_are_the_sequential_recursion_on_a_serpentine():
    """Many stretches end to end (the stages of a compile's bound), ramps at every corner."""
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "bench"))
    from bench_cam import serpentine

    c = nctraj.compile(serpentine(3000, row_steps=300), "ur5", topp_bound=False)
    limits = nctraj.load_machine("ur5").limits
    todo = [(k, idx, s, feed) for k, (_, _, idx, s, feed) in enumerate(_stretches(c.joint_path)) if s.size > 2]
    assert len(todo) >= 5
    st_ = _stages_of(c.joint_path, limits, todo)
    h, x = _same_recursions(st_)
    assert np.count_nonzero(st_.last) == len(todo)
    # and each stretch's duration is toppra's
    mine = reachability.durations(st_, x, np.ones(x.size, bool))
    for t, (_, idx, s, feed) in zip(mine, todo):
        theirs = toppra_duration(c.joint_path.q[idx], s, feed, limits, refined=True)
        assert theirs is not None and t == pytest.approx(theirs, rel=RTOL)


def _stages_of(jp, limits, todo):
    """The stages planner.topp._reachability_times builds (its first attempt), for inspection."""
    built = {}
    real = reachability.stages

    def keep(*args):
        built["st"] = real(*args)
        return built["st"]

    reachability.stages = keep
    try:
        _reachability_times(jp, limits, todo, *RETRIES[0])
    finally:
        reachability.stages = real
    return built["st"]


@pytest.mark.parametrize("sample, machine", [("square_pocket.nc", "mill3"), ("circle.nc", "ur5"),
                                             ("engraving.nc", "mill3"), ("square_pocket.nc", "ur10")])
def test_the_samples_bounds_are_toppras(sample, machine):
    from pathlib import Path

    text = (Path(__file__).resolve().parents[2] / "samples" / sample).read_text()
    c = nctraj.compile(text, machine, topp_bound=False)
    limits = nctraj.load_machine(machine).limits
    assert topp_bound(c.joint_path, limits) == pytest.approx(toppra_bound(c.joint_path, limits), rel=RTOL)


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1), st.lists(st.integers(2, 40), min_size=1, max_size=5))
def test_the_spline_is_scipys_cubic_spline_bit_for_bit(seed, sizes):
    """q' and q'' at knots and between them equal scipy.interpolate.CubicSpline's derivatives (the
    spline toppra's SplineInterpolator builds), each stretch solved side by side with the others."""
    from scipy.interpolate import CubicSpline

    rng = np.random.default_rng(seed)
    sizes = [max(n, 4) if rng.random() < 0.7 else min(n, 3) for n in sizes]
    xs = [np.concatenate([[0.0], np.cumsum(rng.uniform(1e-6, 1e-3, n - 1))]) for n in sizes]
    ys = [rng.normal(size=(n, 3)).cumsum(0) * 1e-3 for n in sizes]
    last = np.zeros(sum(sizes), bool)
    last[np.cumsum(sizes) - 1] = True
    x, y = np.concatenate(xs), np.concatenate(ys)
    m = reachability.spline_slopes(x, y, last, np.array([n <= 3 for n in sizes]))
    offset = 0
    for xi, yi in zip(xs, ys):
        spline = CubicSpline(xi, yi, bc_type="not-a-knot" if xi.size > 3 else "natural")
        at = np.unique(np.concatenate([xi, rng.uniform(0, xi[-1], 20)]))
        k = np.clip(np.searchsorted(xi, at, side="right") - 1, 0, xi.size - 2)
        q1, q2 = reachability.spline_derivatives(x, y, m, offset + k, at)
        assert np.array_equal(q1, spline.derivative()(at))
        assert np.array_equal(q2, spline.derivative(2)(at))
        offset += xi.size


def test_a_stretch_with_no_parametrisation_that_arrives_falls_back_to_its_top_speed():
    """A joint that may not accelerate: every controllable set is {0}, the profile never leaves rest
    (an infinite duration, no bound): the stretch counts at its top speed (the feed, 0.04 m at
    20 mm/s), as planner.topp._speed_bound gives it; the other stretch is unaffected."""
    jp = straight([0.02, 0.05], [[0.04, 0, 0], [0.04, 0.03, 0]])  # a corner stop between x and y
    x_frozen = JointLimits(LIMITS.position, LIMITS.velocity, np.array([0.0, 2.0, 2.0]), LIMITS.jerk, LIMITS.torque)
    y_alone = topp_bound(straight([0.05], [[0.0, 0.03, 0]]), LIMITS)
    assert topp_bound(jp, x_frozen) == pytest.approx(0.04 / 0.02 + y_alone, rel=1e-12)
