"""The one interface every kinematics module implements (in the spirit of Klipper's klippy/kinematics).

A module's ``Kinematics`` class maps joint positions q (k, n) to the pose of the machine's
tool_frame (the flange) in its base frame and back.  The Machine adds the work frame, the
TCP offset, the via-point bookkeeping and the checks; a module only knows its geometry.
"""
from __future__ import annotations

import numpy as np

from ik.errors import MachineError
from ik.jointpath import JointLimits
from ik.machine_file import MachineSpec
from ik.se3 import rot


class Kinematics:
    """Base class: forward kinematics, Jacobian, IK, and how A/B/C words orient the tool.

    task_rows: the rows of the 6-vector twist (v; w) the joints control (the rest follow).
    rotary_words: the rotary G-code words (subset of "ABC") the machine can follow.
    never_singular: the Jacobian has full rank everywhere (sigma_min reported as inf).
    revolute: (n,) bool, angular joints (continuous modulo 2 pi); the rest are prismatic.
    continuous: (n,) bool, revolute joints without position limits (a URDF's continuous joints):
    their angle runs on past ±pi and whole turns, and the IK keeps it continuous along the path.
    branch_names: names of the closed-form branches (empty for numerical IK).
    """

    task_rows: tuple = (0, 1, 2, 3, 4, 5)
    rotary_words: str = "ABC"
    never_singular: bool = False
    branch_names: tuple = ()

    def __init__(self, spec: MachineSpec, limits: JointLimits, frame=None):
        self.spec = spec
        self.limits = limits
        self.frame = frame  # ik.model.FrameKinematics of the URDF's tool_frame, when there is a URDF
        self.joint_names = tuple(str(j["name"]) for j in spec.joints)
        self.revolute = np.zeros(len(self.joint_names), dtype=bool)

    @property
    def continuous(self) -> np.ndarray:
        return self.revolute & np.isinf(self.limits.position).all(axis=1)

    @property
    def n(self) -> int:
        return len(self.joint_names)

    def geometry(self, kind: str, joints: str, keys: tuple[str, ...]) -> tuple[float, ...]:
        """The machine file's [geometry] values ``keys``, after checking that the machine has
        the joints ``joints`` (space-separated) and every key; MachineError naming what is missing."""
        names = joints.split()
        missing = [k for k in keys if k not in self.spec.geometry]
        if missing or self.n != len(names):
            raise MachineError(f"{kind} kinematics needs joints {', '.join(names)} and [geometry] "
                                               f"{', '.join(keys)} (missing: {', '.join(missing) or 'none'}; "
                                               f"the file has {self.n} joints)", file=self.spec.file)
        return tuple(float(self.spec.geometry[k]) for k in keys)

    def fk(self, q: np.ndarray) -> np.ndarray:
        """(k, 4, 4) poses of the tool_frame in the base frame."""
        raise NotImplementedError

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        """(k, 6, n) geometric Jacobian at the tool_frame origin, base axes, linear rows first."""
        raise NotImplementedError

    def fk_jacobian(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Both at once (modules override it when they share the work)."""
        return self.fk(q), self.jacobian(q)

    def solve(self, T: np.ndarray, seed: np.ndarray, config: str | None, rotary=None) -> np.ndarray:
        """Joint positions (k, n) placing the tool_frame at T (k, 4, 4), continuing from ``seed``.

        ``rotary`` (k, 3) are the programmed A, B, C, for machines whose joints they drive directly.
        Raises ik.errors.PointError(index, message) for a pose it cannot reach on the branch.
        """
        raise NotImplementedError

    def orientation(self, rotary: np.ndarray) -> np.ndarray:
        """Tool orientation in the work frame for A, B, C (k, 3): Rz(C) Ry(B) Rx(A) R0 (fixed axes).
        (A program without rotary words has one row k times: it is computed once.)"""
        if _one_row(rotary):
            return np.repeat(self.orientation(rotary[:1]), len(rotary), axis=0)
        A, B, C = rotary.T
        return rot(2, C) @ rot(1, B) @ rot(0, A) @ self.spec.tool_orientation

    def angular_rate(self, rotary: np.ndarray, rate: np.ndarray) -> np.ndarray:
        """Angular velocity (k, 3) of ``orientation`` per unit path for d(A, B, C)/ds = ``rate``."""
        if _one_row(rotary) and _one_row(rate):
            return np.repeat(self.angular_rate(rotary[:1], rate[:1]), len(rotary), axis=0)
        A, B, C = rotary.T
        Rz, Rzy = rot(2, C), rot(2, C) @ rot(1, B)
        return (np.array([0.0, 0.0, 1.0]) * rate[:, 2:3] + Rz[:, :, 1] * rate[:, 1:2] + Rzy[:, :, 0] * rate[:, 0:1])


def _one_row(x: np.ndarray) -> bool:
    """Every row of x (k, m), k > 1, has the first row's bits (so a rowwise function of it has the
    first row's result on every row)."""
    if len(x) < 2:
        return False
    bits = np.ascontiguousarray(x, dtype=float).view(np.uint64)
    return bool((bits == bits[:1]).all())
