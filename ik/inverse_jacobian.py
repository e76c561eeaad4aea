"""Joint directions at the via points: dθ/ds = J⁻¹ [t; ω], damped near singularities.

Batched over all via points.  Below ``EPSILON`` the smallest singular value is damped
with the variable factor λ² = (1 - (σ/ε)²) λ_max² (Nakamura and Hanafusa's damped least
squares), so the joint rates stay bounded where J⁻¹ would blow up; elsewhere it is the exact
(least-squares, for redundant or over-determined tasks minimum-norm) inverse.
"""
from __future__ import annotations

import numpy as np

EPSILON = 0.02
LAMBDA_MAX = 0.02


def damped_pinv(J: np.ndarray, epsilon: float = EPSILON, lambda_max: float = LAMBDA_MAX):
    """Damped pseudo-inverses (k, n, m) of J (k, m, n), and sigma_min (k,) of each J.

    A square J whose sigma_min (from the eigenvalues of JᵀJ) is clear of ``epsilon``
    needs no damping: its inverse is J⁻¹ (a batched inverse, cheaper than the SVD);
    the others take the batched SVD.  Where every J is the same matrix, it is inverted once
    and the (read-only) result broadcast: LAPACK inverts each matrix of a batch alone, so
    the values are those of the batch.
    """
    k, m, n = J.shape
    if k > 1 and (J == J[0]).all():  # one Jacobian for all (a Cartesian machine): its inverse once
        Jp, sigma_min = damped_pinv(J[:1], epsilon, lambda_max)
        return np.broadcast_to(Jp, (k, n, m)), np.repeat(sigma_min, k)
    if m != n:
        return _svd_pinv(J, epsilon, lambda_max)
    lam = np.linalg.eigvalsh(np.swapaxes(J, 1, 2) @ J)[:, 0]
    sigma_min = np.sqrt(np.maximum(lam, 0.0))
    regular = sigma_min > epsilon * (1.0 + 1e-6)
    if regular.all():  # (the usual case: no gather and scatter of the matrices)
        return np.linalg.inv(J), sigma_min
    Jp = np.empty((k, n, m))
    Jp[regular] = np.linalg.inv(J[regular])
    near = ~regular
    if near.any():
        Jp[near], sigma_min[near] = _svd_pinv(J[near], epsilon, lambda_max)
    return Jp, sigma_min


def _svd_pinv(J: np.ndarray, epsilon: float, lambda_max: float):
    U, S, Vt = np.linalg.svd(J, full_matrices=False)
    sigma_min = S[:, -1]
    lam2 = np.where(sigma_min < epsilon, (1.0 - (sigma_min / epsilon) ** 2) * lambda_max ** 2, 0.0)
    inv = S / (S * S + lam2[:, None])
    inv = np.where(S > 0, inv, 0.0)
    return (np.swapaxes(Vt, 1, 2) * inv[:, None, :]) @ np.swapaxes(U, 1, 2), sigma_min


#: via points per batched SVD (bounds the memory of long programs)
CHUNK = 32768


def rates_and_steps(J: np.ndarray, V: np.ndarray, dx: np.ndarray, steps: bool = True):
    """dq/ds (k, n) = J⁺V, sigma_min (k,), and the joint steps J⁺Δx (k-1, n) each task step dx
    (k-1, m) explains (the larger of its two ends), chunk by chunk; without ``steps``, None for them."""
    k, _, n = J.shape
    dq, sigma = np.empty((k, n)), np.empty(k)
    a, b = np.empty((max(k - 1, 0), n)), np.empty((max(k - 1, 0), n))
    for s in range(0, k, CHUNK):
        e = min(s + CHUNK, k)
        Jp, sigma[s:e] = damped_pinv(J[s:e])
        dq[s:e] = np.einsum("knm,km->kn", Jp, V[s:e])
        if not steps:
            continue
        hi = min(e, k - 1)  # steps i in [s, hi) start here
        a[s:hi] = np.einsum("knm,km->kn", Jp[:hi - s], dx[s:hi])
        lo = max(s, 1)  # steps i - 1 for i in [lo, e) end here
        b[lo - 1:e - 1] = np.einsum("knm,km->kn", Jp[lo - s:], dx[lo - 1:e - 1])
    return dq, sigma, (np.maximum(np.abs(a), np.abs(b)) if steps else None)
