"""Named parameters of a linkage file (``parameters:``) and their values set on the command line.

A file may name its dimensions once, at the top, and use the names in every expression::

    parameters:
      ground: 100 mm            # a value, with a unit (a length, an angle) or a plain number
      crank: 40 mm
      reach: ground - crank     # derived: an expression of other parameters

Each parameter is a number **in the file's units** (``units:``): a length in its length unit, an
angle in its angle unit, so that a cell ``point: [crank, 0, 0]`` means what ``[40, 0, 0]``
meant. A value with a unit is converted (``4 cm`` is 40 in a mm file). A derived parameter is
an expression of the others (order does not matter; the values are computed in dependency
order) and may end in a unit too. ``t``, ``pi``, ``e`` and the function names cannot be
parameters; a name that is not a parameter, or a cycle (``a: b + 1``, ``b: 2*a``), is an input
error at its line.

A value given from outside (``--set crank=45mm``, a sweep's variant) replaces the file's value
of that parameter before the derived ones are computed: it must name a parameter the file
declares and that is not derived, and its unit must be of the parameter's kind.
"""

from __future__ import annotations

import math
import re

from ..core.errors import InputError
from ..core.record import frozen
from ..model.expression import (
    CONSTANTS,
    FUNCTIONS,
    ExpressionError,
    constant_value,
    free_names,
)
from .source import Located, clip, finite, suggest
from .units import ANGLE, LENGTH, Units, split_unit, unit_kind
from .values import why_refused

#: Names a parameter may not take: the motion's variable, the constants, the functions.
RESERVED = ("t",) + tuple(CONSTANTS) + tuple(FUNCTIONS)

#: A value set on the command line: a number or constant expression and an optional unit, which
#: may be glued on (``45mm``) or spaced (``45 mm``).
_SET_VALUE = re.compile(r"^(?P<body>.*?[0-9.)\s])(?P<unit>mm|cm|m|in|deg|rad)\s*$", re.DOTALL)
#: A number followed by a word that is no unit (``45ft``, ``45 ft``).
_UNKNOWN_UNIT = re.compile(r"^(?P<body>.*?[0-9.)])\s*(?P<unit>[A-Za-z]+)\s*$", re.DOTALL)


@frozen
class Parameter:
    """One named parameter.

    Attributes
    ----------
    name : str
    value : float
        In the file's units (length unit, angle unit) or a plain number.
    kind : str
        ``"length"``, ``"angle"`` (a value written with such a unit) or ``"number"``.
    formula : str or None
        A derived parameter's expression (then it is computed, never set).
    uses : tuple of str
        The parameters a derived one is computed from.
    line : int or None
        Its line in the file.
    given : bool
        Set from outside (``--set``, a sweep) instead of the file's value.
    """

    name: str
    value: float
    kind: str = "number"
    formula: str | None = None
    uses: tuple = ()
    line: int | None = None
    given: bool = False

    @property
    def derived(self) -> bool:
        return self.formula is not None


def _conversion(unit: str | None, units: Units) -> float:
    """Factor from ``unit`` to the file's unit of that kind (1 without a unit)."""
    if unit is None:
        return 1.0
    if unit_kind(unit) == "angle":
        return ANGLE[unit] / ANGLE[units.angle]
    return LENGTH[unit] / LENGTH[units.length]


def read(node: Located | None, units: Units, given=None, file: str | None = None) -> dict:
    """The parameters of a file's ``parameters:`` mapping, with ``given`` values in place.

    Parameters
    ----------
    node : Located or None
        The ``parameters`` mapping (None: the file has none).
    units : Units
        The file's units (its ``parameters`` are not used here).
    given : mapping of str to (str or float), optional
        Values from outside: a text is read as ``--set`` reads it (a number or constant
        expression, an optional unit); a number is taken in the file's units as it is.
    file : str, optional
        The file, for messages about ``given``.

    Returns
    -------
    dict of str → Parameter
        In the file's order.

    Raises
    ------
    InputError
        A reserved or repeated name, an unknown name or a cycle in a derived one, an expression
        that is not a constant; a given name that is not a parameter of the file or is derived,
        a given value of the wrong kind.
    """
    given = dict(given or {})
    cells = {}
    if node is not None:
        for name, cell in node.entries():
            if not str(name).isidentifier():
                raise cell.error(f"'{clip(name)}' is not a name a parameter can have (letters, "
                                 "digits and _, not starting with a digit)")
            if name in RESERVED:
                what = ("the motion's time variable" if name == "t" else
                        "a constant" if name in CONSTANTS else "a function")
                raise cell.error(f"a parameter cannot be named '{name}': that is {what}; "
                                 "choose another name")
            cells[name] = cell
    for name in given:
        if name not in cells:
            raise _given_error(name, given[name], "the file has no parameter "
                               f"'{clip(name)}'{suggest(name, tuple(cells)) if cells else ''}"
                               + ("" if cells else " (it declares no 'parameters:')"), file)
    texts, uses = {}, {}
    for name, cell in cells.items():
        value = cell.scalar()
        if isinstance(value, bool) or value is None or not isinstance(value, (int, float, str)):
            raise cell.error("expected a number with its unit (e.g. 40 mm) or an expression of "
                             f"other parameters; got {'nothing' if value is None else repr(value)}")
        texts[name] = value
        names = set()
        if isinstance(value, str):
            body, _unit = split_unit(value)
            try:
                names = free_names(body)
            except ExpressionError as error:
                raise cell.error(why_refused(body, error)) from None
        for used in sorted(names):
            if used not in cells:
                hint = suggest(used, tuple(cells), listing=False)
                raise cell.error(f"unknown name '{clip(used)}'{hint}: a derived parameter is an "
                                 "expression of other parameters (t is not one)")
        uses[name] = tuple(sorted(names))
    order = _dependency_order(cells, uses)
    values, out = {}, {}
    for name in order:
        cell = cells[name]
        if name in given:
            if uses[name]:
                raise _given_error(name, given[name], f"'{name}' is derived ({name}: "
                                   f"{texts[name]}); set {', '.join(uses[name])} instead", file)
            kind = _declared_kind(texts[name])
            value = _given_value(name, given[name], kind, units, file)
            out[name] = Parameter(name, value, kind, None, (), cell.line, True)
        else:
            text = texts[name]
            kind = _declared_kind(text)
            if isinstance(text, (int, float)):
                value = finite(float(text), cell)
            else:
                body, unit = split_unit(text)
                try:
                    value = constant_value(body, values) * _conversion(unit, units)
                except ExpressionError as error:
                        raise cell.error(why_refused(body, error, values)) from None
                value = finite(value, cell)
            out[name] = Parameter(name, value, kind, text if uses[name] else None, uses[name],
                                  cell.line)
        values[name] = out[name].value
    return {name: out[name] for name in cells}


def _declared_kind(text) -> str:
    if isinstance(text, str):
        unit = split_unit(text)[1]
        if unit is not None:
            return unit_kind(unit)
    return "number"


def _dependency_order(cells: dict, uses: dict) -> list:
    """The names, each after those it uses; a cycle is an error at its first member."""
    order, state = [], {}
    for start in cells:
        if start in state:
            continue
        stack = [(start, iter(uses[start]))]
        state[start] = "open"
        while stack:
            name, pending = stack[-1]
            for used in pending:
                if state.get(used) == "open":
                    path = [n for n, _ in stack]
                    cycle = path[path.index(used):] + [used]
                    raise cells[used].error("the parameters depend on each other in a cycle: "
                                            + " → ".join(cycle))
                if used not in state:
                    state[used] = "open"
                    stack.append((used, iter(uses[used])))
                    break
            else:
                stack.pop()
                state[name] = "done"
                order.append(name)
    return order


def _given_error(name, value, message: str, file) -> InputError:
    shown = value if isinstance(value, str) else f"{value:g}"
    return InputError(f"--set {clip(name)}={clip(shown)}: {message}", file=file)


def _given_value(name: str, value, kind: str, units: Units, file) -> float:
    """A value from outside in the file's units: a number as it is, a text as ``--set`` reads it."""
    if not isinstance(value, str):
        return float(value)
    text = value.strip()
    match = _SET_VALUE.match(text)
    body, unit = (match.group("body"), match.group("unit")) if match else (text, None)
    if unit is not None and kind == "number":
        raise _given_error(name, value, f"'{name}' is a plain number in the file (no unit); "
                           f"give it without '{unit}'", file)
    if unit is not None and unit_kind(unit) != kind:
        raise _given_error(name, value, f"'{name}' is {'an' if kind == 'angle' else 'a'} {kind}; "
                           f"'{unit}' is a unit of {unit_kind(unit)}", file)
    try:
        number = constant_value(body)
    except ExpressionError as error:
        word = _UNKNOWN_UNIT.match(body)
        if word and _is_constant(word.group("body")):
            known = {"length": LENGTH, "angle": ANGLE}.get(kind)
            raise _given_error(name, value, f"unknown unit '{clip(word.group('unit'))}'" + (
                f" (units of {kind}: {', '.join(known)})" if known else
                f" ('{name}' is a plain number)"), file) from None
        raise _given_error(name, value, why_refused(body, error), file) from None
    if not math.isfinite(number):
        raise _given_error(name, value, "expected a finite number", file)
    return number * _conversion(unit, units)


def _is_constant(text: str) -> bool:
    try:
        constant_value(text)
    except ExpressionError:
        return False
    return True


def given_value(name: str, text: str, parameter: Parameter, units: Units, file=None) -> float:
    """``text`` (``45mm``, ``4.5 cm``, ``pi/4``) as a value of ``parameter`` in the file's units,
    as ``--set`` reads it (:func:`read`); for ``--vary`` values."""
    if parameter.derived:
        raise _given_error(name, text, f"'{name}' is derived ({name}: {parameter.formula}); "
                           f"vary {', '.join(parameter.uses)} instead", file)
    return _given_value(name, text, parameter.kind, units, file)


def parse_setting(text: str) -> tuple:
    """``"crank=45mm"`` → ``("crank", "45mm")``.

    Raises
    ------
    InputError
        No ``=`` or nothing on one side of it.
    """
    name, sep, value = str(text).partition("=")
    if not sep or not name.strip() or not value.strip():
        raise InputError(f"--set '{clip(text)}': expected NAME=VALUE, e.g. --set crank=45mm")
    return name.strip(), value.strip()
