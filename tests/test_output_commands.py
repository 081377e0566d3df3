"""What the commands print (issue 14): solve's summary without --at and --per-instant,
--format/--output/--quiet on check and branches, figures of long grids."""

from __future__ import annotations

import csv
import io
import json

import numpy as np
import pytest
from click.testing import CliRunner

import kinacc.analysis
from kinacc.analysis import analyse, load
from kinacc.cli import main
from kinacc.report import history
from kinacc.report.table import PEAKS_HINT


def run(*args, code=0):
    out = CliRunner().invoke(main, list(args), env={"COLUMNS": "100"})
    assert out.exit_code == code, out.output
    return out.stdout


def cells(text, name):
    """The cells of the table row of pair ``name``."""
    return next(line.split() for line in text.splitlines() if line.split()[:1] == [name])


@pytest.mark.parametrize("name", ["fanuc", "four-bar", "slider-crank"])
def test_solve_without_at_prints_range_and_peaks_per_pair(name, monkeypatch):
    """One table, not one per instant; its numbers are the motion's extremes (8 significant
    digits, rad), computed here from the whole result; streamed in pieces of 13."""
    monkeypatch.setattr(kinacc.analysis, "CHUNK", 13)
    text = run("solve", name, "--intervals", "90", "--scale", "1")
    linkage, motion = load(name)
    result = analyse(linkage, motion, intervals=90)
    assert text.count("range and peaks per pair") == 1
    assert PEAKS_HINT in text.replace("\n", " ") or PEAKS_HINT in text
    for j, pair in enumerate(linkage.pairs):
        row = cells(text, pair.name)
        row = row[2:] if row[2] == "input" else row[1:]   # after the pair's type
        numbers = [float(x) for x in row[1:] if x[0].isdigit() or x[0] == "-"]  # not units
        low, high, speed, t_speed, accel, t_accel = numbers
        for shown, exact in ((low, result.q[:, j].min()), (high, result.q[:, j].max()),
                             (speed, np.abs(result.qd[:, j]).max()),
                             (accel, np.abs(result.qdd[:, j]).max())):
            assert shown == pytest.approx(exact, rel=1e-7, abs=1e-7 * max(1.0, abs(exact)))
        assert t_speed == pytest.approx(result.t[np.argmax(np.abs(result.qd[:, j]))], rel=1e-5)
        assert t_accel == pytest.approx(result.t[np.argmax(np.abs(result.qdd[:, j]))], rel=1e-5,
                                        abs=1e-9)


def test_per_instant_prints_a_table_per_grid_instant():
    text = run("solve", "four-bar", "--intervals", "6", "--per-instant")
    assert text.count("spherical four-bar — t = ") == 7
    instants = [word for t in np.linspace(0, 1, 7) for word in ("--at", repr(float(t)))]
    assert text == run("solve", "four-bar", "--intervals", "6", *instants)


def test_at_still_prints_its_instants():
    assert "FANUC-200iB — t = 3.6 s" in run("solve", "fanuc", "--at", "3.6")


@pytest.mark.parametrize("command", [["check", "four-bar"], ["branches", "four-bar"]])
def test_check_and_branches_write_json_and_csv_to_output(command, tmp_path):
    for fmt in ("json", "csv", "table"):
        target = tmp_path / f"out.{fmt}"
        assert run(*command, "--format", fmt, "--output", str(target), "--quiet") == ""
        text = target.read_text(encoding="utf-8")
        assert text == run(*command, "--format", fmt, "-q")
        if fmt == "json":
            json.loads(text)


def test_check_csv_has_a_row_per_check():
    document = json.loads(run("check", "four-bar", "--format", "json"))
    rows = list(csv.DictReader(io.StringIO(run("check", "four-bar", "--format", "csv"))))
    assert [r["name"] for r in rows] == [c["name"] for c in document["checks"]]
    for row, entry in zip(rows, document["checks"]):
        assert float(row["error"]) == entry["error"] and float(row["tolerance"]) == entry["tolerance"]
        assert row["passed"] == "true" and row["where"] == (entry["where"] or "")


def test_branches_csv_has_a_row_per_solution():
    document = json.loads(run("branches", "fanuc", "--format", "json"))
    rows = list(csv.reader(io.StringIO(run("branches", "fanuc", "--format", "csv"))))
    assert rows[0] == ["index", "name", "selected", "condition_number"] + document["pairs"]
    for row, s in zip(rows[1:], document["solutions"]):
        assert int(row[0]) == s["index"] and row[1] == s["name"]
        assert (row[2] == "true") == (s["index"] == document["selected"])
        assert [float(x) for x in row[4:]] == s["positions"]


def test_output_path_is_checked_before_the_work(tmp_path):
    out = CliRunner().invoke(main, ["check", "fanuc", "-o", str(tmp_path / "no" / "x.json")])
    assert out.exit_code == 2 and "x.json" in out.output


def test_figures_of_a_long_grid_are_drawn_from_the_decimated_history(tmp_path, monkeypatch):
    """Past KEEP_ALL samples the figures are drawn from the decimated history, and the
    comparison figure still marks the largest gap at its instant."""
    monkeypatch.setattr(history, "KEEP_ALL", 50)
    monkeypatch.setattr(history, "BUCKETS", 20)
    seen = {}
    from kinacc.report import plot

    original = plot.compare_figure

    def spy(hist, marks=None, display=None, summary=None):
        seen["history"], seen["summary"] = hist, summary
        return original(hist, marks, display, summary)

    monkeypatch.setattr(plot, "compare_figure", spy)
    figure = tmp_path / "c.png"
    run("compare", "fanuc", "--intervals", "2000", "--plot", str(figure), "-q")
    assert figure.stat().st_size > 10_000
    kept, summary = seen["history"], seen["summary"]
    assert len(kept.t) < 600 and summary.samples == 2001
    for at in summary.at[np.isfinite(summary.at)]:
        assert at in kept.t
    run("solve", "fanuc", "--intervals", "2000", "--plot", str(tmp_path / "s.png"), "-q")
    assert (tmp_path / "s.png").stat().st_size > 10_000


@pytest.mark.parametrize("command", ["check", "branches"])
def test_check_and_branches_output_never_replaces_the_linkage_file(command, tmp_path):
    """--output is checked against the linkage file as solve's is (before, `check FILE -o FILE`
    replaced the linkage file with its table)."""
    import shutil

    from kinacc.input.catalog import linkage_dir

    linkage = tmp_path / "four-bar.yaml"
    shutil.copy(linkage_dir() / "planar-four-bar.yaml", linkage)
    before = linkage.read_bytes()
    result = CliRunner().invoke(main, [command, str(linkage), "-o", str(linkage), "-q"])
    assert result.exit_code == 2, result.output
    assert result.stderr.strip() == (f"kinacc: error: {linkage}: --output would overwrite the "
                                     "linkage file; give another file name")
    assert linkage.read_bytes() == before
