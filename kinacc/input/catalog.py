"""The shipped example linkages (``linkages/*.yaml``) and how a NAME|FILE argument resolves.

A name is a file stem (``fanuc-200ib``) or one of the short :data:`ALIASES`; anything that
names an existing path, or ends in ``.yaml``/``.yml``, is a file. A URDF robot description
(``.urdf``, ``.xml``) comes with ``--motion``, the linkage file of its motion
(:func:`motion_source`).
"""

from __future__ import annotations

import os

from ..core.errors import InputError
from .source import suggest

#: Short names for the reference examples (``cli.md``).
ALIASES = {"fanuc": "fanuc-200ib", "four-bar": "spherical-four-bar", "puma": "puma560"}


def _folder() -> str:
    """:func:`linkage_dir` as a string (os.path only: resolving a name needs no pathlib)."""
    package = os.path.dirname(os.path.dirname(__file__))  # kinacc/, above kinacc/input/
    installed = os.path.join(package, "linkages")
    if os.path.isdir(installed):
        return installed
    return os.path.join(os.path.dirname(package), "linkages")


def linkage_dir():
    """Folder of the shipped linkages (a :class:`pathlib.Path`): in the installed package, or
    beside it in a checkout."""
    from pathlib import Path

    return Path(_folder())


def shipped() -> dict:
    """Stem → path of every shipped linkage file, sorted by stem."""
    folder = linkage_dir()
    if not folder.is_dir():
        return {}
    return {p.stem: p for p in sorted(folder.glob("*.yaml"))}


def _shipped_file(name: str) -> str | None:
    """The file of the shipped example ``name`` (a file stem or an alias), or None; a direct
    look-up, no listing of the folder (the common case)."""
    stem = ALIASES.get(name, name)
    candidate = os.path.join(_folder(), stem + ".yaml")
    if stem and os.sep not in stem and os.path.isfile(candidate):
        return candidate
    return None


def _not_shipped(name: str, what: str) -> InputError:
    """``'name' is WHAT (did you mean …?); run 'kinacc examples' for the list``."""
    names = sorted(set(shipped()) | set(ALIASES))
    return InputError(f"'{name}' is {what}{suggest(name, names)}; "
                      "run 'kinacc examples' for the list")


def example(name: str) -> str:
    """The file of the shipped example ``name`` (a file stem or an alias; not a path).

    Raises
    ------
    InputError
        Not a shipped example's name (the message lists the near ones).
    """
    path = _shipped_file(name)
    if path is None:
        raise _not_shipped(name, "not a shipped example")
    return path


def describe(path) -> str:
    """``stem (alias): description`` of a shipped example's file, as ``kinacc examples`` lists
    it."""
    from .source import read_document

    stem = os.path.splitext(os.path.basename(str(path)))[0]
    aliases = {s: alias for alias, s in ALIASES.items()}
    description = ""
    try:
        root = read_document(str(path)).mapping()
        if "description" in root:
            description = str(root["description"].scalar())
        elif "name" in root:  # a file of one's own: its name, at least
            description = str(root["name"].scalar())
    except Exception:  # a broken shipped file must not hide the others
        description = "(unreadable)"
    alias = f" ({aliases[stem]})" if stem in aliases else ""
    return f"{stem}{alias}: {description}"


def resolve(argument: str) -> str:
    """The file a NAME|FILE argument stands for.

    Raises
    ------
    InputError
        Neither an existing file nor a shipped example's name.
    """
    if os.path.exists(argument) or argument.endswith((".yaml", ".yml")) or os.sep in argument:
        return argument
    path = _shipped_file(argument)
    if path is None:
        raise _not_shipped(argument, "neither a file nor a shipped example")
    return path


def is_urdf(path: str) -> bool:
    """True for a robot description (a ``.urdf`` or ``.xml`` file) rather than a linkage file."""
    return str(path).lower().endswith((".urdf", ".xml"))


def linkage_file(source: str, command: str) -> str:
    """:func:`resolve`, for a command that reads a linkage file's own ``parameters:``
    (``describe``, ``sweep``): a URDF has none, and is refused with the way to give one."""
    path = resolve(source)
    if is_urdf(path):
        raise InputError(f"kinacc {command} reads a linkage file, and a URDF has no parameters "
                         f"of its own: write a linkage file with 'model: {{urdf: "
                         f"{os.path.basename(path)}}}' and its motion (docs/urdf.md), and give "
                         "that", file=path)
    return path


def motion_source(source: str, motion: str | None):
    """``(linkage file, urdf)`` for a command's NAME|FILE and ``--motion``: the file itself and
    None, or the ``--motion`` file and the URDF it moves.

    Raises
    ------
    InputError
        A URDF without ``--motion``, or ``--motion`` with a linkage file (which has its own).
    """
    if is_urdf(source):
        if motion is None:
            raise InputError("a URDF describes the robot, not its motion: give the motion with "
                             "--motion FILE (see docs/urdf.md)", file=str(source))
        return motion, source
    if motion is not None:
        raise InputError(f"--motion goes with a URDF robot description (.urdf); {source} is a "
                         "linkage file with its own motion")
    return source, None
