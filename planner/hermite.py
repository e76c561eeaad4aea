"""Piecewise Hermite interpolation: cubic through (q, q̇), quintic through (q, q̇, q̈).

Each interval is the cubic or quintic of B&M 2008 §2.1 (planner.interp.point_to_point)
with the end states as boundary conditions, all intervals at
once.  Used to join the states of a timing law into an exact
:class:`Trajectory`, for the path spline q(s), and to turn a sampled
trajectory file back into a trajectory.
"""
from __future__ import annotations

import numpy as np

from planner.trajectory import Trajectory


#: Pieces computed at once: the coefficient formulas' temporaries (~1 kB per piece) stay this size.
CHUNK = 32_768


def piece_coefficients(T, q0, q1, v0, v1, a0=None, a1=None) -> np.ndarray:
    """(k, K, n) ascending coefficients of k pieces of durations T (k, 1) between end states
    (k, n): cubics, or quintics when the accelerations are given.  A piece of zero length
    holds its start.  (Each piece's numbers are its own: CHUNK pieces are computed at a time.)"""
    T, q0, q1, v0, v1 = (np.asarray(x, float) for x in (T, q0, q1, v0, v1))
    quintic = a0 is not None
    if quintic:
        a0, a1 = np.asarray(a0, float), np.asarray(a1, float)
    K, P = (6 if quintic else 4), q0.shape[0]
    c = np.empty((P, K, q0.shape[1]))
    for i in range(0, P, CHUNK):
        j = min(i + CHUNK, P)
        ok = T[i:j, 0] > 0
        if ok.all():  # (every piece of the chunk: its rows in place, no gathers)
            at, out = slice(i, j), c[i:j]
        else:
            c[i:j] = 0.0
            c[i:j, 0] = q0[i:j]
            at = np.flatnonzero(ok) + i
            if not at.size:
                continue
            out = np.empty((at.size, K, q0.shape[1]))
        ends = (out, T[at], q0[at], q1[at], v0[at], v1[at])
        _quintic_into(*ends, a0[at], a1[at]) if quintic else _cubic_into(*ends)
        if not isinstance(at, slice):
            c[at] = out
    return c


def _cubic_into(c, T, q0, q1, v0, v1) -> None:
    """Write the cubics' coefficients into c (k, 4, n): the arithmetic of
    planner.interp.point_to_point.cubic_coefficients, operation for operation (the same bits),
    in place: a2 = [3h - (2 v0 + v1) T] / T², a3 = [-2h + (v0 + v1) T] / T³."""
    h = q1 - q0
    c[:, 0], c[:, 1] = q0, v0
    w = 2 * v0
    w += v1
    w *= T
    r = 3 * h
    r -= w
    np.divide(r, T ** 2, out=c[:, 2])
    w = v0 + v1
    w *= T
    r = -2 * h
    r += w
    np.divide(r, T ** 3, out=c[:, 3])


def _quintic_into(c, T, q0, q1, v0, v1, a0, a1) -> None:
    """Write the quintics' coefficients into c (k, 6, n): the arithmetic of
    planner.interp.point_to_point.quintic_coefficients (B&M 2008 §2.1), operation for
    operation (the same bits), in place and without its stacked copy."""
    h = q1 - q0
    T2 = T ** 2
    c[:, 0], c[:, 1] = q0, v0
    np.divide(a0, 2, out=c[:, 2])
    # a3 = [20h - (8 v1 + 12 v0) T - (3 a0 - a1) T²] / (2T³)
    w = 8 * v1
    w += 12 * v0
    w *= T
    r = 20 * h
    r -= w
    u = 3 * a0
    u -= a1
    u *= T2
    r -= u
    np.divide(r, 2 * T ** 3, out=c[:, 3])
    # a4 = [-30h + (14 v1 + 16 v0) T + (3 a0 - 2 a1) T²] / (2T⁴)
    w = 14 * v1
    w += 16 * v0
    w *= T
    r = -30 * h
    r += w
    u = 3 * a0
    u -= 2 * a1
    u *= T2
    r += u
    np.divide(r, 2 * T ** 4, out=c[:, 4])
    # a5 = [12h - 6 (v1 + v0) T + (a1 - a0) T²] / (2T⁵)
    w = v1 + v0
    w *= 6
    w *= T
    r = 12 * h
    r -= w
    u = a1 - a0
    u *= T2
    r += u
    np.divide(r, 2 * T ** 5, out=c[:, 5])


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
    acc = (None, None) if qdd is None else (qdd[:-1], qdd[1:])
    c = piece_coefficients(T, q[:-1], q[1:], qd[:-1], qd[1:], *acc)
    pieces_line = None if line is None else np.asarray(line)[1:]
    return Trajectory(t, c, joint_names, pieces_line)
