"""Joint directions at the via points: dθ/ds = J⁻¹ [t; ω], damped near singularities.

Batched SVD over all via points.  Below ``EPSILON`` the smallest singular value is damped
with the variable factor λ² = (1 - (σ/ε)²) λ_max² (Nakamura and Hanafusa's damped least
squares), so the joint rates stay bounded where J⁻¹ would blow up; elsewhere it is the exact
(least-squares, for redundant or over-determined tasks minimum-norm) inverse.
"""
from __future__ import annotations

import numpy as np

EPSILON = 0.02
LAMBDA_MAX = 0.02


def damped_pinv(J: np.ndarray, epsilon: float = EPSILON, lambda_max: float = LAMBDA_MAX):
    """Damped pseudo-inverses (k, n, m) of J (k, m, n), and sigma_min (k,) of each J (one batched SVD)."""
    U, S, Vt = np.linalg.svd(J, full_matrices=False)
    sigma_min = S[:, -1]
    lam2 = np.where(sigma_min < epsilon, (1.0 - (sigma_min / epsilon) ** 2) * lambda_max ** 2, 0.0)
    inv = S / (S * S + lam2[:, None])
    inv = np.where(S > 0, inv, 0.0)
    return (np.swapaxes(Vt, 1, 2) * inv[:, None, :]) @ np.swapaxes(U, 1, 2), sigma_min
