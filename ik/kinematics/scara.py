"""SCARA arms: two-link arm l1, l2 at height h, a quill (prismatic z) and a tool roll about z.

Joints (j1, j2, j3, j4): tool at (x, y) of the two-link arm, height h + j3, orientation
Rz(j1 + j2 + j4) Rx(pi) (tool z points down).  It controls x, y, z and the rotation about the
vertical, so it follows C words only.  Branches: lefty (j2 < 0) and righty (j2 > 0).
"""
from __future__ import annotations

import numpy as np

from ik.kinematics.closed_form import ClosedForm
from ik.kinematics.two_link import two_link_fk, two_link_ik, two_link_jacobian
from ik.se3 import rot, transform

#: the tool axis must point down to within this (rad) for a pose to be reachable
AXIS_TOLERANCE = 1e-9


class Kinematics(ClosedForm):
    task_rows = (0, 1, 2, 5)
    rotary_words = "C"
    branch_names = ("lefty", "righty")

    def __init__(self, spec, limits, frame=None):
        super().__init__(spec, limits, frame)
        self.l1, self.l2, self.h = self.geometry("scara", "j1 j2 j3 j4", ("l1", "l2", "h"))
        self.revolute = np.array([True, True, False, True])

    def fk(self, q):
        q = np.atleast_2d(q)
        x, y = two_link_fk(q[:, 0], q[:, 1], self.l1, self.l2)
        R = rot(2, q[:, 0] + q[:, 1] + q[:, 3]) @ rot(0, np.pi)
        return transform(R, np.stack([x, y, self.h + q[:, 2]], axis=1))

    def jacobian(self, q):
        q = np.atleast_2d(q)
        J = np.zeros((len(q), 6, 4))
        J[:, :2, :2] = two_link_jacobian(q[:, 0], q[:, 1], self.l1, self.l2)
        J[:, 2, 2] = 1.0
        J[:, 5, [0, 1, 3]] = 1.0
        return J

    def branch(self, T, b, seed=None):
        q1, q2 = two_link_ik(T[:, 0, 3], T[:, 1, 3], self.l1, self.l2, -1.0 if b == 0 else 1.0)
        yaw = np.arctan2(T[:, 1, 0], T[:, 0, 0])
        q4 = (yaw - q1 - q2 + np.pi) % (2 * np.pi) - np.pi
        down = np.arccos(np.clip(-T[:, 2, 2], -1.0, 1.0)) <= AXIS_TOLERANCE
        q = np.stack([q1, q2, T[:, 2, 3] - self.h, q4], axis=1)
        return np.where(down[:, None], q, np.nan)

    def branch_of(self, q):
        return (np.sin(np.atleast_2d(q)[:, 1]) > 0).astype(int)
