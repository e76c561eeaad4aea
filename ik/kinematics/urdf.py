"""Any URDF arm: numerical IK by damped least squares (pinocchio), warm-started from the previous point.

Each via point starts from the previous solution (the first from the seed, the home pose), so
the configuration stays on the home's branch as long as the path is continuous.  Redundant
arms (n > 6) add a null-space pull towards home once per point, which keeps the elbow where
home put it.  Converged when the SE(3) error (log6, m and rad) is below ``TOLERANCE``.
With tool_rotation = "free" the TCP frame is solved for its position and z axis only, a
5-DoF task: the error is the position difference and the rotation θ·(z × z*)/|z × z*| that
turns the tool axis z onto the target's z*, seen along the tool's own x and y (the rotation
about z is no part of it), and the task Jacobian is [J_v; xᵀJ_ω; yᵀJ_ω] at the TCP in world
axes (the rows ik.task gives the planner).  Its steps are damped least squares,
Δq = Jᵀ(JJᵀ + λI)⁻¹e (Nakamura and Hanafusa 1986; Buss 2004, "Introduction to inverse
kinematics with Jacobian transpose, pseudoinverse and damped least squares methods", §5).
So the rotation about the tool axis follows the warm start and the null-space pull, and the
Machine checks its rate.  A joint that turns the TCP about its own axis only (the wrist roll
of a 5-DoF arm such as the SO-101, with the TCP on that axis) moves nothing of the task: it is
held at home (``held``) and the task is solved with the other joints, so a 5-DoF arm's
5 x 4 task Jacobian keeps its full column rank with the tool pointing down.
Continuous joints (no position limits) take, at every point, the turn of the solution nearest
the previous point's angle (the first nearest the seed): the angle runs on past ±pi and whole
turns without a 2 pi jump, as a drive's multi-turn encoder counts it.
"""
from __future__ import annotations

import numpy as np

from gcode.geometry import row_norms
from ik.errors import MachineError, PointError
from ik.kinematics.base import Kinematics as BaseKinematics

TOLERANCE = 1e-10
MAX_ITERATIONS = 100
NULL_SPACE_GAIN = 0.2
#: rows of the local log6 error kept when the rotation about the tool (local z) axis is free
AXIS_ROWS = [0, 1, 2, 3, 4]
ALL_ROWS = [0, 1, 2, 3, 4, 5]


class Kinematics(BaseKinematics):
    """Kinematics of the URDF's tool_frame; FK and Jacobian from pinocchio."""

    def __init__(self, spec, limits, frame):
        super().__init__(spec, limits, frame)
        if frame is None:
            raise MachineError("urdf kinematics needs urdf = \"<file>\" and tool_frame", file=spec.file)
        if spec.part_frame is not None:
            raise MachineError("part_frame is supported by closed-form kinematics only", file=spec.file)
        model = frame.model
        self.revolute = np.array([model.joints[model.getJointId(n)].shortname().startswith("JointModelR")
                                  for n in self.joint_names])
        # tool_rotation = "free": solve for the TCP's position and z axis only (rows 0-4 of its local error)
        self.axis_only = spec.tool_rotation == "free"
        self.held = np.zeros(self.n, dtype=bool)  # joints the 5-DoF task leaves where home has them
        if self.axis_only:
            from ik.model import FrameKinematics

            self.tcp = FrameKinematics(model, model.getFrameId("tcp"), frame.order)
            self.held = self._roll_joints(limits)

    def fk(self, q):
        return self.frame.fk(np.atleast_2d(q))

    def jacobian(self, q):
        return self.frame.jacobian(np.atleast_2d(q))

    def fk_jacobian(self, q):
        return self.frame.fk_jacobian(np.atleast_2d(q))

    def solve(self, T, seed, config, rotary=None):
        if self.axis_only:
            active = ~self.held
            return dls_path(self.tcp, T @ self.spec.flange_T_tool, seed, redundant=active.sum() > 5, rows=AXIS_ROWS,
                            turns=self.continuous, active=active)
        return dls_path(self.frame, T, seed, redundant=self.n > 6, turns=self.continuous)

    def _roll_joints(self, limits) -> np.ndarray:
        """(n,) joints whose 5-DoF task column (position and tool-axis rows) is zero at seeded random
        configurations within the limits: they only turn the TCP about its own axis."""
        rng = np.random.default_rng(0)
        lo = np.clip(limits.position[:, 0], -np.pi, np.pi)
        hi = np.clip(limits.position[:, 1], -np.pi, np.pi)
        q = lo + (hi - lo) * rng.random((8, self.n))
        T, J = self.tcp.fk_jacobian(q)
        XY = np.swapaxes(T[:, :3, :2], 1, 2)
        task = np.concatenate([J[:, :3], XY @ J[:, 3:]], axis=1)
        return np.all(np.abs(task).max(axis=1) < 1e-12, axis=0)


def dls_path(frame, T: np.ndarray, seed: np.ndarray, redundant: bool = False, rows=ALL_ROWS,
             turns: np.ndarray | None = None, active=None) -> np.ndarray:
    """q (k, n) for frame poses T (k, 4, 4), each warm-started from the previous solutions.

    The start of each point (non-redundant arms) is the quadratic extrapolation of the last
    three solutions over the path parameter (arc length plus 0.1 m per radian of tool
    rotation), which on smooth stretches is already within the tolerance; otherwise chord
    steps with the last damped pseudo-inverse follow, and a fresh Jacobian (damped
    Gauss-Newton on log6) whenever a step fails to shrink the error a hundredfold.
    ``rows``: the components of the local log6 error driven to zero (AXIS_ROWS leaves the
    rotation about the frame's z axis free).  ``turns``: (n,) bool, the continuous joints, each
    moved by whole turns onto the solution nearest the previous point's (the seed's) angle.
    AXIS_ROWS selects the 5-DoF task of the module docstring; ``active``: (n,) bool, the joints
    the solver moves (the others stay at the seed).
    """
    import pinocchio as pin

    model, data, fid = frame.model, frame.data, frame.frame_id
    s = np.concatenate([[0.0], np.cumsum(_path_steps(T))])
    out = np.empty((len(T), model.nq))
    solver = (_AxisSolver if rows == AXIS_ROWS else _Solver)(pin, model, data, fid, rows, active)
    q = np.array(seed, dtype=float)
    for i, Ti in enumerate(T):
        target = pin.SE3(Ti)
        if redundant:  # (extrapolating would also extrapolate the null-space pull, and run away)
            q = solver.null_space_step(q, seed, target)
        elif i >= 3:
            q = _extrapolate(s[i - 3:i], out[i - 3:i], s[i])
        q = solver.converge(target, q)
        if q is None:
            where = ", ".join(f"{x:.6g}" for x in Ti[:3, 3])
            raise PointError(i, f"damped least squares did not reach the pose at ({where}) m in the base frame "
                                f"to {TOLERANCE:g} in {MAX_ITERATIONS} iterations (out of reach or singular)")
        if turns is not None and turns.any():
            q = nearest_turn(q, out[i - 1] if i else seed, turns)
        out[i] = q
    return out


def nearest_turn(q: np.ndarray, previous: np.ndarray, turns: np.ndarray) -> np.ndarray:
    """q with its ``turns`` columns moved by whole turns to within pi of ``previous``."""
    q = np.array(q, dtype=float)
    step = q[turns] - previous[turns]
    q[turns] -= TWO_PI * np.round(step / TWO_PI)
    return q


TWO_PI = 2.0 * np.pi


def _path_steps(T: np.ndarray) -> np.ndarray:
    """Distance between consecutive poses: translation plus 0.1 m per radian of rotation."""
    from ik.se3 import rotation_angle

    dp = row_norms(np.diff(T[:, :3, 3], axis=0))
    dR = np.swapaxes(T[:-1, :3, :3], 1, 2) @ T[1:, :3, :3]
    return dp + 0.1 * rotation_angle(dR)


def _extrapolate(s3: np.ndarray, q3: np.ndarray, s: float) -> np.ndarray:
    """Quadratic Lagrange extrapolation of q3 (3, n) at parameters s3 to s; the last q on repeats."""
    s0, s1, s2 = s3
    h = min(s1 - s0, s2 - s1)
    if h <= 1e-12 or s - s2 > 4.0 * (s2 - s0):
        return q3[2].copy()
    w0 = (s - s1) * (s - s2) / ((s0 - s1) * (s0 - s2))
    w1 = (s - s0) * (s - s2) / ((s1 - s0) * (s1 - s2))
    return np.array([w0, w1, 1.0 - w0 - w1]) @ q3


class _Solver:
    """Gauss-Newton / chord iterations on the log6 error of one frame, keeping the last pseudo-inverse.

    Every joint has one coordinate (ik.model refuses others), so q + dq is pinocchio's integrate.
    """

    def __init__(self, pin, model, data, fid, rows=ALL_ROWS, active=None):
        self.pin, self.model, self.data, self.fid, self.rows = pin, model, data, fid, rows
        self.active = np.ones(model.nq, dtype=bool) if active is None else np.asarray(active, bool)
        self.Jp = None  # damped pseudo-inverse of the last Jacobian (local frame, with Jlog6)
        self.J = None

    def error(self, target, q):
        self.pin.forwardKinematics(self.model, self.data, q)
        self.pin.updateFramePlacement(self.model, self.data, self.fid)
        iMd = self.data.oMf[self.fid].actInv(target)
        return iMd, self.pin.log6(iMd).vector[self.rows]

    def refresh(self, q, iMd, e2):
        pin = self.pin
        J = pin.computeFrameJacobian(self.model, self.data, q, self.fid, pin.ReferenceFrame.LOCAL)
        self.J = (pin.Jlog6(iMd.inverse()) @ J)[self.rows][:, self.active]
        self._damp(e2)

    def _damp(self, e2):
        """The damped pseudo-inverse Jᵀ(JJᵀ + λI)⁻¹, λ growing with the squared error (Nakamura and
        Hanafusa 1986): Gauss-Newton near the solution, bounded steps far from it or near a singularity."""
        lam = 1e-12 + 1e-2 * e2
        self.Jp = self.J.T @ np.linalg.inv(self.J @ self.J.T + lam * np.eye(len(self.J)))

    def step(self, q, err):
        out = q.copy()
        out[self.active] += self.Jp @ err  # 1-DoF joints only (ik.model checks), so integrate is addition
        return out

    def converge(self, target, q):
        last = np.inf
        for _ in range(MAX_ITERATIONS):
            iMd, err = self.error(target, q)
            e2 = float(err @ err)
            if e2 < TOLERANCE * TOLERANCE:
                # one more (unchecked, contracting) step: the next point extrapolates from q
                return q if self.Jp is None else self.step(q, err)
            if self.Jp is None or e2 > 1e-2 * last:  # the chord step did not shrink the error enough
                self.refresh(q, iMd, e2)
            last = e2
            q = self.step(q, err)
        return None

    def null_space_step(self, q, home, target):
        """Move q towards home inside the null space of the Jacobian at q (the tool stays, to first order)."""
        iMd, err = self.error(target, q)
        self.refresh(q, iMd, float(err @ err))
        d = (home - q)[self.active]
        out = q.copy()
        out[self.active] += NULL_SPACE_GAIN * (d - self.Jp @ (self.J @ d))
        return out


class _AxisSolver(_Solver):
    """The 5-DoF task (module docstring): position and tool axis, world axes at the TCP."""

    def error(self, target, q):
        pin = self.pin
        pin.forwardKinematics(self.model, self.data, q)
        pin.updateFramePlacement(self.model, self.data, self.fid)
        M = self.data.oMf[self.fid]
        R = M.rotation
        z, z_star = R[:, 2], target.rotation[:, 2]
        c = np.cross(z, z_star)
        s, cos = float(np.linalg.norm(c)), float(z @ z_star)
        angle = np.arctan2(s, cos)
        if s > 1e-300:
            w = c * (angle / s)
        else:  # aligned (no turn) or opposite (half a turn about any axis across z: take x)
            w = R[:, 0] * (np.pi if cos < 0 else 0.0)
        err = np.concatenate([target.translation - M.translation, [R[:, 0] @ w, R[:, 1] @ w]])
        return R, err

    def refresh(self, q, R, e2):
        pin = self.pin
        J = pin.computeFrameJacobian(self.model, self.data, q, self.fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        self.J = np.concatenate([J[:3], R[:, :2].T @ J[3:]])[:, self.active]
        self._damp(e2)
