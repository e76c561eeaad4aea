"""Gains: diagonal K_p, K_v per joint (or per task coordinate) and defaults from a bandwidth.

With K_p = ω² I and K_v = 2ω I the error of a computed-torque loop obeys
ë + 2ω ė + ω² e = 0: critically damped at ω rad/s.  Laws that output torque
directly (PD, augmented PD) get the same bandwidth around the start pose by
scaling with the diagonal of the inertia they drive: M(θ₀) in joint space,
M̃(θ₀) = J⁻ᵀ M J⁻¹ in the workspace.
"""
from __future__ import annotations

import numpy as np

DEFAULT_BANDWIDTH = 20.0  # rad/s


def diagonal(value, n: int, name: str) -> np.ndarray:
    """A gain given as a scalar or one value per coordinate, as an (n,) positive array."""
    arr = np.asarray(value, dtype=float)
    if arr.ndim > 1 or (arr.ndim == 1 and arr.size != n):
        raise ValueError(f"{name} needs 1 or {n} values, got {arr.size}")
    arr = np.broadcast_to(arr, (n,)).copy()
    if not np.all(np.isfinite(arr)) or np.any(arr <= 0):
        raise ValueError(f"{name} must be positive, got {value!r}")
    return arr


def from_bandwidth(omega: float, inertia_diagonal: np.ndarray | None, n: int) -> tuple[np.ndarray, np.ndarray]:
    """(K_p, K_v) critically damped at ``omega``, scaled by ``inertia_diagonal`` when given."""
    scale = np.ones(n) if inertia_diagonal is None else np.asarray(inertia_diagonal, float)
    return omega ** 2 * scale, 2.0 * omega * scale
