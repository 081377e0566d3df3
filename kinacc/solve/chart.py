"""Charts of spherical joints: moving an S joint's Euler chart away from its gimbal lock.

An S joint is three R pairs, ``parent2child = P · Rz(a) Ry(b) Rx(c) · C⁻¹``
(:mod:`kinacc.model.composition`). Its screws lose a rank where ``b = ±π/2`` — the chart's
singularity, not the mechanism's. Two remedies keep the analysis free of it:

* **re-charting** (:func:`recharted`): at a configuration, the chart becomes
  ``P' = T · C`` (``T = parent2child`` there, ``C`` kept), so that the joint's angles there
  are ``(0, 0, 0)``: the same configuration, as far from the lock as a chart can be. The
  position stage follows the motion in windows and re-charts at the start of each
  (:func:`kinacc.analysis.positions`), and converts every solution back to the file's chart
  for storage (:func:`to_chart`);
* **local screws** (:func:`local_screws`): the rates are solved with each S joint's screws
  of the chart re-centred at the instant (the joint's frame in the child link, axes z, y, x
  through the centre — orthonormal, so never singular). The rates of the three components are
  then the components of the relative angular velocity ``ω_rel`` on those axes, and their
  accelerations those of the chart re-centred there: with the Lie products of the walk they
  give ``α_rel`` (:mod:`kinacc.derive.joints`).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..geometry.transform import invert
from ..model import composition
from ..model.linkage import Linkage

#: A window re-charts its S joints when one of them has turned this far (rad) from its chart's
#: origin: |b| stays below it, cond of the joint's three axes below sqrt((1 + sin)/(1 − sin)).
RECHART = 0.5


def joint_transform(linkage: Linkage, joint, q) -> np.ndarray:
    """``parent2child`` of a joint at configurations ``q`` (N, n): its components' product,
    shape (N, 4, 4)."""
    q = np.atleast_2d(q)
    T = np.broadcast_to(np.eye(4), (q.shape[0], 4, 4))
    for i in joint.components:
        T = T @ linkage.pairs[i].parent2child(q[:, i])
    return T


def movable(linkage: Linkage, held=()) -> tuple:
    """The S joints whose chart the solver may move (not those holding an idle freedom)."""
    held = set(held)
    return tuple(j for j in linkage.spherical if not held.intersection(j.components))


def recharted(linkage: Linkage, q, joints) -> tuple:
    """``linkage`` with the charts of ``joints`` (S) centred at configuration ``q`` (n,).

    Returns
    -------
    linkage : Linkage
        Same links, pairs and names; the S joints' component pairs in the new chart.
    q : ndarray, shape (n,)
        The same configuration in it (the re-charted joints' angles 0).
    """
    pairs = list(linkage.pairs)
    q = np.array(q, dtype=float)
    for joint in joints:
        T = joint_transform(linkage, joint, q)[0]
        _, C = composition.chart_frames(linkage.pairs, joint.components)
        new, _ = composition.spherical_in_chart(joint.name, joint.parent, joint.child, T @ C, C)
        for i, pair in zip(joint.components, new):
            pairs[i] = pair
            q[i] = 0.0
    return replace(linkage, pairs=tuple(pairs)), q


def to_chart(source: Linkage, target: Linkage, Q, previous, joints) -> np.ndarray:
    """Configurations ``Q`` (N, n) solved in ``source``'s charts, in ``target``'s.

    Each joint's angles in ``target`` are those of the same ``parent2child``, on the branch of
    :func:`kinacc.model.composition.continuous_euler`, continuous from ``previous`` (n,): ``P_t⁻¹ · T · C_t``.
    """
    Q = np.array(Q, dtype=float)
    last = np.array(previous, dtype=float)
    for joint in joints:
        P, C = composition.chart_frames(target.pairs, joint.components)
        M = invert(P)[:3, :3] @ joint_transform(source, joint, Q)[:, :3, :3] @ C[:3, :3]
        columns = list(joint.components)
        Q[:, columns] = composition.continuous_euler(M, last[columns])
    return Q


def local_screws(linkage: Linkage, poses, screws, joints) -> np.ndarray:
    """``screws`` (N, n, 6) with each of ``joints``' three screws replaced by those of its chart
    re-centred at the instant: axes z, y, x of the joint's frame in the child link, ``pose ·
    C``, through its centre (module docstring)."""
    if not joints:
        return screws
    screws = np.array(screws)
    for joint in joints:
        _, C = composition.chart_frames(linkage.pairs, joint.components)
        frame = poses[joint.child] @ C                           # (N, 4, 4), ground
        centre = frame[:, :3, 3]
        for i, column in zip(joint.components, (2, 1, 0)):
            s = frame[:, :3, column]
            screws[:, i, :3] = s
            screws[:, i, 3:] = np.cross(centre, s)
    return screws


def centred(problem, q) -> tuple:
    """``problem`` with its movable S joints' charts centred at configuration ``q`` (n,)
    (:func:`recharted`), and ``q`` in it: where one configuration's Jacobian is judged (its
    rank, its condition), so that no chart's lock is taken for the mechanism's singularity.
    ``problem`` and ``q`` themselves without such joints."""
    joints = movable(problem.linkage, problem.held)
    if not joints:
        return problem, np.asarray(q, dtype=float)
    local, q_local = recharted(problem.linkage, q, joints)
    return problem.with_linkage(local), q_local


def chart_screws(problem, Q, screws):
    """``screws`` (N, n, 6) at configurations ``Q`` with the movable S joints' screws in the
    chart centred at each configuration (:func:`local_screws`)."""
    joints = movable(problem.linkage, problem.held)
    if not joints:
        return screws
    from .kinematics import link_poses

    return local_screws(problem.linkage, link_poses(problem.linkage, Q), screws, joints)
