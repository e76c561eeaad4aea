"""Accumulates toolpath rows (from the block interpreter) and column chunks (from the
vectorised fast path) in program order, then builds one :class:`Toolpath`."""
from __future__ import annotations

import numpy as np

from .toolpath import Toolpath

# row layout: kind, start(3), end(3), center(3), axis(3), angle, rot0(3), rot1(3),
#             feed, duration, tolerance, line
ROW_WIDTH = 24
NAN = float("nan")
NAN3 = (NAN, NAN, NAN)


class SegmentBuffer:
    def __init__(self) -> None:
        self.rows: list[tuple] = []
        self.chunks: list[np.ndarray] = []

    def __len__(self) -> int:
        return len(self.rows) + sum(c.shape[0] for c in self.chunks)

    def extend_rows(self, rows: list[tuple]) -> None:
        self.rows.extend(rows)

    def add_chunk(self, table: np.ndarray) -> None:
        """Append rows given as an (n, 24) float table in the row layout."""
        self._flush()
        if table.shape[0]:
            self.chunks.append(table)

    def _flush(self) -> None:
        if self.rows:
            self.chunks.append(np.asarray(self.rows, dtype=float).reshape(-1, ROW_WIDTH))
            self.rows = []

    def toolpath(self) -> Toolpath:
        self._flush()
        t = np.concatenate(self.chunks) if self.chunks else np.zeros((0, ROW_WIDTH))
        self.chunks = [t]
        return Toolpath(
            kind=t[:, 0].astype(np.int8), start=t[:, 1:4].copy(), end=t[:, 4:7].copy(),
            center=t[:, 7:10].copy(), axis=t[:, 10:13].copy(), angle=t[:, 13].copy(),
            rotary_start=t[:, 14:17].copy(), rotary_end=t[:, 17:20].copy(),
            feed=t[:, 20].copy(), duration=t[:, 21].copy(), tolerance=t[:, 22].copy(),
            line=t[:, 23].astype(np.int32))
