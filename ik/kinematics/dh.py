"""Standard Denavit-Hartenberg chains, vectorised: T_{i-1,i} = Rz(q_i) Tz(d_i) Tx(a_i) Rx(alpha_i)."""
from __future__ import annotations

import numpy as np


def dh_frames(q: np.ndarray, d, a, alpha) -> np.ndarray:
    """(k, n + 1, 4, 4) frames 0..n of the chain for q (k, n); frame 0 is the identity."""
    q = np.atleast_2d(q)
    k, n = q.shape
    out = np.empty((k, n + 1, 4, 4))
    out[:, 0] = np.eye(4)
    for i in range(n):
        c, s = np.cos(q[:, i]), np.sin(q[:, i])
        ca, sa = np.cos(alpha[i]), np.sin(alpha[i])
        A = np.zeros((k, 4, 4))
        A[:, 0, 0], A[:, 0, 1], A[:, 0, 2], A[:, 0, 3] = c, -s * ca, s * sa, a[i] * c
        A[:, 1, 0], A[:, 1, 1], A[:, 1, 2], A[:, 1, 3] = s, c * ca, -c * sa, a[i] * s
        A[:, 2, 1], A[:, 2, 2], A[:, 2, 3] = sa, ca, d[i]
        A[:, 3, 3] = 1.0
        out[:, i + 1] = out[:, i] @ A
    return out


def revolute_jacobian(frames: np.ndarray) -> np.ndarray:
    """(k, 6, n) geometric Jacobian at the last frame's origin: joint i turns about z of frame i-1."""
    z = frames[:, :-1, :3, 2]
    o = frames[:, :-1, :3, 3]
    p = frames[:, -1:, :3, 3]
    return np.concatenate([np.cross(z, p - o), z], axis=2).transpose(0, 2, 1)
