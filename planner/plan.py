"""Time a joint path: via speeds from look-ahead, then one jerk-limited segment per pair of via points."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ik.jointpath import JointLimits, JointPath
from planner.lookahead import SpeedPlan, segment_slopes, via_speeds
from planner.ruckig_segments import SegmentPlanner
from planner.trajectory import Trajectory

#: Boundary velocities are kept this far inside the velocity bound so rounding never crosses it.
VELOCITY_MARGIN = 1e-9


@dataclass(frozen=True)
class Plan:
    """The timed trajectory, the path speeds at the via points that shaped it,
    and the time each via point is reached (before any dwell there)."""

    trajectory: Trajectory
    speeds: SpeedPlan
    via_times: np.ndarray


@dataclass(frozen=True)
class PlanOptions:
    """How to time a joint path (the skeleton has one method: ruckig per segment)."""

    method: str = "ruckig"


class PlanError(Exception):
    """A joint path that cannot be timed; ``line`` names the G-code line."""

    def __init__(self, message: str, line: int = 0):
        super().__init__(message)
        self.line = line


def path_lengths(jp: JointPath) -> np.ndarray:
    """Path length of each segment: tool-tip distance, or the angle of a pure rotary move."""
    dp = np.linalg.norm(np.diff(jp.via.position, axis=0), axis=1)
    dr = np.linalg.norm(np.diff(jp.via.rotary, axis=0), axis=1)
    return np.where(dp > 0, dp, dr)


def plan(jp: JointPath, limits: JointLimits, options: PlanOptions = PlanOptions()) -> Plan:
    """The trajectory through every via point of ``jp`` within ``limits``.

    Each segment's duration is at least what the programmed feed implies
    (length / feed), and no joint moves faster than the feed asks of it
    anywhere on the segment (feed × the steepest |dq/ds| there); the via velocities are θ̇ = ṡ · dq/ds with the path speed
    ṡ from :func:`planner.lookahead.via_speeds`; accelerations are zero at via points.
    """
    if options.method != "ruckig":
        raise PlanError(f"unknown planning method '{options.method}'")
    q, via = jp.q, jp.via
    m, n = q.shape
    ds = path_lengths(jp)
    speeds = via_speeds(q, jp.dq_ds, via.speed, ds, limits.velocity, limits.acceleration)
    qd = np.clip(speeds.speed[:, None] * jp.dq_ds, -limits.velocity * (1 - VELOCITY_MARGIN),
                 limits.velocity * (1 - VELOCITY_MARGIN))
    slope = segment_slopes(q, jp.dq_ds, ds)
    planner = SegmentPlanner(limits.velocity, limits.acceleration, limits.jerk)
    breaks, coeffs, lines = [np.zeros(1)], [], []
    t = 0.0

    def hold(i: int, duration: float):
        nonlocal t
        c = np.zeros((1, 4, n))
        c[0, 0] = q[i]
        coeffs.append(c)
        breaks.append(np.array([t + duration]))
        lines.append(np.array([via.line[i]]))
        t += duration

    arrival = np.zeros(m)
    if via.dwell[0] > 0:
        hold(0, via.dwell[0])
    for i in range(1, m):
        feed = via.feed[i]
        feed_move = np.isfinite(feed) and feed > 0
        min_dur = ds[i - 1] / feed if feed_move else 0.0
        vcap = feed * slope[i - 1] * (1 + VELOCITY_MARGIN) if feed_move else None
        if np.all(q[i] == q[i - 1]) and not np.any(qd[i]) and not np.any(qd[i - 1]) and min_dur == 0:
            pass  # no motion
        else:
            try:
                cuts, c = planner.plan(q[i - 1], qd[i - 1], q[i], qd[i], min_dur, vcap)
            except ValueError as err:
                raise PlanError(str(err), int(via.line[i])) from None
            coeffs.append(c)
            breaks.append(t + cuts[1:])
            lines.append(np.full(c.shape[0], via.line[i]))
            t += cuts[-1]
        arrival[i] = t
        if via.dwell[i] > 0:
            hold(i, via.dwell[i])
    if not coeffs:
        hold(0, 0.0)
    traj = Trajectory(np.concatenate(breaks), np.concatenate(coeffs), jp.joint_names, np.concatenate(lines))
    return Plan(traj, speeds, arrival)
