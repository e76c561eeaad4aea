"""Tool-tip position and velocity of a pinocchio model, vectorised over samples.

The program checks need the tool tip p(t) and its velocity J(q) q̇ at
hundreds of thousands of samples.  Here the kinematic chain is walked once
(a handful of joints) while every step is a numpy operation on all samples
at once, vectors stored component-major (3, k) so each step is a few
contiguous elementwise passes; pinocchio's conventions (joint placement times
joint motion, velocities in joint-local frames).  Only 1-DoF revolute and
prismatic joints, the machines' kind.  The URDF model is a second,
independent forward kinematics: :func:`planner.path_check.tool_motion` uses it
only after it agrees with the machine's own on sample poses, and tests
compare it with pinocchio's ``framesForwardKinematics``.
"""
from __future__ import annotations

import numpy as np

#: Samples per vectorised pass (bounds the (3, 3, k) temporaries).
CHUNK = 50_000


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a × b for (3, k) (or (3, 1)) component-major vectors."""
    return np.stack([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def _rot(R: np.ndarray, x: np.ndarray) -> np.ndarray:
    """R x for R (3, 3, k) or (3, 3, 1) and x (3, k)."""
    return R[:, 0] * x[0] + R[:, 1] * x[1] + R[:, 2] * x[2]


def _rot_t(R: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Rᵀ x."""
    return R[0] * x[0] + R[1] * x[1] + R[2] * x[2]


def _matmul(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """A B for (3, 3, k) stacks (either may be (3, 3, 1))."""
    return A[:, 0, None] * B[None, 0] + A[:, 1, None] * B[None, 1] + A[:, 2, None] * B[None, 2]


class FrameMotion:
    """Position and linear velocity of frame ``frame_id`` of ``model`` for machine joints ``joint_names``."""

    def __init__(self, model, frame_id: int, joint_names: tuple[str, ...] = ()):
        frame = model.frames[frame_id]
        self.nv = model.nv
        self.frame_R = np.array(frame.placement.rotation)[:, :, None]
        self.frame_p = np.array(frame.placement.translation)[:, None]
        self.chain = []  # (placement R, placement p, axis (3, 1), revolute, index in v), base to frame
        i = int(frame.parentJoint)
        while i > 0:
            j = model.joints[i]
            if j.nq != 1 or j.nv != 1:
                raise ValueError(f"joint {model.names[i]}: only 1-DoF joints are supported")
            jd = j.createData()
            j.calc(jd, np.zeros(1))
            S = np.array(jd.S).reshape(6)  # motion subspace: linear, angular
            revolute = bool(np.linalg.norm(S[3:]) > 0)
            if revolute and np.linalg.norm(S[:3]) > 1e-12:
                raise ValueError(f"joint {model.names[i]}: helical joints are not supported")
            M = model.jointPlacements[i]
            self.chain.insert(0, (np.array(M.rotation)[:, :, None], np.array(M.translation)[:, None],
                                  (S[3:] if revolute else S[:3])[:, None], revolute, j.idx_v))
            i = int(model.parents[i])
        names = tuple(joint_names)
        if names and all(model.existJointName(n) for n in names):
            self.column = np.array([model.joints[model.getJointId(n)].idx_v for n in names])
        else:
            self.column = np.arange(model.nv)

    def __call__(self, q: np.ndarray, qd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(k, 3) positions and (k, 3) linear velocities of the frame in the model's world frame."""
        pos, vel = np.empty((len(q), 3)), np.empty((len(q), 3))
        for s in range(0, len(q), CHUNK):
            p, v = self._motion(q[s:s + CHUNK], qd[s:s + CHUNK])
            pos[s:s + CHUNK], vel[s:s + CHUNK] = p.T, v.T
        return pos, vel

    def _model(self, x: np.ndarray) -> np.ndarray:
        out = np.zeros((self.nv, x.shape[0]))
        out[self.column] = x.T
        return out

    def _motion(self, q, qd):
        q, qd = self._model(q), self._model(qd)
        k = q.shape[1]
        oR, op = np.broadcast_to(np.eye(3)[:, :, None], (3, 3, k)), np.zeros((3, k))
        v, w = np.zeros((3, k)), np.zeros((3, k))
        for R0, p0, axis, revolute, iv in self.chain:
            if revolute:
                a = axis[:, 0]
                K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
                Rj = np.eye(3)[:, :, None] + K[:, :, None] * np.sin(q[iv]) + (K @ K)[:, :, None] * (1 - np.cos(q[iv]))
                R, p = _matmul(R0, Rj), np.broadcast_to(p0, (3, k))
            else:
                R, p = np.broadcast_to(R0, (3, 3, k)), p0 + _rot(R0, axis * q[iv])
            op = op + _rot(oR, p)
            oR = _matmul(oR, R)
            v, w = _rot_t(R, v + _cross(w, p)), _rot_t(R, w)  # parent motion in the child frame
            if revolute:
                w = w + axis * qd[iv]
            else:
                v = v + axis * qd[iv]
        return op + _rot(oR, self.frame_p), _rot(oR, v + _cross(w, self.frame_p))
