"""Helpers for the ik tests (imported as a module): via points from poses, A/B/C words from orientations."""
from __future__ import annotations

import numpy as np
from gcode.toolpath import ViaPoints


def via_points(position, rotary=None, tangent=None, rotary_rate=None, line=None) -> ViaPoints:
    """ViaPoints with the given rows (zeros / line numbers 1..k where not given)."""
    position = np.atleast_2d(np.asarray(position, dtype=float))
    k = len(position)
    zeros = np.zeros((k, 3))
    return ViaPoints(
        position=position,
        rotary=zeros if rotary is None else np.atleast_2d(np.asarray(rotary, dtype=float)),
        tangent=zeros if tangent is None else np.atleast_2d(np.asarray(tangent, dtype=float)),
        rotary_rate=zeros if rotary_rate is None else np.atleast_2d(np.asarray(rotary_rate, dtype=float)),
        speed=np.full(k, 0.01), feed=np.full(k, 0.01), segment=np.arange(k) - 1,
        line=np.arange(1, k + 1) if line is None else np.asarray(line), dwell=np.zeros(k),
        tolerance=np.full(k, np.nan),
    )


def rotary_words(R: np.ndarray, R0: np.ndarray) -> np.ndarray:
    """A, B, C (k, 3) with Rz(C) Ry(B) Rx(A) R0 = R, the fixed-axis convention of ik's arms."""
    M = R @ np.swapaxes(R0, -1, -2)
    A = np.arctan2(M[..., 2, 1], M[..., 2, 2])
    B = -np.arcsin(np.clip(M[..., 2, 0], -1, 1))
    C = np.arctan2(M[..., 1, 0], M[..., 0, 0])
    return np.stack([A, B, C], axis=-1)


def line_path(start, end, steps: int) -> np.ndarray:
    """(steps + 1, 3) points evenly along a straight line."""
    s = np.linspace(0.0, 1.0, steps + 1)[:, None]
    return np.asarray(start, float) + s * (np.asarray(end, float) - np.asarray(start, float))
