"""Units of a linkage file: declared once, with per-value suffixes (``-80 deg``, ``0.35 m``).

Outputs are SI-with-radians for angles and the file's own length unit for lengths
(``cli.md``); these factors convert what the file says into that.
"""

from __future__ import annotations

import math
import re
from dataclasses import field

from ..core.record import frozen

#: Length units, in metres.
LENGTH = {"mm": 1e-3, "cm": 1e-2, "m": 1.0, "in": 0.0254}
#: Angle units, in radians.
ANGLE = {"rad": 1.0, "deg": math.pi / 180.0}

_SUFFIX = re.compile(r"^(?P<body>.*?)\s*(?<![A-Za-z_0-9])(?P<unit>deg|rad|mm|cm|m|in)\s*$", re.S)


@frozen
class Units:
    """The file's declared units, and the values of its named ``parameters:`` (name → number
    in these units, :mod:`kinacc.input.parameters`): together, what a cell of the file means."""

    length: str = "mm"
    angle: str = "rad"
    parameters: dict = field(default_factory=dict, compare=False)

    def factor(self, kind: str, unit: str | None = None) -> float:
        """Factor from ``unit`` (default: the file's unit of ``kind``) to output units."""
        if kind == "angle":
            return ANGLE[unit or self.angle]
        if kind == "length":
            return LENGTH[unit or self.length] / LENGTH[self.length]
        return 1.0


def split_unit(text: str):
    """Split a trailing unit word off an expression: ``"-80 deg"`` → ``("-80", "deg")``.

    Returns ``(text, None)`` when there is no unit word.
    """
    match = _SUFFIX.match(text)
    if not match or not match.group("body").strip():
        return text, None
    return match.group("body"), match.group("unit")


def unit_kind(unit: str) -> str:
    return "angle" if unit in ANGLE else "length"
