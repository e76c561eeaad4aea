"""Scalar root finders for the profile planners (bracketed, so they cannot wander off)."""
from __future__ import annotations

import math


def illinois(f, a: float, b: float, fa: float, fb: float) -> float:
    """Root of f in [a, b] with f(a) f(b) <= 0 (regula falsi, Illinois variant)."""
    if fa == 0:
        return a
    if fb == 0:
        return b
    side, c = 0, b
    for _ in range(100):
        c = (a * fb - b * fa) / (fb - fa)
        fc = f(c)
        if fc == 0 or abs(b - a) <= 4e-16 * max(abs(a), abs(b)):
            return c
        if fc * fb > 0:
            b, fb = c, fc
            if side == -1:
                fa /= 2
            side = -1
        else:
            a, fa = c, fc
            if side == 1:
                fb /= 2
            side = 1
    return c


def newton(f, df, lo: float, hi: float) -> float:
    """Root of f, monotone on [lo, hi] with f(lo) >= 0 > f(hi): Newton steps kept inside
    the bracket, bisection when a step leaves it (callers accept either side of the root)."""
    x = 0.5 * (lo + hi)
    for _ in range(60):
        fx = f(x)
        if fx >= 0:
            lo = x
        else:
            hi = x
        d = df(x)
        step = x - fx / d if d != 0 else 0.5 * (lo + hi)
        x_new = step if lo < step < hi else 0.5 * (lo + hi)
        if abs(x_new - x) <= 1e-15 * x or hi - lo <= 1e-15 * hi:
            return x_new
        x = x_new
    return x


def cubic_roots(p: float, q: float) -> list[float]:
    """Real roots of t^3 + p t + q = 0 (Cardano; trigonometric form for three roots)."""
    disc = (q / 2) ** 2 + (p / 3) ** 3
    if disc >= 0:
        r = math.sqrt(disc)
        return [math.copysign(abs(-q / 2 + r) ** (1 / 3), -q / 2 + r) +
                math.copysign(abs(-q / 2 - r) ** (1 / 3), -q / 2 - r)]
    m = 2 * math.sqrt(-p / 3)
    phi = math.acos(max(-1.0, min(1.0, 3 * q / (p * m))))
    return [m * math.cos((phi - 2 * math.pi * k) / 3) for k in range(3)]
