"""Did the IK reach what the via points ask?  Pose, tool axis and rotary-word checks, per via point.

FK of every solution must match its target within ``SOLVE_TOLERANCE`` (m, rad); anything
further is a pose the machine cannot reach, reported at the first such via point.
"""
from __future__ import annotations

import numpy as np

from gcode.geometry import row_norms
from ik.errors import PointError
from ik.se3 import pose_error, rotation_steps

#: FK(IK(x)) must match the via point this closely (m, rad), else the point is unreachable.
SOLVE_TOLERANCE = 1e-9


def check_rotary_words(rotary: np.ndarray, accepted: str) -> None:
    """PointError at the first A, B or C word the machine cannot follow."""
    for c, word in enumerate("ABC"):
        if word not in accepted and len(rotary) and np.any(rotary[:, c] != 0):
            i = int(np.argmax(rotary[:, c] != 0))
            has = f"follows only the {', '.join(accepted)} word{'s' if len(accepted) > 1 else ''}" if accepted \
                else "has no rotary axes"
            raise PointError(i, f"the program moves the {word} axis to {rotary[i, c]:.6g} rad, but the machine {has}")


def check_pose(T: np.ndarray, T_target: np.ndarray, with_orientation: bool) -> None:
    """PointError where the reached TCP poses miss their targets (position only if not with_orientation)."""
    if not len(T):
        return
    dp, dr = pose_error(T, T_target)
    if not with_orientation:
        dr = np.zeros_like(dr)
    bad = (dp > SOLVE_TOLERANCE) | (dr > SOLVE_TOLERANCE)
    if bad.any():
        i = int(np.argmax(bad))
        raise PointError(i, f"the pose cannot be reached: the closest joint solution misses it by "
                            f"{dp[i]:.3g} m and {dr[i]:.3g} rad")


def check_axis(T: np.ndarray, T_target: np.ndarray, max_rate: float) -> None:
    """PointError where the TCP position or z axis misses its target, or where the free rotation
    about the axis turns faster than ``max_rate`` (rad per m of path)."""
    a, b = T[:, :3, 2], T_target[:, :3, 2]
    axis_err = np.arctan2(row_norms(np.cross(a, b)), np.einsum("ki,ki->k", a, b))
    dp = row_norms(T[:, :3, 3] - T_target[:, :3, 3])
    bad = (axis_err > SOLVE_TOLERANCE) | (dp > SOLVE_TOLERANCE)
    if bad.any():
        i = int(np.argmax(bad))
        raise PointError(i, f"the tool position and axis cannot be reached: missed by {dp[i]:.3g} m "
                            f"and {axis_err[i]:.3g} rad")
    if len(T) > 1:
        turn = np.abs(np.einsum("ki,ki->k", rotation_steps(T), T[1:, :3, 2]))
        ds = row_norms(np.diff(T[:, :3, 3], axis=0))
        fast = turn > max_rate * ds + 1e-9
        if fast.any():
            i = int(np.argmax(fast))
            raise PointError(i + 1, f"the tool turns about its axis by {turn[i]:.3g} rad over {ds[i]:.3g} m "
                                    f"of path, faster than max_tool_rotation_rate = {max_rate:g} rad/m")
