"""nctraj: G-code to joint trajectories, with limits proven and a servo loop simulated.

The library's front door (the command line is built on it)::

    import nctraj

    result = nctraj.compile("G21 G90\\nG1 X10 Y5 F600\\nM2\\n", "mill3")
    result.report.ok, result.trajectory.duration, result.report.topp_bound
    report = nctraj.verify_file("out.csv", "ur5", program=Path("part.nc"))
    sim = nctraj.simulate(result, "ur5", controller="computed-torque")

``program`` is G-code text (``str``), a ``pathlib.Path`` to a file, or a parsed
``gcode.Program`` (a one-line ``str`` that names an existing file, ``"part.nc"``, is read as
that file, as the command line would); ``machine`` a built-in name, a machine TOML path or an
``ik.Machine``.  Bad input raises :class:`Error` (``file:line:col: error: …``);
nothing here ever exits the process.  Heavy modules are imported on first use,
so ``import nctraj`` stays cheap.
"""
from __future__ import annotations

import os
from pathlib import Path

__version__ = "0.1.0"
__all__ = ["compile", "verify_file", "simulate", "parse", "load_machine", "Error", "__version__"]


def __getattr__(name):
    """``nctraj.Error`` (gcode.errors.InputError), imported on first use (PEP 562): importing gcode
    brings numpy, and the command line must answer Ctrl-C before that import starts."""
    if name == "Error":
        from gcode.errors import InputError

        return InputError
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def load_machine(machine, **overrides):
    """An ``ik.Machine`` from a built-in name, a TOML path, or a Machine (returned as it is).
    ``overrides``: work_origin, tool, config, tool_rotation, as ``ik.load_machine`` takes them."""
    from ik import Machine
    from ik import load_machine as _load

    if isinstance(machine, Machine):
        return machine
    return _load(machine, **overrides)


def parse(program, *, dialect: str = "linuxcnc", name: str | None = None, machine=None, **options):
    """The interpreted program (``gcode.Program``) of G-code text, a file Path, or a Program.
    ``options`` are ``gcode.ParseOptions`` fields; ``name`` labels text in error messages;
    ``machine`` (an ``ik.Machine``) brings its [mcodes] table, starting kinematics and wrapped axes."""
    import gcode

    if isinstance(program, gcode.Program):
        return program
    if machine is not None:
        options = {"mcodes": machine.spec.mcodes, "kinematics": machine.spec.kinematics_mode,
                   "wrapped_axes": machine.wrapped_axes} | _switch(machine) | options
    opts = gcode.ParseOptions(dialect=dialect, **options)
    if isinstance(program, os.PathLike) or names_a_file(program):
        return gcode.parse_file(Path(program), opts)
    if isinstance(program, str):
        return gcode.parse(program, name or "<string>", opts)
    raise TypeError("program must be G-code text (str), a pathlib.Path or a gcode.Program, "
                    f"not {type(program).__name__}")


#: file name endings of G-code programs (no G-code line ends so)
GCODE_SUFFIXES = (".nc", ".ngc", ".gcode", ".tap", ".cnc", ".gc", ".ncc")


def names_a_file(program) -> bool:
    """True for a one-line str that is the path of an existing file: ``compile("part.nc")``
    means the file, not one line of G-code (no G-code line is also a file's path by chance)."""
    if not (isinstance(program, str) and "\n" not in program and 0 < len(program) < 4096):
        return False
    if Path(program).is_file():
        return True
    if Path(program).suffix.lower() in GCODE_SUFFIXES:   # meant as a file: say so, not "unknown word"
        from gcode.errors import InputError

        raise InputError("no such file", file=program)
    return False


def _switch(machine) -> dict:
    """The position conversion at M428/M429 for a machine whose [mcodes] switch kinematics."""
    if not {"tcp", "identity"} & set(machine.spec.mcodes.values()):
        return {}
    from ik.identity import KinematicsSwitch

    return {"kinematics_switch": KinematicsSwitch(machine)}


def compile(program, machine="ur5", *, dialect: str = "linuxcnc", method: str = "double-s",
            chord_tol: float | None = None, stock=None, topp_bound: bool = True, progress=None,
            tool_table=None, name: str | None = None, smooth: bool = True, parse_options: dict | None = None):
    """Compile ``program`` for ``machine`` into a verified joint trajectory: a ``Compiled``
    (``.program``, ``.joint_path``, ``.plan``, ``.report``, ``.slowdowns``; ``.trajectory``,
    ``.via`` and ``.topp_bound`` read through).

    method: the timing law (double-s, ruckig, lfpb, cubic, quintic, toppra); chord_tol: the
    largest chord error of arcs split into via points (m); stock: a ``verify.Stock`` or the
    path of an STL (mm) that rapids must keep out of (default: the machine file's [stock]);
    progress: called with the name of each stage as it starts; tool_table: a ``gcode.ToolTable``
    (``gcode.read_tool_table(path)``), else the machine file's [[tool]] entries; name: labels
    program text in error messages (as a file is named by its path); smooth: fit runs of short
    CAM moves with a smooth curve within their tolerance (G64 P; G61 keeps them anyway);
    parse_options: more ``gcode.ParseOptions`` fields (sub_path, max_segments, ...).
    """
    from gcode.errors import InputError as Error
    from nctraj.pipeline import CHORD_TOL, CompileOptions, compile_program

    m = load_machine(machine)
    prog = parse(program, dialect=dialect, name=name, tool_table=machine_tools(m, tool_table), machine=m,
                 **(parse_options or {}))
    options = CompileOptions(chord_tol=CHORD_TOL if chord_tol is None else float(chord_tol), dialect=dialect,
                             method=method, topp_bound=topp_bound, smooth=smooth)
    try:
        return compile_program(prog, m, options, stock=_stock(m, stock), progress=progress or _silent)
    except Error as err:
        raise err.located(file=prog.filename) from None


def verify_file(trajectory, machine, *, program=None, dialect: str = "linuxcnc", stock=None, tool_table=None):
    """Check a trajectory file (this tool's CSV, JSON, npz, hal stream or ROS 2 bag, or a CSV or bag
    from elsewhere: a bag's sensor_msgs/JointState topic, /joint_states first) against
    ``machine``'s limits and, with its ``program``, the feed, path and rapids: a ``verify.Report``.
    ``tool_table``: for the program, as :func:`compile` takes it."""
    from gcode.errors import InputError as Error
    from nctraj.io.formats import as_trajectory
    from verify import check_limits, check_program, joint_limits, machine_torque

    m = load_machine(machine)
    names = m.joint_names_with_spindle()       # (the axes, and the spindle when the machine has one)
    data = read_recording(trajectory, m)
    if len(data.joint_names) not in (len(m.joint_names), len(names)):
        spindle = f" and the spindle {names[-1]}" if len(names) > len(m.joint_names) else ""
        raise Error(f"{len(data.joint_names)} joints, machine {m.name} has {len(m.joint_names)} "
                    f"({', '.join(m.joint_names)}){spindle}", file=str(trajectory))
    report = check_limits(data, joint_limits(m, data), machine_torque(m), m.servo_rate)
    if program is None:
        if stock is not None:
            raise Error("a stock check needs the program (the rapids are the program's G0 moves)")
        return report
    prog = parse(program, dialect=dialect, tool_table=machine_tools(m, tool_table), machine=m)
    traj = as_trajectory(data)
    try:
        return report.with_program(check_program(traj, m, prog.toolpath, _stock(m, stock))).with_notes(prog.notes())
    except Error as err:
        raise err.located(file=str(trajectory)) from None


def simulate(reference, machine="ur5", *, controller: str = "computed-torque", rate: float | None = None,
             settle: float = 0.5, integrator: str = "midpoint", payload_error: float = 0.0, **gains):
    """Track ``reference`` (a ``Compiled``, a ``planner.trajectory.Trajectory`` or a trajectory
    file Path) with a servo law on the machine's rigid-body dynamics: a ``sim.simulate.SimResult``.
    ``gains``: kp, kv, bandwidth, gamma as ``servo.make_controller`` takes them."""
    from planner.trajectory import Trajectory
    from servo import make_controller
    from sim.plant import Plant
    from sim.simulate import simulate as _simulate

    m = load_machine(machine)
    if isinstance(reference, (str, os.PathLike)):
        from nctraj.io.formats import as_trajectory

        reference = as_trajectory(read_recording(reference, m))
    traj = axes_only(reference if isinstance(reference, Trajectory) else reference.trajectory, m)
    plant = Plant.from_machine(m, payload=payload_error)
    model, tool = m.dynamics()
    ctrl = make_controller(controller, model, tool, traj.evaluate(traj.start_time)[0], **gains)
    return _simulate(plant, ctrl, traj, rate or m.servo_rate, duration=traj.duration + settle, integrator=integrator)


def read_recording(path, machine):
    """A trajectory file of ``machine``'s axes (or its axes and its spindle), as
    nctraj.io.formats.read_trajectory_file reads it, with its continuous joints' whole turns
    restored where it was recorded within one turn (verify.samples.unwrap_turns): what verify
    checks, its page plots, simulate tracks and view shows is the same motion."""
    from nctraj.io.formats import read_trajectory_file
    from verify.samples import Samples, unwrap_turns

    data = read_columns(read_trajectory_file, path, machine)
    if isinstance(data, Samples):              # (a trajectory of this tool's own is already continuous)
        data = unwrap_turns(data, machine.kin.continuous)
    return data


def read_columns(read, path, machine):
    """``read(path, joint_names)`` of a file with the machine's axes, or its axes and its spindle."""
    from nctraj.io.trajectory import TrajectoryFileError

    names = machine.joint_names_with_spindle()
    if len(names) > len(machine.joint_names):
        try:
            return read(path, names)
        except TrajectoryFileError:
            pass                               # (a file of the axes alone)
    return read(path, machine.joint_names)


def axes_only(traj, machine):
    """``traj`` without the spindle's column (the servo loop simulates the axes; the spindle's
    torque, its inertia times its acceleration, is checked by the verifier)."""
    from planner.trajectory import Trajectory

    n = len(machine.joint_names)
    if traj.n_joints == n + 1 and getattr(machine, "spindle", None) is not None \
            and traj.joint_names[-1] == machine.spindle.name:
        return Trajectory(traj.breaks, traj.coeffs[:, :, :n], traj.joint_names[:n], traj.line)
    return traj


def machine_tools(machine, tool_table=None):
    """The tool table a program runs with on ``machine``: ``tool_table`` if given, else the machine
    file's [[tool]] entries (an empty dict: none)."""
    if tool_table is not None:
        return tool_table
    return getattr(machine.spec, "tools", None) or {}


def _stock(machine, stock):
    """The stock to check rapids against: a Stock as it is, an STL path, else the machine's [stock]."""
    from verify.stock import Stock, stock_for

    if isinstance(stock, Stock):
        return stock
    return stock_for(machine, None if stock is None else str(Path(stock)))


def _silent(stage: str) -> None:
    pass
