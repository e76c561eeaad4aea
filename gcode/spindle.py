"""What the program asks of the spindle, row by row: speed, direction, constant surface speed,
feed per revolution, spindle-synchronised motion and orientation.

The interpreter logs a :class:`SpindleState` whenever it changes, at the toolpath row from which
it holds; the log (a few entries, whatever the program's length) travels with the toolpath as
:class:`SpindleLog` and is remapped when rows are merged or blends inserted.  Everything is SI:
rad/s for spindle speeds, m/s for surface speeds, m per revolution for feeds and leads.

Semantics follow LinuxCNC's G-code reference: ``S`` is rpm under G97 and surface speed (m/min or
ft/min) under G96, whose ``D`` caps the spindle speed; CSS measures X from the program's X0 (the
spindle axis on a lathe), i.e. the machine X of program X0 including the G5x/G92/tool offsets;
M3 turns the spindle forward (the angle grows), M4 backward, M5 stops it, M19 R orients it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace

import numpy as np

#: rpm -> rad/s
RPM = 2.0 * math.pi / 60.0
NAN = float("nan")

#: sync modes of a row
FREE, THREAD, TAP = 0, 1, 2
SYNC_NAMES = ("free", "thread", "rigid tap")


@dataclass(frozen=True, eq=False)
class SpindleState:
    """The spindle as the program commands it for the rows that follow.

    direction: +1 (M3), -1 (M4), 0 (M5 or never started).
    speed: G97: |S| in rad/s; G96: the cap D in rad/s.
    css: G96 surface speed (m/s), nan under G97.
    axis_x: G96: machine X of program X0 (the axis CSS measures from), nan under G97.
    per_rev: G95 feed (m per revolution), nan otherwise.
    lead: G33/G33.1/G76 distance per revolution along the move (m), nan when not synchronised.
    sync: FREE, THREAD (G33, G76 passes: the spindle leads, the axes follow its angle) or
    TAP (G33.1: spindle and axes locked from standstill).
    orient: M19 spindle angle (rad) the spindle holds, nan when not oriented.
    orient_dir: M19 P: 0 the shorter way, 1 forward, 2 backward.
    pass_id: index of the synchronised pass the row belongs to (-1 for none): consecutive rows
    of one pass (a G76 pass with its tapers, chained G33 moves) share it.
    tap_return: G33.1 I, the spindle speed multiplier for the way out.
    """

    direction: int = 0
    speed: float = 0.0
    css: float = NAN
    axis_x: float = NAN
    per_rev: float = NAN
    lead: float = NAN
    sync: int = FREE
    orient: float = NAN
    orient_dir: int = 0
    pass_id: int = -1

    def key(self) -> tuple:
        """The fields with nan as None: states compare equal field by field, nan included.
        (``v != v`` holds exactly for a nan; the fields are spelled out: this runs per block.)"""
        return (self.direction, _nan_none(self.speed), _nan_none(self.css), _nan_none(self.axis_x),
                _nan_none(self.per_rev), _nan_none(self.lead), self.sync, _nan_none(self.orient),
                self.orient_dir, self.pass_id)

    def __eq__(self, other) -> bool:
        if other is self:
            return True
        return isinstance(other, SpindleState) and self.key() == other.key()

    def __hash__(self) -> int:
        return hash(self.key())

    @property
    def turning(self) -> bool:
        return self.direction != 0 and self.speed > 0

    def omega(self, x: np.ndarray | float | None = None):
        """Commanded spindle angular velocity (rad/s, signed) at machine X ``x`` (G96), else S."""
        if not self.turning:
            return 0.0 if x is None else np.zeros(np.shape(x))
        if math.isnan(self.css):
            return self.direction * self.speed if x is None else np.full(np.shape(x), self.direction * self.speed)
        if x is None:
            raise ValueError("constant surface speed needs the X position")
        return self.direction * css_law(np.asarray(x, float) - self.axis_x, self.css, self.speed)

    def motion_key(self) -> tuple:
        """What decides the spindle's own motion (not the feeds or sync words of the rows)."""
        k = self.key()
        return tuple(k[_FIELDS.index(f)] for f in ("direction", "speed", "css", "axis_x", "orient", "orient_dir"))


def _nan_none(v):
    return None if v != v else v


#: Sharpness of the smooth cap of the CSS law (see css_law): the law is exact to 1e-7 once the
#: uncapped speed is half the cap, and its derivatives stay finite where the cap takes over.
CSS_CAP_ORDER = 20.0


def css_law(radius, surface_speed: float, cap: float):
    """Spindle speed (rad/s, >= 0) holding ``surface_speed`` (m/s) at ``radius`` (m) from the axis,
    capped by ``cap`` (rad/s): ω = v/|r| where that is well below the cap, ω = cap near the axis.

    The hard minimum min(cap, v/|r|) has a kink where the cap takes over: the spindle's
    acceleration would jump there, its jerk be infinite.  The p-norm soft minimum
    ω = (cap⁻ᵖ + (|r|/v)ᵖ)^(-1/p) with p = CSS_CAP_ORDER is smooth (C^∞ in r), never above
    either bound, within 1e-7 of v/|r| when v/|r| < cap/2 and within 1e-7 of the cap when
    v/|r| > 2·cap.
    """
    r = np.abs(np.asarray(radius, float))
    p = CSS_CAP_ORDER
    with np.errstate(divide="ignore", over="ignore"):
        a = (r / surface_speed * cap)  # (cap / (v/r)) = ratio of the cap to the exact law
        return cap * (1.0 + a ** p) ** (-1.0 / p)


def css_law_derivatives(radius, surface_speed: float, cap: float):
    """(ω, dω/dr, d²ω/dr²) of :func:`css_law` at ``radius`` (r >= 0 side; odd/even in r as |r|)."""
    r = np.asarray(radius, float)
    sgn = np.where(r < 0, -1.0, 1.0)
    a = np.abs(r) * cap / surface_speed          # ratio u
    p = CSS_CAP_ORDER
    k = cap / surface_speed                       # du/d|r|
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        ap = a ** p
        g = (1.0 + ap) ** (-1.0 / p)             # ω / cap
        # dg/du = -u^(p-1) (1 + u^p)^(-1/p - 1)
        g1 = -np.where(a > 0, a ** (p - 1), 0.0) * (1.0 + ap) ** (-1.0 / p - 1.0)
        # d²g/du² = -(p-1) u^(p-2) (1+u^p)^(-1/p-1) + (p+1) u^(2p-2) (1+u^p)^(-1/p-2)
        g2 = (-(p - 1) * np.where(a > 0, a ** (p - 2), 0.0) * (1.0 + ap) ** (-1.0 / p - 1.0)
              + (p + 1) * np.where(a > 0, a ** (2 * p - 2), 0.0) * (1.0 + ap) ** (-1.0 / p - 2.0))
    g1 = np.nan_to_num(g1)
    g2 = np.nan_to_num(g2)
    return cap * g, cap * g1 * k * sgn, cap * g2 * k * k


_FIELDS = tuple(f.name for f in fields(SpindleState))


@dataclass(frozen=True)
class SpindleLog:
    """The spindle states of a toolpath: ``states[i]`` holds from row ``rows[i]`` on (rows
    non-decreasing; a row equal to the toolpath's length means "after the last move")."""

    rows: np.ndarray
    states: tuple[SpindleState, ...]
    n_rows: int

    def __post_init__(self):
        object.__setattr__(self, "rows", np.asarray(self.rows, np.int64))

    def state_at(self, row: int) -> SpindleState:
        k = int(np.searchsorted(self.rows, row, side="right")) - 1
        return self.states[k] if k >= 0 else SpindleState()

    @property
    def final(self) -> SpindleState:
        """The state after the last row (what the program leaves the spindle in)."""
        return self.states[-1] if self.states else SpindleState()

    def index_of_rows(self, rows: np.ndarray) -> np.ndarray:
        """Index into ``states`` of the state each row runs under."""
        return np.maximum(np.searchsorted(self.rows, rows, side="right") - 1, 0)

    def column(self, name: str, rows: np.ndarray | None = None) -> np.ndarray:
        """One field per row (all rows, or ``rows``)."""
        rows = np.arange(self.n_rows) if rows is None else np.asarray(rows)
        values = np.array([getattr(s, name) for s in self.states] or [getattr(SpindleState(), name)])
        return values[self.index_of_rows(rows)] if len(self.states) else np.full(rows.shape, values[0])

    def used(self) -> bool:
        """Whether any row's motion depends on the spindle (feed per revolution, CSS or sync)."""
        return any(not math.isnan(s.per_rev) or not math.isnan(s.css) or s.sync != FREE for s in self.states)

    def synchronised(self) -> bool:
        return any(s.sync != FREE for s in self.states)

    # ------------------------------------------------------------- row bookkeeping
    def remap(self, new_index: np.ndarray, n_rows: int) -> "SpindleLog":
        """The log after rows were dropped or inserted: ``new_index[r]`` (r = 0..n_rows_old) is
        the new index of old row r (for a dropped row, the next kept row's)."""
        rows = np.asarray(new_index)[np.minimum(self.rows, len(new_index) - 1)]
        return SpindleLog(rows, self.states, n_rows)

    def select(self, keep: np.ndarray) -> "SpindleLog":
        """After keeping the rows where ``keep`` (merge): a state logged at a dropped row holds
        from the next kept one."""
        keep = np.asarray(keep, bool)
        before = np.concatenate([[0], np.cumsum(keep)])  # kept rows before old row r (r = 0..n)
        return self.remap(before, int(keep.sum()))

    def with_rows_inserted(self, after: np.ndarray, rank: np.ndarray) -> "SpindleLog":
        """After inserting one row after each old row in ``after`` (blends), in the order ``rank``
        (the new position of every old row, then every inserted row): an inserted row runs under
        the state of the row before it."""
        n_old = self.n_rows
        new_pos = np.empty(n_old + 1, np.int64)
        new_pos[:n_old] = rank[:n_old]
        new_pos[n_old] = len(rank)
        return self.remap(new_pos, len(rank))

    def slice(self, a: int, b: int) -> "SpindleLog":
        """The log of rows a..b-1 (renumbered from 0)."""
        k0 = max(int(np.searchsorted(self.rows, a, side="right")) - 1, 0)
        rows = np.clip(self.rows[k0:] - a, 0, None)
        keep = self.rows[k0:] <= b
        return SpindleLog(rows[keep], tuple(s for s, k in zip(self.states[k0:], keep) if k), b - a)


def join_logs(parts) -> SpindleLog | None:
    """One log of toolpaths joined end to end: ``parts`` is (log or None, rows) per toolpath in
    order; a toolpath without a log runs under the initial state (None when none has one)."""
    parts = list(parts)
    if all(log is None for log, _ in parts):
        return None
    rows, states, base = [], [], 0
    for log, n in parts:
        r, st = (np.zeros(1, np.int64), (SpindleState(),)) if log is None else (log.rows, log.states)
        for row, state in zip(np.asarray(r, np.int64) + base, st):
            if states and rows[-1] == row:
                states[-1] = state
            elif not states or states[-1] != state:
                rows.append(int(row))
                states.append(state)
        base += n
    return SpindleLog(np.asarray(rows, np.int64), tuple(states), base)


class SpindleRecorder:
    """The interpreter's side of the log: states recorded at row indices, committed with the block."""

    def __init__(self):
        self.rows: list[int] = []
        self.states: list[SpindleState] = []
        self.current = SpindleState()
        self.pending: list[tuple[int, SpindleState]] = []
        self.pending_current = self.current
        self.passes = 0

    def begin(self) -> None:
        self.pending = []
        self.pending_current = self.current

    def set(self, row: int, state: SpindleState) -> None:
        if state == self.pending_current:
            return
        self.pending.append((row, state))
        self.pending_current = state

    def commit(self) -> None:
        for row, state in self.pending:
            if self.rows and self.rows[-1] == row:
                self.states[-1] = state
            elif self.states and self.states[-1] == state:
                continue
            else:
                self.rows.append(row)
                self.states.append(state)
        self.current = self.pending_current
        self.pending = []

    def new_pass(self) -> int:
        self.passes += 1
        return self.passes - 1

    def log(self, n_rows: int, base: int = 0) -> SpindleLog | None:
        """The committed log for rows ``base``..``base + n_rows`` renumbered from 0 (None when the
        program never touched the spindle)."""
        if not self.states:
            return None
        rows = np.asarray(self.rows, np.int64) - base
        k0 = max(int(np.searchsorted(rows, 0, side="right")) - 1, 0)
        rows, states = np.maximum(rows[k0:], 0), list(self.states[k0:])
        if rows[0] > 0:                # the rows before the first change run under the initial state
            rows, states = np.concatenate([[0], rows]), [SpindleState()] + states
        return SpindleLog(rows, tuple(states), n_rows)

    def restart_chunk(self, base: int) -> None:
        """Streaming: the next chunk's rows start at ``base``; keep only the state in force."""
        if self.states:
            self.rows, self.states = [base], [self.current]


def state_with(state: SpindleState, **changes) -> SpindleState:
    return replace(state, **changes)
