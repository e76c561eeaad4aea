"""Vectorised rigid transforms: elementary rotations, roll-pitch-yaw, homogeneous matrices, pose error."""
from __future__ import annotations

import numpy as np

from gcode.geometry import row_norms


def rot(axis: int, angle) -> np.ndarray:
    """Rotation matrices (k, 3, 3) about coordinate axis 0, 1 or 2 by ``angle`` (k,) rad."""
    a = np.atleast_1d(np.asarray(angle, dtype=float))
    c, s = np.cos(a), np.sin(a)
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    R = np.zeros(a.shape + (3, 3))
    R[..., axis, axis] = 1.0
    R[..., i, i] = c
    R[..., j, j] = c
    R[..., i, j] = -s
    R[..., j, i] = s
    return R


def rpy_matrix(rpy) -> np.ndarray:
    """URDF roll-pitch-yaw: R = Rz(yaw) Ry(pitch) Rx(roll), for (3,) or (k, 3) angles."""
    rpy = np.asarray(rpy, dtype=float)
    flat = rpy.reshape(-1, 3)
    R = rot(2, flat[:, 2]) @ rot(1, flat[:, 1]) @ rot(0, flat[:, 0])
    return R.reshape(rpy.shape[:-1] + (3, 3))


def transform(R=None, p=None) -> np.ndarray:
    """Homogeneous matrices from rotations (..., 3, 3) and translations (..., 3)."""
    if R is None:
        R = np.eye(3)
    if p is None:
        p = np.zeros(3)
    R, p = np.asarray(R, dtype=float), np.asarray(p, dtype=float)
    shape = np.broadcast_shapes(R.shape[:-2], p.shape[:-1])
    T = np.zeros(shape + (4, 4))
    T[..., :3, :3] = R
    T[..., :3, 3] = p
    T[..., 3, 3] = 1.0
    return T


def from_xyz_rpy(xyz, rpy) -> np.ndarray:
    """One 4x4 from a translation and URDF roll-pitch-yaw."""
    return transform(rpy_matrix(rpy), xyz)


def inverse(T: np.ndarray) -> np.ndarray:
    """Inverse of rigid transforms (..., 4, 4)."""
    Rt = np.swapaxes(T[..., :3, :3], -1, -2)
    return transform(Rt, -np.einsum("...ij,...j->...i", Rt, T[..., :3, 3]))


def rotation_angle(R: np.ndarray) -> np.ndarray:
    """Angle (rad) of rotations (..., 3, 3), accurate near zero (from the skew part and the trace)."""
    skew = np.stack([R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0], R[..., 1, 0] - R[..., 0, 1]], -1)
    tr = R[..., 0, 0] + R[..., 1, 1] + R[..., 2, 2]
    return np.arctan2(0.5 * row_norms(skew), 0.5 * (tr - 1.0))


def pose_error(T: np.ndarray, T_ref: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Position error (m) and rotation angle between the frames (rad), per pose."""
    dp = row_norms(T[..., :3, 3] - T_ref[..., :3, 3])
    dR = np.swapaxes(T_ref[..., :3, :3], -1, -2) @ T[..., :3, :3]
    return dp, rotation_angle(dR)


def rotation_steps(T: np.ndarray) -> np.ndarray:
    """Rotation vectors (k-1, 3) between consecutive orientations, in the frame T is given in
    (small-angle: the skew part of R_{i+1} R_iᵀ)."""
    dR = T[1:, :3, :3] @ np.swapaxes(T[:-1, :3, :3], 1, 2)
    return 0.5 * np.stack([dR[:, 2, 1] - dR[:, 1, 2], dR[:, 0, 2] - dR[:, 2, 0], dR[:, 1, 0] - dR[:, 0, 1]], axis=1)
