"""Display units for people: angle unit and the power of ten accelerations are shown in.

Only tables and figures use these; JSON and CSV stay SI-with-radians whatever is chosen
(``cli.md``). The published comparison tables print accelerations in ``10⁻³ rad/s²``;
SolidWorks prints ``deg/s²``.
"""

from __future__ import annotations

import math

import numpy as np

from ..core.record import frozen

#: Display angle units: factor from radians.
ANGLE_UNITS = {"rad": 1.0, "deg": 180.0 / math.pi}
#: Significant digits of the largest value of a column (8, as the reference tables).
DIGITS = 8

_SUPERSCRIPT = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")


def parse_scale(text: str) -> float | None:
    """``"auto"`` → None; a power of ten (``"1e-3"``, ``"0.001"``, ``"1"``) → its value.

    Raises
    ------
    ValueError
        Anything else, with a message saying what is accepted.
    """
    if text.strip().lower() == "auto":
        return None
    try:
        value = float(text)
    except ValueError:
        value = float("nan")
    exponent = math.log10(value) if value > 0 and math.isfinite(value) else float("nan")
    if not math.isfinite(exponent) or abs(exponent - round(exponent)) > 1e-9 or abs(exponent) > 30:
        raise ValueError(f"'{text}' is neither 'auto' nor a power of ten (e.g. 1, 1e-3, 1e3)")
    return 10.0 ** round(exponent)


def power_label(scale: float) -> str:
    """``1e-3`` → ``"10⁻³ "``, ``1`` → ``""`` (a prefix for a unit)."""
    exponent = round(math.log10(scale))
    return "" if exponent == 0 else f"10{str(exponent).translate(_SUPERSCRIPT)} "


@frozen
class Display:
    """How numbers are shown to people.

    Attributes
    ----------
    angle_unit : {"rad", "deg"}
    scale : float or None
        Accelerations are shown in multiples of this (a power of ten); None picks one per
        table, :meth:`auto_scale`.
    """

    angle_unit: str = "rad"
    scale: float | None = None

    @property
    def angle_factor(self) -> float:
        """Multiply radians by this to get :attr:`angle_unit`."""
        return ANGLE_UNITS[self.angle_unit]

    def unit(self, pair_is_angular: bool, length_unit: str, order: int) -> str:
        """Unit of a pair quantity of time-derivative ``order`` (0, 1, 2), e.g. ``deg/s²``."""
        base = self.angle_unit if pair_is_angular else length_unit
        return base + ("", "/s", "/s²")[order]

    def acceleration_scale(self, values) -> float:
        """:attr:`scale`, or :meth:`auto_scale` of ``values`` if it is None."""
        return self.scale if self.scale is not None else auto_scale(values)


def auto_scale(values) -> float:
    """The power of 1000 that puts the largest ``|value|`` in [1, 1000) (1 if all are 0).

    E.g. FANUC accelerations up to 0.23 rad/s² → 1e-3 (shown as 232.9 · 10⁻³ rad/s²).
    """
    values = np.asarray(values, dtype=float)
    finite = np.abs(values[np.isfinite(values)])
    largest = float(np.max(finite, initial=0.0))
    if largest == 0.0:
        return 1.0
    return 10.0 ** (3 * math.floor(math.log10(largest) / 3))


def decimals_for(largest: float, digits: int = DIGITS) -> int:
    """Decimals that give ``largest`` ``digits`` significant digits (0 … 12)."""
    if not largest > 0 or not math.isfinite(largest):
        return digits - 1
    return int(min(max(digits - 1 - math.floor(math.log10(largest)), 0), 12))


def number(x: float, decimals: int, zero_below: float = 0.0) -> str:
    """Fixed-point ``x`` with ``decimals``; ``"0"`` when ``|x| <= zero_below`` (rounding)."""
    if not math.isfinite(x):
        return "∞" if x > 0 else ("-∞" if x < 0 else "—")
    if abs(x) <= zero_below:
        return "0"
    return f"{x:.{decimals}f}"


def percent(x: float) -> str:
    """A relative difference as a percentage with 3 significant digits: ``0.6871`` → ``68.7 %``."""
    if not math.isfinite(x):
        return "∞"
    if x == 0:
        return "0 %"
    value = 100.0 * x
    return (f"{value:.3g}" if abs(value) < 1000 else f"{value:.0f}") + " %"
