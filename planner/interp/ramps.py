"""The shortest velocity change of a jerk-limited motion, and the distance it covers.

A change of velocity by dv from and to zero acceleration under amax, jmax takes
2 sqrt(dv/jmax) (triangular acceleration, amax not reached) or dv/amax + amax/jmax
(trapezoidal), B&M 2008 eqs. 3.19/3.21.  The acceleration pulse is symmetric, so the
distance covered is the mean velocity times the duration.
"""
from __future__ import annotations

import math

import numpy as np


def ramp(dv: float, amax: float, jmax: float) -> tuple[float, float]:
    """(Tj, T) of the shortest velocity change by dv >= 0 from and to zero acceleration
    (B&M 3.19/3.21): triangular acceleration if amax is not reached, else trapezoidal."""
    dv = max(dv, 0.0)
    if dv * jmax < amax * amax:
        Tj = math.sqrt(dv / jmax)
        return Tj, 2 * Tj
    Tj = amax / jmax
    return Tj, Tj + dv / amax


def ramps(dv, amax, jmax):
    """Vectorised ``ramp``: (Tj, T) arrays."""
    dv = np.maximum(dv, 0.0)
    tri = dv * jmax < amax * amax
    tj = np.where(tri, np.sqrt(dv / jmax), amax / jmax)
    return tj, np.where(tri, 2 * tj, tj + dv / amax)


def displacement(vp, v0: float, v1: float, amax: float, jmax: float):
    """D(vp): distance covered by the shortest changes v0 -> vp -> v1 (vectorised in vp)."""
    return (v0 + vp) / 2 * ramps(np.abs(vp - v0), amax, jmax)[1] + (vp + v1) / 2 * ramps(np.abs(v1 - vp), amax, jmax)[1]


def displacement1(vp: float, v0: float, v1: float, amax: float, jmax: float) -> float:
    """Scalar D(vp)."""
    return (v0 + vp) / 2 * ramp(abs(vp - v0), amax, jmax)[1] + (vp + v1) / 2 * ramp(abs(v1 - vp), amax, jmax)[1]
