"""Reconcile joint angular accelerations exported from a multibody program (``kinacc reconcile``).

MSC Adams and SolidWorks Motion print, by default, the Adams-style magnitude
``|α#| = |d/dt|ground (ω s)|`` as a revolute joint's angular acceleration (``theory.md``). A user
who exported such a table wants to know what each column is and what the relative joint
acceleration is at the same instants. :func:`read_export` reads the CSV (a time column and one
column per pair, rad/s² or deg/s²); :func:`reconcile` says for each column which of our
quantities it matches — the relative ``α``, ``−α`` (the axis reversed: markers I and J swapped),
``|α|``, or ``|α#|`` — or that it matches none, and how far it is from the nearest.

**Tolerance from the digits printed.** A value printed with its last digit in the place
``10^k`` has been rounded by at most half a unit there, ``0.5·10^k``. A column matches a
quantity when every value is within ``(0.5 + slack)·10^k`` of it (``slack``, in units of the
last printed digit, allows for the exporting program's own error; default
:data:`DEFAULT_SLACK`), plus :data:`OWN_ACCURACY` times the column's largest value for kinacc's
own error. So ``0.0305086`` (six significant digits) is matched to ``1e-7``, and a column
printed to six digits is told apart from a quantity that differs in the sixth digit.
"""

from __future__ import annotations

import csv
import io
import math
import re

import numpy as np

from ..analysis import Result
from ..core.errors import InputError
from ..core.record import frozen
from ..input.source import clip, read_bounded, suggest
from ..model.linkage import Linkage

#: Largest CSV accepted (a table of 100,000 rows of ten columns is ~15 MB).
MAX_FILE_BYTES = 50_000_000
#: Largest number of columns of an export (a time column and one per pair; ten are usual).
MAX_COLUMNS = 1_000
#: Largest number of data lines (the grid of a motion has at most 1,000,001 instants).
MAX_ROWS = 1_000_001
#: Longest cell, in characters (a header such as ``JOINT_2.Acc.Mag [deg/s^2]`` needs ~40).
MAX_CELL = 200
#: Extra allowance, in units of the last printed digit, for the exporting program's own error.
#: Half a unit: a program that prints d digits is taken to be accurate to about the last one.
DEFAULT_SLACK = 0.5
#: kinacc's own relative accuracy at off-grid instants (``kinacc check`` measures ≤ 2e-8 on
#: the shipped linkages for accelerations by finite differences, ~1e-12 by the residual);
#: 1e-9 of the column's largest value keeps 16-digit exports of our own numbers matching.
OWN_ACCURACY = 1e-9
#: Angle units of an export's accelerations, in radians.
UNITS = {"rad": 1.0, "deg": math.pi / 180.0}
#: Names a time column may have (case-insensitive) when ``--time`` does not name it.
TIME_NAMES = ("t", "time", "time [s]", "time (s)")

#: The quantities a column can be, in the order a verdict prefers them.
#: A column that keeps one sign where E = 0 matches several; the signed relative α comes
#: first (it is then right whichever it is), −α last (a swapped marker pair is the rarer
#: explanation of positive values than a magnitude).
CANDIDATES = {
    "relative": "relative α",
    "adams": "Adams-style |α#|, the default (derivative in ground)",
    "magnitude": "|α|, the magnitude of the relative α (sign lost)",
    "reversed": "−α (the relative α with the axis reversed: markers I and J swapped)",
}

#: Short names of the candidates, for tables and sentences.
LABELS = {"relative": "relative α", "reversed": "−α", "adams": "Adams-style |α#|",
          "magnitude": "|α|", "none": "none"}

_NUMBER = re.compile(r"^[+-]?(?P<int>\d*)(?:\.(?P<frac>\d*))?(?:[eEdD](?P<exp>[+-]?\d+))?$")
_UNIT_WORDS = {
    "rad": ("rad/s^2", "rad/s**2", "rad/s²", "rad/s2", "rad/sec^2", "rad/sec²", "rad/sec**2"),
    "deg": ("deg/s^2", "deg/s**2", "deg/s²", "deg/s2", "deg/sec^2", "deg/sec²", "deg/sec**2",
            "°/s^2", "°/s²", "°/s**2"),
}


@frozen
class Column:
    """One acceleration column of an export.

    Attributes
    ----------
    header : str
        As written in the file (without a bracketed unit).
    number : int
        1-based column number.
    pair : str
        The pair it is compared with.
    unit : {"rad", "deg"}
    values : ndarray, shape (N,)
        In rad/s².
    rounding : ndarray, shape (N,)
        One unit in the last printed digit of each value, rad/s².
    digits : ndarray of int, shape (N,)
        Significant digits printed (0 for a printed zero).
    """

    header: str
    number: int
    pair: str
    unit: str
    values: np.ndarray
    rounding: np.ndarray
    digits: np.ndarray


@frozen
class Export:
    """A table read from a CSV export: instants and columns."""

    file: str
    time_header: str
    t: np.ndarray
    lines: np.ndarray
    columns: tuple


@frozen
class Match:
    """What one column is.

    Attributes
    ----------
    column : Column
    matches : tuple of str
        Keys of :data:`CANDIDATES` the column matches, in preference order.
    verdict : str
        The first of ``matches``, or ``"none"``.
    nearest : str
        The verdict, or for ``"none"`` the candidate with the smallest largest error.
    error : float
        Largest ``|value − candidate|`` of ``nearest``, rad/s².
    in_digits : float
        The same, in units of the last printed digit (the value of largest such ratio).
    t : float
        Instant of ``in_digits``.
    """

    column: Column
    matches: tuple
    verdict: str
    nearest: str
    error: float
    in_digits: float
    t: float


# --------------------------------------------------------------------------- reading
def last_digit(text: str):
    """Place of the last printed digit and the number of significant digits of a number.

    ``"0.0305086"`` → ``(1e-7, 6)``; ``"3.05086E-02"`` → ``(1e-7, 6)``; ``"148"`` → ``(1, 3)``.

    Returns
    -------
    unit : float
        One unit in the last printed digit.
    digits : int
        Significant digits (0 if every digit is 0).
    """
    match = _NUMBER.match(text.strip())
    if not match or not (match.group("int") or match.group("frac")):
        raise ValueError(text)
    whole, frac = match.group("int") or "", match.group("frac") or ""
    exponent = int(match.group("exp") or 0)
    mantissa = (whole + frac).lstrip("0")
    return 10.0 ** (exponent - len(frac)), len(mantissa)


def read_export(path: str, linkage: Linkage, mapping=None, unit: str | None = None,
                time_column: str | None = None) -> Export:
    """Read a CSV of joint angular accelerations.

    The first line that is neither blank nor a ``#`` comment is the header: a time column
    (named ``t`` or ``time``, or ``time_column``) and one column per pair, named as the pair or
    mapped to one by ``mapping``. A header may carry its unit in brackets, ``1-2 [deg/s^2]``.
    Delimiter: ``,``, ``;`` or tab, whichever the header uses.

    Parameters
    ----------
    mapping : dict of str → str, optional
        Column header → pair name (``--column PAIR=HEADER``).
    unit : {"rad", "deg"}, optional
        Unit of the columns without a bracketed unit (default rad).

    Raises
    ------
    InputError
        Naming the file, the line and the column: no such file, an empty file, no header, an
        unknown or duplicate column, a ragged row, a cell that is not a finite number, a time
        outside the motion, a prismatic pair.
    """
    mapping = dict(mapping or {})
    text = _read_text(path)
    rows = _rows(text, path)
    if not rows:
        raise InputError("the file is empty: expected a header line naming the time column and "
                         "one column per pair, then one line per instant", file=path)
    header_line, header = rows[0]
    if all(_is_number(cell) for cell in header):
        raise InputError("no header line: the first line holds numbers; add a line naming the "
                         "columns, e.g. time," + ",".join(linkage.pair_names), file=path,
                         line=header_line)
    names, units = [], []
    for number, cell in enumerate(header, 1):
        name, cell_unit = _split_unit(cell, path, header_line, number)
        names.append(name)
        units.append(cell_unit)
    first_of = {}
    for number, name in enumerate(names, 1):
        if not name:
            raise InputError(f"column {number} has no name", file=path, line=header_line)
        if name in first_of:
            raise InputError(f"column {number} '{clip(name)}' repeats column {first_of[name]}",
                             file=path, line=header_line)
        first_of[name] = number
    time_index = _time_index(names, time_column, path, header_line)
    if units[time_index] not in (None, "s"):
        raise InputError(f"column {time_index + 1} '{names[time_index]}': time must be in s, "
                         f"not {units[time_index]}", file=path, line=header_line)
    for header_name, pair in mapping.items():
        if pair not in linkage.pair_names:
            raise InputError(f"--column {pair}={header_name}: no pair named '{pair}' in "
                             f"{linkage.name}{suggest(pair, linkage.pair_names)}")
        if header_name not in names:
            raise InputError(f"--column {pair}={header_name}: no column named '{header_name}'"
                             f"{suggest(header_name, names)}", file=path, line=header_line)
    if unit is not None and unit not in UNITS:
        raise InputError(f"--unit {unit}: expected rad or deg")
    data = rows[1:]
    if not data:
        raise InputError("no data lines after the header", file=path, line=header_line)
    for line, row in data:
        if len(row) != len(header):
            raise InputError(f"this line has {len(row)} cells, the header has {len(header)}",
                             file=path, line=line)
    lines = np.array([line for line, _ in data])
    t = np.array([_cell(row[time_index], path, line, time_index + 1, names[time_index])
                  for line, row in data])
    columns = []
    for index, name in enumerate(names):
        if index == time_index:
            continue
        pair = mapping.get(name, name if name in linkage.pair_names else None)
        if pair is None:
            raise InputError(f"column {index + 1} '{name}' is not a pair of {linkage.name} "
                             f"(pairs: {', '.join(linkage.pair_names)}); map it with "
                             f"--column PAIR={name}", file=path, line=header_line)
        if not linkage.pairs[linkage.pair_index(pair)].is_angular:
            raise InputError(f"column {index + 1} '{name}': pair {pair} is prismatic and has no "
                             "angular acceleration", file=path, line=header_line)
        column_unit = units[index] or unit or "rad"
        if units[index] and unit and units[index] != unit:
            raise InputError(f"column {index + 1} '{name}' says {units[index]}/s² but --unit is "
                             f"{unit}", file=path, line=header_line)
        if column_unit not in UNITS:
            raise InputError(f"column {index + 1} '{name}': an angular acceleration is in rad/s² "
                             f"or deg/s², not {column_unit}", file=path, line=header_line)
        values, rounding, digits = [], [], []
        for line, row in data:
            values.append(_cell(row[index], path, line, index + 1, name))
            place, count = last_digit(row[index])
            rounding.append(place)
            digits.append(count)
        factor = UNITS[column_unit]
        columns.append(Column(name, index + 1, pair, column_unit, np.array(values) * factor,
                              np.array(rounding) * factor, np.array(digits, dtype=int)))
    if not columns:
        raise InputError("no acceleration columns: only a time column", file=path,
                         line=header_line)
    return Export(path, names[time_index], t, lines, tuple(columns))


def check_times(export: Export, grid) -> None:
    """Every instant inside the motion's time range (``TimeGrid.contains``), else InputError."""
    for t, line in zip(export.t, export.lines):
        if not grid.contains(float(t)):
            raise InputError(f"column '{export.time_header}': t = {t:g} s is outside the motion's "
                             f"time range [{grid.start:g}, {grid.stop:g}] s", file=export.file,
                             line=int(line))


def _read_text(path: str) -> str:
    raw = read_bounded(path, MAX_FILE_BYTES, "a CSV file")
    if b"\0" in raw:
        raise InputError("is a binary file, not a CSV table", file=path)
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as error:
        line = raw[: error.start].count(b"\n") + 1
        raise InputError(f"is not UTF-8 text (byte {error.start})", file=path, line=line) from None


def _rows(text: str, path: str) -> list:
    """(line number, cells) of every line that is not blank or a ``#`` comment.

    Cells are stripped; empty cells after the last delimiter are dropped (a trailing comma).
    """
    # line ends of any convention (CR only: classic Mac exports), read as one
    text = text.replace("\r\n", "\n").replace("\r", "\n")
    first = next((line for line in _lines(text) if line.strip()
                  and not line.lstrip().startswith("#")), "")
    delimiter = max((",", ";", "\t"), key=first.count) if first else ","
    rows = []
    reader = csv.reader(io.StringIO(text), delimiter=delimiter, strict=True)
    try:
        for cells in reader:
            line = reader.line_num
            if len(cells) > MAX_COLUMNS:
                raise InputError(f"this line has {len(cells)} cells; the limit is {MAX_COLUMNS} "
                                 "columns", file=path, line=line)
            longest = max(cells, key=len, default="")
            if len(longest) > MAX_CELL:
                raise InputError(f"a cell of {len(longest)} characters ('{clip(longest)}'); the "
                                 f"limit is {MAX_CELL}", file=path, line=line)
            if not any(c.strip() for c in cells) or cells[0].lstrip().startswith("#"):
                continue
            cells = [c.strip() for c in cells]
            while cells and not cells[-1]:
                cells.pop()
            rows.append((line, cells))
            if len(rows) > MAX_ROWS + 1:
                raise InputError(f"more than {MAX_ROWS} data lines (the limit)", file=path,
                                 line=line)
    except csv.Error as error:
        raise InputError(f"not a readable CSV table: {error}", file=path,
                         line=reader.line_num) from None
    return rows


def _lines(text: str):
    """The lines of ``text``, one at a time (the first non-comment line is all that is needed)."""
    start = 0
    while start <= len(text):
        end = text.find("\n", start)
        end = len(text) if end < 0 else end
        yield text[start:end]
        start = end + 1


def _is_number(cell: str) -> bool:
    try:
        float(cell.replace("D", "E").replace("d", "e"))
        return True
    except ValueError:
        return False


def _split_unit(cell: str, path, line, number):
    """``"1-2 [deg/s^2]"`` → ``("1-2", "deg")``; ``"time (s)"`` → ``("time", "s")``."""
    split = _unit_suffix(cell)
    if split is None:
        return cell.strip(), None
    name, written = split
    word = written.strip().replace(" ", "").lower()
    if word in ("s", "sec", "seconds"):
        return name, "s"
    for unit, spellings in _UNIT_WORDS.items():
        if word in spellings:
            return name, unit
    raise InputError(f"column {number} '{clip(cell)}': unknown unit '{clip(written)}' (time "
                     "in s; accelerations in rad/s^2 or deg/s^2)", file=path, line=line)


def _unit_suffix(cell: str):
    """``"1-2 [deg/s^2]"`` → ``("1-2", "deg/s^2")``, or None without a bracketed suffix.

    One pass from the end (a regular expression with a lazy name and optional spaces
    backtracks quadratically on a cell of many spaces)."""
    text = cell.rstrip()
    if not text or text[-1] not in "])":
        return None
    opening = "[" if text[-1] == "]" else "("
    start = text.rfind(opening)
    inside = text[start + 1:-1]
    if start < 0 or any(ch in inside for ch in "[]()"):
        return None
    name = text[:start].strip()
    return (name, inside) if name else None


def _time_index(names, time_column, path, line) -> int:
    if time_column is not None:
        if time_column not in names:
            raise InputError(f"--time {time_column}: no column named '{time_column}'"
                             f"{suggest(time_column, names)}", file=path, line=line)
        return names.index(time_column)
    for index, name in enumerate(names):
        if name.lower() in TIME_NAMES:
            return index
    raise InputError("no time column: name it 't' or 'time', or say which with --time NAME",
                     file=path, line=line)


def _cell(text: str, path, line, number, name) -> float:
    if not text:
        raise InputError(f"column {number} '{name}' is empty", file=path, line=int(line))
    try:
        try:
            last_digit(text)
        except OverflowError:  # 1e400: a number, not a finite one (said below)
            pass
        value = float(text.replace("D", "E").replace("d", "e"))
    except ValueError:
        raise InputError(f"column {number} '{name}': '{clip(text)}' is not a number", file=path,
                         line=int(line)) from None
    if not math.isfinite(value):
        raise InputError(f"column {number} '{name}': '{text}' is not a finite number", file=path,
                         line=int(line))
    return value


# --------------------------------------------------------------------------- matching
def candidates(result: Result, export: Export, pair: str) -> dict:
    """Our quantities for ``pair`` at the export's instants, rad/s² (keys of :data:`CANDIDATES`)."""
    rows = _rows_of(result, export)
    j = result.linkage.pair_index(pair)
    alpha = result.qdd[rows, j]
    return {"relative": alpha, "adams": result.adams_magnitude[rows, j],
            "magnitude": np.abs(alpha), "reversed": -alpha}


def _rows_of(result: Result, export: Export):
    """Row of ``result`` for each instant of the export (``analyse`` sorts and deduplicates)."""
    rows = np.searchsorted(result.t, export.t)
    rows = np.clip(rows, 0, len(result.t) - 1)
    if not np.all(result.t[rows] == export.t):
        raise ValueError("the result was not computed at the export's instants")
    return rows


def tolerance(column: Column, slack: float = DEFAULT_SLACK, scale: float = 0.0):
    """Per value: ``(0.5 + slack)`` units in the last printed digit plus ``OWN_ACCURACY · scale``."""
    return (0.5 + slack) * column.rounding + OWN_ACCURACY * scale


def reconcile(result: Result, export: Export, slack: float = DEFAULT_SLACK) -> list:
    """Classify every column of ``export`` against ``result`` (computed at ``export.t``).

    Returns
    -------
    list of Match
        In the export's column order.
    """
    matches = []
    for column in export.columns:
        quantities = candidates(result, export, column.pair)
        scale = max(float(np.max(np.abs(column.values))),
                    max(float(np.max(np.abs(q))) for q in quantities.values()))
        allowed = tolerance(column, slack, scale)
        found, worst = [], {}
        for key, value in quantities.items():
            error = np.abs(column.values - value)
            ratio = error / column.rounding
            k = int(np.argmax(ratio))
            worst[key] = (float(np.max(error)), float(ratio[k]), float(export.t[k]))
            if np.all(error <= allowed):
                found.append(key)
        verdict = found[0] if found else "none"
        nearest = verdict if found else min(worst, key=lambda key: worst[key][1])
        error, in_digits, t = worst[nearest]
        matches.append(Match(column, tuple(found), verdict, nearest, error, in_digits, t))
    return matches


def advice(match: Match) -> str:
    """One sentence for the user about this column."""
    c = match.column
    also = [k for k in match.matches if k != match.verdict]
    if match.verdict == "relative":
        note = " (|α#| and |α| coincide with it here)" if "adams" in also else ""
        return f"{c.header} is the relative joint acceleration of {c.pair}: use it as it is{note}."
    if match.verdict == "reversed":
        return (f"{c.header} is −α of {c.pair}: the relative acceleration measured about the "
                "reversed axis (markers I and J swapped); change its sign.")
    if match.verdict == "adams":
        if "magnitude" in also:
            return (f"{c.header} is the Adams-style |α#| of {c.pair}, which equals |α| for this "
                    "pair (E = Ω_parent × ω s vanishes here); the sign is lost: use the relative "
                    "values below.")
        return (f"{c.header} is the Adams-style |α#| of {c.pair} (derivative in ground), not the "
                "relative joint acceleration: use the relative values below.")
    if match.verdict == "magnitude":
        return f"{c.header} is |α| of {c.pair}: the sign is lost; use the relative values below."
    return (f"{c.header} matches none of α, −α, |α|, |α#| of {c.pair} to the digits printed; "
            f"nearest: {LABELS[match.nearest]} (largest error {match.in_digits:.3g} units of the last "
            f"digit at t = {match.t:.6g} s). Check the column mapping, the unit, or the "
            "program's accuracy (--slack).")
