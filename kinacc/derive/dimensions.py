"""What a linkage file means, link by link: the lengths and twists between the axes each link
carries, and the offsets along the axes (``kinacc describe``).

A link that carries pairs i and j holds their axes (unit vector ``s``, point ``p``) at a fixed
distance and angle, whatever the configuration (Denavit–Hartenberg's link parameters,
Craig §3.4): the **length** is the length of their common normal,
``|(p_j − p_i) · (s_i × s_j)| / |s_i × s_j|`` (for parallel axes ``|(p_j − p_i) × s_i|``), the
**twist** the angle between ``s_i`` and ``s_j``. A pair between two links, each carrying one
other axis not parallel to it, has an **offset**: the signed distance along its axis from the
foot of the common normal with the parent link's other axis to the foot of the one with the
child link's (DH's ``d``); with a parallel neighbour the foot is not defined and neither is the
offset. The axes of a prismatic pair give only a direction: its lengths and offsets are not
shown.

They are computed from each link's own frame, where its axes are fixed
(:func:`_axis_in`), so they hold in any configuration — also for a ``dh:`` loop, which is not
assembled at zero pair values.
"""

from __future__ import annotations

import numpy as np

from ..core.record import frozen
from ..geometry.transform import invert

#: |s_i × s_j| below this: parallel axes.
PARALLEL = 1e-12


@frozen
class LinkDimension:
    """Between two axes that link ``link`` carries: ``length`` (None when one is prismatic)
    and ``twist`` (rad)."""

    link: str
    first: str
    second: str
    length: float | None
    twist: float


@frozen
class PairOffset:
    """The offset along pair ``pair``'s axis between its two links' common normals, or None."""

    pair: str
    offset: float | None


def _axis_in(pair, link):
    """(point, unit vector) of ``pair``'s axis in the frame of ``link``, one of its two links:
    in the parent's frame the axis frame is ``before`` (``Z(q)`` moves along and about its own
    z), in the child's ``after⁻¹`` (``parent2child(q)⁻¹ · before · Z(q)``) — whatever q."""
    frame = pair.before if link == pair.parent else invert(pair.after)
    return frame[:3, 3], frame[:3, 2]


def _incident(linkage, link):
    """The pairs on ``link`` that have an axis (not the components of S and U joints, whose
    centre is a point, not a line)."""
    vector = {i for joint in linkage.joints if joint.is_vector for i in joint.components}
    return [j for j, pair in enumerate(linkage.pairs)
            if link in (pair.parent, pair.child) and j not in vector]


def link_dimensions(linkage) -> list:
    """Every two axes of every link, in link order (module docstring)."""
    out = []
    for link in linkage.real_links:
        carried = _incident(linkage, link)
        for a, i in enumerate(carried):
            for j in carried[a + 1:]:
                (p_i, s_i), (p_j, s_j) = (_axis_in(linkage.pairs[k], link) for k in (i, j))
                cross = np.cross(s_i, s_j)
                twist = float(np.arctan2(np.linalg.norm(cross), np.dot(s_i, s_j)))
                length = None
                if "P" not in (linkage.pairs[i].kind, linkage.pairs[j].kind):
                    gap = p_j - p_i
                    norm = np.linalg.norm(cross)
                    length = float(abs(gap @ cross) / norm if norm > PARALLEL
                                   else np.linalg.norm(np.cross(gap, s_i)))
                out.append(LinkDimension(link, linkage.pairs[i].name, linkage.pairs[j].name,
                                         length, twist))
    return out


def _foot(p1, s1, p2, s2):
    """Distance along line 1 (from p1) of the foot of its common normal with line 2."""
    w = p1 - p2
    b, d, e = s1 @ s2, s1 @ w, s2 @ w
    return (b * e - d) / (1.0 - b * b)


def pair_offsets(linkage) -> list:
    """The offset of every revolute pair (module docstring), in pair order; None where it is
    not defined (a P or H pair, whose offset moves with it; a parallel or prismatic neighbour;
    a link with more or fewer than one other axis)."""
    out = []
    for i, pair in enumerate(linkage.pairs):
        feet = []
        if pair.kind == "R":
            p_i, s_i = _axis_in(pair, pair.parent)
            # the child's frame in the parent's at q = 0: a turn about the axis, which moves
            # no foot along it
            child = pair.before @ pair.after
            for link in (pair.parent, pair.child):
                others = [j for j in _incident(linkage, link) if j != i]
                if len(others) != 1 or linkage.pairs[others[0]].kind == "P":
                    break
                p_j, s_j = _axis_in(linkage.pairs[others[0]], link)
                if link == pair.child:
                    p_j, s_j = child[:3, :3] @ p_j + child[:3, 3], child[:3, :3] @ s_j
                if np.linalg.norm(np.cross(s_i, s_j)) <= PARALLEL:
                    break
                feet.append(_foot(p_i, s_i, p_j, s_j))
        out.append(PairOffset(pair.name, float(feet[1] - feet[0]) if len(feet) == 2 else None))
    return out
