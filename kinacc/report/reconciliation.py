"""Rendering of :func:`kinacc.verify.reconcile.reconcile_pieces` (``kinacc reconcile``): the
classification table, one sentence per column, and the relative values (table or CSV).

The relative values are written a block of rows at a time, so a 1,000,000-row export is
printed without building its text or a table object of every row.
"""

from __future__ import annotations

import csv
import math

from ..verify.reconcile import (
    OWN_ACCURACY,
    UNITS,
    Export,
    Reconciliation,
    advice,
    label,
)
from ..verify.reconcile import inconsistency_text as _inconsistency

#: Rows of relative values formatted and written at a time.
BLOCK = 10_000


def _digits(column) -> str:
    counts = column.digits[column.digits > 0]
    if counts.size == 0:
        return "—"
    low, high = int(counts.min()), int(counts.max())
    return str(low) if low == high else f"{low}–{high}"


def header(linkage, export: Export, slack: float) -> list:
    t = export.t
    lines = [
        f"{linkage.name} — reconciling {export.file}: "
        + (f"1 instant, {t[0]:.6g} s, " if len(t) == 1 else
           f"{len(t)} instants from {t.min():.6g} to {t.max():.6g} s, ")
        + f"{len(export.columns)} "
        f"column{'s' if len(export.columns) != 1 else ''}",
        "our values are computed at the export's instants (off the grid exactly, not "
        "interpolated)",
        f"tolerance: every value within (0.5 + {slack:g}) units of its last printed digit "
        f"(0.5 for the rounding, {slack:g} for the program's own error; --slack) "
        f"+ {OWN_ACCURACY:g} × the column's largest value",
    ]
    return lines + skipped_lines(export)


def skipped_lines(export: Export) -> list:
    """The note on the columns that name no pair (nothing, if every column does)."""
    if not export.skipped:
        return []
    named = ", ".join(f"{number} '{name}'" for number, name in export.skipped)
    plural = "s" if len(export.skipped) > 1 else ""
    return [(f"skipped column{plural} {named}: not a pair's name; compare one with --column "
             "PAIR=HEADER (Adams names joints JOINT_1, JOINT_2, … in the order they were made)")]


def _unit(column) -> str:
    return f"{column.unit}/s²" if column.kind == "acceleration" else f"{column.unit}/s"


def table(matches, export: Export):
    """Per column: its pair, what it matches, the largest error and the digits printed."""
    from rich.markup import escape
    from rich.table import Table

    table = Table()
    table.add_column("column")
    table.add_column("pair")
    table.add_column("unit")
    table.add_column("digits", justify="right")
    table.add_column("matches")
    table.add_column("largest error", justify="right")
    table.add_column("in last digits", justify="right")
    for match in matches:
        column = match.column
        what = label(match.verdict, column.kind)
        others = [label(k, column.kind) for k in match.matches if k != match.verdict]
        if others:
            what += " (= " + ", ".join(others) + ")"
        if match.verdict == "none":
            what = f"[bold]none[/bold] (nearest {label(match.nearest, column.kind)})"
        error = match.error / UNITS[column.unit]
        table.add_row(escape(column.header), escape(column.pair), _unit(column), _digits(column),
                      what, f"{error:.3g}", f"{match.in_digits:.3g}")
    return table


def _pairs(export: Export) -> dict:
    """Each pair with an acceleration column, in the unit of its first such column."""
    pairs = {}
    for column in export.columns:
        if column.kind == "acceleration":
            pairs.setdefault(column.pair, column.unit)
    return pairs


def value_header(export: Export) -> list:
    return [export.time_header] + [f"{pair} [{unit}/s^2]" for pair, unit in _pairs(export).items()]


def _value_blocks(outcome: Reconciliation, export: Export):
    """(t, [values of each pair in its unit]) of :data:`BLOCK` rows at a time, in the
    export's order."""
    pairs = _pairs(export)
    for start in range(0, len(export.t), BLOCK):
        stop = start + BLOCK
        yield export.t[start:stop], [outcome.relative[pair][start:stop] / UNITS[unit]
                                     for pair, unit in pairs.items()]


def render(linkage, export: Export, outcome: Reconciliation, slack: float, file=None) -> None:
    """Header, the classification table, one sentence per column, inconsistencies, then the
    relative values (laid out as a table, written a block at a time)."""
    import sys

    from rich.text import Text

    from .table import render as render_items

    file = sys.stdout if file is None else file
    notes = [Text(advice(match)) for match in outcome.matches]
    notes += [Text(_inconsistency(problem)) for problem in outcome.inconsistencies]
    pairs = _pairs(export)
    closing = [Text(""), Text("relative joint accelerations α to use (d/dt in the parent link):")]
    render_items([*(Text(line) for line in header(linkage, export, slack)),
                  table(outcome.matches, export), *notes, *(closing if pairs else [])],
                 file, spaced=False)
    if pairs:
        _write_values(outcome, export, file)


def _write_values(outcome: Reconciliation, export: Export, file) -> None:
    """The relative values as a right-aligned text table (the widths from every row)."""
    head = value_header(export)
    widths = [len(name) for name in head]
    for t, values in _value_blocks(outcome, export):
        widths[0] = max(widths[0], max(len(f"{x:.6g}") for x in t.tolist()))
        for c, column in enumerate(values, 1):
            widths[c] = max(widths[c], max(len(_num(x)) for x in column.tolist()))
    file.write("  ".join(name.rjust(w) for name, w in zip(head, widths)) + "\n")
    file.write("  ".join("─" * w for w in widths) + "\n")
    for t, values in _value_blocks(outcome, export):
        columns = [[f"{x:.6g}" for x in t.tolist()]] + [[_num(x) for x in v.tolist()]
                                                       for v in values]
        file.write("".join("  ".join(cell.rjust(w) for cell, w in zip(row, widths)) + "\n"
                           for row in zip(*columns)))


def _num(x: float) -> str:
    return f"{x:.9g}" if abs(x) >= 1e-13 or x == 0 else "0"


def write_csv(export: Export, outcome: Reconciliation, file) -> None:
    """The relative values as CSV: the export's time column, one column per pair, full
    precision; a block of rows at a time."""
    writer = csv.writer(file, lineterminator="\n")
    writer.writerow(value_header(export))
    for t, values in _value_blocks(outcome, export):
        columns = [t.tolist()] + [v.tolist() for v in values]
        writer.writerows([repr(x) if math.isfinite(x) else "" for x in row]
                         for row in zip(*columns))


def run(linkage: str, path: str, mapping, unit, time_column, slack: float, fmt: str = "table",
        intervals=None, output=None, branch=None, quiet: bool = False, motion_file=None,
        given=None) -> int:
    """``kinacc reconcile``: read the export, analyse at its instants piece by piece, classify,
    write the table or the CSV (to ``output`` atomically, else stdout).

    Returns
    -------
    status : int
        0, or 1 if a compared column matches nothing or a pair's exported velocity and
        acceleration contradict each other (said on stderr).
    """
    import os
    import sys

    from ..analysis import analyse_chunks, load
    from ..core.errors import InputError
    from ..verify.reconcile import check_times, read_export, reconcile_pieces
    from .progress import progress_for

    if output is not None:
        from ..input.catalog import resolve
        from .atomic import check_distinct, check_output_path

        check_output_path(output)
        if os.path.exists(output) and os.path.exists(path) and os.path.samefile(path, output):
            raise InputError("--output is the export itself; give another file name",
                             file=output)
        # the same check as solve's and compare's: not onto the linkage or motion file either
        check_distinct({"--output": output},
                       {"the linkage file": resolve(linkage), "the motion file": motion_file})
    model, motion = load(linkage, motion_file, given)
    from ..derive.joints import reported, reported_linkage

    # columns name the report's rows: an S or U joint is one (|α_rel|, |α#|), C's two
    export = read_export(path, reported_linkage(model), mapping, unit, time_column)
    check_times(export, motion.grid)
    progress = progress_for(f"{model.name}: following the motion", quiet)
    try:
        pieces = analyse_chunks(model, motion, at=export.t, intervals=intervals, branch=branch,
                                progress=progress)
    finally:
        if progress is not None:
            progress.close()
    outcome = reconcile_pieces(map(reported, pieces) if model.joints else pieces, export, slack)

    def write(handle):
        if fmt == "csv":
            write_csv(export, outcome, handle)
        else:
            render(model, export, outcome, slack, file=handle)

    if output is None:
        write(sys.stdout)
    else:
        from .atomic import atomic_write

        atomic_write(output, write)
    if fmt == "csv":
        for line in skipped_lines(export):
            print(f"kinacc: note: {line}", file=sys.stderr)
    unmatched = [m.column.header for m in outcome.matches if m.verdict == "none"]
    if unmatched:
        print(f"kinacc: reconcile: {', '.join(unmatched)} match{'es' if len(unmatched) == 1 else ''}"
              " none of kinacc's quantities to the digits printed", file=sys.stderr)
    for problem in outcome.inconsistencies:
        print(f"kinacc: reconcile: {_inconsistency(problem)}", file=sys.stderr)
    return 1 if unmatched or outcome.inconsistencies else 0
