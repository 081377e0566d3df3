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

They are computed from the axes in the configuration the file draws (``pairs:``) or at zero
pair values (``dh:``), which the link's own geometry does not depend on.
"""

from __future__ import annotations

import numpy as np

from ..core.record import frozen
from ..solve.kinematics import pair_axes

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


def _axes(linkage):
    q = np.array(linkage.reference if linkage.reference is not None
                 else np.zeros(len(linkage.pairs)))
    frames = pair_axes(linkage, q[None, :])[0]
    return frames[:, :3, 3], frames[:, :3, 2]


def _incident(linkage, link):
    return [j for j, pair in enumerate(linkage.pairs) if link in (pair.parent, pair.child)]


def link_dimensions(linkage) -> list:
    """Every two axes of every link, in link order (module docstring)."""
    points, axes = _axes(linkage)
    out = []
    for link in linkage.links:
        carried = _incident(linkage, link)
        for a, i in enumerate(carried):
            for j in carried[a + 1:]:
                cross = np.cross(axes[i], axes[j])
                twist = float(np.arctan2(np.linalg.norm(cross), np.dot(axes[i], axes[j])))
                length = None
                if "P" not in (linkage.pairs[i].kind, linkage.pairs[j].kind):
                    gap = points[j] - points[i]
                    norm = np.linalg.norm(cross)
                    length = float(abs(gap @ cross) / norm if norm > PARALLEL
                                   else np.linalg.norm(np.cross(gap, axes[i])))
                out.append(LinkDimension(link, linkage.pairs[i].name, linkage.pairs[j].name,
                                         length, twist))
    return out


def _foot(p1, s1, p2, s2):
    """Distance along line 1 (from p1) of the foot of its common normal with line 2."""
    w = p1 - p2
    b, d, e = s1 @ s2, s1 @ w, s2 @ w
    return (b * e - d) / (1.0 - b * b)


def pair_offsets(linkage) -> list:
    """The offset of every pair (module docstring), in pair order."""
    points, axes = _axes(linkage)
    out = []
    for i, pair in enumerate(linkage.pairs):
        feet = []
        for link in (pair.parent, pair.child):
            others = [j for j in _incident(linkage, link) if j != i]
            if (len(others) != 1 or pair.kind == "P" or linkage.pairs[others[0]].kind == "P"
                    or np.linalg.norm(np.cross(axes[i], axes[others[0]])) <= PARALLEL):
                break
            feet.append(_foot(points[i], axes[i], points[others[0]], axes[others[0]]))
        out.append(PairOffset(pair.name, float(feet[1] - feet[0]) if len(feet) == 2 else None))
    return out
