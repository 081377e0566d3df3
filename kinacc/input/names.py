"""Names of pairs and links: the text as written, from a documented character set, and no two
that look alike.

A name is what the file says, character for character: YAML 1.1 would read ``0x1F``, ``012``,
``1_000``, ``1:30`` and ``.inf`` as the numbers 31, 10, 1000, 90 and ∞, and ``010`` and ``8``
as the same link; the loader takes the scalar's text instead (:meth:`Located.name`).

The character set (:data:`NAME_CHARACTERS`) keeps a name safe wherever it is written: it holds
no rich markup (``[``, ``]``), no TeX (``$``, ``\\``), no separator of kinacc's own syntax
(``,`` ``=`` ``+`` in ``--points`` and ``--column``), no spreadsheet formula start (a name may
not begin with ``-``; ``=``, ``+``, ``@`` are not in the set at all), no space, control,
invisible or bidirectional character. Within one linkage, two names that differ only by case,
by Unicode compatibility forms (``ﬁ`` and ``fi``) or that are not in NFC are refused: they
would read as one.
"""

from __future__ import annotations

import string

#: Longest pair or link name, in characters.
MAX_NAME = 64
#: Punctuation a name may hold besides letters, combining marks and digits.
PUNCTUATION = "_-.'/:"
#: The character set, as documented (``docs/format.md``).
NAME_CHARACTERS = ("letters, digits and " + " ".join(PUNCTUATION)
                   + f" (not first: -), at most {MAX_NAME} characters")
#: Longest linkage name (the title of tables and figures).
MAX_TITLE = 200

_ASCII_NAME = frozenset(string.ascii_letters + string.digits + PUNCTUATION)
# (unicodedata is imported only for names beyond ASCII: a JSON or CSV run of an ASCII file
# never loads it; see tests/test_startup.py)


def name_problem(text: str) -> str | None:
    """Why ``text`` is not a valid pair or link name, or None if it is."""
    if not text:
        return "the name is empty"
    if len(text) > MAX_NAME:
        return f"the name has {len(text)} characters; the limit is {MAX_NAME}"
    if text.isascii() and _ASCII_NAME.issuperset(text):
        return f"a name may not start with '-' ({NAME_CHARACTERS})" if text[0] == "-" else None
    import unicodedata

    for ch in text:
        category = unicodedata.category(ch)
        if category[0] in "LMN" or ch in PUNCTUATION:
            continue
        if ch.isspace():
            where = "ends with" if text.rstrip() != text else ("starts with" if text.lstrip()
                                                               != text else "holds")
            return f"the name {where} a space; names are one word ({NAME_CHARACTERS})"
        if category in ("Cf", "Cc", "Cs", "Co", "Cn"):
            return (f"the name holds the invisible or control character U+{ord(ch):04X}; "
                    "retype it")
        return (f"the character '{ch}' is not allowed in a name ({NAME_CHARACTERS})")
    if text[0] == "-":
        return f"a name may not start with '-' ({NAME_CHARACTERS})"
    if unicodedata.normalize("NFC", text) != text:
        return "the name is not in Unicode NFC form (a decomposed accent?); retype it"
    return None


def look_alike_key(text: str) -> str:
    """Names with the same key read as one (case, compatibility forms)."""
    if text.isascii():
        return text.lower()
    import unicodedata

    return unicodedata.normalize("NFKC", text).casefold()


def title_problem(text: str) -> str | None:
    """Why ``text`` is not a valid linkage name (any printable text on one line), or None."""
    if not text.strip():
        return "the name is empty"
    if len(text) > MAX_TITLE:
        return f"the name has {len(text)} characters; the limit is {MAX_TITLE}"
    if text.isascii() and text.isprintable():
        return None
    import unicodedata

    for ch in text:
        if unicodedata.category(ch) in ("Cf", "Cc", "Cs", "Co", "Cn", "Zl", "Zp"):
            return (f"the name holds the invisible or control character U+{ord(ch):04X}; "
                    "retype it")
    return None


def first_look_alike(names):
    """The first ``(i, j)``, ``i < j``, of two different names that read as one, or None."""
    seen = {}
    for j, name in enumerate(names):
        key = look_alike_key(name)
        if key in seen and names[seen[key]] != name:
            return seen[key], j
        seen.setdefault(key, j)
    return None


def look_alike_message(what: str, a: str, b: str) -> str:
    return (f"{what} '{b}' looks like {what} '{a}' (they differ only by case or by Unicode "
            "form); give names that read differently")
