"""The linkage model: links joined by one-freedom pairs, one link fixed (Pinocchio's ``Model``).

A :class:`Linkage` is frozen: the loader builds it once from a file, and every solver function
takes it as an argument beside per-sample arrays. Serial and closed linkages share one form:

* each :class:`Pair` joins a ``parent`` link to a ``child`` link (the textbook name ``i-j`` joins
  link i to link j) and moves the child by ``parent2child(q) = before · Z(q) · after``, where
  ``Z(q)`` is the pair motion about the local z axis (:func:`kinacc.geometry.transform.screw_motion_z`);
* the link–pair graph is rooted at the fixed link; a spanning tree gives every link's pose,
  and each pair outside the tree (a chord) closes one independent loop (a cycle basis);
* a serial arm has no loop and an end-effector frame, ``tool``, fixed on its last link;
* a pair of more than one freedom — spherical (S), universal (U), cylindrical (C) — is a
  :class:`Joint`: a composition of one-freedom pairs through virtual links (a Hooke's cross,
  the two gimbals of a ball joint), which the solver treats like any other pairs and the
  report shows as one joint (:mod:`kinacc.derive.joints`).
"""

from __future__ import annotations

from collections import deque
from dataclasses import field
from functools import cached_property

import numpy as np

from ..core.record import frozen
from ..geometry.transform import apply_screw_motion_z


@frozen
class Pair:
    """A one-freedom kinematic pair.

    Attributes
    ----------
    name : str
        As the file names it, e.g. ``"0-1"``.
    kind : {"R", "P", "H"}
        Revolute, prismatic or helical.
    parent, child : str
        The links it joins; the pair variable moves ``child`` relative to ``parent``.
    before : ndarray, shape (4, 4)
        Parent link frame → pair frame (z along the axis).
    after : ndarray, shape (4, 4)
        Moved pair frame → child link frame.
    pitch : float
        Length per radian (H only).
    """

    name: str
    kind: str
    parent: str
    child: str
    before: np.ndarray
    after: np.ndarray
    pitch: float = 0.0

    def parent2child(self, q):
        """``before · Z(q) · after``, shape ``q.shape + (4, 4)``."""
        T = apply_screw_motion_z(self.before, self.kind, q, self.pitch)
        return T if self.after_is_identity else T @ self.after

    def __post_init__(self):
        # derived once: parent2child runs in every Newton iteration
        object.__setattr__(self, "after_is_identity", bool(np.array_equal(self.after, np.eye(4))))

    @property
    def is_angular(self) -> bool:
        """True for pairs whose variable is an angle (R, H)."""
        return self.kind != "P"

    @property
    def is_periodic(self) -> bool:
        """True for pairs whose configuration repeats when the variable changes by 2π: only R.

        An H pair's angle is not periodic: a turn of 2π also slides it by ``2π · pitch``."""
        return self.kind == "R"


#: The virtual links of a joint are named ``<joint>~1``, ``<joint>~2`` (``~`` is not allowed in
#: the names a file gives, :mod:`kinacc.input.names`).
VIRTUAL_MARK = "~"


@frozen
class Joint:
    """A pair of several freedoms as a composition of one-freedom pairs (``components``).

    * **S** (spherical): three R pairs about the axes z, y, x of a frame through the centre,
      ``parent2child = P · Rz(a) Ry(b) Rx(c) · C⁻¹``, where ``P`` and ``C`` are the joint's
      frame in the parent and in the child link (the *chart*). ``b = ±π/2`` is the chart's
      singularity (gimbal lock), not the mechanism's: the solver re-charts before it
      (:mod:`kinacc.solve.chart`).
    * **U** (universal): an R pair about the parent's axis, then one about the child's axis,
      both through the centre (never singular: the second axis keeps its angle to the first).
    * **C** (cylindrical): an R pair and a P pair on one axis.

    Attributes
    ----------
    name, kind : str
        As the file gives them; ``kind`` is ``"S"``, ``"U"`` or ``"C"``.
    parent, child : str
        The links it joins.
    components : tuple of int
        Indices of its one-freedom pairs in :attr:`Linkage.pairs`, from parent to child.
    centre : ndarray, shape (3,)
        The centre (S, U) or a point on the axis (C), in the ground frame of the drawing.
    """

    name: str
    kind: str
    parent: str
    child: str
    components: tuple
    centre: np.ndarray

    @property
    def is_vector(self) -> bool:
        """True for S and U: reported by relative angular velocity and acceleration vectors."""
        return self.kind in ("S", "U")


@frozen
class Step:
    """One pair crossed while walking the graph: ``sign`` +1 parent→child, −1 child→parent."""

    pair: int
    sign: int


@frozen
class Linkage:
    """A linkage: links, pairs, the fixed link, and for serial arms the end-effector.

    Attributes
    ----------
    name : str
    length_unit : str
        ``"mm"`` or ``"m"``; lengths everywhere are in this unit.
    pairs : tuple of Pair
        In the order the file lists them (the order of every output).
    links : tuple of str
    fixed : str
        The fixed (ground) link; its frame is the ground frame.
    end_effector : str or None
        The link that carries the end-effector frame (serial arms).
    tool : ndarray, shape (4, 4)
        End-effector frame in the frame of ``end_effector``.
    source : str
        The file it was read from, for messages.
    reference : tuple of float or None
        The configuration the file draws (``pairs:`` form): each pair's value in it, in file
        order; every loop closes there by construction. None for a DH table.
    limits : tuple or None
        Per pair, in file order, its range (an object with ``lower`` and ``upper``, radians or
        lengths) or None; None for a linkage without limits (they come from a URDF ``<limit>``).
    motion_length : float
        The largest length the motion prescribes (slides of driven P pairs, the end-effector's
        position) at its start, middle and end: what sets the length scale of a linkage with
        no constant offsets (a gantry of P pairs through one point).
    """

    name: str
    length_unit: str
    pairs: tuple
    links: tuple
    fixed: str
    end_effector: str | None = None
    tool: np.ndarray = field(default_factory=lambda: np.eye(4))
    source: str = "<memory>"
    reference: tuple | None = None
    limits: tuple | None = None
    motion_length: float = 0.0
    joints: tuple = ()

    # --- the graph, derived once -------------------------------------------------------
    def __post_init__(self):
        tree, chords = _spanning_tree(self.links, self.pairs, self.fixed)
        object.__setattr__(self, "tree_steps", tuple(tree))
        object.__setattr__(self, "chords", tuple(chords))
        paths = {self.fixed: ()}
        for step in tree:
            pair = self.pairs[step.pair]
            start, end = (pair.parent, pair.child) if step.sign > 0 else (pair.child, pair.parent)
            paths[end] = paths[start] + (step,)
        object.__setattr__(self, "paths", paths)
        object.__setattr__(self, "loops", tuple(self._loop(c) for c in chords))

    def _loop(self, chord: int) -> tuple:
        """The cycle closed by ``chord``: tree path to its parent, the chord, back to the start.

        The common prefix of the two tree paths is dropped, so the loop is a simple cycle that
        starts and ends at the link where the paths part (``theory.md``: a loop may be written
        from any of its links).
        """
        pair = self.pairs[chord]
        to_parent, to_child = self.paths[pair.parent], self.paths[pair.child]
        common = 0
        while (common < min(len(to_parent), len(to_child))
               and to_parent[common] == to_child[common]):
            common += 1
        back = tuple(Step(s.pair, -s.sign) for s in reversed(to_child[common:]))
        return to_parent[common:] + (Step(chord, +1),) + back

    @property
    def is_closed(self) -> bool:
        return bool(self.loops)

    @property
    def real_links(self) -> tuple:
        """The links the file names (without the virtual links of joints)."""
        return tuple(link for link in self.links if VIRTUAL_MARK not in link)

    @cached_property
    def joint_of(self) -> dict:
        """Component pair index → the :class:`Joint` it belongs to."""
        return {i: joint for joint in self.joints for i in joint.components}

    @cached_property
    def rows(self) -> tuple:
        """What the report lists, in file order: ``(name, kind, component indices, joint)``
        per row — a one-freedom pair as itself (joint None), an S or U joint as one row, a C
        joint as two, ``C.rotation`` (R) and ``C.slide`` (P)."""
        out, seen = [], set()
        for index, pair in enumerate(self.pairs):
            joint = self.joint_of.get(index)
            if joint is None:
                out.append((pair.name, pair.kind, (index,), None))
            elif joint.name not in seen:
                seen.add(joint.name)
                if joint.kind == "C":
                    rotation, slide = joint.components
                    out.append((f"{joint.name}.rotation", "R", (rotation,), joint))
                    out.append((f"{joint.name}.slide", "P", (slide,), joint))
                else:
                    out.append((joint.name, joint.kind, joint.components, joint))
        return tuple(out)

    @property
    def spherical(self) -> tuple:
        """The S joints."""
        return tuple(j for j in self.joints if j.kind == "S")

    @property
    def pair_names(self) -> tuple:
        return tuple(p.name for p in self.pairs)

    def pair_index(self, name: str) -> int:
        return self.pair_names.index(name)

    @property
    def end_effector_path(self) -> tuple:
        """Steps from the fixed link to the end-effector link (serial arms)."""
        if self.end_effector is None:
            return ()
        return self.paths[self.end_effector]

    @cached_property
    def length_scale(self) -> float:
        """A characteristic length: the sum of the constant offsets, or the largest length the
        motion prescribes if that is larger (:attr:`motion_length`); one length unit if both
        are zero.

        Pose errors are weighted by it so that millimetres and radians balance in Newton steps
        and condition numbers are dimensionless; every length tolerance is relative to it.
        """
        total = sum(np.linalg.norm(p.before[:3, 3]) + np.linalg.norm(p.after[:3, 3])
                    for p in self.pairs) + np.linalg.norm(self.tool[:3, 3])
        scale = float(max(total, self.motion_length))
        return scale if scale > 0.0 else 1.0


def _spanning_tree(links, pairs, fixed):
    """Breadth-first spanning tree of the link–pair graph from the fixed link.

    Returns the tree steps in an order where each step starts at a link already reached, and
    the indices of the remaining pairs (chords), one per independent loop.
    """
    incident = {link: [] for link in links}
    for index, pair in enumerate(pairs):
        incident[pair.parent].append(index)
        incident[pair.child].append(index)
    reached = {fixed}
    used = set()
    steps = []
    queue = deque([fixed])
    while queue:
        link = queue.popleft()
        for index in incident[link]:
            if index in used:
                continue
            pair = pairs[index]
            other = pair.child if pair.parent == link else pair.parent
            if other in reached:
                continue
            used.add(index)
            reached.add(other)
            steps.append(Step(index, +1 if pair.parent == link else -1))
            queue.append(other)
    chords = [i for i in range(len(pairs)) if i not in used]
    return steps, chords
