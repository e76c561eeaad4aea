"""The joint path as a function of tool-path length: q(s), a C² quintic Hermite spline through the via points.

Between via points i and i+1 the spline is the quintic of B&M 2008 §2.1 in s
with end states (q, q', q'').  q' = dq/ds comes from the IK stage (J⁻¹ of the
tangent); where the path has a corner the IK stage gives no tangent, and the
one-sided tangent is taken as 2·Δq/Δs − q'(neighbour), exact for lines and
parabolas.  q'' is the rate of change of q' across the neighbouring intervals
(one-sided at corners), so the path through a smooth via point is C².
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gcode.geometry import row_norms
from planner.hermite import piece_coefficients


@dataclass(frozen=True)
class PathSpline:
    """q(s) on intervals [s[k], s[k+1]]; coeffs (m-1, 6, n) ascending powers of s − s[k].

    d_out[k], d_in[k+1]: q' leaving via k and arriving at via k+1 (they differ at corners);
    c_out, c_in: the same for q''.
    """

    s: np.ndarray
    coeffs: np.ndarray
    d_out: np.ndarray
    d_in: np.ndarray
    c_out: np.ndarray
    c_in: np.ndarray

    def evaluate(self, s: np.ndarray, interval: np.ndarray | None = None, upto: int = 3):
        """q, q', q'', q''' at path positions ``s`` (in ``interval`` if given, else found);
        only the first ``upto`` + 1 of them when ``upto`` is 1 or 2."""
        s = np.asarray(s, float)
        k = (np.clip(np.searchsorted(self.s, s, side="right") - 1, 0, self.coeffs.shape[0] - 1)
             if interval is None else interval)
        x = (s - self.s[k])[:, None]
        c = self.coeffs[k]
        q, d1 = position_and_slope(c, x)
        if upto <= 1:
            return q, d1
        d2 = ((20 * c[:, 5] * x + 12 * c[:, 4]) * x + 6 * c[:, 3]) * x + 2 * c[:, 2]
        if upto == 2:
            return q, d1, d2
        d3 = (60 * c[:, 5] * x + 24 * c[:, 4]) * x + 6 * c[:, 3]
        return q, d1, d2, d3


def position_and_slope(c: np.ndarray, x: np.ndarray):
    """q and q' of quintic pieces with coefficients c (k, 6, n) at offsets x (k, 1) into them."""
    q = ((((c[:, 5] * x + c[:, 4]) * x + c[:, 3]) * x + c[:, 2]) * x + c[:, 1]) * x + c[:, 0]
    d1 = (((5 * c[:, 5] * x + 4 * c[:, 4]) * x + 3 * c[:, 3]) * x + 2 * c[:, 2]) * x + c[:, 1]
    return q, d1


def path_spline(q: np.ndarray, dq_ds: np.ndarray, s: np.ndarray) -> PathSpline:
    """The spline through via points q (m, n) at path positions s (m,), tangents dq_ds (zero at corners)."""
    m = q.shape[0]
    ds = np.diff(s)[:, None]
    chord = np.divide(np.diff(q, axis=0), ds, out=np.zeros((m - 1, q.shape[1])), where=ds > 0)
    known = np.any(dq_ds != 0, axis=1)
    d_out, d_in = dq_ds[:-1].copy(), dq_ds[1:].copy()  # per interval: leaving k, arriving k+1
    both_unknown = ~known[:-1] & ~known[1:]
    d_out[both_unknown] = chord[both_unknown]
    d_in[both_unknown] = chord[both_unknown]
    fix_out = ~known[:-1] & known[1:]
    d_out[fix_out] = 2 * chord[fix_out] - d_in[fix_out]
    fix_in = known[:-1] & ~known[1:]
    d_in[fix_in] = 2 * chord[fix_in] - d_out[fix_in]
    # mean q'' over each interval, then at smooth interior points the length-weighted average
    rate = np.divide(d_in - d_out, ds, out=np.zeros_like(d_in), where=ds > 0)
    c_out, c_in = rate.copy(), rate.copy()
    if m > 2:
        smooth = known[1:-1]
        w0, w1 = ds[:-1], ds[1:]
        avg = np.divide(rate[:-1] * w1 + rate[1:] * w0, w0 + w1, out=np.zeros_like(rate[1:]), where=(w0 + w1) > 0)
        c_in[:-1][smooth] = avg[smooth]
        c_out[1:][smooth] = avg[smooth]
    coeffs = piece_coefficients(ds, q[:-1], q[1:], d_out, d_in, c_out, c_in)
    return PathSpline(np.asarray(s, float), coeffs, d_out, d_in, c_out, c_in)


def path_positions(jp) -> np.ndarray:
    """Cumulative path parameter at the via points: tool-tip length, or, on a move that turns
    rotary axes only (no tool-tip length), the A B C angle in rad, LinuxCNC's feed rule: the
    feed applies to the XYZ length when there is one, else to the rotary axes (degrees/min)."""
    via = jp.via
    dp = row_norms(np.diff(via.position, axis=0))
    dr = row_norms(np.diff(via.rotary, axis=0))
    row = via.segment[1:]
    if via.identity is not None:  # a kinematics switch: the same joints in new coordinates, no motion
        switch = via.identity[1:] != via.identity[:-1]
        dp[switch] = dr[switch] = 0.0
    rotary_only = np.bincount(row, weights=dp)[row] == 0  # decided per move, as the feed was
    step = np.where(rotary_only, dr, dp)
    return np.concatenate([[0.0], np.cumsum(step)])
