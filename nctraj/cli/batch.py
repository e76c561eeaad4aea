"""``nctraj batch``: compile and verify every (program, machine) pair, locally in parallel or on Dask."""
from __future__ import annotations

import glob
import os
from pathlib import Path

import click

from nctraj.cli.options import FloatRange, dialect_option, method_option, tool_table_options

#: the file names a directory argument contributes (case-insensitive)
EXTENSIONS = (".nc", ".ngc", ".gcode", ".gc", ".tap", ".cnc")


def expand_programs(args) -> list[Path]:
    """Files as given, directories searched recursively for G-code files, glob patterns
    expanded (for shells that pass them on); each file once, in the order found."""
    found: list[Path] = []
    for arg in args:
        p = Path(arg)
        if p.is_dir():
            hits = sorted(q for q in p.rglob("*") if q.is_file() and q.suffix.lower() in EXTENSIONS)
            if not hits:
                raise click.BadParameter(f"{arg}: no G-code files ({', '.join(EXTENSIONS)}) in this directory",
                                         param_hint="PROGRAMS")
        elif p.is_file():
            hits = [p]
        elif glob.has_magic(arg):
            hits = sorted(Path(q) for q in glob.glob(arg, recursive=True) if os.path.isfile(q))
            if not hits:
                raise click.BadParameter(f"{arg}: no file matches", param_hint="PROGRAMS")
        else:
            raise click.BadParameter(f"{arg}: no such file or directory", param_hint="PROGRAMS")
        found += hits
    seen, unique = set(), []
    for p in found:
        if p.resolve() not in seen:
            seen.add(p.resolve())
            unique.append(p)
    return unique


@click.command("batch")
@click.argument("programs", nargs=-1, required=True)
@click.option("--machine", "-m", "machines", multiple=True, required=True,
              help="Built-in machine name or machine TOML file; repeat for several machines.")
@click.option("--out", "out_dir", required=True, type=click.Path(file_okay=False),
              help="Folder for the results (DIR/results/<key>/) and the index (DIR/index.json, DIR/index.html).")
@dialect_option()
@method_option()
@click.option("--chord-tol", default=0.005, show_default=True, type=FloatRange(min=0, min_open=True),
              help="Largest chord error (mm) when arcs are split into via points.")
@click.option("--stock", "stock_path", type=click.Path(dir_okay=False, exists=True),
              help="Stock mesh (.stl, millimetres, G-code frame) every pair's rapids must keep out of "
                   "(default: each machine file's [stock]).")
@click.option("--html", is_flag=True, help="Write each pair's report as an HTML page too.")
@click.option("--output", "-o", "output", type=click.Choice(["csv", "json", "npz"]),
              help="Write each pair's trajectory in this format (only where every limit holds).")
@click.option("--rate", default=500.0, show_default=True, type=FloatRange(min=0, min_open=True),
              help="Sample rate (Hz) of CSV and JSON trajectories.")
@click.option("--topp-bound/--no-topp-bound", default=True, show_default=True,
              help="Compute each pair's time-optimal (TOPP) bound for the cycle / TOPP column.")
@click.option("--jobs", "-j", type=click.IntRange(min=1),
              help="Local worker processes [default: the number of cores].")
@click.option("--scheduler", metavar="tcp://HOST:PORT | local:N",
              help="Run on a Dask cluster: a scheduler's address, or local:N for a LocalCluster of N workers.")
@click.option("--timeout", type=FloatRange(min=0, min_open=True), metavar="S",
              help="A pair still computing after S seconds is stopped and recorded as timed out.")
@click.option("--force", is_flag=True, help="Recompute every pair, stored results or not.")
@click.option("--quiet", "-q", is_flag=True, help="Print nothing but errors and the closing line.")
@tool_table_options
def command(programs, machines, out_dir, dialect, method, chord_tol, stock_path, tool_table, html, output, rate,
            topp_bound, jobs, scheduler, timeout, force, quiet):
    """Compile and verify every PROGRAM (files, directories, glob patterns) for every --machine.

    \b
    Examples:
      nctraj batch samples/ --machine mill3 --machine ur5 --out proof
      nctraj batch 'parts/**/*.ngc' -m ur5 --out proof --html -o npz --jobs 8
      nctraj batch parts/ -m ur5 --out proof --scheduler tcp://10.0.0.5:8786 --timeout 600

    Each pair's report lands in DIR/results/<key>/, the key a hash of the
    program, machine files, tool table, stock, options and nctraj version;
    a pair already there is reused (--force recomputes), so an interrupted
    batch resumes where it stopped.  DIR/index.html lists every pair.

    Exit code 0 when every pair keeps every limit, 1 when a pair failed or
    violated a limit, 2 usage error, 130 interrupted.
    """
    from nctraj.batch import Options, make_tasks, run_batch
    from nctraj.batch.engines import DaskEngine, LocalEngine
    from nctraj.cli.progress import ProgressBar

    if jobs is not None and scheduler is not None:
        raise click.UsageError("--jobs is for the local pool, --scheduler for Dask: give one of them")
    if scheduler is not None and not (scheduler.startswith(("tcp://", "tls://", "ucx://", "inproc://"))
                                      or _local_workers(scheduler)):
        raise click.BadParameter(f"{scheduler!r}: use tcp://HOST:PORT or local:N", param_hint="--scheduler")
    if scheduler is not None:
        try:
            import distributed  # noqa: F401
        except ImportError:
            raise click.UsageError("--scheduler needs Dask: pip install 'nctraj[dask]'") from None

    paths = expand_programs(programs)
    options = Options(dialect=dialect, method=method, chord_tol=chord_tol * 1e-3, topp_bound=topp_bound,
                      html=html, output=output, rate=rate)
    tasks = make_tasks(paths, list(machines), options, stock=stock_path, tool_table=tool_table)
    engine = DaskEngine(scheduler, timeout=timeout) if scheduler else LocalEngine(jobs, timeout=timeout)
    bar, failed = None, 0

    def plan(todo: int, reused: int) -> None:
        nonlocal bar
        if not quiet:
            click.echo(f"{len(tasks)} pairs ({len(paths)} programs x {len(machines)} machines): "
                       f"{reused} stored, {todo} to compute on {engine.describe()}")
            bar = ProgressBar(todo, "batch", counters=("failed",))

    def row(r: dict, result) -> None:
        nonlocal failed
        if r["reused"]:
            return
        failed += r["status"] == "error"
        if bar is not None:
            bar.advance(failed=failed)
        if not quiet and r["status"] != "ok":
            click.echo(f"{r['program']} on {r['machine']}: " + (r["reason"] if r["status"] == "error" else
                       f"{r['violations']} violation(s), first on line {r['first_violation']['line']}"))

    result = None
    try:
        result = run_batch(tasks, Path(out_dir), engine, force=force, on_row=row, on_plan=plan)
    finally:
        if bar is not None:
            bar.close()
        if isinstance(engine, DaskEngine):
            engine.close(interrupted=result is None or result.interrupted)
    if result.interrupted:
        click.echo(f"interrupted: {len(result.rows)} of {result.pairs} pairs stored; "
                   "the same command resumes the rest", err=True)
    if not quiet and result.violated:
        click.echo(f"{result.violated} pair(s) violate a limit")
    click.echo(result.closing_line())
    if not quiet:
        click.echo(f"index: {Path(out_dir) / 'index.html'}")
    return result.exit_code


def _local_workers(scheduler: str) -> bool:
    head, _, n = scheduler.partition(":")
    return head == "local" and n.isdigit() and int(n) > 0
