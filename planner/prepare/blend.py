"""Corner blending (G64 P): replace the corner between two feed lines by a tangent arc within tolerance.

At a corner turning by θ between lines u1 → u2, the circle tangent to both
lines at distance d = R·tan(θ/2) from the corner passes the corner at
δ = R·(1/cos(θ/2) − 1); with δ = P, R = P·cos(θ/2) / (1 − cos(θ/2)).  The
blend takes at most half of either line (the other half belongs to the line's
other corner), as LinuxCNC's planner does.  The path stays tangent-continuous,
so the look-ahead keeps speed through the corner, limited by the arc's
curvature; a tolerance of 0 (G61) and corners sharper than MAX_TURN keep the
exact stop.
"""
from __future__ import annotations

import numpy as np

from gcode.geometry import row_norms
from gcode.toolpath import ARC, LINEAR, Toolpath

#: Corners turning more than this (rad) stop exactly: the blend radius
#: R = P·cos(θ/2)/(1 − cos(θ/2)) shrinks fast with the turn θ (6.5·P at 60°,
#: 2.4·P at 90°), and under jerk limits crossing such a small radius takes longer
#: than stopping and starting again (the samples' cycle time against the TOPP bound
#: shows it: docs/performance.md).
MAX_TURN = np.deg2rad(60.0)
#: Corners turning less than this are already smooth.
MIN_TURN = np.deg2rad(0.5)


def blend_corners(tp: Toolpath, default_tolerance: float, reserve: float = 0.0) -> Toolpath:
    """The toolpath with every eligible line-line corner rounded within its tolerance (m).

    The tolerance of a corner is that of the move arriving at it (nan:
    ``default_tolerance``); the blend may use all of it but ``reserve``, which
    is left for what follows (the chord and interpolation error of the via points).
    A blend row's tolerance is what is left of its corner's once the arc is
    taken: the deviation the trajectory may add to the arc's own.
    """
    n = len(tp)
    if n < 2:
        return tp
    a, b = np.arange(n - 1), np.arange(1, n)
    corner_tol = np.where(np.isnan(tp.tolerance[a]), default_tolerance, tp.tolerance[a])
    tol = corner_tol - reserve
    u = tp.end - tp.start
    length = row_norms(u)
    u = np.divide(u, length[:, None], out=np.zeros_like(u), where=length[:, None] > 0)
    cos_turn = np.clip(np.einsum("ij,ij->i", u[a], u[b]), -1.0, 1.0)
    turn = np.arccos(cos_turn)
    still_rotary = np.all(tp.rotary_start == tp.rotary_end, axis=1)
    ok = ((tp.kind[a] == LINEAR) & (tp.kind[b] == LINEAR) & (tol > 0)
          & (length[a] > 0) & (length[b] > 0) & (turn > MIN_TURN) & (turn < MAX_TURN)
          & np.all(np.isclose(tp.end[a], tp.start[b], rtol=0, atol=1e-12), axis=1)
          & still_rotary[a] & still_rotary[b] & (tp.identity_rows()[a] == tp.identity_rows()[b]))
    if tp.spindle is not None:      # synchronised moves are rounded by their own planner (planner.sync_pass)
        sync = tp.spindle.column("sync") != 0
        ok &= ~sync[a] & ~sync[b]
    k = np.flatnonzero(ok)
    if k.size == 0:
        return tp
    half = 0.5 * turn[k]
    radius = tol[k] * np.cos(half) / (1.0 - np.cos(half))
    d = np.minimum(radius * np.tan(half), 0.5 * np.minimum(length[k], length[k + 1]))
    radius = d / np.tan(half)
    left = corner_tol[k] - radius * (1.0 / np.cos(half) - 1.0)
    corner = tp.end[k]
    p_in = corner - u[k] * d[:, None]
    p_out = corner + u[k + 1] * d[:, None]
    bis = u[k + 1] - u[k]
    bis /= row_norms(bis)[:, None]
    center = corner + bis * (radius / np.cos(half))[:, None]
    axis = np.cross(u[k], u[k + 1])
    axis /= row_norms(axis)[:, None]

    start, end = tp.start.copy(), tp.end.copy()
    end[k] = p_in
    start[k + 1] = p_out
    # Output order: each original row, followed by the blend of the corner after it.
    order = np.concatenate([np.arange(n), k + 0.5])
    rank = np.argsort(order, kind="stable")

    def col(orig, blend):
        return np.concatenate([orig, blend])[rank]

    return Toolpath(
        kind=col(tp.kind, np.full(k.size, ARC, dtype=tp.kind.dtype)),
        start=col(start, p_in), end=col(end, p_out),
        center=col(tp.center, center), axis=col(tp.axis, axis), angle=col(tp.angle, turn[k]),
        rotary_start=col(tp.rotary_start, tp.rotary_end[k]), rotary_end=col(tp.rotary_end, tp.rotary_end[k]),
        feed=col(tp.feed, np.fmin(tp.feed[k], tp.feed[k + 1])), duration=col(tp.duration, np.full(k.size, np.nan)),
        tolerance=col(tp.tolerance, left), line=col(tp.line, tp.line[k]), tool=col(tp.tool, tp.tool[k]),
        identity=col(tp.identity, tp.identity[k]),
        spindle=None if tp.spindle is None else tp.spindle.with_rows_inserted(k, np.argsort(rank, kind="stable")),
        spline=col(tp.spline, np.full(k.size, -1, dtype=tp.spline.dtype)), splines=tp.splines,
    )

