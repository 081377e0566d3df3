"""URDF robot descriptions: the chain from a base link to a tip link → pairs, as the ``pairs:`` form.

A URDF (the ROS Unified Robot Description Format) is a tree of ``<link>`` elements joined by
``<joint>`` elements; each joint places its child link in its parent link's frame by an
``<origin xyz rpy>`` (``T = Trans(xyz) · RotZ(y) RotY(p) RotX(r)``) followed by the motion about
its ``<axis>`` (default x), in metres and radians. The zero pose of the chain — every joint at 0 —
is a drawing of the arm in the base link's frame; each movable joint on the chain is an axis
through a point there, which is exactly what the ``pairs:`` form reads
(:mod:`kinacc.input.pair_form`: ``T_parent→child(q) = F · Z(q) · F⁻¹`` with ``F`` the
:func:`~kinacc.geometry.transform.axis_frame` of the axis), so a URDF chain becomes the same
:class:`~kinacc.model.linkage.Pair` objects and no second model:

* ``revolute`` and ``continuous`` → R, ``prismatic`` → P, named as the URDF names the joint;
* ``fixed`` joints are folded into the rigid bodies (a body is named after the first link of
  its rigidly joined run, counted from the base);
* ``mimic`` joints on the chain, ``floating`` and ``planar`` joints are refused, naming the joint;
* the tip link's frame, in the zero pose, is the end-effector ``tool``;
* ``<limit lower upper>`` of revolute and prismatic joints is kept (:class:`JointLimit`).

Parsing is safe by construction (:func:`read_robot`): :mod:`defusedxml` refuses every entity
declaration (billion laughs, external entities) and DTD external references before any expansion;
the file size, the element count and the nesting depth are bounded before the work they limit;
every error names the file, the line and the element.
"""

from __future__ import annotations

import math
import os

import numpy as np

from ..core.errors import InputError
from ..core.record import frozen
from ..geometry.transform import (
    axis_frame,
    from_rotation_translation,
    invert,
    rotation_from_rpy,
)
from ..model.linkage import Pair
from .source import clip, read_bounded, suggest

#: Largest URDF file read, in bytes. Real arm descriptions are 10–60 kB (the UR5 of
#: example-robot-data: 12.6 kB); expat reads this much in ~0.1 s.
MAX_URDF_BYTES = 4 * 1024 * 1024
#: Largest number of XML elements (the Panda: ~300).
MAX_ELEMENTS = 100_000
#: Deepest element nesting (a URDF needs 5).
MAX_DEPTH = 50

_TYPES = {"revolute": "R", "continuous": "R", "prismatic": "P", "fixed": None}
_REFUSED = {"floating": "six freedoms", "planar": "three freedoms"}


@frozen
class JointLimit:
    """A URDF ``<limit lower upper>``, in output units (radians, the file's length unit)."""

    lower: float
    upper: float


@frozen
class Element:
    """One XML element: tag, attributes, children, and the line it starts on."""

    tag: str
    attrib: dict
    children: tuple
    line: int

    def find(self, tag):
        return next((c for c in self.children if c.tag == tag), None)

    def findall(self, tag):
        return [c for c in self.children if c.tag == tag]


@frozen
class Joint:
    """A URDF joint as read (SI units)."""

    name: str
    type: str
    parent: str
    child: str
    origin: np.ndarray       # (4, 4): parent link frame → joint frame at q = 0
    axis: np.ndarray         # (3,), unit, in the joint frame
    limit: tuple | None      # (lower, upper) or None
    mimic: str | None
    line: int


@frozen
class Robot:
    """A parsed URDF: its name, links, and joints by name (in file order)."""

    name: str
    file: str
    links: tuple
    joints: dict

    def error(self, line, element, message) -> InputError:
        return InputError(f"{element}: {message}", file=self.file, line=line)

    @property
    def root(self) -> str:
        """The one link that is no joint's child."""
        children = {j.child for j in self.joints.values()}
        return next(link for link in self.links if link not in children)


@frozen
class Chain:
    """The chain from ``base`` to ``tip`` as a linkage drawn in the zero pose.

    ``pairs``, ``links``, ``fixed``, ``end_effector``, ``tool`` and ``limits`` (per pair, a
    :class:`JointLimit` or None) are what :class:`~kinacc.model.linkage.Linkage` takes; the
    drawing is the zero pose, so every pair's reference value is 0.
    """

    robot: str
    pairs: tuple
    links: tuple
    fixed: str
    end_effector: str
    tool: np.ndarray
    limits: tuple


# --- reading ---------------------------------------------------------------------------
class _Builder:
    """The parser's target: builds :class:`Element` trees with their lines, counting elements
    and depth as they come (the bounds hold before the tree is built)."""

    def __init__(self, file):
        self.file = file
        self.expat = None
        self.stack = [[]]
        self.opened = []
        self.count = 0

    def start(self, tag, attrib):
        self.count += 1
        line = self.expat.CurrentLineNumber
        if self.count > MAX_ELEMENTS:
            raise InputError(f"the URDF has more than {MAX_ELEMENTS} XML elements",
                             file=self.file, line=line)
        if len(self.opened) >= MAX_DEPTH:
            raise InputError(f"XML nesting is deeper than {MAX_DEPTH} levels", file=self.file,
                             line=line)
        self.opened.append((tag, dict(attrib), line))
        self.stack.append([])

    def end(self, tag):
        tag, attrib, line = self.opened.pop()
        children = self.stack.pop()
        self.stack[-1].append(Element(tag, attrib, tuple(children), line))

    def data(self, text):  # a URDF keeps its values in attributes
        pass

    def close(self):
        return self.stack[0][0] if self.stack[0] else None


def read_robot(path: str) -> Robot:
    """Parse the URDF at ``path``.

    Raises
    ------
    InputError
        Missing, too large or unreadable file; an entity or external reference (refused, never
        expanded); XML syntax; anything the URDF needs and lacks, naming line and element.
    """
    from defusedxml import DefusedXmlException
    from defusedxml.ElementTree import DefusedXMLParser, ParseError

    shown = str(path)
    raw = read_bounded(path, MAX_URDF_BYTES, "a URDF file")  # devices refused, pipes unblocked
    builder = _Builder(shown)
    parser = DefusedXMLParser(target=builder, forbid_dtd=False, forbid_entities=True,
                              forbid_external=True)
    builder.expat = parser.parser
    try:
        parser.feed(raw)
        root = parser.close()
    except DefusedXmlException as error:
        kind = "an external reference" if "External" in type(error).__name__ else "an entity"
        raise InputError(f"the URDF declares {kind} ({clip(getattr(error, 'name', '') or '')}); "
                         "entities are refused (an XML entity bomb or a file reference?)",
                         file=shown, line=parser.parser.CurrentLineNumber) from None
    except ParseError as error:
        line, column = error.position
        message = str(error).split(":")[0]
        raise InputError(f"XML syntax error, column {column + 1}: {message}", file=shown,
                         line=line) from None
    if root is None or root.tag != "robot":
        raise InputError(f"not a URDF: the top element is <{clip(root.tag if root else '')}>, "
                         "expected <robot>", file=shown, line=root.line if root else None)
    return _robot(root, shown)


def _robot(root: Element, file: str) -> Robot:
    def error(element, what, message):
        return InputError(f"{what}: {message}", file=file, line=element.line)

    if any("xacro" in c.tag for c in root.children):
        first = next(c for c in root.children if "xacro" in c.tag)
        raise error(first, f"<{first.tag.split('}')[-1]}>", "this is a xacro file; expand it "
                    "first (xacro robot.urdf.xacro > robot.urdf)")
    links = []
    for element in root.findall("link"):
        name = _name(element, "link", file)
        if name in links:
            raise error(element, f"link '{clip(name)}'", "this link name is used twice")
        links.append(name)
    if not links:
        raise error(root, "<robot>", "the URDF has no <link>")
    joints, children = {}, {}
    for element in root.findall("joint"):
        name = _name(element, "joint", file)
        what = f"joint '{clip(name)}'"
        if name in joints:
            raise error(element, what, "this joint name is used twice")
        kind = element.attrib.get("type")
        if kind not in _TYPES and kind not in _REFUSED:
            raise error(element, what, f"unknown joint type '{clip(kind or '')}'"
                        f"{suggest(kind or '', tuple(_TYPES) + tuple(_REFUSED))}")
        ends = []
        for tag in ("parent", "child"):
            sub = element.find(tag)
            if sub is None or not sub.attrib.get("link"):
                raise error(element if sub is None else sub, what,
                            f"missing <{tag} link=\"…\"/>")
            link = sub.attrib["link"]
            if link not in links:
                raise error(sub, what, f"<{tag}> names no link of the URDF: "
                            f"'{clip(link)}'{suggest(link, links)}")
            ends.append(link)
        parent, child = ends
        if child in children:
            raise error(element, what, f"link '{clip(child)}' is already the child of joint "
                        f"'{clip(children[child])}' (a URDF is a tree)")
        children[child] = name
        origin = _origin(element.find("origin"), what, file)
        axis = np.array([1.0, 0.0, 0.0])
        if element.find("axis") is not None:
            axis_element = element.find("axis")
            axis = _numbers(axis_element, "xyz", 3, what, file, default=None)
            norm = float(np.linalg.norm(axis))
            if kind in ("revolute", "continuous", "prismatic") and not norm > 1e-9:
                raise error(axis_element, what, "the axis has zero length")
            axis = axis / norm if norm > 1e-9 else np.array([1.0, 0.0, 0.0])
        limit = None
        limit_element = element.find("limit")
        if kind in ("revolute", "prismatic") and limit_element is not None:
            values = [_number(limit_element, key, what, file)
                      for key in ("lower", "upper") if key in limit_element.attrib]
            if len(values) == 2:
                if values[0] > values[1]:
                    raise error(limit_element, what, f"<limit> lower {values[0]:g} is above "
                                f"upper {values[1]:g}")
                limit = tuple(values)
        mimic_element = element.find("mimic")
        mimic = None if mimic_element is None else mimic_element.attrib.get("joint", "?")
        joints[name] = Joint(name, kind, parent, child, origin, axis, limit, mimic, element.line)
    robot = Robot(root.attrib.get("name", os.path.basename(file)), file, tuple(links), joints)
    roots = [link for link in links if link not in children]
    if len(roots) != 1:
        raise error(root, "<robot>", "the links do not form one tree (a joint cycle, or links "
                    f"no joint connects: {', '.join(clip(r) for r in roots[:4])})")
    below = {}
    for joint in joints.values():
        below.setdefault(joint.parent, []).append(joint.child)
    reached, frontier = {roots[0]}, [roots[0]]
    while frontier:
        for child in below.get(frontier.pop(), ()):
            if child not in reached:
                reached.add(child)
                frontier.append(child)
    lost = [link for link in links if link not in reached]
    if lost:
        joint = joints[children[lost[0]]]
        raise robot.error(joint.line, f"joint '{clip(joint.name)}'", "the joints form a cycle "
                          f"(through link{'s' * (len(lost) > 1)} "
                          f"{', '.join(clip(x) for x in lost[:4])}); a URDF is a tree")
    return robot


def _name(element, tag, file) -> str:
    """A link's or joint's name, checked against the names' character set
    (:mod:`kinacc.input.names`): it becomes a pair or link name of the linkage."""
    from .names import name_problem

    name = element.attrib.get("name")
    if not name:
        raise InputError(f"<{tag}> without a name", file=file, line=element.line)
    problem = name_problem(name)
    if problem is not None:
        raise InputError(f"<{tag}> name '{clip(name)}': {problem}", file=file, line=element.line)
    return name


def _number(element, key, what, file) -> float:
    text = element.attrib[key]
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not math.isfinite(value):
        raise InputError(f"{what}: <{element.tag} {key}=\"{clip(text)}\"> is not a finite number",
                         file=file, line=element.line)
    return value


def _numbers(element, key, count, what, file, default):
    if element is None or key not in element.attrib:
        return np.array(default, dtype=float)
    text = element.attrib[key]
    parts = text.split()
    try:
        values = np.array([float(p) for p in parts])
    except ValueError:
        values = np.array([math.nan])
    if len(parts) != count or not np.all(np.isfinite(values)):
        raise InputError(f"{what}: <{element.tag} {key}=\"{clip(text)}\"> is not {count} finite "
                         "numbers", file=file, line=element.line)
    return values


def _origin(element, what, file) -> np.ndarray:
    """``<origin xyz rpy>`` → ``Trans(xyz) · RotZ(y) RotY(p) RotX(r)`` (identity if absent)."""
    xyz = _numbers(element, "xyz", 3, what, file, default=(0.0, 0.0, 0.0))
    rpy = _numbers(element, "rpy", 3, what, file, default=(0.0, 0.0, 0.0))
    return from_rotation_translation(rotation_from_rpy(*rpy), xyz)


# --- the chain -------------------------------------------------------------------------
def chain(robot: Robot, base: str | None = None, tip: str | None = None, length_factor=1.0,
          where_base=None, where_tip=None, placement=None) -> Chain:
    """The chain from ``base`` (default: the root link) to ``tip`` (default: the end of the
    tree if it does not branch) as pairs drawn in the zero pose, in the base link's frame.

    ``length_factor`` converts metres to the output length unit; ``placement`` (4×4, output
    units) is the base link's frame in the ground frame (default identity); ``where_base`` and
    ``where_tip`` (:class:`~kinacc.input.source.Located` or None) place errors about the
    names in the linkage file.

    Raises
    ------
    InputError
        Unknown link names (with a suggestion), a tip not below the base, a branching tree
        without a tip, a mimic, floating or planar joint on the chain, no movable joint.
    """
    def name_error(where, message):
        if where is not None:
            return where.error(message)
        return InputError(message, file=robot.file)

    by_child = {j.child: j for j in robot.joints.values()}
    base = robot.root if base is None else base
    for link, where, role in ((base, where_base, "base"), (tip, where_tip, "tip")):
        if link is not None and link not in robot.links:
            hint = suggest(link, robot.links, listing=False) or (
                f" (its links: {', '.join(clip(x) for x in robot.links[:6])}"
                f"{', …' if len(robot.links) > 6 else ''})")
            raise name_error(where, f"the URDF {robot.file} has no link '{clip(link)}' "
                             f"(the {role}){hint}")
    if tip is None:
        tip = _end_of_tree(robot, base, name_error, where_base)
    path, link = [], tip
    while link != base:
        joint = by_child.get(link)
        if joint is None:
            raise name_error(where_tip, f"the tip '{clip(tip)}' is not below the base "
                             f"'{clip(base)}' in the URDF tree")
        path.append(joint)
        link = joint.parent
    path.reverse()
    frame = np.eye(4) if placement is None else np.array(placement, dtype=float)
    frame[:3, 3] /= length_factor                    # the walk is in metres
    pairs, links, limits, body = [], [base], [], base
    for joint in path:
        frame = frame @ joint.origin                 # the joint frame in the zero pose
        kind = _TYPES.get(joint.type)
        what = f"joint '{clip(joint.name)}'"
        if joint.type in _REFUSED:
            raise robot.error(joint.line, what, f"a {joint.type} joint ({_REFUSED[joint.type]}) "
                              "cannot be a pair of the chain; kinacc's pairs have one freedom")
        if kind is None:                             # fixed: folded into the current body
            continue
        if joint.mimic is not None:
            raise robot.error(joint.line, what, f"mimics joint '{clip(joint.mimic)}': mimic "
                              "(coupled) joints are not supported; choose a tip before it")
        axis = frame[:3, :3] @ joint.axis
        point = frame[:3, 3] * length_factor
        F = axis_frame(axis, point)
        pairs.append(Pair(name=joint.name, kind=kind, parent=body, child=joint.child, before=F,
                          after=invert(F)))
        links.append(joint.child)
        body = joint.child
        if joint.limit is None:
            limits.append(None)
        else:
            scale = length_factor if kind == "P" else 1.0
            limits.append(JointLimit(joint.limit[0] * scale, joint.limit[1] * scale))
    if not pairs:
        raise name_error(where_tip, f"the chain from '{clip(base)}' to '{clip(tip)}' has no "
                         "movable joint")
    tool = frame.copy()
    tool[:3, 3] *= length_factor
    return Chain(robot.name, tuple(pairs), tuple(links), base, body, tool, tuple(limits))


def _end_of_tree(robot, base, name_error, where):
    """The tip when none is named: the end of the one branch below ``base`` that carries
    movable joints (branches of fixed joints only, such as a ROS ``base`` frame, are passed
    over); an error where two branches move."""
    below = {}
    for joint in robot.joints.values():
        below.setdefault(joint.parent, []).append(joint)

    by_child = {j.child: j for j in robot.joints.values()}
    moving_below = set()                 # links with a movable joint somewhere below them
    for joint in robot.joints.values():
        if joint.type != "fixed":
            link = joint.parent
            while link not in moving_below:
                moving_below.add(link)
                if link not in by_child:
                    break
                link = by_child[link].parent

    link = base
    while below.get(link):
        joints = below[link]
        moving = [j for j in joints if j.type != "fixed" or j.child in moving_below]
        if len(moving) > 1 or (not moving and len(joints) > 1):
            shown = moving or joints
            raise name_error(where, f"the URDF tree branches at link '{clip(link)}' (to "
                             f"{', '.join(clip(j.child) for j in shown[:4])}); say which link "
                             "is the tip: model: {tip: LINK}")
        link = (moving or joints)[0].child
    return link
