"""Adaptive densification: where joint-space interpolation leaves the programmed path, add via points.

Between two via points the joints follow their own polynomials, so the tool
tip (FK of the trajectory) bows away from the programmed chord.  The bow is
measured at interior times of every via segment as the distance from the
programmed line or arc; rows over their tolerance get split more finely, and
the program is planned again.
"""
from __future__ import annotations

from typing import Callable

import numpy as np

from gcode.geometry import SegmentGeometry
from gcode.parallel import parallel_map
from planner.folds import fold_max
from planner.trajectory import Trajectory

#: Fractions of each via segment's time at which the tool is checked.
PROBES = np.array([0.25, 0.5, 0.75])
#: A refined row must bring its worst deviation below this fraction of the last round's.
PROGRESS = 0.75
#: Via segments probed at once (bounds the memory of the probes' FK and distances).
CHUNK = 32_768


def path_deviation(traj: Trajectory, via_times: np.ndarray, rows: np.ndarray,
                   tool_position: Callable[[np.ndarray], np.ndarray], geometry: SegmentGeometry) -> np.ndarray:
    """(m-1,) largest distance of the tool from the programmed segment ``rows[i]``
    (line or arc) between via points i and i+1 (m), probed at PROBES of the segment's time."""
    out = np.empty(via_times.size - 1)

    def chunk(i):  # each segment's deviation is its own: a chunk at a time, side by side (gcode.parallel)
        k = min(CHUNK, out.size - i)
        t0, t1 = via_times[i:i + k], via_times[i + 1:i + k + 1]
        t = (t0[:, None] + (t1 - t0)[:, None] * PROBES[None, :]).ravel()
        tip = tool_position(traj.evaluate(t))
        out[i:i + k] = fold_max(geometry.distance(tip, np.repeat(rows[i:i + k], PROBES.size)).reshape(
            t0.size, PROBES.size), 1)

    parallel_map(chunk, range(0, out.size, CHUNK))
    return out


def rows_to_refine(dev: np.ndarray, rows: np.ndarray, tol: np.ndarray, before: np.ndarray | None):
    """Toolpath rows whose deviation ``dev`` (per via segment on ``rows``) is over
    their tolerance, and each row's worst deviation.  With ``before``, the worst
    of the previous round, rows that were over then and did not improve by a quarter are left to the
    report: splitting them finer does not help (their deviation is not the
    interpolation's)."""
    worst = np.zeros(tol.size)
    np.maximum.at(worst, rows, dev)
    over = worst > tol
    if before is not None:
        over &= (worst < PROGRESS * before) | (before <= tol)
    return np.flatnonzero(over), worst


def refine_steps(steps: np.ndarray, rows_over: np.ndarray) -> np.ndarray:
    """Per-row step counts with the rows over tolerance split twice as finely."""
    out = steps.copy()
    out[rows_over] *= 2
    return out
