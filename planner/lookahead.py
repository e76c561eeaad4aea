"""Path speed at the via points: the programmed speed, capped by joint limits and look-ahead.

The path parameter s is tool-path length; at via point i the joints move along
dq/ds_i (from the IK stage), so a path speed ṡ gives θ̇ = ṡ · dq/ds.  The speed
at every via point is capped by the programmed speed and by the joint velocity
limits, then a backward and a forward pass (grbl/Klipper's v² ≤ v_next² + 2·a·d,
here with the path acceleration that no joint's acceleration limit forbids)
makes every change of speed reachable within its segment.
"""
from __future__ import annotations

import numpy as np

#: Share of each joint's acceleration bound the look-ahead may spend on path
#: acceleration; the rest is left for curvature (dq/ds changing) and jerk.
ACCEL_SHARE = 0.5


def via_speeds(q: np.ndarray, dq_ds: np.ndarray, speed: np.ndarray, ds: np.ndarray,
               vmax: np.ndarray, amax: np.ndarray) -> np.ndarray:
    """Path speed ṡ at each via point, 0 at stops.

    q, dq_ds: (m, n); speed: (m,) programmed speed (inf: as fast as allowed);
    ds: (m-1,) path length of each segment; vmax, amax: (n,) joint bounds.
    """
    m = q.shape[0]
    if m < 2:
        return np.zeros(m)
    d = np.abs(dq_ds)
    with np.errstate(divide="ignore"):
        joint_cap = np.min(np.where(d > 0, vmax / d, np.inf), axis=1)
    v = np.fmin(speed, joint_cap)
    v = np.where(np.isfinite(v), v, 0.0)  # no direction known: stop
    slope = segment_slopes(q, dq_ds, ds)
    with np.errstate(divide="ignore"):
        acc = np.min(np.where(slope > 0, ACCEL_SHARE * amax / slope, np.inf), axis=1)
    two_ad = 2.0 * np.where(np.isfinite(acc), acc, 0.0) * ds
    v2 = v * v
    for i in range(m - 2, -1, -1):  # backward: able to slow down for what comes
        v2[i] = min(v2[i], v2[i + 1] + two_ad[i])
    for i in range(1, m):  # forward: able to speed up from what came
        v2[i] = min(v2[i], v2[i - 1] + two_ad[i - 1])
    return np.sqrt(v2)


def segment_slopes(q: np.ndarray, dq_ds: np.ndarray, ds: np.ndarray) -> np.ndarray:
    """(m-1, n) steepest |dq/ds| of each joint along each segment: both ends and the chord."""
    d = np.abs(dq_ds)
    chord = np.divide(np.abs(np.diff(q, axis=0)), ds[:, None],
                      out=np.zeros((q.shape[0] - 1, q.shape[1])), where=ds[:, None] > 0)
    return np.maximum(np.maximum(d[:-1], d[1:]), chord)
