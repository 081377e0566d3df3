"""Typed values of a linkage file: constants and expressions of ``t`` with units, pair types.

Every number or expression cell of a file goes through :func:`quantity` (a constant in output
units) or :func:`expression` (a :class:`~kinacc.model.motion.Scaled` expression of ``t``); both
are used by the DH table reader (:mod:`.loader`) and the ``pairs:`` form (:mod:`.pair_form`).
A refused cell gets the message of :func:`why_refused`, which names a glued-on or unknown unit
word as such rather than as a syntax error.
"""

from __future__ import annotations

import math
import re

from ..model.expression import (
    FUNCTIONS,
    ExpressionError,
    constant_value,
    free_names,
    parse_expression,
)
from ..model.motion import Scaled
from .source import Located, finite, suggest
from .units import ANGLE, LENGTH, Units, split_unit, unit_kind

#: Pair types as a file may write them, and the letter each stands for.
PAIR_TYPES = {"R": "R", "P": "P", "H": "H", "revolute": "R", "prismatic": "P", "helical": "H"}


def quantity(node: Located, kind: str, units: Units) -> float:
    """A constant number or expression, with an optional unit suffix, in output units.

    ``kind`` is ``"angle"``, ``"length"`` or ``"number"``.
    """
    value = node.scalar()
    if isinstance(value, bool) or value is None:
        raise node.error(f"expected a number; got {'a boolean' if isinstance(value, bool) else 'nothing'}"
                         + (" (YAML reads yes/no/on/off as booleans)" if isinstance(value, bool) else ""))
    if not isinstance(value, (int, float, str)):
        raise node.error(f"expected a number; got {type(value).__name__}")
    if isinstance(value, (int, float)):
        return finite(float(value), node) * units.factor(kind)
    body, unit = split_unit(str(value))
    if unit is not None and kind != "number" and unit_kind(unit) != kind:
        raise node.error(f"'{unit}' is not a unit of {kind}")
    if unit is not None and kind == "number":
        raise node.error(f"a plain number is expected here, without a unit ('{unit}')")
    try:
        number = constant_value(body, units.parameters)
    except ExpressionError as error:
        raise node.error(why_refused(body, error, units.parameters)) from None
    return finite(number, node) * units.factor(kind, unit)


def expression(node: Located, kind: str, units: Units, variable: str = "t") -> Scaled:
    """An expression of ``variable`` (or a constant), scaled to output units."""
    value = node.scalar()
    if isinstance(value, bool) or value is None:
        raise node.error("expected a number or an expression of t; got "
                         + ("a boolean" if isinstance(value, bool) else "nothing"))
    if not isinstance(value, (int, float, str)):
        raise node.error(f"expected a number or an expression of t; got {type(value).__name__}")
    text = str(value) if not isinstance(value, (int, float)) else value
    unit = None
    if isinstance(text, str):
        text, unit = split_unit(text)
        if unit is not None and unit_kind(unit) != kind:
            raise node.error(f"'{unit}' is not a unit of {kind}")
    elif not math.isfinite(text):  # a Python int beyond int64 would make np.isfinite raise
        raise node.error(f"expected a finite number; got {text}")
    try:
        parsed = parse_expression(text, variable=variable, parameters=units.parameters)
    except ExpressionError as error:
        raise node.error(why_refused(text, error, units.parameters)) from None
    return Scaled(parsed, units.factor(kind, unit))


_SPACED_WORD = re.compile(r"^(?P<body>.*\S)\s+(?P<word>[A-Za-z_]\w*)\s*$", re.S)
_GLUED_UNIT = re.compile(r"^(?P<body>.*[0-9.)])(?P<word>mm|cm|m|in|deg|rad)\s*$", re.S)


def why_refused(text, error: ExpressionError, names=()) -> str:
    """The message for an expression that is refused; an unknown or glued-on unit word at
    its end (``350 ft``, ``350mm``) is named as such rather than as a syntax error (a word
    among ``names``, the file's parameters, is not a unit)."""
    if not isinstance(text, str):
        return str(error)
    glued = _GLUED_UNIT.match(text)
    if glued and _parses(glued.group("body")):
        return (f"write a space between the value and its unit: "
                f"'{glued.group('body').strip()} {glued.group('word')}'")
    spaced = _SPACED_WORD.match(text)
    if spaced and _parses(spaced.group("body")):
        word = spaced.group("word")
        if not word.isalpha() or word in ("t", "pi", "e") or word in FUNCTIONS or word in names:
            return f"{error} (a missing '*' before '{word}'?)"
        return f"unknown unit '{word}'{suggest(word, tuple(LENGTH) + tuple(ANGLE))}"
    return str(error)


def _parses(text: str) -> bool:
    try:
        free_names(text)
    except ExpressionError:
        return False
    return True


#: An instant this close to an end of the motion's time range (relative to the span) is that
#: end: ``--at 1.0000000001`` on a motion over [0, 1] s is 1, not outside it.
EDGE_TOLERANCE = 1e-9


class Instant(float):
    """A ``--at`` instant (s) that remembers the text it was typed as, for messages."""

    text: str

    def __new__(cls, value: float, text: str):
        instant = super().__new__(cls, value)
        instant.text = text
        return instant


def parse_instant(text: str) -> Instant:
    """``--at`` text → :class:`Instant`: a number or a constant expression (``2*pi``,
    ``pi/3``), by the parser the files use.

    Raises
    ------
    InputError
        Not a constant expression, or not finite; the message shows the text as typed.
    """
    from ..core.errors import InputError

    shown = str(text).strip()
    try:
        value = constant_value(shown)
    except ExpressionError as error:
        raise InputError(f"--at {shown}: {why_refused(shown, error)}") from None
    if not math.isfinite(value):
        raise InputError(f"--at {shown}: expected a finite instant")
    return Instant(value, shown)


def within_range(instant, grid) -> float:
    """``instant`` inside ``grid``'s time range, an instant within :data:`EDGE_TOLERANCE` of
    the span beyond an end moved onto it.

    Raises
    ------
    InputError
        Outside the range (key ``motion.time``), with the instant as typed.
    """
    from ..core.errors import InputError

    slack = EDGE_TOLERANCE * (grid.stop - grid.start)
    t = float(instant)
    if grid.start - slack <= t < grid.start:
        return Instant(grid.start, getattr(instant, "text", f"{t:g}"))
    if grid.stop < t <= grid.stop + slack:
        return Instant(grid.stop, getattr(instant, "text", f"{t:g}"))
    if not grid.start <= t <= grid.stop:
        shown = getattr(instant, "text", f"{t:g}")
        raise InputError(f"--at {shown} is outside the motion's time range "
                         f"[{grid.start:g}, {grid.stop:g}] s", key="motion.time")
    return instant
