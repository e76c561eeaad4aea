"""The --report JSON of a dense CAM program: nctraj's writer against the json encoder row by row.

Compiles bench_cam's serpentine (default 100k lines) once, then writes its report both ways: the
json module's C encoder on each row's dict (render.text.report_json, the peer; the writer before
issue 14) and write_report_json (rows written by column). Prints CPU seconds (process_time, best of
three), the ratio, and whether the bytes are equal.

Run: ``.venv/bin/python bench/bench_report.py [--lines N] [--machine mill3]``.
"""
from __future__ import annotations

import argparse
import io
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench_cam import serpentine  # noqa: E402


def best_cpu(fn, repeat: int = 3) -> float:
    best = float("inf")
    for _ in range(repeat):
        t = time.process_time()
        fn()
        best = min(best, time.process_time() - t)
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--lines", type=int, default=100_000)
    ap.add_argument("--machine", action="append")
    args = ap.parse_args()
    import nctraj
    from nctraj.render.text import report_json, write_report_json

    program = serpentine(args.lines)
    print(f"load average {os.getloadavg()[0]:.1f}; serpentine {args.lines} lines")
    print(f"{'machine':8} {'rows':>7} {'MB':>6} {'json encoder s':>15} {'nctraj s':>9} {'ratio':>6}  bytes")
    for name in args.machine or ["mill3"]:
        result = nctraj.compile(program, name)
        report, lines = result.report, result.program.source_lines
        out = io.BytesIO()
        peer = best_cpu(lambda: report_json(report, lines).encode())
        ours = best_cpu(lambda: write_report_json(io.BytesIO(), report, lines))
        write_report_json(out, report, lines)
        same = out.getvalue() == report_json(report, lines).encode()
        print(f"{name:8} {len(report.path.lines):7d} {len(out.getvalue()) / 1e6:6.1f} {peer:15.3f} {ours:9.3f} "
              f"{peer / ours:6.1f}  {'equal' if same else 'DIFFERENT'}")


if __name__ == "__main__":
    main()
