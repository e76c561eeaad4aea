"""The planner on the 100k-line serpentine (issue 14): CPU seconds of ``planner.plan.plan``
against its peer, the same plan with every repair round composed afresh
(``INCREMENTAL_REPAIR = False``), in the same run, with the ratio and a check that
both trajectories are the same bit for bit.

The joint path is the compile's own (``compile_program(...).joint_path``, TOPP bounds
off); each figure is the least CPU (``time.process_time``) of ``--repeat`` plans, so the
neighbours' load shows less than in the wall time.  The load average is printed.

Run: ``.venv/bin/python bench/bench_plan.py [--lines N] [--machine mill3 --machine ur5]``.
"""
from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_cam import serpentine  # noqa: E402


def least_cpu(f, repeat: int):
    best, out = np.inf, None
    for _ in range(repeat):
        c0 = time.process_time()
        out = f()
        best = min(best, time.process_time() - c0)
    return best, out


def same(p, q) -> bool:
    arrays = lambda x: (x.trajectory.breaks, x.trajectory.coeffs, x.trajectory.line, x.via_times,  # noqa: E731
                        x.junction_speed, x.repaired)
    return all(a.shape == b.shape and a.tobytes() == b.tobytes() for a, b in zip(arrays(p), arrays(q)))


def main():
    import nctraj
    from nctraj.pipeline import CompileOptions, _tool_jacobians, _tool_velocity, compile_program
    from planner import plan as plan_module
    from planner.plan import PlanOptions, plan

    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--lines", type=int, default=100_000)
    ap.add_argument("--machine", action="append")
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    program = nctraj.parse(serpentine(args.lines), name="serpentine.nc")
    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    print(f"{'serpentine':<20}{'units':>7}{'repaired':>9}{'rounds':>7}{'plan cpu s':>12}{'afresh cpu s':>14}"
          f"{'ratio':>7}  same")
    for name in args.machine or ["mill3", "ur5"]:
        machine = nctraj.load_machine(name)
        jp = compile_program(program, machine, CompileOptions(topp_bound=False)).joint_path
        tools = (_tool_jacobians(machine), _tool_velocity(machine))
        run = lambda: plan(jp, machine.limits, PlanOptions(), *tools)  # noqa: E731
        rounds = []
        real = plan_module.Composer.compose
        plan_module.Composer.compose = lambda self, law: rounds.append(1) or real(self, law)
        try:
            run()
        finally:
            plan_module.Composer.compose = real
        cpu, p = least_cpu(run, args.repeat)
        plan_module.INCREMENTAL_REPAIR = False
        try:
            peer, q = least_cpu(run, args.repeat)
        finally:
            plan_module.INCREMENTAL_REPAIR = True
        print(f"{args.lines // 1000}k {name:<16}{p.repaired.size:>7}{int(p.repaired.sum()):>9}{len(rounds):>7}"
              f"{cpu:>12.3f}{peer:>14.3f}{cpu / peer:>7.2f}  {same(p, q)}")
    print(f"load average {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
