"""Time-optimal path parametrisation (TOPP-RA via toppra): the lower bound and the `toppra` method.

The joint path between two stops (corners, dwells, start, end) is a cubic
spline q(s) through the via points over tool-path length s; toppra finds the
fastest ṡ(s) under joint velocity and acceleration bounds and the programmed
feed as a path-speed bound (an extra coordinate equal to s with the feed as
its velocity limit).  Without a jerk bound this is a lower bound on every
jerk-limited trajectory along the same path (Pham & Pham 2018, TOPP-RA).
"""
from __future__ import annotations

import importlib
import logging
import sys
import types
from dataclasses import dataclass

import numpy as np

from ik.jointpath import JointLimits, JointPath
from planner import reachability
from planner.path_spline import path_positions

#: Stand-in bound (m/s) for rapids, whose speed only the joints limit.
UNBOUNDED = 1e6
#: Grid points per via-point interval (toppra enforces constraints only at grid points),
#: on intervals longer than DENSE (m); dense CAM output's shorter ones are their own grid.
GRID_PER_INTERVAL = 2
DENSE = 1e-3
#: Via points closer than this (m) share a grid point (the first past each GRID_STEP of path): on
#: dense CAM output a grid point per via point made the bound cost as much as the plan, for a
#: bound no tighter in any digit a report shows.
GRID_STEP = 5e-4
#: Halvings of the first and last interval of each stretch (see _grid).
STOP_REFINEMENT = 12
#: (scale of the path parameter, grid refined near stops) tried in turn on each stretch.
RETRIES = ((1.0, True), (1.0, False), (1e3, True), (1e3, False))


@dataclass(frozen=True)
class ToppPiece:
    """One stop-to-stop stretch: its via-point range and the toppra trajectory over it."""

    first: int
    last: int
    trajectory: object  # toppra's interpolator, callable at times in [0, duration]
    duration: float


def stop_to_stop(jp: JointPath) -> list[tuple[int, int]]:
    """Index ranges [first, last] between points where the path stops (speed 0)."""
    stops = np.flatnonzero((jp.via.speed == 0) | (jp.via.dwell > 0))
    stops = np.union1d(stops, [0, len(jp) - 1])
    return [(int(a), int(b)) for a, b in zip(stops[:-1], stops[1:]) if b > a]


def _path_parameter(jp: JointPath, first: int, last: int, s_all: np.ndarray | None = None) -> np.ndarray:
    """The plan's path parameter (planner.path_spline.path_positions) on via points first..last, from 0."""
    s = path_positions(jp) if s_all is None else s_all
    return s[first:last + 1] - s[first]


def _grid(s: np.ndarray, feed: np.ndarray, unit: float = 1.0) -> np.ndarray:
    """The uniform grid (:func:`_uniform_grid`), refined geometrically around both stops and
    every change of feed.

    Where the speed must change quickly (ṡ ~ √s off a stop, or a step in the
    feed bound) a uniform grid resolves it badly; the halving points make the
    parametrisation converge there.  ``unit``: metres per unit of ``s``.
    """
    step = np.diff(s)
    uniform = _uniform_grid(s, unit)
    h = 2.0 ** -np.arange(1, STOP_REFINEMENT + 1)
    change = np.flatnonzero(feed[1:-1] != feed[2:]) + 1  # feed of the move after point k differs
    extra = [s[0] + step[0] * h, s[-1] - step[-1] * h]
    for k in change:
        extra += [s[k] - step[k - 1] * h, s[k] + step[k] * h]
    return np.unique(np.concatenate([uniform] + extra))


class _Deferred(types.ModuleType):
    """Stands in for a module in ``sys.modules`` until one of its attributes is used; then
    imports the module itself and hands out its attributes."""

    def __getattr__(self, name):
        if sys.modules.get(self.__name__) is self:
            del sys.modules[self.__name__]
        return getattr(importlib.import_module(self.__name__), name)


def import_toppra():
    """``import toppra``, with the matplotlib.pyplot it imports only for its plotting helpers
    (which nothing here calls) deferred to its first use: pyplot is three quarters of toppra's
    import time, paid in every process that computes a bound."""
    if "toppra" not in sys.modules and "matplotlib.pyplot" not in sys.modules:
        sys.modules["matplotlib.pyplot"] = _Deferred("matplotlib.pyplot")
    import toppra

    return toppra


def _stretches(jp: JointPath):
    """(first, last, via indices, path parameter from 0, feed with UNBOUNDED for none) of every
    stop-to-stop stretch, via points closer than 1e-12 m to the one before dropped; stretches of
    fewer than two points left out."""
    s_all = path_positions(jp)
    for first, last in stop_to_stop(jp):
        s = _path_parameter(jp, first, last, s_all)
        keep = np.concatenate([[True], np.diff(s) > 1e-12])
        s, idx = s[keep], np.arange(first, last + 1)[keep]
        if s.size < 2:
            continue
        feed = jp.via.feed[idx]
        yield first, last, idx, s, np.where(np.isfinite(feed) & (feed > 0), feed, UNBOUNDED)


def topp_pieces(jp: JointPath, limits: JointLimits, fallback: bool = False,
                straight: bool = False) -> list[ToppPiece]:
    """toppra on every stop-to-stop stretch of ``jp``; where toppra fails on a stretch, raises
    ValueError, or with ``fallback`` gives it no trajectory and the time at its highest allowed speed.
    With ``straight``, a stretch of one via interval (a straight joint-space chord: the spline
    through two points) gets its duration in closed form and no trajectory (:func:`_straight_time`)."""
    toppra = import_toppra()
    import toppra.algorithm as algo
    import toppra.constraint as constraint

    logging.getLogger("toppra").setLevel(logging.ERROR)  # its numerical warnings become our ValueError
    vlim = np.vstack([np.column_stack([-limits.velocity, limits.velocity]), [[-UNBOUNDED, UNBOUNDED]]])
    alim = np.vstack([np.column_stack([-limits.acceleration, limits.acceleration]), [[-UNBOUNDED, UNBOUNDED]]])
    # the joint constraints are the same on every stretch (and stateless): built once, as toppra
    # formats their limits into a description string on construction
    velocity = constraint.JointVelocityConstraint(vlim)
    acceleration = constraint.JointAccelerationConstraint(alim)
    pieces = []
    for first, last, idx, s, feed in _stretches(jp):
        if straight and s.size == 2:
            pieces.append(ToppPiece(first, last, None, _straight_time(jp.q[idx], s, feed, limits)))
            continue
        waypoints = np.column_stack([jp.q[idx], s])
        bc = "not-a-knot" if s.size > 3 else "natural"
        traj = None
        # toppra's seidel LP solver is numerically fragile (toppra issue #14): on a stretch of a few
        # µm it may find no controllable set with the grid refined near the stops, or at one scale
        # of the path parameter, and succeed with another; the parametrisation does not depend on either
        for scale, refined in RETRIES:
            u = s * scale
            path = toppra.SplineInterpolator(u, waypoints, bc_type=bc)
            cons = [velocity, _feed_constraint(u, feed), acceleration]
            grid = _grid(u, feed, scale) if refined else _uniform_grid(u, scale)
            inst = algo.TOPPRA(cons, path, gridpoints=grid, parametrizer="ParametrizeConstAccel")
            with np.errstate(divide="ignore", invalid="ignore"):
                traj = inst.compute_trajectory(0.0, 0.0)
            if traj is not None and np.isfinite(traj.duration):
                break
            traj = None  # no parametrisation, or one that never arrives (a zero speed inside)
        if traj is not None:
            pieces.append(ToppPiece(first, last, traj, float(traj.duration)))
        elif fallback:
            pieces.append(ToppPiece(first, last, None, _speed_bound(jp.q[idx], s, feed, limits.velocity)))
        else:
            raise ValueError(f"toppra found no feasible parametrisation between via points {first} and {last}")
    return pieces


def _straight_time(q: np.ndarray, s: np.ndarray, feed: np.ndarray, limits: JointLimits) -> float:
    """Time-optimal rest-to-rest time along one straight joint-space chord under constant velocity
    and acceleration bounds (what toppra finds there, without its grid): the path speed is capped
    by the feed and each joint's v/|dq/ds|, the path acceleration by a/|dq/ds|; bang-coast-bang,
    T = L/v + v/a when L ≥ v²/a, else 2·√(L/a)."""
    L = float(s[-1] - s[0])
    slope = np.abs(q[1] - q[0]) / L
    with np.errstate(divide="ignore"):
        v = min(float(feed[1]), float(np.min(np.where(slope > 0, limits.velocity / slope, np.inf))))
        a = float(np.min(np.where(slope > 0, limits.acceleration / slope, np.inf)))
    if not np.isfinite(a):
        return L / v
    return L / v + v / a if L >= v * v / a else 2.0 * float(np.sqrt(L / a))


def _uniform_grid(s: np.ndarray, unit: float = 1.0) -> np.ndarray:
    """GRID_PER_INTERVAL points per via interval longer than DENSE, and of the shorter ones' via
    points the first past every GRID_STEP of path (``unit``: metres per unit of ``s``)."""
    step = np.diff(s)
    frac = np.arange(1, GRID_PER_INTERVAL) / GRID_PER_INTERVAL
    inside = (s[:-1, None] + step[:, None] * frac[None, :])[step > DENSE * unit].ravel()
    mark = np.floor(s / (GRID_STEP * unit))
    thinned = s[np.concatenate([[True], mark[1:] != mark[:-1]])]
    return np.unique(np.concatenate([thinned, inside, s[-1:]]))


def _speed_bound(q: np.ndarray, s: np.ndarray, feed: np.ndarray, vmax: np.ndarray) -> float:
    """A lower bound on the time of a stretch toppra could not parametrise: its length at the
    highest speed allowed anywhere on it (the feed, and each joint's velocity over its chord slope)."""
    ds = np.diff(s)
    slope = np.abs(np.diff(q, axis=0)) / ds[:, None]
    with np.errstate(divide="ignore"):
        joint_cap = np.where(slope > 0, vmax / slope, np.inf).min(axis=1)
    cap = np.minimum(feed[1:], joint_cap)
    return float(s[-1] / cap.max()) if np.isfinite(cap.max()) and cap.max() > 0 else 0.0


def _feed_constraint(s: np.ndarray, feed: np.ndarray):
    """The programmed feed as a bound on the path speed: on the path's last coordinate (s itself),
    ṡ² ≤ (F / |ds/ds|)² at every grid point, with F the feed of the move the point is on.
    (toppra's varying velocity constraint asks a Python callback per grid point.)"""
    from toppra.constraint.linear_constraint import LinearConstraint

    class FeedConstraint(LinearConstraint):
        def __init__(self):
            super().__init__()
            self.dof = -1  # any path: only its last coordinate is read
            self._format_string = "    Programmed feed\n"

        def compute_constraint_params(self, path, gridpoints):
            k = np.clip(np.searchsorted(s, gridpoints, side="left"), 1, s.size - 1)
            rate = np.abs(path(gridpoints, 1)[:, -1])
            upper = np.divide(feed[k] ** 2, rate ** 2, out=np.full(rate.shape, UNBOUNDED ** 2), where=rate > 0)
            return None, None, None, None, None, None, np.column_stack([np.zeros_like(upper), upper])

    return FeedConstraint()


def topp_bound(jp: JointPath, limits: JointLimits) -> float:
    """Cycle time (s) of the velocity/acceleration time-optimal parametrisation plus the dwells.

    Each stop-to-stop stretch is what toppra finds on it (:func:`topp_pieces`: the same spline,
    grid and constraints) computed by :mod:`planner.reachability`, all stretches at once; a
    stretch of one via interval in closed form (:func:`_straight_time`); one with no
    parametrisation on any grid of RETRIES counts as its length at its highest allowed speed
    (:func:`_speed_bound`, still a bound)."""
    times, todo = [], []
    for first, last, idx, s, feed in _stretches(jp):
        if s.size == 2:
            times.append(_straight_time(jp.q[idx], s, feed, limits))
        else:
            todo.append((len(times), idx, s, feed))
            times.append(None)
    for scale, refined in RETRIES:
        if not todo:
            break
        found = _reachability_times(jp, limits, todo, scale, refined)
        for (k, *_), t in zip(todo, found):
            if np.isfinite(t):
                times[k] = float(t)
        todo = [item for item, t in zip(todo, found) if not np.isfinite(t)]
    for k, idx, s, feed in todo:
        times[k] = _speed_bound(jp.q[idx], s, feed, limits.velocity)
    return float(sum(times) + np.sum(jp.via.dwell))


def _reachability_times(jp: JointPath, limits: JointLimits, todo, scale: float, refined: bool) -> np.ndarray:
    """TOPP-RA (planner.reachability) on the stretches ``todo`` [(_, via indices, s, feed)], on the
    path and grid toppra gets in :func:`topp_pieces`: the cubic spline through (q, s) over
    u = s·scale (not-a-knot, natural on three points), the feed as a bound on x; nan where none."""
    us, ps, grids, pieces, caps = [], [], [], [], []
    offset = 0
    for _, idx, s, feed in todo:
        u = s * scale
        grid = _grid(u, feed, scale) if refined else _uniform_grid(u, scale)
        k = np.searchsorted(u, grid, side="right") - 1
        pieces.append(offset + np.clip(k, 0, u.size - 2))
        caps.append(feed[np.clip(np.searchsorted(u, grid, side="left"), 1, u.size - 1)])  # the move a point is on
        us.append(u)
        ps.append(np.column_stack([jp.q[idx], s]))
        grids.append(grid)
        offset += u.size
    u, grid = np.concatenate(us), np.concatenate(grids)
    ends = np.cumsum([g.size for g in us]) - 1
    via_last = np.zeros(u.size, bool)
    via_last[ends] = True
    p = np.concatenate(ps)
    m = reachability.spline_slopes(u, p, via_last, np.array([g.size <= 3 for g in us]))
    q1, q2 = reachability.spline_derivatives(u, p, m, np.concatenate(pieces), grid)
    feed = np.concatenate(caps)
    rate = np.abs(q1[:, -1])
    cap = np.divide(feed ** 2, rate ** 2, out=np.full(rate.shape, UNBOUNDED ** 2), where=rate > 0)
    last = np.zeros(grid.size, bool)
    last[np.cumsum([g.size for g in grids]) - 1] = True
    vmax = np.append(limits.velocity, UNBOUNDED)
    amax = np.append(limits.acceleration, UNBOUNDED)
    st = reachability.stages(grid, last, q1, q2, vmax, amax, cap)
    h = reachability.controllable(st)
    x, feasible = reachability.forward(st, h)
    return reachability.durations(st, x, feasible)


def toppra_plan(jp: JointPath, limits: JointLimits, knot_rate: float = 200.0):
    """The ``toppra`` method: the time-optimal vel/acc parametrisation itself as the trajectory.

    Each stop-to-stop stretch's toppra trajectory is sampled (q, q̇, q̈) at every
    via arrival and at ``knot_rate`` Hz and joined by quintics.  toppra bounds
    no jerk, so the report shows what jerk this costs.  Returns the trajectory
    and the via arrival times.
    """
    from planner.hermite import hermite
    from planner.trajectory import Trajectory

    n = limits.velocity.size
    times = np.zeros(len(jp))
    parts, t0 = [], 0.0
    s_all = path_positions(jp)
    for piece in topp_pieces(jp, limits):
        tr, T = piece.trajectory, piece.duration
        grid = np.linspace(0.0, T, max(2, int(np.ceil(T * knot_rate)) + 1))
        s_grid = tr(grid)[:, n]
        s_via = _path_parameter(jp, piece.first, piece.last, s_all)
        t_via = np.interp(s_via, s_grid, grid)
        t_via[0], t_via[-1] = 0.0, T
        knots = np.union1d(grid, t_via)
        knots = knots[np.concatenate([[True], np.diff(knots) > 1e-9])]
        q, qd, qdd = (tr(knots, k)[:, :n] for k in range(3))
        line = jp.via.line[np.clip(piece.first + np.searchsorted(t_via, knots), piece.first, piece.last)]
        times[piece.first:piece.last + 1] = t0 + t_via
        part = hermite(knots, q, qd, qdd, jp.joint_names, line)
        parts.append(part)
        t0 += T + jp.via.dwell[piece.last]
        if jp.via.dwell[piece.last] > 0:
            parts.append(_hold(jp.q[piece.last], jp.via.dwell[piece.last], jp))
    if not parts:
        return _hold(jp.q[0], float(np.sum(jp.via.dwell)), jp), times
    return Trajectory.concatenate(parts), times


def _hold(q, duration, jp):
    from planner.trajectory import Trajectory

    c = np.zeros((1, 6, q.size))
    c[0, 0] = q
    return Trajectory(np.array([0.0, duration]), c, jp.joint_names, jp.via.line[:1])
