"""Piecewise Hermite interpolation: cubic through (q, q̇), quintic through (q, q̇, q̈).

Each interval is the notes' cubic (a2, a3 of the cubic slide; errata 3) or
quintic (errata 2) with the end states as boundary conditions, vectorised over
all intervals at once.  Used to join the states of a timing law into an exact
:class:`Trajectory`, and to turn a sampled trajectory file back into one.
"""
from __future__ import annotations

import numpy as np

from planner.trajectory import Trajectory


def cubic_coefficients(T, q0, q1, v0, v1) -> np.ndarray:
    """(k, 4, n) coefficients a0…a3 of cubics with durations T (k, 1) and end states (k, n)."""
    h = q1 - q0
    c = np.zeros((h.shape[0], 4, h.shape[1]))
    c[:, 0], c[:, 1] = q0, v0
    c[:, 2] = (3 * h - (2 * v0 + v1) * T) / T ** 2
    c[:, 3] = (-2 * h + (v0 + v1) * T) / T ** 3
    return c


def quintic_coefficients(T, q0, q1, v0, v1, a0, a1) -> np.ndarray:
    """(k, 6, n) coefficients a0…a5 of quintics with durations T (k, 1) and end states (k, n)."""
    h = q1 - q0
    c = np.zeros((h.shape[0], 6, h.shape[1]))
    with np.errstate(divide="ignore", invalid="ignore"):
        c[:, 0], c[:, 1], c[:, 2] = q0, v0, 0.5 * a0
        c[:, 3] = (20 * h - (8 * v1 + 12 * v0) * T - (3 * a0 - a1) * T ** 2) / (2 * T ** 3)
        c[:, 4] = (-30 * h + (14 * v1 + 16 * v0) * T + (3 * a0 - 2 * a1) * T ** 2) / (2 * T ** 4)
        c[:, 5] = (12 * h - 6 * (v1 + v0) * T + (a1 - a0) * T ** 2) / (2 * T ** 5)
    c[:, 3:][np.broadcast_to(T[:, :, None] <= 0, c[:, 3:].shape)] = 0.0
    return c


def hermite(t: np.ndarray, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray | None = None,
            joint_names: tuple[str, ...] = (), line: np.ndarray | None = None) -> Trajectory:
    """C¹ cubic (or C² quintic when ``qdd`` is given) pieces through the samples (t: (m,), q: (m, n)).

    ``line`` (m,) gives each sample's source line; a piece takes the line of its end sample.
    """
    t = np.asarray(t, float)
    if t.size < 2:
        raise ValueError("at least two samples are needed")
    T = np.diff(t)[:, None]
    if np.any(T <= 0):
        raise ValueError("sample times must increase")
    if qdd is None:
        c = cubic_coefficients(T, q[:-1], q[1:], qd[:-1], qd[1:])
    else:
        c = quintic_coefficients(T, q[:-1], q[1:], qd[:-1], qd[1:], qdd[:-1], qdd[1:])
    pieces_line = None if line is None else np.asarray(line)[1:]
    return Trajectory(t, c, joint_names, pieces_line)
