"""Reading YAML with locations: every value knows its file, line and dotted key.

The loader validates a document through :class:`Located` wrappers; each validator returns the
cleaned value or raises :class:`~kinacc.core.errors.InputError` naming the file, the line, the key and
what was received (pytransform3d's ``check_*`` habit, plus the place in the file).

Resource bounds, each checked before the work it limits:

* files above :data:`MAX_FILE_BYTES` are refused before they are read;
* the composer stops at :data:`MAX_NODES` distinct nodes and :data:`MAX_NESTING` levels, so a
  file under the size limit cannot make the (pure-Python, ~50,000 nodes/s) parser run long;
* walking the document counts every node reached, with aliases expanded, against the same
  :data:`MAX_NODES`, so an alias bomb ("billion laughs") cannot expand. (The loader only walks
  what its schema asks for, so in practice a bomb fails at its first unexpected list.)

Only plain YAML is accepted: scalars tagged ``str``, ``int``, ``float``, ``bool`` or ``null``
(dates and binary are refused with a hint), mappings and lists; no merge keys (``<<``), no
other tags. Text values may not hold control characters (but newlines and tabs) or lone
surrogates, and names not even those.
"""

from __future__ import annotations

import math
import os

import yaml

from ..core.errors import InputError

#: Largest linkage file read, in bytes. The shipped files are ~1.5 kB; at this limit the
#: pure-Python YAML scanner (~1 MB/s) still answers in about a quarter of a second.
MAX_FILE_BYTES = 256 * 1024
#: Largest number of YAML nodes composed, and of nodes reached while walking (aliases
#: expanded). A linkage of 100 pairs needs ~2,000; 20,000 take the composer ~0.4 s.
MAX_NODES = 20_000
#: Deepest nesting of YAML lists and mappings (a linkage file needs 6).
MAX_NESTING = 50

_LARGEST = 1.7976931348623157e308  # the largest double: whole numbers beyond it have no float

_PLAIN_TAGS = {"tag:yaml.org,2002:" + name for name in ("str", "int", "float", "bool", "null")}
_MAP_TAG, _SEQ_TAG = "tag:yaml.org,2002:map", "tag:yaml.org,2002:seq"
_TIMESTAMP_TAG, _MERGE_TAG = "tag:yaml.org,2002:timestamp", "tag:yaml.org,2002:merge"


class _Limit(Exception):
    """A resource bound was hit while composing (carries the message and the mark)."""

    def __init__(self, message, mark):
        super().__init__(message)
        self.mark = mark


class _BoundedLoader(yaml.SafeLoader):
    """The safe loader with :data:`MAX_NODES` and :data:`MAX_NESTING` enforced while composing."""

    def __init__(self, stream):
        super().__init__(stream)
        self._composed = 0
        self._depth = 0

    def compose_node(self, parent, index):
        self._composed += 1
        if self._composed > MAX_NODES:
            raise _Limit(f"the document has more than {MAX_NODES} YAML nodes",
                         self.peek_event().start_mark)
        self._depth += 1
        try:
            if self._depth > MAX_NESTING:
                raise _Limit(f"YAML nesting is deeper than {MAX_NESTING} levels",
                             self.peek_event().start_mark)
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1


def read_document(path: str) -> "Located":
    """Parse the YAML file at ``path`` into a :class:`Located` root.

    Raises
    ------
    InputError
        Missing file, a directory, too large, not UTF-8 text, YAML syntax error (with line and
        column), or an empty document.
    """
    shown = str(path)
    raw = read_bounded(path, MAX_FILE_BYTES, "a linkage file")
    if raw.startswith((b"\xff\xfe", b"\xfe\xff")):
        raise InputError("is UTF-16 text; save it as UTF-8", file=shown)
    if b"\0" in raw:
        raise InputError("is a binary file, not a YAML linkage file", file=shown)
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as error:
        line = raw[: error.start].count(b"\n") + 1
        column = error.start - (raw.rfind(b"\n", 0, error.start) + 1) + 1
        raise InputError(f"is not UTF-8 text (byte 0x{raw[error.start]:02x} at column {column}); "
                         "save it as UTF-8", file=shown, line=line) from None
    return parse_document(text, shown)


def open_bounded(path, limit: int, what: str):
    """The file at ``path`` opened for reading bytes, without ever blocking in ``open``.

    A regular file larger than ``limit`` is refused before it is opened. A named pipe (or
    process substitution, ``<(…)``) is opened with ``O_NONBLOCK`` — so that a pipe nobody
    writes to reads as empty instead of blocking forever — then set blocking again; devices
    (``/dev/zero``, a terminal) and sockets are refused by their type before anything is read.
    ``what`` names the expected content in messages ("a CSV file"). The caller bounds what it
    reads (:func:`read_bounded`).

    Raises
    ------
    InputError
        No such file, a directory, a device or socket, too large, or unreadable.
    """
    import stat

    shown = str(path)
    try:
        info = os.stat(path)
    except FileNotFoundError:
        raise InputError("no such file", file=shown) from None
    except OSError as error:
        raise InputError(f"cannot read: {error.strerror or error}", file=shown) from None
    mode = info.st_mode
    if stat.S_ISDIR(mode):
        raise InputError(f"is a directory, not {what}", file=shown)
    if not (stat.S_ISREG(mode) or stat.S_ISFIFO(mode)):
        kind = "a device" if stat.S_ISCHR(mode) or stat.S_ISBLK(mode) else "not a regular file"
        raise InputError(f"is {kind}, not {what}; give a file", file=shown)
    if stat.S_ISREG(mode) and info.st_size > limit:
        raise InputError(f"file is too large ({info.st_size} bytes; the limit is {limit})",
                         file=shown)
    try:
        descriptor = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except OSError as error:
        raise InputError(f"cannot read: {error.strerror or error}", file=shown) from None
    if hasattr(os, "set_blocking"):
        os.set_blocking(descriptor, True)   # a writer exists or the read sees end-of-file
    return os.fdopen(descriptor, "rb")


def read_bounded(path, limit: int, what: str) -> bytes:
    """The bytes of the file at ``path``, at most ``limit`` of them, opened by
    :func:`open_bounded` (never blocking in ``open``; devices refused).

    Raises
    ------
    InputError
        As :func:`open_bounded`, or more than ``limit`` bytes.
    """
    shown = str(path)
    with open_bounded(path, limit, what) as handle:
        try:
            raw = handle.read(limit + 1)
        except OSError as error:
            raise InputError(f"cannot read: {error.strerror or error}", file=shown) from None
    if len(raw) > limit:
        raise InputError(f"file is too large (more than {limit} bytes)", file=shown)
    return raw


def parse_document(text: str, file: str = "<string>") -> "Located":
    """Parse YAML ``text``; ``file`` names it in messages.

    Raises
    ------
    InputError
        YAML syntax error (with line and column), a resource bound exceeded, or an empty
        document.
    """
    try:
        node = yaml.compose(text, Loader=_BoundedLoader)
    except _Limit as error:
        raise InputError(f"column {error.mark.column + 1}: {error}", file=file,
                         line=error.mark.line + 1) from None
    except yaml.reader.ReaderError as error:
        line = text[: error.position].count("\n") + 1
        column = error.position - (text.rfind("\n", 0, error.position) + 1) + 1
        what = (f"U+{error.character:04X}" if isinstance(error.character, int)
                else repr(error.character))
        raise InputError(f"character {what} at column {column} is not allowed in YAML "
                         f"({error.reason})", file=file, line=line) from None
    except yaml.MarkedYAMLError as error:
        mark = error.problem_mark or error.context_mark
        line = mark.line + 1 if mark else None
        column = f", column {mark.column + 1}" if mark else ""
        problem = error.problem or error.context or "invalid YAML"
        if "another document" in problem:
            problem = "a linkage file is one YAML document; this is the start of a second ('---')"
        elif "found '-'" in problem:
            problem += " (in a [ ] list a blank '-' must touch the ',' or ']' after it; or write ~)"
        elif (error.context and error.context_mark and error.problem_mark
              and error.context_mark.line != error.problem_mark.line):
            start = error.context_mark
            problem += (f" ({error.context} that starts at line {start.line + 1}, "
                        f"column {start.column + 1})")
        raise InputError(f"YAML syntax error{column}: {problem}", file=file, line=line) from None
    except yaml.YAMLError as error:
        first = str(error).splitlines()[0] if str(error) else "invalid YAML"
        raise InputError(f"YAML error: {first}", file=file) from None
    except RecursionError:  # pragma: no cover - MAX_NESTING stops well before the stack does
        raise InputError("YAML nesting is too deep", file=file) from None
    if node is None:
        raise InputError("the file is empty", file=file)
    return Located(node, (), file, _Budget())


def rewalk(root: Located) -> Located:
    """The document of ``root`` again, with a new node budget: to build it once more (a sweep
    builds one parsed file once per variant, :mod:`kinacc.derive.sweep`)."""
    return Located(root.node, root.path, root.file, _Budget())


class _Budget:
    """Per document: nodes reached so far, and a constructor for its scalars (its cache of
    constructed values lives and dies with the document)."""

    def __init__(self):
        self.nodes = 0
        self.constructor = yaml.constructor.SafeConstructor()


def _type_name(value, raw: str | None = None) -> str:
    """``value`` described for a message; ``raw`` is the scalar as written in the file."""
    if isinstance(value, bool):
        said = f"the boolean {str(value).lower()}"
        if raw is not None and raw.lower() not in ("true", "false"):
            said += f" (YAML reads '{raw}' as {str(value).lower()})"
        return said
    if value is None:
        return "nothing (null)"
    if isinstance(value, str):
        return f"the text '{value}'" if len(value) < 40 else "a text"
    if isinstance(value, (int, float)):
        return f"the number {value}"
    return type(value).__name__


class Located:
    """A YAML node with its place: file, line and dotted key path."""

    def __init__(self, node, path: tuple, file: str, budget: _Budget):
        budget.nodes += 1
        if budget.nodes > MAX_NODES:
            raise InputError(f"the document expands to more than {MAX_NODES} nodes (an alias "
                             "bomb?)", file=file, line=node.start_mark.line + 1)
        self.node = node
        self.path = path
        self.file = file
        self._budget = budget

    # --- where --------------------------------------------------------------------------
    @property
    def line(self) -> int:
        return self.node.start_mark.line + 1

    @property
    def key(self) -> str:
        out = ""
        for part in self.path:
            part = part if isinstance(part, int) else clip(str(part))
            out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
        return out

    def error(self, message: str) -> InputError:
        return InputError(message, file=self.file, line=self.line, key=self.key or None)

    def _child(self, node, part) -> "Located":
        return Located(node, self.path + (part,), self.file, self._budget)

    # --- shapes -------------------------------------------------------------------------
    @property
    def is_mapping(self) -> bool:
        return isinstance(self.node, yaml.MappingNode)

    @property
    def is_sequence(self) -> bool:
        return isinstance(self.node, yaml.SequenceNode)

    def mapping(self, required=(), optional=()) -> dict:
        """The entries of a mapping, by key, checking for unknown, missing and repeated keys.

        Returns
        -------
        dict of str → Located
        """
        allowed = tuple(dict.fromkeys(tuple(required) + tuple(optional)))
        if not self.is_mapping:
            raise self.error(f"expected a mapping with keys {', '.join(allowed)}; "
                             f"got {self._describe()}")
        self._check_tag(_MAP_TAG)
        out = {}
        for key_node, value_node in self.node.value:
            key = str(self._key(key_node))
            here = self._child(value_node, key)
            if key in out or (allowed and key not in allowed):
                problem = ("this key is repeated" if key in out
                           else f"unknown key '{clip(key)}'{suggest(key, allowed)}")
                # at the key's line (an explicit '? key' stands above its value)
                raise InputError(problem, file=self.file, line=key_node.start_mark.line + 1,
                                 key=here.key)
            out[key] = here
        missing = [k for k in required if k not in out]
        if missing:
            raise self.error(f"missing key '{missing[0]}'")
        return out

    def entries(self) -> list:
        """The (key, value) entries of a mapping whose keys are free (e.g. pair names)."""
        if not self.is_mapping:
            raise self.error(f"expected a mapping; got {self._describe()}")
        self._check_tag(_MAP_TAG)
        out = []
        seen = set()
        for key_node, value_node in self.node.value:
            key = str(self._key(key_node))
            here = self._child(value_node, key)
            if key in seen:
                raise here.error("this key is repeated")
            seen.add(key)
            out.append((key, here))
        return out

    def sequence(self, length: int | None = None) -> list:
        """The items of a sequence (exactly ``length`` of them if given)."""
        if not self.is_sequence:
            raise self.error(f"expected a list; got {self._describe()}")
        self._check_tag(_SEQ_TAG)
        items = [self._child(n, i) for i, n in enumerate(self.node.value)]
        if length is not None and len(items) != length:
            raise self.error(f"expected a list of {length} items; got {len(items)}")
        return items

    def scalar(self):
        """The plain value of a scalar node (str, int, float, bool or None)."""
        if not isinstance(self.node, yaml.ScalarNode):
            self._check_tag(_MAP_TAG if self.is_mapping else _SEQ_TAG)
            raise self.error(f"expected a single value; got {self._describe()}")
        tag = self.node.tag
        if tag == _TIMESTAMP_TAG:
            raise self.error(f"YAML reads '{self.node.value}' as a date; put it in quotes if it "
                             "is text, or write a number")
        if tag == _MERGE_TAG:
            raise self.error("YAML merge keys ('<<') are not supported; write the keys out")
        if tag not in _PLAIN_TAGS:
            raise self.error(f"the YAML tag '{tag.replace('tag:yaml.org,2002:', '!!')}' is not "
                             "supported; write a plain value")
        try:
            value = self._budget.constructor.construct_object(self.node, deep=True)
        except (yaml.YAMLError, ValueError, OverflowError) as error:
            if tag.endswith(":int"):  # beyond Python's 4,300-digit conversion limit
                raise self.error(f"the number {self.node.value[:12]}… is too large") from None
            problem = getattr(error, "problem", None) or str(error).splitlines()[0]
            raise self.error(f"unreadable value: {problem}") from None
        if isinstance(value, int) and not isinstance(value, bool) and abs(value) > _LARGEST:
            shown = self.node.value if len(self.node.value) <= 12 else self.node.value[:12] + "…"
            raise self.error(f"the number {shown} is too large (beyond {_LARGEST:.3g})")
        if isinstance(value, str) and not value.isprintable():  # Cc and Cs are not printable
            import unicodedata  # only here: most files have no such character (start-up time)

            bad = next((ch for ch in value if unicodedata.category(ch) in ("Cc", "Cs")
                        and ch not in "\n\t"), None)
            if bad is not None:
                raise self.error(f"the text holds the character U+{ord(bad):04X}, which is not "
                                 "printable; remove it")
        return value

    def text(self, choices=None) -> str:
        """A string (optionally one of ``choices``), on one line, without tabs."""
        value = self.scalar()
        if isinstance(value, bool) or value is None or isinstance(value, (list, dict)):
            raise self.error(f"expected a name; got {_type_name(value, self.raw)}")
        value = str(value)
        if "\n" in value or "\t" in value:
            raise self.error("a name must be on one line, without tabs")
        if choices is not None and value not in choices:
            raise self.error(f"'{clip(value)}' is not one of {', '.join(choices)}"
                             f"{suggest(value, choices, listing=False)}")
        return value

    def name(self, what: str = "name") -> str:
        """A pair or link name: the scalar's text as written (``010`` is ``'010'``, not 8),
        checked against the character set of :mod:`kinacc.input.names`."""
        from .names import name_problem

        if not isinstance(self.node, yaml.ScalarNode):
            raise self.error(f"expected a {what}; got {self._describe()}")
        value = self.scalar()  # tags, control characters
        if value is None:
            raise self.error(f"expected a {what}; got nothing (null)")
        text = self.node.value
        problem = name_problem(text)
        if problem is not None:
            raise self.error(f"{what} '{clip(text)}': {problem}")
        return text

    def integer(self, minimum: int | None = None, maximum: int | None = None) -> int:
        """A whole number. A quoted one (``"12"``) is text, not a number, and is refused."""
        value = self.scalar()
        if isinstance(value, bool) or not isinstance(value, int):
            if isinstance(value, float) and value.is_integer():
                value = int(value)
            else:
                hint = ""
                if isinstance(value, str) and value.strip().lstrip("+-").isdigit():
                    hint = " (write the number without quotes)"
                raise self.error(f"expected a whole number; got {_type_name(value, self.raw)}{hint}")
        if minimum is not None and value < minimum:
            raise self.error(f"must be at least {minimum}; got {value}")
        if maximum is not None and value > maximum:
            raise self.error(f"must be at most {maximum}; got {value}")
        return value

    @property
    def raw(self) -> str | None:
        """The scalar as written in the file (None for a list or mapping)."""
        return self.node.value if isinstance(self.node, yaml.ScalarNode) else None

    def _describe(self) -> str:
        if self.is_mapping:
            return "a mapping"
        if self.is_sequence:
            return "a list"
        return _type_name(self.scalar(), self.raw)

    def _check_tag(self, expected: str) -> None:
        if self.node.tag != expected:
            raise self.error(f"the YAML tag '{self.node.tag.replace('tag:yaml.org,2002:', '!!')}' "
                             "is not supported; write a plain mapping or list")

    def _key(self, key_node):
        """A mapping key: a name or a whole number, as written."""
        where = Located(key_node, self.path, self.file, self._budget)
        if not isinstance(key_node, yaml.ScalarNode):
            raise where.error("a key must be a name; got a list or mapping (a stray '?' or "
                              "'[' before a key?)")
        key = where.scalar()
        if key is None or not isinstance(key, (str, int, float, bool)):
            raise where.error(f"a key must be a name; got {_type_name(key, key_node.value)}")
        return key_node.value  # as written: the key 010 names the pair '010', not 8


def finite(value: float, where: Located) -> float:
    """``value`` if finite, else an input error at ``where``."""
    if not math.isfinite(value):
        raise where.error(f"expected a finite number; got {value}")
    return value


def clip(text: str, limit: int = 40) -> str:
    """``text`` for a message: at most ``limit`` characters, cut with an ellipsis, so that a
    key or name of a megabyte read from a file cannot flood the terminal."""
    text = str(text)
    return text if len(text) <= limit else text[:limit] + "…"


def some(items, limit: int = 8) -> str:
    """``'a', 'b', 'c'`` — at most ``limit`` of ``items`` quoted, then how many more."""
    items = [f"'{clip(item)}'" for item in items]
    if len(items) <= limit:
        return ", ".join(items)
    return ", ".join(items[:limit]) + f" and {len(items) - limit} more"


def suggest(word: str, choices, listing: bool = True) -> str:
    """``" (did you mean 'x'?)"`` for a close match among ``choices``, else the list of
    ``choices`` (or ``""`` if not ``listing``, when the message lists them already)."""
    import difflib
    match = difflib.get_close_matches(str(word), [str(c) for c in choices], n=1, cutoff=0.6)
    if match:
        return f" (did you mean '{match[0]}'?)"
    return f" (expected one of: {', '.join(map(str, choices))})" if listing else ""
