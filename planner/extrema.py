"""Where a polynomial piece reaches its extremes: the tools of the exact limit check (planner.piece_check).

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

import numpy as np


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


def derivative_in_u(c: np.ndarray, T: np.ndarray, r: int) -> np.ndarray:
    """Coefficients in u = τ/T of the r-th time derivative of each piece: c_{i+r} (i+r)!/i! T^i."""
    K = c.shape[1]
    k = np.arange(r, K)
    scale = np.array([factorial(j) / factorial(j - r) for j in k])
    return c[:, r:, :] * scale[None, :, None] * (T[:, None] ** np.arange(K - r))[:, :, None]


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
