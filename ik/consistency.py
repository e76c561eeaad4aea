"""Configuration consistency along a program: continuous angles, position limits, joint jumps.

The IK branch is fixed once (from the home pose or a named config) and kept; these checks say
where, and why, a program cannot be followed on it: a joint that leaves its limits (and whether
a 2 pi wrap or another branch would have helped), or a jump between consecutive via points
that the path's tool motion does not explain (a flip through a singularity).
"""
from __future__ import annotations

import numpy as np

from ik.errors import PointError
from ik.jointpath import JointLimits

TWO_PI = 2.0 * np.pi
#: A joint step no larger than this (rad or m) is never a jump, whatever the tool motion explains.
JUMP_FLOOR = 0.05


def unwrap(q: np.ndarray, revolute: np.ndarray, seed: np.ndarray, limits: JointLimits) -> np.ndarray:
    """Revolute columns made continuous along the path.

    The first point takes the 2 pi multiple inside the position limits nearest ``seed`` (the
    nearest one at all if none is inside); the rest follow without jumps larger than pi.
    """
    q = np.array(q, dtype=float)
    if q.size == 0 or not revolute.any():
        return q
    r = q[:, revolute]
    lo, hi = limits.position[revolute, 0], limits.position[revolute, 1]
    turns = np.arange(-3, 4)[:, None]
    cand = r[0] + TWO_PI * turns  # (7, j)
    inside = (cand >= lo - 1e-9) & (cand <= hi + 1e-9)
    cost = np.abs(cand - seed[revolute]) + np.where(inside, 0.0, 1e3)
    r[0] = cand[np.argmin(cost, axis=0), np.arange(r.shape[1])]
    step = np.diff(r, axis=0)
    step -= TWO_PI * np.round(step / TWO_PI)
    continuous = r[0] + np.cumsum(step, axis=0)
    r[1:] += TWO_PI * np.round((continuous - r[1:]) / TWO_PI)  # whole turns only: values stay exact
    q[:, revolute] = r
    return q


def outside_limits(q: np.ndarray, limits: JointLimits, slack: float = 1e-9) -> np.ndarray:
    """(k,) bool: some joint outside its position limits (by more than ``slack``)."""
    lo, hi = limits.position[:, 0], limits.position[:, 1]
    return np.any((q < lo - slack) | (q > hi + slack), axis=1)


def limit_message(q_i: np.ndarray, limits: JointLimits, names, revolute: np.ndarray) -> str:
    """A sentence for the first joint outside its limits at one via point."""
    lo, hi = limits.position[:, 0], limits.position[:, 1]
    j = int(np.flatnonzero((q_i < lo - 1e-9) | (q_i > hi + 1e-9))[0])
    v = q_i[j]
    text = f"joint {names[j]} would be at {v:.6g}, outside its position limits [{lo[j]:.6g}, {hi[j]:.6g}]"
    if revolute[j]:
        shifted = v - TWO_PI * np.round((v - 0.5 * (lo[j] + hi[j])) / TWO_PI)
        if lo[j] <= shifted <= hi[j]:
            text += f"; it must wrap by {v - shifted:+.6g} rad to {shifted:.6g}, which a continuous path cannot do"
    return text


def check_limits(q: np.ndarray, limits: JointLimits, names, revolute: np.ndarray) -> None:
    """PointError at the first via point with a joint outside its position limits."""
    bad = outside_limits(q, limits)
    if bad.any():
        i = int(np.argmax(bad))
        raise PointError(i, limit_message(q[i], limits, names, revolute))


def may_jump(q: np.ndarray, floor: float = JUMP_FLOOR) -> bool:
    """Whether :func:`check_jumps` could find a jump in q (k, n): only a joint step beyond ``floor``
    can be one (its bound is ``floor`` plus a multiple of a magnitude), so a path without one
    needs no predicted steps at all."""
    return len(q) > 1 and bool(np.any(np.abs(np.diff(q, axis=0)) > floor))


def check_jumps(q: np.ndarray, predicted: np.ndarray, sigma_min: np.ndarray, names,
                factor: float = 3.0, floor: float = JUMP_FLOOR) -> None:
    """PointError where a joint moves much more than the tool motion explains.

    ``predicted`` (k-1, n) is the first-order joint step J⁺Δx of each step (the larger of the
    two ends); a joint step beyond ``factor`` times it plus ``floor`` is a jump: the branch
    kept from home flips there, which happens where the path crosses a singularity.
    """
    if len(q) < 2:
        return
    dq = np.abs(np.diff(q, axis=0))
    bound = factor * np.abs(predicted) + floor
    bad = dq > bound
    if bad.any():
        i, j = (int(x) for x in np.argwhere(bad)[0])
        raise PointError(i + 1, f"joint {names[j]} jumps by {dq[i, j]:.4g} between consecutive via points "
                                f"where the tool motion explains {abs(predicted[i, j]):.3g}: the path crosses a "
                                f"singularity here (smallest singular value of the Jacobian at these points "
                                f"{sigma_min[i:i + 2].min():.3g}), and its IK branch would have to flip")
