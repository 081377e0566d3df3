"""The shipped example linkages (``linkages/*.yaml``) and how a NAME|FILE argument resolves.

A name is a file stem (``fanuc-200ib``) or one of the short :data:`ALIASES`; anything that
names an existing path, or ends in ``.yaml``/``.yml``, is a file.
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


def example(name: str) -> str:
    """The file of the shipped example ``name`` (a file stem or an alias; not a path).

    Raises
    ------
    InputError
        Not a shipped example's name (the message lists the near ones).
    """
    stem = ALIASES.get(name, name)
    candidate = os.path.join(_folder(), stem + ".yaml")
    if stem and os.sep not in stem and os.path.isfile(candidate):
        return candidate
    names = sorted(set(shipped()) | set(ALIASES))
    raise InputError(f"'{name}' is not a shipped example{suggest(name, names)}; "
                     "run 'kinacc examples' for the list")


def describe(stem: str, path) -> str:
    """``stem (alias): description`` of a shipped example, as ``kinacc examples`` lists it."""
    from .source import read_document

    aliases = {s: alias for alias, s in ALIASES.items()}
    description = ""
    try:
        root = read_document(str(path)).mapping()
        if "description" in root:
            description = str(root["description"].scalar())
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
    stem = ALIASES.get(argument, argument)
    candidate = os.path.join(_folder(), stem + ".yaml")
    if stem and os.path.exists(candidate):  # a shipped example (the common case, no listing)
        return candidate
    examples = shipped()
    names = sorted(set(examples) | set(ALIASES))
    raise InputError(f"'{argument}' is neither a file nor a shipped example{suggest(argument, names)}; "
                     "run 'kinacc examples' for the list")
