"""The stages wired together: program text → toolpath → via points → joint path → trajectory → report."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import gcode
from ik.jointpath import JointPath
from planner.blend import blend_corners
from planner.lookahead import SpeedPlan
from planner.plan import PlanOptions, plan
from planner.trajectory import Trajectory
from planner.verify import Report, verify

#: Chord tolerance for arcs (m) and longest via step on machines whose joints
#: are not the tool's coordinates (joint-space interpolation leaves the line between via points).
CHORD_TOL = 5e-6
MAX_STEP = 2e-3


@dataclass(frozen=True)
class CompileOptions:
    chord_tol: float = CHORD_TOL
    max_step: float = MAX_STEP
    dialect: str = "linuxcnc"
    method: str = "ruckig"


@dataclass(frozen=True)
class Compiled:
    program: "gcode.Program"
    via: gcode.ViaPoints
    joint_path: JointPath
    trajectory: Trajectory
    speeds: SpeedPlan
    report: Report


def machine_torque(machine):
    """``tau(q, qd, qdd)`` of the machine's dynamics, or None when it has none."""
    if machine.dynamics() is None:
        return None
    return machine.inverse_dynamics


def compile_program(path, machine, options: CompileOptions = CompileOptions(), text: str | None = None) -> Compiled:
    """Run every stage on the program at ``path`` for ``machine``; errors carry file and line."""
    source = Path(path).read_text(errors="replace") if text is None else text
    program = gcode.parse(source, str(path), gcode.ParseOptions(dialect=options.dialect))
    max_step = None if machine.kinematics == "cartesian" else options.max_step
    toolpath = blend_corners(program.toolpath, machine.default_tolerance)
    via = toolpath.discretize(options.chord_tol, max_step)
    jp = machine.solve(via)
    planned = plan(jp, machine.limits, PlanOptions(method=options.method))
    report = verify(planned.trajectory, machine.limits, machine_torque(machine))
    return Compiled(program, via, jp, planned.trajectory, planned.speeds, report)

