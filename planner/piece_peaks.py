"""Peak |q̇|, |q̈|, |q⃛| of every piece of a trajectory, for the planner's repair loop.

Per piece of degree ≤ 5: the jerk is at most quadratic, so its peak is at an
end or at the vertex; the acceleration at most cubic, its peak at an end or a
root of the (quadratic) jerk; the velocity, the smoothest of the three, is
taken at the ends and the middle.  Vectorised over all pieces; the independent
report still comes from planner.verify (planner.piece_check), with its own exact extremes.
"""
from __future__ import annotations

import numpy as np

from planner.trajectory import Trajectory

VELOCITY_SAMPLES = 3


def _poly(c: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Evaluate ascending coefficients c (P, K, n) at x (P, m) → (P, m, n) (Horner, in place)."""
    out = np.repeat(c[:, None, -1, :], x.shape[1], axis=1)
    xs = x[..., None]
    for k in range(c.shape[1] - 2, -1, -1):
        out *= xs
        out += c[:, None, k, :]
    return out


def _derivative(c: np.ndarray) -> np.ndarray:
    k = np.arange(1, c.shape[1])
    return c[:, 1:, :] * k[None, :, None]


def piece_peaks(traj: Trajectory) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(P, n) peak |velocity|, |acceleration|, |jerk| of each piece."""
    c = traj.coeffs
    if c.shape[1] < 6:
        c = np.concatenate([c, np.zeros((c.shape[0], 6 - c.shape[1], c.shape[2]))], axis=1)
    h = np.diff(traj.breaks)[:, None]
    d1 = _derivative(c)
    d2 = _derivative(d1)
    d3 = _derivative(d2)  # jerk: j0 + j1 x + j2 x²
    ends = np.concatenate([np.zeros_like(h), h], axis=1)
    # jerk: ends and vertex x = -j1 / (2 j2)
    with np.errstate(divide="ignore", invalid="ignore"):
        vertex = np.where(d3[:, 2] != 0, -d3[:, 1] / (2 * d3[:, 2]), 0.0)  # (P, n)
    vertex = np.clip(vertex, 0, h)
    jerk = np.maximum(np.abs(_poly(d3, ends)).max(axis=1),
                      np.abs(np.einsum("pkn,pkn->pn", d3, vertex[:, None, :] ** np.arange(3)[None, :, None])))
    # acceleration: ends and the roots of the jerk (quadratic, per joint)
    a2, a1, a0 = d3[:, 2], d3[:, 1], d3[:, 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        disc = np.sqrt(np.maximum(a1 * a1 - 4 * a2 * a0, 0.0))
        r1 = np.where(a2 != 0, (-a1 + disc) / (2 * a2), np.where(a1 != 0, -a0 / a1, 0.0))
        r2 = np.where(a2 != 0, (-a1 - disc) / (2 * a2), 0.0)
    acc = np.abs(_poly(d2, ends)).max(axis=1)
    for r in (r1, r2):
        x = np.clip(np.nan_to_num(r), 0, h)
        acc = np.maximum(acc, np.abs(np.einsum("pkn,pkn->pn", d2, x[:, None, :] ** np.arange(4)[None, :, None])))
    x = h * np.linspace(0, 1, VELOCITY_SAMPLES)[None, :]
    vel = np.abs(_poly(d1, x)).max(axis=1)
    return vel, acc, jerk
