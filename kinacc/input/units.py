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


_CALL = re.compile(r"[A-Za-z_]\w*\s*\(")


def outside_calls(source: str) -> str:
    """``source`` without the arguments of its function calls: ``"90*sin(2*pi*t)"`` →
    ``"90*sin()"``; plain parentheses stay (``"(2*pi)*t"``)."""
    out, i = [], 0
    while i < len(source):
        match = _CALL.match(source, i)
        if match and (i == 0 or not (source[i - 1].isalnum() or source[i - 1] == "_")):
            out.append(match.group(0))
            depth, i = 1, match.end()
            while i < len(source) and depth:
                depth += {"(": 1, ")": -1}.get(source[i], 0)
                i += 1
            out.append(")")
            continue
        out.append(source[i])
        i += 1
    return "".join(out)


def looks_like_radians(source: str) -> bool:
    """Whether an angle expression read in degrees was most likely written in radians: it
    uses ``pi`` as a factor of the angle itself, outside any function's argument
    (``2*pi*t``, ``pi/4 + t``), where degrees are written with 360 or 180. ``pi`` inside a
    function's argument is a frequency (``90*sin(2*pi*t)`` is a 90° swing once a second)
    and is not counted, nor is a division by ``pi`` (``q*180/pi`` converts radians to
    degrees)."""
    text = re.sub(r"/\s*pi(?![A-Za-z0-9_])", "/", outside_calls(source))
    return re.search(r"(?<![A-Za-z0-9_])pi(?![A-Za-z0-9_])", text) is not None
