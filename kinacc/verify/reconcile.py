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
import math
import re

import numpy as np

from ..analysis import Result
from ..core.errors import InputError
from ..core.record import frozen
from ..input.source import clip, open_bounded, suggest
from ..model.linkage import Linkage

#: Largest CSV accepted: 1,000,001 rows of ten 12-character cells is ~130 MB. The rows are
#: parsed as they are read (:func:`read_export`), so memory does not grow with the text.
MAX_FILE_BYTES = 200_000_000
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
_VELOCITY_WORDS = {
    "rad": ("rad/s", "rad/sec"),
    "deg": ("deg/s", "deg/sec", "°/s", "°/sec"),
}
_UNIT_WORDS = {
    "rad": ("rad/s^2", "rad/s**2", "rad/s²", "rad/s2", "rad/sec^2", "rad/sec²", "rad/sec**2"),
    "deg": ("deg/s^2", "deg/s**2", "deg/s²", "deg/s2", "deg/sec^2", "deg/sec²", "deg/sec**2",
            "°/s^2", "°/s²", "°/s**2"),
}


@frozen
class Column:
    """One exported column compared with a pair.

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
        In rad/s² (rad/s for a velocity column).
    places : ndarray of int8, shape (N,)
        Exponent ``k`` of the last printed digit of each value (its place is ``10^k``, in
        the file's unit).
    digits : ndarray of int8, shape (N,)
        Significant digits printed (0 for a printed zero).
    kind : {"acceleration", "velocity"}
        From the header's unit (``[deg/s]`` or ``[deg/s^2]``) or, without one, from its name
        (a name containing "velocity" is a velocity); default acceleration.
    """

    header: str
    number: int
    pair: str
    unit: str
    values: np.ndarray
    places: np.ndarray
    digits: np.ndarray
    kind: str = "acceleration"

    @property
    def rounding(self) -> np.ndarray:
        """One unit in the last printed digit of each value, rad/s² (rad/s)."""
        return self.unit_in_last_digit(slice(None))

    def unit_in_last_digit(self, rows) -> np.ndarray:
        """:attr:`rounding` of the values at ``rows`` (an index or a slice)."""
        return np.power(10.0, self.places[rows].astype(float)) * UNITS[self.unit]

    @property
    def order(self) -> int:
        """Time-derivative order of the quantity: 2 for an acceleration, 1 for a velocity."""
        return 2 if self.kind == "acceleration" else 1


@frozen
class Export:
    """A table read from a CSV export: instants, compared columns, and the columns skipped.

    Attributes
    ----------
    file, time_header : str
    t : ndarray, shape (N,)
    lines : ndarray of int, shape (N,)
        The file line of each row.
    columns : tuple of Column
    skipped : tuple of (int, str)
        Number and header of each column that names no pair and is not mapped.
    """

    file: str
    time_header: str
    t: np.ndarray
    lines: np.ndarray
    columns: tuple
    skipped: tuple = ()


@frozen
class Match:
    """What one column is.

    Attributes
    ----------
    column : Column
    matches : tuple of str
        Keys of :data:`CANDIDATES` (:data:`VELOCITY_CANDIDATES`) the column matches, in
        preference order.
    verdict : str
        The first of ``matches``, or ``"none"``.
    nearest : str
        The verdict, or for ``"none"`` the candidate with the smallest largest error.
    error : float
        Largest ``|value − candidate|`` of ``nearest``, rad/s² (rad/s).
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


@frozen
class Inconsistency:
    """A pair whose exported velocity and acceleration cannot both be right: the velocity is
    printed as zero at every row while the acceleration is not zero at several (ω ≡ 0 over the
    rows means α = dω/dt ≡ 0, and then E = Ω_parent × ω s = 0 as well, so |α#| = 0 too).

    Attributes
    ----------
    pair : str
    velocity, acceleration : Column
    nonzero : int
        Rows where the acceleration exceeds its rounding.
    varies : bool
        Whether the acceleration changes over the rows (beyond its rounding).
    """

    pair: str
    velocity: Column
    acceleration: Column
    nonzero: int
    varies: bool


# --------------------------------------------------------------------------- reading
#: Largest number of data rows (the limit of grid intervals, plus one).
MAX_ROWS = 1_000_001
#: Largest number of columns of an export (a time column and one per pair; ten are usual).
MAX_COLUMNS = 1_000
#: Longest cell, in characters (a header such as ``JOINT_2.Acc.Mag [deg/s^2]`` needs ~40).
MAX_CELL = 200
#: Longest line, in bytes: MAX_COLUMNS cells of MAX_CELL characters (UTF-8: up to 4 bytes
#: each) and their delimiters; a longer line is refused before it is held whole.
MAX_LINE_BYTES = MAX_COLUMNS * (4 * MAX_CELL + 1) + 2
#: Rows parsed into arrays at a time.
READ_BLOCK = 50_000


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
    exponent, digits = _last_place(text)
    return 10.0 ** exponent, digits


def _last_place(text: str):
    """``(k, digits)``: the last printed digit is in the place ``10^k`` (:func:`last_digit`)."""
    match = _NUMBER.match(text.strip())
    if not match or not (match.group("int") or match.group("frac")):
        raise ValueError(text)
    whole, frac = match.group("int") or "", match.group("frac") or ""
    exponent = int(match.group("exp") or 0)
    mantissa = (whole + frac).lstrip("0")
    return exponent - len(frac), len(mantissa)


def read_export(path: str, linkage: Linkage, mapping=None, unit: str | None = None,
                time_column: str | None = None) -> Export:
    """Read a CSV of joint angular accelerations (and velocities), row by row.

    The first line that is neither blank nor a ``#`` comment is the header: a time column
    (named ``t`` or ``time``, or ``time_column``) and columns named as pairs or mapped to one by
    ``mapping``; other columns are skipped (``Export.skipped``). A header may carry its unit in
    brackets: ``1-2 [deg/s^2]`` (an acceleration), ``1-2 [deg/s]`` (a velocity). Delimiter:
    ``,``, ``;`` or tab, whichever the header uses. The rows are parsed as they are read, into
    arrays of ~10 bytes a value, so memory does not grow with the text.

    Parameters
    ----------
    mapping : dict of str → str, optional
        Column header → pair name (``--column PAIR=HEADER``).
    unit : {"rad", "deg"}, optional
        Unit of the columns without a bracketed unit (default rad).

    Raises
    ------
    InputError
        Naming the file, the line and the column: no such file, an empty file, no header, a
        duplicate column, a ragged row, a cell that is not a finite number, a prismatic pair,
        no column to compare, too many rows.
    """
    mapping = dict(mapping or {})
    with _open_export(path) as handle:
        rows = _rows(handle, path)
        first = next(rows, None)
        if first is None:
            raise InputError("the file is empty: expected a header line naming the time column "
                             "and one column per pair, then one line per instant", file=path)
        header_line, header = first
        layout = _layout(header, header_line, path, linkage, mapping, unit, time_column)
        return _read_rows(rows, path, header, header_line, layout)


def _layout(header, header_line, path, linkage, mapping, unit, time_column):
    """What each column of the header is: (time index, names, [(index, pair, unit, kind)],
    skipped)."""
    if all(_is_number(cell) for cell in header):
        raise InputError("no header line: the first line holds numbers; add a line naming the "
                         "columns, e.g. time," + ",".join(linkage.pair_names), file=path,
                         line=header_line)
    names, units = [], []
    for number, cell in enumerate(header, 1):
        name, cell_unit = _split_unit(cell, path, header_line, number)
        names.append(name)
        units.append(cell_unit)
    kinds = [cell_unit[1] if isinstance(cell_unit, tuple) else
             ("velocity" if "velocity" in name.lower() else "acceleration")
             for name, cell_unit in zip(names, units)]
    seen = {}                            # a pair's velocity and acceleration may share a name
    for number, key in enumerate(zip(names, kinds), 1):
        if not key[0]:
            raise InputError(f"column {number} has no name", file=path, line=header_line)
        if key in seen:
            raise InputError(f"column {number} '{clip(key[0])}' repeats column {seen[key]}",
                             file=path, line=header_line)
        seen[key] = number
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
    compared, skipped = [], []
    for index, name in enumerate(names):
        if index == time_index:
            continue
        pair = mapping.get(name, name if name in linkage.pair_names else None)
        if pair is None:
            skipped.append((index + 1, name))
            continue
        if not linkage.pairs[linkage.pair_index(pair)].is_angular:
            raise InputError(f"column {index + 1} '{name}': pair {pair} is prismatic and has no "
                             "angular acceleration", file=path, line=header_line)
        column_unit, kind = units[index], kinds[index]
        if isinstance(column_unit, tuple):
            column_unit = column_unit[0]
        if column_unit and unit and column_unit != unit:
            suffix = "/s²" if kind == "acceleration" else "/s"
            raise InputError(f"column {index + 1} '{name}' says {column_unit}{suffix} but --unit "
                             f"is {unit}", file=path, line=header_line)
        if column_unit == "s":
            raise InputError(f"column {index + 1} '{name}': an angular acceleration is in rad/s² "
                             f"or deg/s², not {column_unit}", file=path, line=header_line)
        compared.append((index, pair, column_unit or unit or "rad", kind))
    if not compared:
        named = ", ".join(f"'{name}'" for _, name in skipped) or "none"
        raise InputError(f"no column to compare: no column but the time names a pair of "
                         f"{linkage.name} (pairs: {', '.join(linkage.pair_names)}; columns: "
                         f"{named}); map one with --column PAIR=HEADER", file=path,
                         line=header_line)
    return time_index, names, compared, tuple(skipped)


def _read_rows(rows, path, header, header_line, layout) -> Export:
    """Parse the data rows into arrays, :data:`READ_BLOCK` rows at a time."""
    from array import array

    time_index, names, compared, skipped = layout
    width = len(header)
    t, lines = array("d"), array("i")
    values = [array("d") for _ in compared]
    places = [array("b") for _ in compared]
    digits = [array("b") for _ in compared]
    count = 0
    for line, row in rows:
        if len(row) != width:
            raise InputError(f"this line has {len(row)} cells, the header has {width}",
                             file=path, line=line)
        count += 1
        if count > MAX_ROWS:
            raise InputError(f"more than {MAX_ROWS:,} data lines (the limit: one per instant of "
                             "the finest grid); split the export", file=path, line=line)
        t.append(_cell(row[time_index], path, line, time_index + 1, names[time_index])[0])
        lines.append(line)
        for c, (index, _, _, _) in enumerate(compared):
            value, place, count_digits = _cell(row[index], path, line, index + 1, names[index])
            values[c].append(value)
            places[c].append(max(-128, min(127, place)))
            digits[c].append(min(127, count_digits))
    if not count:
        raise InputError("no data lines after the header", file=path, line=header_line)
    columns = []
    for c, (index, pair, column_unit, kind) in enumerate(compared):
        factor = UNITS[column_unit]
        columns.append(Column(names[index], index + 1, pair, column_unit,
                              np.frombuffer(values[c], dtype=float) * factor,
                              np.frombuffer(places[c], dtype=np.int8).copy(),
                              np.frombuffer(digits[c], dtype=np.int8).copy(), kind))
    return Export(path, names[time_index], np.frombuffer(t, dtype=float).copy(),
                  np.frombuffer(lines, dtype=np.intc).copy(), tuple(columns), skipped)


def check_times(export: Export, grid) -> None:
    """Every instant inside the motion's time range (``TimeGrid.contains``), else InputError
    at the first row outside."""
    inside = np.array([grid.contains(float(x)) for x in (export.t.min(), export.t.max())])
    if inside.all():
        low, high = grid.start, grid.stop
        outside = (export.t < low) | (export.t > high)
        if not outside.any():
            return
    for t, line in zip(export.t, export.lines):
        if not grid.contains(float(t)):
            raise InputError(f"column '{export.time_header}': t = {t:g} s is outside the motion's "
                             f"time range [{grid.start:g}, {grid.stop:g}] s", file=export.file,
                             line=int(line))


class _open_export:
    """The export opened for reading as text, line by line (``with``): the one place a file
    is opened, and where what may be read is bounded — a missing file, a folder, more than
    :data:`MAX_FILE_BYTES` (counted as read, so an endless stream stops there too), a NUL
    byte (binary) or bytes that are not UTF-8 are InputErrors naming the file (and line)."""

    def __init__(self, path: str):
        self.path = path

    def __enter__(self):
        # stat first: a device is refused and a named pipe opened without blocking
        self.handle = open_bounded(self.path, MAX_FILE_BYTES, "a CSV file")  # closed by __exit__
        return self._lines()

    def __exit__(self, *exc):
        self.handle.close()
        return False

    def _raw_lines(self):
        """The file's lines as bytes, ends of any convention (``\\n``, ``\\r\\n``, and ``\\r``
        alone: classic Mac exports) removed; each read bounded by :data:`MAX_LINE_BYTES`."""
        carry = b""
        while True:
            chunk = self.handle.readline(MAX_LINE_BYTES + 1)
            if not chunk:
                if carry:
                    yield carry
                return
            self.read += len(chunk)
            if self.read > MAX_FILE_BYTES:
                raise InputError(f"file is too large (more than {MAX_FILE_BYTES} bytes)",
                                 file=self.path)
            ended = chunk.endswith(b"\n")
            pieces = (carry + chunk.rstrip(b"\n").rstrip(b"\r") if ended else carry + chunk
                      ).split(b"\r")
            carry = b"" if ended else pieces.pop()
            if len(carry) > MAX_LINE_BYTES:
                raise InputError(f"a line longer than {MAX_LINE_BYTES} bytes (the limit: "
                                 f"{MAX_COLUMNS} cells of {MAX_CELL} characters)", file=self.path)
            yield from pieces

    def _lines(self):
        self.read = 0
        for number, raw in enumerate(self._raw_lines(), 1):
            if b"\0" in raw:
                raise InputError("is a binary file, not a CSV table", file=self.path)
            try:
                text = raw.decode("utf-8-sig" if number == 1 else "utf-8")
            except UnicodeDecodeError as error:
                raise InputError(f"is not UTF-8 text (byte {error.start} of the line)",
                                 file=self.path, line=number) from None
            yield text + "\n"


def _rows(lines, path: str):
    """(line number, cells) of every line that is not blank or a ``#`` comment, one at a time.

    The delimiter is the one of ``,``, ``;``, tab the first such line uses most. Cells are
    stripped; empty cells after the last delimiter are dropped (a trailing comma).
    """
    lines = iter(lines)
    skipped = 0
    first = None
    for text in lines:
        if text.strip() and not text.lstrip().startswith("#"):
            first = text
            break
        skipped += 1
    if first is None:
        return
    delimiter = max((",", ";", "\t"), key=first.count)
    from itertools import chain

    reader = csv.reader(chain([first], lines), delimiter=delimiter, strict=True)
    try:
        for cells in reader:
            line = skipped + reader.line_num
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
            yield line, cells
    except csv.Error as error:
        raise InputError(f"not a readable CSV table: {error}", file=path,
                         line=skipped + reader.line_num) from None


def _is_number(cell: str) -> bool:
    try:
        float(cell.replace("D", "E").replace("d", "e"))
        return True
    except ValueError:
        return False


def _split_unit(cell: str, path, line, number):
    """``"1-2 [deg/s^2]"`` → ``("1-2", ("deg", "acceleration"))``; ``"1-2 [rad/s]"`` →
    ``("1-2", ("rad", "velocity"))``; ``"time (s)"`` → ``("time", "s")``."""
    split = _unit_suffix(cell)
    if split is None:
        return cell.strip(), None
    name, written = split
    word = written.strip().replace(" ", "").lower()
    if word in ("s", "sec", "seconds"):
        return name, "s"
    for unit, spellings in _UNIT_WORDS.items():
        if word in spellings:
            return name, (unit, "acceleration")
    for unit, spellings in _VELOCITY_WORDS.items():
        if word in spellings:
            return name, (unit, "velocity")
    raise InputError(f"column {number} '{clip(cell)}': unknown unit '{clip(written)}' (time "
                     "in s; accelerations in rad/s^2 or deg/s^2, velocities in rad/s or deg/s)",
                     file=path, line=line)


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


def _cell(text: str, path, line, number, name):
    """``(value, place exponent, digits)`` of one cell, or an InputError naming it."""
    if not text:
        raise InputError(f"column {number} '{name}' is empty", file=path, line=int(line))
    try:
        place, digits = _last_place(text)
        value = float(text.replace("D", "E").replace("d", "e"))
    except ValueError:
        raise InputError(f"column {number} '{name}': '{clip(text)}' is not a number", file=path,
                         line=int(line)) from None
    if not math.isfinite(value):
        raise InputError(f"column {number} '{name}': '{text}' is not a finite number", file=path,
                         line=int(line))
    return value, place, digits


# --------------------------------------------------------------------------- matching
#: What a velocity column can be: the relative ω, |ω| (Adams' WM(I, J), the magnitude of the
#: relative angular velocity ω s, the same in any frame), or −ω.
VELOCITY_CANDIDATES = {
    "relative": "relative ω",
    "magnitude": "|ω|, the magnitude of the relative ω (Adams' default WM)",
    "reversed": "−ω (the axis reversed: markers I and J swapped)",
}
VELOCITY_LABELS = {"relative": "relative ω", "reversed": "−ω", "magnitude": "|ω|", "none": "none"}


def label(key: str, kind: str = "acceleration") -> str:
    """Short name of candidate ``key`` for a column of ``kind``."""
    return (LABELS if kind == "acceleration" else VELOCITY_LABELS)[key]


def candidates(result: Result, export: Export, pair: str, kind: str = "acceleration",
               rows=None) -> dict:
    """Our quantities for ``pair`` at the export's instants (or at ``rows`` of ``result``),
    rad/s² or rad/s (keys of :data:`CANDIDATES` or :data:`VELOCITY_CANDIDATES`)."""
    rows = _rows_of(result, export.t) if rows is None else rows
    j = result.linkage.pair_index(pair)
    if kind == "velocity":
        omega = result.qd[rows, j]
        return {"relative": omega, "magnitude": np.abs(omega), "reversed": -omega}
    alpha = result.qdd[rows, j]
    return {"relative": alpha, "adams": result.adams_magnitude[rows, j],
            "magnitude": np.abs(alpha), "reversed": -alpha}


def _rows_of(result: Result, t):
    """Row of ``result`` for each instant ``t`` (``analyse`` sorts and deduplicates)."""
    rows = np.searchsorted(result.t, t)
    rows = np.clip(rows, 0, len(result.t) - 1)
    if not np.all(result.t[rows] == t):
        raise ValueError("the result was not computed at the export's instants")
    return rows


def tolerance(column: Column, slack: float = DEFAULT_SLACK, scale: float = 0.0):
    """Per value: ``(0.5 + slack)`` units in the last printed digit plus ``OWN_ACCURACY · scale``."""
    return (0.5 + slack) * column.rounding + OWN_ACCURACY * scale


class _Worst:
    """Running figures of one column against one candidate over the rows seen so far."""

    def __init__(self):
        self.error = 0.0        # largest |value − candidate|
        self.ratio = -1.0       # largest error / unit of the last digit …
        self.t = math.nan       # … and its instant
        self.excess = -math.inf  # largest error − (0.5 + slack) units of the last digit

    def add(self, error, rounding, t, slack) -> None:
        ratio = error / rounding
        k = int(np.argmax(ratio))
        if ratio[k] > self.ratio:
            self.ratio, self.t = float(ratio[k]), float(t[k])
        self.error = max(self.error, float(np.max(error)))
        self.excess = max(self.excess, float(np.max(error - (0.5 + slack) * rounding)))


@frozen
class Reconciliation:
    """Everything :func:`reconcile_pieces` found.

    Attributes
    ----------
    matches : list of Match
        In the export's column order.
    relative : dict of str → ndarray, shape (N,)
        The relative α (rad/s²) of each pair with an acceleration column, at the export's rows
        in their order.
    inconsistencies : list of Inconsistency
    """

    matches: list
    relative: dict
    inconsistencies: list


def reconcile_pieces(pieces, export: Export, slack: float = DEFAULT_SLACK) -> Reconciliation:
    """Classify every column of ``export`` against consecutive pieces of one analysis at the
    export's instants (:func:`kinacc.analysis.analyse_chunks` with ``at=export.t``), one piece
    at a time: only running maxima are kept per column, and the relative α per row.

    A column matches a candidate when every value is within :func:`tolerance` of it: with
    the column's scale (its largest value or the candidates') only known at the end, the
    running figure is the largest ``error − (0.5 + slack)·rounding``, compared at the end with
    ``OWN_ACCURACY · scale``.
    """
    in_order = bool(np.all(export.t[1:] >= export.t[:-1]))   # as exports are: no sort needed
    order = None if in_order else np.argsort(export.t, kind="stable")
    sorted_t = export.t if in_order else export.t[order]
    columns = export.columns
    worst = [{key: _Worst() for key in (CANDIDATES if c.kind == "acceleration"
                                         else VELOCITY_CANDIDATES)} for c in columns]
    scale = [float(np.max(np.abs(c.values))) for c in columns]
    relative = {c.pair: np.empty(len(export.t)) for c in columns if c.kind == "acceleration"}
    for piece in pieces:
        a = int(np.searchsorted(sorted_t, piece.t[0], side="left"))
        b = int(np.searchsorted(sorted_t, piece.t[-1], side="right"))
        index = slice(a, b) if in_order else order[a:b]     # export rows in this piece
        t = export.t[index]
        rows = _rows_of(piece, t)
        for pair, values in relative.items():
            values[index] = piece.qdd[rows, piece.linkage.pair_index(pair)]
        for c, column in enumerate(columns):
            quantities = candidates(piece, export, column.pair, column.kind, rows)
            values = column.values[index]
            rounding = column.unit_in_last_digit(index)
            for key, value in quantities.items():
                scale[c] = max(scale[c], float(np.max(np.abs(value), initial=0.0)))
                worst[c][key].add(np.abs(values - value), rounding, t, slack)
    matches = []
    for c, column in enumerate(columns):
        found = [key for key, w in worst[c].items() if w.excess <= OWN_ACCURACY * scale[c]]
        verdict = found[0] if found else "none"
        nearest = verdict if found else min(worst[c], key=lambda key: worst[c][key].ratio)
        w = worst[c][nearest]
        matches.append(Match(column, tuple(found), verdict, nearest, w.error, w.ratio, w.t))
    return Reconciliation(matches, relative, inconsistencies(export, slack))


def reconcile(result: Result, export: Export, slack: float = DEFAULT_SLACK) -> list:
    """Classify every column of ``export`` against ``result`` (computed at ``export.t``).

    Returns
    -------
    list of Match
        In the export's column order.
    """
    return reconcile_pieces([result], export, slack).matches


#: Rows at which the acceleration must exceed its rounding, beside a velocity printed as zero
#: at every row, to flag the pair: one such row is a turning point (ω = 0, α ≠ 0 at that
#: instant); at two or more sampled instants with ω = 0 at every sample, ω would have to
#: oscillate between the samples.
NONZERO_ROWS = 2


def inconsistencies(export: Export, slack: float = DEFAULT_SLACK) -> list:
    """Pairs whose exported velocity is zero at every row (printed as 0 to its digits, i.e.
    within ``(0.5 + slack)`` units of its last digit) while its exported acceleration is not
    zero at :data:`NONZERO_ROWS` rows or more (:class:`Inconsistency`). Needs at least three rows.
    """
    if len(export.t) < 3:
        return []
    found = []
    for velocity in (c for c in export.columns if c.kind == "velocity"):
        if np.any(np.abs(velocity.values) > (0.5 + slack) * velocity.rounding):
            continue
        for acceleration in (c for c in export.columns
                             if c.kind == "acceleration" and c.pair == velocity.pair):
            allowed = (0.5 + slack) * acceleration.rounding
            nonzero = int(np.count_nonzero(np.abs(acceleration.values) > allowed))
            if nonzero >= NONZERO_ROWS:
                spread = float(np.max(acceleration.values) - np.min(acceleration.values))
                found.append(Inconsistency(velocity.pair, velocity, acceleration, nonzero,
                                           spread > 2 * float(np.max(allowed))))
    return found


def advice(match: Match) -> str:
    """One sentence for the user about this column."""
    c = match.column
    also = [k for k in match.matches if k != match.verdict]
    if c.kind == "velocity":
        return _velocity_advice(match)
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


def _velocity_advice(match: Match) -> str:
    c = match.column
    if match.verdict == "relative":
        return f"{c.header} is the relative angular velocity ω of {c.pair}: use it as it is."
    if match.verdict == "reversed":
        return (f"{c.header} is −ω of {c.pair}: the axis reversed (markers I and J swapped); "
                "change its sign.")
    if match.verdict == "magnitude":
        return f"{c.header} is |ω| of {c.pair} (Adams' default WM): the sign is lost."
    return (f"{c.header} matches none of ω, −ω, |ω| of {c.pair} to the digits printed; "
            f"nearest: {VELOCITY_LABELS[match.nearest]} (largest error {match.in_digits:.3g} "
            f"units of the last digit at t = {match.t:.6g} s). Check the column mapping, the "
            "unit, or the program's accuracy (--slack).")


def inconsistency_text(problem: Inconsistency) -> str:
    """One sentence flagging an :class:`Inconsistency`."""
    how = "varies" if problem.varies else "is not zero"
    return (f"{problem.pair}: inconsistent export — {problem.velocity.header} (velocity) is 0 at "
            f"every row, but {problem.acceleration.header} (acceleration) {how} "
            f"({problem.nonzero} rows beyond rounding); with ω ≡ 0, α = dω/dt = 0 and "
            "|α#| = 0 too: the program's velocity or acceleration output is wrong.")
