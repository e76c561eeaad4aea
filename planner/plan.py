"""Time a joint path: every joint follows q(s(t)), the path spline under one jerk-limited timing law.

1. q(s): C² quintic spline through the via points over tool-path length
   (planner.path_spline), so joints stay synchronised on the programmed path.
2. Bounds per unit (one toolpath segment) from the joint limits and the
   spline's q', q'', q''' (planner.lookahead), the programmed feed among them;
   junction speeds by jerk-aware backward and forward passes.
3. s(t): one 1-D profile per unit (planner.timing) by ``method``.
4. The joint trajectory: the states (q, q'ṡ, q''ṡ² + q's̈) at every via
   arrival and every phase switch of s(t), joined by quintics (B&M 2008 §2.1)
   (cubics for ``cubic``, which keeps only q and q̇).
5. Repair: the peaks of every piece (planner.poly.piece_peaks) are checked
   against the limits; a unit where one is exceeded gets its bounds lowered
   by the excess, and the plan is made again.  The verifier then checks the
   result independently (verify).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gcode.errors import InputError
from gcode.geometry import row_norms
from gcode.parallel import parallel_map
from ik.jointpath import JointLimits, JointPath
from planner.compose import KNOT_GAP, Composer, thin_knots  # noqa: F401 (KNOT_GAP, thin_knots: re-exported)
from planner.guard import DurationError, check_duration
from planner.lookahead import UnitBounds, interval_bounds, junction_speeds, planning_units, unit_bounds
from planner.path_spline import PathSpline, path_positions, path_spline, position_and_slope  # noqa: F401 (path_positions: re-exported)
from planner.poly import quadratic_peak
from planner.timing import TimingError, timing_law
from planner.trajectory import Trajectory

METHODS = ("double-s", "ruckig", "lfpb", "cubic", "quintic", "toppra")
#: Methods that bound no jerk by construction (trapezoid blends, C¹ cubics): their
#: jerk is reported, not repaired.
JERK_FREE = ("lfpb", "cubic")
#: Why each method that cannot keep a jerk limit cannot: refused on any machine that limits jerk.
NO_JERK_BOUND = {
    "lfpb": "linear segments with parabolic blends step the acceleration at every blend (infinite jerk)",
    "cubic": "cubic joint interpolation is only C¹: the acceleration steps at every via point (infinite jerk)",
    "toppra": "toppra's time-optimal profile is bang-bang in acceleration: it bounds velocity and "
              "acceleration, not jerk",
}
#: Rounds of lowering a unit's bounds where the check finds a limit exceeded.
REPAIR_ROUNDS = 10
#: Shares of the acceleration and jerk bounds planned for; the rest absorbs the
#: quintics' departure from q(s(t)) between knots (a few % of jerk at phase switches).
ACCEL_MARGIN = 0.98
JERK_MARGIN = 0.9
#: Repair rounds take over the pieces a repair left unchanged (planner.compose.Composer);
#: False composes every round afresh (the same trajectory, bit for bit).
INCREMENTAL_REPAIR = True
#: Planning units run across smooth row changes until about this much path (m) (see _joinable).
UNIT_LENGTH = 5e-3
#: Each repair lowers a bound a little more than the excess itself.
REPAIR_MARGIN = 0.9


@dataclass(frozen=True)
class PlanOptions:
    """method: the timing law; units: (m-1,) a key per via interval, a new planning unit where
    it changes (default: the toolpath row), units still split where the bounds vary."""

    method: str = "double-s"
    units: np.ndarray | None = None


@dataclass(frozen=True)
class Plan:
    """The trajectory, when each via point is reached, and the bounds that shaped it per unit.

    unit_rows, unit_lines, unit_length: the toolpath row, G-code line and path length of
    each unit (a row may hold several units where
    its speed caps vary); bounds: per unit V, A, J with the
    reason and joint setting V (planner.lookahead); repaired: units slowed by repair.
    """

    trajectory: Trajectory
    via_times: np.ndarray
    unit_rows: np.ndarray
    unit_lines: np.ndarray
    unit_length: np.ndarray
    bounds: UnitBounds
    junction_speed: np.ndarray
    repaired: np.ndarray


class PlanError(InputError):
    """A joint path that cannot be timed; ``line`` names the G-code line."""


#: Intervals whose magnitudes are computed at once (the temporaries stay cache-sized).
MAGNITUDE_CHUNK = 16_384


def _interval_magnitudes(sp: PathSpline) -> tuple[np.ndarray, ...]:
    """Largest |q'|, |q''| of each joint over each interval (ends and middle), the mean
    third derivative (the change of q'' over the interval), its largest at the ends and
    middle, and its exact peak: q''' of the quintic is the quadratic 6c₃ + 24c₄x + 60c₅x²,
    largest at an end or its vertex.  (MAGNITUDE_CHUNK intervals at a time, each Horner
    step in place: every interval's numbers are its own.)"""
    h = np.diff(sp.s)
    m1, n = sp.coeffs.shape[0], sp.coeffs.shape[2]
    slope, curv, curv3_probe, curv3_peak = (np.empty((m1, n)) for _ in range(4))
    for a in range(0, m1, MAGNITUDE_CHUNK):
        b = min(a + MAGNITUDE_CHUNK, m1)
        c = np.ascontiguousarray(sp.coeffs[a:b].transpose(1, 0, 2))  # (6, k, n): contiguous powers
        s0, hk = sp.s[a:b], h[a:b]
        d1c = (5 * c[5], 4 * c[4], 3 * c[3], 2 * c[2])  # q' = (((5c₅x + 4c₄)x + 3c₃)x + 2c₂)x + c₁
        j6, j24, j60 = 6 * c[3], 24 * c[4], 60 * c[5]  # q''' = (60c₅x + 24c₄)x + 6c₃
        d2c = (20 * c[5], 12 * c[4], j6, d1c[3])  # q'' = ((20c₅x + 12c₄)x + 6c₃)x + 2c₂
        d1, d2, d3 = (np.empty(c[1].shape) for _ in range(3))
        for i, f in enumerate((0.0, 0.5, 1.0)):
            x = ((s0 + f * hk) - s0)[:, None]  # as PathSpline.evaluate has it
            np.multiply(d1c[0], x, out=d1)
            for coef in d1c[1:]:
                d1 += coef
                d1 *= x
            d1 += c[1]
            np.multiply(d2c[0], x, out=d2)
            for coef in d2c[1:3]:
                d2 += coef
                d2 *= x
            d2 += d2c[3]
            np.multiply(j60, x, out=d3)
            d3 += j24
            d3 *= x
            d3 += j6
            for out, d in ((slope, d1), (curv, d2), (curv3_probe, d3)):
                np.abs(d, out=d)
                if i == 0:
                    out[a:b] = d
                else:
                    np.maximum(out[a:b], d, out=out[a:b])
        np.fmax(curv3_probe[a:b], quadratic_peak(j6, j24, j60, hk[:, None]), out=curv3_peak[a:b])
    curv3 = np.abs(sp.c_in - sp.c_out) / np.where(h > 0, h, np.inf)[:, None]
    return slope, curv, curv3, curv3_probe, curv3_peak


#: Points inside each interval (fractions of it) where the tool's speed per unit of s is probed.
TOOL_PROBES = (0.0, 0.125, 0.25, 0.375, 0.5, 0.625, 0.75, 0.875, 1.0)
#: Intervals per chunk of tool Jacobians (bounds memory on long programs).
TOOL_CHUNK = 32_768


def tool_stretch(sp: PathSpline, jacobians, moving: np.ndarray, velocity=None) -> np.ndarray:
    """Largest tool speed per unit of path parameter, |J_v(q) q'(s)|, of each interval at
    TOOL_PROBES (at least 1; 1 where the tool tip does not move; ``moving`` says where it does).

    The spline's q' is the IK's J⁻¹ of the unit tangent at the via points, so the tool moves
    at exactly ṡ there; between them the C² blend of the curvature across a line-arc junction
    (the spline averages q'' at the via point) bends q(s) and the tool runs up to ~10 % faster
    than ṡ.  Dividing the programmed feed by this factor keeps the tool at F.

    ``jacobians`` is a callable of q, or one (6, n) array where the Jacobian does not depend on
    q (a Cartesian machine): then q itself is not evaluated.  ``velocity(q, q')``, when given,
    is the tool's velocity J_v(q) q' (k, 3) computed without forming J (the machine's forward
    velocity kinematics, one walk of the chain per pose): it stands for ``jacobians``."""
    h = np.diff(sp.s)
    out = np.ones(h.size)
    fixed = np.asarray(jacobians)[:3] if isinstance(jacobians, np.ndarray) and velocity is None else None

    def chunk(a):  # intervals a .. a + TOOL_CHUNK - 1 into their own entries of ``out``
        k = np.arange(a, min(a + TOOL_CHUNK, h.size))
        k = k[moving[k]]
        if not k.size:
            return
        c = np.ascontiguousarray(sp.coeffs[k].transpose(1, 0, 2))  # (6, k, n): contiguous powers
        c5 = [5 * c[5], 4 * c[4], 3 * c[3], 2 * c[2]]
        hk, peak = h[k], np.ones(k.size)
        d1 = np.empty(c[1].shape)
        q = np.empty(c[1].shape) if fixed is None else None
        for f in TOOL_PROBES:
            x = (f * hk)[:, None]
            # Horner in place: (((5c₅x + 4c₄)x + 3c₃)x + 2c₂)x + c₁ and q likewise, operation for operation
            np.multiply(c5[0], x, out=d1)
            for a_ in (c5[1], c5[2], c5[3]):
                d1 += a_
                d1 *= x
            d1 += c[1]
            if fixed is not None:
                v = d1 @ fixed.T
            else:
                np.multiply(c[5], x, out=q)
                for a_ in (c[4], c[3], c[2], c[1]):
                    q += a_
                    q *= x
                q += c[0]
                v = velocity(q, d1) if velocity is not None else np.einsum("kij,kj->ki", jacobians(q)[:, :3], d1)
            # |v| as numpy.linalg.norm has it: the square root of the row sums of squares
            np.fmax(peak, np.sqrt(np.add.reduce(v * v, axis=1)), out=peak)
        out[k] = np.fmax(out[k], peak)

    parallel_map(chunk, range(0, h.size, TOOL_CHUNK))  # (the chunks share nothing: gcode.parallel)
    return out


def check_method(method: str, limits: JointLimits) -> None:
    """PlanError unless ``method`` can keep ``limits``: a method that bounds no jerk cannot
    where a joint's jerk is limited (every machine file gives one), and repairing it would
    only shrink the acceleration towards zero."""
    if method not in METHODS:
        raise PlanError(f"unknown planning method '{method}' (one of {', '.join(METHODS)})")
    if method in NO_JERK_BOUND and np.any(np.isfinite(limits.jerk)):
        raise PlanError(f"--method {method} cannot keep this machine's jerk limits: {NO_JERK_BOUND[method]}; "
                        f"use double-s, ruckig or quintic")


def plan(jp: JointPath, limits: JointLimits, options: PlanOptions = PlanOptions(), tool_jacobians=None,
         tool_velocity=None) -> Plan:
    """The trajectory through every via point of ``jp`` within ``limits`` (see the module docstring).

    ``tool_jacobians(q) -> (k, 6, n)`` (the machine's, G-code axes, linear rows first; or one
    (6, n) array where it does not depend on q), when
    given, holds the tool itself (not only ṡ) to the programmed feed (:func:`tool_stretch`);
    ``tool_velocity(q, q') -> (k, 3)``, J_v(q) q' without J, computes the same faster."""
    check_method(options.method, limits)
    via, m = jp.via, len(jp)
    s = path_positions(jp)
    if m < 2 or s[-1] <= 0:
        return _still(jp)
    sp = path_spline(jp.q, jp.dq_ds, s)
    row = via.segment[1:]
    feed = via.feed[1:]
    programmed = np.where(np.isfinite(feed) & (feed > 0), feed, np.inf)
    feed_cap = programmed
    if tool_jacobians is not None:
        moving = np.isfinite(programmed) & (row_norms(np.diff(via.position, axis=0)) > 0)
        if via.identity is not None:  # identity kinematics: the feed is on the joints' X Y Z, not the tool
            moving &= ~via.identity[1:]
        feed_cap = programmed / tool_stretch(sp, tool_jacobians, moving, tool_velocity)
    # (the per-interval magnitudes and bounds live only until the units' bounds are made)
    ib = interval_bounds(*_interval_magnitudes(sp), feed_cap, limits.velocity,
                         ACCEL_MARGIN * limits.acceleration, JERK_MARGIN * limits.jerk)
    unit = planning_units(row if options.units is None else options.units, ib,
                          _joinable(via, s, programmed))  # unit of each interval
    n_units = int(unit[-1]) + 1
    edges = np.concatenate([[0], np.flatnonzero(np.diff(unit)) + 1, [m - 1]])  # via index of each junction
    bounds = unit_bounds(ib, programmed, unit, n_units)
    del ib, feed_cap
    L = s[edges[1:]] - s[edges[:-1]]
    scale = np.ones((3, n_units))  # repair factors on V, A, J
    repaired = np.zeros(n_units, bool)
    profile = "double-s" if options.method in ("cubic", "quintic") else options.method
    if profile == "toppra":
        from planner.topp import toppra_plan
        traj, times = toppra_plan(jp, limits)
        _guard(jp, limits, s, times, traj)
        return Plan(traj, times, row[edges[1:] - 1], via.line[edges[1:]], L, bounds, np.zeros(n_units + 1), repaired)
    # each round's joint trajectory: the pieces whose inputs a repair left unchanged are taken
    # over from the round before, bit for bit what composing them afresh gives (planner.compose)
    composer = Composer(jp, sp, s, options.method, reuse=INCREMENTAL_REPAIR)
    quantities = ("velocity", "acceleration") if options.method in JERK_FREE else ("velocity", "acceleration", "jerk")
    for _ in range(REPAIR_ROUNDS + 1):
        V, A, J = bounds.V * scale[0], bounds.A * scale[1], bounds.J * scale[2]
        limit = np.minimum(via.speed[edges], np.concatenate([[0.0], np.minimum(V[:-1], V[1:]), [0.0]]))
        limit[via.dwell[edges] > 0] = 0.0
        v = junction_speeds(np.fmin(limit, 1e12), L, A, J)
        try:
            law = timing_law(L, v, V, A, J, s[edges[:-1]], profile)
        except TimingError as err:
            raise PlanError(f"cannot time this move: {err}", line=int(via.line[edges[err.unit + 1]])) from None
        traj = times = None  # (the composer holds what the next round takes over)
        traj, times = composer.compose(law)
        over = _units_over(traj, composer.ratios(limits), times, unit, quantities)
        if over is None:
            break
        units, factors = over
        scale[:, units] *= factors
        repaired[units] = True
    del composer
    _guard(jp, limits, s, times, traj)
    return Plan(traj, times, row[edges[1:] - 1], via.line[edges[1:]], L, bounds, v, repaired)


def _joinable(via, s: np.ndarray, programmed: np.ndarray) -> np.ndarray:
    """Row changes a planning unit may cross (per junction of intervals k−1, k, i.e. at via k):
    smooth (the path keeps speed through the via point), no dwell, the same feed either side,
    and no UNIT_LENGTH mark of path length passed since the last row change that ends a unit
    (so units stay about UNIT_LENGTH long: a repair lowers one such stretch, not a whole row)."""
    k = np.arange(1, len(s) - 1)
    ok = (via.speed[k] > 0) & (via.dwell[k] == 0) & (programmed[k - 1] == programmed[k])
    change = np.flatnonzero(via.segment[k] != via.segment[k + 1])
    bucket = np.floor(s[k[change]] / UNIT_LENGTH)
    ok[change[np.concatenate([[True], bucket[1:] != bucket[:-1]])[:change.size]]] = False
    return ok


def _guard(jp: JointPath, limits: JointLimits, s: np.ndarray, times: np.ndarray, traj: Trajectory) -> None:
    """planner.guard: a duration out of proportion is a PlanError naming the line, before any sampling."""
    try:
        check_duration(jp, limits, s, times)
    except DurationError as err:
        raise PlanError(str(err), line=err.line) from None


def _units_over(traj, ratios, t_via, unit, quantities):
    """Units holding a piece whose peak of one of ``quantities`` is over its limit, with
    the factors to lower their V, A, J; ``ratios`` (3, P): each piece's largest peak / limit
    of velocity, acceleration and jerk (planner.compose.Composer.ratios)."""
    over_pieces, factors = [], []
    for q in quantities:
        ratio = ratios[("velocity", "acceleration", "jerk").index(q)]
        bad = np.flatnonzero(ratio > 1 + 1e-6)
        if bad.size == 0:
            continue
        r = np.maximum(REPAIR_MARGIN / ratio[bad], 0.1)
        f = {"velocity": (r, np.ones_like(r), np.ones_like(r)), "acceleration": (np.sqrt(r), r, np.ones_like(r)),
             "jerk": (np.cbrt(r), np.sqrt(r), r)}[q]
        over_pieces.append(bad)
        factors.append(np.stack(f))
    if not over_pieces:
        return None
    pieces = np.concatenate(over_pieces)
    f = np.concatenate(factors, axis=1)
    mid = 0.5 * (traj.breaks[pieces] + traj.breaks[pieces + 1])
    k = np.clip(np.searchsorted(t_via, mid, side="right") - 1, 0, unit.size - 1)
    units = unit[k]
    uniq, inv = np.unique(units, return_inverse=True)
    out = np.ones((3, uniq.size))
    for row in range(3):
        np.minimum.at(out[row], inv, f[row])
    return uniq, out


def _still(jp: JointPath) -> Plan:
    """A program that does not move: the start pose held for its dwells."""
    n = jp.q.shape[1]
    c = np.zeros((1, 6, n))
    c[0, 0] = jp.q[0]
    total = float(np.sum(jp.via.dwell))
    traj = Trajectory(np.array([0.0, total]), c, jp.joint_names, jp.via.line[:1])
    empty = UnitBounds(*(np.zeros(0) for _ in range(4)), np.zeros(0, int), np.zeros(0, int))
    return Plan(traj, np.zeros(len(jp)), np.zeros(0, int), np.zeros(0, int), np.zeros(0), empty, np.zeros(1),
                np.zeros(0, bool))


@dataclass(frozen=True)
class Slowdown:
    """A G-code line whose programmed feed the machine cannot keep everywhere, and why."""

    line: int
    programmed: float  # m/s
    speed: float  # the lowest path speed the limits allow on the line, m/s
    capped: float  # path length (m) on which the limits allow less than the feed
    length: float  # path length of the line (m)
    reason: str  # what sets the lowest speed
    joint: str

    def to_dict(self) -> dict:
        return {"line": self.line, "programmed": self.programmed, "speed": self.speed, "capped_length": self.capped,
                "length": self.length, "reason": self.reason, "joint": self.joint}


def slowdowns(p: Plan, joint_names: tuple[str, ...]) -> list[Slowdown]:
    """Feed moves where a joint limit caps the speed below the programmed feed, one per line."""
    from planner.lookahead import PROGRAMMED, REASONS

    b = p.bounds
    capped = (b.reason != PROGRAMMED) & np.isfinite(b.programmed) & (b.V < b.programmed * 0.999)
    lines = np.unique(p.unit_lines[capped])
    if not lines.size:
        return []
    k = np.minimum(np.searchsorted(lines, p.unit_lines), lines.size - 1)
    on = lines[k] == p.unit_lines  # units of a capped line
    length = np.bincount(k[on], weights=p.unit_length[on], minlength=lines.size)
    capped_length = np.bincount(k[capped], weights=p.unit_length[capped], minlength=lines.size)
    units = np.flatnonzero(capped)
    units = units[np.lexsort((b.V[units], k[units]))]  # by line, then speed (stable: first unit on ties)
    slowest = units[np.concatenate([[True], np.diff(k[units]) != 0])]
    return [Slowdown(int(line), float(b.programmed[u]), float(b.V[u]), float(cl), float(ln), REASONS[b.reason[u]],
                     joint_names[b.joint[u]] if b.joint[u] >= 0 else "")
            for line, u, cl, ln in zip(lines.tolist(), slowest.tolist(), capped_length.tolist(), length.tolist())]
