"""Idle freedoms: the spin of a link held only by two spherical joints, about the line through
their centres (an S–S coupler, a rod with ball ends).

Such a spin moves no other link, so the loop equations have one more freedom than the inputs
determine; it is an idle freedom, not a missing input. It is found from the link graph (a link
whose only pairs are two S joints with distinct centres) and fixed so that the rest of the
analysis is determined: the second S joint's chart (:mod:`kinacc.model.composition`) is drawn
with its axis on the link's side along the centre line, and that component is **held** at its
value in the drawing (0) — the joint then acts as a universal joint for the analysis. The held
component is driven like an input (:class:`kinacc.solve.equations.Problem`), so the mobility
check counts it, and the report names the idle freedom (``1 idle freedom: rod's spin about
S1–S2``).

The hold is singular where the joint's other axis comes into line with the centre line
(the held joint's ``b = ±π/2``): the hold then cannot fix the spin. That is reported like any
singular configuration.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..core.record import frozen
from ..geometry.transform import from_rotation_translation
from ..model import composition
from ..model.linkage import Linkage

#: Two centres closer than this (relative to the length scale) are one point: no idle spin.
SAME_CENTRE = 1e-9


@frozen
class IdleFreedom:
    """The spin of ``link`` about the line through the centres of joints ``ends``; fixed by
    holding component pair ``held`` (an index) at 0."""

    link: str
    ends: tuple
    held: int

    def describe(self) -> str:
        return f"{self.link}'s spin about {self.ends[0]}–{self.ends[1]}"

    def as_dict(self, linkage: Linkage) -> dict:
        return {"link": self.link, "about": list(self.ends),
                "held": linkage.pairs[self.held].name}


def _frame_with(axis_column: int, direction, centre) -> np.ndarray:
    """A frame at ``centre`` whose column ``axis_column`` (0: x, 2: z) is ``direction``."""
    d = np.asarray(direction, dtype=float) / np.linalg.norm(direction)
    helper = np.eye(3)[int(np.argmin(np.abs(d)))]
    u = helper - np.dot(helper, d) * d
    u /= np.linalg.norm(u)
    w = np.cross(d, u)
    columns = [d, u, w] if axis_column == 0 else [u, w, d]
    return from_rotation_translation(np.stack(columns, axis=-1), np.asarray(centre, dtype=float))


def idle_freedoms(linkage: Linkage) -> tuple:
    """The links held only by two S joints with distinct centres, and the hold of each.

    Returns
    -------
    linkage : Linkage
        With the holding joints' charts drawn along the centre lines (module docstring).
    idle : tuple of IdleFreedom
    """
    spherical = linkage.spherical
    if len(spherical) < 2:
        return linkage, ()
    incident = {}
    for index, pair in enumerate(linkage.pairs):
        joint = linkage.joint_of.get(index)
        key = joint.name if joint is not None else pair.name
        for link in (pair.parent, pair.child):
            incident.setdefault(link, {})[key] = joint
    pairs = list(linkage.pairs)
    idle = []
    for link in linkage.real_links:
        if link == linkage.fixed:
            continue
        ends = list(incident.get(link, {}).values())
        if len(ends) != 2 or any(j is None or j.kind != "S" for j in ends):
            continue
        first, second = ends
        line = second.centre - first.centre
        if np.linalg.norm(line) <= SAME_CENTRE * linkage.length_scale:
            continue
        if second.parent == link:       # the link-side axis is the parent-side z: P = C
            frame = _frame_with(2, line, second.centre)
            held = second.components[0]
        else:                           # the child-side x
            frame = _frame_with(0, line, second.centre)
            held = second.components[2]
        new, _ = composition.spherical_in_chart(second.name, second.parent, second.child,
                                                frame, frame)
        for i, pair in zip(second.components, new):
            pairs[i] = pair
        idle.append(IdleFreedom(link, (first.name, second.name), held))
    if not idle:
        return linkage, ()
    return replace(linkage, pairs=tuple(pairs)), tuple(idle)


def describe(idle) -> str:
    """``1 idle freedom: rod's spin about S1–S2`` (empty without any)."""
    if not idle:
        return ""
    count = f"{len(idle)} idle freedom{'s' if len(idle) != 1 else ''}"
    return f"{count}: " + "; ".join(f.describe() for f in idle)
