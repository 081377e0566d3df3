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
    links: bool = False
    output: str | None = None
    motion: str | None = None
    strict_limits: bool = False
    per_instant: bool = False
    given: tuple = ()


def _prepare(request: Request):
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
    from .atomic import check_distinct

    check_distinct({"--output": request.output, "--plot": request.plot,
                    "--plot-components": request.plot_components},
                   {"the linkage file": path, "the motion file": request.motion})
    if request.output is not None:
        from .atomic import check_output_path

        check_output_path(request.output)
    linkage, motion = load(path, request.motion, dict(request.given))
    warn_radian_inputs(linkage, motion)
    if request.at:
        from dataclasses import replace

        from ..input.values import within_range

        at = _located(lambda: tuple(within_range(t, motion.grid) for t in request.at), path)
        request = replace(request, at=at)
    return linkage, motion, request


def warn_radian_inputs(linkage, motion) -> None:
    """One warning on stderr when a file with ``units: {angle: deg}`` drives an angle with
    an expression written like radians (:func:`kinacc.input.units.looks_like_radians`): in
    such a file ``2*pi*t`` is 6.28 deg/s, not one turn per second."""
    import math

    from ..input.units import looks_like_radians

    suspects = [(linkage.pairs[i].name, scaled.expression.source)
                for i, scaled in sorted(motion.inputs.items())
                if linkage.pairs[i].is_angular and scaled.factor == math.pi / 180.0
                and looks_like_radians(scaled.expression.source)]
    if not suspects:
        return
    line = motion.lines.get("motion.inputs")
    where = f"{linkage.source}:{line}" if line else linkage.source
    def short(text):
        return text if len(text) <= 40 else text[:39] + "…"

    shown = ", ".join(f"{name}: {short(source)}" for name, source in suspects)
    first = short(suspects[0][1])
    print(f"kinacc: warning: {where}: angles in this file are in deg, but input {shown} uses pi "
          f"as radians do ({first} is read in deg); write '{first} rad' if radians are meant, "
          f"or the angle in deg (360*t is one turn a second)", file=sys.stderr)


def _located(function, path):
    """Run ``function``; an input error without a file (e.g. --at outside the file's
    motion.time) names the linkage file."""
    try:
        return function()
    except InputError as error:
        error.file = error.file or path
        raise


def _analyse(request: Request, linkage, motion, at=None):
    """The result at ``at`` (default: the grid), whole: for tables of instants."""
    from ..analysis import analyse
    from .progress import progress_for

    progress = progress_for(f"{linkage.name}: following the motion", request.quiet)
    try:
        result = _located(lambda: analyse(linkage, motion, at=at, **_options(request, progress)),
                          linkage.source)
    finally:
        if progress is not None:
            progress.close()
    _warn_switches(result)
    from ..derive.joints import reported

    return reported(result)


def _options(request: Request, progress=None) -> dict:
    return {"intervals": request.intervals, "branch": request.branch, "progress": progress,
            "allow_branch_switch": request.allow_branch_switch}


def _pieces(request: Request, linkage, motion, at=None):
    """The analysis in consecutive pieces (:func:`kinacc.analysis.analyse_chunks`), the first
    computed (so that its errors come before any output); an iterator with ``samples``."""
    from ..analysis import Pieces, analyse_chunks
    from .progress import progress_for

    progress = progress_for(f"{linkage.name}: following the motion", request.quiet)
    try:
        pieces = _located(lambda: analyse_chunks(linkage, motion, at=at,
                                                 **_options(request, progress)), linkage.source)
        first = next(pieces)
    finally:
        if progress is not None:
            progress.close()
    _warn_switches(first)
    if linkage.joints:     # one row per joint (kinacc.derive.joints)
        from ..derive.joints import reported

        return Pieces(map(reported, itertools.chain([first], pieces)), pieces.samples)
    return Pieces(itertools.chain([first], pieces), pieces.samples)


@frozen
class Walk:
    """What one pass over the grid gathered (:func:`_walk`); None where not asked for."""

    summary: object = None   # kinacc.derive.verdict.Summary
    peaks: object = None     # kinacc.derive.peaks.Peaks
    history: object = None   # Result: the decimated history for figures (kinacc.report.history)
    linkage: object = None


def _walk(request: Request, linkage, motion, summary=False, peaks=False, history=None,
          watch: bool = False) -> Walk:
    """One pass over the motion's grid, piece by piece, keeping only what is asked: the
    whole-motion comparison ``summary``, the pairs' ``peaks``, and a ``history`` for figures
    (``"solve"``, ``"compare"`` or ``"components"``, :class:`kinacc.report.history.History`).
    Memory: one piece and the position stage's pair variables, whatever the grid's length.
    With ``watch`` the grid is what is reported: pairs leaving their range are said
    (:func:`_watch_limits`)."""
    pieces = _pieces(request, linkage, motion)
    if watch:
        pieces = _watch_limits(request, linkage, pieces)
    running = running_peaks = kept = None
    if summary or history in ("compare", "components"):
        from ..derive import verdict

        running = verdict.RunningSummary()
    if peaks:
        from ..derive.peaks import RunningPeaks

        running_peaks = RunningPeaks()
    if history:
        from .history import History

        kept = History(pieces.samples, components=history == "components")
    for piece in pieces:
        comparison = None
        if running is not None:
            comparison = verdict.compare(piece)
            running.add(comparison)
        if running_peaks is not None:
            running_peaks.add(piece)
        if kept is not None:
            kept.add(piece, comparison)
    return Walk(summary=running.summary() if running is not None else None,
                peaks=running_peaks.peaks() if running_peaks is not None else None,
                history=kept.result() if kept is not None else None,
                linkage=_shown(linkage))


def _shown_inputs(linkage, motion):
    from ..derive.joints import shown_inputs

    return shown_inputs(_shown(linkage), motion)


def _shown(linkage):
    """The linkage as the report lists it (one row per joint, :mod:`kinacc.derive.joints`)."""
    if not linkage.joints:
        return linkage
    from ..derive.joints import reported_linkage

    return reported_linkage(linkage)


def _watch_limits(request: Request, linkage, result):
    """Pairs leaving their range (URDF ``<limit>``, :mod:`kinacc.derive.limits`): a warning on
    stderr, or with ``--strict-limits`` an error. A streamed result (an iterator of pieces) is
    watched as it is written; the warnings follow it."""
    if not linkage.limits:
        return result
    from ..derive.limits import LimitWatch

    watch = LimitWatch(linkage)
    if not watch.active:
        return result

    def report():
        if request.strict_limits:
            watch.raise_first()
        for line in watch.messages():
            print(f"kinacc: warning: {line}", file=sys.stderr)

    if hasattr(result, "t"):
        watch.see(result.t, result.q)
        report()
        return result
    samples = getattr(result, "samples", None)

    def watched():
        for piece in result:
            watch.see(piece.t, piece.q)
            if request.strict_limits:
                watch.raise_first()
            yield piece
        report()

    if samples is None:
        return watched()
    from ..analysis import Pieces

    return Pieces(watched(), samples)


def _warn_switches(result) -> None:
    for switch in result.branch_switches:
        print(f"kinacc: warning: at t ≈ {switch.t:.6g} s: {switch.message()}", file=sys.stderr)


def _emit(request: Request, result, tables, points=(), links=False, verdicts=False) -> None:
    """Write ``result`` (a Result, or an iterator of pieces for JSON/CSV) to stdout, or
    atomically to ``--output``."""
    from . import export

    def write(handle):
        if request.fmt == "json":
            pieces = [result] if hasattr(result, "t") else result
            export.write_json(pieces, handle, points, verdicts, links)
        elif request.fmt == "csv":
            pieces = [result] if hasattr(result, "t") else result
            export.write_csv(pieces, handle, verdicts)
        else:
            from .table import render

            render(tables(), file=handle)

    if request.output is None:
        write(sys.stdout)
    else:
        from .atomic import atomic_write

        atomic_write(request.output, write)


def compare(request: Request) -> None:
    """``kinacc compare``: per-instant tables with ``--at``, else the whole-motion summary;
    JSON and CSV with each sample's verdicts (and JSON with the summary), streamed.

    Figures and the summary are gathered in one pass over the grid (:func:`_walk`), decimated
    for the figures; with ``--at`` or JSON/CSV output the reported samples are a second pass."""
    linkage, motion, request = _prepare(request)
    at = list(request.at) if request.at else None
    figures = "components" if request.plot_components else ("compare" if request.plot else None)
    walk = result = None
    if figures or (request.fmt == "table" and at is None):
        walk = _walk(request, linkage, motion, summary=True, history=figures,
                     watch=request.fmt == "table" and at is None)
    if at and (figures or request.fmt == "table"):
        result = _analyse(request, linkage, motion, at)
        if request.fmt == "table":
            result = _watch_limits(request, linkage, result)
    if figures:
        from .plot import compare_figure, components_figure, save

        marks = result
        if request.plot:
            save(compare_figure(walk.history, marks, request.display, walk.summary), request.plot)
        if request.plot_components:
            save(components_figure(walk.history, marks, request.display, walk.summary),
                 request.plot_components)
    if request.fmt != "table":
        _emit(request, _watch_limits(request, linkage, _pieces(request, linkage, motion, at)),
              None, verdicts=True)
        return

    def with_adams_functions():  # tables only: JSON and CSV runs import neither it nor rich
        from rich.text import Text

        from .adams_functions import lines
        from .table import compare_tables, summary_table

        tables = (compare_tables(result, request.display) if at else
                  summary_table(walk.linkage, walk.summary, request.display, motion))
        return tables + [Text("\n".join(lines(_shown(linkage))))]

    _emit(request, result, with_adams_functions)


def solve(request: Request) -> None:
    """``kinacc solve``: pair positions, velocities, accelerations, and ``--points``.

    Without ``--at`` the table is a summary per pair over the motion (:mod:`kinacc.derive.peaks`)
    unless ``--per-instant``; JSON and CSV hold every sample, streamed."""
    linkage, motion, request = _prepare(request)
    specs = ()
    if request.links and request.fmt == "csv":
        raise InputError("--links is not part of the CSV contract (one row per sample and pair); "
                         "use --format json or table")
    if request.points:
        if request.fmt == "csv":
            raise InputError("--points is not part of the CSV contract (one row per sample and "
                             "pair); use --format json or table")
        from ..derive.points import parse_points

        specs = parse_points(request.points, linkage)
    at = list(request.at) if request.at else None
    summary = request.fmt == "table" and at is None and not request.per_instant
    walk = None
    if request.plot or summary:
        walk = _walk(request, linkage, motion, peaks=summary,
                     history="solve" if request.plot else None, watch=summary)
    result = None
    if request.fmt == "table" and not summary:
        result = _watch_limits(request, linkage, _analyse(request, linkage, motion, at))
    if request.plot:
        from .plot import save, solve_figure

        marks = None
        if at:
            marks = result if result is not None else _analyse(request, linkage, motion, at)
        save(solve_figure(walk.history, marks, request.display, inputs=tuple(sorted(_shown_inputs(linkage, motion)))),
             request.plot)
    if request.fmt != "table":
        _emit(request, _watch_limits(request, linkage, _pieces(request, linkage, motion, at)),
              None, specs, request.links)
        return

    def tables():
        from .table import peaks_table, solve_tables

        if summary:
            return peaks_table(walk.linkage, walk.peaks, request.display, motion, bool(specs))
        return solve_tables(result, request.display, motion, specs, request.links)

    _emit(request, result, tables, specs, request.links)
