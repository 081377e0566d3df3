"""The ``model:`` form of a linkage file: the arm is a chain of a URDF robot description.

    model: {urdf: PATH, base: LINK, tip: LINK}

``PATH`` is relative to the linkage file; ``base`` defaults to the URDF's root link and ``tip``
to the end of the tree below it when it does not branch. The file keeps its ``name`` (default:
the URDF robot's name) and ``units`` (the URDF is in metres and radians; its lengths are
converted to ``units.length``), which apply to the motion; ``tool`` and ``base`` place a tool
frame on the tip link and the base link in the ground frame, as for a DH table.

``kinacc solve robot.urdf --motion motion.yaml`` is the same with the URDF given on the command
line: ``motion.yaml`` is a linkage file without the linkage (it may still hold ``model: {base,
tip}``), whose ``name`` and ``units`` are optional (units default to metres and radians).
The chain itself is built by :func:`kinacc.input.urdf.chain`.
"""

from __future__ import annotations

import os

from ..core.errors import InputError
from .units import LENGTH, Units

_LINKAGE_KEYS = ("dh", "pairs", "links", "fixed")


def check_motion_file(top: dict, urdf: str) -> None:
    """A ``--motion`` file describes no linkage of its own (its ``model`` names no URDF)."""
    for key in _LINKAGE_KEYS:
        if key in top:
            raise top[key].error(f"this file gives the motion of the URDF {urdf}; it cannot "
                                 f"describe a linkage too ('{key}')")
    if "model" in top and top["model"].is_mapping and "urdf" in top["model"].mapping(
            optional=("urdf", "base", "tip")):
        raise top["model"].error(f"the URDF is given on the command line ({urdf}); remove "
                                 "'model.urdf' or run the linkage file alone")


def model_linkage(top: dict, units: Units, root, urdf: str | None = None, placement=None):
    """The :class:`~kinacc.input.urdf.Chain` of ``model:`` (or of the command line's ``urdf``),
    drawn with the base link at ``placement`` (the file's ``base`` transform; default identity).

    Raises
    ------
    InputError
        Keys of other forms (``links``, ``fixed``), a missing or unreadable URDF (its own
        file, line and element), unknown base or tip links.
    """
    from .urdf import chain, read_robot

    node = top.get("model")
    entries = {}
    if node is not None:
        entries = node.mapping(required=() if urdf else ("urdf",), optional=("urdf", "base", "tip"))
    for key in ("links", "fixed"):
        if key in top:
            raise top[key].error(f"'{key}' belongs to the 'pairs' form; a URDF model names its "
                                 "links itself")
    if urdf is None:
        written = entries["urdf"].text()
        folder = os.path.dirname(root.file)
        path = written if os.path.isabs(written) else os.path.join(folder, written)
        if not os.path.isfile(path):
            raise entries["urdf"].error(f"no such URDF file: {path}" if not os.path.isdir(path)
                                        else f"{path} is a directory, not a URDF file")
    else:
        path = urdf
    robot = read_robot(path)
    base = entries["base"].text() if "base" in entries else None
    tip = entries["tip"].text() if "tip" in entries else None
    factor = LENGTH["m"] / LENGTH[units.length]
    try:
        return chain(robot, base, tip, factor, entries.get("base"), entries.get("tip"), placement)
    except InputError as error:
        if error.file is None:
            error.file = root.file
        raise


def urdf_linkage(path: str, base: str | None = None, tip: str | None = None):
    """The :class:`~kinacc.model.linkage.Linkage` of the chain ``base`` → ``tip`` of the URDF at
    ``path``, in metres and radians, without a motion (``kinacc export-dh``)."""
    from ..model.linkage import Linkage
    from .urdf import chain, read_robot

    arm = chain(read_robot(path), base, tip)
    return Linkage(name=arm.robot, length_unit="m", pairs=arm.pairs, links=arm.links,
                   fixed=arm.fixed, end_effector=arm.end_effector, tool=arm.tool,
                   source=str(path), reference=(0.0,) * len(arm.pairs), limits=arm.limits)
