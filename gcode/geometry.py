"""Exact geometry of programmed segments: arcs about their axis, and distances from points to
lines, arcs and helices (what the path-deviation checks and densification measure against)."""
from __future__ import annotations

import numpy as np

from .kinds import ARC, SPLINE

#: Vertex spacing (chord tolerance, m) of the polyline that seeds the nearest point on a spline;
#: Newton steps then find the foot on the exact curve.
SPLINE_SEED_TOL = 1e-6
#: On arcs whose height or radius changes by more than STEEP of the radius (per radian, for the
#: height), a grid of GRID_PER_TURN points per turn (at most GRID_MAX) is tried besides the ends
#: and angular matches.  Arcs whose height and radius change by less than CIRCLE of the radius
#: are taken as circles: the angular match (on the arc itself) or an end is the foot, to second
#: order in those changes; the others are refined by NEWTON_STEPS steps.
STEEP = 1e-3
GRID_PER_TURN, GRID_MAX = 8, 64
CIRCLE = 1e-9
NEWTON_STEPS = 6


class ArcGeometry:
    """Arc rows decomposed about their axis: in-plane radius vectors and axial heights."""

    def __init__(self, tp, rows: np.ndarray):
        a = tp.axis[rows]
        c = tp.center[rows]
        u0 = tp.start[rows] - c
        u1 = tp.end[rows] - c
        self.axis, self.center = a, c
        self.h0 = np.einsum("ij,ij->i", u0, a)
        self.h1 = np.einsum("ij,ij->i", u1, a)
        self.u0p = u0 - self.h0[:, None] * a
        self.r0 = row_norms(self.u0p)
        self.r1 = row_norms(u1 - self.h1[:, None] * a)
        self.w0 = np.cross(a, self.u0p)
        self.angle = tp.angle[rows]

    def point_and_tangent(self, i: np.ndarray | None, s: np.ndarray):
        """Position and unit tangent of arc i (index into the arc rows; None: every arc row, in order)
        at fraction s."""
        take = (lambda x: x) if i is None else (lambda x: x[i])  # each array gathered once
        angle, r0_, r1, h0, h1 = take(self.angle), take(self.r0), take(self.r1), take(self.h0), take(self.h1)
        axis, u0p, w0 = take(self.axis), take(self.u0p), take(self.w0)
        phi = s * angle
        cphi, sphi = np.cos(phi)[:, None], np.sin(phi)[:, None]
        r0 = np.where(r0_ > 0, r0_, 1.0)
        scale = (r0_ + s * (r1 - r0_)) / r0
        radial = u0p * cphi + w0 * sphi
        dh = h1 - h0
        h = h0 + s * dh
        pos = take(self.center) + axis * h[:, None] + radial * scale[:, None]
        d = (axis * dh[:, None]
             + radial * ((r1 - r0_) / r0)[:, None]
             + (w0 * cphi - u0p * sphi) * (scale * angle)[:, None])
        return pos, unit(d)


def row_norms(v: np.ndarray) -> np.ndarray:
    """Euclidean length along the last axis of ``v`` (k, n): ``np.linalg.norm(v, axis=-1)``, the
    same bits (the squares summed column after column, the order numpy's reduction over a short
    axis takes), by whole-column operations: numpy reduces a short last axis one tiny row at a
    time, several times slower (planner.folds says the same of maxima).  From 8 columns numpy
    sums in blocks (its pairwise summation): those are left to it.  A length past 1e154 is inf,
    without numpy's overflow warning (G92 X1e300: the position check after says what is wrong)."""
    v = np.asarray(v, dtype=float)
    with np.errstate(over="ignore"):
        if v.shape[-1] >= 8:
            return np.linalg.norm(v, axis=-1)
        acc = v[..., 0] * v[..., 0]
        for j in range(1, v.shape[-1]):
            acc = acc + v[..., j] * v[..., j] if np.ndim(acc) == 0 else np.add(acc, v[..., j] * v[..., j], out=acc)
        return np.sqrt(acc)


def unit(v: np.ndarray) -> np.ndarray:
    n = row_norms(v)[..., None]
    return np.divide(v, n, out=np.zeros_like(v), where=n > 0)


class SegmentGeometry:
    """Exact distance from points to toolpath segments: chords for lines/rapids/dwells, helices for
    arcs, the NURBS curve itself for splines."""

    def __init__(self, tp):
        self.tp = tp
        self.arc_rows = np.flatnonzero(tp.kind == ARC)
        self.arc_of = np.full(len(tp), -1)
        self.arc_of[self.arc_rows] = np.arange(self.arc_rows.size)
        self.arcs = ArcGeometry(tp, self.arc_rows) if self.arc_rows.size else None
        # a sphere holding each segment: chords about their middle; arcs about their axis
        # point halfway up, holding the cylinder of their largest radius and their height
        self.centre = 0.5 * (tp.start + tp.end)
        self.radius = 0.5 * row_norms(tp.end - tp.start)
        if self.arcs is not None:
            g = self.arcs
            self.centre[self.arc_rows] = g.center + g.axis * (0.5 * (g.h0 + g.h1))[:, None]
            self.radius[self.arc_rows] = np.hypot(np.maximum(g.r0, g.r1), 0.5 * (g.h1 - g.h0))
            # circles of at most one turn: the distance in closed form (_circle_distance)
            self.circle = ((np.abs(g.h1 - g.h0) <= CIRCLE * g.r0 * g.angle) & (np.abs(g.r1 - g.r0) <= CIRCLE * g.r0)
                           & (g.angle <= 2 * np.pi) & (g.r0 > 0))
        # a spline lies in the convex hull of its control points (positive weights): the sphere
        # about their centroid through the farthest one holds it
        self.spline_rows = np.flatnonzero(tp.kind == SPLINE)
        self.curved = (self.arc_of >= 0) | (tp.kind == SPLINE)  # rows not measured as chords
        self.any_curved = bool(self.curved.any())
        self.delta = tp.end - tp.start  # each chord's vector and its squared length
        self.delta2 = np.einsum("ij,ij->i", self.delta, self.delta)
        self.curves = {}
        for r in self.spline_rows.tolist():
            pts = tp.splines.curve(int(tp.spline[r])).points
            c = pts.mean(axis=0)
            self.centre[r], self.radius[r] = c, float(np.max(row_norms(pts - c)))

    def lower_bound(self, p: np.ndarray, seg: np.ndarray) -> np.ndarray:
        """(m,) a cheap lower bound of :meth:`distance` (the distance to the segment's sphere)."""
        return np.maximum(row_norms(p - self.centre[seg]) - self.radius[seg], 0.0)

    def distance(self, p: np.ndarray, seg: np.ndarray) -> np.ndarray:
        """(m,) distance of point p[i] from segment seg[i]."""
        if not self.any_curved or not self.curved[seg].any():  # chords only: no sorting out by kind
            return point_segment_distance(p, self.tp.start[seg], self.delta[seg], self.delta2[seg])
        d = np.empty(len(seg))
        on_arc = self.arc_of[seg] >= 0
        on_spline = self.tp.kind[seg] == SPLINE
        lin = ~on_arc & ~on_spline
        if on_spline.any():
            k = np.flatnonzero(on_spline)
            for r in np.unique(seg[k]).tolist():
                kk = k[seg[k] == r]
                d[kk] = self._curve(r).distance(p[kk], SPLINE_SEED_TOL)
        if lin.any():
            d[lin] = chord_distance(p[lin], self.tp.start[seg[lin]], self.tp.end[seg[lin]])
        if on_arc.any():
            arc = self.arc_of[seg]
            flat = on_arc & self.circle[np.maximum(arc, 0)]
            bent = on_arc & ~flat
            if flat.any():
                d[flat] = self._circle_distance(p[flat], arc[flat], seg[flat])
            if bent.any():
                d[bent] = self._helix_distance(p[bent], arc[bent])
        return d

    def _circle_distance(self, p: np.ndarray, i: np.ndarray, rows: np.ndarray) -> np.ndarray:
        """Distance from p to circular arc i of at most one turn (row ``rows``): the nearer of the
        ends and, where p's angle ψ about the axis lies within the arc, the point at ψ,
        √((ρ − r(s))² + (h − h(s))²) at s = ψ/θ (ρ the distance from the axis, h the height).

        On a circle that point is the foot (the distance grows with the angle away from ψ).  A
        near-circle (radius and height changing by up to CIRCLE of the radius) is measured to its
        own points, never to the circle through its start, so the distance is never more than
        that to a point of the arc; the foot can still lie elsewhere (on the axis, where ψ means
        nothing, it can), but nearer only by second order in Δr and Δh (on the axis the squared
        distance is a quadratic in s with curvature Δr² + Δh²: at most a quarter of that lower
        than at the nearer end)."""
        g = self.arcs
        rel = p - g.center[i]
        hp = np.einsum("ij,ij->i", rel, g.axis[i])
        rho = row_norms(rel - hp[:, None] * g.axis[i])
        psi = np.mod(np.arctan2(np.einsum("ij,ij->i", rel, g.w0[i]), np.einsum("ij,ij->i", rel, g.u0p[i])), 2 * np.pi)
        inside = psi <= g.angle[i]
        s = np.divide(psi, g.angle[i], out=np.zeros_like(psi), where=inside & (g.angle[i] > 0))
        at_psi = np.hypot(rho - (g.r0[i] + s * (g.r1[i] - g.r0[i])), hp - (g.h0[i] + s * (g.h1[i] - g.h0[i])))
        ends = np.minimum(row_norms(p - self.tp.start[rows]),
                          row_norms(p - self.tp.end[rows]))
        return np.where(inside, np.minimum(at_psi, ends), ends)

    def _curve(self, row: int):
        c = self.curves.get(row)
        if c is None:
            c = self.curves[row] = self.tp.splines.curve(int(self.tp.spline[row]))
        return c

    def _helix_distance(self, p: np.ndarray, i: np.ndarray) -> np.ndarray:
        """min over s in [0, 1] of |P(s) - p| for arc i: the best of the ends, the angular matches on
        the turns nearest in height (and, on steep helices and spirals, a grid in s), refined by
        safeguarded Newton on |P(s) - p|²."""
        g = self.arcs
        a, c, u, w = g.axis[i], g.center[i], g.u0p[i], g.w0[i]
        r0 = np.where(g.r0[i] > 0, g.r0[i], 1.0)
        theta, h0, dh, dr = g.angle[i], g.h0[i], g.h1[i] - g.h0[i], g.r1[i] - g.r0[i]
        rel = p - c
        hp = np.einsum("ij,ij->i", rel, a)
        psi = np.mod(np.arctan2(np.einsum("ij,ij->i", rel, w), np.einsum("ij,ij->i", rel, u)), 2 * np.pi)
        turn = 2 * np.pi
        sh = np.divide(hp - h0, dh, out=np.zeros_like(hp), where=np.abs(dh) > 1e-15)
        # turns k with s = (ψ + 2πk)/θ in [0, 1]; start from the one nearest in height
        k_lo, k_hi = np.ceil(-psi / turn), np.floor((theta - psi) / turn)
        k0 = np.where(np.abs(dh) > 1e-15, np.round((sh * theta - psi) / turn), 0.0)
        k0 = np.clip(k0, k_lo, np.maximum(k_hi, k_lo))

        def point(s, rows=slice(None), order=0):
            phi = s * theta[rows]
            cs, sn = np.cos(phi)[:, None], np.sin(phi)[:, None]
            rho = ((g.r0[i][rows] + s * dr[rows]) / r0[rows])[:, None]
            radial, dradial = u[rows] * cs + w[rows] * sn, w[rows] * cs - u[rows] * sn
            if order == 0:
                return c[rows] + a[rows] * (h0[rows] + s * dh[rows])[:, None] + rho * radial
            d1 = a[rows] * dh[rows, None] + (dr / r0)[rows, None] * radial + rho * theta[rows, None] * dradial
            d2 = 2 * (dr / r0 * theta)[rows, None] * dradial - rho * (theta[rows] ** 2)[:, None] * radial
            return d1, d2

        cands = np.stack([np.zeros_like(hp), np.ones_like(hp)]
                         + [np.clip((psi + turn * (k0 + dk)) / theta, 0.0, 1.0) for dk in (-1, 0, 1)])
        dist = np.stack([row_norms(point(s) - p) for s in cands])
        s = np.take_along_axis(cands, np.argmin(dist, axis=0)[None, :], axis=0)[0]
        best = dist.min(axis=0)
        # a steep helix or spiral's nearest point may sit off the angular match: try a grid in s too
        steep = np.flatnonzero((np.abs(dh) > STEEP * g.r0[i] * theta) | (np.abs(dr) > STEEP * g.r0[i]))
        n_grid = int(min(GRID_MAX, GRID_PER_TURN * np.ceil(theta[steep].max() / turn))) if steep.size else 0
        for frac in np.linspace(0.0, 1.0, n_grid + 2)[1:-1]:
            d = row_norms(point(np.full(steep.size, frac), steep) - p[steep])
            better = d < best[steep]
            s[steep[better]], best[steep[better]] = frac, d[better]
        # on a circle the angular match is the foot; elsewhere refine by safeguarded Newton (descent only)
        bent = np.flatnonzero((np.abs(dh) > CIRCLE * g.r0[i] * theta) | (np.abs(dr) > CIRCLE * g.r0[i]))
        for _ in range(NEWTON_STEPS if bent.size else 0):
            sb, pb = s[bent], p[bent]
            e = point(sb, bent) - pb
            d1, d2 = point(sb, bent, order=1)
            f1 = np.einsum("ij,ij->i", e, d1)
            f2 = np.einsum("ij,ij->i", d1, d1) + np.einsum("ij,ij->i", e, d2)
            step = np.where(f2 > 0, f1 / np.where(f2 > 0, f2, 1.0), np.sign(f1) * 0.01)
            for _halving in range(3):
                trial = np.clip(sb - step, 0.0, 1.0)
                d = row_norms(point(trial, bent) - pb)
                down = d < best[bent]
                sb = np.where(down, trial, sb)
                best[bent] = np.where(down, d, best[bent])
                step = np.where(down, 0.0, 0.5 * step)
                if not step.any():
                    break
            s[bent] = sb
        return best


def point_segment_distance(p: np.ndarray, a: np.ndarray, d: np.ndarray, dd: np.ndarray | None = None) -> np.ndarray:
    """Distance from points p to segments a + [0, 1]·d (broadcast over leading axes, xyz last);
    ``dd`` = |d|² when the caller has it; a zero-length segment is its point a."""
    dd = np.einsum("...k,...k->...", d, d) if dd is None else dd
    rel = p - a
    along = np.einsum("...k,...k->...", rel, d)
    u = np.clip(np.divide(along, dd, out=np.zeros(np.broadcast_shapes(along.shape, np.shape(dd))), where=dd > 0),
                0.0, 1.0)
    rel = rel - u[..., None] * d
    return np.sqrt(np.einsum("...k,...k->...", rel, rel))


def chord_distance(p, a, b):
    """Distance from points p[i] to the chords a[i] → b[i]."""
    return point_segment_distance(p, a, b - a)
