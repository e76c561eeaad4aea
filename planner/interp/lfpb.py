"""Linear functions with parabolic blends: given duration, bang-bang, trapezoid, via points.

All are single-joint generators (scalars); ``planner.interp.sync`` lines joints up.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from planner.interp.infeasible import InfeasibleError
from planner.interp.phases import phases_to_trajectory
from planner.trajectory import Trajectory

_EPS = 1e-12


def lfpb(q0: float, q1: float, duration: float, acc: float, t0: float = 0.0) -> Trajectory:
    """LFPB at rest at both ends with duration t_d and blend acceleration |acc| (5.1.1-5.1.4).

    Blend time t_b = t_d/2 - sqrt(acc^2 t_d^2 - 4 acc h) / (2 acc) (5.1.3); an
    acceleration below the bound 4|h|/t_d^2 (5.1.4) has no blend and is rejected.
    """
    h = q1 - q0
    if not duration > 0:
        raise InfeasibleError(f"the duration must be positive, got {duration}")
    acc = abs(acc)
    bound = 4.0 * abs(h) / duration ** 2
    if acc < bound * (1 - 1e-12):
        raise InfeasibleError(
            f"blend acceleration {acc:g} is below the bound 4|h|/t_d^2 = {bound:g} of (5.1.4): "
            f"no parabolic blend covers {abs(h):g} in {duration:g} s")
    sign = 1.0 if h >= 0 else -1.0
    tb = 0.0 if h == 0 else duration / 2 - math.sqrt(max(acc * acc * duration ** 2 - 4 * acc * abs(h), 0.0)) / (2 * acc)
    return phases_to_trajectory(q0, 0.0, [tb, duration - 2 * tb, tb], [0, 0, 0],
                                accelerations=[acc, 0.0, -acc], t0=t0, sign=sign)


def bang_bang(q0: float, q1: float, amax: float, t0: float = 0.0) -> Trajectory:
    """Minimum-time rest-to-rest motion under |acc| <= amax: switch at t_s = sqrt(|h|/amax), t_d = 2 t_s
    (notes, "Minimum time trajectory (bang bang)", from (5.1.3) with equality in (5.1.4))."""
    if not amax > 0:
        raise InfeasibleError(f"amax must be positive, got {amax}")
    ts = math.sqrt(abs(q1 - q0) / amax)
    sign = 1.0 if q1 >= q0 else -1.0
    return phases_to_trajectory(q0, 0.0, [ts, ts], [0, 0], accelerations=[amax, -amax], t0=t0, sign=sign)


@dataclass(frozen=True)
class Trapezoid:
    """Trapezoidal velocity profile (Biagiotti & Melchiorri 2008 sec. 3.2): durations of
    acceleration Ta, cruise Tv, deceleration Td, total T and cruise velocity vlim (signed,
    in the direction of motion)."""

    T: float
    Ta: float
    Tv: float
    Td: float
    vlim: float
    q0: float
    v0: float
    amax: float
    sign: float

    def trajectory(self, t0: float = 0.0) -> Trajectory:
        a = self.amax
        return phases_to_trajectory(self.q0, self.v0, [self.Ta, self.Tv, self.Td], [0, 0, 0],
                                    accelerations=[a, 0.0, -a], t0=t0, sign=self.sign)

    def to_dict(self) -> dict:
        return {k: getattr(self, k) for k in ("T", "Ta", "Tv", "Td", "vlim")}


def trapezoid(q0: float, q1: float, vmax: float, amax: float, v0: float = 0.0, v1: float = 0.0) -> Trapezoid:
    """Minimum-time trapezoidal velocity (the LFPB with the blend at amax and the linear
    part at vmax when reached), with boundary velocities v0, v1.

    Biagiotti & Melchiorri 2008 sec. 3.2 (q1 < q0 by the sign flip of sec. 3.4).  Feasible
    iff the cruise velocity sqrt(amax |h| + (v0^2 + v1^2)/2) is at least each boundary
    velocity in the direction of motion; otherwise the end point would be passed.
    Identical boundary states take no time.
    """
    if not (vmax > 0 and amax > 0):
        raise InfeasibleError(f"vmax and amax must be positive, got {vmax}, {amax}")
    if max(abs(v0), abs(v1)) > vmax * (1 + _EPS):
        raise InfeasibleError(f"boundary velocities {v0:g}, {v1:g} exceed vmax = {vmax:g}")
    s = 1.0 if q1 >= q0 else -1.0
    h, w0, w1 = s * (q1 - q0), s * v0, s * v1
    top = max(w0, w1, 0.0) ** 2
    if amax * h + (w0 * w0 + w1 * w1) / 2 < top * (1 - 1e-12):
        raise InfeasibleError(
            f"the velocity cannot change from {v0:g} to {v1:g} within a displacement of {q1 - q0:g} "
            f"at acceleration {amax:g} without passing the end point")
    if h == 0 and w0 == w1:
        return Trapezoid(0.0, 0.0, 0.0, 0.0, s * max(w0, 0.0), q0, v0, amax, s)
    if h * amax > vmax * vmax - (w0 * w0 + w1 * w1) / 2:
        vlim = vmax
    else:
        vlim = math.sqrt(max(h * amax + (w0 * w0 + w1 * w1) / 2, 0.0))
    Ta, Td = max(vlim - w0, 0.0) / amax, max(vlim - w1, 0.0) / amax
    # cruise covers what the ramps do not (zero when vmax is not reached)
    Tv = max((h - (w0 + vlim) / 2 * Ta - (w1 + vlim) / 2 * Td) / vlim, 0.0) if vlim == vmax else 0.0
    return Trapezoid(Ta + Tv + Td, Ta, Tv, Td, s * vlim, q0, v0, amax, s)


@dataclass(frozen=True)
class LFPBVia:
    """LFPB through via points: per point the blend time and (signed) acceleration, first and
    last included; per segment the linear velocity and duration (notes 5.1.5-5.1.7)."""

    times: np.ndarray
    theta: np.ndarray
    blend_times: np.ndarray
    blend_accelerations: np.ndarray
    linear_velocities: np.ndarray
    linear_durations: np.ndarray

    def trajectory(self) -> Trajectory:
        """Blend 0, linear 01, blend 1, ..., blend f: one piece each, rest at both ends."""
        n = self.theta.size
        durations = np.zeros(2 * n - 1)
        durations[0::2], durations[1::2] = self.blend_times, self.linear_durations
        accs = np.zeros(2 * n - 1)
        accs[0::2] = self.blend_accelerations
        return phases_to_trajectory(float(self.theta[0]), 0.0, durations, np.zeros_like(durations),
                                    accelerations=accs, t0=float(self.times[0]))

    def to_dict(self) -> dict:
        return {k: getattr(self, k).tolist() for k in
                ("blend_times", "blend_accelerations", "linear_velocities", "linear_durations")}


def lfpb_via(times, theta, acc) -> LFPBVia:
    """LFPB interpolating the first and last points and approximating the via points (Craig).

    ``acc`` is |theta_ddot_b|, one for all points or one per point.  Interior points (5.1.5):
    theta_dot_jk = (theta_k - theta_j) / t_d_jk, theta_ddot_k = sgn(theta_dot_kl - theta_dot_jk) |a_k|,
    t_b_k = (theta_dot_kl - theta_dot_jk) / theta_ddot_k, t_jk = t_d_jk - t_b_j/2 - t_b_k/2.
    First segment (5.1.6): t_b0 = t_d01 - sqrt(t_d01^2 - 2 (theta_1 - theta_0) / theta_ddot_0);
    last segment (5.1.7) mirrored.  Blends must fit: a negative square-root argument or a
    negative linear duration means the acceleration is too low, which is reported.
    """
    t = np.asarray(times, float)
    th = np.asarray(theta, float)
    n = th.size
    if n < 2 or t.shape != th.shape:
        raise ValueError("need at least two points and one time per point")
    td = np.diff(t)
    if np.any(td <= 0):
        raise InfeasibleError("the times must be strictly increasing")
    A = np.abs(np.broadcast_to(np.asarray(acc, float), (n,))).astype(float)
    if A.size != n or np.any(A <= 0):
        raise InfeasibleError("give one positive acceleration, or one per point")
    tb, acc_b, vel = np.zeros(n), np.zeros(n), np.zeros(n - 1)
    if n == 2:
        vel[0], tb[0], tb[1] = _single_segment(th[1] - th[0], td[0], A[0], A[1])
        acc_b[0], acc_b[1] = (np.sign(vel[0]) * A[0], -np.sign(vel[0]) * A[1])
        lin = np.array([td[0] - tb[0] - tb[1]])
    else:
        acc_b[0] = np.sign(th[1] - th[0]) * A[0]
        tb[0] = _end_blend(th[1] - th[0], td[0], acc_b[0], 0)
        vel[0] = (th[1] - th[0]) / (td[0] - tb[0] / 2)
        acc_b[-1] = np.sign(th[-2] - th[-1]) * A[-1]
        tb[-1] = _end_blend(th[-1] - th[-2], td[-1], -acc_b[-1], n - 1)
        vel[-1] = (th[-1] - th[-2]) / (td[-1] - tb[-1] / 2)
        vel[1:-1] = np.diff(th)[1:-1] / td[1:-1]
        dv = np.diff(vel)
        acc_b[1:-1] = np.sign(dv) * A[1:-1]
        tb[1:-1] = np.divide(dv, acc_b[1:-1], out=np.zeros_like(dv), where=dv != 0)
        lin = td - tb[:-1] / 2 - tb[1:] / 2
        lin[0] -= tb[0] / 2
        lin[-1] -= tb[-1] / 2
    bad = np.flatnonzero(lin < -1e-12 * td)
    if bad.size:
        k = int(bad[0])
        raise InfeasibleError(
            f"the blends at points {k} and {k + 1} overlap (linear duration {lin[k]:.4g} s < 0): "
            f"the blend acceleration is too low for {td[k]:g} s between them")
    return LFPBVia(t, th, tb, acc_b, vel, np.maximum(lin, 0.0))


def _end_blend(h: float, td: float, acc: float, point: int) -> float:
    """t_b of a first (5.1.6) or last (5.1.7) blend, which lies wholly inside its segment."""
    if h == 0:
        return 0.0
    disc = td * td - 2 * h / acc
    if disc < 0:
        raise InfeasibleError(
            f"the blend acceleration {abs(acc):g} at point {point} is too low to cover "
            f"{abs(h):g} in {td:g} s (needs at least {2 * abs(h) / td ** 2:g})")
    return td - math.sqrt(disc)


def _single_segment(h: float, td: float, a0: float, a1: float) -> tuple[float, float, float]:
    """Two end blends on one segment: v (t_d - v/(2 a0) - v/(2 a1)) = h, as (5.1.3) for a0 = a1."""
    if h == 0:
        return 0.0, 0.0, 0.0
    c = (1 / a0 + 1 / a1) / 2
    disc = td * td - 4 * abs(h) * c
    if disc < 0:
        raise InfeasibleError(
            f"the blend accelerations are too low to cover {abs(h):g} in {td:g} s (5.1.4)")
    v = math.copysign((td - math.sqrt(disc)) / (2 * c), h)
    return v, abs(v) / a0, abs(v) / a1
