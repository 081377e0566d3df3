"""How to get the relative joint acceleration out of MSC Adams: one function expression per pair.

Adams' angular-acceleration measures take up to four markers (Adams/View function builder,
"Angular Acceleration About Z (WDTZ)" and "Angular Acceleration Magnitude (WDTM)"):

    WDTZ(To, From, Along, Reference_frame) = ẑ_Along · (d/dt|Ref ω_To − d/dt|Ref ω_From)
    WDTM(To, From, Reference_frame)        = |d/dt|Ref ω_To − d/dt|Ref ω_From|

with ``ω`` the markers' angular velocities in ground; ``From``, ``Along`` and ``Reference_frame``
default to ground. With marker I fixed on the pair's child link, marker J on its parent and
both z axes along the pair's axis (as Adams places the markers of a revolute joint),
``ω_I − ω_J = ω s`` and, ``s`` being fixed in J,

* ``WDTZ(I, J, J, J) = ẑ_J · d/dt|J (ω s) = α`` — the relative joint acceleration;
* ``WDTM(I, J) = |d/dt|ground (ω s)| = |α#|`` — the Adams-style magnitude, which the joint's
  default angular-acceleration result shows;
* ``WDTZ(I, J, J)`` (derivative in ground) is ``α# · s``, which is also ``α`` because
  ``E = α# − α s`` is perpendicular to the axis; its x and y partners ``WDTX(I, J, J)``,
  ``WDTY(I, J, J)`` are the components of ``E``, and ``WDTM(I, J, J) = |α|``.

A prismatic pair has no angular acceleration; its relative linear acceleration along the axis
is ``ACCZ(I, J, J, J)``, the same argument order. A spherical or universal joint (markers I
and J at its centre) has a relative angular acceleration vector: ``WDTM(I, J, J) = |α_rel|``
(derivative in J) against the default ``WDTM(I, J) = |α#|``.
"""

from __future__ import annotations

import re

from ..core.record import frozen
from ..model.linkage import Linkage


@frozen
class AdamsExpressions:
    """The Adams function expressions of one pair.

    Attributes
    ----------
    pair : str
    child, parent : str
        Links carrying marker I and marker J.
    i_marker, j_marker : str
        Suggested marker names (Adams names allow letters, digits and ``_``).
    relative : str
        Expression giving the relative joint acceleration (``α``, or the linear one for P).
    default : str or None
        Expression giving the Adams-style ``|α#|`` (None for a prismatic pair).
    """

    pair: str
    child: str
    parent: str
    i_marker: str
    j_marker: str
    relative: str
    default: str | None


def marker_names(pair_name: str) -> tuple:
    """``"1-2"`` → ``("I_1_2", "J_1_2")``."""
    stem = re.sub(r"[^A-Za-z0-9]+", "_", pair_name).strip("_") or "pair"
    return f"I_{stem}", f"J_{stem}"


def adams_expressions(linkage: Linkage) -> list:
    """One :class:`AdamsExpressions` per pair, in file order (module docstring)."""
    out = []
    for pair in linkage.pairs:
        i, j = marker_names(pair.name)
        if pair.kind in ("S", "U"):
            relative, default = f"WDTM({i}, {j}, {j})", f"WDTM({i}, {j})"
        elif pair.is_angular:
            relative, default = f"WDTZ({i}, {j}, {j}, {j})", f"WDTM({i}, {j})"
        else:
            relative, default = f"ACCZ({i}, {j}, {j}, {j})", None
        out.append(AdamsExpressions(pair.name, pair.child, pair.parent, i, j, relative, default))
    return out


def lines(linkage: Linkage) -> list:
    """A short block for ``kinacc compare``: one line per pair."""
    rows = adams_expressions(linkage)
    titles = ("relative α (d/dt in J)", "default |α#| (in ground)")
    relative = max([len(r.relative) for r in rows] + [len(titles[0])]) + 3
    default = max([len(r.default or "—") for r in rows] + [len(titles[1])]) + 3
    pair = max([len(r.pair) for r in rows] + [4]) + 2
    out = ["In Adams — marker I on the child link, J on the parent, both z along the pair's axis:",
           f"  {'pair':<{pair}}{titles[0]:<{relative}}{titles[1]:<{default}}markers"]
    for r in rows:
        out.append(f"  {r.pair:<{pair}}{r.relative:<{relative}}{r.default or '—':<{default}}"
                   f"I on link {r.child}, J on link {r.parent}")
    return out
