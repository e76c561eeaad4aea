"""Standard Denavit-Hartenberg chains, vectorised: T_{i-1,i} = Rz(q_i) Tz(d_i) Tx(a_i) Rx(alpha_i)."""
from __future__ import annotations

import numpy as np


def dh_chain(q: np.ndarray, d, a, alpha) -> list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]]:
    """Frames 0..n of the chain for q (k, n) as their columns (x, y, z axes and origin), each (3, k).

    With the columns r0, r1, r2, p of frame i-1 and y = r1 cos q - r0 sin q, frame i is
    r0' = r0 cos q + r1 sin q, r1' = y cos α + r2 sin α, r2' = r2 cos α - y sin α,
    p' = p + a r0' + d r2: a few vector operations per joint instead of a batched 4 × 4 product.
    """
    q = np.atleast_2d(q)
    k, n = q.shape
    r0, r1, r2 = (np.repeat(np.eye(3)[:, j:j + 1], k, axis=1) for j in range(3))
    p = np.zeros((3, k))
    chain = [(r0, r1, r2, p)]
    for i in range(n):
        c, s = np.cos(q[:, i]), np.sin(q[:, i])
        ca, sa = np.cos(alpha[i]), np.sin(alpha[i])
        y = r1 * c - r0 * s
        r0 = r0 * c + r1 * s
        p = p + a[i] * r0 + d[i] * r2
        r1, r2 = y * ca + r2 * sa, r2 * ca - y * sa
        chain.append((r0, r1, r2, p))
    return chain


def frame_matrix(frame) -> np.ndarray:
    """(k, 4, 4) homogeneous transforms of one frame of :func:`dh_chain`."""
    k = frame[0].shape[1]
    T = np.zeros((k, 4, 4))
    for j, col in enumerate(frame):
        T[:, :3, j] = col.T
    T[:, 3, 3] = 1.0
    return T


def revolute_jacobian(chain) -> np.ndarray:
    """(k, 6, n) geometric Jacobian at the last frame's origin: joint i turns about z of frame i-1
    (its column z × (tip - o), z; the cross product written out as np.cross computes it, into
    the Jacobian's own rows)."""
    tip = chain[-1][3]
    n, k = len(chain) - 1, tip.shape[1]
    J = np.empty((6, k, n))
    d, tmp = np.empty((3, k)), np.empty(k)
    for i, (_, _, z, o) in enumerate(chain[:-1]):
        np.subtract(tip, o, out=d)
        for row, (a, b) in enumerate(((1, 2), (2, 0), (0, 1))):  # z_a d_b - z_b d_a
            np.multiply(z[a], d[b], out=J[row, :, i])
            np.multiply(z[b], d[a], out=tmp)
            J[row, :, i] -= tmp
        J[3:, :, i] = z
    return J.transpose(1, 0, 2)
