"""Maxima, minima and their first index along a short axis, by elementwise folds.

numpy reduces along a short axis (the 3 or 6 joints of a (k, n) array, the probes of a
(k, m, n) one) one tiny row at a time, 5-10x slower than the elementwise
``maximum``/``minimum`` of whole slices.  Folding the slices gives the same values as
``x.max(axis)`` / ``x.min(axis)`` (a maximum is exact whatever the order; ±0 as numpy
has them; NaN wherever a NaN is met, its sign bit aside) and the same index as
``x.argmin(axis)`` / ``x.argmax(axis)`` (the first of equal values; the first NaN, as
numpy counts NaN least for argmin and greatest for argmax).
"""
from __future__ import annotations

import numpy as np


def _slices(x, axis: int):
    x = np.moveaxis(np.asarray(x), axis, 0)
    if x.shape[0] == 0:
        raise ValueError("zero-size axis: no maximum or minimum")
    return x


def fold_max(x, axis: int = -1, initial=None) -> np.ndarray:
    """``np.max(x, axis, initial=initial)`` as a fold of ``np.maximum`` over the slices."""
    x = np.moveaxis(np.asarray(x), axis, 0) if initial is not None else _slices(x, axis)
    out = np.full(x.shape[1:], initial, dtype=np.result_type(x, initial)) if initial is not None else x[0].copy()
    for part in x if initial is not None else x[1:]:
        np.maximum(out, part, out=out)
    return out


def fold_min(x, axis: int = -1) -> np.ndarray:
    """``np.min(x, axis)`` as a fold of ``np.minimum`` over the slices."""
    x = _slices(x, axis)
    out = x[0].copy()
    for part in x[1:]:
        np.minimum(out, part, out=out)
    return out


def fold_argmin(x, axis: int = -1) -> np.ndarray:
    """``np.argmin(x, axis)``: the first index of the least value along ``axis``, a NaN least."""
    return _fold_arg(x, axis, np.less)


def fold_argmax(x, axis: int = -1) -> np.ndarray:
    """``np.argmax(x, axis)``: the first index of the greatest value along ``axis``, a NaN greatest."""
    return _fold_arg(x, axis, np.greater)


def _fold_arg(x, axis: int, beats) -> np.ndarray:
    """The first index along ``axis`` of the value no other ``beats`` (np.less, np.greater);
    the first NaN wins over any number, as numpy's argmin and argmax count it."""
    x = _slices(x, axis)
    best = x[0].copy()
    index = np.zeros(best.shape, np.intp)
    for i in range(1, x.shape[0]):
        part = x[i]
        take = beats(part, best) | (np.isnan(part) & ~np.isnan(best))
        np.copyto(best, part, where=take)
        index[take] = i
    return index
