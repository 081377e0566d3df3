"""What ``solve`` and ``compare`` do, without click: check, load, analyse, plot, write.

Order matters for the user: everything that can be checked without the analysis (figure
paths, point names, option combinations) is checked first, so bad input costs no time and
fails with exit status 2; figures are written before stdout, so a failure leaves no output.
Nothing but data goes to stdout with ``--format json|csv``; the progress bar is on stderr.
"""

from __future__ import annotations

import itertools
import sys
from dataclasses import field

from ..core.errors import InputError
from ..core.record import frozen
from .display import Display


@frozen
class Request:
    """The options of one ``solve`` or ``compare`` command."""

    linkage: str
    at: tuple = ()
    fmt: str = "table"
    intervals: int | None = None
    branch: object = None
    allow_branch_switch: bool = False
    plot: str | None = None
    plot_components: str | None = None
    display: Display = field(default_factory=Display)
    quiet: bool = False
    points: tuple = ()
    output: str | None = None
    given: tuple = ()


def _prepare(request: Request):
    import os

    from ..analysis import load
    from ..input.catalog import resolve
    from ..input.limits import check_intervals

    check_intervals(request.intervals)
    if request.plot or request.plot_components:
        from .plot import check_path

        if request.plot:
            check_path(request.plot, "--plot")
        if request.plot_components:
            check_path(request.plot_components, "--plot-components")
    path = resolve(request.linkage)
    if request.output is not None:
        from .atomic import check_output_path

        check_output_path(request.output)
        if os.path.isfile(path) and os.path.exists(request.output) and os.path.samefile(path, request.output):
            raise InputError("--output is the linkage file itself; give another file name",
                             file=request.output)
    linkage, motion = load(path, dict(request.given))
    return linkage, motion


def _located(function, path):
    """Run ``function``; an input error without a file (e.g. --at outside the file's
    motion.time) names the linkage file."""
    try:
        return function()
    except InputError as error:
        error.file = error.file or path
        raise


def _analyse(request: Request, linkage, motion, want_history: bool, stream: bool = False):
    """The reported result and, for figures, the whole-motion history (the same if no --at).

    With ``stream`` (JSON or CSV, no figure) the result is an iterator of consecutive pieces
    (:func:`kinacc.analysis.analyse_chunks`) whose rates are computed as they are written.
    """
    from ..analysis import analyse
    from .progress import progress_for

    progress = progress_for(f"{linkage.name}: following the motion", request.quiet)
    try:
        at = list(request.at) if request.at else None
        options = dict(intervals=request.intervals, branch=request.branch, progress=progress,
                       allow_branch_switch=request.allow_branch_switch)
        if stream:
            from ..analysis import analyse_chunks

            pieces = _located(lambda: analyse_chunks(linkage, motion, at=at, **options),
                              linkage.source)
            first = next(pieces)
            _warn_switches(first)
            return itertools.chain([first], pieces), None
        result = _located(lambda: analyse(linkage, motion, at=at, **options), linkage.source)
        history = result
        if want_history and at is not None:
            history = analyse(linkage, motion, **options)
    finally:
        if progress is not None:
            progress.close()
    _warn_switches(result)
    return result, history


def _warn_switches(result) -> None:
    for switch in result.branch_switches:
        print(f"kinacc: warning: at t ≈ {switch.t:.6g} s: {switch.message()}", file=sys.stderr)


def _emit(request: Request, result, tables, points=()) -> None:
    """Write ``result`` (a Result, or an iterator of pieces for JSON/CSV) to stdout, or
    atomically to ``--output``."""
    from . import export

    def write(handle):
        if request.fmt == "json":
            pieces = [result] if hasattr(result, "t") else result
            export.write_json(pieces, handle, points)
        elif request.fmt == "csv":
            pieces = [result] if hasattr(result, "t") else result
            export.write_csv(pieces, handle)
        else:
            from .table import render

            render(tables(), file=handle)

    if request.output is None:
        write(sys.stdout)
    else:
        from .atomic import atomic_write

        atomic_write(request.output, write)


def compare(request: Request) -> None:
    """``kinacc compare``: per-instant tables with ``--at``, else the whole-motion summary."""
    linkage, motion = _prepare(request)
    want_history = bool(request.plot or request.plot_components)
    stream = request.fmt != "table" and not want_history
    result, history = _analyse(request, linkage, motion, want_history, stream)
    marks = result if request.at else None
    if want_history:
        from .plot import compare_figure, components_figure, save

        if request.plot:
            save(compare_figure(history, marks, request.display), request.plot)
        if request.plot_components:
            save(components_figure(history, marks, request.display), request.plot_components)

    def with_adams_functions():  # tables only: JSON and CSV runs import neither it nor rich
        from rich.text import Text

        from .adams_functions import lines
        from .table import compare_tables, summary_tables

        tables = compare_tables if request.at else summary_tables
        return tables(result, request.display) + [Text("\n".join(lines(result.linkage)))]

    _emit(request, result, with_adams_functions)


def solve(request: Request) -> None:
    """``kinacc solve``: pair positions, velocities, accelerations, and ``--points``."""
    linkage, motion = _prepare(request)
    specs = ()
    if request.points:
        if request.fmt == "csv":
            raise InputError("--points is not part of the CSV contract (one row per sample and "
                             "pair); use --format json or table")
        from ..derive.points import parse_points

        specs = parse_points(request.points, linkage)
    stream = request.fmt != "table" and not request.plot
    result, history = _analyse(request, linkage, motion, bool(request.plot), stream)
    if request.plot:
        from .plot import save, solve_figure

        save(solve_figure(history, result if request.at else None, request.display,
                          inputs=tuple(motion.inputs)), request.plot)

    def tables():
        from .table import solve_tables

        return solve_tables(result, request.display, motion, specs)

    _emit(request, result, tables, specs)
