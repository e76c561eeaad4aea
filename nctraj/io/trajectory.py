"""Trajectory files: CSV sampled at a rate, ROS JointTrajectory JSON, exact npz; written atomically.

CSV header ``t,q_<joint>…,qd_<joint>…,qdd_<joint>…,line`` (SI units).  JSON is
the ROS ``trajectory_msgs/JointTrajectory`` layout (``joint_names``,
``points[].positions/velocities/accelerations/time_from_start``) with the
G-code line of each point in ``lines``.  npz holds the exact pieces
(``breaks``, ``coeffs``, ``joint_names``, ``line``).
"""
from __future__ import annotations

import csv
import json
import os
from pathlib import Path

import numpy as np

from gcode.errors import InputError
from planner.guard import MAX_DURATION
from planner.trajectory import Trajectory
from verify.samples import Samples

FORMATS = ("csv", "json", "npz")


class TrajectoryFileError(InputError):
    """A trajectory file that cannot be read; the message names the file and what is wrong."""


def format_of(path: str | os.PathLike, explicit: str | None = None) -> str:
    fmt = explicit or Path(path).suffix.lower().lstrip(".")
    if fmt not in FORMATS:
        raise TrajectoryFileError(f"{path}: unknown trajectory format '{fmt}' (use .csv, .json or .npz)")
    return fmt


#: Samples per chunk when a CSV or JSON file is written (bounds memory on long programs).
WRITE_CHUNK = 20_000
#: At most this many samples in one CSV or JSON file: duration × rate beyond it is refused.
MAX_SAMPLES = 50_000_000


def write_atomic(path: str | os.PathLike, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically (nctraj.io.outputs: a temp file renamed into place;
    FIFOs and devices written directly)."""
    from nctraj.io.outputs import write_bytes

    write_bytes(path, data)


def sample_count(traj: Trajectory, rate: float) -> int:
    """Samples a CSV or JSON file of ``traj`` at ``rate`` holds (the end included)."""
    if not (rate > 0 and np.isfinite(rate)):
        raise InputError(f"the sample rate must be a positive number of Hz, got {rate}")
    n = np.floor(traj.duration * rate + 1e-9) + 2
    return int(min(n, 2 ** 62))


def check_samples(traj: Trajectory, rate: float, fmt: str) -> None:
    """InputError when a sampled file of ``traj`` at ``rate`` would exceed MAX_SAMPLES."""
    if fmt == "npz":
        return
    n = sample_count(traj, rate)
    if n > MAX_SAMPLES:
        raise InputError(f"a {fmt.upper()} file of this {traj.duration:.6g} s trajectory at {rate:g} Hz would hold "
                         f"{n:.3g} samples (at most {MAX_SAMPLES:.0e}): lower --rate, or write .npz (exact pieces)")


def _chunks(traj: Trajectory, rate: float):
    """(t, q, qd, qdd, line) of the samples at ``rate`` (as Trajectory.sample), WRITE_CHUNK at a time."""
    n = int(np.floor(traj.duration * rate + 1e-9)) + 1
    end = traj.breaks[-1]
    for a in range(0, n, WRITE_CHUNK):
        t = traj.start_time + np.arange(a, min(a + WRITE_CHUNK, n)) / rate
        if a + WRITE_CHUNK >= n and t[-1] < end - 1e-12:
            t = np.append(t, end)
        q, qd, qdd = traj.states(t, (0, 1, 2))
        yield t, q, qd, qdd, traj.line_at(t)


def trajectory_writer(traj: Trajectory, rate: float = 500.0, fmt: str = "csv"):
    """A writer (nctraj.io.outputs) of ``traj`` in ``fmt``, streaming CSV and JSON in chunks."""
    if fmt == "npz":
        def write_npz(f):
            np.savez_compressed(f, breaks=traj.breaks, coeffs=traj.coeffs,
                                joint_names=np.array(traj.joint_names), line=traj.line)
        return write_npz
    check_samples(traj, rate, fmt)
    names = traj.joint_names
    if fmt == "csv":
        def write_csv(f):
            header = (["t"] + [f"q_{n}" for n in names] + [f"qd_{n}" for n in names] + [f"qdd_{n}" for n in names]
                      + ["line"])
            f.write((",".join(header) + "\n").encode())
            for t, q, qd, qdd, line in _chunks(traj, rate):
                f.write(_csv_rows(t, q, qd, qdd, line).encode())
        return write_csv

    def write_json(f):
        f.write(b'{"joint_names": ' + json.dumps(list(names)).encode() + b', "points": [')
        first = True
        for t, q, qd, qdd, line in _chunks(traj, rate):
            text = ", ".join(json.dumps(p) for p in _ros_points(t, q, qd, qdd))
            f.write(((", " if not first else "") + text).encode())
            first = False
        f.write(b'], "lines": [')
        first = True
        for *_, line in _chunks(traj, rate):
            f.write(((", " if not first else "") + ", ".join(str(int(x)) for x in line)).encode())
            first = False
        f.write(b"]}")
    return write_json


def write_trajectory(path, traj: Trajectory, rate: float = 500.0, fmt: str | None = None) -> None:
    """Write ``traj`` to ``path`` in the format of its suffix (or ``fmt``)."""
    from nctraj.io.outputs import write_all

    write_all([(path, trajectory_writer(traj, rate, format_of(path, fmt)))])


def _csv_rows(t, q, qd, qdd, line) -> str:
    rows = np.char.mod("%.12g", np.column_stack([t, q, qd, qdd]))
    return "".join(",".join(r) + f",{int(ln)}\n" for r, ln in zip(rows, line.tolist()))


def _ros_points(t, q, qd, qdd) -> list[dict]:
    sec = np.floor(t).astype(np.int64)
    nsec = np.round((t - sec) * 1e9).astype(np.int64)
    q, qd, qdd, sec, nsec = q.tolist(), qd.tolist(), qdd.tolist(), sec.tolist(), nsec.tolist()
    return [{"positions": q[i], "velocities": qd[i], "accelerations": qdd[i],
             "time_from_start": {"sec": sec[i], "nanosec": nsec[i]}} for i in range(len(q))]


#: Longest trajectory a file may hold (s): every check samples it at the servo rate (the compiler's limit).
MAX_FILE_DURATION = MAX_DURATION


def read_trajectory_file(path, joint_names: tuple[str, ...] = ()) -> Trajectory | Samples:
    """Exact pieces from npz; samples from CSV or JSON; nothing in the file is trusted.

    Columns (CSV header ``q_<joint>`` or ``<joint>``, JSON and npz ``joint_names``) are
    matched by name to the machine's ``joint_names`` and returned in the machine's order;
    a name the machine does not have, or a joint the file lacks, is an error.  A foreign
    CSV whose columns name no joint of the machine at all is taken in joint order when it
    has one column per joint.  NaN or infinity anywhere, time that does not increase and
    ragged rows are errors naming the row (CSV), point (JSON) or piece (npz).
    """
    path = Path(path)
    fmt = format_of(path)
    if not path.exists():
        raise TrajectoryFileError(f"{path}: no such file")
    try:
        if fmt == "npz":
            data = _read_npz(path, joint_names)
        elif fmt == "json":
            data = _read_json(path, joint_names)
        else:
            data = _read_csv(path, joint_names)
    except TrajectoryFileError:
        raise
    except (ValueError, KeyError, TypeError, OSError, IndexError, AttributeError) as err:
        raise TrajectoryFileError(f"{path}: cannot read trajectory: {err}") from None
    duration = data.duration if isinstance(data, Trajectory) else float(data.t[-1] - data.t[0])
    if duration > MAX_FILE_DURATION:
        raise TrajectoryFileError(f"the trajectory lasts {duration:.3g} s, longer than the {MAX_FILE_DURATION:.0e} s "
                                  f"a check can sample", file=str(path))
    return data


def column_order(names, machine: tuple[str, ...], path, what: str = "columns") -> list[int] | None:
    """Index into ``names`` (the file's joints) of each of the ``machine``'s joints, or None
    where the file's names are taken as they are (no machine, or a foreign file in order)."""
    names = [str(n) for n in names]
    if not machine:
        return None
    if len(set(names)) != len(names):
        dup = next(n for n in names if names.count(n) > 1)
        raise TrajectoryFileError(f"joint '{dup}' appears twice in the {what}", file=str(path))
    known = [n for n in names if n in machine]
    if not known:
        if len(names) == len(machine):
            return None  # a foreign file naming no joint of the machine: in joint order (documented)
        raise TrajectoryFileError(f"{len(names)} joints in the {what} ({', '.join(names)}), the machine has "
                                  f"{len(machine)} ({', '.join(machine)})", file=str(path))
    unknown = [n for n in names if n not in machine]
    if unknown:
        raise TrajectoryFileError(f"joint {what} {', '.join(unknown)} name no joint of the machine "
                                  f"({', '.join(machine)})", file=str(path))
    missing = [n for n in machine if n not in names]
    if missing:
        raise TrajectoryFileError(f"no {what[:-1]} for joint(s) {', '.join(missing)} of the machine", file=str(path))
    return [names.index(n) for n in machine]


def _first_bad(mask: np.ndarray) -> int:
    return int(np.flatnonzero(mask)[0])


def _check_time(t: np.ndarray, path, unit: str, first: int) -> None:
    """Finite, increasing times; errors name the ``unit`` (row, point) numbered from ``first``."""
    if not np.all(np.isfinite(t)):
        k = _first_bad(~np.isfinite(t))
        raise TrajectoryFileError(f"time is {t[k]} at {unit} {k + first}", file=str(path),
                                  line=k + first if unit == "row" else 0)
    if np.any(np.diff(t) <= 0):
        k = _first_bad(np.diff(t) <= 0) + 1
        raise TrajectoryFileError(f"time does not increase at {unit} {k + first} ({t[k - 1]:.9g} s, then {t[k]:.9g} s)",
                                  file=str(path), line=k + first if unit == "row" else 0)


#: G-code line numbers a file may carry: 0 (none) to the largest the toolpath keeps (int32).
MAX_LINE = 2**31 - 1


def _check_lines(line, path, unit: str, file_lines=None) -> np.ndarray:
    """The file's G-code line numbers as int32, or an error at the first that is not one (a whole
    number from 0, none, to MAX_LINE): cast as they were, a CSV's 1e20 became garbage with numpy's
    warning and a JSON 10**30 was an OverflowError.  ``file_lines``: the file line of each value."""
    try:
        x = np.asarray(line, dtype=float)
    except (ValueError, TypeError, OverflowError):
        raise TrajectoryFileError(f"the line numbers are not numbers (G-code lines: whole numbers from 0 to "
                                  f"{MAX_LINE})", file=str(path)) from None
    bad = ~(np.isfinite(x) & (x >= 0) & (x <= MAX_LINE) & (x == np.floor(x)))
    if bad.any():
        k = _first_bad(bad)
        at = f" at {unit} {k}" if file_lines is None else ""
        raise TrajectoryFileError(f"line {x[k]:.15g}{at} is not a G-code line number (a whole number "
                                  f"from 0, none, to {MAX_LINE})", file=str(path),
                                  line=int(file_lines[k]) if file_lines is not None else 0)
    return x.astype(np.int32)


def _check_finite(x: np.ndarray | None, path, unit: str, first: int, what: str) -> None:
    if x is None:
        return
    bad = ~np.isfinite(x.reshape(x.shape[0], -1)).all(axis=1)
    if bad.any():
        k = _first_bad(bad)
        raise TrajectoryFileError(f"{what} is not a finite number at {unit} {k + first}", file=str(path),
                                  line=k + first if unit == "row" else 0)


def _read_npz(path: Path, joint_names) -> Trajectory:
    try:
        with np.load(path, allow_pickle=False) as z:
            breaks, coeffs = np.asarray(z["breaks"], float), np.asarray(z["coeffs"], float)
            names, line = [str(x) for x in np.atleast_1d(z["joint_names"])], np.asarray(z["line"])
    except (ValueError, KeyError, OSError, EOFError) as err:
        why = str(err)
        if "pickle" in why:  # (numpy's advice to load it unsafely is not ours to give)
            why = "it holds pickled Python objects, which are never loaded"
        raise TrajectoryFileError(f"{path}: not an nctraj .npz trajectory (arrays breaks, coeffs, "
                                  f"joint_names, line): {why}") from None
    if breaks.ndim != 1 or coeffs.ndim != 3 or coeffs.shape[0] != breaks.size - 1 or coeffs.shape[0] < 1 \
            or coeffs.shape[2] != len(names) or line.shape != (coeffs.shape[0],):
        raise TrajectoryFileError(f"the arrays do not fit together: breaks {breaks.shape}, coeffs {coeffs.shape} "
                                  f"(pieces, order, joints), joint_names {len(names)}, line {line.shape}",
                                  file=str(path))
    if not np.all(np.isfinite(breaks)) or np.any(np.diff(breaks) < 0):
        k = _first_bad(~np.isfinite(breaks) | np.concatenate([[False], np.diff(breaks) < 0]))
        raise TrajectoryFileError(f"break {k} ({breaks[k]}) is not a finite time after the one before", file=str(path))
    _check_finite(coeffs, path, "piece", 0, "a coefficient")
    order = column_order(names, tuple(joint_names), path, "joint_names")
    if order is not None:
        coeffs, names = coeffs[:, :, order], [names[i] for i in order]
    return Trajectory(breaks, coeffs, tuple(names), _check_lines(line, path, "piece").astype(np.int64))


def _read_json(path: Path, joint_names=()) -> Samples:
    text = path.read_text(errors="replace")
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as err:
        raise TrajectoryFileError(f"not valid JSON: {err.msg}", file=str(path), line=err.lineno, col=err.colno) \
            from None
    except RecursionError:
        raise TrajectoryFileError("nested too deeply: not a JointTrajectory", file=str(path)) from None
    if not isinstance(doc, dict) or not isinstance(doc.get("points"), list) or not isinstance(
            doc.get("joint_names"), list):
        raise TrajectoryFileError("not a JointTrajectory: expected an object with joint_names and points lists",
                                  file=str(path))
    names = [str(n) for n in doc["joint_names"]]
    pts = doc["points"]
    if not pts:
        raise TrajectoryFileError(f"{path}: the trajectory has no points")
    n = len(names)

    def vector(i, p, key, required):
        v = p.get(key) if isinstance(p, dict) else None
        if v is None or v == []:
            if required:
                raise TrajectoryFileError(f"point {i} has no {key}", file=str(path))
            return None
        if not isinstance(v, list) or len(v) != n or not all(isinstance(x, (int, float)) and not isinstance(x, bool)
                                                             for x in v):
            raise TrajectoryFileError(f"point {i}: {key} must be {n} numbers (one per joint name)", file=str(path))
        return v

    def stamp(i, p):
        ts = p.get("time_from_start") if isinstance(p, dict) else None
        if not isinstance(ts, dict) or not all(isinstance(ts.get(k, 0), (int, float)) for k in ("sec", "nanosec")):
            raise TrajectoryFileError(f"point {i} has no time_from_start {{sec, nanosec}}", file=str(path))
        return ts.get("sec", 0) + 1e-9 * ts.get("nanosec", 0)

    t = np.array([stamp(i, p) for i, p in enumerate(pts)], float)
    q = np.array([vector(i, p, "positions", True) for i, p in enumerate(pts)], float).reshape(len(pts), n)

    def optional(key):
        rows = [vector(i, p, key, False) for i, p in enumerate(pts)]
        return None if any(r is None for r in rows) else np.array(rows, float).reshape(len(pts), n)

    qd, qdd = optional("velocities"), optional("accelerations")
    _check_time(t, path, "point", 0)
    for x, what in ((q, "a position"), (qd, "a velocity"), (qdd, "an acceleration")):
        _check_finite(x, path, "point", 0, what)
    line = None
    if "lines" in doc:
        lines = doc["lines"]
        if not isinstance(lines, list) or len(lines) != len(pts) or not all(isinstance(x, int) for x in lines):
            raise TrajectoryFileError(f"lines must hold one integer per point ({len(pts)})", file=str(path))
        line = _check_lines(lines, path, "point").astype(np.int64)
    order = column_order(names, tuple(joint_names), path, "joint_names")
    if order is not None:
        q, names = q[:, order], [names[i] for i in order]
        qd = qd[:, order] if qd is not None else None
        qdd = qdd[:, order] if qdd is not None else None
    return Samples(t, q, qd, qdd, None, line, tuple(names))


def _read_csv(path: Path, joint_names: tuple[str, ...]) -> Samples:
    with open(path, newline="", errors="replace") as f:
        numbered = [(k, line) for k, line in enumerate(f, start=1) if line.strip() and not line.startswith("#")]
    if len(numbered) < 2:
        raise TrajectoryFileError(f"{path}: expected a header and at least one row")
    rows = list(csv.reader(line for _, line in numbered))
    header = [h.strip() for h in rows[0]]
    if "t" not in header:
        raise TrajectoryFileError(f"the header has no 't' column (got {','.join(header)})", file=str(path),
                                  line=numbered[0][0])
    if len(set(header)) != len(header):
        dup = next(h for h in header if header.count(h) > 1)
        raise TrajectoryFileError(f"column '{dup}' appears twice in the header", file=str(path), line=numbered[0][0])
    for (k, _), r in zip(numbered[1:], rows[1:]):
        if len(r) != len(header):
            raise TrajectoryFileError(f"the row has {len(r)} values, the header {len(header)}", file=str(path), line=k)
    try:
        data = np.array([[float(x) for x in r] for r in rows[1:]])
    except ValueError as err:
        k = next(k for (k, _), r in zip(numbered[1:], rows[1:]) if not _all_float(r))
        raise TrajectoryFileError(f"not a number in the row: {err}", file=str(path), line=k) from None
    file_line = np.array([k for k, _ in numbered[1:]])
    bad = ~np.isfinite(data).all(axis=1)
    if bad.any():
        k = _first_bad(bad)
        col = header[int(np.flatnonzero(~np.isfinite(data[k]))[0])]
        raise TrajectoryFileError(f"{col} is {data[k][header.index(col)]} (not a finite number)", file=str(path),
                                  line=int(file_line[k]))
    cols = {h: data[:, i] for i, h in enumerate(header)}
    t = cols["t"]
    if np.any(np.diff(t) <= 0):
        k = _first_bad(np.diff(t) <= 0) + 1
        raise TrajectoryFileError(f"time does not increase ({t[k - 1]:.9g} s, then {t[k]:.9g} s)", file=str(path),
                                  line=int(file_line[k]))
    if any(h.startswith("q_") for h in header):
        names = [h[2:] for h in header if h.startswith("q_")]
        order = column_order(names, tuple(joint_names), path)
        names = names if order is None else [names[i] for i in order]
        q = np.column_stack([cols[f"q_{n}"] for n in names])
        qd = _optional(cols, "qd_", names)
        qdd = _optional(cols, "qdd_", names)
    else:
        rest = [h for h in header if h not in ("t", "line")]
        order = column_order(rest, tuple(joint_names), path)
        names = rest if order is None else [rest[i] for i in order]
        q, qd, qdd = np.column_stack([cols[n] for n in names]), None, None
    if joint_names and len(names) != len(joint_names):
        raise TrajectoryFileError(f"{path}: {len(names)} joint columns, the machine has {len(joint_names)}")
    line = _check_lines(cols["line"], path, "row", file_line) if "line" in cols else None
    return Samples(t, q, qd, qdd, None, line, tuple(joint_names) or tuple(names))


def _optional(cols, prefix, names):
    keys = [f"{prefix}{n}" for n in names]
    return np.column_stack([cols[k] for k in keys]) if all(k in cols for k in keys) else None


def _all_float(row) -> bool:
    try:
        [float(x) for x in row]
        return True
    except ValueError:
        return False
