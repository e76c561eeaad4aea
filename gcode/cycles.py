"""Canned cycles G73, G81-G86, G88, G89 expanded into rapid, feed and dwell moves.

All coordinates are program coordinates (metres) of the three linear axes;
``axes`` = (first, second, normal) of the active plane, the cycle drills
along the normal.  Per LinuxCNC: if the tool starts below the R plane it
first rises to R (once per block); each hole is a rapid in the plane, a rapid
to R, the cycle's own moves, and a retract to ``clear`` (R for G99, the
higher of R and the start height for G98).
"""
from __future__ import annotations

#: G73/G83 back-off above the last peck (LinuxCNC: 0.010 inch)
PECK_CLEARANCE = 0.000254


def cycle_moves(code: int, axes, start, holes, r: float, bottom: float, clear: float,
                dwell: float, peck: float) -> list[tuple]:
    """Moves as ("rapid"|"feed", [x, y, z]), ("dwell", seconds) or ("event", "M5"...)."""
    i0, i1, n = axes
    cur = list(start)
    out: list[tuple] = []

    def move(kind: str, height: float | None = None, u: float | None = None, v: float | None = None):
        if u is not None:
            cur[i0], cur[i1] = u, v
        if height is not None:
            cur[n] = height
        out.append((kind, list(cur)))

    if cur[n] < r:
        move("rapid", r)
    for u, v in holes:
        move("rapid", None, u, v)
        if cur[n] != r:
            move("rapid", r)
        if code == 730 or code == 830:
            depth = r
            while depth > bottom:
                depth = max(depth - peck, bottom)
                move("feed", depth)
                if depth > bottom:
                    if code == 830:
                        move("rapid", r)
                    move("rapid", depth + PECK_CLEARANCE)
        else:
            move("feed", bottom)
        if code in (820, 860, 880, 890):
            out.append(("dwell", dwell))
        if code == 840:
            out.append(("event", "M4"))
            move("feed", r)
            out.append(("event", "M3"))
        elif code in (850, 890):
            move("feed", r)
        elif code in (860, 880):
            out.append(("event", "M5"))
            if code == 880:
                out.append(("event", "M0"))
        if cur[n] != clear:
            move("rapid", clear)
        if code in (860, 880):
            out.append(("event", "M3"))
    return out
