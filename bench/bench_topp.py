"""The TOPP bound (planner.topp.topp_bound, TOPP-RA in numpy) against toppra, the peer, same run.

On the joint paths of bench_cam's serpentine (100k lines, G64 P0.01, F3000) whose TOPP bounds a
compile computes in its two forks: the path followed (the smoothed program, as planned) and the
programmed path (corners blended, as ``nctraj.pipeline._programmed_bound`` solves it).  For each:
the bound, toppra's (``topp_pieces`` with the same grids, the old ``topp_bound``), their relative
difference, and the CPU seconds of each (toppra already imported; its import is timed apart, in a
fresh process) with their ratio.  Target: the same bound to 1e-9 relative at a small fraction of
toppra's CPU.

Run: ``.venv/bin/python bench/bench_topp.py [--lines N] [--machine mill3 --machine ur5]``.
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_cam import serpentine  # noqa: E402


def toppra_bound(jp, limits) -> float:
    """The bound as toppra computes it: its pieces' durations (one-interval stretches in closed
    form, failed stretches at their top speed, as topp_bound does) plus the dwells."""
    from planner.topp import topp_pieces

    return float(sum(p.duration for p in topp_pieces(jp, limits, fallback=True, straight=True))
                 + np.sum(jp.via.dwell))


def joint_paths(program, machine):
    """(followed, programmed) joint paths of the compile's two TOPP bounds."""
    from ik.identity import resync
    from nctraj.pipeline import MIN_MOVE, CompileOptions, _blend, compile_program
    from planner.prepare.merge import merge_short_moves

    options = CompileOptions(topp_bound=False)
    followed = compile_program(program, machine, options).joint_path
    max_step = None if machine.kinematics in ("cartesian", "lathe") else options.max_step
    merged = merge_short_moves(resync(machine, program.toolpath), MIN_MOVE)
    programmed = machine.solve(_blend(merged, machine, options).discretize(options.chord_tol, max_step))
    return followed, programmed


def cpu(fn, *args, repeat: int = 3):
    """(result, least CPU seconds of ``repeat`` runs)."""
    best = np.inf
    for _ in range(repeat):
        t0 = time.process_time()
        out = fn(*args)
        best = min(best, time.process_time() - t0)
    return out, best


def import_cpu(statement: str) -> float:
    """CPU seconds of ``statement`` in a fresh interpreter, beyond importing numpy and nctraj.pipeline."""
    code = ("import time, numpy, nctraj.pipeline; t0 = time.process_time(); " + statement
            + "; print(time.process_time() - t0)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         cwd=Path(__file__).resolve().parent.parent)
    return float(out.stdout.split()[-1])


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--lines", type=int, default=100_000)
    ap.add_argument("--machine", action="append")
    args = ap.parse_args()
    import nctraj
    from planner.topp import import_toppra, topp_bound

    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    toppra_import = import_cpu("from planner.topp import import_toppra; import_toppra()")
    print(f"import toppra (fresh process): {toppra_import:.3f} s CPU")
    import_toppra()
    program = nctraj.parse(serpentine(args.lines), name="serpentine.nc")
    print(f"{'path':<22}{'bound s':>14}{'toppra s':>14}{'rel diff':>10}{'cpu s':>8}{'toppra':>8}{'ratio':>7}")
    for name in args.machine or ["mill3", "ur5"]:
        machine = nctraj.load_machine(name)
        for label, jp in zip(("followed", "programmed"), joint_paths(program, machine)):
            mine, t_mine = cpu(topp_bound, jp, machine.limits)
            peer, t_peer = cpu(toppra_bound, jp, machine.limits, repeat=1)
            print(f"{name + ' ' + label:<22}{mine:>14.6f}{peer:>14.6f}{abs(mine / peer - 1):>10.1e}"
                  f"{t_mine:>8.3f}{t_peer:>8.3f}{t_peer / t_mine:>7.1f}")


if __name__ == "__main__":
    main()
