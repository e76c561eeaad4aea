"""Exact piecewise polynomials from motion phases, and stacking of single joints.

A profile built from phases of constant jerk (double S) or constant acceleration
(LFPB, trapezoid) is integrated here in closed form: every phase becomes one cubic
piece q + v t + a t^2/2 + j t^3/6.  Position and velocity are continuous; the
acceleration may restart at each phase (trapezoids jump in acceleration).
"""
from __future__ import annotations

import math

import numpy as np

from planner.trajectory import Trajectory


def phases_to_trajectory(q0: float, v0: float, durations, jerks, accelerations=None,
                         t0: float = 0.0, sign: float = 1.0) -> Trajectory:
    """One cubic piece per phase of positive duration.

    ``jerks[i]`` is the jerk of phase i; ``accelerations[i]`` (None: continuous from 0)
    its starting acceleration.  ``sign`` mirrors the motion about q0 (profiles are
    computed for q1 >= q0 and flipped, Biagiotti & Melchiorri 2008 eq. 3.31).
    """
    durations = [max(float(d), 0.0) for d in durations]  # plain floats: a profile has few phases
    short = 1e-13 * (1 + sum(durations))  # rounding-length phases are integrated, not kept
    rows, breaks = [], [t0]
    q, v, a = 0.0, sign * v0, 0.0
    for i, (d, j) in enumerate(zip(durations, jerks)):
        if accelerations is not None:
            a = accelerations[i]
        if d > short:
            rows.append((q, v, a / 2.0, j / 6.0))
            breaks.append(breaks[-1] + d)
        q, v, a = (q + v * d + a * d * d / 2.0 + j * d ** 3 / 6.0,
                   v + a * d + j * d * d / 2.0, a + j * d)
    if not rows:  # a motion of zero duration: one constant piece of length zero
        rows, breaks = [(0.0, sign * v0, 0.0, 0.0)], [t0, t0]
    c = sign * np.array(rows)
    c[:, 0] += q0
    return Trajectory(np.array(breaks), c[:, :, None])


def stack(trajectories: list[Trajectory], names=None) -> Trajectory:
    """Put single-joint trajectories side by side on the union of their breakpoints.

    All must start at the same time; a joint that ends earlier holds its final
    position (its last piece is continued as a constant).
    """
    t0 = trajectories[0].start_time
    end = max(tr.breaks[-1] for tr in trajectories)
    breaks = np.unique(np.concatenate([tr.breaks for tr in trajectories] + [[end]]))
    # breakpoints within rounding of each other are one (joints planned to end together)
    tol = 1e-12 * (1 + np.abs(breaks).max())
    keep = np.concatenate([[True], np.diff(breaks) > tol])
    breaks = breaks[keep]
    breaks[-1] = end
    K = max(tr.coeffs.shape[1] for tr in trajectories)
    if breaks.size == 1:
        breaks = np.array([t0, t0])
    start, mid = breaks[:-1], 0.5 * (breaks[:-1] + breaks[1:])
    binom = [[math.comb(m, k) for k in range(K)] for m in range(K)]
    cols = []
    for tr in trajectories:
        if tr.breaks[0] != t0:
            raise ValueError("stacked trajectories must start at the same time")
        # the piece holding each new piece's middle, Taylor-shifted to the new start:
        # c'_k = sum_m C(m, k) c_m tau^(m-k)
        idx = tr.piece_index(mid)
        tau = (start - tr.breaks[idx])[:, None]
        c = tr.coeffs[idx]
        col = np.zeros((start.size, K, tr.n_joints))
        for k in range(c.shape[1]):
            for m in range(c.shape[1] - 1, k - 1, -1):
                col[:, k] = col[:, k] * tau + binom[m][k] * c[:, m]
        held = mid > tr.breaks[-1] + tol
        if np.any(held):
            col[held] = 0.0
            col[held, 0, :] = tr.evaluate(tr.breaks[-1], 0)[0]
        cols.append(col)
    names = tuple(names) if names else tuple(n for tr in trajectories for n in tr.joint_names)
    if len(set(names)) != len(names):
        names = ()
    return Trajectory(breaks, np.concatenate(cols, axis=2), names)
