"""The --report JSON's per-line rows written by column (render.text._LineRows.encoded_chunks, _floats):
the bytes the json encoder writes for the same rows, on seeded random reports and on edge values."""
import io
import json

import numpy as np
import pytest

import nctraj.render.text as text
from gcode.kinds import KIND_NAMES
from nctraj.render.text import _floats, report_json, write_report_json
from verify.program import LineChecks, PathCheck
from verify.report import Report

EDGE = [0.0, -0.0, 1e-300, -1e-300, 5e-324, 2.2250738585072014e-308, 1.7976931348623157e308, 1e16, 1e-4,
        1e-5, 1e-6, 9.999999999999999e-05, 1.0000000000000002e-05, 9999999999999998.0, 0.05, 1e-05, 1.5e-07,
        123456789012345680.0, np.nan, np.inf, -np.inf]


def _values(rng, n):
    """Doubles of every kind: random bit patterns, log-uniform across all decades, short decimals and
    their neighbours, powers of ten and their neighbours, and EDGE."""
    bits = rng.integers(0, 2**63, n, dtype=np.uint64).view(np.float64) * rng.choice([-1.0, 1.0], n)
    decades = 10.0 ** rng.uniform(-20, 20, n) * rng.choice([-1.0, 1.0], n)
    short = np.round(rng.uniform(-1e3, 1e3, n), rng.integers(0, 8)) * 10.0 ** rng.integers(-9, 9, n)
    tens = 10.0 ** np.arange(-25.0, 25.0)
    near = [np.nextafter(v, t) for v in (short, tens) for t in (np.inf, -np.inf)]
    return np.concatenate([bits, decades, short, tens, -tens, *near, EDGE])


@pytest.mark.parametrize("seed", [0, 1])
def test_floats_are_repr(seed):
    """_floats is float.__repr__, as the json encoder writes floats, with null for nan and inf."""
    with np.errstate(invalid="ignore"):
        x = _values(np.random.default_rng(seed), 15_000)
    want = [repr(v) if np.isfinite(v) else "null" for v in x.tolist()]
    assert _floats(x) == want
    for part in np.array_split(x, 97):  # and in pieces: each with its own mix of notations
        assert _floats(part) == [repr(v) if np.isfinite(v) else "null" for v in part.tolist()]
    assert _floats(np.array([])) == []


def _report(rng, n, lines):
    with np.errstate(invalid="ignore"):
        pool = _values(rng, n)
    col = lambda: rng.choice(pool, n)  # noqa: E731
    big = rng.choice([0, 1, len(lines), len(lines) + 1, 2**62, -5], n)  # no line, its own, huge, negative
    checks = LineChecks(line=np.where(rng.random(n) < 0.8, rng.integers(1, len(lines) + 1, n), big),
                        kind=rng.integers(0, len(KIND_NAMES), n), feed=col(), time=col(), time_below_feed=col(),
                        speed_max=col(), speed_mean=col(), deviation=col(), tolerance=col(),
                        tool=rng.choice([0, 1, 99, 2**40], n))
    path = PathCheck(lines=checks, violations=(), samples=None, feed_time=1.5, time_below_feed=0.25,
                     max_deviation=1e-300, worst_line=3, peak_ratio={"feed": np.nan, "path": -0.0})
    return Report(duration=12.5, joint_names=("x", "é", "\x1b[2J"), violations=(),
                  peak_ratio={"velocity": [0.5, np.nan, 1e-300]}, samples=7, path=path)


LINES = ["G1 X1 (plain)", "  G0 Y-0.0  ", "(é ü 中文 emoji 🙂)", "(\x1b[31mred\x1b[0m \x00 \x7f \x9f tab\there)",
         '(quote " backslash \\ slash /)', "", "\u2028\u2029 (line separators)", "\ud800 (a lone surrogate)"]


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("chunk", [1, 333, 10_000])
def test_rows_by_column_are_the_json_encoders(seed, chunk, monkeypatch):
    """The whole document equals report_json's (the json encoder's, row by row), and every row is
    json.dumps of LineChecks.to_list's row with its text."""
    monkeypatch.setattr(text, "ROW_CHUNK", chunk)
    monkeypatch.setattr(text._LineRows, "chunks", None)  # (the row-by-row way is not taken)
    rng = np.random.default_rng(seed)
    report = _report(rng, 2_000, LINES)
    out = io.BytesIO()
    write_report_json(out, report, LINES, {"machine": "mill3", "t": np.float64(np.nan)})
    assert out.getvalue() == report_json(report, LINES, {"machine": "mill3", "t": np.float64(np.nan)}).encode()
    rows = report.path.lines.to_list()
    for row in rows:
        row["text"] = LINES[row["line"] - 1].strip() if 1 <= row["line"] <= len(LINES) else ""
    body = out.getvalue().decode()
    start = body.index('  "lines": [\n') + len('  "lines": [\n')
    assert body[start:body.index("\n  ]", start)] == ",\n".join("    " + json.dumps(row) for row in rows)


def test_rows_without_source_lines():
    report = _report(np.random.default_rng(3), 300, LINES)
    out = io.BytesIO()
    write_report_json(out, report, None)
    assert out.getvalue() == report_json(report, None).encode()


def test_a_row_of_another_shape_is_encoded_row_by_row():
    """A LineChecks with a column the column writer does not know: its rows still come out whole."""
    from dataclasses import dataclass

    @dataclass(frozen=True)
    class More(LineChecks):
        spindle: np.ndarray = None

        def to_list(self):
            return [{**row, "spindle": s} for row, s in zip(super().to_list(), self.spindle.tolist())]

    report = _report(np.random.default_rng(4), 50, LINES)
    c = report.path.lines
    more = More(**{f: getattr(c, f) for f in LineChecks.__dataclass_fields__}, spindle=np.arange(50) * 0.5)
    from dataclasses import replace
    report = replace(report, path=replace(report.path, lines=more))
    out = io.BytesIO()
    write_report_json(out, report, LINES)
    assert out.getvalue() == report_json(report, LINES).encode()
    assert b'"spindle": 24.5' in out.getvalue()


def test_without_msgspec_the_same_text(monkeypatch):
    """An environment made before msgspec was a dependency writes the same bytes (by repr)."""
    import builtins
    import sys

    with np.errstate(invalid="ignore"):
        x = _values(np.random.default_rng(5), 2_000)
    want = _floats(x)
    real = builtins.__import__

    def no_msgspec(name, *args, **kw):
        if name == "msgspec":
            raise ImportError(name)
        return real(name, *args, **kw)

    monkeypatch.delitem(sys.modules, "msgspec", raising=False)
    monkeypatch.setattr(builtins, "__import__", no_msgspec)
    assert _floats(x) == want
