"""Rendering of :func:`kinacc.verify.reconcile.reconcile` (``kinacc reconcile``): tables and CSV."""

from __future__ import annotations

import csv
import io
import math

from ..analysis import Result
from ..verify.reconcile import LABELS as _SHORT
from ..verify.reconcile import OWN_ACCURACY, UNITS, Export, advice


def _digits(column) -> str:
    counts = column.digits[column.digits > 0]
    if counts.size == 0:
        return "—"
    low, high = int(counts.min()), int(counts.max())
    return str(low) if low == high else f"{low}–{high}"


def header(result: Result, export: Export, slack: float) -> list:
    t = export.t
    return [
        f"{result.linkage.name} — reconciling {export.file}: {len(t)} instants from "
        f"{t.min():.6g} to {t.max():.6g} s, {len(export.columns)} "
        f"column{'s' if len(export.columns) != 1 else ''}",
        "our values are computed at the export's instants (off the grid exactly, not "
        "interpolated)",
        f"tolerance: every value within (0.5 + {slack:g}) units of its last printed digit "
        f"(0.5 for the rounding, {slack:g} for the program's own error; --slack) "
        f"+ {OWN_ACCURACY:g} × the column's largest value",
    ]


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
        what = _SHORT[match.verdict]
        others = [_SHORT[k] for k in match.matches if k != match.verdict]
        if others:
            what += " (= " + ", ".join(others) + ")"
        if match.verdict == "none":
            what = f"[bold]none[/bold] (nearest {_SHORT[match.nearest]})"
        error = match.error / UNITS[column.unit]
        table.add_row(escape(column.header), escape(column.pair), f"{column.unit}/s²", _digits(column), what,
                      f"{error:.3g}", f"{match.in_digits:.3g}")
    return table


def relative_values(result: Result, export: Export) -> tuple:
    """Header and rows of the relative α of each exported pair at the export's instants.

    Each pair in the unit of its first column; rows in the export's order.
    """
    from ..verify.reconcile import candidates

    pairs = {}
    for column in export.columns:
        pairs.setdefault(column.pair, column.unit)
    head = [export.time_header] + [f"{pair} [{unit}/s^2]" for pair, unit in pairs.items()]
    values = [candidates(result, export, pair)["relative"] / UNITS[unit]
              for pair, unit in pairs.items()]
    rows = [[float(t)] + [float(v[k]) for v in values] for k, t in enumerate(export.t)]
    return head, rows


def render(result: Result, export: Export, matches, slack: float, file=None) -> None:
    """Header, the classification table, one sentence per column, the relative values."""
    from rich.markup import escape
    from rich.table import Table
    from rich.text import Text

    from .table import render as render_items

    head, rows = relative_values(result, export)
    values = Table()
    for name in head:
        values.add_column(escape(name), justify="right")
    for row in rows:
        values.add_row(f"{row[0]:.6g}", *(_num(x) for x in row[1:]))
    render_items([*(Text(line) for line in header(result, export, slack)), table(matches, export),
                  *(Text(advice(match)) for match in matches), Text(""),
                  Text("relative joint accelerations α to use (d/dt in the parent link):"),
                  values], file, spaced=False)


def _num(x: float) -> str:
    return f"{x:.9g}" if abs(x) >= 1e-13 or x == 0 else "0"


def to_csv(result: Result, export: Export) -> str:
    """The relative values as CSV: the export's time column, one column per pair, full precision."""
    head, rows = relative_values(result, export)
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(head)
    for row in rows:
        writer.writerow([repr(x) if math.isfinite(x) else "" for x in row])
    return buffer.getvalue()

