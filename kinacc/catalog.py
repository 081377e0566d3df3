"""The shipped example linkages (``linkages/*.yaml``) and how a NAME|FILE argument resolves.

A name is a file stem (``fanuc-200ib``) or one of the short :data:`ALIASES`; anything that
names an existing path, or ends in ``.yaml``/``.yml``, is a file.
"""

from __future__ import annotations

import os

from .errors import InputError
from .source import suggest

#: Short names for the reference examples (``cli.md``).
ALIASES = {"fanuc": "fanuc-200ib", "four-bar": "spherical-four-bar", "puma": "puma560"}


def _folder() -> str:
    """:func:`linkage_dir` as a string (os.path only: resolving a name needs no pathlib)."""
    here = os.path.dirname(__file__)
    installed = os.path.join(here, "linkages")
    if os.path.isdir(installed):
        return installed
    return os.path.join(os.path.dirname(here), "linkages")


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
