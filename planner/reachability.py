"""TOPP-RA in numpy: the time-optimal parametrisation of the TOPP bound, many stretches at once.

Pham & Pham 2018 ("A new approach to time-optimal path parameterization based on reachability
analysis", IEEE T-RO 34(3)) discretise the path at grid points s_0 … s_N and work in the state
x = ṡ² and control u = s̈, constant over each grid interval (x_{i+1} = x_i + 2Δ_i u_i).  Here the
constraints are those :func:`planner.topp.topp_pieces` gives toppra:

- joint velocity, first order: x_i ≤ (min_j v_j / |q'_j(s_i)|)²;
- the programmed feed: x_i ≤ (F / |ds/ds|)² (the path's last coordinate is s itself);
- joint acceleration, second order: |q'_j(s_i) u + q''_j(s_i) x| ≤ a_j, in toppra's
  JointAccelerationConstraint's default *interpolation* discretisation: at s_i and, with
  x_{i+1} = x + 2Δ_i u substituted, at s_{i+1}: |(q'_j(s_{i+1}) + 2Δ_i q''_j(s_{i+1})) u + q''_j(s_{i+1}) x| ≤ a_j.

The controllable sets K_i (§IV: every x at s_i from which s_N is reached with x_N = 0) come from a
backward recursion, K_i = the projection on x of {(u, x) feasible at stage i, x + 2Δ_i u ∈ K_{i+1}};
the profile from the greedy forward pass, x_{i+1} = x_i + 2Δ_i · (the largest feasible u that stays
in K_{i+1}).  The duration under constant path acceleration per interval is Σ 2Δ_i / (√x_i + √x_{i+1}).

Each stage is a linear program in two variables; its projection on x is found exactly by
Fourier–Motzkin elimination of u (every pair of one row bounding u from above and one from below
gives a linear inequality in x).  With symmetric positive limits and x_N = 0 every lower end of
K_i is 0 (each eliminated pair's right-hand side is positive), so K_i = [0, h_i] and the backward
recursion is h_i = min(H_i, min_r (α_{ir} h_{i+1} + β_{ir}) / γ_{ir}): the rows paired with
K_{i+1}'s upper end; H_i gathers every bound that does not depend on K_{i+1}.

Both recursions are solved by waves (:func:`controllable`, :func:`forward`): every stage is evaluated at once from a
guess, then only the stages whose input changed, until none does.  The answer is the sequential
recursion's bit for bit: after wave k the first k stages' outputs (in the recursion's direction)
are exact, and the waves stop only at a fixed point, where every stage's output is its own step
applied to its neighbour's final value — the sequential definition.  The waves are as many as the
longest chain of stages along which a change keeps propagating (a speed-up or slow-down ramp):
tens, where the sequential loop runs once per grid point.

The arithmetic follows toppra 0.6.10 (the installed peer) where it shapes the answer: the velocity
bound rounded through single precision as its Cython helper does, the path speed capped at 100,
u and x boxed by ±1e8 as its seidel solver wrapper does, and the forward pass's back-off
x_{i+1} ← max(x − 1e-8, 0.9999·x) before clipping into K_{i+1}.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: Bounds on u and x in toppra's seidel solver wrapper (its VAR_MIN, VAR_MAX).
VAR_MAX = 1e8
#: Largest path speed toppra's joint velocity constraint allows (its MAXSD).
MAXSD = 100.0
#: The forward pass's back-off of each next state (toppra's TINY and 1 - 1e-4).
BACKOFF, BACKOFF_REL = 1e-8, 0.9999
#: Grid points per chunk of the pairwise eliminations (memory: chunk × pairs doubles).
CHUNK = 4096


# --- the path: scipy's CubicSpline without importing scipy.interpolate ------------------------

def spline_slopes(x: np.ndarray, y: np.ndarray, last: np.ndarray, natural: np.ndarray) -> np.ndarray:
    """The slopes (M, d) at the knots of cubic splines through many stretches of points at once:
    x (M,) and y (M, d) end to end, ``last`` (M,) marking each stretch's last point, ``natural``
    (stretches,) its end conditions (zero second derivative, else not-a-knot: ≥ 4 points).

    Each stretch is scipy.interpolate.CubicSpline's: the same tridiagonal rows, the stretches'
    systems side by side in one banded matrix, uncoupled (the banded LU of one leaves the
    others' rows as they are)."""
    from scipy.linalg import solve_banded

    M = x.shape[0]
    end = np.flatnonzero(last)
    start = np.concatenate([[0], end[:-1] + 1])
    dx, slope = _chords(x, y, end)
    dxr = dx[:, None]
    # the rows of inner knots (those of each stretch's first and last knot are overwritten below)
    A = np.zeros((3, M))
    b = np.empty(y.shape, order="F")  # LAPACK's layout: no copy in solve_banded
    A[1, 1:-1] = 2 * (dx[:-2] + dx[1:-1])
    A[0, 2:] = dx[:-2]
    A[2, :-2] = dx[1:-1]
    b[1:-1] = 3 * (dxr[1:-1] * slope[:-2] + dxr[:-2] * slope[1:-1])
    A[0, start] = 0.0  # no coupling between stretches
    A[2, end[:-1]] = 0.0
    nat = np.asarray(natural, bool)
    s0, e0 = start[nat], end[nat]
    A[1, s0] = 2 * dx[s0]
    A[0, s0 + 1] = dx[s0]
    b[s0] = -0.5 * 0.0 * dxr[s0] ** 2 + 3 * (y[s0 + 1] - y[s0])
    A[1, e0] = 2 * dx[e0 - 1]
    A[2, e0 - 1] = dx[e0 - 1]
    b[e0] = 0.5 * 0.0 * dxr[e0 - 1] ** 2 + 3 * (y[e0] - y[e0 - 1])
    s1, e1 = start[~nat], end[~nat]
    A[1, s1] = dx[s1 + 1]
    A[0, s1 + 1] = x[s1 + 2] - x[s1]
    d = (x[s1 + 2] - x[s1])[:, None]
    b[s1] = ((dxr[s1] + 2 * d) * dxr[s1 + 1] * slope[s1] + dxr[s1] ** 2 * slope[s1 + 1]) / d
    A[1, e1] = dx[e1 - 2]
    A[2, e1 - 1] = x[e1] - x[e1 - 2]
    d = (x[e1] - x[e1 - 2])[:, None]
    b[e1] = (dxr[e1 - 1] ** 2 * slope[e1 - 2] + (2 * d + dxr[e1 - 1]) * dxr[e1 - 2] * slope[e1 - 1]) / d
    return solve_banded((1, 1), A, b, overwrite_ab=True, overwrite_b=True, check_finite=False)


def _chords(x, y, end):
    """Knot steps dx[k] = x[k+1] − x[k] and chord slopes (y[k+1] − y[k]) / dx[k] inside the
    stretches (1 and 0 at their last points)."""
    dx = np.ones(x.shape[0])
    dx[:-1] = np.diff(x)
    dx[end] = 1.0
    slope = np.zeros(y.shape)
    slope[:-1] = np.diff(y, axis=0) / dx[:-1, None]
    slope[end] = 0.0
    return dx, slope


def spline_derivatives(x: np.ndarray, y: np.ndarray, m: np.ndarray, k: np.ndarray, at: np.ndarray):
    """q'(at) and q''(at) of the splines through (x, y) with knot slopes m (:func:`spline_slopes`),
    at points ``at`` on pieces ``k`` (x[k] ≤ at < x[k+1], the last piece closed): the piece is
    scipy's CubicHermiteSpline's, its derivatives are evaluated as PPoly's (powers of the offset
    summed from the lowest), only on the pieces asked for."""
    dx = (x[k + 1] - x[k])[:, None]
    slope = (y[k + 1] - y[k]) / dx
    t = (m[k] + m[k + 1] - 2 * slope) / dx
    c0, c1, c2 = t / dx, (slope - m[k]) / dx - t, m[k]
    d0, d1, d2 = c0 * 3.0, c1 * 2.0, c2 * 1.0        # PPoly.derivative(): rising factorials
    e0, e1 = d0 * 2.0, d1 * 1.0
    z = (at - x[k])[:, None]
    return ((0.0 + d2) + d1 * z) + d0 * (z * z), (0.0 + e1) + e0 * z


# --- the stages --------------------------------------------------------------------------------

@dataclass
class Stages:
    """Grid points of many stretches end to end and the coefficients of every stage.

    Point i and i+1 form stage i unless i ends a stretch (``last``).  ``cap``: H_i, the bound on
    x_i independent of K_{i+1}; ``ba``, ``be``, ``bc``: the rows pairing with K_{i+1}'s upper end
    h (x_i ≤ (ba h + be) / bc, padded with be = inf); ``pa``, ``pb``, ``pm``: the rows bounding u
    from above at stage i (u ≤ (pm − pb x) / pa, padded with pm = inf); ``two_delta``: 2Δ_i."""

    grid: np.ndarray
    first: np.ndarray   # bool: point opens a stretch
    last: np.ndarray    # bool: point closes a stretch
    cap: np.ndarray
    two_delta: np.ndarray
    ba: np.ndarray
    be: np.ndarray
    bc: np.ndarray
    pa: np.ndarray
    pb: np.ndarray
    pm: np.ndarray


def stages(grid: np.ndarray, last: np.ndarray, q1: np.ndarray, q2: np.ndarray, vmax: np.ndarray,
           amax: np.ndarray, xcap: np.ndarray) -> Stages:
    """The stage coefficients from the path's q' and q'' at the grid points (G, d), the velocity
    and acceleration limits (d,) of every coordinate and a further bound ``xcap`` (G,) on x (the
    feed).  Stage rows at a stretch's last point are never used (set to a harmless copy)."""
    G, d = q1.shape
    first = np.concatenate([[True], last[:-1]])
    delta = np.zeros(G)
    delta[:-1] = np.diff(grid)
    delta[last] = 0.0
    two_delta = 2 * delta
    # velocity (toppra's _create_velocity_constraint: single-precision speed, MAXSD) and feed
    with np.errstate(divide="ignore"):
        speed = np.min(np.where(q1 != 0, vmax / np.abs(q1), np.inf), axis=1)
    speed = np.minimum(speed, MAXSD).astype(np.float32)
    cap = np.minimum(np.minimum(VAR_MAX, (speed * speed).astype(np.float64)), xcap)
    # acceleration rows (a u + b x within ±amax) at s_i and, interpolated, at s_{i+1}
    nxt = np.minimum(np.arange(G) + 1, G - 1)
    nxt[last] = np.flatnonzero(last)
    a = np.concatenate([q1, q1[nxt] + two_delta[:, None] * q2[nxt]], axis=1)
    b = np.concatenate([q2, q2[nxt]], axis=1)
    lim = np.concatenate([amax, amax])
    sign = np.sign(a)
    aa, sb = np.abs(a), sign * b            # the row bounding u from above: aa u + sb x ≤ amax
    ok = aa != 0
    # the bounds from single rows and from pairs of rows, each at least the smallest amax / |b| of
    # its rows (a mediant): only points where one is below the cap so far (less a margin for
    # rounding) can have such a bound below it
    absb = np.abs(b)
    with np.errstate(divide="ignore", invalid="ignore"):
        curve = np.where(absb != 0, lim / absb, np.inf).min(axis=1)
    near = np.flatnonzero(curve <= cap * (1 + 1e-9))
    A, S, B, td = aa[near], sb[near], absb[near], two_delta[near, None]
    some = A != 0
    with np.errstate(divide="ignore", invalid="ignore"):
        flat = np.where(~some & (B != 0), lim / B, np.inf).min(axis=1, initial=np.inf)  # |b| x ≤ amax
        box = np.where(some & (B != 0), (A * VAR_MAX + lim) / B, np.inf).min(axis=1, initial=np.inf)  # |u| ≤ 1e8
        cl = td * S - A  # x_{i+1} ≥ 0 (K_{i+1}'s lower end) against the rows bounding u from above
        low = np.where(some & (cl > 0), (td * lim) / cl, np.inf).min(axis=1, initial=np.inf)
    cap[near] = np.minimum(cap[near], np.minimum(np.minimum(flat, box), np.minimum(low, _pairs(A, S, lim))))
    # rows pairing with K_{i+1}'s upper end h: (aa h + 2Δ amax) / (aa − 2Δ sb), and u ≥ −1e8
    bc = two_delta[:, None] * -sb + aa
    use = ok & (bc > 0)
    ba = np.concatenate([np.where(use, aa, 0.0), np.ones((G, 1))], axis=1)
    be = np.concatenate([np.where(use, two_delta[:, None] * lim, np.inf), (two_delta * VAR_MAX)[:, None]], axis=1)
    bc = np.concatenate([np.where(use, bc, 1.0), np.ones((G, 1))], axis=1)
    pa = np.where(ok, aa, 1.0)
    pb = np.where(ok, sb, 0.0)
    pm = np.where(ok, np.broadcast_to(lim, aa.shape), np.inf)
    return Stages(grid, first, last, cap, two_delta, ba, be, bc, pa, pb, pm)


def _pairs(aa: np.ndarray, sb: np.ndarray, lim: np.ndarray) -> np.ndarray:
    """min over pairs of rows r < t of the x bound their elimination of u gives (G,):
    x · (|a_t| sb_r − |a_r| sb_t) ≤ |a_t| amax_r + |a_r| amax_t, either sign of the factor (the
    pair's other orientation): x ≤ rhs / |coef| where coef ≠ 0."""
    G, R = aa.shape
    r, t = np.triu_indices(R, 1)
    out = np.empty(G)
    with np.errstate(divide="ignore", invalid="ignore"):
        for lo in range(0, G, CHUNK):
            A, S = aa[lo:lo + CHUNK], sb[lo:lo + CHUNK]
            coef = np.abs(A[:, t] * S[:, r] - A[:, r] * S[:, t])
            rhs = A[:, t] * lim[r] + A[:, r] * lim[t]
            out[lo:lo + CHUNK] = np.where(coef != 0, rhs / coef, np.inf).min(axis=1)
    return out


# --- one step of each recursion, for any set of stages -------------------------------------------

def back_step(st: Stages, i: np.ndarray, h_next: np.ndarray) -> np.ndarray:
    """h_i from h_{i+1} at stages ``i``: the largest x_i from which some feasible u reaches [0, h_{i+1}]."""
    reach = (st.ba[i] * h_next[:, None] + st.be[i]) / st.bc[i]
    return np.minimum(st.cap[i], reach.min(axis=1))


def forward_step(st: Stages, i: np.ndarray, x: np.ndarray, h_next: np.ndarray):
    """x_{i+1} from x_i at stages ``i`` (the largest feasible u keeping x_{i+1} ≤ h_{i+1}, then
    toppra's back-off and the clip into K_{i+1}), and whether the stage was feasible at x_i."""
    td = st.two_delta[i]
    up = np.minimum(np.minimum(VAR_MAX, ((st.pm[i] - st.pb[i] * x[:, None]) / st.pa[i]).min(axis=1)),
                    (h_next - x) / td)
    down = np.maximum(np.maximum(-VAR_MAX, (-((st.pm[i] + st.pb[i] * x[:, None]) / st.pa[i])).max(axis=1)),
                      (0.0 - x) / td)
    nxt = x + td * up
    nxt = np.maximum(nxt - BACKOFF, BACKOFF_REL * nxt)
    return np.minimum(h_next, np.maximum(0.0, nxt)), down <= up


# --- the recursions ----------------------------------------------------------------------------

def controllable(st: Stages, sequential: bool = False) -> np.ndarray:
    """h (G,): the upper ends of the controllable sets, 0 at every stretch's last point."""
    h = st.cap.copy()
    h[st.last] = 0.0
    stage = np.flatnonzero(~st.last)
    if sequential:
        for i in stage[::-1]:
            h[i] = back_step(st, np.array([i]), h[i + 1:i + 2])[0]
        return h
    todo = stage
    while todo.size:
        new = back_step(st, todo, h[todo + 1])
        changed = new != h[todo]
        h[todo] = new
        todo = todo[changed] - 1
        todo = todo[(todo >= 0) & ~st.last[np.maximum(todo, 0)]]
    return h


def forward(st: Stages, h: np.ndarray, sequential: bool = False):
    """x (G,): the greedy profile from x = 0 at every stretch's first point, and per point whether
    the stage leaving it was feasible (True at last points)."""
    feasible = np.ones(h.shape, bool)
    x = np.minimum(h, np.maximum(0.0, np.maximum(h - BACKOFF, BACKOFF_REL * h)))  # the plateau guess
    x[st.first] = 0.0
    stage = np.flatnonzero(~st.last)
    if sequential:
        for i in stage:
            nxt, ok = forward_step(st, np.array([i]), x[i:i + 1], h[i + 1:i + 2])
            x[i + 1], feasible[i] = nxt[0], ok[0]
        return x, feasible
    todo = stage
    while todo.size:
        nxt, ok = forward_step(st, todo, x[todo], h[todo + 1])
        feasible[todo] = ok
        changed = nxt != x[todo + 1]
        x[todo + 1] = nxt
        todo = todo[changed] + 1
        todo = todo[~st.last[todo]]
    return x, feasible


def durations(st: Stages, x: np.ndarray, feasible: np.ndarray) -> np.ndarray:
    """Per stretch: Σ 2Δ_i / (√x_i + √x_{i+1}) summed in order (toppra's ParametrizeConstAccel),
    nan where a stage was infeasible or the sum is not finite (a zero speed inside)."""
    v = np.sqrt(x)
    with np.errstate(divide="ignore", invalid="ignore"):
        term = (2 * np.diff(st.grid)) / (v[:-1] + v[1:])
    starts, ends = np.flatnonzero(st.first), np.flatnonzero(st.last)
    out = np.empty(starts.size)
    for k, (a, b) in enumerate(zip(starts, ends)):
        total = np.cumsum(term[a:b])[-1] if b > a else 0.0
        out[k] = total if np.all(feasible[a:b]) and np.isfinite(total) else np.nan
    return out
