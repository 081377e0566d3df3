"""The tables people read, display units, stdout hygiene, figure paths and progress."""

from __future__ import annotations

import io
import json
import math

import numpy as np
import pytest
from click.testing import CliRunner

from kinacc.analysis import analyse
from kinacc.cli import main
from kinacc.report import progress as progress_module
from kinacc.report.display import auto_scale, parse_scale, percent
from kinacc.report.table import EXPLANATION

# examples.md §1 at t = 3.6 s, in 10⁻³ rad/s² (5 decimals, as the table prints them)
FANUC_ALPHA = [-30.50859, 147.54125, -232.87469, 19.55033, 11.73188, -74.30334]
FANUC_ADAMS = [30.50859, 148.14448, 232.88889, 32.98274, 24.89147, 74.30334]


def run(*args, env=None):
    result = CliRunner().invoke(main, list(args), env={"COLUMNS": "100", **(env or {})})
    return result


def rows(text, names):
    """Table rows keyed by their first cell, for the given pair names (the tables end where the
    block of Adams function expressions begins)."""
    out = {}
    for line in text.split("\nIn Adams")[0].splitlines():
        cells = line.split()
        if cells and cells[0] in names:
            out[cells[0]] = cells
    return out


def test_compare_fanuc_fits_100_columns_and_explains_in_one_line():
    for args in (["compare", "fanuc"], ["compare", "fanuc", "--at", "3.6"]):
        result = run(*args)
        assert result.exit_code == 0, result.output
        lines = result.stdout.splitlines()
        assert max(len(line) for line in lines) <= 100
        assert EXPLANATION in lines           # the meaning of the difference, on one line
        # verdicts are not wrapped
        assert any(line.rstrip().endswith("agrees: adjacent to the fixed link") for line in lines)
        assert any(line.rstrip().endswith("agrees: link 6 does not rotate") for line in lines)


def test_compare_table_numbers_are_the_reference_values():
    result = run("compare", "fanuc", "--at", "3.6")
    assert result.exit_code == 0, result.output
    assert "in 10⁻³ rad/s²" in result.stdout          # auto scale: largest is 0.233 rad/s²
    table = rows(result.stdout, ["0-1", "1-2", "2-3", "3-4", "4-5", "5-6"])
    for j, name in enumerate(["0-1", "1-2", "2-3", "3-4", "4-5", "5-6"]):
        relative, adams, axial, perpendicular = (float(x) for x in table[name][1:5])
        # the table rounds to 5 decimals; the reference is rounded to 5 decimals
        assert relative == pytest.approx(FANUC_ALPHA[j], abs=1.01e-5)
        assert adams == pytest.approx(FANUC_ADAMS[j], abs=1.01e-5)
        assert axial == relative                         # α#·s = α, printed identically
        # |E| = √(|α#|² − α²) from the reference; rounding ±0.5e-5 propagates ×(|α#|+|α|)/|E|
        e = math.sqrt(max(FANUC_ADAMS[j] ** 2 - FANUC_ALPHA[j] ** 2, 0.0))
        assert perpendicular == pytest.approx(e, abs=1e-5 * (1 + (2 * FANUC_ADAMS[j]) / max(e, 1e-3)))
    assert table["3-4"][5:7] == ["68.7", "%"]           # 32.98274 / 19.55033 − 1
    assert table["0-1"][5:] == ["0", "%", "agrees:", "adjacent", "to", "the", "fixed", "link"]
    assert table["1-2"][-1] == "differs"


def test_summary_table_matches_the_library(fanuc):
    from kinacc.derive import verdict

    result = run("compare", "fanuc")
    assert result.exit_code == 0, result.output
    summary = verdict.summarise(verdict.compare(analyse(*fanuc)))
    table = rows(result.stdout, ["0-1", "3-4", "5-6"])
    assert float(table["3-4"][1]) == pytest.approx(1e3 * summary.largest[3], abs=1e-6)
    assert float(table["3-4"][2]) == pytest.approx(summary.at[3], abs=5e-6)
    assert float(table["3-4"][3]) == pytest.approx(100 * summary.share[3], abs=0.05)
    assert table["0-1"][1:3] == ["0", "—"]
    assert "361 samples" in result.stdout


def test_angle_unit_and_scale_change_only_the_display():
    rad = rows(run("compare", "fanuc", "--at", "3.6", "--scale", "1").stdout, ["3-4"])["3-4"]
    deg = run("compare", "fanuc", "--at", "3.6", "--angle-unit", "deg", "--scale", "1e-3")
    assert "in 10⁻³ deg/s²" in deg.stdout
    deg_row = rows(deg.stdout, ["3-4"])["3-4"]
    assert float(rad[1]) == pytest.approx(FANUC_ALPHA[3] * 1e-3, abs=1e-8)
    assert float(deg_row[1]) == pytest.approx(math.degrees(FANUC_ALPHA[3] * 1e-3) * 1e3, rel=1e-6)
    assert deg_row[5:7] == rad[5:7]                      # the relative difference has no unit


@pytest.mark.parametrize("command", [["compare", "fanuc", "--at", "3.6"],
                                     ["solve", "four-bar", "--intervals", "60"],
                                     ["compare", "four-bar", "--intervals", "60"]])
@pytest.mark.parametrize("fmt", ["json", "csv"])
def test_machine_output_is_byte_identical_with_display_options(command, fmt, tmp_path):
    plain = run(*command, "--format", fmt)
    styled = run(*command, "--format", fmt, "--angle-unit", "deg", "--scale", "1e-3", "--quiet")
    assert plain.exit_code == styled.exit_code == 0, plain.output + styled.output
    assert plain.stdout_bytes == styled.stdout_bytes
    assert styled.stderr == ""
    if fmt == "json":
        json.loads(plain.stdout)


def test_stdout_is_only_json_when_a_figure_is_written(tmp_path):
    path = tmp_path / "c.svg"
    result = run("compare", "four-bar", "--at", "0.35", "--format", "json", "--intervals", "60",
                 "--plot", str(path))
    assert result.exit_code == 0, result.output
    doc = json.loads(result.stdout)
    assert [s["t"] for s in doc["samples"]] == [0.35]
    assert path.exists() and result.stderr == ""


@pytest.mark.parametrize("option", ["--plot", "--plot-components"])
@pytest.mark.parametrize("target,message", [
    ("figure.jpg", "unknown figure format ('.jpg')"),
    ("figure", "unknown figure format (no suffix)"),
    ("missing/figure.png", "does not exist"),
    ("file.txt/figure.png", "is not a directory"),
])
def test_bad_figure_path_fails_before_the_analysis(tmp_path, monkeypatch, option, target, message):
    import kinacc.analysis

    (tmp_path / "file.txt").write_text("x")

    def no_analysis(*args, **kwargs):
        raise AssertionError("the analysis ran before the figure path was checked")

    monkeypatch.setattr(kinacc.analysis, "analyse", no_analysis)
    result = run("compare", "fanuc", option, str(tmp_path / target))
    assert result.exit_code == 2, result.output
    assert result.stderr.startswith("kinacc: error: ") and message in result.stderr
    assert result.stdout == ""


def test_failed_figure_leaves_existing_file_untouched(tmp_path, monkeypatch):
    from matplotlib.figure import Figure

    path = tmp_path / "figure.png"
    path.write_bytes(b"previous figure")

    def broken(self, *args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(Figure, "savefig", broken)
    result = run("compare", "four-bar", "--intervals", "30", "--plot", str(path))
    assert result.exit_code == 1  # the run failed; the usage was right (issue 19)
    assert "cannot write: no space left on the device" in result.stderr
    assert path.read_bytes() == b"previous figure"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["figure.png"]   # no temporary left
    assert result.stdout == ""


def test_figure_replaces_existing_file_and_keeps_its_mode(tmp_path):
    path = tmp_path / "figure.pdf"
    path.write_bytes(b"old")
    path.chmod(0o640)
    result = run("solve", "four-bar", "--intervals", "30", "--plot", str(path))
    assert result.exit_code == 0, result.output
    assert path.read_bytes()[:5] == b"%PDF-"
    assert path.stat().st_mode & 0o777 == 0o640
    assert sorted(p.name for p in tmp_path.iterdir()) == ["figure.pdf"]


def test_solve_table_shows_what_the_solution_satisfies():
    inverse = run("solve", "fanuc", "--at", "0")
    assert inverse.exit_code == 0, inverse.output
    # r(0) = (300, 200, 700) mm and the constant R_06 of examples.md
    assert "origin (300, 200, 700) mm" in inverse.stdout
    assert "orientation R = [[0, 0, 1], [0.707107, -0.707107, 0], [0.707107, 0.707107, 0]]" \
        in inverse.stdout
    forward = run("solve", "four-bar", "--at", "0.35")
    assert "inputs: 3-4 = 2*pi*t rad" in forward.stdout
    row = rows(forward.stdout, ["3-4"])["3-4"]
    assert row[1:3] == ["R", "input"]
    assert float(row[3]) == pytest.approx(2 * math.pi * 0.35, abs=1e-7)


def test_scale_option_parsing():
    assert parse_scale("auto") is None
    assert parse_scale("1e-3") == 1e-3 and parse_scale("0.001") == 1e-3 and parse_scale("1") == 1
    for bad in ("3e-3", "0", "-1e-3", "x", "inf"):
        with pytest.raises(ValueError, match="power of ten"):
            parse_scale(bad)
    result = run("compare", "fanuc", "--scale", "2")
    assert result.exit_code == 2 and "power of ten" in result.stderr
    assert auto_scale([0.2329, -0.03]) == 1e-3 and auto_scale([42.4]) == 1 and auto_scale([0]) == 1
    assert auto_scale([1234.0]) == 1e3
    assert percent(0.687067) == "68.7 %" and percent(0.0) == "0 %" and percent(math.inf) == "∞"


class FakeTTY(io.StringIO):
    def isatty(self):
        return True


def test_progress_bar_only_after_the_delay_and_only_on_a_terminal():
    clock = iter([0.0, 0.5, 0.9, 1.2, 1.3, 2.0]).__next__
    stream = FakeTTY()
    bar = progress_module.TerminalProgress("following", stream, delay=1.0, clock=clock)
    bar(1, 10)
    bar(2, 10)                                  # 0.9 s: still silent
    assert not bar.shown and stream.getvalue() == ""
    bar(3, 10)                                  # 1.2 s: the bar appears
    assert bar.shown and "following" in stream.getvalue()
    bar(10, 10)
    bar.close()
    assert "100%" in stream.getvalue()
    assert progress_module.progress_for("x", quiet=False, stream=io.StringIO()) is None
    assert progress_module.progress_for("x", quiet=True, stream=FakeTTY()) is None
    assert isinstance(progress_module.progress_for("x", quiet=False, stream=FakeTTY()),
                      progress_module.TerminalProgress)


def test_quick_analysis_shows_no_bar(four_bar):
    stream = FakeTTY()
    bar = progress_module.TerminalProgress("following", stream)   # real clock, 1 s delay
    analyse(*four_bar, intervals=20, progress=bar)
    bar.close()
    assert stream.getvalue() == ""


def test_follow_reports_every_step(four_bar):
    calls = []
    analyse(*four_bar, intervals=24, progress=lambda done, total: calls.append((done, total)))
    assert calls == [(k, 24) for k in range(1, 25)]


def test_no_progress_output_when_stderr_is_not_a_terminal():
    result = run("compare", "fanuc", "--intervals", "90")
    assert result.exit_code == 0 and result.stderr == ""
    assert np.isfinite(float(rows(result.stdout, ["3-4"])["3-4"][1]))


def test_unwritable_folder_fails_before_the_analysis(tmp_path, monkeypatch):
    """(Running as root, chmod cannot make a folder unwritable: the probe is made to fail.)"""
    import tempfile

    import kinacc.analysis

    def denied(*args, **kwargs):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(tempfile, "NamedTemporaryFile", denied)
    monkeypatch.setattr(kinacc.analysis, "analyse", lambda *a, **k: pytest.fail("analysis ran"))
    result = run("solve", "fanuc", "--plot", str(tmp_path / "s.png"))
    assert result.exit_code == 2
    assert "cannot write in the directory" in result.stderr and "Permission denied" in result.stderr


MIXED = """
name: P-R-R
units: {length: mm, angle: deg}
dh:
  convention: distal
  columns: [i, theta, d, a, alpha]
  rows:
    - [1, 0, d1, 50, 90]
    - [2, theta2, 0, 80, 90]
    - [3, theta3, 0, 60, 0]
motion:
  time: {start: 0, stop: 2, intervals: 40}
  inputs:
    0-1: 100*sin(t)
    1-2: 30*t + 10*t**2
    2-3: 40*t + 10*sin(t)
"""


def test_mixed_pairs_carry_their_units_in_the_cells(tmp_path):
    from tests.conftest import write

    path = write(tmp_path, MIXED)
    result = run("solve", path, "--at", "0.5", "--angle-unit", "deg", "--scale", "1")
    assert result.exit_code == 0, result.output
    table = rows(result.stdout, ["0-1", "1-2"])
    # prismatic: d1 = 100 sin t mm, untouched by --angle-unit; revolute: in deg
    # (8 significant digits on the column's largest value over the motion, ~100 mm: 6 decimals)
    assert float(table["0-1"][3]) == pytest.approx(100 * math.sin(0.5), abs=0.6e-6)
    assert float(table["0-1"][-2]) == pytest.approx(-100 * math.sin(0.5), abs=0.6e-6)
    assert table["0-1"][4] == "mm" and table["0-1"][-1] == "mm/s²"
    assert float(table["1-2"][3]) == pytest.approx(30 * 0.5 + 10 * 0.25, abs=1e-6)
    assert table["1-2"][4] == "deg" and table["1-2"][-1] == "deg/s²"
    compare = run("compare", path, "--at", "0.5")
    assert rows(compare.stdout, ["0-1"])["0-1"][-4:] == ["no", "angular", "acceleration", "(prismatic)"]
    assert rows(compare.stdout, ["1-2"])["1-2"][-5:] == ["link", "1", "does", "not", "rotate"]


def test_figures_of_a_linkage_with_a_prismatic_pair(tmp_path):
    from matplotlib.image import imread

    from tests.conftest import write

    path = write(tmp_path, MIXED)
    for args in (["compare", path, "--plot", str(tmp_path / "c.png"),
                  "--plot-components", str(tmp_path / "e.png")],
                 ["solve", path, "--plot", str(tmp_path / "s.png")]):
        result = run(*args)
        assert result.exit_code == 0, result.output
    for name in ("c.png", "e.png", "s.png"):
        assert imread(str(tmp_path / name)).shape[0] > 400
