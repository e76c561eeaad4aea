"""Time-synchronised jerk-limited state-to-state segments with ruckig, as exact cubic pieces.

ruckig (community edition) plans one state-to-state motion per call in a few
microseconds and is time-optimal under velocity, acceleration and jerk bounds;
intermediate waypoints need its Pro edition, so a path is chained segment by
segment.  Each DoF's profile is seven constant-jerk phases (plus an optional
two-phase brake); the phases of all DoFs are merged onto common breakpoints.
"""
from __future__ import annotations

import numpy as np

#: Phases shorter than this (s) are merged into their neighbours.
MIN_PIECE = 1e-12
#: Scale factors on the acceleration and jerk bounds tried in turn when ruckig fails.
RETRY_SHRINK = (1.0, 1.0 - 1e-7, 1.0 - 1e-4)


class SegmentPlanner:
    """Reusable ruckig instance for n DoFs with fixed limits."""

    def __init__(self, vmax: np.ndarray, amax: np.ndarray, jmax: np.ndarray):
        import ruckig

        n = len(vmax)
        self._ruckig = ruckig
        self.n = n
        self.otg = ruckig.Ruckig(n)
        self.inp = ruckig.InputParameter(n)
        self.out = ruckig.Trajectory(n)
        self.inp.max_velocity = list(map(float, vmax))
        self.amax = np.asarray(amax, float)
        self.jmax = np.asarray(jmax, float)
        # Phase synchronisation keeps a straight joint-space line where the boundary
        # states allow it; ruckig falls back to time synchronisation where not.
        self.inp.synchronization = ruckig.Synchronization.Phase
        self.vmax = np.asarray(vmax, float)

    def plan(self, q0, v0, q1, v1, min_duration: float = 0.0, vmax=None, a0=None, a1=None):
        """Breaks (k+1,) relative to the segment start and cubic coeffs (k, 4, n).

        ``vmax`` lowers the velocity bounds for this segment (e.g. to what the feed allows).
        """
        inp = self.inp
        inp.max_velocity = list(map(float, self.vmax if vmax is None else np.minimum(vmax, self.vmax)))
        inp.current_position = list(map(float, q0))
        inp.current_velocity = list(map(float, v0))
        inp.current_acceleration = [0.0] * self.n if a0 is None else list(map(float, a0))
        inp.target_position = list(map(float, q1))
        inp.target_velocity = list(map(float, v1))
        inp.target_acceleration = [0.0] * self.n if a1 is None else list(map(float, a1))
        inp.minimum_duration = float(min_duration) if min_duration > 0 else None
        for shrink in RETRY_SHRINK:
            # ruckig 0.19 fails on boundary cases (e.g. a_max reached at a single
            # instant); bounds a hair tighter are still safe and avoid them.
            inp.max_acceleration = list(map(float, self.amax * shrink))
            inp.max_jerk = list(map(float, self.jmax * shrink))
            try:
                result = self.otg.calculate(inp, self.out)
            except self._ruckig.RuckigError as err:
                result, error = None, err
            if result in (self._ruckig.Result.Working, self._ruckig.Result.Finished):
                return _pieces(self.out)
        reason = result.name if result is not None else str(error).strip().splitlines()[0]
        raise ValueError(f"ruckig could not plan the segment ({reason})")


def _pieces(traj) -> tuple[np.ndarray, np.ndarray]:
    """Merge every DoF's constant-jerk phases onto common breakpoints."""
    phases = []  # per DoF: (start times, p, v, a, j) of each phase
    for prof in traj.profiles[0]:
        t0, p, v, a, j = [], [], [], [], []
        t = 0.0
        brake = prof.brake
        if brake.duration > 0:
            for k in range(2):
                if brake.t[k] > 0:
                    t0.append(t); p.append(brake.p[k]); v.append(brake.v[k])
                    a.append(brake.a[k]); j.append(brake.j[k])
                    t += brake.t[k]
        for k in range(7):
            t0.append(t); p.append(prof.p[k]); v.append(prof.v[k]); a.append(prof.a[k]); j.append(prof.j[k])
            t += prof.t[k]
        phases.append(tuple(map(np.asarray, (t0, p, v, a, j))))
    T = float(traj.duration)
    cuts = np.unique(np.concatenate([ph[0] for ph in phases] + [[0.0, T]]))
    cuts = cuts[(cuts >= 0) & (cuts <= T)]
    keep = np.concatenate([[True], np.diff(cuts) > MIN_PIECE])
    cuts = cuts[keep]
    if cuts[-1] < T - MIN_PIECE:
        cuts = np.append(cuts, T)
    else:
        cuts[-1] = T
    if cuts.size < 2:
        cuts = np.array([0.0, max(T, 0.0)])
    starts = cuts[:-1]
    mids = 0.5 * (cuts[:-1] + cuts[1:])
    coeffs = np.empty((starts.size, 4, len(phases)))
    for d, (t0, p, v, a, j) in enumerate(phases):
        k = np.clip(np.searchsorted(t0, mids, side="right") - 1, 0, t0.size - 1)
        tau = starts - t0[k]
        jj = j[k]
        aa = a[k] + jj * tau
        vv = v[k] + a[k] * tau + 0.5 * jj * tau ** 2
        pp = p[k] + v[k] * tau + 0.5 * a[k] * tau ** 2 + jj * tau ** 3 / 6.0
        coeffs[:, 0, d] = pp
        coeffs[:, 1, d] = vv
        coeffs[:, 2, d] = 0.5 * aa
        coeffs[:, 3, d] = jj / 6.0
    return cuts, coeffs
