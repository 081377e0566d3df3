"""From a YAML linkage file to a :class:`~kinacc.model.linkage.Linkage` and a :class:`~kinacc.model.motion.Motion`.

The format is documented in the README ("The linkage file"). Two ways to describe the linkage:

* ``dh:`` — a Denavit–Hartenberg table typed as printed, proximal (Craig, "modified":
  ``T_{i-1,i} = RotX(α_{i-1}) TransX(a_{i-1}) RotZ(θ_i) TransZ(d_i)``) or distal (classic:
  ``T_{i-1,i} = RotZ(θ_i) TransZ(d_i) TransX(a_i) RotX(α_i)``); a serial chain, or one loop
  (``loop: true``) whose last row closes back to the fixed link;
* ``pairs:`` — links and pairs by axis and point in an assembled reference configuration, for
  multi-loop linkages; a top-level ``end_effector: {link, point}`` names the link whose motion
  ``motion.end_effector`` may prescribe (:func:`_end_effector`).

Every error names the file, line and key (:mod:`kinacc.input.source`).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..core.errors import AnalysisError
from ..geometry.transform import (
    from_rotation_translation,
    orthonormality_error,
    rot_x,
    rot_z,
    rotation_about_axis,
    rotation_from_rpy,
    trans_x,
    trans_z,
)
from ..model.expression import ExpressionError, free_names
from ..model.linkage import Linkage, Pair
from ..model.motion import (
    AxisAngleOrientation,
    Branch,
    ConstantOrientation,
    DirectionTarget,
    EulerOrientation,
    Motion,
    PoseMotion,
    TimeGrid,
)
from .limits import MAX_INTERVALS, MAX_PAIRS, MAX_TIME, MIN_SPAN, check_pairs  # noqa: E402
from .names import first_look_alike, look_alike_message, title_problem
from .source import Located, clip, read_document, suggest
from .units import ANGLE, LENGTH, Units, split_unit
from .values import PAIR_TYPES, expression, quantity, why_refused

#: Largest deviation from orthonormality accepted for a rotation matrix (then re-orthonormalised).
ROTATION_TOLERANCE = 1e-6

_TOP = ("name", "description", "source", "units", "parameters", "dh", "pairs", "model", "links",
        "fixed", "tool", "base", "end_effector", "motion")
_BLANK = ("-", "–", "—", "")


def load(path: str, urdf: str | None = None, given=None):
    """Read the linkage file at ``path``; with ``urdf``, ``path`` holds the motion of that URDF
    robot (``kinacc solve robot.urdf --motion motion.yaml``: :mod:`kinacc.input.urdf_form`);
    ``given`` (name → text or number) replaces the values of named parameters (``--set``,
    :func:`kinacc.input.parameters.read`).

    Returns
    -------
    linkage : Linkage
    motion : Motion

    Raises
    ------
    InputError
        Anything wrong with the file, with its place.
    """
    root = read_document(path)
    return build(root, urdf, given)


def _top(root: Located, urdf: str | None):
    """The top-level mapping; a ``--motion`` file (``urdf``) need not have a name."""
    return root.mapping(required=("motion",) if urdf else ("name", "motion"), optional=_TOP)


def file_parameters(root: Located, given=None, urdf: str | None = None):
    """The file's units and its named parameters (with ``given`` values in place).

    Returns
    -------
    units : Units
        With the parameters' values, the context every cell is read in. A ``--motion`` file
        (``urdf``) without ``units`` is in the URDF's metres and radians.
    parameters : dict of str → kinacc.input.parameters.Parameter
    """
    from .parameters import read

    top = _top(root, urdf)
    if urdf is not None:
        from .urdf_form import check_motion_file

        check_motion_file(top, urdf)
    elif "units" not in top:
        raise root.error("missing key 'units' (e.g. units: {length: mm, angle: deg})")
    units = _units(top["units"]) if "units" in top else Units(length="m", angle="rad")
    if "parameters" not in top and not given:
        return units, {}
    parameters = read(top.get("parameters"), units, given, root.file)
    return replace(units, parameters={n: p.value for n, p in parameters.items()}), parameters


def build(root: Located, urdf: str | None = None, given=None):
    """Build the linkage and motion from a parsed document (see :func:`load`)."""
    top = _top(root, urdf)
    units, _parameters = file_parameters(root, given, urdf)
    name = top["name"].text() if "name" in top else None
    if name is not None:
        problem = title_problem(name)
        if problem is not None:
            raise top["name"].error(problem)
    for free_text in ("description", "source"):
        if free_text in top:
            top[free_text].scalar()  # one value (text), not a list or mapping
    forms = [key for key in ("dh", "pairs", "model") if key in top]
    if len(forms) != 1 and urdf is None:
        raise root.error("give the linkage either as a 'dh' table, as 'pairs' or as a "
                         "'model' (exactly one)")
    reference, limits, chain, joints = None, None, None, ()
    if "end_effector" in top and "pairs" not in top:
        raise top["end_effector"].error("a top-level 'end_effector' belongs to the 'pairs' form; "
                                        "a 'dh' table's (or a model's) end-effector is its last "
                                        "link, with 'tool'")
    tool = None
    if urdf is not None or "model" in top:
        from .urdf_form import model_linkage

        placement = _transform(top["base"], units) if "base" in top else None
        chain = model_linkage(top, units, root, urdf, placement)
        pairs, links, fixed, end_link = chain.pairs, chain.links, chain.fixed, chain.end_effector
        reference, limits = {i: 0.0 for i in range(len(pairs))}, chain.limits
        name = name if name is not None else chain.robot
    elif "dh" in top:
        for key in ("links", "fixed"):
            if key in top:
                raise top[key].error(f"'{key}' belongs to the 'pairs' form; a 'dh' table names "
                                     "its links itself")
        pairs, links, fixed, end_link = _dh_linkage(top["dh"], units, top.get("base"))
    else:
        from .pair_form import pairs_linkage

        for key in ("tool", "base"):
            if key in top:
                raise top[key].error(f"'{key}' is not used by the 'pairs' form (the reference "
                                     "configuration is drawn in the ground frame)")
        pairs, links, fixed, reference, joints = pairs_linkage(top["pairs"], top.get("links"),
                                                               top.get("fixed"), units, root)
        end_link = None
        if "end_effector" in top:
            end_link, tool = _end_effector(top["end_effector"], links, fixed, units)
    check_pairs(len(pairs), next((top[key] for key in ("dh", "pairs", "model") if key in top), root))
    if tool is None:
        tool = _transform(top["tool"], units) if "tool" in top else np.eye(4)
    if chain is not None:   # the URDF tip frame, then the file's tool on it
        tool = chain.tool @ tool
    linkage = Linkage(name=name, length_unit=units.length, pairs=tuple(pairs), links=tuple(links),
                      fixed=fixed, end_effector=end_link, tool=tool, source=root.file,
                      reference=None if reference is None else
                      tuple(reference[i] for i in range(len(pairs))), limits=limits,
                      joints=tuple(joints))
    if "tool" in top and linkage.is_closed:
        raise top["tool"].error("a closed linkage has no end-effector tool; remove 'tool'")
    motion = _motion(top["motion"], linkage, units, reference)
    length = _motion_length(linkage, motion)
    if length > 0.0:
        linkage = replace(linkage, motion_length=length)
    return linkage, motion


def _motion_length(linkage: Linkage, motion: Motion) -> float:
    """The largest prescribed length at the motion's start, middle and end (0 if none can be
    evaluated there: the analysis reports an undefined expression itself)."""
    t = np.array([motion.grid.start, 0.5 * (motion.grid.start + motion.grid.stop),
                  motion.grid.stop])
    scaled = [s for i, s in motion.inputs.items() if linkage.pairs[i].kind == "P"]
    if motion.pose is not None:
        scaled += list(motion.pose.position)
    largest = 0.0
    for s in scaled:
        try:
            values = s.jet(t)[0]
        except AnalysisError:
            continue
        largest = max(largest, float(np.max(np.abs(values))))
    return largest if np.isfinite(largest) else 0.0


def _end_effector(node: Located, links, fixed: str, units: Units):
    """``end_effector: {link: NAME, point: [x, y, z], rotation: {…}}`` of the ``pairs:`` form.

    The point is drawn in the ground frame of the reference configuration, where every link
    frame is the ground frame, so the tool frame on the link is the translation to the point
    with the ground's axes — or, with ``rotation`` (as ``tool``'s: matrix, rpy or axis with
    angle), those axes rotated: the tool's z axis is what a direction task points.

    Returns
    -------
    link : str
    tool : ndarray, shape (4, 4)
    """
    entries = node.mapping(required=("link", "point"), optional=("rotation",))
    link = entries["link"].text()
    if link not in links:
        raise entries["link"].error(f"no link named '{clip(link)}'{suggest(link, list(links))}")
    if link == fixed:
        raise entries["link"].error(f"'{clip(link)}' is the fixed link: it does not move; name "
                                    "a moving link")
    point = np.array([quantity(c, "length", units) for c in entries["point"].sequence(3)])
    R = _rotation(entries["rotation"], units) if "rotation" in entries else np.eye(3)
    return link, from_rotation_translation(R, point)


# --- units and quantities ----------------------------------------------------------------
def _units(node: Located) -> Units:
    entries = node.mapping(required=("length", "angle"), optional=("time",))
    length = entries["length"].text(tuple(LENGTH))
    angle = entries["angle"].text(tuple(ANGLE))
    if "time" in entries:
        entries["time"].text(("s",))
    return Units(length=length, angle=angle)


# --- DH tables ---------------------------------------------------------------------------
_DH_KEYS = ("convention", "columns", "rows", "loop", "names")
_COLUMNS = ("i", "name", "type", "theta", "d", "a", "alpha", "a_prev", "alpha_prev", "pitch")


def _dh_linkage(node: Located, units: Units, base_node):
    entries = node.mapping(required=("convention", "rows"), optional=_DH_KEYS[1:] + ())
    convention = entries["convention"].text(("proximal", "distal"))
    loop = False
    if "loop" in entries:
        loop = entries["loop"].scalar()
        if not isinstance(loop, bool):
            raise entries["loop"].error("expected true or false")
    rows_given = len(entries["rows"].node.value) if entries["rows"].is_sequence else 0
    if rows_given > MAX_PAIRS + 1:  # before any row is read (a proximal row 0 has no pair)
        raise entries["rows"].error(f"the table has {rows_given} rows; the limit is "
                                    f"{MAX_PAIRS} pairs")
    rows = _dh_rows(entries, convention)
    cells = [_dh_row(r, cols, units) for r, cols in rows]
    has_prev = any("a_prev" in c or "alpha_prev" in c for c in cells)
    if has_prev and convention == "distal":
        raise entries["rows"].error("a_prev/alpha_prev columns belong to the proximal convention")

    # Row 0 of a proximal table typed as printed holds only a_0 and alpha_0.
    first_index = cells[0].get("i")
    zero_row = None
    if convention == "proximal" and not has_prev and not loop:
        if first_index is not None and first_index[0] != 0:
            raise rows[0][0].error("a proximal table with a/alpha columns starts with row i = 0 "
                                   "(holding a_0 and alpha_0); row 0 is missing — or use "
                                   "a_prev/alpha_prev columns")
        zero_row, cells = cells[0], cells[1:]
        if zero_row["variable"] is not None:
            raise rows[0][0].error("row 0 of a proximal table has no joint: leave theta and d blank ('-')")
    _check_numbering(rows, cells, zero_row)
    n = len(cells)
    if n == 0:
        raise entries["rows"].error("the table has no joint rows")
    if loop and n < 2:
        raise entries["rows"].error("a loop needs at least two rows")

    names = _pair_names(entries.get("names"), cells, n, loop)
    links = [str(n) if loop else "0"] + [str(i) for i in range(1, n + 1)]
    if loop:
        links = [str(i) for i in range(1, n + 1)]
    base = _transform(base_node, units) if base_node is not None else np.eye(4)
    if base_node is not None and loop:
        raise base_node.error("a closed loop's frame is its fixed link; remove 'base'")

    pairs = []
    for j, row in enumerate(cells):
        kind, offset_theta, offset_d = row["kind"], row["theta_offset"], row["d_offset"]
        along_z = rot_z(offset_theta) @ trans_z(offset_d)
        if convention == "proximal":
            if has_prev:
                a_prev, alpha_prev = row.get("a_prev", (0.0,))[0], row.get("alpha_prev", (0.0,))[0]
            else:
                previous = cells[j - 1] if j > 0 else (cells[-1] if loop else zero_row)
                a_prev, alpha_prev = previous.get("a", (0.0,))[0], previous.get("alpha", (0.0,))[0]
            before = rot_x(alpha_prev) @ trans_x(a_prev) @ along_z
            after = np.eye(4)
            if not loop and j == n - 1 and not has_prev:
                for key in ("a", "alpha"):
                    if key in row and row[key][0] != 0.0:
                        raise row[key][1].error(f"{key} of the last row is not used by the proximal "
                                                "convention; put the end-effector offset in 'tool' "
                                                "(or is a row missing?)")
        else:
            before = np.eye(4)
            after = along_z @ trans_x(row.get("a", (0.0,))[0]) @ rot_x(row.get("alpha", (0.0,))[0])
        if j == 0:
            before = base @ before
        parent = links[j - 1] if loop else str(j)
        if loop and j == 0:
            parent = str(n)
        child = str(j + 1)
        pairs.append(Pair(name=names[j], kind=kind, parent=parent, child=child, before=before,
                          after=after, pitch=row["pitch"]))
    fixed = str(n) if loop else "0"
    end_link = None if loop else str(n)
    return pairs, links, fixed, end_link


def _dh_rows(entries, convention):
    """The rows, each as (Located row, {column: Located cell})."""
    columns = None
    if "columns" in entries:
        columns = [c.text(_COLUMNS) for c in entries["columns"].sequence()]
        for needed in ("theta", "d"):
            if needed not in columns:
                raise entries["columns"].error(f"the columns must include '{needed}'")
        if len(set(columns)) != len(columns):
            raise entries["columns"].error("a column is listed twice")
    out = []
    for row in entries["rows"].sequence():
        if row.is_mapping:
            cells = row.mapping(required=("theta", "d"), optional=_COLUMNS)
        else:
            if columns is None:
                raise entries["rows"].error("rows given as lists need 'columns', e.g. "
                                            "columns: [i, theta, d, a, alpha]")
            items = row.sequence()
            if len(items) != len(columns):
                raise row.error(f"this row has {len(items)} value{'s' * (len(items) != 1)} but "
                                f"there are {len(columns)} "
                                f"columns ({', '.join(columns)})")
            cells = dict(zip(columns, items))
        out.append((row, cells))
    if not out:
        raise entries["rows"].error("the table has no rows")
    return out


def _blank(node: Located) -> bool:
    value = node.scalar()
    return value is None or (isinstance(value, str) and value.strip() in _BLANK)


def _dh_row(row: Located, cells: dict, units: Units) -> dict:
    """One row: its joint variable and type, constant offsets and the other parameters.

    The joint variable is the name in the theta cell (revolute, helical) or the d cell
    (prismatic), possibly with a constant offset: ``theta2 - pi/2``.
    """
    out = {"row": row, "variable": None, "theta_offset": 0.0, "d_offset": 0.0, "pitch": 0.0}
    for key in ("i", "name"):
        if key in cells:
            out[key] = (cells[key].integer(minimum=0) if key == "i"
                        else cells[key].name("pair name"), cells[key])
    variables = {}
    for key, kind in (("theta", "angle"), ("d", "length")):
        cell = cells[key]
        if _blank(cell):
            continue
        value = cell.scalar()
        names = set()
        if isinstance(value, str):
            body, _ = split_unit(value)
            try:
                names = free_names(body, units.parameters)
            except ExpressionError as error:
                raise cell.error(why_refused(body, error, units.parameters)) from None
        if not names:
            out[f"{key}_offset"] = quantity(cell, kind, units)
            continue
        if len(names) > 1:
            raise cell.error(f"a DH cell may hold one joint variable; found {', '.join(sorted(names))}")
        (variable,) = names
        scaled = expression(cell, kind, units, variable=variable)
        jet0, jet1 = scaled.jet(np.array([0.0])), scaled.jet(np.array([1.0]))
        slope = jet0[1][0] / scaled.factor
        if not (abs(slope - 1) < 1e-12 and abs(jet1[1][0] / scaled.factor - 1) < 1e-12
                and abs(jet0[2][0]) < 1e-12):
            raise cell.error(f"the joint variable must appear as '{variable} + offset' "
                             "(coefficient 1)")
        out[f"{key}_offset"] = float(jet0[0][0])
        variables[key] = variable
    for key in ("a", "alpha", "a_prev", "alpha_prev"):
        if key in cells and not _blank(cells[key]):
            kind = "length" if key.startswith("a_") or key == "a" else "angle"
            if key in ("alpha", "alpha_prev"):
                kind = "angle"
            out[key] = (quantity(cells[key], kind, units), cells[key])
    if len(variables) > 1:
        raise row.error("a row has one joint variable, in theta (R, H) or in d (P); found two")
    declared = None
    if "type" in cells and not _blank(cells["type"]):
        declared = PAIR_TYPES.get(cells["type"].text())
        if declared is None:
            raise cells["type"].error(f"unknown joint type '{clip(cells['type'].scalar())}'"
                                      f"{suggest(cells['type'].scalar(), tuple(PAIR_TYPES))}")
    if variables:
        (where, variable), = variables.items()
        inferred = "R" if where == "theta" else "P"
        kind = declared or inferred
        if kind in ("R", "H") and where != "theta" or kind == "P" and where != "d":
            raise cells[where].error(f"a type {kind} joint's variable belongs in "
                                     f"{'theta' if kind != 'P' else 'd'}")
        out["variable"], out["kind"] = variable, kind
        if kind == "H":
            if "pitch" not in cells or _blank(cells["pitch"]):
                raise row.error("a helical (H) joint needs a 'pitch' (length per radian)")
            out["pitch"] = quantity(cells["pitch"], "length", units)
    elif declared is not None:
        raise cells["type"].error("this row has no joint variable (a name in theta or d)")
    return out


def _check_numbering(rows, cells, zero_row):
    indices = [c["i"] for c in cells if "i" in c]
    if not indices:
        return
    if len(indices) != len(cells):
        raise rows[0][0].error("give the 'i' column in every row or in none")
    start = 1
    for expected, (value, where) in enumerate(indices, start=start):
        if value != expected:
            what = "missing" if value > expected else "out of order or repeated"
            raise where.error(f"expected row i = {expected} here, got {value}: a row is {what}")


def _pair_names(node, cells, n, loop):
    if node is not None:
        names = [c.name("pair name") for c in node.sequence(length=n)]
    else:
        names = []
        for j, row in enumerate(cells):
            if "name" in row:
                names.append(row["name"][0])
            else:
                names.append(f"{(n if loop else 0) if j == 0 else j}-{j + 1}")
    seen = {}
    for j, name in enumerate(names):
        if name in seen:
            where = node.sequence()[j] if node is not None else cells[j]["row"]
            raise where.error(f"pair name '{clip(name)}' is used twice")
        seen[name] = j
    alike = first_look_alike(names)
    if alike is not None:
        i, j = alike
        where = node.sequence()[j] if node is not None else cells[j]["row"]
        raise where.error(look_alike_message("pair name", names[i], names[j]))
    for j, row in enumerate(cells):
        if row["variable"] is None:
            raise row["row"].error("this row has no joint variable: put a name such as "
                                   f"theta{j + 1} in theta (revolute) or d{j + 1} in d (prismatic)")
    return names


# --- transforms and rotations ------------------------------------------------------------
def _transform(node: Located, units: Units) -> np.ndarray:
    entries = node.mapping(optional=("translation", "rotation"))
    p = np.zeros(3)
    if "translation" in entries:
        p = np.array([quantity(c, "length", units) for c in entries["translation"].sequence(3)])
    R = _rotation(entries["rotation"], units) if "rotation" in entries else np.eye(3)
    return from_rotation_translation(R, p)


def _rotation(node: Located, units: Units) -> np.ndarray:
    """A constant rotation: ``matrix``, ``rpy`` or ``axis`` + ``angle``."""
    entries = node.mapping(optional=("matrix", "rpy", "axis", "angle"))
    given = [k for k in ("matrix", "rpy", "axis") if k in entries]
    if len(given) != 1:
        raise node.error("give exactly one of matrix, rpy, or axis with angle")
    if "matrix" in entries:
        rows = entries["matrix"].sequence(3)
        R = np.array([[quantity(c, "number", units) for c in r.sequence(3)] for r in rows])
        deviation, det = orthonormality_error(R)
        if deviation > ROTATION_TOLERANCE or det < 0:
            raise entries["matrix"].error(
                f"not a rotation matrix: |RᵀR − I| = {deviation:.2g} (limit {ROTATION_TOLERANCE:g})"
                + (", det < 0 (a reflection)" if det < 0 else "")
                + "; give more digits or use rpy / axis-angle")
        U, _, Vt = np.linalg.svd(R)
        return U @ Vt
    if "rpy" in entries:
        roll, pitch, yaw = (quantity(c, "angle", units) for c in entries["rpy"].sequence(3))
        return rotation_from_rpy(roll, pitch, yaw)
    if "angle" not in entries:
        raise node.error("an axis rotation needs 'angle'")
    axis = np.array([quantity(c, "number", units) for c in entries["axis"].sequence(3)])
    norm = np.linalg.norm(axis)
    if norm < 1e-12:
        raise entries["axis"].error("the axis has zero length")
    return rotation_about_axis(axis / norm, quantity(entries["angle"], "angle", units))


# --- motion ------------------------------------------------------------------------------
def _motion(node: Located, linkage: Linkage, units: Units, reference=None) -> Motion:
    """``motion:``; ``reference`` (pairs form) is the configuration the file draws, the default
    branch: the motion starts in the assembly nearest to it."""
    entries = node.mapping(required=("time",), optional=("end_effector", "inputs", "branch"))
    grid = _grid(entries["time"], units)
    pose = None
    inputs = {}
    if "end_effector" in entries:
        if linkage.end_effector is None:
            what = "a closed linkage" if linkage.is_closed else "this linkage"
            raise entries["end_effector"].error(
                f"{what} has no end-effector link: in the 'pairs' form name it with a top-level "
                "'end_effector: {link: LINK, point: [x, y, z]}' (a closed 'dh' loop is driven "
                "through 'inputs')")
        pose = _pose(entries["end_effector"], units)
    if "inputs" in entries:
        for name, cell in entries["inputs"].entries():
            index = _named_pair(linkage, name, cell, "driven")
            kind = "angle" if linkage.pairs[index].is_angular else "length"
            inputs[index] = expression(cell, kind, units)
        # with an end-effector task, driven pairs complete a redundant arm's task (the count
        # is checked against the rank of the pose equations: kinacc.solve.mobility)
        if pose is None and not linkage.is_closed and len(inputs) != len(linkage.pairs):
            missing = [p.name for i, p in enumerate(linkage.pairs) if i not in inputs]
            raise entries["inputs"].error(f"forward analysis of a serial chain drives every pair; "
                                          f"missing: {', '.join(missing)}")
    if "end_effector" not in entries and "inputs" not in entries:
        raise node.error("missing key 'end_effector' or 'inputs': what moves?")
    if "branch" in entries:
        branch = _branch(entries["branch"], linkage, units)
    else:
        branch = Branch(near=dict(reference)) if reference is not None else Branch()
    lines = {f"motion.{key}": entries[key].line for key in ("inputs", "end_effector")
             if key in entries}
    return Motion(grid=grid, pose=pose, inputs=inputs, branch=branch, lines=lines)


def _grid(node: Located, units: Units) -> TimeGrid:
    entries = node.mapping(required=("start", "stop", "intervals"))
    start = quantity(entries["start"], "number", units)
    stop = quantity(entries["stop"], "number", units)
    intervals = entries["intervals"].integer(minimum=1, maximum=MAX_INTERVALS)
    for key, value in (("start", start), ("stop", stop)):
        if abs(value) > MAX_TIME:
            raise entries[key].error(f"{key} {value:g} s is beyond the limit of ±{MAX_TIME:g} s")
    if not stop > start:
        raise entries["stop"].error(f"stop ({stop:g}) must be after start ({start:g})")
    if stop - start < MIN_SPAN * max(1.0, abs(start), abs(stop)):
        raise entries["stop"].error(f"the motion lasts {stop - start:g} s, less than the "
                                    f"limit of {MIN_SPAN:g} s (relative to the instants' size)")
    return TimeGrid(start, stop, intervals)


def _pose(node: Located, units: Units) -> PoseMotion:
    """``end_effector: {position, orientation}`` (the pose), ``{position}`` (the tool point
    only) or ``{position, direction}`` (the tool point and the direction of the tool's z
    axis: a vector of expressions, normalised)."""
    entries = node.mapping(required=("position",), optional=("orientation", "direction"))
    position = tuple(expression(c, "length", units) for c in entries["position"].sequence(3))
    if "orientation" in entries and "direction" in entries:
        raise entries["direction"].error("give the tool's 'orientation' (a pose) or its "
                                         "'direction' (the spin about it free), not both")
    if "direction" in entries:
        vector = tuple(expression(c, "number", units) for c in entries["direction"].sequence(3))
        return PoseMotion(position, direction=DirectionTarget(vector))
    if "orientation" not in entries:
        return PoseMotion(position)
    orient = entries["orientation"]
    fields = orient.mapping(optional=("matrix", "rpy", "axis", "angle", "euler"))
    if "rpy" in fields or "euler" in fields:
        if "euler" in fields:
            e = fields["euler"].mapping(required=("axes", "angles"))
            axes = e["axes"].text()
            if len(axes) != 3 or any(a not in "xyz" for a in axes) or axes[0] == axes[1] or axes[1] == axes[2]:
                raise e["axes"].error("Euler axes are three of x, y, z with no two neighbours "
                                      "equal, e.g. zyz or zyx")
            angles = tuple(expression(c, "angle", units) for c in e["angles"].sequence(3))
        else:
            roll, pitch, yaw = (expression(c, "angle", units) for c in fields["rpy"].sequence(3))
            axes, angles = "zyx", (yaw, pitch, roll)
        if len(fields) != 1:
            raise orient.error("give exactly one of matrix, rpy, euler, or axis with angle")
        if all(a.expression.is_constant for a in angles):
            R = EulerOrientation(axes, angles).evaluate(np.zeros(1))[0][0]
            return PoseMotion(position, ConstantOrientation(np.array(R)))
        return PoseMotion(position, EulerOrientation(axes, angles))
    if "axis" in fields and "angle" in fields and "matrix" not in fields:
        angle = expression(fields["angle"], "angle", units)
        if not angle.expression.is_constant:
            axis = np.array([quantity(c, "number", units) for c in fields["axis"].sequence(3)])
            norm = np.linalg.norm(axis)
            if norm < 1e-12:
                raise fields["axis"].error("the axis has zero length")
            return PoseMotion(position, AxisAngleOrientation(axis / norm, angle))
    return PoseMotion(position, ConstantOrientation(_rotation(orient, units)))


def _named_pair(linkage: Linkage, name: str, cell: Located, what: str) -> int:
    """The index of the one-freedom pair ``name`` names, as the report lists the pairs: a
    pair, or a C joint's ``C.rotation`` / ``C.slide``. An S or U joint cannot be ``what``
    (driven, given a value): its rotation has several freedoms."""
    rows = {row[0]: row for row in linkage.rows}
    row = rows.get(name)
    if row is None:
        listed = [r[0] for r in linkage.rows]
        raise cell.error(f"no pair named '{clip(name)}'{suggest(name, listed)}")
    _, kind, comps, joint = row
    if joint is not None and joint.kind in ("S", "U"):
        full = {"S": "spherical (S)", "U": "universal (U)"}[joint.kind]
        raise cell.error(f"'{name}' is a {full} pair: its rotation has {len(comps)} freedoms, "
                         f"so it cannot be {what}; drive a one-freedom pair, or prescribe a "
                         "link's motion with 'end_effector'")
    return comps[0]


def _branch(node: Located, linkage: Linkage, units: Units) -> Branch:
    """``branch: {near: …}``, ``{index: N}`` or ``{name: …}`` (exactly one)."""
    entries = node.mapping(optional=("near", "index", "name"))
    if len(entries) != 1:
        raise node.error("say which branch to follow with exactly one of near: [values], "
                         "index: N or name: NAME (see 'kinacc branches')")
    if "index" in entries:
        return Branch(index=entries["index"].integer(minimum=0))
    if "name" in entries:
        return Branch(name=entries["name"].text())
    near = {}
    cell = entries["near"]
    if cell.is_sequence:
        items = cell.sequence()
        if linkage.joints:
            raise cell.error("with S, U or C pairs give 'near' by name, e.g. near: {"
                             f"{linkage.rows[0][0]}: 0}}: a list would need a value per component")
        if len(items) != len(linkage.pairs):
            raise cell.error(f"expected {len(linkage.pairs)} values, one per pair "
                             f"({', '.join(linkage.pair_names)}); got {len(items)}")
        pairs = list(zip(range(len(items)), items))
    else:
        pairs = []
        for name, item in cell.entries():
            pairs.append((_named_pair(linkage, name, item, "given a value"), item))
    for index, item in pairs:
        kind = "angle" if linkage.pairs[index].is_angular else "length"
        near[index] = quantity(item, kind, units)
    return Branch(near=near)
