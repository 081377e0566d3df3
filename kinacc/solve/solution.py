"""A solution of the position equations, and how far apart two configurations are.

The records every branch method returns (:class:`Solution`, :class:`Solutions`: the closed
forms of :mod:`kinacc.solve.closed_forms` and :mod:`kinacc.solve.wrist`, the numeric search of
:mod:`kinacc.solve.branch`) and the metric they are compared by: weighted differences, angles
of revolute pairs modulo 2π (:func:`distance`, :func:`wrap`). Only R pairs are periodic: a
helical pair turned by 2π has also slid by 2π · pitch, a different configuration, so its angle
is compared and reported as it is.
"""

from __future__ import annotations

import math

import numpy as np

from ..core.record import frozen
from ..geometry.transform import rotation_vector
from .equations import Problem

#: Two solutions closer than this (weighted, R angles modulo 2π) are the same.
DISTINCT = 1e-6


@frozen
class Solution:
    """One solution of the position equations at an instant.

    Attributes
    ----------
    q : ndarray, shape (n,)
        All pair variables (driven ones included), R angles in (−π, π] (H angles as solved).
    name : str or None
        A geometric name where the closed form defines one (e.g. ``front/up/no-flip``).
    condition : float
        cond(J) of the weighted rate equations there.
    """

    q: np.ndarray
    name: str | None
    condition: float


@frozen
class Solutions:
    """The solutions at an instant, in a fixed order; ``complete`` is False for a numeric search."""

    items: tuple
    complete: bool
    method: str


def wrap(problem: Problem, q) -> np.ndarray:
    """Angles of R pairs wrapped into (−π, π]; H angles and prismatic values unchanged."""
    q = np.array(q, dtype=float)
    for j, pair in enumerate(problem.linkage.pairs):
        if pair.is_periodic:
            q[..., j] = -np.remainder(-q[..., j] + math.pi, 2 * math.pi) + math.pi
    return q


def distance(problem: Problem, a, b) -> float:
    """Largest weighted difference between two configurations, R angles modulo 2π.

    With joints of several freedoms (:mod:`kinacc.model.composition`) two sets of component
    angles can be one configuration (an S joint's two Euler branches, an idle spin of π): the
    configurations are compared by the poses of their links instead (:func:`pose_distance`)."""
    if problem.linkage.joints:
        return pose_distance(problem, a, b)
    weights = problem.column_weights()
    d = np.asarray(a, dtype=float) - np.asarray(b, dtype=float)
    for j, pair in enumerate(problem.linkage.pairs):
        if pair.is_periodic:
            d[..., j] = np.remainder(d[..., j] + math.pi, 2 * math.pi) - math.pi
    return float(np.max(np.abs(d / weights), initial=0.0))


def pose_distance(problem: Problem, a, b) -> float:
    """Largest difference between the poses of the file's links in configurations ``a`` and
    ``b`` (n,): rotation angle (rad) and origin distance over the length scale; links whose
    spin is idle (:mod:`kinacc.solve.idle`) by the positions of their joints' centres only."""
    from .kinematics import link_poses

    linkage = problem.linkage
    poses = link_poses(linkage, np.stack([np.asarray(a, dtype=float), np.asarray(b, dtype=float)]))
    idle = {link for f in problem.idle for link in f.links}
    largest = 0.0
    for link in linkage.real_links:
        A, B = poses[link][0], poses[link][1]
        if link in idle:
            for joint in linkage.joints:
                if link in (joint.parent, joint.child):
                    c = np.append(joint.centre, 1.0)
                    gap = np.linalg.norm((A @ c - B @ c)[:3]) / linkage.length_scale
                    largest = max(largest, float(gap))
            continue
        turn = float(np.linalg.norm(rotation_vector(A[:3, :3].T @ B[:3, :3])))
        gap = max(turn, float(np.linalg.norm(A[:3, 3] - B[:3, 3])) / linkage.length_scale)
        largest = max(largest, gap)
    return largest
