"""Where each piece of a trajectory reaches its extremes: the exact instants to check limits at.

A piece's r-th derivative is a polynomial in τ ∈ [0, T]; its extremes lie at
the ends or where the (r+1)-th derivative vanishes.  Sampling on a grid
misses peaks between samples (toppra's grid-point-only constraints are the
cautionary tale); adding these instants to the verifier's grid makes the
peak / limit ratios exact for polynomial pieces.  Roots are found in the
normalised variable u = τ / T: closed form up to degree 2, companion-matrix
eigenvalues (batched) above.
"""
from __future__ import annotations

from math import factorial

import numpy as np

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


def stationary_times(traj: Trajectory, bounds: dict | None = None) -> np.ndarray:
    """Sorted instants inside pieces where a joint's derivative of some order is extreme.

    bounds: order -> (centre (n,), half-width (n,)) of that derivative's limits; only pieces
    that could reach them are solved: those where Λ · max |x - centre| over NODES exceeds the
    half-width (Λ the Lebesgue constant of the nodes, so no piece that can is skipped).
    Without bounds, every piece and the orders 0-3.
    """
    c = traj.coeffs
    P, K, n = c.shape
    T = np.diff(traj.breaks)
    bounds = bounds if bounds is not None else {r: None for r in range(4)}
    out = []
    for r, bound in bounds.items():
        m = K - 2 - r  # degree of the (r+1)-th derivative
        if m < 1:
            continue
        d = _derivative_in_u(c, T, r)  # (P, K - r, n): the r-th derivative in u
        if bound is None or K - 1 - r > NODES.size - 1:
            chosen = np.ones((P, n), bool)
        else:
            centre, half = bound
            vals = np.einsum("pkn,uk->pun", d, NODES[:, None] ** np.arange(K - r)[None, :])
            lam = LEBESGUE
            chosen = lam * np.abs(vals - centre).max(axis=1) > half * (1 - 1e-9)
        piece, joint = np.nonzero(chosen)
        if piece.size == 0:
            continue
        e = d[piece, 1:, joint] * np.arange(1, K - r)[None, :]  # (r+1)-th derivative in u
        u = _roots_in_unit_interval(e)
        row, root = np.nonzero(np.isfinite(u))
        out.append(traj.breaks[piece[row]] + u[row, root] * T[piece[row]])
    return np.unique(np.concatenate(out)) if out else np.zeros(0)


def piece_ends(traj: Trajectory, r: int) -> np.ndarray:
    """(P, n) r-th derivative of every piece at its own end τ = T (the left limit at the next
    breakpoint, which evaluating at the breakpoint - the next piece - does not see)."""
    return _derivative_in_u(traj.coeffs, np.diff(traj.breaks), r).sum(axis=1)


def _derivative_in_u(c: np.ndarray, T: np.ndarray, r: int) -> np.ndarray:
    """Coefficients in u = τ/T of the r-th time derivative of each piece: c_{i+r} (i+r)!/i! T^i."""
    K = c.shape[1]
    k = np.arange(r, K)
    scale = np.array([factorial(j) / factorial(j - r) for j in k])
    return c[:, r:, :] * scale[None, :, None] * (T[:, None] ** np.arange(K - r))[:, :, None]


def _roots_in_unit_interval(e: np.ndarray) -> np.ndarray:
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
