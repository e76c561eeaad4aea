"""``nctraj verify``: re-check any joint trajectory file against a machine's limits (and its program)."""
from __future__ import annotations

from pathlib import Path

import click

from nctraj.cli.options import dialect_option, machine_options, tool_table_options
from nctraj.cli.program_options import program_options


@click.command("verify")
@click.argument("trajectory", type=click.Path())
@click.option("--program", "program", type=click.Path(dir_okay=False),
              help="The G-code program the trajectory came from: adds feed and path deviation per line "
                   "and quotes its lines in the report.")
@dialect_option("G-code dialect of --program.")
@program_options
@click.option("--stock", "stock_path", type=click.Path(dir_okay=False),
              help="Stock mesh (.stl, millimetres, G-code frame): every G0 through it is a violation. "
                   "Without it, a [stock] box in the machine file is used. Needs --program.")
@click.option("--report", "report_path", type=click.Path(dir_okay=False), help="Write the report as JSON.")
@click.option("--html", "html_path", type=click.Path(dir_okay=False),
              help="Write the report as one self-contained HTML page with plots.")
@click.option("--quiet", "-q", is_flag=True, help="Print nothing but errors.")
@machine_options
@tool_table_options
def command(trajectory, machine, program, dialect, parse_options, stock_path, report_path, html_path, quiet,
            tool_table):
    """Check TRAJECTORY (.csv, .json, .npz, .hal, a ROS 2 bag: .mcap or a rosbag2 directory) against
    the machine's limits: exact pieces (npz) at their exact extremes, samples where they are.

    A CSV from elsewhere works too: a `t` column (s) and one column per joint
    (named `q_<joint>` or `<joint>`, or in joint order), SI units.  Missing
    velocities, accelerations and jerks are taken by finite differences.
    Torque is checked by inverse dynamics where the machine has a URDF.
    A bag (e.g. recorded from the robot) is read from its sensor_msgs/JointState
    topic (/joint_states first), times from the header stamps.

    \b
    Examples:
      nctraj verify out.csv --machine ur5
      nctraj verify out.npz --machine ur5 --program part.nc --report check.json --html check.html
      nctraj verify out.csv --machine mill3 --program part.nc --stock blank.stl
      nctraj verify recorded.mcap --machine ur5 --program part.nc

    Exit code 0 when every limit holds, 1 when one is violated or the file is bad.
    """
    import nctraj
    from nctraj.io.formats import as_trajectory
    from nctraj.render.text import render_text

    if stock_path and not program:
        raise click.UsageError("--stock needs --program (the rapids are the program's G0 moves)")
    from nctraj.io.outputs import check_outputs

    check_outputs([report_path, html_path])  # before any work
    m = machine
    prog = nctraj.parse(Path(program), dialect=dialect,
                        tool_table=nctraj.machine_tools(m, tool_table), machine=m,
                        **parse_options) if program else None
    report = nctraj.verify_file(trajectory, m, program=prog, stock=stock_path)
    lines = prog.source_lines if prog is not None else None
    traj = as_trajectory(nctraj.read_recording(trajectory, m)) if html_path else None
    header = [("trajectory", str(trajectory)), ("machine", m.name)] + ([("program", str(program))] if program else [])
    write_outputs(report, traj, m, lines, header, report_path, html_path,
                  {"trajectory": str(trajectory), "machine": m.name, "program": program})
    if not quiet:
        click.echo(render_text(report, lines, header), nl=False)
    return 0 if report.ok else 1


def output_writers(report, traj, machine, lines, header, report_path, html_path, extra, glb_path=None):
    """(path, writer) of the --report JSON and the --html page that were asked for; the page links
    ``glb_path``."""
    from nctraj.render.text import write_report_json
    from verify import joint_limits

    out = []
    if report_path:  # (written a chunk of per-line rows at a time)
        out.append((report_path, lambda f: write_report_json(f, report, lines, extra)))
    if html_path:
        from nctraj.render.html import render_html

        links = []
        if glb_path:
            import os
            from pathlib import Path

            href = os.path.relpath(Path(glb_path).resolve(), Path(html_path).resolve().parent)
            links.append(("3D scene (glTF, for Blender or any glTF viewer)", href))

        def page(f):
            f.write(render_html(report, traj, joint_limits(machine, traj), lines, header, rate=machine.servo_rate,
                                links=links).encode())
        out.append((html_path, page))
    return out


def write_outputs(report, traj, machine, lines, header, report_path, html_path, extra, glb_path=None):
    """--report JSON and --html page, both or neither (nctraj.io.outputs); the page links ``glb_path``."""
    from nctraj.io.outputs import write_all

    write_all(output_writers(report, traj, machine, lines, header, report_path, html_path, extra, glb_path))
