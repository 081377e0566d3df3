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


def _header(linkage) -> dict:
    return {"linkage": linkage.name,
            "units": {"length": linkage.length_unit, "angle": "rad", "time": "s"}}


def _samples(result: Result, points=(), links=False):
    """The JSON ``samples`` entries of ``result``, one dict at a time.

    ``points`` (:class:`kinacc.derive.points.PointSpec`, from ``solve --points``) add a ``points``
    list to each sample: name, link, and position, velocity, acceleration in the ground frame.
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
    names = [(pair.name, pair.kind) for pair in result.linkage.pairs]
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


#: Samples turned into text, and written, at a time (~3 kB a sample for a 6-pair arm): a block's
#: text stays below the size at which malloc maps fresh pages for each string, so the memory
#: of one block is reused by the next (writing FANUC's 361 samples as one string: 18.7 ms
#: in a fresh process; 32 at a time: 17.1 ms).
TEXT_BLOCK = 32


def _sample_blocks(result: Result, points=(), links=False):
    """The JSON text of the samples of ``result``, as lists of at most :data:`TEXT_BLOCK`
    lines: line ``k`` is exactly ``json.dumps(sample_k)`` of the dicts :func:`_samples` yields.

    The constant parts (keys, pair names, point names, and numbers that are the same at every
    sample) are laid out once, in a template with a ``%s`` per other number; the numbers of all
    samples are gathered into one array, column by column in the line's order, and turned into
    text by ``float.__repr__`` (what json's encoder writes for a float: the shortest text that
    reads back to the same double). Non-finite numbers (json writes ``NaN``/``Infinity``) and
    non-float arrays are left to :func:`_samples` and ``json.dumps``, and so are the link
    states of ``--links`` (a diagnostic, not a bulk format).
    """
    if links:
        yield _dumped_samples(result, points, links)
        return
    motions = _point_motions(result, points)
    N, n = result.q.shape
    pieces = [result.t[:, None]]
    for j in range(n):
        pieces += [result.q[:, j, None], result.qd[:, j, None], result.qdd[:, j, None],
                   result.axes[:, j], result.adams[:, j], None, result.difference[:, j], None]
    pieces.append(result.condition[:, None])
    for m in motions:
        pieces += [m.position, m.velocity, m.acceleration]
    arrays = [a for a in pieces if a is not None] + [result.axes, result.adams]
    if not all(isinstance(a, np.ndarray) and a.dtype == np.float64 for a in arrays):
        yield _dumped_samples(result, points)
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
        yield _dumped_samples(result, points)
        return
    text = float.__repr__
    # a column holding the same double at every sample (a fixed axis, the zero difference of
    # the first pair; most columns of a planar linkage) is written into the template once
    bits = table.view(np.int64)  # bit patterns: -0.0 is not 0.0
    fixed = (bits == bits[0]).all(axis=0)
    parts = _line_parts(result.linkage.pairs, motions)
    first = table[0].tolist()
    template = parts[0].replace("%", "%%") + "".join(
        (text(first[j]) if fixed[j] else "%s") + part.replace("%", "%%")
        for j, part in enumerate(parts[1:]))
    varying = table[:, ~fixed]
    for start in range(0, N, TEXT_BLOCK):
        yield [template % tuple(map(text, row))
               for row in varying[start:start + TEXT_BLOCK].tolist()]


def _line_parts(pairs, motions) -> list:
    """The text of one sample's line between its numbers (:func:`_sample_blocks`): the
    numbers go between consecutive parts, in the order of the columns of the table."""
    number = "\0"  # json escapes a NUL in a name, so it marks only the numbers' places
    joints = ", ".join(
        '{"name": ' + _json_value(pair.name) + ', "type": ' + _json_value(pair.kind)
        + ', "position": \0, "velocity": \0, "acceleration": \0, "axis": [\0, \0, \0], '
        '"adams_style": {"vector": [\0, \0, \0], "magnitude": \0}, '
        '"difference": {"vector": [\0, \0, \0], "magnitude": \0}}' for pair in pairs)
    line = '{"t": \0, "joints": [' + joints + '], "condition_number": \0'
    if motions:
        line += ', "points": [' + ", ".join(
            '{"name": ' + _json_value(m.spec.name) + ', "link": ' + _json_value(m.spec.link)
            + ', "position": [\0, \0, \0], "velocity": [\0, \0, \0], '
            '"acceleration": [\0, \0, \0]}' for m in motions) + "]"
    return (line + "}").split(number)


def _dumped_samples(result: Result, points=(), links=False) -> list:
    import json

    return [json.dumps(sample) for sample in _samples(result, points, links)]


def _json_value(value) -> str:
    """``json.dumps(value)``; a string (the common case) without importing json."""
    if isinstance(value, str):
        return _quote(value)
    import json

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


def to_dict(result: Result, points=(), links=False) -> dict:
    """The JSON document as Python data."""
    return {**_header(result.linkage), "samples": list(_samples(result, points, links)),
            "branch_switches": _switches(result)}


def write_json(results, file, points=(), links=False) -> None:
    """Write the JSON document of consecutive pieces ``results`` (an iterable of Result) to
    ``file``, sample by sample, one sample per line; it parses to :func:`to_dict` of the
    whole. The first piece is computed before anything is written.
    """
    results = iter(results)
    first = next(results)
    linkage = first.linkage  # json.dumps(_header(linkage)) without its closing "}"
    file.write('{"linkage": ' + _json_value(linkage.name) + ', "units": {"length": '
               + _json_value(linkage.length_unit) + ', "angle": "rad", "time": "s"}, "samples": [')
    separator = "\n"
    for result in _chain(first, results):
        for lines in _sample_blocks(result, points, links):
            if lines:
                file.write(separator + ",\n".join(lines))
                separator = ",\n"
    switches = _switches(first)
    file.write('\n], "branch_switches": ' + (_json_value(switches) if switches else "[]") + "}\n")


def write_csv(results, file) -> None:
    """Write the CSV of consecutive pieces ``results``: one header line, then one row per
    (sample, joint), numbers at full precision (``repr``). The first piece is computed before
    anything is written."""
    import csv

    results = iter(results)
    first = next(results)
    writer = csv.writer(file, lineterminator="\n")
    writer.writerow(CSV_COLUMNS)
    for result in _chain(first, results):
        magnitude = result.adams_magnitude
        difference = np.linalg.norm(result.difference, axis=-1)
        for k, t in enumerate(result.t):
            for j, pair in enumerate(result.linkage.pairs):
                x, y, z = result.adams[k, j]
                writer.writerow([repr(float(t)), pair.name, pair.kind, repr(float(result.q[k, j])),
                                 repr(float(result.qd[k, j])), repr(float(result.qdd[k, j])),
                                 repr(float(magnitude[k, j])), repr(float(x)), repr(float(y)),
                                 repr(float(z)), repr(float(difference[k, j]))])


def _chain(first, rest):
    yield first
    yield from rest


def to_json(result: Result, points=(), links=False) -> str:
    buffer = io.StringIO()
    write_json([result], buffer, points, links)
    return buffer.getvalue()


def to_csv(result: Result) -> str:
    """One header line, then one row per (sample, joint), numbers at full precision."""
    buffer = io.StringIO()
    write_csv([result], buffer)
    return buffer.getvalue()
