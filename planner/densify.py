"""Adaptive densification: where joint-space interpolation leaves the programmed path, add via points.

Between two via points the joints follow their own polynomials, so the tool
tip (FK of the trajectory) bows away from the programmed chord.  The bow is
measured at interior times of every via segment; segments over tolerance
get their toolpath row split more finely, and the program is planned again.
"""
from __future__ import annotations

from typing import Callable

import numpy as np

from planner.trajectory import Trajectory

#: Fractions of each via segment's time at which the tool is checked.
PROBES = np.array([0.25, 0.5, 0.75])


def chord_deviation(traj: Trajectory, via_times: np.ndarray, positions: np.ndarray,
                    tool_position: Callable[[np.ndarray], np.ndarray]) -> np.ndarray:
    """(m-1,) largest distance of the tool from the chord between via points i and i+1 (m)."""
    t0, t1 = via_times[:-1], via_times[1:]
    t = (t0[:, None] + (t1 - t0)[:, None] * PROBES[None, :]).ravel()
    tip = tool_position(traj.evaluate(t)).reshape(t0.size, PROBES.size, 3)
    a, b = positions[:-1, None, :], positions[1:, None, :]
    ab = b - a
    denom = np.broadcast_to((ab * ab).sum(axis=2), tip.shape[:2])
    u = np.clip(np.divide(((tip - a) * ab).sum(axis=2), denom, out=np.zeros(tip.shape[:2]),
                          where=denom > 0), 0.0, 1.0)
    return np.linalg.norm(tip - (a + u[..., None] * ab), axis=2).max(axis=1)


def refine_steps(steps: np.ndarray, rows_over: np.ndarray) -> np.ndarray:
    """Per-row step counts with the rows over tolerance split twice as finely."""
    out = steps.copy()
    out[rows_over] *= 2
    return out
