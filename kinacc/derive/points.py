"""Translational kinematics of named points of the links (``solve --points``).

A point is fixed in a link and named on the command line:

* ``O3`` — the origin of link 3's frame (the DH frame of that link; ``O0`` is the base);
* ``O6+[0,0,80]`` — the point with coordinates (0, 0, 80) in link 6's frame, in the file's
  length unit (quote it in shells that expand brackets);
* ``TCP`` — the origin of the end-effector (tool) frame of a serial arm.

Several may be given in one value, separated by commas: ``O3,O6``.

Its acceleration follows from the link's velocity state ``V = (ω ; v_O)`` and reduced
acceleration state ``A_R`` (``theory.md``, reduced acceleration state):
``a_P = a_O + α × P + ω × (ω × P)`` with ``a_O = A_R.dual + ω × v_O``
(:func:`kinacc.geometry.screw.point_acceleration`). It does not depend on how a joint's angular
acceleration is defined, so Adams-style post-processing gets it right (the published
comparison agrees for O3 of the FANUC).
"""

from __future__ import annotations

import re

import numpy as np

from ..core.errors import AnalysisError, InputError
from ..core.record import frozen
from ..geometry.screw import point_acceleration, point_velocity
from ..solve.kinematics import link_poses

_ORIGIN = re.compile(r"^O(?P<link>[^+\[\],=]+)(?:\+\[(?P<coords>[^\]]*)\])?$")


@frozen
class PointSpec:
    """A point fixed in a link.

    Attributes
    ----------
    name : str
        As typed, e.g. ``"O3"``.
    link : str
    local : ndarray, shape (3,)
        Coordinates in the link's frame (file length unit).
    """

    name: str
    link: str
    local: np.ndarray


@frozen
class PointMotion:
    """Position, velocity and acceleration of a point at N samples, ground frame."""

    spec: PointSpec
    position: np.ndarray      # (N, 3), length unit
    velocity: np.ndarray      # (N, 3), length unit / s
    acceleration: np.ndarray  # (N, 3), length unit / s²


#: A point given by coordinates is at most this many times the linkage's length scale from
#: its link's origin (a point of the linkage, not of the solar system: 1.7e308 overflowed to
#: NaN in the JSON).
MAX_POINT_DISTANCE = 1e6


def _split(text: str):
    """Split at commas outside brackets: ``"O3,O6+[0,0,80]"`` → ``["O3", "O6+[0,0,80]"]``."""
    items, depth, current = [], 0, ""
    for ch in text:
        if ch == "[":
            depth += 1
        elif ch == "]":
            depth -= 1
        if ch == "," and depth == 0:
            items.append(current)
            current = ""
        else:
            current += ch
    items.append(current)
    return [item.strip() for item in items if item.strip()]


def parse_points(values, linkage) -> tuple:
    """The points named by ``--points`` values (module docstring).

    Parameters
    ----------
    values : sequence of str
    linkage : Linkage

    Returns
    -------
    specs : tuple of PointSpec

    Raises
    ------
    InputError
        An item that is not a point of this linkage, naming it and what is accepted.
    """
    links = ", ".join(f"O{link}" for link in linkage.real_links)
    accepted = f"points of this linkage: {links}" + (", TCP" if linkage.end_effector else "") + \
        "; a point fixed in link 3 at (x, y, z) of its frame is O3+[x,y,z]"
    specs = []
    for value in values:
        for item in _split(value):
            compact = item.replace(" ", "")
            if compact.upper() == "TCP":
                if linkage.end_effector is None:
                    raise InputError(f"--points {item}: a closed linkage has no tool frame; {accepted}")
                specs.append(PointSpec(item, linkage.end_effector, np.array(linkage.tool[:3, 3])))
                continue
            match = _ORIGIN.match(compact)
            if not match or match.group("link") not in linkage.real_links:
                raise InputError(f"--points {item}: not a point of '{linkage.name}'; {accepted}")
            local = np.zeros(3)
            if match.group("coords") is not None:
                try:
                    local = np.array([float(x) for x in match.group("coords").split(",")])
                except ValueError:
                    local = np.zeros(0)
                if local.shape != (3,) or not np.all(np.isfinite(local)):
                    raise InputError(f"--points {item}: expected three numbers in the brackets, "
                                     f"e.g. O{match.group('link')}+[0,0,80]")
                reach = MAX_POINT_DISTANCE * linkage.length_scale
                if np.max(np.abs(local)) > reach:
                    raise InputError(f"--points {item}: the point is more than {reach:.3g} "
                                     f"{linkage.length_unit} from its link's origin (the limit "
                                     f"is {MAX_POINT_DISTANCE:g} × the linkage's size)")
            specs.append(PointSpec(item, match.group("link"), local))
    return tuple(specs)


def point_motions(result, specs) -> list:
    """Kinematics of each point at the samples of ``result``.

    ``P = ground2link · p_local``; ``v_P = v_O + ω × P``; ``a_P`` as in the module docstring,
    with the link's ``V`` and ``A_R`` from ``result.twists`` and ``result.accelerations``.

    Returns
    -------
    motions : list of PointMotion
    """
    if not specs:
        return []
    solved = getattr(result, "solved", result)   # a report's joint view: its solved result
    poses = link_poses(solved.linkage, solved.q)
    out = []
    for spec in specs:
        pose = poses[spec.link]
        P = pose[:, :3, :3] @ spec.local + pose[:, :3, 3]
        V, A_R = result.twists[spec.link], result.accelerations[spec.link]
        motion = PointMotion(spec, P, point_velocity(V, P), point_acceleration(V, A_R, P))
        for what, values in (("position", motion.position), ("velocity", motion.velocity),
                             ("acceleration", motion.acceleration)):
            bad = ~np.isfinite(values).all(axis=-1)
            if bad.any():
                raise AnalysisError(f"the {what} of point {spec.name} is not a finite number",
                                    t=float(result.t[int(np.argmax(bad))]))
        out.append(motion)
    return out
