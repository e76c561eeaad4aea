"""Multi-joint synchronisation: every joint arrives together, at the slowest joint's
minimum duration, each joint replanned (not time-scaled) within its own limits.

Notes, "Types of trajectory: multi dof / synchronization".  Scaling time by a factor
would also scale the boundary velocities; instead each faster joint is recomputed
with a lowered velocity limit (its cruise velocity) that makes its duration the common
one, keeping its amax, jmax and boundary velocities.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from planner.interp.double_s import DoubleS, double_s, double_s_optimal
from planner.interp.ramps import displacement, ramp, ramps
from planner.interp.roots import illinois
from planner.interp.infeasible import InfeasibleError
from planner.interp.lfpb import lfpb, trapezoid
from planner.interp.phases import stack
from planner.trajectory import Trajectory


class BlockedDuration(InfeasibleError):
    """No profile of this family lasts exactly the requested time (e.g. v0 = v1 = vmax and
    no displacement: any motion but standing still must turn back, which takes a while);
    ``next_duration`` is the shortest attainable longer one (None if there is none)."""

    def __init__(self, message: str, next_duration: float | None):
        super().__init__(message)
        self.next_duration = next_duration


@dataclass(frozen=True)
class Synchronized:
    """The common duration T and each joint's profile (a DoubleS, or the LFPB's
    Trajectory); ``trajectory`` stacks them, computed on first use."""

    T: float
    profiles: tuple
    names: tuple | None = None

    @cached_property
    def trajectory(self) -> Trajectory:
        return stack([p if isinstance(p, Trajectory) else p.trajectory() for p in self.profiles], self.names)


def _per_joint(*arrays):
    out = np.broadcast_arrays(*[np.atleast_1d(np.asarray(a, float)) for a in arrays])
    return [a.astype(float) for a in out]


def synchronize_lfpb(q0, q1, vmax, amax, names=None) -> Synchronized:
    """Rest-to-rest trapezoids: T = max of the joints' minimum durations; every joint then
    is the LFPB of duration T with blend acceleration amax (5.1.3), whose linear
    velocity is at most vmax because T is at least its minimum duration."""
    q0, q1, vmax, amax = _per_joint(q0, q1, vmax, amax)
    T = max(trapezoid(a, b, v, acc).T for a, b, v, acc in zip(q0, q1, vmax, amax))
    if T == 0:  # no joint moves
        parts = tuple(Trajectory(np.array([0.0, 0.0]), np.array([[a]])) for a in q0)
        return Synchronized(0.0, parts, names)
    parts = tuple(lfpb(a, b, T, acc) for a, b, acc in zip(q0, q1, amax))
    return Synchronized(T, parts, names)


def synchronize_double_s(q0, q1, v0, v1, vmax, amax, jmax, optimal: bool = False, names=None) -> Synchronized:
    """Double S for every joint ending together at T = the largest minimum duration
    (book algorithm, or time-optimal with ``optimal``).  Faster joints are recomputed
    with a lower velocity limit (``stretch_double_s``)."""
    q0, q1, v0, v1, vmax, amax, jmax = _per_joint(q0, q1, v0, v1, vmax, amax, jmax)
    plan = double_s_optimal if optimal else double_s
    fastest = []
    for j in range(q0.size):
        try:
            fastest.append(plan(q0[j], q1[j], v0[j], v1[j], vmax[j], amax[j], jmax[j]))
        except InfeasibleError as e:
            raise InfeasibleError(f"joint {j}: {e}") from None
    T = max(p.T for p in fastest)
    for _ in range(2 * q0.size + 2):  # a blocked duration moves T up; then replan every joint
        try:
            profiles = [p if p.T >= T * (1 - 1e-12) else
                        _stretch_joint(j, q0[j], q1[j], v0[j], v1[j], vmax[j], amax[j], jmax[j], T, p.vlim)
                        for j, p in enumerate(fastest)]
            break
        except BlockedDuration as e:
            T = e.next_duration
    else:
        raise InfeasibleError("no common duration found for the joints")
    return Synchronized(T, tuple(profiles), names)


def _stretch_joint(j, *args):
    try:
        return stretch_double_s(*args)
    except BlockedDuration as e:
        if e.next_duration is None:
            raise InfeasibleError(f"joint {j}: {e}") from None
        raise


_SCAN = np.concatenate([np.geomspace(1e-12, 0.05, 60), np.linspace(0.05, 1.0, 80)[1:]])


def _family(vc, h, v0, v1, amax, jmax):
    """Durations of the double S v0 -> vc, cruise at vc, vc -> v1 covering h (vectorised);
    nan where the cruise time would be negative."""
    t1, t2 = (ramps(dv, amax, jmax)[1] for dv in (np.abs(vc - v0), np.abs(v1 - vc)))
    Tv = (h - displacement(vc, v0, v1, amax, jmax)) / vc
    Tv = np.where(Tv > -1e-12 * (1 + t1 + t2), np.maximum(Tv, 0.0), np.nan)  # rounding
    return t1 + t2 + Tv


def stretch_double_s(q0: float, q1: float, v0: float, v1: float, vmax: float, amax: float,
                     jmax: float, T: float, fastest: float | None = None) -> DoubleS:
    """A double S of duration exactly T (at least the joint's minimum) with the same
    boundary states and limits: the cruise velocity vc (|vc| <= vmax) is solved for, with
    the shortest ramps v0 -> vc and vc -> v1 and a cruise making up the displacement.
    Among the solutions the fastest cruise in the direction of motion is preferred.
    ``fastest``: the peak velocity of the joint's minimum-time profile, if known."""
    h = q1 - q0
    vc = None
    t0, t1 = ramp(abs(v0), amax, jmax)[1], ramp(abs(v1), amax, jmax)[1]
    left = h - (v0 * t0 + v1 * t1) / 2  # what ramps through zero velocity leave to cruise
    stop_fits = abs(left) <= 1e-12 * (1 + abs(h) + vmax * T)  # the ramps through zero cover h exactly
    if stop_fits and T >= t0 + t1:
        vc = 0.0  # stop, wait, leave
    slow = left / (T - t0 - t1) if T > t0 + t1 else 0.0  # the slow cruise near zero, to first order
    for guess in ([fastest, None] if fastest is not None else [None]) if vc is None else ():
        vc = _cruise_velocity(h, v0, v1, vmax, amax, jmax, T, guess, slow)
        if vc is not None:
            break
    if vc is None:
        # T may sit at the very minimum of a branch of the family, where no scan brackets a root
        edge = _family_minimum(h, v0, v1, vmax, amax, jmax, T * (1 - 1e-9))
        if edge is not None and abs(edge[0] - T) <= 1e-9 * T:
            vc = edge[1]
    if vc is None:
        later = [d for d in (_next_duration(h, v0, v1, vmax, amax, jmax, T),
                             t0 + t1 if stop_fits and t0 + t1 > T else None) if d is not None]
        raise BlockedDuration(f"no double S within the limits joins the boundary states in exactly {T:g} s",
                              min(later) if later else None)
    Tj1, Ta = ramp(abs(vc - v0), amax, jmax)
    Tj2, Td = ramp(abs(v1 - vc), amax, jmax)
    return DoubleS(T, Ta, max(T - Ta - Td, 0.0), Td, Tj1, Tj2, vc, math.copysign(jmax * Tj1, vc - v0),
                   math.copysign(jmax * Tj2, v1 - vc), q0, v0)


def _cruise_velocity(h, v0, v1, vmax, amax, jmax, T, fastest, slow) -> float | None:
    """The fastest cruise velocity of duration T on the scan, in the direction of motion
    first; ``fastest`` (default: the time-optimal peak velocity, whose duration is at most
    T) and ``slow`` (a first-order estimate of a slow cruise) join the scan so that
    durations near the minimum and long ones are bracketed."""
    if fastest is None:
        fastest = double_s_optimal(0.0, h, v0, v1, vmax, amax, jmax).vlim
    direction = 1.0 if h >= 0 else -1.0
    for side in (direction, -direction):
        extra = [v for v in (fastest, slow / 2, slow, 2 * slow) if v * side > 0 and abs(v) <= vmax]
        vc = np.sort(np.concatenate([side * vmax * _SCAN, extra]))[::int(side)]
        f = _family(vc, h, v0, v1, amax, jmax) - T
        ok = np.isfinite(f)
        brackets = np.flatnonzero(ok[:-1] & ok[1:] & (f[:-1] * f[1:] <= 0))
        if brackets.size:
            i = int(brackets[-1])
            g = lambda x: _duration(x, h, v0, v1, amax, jmax) - T  # noqa: E731
            return illinois(g, float(vc[i]), float(vc[i + 1]), float(f[i]), float(f[i + 1]))
    return None


def _duration(vc: float, h: float, v0: float, v1: float, amax: float, jmax: float) -> float:
    """Scalar ``_family``."""
    _, t1 = ramp(abs(vc - v0), amax, jmax)
    _, t2 = ramp(abs(v1 - vc), amax, jmax)
    tv = (h - (v0 + vc) / 2 * t1 - (vc + v1) / 2 * t2) / vc
    if tv <= -1e-12 * (1 + t1 + t2):
        return math.nan
    return t1 + t2 + max(tv, 0.0)


def _next_duration(h, v0, v1, vmax, amax, jmax, T) -> float | None:
    """The shortest duration above T of the cruise-velocity family."""
    found = _family_minimum(h, v0, v1, vmax, amax, jmax, T)
    return None if found is None else found[0]


def _family_minimum(h, v0, v1, vmax, amax, jmax, T) -> tuple[float, float] | None:
    """(duration, cruise velocity): the least T(vc) > T on the scan, refined by
    golden-section search about that sample."""
    vc = np.concatenate([vmax * _SCAN, -vmax * _SCAN])
    durations = _family(vc, h, v0, v1, amax, jmax)
    ok = np.isfinite(durations) & (durations > T)
    if not ok.any():
        return None
    i = int(np.flatnonzero(ok)[np.argmin(durations[ok])])
    side = vc[i] / abs(vc[i])
    k = i % _SCAN.size
    lo, hi = side * vmax * _SCAN[max(k - 1, 0)], side * vmax * _SCAN[min(k + 1, _SCAN.size - 1)]
    best, best_vc = float(durations[i]), float(vc[i])
    g = 0.5 * (np.sqrt(5) - 1)
    for _ in range(60):
        a, b = hi - g * (hi - lo), lo + g * (hi - lo)
        fa, fb = (_duration(x, h, v0, v1, amax, jmax) for x in (a, b))
        fa, fb = (f if np.isfinite(f) and f > T else np.inf for f in (fa, fb))
        if min(fa, fb) < best:
            best, best_vc = (fa, a) if fa < fb else (fb, b)
        if fa < fb:
            hi = b
        else:
            lo = a
    return best, best_vc
