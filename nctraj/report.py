"""Rendering of verification reports: a terminal table and a JSON document."""
from __future__ import annotations

import json
import math

from planner.verify import QUANTITIES, Report

UNITS = {"position": "", "velocity": "/s", "acceleration": "/s²", "jerk": "/s³", "torque": ""}
#: Violations listed in the terminal table (the JSON report has them all).
MAX_LISTED = 20


def source_line(lines: list[str] | None, line: int) -> str:
    if not lines or not 1 <= line <= len(lines):
        return ""
    return lines[line - 1].strip()


def report_dict(report: Report, source_lines: list[str] | None = None, extra: dict | None = None) -> dict:
    doc = report.to_dict()
    for v in doc["violations"]:
        v["text"] = source_line(source_lines, v["line"])
    if extra:
        doc.update(extra)
    return doc


def report_json(report: Report, source_lines=None, extra=None) -> str:
    return json.dumps(report_dict(report, source_lines, extra), indent=2, allow_nan=False,
                      default=lambda x: None) + "\n"


def _fmt_ratio(x: float) -> str:
    return "   -  " if x is None or math.isnan(x) else f"{100 * x:5.1f}%"


def render_text(report: Report, source_lines=None, header: list[tuple[str, str]] = ()) -> str:
    """A readable summary: facts, per-joint peak/limit table, then the violations."""
    out = []
    for key, value in header:
        out.append(f"{key + ':':<14}{value}")
    out.append(f"{'duration:':<14}{report.duration:.3f} s  ({report.samples} samples checked)")
    out.append("")
    quantities = [q for q in QUANTITIES if q in report.peak_ratio]
    width = max(len(n) for n in report.joint_names) if report.joint_names else 5
    out.append("peak / limit".ljust(width + 2) + "".join(f"{q:>14}" for q in quantities))
    for j, name in enumerate(report.joint_names):
        out.append(name.ljust(width + 2) + "".join(f"{_fmt_ratio(report.peak_ratio[q][j]):>14}" for q in quantities))
    out.append("")
    if report.ok:
        out.append("OK: no joint exceeds its position, velocity, acceleration, jerk"
                   + (" or torque" if "torque" in report.peak_ratio else "") + " limit.")
        return "\n".join(out) + "\n"
    out.append(f"VIOLATIONS: {len(report.violations)}")
    for v in report.violations[:MAX_LISTED]:
        text = source_line(source_lines, v.line)
        where = f"line {v.line}" + (f": {text}" if text else "")
        out.append(f"  t={v.time:9.4f} s  {v.joint}  {v.quantity} {v.value:+.4g}{UNITS[v.quantity]}"
                   f" (limit {v.limit:.4g}, {100 * v.ratio:.0f}%)  {where}")
    if len(report.violations) > MAX_LISTED:
        out.append(f"  … and {len(report.violations) - MAX_LISTED} more (see --report FILE.json)")
    return "\n".join(out) + "\n"
