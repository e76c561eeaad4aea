"""Kinematic limits of exact polynomial pieces, checked piece by piece without a time grid.

Each piece's r-th derivative (r = 0..3) is evaluated at the fixed NODES of
planner.poly (both ends included, so both sides of every breakpoint are
seen) and, on every piece that could reach a limit or exceed the largest value
seen so far (the nodes' Lebesgue bound), at the exact instants where it is
extreme.  So the peaks are exact, and no piece that can reach a limit is skipped.  A run of
consecutive pieces over one limit is one violation: its peak, and the first
instant over the limit, found on a fine grid of the run's first piece.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planner.folds import fold_argmax, fold_max, fold_min
from planner.poly import LEBESGUE, NODES, derivative_in_u, roots_in_unit_interval
from planner.trajectory import Trajectory

#: A value is over its limit when it exceeds limit·(1 + REL_TOL) + ABS_TOL.
REL_TOL = 1e-6
ABS_TOL = 1e-9
#: Pieces handled at once (bounds memory on long programs).
CHUNK = 8192
#: Samples of a violation's first piece that locate its first instant over the limit.
ONSET_SAMPLES = 257


def over_limit(x: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Where x is outside [lo, hi] by more than the tolerances (lo, hi broadcast over x's last axis)."""
    return (x > hi * (1 + np.sign(hi) * REL_TOL) + ABS_TOL) | (x < lo * (1 - np.sign(lo) * REL_TOL) - ABS_TOL)


def _over_at_nodes(x: np.ndarray, x_max: np.ndarray, x_min: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """over_limit(x, lo, hi).any(axis=1) for x (p, nodes, n) from its node maxima and minima
    (p, n): some node is over the upper bound iff the largest is, under the lower iff the
    smallest is.  (A nan among the nodes, which the comparisons skip, takes the nodes themselves.)"""
    if np.isnan(x_max).any():
        return over_limit(x, lo, hi).any(axis=1)
    return (x_max > hi * (1 + np.sign(hi) * REL_TOL) + ABS_TOL) | (x_min < lo * (1 - np.sign(lo) * REL_TOL) - ABS_TOL)


@dataclass(frozen=True)
class Run:
    """Consecutive pieces over one limit of one joint."""

    joint: int
    time: float   # first instant over the limit
    value: float  # the peak of the run (signed)
    piece: int    # the piece holding ``time``


@dataclass(frozen=True)
class OrderCheck:
    """One derivative order: per joint the peak of the ratio (2|x - mid| / span for positions,
    |x| / limit otherwise), the runs over the limits, and how many values were checked."""

    peak: np.ndarray
    runs: list[Run]
    checked: int
    #: (P, n) the derivative at each piece's end (u = 1, a node), for the breakpoints' jumps
    end: np.ndarray | None = None


def check_order(traj: Trajectory, r: int, lo: np.ndarray, hi: np.ndarray) -> OrderCheck:
    """The r-th derivative of every piece against [lo, hi] (n,) (infinite or nan: unchecked)."""
    n = traj.n_joints
    known = np.isfinite(lo) & np.isfinite(hi)
    with np.errstate(invalid="ignore"):        # (an unbounded joint, as a spindle: -inf + inf)
        centre = np.where(known, 0.5 * (lo + hi), 0.0)
        half = np.where(known, 0.5 * (hi - lo), np.inf)
    scale = np.where(known & (half > 0), half if r == 0 else np.maximum(np.abs(lo), np.abs(hi)), np.nan)
    T = np.diff(traj.breaks)
    P, K = traj.coeffs.shape[:2]
    if r >= K:
        return OrderCheck(np.where(known, 0.0, np.nan), [], 0)
    peak_dev = np.zeros(n)           # largest |x - centre| (r = 0) or |x| seen
    worst = np.full((P, n), -np.inf)  # per piece: largest such value, for the runs' peaks
    worst_x = np.zeros((P, n))
    over = np.zeros((P, n), bool)
    end = np.empty((P, n))
    checked = 0
    powers = NODES[:, None] ** np.arange(K - r)[None, :]
    for a in range(0, P, CHUNK):
        b = min(a + CHUNK, P)
        d = derivative_in_u(traj.coeffs[a:b], T[a:b], r)           # (p, K - r, n) in u = τ/T
        x = np.matmul(powers, d)                                   # (p, nodes, n)
        checked += x.shape[0] * x.shape[1]
        end[a:b] = x[:, -1]  # (NODES ends at 1)
        dev = np.abs(x - centre)  # (centre is 0 but for positions)
        # (over the few nodes by folds of whole slices: numpy reduces a short middle axis one
        # tiny row at a time; the same values and indices, planner.folds)
        arg = fold_argmax(dev, axis=1)[:, None]
        node_max = np.take_along_axis(dev, arg, 1)[:, 0]  # (p, n) the largest deviation at the nodes
        worst[a:b] = node_max
        worst_x[a:b] = np.take_along_axis(x, arg, 1)[:, 0]
        x_max, x_min = fold_max(x, axis=1), fold_min(x, axis=1)
        over[a:b] = _over_at_nodes(x, x_max, x_min, lo, hi)
        if K - r - 1 >= 2:  # the derivative can be extreme inside the piece
            # pieces that could reach a limit, or pass the largest value seen so far (so the peak is exact)
            seen = np.fmax(peak_dev, node_max.max(axis=0))
            level = np.where(known, np.minimum(half * (1 - 1e-9), seen), np.inf)
            reach = (_bound(x, centre, node_max, x_max, x_min) > level if K - 1 - r <= NODES.size - 1
                     else np.ones((b - a, n), bool))
            piece, joint = np.nonzero(reach)
            if piece.size:
                e = d[piece, 1:, joint] * np.arange(1, K - r)[None, :]
                u = roots_in_unit_interval(e)
                xr = np.einsum("rk,rmk->rm", d[piece, :, joint], np.nan_to_num(u)[:, :, None] ** np.arange(K - r))
                xr = np.where(np.isfinite(u), xr, np.nan)
                checked += int(np.isfinite(u).sum())
                devr = np.abs(xr - centre[joint][:, None]) if r == 0 else np.abs(xr)
                devr = np.where(np.isnan(devr), -np.inf, devr)
                best = devr.argmax(axis=1)
                better = devr[np.arange(best.size), best] > worst[a + piece, joint]
                worst[a + piece[better], joint[better]] = devr[better, best[better]]
                worst_x[a + piece[better], joint[better]] = xr[better, best[better]]
                with np.errstate(invalid="ignore"):
                    over_r = over_limit(xr, lo[joint][:, None], hi[joint][:, None]).any(axis=1)
                over[a + piece[over_r], joint[over_r]] = True
        peak_dev = np.fmax(peak_dev, worst[a:b].max(axis=0, initial=0.0))
    over &= known[None, :]
    peak = np.where(known, peak_dev / scale, np.nan)
    return OrderCheck(peak, _runs(traj, r, over, worst, worst_x, lo, hi), checked, end)


def _bound(x: np.ndarray, centre: np.ndarray, node_max: np.ndarray, x_max: np.ndarray | None = None,
           x_min: np.ndarray | None = None) -> np.ndarray:
    """(p, n) upper bound of |x(u) - centre| over each piece from its values x (p, nodes, n) and
    their largest deviation ``node_max`` = max |x - centre|: Λ · node_max, or |x(0) - centre| +
    Λ · max |x - x(0)| (the same bound on the piece's change, much tighter where it changes
    little, as positions over a short piece).

    max |x - x(0)| is max(x_max - x(0), x(0) - x_min) from the node maxima and minima when given:
    rounding is monotone and odd, so the largest rounded difference is the rounded difference of
    the largest, the same number (and a nan among the nodes is a nan either way)."""
    start = x[:, 0]
    if x_max is None:
        change = np.abs(x - start[:, None]).max(axis=1)
    else:
        change = np.maximum(x_max - start, start - x_min)
    return np.minimum(LEBESGUE * node_max, np.abs(start - centre) + LEBESGUE * change)


def _runs(traj, r, over, worst, worst_x, lo, hi) -> list[Run]:
    """Runs of consecutive over pieces per joint, each with its peak and first instant over."""
    runs = []
    for j in np.flatnonzero(over.any(axis=0)):
        idx = np.flatnonzero(over[:, j])
        cut = np.flatnonzero(np.diff(idx) > 1)
        for s, e in zip(np.concatenate([[0], cut + 1]), np.concatenate([cut, [idx.size - 1]])):
            pieces = idx[s:e + 1]
            k = pieces[np.argmax(worst[pieces, j])]
            runs.append((j, int(pieces[0]), float(worst_x[k, j])))
    if not runs:
        return []
    j = np.array([x[0] for x in runs])
    p = np.array([x[1] for x in runs])
    onset = _onsets(traj, r, p, j, lo[j], hi[j])
    return [Run(int(jj), float(t), v, int(pp)) for (jj, pp, v), t in zip(runs, onset)]


def _onsets(traj, r, piece, joint, lo, hi) -> np.ndarray:
    """First instant over the limit in each given piece: a fine grid and the piece's stationary
    instants (a narrow peak between grid points is still found)."""
    T = np.diff(traj.breaks)[piece]
    d = derivative_in_u(traj.coeffs[piece], T, r)[np.arange(piece.size), :, joint]  # (R, K - r)
    K = d.shape[1]
    u = np.linspace(0.0, 1.0, ONSET_SAMPLES)[None, :].repeat(piece.size, 0)
    if K >= 3:
        roots = roots_in_unit_interval(d[:, 1:] * np.arange(1, K)[None, :])
        u = np.sort(np.concatenate([u, np.where(np.isfinite(roots), roots, 1.0)], axis=1), axis=1)
    x = np.einsum("rk,rmk->rm", d, u[:, :, None] ** np.arange(K))
    first = over_limit(x, lo[:, None], hi[:, None]).argmax(axis=1)
    return traj.breaks[piece] + u[np.arange(piece.size), first] * T
