"""``nctraj verify``: re-check any joint trajectory file against a machine's limits."""
from __future__ import annotations

import sys

import click

from nctraj.errors import input_errors


@click.command("verify")
@click.argument("trajectory", type=click.Path(dir_okay=False))
@click.option("--machine", "-m", default="ur5", show_default=True,
              help="Built-in machine name or a machine TOML file.")
@click.option("--program", "program", type=click.Path(dir_okay=False),
              help="The G-code program the trajectory came from, to quote its lines in the report.")
@click.option("--report", "report_path", type=click.Path(dir_okay=False), help="Write the report as JSON.")
@click.option("--quiet", "-q", is_flag=True, help="Print nothing but errors.")
@input_errors()
def command(trajectory, machine, program, report_path, quiet):
    """Check TRAJECTORY (.csv, .json or .npz) by dense resampling against the machine's limits.

    A CSV from elsewhere works too: a `t` column (s) and one column per joint
    (named `q_<joint>` or `<joint>`, or in joint order), SI units.  Missing
    velocities, accelerations and jerks are taken by finite differences.

    \b
    Examples:
      nctraj verify out.csv --machine ur5
      nctraj verify out.npz --machine ur5 --program part.nc --report check.json

    Exit code 0 when every limit holds, 1 when one is violated or the file is bad.
    """
    from pathlib import Path

    from ik import load_machine
    from nctraj.pipeline import machine_torque
    from nctraj.report import render_text, report_json
    from nctraj.trajio import read_trajectory_file, write_atomic
    from planner.verify import verify

    m = load_machine(machine)
    data = read_trajectory_file(trajectory, m.joint_names)
    if len(data.joint_names) != len(m.joint_names):
        click.echo(f"error: {trajectory}: {len(data.joint_names)} joints, machine {m.name} has "
                   f"{len(m.joint_names)} ({', '.join(m.joint_names)})", err=True)
        sys.exit(1)
    report = verify(data, m.limits, machine_torque(m))
    lines = Path(program).read_text(errors="replace").splitlines() if program else None
    if report_path:
        write_atomic(report_path, report_json(report, lines, {"trajectory": str(trajectory),
                                                             "machine": m.name}).encode())
    if not quiet:
        header = [("trajectory", str(trajectory)), ("machine", m.name)]
        click.echo(render_text(report, lines, header), nl=False)
    sys.exit(0 if report.ok else 1)
