"""Absolute kinematics of every link (``solve --links``): what a coupler's α is.

Each link's velocity state ``V = (ω ; v_O)`` and reduced acceleration state
``A_R = (α ; a_O − ω × v_O)`` (``theory.md``, reduced acceleration state) are summed along the
spanning tree by :func:`kinacc.analysis.link_states`. The angular parts are the link's
absolute angular velocity ``ω`` and angular acceleration ``α = dω/dt`` (ground frame); the link
frame's origin moves as the point ``O<link>`` of ``--points``
(:func:`kinacc.derive.points.point_motions`).

Unlike a pair's relative α these are convention-free: every program that reports a body's
angular acceleration in the ground frame prints these vectors.
"""

from __future__ import annotations

import numpy as np

from ..core.record import frozen
from .points import PointMotion, PointSpec, point_motions


@frozen
class LinkMotion:
    """Absolute kinematics of one link at N samples, ground frame.

    Attributes
    ----------
    link : str
    angular_velocity : ndarray, shape (N, 3)
        ``ω`` (rad/s).
    angular_acceleration : ndarray, shape (N, 3)
        ``α = dω/dt`` (rad/s²).
    origin : PointMotion
        Position, velocity and acceleration of the link frame's origin (file length unit).
    """

    link: str
    angular_velocity: np.ndarray
    angular_acceleration: np.ndarray
    origin: PointMotion


def link_motions(result) -> list:
    """Every link's :class:`LinkMotion` at the samples of ``result``, in the linkage's link
    order (the fixed link included: its rows are zero).

    ``ω = V[:3]`` and ``α = A_R[:3]`` of ``result.twists`` and ``result.accelerations``; the
    origin's motion is that of the point ``O<link>``.

    Returns
    -------
    motions : list of LinkMotion
    """
    links = list(result.linkage.real_links)
    specs = [PointSpec(f"O{link}", link, np.zeros(3)) for link in links]
    origins = point_motions(result, specs)
    return [LinkMotion(link, result.twists[link][:, :3], result.accelerations[link][:, :3], origin)
            for link, origin in zip(links, origins)]
