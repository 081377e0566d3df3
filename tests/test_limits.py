"""Bounded resources: file size, YAML nodes and nesting, alias bombs, the number of samples,
and the memory of the streamed rates stage.

Where possible the bound is shown by counting (how many nodes were composed or reached, how
many bytes were allocated), not by timing; the few time bounds are generous (a loaded shared
machine) and only catch a runaway.
"""

from __future__ import annotations

import io
import time
import tracemalloc

import numpy as np
import pytest
from click.testing import CliRunner

from kinacc import analysis
from kinacc.analysis import (
    analyse,
    analyse_chunks,
    concatenate,
    positions,
    problem_for,
    rates,
)
from kinacc.cli import main
from kinacc.core.errors import InputError
from kinacc.input import source
from kinacc.input.catalog import linkage_dir
from kinacc.input.loader import MAX_INTERVALS, build, load
from kinacc.report import export
from tests.conftest import write


class _Counting(source._BoundedLoader):
    """The loader kinacc uses, counting the nodes it composes."""

    composed = 0

    def compose_node(self, parent, index):
        type(self).composed += 1
        return super().compose_node(parent, index)


@pytest.fixture
def counting(monkeypatch):
    _Counting.composed = 0
    monkeypatch.setattr(source, "_BoundedLoader", _Counting)
    return _Counting


# --- file size ------------------------------------------------------------------------------
def test_a_file_above_the_limit_is_refused_before_it_is_parsed(tmp_path, monkeypatch):
    path = tmp_path / "big.yaml"
    path.write_bytes(b"name: x\n" + b"#" * source.MAX_FILE_BYTES)

    def must_not_parse(*args, **kwargs):
        raise AssertionError("parsed")

    monkeypatch.setattr(source, "parse_document", must_not_parse)
    with pytest.raises(InputError, match=f"file is too large .*the limit is {source.MAX_FILE_BYTES}"):
        source.read_document(str(path))


def test_a_file_at_the_limit_is_read(tmp_path):
    path = tmp_path / "padded.yaml"
    head = b"name: x\n"
    path.write_bytes(head + b"#" * (source.MAX_FILE_BYTES - len(head)))
    assert path.stat().st_size == source.MAX_FILE_BYTES
    assert source.read_document(str(path)).mapping()["name"].text() == "x"


def test_a_device_is_refused_before_it_is_read():
    """/dev/zero has no size and never ends: refused by its type, nothing is read."""
    start = time.perf_counter()
    with pytest.raises(InputError, match="is a device, not a linkage file"):
        source.read_document("/dev/zero")
    assert time.perf_counter() - start < 10


def test_an_endless_pipe_is_read_only_up_to_the_limit():
    """A pipe has no size; the read stops one byte past the limit."""
    import subprocess
    import sys

    writer = subprocess.Popen([sys.executable, "-c", "import sys\nwhile True: sys.stdout.buffer.write(b'#' * 65536)"],
                              stdout=subprocess.PIPE)
    try:
        with pytest.raises(InputError, match="file is too large"):
            source.read_document(f"/dev/fd/{writer.stdout.fileno()}")
    finally:
        writer.kill()
        writer.wait()


# --- nodes and nesting ----------------------------------------------------------------------
def test_composition_stops_at_the_node_budget(counting):
    """Five times the budget of list items, yet only the budget is composed."""
    text = "name: [" + ",".join(["0"] * (5 * source.MAX_NODES)) + "]\n"
    assert len(text) < source.MAX_FILE_BYTES  # the size limit would not stop this file
    with pytest.raises(InputError, match=f"more than {source.MAX_NODES} YAML nodes"):
        source.parse_document(text, "wide.yaml")
    assert source.MAX_NODES < counting.composed <= source.MAX_NODES + 1


def test_nesting_is_bounded(counting):
    deep = "name: " + "[" * (source.MAX_NESTING + 1) + "]" * (source.MAX_NESTING + 1)
    with pytest.raises(InputError, match=f"nesting is deeper than {source.MAX_NESTING}"):
        source.parse_document(deep, "deep.yaml")
    assert counting.composed <= source.MAX_NESTING + 2
    at_limit = "name: " + "[" * (source.MAX_NESTING - 1) + "]" * (source.MAX_NESTING - 1)
    source.parse_document(at_limit, "ok.yaml")  # root mapping + MAX_NESTING - 1 lists


def _bomb(levels: int = 9) -> str:
    lines = ["lol0: &lol0 [lol, lol, lol, lol, lol, lol, lol, lol, lol]"]
    for i in range(1, levels + 1):
        lines.append(f"lol{i}: &lol{i} [" + ", ".join([f"*lol{i - 1}"] * 9) + "]")
    return "\n".join(lines) + "\n"


def _walk(node):
    """Visit every node, as a loader that read everything would (aliases expanded)."""
    if node.is_mapping:
        for _key, value in node.entries():
            _walk(value)
    elif node.is_sequence:
        for item in node.sequence():
            _walk(item)


def test_an_alias_bomb_composes_small_and_cannot_be_expanded(counting):
    root = source.parse_document(_bomb(), "bomb.yaml")
    assert counting.composed < 120  # 10 anchors × 10 nodes: aliases are not copied
    start = time.perf_counter()
    with pytest.raises(InputError, match=f"expands to more than {source.MAX_NODES} nodes"):
        _walk(root)
    assert root._budget.nodes == source.MAX_NODES + 1  # stopped at the budget, not 9**9
    assert time.perf_counter() - start < 10


def test_an_alias_bomb_through_the_cli_is_refused_at_once(tmp_path):
    text = (linkage_dir() / "fanuc-200ib.yaml").read_text().replace(
        "name: FANUC-200iB", _bomb() + "name: FANUC-200iB")
    result = CliRunner().invoke(main, ["solve", write(tmp_path, text)])
    assert result.exit_code == 2
    assert "unknown key 'lol0'" in result.stderr


def test_the_budgets_leave_room_for_real_files():
    root = source.read_document(str(linkage_dir() / "fanuc-200ib.yaml"))
    build(root)
    assert root._budget.nodes < source.MAX_NODES / 50


def test_scalar_cache_lives_with_its_document():
    """Constructed scalars are cached per document, not in a module-wide constructor."""
    first = source.parse_document("name: x\n")
    first.mapping()["name"].scalar()
    second = source.parse_document("name: y\n")
    assert second._budget.constructor is not first._budget.constructor
    assert len(second._budget.constructor.constructed_objects) == 0


# --- the number of samples ------------------------------------------------------------------
def test_intervals_option_is_capped(tmp_path):
    result = CliRunner().invoke(main, ["solve", "fanuc", "--intervals", str(MAX_INTERVALS + 1)])
    assert result.exit_code == 2
    assert result.stderr == (f"kinacc: error: --intervals {MAX_INTERVALS + 1} is more than the "
                             f"limit of {MAX_INTERVALS}\n")
    huge = CliRunner().invoke(main, ["solve", "fanuc", "--intervals", "9" * 30])
    assert huge.exit_code == 2 and "is more than the limit" in huge.stderr


def test_intervals_in_the_file_are_capped(tmp_path):
    text = (linkage_dir() / "fanuc-200ib.yaml").read_text()
    with pytest.raises(InputError, match=f"must be at most {MAX_INTERVALS}"):
        load(write(tmp_path, text.replace("intervals: 360", f"intervals: {MAX_INTERVALS + 1}")))
    linkage, motion = load(write(tmp_path, text.replace("intervals: 360",
                                                        f"intervals: {MAX_INTERVALS}"), "max.yaml"))
    assert motion.grid.intervals == MAX_INTERVALS


# --- chunks ---------------------------------------------------------------------------------
@pytest.mark.parametrize("which", ["fanuc", "four_bar"])
def test_chunks_are_the_same_analysis(request, which):
    """Pieces of 7 samples (rates per piece; the FANUC's positions tracked 7 at a time — the
    batched Newton continuation of the loops works in pieces of CHUNK whatever the chunk, as
    its predictors' last bits depend on where a piece starts) give the same numbers as one
    piece: the same arithmetic on the same inputs, so equality is asked to the last bit."""
    linkage, motion = request.getfixturevalue(which)
    whole = analyse(linkage, motion, intervals=30, tol=analysis.DEFAULT)
    pieces = list(analyse_chunks(linkage, motion, intervals=30, chunk=7))
    assert [len(p.t) for p in pieces] == [7, 7, 7, 7, 3]
    joined = concatenate(pieces)
    for name in ("t", "q", "qd", "qdd", "screws", "axes", "adams", "difference", "condition",
                 "residual"):
        np.testing.assert_array_equal(getattr(joined, name), getattr(whole, name), err_msg=name)
    for link in whole.twists:
        np.testing.assert_array_equal(joined.twists[link], whole.twists[link])
        np.testing.assert_array_equal(joined.accelerations[link], whole.accelerations[link])
    stream = io.StringIO()
    export.write_json(iter(pieces), stream)
    assert stream.getvalue() == export.to_json(whole)


def test_streamed_json_is_the_documents_json(four_bar):
    import json

    result = analyse(*four_bar, at=[0.1, 0.35])
    assert json.loads(export.to_json(result)) == export.to_dict(result)


def test_streamed_rates_use_memory_of_one_piece(fanuc):
    """Peak allocation while computing and writing CSV: in pieces of 50 samples it is a
    small fraction of doing all 1,000 at once (measured ~7x apart; asserted 4x)."""
    linkage, motion = fanuc
    problem = problem_for(linkage, motion)
    # rates() takes any configurations: 1,000 copies of the solved one at t = 3.6
    t_one, q_one, _ = positions(problem, motion, at=[3.6], intervals=20)
    t, Q = np.repeat(t_one, 1000), np.repeat(q_one, 1000, axis=0)

    class Sink:
        def write(self, text):
            return len(text)

    def peak(run):
        tracemalloc.start()
        try:
            run()
            return tracemalloc.get_traced_memory()[1]
        finally:
            tracemalloc.stop()

    whole = peak(lambda: export.write_csv([rates(problem, motion, t, Q)], Sink()))
    pieces = peak(lambda: export.write_csv(
        (rates(problem, motion, t[i:i + 50], Q[i:i + 50]) for i in range(0, len(t), 50)), Sink()))
    assert pieces * 4 < whole, (pieces, whole)


def test_absurd_dimensions_end_in_one_clean_line(tmp_path):
    """A 1e308 mm link overflows the arithmetic: one 'kinacc: error: at t = …' line, exit 1,
    no numpy warning on stderr (the CLI silences them; the analysis checks its numbers)."""
    import subprocess
    import sys

    from kinacc.input.catalog import linkage_dir

    text = (linkage_dir() / "spherical-four-bar.yaml").read_text(encoding="utf-8")
    path = tmp_path / "big.yaml"
    path.write_text(text.replace("- [1,    theta1,  0, 0, -80]", "- [1,    theta1,  0, 1e308, -80]"),
                    encoding="utf-8")
    out = subprocess.run([sys.executable, "-m", "kinacc.cli", "solve", str(path), "--format", "csv",
                          "--intervals", "4"], capture_output=True, text=True, timeout=120)
    assert out.returncode == 1
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("kinacc: error: at t = "), out.stderr
