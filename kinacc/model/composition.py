"""Pairs of several freedoms as compositions of one-freedom pairs through virtual links.

The published comparison this project reproduces notes that spherical and cylindrical pairs
are combinations of revolute and prismatic pairs; so is a universal joint (a Hooke's cross).
Each builder returns the component :class:`~kinacc.model.linkage.Pair` objects, from parent to
child, and the virtual links between them, so that every solver stage treats them like other
pairs; :class:`~kinacc.model.linkage.Joint` remembers the grouping for the report.

* **S**, centre ``p``: ``parent2child = P · Rz(a) · Ry(b) · Rx(c) · C⁻¹`` with ``P`` and ``C``
  the joint's frame in the parent and in the child link (in the drawing both are the
  translation to ``p``: the chart is aligned with the ground axes). As pairs (``before ·
  Z(q) · after``, :class:`~kinacc.model.linkage.Pair`):

  ========  ==============  ======================
  pair      before          after
  ========  ==============  ======================
  ``~z``    ``P``           ``I``
  ``~y``    ``Rx(−π/2)``    ``Rx(π/2)``
  ``~x``    ``Ry(π/2)``     ``Ry(−π/2) · C⁻¹``
  ========  ==============  ======================

  (``Rx(−π/2)`` turns z into y, ``Ry(π/2)`` turns z into x: each conjugated ``Z(q)`` is the
  rotation about the named axis.) The axes are z of the parent-side chart, y of the first
  virtual link and x of the child-side chart; ``b = ±π/2`` aligns the first and the last
  (gimbal lock), a singularity of this chart only. :func:`recharted` moves the chart.
* **U**, centre ``p``, axes ``u₁`` (parent) and ``u₂`` (child): two R pairs through ``p``, as
  the ``pairs:`` form builds R pairs. The second axis turns about the first and keeps its
  angle to it, so the two screws stay independent unless the axes are parallel (refused).
* **C**, axis ``u`` through ``p``: an R pair and a P pair on that axis.
"""

from __future__ import annotations

import math

import numpy as np

from ..geometry.transform import axis_frame, from_rotation_translation, invert
from .linkage import VIRTUAL_MARK, Pair

_X_AS_Z = from_rotation_translation(np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0],
                                              [-1.0, 0.0, 0.0]]), np.zeros(3))   # Ry(π/2)
_Y_AS_Z = from_rotation_translation(np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0],
                                              [0.0, -1.0, 0.0]]), np.zeros(3))   # Rx(−π/2)


def virtual_links(name: str, count: int) -> list:
    """The names of a joint's virtual links: ``name~1`` … (``~`` is not allowed in file names)."""
    return [f"{name}{VIRTUAL_MARK}{k}" for k in range(1, count + 1)]


def spherical(name: str, parent: str, child: str, centre) -> tuple:
    """The three R pairs of an S joint at ``centre`` (ground frame of the drawing).

    Returns
    -------
    pairs : list of Pair
        ``name~z``, ``name~y``, ``name~x`` (module docstring).
    links : list of str
        The two virtual links.
    """
    frame = from_rotation_translation(np.eye(3), np.asarray(centre, dtype=float))
    return spherical_in_chart(name, parent, child, frame, frame)


def spherical_in_chart(name: str, parent: str, child: str, parent_frame, child_frame) -> tuple:
    """:func:`spherical` with the chart given: the joint's frame in the parent link
    (``parent_frame``, P) and in the child link (``child_frame``, C), shapes (4, 4)."""
    first, second = virtual_links(name, 2)
    pairs = [
        Pair(name=f"{name}{VIRTUAL_MARK}z", kind="R", parent=parent, child=first,
             before=np.array(parent_frame, dtype=float), after=np.eye(4)),
        Pair(name=f"{name}{VIRTUAL_MARK}y", kind="R", parent=first, child=second,
             before=_Y_AS_Z.copy(), after=invert(_Y_AS_Z)),
        Pair(name=f"{name}{VIRTUAL_MARK}x", kind="R", parent=second, child=child,
             before=_X_AS_Z.copy(), after=invert(_X_AS_Z) @ invert(child_frame)),
    ]
    return pairs, [first, second]


def chart_frames(pairs, components) -> tuple:
    """The chart ``(P, C)`` of an S joint from its three component pairs (inverse of
    :func:`spherical_in_chart`)."""
    iz, _, ix = components
    P = pairs[iz].before
    C = invert(_X_AS_Z @ pairs[ix].after)
    return P, C


def euler_zyx(M) -> tuple:
    """Angles ``(a, b, c)`` with ``M = Rz(a) Ry(b) Rx(c)``, ``b`` in [−π/2, π/2] (the
    principal branch; the other is ``(a + π, π − b, c + π)``), for rotations ``M`` (..., 3, 3).
    At ``b = ±π/2`` only ``a ∓ c`` is defined; ``c = 0`` is taken there."""
    M = np.asarray(M, dtype=float)
    b = np.arcsin(np.clip(-M[..., 2, 0], -1.0, 1.0))
    locked = np.hypot(M[..., 0, 0], M[..., 1, 0]) < 1e-12
    a = np.where(locked, np.arctan2(-M[..., 0, 1], M[..., 1, 1]), np.arctan2(M[..., 1, 0], M[..., 0, 0]))
    c = np.where(locked, 0.0, np.arctan2(M[..., 2, 1], M[..., 2, 2]))
    return a, b, c


def continuous_euler(M, previous) -> np.ndarray:
    """Angles ``(a, b, c)`` of rotations ``M`` (N, 3, 3) along a path, continuous from
    ``previous`` (3,): each sample takes, of the two branches of :func:`euler_zyx`, the one
    nearer to the sample before (judged on principal values, modulo 2π), and the angles are
    then unwrapped by multiples of 2π. Vectorised: the branch changes are the samples where
    the other branch is the nearer one, and their running parity picks each sample's branch.

    Returns
    -------
    angles : ndarray, shape (N, 3)
    """
    a, b, c = euler_zyx(M)
    principal = np.stack([a, b, c], axis=-1)
    other = np.stack([a + math.pi, math.pi - b, c + math.pi], axis=-1)
    previous = np.asarray(previous, dtype=float)

    def gap(x, y):
        return np.max(np.abs(np.remainder(x - y + math.pi, 2 * math.pi) - math.pi), axis=-1)

    start = bool(gap(other[0], previous) < gap(principal[0], previous))
    flips = gap(other[1:], principal[:-1]) < gap(principal[1:], principal[:-1])
    parity = np.concatenate([[start], start ^ (np.cumsum(flips) % 2 == 1)])
    angles = np.where(parity[:, None], other, principal)
    return np.unwrap(np.concatenate([previous[None, :], angles]), axis=0)[1:]


def universal(name: str, parent: str, child: str, centre, parent_axis, child_axis) -> tuple:
    """The two R pairs of a U joint (module docstring): ``name~1`` about ``parent_axis``,
    ``name~2`` about ``child_axis``, unit vectors through ``centre`` in the drawing, in the
    pair frames of R pairs (:func:`kinacc.geometry.transform.axis_frame`)."""
    (link,) = virtual_links(name, 1)
    pairs = []
    for k, (a, b, axis) in enumerate(((parent, link, parent_axis), (link, child, child_axis)), 1):
        frame = axis_frame(axis, centre)
        pairs.append(Pair(name=f"{name}{VIRTUAL_MARK}{k}", kind="R", parent=a, child=b,
                          before=frame, after=invert(frame)))
    return pairs, [link]


def cylindrical(name: str, parent: str, child: str, point, axis) -> tuple:
    """The R pair ``name~rotation`` and the P pair ``name~slide`` of a C joint on ``axis``
    through ``point``."""
    (link,) = virtual_links(name, 1)
    frame = axis_frame(axis, point)
    pairs = [Pair(name=f"{name}{VIRTUAL_MARK}rotation", kind="R", parent=parent, child=link,
                  before=frame, after=invert(frame)),
             Pair(name=f"{name}{VIRTUAL_MARK}slide", kind="P", parent=link, child=child,
                  before=frame, after=invert(frame))]
    return pairs, [link]
