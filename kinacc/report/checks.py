"""Rendering of :class:`~kinacc.verify.check.Verification` (``kinacc check``): a table and JSON."""

from __future__ import annotations

import json
import math

from ..verify.check import GROWTH, OFFSETS, SAFETY, STEP_FRACTION, Verification


def _e(x: float) -> str:
    if x is None:
        return ""
    if not math.isfinite(x):
        return "—"
    return f"{x:.2e}" if x != 0 else "0"


def header(verification: Verification) -> list:
    """Lines that state the step sizes and how the tolerances are chosen."""
    steps = verification.steps
    if steps is None:
        return [f"{verification.linkage} — double-check"]
    stencil = ", ".join("0" if k == 0 else f"{k:+g}h".replace("1h", "h") for k in OFFSETS)
    return [
        f"{verification.linkage} — double-check at {steps.grid} grid instants, finite "
        f"differences around {steps.centers} of them",
        f"time scale τ = {steps.time_scale:.4g} s (least of: duration, max|q̇|/max|q̈|, "
        f"1/max angular rate)",
        f"step h = {STEP_FRACTION:g} τ = {steps.h:.4g} s; stencil t + {{{stencil}}}, "
        "Richardson-extrapolated",
        f"tolerance = {SAFETY:g} × (truncation (({GROWTH:g} h/τ)⁴/30, /90 for 2nd derivatives) "
        "+ rounding bound)",
    ]


def table(verification: Verification):
    """One rich Table: each check's largest error, its instant and place, tolerance, result."""
    from rich.markup import escape
    from rich.table import Table

    table = Table()
    table.add_column("check")
    table.add_column("largest error", justify="right")
    table.add_column("at t [s]", justify="right")
    table.add_column("where")
    table.add_column("tolerance", justify="right")
    table.add_column("result")
    for check in verification.checks:
        t = "" if check.t is None else f"{check.t:.6g}"
        table.add_row(check.name, _e(check.error), t, escape(check.where or ""), _e(check.tolerance),
                      "pass" if check.passed else "[bold]FAIL[/bold]")
    return table


def legend(verification: Verification) -> list:
    """One line per check: what it compares and what its error is relative to."""
    lines = []
    for check in verification.checks:
        basis = f"; relative to {check.relative_to}" if check.relative_to else ""
        detail = f": {check.detail}" if check.detail else ""
        lines.append(f"{check.name}: {check.title}{basis}{detail}")
    return lines


def summary(verification: Verification) -> str:
    failed = verification.failed
    if not failed:
        return f"all {len(verification.checks)} checks pass"
    return (f"{len(failed)} of {len(verification.checks)} checks fail: "
            + ", ".join(c.name for c in failed))


def render(verification: Verification, file=None) -> None:
    """Print the header, the table, the legend and a summary
    (:func:`kinacc.report.table.render`: no hard wrap and no trailing spaces in a pipe)."""
    from rich.text import Text

    from .table import render as render_items

    render_items([*(Text(line) for line in header(verification)), table(verification),
                  *(Text(line) for line in legend(verification) + [summary(verification)])],
                 file, spaced=False)


def to_dict(verification: Verification) -> dict:
    """The JSON document as Python data (an infinite error, a failed analysis, is null)."""
    steps = verification.steps

    def number(x):
        return None if x is None or not math.isfinite(x) else float(x)

    return {
        "linkage": verification.linkage,
        "passed": verification.passed,
        "steps": None if steps is None else {
            "time_scale": steps.time_scale, "h": steps.h, "step_fraction": STEP_FRACTION,
            "offsets": [float(k) for k in OFFSETS], "centers": steps.centers, "grid": steps.grid},
        "checks": [{"name": c.name, "title": c.title, "error": number(c.error),
                    "tolerance": number(c.tolerance), "t": number(c.t), "where": c.where,
                    "relative_to": c.relative_to, "passed": c.passed, "detail": c.detail}
                   for c in verification.checks],
    }


def to_json(verification: Verification) -> str:
    return json.dumps(to_dict(verification), indent=2) + "\n"


#: Columns of ``kinacc check --format csv``: one row per check, in the order of the table.
CSV_COLUMNS = ("name", "passed", "error", "tolerance", "t", "where", "relative_to", "title",
               "detail")


def to_csv(verification: Verification) -> str:
    """One header line, then one row per check (:data:`CSV_COLUMNS`); numbers at full
    precision, an infinite error (a failed analysis) and missing values empty."""
    import csv
    import io

    def number(x):
        return "" if x is None or not math.isfinite(x) else repr(float(x))

    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(CSV_COLUMNS)
    for c in verification.checks:
        writer.writerow([c.name, "true" if c.passed else "false", number(c.error),
                         number(c.tolerance), number(c.t), c.where or "", c.relative_to, c.title,
                         c.detail])
    return buffer.getvalue()
