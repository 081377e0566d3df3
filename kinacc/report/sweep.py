"""``kinacc sweep``: check the options, make the variants, run the study, write the rows.

Everything that can be checked before the analyses is (the --set and --vary names, values and
units, the --metric points against the file's links), so that a typo costs no time and exits
with status 2. The study itself is :mod:`kinacc.derive.sweep`; here its rows are written as a
table, as CSV (one line per variant) or as JSON (``{"variants": [row, …]}``, each row as
:func:`kinacc.derive.sweep.run_variant` makes it). A failed variant is a row: the exit status is
0 when the study ran, whatever its variants' statuses.
"""

from __future__ import annotations

import sys

from ..core.errors import InputError
from ..core.record import frozen

#: The per-pair keys of a row, in the order of the CSV's columns.
PAIR_KEYS = ("peak_acceleration", "peak_acceleration_t", "peak_difference", "peak_difference_t")
VELOCITY_KEYS = ("peak_velocity", "peak_velocity_t")
POINT_KEYS = ("peak_acceleration", "peak_acceleration_t")


@frozen
class SweepRequest:
    """The options of one ``kinacc sweep``."""

    linkage: str
    vary: tuple
    given: tuple = ()
    samples: int | None = None
    seed: int = 0
    metrics: tuple = ()
    intervals: int | None = None
    workers: int | None = None
    dask: str | None = None
    fmt: str = "table"
    output: str | None = None
    quiet: bool = False


def _metrics(values):
    """``--metric`` values → (velocity, point specs)."""
    velocity, points = False, []
    for value in values:
        text = value.strip()
        if text == "velocity":
            velocity = True
        elif text.startswith("point="):
            points.append(text[len("point="):])
        else:
            raise InputError(f"--metric {value}: expected 'velocity' (peak |ω| of each pair) or "
                             "'point=SPEC' (peak |a| of a point, as solve --points names it)")
    return velocity, tuple(points)


def prepare(request: SweepRequest):
    """The study and its variants, every option checked (module docstring)."""
    from ..analysis import from_document
    from ..derive.points import parse_points
    from ..derive.sweep import Study
    from ..input.catalog import linkage_file
    from ..input.limits import check_intervals
    from ..input.loader import file_parameters
    from ..input.source import read_document, rewalk
    from ..input.variants import parse_vary, variants

    check_intervals(request.intervals)
    if not request.vary:
        raise InputError("sweep needs at least one --vary NAME=SPEC, e.g. --vary crank=30:50:5")
    if request.workers is not None and request.workers < 1:
        raise InputError(f"--workers {request.workers}: at least 1")
    if request.output is not None:
        from .atomic import check_output_path

        check_output_path(request.output)
    path = linkage_file(request.linkage, "sweep")
    root = read_document(path)
    given = dict(request.given)
    units, parameters = file_parameters(rewalk(root), given)
    varies = [parse_vary(text, parameters, units, path) for text in request.vary]
    for vary in varies:
        if vary.name in given:
            raise InputError(f"--vary {vary.name} and --set {vary.name}: give one of them")
    rows = variants(varies, request.samples, request.seed)
    velocity, points = _metrics(request.metrics)
    linkage, _motion = from_document(rewalk(root), given)  # the file as given must load
    parse_points(points, linkage)
    with open(path, encoding="utf-8") as handle:
        text = handle.read()
    study = Study(file=path, text=text, intervals=request.intervals, velocity=velocity,
                  points=points)
    from ..derive.joints import reported_linkage

    return (reported_linkage(linkage), study, [{**given, **row} for row in rows],
            [v.name for v in varies])


def sweep(request: SweepRequest) -> None:
    """``kinacc sweep``: the rows of every variant, in variant order."""
    from ..derive.sweep import default_workers, run
    from .progress import progress_for

    linkage, study, variants, names = prepare(request)
    workers = request.workers or default_workers()
    progress = progress_for(f"{linkage.name}: {len(variants)} variants", request.quiet)
    try:
        rows = run(study, variants, workers=workers, dask=request.dask, progress=progress)
    finally:
        if progress is not None:
            progress.close()
    for row in rows:  # the varied values only (the --set ones are the same in every row)
        row["parameters"] = {name: row["parameters"][name] for name in names}

    def write(handle):
        if request.fmt == "json":
            write_json(linkage, rows, handle)
        elif request.fmt == "csv":
            write_csv(linkage, rows, names, study, handle)
        else:
            from .table import render

            render(tables(linkage, rows, names), file=handle)

    if request.output is None:
        write(sys.stdout)
    else:
        from .atomic import atomic_write

        atomic_write(request.output, write)


def write_json(linkage, rows, file) -> None:
    """``{"linkage": …, "units": …, "variants": [row, …]}``, one variant per line."""
    import json

    file.write('{"linkage": ' + json.dumps(linkage.name) + ', "units": '
               + json.dumps({"length": linkage.length_unit, "angle": "rad", "time": "s"})
               + ', "variants": [')
    file.write(",".join("\n" + json.dumps(row) for row in rows))
    file.write("\n]}\n")


def _text(value) -> str:
    return "" if value is None else repr(float(value))


def write_csv(linkage, rows, names, study, file) -> None:
    """One line per variant: the varied values, status, t, then per pair ``PAIR.KEY`` columns
    (:data:`PAIR_KEYS`, with ``velocity`` :data:`VELOCITY_KEYS`), per point ``POINT.KEY``, and
    the failure's message last."""
    import csv

    keys = PAIR_KEYS + (VELOCITY_KEYS if study.velocity else ())
    writer = csv.writer(file, lineterminator="\n")
    writer.writerow(list(names) + ["status", "t"]
                    + [f"{pair.name}.{key}" for pair in linkage.pairs for key in keys]
                    + [f"{point}.{key}" for point in study.points for key in POINT_KEYS]
                    + ["message"])
    blank = [""] * (len(linkage.pairs) * len(keys) + len(study.points) * len(POINT_KEYS))
    for row in rows:
        cells = [_text(row["parameters"][name]) for name in names] + [row["status"],
                                                                      _text(row["t"])]
        if row["pairs"]:
            cells += [_text(entry[key]) for entry in row["pairs"] for key in keys]
            cells += [_text(entry[key]) for entry in row.get("points", ()) for key in POINT_KEYS]
        else:
            cells += blank
        writer.writerow(cells + [row["message"] or ""])


def tables(linkage, rows, names):
    """Two tables for people, one line per variant: peak |α| of each pair, and the largest
    |α#| − |α|, each with its instant."""
    from rich.text import Text

    from .table import _escape, _note, _table

    out = []
    unit = linkage.length_unit
    for title, key in ((f"peak |α| [rad/s²; P pairs {unit}/s²] (at t [s])", "peak_acceleration"),
                       ("largest |α#| − |α| [rad/s²] (at t [s])", "peak_difference")):
        out.append(_note(f"{linkage.name} — {len(rows)} variants: {title}"))
        table = _table("")
        for name in names:
            table.add_column(_escape(name), justify="right")
        table.add_column("status", no_wrap=True)
        for pair in linkage.pairs:
            table.add_column(_escape(pair.name), justify="right")
        for row in rows:
            cells = [f"{row['parameters'][name]:.6g}" for name in names] + [row["status"]]
            for entry in row["pairs"]:
                value, at = entry[key], entry[key + "_t"]
                cells.append("—" if value is None else f"{value:.6g} ({at:.4g})")
            cells += [""] * (len(linkage.pairs) - len(row["pairs"]))
            table.add_row(*map(_escape, cells))
        out.append(table)
    failed = [row for row in rows if row["message"]]
    if failed:
        def values(row):
            return ", ".join(f"{n} = {row['parameters'][n]:.6g}" for n in names)

        out.append(Text("\n".join(f"{values(row)}: {row['message']}" for row in failed)))
    return out
