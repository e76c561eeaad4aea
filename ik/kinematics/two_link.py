"""The planar two-link arm (links l1, l2 turning about parallel axes), vectorised.

    x = l1 cos q1 + l2 cos(q1 + q2),  y = l1 sin q1 + l2 sin(q1 + q2)
    cos q2 = (x² + y² - l1² - l2²) / (2 l1 l2),  q2 = ±acos(...)
    q1 = atan2(y, x) - atan2(l2 sin q2, l1 + l2 cos q2)
Shared by the 2R, SCARA and UR (shoulder-elbow) closed forms.
"""
from __future__ import annotations

import numpy as np


def two_link_ik(x, y, l1: float, l2: float, elbow_sign: float):
    """q1, q2 (arrays) with sign(q2) = elbow_sign; nan where (x, y) is out of the annulus of reach."""
    c2 = (x * x + y * y - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)
    q2 = np.where(np.abs(c2) > 1.0 + 1e-12, np.nan, elbow_sign * np.arccos(np.clip(c2, -1.0, 1.0)))
    q1 = np.arctan2(y, x) - np.arctan2(l2 * np.sin(q2), l1 + l2 * np.cos(q2))
    return q1, q2


def two_link_fk(q1, q2, l1: float, l2: float):
    """x, y of the tip."""
    return l1 * np.cos(q1) + l2 * np.cos(q1 + q2), l1 * np.sin(q1) + l2 * np.sin(q1 + q2)


def two_link_jacobian(q1, q2, l1: float, l2: float) -> np.ndarray:
    """(k, 2, 2) d(x, y)/d(q1, q2)."""
    s1, c1, s12, c12 = np.sin(q1), np.cos(q1), np.sin(q1 + q2), np.cos(q1 + q2)
    return np.stack([np.stack([-l1 * s1 - l2 * s12, -l2 * s12], -1),
                     np.stack([l1 * c1 + l2 * c12, l2 * c12], -1)], -2)
