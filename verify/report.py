"""What a verification found: each violation with its joint, time and G-code line, and the peaks."""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from verify.program import ProgramChecks, PathCheck

QUANTITIES = ("position", "velocity", "acceleration", "jerk", "torque")
#: Time columns of the envelopes a report keeps (of torque / limit).
ENVELOPE_COLUMNS = 900


class Envelope:
    """The min and max of m signals per time column of [t0, t1], accumulated over chunks of
    samples: what a plot needs of a long run without its samples."""

    def __init__(self, t0, t1, m, columns: int = ENVELOPE_COLUMNS):
        self.t0, self.t1, self.columns = t0, t1, columns
        self.lo = np.full((columns, m), np.inf)
        self.hi = np.full((columns, m), -np.inf)

    def add(self, t, y):
        col = np.clip(((t - self.t0) / max(self.t1 - self.t0, 1e-12) * self.columns).astype(int), 0, self.columns - 1)
        if col.size < 2 or np.any(col[1:] < col[:-1]):
            np.minimum.at(self.lo, col, y)
            np.maximum.at(self.hi, col, y)
            return
        # samples in time order: each column's run reduced at once.  A column still holding its
        # start value (+-inf, which the reduction passes through unchanged) takes the run's
        # reduction, the value np.minimum.at / np.maximum.at reach; one an earlier chunk reached
        # (the column at a chunk boundary) takes its samples in turn after what it holds
        starts = np.flatnonzero(np.concatenate([[True], col[1:] != col[:-1]]))
        cols = col[starts]
        y = np.asarray(y, dtype=float)
        for held, ufunc, start in ((self.lo, np.minimum, np.inf), (self.hi, np.maximum, -np.inf)):
            run = ufunc.reduceat(y, starts, axis=0)
            zero = run == 0
            if zero.any():  # ±0 ties: ufunc.at keeps the last of equal values; reduceat's unrolled loops need not
                last = np.maximum.reduceat(np.where(y == 0, np.arange(y.shape[0])[:, None], -1), starts, axis=0)
                r, j = np.nonzero(zero)
                run[r, j] = y[last[r, j], j]
            fresh = (held[cols] == start).all(axis=1)
            held[cols[fresh]] = run[fresh]
            if not fresh.all():
                touched = np.isin(col, cols[~fresh])
                ufunc.at(held, col[touched], y[touched])

    def result(self):
        lo, hi = self.lo.copy(), self.hi.copy()
        empty = ~np.isfinite(lo)
        lo[empty], hi[empty] = np.nan, np.nan
        centres = self.t0 + (np.arange(self.columns) + 0.5) * (self.t1 - self.t0) / self.columns
        return centres, lo, hi


@dataclass(frozen=True)
class Violation:
    joint: str
    quantity: str
    time: float
    value: float
    limit: float
    line: int
    #: position only: the width of the joint's range, so that the ratio reads like peak_ratio
    span: float = 0.0

    @property
    def ratio(self) -> float:
        """|value| / |limit|; for a position 2|x - mid| / span (1 at either bound, as peak_ratio);
        inf for a limit of 0 (stock collisions: any depth is too much)."""
        if self.quantity == "position" and self.span > 0:
            return 1.0 + 2.0 * abs(self.value - self.limit) / self.span
        return abs(self.value) / abs(self.limit) if self.limit else float("inf")

    def to_dict(self) -> dict:
        ratio = self.ratio
        return {"joint": self.joint, "quantity": self.quantity, "time": self.time,
                "value": self.value, "limit": self.limit, "ratio": ratio if np.isfinite(ratio) else None,
                "line": self.line}


@dataclass(frozen=True)
class Report:
    """What the check found: ``ok`` when no limit is exceeded anywhere."""

    duration: float
    joint_names: tuple[str, ...]
    violations: tuple[Violation, ...]
    #: quantity -> per-joint peak |value| / limit (nan where the limit is unknown)
    peak_ratio: dict[str, list[float]] = field(default_factory=dict)
    samples: int = 0
    #: the program's feed and path deviation per line, when the program was checked too
    path: "PathCheck | None" = None
    #: what the rapids were checked against ("box [..] - [..]", "mesh.stl"), None when not checked
    stock: str | None = None
    #: s: the vel/acc time-optimal cycle along the same path (given by the compiler), None when unknown
    topp_bound: float | None = None
    #: (times, lo, hi) of torque / limit per joint in ENVELOPE_COLUMNS columns, None when unchecked
    torque_envelope: tuple | None = None
    #: s: the same bound along the path as programmed, before smoothing within tolerance (equal to
    #: ``topp_bound`` where smoothing changed nothing), None when unknown
    topp_programmed: float | None = None
    #: the spindle's checks (verify.spindle.SpindleChecks), None without a spindle column
    spindle: object = None
    #: what the program asked for that the trajectory does not show ({line, code, text}):
    #: probe moves without contact, a missing program end
    notes: tuple = ()

    @property
    def ok(self) -> bool:
        return not self.violations

    @property
    def topp_ratio(self) -> float | None:
        return self.duration / self.topp_bound if self.topp_bound else None

    @property
    def topp_programmed_ratio(self) -> float | None:
        return self.duration / self.topp_programmed if self.topp_programmed else None

    def with_program(self, checks: "ProgramChecks") -> "Report":
        """This limit check with the program's checks (feed, path, stock) added."""
        return replace(self.with_violations(checks.violations), path=checks.path, stock=checks.stock,
                       spindle=getattr(checks, "spindle", None))

    def with_notes(self, notes) -> "Report":
        return replace(self, notes=tuple(dict(n) for n in notes))

    def with_violations(self, extra) -> "Report":
        """The report with ``extra`` violations merged in time order."""
        vs = sorted((*self.violations, *extra), key=lambda v: (v.time, v.joint, v.quantity))
        return replace(self, violations=tuple(vs))

    def to_dict(self, lines: bool = True) -> dict:
        """The report as JSON-ready values; with ``lines`` False the per-line checks' key holds None
        (in its place: a writer makes those rows a chunk at a time)."""
        doc = {"ok": self.ok, "duration": self.duration, "cycle_time": self.duration, "samples": self.samples,
               "topp_bound": self.topp_bound, "cycle_over_topp": self.topp_ratio,
               "topp_bound_programmed": self.topp_programmed, "cycle_over_topp_programmed": self.topp_programmed_ratio,
               "joint_names": list(self.joint_names),
               "peak_ratio": {k: [None if np.isnan(x) else x for x in v] for k, v in self.peak_ratio.items()},
               "stock": self.stock,
               "violations": [v.to_dict() for v in self.violations]}
        if self.notes:                      # (only when there are any: reports without them keep their form)
            doc["notes"] = [dict(n) for n in self.notes]
        if self.path is not None:
            doc.update(self.path.summary())
            doc["lines"] = self.path.lines.to_list() if lines else None
        if self.spindle is not None:
            doc.update(self.spindle.summary())
        return doc
