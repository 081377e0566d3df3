"""Joints of several freedoms reported as one joint: relative angular velocity and
acceleration vectors of S and U joints, beside the Adams-style vector.

A joint is solved as its one-freedom components (:mod:`kinacc.model.composition`), pair k
turning about ``e_k`` at ``ω_k`` (ground frame), from the parent to the child. Then (``e_1``
is fixed in the parent, ``e_k`` turns relative to it with the components before it):

    ω_rel  = Σ_k ω_k e_k                                   relative angular velocity
    α_rel  = d/dt|parent ω_rel = Σ_k α_k e_k + Σ_{i<k} ω_i e_i × ω_k e_k
    α#     = d/dt|ground ω_rel = α_rel + Ω_parent × ω_rel  (what Adams reports)
    E      = α# − α_rel = Ω_parent × ω_rel

— the published comparison's point for one-freedom pairs, carried to spherical and universal
joints. ``α#`` is also the sum of the components' Adams-style vectors (each component's
parent turns at ``Ω_parent + Σ_{i<k} ω_i e_i``), an identity the tests check.

:func:`reported` turns a :class:`~kinacc.analysis.Result` into the one the report shows: one
row per joint. A one-freedom pair is its own row; an S or U joint's row has the rotation angle
of the relative rotation from the drawing as its position, ``|ω_rel|`` as its velocity,
``|α_rel|`` as its acceleration, ``α#`` and ``E`` as vectors, and the unit vector of ``ω_rel``
as its axis; a C joint is two rows, its rotation and its slide (``C.rotation``, ``C.slide``).
"""

from __future__ import annotations

from dataclasses import replace
from functools import cached_property

import numpy as np

from ..analysis import Result, parent_paths
from ..core.record import frozen
from ..geometry.adams import composed_relative
from ..geometry.transform import rotation_vector
from ..model.linkage import Pair
from ..solve.chart import joint_transform


@frozen
class JointMotion:
    """The relative motion of one S or U joint over N samples (ground-frame vectors).

    Attributes
    ----------
    joint : Joint
    omega, alpha, sharp, difference : ndarray, shape (N, 3)
        ``ω_rel``, ``α_rel``, ``α#`` and ``E = Ω_parent × ω_rel``.
    rotation : ndarray, shape (N, 3)
        The relative rotation from the drawing as a rotation vector (angle × unit axis), in
        the parent link's frame.
    angle : ndarray, shape (N,)
        Its angle, in [0, π].
    """

    joint: object
    omega: np.ndarray
    alpha: np.ndarray
    sharp: np.ndarray
    difference: np.ndarray
    rotation: np.ndarray
    angle: np.ndarray


def joint_motion(result: Result, joint, omega_parent=None) -> JointMotion:
    """The vectors of the module docstring for ``joint`` (S or U) from the solved components."""
    comps = list(joint.components)
    omega, alpha = composed_relative(result.screws[:, comps, :3], result.qd[:, comps],
                                     result.qdd[:, comps])
    if omega_parent is None:
        omega_parent = result.twists[joint.parent][:, :3]
    difference = np.cross(omega_parent, omega)
    rotation = rotation_vector(joint_transform(result.linkage, joint, result.q)[:, :3, :3])
    angle = np.linalg.norm(rotation, axis=-1)
    return JointMotion(joint, omega, alpha, alpha + difference, difference, rotation, angle)


class JointView(Result):
    """A :class:`Result` with one row per joint (:func:`reported`); what is not per joint —
    the links' motion, condition numbers, residuals — is the solved result's
    (:attr:`solved`), whose component pairs the points, links and drawings read."""

    @cached_property
    def _link_states(self):
        return self.solved._link_states

    @cached_property
    def condition(self) -> np.ndarray:
        return self.solved.condition

    @cached_property
    def residual(self) -> np.ndarray:
        return self.solved.residual

    @cached_property
    def difference(self) -> np.ndarray:
        return self._difference

    @property
    def motions(self) -> dict:
        """Joint name → :class:`JointMotion` of the S and U joints."""
        return self._motions


def reported_linkage(linkage):
    """The linkage as the report lists it: one pair per row of :attr:`~kinacc.model.linkage.Linkage.rows` (an S or U
    joint as one pair of its kind, a C joint as its rotation and slide), real links only.
    Its pairs name and type the rows; they do not move anything (``before``, ``after`` are
    the identity for S and U)."""
    if not linkage.joints:
        return linkage
    pairs = []
    for name, kind, comps, joint in linkage.rows:
        if joint is None or joint.kind == "C":
            source = linkage.pairs[comps[0]]
            pairs.append(replace(source, name=name) if joint is not None else source)
        else:
            pairs.append(Pair(name=name, kind=kind, parent=joint.parent, child=joint.child,
                              before=np.eye(4), after=np.eye(4)))
    used = {link for pair in pairs for link in (pair.parent, pair.child)}
    links = tuple(link for link in linkage.links if link in used or link in linkage.real_links)
    shown = replace(linkage, pairs=tuple(pairs), links=links, joints=(),
                    reference=None, motion_length=linkage.length_scale)
    object.__setattr__(shown, "solved", linkage)    # whose pair indices the motion uses
    object.__setattr__(shown, "row_of", {comps[0]: row for row, (_, _, comps, joint)
                                         in enumerate(linkage.rows)
                                         if joint is None or joint.kind == "C"})
    return shown


def shown_inputs(linkage, motion) -> set:
    """The rows of a report's linkage (:func:`reported_linkage`, or any linkage) that the
    motion drives: its inputs' pair indices, mapped to rows."""
    if motion is None:
        return set()
    row_of = getattr(linkage, "row_of", None)
    return set(motion.inputs) if row_of is None else {row_of[i] for i in motion.inputs}


def reported(result: Result) -> Result:
    """``result`` with one row per joint (module docstring); ``result`` itself for a linkage
    of one-freedom pairs only."""
    linkage = result.linkage
    if not linkage.joints:
        return result
    table = linkage.rows
    N = len(result.t)
    m = len(table)
    q, qd, qdd = (np.empty((N, m)) for _ in range(3))
    screws = np.zeros((N, m, 6))
    adams = np.empty((N, m, 3))
    difference = np.empty((N, m, 3))
    base = result.difference
    omega_parents = parent_paths(linkage) @ (result.qd[..., None] * result.screws[..., :3])
    motions = {}
    for row, (name, kind, comps, joint) in enumerate(table):
        if joint is None or joint.kind == "C":
            (j,) = comps
            q[:, row], qd[:, row], qdd[:, row] = result.q[:, j], result.qd[:, j], result.qdd[:, j]
            screws[:, row], adams[:, row], difference[:, row] = (result.screws[:, j],
                                                                  result.adams[:, j], base[:, j])
            continue
        motion = joint_motion(result, joint, omega_parents[:, comps[0]])
        motions[name] = motion
        speed = np.linalg.norm(motion.omega, axis=-1)
        q[:, row], qd[:, row] = motion.angle, speed
        qdd[:, row] = np.linalg.norm(motion.alpha, axis=-1)
        with np.errstate(divide="ignore", invalid="ignore"):
            screws[:, row, :3] = np.where(speed[:, None] > 0, motion.omega / speed[:, None], 0.0)
        adams[:, row], difference[:, row] = motion.sharp, motion.difference
    view_linkage = reported_linkage(linkage)
    driven = set(result.problem.known) - set(result.problem.held)
    known = tuple(row for row, (_, _, comps, joint) in enumerate(table)
                  if (joint is None or joint.kind == "C") and comps[0] in driven)
    problem = replace(result.problem, linkage=view_linkage, idle=(), known=known,
                      unknown=tuple(row for row in range(m) if row not in known))
    view = JointView(problem, result.motion, result.t, q, qd, qdd, screws, adams,
                     result.branch_switches)
    object.__setattr__(view, "solved", result)
    object.__setattr__(view, "_difference", difference)
    object.__setattr__(view, "_motions", motions)
    object.__setattr__(view, "idle", result.problem.idle)
    return view


def solved(result) -> Result:
    """The solved result behind a report's :func:`reported` view (itself otherwise): what
    link poses and states are computed from."""
    return getattr(result, "solved", result)
