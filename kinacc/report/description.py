"""``kinacc describe``: what a linkage file means — its parameters, the values derived from them,
and each link's lengths, twists and offsets (:mod:`kinacc.derive.dimensions`), as plain text.

Lengths are in the file's length unit and angles in its angle unit, as the file writes them.
"""

from __future__ import annotations

from ..input.units import ANGLE

#: Lengths and offsets below this fraction of the linkage's size are the arithmetic's rounding
#: (an offset of -1.6e-30 mm between two normals that meet) and are shown as 0.
NOISE = 1e-12


def _number(value: float, scale: float = 0.0) -> str:
    text = f"{0.0 if abs(value) <= NOISE * scale else value:.8g}"
    return "0" if text == "-0" else text


def describe_lines(path: str, given=None) -> list:
    """The lines ``kinacc describe`` prints for the file at ``path`` (``given``: ``--set``)."""
    from ..analysis import from_document
    from ..derive.dimensions import link_dimensions, pair_offsets
    from ..input.catalog import describe
    from ..input.loader import file_parameters
    from ..input.source import read_document, rewalk

    root = read_document(path)
    units, parameters = file_parameters(rewalk(root), given)
    linkage, _motion = from_document(rewalk(root), given)
    angle = 1.0 / ANGLE[units.angle]
    lines = [describe(path)]
    width = max((len(name) for name in parameters), default=0)
    own = [p for p in parameters.values() if not p.derived]
    derived = [p for p in parameters.values() if p.derived]
    unit_of = {"length": f" {units.length}", "angle": f" {units.angle}", "number": ""}
    if own:
        lines.append("parameters:")
        for p in own:
            lines.append(f"  {p.name:<{width}} = {_number(p.value)}{unit_of[p.kind]}"
                         + ("   (--set)" if p.given else ""))
    if derived:
        lines.append("derived:")
        for p in derived:
            lines.append(f"  {p.name:<{width}} = {_number(p.value):<12} {p.formula}")
    if not parameters:
        lines.append("parameters: none (name dimensions under 'parameters:' to vary them, "
                     "docs/format.md)")
    lines.append(f"links (lengths in {units.length}, twists in {units.angle}):")
    dimensions = link_dimensions(linkage)
    link_width = max((len(d.link) for d in dimensions), default=0)
    for d in dimensions:
        length = "—" if d.length is None else _number(d.length, linkage.length_scale)
        twist = _number(d.twist * angle)
        lines.append(f"  {d.link:<{link_width}}  between {d.first} and {d.second}: length "
                     f"{length}, twist {twist}")
    offsets = [o for o in pair_offsets(linkage) if o.offset is not None]
    if offsets:
        lines.append(f"offsets along the pair axes ({units.length}):")
        for o in offsets:
            lines.append(f"  {o.pair}: {_number(o.offset, linkage.length_scale)}")
    return lines
