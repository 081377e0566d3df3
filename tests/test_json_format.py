"""The JSON text itself (``cli.md``; README "JSON is streamed one sample per line").

The writer fills a per-linkage template instead of running ``json.dumps`` on every sample's
dict (:func:`kinacc.report.export._sample_blocks`, for speed). These tests hold it to the text
json gives: the header line, then for each sample exactly ``json.dumps`` of its dict
(:func:`kinacc.report.export._samples`), ``",\\n"`` between samples, then the closing line. Any
change of key order, spacing, number formatting or escaping fails them.
"""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
from click.testing import CliRunner

from kinacc.analysis import analyse
from kinacc.cli import main
from kinacc.derive.points import parse_points
from kinacc.input.catalog import linkage_dir, resolve, shipped
from kinacc.input.loader import load
from kinacc.report import export


def reference_text(result, points=(), verdicts=False) -> str:
    """The document as json.dumps writes it, one sample per line (the format's definition);
    with ``verdicts``, compare's (each joint's verdict, then the summary)."""
    from kinacc.derive import verdict

    comparison = verdict.compare(result) if verdicts else None
    head = json.dumps(export._header(result.linkage))[:-1] + ', "samples": ['
    lines = [json.dumps(sample) for sample in export._samples(result, points, comparison)]
    tail = '], "branch_switches": ' + json.dumps(export._switches(result))
    if export._idle(result):
        tail += ', "idle_freedoms": ' + json.dumps(export._idle(result))
    if verdicts:
        summary = export._summary_dict(verdict.summarise(comparison), result.linkage.pairs)
        tail += ', "summary": ' + json.dumps(summary)
    return head + "\n" + ",\n".join(lines) + "\n" + tail + "}\n"


@pytest.mark.parametrize("stem", sorted(shipped()))
def test_every_shipped_linkage_is_written_as_json_dumps_writes_it(stem):
    linkage, motion = load(str(linkage_dir() / f"{stem}.yaml"))
    result = analyse(linkage, motion, intervals=24)
    text = export.to_json(result)
    assert text == reference_text(result)
    assert json.loads(text) == json.loads(json.dumps(export.to_dict(result)))


def test_points_are_written_as_json_dumps_writes_them():
    linkage, motion = load(resolve("fanuc"))
    specs = parse_points(("O3", "O6+[0,0,80]", "TCP"), linkage)
    result = analyse(linkage, motion, at=[0.0, 1.25, 3.6])
    assert export.to_json(result, specs) == reference_text(result, specs)


def edited(result, **arrays):
    return dataclasses.replace(result, **arrays)


@pytest.fixture(scope="module")
def small():
    linkage, motion = load(resolve("fanuc"))
    return analyse(linkage, motion, at=[0.0, 1.0, 2.0, 3.6])


def test_awkward_numbers_keep_json_text(small):
    """repr's switch points (1e16, 1e-4), negative zero apart from zero, subnormals, the
    largest double and whole numbers ("2.0", not "2") come out as json writes them."""
    awkward = np.array([-0.0, 0.0, 1e16, 9999999999999998.0, 1e-4, 9.999999999999999e-05, 5e-324,
                        -1e150, 2.0, 0.1 + 0.2, -1e-300, 123456789.0])  # |E|² stays finite
    qdd = np.resize(awkward, small.qdd.shape)
    adams = np.resize(awkward[::-1] * 1e-160, small.adams.shape)  # |α#| stays finite
    # the largest double as an instant: E = α# − α s is derived, so it stays out of α
    t = np.array([-0.0, 0.0, 1e-7, -1.7976931348623157e308])
    result = edited(small, qdd=qdd, adams=adams, t=t)
    text = export.to_json(result)
    assert text == reference_text(result)
    assert '"acceleration": -0.0' in text and '"t": -0.0' in text
    assert '"t": -1.7976931348623157e+308' in text
    assert "Infinity" not in text  # all finite: the template wrote every number


def test_non_finite_numbers_are_written_as_json_writes_them(small):
    qd = small.qd.copy()
    qd[1, 2], qd[2, 0], qd[3, 5] = np.nan, np.inf, -np.inf
    result = edited(small, qd=qd)
    text = export.to_json(result)
    assert text == reference_text(result)
    assert "NaN" in text and "-Infinity" in text


def test_names_are_escaped_as_json_escapes_them(small):
    """Quotes, backslashes, '%' (the template's own marker), control and non-ASCII characters
    in pair and linkage names."""
    names = ['a"b', "c\\d", "50%", "%s%%", "θ₁ – ü", "tab\there\0nul"]
    pairs = tuple(dataclasses.replace(p, name=n) for p, n in zip(small.linkage.pairs, names))
    linkage = dataclasses.replace(small.linkage, pairs=pairs, name="100% \"arm\" ★")
    result = edited(small, problem=dataclasses.replace(small.problem, linkage=linkage))
    text = export.to_json(result)
    assert text == reference_text(result)
    assert [j["name"] for j in json.loads(text)["samples"][0]["joints"]] == names


def test_pieces_are_joined_into_one_document(small):
    """write_json of consecutive pieces (as the CLI streams them) is the document of the whole."""
    import io

    from kinacc.analysis import STORED

    first = edited(small, **{name: getattr(small, name)[:1] for name in STORED})
    rest = edited(small, **{name: getattr(small, name)[1:] for name in STORED})
    buffer = io.StringIO()
    export.write_json([first, rest], buffer)
    assert buffer.getvalue() == reference_text(small)


@pytest.mark.parametrize("command", ["compare", "solve"])
def test_cli_json_is_the_reference_text(command):
    """The command's stdout, streamed in pieces, is the text of the whole result."""
    linkage, motion = load(resolve("four-bar"))
    out = CliRunner().invoke(main, [command, "four-bar", "--format", "json", "--intervals", "40"])
    assert out.exit_code == 0, out.output
    assert out.stdout == reference_text(analyse(linkage, motion, intervals=40),
                                        verdicts=command == "compare")


class _Switch:
    """Stands for a tracking.BranchSwitch: write_json only asks it for its dict."""

    def __init__(self, t):
        self.t = t

    def as_dict(self):
        return {"t": self.t, "from": "a ★", "to": "b", "note": 'say "x"'}


def test_branch_switches_are_written_as_json_dumps_writes_them(small):
    result = edited(small, branch_switches=(_Switch(1.0), _Switch(2.5)))
    text = export.to_json(result)
    assert text == reference_text(result)
    assert json.loads(text)["branch_switches"][1]["t"] == 2.5



def test_text_blocks_join_into_the_same_document(small, monkeypatch):
    """Samples are turned into text TEXT_BLOCK at a time; the blocks' seams are invisible."""
    whole = export.to_json(small)
    monkeypatch.setattr(export, "TEXT_BLOCK", 3)  # 4 samples: a block of 3, then of 1
    assert [b.count(",\n") for b in export._sample_blocks(small)] == [3, 1]
    assert export.to_json(small) == whole == reference_text(small)


def test_numbers_the_same_at_every_sample_keep_their_text(small):
    """A column that is the same double at every sample goes into the template once: -0.0 and
    0.0 are different doubles there, and a column that is zero but once is not constant."""
    qd = small.qd.copy()
    qd[:, 0] = -0.0            # the same -0.0 throughout
    qd[:, 1] = 0.0
    qd[2, 1] = -0.0            # 0.0 but once
    qd[:, 2] = 0.1 + 0.2       # a constant that needs 17 digits
    result = edited(small, qd=qd)
    text = export.to_json(result)
    assert text == reference_text(result)
    velocities = [[j["velocity"] for j in s["joints"][:3]] for s in json.loads(text)["samples"]]
    assert [str(v[1]) for v in velocities] == ["0.0", "0.0", "-0.0", "0.0"]
    assert '"velocity": -0.0' in text and '"velocity": 0.30000000000000004' in text
