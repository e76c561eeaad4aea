"""Cartesian XYZ machines (mills, routers, printers): each joint moves the tool along one base axis."""
from __future__ import annotations

import numpy as np

from ik.kinematics.closed_form import ClosedForm
from ik.se3 import transform


class Kinematics(ClosedForm):
    """q = (x, y, z) of the tool_frame in the base frame: identity kinematics, one branch."""

    task_rows = (0, 1, 2)
    rotary_words = ""
    never_singular = True
    branch_names = ("cartesian",)

    def fk(self, q):
        q = np.atleast_2d(q)
        return transform(np.broadcast_to(np.eye(3), (len(q), 3, 3)), q[:, :3])

    def jacobian(self, q):
        J = np.zeros((len(np.atleast_2d(q)), 6, 3))
        J[:, [0, 1, 2], [0, 1, 2]] = 1.0
        return J

    def branch(self, T, b, seed=None):
        return T[:, :3, 3].copy()

    def branch_of(self, q):
        return np.zeros(len(q), dtype=int)
