"""JSON and CSV output, the contract of ``cli.md`` (what scripts and graders rely on).

Numbers are SI-with-radians: angles in rad whatever the file's unit, lengths in the file's
length unit. Keys beyond the contract may be added; the contract's keys keep their meaning.

The writers stream: :func:`write_json` and :func:`write_csv` take consecutive pieces of one
analysis (:func:`kinacc.analysis.analyse_chunks`) and write sample after sample, so no
whole-document string is ever built; :func:`to_json` and :func:`to_csv` give the same text for
one :class:`Result`. JSON is written one sample per line, each line the text ``json.dumps`` gives
for that sample's dict (:func:`_samples`), but filled into a per-linkage template
(:func:`_sample_blocks`): building ~30 dicts per sample and walking them in the encoder cost more
than the analysis of a 360-sample motion. An indented document would need json's pure-Python
encoder, slower still.
"""

from __future__ import annotations

import io

import numpy as np

try:  # the string escaper of json.dumps, without importing the json package (~1.3 ms)
    from _json import encode_basestring_ascii as _quote
except ImportError:  # pragma: no cover - a Python without json's C accelerator
    from json.encoder import encode_basestring_ascii as _quote

from ..analysis import Result

CSV_COLUMNS = ("t", "joint", "type", "position", "velocity", "acceleration", "adams_magnitude",
               "adams_x", "adams_y", "adams_z", "difference_magnitude")
#: Columns ``compare`` adds after :data:`CSV_COLUMNS`: the reason code's name and its text
#: (:mod:`kinacc.derive.verdict`).
VERDICT_COLUMNS = ("verdict", "reason")


def _header(linkage) -> dict:
    return {"linkage": linkage.name,
            "units": {"length": linkage.length_unit, "angle": "rad", "time": "s"}}


def _samples(result: Result, points=(), comparison=None, links=False):
    """The JSON ``samples`` entries of ``result``, one dict at a time.

    ``points`` (:class:`kinacc.derive.points.PointSpec`, from ``solve --points``) add a ``points``
    list to each sample: name, link, and position, velocity, acceleration in the ground frame.
    ``comparison`` (``compare``) adds each joint's ``verdict`` (:func:`_verdict_entry`).
    ``links`` (``solve --links``) adds a ``links`` list: per link its absolute
    ``angular_velocity``, ``angular_acceleration`` and its frame origin's ``origin``
    position, velocity and acceleration (:mod:`kinacc.derive.links`).
    """
    motions = _point_motions(result, points)
    states = _link_motions(result, links)
    # whole arrays to Python floats at once (tolist), then plain dict building
    q, qd, qdd = result.q.tolist(), result.qd.tolist(), result.qdd.tolist()
    axes, adams, difference = result.axes.tolist(), result.adams.tolist(), result.difference.tolist()
    magnitude = result.adams_magnitude.tolist()
    difference_magnitude = np.linalg.norm(result.difference, axis=-1).tolist()
    condition = result.condition.tolist()
    pairs = result.linkage.pairs
    names = [(pair.name, pair.kind) for pair in pairs]
    motions_of = getattr(result, "motions", {})
    vectors = [(j, motions_of[pair.name]) for j, pair in enumerate(pairs) if pair.name in motions_of]
    for k, t in enumerate(result.t.tolist()):
        joints = [{
            "name": name,
            "type": kind,
            "position": q[k][j],
            "velocity": qd[k][j],
            "acceleration": qdd[k][j],
            "axis": axes[k][j],
            "adams_style": {"vector": adams[k][j], "magnitude": magnitude[k][j]},
            "difference": {"vector": difference[k][j], "magnitude": difference_magnitude[k][j]},
        } for j, (name, kind) in enumerate(names)]
        for j, motion in vectors:
            joints[j].update(_joint_vectors(motion, k, result))
        if comparison is not None:
            for j, joint in enumerate(joints):
                joint["verdict"] = _verdict_entry(comparison, k, j, pairs[j])
        sample = {"t": t, "joints": joints, "condition_number": condition[k]}
        if motions:
            sample["points"] = [{"name": m.spec.name, "link": m.spec.link,
                                 "position": m.position[k].tolist(),
                                 "velocity": m.velocity[k].tolist(),
                                 "acceleration": m.acceleration[k].tolist()}
                                for m in motions]
        if states:
            sample["links"] = [{"name": m.link,
                                "angular_velocity": m.angular_velocity[k].tolist(),
                                "angular_acceleration": m.angular_acceleration[k].tolist(),
                                "origin": {"position": m.origin.position[k].tolist(),
                                           "velocity": m.origin.velocity[k].tolist(),
                                           "acceleration": m.origin.acceleration[k].tolist()}}
                               for m in states]
        yield sample


def _joint_vectors(motion, k: int, result) -> dict:
    """An S or U joint's vectors at sample k (:class:`kinacc.derive.joints.JointMotion`) and
    its components' values (``docs/format.md``, spherical joints)."""
    solved, joint = result.solved, motion.joint
    return {"relative_angular_velocity": motion.omega[k].tolist(),
            "relative_angular_acceleration": motion.alpha[k].tolist(),
            "rotation": motion.rotation[k].tolist(),
            "components": [{"name": solved.linkage.pairs[i].name,
                            "position": float(solved.q[k, i]), "velocity": float(solved.qd[k, i]),
                            "acceleration": float(solved.qdd[k, i]),
                            "held": i in solved.problem.held}
                           for i in joint.components]}


def _idle(result) -> list:
    """The idle freedoms of the analysis (:mod:`kinacc.solve.idle`), as JSON lists them."""
    solved = getattr(result, "solved", result)
    return [f.as_dict(solved.linkage) for f in solved.problem.idle]


def _verdict_entry(comparison, k: int, j: int, pair) -> dict:
    """A joint's ``verdict`` in ``compare`` JSON at sample k (``docs/cli.md``): the reason
    code's name and text (:mod:`kinacc.derive.verdict`), ``E`` = |E| (0 for prismatic pairs)
    and ``excess`` = |α#| − |α| (0 where it is rounding)."""
    from ..derive import verdict

    code = int(comparison.reason[k, j])
    return {"code": verdict.CODE_NAMES[code], "reason": verdict.reason_text(code, pair),
            "E": float(comparison.perpendicular[k, j]),
            "excess": float(_excess(comparison)[k, j])}


#: Samples turned into text, and written, at a time (~3 kB a sample for a 6-pair arm in JSON,
#: ~0.9 kB in CSV). The per-block work (one slice assignment per column) is negligible from a
#: few dozen samples on; beyond a few hundred the block's ~100 objects a sample outgrow the
#: caches: writing 10,000 FANUC samples as JSON measured ~20 % faster in blocks of 128 than
#: of 1,024 (CSV the same).
TEXT_BLOCK = 128

NUMBER, STRING = "\0", "\1"  # json escapes both in a name: they mark only the values' places


def _blocks(segments: list, table, strings=(), end: str = ",\n", separator: str = ", ",
            block: int | None = None):
    """Lines of text, :data:`TEXT_BLOCK` samples at a time, each block one str.

    Line ``k`` is ``segments[0] v₀ segments[1] v₁ … segments[-1]`` followed by ``end``. Each
    segment says what value follows it: ``w`` numbers (an int: the next ``w`` columns of
    ``table[k]``, as ``repr`` writes them — :mod:`kinacc.report.number_text` — joined by
    ``separator``), the next string column (STRING: ``strings[s][k]``) or none (None, the
    last).

    A group of numbers holding the same doubles at every sample (a fixed axis, the zero
    difference of the first pair; most columns of a planar linkage) is written into the
    segments once. The rest is filled by slice assignment into one list per block, then
    joined: no Python code runs per number. A group of more than one number (a CSV row's eight)
    is one piece of text (:func:`~kinacc.report.number_text.row_tokens`): a third of the
    pieces to split and join.

    Parameters
    ----------
    segments : list of (str, int or str or None)
        Text before each value and the value's kind.
    table : ndarray of float64, shape (N, total width of the number groups)
    strings : sequence of list of str, each of length N
    """
    from .number_text import SMALL, row_tokens, tokens

    N = len(table)
    if N == 0:
        return
    bits = table.view(np.int64)  # bit patterns: -0.0 is not 0.0
    fixed = (bits == bits[:1]).all(axis=0)
    first = tokens(table[0])
    parts, columns, groups = [""], [], {}  # columns: (width, index among that width) or STRING
    column = string = 0
    for text, kind in segments:
        parts[-1] += text
        if kind == STRING:
            columns.append((STRING, string))
            parts.append("")
            string += 1
        elif kind is not None:
            if fixed[column:column + kind].all():
                parts[-1] += separator.join(first[column:column + kind])
            else:
                starts = groups.setdefault(kind, [])
                columns.append((kind, len(starts)))
                starts.append(column)
                parts.append("")
            column += kind
    parts[-1] += end
    pattern = [None] * (2 * len(parts) - 1)
    pattern[0::2] = parts
    width = len(pattern)
    picks = {w: np.array(starts)[:, None] + np.arange(w) for w, starts in groups.items()}
    fast = table.size >= SMALL  # the whole piece's size decides (its blocks are smaller)
    block = block or TEXT_BLOCK
    for start in range(0, N, block):
        stop = min(start + block, N)
        count = stop - start
        rows = table[start:stop]
        text = {}
        for w, pick in picks.items():   # group after group, each the rows of the block
            values = rows[:, pick]                                     # (count, groups, w)
            text[w] = (tokens(values[..., 0].T, fast) if w == 1 else
                       row_tokens(values.transpose(1, 0, 2).reshape(-1, w), separator, fast))
        flat = pattern * count
        for slot, (kind, index) in enumerate(columns):
            if kind == STRING:
                flat[2 * slot + 1::width] = strings[index][start:stop]
            else:
                flat[2 * slot + 1::width] = text[kind][index * count:(index + 1) * count]
        yield "".join(flat)


def _sample_blocks(result: Result, points=(), comparison=None, links=False):
    """The JSON text of the samples of ``result``, in blocks of at most :data:`TEXT_BLOCK`
    lines, each block a str ending in ``",\n"``: line ``k`` is exactly
    ``json.dumps(sample_k)`` of the dicts :func:`_samples` yields.

    The constant parts (keys, pair names, point names) are laid out once
    (:func:`_line_parts`); the numbers of all samples are gathered into one array, column by
    column in the line's order, and turned into text as json's encoder writes a float (the
    shortest text that reads back to the same double; :func:`_blocks`). Non-finite numbers
    (json writes ``NaN``/``Infinity``) and non-float arrays are left to :func:`_samples` and
    ``json.dumps``.

    With ``comparison`` (``compare``: :func:`kinacc.derive.verdict.compare` of ``result``) each
    joint carries its ``verdict`` (:func:`_verdict_entry`). The link states of ``--links`` (a
    diagnostic, not a bulk format) are left to :func:`_samples` and ``json.dumps``.
    """
    if links or hasattr(result, "solved"):   # (joints of several freedoms: their vectors)
        yield _dumped_samples(result, points, comparison, links)
        return
    motions = _point_motions(result, points)
    N, n = result.q.shape
    pieces = [result.t[:, None]]
    for j in range(n):
        pieces += [result.q[:, j, None], result.qd[:, j, None], result.qdd[:, j, None],
                   result.axes[:, j], result.adams[:, j], None, result.difference[:, j], None]
        if comparison is not None:
            pieces += [comparison.perpendicular[:, j, None], _excess(comparison)[:, j, None]]
    pieces.append(result.condition[:, None])
    for m in motions:
        pieces += [m.position, m.velocity, m.acceleration]
    arrays = [a for a in pieces if a is not None] + [result.axes, result.adams]
    if not all(isinstance(a, np.ndarray) and a.dtype == np.float64 for a in arrays):
        yield _dumped_samples(result, points, comparison)
        return
    if N == 0:
        return
    magnitude = result.adams_magnitude
    difference_magnitude = np.linalg.norm(result.difference, axis=-1)
    columns, m_index = [], 0
    for piece in pieces:
        if piece is None:  # the two magnitudes of joint j, in turn
            j, second = divmod(m_index, 2)
            columns.append((difference_magnitude if second else magnitude)[:, j, None])
            m_index += 1
        else:
            columns.append(piece)
    table = np.concatenate(columns, axis=1)
    if not np.isfinite(table).all():
        yield _dumped_samples(result, points, comparison)
        return
    strings = []
    if comparison is not None:
        for j, pair in enumerate(result.linkage.pairs):
            codes, reasons = _verdict_texts(pair)
            strings += [_take(codes, comparison.reason[:, j]),
                        _take(reasons, comparison.reason[:, j])]
    segments = _line_parts(result.linkage.pairs, motions, comparison is not None)
    yield from _blocks(segments, table, strings)


def _take(texts: list, codes) -> list:
    """``[texts[c] for c in codes]``, by numpy's indexing of an object array."""
    lookup = np.empty(len(texts), dtype=object)
    lookup[:] = texts
    return lookup[np.asarray(codes)].tolist()


def _excess(comparison) -> np.ndarray:
    """``|α#| − |α|`` where it is above rounding, else 0 (as the table shows it)."""
    return np.where(comparison.significant, comparison.excess, 0.0)


def _verdict_texts(pair):
    """JSON text of the verdict code names and reasons of ``pair``, indexed by reason code."""
    from ..derive import verdict

    codes = [_quote(verdict.CODE_NAMES[c]) for c in range(len(verdict.CODE_NAMES))]
    reasons = [_quote(verdict.reason_text(c, pair)) for c in range(len(verdict.CODE_NAMES))]
    return codes, reasons


def _line_parts(pairs, motions, verdicts: bool = False) -> list:
    """The text of one sample's line between its values (:func:`_sample_blocks`), as
    ``(text, kind)`` pairs for :func:`_blocks`: numbers in the order of the columns of the
    table, strings (the verdicts' code and reason) in the order of the string columns."""
    verdict = (', "verdict": {"code": \1, "reason": \1, "E": \0, "excess": \0}'
               if verdicts else "")
    joints = ", ".join(
        '{"name": ' + _json_value(pair.name) + ', "type": ' + _json_value(pair.kind)
        + ', "position": \0, "velocity": \0, "acceleration": \0, "axis": [\0, \0, \0], '
        '"adams_style": {"vector": [\0, \0, \0], "magnitude": \0}, '
        '"difference": {"vector": [\0, \0, \0], "magnitude": \0}' + verdict + "}"
        for pair in pairs)
    line = '{"t": \0, "joints": [' + joints + '], "condition_number": \0'
    if motions:
        line += ', "points": [' + ", ".join(
            '{"name": ' + _json_value(m.spec.name) + ', "link": ' + _json_value(m.spec.link)
            + ', "position": [\0, \0, \0], "velocity": [\0, \0, \0], '
            '"acceleration": [\0, \0, \0]}' for m in motions) + "]"
    return _segments(line + "}")


def _segments(line: str) -> list:
    """``line`` cut at its markers: ``[(text, what follows it)]`` for :func:`_blocks` (1 for a
    number, STRING; the last None)."""
    import re

    cut = re.split("([\0\1])", line)
    kinds = {NUMBER: 1, STRING: STRING}
    return list(zip(cut[0::2], [kinds[mark] for mark in cut[1::2]] + [None]))


def _dumped_samples(result: Result, points=(), comparison=None, links=False) -> str:
    import json

    return "".join(json.dumps(sample) + ",\n"
                   for sample in _samples(result, points, comparison, links))


def _json_value(value) -> str:
    """``json.dumps(value)`` for the strings, numbers, None, booleans, lists and dicts with
    str keys this module writes — without importing json (a JSON run needs only its C string
    escaper)."""
    if isinstance(value, str):
        return _quote(value)
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return int.__repr__(value)
    if isinstance(value, float) and np.isfinite(value):
        return float.__repr__(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(map(_json_value, value)) + "]"
    if isinstance(value, dict) and all(isinstance(key, str) for key in value):
        return "{" + ", ".join(_quote(key) + ": " + _json_value(item)
                               for key, item in value.items()) + "}"
    import json  # what this function does not write itself (NaN, other types)

    return json.dumps(value)


def _point_motions(result, points):
    if not points:
        return []
    from ..derive.points import point_motions

    return point_motions(result, points)


def _link_motions(result, links):
    if not links:
        return []
    from ..derive.links import link_motions

    return link_motions(result)


def _switches(result: Result) -> list:
    return [switch.as_dict() for switch in result.branch_switches]


def _summary_dict(summary, pairs) -> dict:
    """The top-level ``summary`` of ``compare`` JSON: the table's whole-motion summary
    (:class:`kinacc.derive.verdict.Summary`) over the document's samples."""
    from ..derive import verdict

    def number(x):
        return float(x) if np.isfinite(x) else None

    return {"samples": int(summary.samples), "t": [number(summary.start), number(summary.stop)],
            "share_above": verdict.DIFFERENCE_SHARE,
            "pairs": [{"name": pair.name, "largest": float(summary.largest[j]),
                       "at": number(summary.at[j]), "share": float(summary.share[j]),
                       "code": verdict.code_name(summary.reason[j]),
                       "reason": verdict.reason_text(summary.reason[j], pair)}
                      for j, pair in enumerate(pairs)]}


def to_dict(result: Result, points=(), verdicts: bool = False, links=False) -> dict:
    """The JSON document as Python data; with ``verdicts``, ``compare``'s."""
    comparison = summary = None
    if verdicts:
        from ..derive import verdict

        comparison = verdict.compare(result)
        summary = verdict.summarise(comparison)
    document = {**_header(result.linkage),
                "samples": list(_samples(result, points, comparison, links)),
                "branch_switches": _switches(result)}
    idle = _idle(result)
    if idle:
        document["idle_freedoms"] = idle
    if verdicts:
        document["summary"] = _summary_dict(summary, result.linkage.pairs)
    return document


def write_json(results, file, points=(), verdicts: bool = False, links=False) -> None:
    """Write the JSON document of consecutive pieces ``results`` (an iterable of Result) to
    ``file``, sample by sample, one sample per line; it parses to :func:`to_dict` of the
    whole. The first piece is computed before anything is written.

    With ``verdicts`` (``compare``) each joint carries its verdict and the document ends with
    the whole-motion ``summary``, accumulated as the pieces go by
    (:class:`kinacc.derive.verdict.RunningSummary`).
    """
    results = iter(results)
    first = next(results)
    linkage = first.linkage  # json.dumps(_header(linkage)) without its closing "}"
    file.write('{"linkage": ' + _json_value(linkage.name) + ', "units": {"length": '
               + _json_value(linkage.length_unit) + ', "angle": "rad", "time": "s"}, "samples": [')
    running = None
    if verdicts:
        from ..derive import verdict

        running = verdict.RunningSummary()
    pending = None  # the last block, its closing ",\n" dropped if no block follows
    for result in _chain(first, results):
        comparison = None
        if running is not None:
            comparison = verdict.compare(result)
            running.add(comparison)
        for text in _sample_blocks(result, points, comparison, links):
            if text:
                file.write("\n" if pending is None else pending)
                pending = text
    if pending is not None:
        file.write(pending[:-2])
    switches = _switches(first)
    file.write('\n], "branch_switches": ' + (_json_value(switches) if switches else "[]"))
    idle = _idle(first)
    if idle:
        file.write(', "idle_freedoms": ' + _json_value(idle))
    if running is not None:
        file.write(', "summary": ' + _json_value(_summary_dict(running.summary(), linkage.pairs)))
    file.write("}\n")


def _csv_fields(*fields: str) -> str:
    """``fields`` as csv.writer writes them inside a row, comma-separated (quoted where csv
    quotes: a comma, a quote, a line end)."""
    import csv

    buffer = io.StringIO()
    csv.writer(buffer, lineterminator="\n").writerow(["", *fields, ""])
    return buffer.getvalue()[1:-2]


def write_csv(results, file, verdicts: bool = False) -> None:
    """Write the CSV of consecutive pieces ``results``: one header line, then one row per
    (sample, joint), numbers at full precision (``repr``'s text). The first piece is computed
    before anything is written. With ``verdicts`` (``compare``) each row ends with the
    :data:`VERDICT_COLUMNS`."""
    results = iter(results)
    first = next(results)
    columns = CSV_COLUMNS + (VERDICT_COLUMNS if verdicts else ())
    file.write(",".join(columns) + "\n")
    pairs = first.linkage.pairs
    segments, text = [], ""
    for pair in pairs:  # one line of _blocks: the n rows of a sample, t and 8 numbers each
        segments += [(text, 1), ("," + _csv_fields(pair.name, pair.kind) + ",", 8)]
        if verdicts:
            segments.append((",", STRING))
        text = "\n"
    segments.append((text, None))
    texts = None
    if verdicts:
        from ..derive import verdict

        texts = [[_csv_fields(verdict.CODE_NAMES[c], verdict.reason_text(c, pair))
                  for c in range(len(verdict.CODE_NAMES))] for pair in pairs]
    for result in _chain(first, results):
        N, n = result.q.shape
        if N == 0:
            continue
        magnitude = result.adams_magnitude
        difference = np.linalg.norm(result.difference, axis=-1)
        per_pair = np.stack([result.q, result.qd, result.qdd, magnitude, result.adams[..., 0],
                             result.adams[..., 1], result.adams[..., 2], difference], axis=-1)
        table = np.concatenate([np.repeat(result.t[:, None, None], n, axis=1), per_pair],
                               axis=-1).reshape(N, -1)                      # (N, n · 9)
        strings = []
        if verdicts:
            reason = verdict.compare(result).reason
            strings = [_take(texts[j], reason[:, j]) for j in range(n)]
        for text in _blocks(segments, table, strings, end="", separator=","):
            file.write(text)


#: Columns of ``kinacc branches --format csv`` before one column per pair (its position).
BRANCH_COLUMNS = ("index", "name", "selected", "condition_number")


def branches_csv(listing: dict) -> str:
    """``kinacc branches --format csv``: one row per solution
    (:func:`kinacc.analysis.branches`): :data:`BRANCH_COLUMNS`, then each pair's position (rad,
    or the file's length unit), at full precision."""
    import csv

    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    if listing.get("legs"):   # a parallel mechanism: one row per leg's solution, its pairs'
        pairs = list(listing["pairs"])   # values in their columns, the other legs' empty
        writer.writerow(["leg"] + list(BRANCH_COLUMNS) + pairs)
        for leg in listing["legs"]:
            for s in leg["solutions"]:
                row = [""] * len(pairs)
                for name, x in zip(leg["pairs"], s["positions"]):
                    row[pairs.index(name)] = repr(float(x))
                writer.writerow([leg["leg"], s["index"], s["name"] or "",
                                 "true" if s["index"] == leg["selected"] else "false",
                                 repr(float(s["condition_number"]))] + row)
        return buffer.getvalue()
    writer.writerow(list(BRANCH_COLUMNS) + list(listing["pairs"]))
    for s in listing["solutions"]:
        writer.writerow([s["index"], s["name"] or "", "true" if s["index"] == listing["selected"]
                         else "false", repr(float(s["condition_number"]))]
                        + [repr(float(x)) for x in s["positions"]])
    return buffer.getvalue()


def _chain(first, rest):
    yield first
    yield from rest


def to_json(result: Result, points=(), verdicts: bool = False, links=False) -> str:
    buffer = io.StringIO()
    write_json([result], buffer, points, verdicts, links)
    return buffer.getvalue()


def to_csv(result: Result, verdicts: bool = False) -> str:
    """One header line, then one row per (sample, joint), numbers at full precision."""
    buffer = io.StringIO()
    write_csv([result], buffer, verdicts)
    return buffer.getvalue()
