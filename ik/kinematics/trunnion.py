"""Table-table 5-axis mills (XYZ spindle, A tilting cradle, C rotary table; LinuxCNC's xyzac-trt).

The G-code frame rides on the table: programmed X Y Z are the tool tip on the part, A and C
the table angles.  Machine frame M: the spindle tip is at the joints (x, y, z); the A axis is
parallel to X through ``a_axis_y``, ``a_axis_z``; the C axis is the cradle's z axis through
the table origin, ``table_z`` along the cradle's z from the A axis.  Here the kinematics'
base frame is the table frame, so FK is the tool pose relative to the part:
    M_T_table(A, C) = Tr(0, a_y, a_z) Rx(A) Tr(0, 0, table_z) Rz(C),
    table_T_tool    = M_T_table⁻¹ Tr(x, y, z)       (the spindle does not rotate).
Joints in the URDF's (pinocchio's) order: a, c, x, y, z.
IK is unique: A, C from the orientation (or the programmed words, kept as written so a
C move of -340° stays one), x, y, z = M_T_table (A, C) p.
"""
from __future__ import annotations

import numpy as np

from ik.kinematics.closed_form import ClosedForm
from ik.se3 import inverse, rot, transform

GEOMETRY = ("a_axis_y", "a_axis_z", "table_z")


class Kinematics(ClosedForm):
    rotary_words = "AC"
    never_singular = True
    branch_names = ("trunnion",)

    def __init__(self, spec, limits, frame=None):
        super().__init__(spec, limits, frame)
        a_axis_y, a_axis_z, self.table_z = self.geometry("trunnion", "a c x y z", GEOMETRY)
        self.pivot = np.array([0.0, a_axis_y, a_axis_z])
        self.revolute = np.array([True, True, False, False, False])
        self.work_R_base = inverse(spec.base_T_work)[:3, :3]

    def table_pose(self, A, C) -> np.ndarray:
        """(k, 4, 4) the table frame in the machine frame."""
        R_a = rot(0, A)
        origin = self.pivot + R_a[:, :, 2] * self.table_z
        return transform(R_a @ rot(2, C), origin)

    def fk(self, q):
        q = np.atleast_2d(q)
        return inverse(self.table_pose(q[:, 0], q[:, 1])) @ transform(np.eye(3), q[:, 2:])

    def jacobian(self, q):
        """Twist of the tool relative to the table, table axes: the table turning at ω moves the tool at -ω."""
        q = np.atleast_2d(q)
        M = self.table_pose(q[:, 0], q[:, 1])
        Rt = np.swapaxes(M[:, :3, :3], 1, 2)
        x = q[:, 2:]
        ax = np.broadcast_to([1.0, 0.0, 0.0], x.shape)
        cz = M[:, :3, 2]
        J = np.zeros((len(q), 6, 5))
        J[:, :3, 2:] = Rt
        for col, axis, point in ((0, ax, self.pivot), (1, cz, M[:, :3, 3])):
            J[:, :3, col] = np.einsum("kij,kj->ki", Rt, -np.cross(axis, x - point))
            J[:, 3:, col] = np.einsum("kij,kj->ki", Rt, -axis)
        return J

    def branch(self, T, b, seed=None):
        Rm = np.swapaxes(T[:, :3, :3], 1, 2)  # = Rx(A) Rz(C)
        A = np.arctan2(-Rm[:, 1, 2], Rm[:, 2, 2])
        C = np.arctan2(-Rm[:, 0, 1], Rm[:, 0, 0])
        return self._joints(T, A, C)

    def _joints(self, T, A, C):
        xyz = (self.table_pose(A, C) @ T)[:, :3, 3]
        return np.concatenate([A[:, None], C[:, None], xyz], axis=1)

    def branch_of(self, q):
        return np.zeros(len(np.atleast_2d(q)), dtype=int)

    def solve(self, T, seed, config, rotary=None):
        if rotary is None:
            return super().solve(T, seed, config)
        return self._joints(T, rotary[:, 0], rotary[:, 2])

    def orientation(self, rotary):
        """The tool (fixed in the machine) seen from the part: (Rx(A) Rz(C))ᵀ, in work axes."""
        A, _, C = rotary.T
        return self.work_R_base @ rot(2, -C) @ rot(0, -A)

    def angular_rate(self, rotary, rate):
        _, _, C = rotary.T
        w = -np.array([0.0, 0.0, 1.0]) * rate[:, 2:3] - rot(2, -C)[:, :, 0] * rate[:, 0:1]
        return w @ self.work_R_base.T
