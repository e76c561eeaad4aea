"""The vectorised common path: runs of plain G0/G1/G2/G3 lines interpreted with numpy.

CAM output is mostly lines like ``G1 X1.25 Y-3.5 Z-.5 F1200``.  The text is
classified a window at a time with byte-level numpy operations: a line is *plain*
when, comments dropped, it has only the words N (first), G0-G3, X Y Z A B C I J
K R F (E in Marlin) with plain numbers, each letter once.  A run of plain lines is then executed in
one go: modal motion and feed forward-filled, absolute or incremental targets,
arcs in any plane with LinuxCNC's radius check, G93 inverse time, the active
offsets and rotation.  It
gives exactly the rows the block interpreter would give; whenever a run holds
anything the block interpreter would refuse (missing feed, a bad arc, an I word
on a line move, ...) the run is handed back to it, so errors are its errors.
"""
from __future__ import annotations

import math
import warnings

import numpy as np

from .arcs import linuxcnc_radius_check
from .errors import LineError
from .lexer import split_comments
from .modal import MM, PLANES
from .toolpath import ARC, LINEAR, RAPID

MIN_RUN = 8
WINDOW = 65536
DEG = math.pi / 180.0
_LETTERS = "GXYZABCIJKRFN"


def _table(chars: str) -> np.ndarray:
    t = np.zeros(256, dtype=bool)
    t[np.frombuffer(chars.encode(), np.uint8)] = True
    return t


_NUMCH = _table("0123456789.+-")
_SPACE = _table(" \t\r")
_MARK = ~_NUMCH & ~_SPACE


class FastPath:
    """Vectorised execution of the plain runs of a program, classified a window at a time
    (bounded temporaries, cache-friendly)."""

    def __init__(self, lines: list[str], interp):
        self.lines = lines
        self.letters = _LETTERS + ("E" if interp.d.flag_words else "")
        self.windows: dict[int, _Window] = {}
        self.blocked_until = -1

    def _window(self, pc: int) -> "_Window":
        k = pc // WINDOW
        w = self.windows.get(k)
        if w is None:
            self.windows.clear()                      # the program counter only moves forward
            a = k * WINDOW
            chunk = self.lines[a:a + WINDOW]
            w = self.windows[k] = _Window(a, "\n".join(chunk) + "\n", len(chunk), self.letters)
        return w

    def try_run(self, it, pc: int) -> int:
        """Run the plain run starting at ``pc`` if it is long enough; the new pc."""
        if pc < self.blocked_until:
            return pc
        w = self._window(pc)
        local = pc - w.start
        if not w.plain[local]:
            return pc
        end = w.start + int(w.run_end[local])
        if end - pc < MIN_RUN:
            self.blocked_until = end
            return pc
        s = it.state
        if s.feed_mode not in (930, 940) or s.motion not in (0, 10, 20, 30, 800):
            return pc
        cols = _execute(it, w, pc, end)
        if cols is None:
            self.blocked_until = end
            return pc
        it.buf.add_columns(cols)
        it.executed += end - pc
        return end


class _Window:
    """Plain-line classification and word table of ``n`` lines starting at line ``start``."""

    def __init__(self, start: int, text: str, n: int, letters: str):
        self.start = start
        self.letters = letters
        self.plain = np.zeros(n, dtype=bool)
        self.run_end = np.zeros(n, dtype=np.int64)
        b = _blank_comments(text, np.frombuffer(text.encode("ascii", "replace"), np.uint8))
        # (np.take: a gather several times faster than fancy indexing here)
        isnum = _NUMCH.take(b)
        # marks: every letter, newline or stray character; a number belongs to the mark before it
        marks = np.flatnonzero(_MARK.take(b))
        mk = b.take(marks)
        is_nl = mk == 10
        if int(is_nl.sum()) != n:   # a line break str.splitlines knows but "\n" does not: stay slow
            return
        mark_line = np.cumsum(is_nl) - is_nl        # line of each mark (a newline ends its line)
        plain = np.ones(n + 1, dtype=bool)
        plain[mark_line[~_table(self.letters + self.letters.lower() + "\n").take(mk)]] = False
        mk = mk & np.uint8(0xDF)                    # upper-case letters (newline stays 10)
        d = np.diff(isnum.view(np.int8))
        starts = np.flatnonzero(d == 1) + 1
        ends = np.flatnonzero(d == -1) + 1
        if isnum[0]:
            starts = np.concatenate(([0], starts))
        owner = np.searchsorted(marks, starts) - 1              # mark before each number
        lone = owner < 0
        owner[lone] = 0
        own_nl = is_nl.take(owner)
        tok_line = np.where(lone, 0, mark_line.take(owner) + own_nl)
        plain[tok_line[lone | own_nl]] = False                   # a number after no letter
        count = np.bincount(owner[~lone], minlength=marks.size)
        plain[mark_line[~is_nl & (count != 1)]] = False          # a letter with 0 or 2+ numbers
        plain = plain[:n]
        # Numbers of plain lines, parsed in one C call: letters and other lines' numbers
        # blanked.  A malformed number ("1.2.3", "-", "1-2") makes the count disagree, and
        # then the whole program takes the block interpreter, which reports it.
        keep = plain.take(tok_line)
        if not keep.any():
            return
        buf = b.copy()
        for s0, e0 in zip(starts[~keep].tolist(), ends[~keep].tolist()):
            buf[s0:e0] = 32
        buf[marks] = 32
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                values = np.fromstring(buf.tobytes(), sep=" ")  # noqa: NPY201
        except ValueError:            # NumPy >= 2.x refuses unreadable data outright
            return
        rows = tok_line[keep]
        if values.size != rows.size:
            return
        word = mk.take(owner[keep])
        # one (line, letter) table filled by a single scatter; a letter twice on a line
        # shows as a token whose slot a later token took
        nl_ = len(self.letters)
        col_of = np.zeros(256, dtype=np.int64)
        col_of[np.frombuffer(self.letters.encode(), np.uint8)] = np.arange(nl_)
        slot = col_of.take(word) * n + rows
        table = np.full(n * nl_, np.nan)
        table[slot] = values
        taker = np.empty(n * nl_, dtype=np.int64)
        tok = np.arange(slot.size)
        taker[slot] = tok
        plain[rows[taker.take(slot) != tok]] = False
        is_n = word == ord("N")
        if is_n.any():
            first = np.ones(rows.size, dtype=bool)
            first[1:] = rows[1:] != rows[:-1]
            plain[rows[is_n & ~first]] = False                    # N only first
        table = table.reshape(nl_, n)
        self.cols = {ch: table[k] for k, ch in enumerate(self.letters)}
        g = self.cols["G"]
        plain[~np.isnan(g) & ~np.isin(g, (0.0, 1.0, 2.0, 3.0))] = False
        plain[self.cols["F"] < 0] = False
        self.plain = plain
        brk = np.append(np.flatnonzero(~plain), n)
        self.run_end = brk[np.searchsorted(brk, np.arange(n))]


def _blank_comments(text: str, b: np.ndarray) -> np.ndarray:
    """Comments turned into spaces, as the lexer drops them; a line whose comments could be
    a message (a comma in one) or are malformed keeps them, so it is not plain."""
    at = np.flatnonzero((b == 40) | (b == 59))
    if not at.size:
        return b
    nl = np.flatnonzero(b == 10)
    out = b.copy()
    for j in np.unique(np.searchsorted(nl, at)).tolist():
        s0 = int(nl[j - 1]) + 1 if j else 0
        raw = text[s0:int(nl[j])]
        try:
            code, comments = split_comments(raw)
        except LineError:
            continue
        if any("," in c for c, _ in comments):
            continue
        line = bytearray(b" " * len(raw))
        for piece, col in code:
            line[col - 1:col - 1 + len(piece)] = piece.encode("ascii", "replace")
        out[s0:s0 + len(raw)] = np.frombuffer(bytes(line), np.uint8)
    return out


def _execute(it, win: _Window, a: int, b: int):
    """Rows of lines a..b (absolute indices, inside window ``win``), or None to hand them back."""
    s, off = it.state, it.off
    cols = {ch: col[a - win.start:b - win.start] for ch, col in win.cols.items()}
    g = cols["G"]
    k = b - a
    # modal motion, forward-filled from the state
    mot = np.where(np.isnan(g), np.nan, g * 10)
    mot = _ffill(mot, float(s.motion))
    f = _ffill(cols["F"], s.feed)
    words = [cols[c] for c in "XYZABC"]
    given = [~np.isnan(v) for v in words]
    has_axis = given[0] | given[1] | given[2] | given[3] | given[4] | given[5]
    (i0, i1, n), (lu, lv), ln = PLANES[s.plane]
    cu, cv, cn = (cols[c.upper()] for c in (lu, lv, ln))
    has_ij = ~np.isnan(cu) | ~np.isnan(cv)
    rr = cols["R"]
    has_r = ~np.isnan(rr)
    is_arc = (mot == 20) | (mot == 30)
    moving = has_axis | (is_arc & (has_ij | has_r))
    if np.any(~np.isnan(cn)) or np.any((has_ij | has_r) & ~is_arc) or np.any(has_ij & has_r):
        return None                                   # unused/out-of-plane words: refuse path
    if np.any(moving & (mot == 800)) or np.any(is_arc & moving & ~has_ij & ~has_r):
        return None
    if np.any(is_arc & moving) and (s.arc_absolute
                                    or it.d.radius_rule is not linuxcnc_radius_check):
        return None
    feeding = moving & (mot != 0)
    inverse_time = s.feed_mode == 930
    if np.any(feeding & (f <= 0)) or (inverse_time and np.any(feeding & np.isnan(cols["F"]))):
        return None
    u = s.units
    cur = off.to_program(it.pos, s.coord)
    prog = np.empty((k + 1, 6))
    for c in range(6):
        if not given[c].any():
            prog[:, c] = cur[c]
            continue
        w = words[c] * (u if c < 3 else DEG)
        prog[0, c] = cur[c]
        if s.absolute:
            prog[1:, c] = _ffill(w, cur[c])
        else:
            prog[1:, c] = cur[c] + np.cumsum(np.nan_to_num(w))
    # segments: the lines that move, from the previous line's position
    rows = np.flatnonzero(moving)
    p0 = prog[rows]          # position before line rows[i] (prog index = line index)
    p1 = prog[rows + 1]
    kind = np.where(mot[rows] == 0, RAPID, np.where(is_arc[rows], ARC, LINEAR))
    same = np.all(p0 == p1, axis=1) & (kind != ARC)
    rows, p0, p1, kind = rows[~same], p0[~same], p1[~same], kind[~same]
    rot0, rot1 = p0[:, 3:] + _rotary_offset(off, s.coord), p1[:, 3:] + _rotary_offset(off, s.coord)
    p0, p1 = p0[:, :3], p1[:, :3]
    m = rows.size
    start = _to_machine(off, s.coord, p0)
    end = _to_machine(off, s.coord, p1)
    center = np.full((m, 3), np.nan)
    axis = np.full((m, 3), np.nan)
    angle = np.full(m, np.nan)
    duration = np.full(m, np.nan)
    arcs = np.flatnonzero(kind == ARC)
    if arcs.size:
        r_ = rows[arcs]
        q0, q1 = p0[arcs], p1[arcs]
        ccw = mot[r_] == 30
        tol = 2 * (0.01 if u == MM else 0.001) * math.sqrt(2.0)
        c0 = q0[:, i0] + np.nan_to_num(cu[r_]) * u
        c1 = q0[:, i1] + np.nan_to_num(cv[r_]) * u
        by_r = has_r[r_]
        if by_r.any():
            cr = _centres_from_radius(q0[by_r][:, (i0, i1)] / u, q1[by_r][:, (i0, i1)] / u,
                                      (rr[r_][by_r] * u) / u, ccw[by_r], tol)
            if cr is None:
                return None
            c0[by_r], c1[by_r] = cr[:, 0] * u, cr[:, 1] * u
        r0 = np.hypot(q0[:, i0] - c0, q0[:, i1] - c1)
        r1 = np.hypot(q1[:, i0] - c0, q1[:, i1] - c1)
        unit = 1.0 / u
        d = np.where(by_r, 0.0, np.abs(r1 - r0) * unit)      # R arcs are on their circle
        if np.any(r0 == 0) or np.any((d > 100 * tol) | ((d > tol) & (d > 0.001 * r0 * unit))):
            return None
        t0 = np.arctan2(q0[:, i1] - c1, q0[:, i0] - c0)
        t1 = np.arctan2(q1[:, i1] - c1, q1[:, i0] - c0)
        two_pi = 2 * math.pi
        ang = np.where(ccw, np.where(t1 <= t0, t1 + two_pi, t1) - t0,
                       t0 - np.where(t1 >= t0, t1 - two_pi, t1))
        cen = q0.copy()
        cen[:, i0], cen[:, i1] = c0, c1
        center[arcs] = _to_machine(off, s.coord, cen)
        ax = np.zeros((arcs.size, 3))
        ax[:, n] = np.where(ccw, 1.0, -1.0)
        r = off.rotation[s.coord]
        if r:
            cth, sth = math.cos(math.radians(r)), math.sin(math.radians(r))
            x0, y0 = ax[:, 0].copy(), ax[:, 1].copy()
            ax[:, 0], ax[:, 1] = cth * x0 - sth * y0, sth * x0 + cth * y0
        axis[arcs] = ax
        angle[arcs] = ang
    # feeds: tool-tip length per minute, or degrees per minute for pure rotary moves
    length = np.sqrt(np.einsum("ij,ij->i", end - start, end - start))
    rot_len = np.linalg.norm(rot1 - rot0, axis=1)
    if arcs.size:
        length[arcs] = np.hypot(0.5 * (r0 + r1) * ang, q1[:, n] - q0[:, n])
    if inverse_time:
        dur = 60.0 / np.where(kind == RAPID, 1.0, f[rows])
        duration = np.where(kind == RAPID, np.nan, dur)
        fd = np.where(length > 0, length, rot_len) / dur
    else:
        fd = f[rows] * np.where(length > 0, u, DEG) / 60.0
    feed = np.where(kind == RAPID, np.nan, fd)
    # commit the state the run leaves behind
    it.pos = list(it.pos)
    if m:
        it.pos = [float(x) for x in end[-1]] + [float(x) for x in rot1[-1]]
    if any(g.any() for g in given[3:]):
        it.uses_rotary = True
    ns = s.copy()
    ns.motion = int(mot[-1])
    ns.feed = float(f[-1])
    it.state = ns
    return {"kind": kind.astype(np.int8), "start": start, "end": end, "center": center,
            "axis": axis, "angle": angle, "rotary_start": rot0, "rotary_end": rot1,
            "feed": feed, "duration": duration, "tolerance": np.full(m, s.tolerance),
            "line": (a + rows + 1 + it.base).astype(np.int32)}


def _centres_from_radius(p0, p1, r, ccw, tol):
    """Vectorised :func:`arcs.center_from_radius` (program units), or None if any would fail."""
    du, dv = p1[:, 0] - p0[:, 0], p1[:, 1] - p0[:, 1]
    d = np.hypot(du, dv)
    half = d / 2.0
    ar = np.abs(r)
    if np.any(d == 0) or np.any(r == 0) or np.any(half - ar > tol):
        return None
    h = np.sqrt(np.where(half > ar, 0.0, r * r - half * half))
    side = np.where(ccw == (r > 0), 1.0, -1.0)
    nu, nv = -dv / d, du / d
    return np.column_stack((p0[:, 0] + du / 2 + side * h * nu, p0[:, 1] + dv / 2 + side * h * nv))


def _ffill(v: np.ndarray, initial: float) -> np.ndarray:
    """Forward-fill nan entries, starting from ``initial``."""
    n = v.size
    ok = ~np.isnan(v)
    idx = np.where(ok, np.arange(1, n + 1), 0)
    np.maximum.accumulate(idx, out=idx)
    return np.concatenate(([initial], v))[idx]


def _rotary_offset(off, cs: int) -> np.ndarray:
    return np.asarray(off.g5x[cs][3:]) + np.asarray(off.g92[3:])


def _to_machine(off, cs: int, p: np.ndarray) -> np.ndarray:
    """Vectorised :meth:`Offsets.to_machine` for X Y Z rows."""
    o, g, t = off.g5x[cs], off.g92, off.tlo
    x = p[:, 0] + g[0]
    y = p[:, 1] + g[1]
    r = off.rotation[cs]
    if r:
        c, s = math.cos(math.radians(r)), math.sin(math.radians(r))
        x, y = c * x - s * y, s * x + c * y
    return np.column_stack((x + o[0] + t[0], y + o[1] + t[1], p[:, 2] + g[2] + o[2] + t[2]))
