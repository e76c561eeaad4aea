"""``nctraj simulate``: run a servo law on the machine's dynamics along a program or trajectory."""
from __future__ import annotations

import time

import click

from nctraj.cli.options import FloatRange, dialect_option, tool_table_options
from nctraj.cli.program_options import program_options

CONTROLLER_NAMES = ("pd", "pd-gravity", "augmented-pd", "computed-torque", "workspace-pd",
                    "augmented-workspace-pd", "adaptive")


class FloatList(click.ParamType):
    """One number, or one per joint separated by commas."""

    name = "X[,X...]"

    def convert(self, value, param, ctx):
        if isinstance(value, (list, tuple, float, int)):
            return value
        try:
            vals = [float(v) for v in str(value).split(",")]
        except ValueError:
            self.fail(f"{value!r} is not a number or a comma-separated list of numbers", param, ctx)
        return vals[0] if len(vals) == 1 else vals


def load_reference(source: str, machine, dialect: str, tool_table=None, parse_options: dict | None = None):
    """(trajectory, source lines or None) from a G-code program or a trajectory file."""
    from pathlib import Path

    import nctraj

    from nctraj.io.formats import FORMATS, as_trajectory

    if Path(source).is_dir() or Path(source).suffix.lower().lstrip(".") in FORMATS:

        from nctraj.io.trajectory import TrajectoryFileError

        traj = nctraj.axes_only(as_trajectory(nctraj.read_recording(source, machine)), machine)
        if traj.n_joints != len(machine.joint_names):
            raise TrajectoryFileError(f"{source}: {traj.n_joints} joints, machine {machine.name} has "
                                      f"{len(machine.joint_names)} ({', '.join(machine.joint_names)})")
        return traj, None
    compiled = nctraj.compile(Path(source), machine, dialect=dialect, tool_table=tool_table,
                              parse_options=parse_options)
    return nctraj.axes_only(compiled.trajectory, machine), compiled.program.source_lines


@click.command("simulate")
@click.argument("source", metavar="PROGRAM.nc|TRAJECTORY", type=click.Path(dir_okay=False))
@click.option("--machine", "-m", default="ur5", show_default=True,
              help="Built-in machine name or machine TOML file; it must have dynamics (a URDF with inertias).")
@click.option("--controller", "-c", type=click.Choice(CONTROLLER_NAMES), default="computed-torque",
              show_default=True, help="Control law (Murray, Li & Sastry ch. 4).  pd and workspace-pd have no "
              "gravity term: on an arm under gravity they sag (that is the lesson of pd-gravity and the "
              "augmented laws).")
@click.option("--kp", type=FloatList(), help="K_p: one value or one per joint/task row "
              "(N·m/rad for pd*, 1/s² for computed-torque and adaptive, N/m for workspace*).")
@click.option("--kv", type=FloatList(), help="K_v, as --kp (units per second).")
@click.option("--bandwidth", default=20.0, show_default=True, type=FloatRange(min=0, min_open=True, max=1e7),
              help="Closed-loop bandwidth (rad/s) of the default gains (beyond 1e7 rad/s, past any servo "
                   "rate's Nyquist frequency, its gains ω² would overflow).")
@click.option("--payload-error", default=0.0, show_default=True, type=FloatRange(min=0),
              help="Payload (kg) at the tool that the plant carries and the controller's model lacks.")
@click.option("--viscous", default=0.0, show_default=True, type=FloatList(),
              help="Viscous joint friction (N·m·s/rad), one value or one per joint.")
@click.option("--coulomb", default=0.0, show_default=True, type=FloatList(),
              help="Coulomb joint friction (N·m), one value or one per joint.")
@click.option("--encoder-counts", type=click.IntRange(min=1),
              help="Encoder counts per revolution (per metre on linear axes); default: exact positions.")
@click.option("--gamma", type=FloatRange(min=0, min_open=True),
              help="Adaptation gain of --controller adaptive.")
@click.option("--rate", type=FloatRange(min=0, min_open=True, max=1e6),
              help="Servo rate (Hz); default: the machine's.")
@click.option("--integrator", type=click.Choice(["midpoint", "euler", "rk4"]), default="midpoint", show_default=True,
              help="Plant integrator, torque held over each servo period: midpoint (2nd order), "
                   "euler (fast, 1st order), rk4.")
@click.option("--settle", default=0.0, show_default=True, type=FloatRange(min=0),
              help="Seconds to keep simulating after the trajectory ends (holding its end).")
@click.option("--duration", type=FloatRange(min=0, min_open=True),
              help="Simulate only the first DURATION seconds (default: the whole trajectory + --settle).")
@click.option("--report", "report_path", type=click.Path(dir_okay=False), help="Write the JSON report.")
@click.option("--html", "html_path", type=click.Path(dir_okay=False), help="Write a self-contained HTML page.")
@dialect_option("G-code dialect of a program.")
@program_options
@click.option("--quiet", "-q", is_flag=True, help="Print nothing but errors.")
@tool_table_options
def command(source, machine, controller, kp, kv, bandwidth, payload_error, viscous, coulomb, encoder_counts,
            gamma, rate, integrator, settle, duration, report_path, html_path, dialect, parse_options, quiet,
            tool_table):
    """Track PROGRAM.nc (compiled first) or a TRAJECTORY file (.csv/.json/.npz) with a servo law
    on the machine's rigid-body dynamics M(θ)θ̈ + C(θ,θ̇)θ̇ + N(θ) = τ.

    \b
    Examples:
      nctraj simulate samples/square_pocket.nc --machine ur5 --controller computed-torque
      nctraj simulate part.npz --controller adaptive --payload-error 2 --report sim.json --html sim.html
      nctraj simulate part.nc --controller pd --kp 2000,2000,800,100,100,50 --kv 200,200,80,10,10,5

    The report gives the joint tracking error, the tool-tip contour error and the
    G-code line where it peaks, peak torque / limit per joint and, for adaptive,
    the payload estimate over time.  Exit code 0 when the loop stayed stable and
    no drive saturated, 1 when it diverged, a drive was asked for more than its
    torque limit, or the input has errors.
    """
    import numpy as np

    from ik import load_machine
    from nctraj.io.outputs import check_outputs, write_all
    from servo import make_controller
    from sim.plant import Plant
    from nctraj.render.sim_html import render_html
    from sim.metrics import summary, to_json, tool_errors
    from sim.simulate import simulate

    outputs = check_outputs([report_path, html_path])  # before any work
    m = load_machine(machine)
    try:
        plant = Plant.from_machine(m, payload=payload_error, viscous=viscous, coulomb=coulomb)
    except ValueError as err:
        raise click.BadParameter(str(err)) from err
    model, tool = m.dynamics()  # the controller's model: the machine as specified, without the payload
    traj, lines = load_reference(source, m, dialect, tool_table, parse_options)
    try:
        q0 = traj.evaluate(traj.start_time)[0]
        ctrl = make_controller(controller, model, tool, q0, kp=kp, kv=kv, bandwidth=bandwidth, gamma=gamma)
    except ValueError as err:
        raise click.BadParameter(str(err)) from err
    servo_rate = rate or m.servo_rate
    t0 = time.perf_counter()
    result = simulate(plant, ctrl, traj, servo_rate, duration=duration or traj.duration + settle, integrator=integrator,
                      encoder_resolution=plant.encoder_resolution(encoder_counts) if encoder_counts else None)
    wall = time.perf_counter() - t0
    extra = {"source": str(source), "machine": m.name, "integrator": integrator,
             "payload_error": payload_error, "kp": np.asarray(ctrl.kp).tolist(), "kv": np.asarray(ctrl.kv).tolist(),
             "encoder_counts": encoder_counts, "wall_seconds": wall}
    tool_err = tool_errors(result, plant)
    doc = summary(result, plant, controller, m.joint_names, tool_err, source_lines=lines, extra=extra)
    writers = [(report_path, lambda f: f.write(to_json(doc).encode())),
               (html_path, lambda f: f.write(render_html(doc, result, plant, tool_err).encode()))]
    by_user = {o.user: o for o in outputs}
    write_all([(by_user[str(p)], w) for p, w in writers if p])  # both or neither
    saturated = [n for n, r in zip(m.joint_names, doc["torque_peak_ratio"]) if r is not None and r > 1.0]
    if not quiet:
        click.echo(render_text(doc, saturated), nl=False)
    return (1 if result.diverged_at is not None or saturated else 0)


def render_text(doc: dict, saturated: list[str]) -> str:
    """The terminal summary of a run."""
    out = [f"{'source:':<14}{doc['source']}", f"{'machine:':<14}{doc['machine']}",
           f"{'controller:':<14}{doc['controller']}  ({doc['integrator']} plant at {doc['rate']:g} Hz"
           + (f", {doc['payload_error']} kg payload unknown to the controller" if doc["payload_error"] else "") + ")",
           f"{'simulated:':<14}{doc['duration']:.3f} s in {doc['wall_seconds']:.2f} s "
           f"({doc['duration'] / max(doc['wall_seconds'], 1e-9):.0f}x real time)", ""]
    width = max(len(n) for n in doc["joint_names"])
    out.append("joint".ljust(width + 2) + f"{'error rms':>16}{'error max':>16}{'peak |τ|/limit':>16}")
    for j, n in enumerate(doc["joint_names"]):
        r, unit = doc["torque_peak_ratio"][j], "m" + doc["joint_units"][j]
        out.append(n.ljust(width + 2) + f"{1e3 * doc['joint_error_rms'][j]:11.4f} {unit:<4}"
                   f"{1e3 * doc['joint_error_max'][j]:11.4f} {unit:<4}"
                   + (f"{100 * r:15.1f}%" if r is not None else f"{'-':>16}"))
    out.append("")
    text = f": {doc['contour_error_text']}" if doc["contour_error_text"] else ""
    out.append(f"contour error max {doc['contour_error_max_um']:.2f} µm at t={doc['contour_error_time']:.3f} s, "
               f"line {doc['contour_error_line']}{text}")
    if "estimates" in doc:
        est = doc["estimates"]
        for name, a, b, truth in zip(est["names"], est["initial"], est["final"], est["truth"]):
            out.append(f"estimate {name}: {a:.4g} -> {b:.4g} (true {truth:.4g})")
    if doc["diverged_at"] is not None:
        out.append(f"DIVERGED: the closed loop blew up at t={doc['diverged_at']:.3f} s; lower the gains "
                   "or raise the servo rate")
    if saturated:
        out.append(f"SATURATED: {', '.join(saturated)} asked for more torque than the limit")
    return "\n".join(out) + "\n"
