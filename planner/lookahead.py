"""Path speed at the via points: the programmed speed, capped by joint limits and look-ahead.

The path parameter s is tool-path length; at via point i the joints move along
dq/ds_i (from the IK stage), so a path speed ṡ gives θ̇ = ṡ · dq/ds and, at
constant ṡ, θ̈ = ṡ² · d²q/ds².  The speed at every via point is capped by the
programmed speed, by the joint velocity limits and by the curvature of the
joint path against the acceleration limits; then a backward and a forward pass
(grbl/Klipper's v² ≤ v_next² + 2·a·d, here with the path acceleration that no
joint's acceleration limit forbids) makes every change of speed reachable
within its segment.  Each cap that binds is recorded with its joint, so a
report can say why the feed was lowered.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: Share of each joint's acceleration bound the look-ahead may spend on path
#: acceleration (s̈ · dq/ds); the rest is left for curvature (ṡ² · d²q/ds²) and jerk.
ACCEL_SHARE = 0.5

PROGRAMMED, JOINT_VELOCITY, CURVATURE, LOOKAHEAD = 0, 1, 2, 3
REASONS = ("programmed", "joint velocity limit", "joint acceleration limit on the curve",
           "acceleration limit: slowing for what follows")


@dataclass(frozen=True)
class SpeedPlan:
    """Path speed at each via point and what set it.

    speed: (m,) ṡ; programmed: (m,) what the program asked (inf: rapid);
    reason: (m,) PROGRAMMED | JOINT_VELOCITY | CURVATURE | LOOKAHEAD;
    joint: (m,) the joint whose limit binds (-1 where the program's speed holds).
    """

    speed: np.ndarray
    programmed: np.ndarray
    reason: np.ndarray
    joint: np.ndarray


def segment_slopes(q: np.ndarray, dq_ds: np.ndarray, ds: np.ndarray) -> np.ndarray:
    """(m-1, n) steepest |dq/ds| of each joint along each segment: both ends and the chord."""
    d = np.abs(dq_ds)
    chord = np.divide(np.abs(np.diff(q, axis=0)), ds[:, None],
                      out=np.zeros((q.shape[0] - 1, q.shape[1])), where=ds[:, None] > 0)
    return np.maximum(np.maximum(d[:-1], d[1:]), chord)


def _cap(bound: np.ndarray, rate: np.ndarray, power: float) -> tuple[np.ndarray, np.ndarray]:
    """Largest ṡ with ṡ^power · rate_j ≤ bound_j for every joint, and the binding joint."""
    with np.errstate(divide="ignore", invalid="ignore"):
        per_joint = np.where(rate > 0, (bound / rate) ** (1.0 / power), np.inf)
    return per_joint.min(axis=1), per_joint.argmin(axis=1)


def via_speeds(q: np.ndarray, dq_ds: np.ndarray, speed: np.ndarray, ds: np.ndarray,
               vmax: np.ndarray, amax: np.ndarray) -> SpeedPlan:
    """Path speed ṡ at each via point, 0 at stops.

    q, dq_ds: (m, n); speed: (m,) programmed speed (inf: as fast as allowed);
    ds: (m-1,) path length of each segment; vmax, amax: (n,) joint bounds.
    """
    m = q.shape[0]
    programmed = np.asarray(speed, float)
    reason = np.full(m, PROGRAMMED)
    joint = np.full(m, -1)
    if m < 2:
        return SpeedPlan(np.zeros(m), programmed, reason, joint)
    d = np.abs(dq_ds)
    v = programmed.copy()

    def apply(cap, which, code):
        lower = cap < v
        v[lower] = cap[lower]
        reason[lower] = code
        joint[lower] = which[lower]

    apply(*_cap(vmax[None, :], d, 1.0), JOINT_VELOCITY)
    # d²q/ds² by central differences where the path runs smoothly through the point.
    moving = np.any(dq_ds != 0, axis=1)
    curv = np.zeros_like(d)
    inner = np.flatnonzero(moving[1:-1] & moving[:-2] & moving[2:]) + 1
    span = ds[inner - 1] + ds[inner]
    ok = span > 0
    inner, span = inner[ok], span[ok]
    curv[inner] = np.abs(dq_ds[inner + 1] - dq_ds[inner - 1]) / span[:, None]
    apply(*_cap((1.0 - ACCEL_SHARE) * amax[None, :], curv, 2.0), CURVATURE)
    v = np.where(np.isfinite(v), v, 0.0)  # no direction known: stop

    slope = segment_slopes(q, dq_ds, ds)
    acc, acc_joint = _cap(ACCEL_SHARE * amax[None, :], slope, 1.0)
    two_ad = 2.0 * np.where(np.isfinite(acc), acc, 0.0) * ds
    v2 = v * v
    for i in range(m - 2, -1, -1):  # backward: able to slow down for what comes
        if v2[i + 1] + two_ad[i] < v2[i]:
            v2[i] = v2[i + 1] + two_ad[i]
            reason[i], joint[i] = LOOKAHEAD, acc_joint[i]
    for i in range(1, m):  # forward: able to speed up from what came
        if v2[i - 1] + two_ad[i - 1] < v2[i]:
            v2[i] = v2[i - 1] + two_ad[i - 1]
            reason[i], joint[i] = LOOKAHEAD, acc_joint[i - 1]
    return SpeedPlan(np.sqrt(v2), programmed, reason, joint)
