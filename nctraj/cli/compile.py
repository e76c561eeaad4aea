"""``nctraj compile``: G-code program → joint trajectory file + verification report."""
from __future__ import annotations

import time
from pathlib import Path

import click

from nctraj.cli.options import FloatRange, dialect_option, machine_options, method_option, tool_table_options
from nctraj.cli.program_options import program_options


@click.command("compile")
@click.argument("program", type=click.Path(dir_okay=False))
@click.option("--output", "-o", type=click.Path(),
              help="Trajectory file: .csv (sampled at --rate), .json (ROS JointTrajectory), .npz (exact pieces), "
                   ".mcap (ROS 2 bag), .hal (LinuxCNC halstreamer stream).")
@click.option("--format", "fmt", type=click.Choice(["csv", "json", "npz", "mcap", "rosbag2", "hal"]),
              help="Format of --output when its suffix does not say (rosbag2: a bag directory).")
@click.option("--rate", default=500.0, show_default=True, type=FloatRange(min=0, min_open=True, max=1e6),
              help="Sample rate (Hz) of CSV, JSON and bag outputs; of a .hal stream too when given "
                   "(else the machine's servo rate).")
@click.option("--report", "report_path", type=click.Path(dir_okay=False),
              help="Write the verification report as JSON.")
@click.option("--chord-tol", default=0.005, show_default=True, type=FloatRange(min=1e-6),
              help="Largest chord error (mm) when arcs are split into via points (at least 0.000001 mm).")
@dialect_option("G-code dialect.")
@program_options
@click.option("--html", "html_path", type=click.Path(dir_okay=False),
              help="Write the verification report as one self-contained HTML page with plots.")
@click.option("--stock", "stock_path", type=click.Path(dir_okay=False),
              help="Stock mesh (.stl, millimetres, G-code frame): every G0 through it is a violation. "
                   "Without it, a [stock] box in the machine file is used.")
@method_option()
@click.option("--smooth/--no-smooth", default=True, show_default=True,
              help="Fit runs of short CAM moves with a smooth curve within their tolerance (G64 P, else the "
                   "machine's); G61 and G61.1 keep the moves as programmed either way.")
@click.option("--glb", "glb_path", type=click.Path(dir_okay=False),
              help="Write the 3D scene (machine at a few poses, programmed and executed paths, violations, "
                   "stock) as a binary glTF for Blender or any glTF viewer; --html links it.")
@click.option("--quiet", "-q", is_flag=True, help="Print nothing but errors.")
@machine_options
@tool_table_options
def command(program, machine, output, fmt, rate, report_path, chord_tol, dialect, parse_options, html_path,
            stock_path, method, smooth, glb_path, quiet, tool_table):
    """Compile PROGRAM (G-code) into a joint trajectory and prove it within the machine's limits.

    \b
    Examples:
      nctraj compile samples/square_pocket.nc --machine ur5 -o out.csv --rate 500 --report report.json
      nctraj compile samples/square_pocket.nc --machine mill3 -o out.json
      nctraj compile part.nc --machine my_robot.toml -o part.npz
      nctraj compile part.nc --machine ur5 -o part.mcap            # then: ros2 bag play -s mcap part.mcap
      nctraj compile part.nc --machine mill3 -o part.hal           # then: halstreamer part.hal (see README)

    Exit code 0 when the trajectory keeps every limit, 1 when the program has
    errors or a limit would be violated: then nothing is written, and the report
    names the joint, time and G-code line.
    """
    import nctraj
    from nctraj.cli.status import StatusLine
    from nctraj.cli.verify import output_writers
    from nctraj.io.formats import output_format, output_target, output_writer
    from nctraj.io.outputs import check_outputs, write_all
    from nctraj.render.text import refusal, render_slowdowns, render_text

    if output:
        fmt = output_format(output, fmt)  # reject an unknown format before any work
    # and a path that cannot be written
    outputs = check_outputs([output and output_target(output, fmt), report_path, html_path, glb_path])
    m = machine
    t0 = time.perf_counter()
    status = StatusLine(enabled=not quiet)
    try:
        status("parsing")
        result = nctraj.compile(Path(program), m, dialect=dialect, method=method, chord_tol=chord_tol * 1e-3,
                                stock=stock_path, progress=status, tool_table=tool_table, smooth=smooth,
                                parse_options=parse_options)
        elapsed = time.perf_counter() - t0
        report = result.report
        extra = {"program": str(program), "machine": m.name, "method": method,
                 "segments": len(result.program.toolpath), "via_points": len(result.via),
                 "compile_seconds": elapsed, "slowdowns": [s.to_dict() for s in result.slowdowns]}
        header = [("program", str(program)), ("machine", f"{m.name} ({m.kinematics}, {len(m.joint_names)} joints)"),
                  ("toolpath", f"{len(result.program.toolpath)} segments, {len(result.via)} via points"),
                  ("compiled in", f"{elapsed:.2f} s")]
        if report.ok:
            status("writing outputs")
            writers = []
            rate_given = click.get_current_context().get_parameter_source("rate").name != "DEFAULT"
            if output:  # (a .hal stream plays at the servo rate unless --rate is given)
                writers.append((output, output_writer(result.trajectory, m, rate, fmt, program=str(program),
                                                      servo_rate=rate if rate_given else m.servo_rate)))
            if glb_path:
                from nctraj.render.glb import glb_bytes
                from nctraj.render.scene import build_scene

                scene = build_scene(result.trajectory, m, program=result.program, violations=report.violations,
                                    slowdowns=result.slowdowns, stock=nctraj._stock(m, stock_path))
                writers.append((glb_path, lambda f: f.write(glb_bytes(scene))))
            writers += output_writers(report, result.trajectory, m, result.program.source_lines,
                                      [("program", str(program)), ("machine", m.name)], report_path, html_path,
                                      extra, glb_path)
            by_user = {o.user: o for o in outputs}
            write_all([(by_user[str(p)], w) for p, w in writers])
    finally:
        status.close()
    if not report.ok:
        # the compiler never hands out a trajectory its own verifier rejects: nothing is written
        if not quiet:
            click.echo(render_text(report, result.program.source_lines, header), nl=False)
        click.echo(refusal(report, str(program), result.program.source_lines), err=True)
        return 1
    if not quiet:
        if output:
            header.append(("trajectory", str(output)))
        click.echo(render_text(report, result.program.source_lines, header), nl=False)
        click.echo(render_slowdowns(result.slowdowns, result.program.source_lines), nl=False)
    return 0
