"""Any URDF arm: numerical IK by damped least squares (pinocchio), warm-started from the previous point.

Each via point starts from the previous solution (the first from the seed, the home pose), so
the configuration stays on the home's branch as long as the path is continuous.  Redundant
arms (n > 6) add a null-space pull towards home once per point, which keeps the elbow where
home put it.  Converged when the SE(3) error (log6, m and rad) is below ``TOLERANCE``.
"""
from __future__ import annotations

import numpy as np

from ik.errors import MachineError, PointError
from ik.kinematics.base import Kinematics as BaseKinematics

TOLERANCE = 1e-10
MAX_ITERATIONS = 100
NULL_SPACE_GAIN = 0.2


class Kinematics(BaseKinematics):
    """Kinematics of the URDF's tool_frame; FK and Jacobian from pinocchio."""

    def __init__(self, spec, limits, frame):
        super().__init__(spec, limits, frame)
        if frame is None:
            raise MachineError(spec.file, "urdf kinematics needs urdf = \"<file>\" and tool_frame")
        if spec.part_frame is not None:
            raise MachineError(spec.file, "part_frame is supported by closed-form kinematics only")
        model = frame.model
        self.revolute = np.array([model.joints[model.getJointId(n)].shortname().startswith("JointModelR")
                                  for n in self.joint_names])

    def fk(self, q):
        return self.frame.fk(np.atleast_2d(q))

    def jacobian(self, q):
        return self.frame.jacobian(np.atleast_2d(q))

    def solve(self, T, seed, config, rotary=None):
        return dls_path(self.frame, T, seed, redundant=self.n > 6)


def dls_path(frame, T: np.ndarray, seed: np.ndarray, redundant: bool = False) -> np.ndarray:
    """q (k, n) for tool_frame poses T (k, 4, 4), each warm-started from the previous solution."""
    import pinocchio as pin

    model, data, fid = frame.model, frame.data, frame.frame_id
    q = np.array(seed, dtype=float)
    out = np.empty((len(T), model.nq))
    for i, Ti in enumerate(T):
        target = pin.SE3(Ti[:3, :3].copy(), Ti[:3, 3].copy())
        if redundant:
            q = _null_space_step(frame, q, seed)
        q = dls_point(model, data, fid, target, q)
        if q is None:
            raise PointError(i, f"damped least squares did not reach the pose at ({', '.join(f'{x:.6g}' for x in Ti[:3, 3])}) m "
                                f"in the base frame to {TOLERANCE:g} in {MAX_ITERATIONS} iterations (out of reach or singular)")
        out[i] = q
    return out


def dls_point(model, data, fid: int, target, q0: np.ndarray, tol: float = TOLERANCE, iterations: int = MAX_ITERATIONS):
    """One pose: Gauss-Newton on log6 with damping that vanishes as the error does; None if it fails."""
    import pinocchio as pin

    q = q0.copy()
    for _ in range(iterations):
        pin.framesForwardKinematics(model, data, q)
        iMd = data.oMf[fid].actInv(target)
        err = pin.log6(iMd).vector
        e2 = float(err @ err)
        if e2 < tol * tol:
            return q
        J = pin.computeFrameJacobian(model, data, q, fid, pin.ReferenceFrame.LOCAL)
        J = pin.Jlog6(iMd.inverse()) @ J
        lam = 1e-12 + 1e-2 * e2
        dq = J.T @ np.linalg.solve(J @ J.T + lam * np.eye(6), err)
        q = pin.integrate(model, q, dq)
    return None


def _null_space_step(frame, q: np.ndarray, home: np.ndarray) -> np.ndarray:
    """Move q towards home inside the Jacobian's null space (the tool does not move to first order)."""
    J = frame.jacobian(q[None, :])[0]
    P = np.eye(len(q)) - np.linalg.pinv(J) @ J
    return q + NULL_SPACE_GAIN * P @ (home - q)
