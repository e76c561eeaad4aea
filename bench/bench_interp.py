"""The block interpreter's general path: CPU µs per executed block, beside the fast path's µs per
plain G1 line (the bound) in the same run.

Programs: the O-word while loop of one incremental G1 and one assignment per pass; a
subroutine-heavy program (a call with two arguments per pass, whose body moves twice and
computes with named and numbered parameters); the corpus programs
``../shared/corpus/lcnc_mmount_drilling_subs.ngc`` (O-word subroutines and canned cycles, run with
its header's tool table) and ``lcnc_bezel_params_exprs.ngc`` (parameters and expressions on
every line), each parsed repeatedly (skipped when the corpus is absent); and N plain ``G1 X Y``
lines through the vectorised fast path.  Times are CPU (``time.process_time``, best of
``--repeat``), since the machine is shared.

    .venv/bin/python bench/bench_interp.py [--passes 50000] [--repeat 3]
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

import gcode

CORPUS = Path(__file__).resolve().parents[1] / ".." / "shared" / "corpus"


#: the tool table the mmount program's header lists (LinuxCNC's "T P Z D comment" columns)
MMOUNT_TOOLS = ("1 1 -1.1901 0.250\n2 2 -0.2875 0.209\n3 3 0.0 0.1406\n4 4 -1.6630 0.25\n"
                "5 5 -1.5042 0.5\n15 15 -1.5042 0.55\n6 6 -0.1833 0.25\n")


def loop_program(n: int) -> str:
    return (f"#1=0\no100 while [#1 lt {n}]\nG91 G1 X0.001 F100\n#1=[#1+1]\n"
            "o100 endwhile\nM2\n")


def sub_program(n: int) -> str:
    return ("o200 sub\n#<a> = [#1 * 0.5]\nG90 G1 X#<a> Y[#2 + 1] F300\nG0 Z[#1 MOD 3]\no200 endsub\n"
            f"#10 = 0\no110 repeat [{n}]\no200 call [#10] [#10 * 2]\n#10 = [#10 + 0.01]\n"
            "o110 endrepeat\nM2\n")


def plain_program(n: int) -> str:
    return "G21 G90 G1 F600\n" + "".join(f"G1 X{(k % 500) * 0.1:.3f} Y{k // 500 * 0.2:.3f}\n"
                                          for k in range(n)) + "M2\n"


def cpu(fn, repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        t = time.process_time()
        fn()
        best = min(best, time.process_time() - t)
    return best


def blocks_of(text: str, options=None) -> int:
    """Blocks the interpreter executes (its own count; O-word lines included)."""
    from gcode.dialects import DIALECTS
    from gcode.interpreter import Interpreter
    from gcode.program import _run, _normalized, split_lines

    opt = options or gcode.ParseOptions()
    text = _normalized(text)
    it = Interpreter(split_lines(text), "<bench>", opt, DIALECTS[opt.dialect])
    _run(it, opt, text, streaming=False)
    return it.executed


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--passes", type=int, default=50_000)
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    rows = []
    cases = [("while loop (G91 G1 + #1=[#1+1])", loop_program(a.passes), None),
             ("subroutine call per pass", sub_program(a.passes // 5), None)]
    mmount = CORPUS / "lcnc_mmount_drilling_subs.ngc"
    if mmount.is_file():
        table = gcode.parse_tool_table(MMOUNT_TOOLS, "mmount.tbl", "inch")
        cases.append((mmount.name, mmount.read_text(), gcode.ParseOptions(tool_table=table)))
    bezel = CORPUS / "lcnc_bezel_params_exprs.ngc"
    if bezel.is_file():
        cases.append((bezel.name, bezel.read_text(), None))
    for name, text, opt in cases:
        n = blocks_of(text, opt)
        times = max(1, a.passes // max(n, 1) // 4)     # small programs: parsed this many times
        t = cpu(lambda: [gcode.parse(text, options=opt) for _ in range(times)], a.repeat) / times
        segs = len(gcode.parse(text, options=opt).toolpath.kind)
        rows.append((name, n, segs, t))
    plain = plain_program(a.passes)
    t_fast = cpu(lambda: gcode.parse(plain), a.repeat)
    fast_us = t_fast / a.passes * 1e6
    print(f"{'program':40s} {'blocks':>8s} {'segments':>9s} {'µs/block':>9s} {'µs/segment':>10s} {'x fast line':>11s}")
    for name, n, segs, t in rows:
        print(f"{name:40s} {n:8d} {segs:9d} {t / n * 1e6:9.2f} {t / max(segs, 1) * 1e6:10.2f} "
              f"{t / n * 1e6 / fast_us:11.1f}")
    print(f"{'fast path: plain G1 X Y lines':40s} {a.passes:8d} {a.passes:9d} {fast_us:9.2f} "
          f"{fast_us:10.2f} {1.0:11.1f}")


if __name__ == "__main__":
    main()
