"""Independent legs: a parallel mechanism's inverse task as one serial arm per leg.

When the end-effector link's whole pose is prescribed, every chain of links from the fixed link to
the end-effector link that touches nothing else (a leg) is determined by that pose alone: its
loop equations ``Σ σ ω $`` around base–leg i–platform–leg j–base are row combinations of the
two legs' own pose equations, ``Σ_{leg} σ ω $ = V``. So the position stage can follow each leg
as a serial arm ending at the prescribed pose — six problems of six unknowns for a
Stewart–Gough platform instead of one of 36, whose batched Newton iterations cost ~n³ — with
the same solution (the legs' pose equations are the loops' and the task's, rearranged). The
rates are still solved for the whole linkage at once (:func:`kinacc.analysis.rates`).

:func:`independent_legs` finds the legs: with the fixed and the end-effector links taken out
of the link graph, each connected set of the other links must be one simple path joined to
the fixed link by one pair and to the end-effector link by another (a pair joining the two
directly is a leg too), and every pair must belong to a leg.
"""

from __future__ import annotations

from dataclasses import replace

from ..core.record import frozen
from ..model.linkage import Joint, Linkage
from ..model.motion import Branch, Motion
from .equations import Problem

#: Legs are solved apart only for more unknowns than this: below, one batched Newton over the
#: whole linkage costs less than the legs' separate passes (planar 3-RPR, 9 unknowns: 0.86×
#: split; Stewart–Gough, 36: 2.0× at 3,600 samples).
SPLIT_ABOVE = 12


@frozen
class Leg:
    """One leg: its serial problem and where its pairs are in the whole linkage.

    Attributes
    ----------
    problem : Problem
        A serial arm from the fixed link to the end-effector link, its end-effector task the
        whole problem's, its idle freedoms those within it.
    pairs : tuple of int
        Index in the whole linkage of each of its pairs, in its order.
    """

    problem: Problem
    pairs: tuple

    def motion(self, motion: Motion) -> Motion:
        """``motion`` for this leg: its inputs, renumbered (the end-effector's the same)."""
        position = {full: k for k, full in enumerate(self.pairs)}
        return replace(motion, inputs={position[i]: s for i, s in motion.inputs.items()
                                       if i in position}, branch=self.branch(motion.branch))

    def branch(self, branch: Branch) -> Branch | None:
        """``branch`` for this leg: its ``near`` values renumbered; None for a branch chosen by
        index or name (solutions of the whole linkage: not a leg's)."""
        if branch.index is not None or branch.name is not None:
            return None
        position = {full: k for k, full in enumerate(self.pairs)}
        return Branch(near={position[i]: v for i, v in branch.near.items() if i in position})


def independent_legs(problem: Problem, smallest: int | None = None):
    """The legs of ``problem`` (module docstring), or None if it is not made of them (no
    end-effector task, no loop, a pair outside every leg, a leg that branches), or if it has
    no more unknowns than ``smallest`` (default :data:`SPLIT_ABOVE`; 0: any)."""
    smallest = SPLIT_ABOVE if smallest is None else smallest
    linkage = problem.linkage
    task = [c for c in problem.constraints if c.kind == "end_effector"]
    if (not task or task[0].task != "pose" or not linkage.is_closed
            or linkage.end_effector in (None, linkage.fixed)):
        return None     # (a partial task leaves the link's pose to the legs together)
    ends = {linkage.fixed, linkage.end_effector}
    incident = {link: [] for link in linkage.links}
    for index, pair in enumerate(linkage.pairs):
        incident[pair.parent].append(index)
        incident[pair.child].append(index)
    legs, used = [], set()
    for index, pair in enumerate(linkage.pairs):      # a pair joining the two ends directly
        if {pair.parent, pair.child} == ends:
            legs.append([index])
            used.add(index)
    seen = set()
    for start in linkage.links:
        if start in ends or start in seen:
            continue
        path = _path_through(linkage, start, incident, ends)
        if path is None:
            return None
        seen.update(link for i in path for link in (linkage.pairs[i].parent, linkage.pairs[i].child))
        legs.append(path)
        used.update(path)
    if len(used) != len(linkage.pairs) or len(legs) < 2 or len(problem.unknown) <= smallest:
        return None
    return [_leg(problem, path) for path in legs]


def _path_through(linkage: Linkage, start: str, incident: dict, ends: set):
    """The pairs of the simple path from the fixed link through ``start`` to the end-effector
    link, fixed side first, or None if ``start``'s component is not such a path."""
    for link in (start,):
        if len(incident[link]) != 2:
            return None
    walks = []
    for first in incident[start]:
        walk, link, via = [], start, first
        while True:
            walk.append(via)
            pair = linkage.pairs[via]
            link = pair.child if pair.parent == link else pair.parent
            if link in ends:
                break
            others = [i for i in incident[link] if i != via]
            if len(others) != 1:
                return None
            via = others[0]
        walks.append((walk, link))
    (a, end_a), (b, end_b) = walks
    if {end_a, end_b} != ends:
        return None
    fixed_side, other = (a, b) if end_a == linkage.fixed else (b, a)
    return list(reversed(fixed_side)) + other


def _leg(problem: Problem, path: list) -> Leg:
    """The serial problem of one leg (its pairs in path order, fixed side first)."""
    linkage = problem.linkage
    position = {full: k for k, full in enumerate(path)}
    links = [linkage.fixed]
    for full in path:
        pair = linkage.pairs[full]
        for link in (pair.parent, pair.child):
            if link not in links:
                links.append(link)
    joints = tuple(Joint(j.name, j.kind, j.parent, j.child,
                         tuple(position[i] for i in j.components), j.centre)
                   for j in linkage.joints if j.components[0] in position)
    leg = replace(linkage, pairs=tuple(linkage.pairs[i] for i in path), links=tuple(links),
                  reference=None if linkage.reference is None else
                  tuple(linkage.reference[i] for i in path),
                  limits=None if linkage.limits is None else tuple(linkage.limits[i] for i in path),
                  joints=joints)
    idle = tuple(replace(f, held=position[f.held]) for f in problem.idle if f.held in position)
    task = next(c.task for c in problem.constraints if c.kind == "end_effector")
    driven = [position[i] for i in problem.known if i in position and i not in problem.held]
    return Leg(Problem.build(leg, driven, task, idle), tuple(path))
