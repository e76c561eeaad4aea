"""``nctraj view``: the machine running a program (or a trajectory file) in the browser, with viser."""
from __future__ import annotations

import json
import signal
import time
from pathlib import Path

import click

from nctraj.cli.options import machine_options


@click.command("view")
@click.argument("source", type=click.Path())
@click.option("--report", "report_path", type=click.Path(dir_okay=False, exists=True),
              help="A report JSON (from compile or verify --report): its violations and slowdowns are shown.")
@click.option("--program", "program_path", type=click.Path(dir_okay=False, exists=True),
              help="With a trajectory file: the G-code program it came from (programmed path, feed ratio, lines).")
@click.option("--dialect", type=click.Choice(["linuxcnc", "grbl", "marlin"]), default="linuxcnc",
              show_default=True, help="G-code dialect.")
@click.option("--color", "color_by", type=click.Choice(["feed", "load"]),
              help="Colour the executed path by tool speed / programmed feed, or by the most loaded joint "
                   "(default: feed when the program is known).")
@click.option("--stock", "stock_path", type=click.Path(dir_okay=False),
              help="Stock mesh (.stl, millimetres, G-code frame); default: the machine file's [stock] box.")
@click.option("--glb", "glb_path", type=click.Path(dir_okay=False),
              help="Also write the scene as a binary glTF (.glb) for Blender or any glTF viewer.")
@click.option("--host", default="127.0.0.1", show_default=True, help="Address the view server listens on.")
@click.option("--port", default=8080, show_default=True, type=click.IntRange(0, 65535),
              help="Port of the view server (0: any free port; the one used is printed).")
@click.option("--quiet", "-q", is_flag=True, help="Print nothing but the address and errors.")
@machine_options
def command(source, machine, report_path, program_path, dialect, color_by, stock_path, glb_path, host, port, quiet):
    """Show SOURCE (a G-code program, compiled first, or a trajectory file) in a browser view.

    The machine's links, the programmed and the executed tool path (coloured by feed
    ratio or joint load), violations in red, the stock, a time slider with play/pause
    and speed, and a G-code line box that jumps to the line and says why it slows down.

    \b
    Examples:
      nctraj view samples/square_pocket.nc --machine ur5
      nctraj view out.npz --machine ur5 --program part.nc --report report.json
      nctraj view part.nc --machine mill3 --glb part.glb --port 0

    The server listens on 127.0.0.1 (the port is printed); Ctrl-C stops it.
    """
    import nctraj
    from nctraj.io.formats import FORMATS, as_trajectory
    from nctraj.render.scene import build_scene

    m = machine
    src = Path(source)
    is_trajectory = src.is_dir() or src.suffix.lower().lstrip(".") in FORMATS
    violations, slowdowns, program = (), (), None
    if is_trajectory:
        traj = nctraj.axes_only(as_trajectory(nctraj.read_recording(src, m)), m)
        if program_path:
            program = nctraj.parse(Path(program_path), dialect=dialect)
    else:
        from nctraj.cli.status import StatusLine

        status = StatusLine(enabled=not quiet)
        try:
            status("parsing")
            compiled = nctraj.compile(src, m, dialect=dialect, stock=stock_path, progress=status)
        finally:
            status.close()
        traj, program = compiled.trajectory, compiled.program
        violations, slowdowns = compiled.report.violations, compiled.slowdowns
    if report_path:
        doc = json.loads(Path(report_path).read_text())
        violations = doc.get("violations", [])
        slowdowns = doc.get("slowdowns", slowdowns)
    stock = nctraj._stock(m, stock_path)
    if color_by == "feed" and program is None:
        raise click.UsageError("--color feed needs the program (give --program with a trajectory file)")
    scene = build_scene(traj, m, program=program, violations=violations, slowdowns=slowdowns, stock=stock,
                        color_by=color_by)
    if glb_path:
        from nctraj.render.glb import write_glb

        write_glb(glb_path, scene)
    from nctraj.view.app import View

    view = View(scene, host=host, port=port, title=f"nctraj: {src.name} on {m.name}")
    try:  # from here on, Ctrl-C stops the view and exits 0
        click.echo(f"nctraj view: http://{host}:{view.port}/  ({len(view.node_names)} scene nodes; Ctrl-C to stop)")
        if not quiet:
            click.echo(f"  {src} on {m.name}: {traj.duration:.2f} s, {len(scene.violations)} violation(s), "
                       f"path coloured by {scene.color_by}")
        while True:
            time.sleep(0.5)
    except KeyboardInterrupt:
        pass
    finally:
        signal.signal(signal.SIGINT, signal.SIG_IGN)  # a second Ctrl-C does not break the shutdown
        view.close()
    return 0
