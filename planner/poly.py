"""The polynomial kernel of piecewise trajectories: derivatives, roots and extremes of pieces.

Used by the planner (the peaks of its pieces, to cap speeds and repair) and by
the verifier's exact limit check (verify.pieces).

A piece's r-th derivative is a polynomial in τ ∈ [0, T]; its extremes lie at
the ends or where the (r+1)-th derivative vanishes.  Sampling on a grid
misses peaks between samples (toppra's grid-point-only constraints are the
cautionary tale); checking at these instants makes the peak / limit ratios
exact for polynomial pieces, and the Lebesgue constant of a few fixed nodes
tells which pieces cannot reach a limit and need no roots.  Roots are found in
the normalised variable u = τ / T: closed form up to degree 2, companion-matrix
eigenvalues (batched) above.
"""
from __future__ import annotations

from math import factorial

from typing import TYPE_CHECKING

import numpy as np

from planner.folds import fold_max

if TYPE_CHECKING:
    from planner.trajectory import Trajectory


#: Coefficients smaller than this, relative to the largest of their polynomial on [0, 1], are zero.
REL_ZERO = 1e-12
#: Roots whose imaginary part is below this (in u) count as real.
IMAG_TOL = 1e-9


#: Nodes (fractions of a piece) at which a piece is evaluated to decide whether it can reach a limit.
NODES = np.array([0.0, 0.125, 0.375, 0.625, 0.875, 1.0])


def lebesgue_constant(nodes: np.ndarray) -> float:
    """max over [0, 1] of sum |ℓ_i(u)| for interpolation on ``nodes``: |p| ≤ Λ · max |p(nodes)|
    for every polynomial p of degree below the number of nodes (p is its own interpolant)."""
    x = nodes
    u = np.linspace(0, 1, 20001)[:, None]
    L = np.ones((u.shape[0], x.size))
    for i in range(x.size):
        for j in range(x.size):
            if i != j:
                L[:, i] *= (u[:, 0] - x[j]) / (x[i] - x[j])
    return float(np.abs(L).sum(axis=1).max())


#: The nodes' Lebesgue constant, with a margin for its evaluation on a grid.
LEBESGUE = 1.01 * lebesgue_constant(NODES)


def derivative_scale(K: int, order: int) -> np.ndarray:
    """k!/(k-order)! for k = order .. K-1: d^order/dτ^order of τ^k is that times τ^(k-order)."""
    return np.array([factorial(k) / factorial(k - order) for k in range(order, K)], float)


def derivative(c: np.ndarray, order: int = 1) -> np.ndarray:
    """Ascending coefficients (P, K - order, n) in τ of the ``order``-th derivative of pieces c (P, K, n)."""
    return c[:, order:, :] * derivative_scale(c.shape[1], order)[None, :, None]


def derivative_in_u(c: np.ndarray, T: np.ndarray, r: int) -> np.ndarray:
    """Coefficients in u = τ/T of the r-th time derivative of each piece: c_{i+r} (i+r)!/i! T^i."""
    K = c.shape[1]
    return derivative(c, r) * (T[:, None] ** np.arange(K - r))[:, :, None]


def end_values(c: np.ndarray, T: np.ndarray, order: int = 0) -> np.ndarray:
    """(P, n) the ``order``-th derivative of each piece at its end τ = T."""
    return derivative_in_u(c, T, order).sum(axis=1)


def evaluate(c: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Evaluate ascending coefficients c (P, K, n) at x (P, m) → (P, m, n) (Horner, in place)."""
    out = np.repeat(c[:, None, -1, :], x.shape[1], axis=1)
    xs = x[..., None]
    for k in range(c.shape[1] - 2, -1, -1):
        out *= xs
        out += c[:, None, k, :]
    return out


def quadratic_peak(c0: np.ndarray, c1: np.ndarray, c2: np.ndarray, h: np.ndarray) -> np.ndarray:
    """max |c0 + c1 x + c2 x²| over x ∈ [0, h] (elementwise): at an end or at the vertex."""
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        vertex = np.clip(np.where(c2 != 0, -c1 / (2 * c2), 0.0), 0.0, h)
    at = lambda x: np.abs(c0 + (c1 + c2 * x) * x)  # noqa: E731
    return np.maximum(np.maximum(at(np.zeros_like(vertex)), at(h + np.zeros_like(vertex))), at(vertex))


def roots_in_unit_interval(e: np.ndarray) -> np.ndarray:
    """Real roots in (0, 1) of the polynomials sum_i e[p, i] u^i, as (N, deg) with nan padding."""
    N, d1 = e.shape
    big = np.abs(e).max(axis=1, keepdims=True)
    e = np.where(np.abs(e) <= REL_ZERO * np.where(big > 0, big, 1.0), 0.0, e)
    nz = e != 0
    degree = np.where(nz.any(axis=1), d1 - 1 - np.argmax(nz[:, ::-1], axis=1), 0)
    out = np.full((N, max(d1 - 1, 1)), np.nan)
    for deg in np.unique(degree):
        rows = np.flatnonzero(degree == deg)
        if deg == 0 or rows.size == 0:
            continue
        a = e[rows, :deg + 1]
        if deg == 1:
            roots = (-a[:, 0] / a[:, 1])[:, None]
        elif deg == 2:
            disc = a[:, 1] ** 2 - 4 * a[:, 2] * a[:, 0]
            sq = np.sqrt(np.where(disc >= 0, disc, np.nan))
            # numerically stable pair: q = -(b + sign(b) sq) / 2, roots q/a and c/q
            q = -0.5 * (a[:, 1] + np.where(a[:, 1] >= 0, sq, -sq))
            roots = np.column_stack([q / a[:, 2], np.divide(a[:, 0], q, out=np.full(q.shape, np.nan), where=q != 0)])
        else:
            comp = np.zeros((rows.size, deg, deg))
            comp[:, 1:, :-1] = np.eye(deg - 1)
            comp[:, :, -1] = -a[:, :deg] / a[:, deg:deg + 1]
            ev = np.linalg.eigvals(comp)
            roots = np.where(np.abs(ev.imag) < IMAG_TOL, ev.real, np.nan)
        roots = np.where((roots > 0) & (roots < 1), roots, np.nan)
        out[rows, :roots.shape[1]] = roots
    return out


VELOCITY_SAMPLES = 3


#: Pieces whose peaks are found at once (the working arrays, ~2 kB per piece, stay this size).
PEAK_CHUNK = 32_768


def piece_peaks(traj: "Trajectory") -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(P, n) peak |velocity|, |acceleration|, |jerk| of each piece (PEAK_CHUNK pieces at a time:
    each piece's peaks are its own)."""
    return coefficient_peaks(traj.coeffs, np.diff(traj.breaks)[:, None])


def coefficient_peaks(c: np.ndarray, h: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """piece_peaks of pieces with coefficients c (P, K, n) and durations h (P, 1), any
    selection of a trajectory's pieces: the same numbers as for the whole."""
    P, n = c.shape[0], c.shape[2]
    out = tuple(np.empty((P, n)) for _ in range(3))
    for i in range(0, P, PEAK_CHUNK):
        for o, x in zip(out, _piece_peaks(c[i:i + PEAK_CHUNK], h[i:i + PEAK_CHUNK])):
            o[i:i + PEAK_CHUNK] = x
    return out


def _piece_peaks(c: np.ndarray, h: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """piece_peaks of the pieces with coefficients c (k, K, n) and durations h (k, 1)."""
    if c.shape[1] < 6:
        c = np.concatenate([c, np.zeros((c.shape[0], 6 - c.shape[1], c.shape[2]))], axis=1)
    d1, d2, d3 = derivative(c, 1), derivative(c, 2), derivative(c, 3)  # jerk: j0 + j1 x + j2 x²
    ends = np.concatenate([np.zeros_like(h), h], axis=1)
    jerk = quadratic_peak(d3[:, 0], d3[:, 1], d3[:, 2], h)
    # acceleration: ends and the roots of the jerk (quadratic, per joint)
    a2, a1, a0 = d3[:, 2], d3[:, 1], d3[:, 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        disc = np.sqrt(np.maximum(a1 * a1 - 4 * a2 * a0, 0.0))
        r1 = np.where(a2 != 0, (-a1 + disc) / (2 * a2), np.where(a1 != 0, -a0 / a1, 0.0))
        r2 = np.where(a2 != 0, (-a1 - disc) / (2 * a2), 0.0)
    acc = fold_max(np.abs(evaluate(d2, ends)), 1)
    for r in (r1, r2):
        x = np.clip(np.nan_to_num(r), 0, h)
        acc = np.maximum(acc, np.abs(np.einsum("pkn,pkn->pn", d2, x[:, None, :] ** np.arange(4)[None, :, None])))
    x = h * np.linspace(0, 1, VELOCITY_SAMPLES)[None, :]
    vel = fold_max(np.abs(evaluate(d1, x)), 1)
    return vel, acc, jerk
