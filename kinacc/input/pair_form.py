"""The ``pairs:`` form of a linkage file: links and pairs by axis and point (multi-loop linkages).

The file draws the linkage once, assembled, in a **reference configuration** in which every link
frame coincides with the ground frame. A pair is then an axis (a unit vector ``s`` through a
point ``p``, both in the ground frame) and the motion it allows is the screw exponential about
that axis (product of exponentials, Brockett):

    T_parent→child(q) = exp([ξ] (q − q₀)) = F · Z(q − q₀) · F⁻¹

with ``F`` a frame whose z axis is the pair's axis through ``p``, ``Z`` the pair motion about
the local z axis (:func:`kinacc.geometry.transform.screw_motion_z`) and ``q₀`` the value the pair has in
the reference configuration (``position:``, default 0). As a :class:`~kinacc.model.linkage.Pair`:
``before = F · Z(−q₀)``, ``after = F⁻¹``, so that ``parent2child(q) = before · Z(q) · after``.

Every loop closes at ``q = q₀`` by construction; the linkage keeps ``q₀`` as
:attr:`~kinacc.model.linkage.Linkage.reference`, and :func:`kinacc.analysis.load` verifies the
closure there with the solver (:func:`kinacc.solve.position.check_reference_closure`), so that a
wrong frame construction can never pass silently.
"""

from __future__ import annotations

import numpy as np

from ..geometry.transform import axis_frame, invert, screw_motion_z
from ..model.linkage import Pair
from .limits import check_pairs
from .names import first_look_alike, look_alike_message
from .source import Located, some, suggest
from .values import PAIR_TYPES, quantity

_PAIR_KEYS = ("name", "type", "joins", "axis", "axes", "point", "position", "pitch")
#: Pairs of several freedoms (:mod:`kinacc.model.composition`) and what each is given by.
JOINT_TYPES = {"S": "S", "spherical": "S", "U": "U", "universal": "U", "C": "C",
               "cylindrical": "C"}
#: An axis shorter than this (before normalisation) is an input error: it has no direction.
MIN_AXIS_LENGTH = 1e-9


def pairs_linkage(pairs_node: Located, links_node, fixed_node, units, root: Located):
    """Pairs, links and the fixed link from the ``pairs:`` form.

    Parameters
    ----------
    pairs_node : Located
        The ``pairs`` list.
    links_node, fixed_node : Located or None
        ``links`` (optional: inferred from the pairs in order of appearance) and ``fixed``.
    units : kinacc.input.units.Units

    Returns
    -------
    pairs : list of Pair
    links : list of str
    fixed : str
    reference : dict of int → float
        Each pair's value in the reference configuration (SI-with-radians, file lengths).
    joints : list of Joint
        The S, U and C pairs, each as its one-freedom components in ``pairs``
        (:mod:`kinacc.model.composition`).

    Raises
    ------
    InputError
        Unknown or repeated keys, an unknown link, a pair joining a link to itself, a zero
        axis, repeated pair or link names, links not connected to the fixed link.
    """
    if fixed_node is None:
        raise root.error("the 'pairs' form needs 'fixed: LINK', the link that is the ground")
    fixed = _link_name(fixed_node)
    declared = None
    if links_node is not None:
        declared = []
        for item in links_node.sequence():
            name = _link_name(item)
            if name in declared:
                raise item.error(f"link '{name}' is listed twice")
            declared.append(name)
        if fixed not in declared:
            raise fixed_node.error(f"the fixed link '{fixed}' is not in 'links'"
                                   f"{suggest(fixed, declared)}")
    check_pairs(len(pairs_node.node.value) if pairs_node.is_sequence else 0, pairs_node)
    items = pairs_node.sequence()
    if not items:
        raise pairs_node.error("the linkage has no pairs")
    links = list(declared) if declared is not None else [fixed]
    pairs, reference, names, joints = [], {}, {}, []
    for index, item in enumerate(items):
        entries = item.mapping(required=("type", "joins"), optional=_PAIR_KEYS)
        kind = PAIR_TYPES.get(entries["type"].text()) or JOINT_TYPES.get(entries["type"].text())
        if kind is None:
            raise entries["type"].error(f"unknown pair type '{entries['type'].scalar()}'"
                                        f"{suggest(entries['type'].scalar(), ('R', 'P', 'H', 'S', 'U', 'C'))}"
                                        "; the types are R, P, H (one freedom), C, U and S")
        joined = entries["joins"].sequence()
        if len(joined) != 2:
            raise entries["joins"].error("'joins' lists the two links the pair joins: "
                                         "[parent, child]")
        parent, child = (_link_name(j) for j in joined)
        for name, where in ((parent, joined[0]), (child, joined[1])):
            if declared is not None and name not in declared:
                raise where.error(f"unknown link '{name}'{suggest(name, declared)}; "
                                  "add it to 'links' or correct the name")
            if name not in links:
                links.append(name)
        if parent == child:
            raise entries["joins"].error(f"the pair joins link '{parent}' to itself; "
                                         "a pair joins two different links")
        name = entries["name"].name("pair name") if "name" in entries else f"{parent}-{child}"
        if name in names:
            where = entries["name"] if "name" in entries else entries["joins"]
            raise where.error(f"pair name '{name}' is used twice (also pair {names[name] + 1}); "
                              "give each pair its own 'name'")
        names[name] = index
        if kind == "C":     # its rows are C.rotation and C.slide: no pair may be named so
            for row in (f"{name}.rotation", f"{name}.slide"):
                if row in names:
                    raise item.error(f"pair name '{row}' is used twice (also pair "
                                     f"{names[row] + 1}); rename one")
                names[row] = index
        if kind in ("S", "U", "C"):
            joint = _joint(kind, name, parent, child, entries, item, units, len(pairs))
            components, virtual = joint
            for pair in components[0]:
                reference[len(pairs)] = 0.0
                pairs.append(pair)
            links.extend(virtual)
            joints.append(components[1])
            continue
        if "axis" not in entries:
            raise item.error(f"a type {kind} pair needs 'axis': the direction of its axis")
        if "axes" in entries:
            raise entries["axes"].error(f"'axes' belongs to a universal (U) pair; a type {kind} "
                                        "pair has one 'axis'")
        axis = _axis(entries["axis"], units, quantity)
        if "point" in entries:
            point = np.array([quantity(c, "length", units) for c in entries["point"].sequence(3)])
        elif kind == "P":
            point = np.zeros(3)
        else:
            raise item.error(f"a type {kind} pair needs 'point': a point on its axis")
        pitch = 0.0
        if kind == "H":
            if "pitch" not in entries:
                raise item.error("a helical (H) pair needs a 'pitch' (length per radian)")
            pitch = quantity(entries["pitch"], "length", units)
        elif "pitch" in entries:
            raise entries["pitch"].error(f"only a helical (H) pair has a pitch; this one is {kind}")
        q0 = 0.0
        if "position" in entries:
            q0 = quantity(entries["position"], "length" if kind == "P" else "angle", units)
        frame = axis_frame(axis, point)
        before = frame @ screw_motion_z(kind, -q0, pitch)
        pairs.append(Pair(name=name, kind=kind, parent=parent, child=child, before=before,
                          after=invert(frame), pitch=pitch))
        reference[len(pairs) - 1] = q0
    for what, listed in (("pair name", list(names)), ("link", links)):
        alike = first_look_alike(listed)
        if alike is not None:
            raise pairs_node.error(look_alike_message(what, listed[alike[0]], listed[alike[1]]))
    _check_connected(links, pairs, fixed, pairs_node)
    return pairs, links, fixed, reference, joints


def _joint(kind, name, parent, child, entries, item, units, first: int):
    """The components of an S, U or C pair (:mod:`kinacc.model.composition`) and its Joint.

    Returns
    -------
    ((components, joint), virtual links)
    """
    from ..model import composition
    from ..model.linkage import Joint

    for key, allowed in (("pitch", ()), ("position", ()), ("axes", ("U",)), ("axis", ("C",))):
        if key in entries and kind not in allowed:
            what = {"pitch": "only a helical (H) pair has a pitch",
                    "position": f"a type {kind} pair is drawn at its reference position; "
                                "remove 'position'",
                    "axes": "'axes' (two axes) belongs to a universal (U) pair",
                    "axis": "one 'axis' belongs to R, P, H and C pairs"}[key]
            hint = {"S": "; an S pair is given by its centre, 'point'",
                    "U": "; a U pair is given by 'point' and 'axes: [[parent axis], [child axis]]'",
                    "C": ""}[kind] if key in ("axes", "axis") else ""
            raise entries[key].error(what + hint)
    if "point" not in entries:
        need = {"S": "its centre", "U": "the point where its two axes meet",
                "C": "a point on its axis"}[kind]
        raise item.error(f"a type {kind} pair needs 'point': {need}")
    point = np.array([quantity(c, "length", units) for c in entries["point"].sequence(3)])
    if kind == "S":
        pairs, virtual = composition.spherical(name, parent, child, point)
    elif kind == "U":
        if "axes" not in entries:
            raise item.error("a universal (U) pair needs 'axes: [[parent axis], [child axis]]': "
                             "the axis fixed in each link, meeting at 'point'")
        given = entries["axes"].sequence(2)
        first_axis, second_axis = (_axis(a, units, quantity) for a in given)
        if np.linalg.norm(np.cross(first_axis, second_axis)) < 1e-6:
            raise entries["axes"].error("the two axes of a universal pair are parallel; a "
                                        "Hooke's joint has two crossing axes (e.g. [[1, 0, 0], "
                                        "[0, 1, 0]])")
        pairs, virtual = composition.universal(name, parent, child, point, first_axis,
                                               second_axis)
    else:
        if "axis" not in entries:
            raise item.error("a cylindrical (C) pair needs 'axis': the direction of its axis")
        pairs, virtual = composition.cylindrical(name, parent, child, point,
                                                 _axis(entries["axis"], units, quantity))
    joint = Joint(name=name, kind=kind, parent=parent, child=child,
                  components=tuple(range(first, first + len(pairs))), centre=point)
    return (pairs, joint), virtual


def _check_connected(links, pairs, fixed, where: Located) -> None:
    """Every link must be reached from the fixed link through pairs (before the graph is built)."""
    reached, frontier = {fixed}, [fixed]
    while frontier:
        link = frontier.pop()
        for pair in pairs:
            for a, b in ((pair.parent, pair.child), (pair.child, pair.parent)):
                if a == link and b not in reached:
                    reached.add(b)
                    frontier.append(b)
    lost = [link for link in links if link not in reached]
    if lost:
        raise where.error(f"link{'s' if len(lost) > 1 else ''} {some(lost)} "
                          f"{'are' if len(lost) > 1 else 'is'} not connected to the fixed link "
                          f"'{fixed}' through any pair")


def _axis(node: Located, units, quantity) -> np.ndarray:
    axis = np.array([quantity(c, "number", units) for c in node.sequence(3)])
    norm = float(np.linalg.norm(axis))
    if not norm > MIN_AXIS_LENGTH:
        raise node.error("the axis has zero length; give its direction, e.g. [0, 0, 1]")
    return axis / norm


def _link_name(node: Located) -> str:
    return node.name("link name")
