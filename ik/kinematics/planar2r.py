"""The notes' two-link planar arm drawing in its plane, with a prismatic pen/spindle lift along z.

Joints (shoulder, elbow, z): tool at (x, y) of the two-link arm l1, l2 and height z; the tool's
rotation about z (q1 + q2) is not controlled.  Branches: elbow-up (q2 < 0, the elbow on the +y
side of the base-tool line seen from +z) and elbow-down (q2 > 0).
"""
from __future__ import annotations

import numpy as np

from ik.kinematics.closed_form import ClosedForm
from ik.kinematics.two_link import two_link_fk, two_link_ik, two_link_jacobian
from ik.se3 import rot, transform


class Kinematics(ClosedForm):
    task_rows = (0, 1, 2)
    rotary_words = ""
    branch_names = ("elbow-up", "elbow-down")

    def __init__(self, spec, limits, frame=None):
        super().__init__(spec, limits, frame)
        self.l1, self.l2 = self.geometry("planar-2r", "shoulder elbow z", ("l1", "l2"))
        self.revolute = np.array([True, True, False])

    def fk(self, q):
        q = np.atleast_2d(q)
        x, y = two_link_fk(q[:, 0], q[:, 1], self.l1, self.l2)
        return transform(rot(2, q[:, 0] + q[:, 1]), np.stack([x, y, q[:, 2]], axis=1))

    def jacobian(self, q):
        q = np.atleast_2d(q)
        J = np.zeros((len(q), 6, 3))
        J[:, :2, :2] = two_link_jacobian(q[:, 0], q[:, 1], self.l1, self.l2)
        J[:, 2, 2] = 1.0
        J[:, 5, :2] = 1.0
        return J

    def branch(self, T, b, seed=None):
        q1, q2 = two_link_ik(T[:, 0, 3], T[:, 1, 3], self.l1, self.l2, -1.0 if b == 0 else 1.0)
        return np.stack([q1, q2, T[:, 2, 3]], axis=1)

    def branch_of(self, q):
        return (np.sin(np.atleast_2d(q)[:, 1]) > 0).astype(int)
