"""Path-speed bounds per planning unit and jerk-aware look-ahead of the junction speeds.

All joints follow q(s(t)), so with q' = dq/ds, q'' and q''' of the path spline
  q̇ = q'ṡ,   q̈ = q''ṡ² + q's̈,   q⃛ = q'''ṡ³ + 3q''ṡs̈ + q's⃛.
The speed cap keeps at least half of each joint's acceleration bound for q's̈
and a third of its jerk bound for q's⃛; the path acceleration and jerk bounds
then take what the curvature terms leave at that speed.  That gives every unit
(one toolpath segment) a path-speed cap V, a path acceleration bound A and a
path jerk bound J, each with the joint that sets it.  The junction speeds are
then made reachable by backward and forward passes in the manner of grbl and
Klipper, but with the jerk-limited distance needed to change speed,
D(v0, v1) = (v0 + v1)/2 · T(|v1 − v0|), instead of v² = v0² + 2aD.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from planner.folds import fold_argmin, fold_min

ACCEL_SHARE = 0.5
JERK_SHARE = 1.0 / 3.0
#: At most this share of a joint's jerk goes to the exact peak of q'''ṡ³ at the speed cap: the
#: rest is left for accelerating inside such units, so that the first plan rarely needs
#: repair (all of it makes repair rounds the rule; much less lengthens every cycle).
PEAK_SHARE = 0.85
#: Consecutive intervals whose speed caps differ by less than this factor share a unit.
UNIT_SPREAD = 1.25
#: Junctions are planned this much inside the distance that would just suffice.
DISTANCE_MARGIN = 1e-6

PROGRAMMED, JOINT_VELOCITY, CURVATURE, JERK_CURVATURE = range(4)
REASONS = ("programmed feed", "joint velocity limit", "joint acceleration limit on the curve",
           "joint jerk limit on the curve")


@dataclass(frozen=True)
class UnitBounds:
    """Per unit: speed cap V, path acceleration A and jerk J; the reason and joint setting V."""

    V: np.ndarray
    A: np.ndarray
    J: np.ndarray
    programmed: np.ndarray
    reason: np.ndarray
    joint: np.ndarray


@dataclass(frozen=True)
class IntervalBounds:
    """Per via interval: speed cap V, path acceleration A and jerk J; reason and joint setting V."""

    V: np.ndarray
    A: np.ndarray
    J: np.ndarray
    reason: np.ndarray
    joint: np.ndarray


#: Intervals bounded at once (every interval's bounds are its own; the temporaries stay cache-sized).
BOUNDS_CHUNK = 16_384


def interval_bounds(slope, curv, curv3, curv3_probe, curv3_peak, programmed, vmax, amax, jmax) -> IntervalBounds:
    """Bounds of each via interval (:func:`_interval_bounds`, which gives the formulas),
    BOUNDS_CHUNK intervals at a time: the same numbers, from cache-sized temporaries."""
    k = slope.shape[0]
    if k <= BOUNDS_CHUNK:
        return _interval_bounds(slope, curv, curv3, curv3_probe, curv3_peak, programmed, vmax, amax, jmax)
    V, A, J = np.empty(k), np.empty(k), np.empty(k)
    reason, joint = np.empty(k, np.intp), np.empty(k, np.intp)
    for a in range(0, k, BOUNDS_CHUNK):
        b = slice(a, a + BOUNDS_CHUNK)
        part = _interval_bounds(slope[b], curv[b], curv3[b], curv3_probe[b], curv3_peak[b], programmed[b],
                                vmax, amax, jmax)
        V[b], A[b], J[b], reason[b], joint[b] = part.V, part.A, part.J, part.reason, part.joint
    return IntervalBounds(V, A, J, reason, joint)


def _interval_bounds(slope, curv, curv3, curv3_probe, curv3_peak, programmed, vmax, amax, jmax) -> IntervalBounds:
    """Bounds of each via interval from its largest |q'|, |q''| per joint (k, n), its
    third derivative q''' three ways (the mean ``curv3``, the largest at the ends and
    middle ``curv3_probe``, the exact peak ``curv3_peak``) and its programmed speed
    (k,) (inf for rapids).

    The speed cap V leaves each joint at least ACCEL_SHARE of its acceleration
    for the path's own acceleration, and at least JERK_SHARE of its jerk beside
    the mean curvature term of order ṡ³; at V the exact peak of that term uses at
    most PEAK_SHARE of the jerk, so that cruising never exceeds it and the rest
    is left for accelerating.  The path acceleration A then takes what the
    curvature leaves at speed V, and is lowered so that the cross term 3q''ṡs̈
    keeps within JERK_SHARE (accelerate gently on a curve rather than crawl
    round it); the path jerk J takes what is left of the jerk bound beside the
    curvature term at the probes (the exact peak, often between them, would hold
    J down on a whole interval for an instant; the repair takes the rest).
    """
    with np.errstate(divide="ignore", invalid="ignore"):
        caps = np.stack([
            np.broadcast_to(programmed[:, None], slope.shape),
            np.where(slope > 0, vmax / slope, np.inf),
            np.where(curv > 0, np.sqrt((1 - ACCEL_SHARE) * amax / curv), np.inf),
            np.fmin(np.where(curv3 > 0, np.cbrt(JERK_SHARE * jmax / curv3), np.inf),
                    np.where(curv3_peak > 0, np.cbrt(PEAK_SHARE * jmax / curv3_peak), np.inf)),
        ])  # (4, k, n)
        per_reason = fold_min(caps, 2)
        V = fold_min(per_reason, 0)
        Vc = np.where(np.isfinite(V), V, 0.0)[:, None]
        A = fold_min(np.where(slope > 0, (amax - curv * Vc ** 2) / slope, np.inf), 1)
        A = np.maximum(A, fold_min(np.where(slope > 0, ACCEL_SHARE * amax / slope, np.inf), 1))
        A = np.minimum(A, fold_min(np.where(curv * Vc > 0, JERK_SHARE * jmax / (3 * curv * Vc), np.inf), 1))
        J = fold_min(np.where(slope > 0, (jmax - curv3_probe * Vc ** 3 - 3 * curv * Vc * A[:, None]) / slope,
                              np.inf), 1)
        J = np.maximum(J, fold_min(np.where(slope > 0, JERK_SHARE * jmax / slope, np.inf), 1))
    reason = fold_argmin(per_reason, 0)
    k = np.arange(slope.shape[0])
    joint = np.where(reason == PROGRAMMED, -1, fold_argmin(caps[reason, k], 1))
    return IntervalBounds(V, A, J, reason, joint)


def planning_units(row: np.ndarray, ib: IntervalBounds, joinable: np.ndarray | None = None) -> np.ndarray:
    """Unit of each via interval: runs of one toolpath row whose speed cap, path
    acceleration and path jerk each stay within a factor UNIT_SPREAD, so that one
    tight spot does not hold back a whole segment.

    ``joinable`` (one per junction of two intervals) marks row changes a unit may run
    across: smooth junctions inside dense CAM output, where a unit per 80 µm move would
    restart the jerk-limited profile from zero path acceleration at every move."""
    new = row[1:] != row[:-1]
    if joinable is not None:
        new &= ~joinable
    for x in (ib.V, ib.A, ib.J):
        band = np.floor(np.log(np.clip(x, 1e-12, 1e12)) / np.log(UNIT_SPREAD))
        new |= band[1:] != band[:-1]
    return np.concatenate([[0], np.cumsum(new)])


def unit_bounds(ib: IntervalBounds, programmed: np.ndarray, unit: np.ndarray, n_units: int) -> UnitBounds:
    """The tightest interval bounds of each unit, with the reason and joint of its speed cap."""
    V = np.full(n_units, np.inf)
    np.minimum.at(V, unit, ib.V)
    A = np.full(n_units, np.inf)
    np.minimum.at(A, unit, ib.A)
    J = np.full(n_units, np.inf)
    np.minimum.at(J, unit, ib.J)
    prog = np.full(n_units, np.inf)
    np.minimum.at(prog, unit, programmed)
    first = np.full(n_units, -1)
    hit = np.flatnonzero(ib.V == V[unit])[::-1]
    first[unit[hit]] = hit  # the first interval that sets each unit's cap
    ok = first >= 0
    reason = np.full(n_units, PROGRAMMED)
    joint = np.full(n_units, -1)
    reason[ok], joint[ok] = ib.reason[first[ok]], ib.joint[first[ok]]
    return UnitBounds(V, A, J, prog, reason, joint)


def change_time(dv: float, A: float, J: float) -> float:
    """Shortest time to change speed by dv from and to zero path acceleration."""
    if dv <= 0:
        return 0.0
    if dv * J <= A * A:
        return 2.0 * math.sqrt(dv / J)
    return dv / A + A / J


def reachable(v0: float, L: float, A: float, J: float) -> float:
    """Highest speed reachable from v0 within distance L (closed form of D(v0, v) = L)."""
    if L <= 0 or A <= 0 or J <= 0:
        return v0
    if not math.isfinite(J):
        return math.sqrt(v0 * v0 + 2.0 * A * L) if math.isfinite(A) else math.inf
    if not math.isfinite(A):
        A = 1e300 ** 0.25  # jerk alone limits
    # small change (A not reached): x³ + 2·v0·x − L·√J = 0 with x = √Δv (Cardano, one real root)
    p, q = 2.0 * v0, -L * math.sqrt(J)
    r = math.sqrt(q * q / 4.0 + p ** 3 / 27.0)
    x = math.copysign(abs(-q / 2 + r) ** (1 / 3), -q / 2 + r) + math.copysign(abs(-q / 2 - r) ** (1 / 3), -q / 2 - r)
    dv = x * x
    if dv * J > A * A:  # A reached: (v0 + Δv/2)(Δv/A + A/J) = L
        b = v0 / A + A / (2.0 * J)
        dv = A * (-b + math.sqrt(b * b - 2.0 * (v0 * A / J - L) / A))
    for _ in range(2):  # Newton on D(Δv) = L polishes the cancellation in the closed forms
        if dv <= 0:
            break
        T = change_time(dv, A, J)
        dT = 1.0 / math.sqrt(dv * J) if dv * J <= A * A else 1.0 / A
        dv -= ((v0 + 0.5 * dv) * T - L) / (0.5 * T + (v0 + 0.5 * dv) * dT)
    return v0 + max(dv, 0.0)


def junction_speeds(limit: np.ndarray, L: np.ndarray, A: np.ndarray, J: np.ndarray) -> np.ndarray:
    """Speeds at the u+1 unit junctions, each at most ``limit``, such that every unit can
    change from its start to its end speed within its length."""
    v = np.array(limit, float).tolist()
    Lm, A, J = (L * (1.0 - DISTANCE_MARGIN)).tolist(), np.asarray(A).tolist(), np.asarray(J).tolist()
    for u in range(len(Lm) - 1, -1, -1):  # backward: able to slow down for what comes
        if v[u] > v[u + 1]:  # (a unit never needs room to keep or gain speed going backwards)
            r = reachable(v[u + 1], Lm[u], A[u], J[u])
            if r < v[u]:
                v[u] = r
    for u in range(len(Lm)):  # forward: able to speed up from what came
        if v[u + 1] > v[u]:
            r = reachable(v[u], Lm[u], A[u], J[u])
            if r < v[u + 1]:
                v[u + 1] = r
    return np.asarray(v)
