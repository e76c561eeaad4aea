"""The free rotation about the tool axis (programs on 6-axis arms), chosen along the path.

A 3-axis program fixes the tool axis only (a 5-axis one sets its direction by A/B/C); the
rotation psi about it is the arm's to choose (RoboDK's "robot machining" freedom).
``free_rotation`` picks psi(s) to stay away from singularities and joint limits, smoothly
and within a rate bound |dpsi/ds| <= rate:

1. decision points one grid step's worth of path apart (2 pi / GRID / rate, at most
   ``MAX_DECISIONS``), psi on a grid of ``GRID`` angles; at each, the closed-form IK on the
   machine's branch gives the cost -log(|det J|^(1/n)) (J: the task rows; |det J| is
   Yoshikawa's manipulability) + the sum over joints of 0.01 / (distance to the nearer
   limit) + 0.1 (1 - cos psi) (the fixed orientation when all else is equal); infeasible
   (no solution, outside the limits) costs inf;
2. dynamic programming (Viterbi) over the grid: consecutive decision points may differ by at
   most rate * (path between them), plus a small smoothness cost on the change;
3. the chosen angles are smoothed by a 5-point moving average (which keeps the rate bound)
   and interpolated linearly in s to every via point; dpsi/ds is the central difference
   there (so it stays within the bound, and agrees with the joint path's own differences).
"""
from __future__ import annotations

import numpy as np

from gcode.geometry import row_norms
from ik.consistency import TWO_PI
from ik.errors import PointError
from ik.se3 import rot, transform

GRID = 36
MAX_DECISIONS = 2000
SMOOTHNESS = 0.05  # cost per rad^2 of change between decision points


def free_rotation(machine, position: np.ndarray, R_axis: np.ndarray, rate: float) -> tuple[np.ndarray, np.ndarray]:
    """psi (k,) and dpsi/ds (k,) about the tool axis for tool-tip positions (k, 3) in the work frame
    and the program's tool orientations R_axis (k, 3, 3) (turned by Rz(psi) about their z axis)."""
    s = np.concatenate([[0.0], np.cumsum(row_norms(np.diff(position, axis=0)))])
    grid = np.linspace(-np.pi, np.pi, GRID, endpoint=False)
    dec = _decision_points(s, TWO_PI / GRID / rate)
    cost = _costs(machine, position[dec], R_axis[dec], grid)
    if not np.isfinite(cost).any(axis=1).all():
        i = int(dec[np.argmin(np.isfinite(cost).any(axis=1))])
        raise PointError(i, "no rotation about the tool axis reaches this point on the configuration kept from home")
    try:
        choice = _viterbi(cost, np.diff(s[dec]) * rate)
    except _Stuck as e:
        raise PointError(int(dec[e.at]), f"no rotation about the tool axis keeps the path reachable up to here "
                                          f"within the rate bound {rate:g} rad/m") from None
    psi_dec = np.unwrap(grid[choice])
    if len(psi_dec) >= 5:
        psi_dec = np.convolve(np.pad(psi_dec, 2, mode="edge"), np.full(5, 0.2), mode="valid")
    psi = np.interp(s, s[dec], psi_dec)
    return psi, _slope(psi, s)


def _slope(y: np.ndarray, s: np.ndarray) -> np.ndarray:
    """dy/ds by central differences over the neighbours (one-sided at the ends, 0 where s stands still)."""
    if len(y) < 2:
        return np.zeros(len(y))
    yp, sp = np.concatenate([y[:1], y, y[-1:]]), np.concatenate([s[:1], s, s[-1:]])
    dy, ds = yp[2:] - yp[:-2], sp[2:] - sp[:-2]
    return np.divide(dy, ds, out=np.zeros_like(dy), where=ds > 0)


def _decision_points(s: np.ndarray, grid_step_length: float) -> np.ndarray:
    """Via indices at least one grid step's worth of path apart (the rate bound allows one step there)."""
    spacing = max(s[-1] / MAX_DECISIONS, grid_step_length)
    marks = np.floor(s / spacing)
    dec = np.flatnonzero(np.diff(marks, prepend=-1.0) > 0)
    return np.unique(np.append(dec, len(s) - 1))


def _costs(machine, p: np.ndarray, R_axis: np.ndarray, grid: np.ndarray) -> np.ndarray:
    """(m, G) cost of each grid angle at each decision point (inf where infeasible)."""
    m, G = len(p), len(grid)
    R = R_axis[:, None] @ rot(2, grid)[None]  # (m, G, 3, 3)
    T_work = transform(R, np.broadcast_to(p[:, None, :], (m, G, 3))).reshape(-1, 4, 4)
    T = machine.spec.base_T_work @ T_work @ machine._tool_T_flange
    kin = machine.kin
    q = kin.branch(T, kin.branch_index(machine.home, machine.spec.config))
    ok = ~np.isnan(q).any(axis=1)
    lo, hi = machine.limits.position.T
    known = np.isfinite(lo) & np.isfinite(hi)  # a continuous joint has no range, no margin to keep
    centre = 0.5 * (np.where(known, lo, 0.0) + np.where(known, hi, 0.0))
    qw = np.where(kin.revolute & known, q - TWO_PI * np.round((q - centre) / TWO_PI), q)  # the turn nearest mid-range
    margin = np.where(known, np.minimum(qw - lo, hi - qw), np.inf)
    ok &= (margin > 0).all(axis=1)
    qs = np.where(ok[:, None], q, machine.home)
    det = np.abs(np.linalg.det(kin.jacobian(qs)[:, list(kin.task_rows)]))
    cost = (-np.log(np.maximum(det, 1e-300)) / kin.n + 0.01 * (1.0 / np.maximum(margin, 1e-9)).sum(axis=1)
            + 0.1 * (1.0 - np.cos(np.tile(grid, m))))
    return np.where(ok & (det > 0), cost, np.inf).reshape(m, G)


class _Stuck(Exception):
    def __init__(self, at: int):
        self.at = at


def _viterbi(cost: np.ndarray, max_step: np.ndarray) -> np.ndarray:
    """Grid index per decision point minimising the summed cost under |change| <= max_step (circular grid)."""
    m, G = cost.shape
    delta = TWO_PI / G
    total = cost[0].copy()
    back = np.zeros((m, G), dtype=np.int64)
    offsets = np.arange(-(G // 2), G // 2 + 1)
    for i in range(1, m):
        w = int(np.floor(max_step[i - 1] / delta + 1e-9))
        d = offsets[np.abs(offsets) <= min(w, G // 2)]
        cand = np.stack([np.roll(total, int(o)) for o in d]) + SMOOTHNESS * (d[:, None] * delta) ** 2
        best = np.argmin(cand, axis=0)
        total = cand[best, np.arange(G)] + cost[i]
        if not np.isfinite(total).any():
            raise _Stuck(i)
        back[i] = (np.arange(G) - d[best]) % G
    out = np.empty(m, dtype=np.int64)
    out[-1] = int(np.argmin(total))
    for i in range(m - 1, 0, -1):
        out[i - 1] = back[i, out[i]]
    return out
