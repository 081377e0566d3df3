"""Idle freedoms: the spin of a chain of links held only by two spherical joints, about the
line through their centres (an S–S coupler, a rod with ball ends, an S-P-S leg).

Such a spin moves no other link, so the loop equations' rank lacks one for it: the linkage
has one more freedom than its inputs determine — an idle freedom, not a missing input. It is
found from the link graph: for two S joints a, b with distinct centres, the links connected
to one another by the other pairs, touching both a and b and not the fixed link, can turn
rigidly about the line ab (the pairs among them do not move, a and b allow any rotation about
their centres, and no other pair joins them to the rest). It is fixed so that the rest of the
analysis is determined: b's chart (:mod:`kinacc.model.composition`) is drawn with its axis on
the chain's side along the line, and that component is **held** at its value in the drawing
(0) — the joint then acts as a universal joint for the analysis. The held component is driven
like an input (:class:`kinacc.solve.equations.Problem`), so the mobility check counts it (and
confirms that the rest is determined), and the report names the idle freedom (``1 idle
freedom: coupler's spin about A–B``).

The hold is singular where the joint's other axis comes into line with the centre line
(the held joint's ``b = ±π/2``): the hold then cannot fix the spin. That is reported like any
singular configuration.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..core.record import frozen
from ..geometry.transform import axis_frame
from ..model import composition
from ..model.linkage import Linkage

#: Two centres closer than this (relative to the length scale) are one point: no idle spin.
SAME_CENTRE = 1e-9


@frozen
class IdleFreedom:
    """The spin of ``links`` about the line through the centres of joints ``ends``; fixed by
    holding component pair ``held`` (an index) at 0."""

    links: tuple
    ends: tuple
    held: int

    def describe(self) -> str:
        who = f"{self.links[0]}'s" if len(self.links) == 1 else f"{', '.join(self.links)}:"
        return f"{who} spin about {self.ends[0]}–{self.ends[1]}"

    def as_dict(self, linkage: Linkage) -> dict:
        return {"links": list(self.links), "about": list(self.ends),
                "held": linkage.pairs[self.held].name}


def _frame_with(axis_column: int, direction, centre) -> np.ndarray:
    """A frame at ``centre`` whose column ``axis_column`` (0: x, 2: z) is ``direction``: the
    pair frame of :func:`~kinacc.geometry.transform.axis_frame`, its axes turned cyclically
    (z, x, y → x, y, z) for x."""
    frame = axis_frame(np.asarray(direction, dtype=float) / np.linalg.norm(direction), centre)
    if axis_column == 0:
        frame[:3, :3] = frame[:3, :3][:, [2, 0, 1]]
    return frame


def idle_freedoms(linkage: Linkage) -> tuple:
    """The chains between two S joints that can spin idly (module docstring), and the hold
    of each.

    Returns
    -------
    linkage : Linkage
        With the holding joints' charts drawn along the centre lines (module docstring).
    idle : tuple of IdleFreedom
    """
    spherical = linkage.spherical
    if len(spherical) < 2:
        return linkage, ()
    pairs = list(linkage.pairs)
    idle, holding = [], set()
    for i, a in enumerate(spherical):
        for b in spherical[i + 1:]:
            line = b.centre - a.centre
            if np.linalg.norm(line) <= SAME_CENTRE * linkage.length_scale or b.name in holding:
                continue
            chain = _chain_between(linkage, a, b)
            if chain is None:
                continue
            if b.parent in chain:           # the chain's axis is the parent-side z: P = C
                frame, held = _frame_with(2, line, b.centre), b.components[0]
            else:                           # the child-side x
                frame, held = _frame_with(0, line, b.centre), b.components[2]
            new, _ = composition.spherical_in_chart(b.name, b.parent, b.child, frame, frame)
            for k, pair in zip(b.components, new):
                pairs[k] = pair
            holding.add(b.name)
            idle.append(IdleFreedom(tuple(chain), (a.name, b.name), held))
    if not idle:
        return linkage, ()
    return replace(linkage, pairs=tuple(pairs)), tuple(idle)


def _chain_between(linkage: Linkage, a, b):
    """The real links, in file order, connected to one another by pairs other than joints a
    and b, that touch both a and b and not the fixed link; None if there is no such set."""
    inside = set(a.components) | set(b.components)
    sides = {a.parent, a.child, b.parent, b.child}
    for start in sides:
        if start == linkage.fixed:
            continue
        reached, frontier = {start}, [start]
        while frontier:
            link = frontier.pop()
            for index, pair in enumerate(linkage.pairs):
                if index in inside or link not in (pair.parent, pair.child):
                    continue
                other = pair.child if pair.parent == link else pair.parent
                if other not in reached:
                    reached.add(other)
                    frontier.append(other)
        if linkage.fixed in reached:
            continue
        if reached & {a.parent, a.child} and reached & {b.parent, b.child}:
            return [link for link in linkage.real_links if link in reached]
    return None


def describe(idle) -> str:
    """``1 idle freedom: rod's spin about S1–S2`` (empty without any)."""
    if not idle:
        return ""
    count = f"{len(idle)} idle freedom{'s' if len(idle) != 1 else ''}"
    return f"{count}: " + "; ".join(f.describe() for f in idle)
