"""The task-space rows a machine follows: Jacobian rows, velocities [t; ω] and steps between via points.

Normally the kinematics' ``task_rows`` of the 6-vector (v; ω).  When the rotation about the
tool axis is free (tool_rotation = "free" on a numerically solved arm), the rows are the
position and the rotations about the tool's own x and y axes (the axis direction, 2 DoF).
"""
from __future__ import annotations

import numpy as np

from ik.se3 import rotation_steps


def task_rows(J6: np.ndarray, V6: np.ndarray, T_work: np.ndarray, rows, axis_only: bool, steps: bool = True):
    """Task Jacobians (k, m, n), velocities (k, m) and consecutive task steps (k-1, m; without
    ``steps``, None: only the jump check reads them)."""
    dx6 = np.concatenate([np.diff(T_work[:, :3, 3], axis=0), rotation_steps(T_work)], axis=1) if steps else None
    if not axis_only:
        rows = list(rows)
        return J6[:, rows], V6[:, rows], (dx6[:, rows] if steps else None)
    XY = np.swapaxes(T_work[:, :3, :2], 1, 2)  # (k, 2, 3) the tool's x and y axes
    J = np.concatenate([J6[:, :3], XY @ J6[:, 3:]], axis=1)
    V = np.concatenate([V6[:, :3], np.einsum("kij,kj->ki", XY, V6[:, 3:])], axis=1)
    if not steps:
        return J, V, None
    dx = np.concatenate([dx6[:, :3], np.einsum("kij,kj->ki", XY[:-1], dx6[:, 3:])], axis=1)
    return J, V, dx
