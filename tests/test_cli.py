"""The command-line contract of cli.md: commands, help, JSON and CSV shapes, exit statuses."""

from __future__ import annotations

import csv
import io
import json
import math

import click
import pytest
from click.testing import CliRunner

from kinacc.cli import main


def run(*args):
    return CliRunner().invoke(main, list(args))


def commands():
    return sorted(main.commands)


def test_required_commands_exist():
    assert {"solve", "compare", "examples", "branches"} <= set(main.commands)


@pytest.mark.parametrize("name", commands())
def test_every_command_has_help_with_an_example(name):
    result = run(name, "--help")
    assert result.exit_code == 0
    assert "Examples:" in result.output
    assert f"kinacc {name}" in result.output or name == "examples"


def test_top_level_help_and_version():
    result = run("--help")
    assert result.exit_code == 0 and "Examples:" in result.output
    for name in commands():
        assert name in result.output
    result = run("--version")
    assert result.exit_code == 0 and "kinacc" in result.output


def test_examples_lists_shipped_linkages_with_aliases():
    result = run("examples")
    assert result.exit_code == 0
    assert "fanuc-200ib (fanuc)" in result.output
    assert "spherical-four-bar (four-bar)" in result.output


def test_json_without_at_holds_every_grid_instant():
    result = run("solve", "four-bar", "--format", "json", "--intervals", "36")
    assert result.exit_code == 0
    doc = json.loads(result.stdout)  # stdout holds nothing but the document
    assert doc["linkage"] == "spherical four-bar"
    assert doc["units"] == {"length": "mm", "angle": "rad", "time": "s"}
    assert len(doc["samples"]) == 37
    assert [s["t"] for s in doc["samples"]] == pytest.approx([k / 36 for k in range(37)])
    for sample in doc["samples"]:
        assert [j["name"] for j in sample["joints"]] == ["4-1", "1-2", "2-3", "3-4"]
        for joint in sample["joints"]:
            assert joint["type"] == "R"
            for key in ("position", "velocity", "acceleration"):
                assert isinstance(joint[key], float)
            assert math.isclose(math.hypot(*joint["axis"]), 1.0, rel_tol=1e-12)
            vector = joint["adams_style"]["vector"]
            assert joint["adams_style"]["magnitude"] == pytest.approx(math.hypot(*vector), rel=1e-12)
            # the axial component of the Adams-style vector is the relative acceleration
            axial = sum(a * s for a, s in zip(vector, joint["axis"]))
            assert axial == pytest.approx(joint["acceleration"], rel=1e-9, abs=1e-12)


def test_csv_header_and_rows():
    result = run("compare", "fanuc", "--format", "csv", "--at", "0", "--at", "3.6")
    assert result.exit_code == 0
    rows = list(csv.reader(io.StringIO(result.stdout)))
    assert rows[0][:7] == ["t", "joint", "type", "position", "velocity", "acceleration", "adams_magnitude"]
    assert len(rows) == 1 + 2 * 6
    assert [r[1] for r in rows[1:7]] == ["0-1", "1-2", "2-3", "3-4", "4-5", "5-6"]
    assert {r[0] for r in rows[1:]} == {"0.0", "3.6"}
    json_doc = json.loads(run("compare", "fanuc", "--format", "json", "--at", "3.6").stdout)
    row = rows[7 + 1]  # t = 3.6, pair 1-2
    joint = json_doc["samples"][0]["joints"][1]
    assert float(row[5]) == joint["acceleration"]
    assert float(row[6]) == joint["adams_style"]["magnitude"]


def test_at_off_the_grid_is_exact_not_interpolated():
    """3.6 s lies between grid instants (2π/360 apart): its values equal those obtained with a
    grid that contains 3.6 exactly (intervals chosen so that 3.6 is a node)."""
    off = json.loads(run("solve", "four-bar", "--format", "json", "--at", "0.35",
                         "--intervals", "37").stdout)
    on = json.loads(run("solve", "four-bar", "--format", "json", "--intervals", "20").stdout)
    on_sample = next(s for s in on["samples"] if abs(s["t"] - 0.35) < 1e-12)
    for a, b in zip(off["samples"][0]["joints"], on_sample["joints"]):
        assert a["acceleration"] == pytest.approx(b["acceleration"], rel=1e-10)


def test_table_output_names_units_and_explains():
    result = run("compare", "fanuc", "--at", "3.6")
    assert result.exit_code == 0
    assert "rad/s²" in result.output
    assert "differs" in result.output and "agrees" in result.output
    assert "Ω_parent × ω s" in result.output


def test_usage_errors_exit_2():
    assert run("solve").exit_code == 2
    assert run("solve", "fanuc", "--format", "xml").exit_code == 2
    assert run("solve", "fanuc", "--intervals", "0").exit_code == 2
    assert run("frobnicate").exit_code == 2


def test_branch_option_selects_the_mirror_assembly():
    a = json.loads(run("solve", "four-bar", "--format", "json", "--at", "0").stdout)
    b = json.loads(run("solve", "four-bar", "--format", "json", "--at", "0", "--branch", "1").stdout)
    qa = [j["position"] for j in a["samples"][0]["joints"]][:3]
    qb = [j["position"] for j in b["samples"][0]["joints"]][:3]
    assert qb == pytest.approx([-x for x in qa], rel=1e-9)
    bad = run("solve", "four-bar", "--branch", "7")
    assert bad.exit_code == 2 and "there are 2 solutions" in bad.stderr


def test_branches_marks_the_followed_solution():
    result = run("branches", "four-bar", "--format", "json")
    assert result.exit_code == 0
    listing = json.loads(result.stdout)
    assert len(listing["solutions"]) == 2
    chosen = listing["solutions"][listing["selected"]]["positions"]
    assert chosen[:3] == pytest.approx([-1.03826786, -1.67277542, 1.77267647], abs=1e-8)


def test_intervals_ceiling_is_the_loaders():
    from kinacc import cli
    from kinacc.input import limits, loader

    assert cli.MAX_INTERVALS == loader.MAX_INTERVALS == limits.MAX_INTERVALS
    for command in ("solve", "compare", "check", "reconcile"):
        args = [command, "fanuc"] + (["x.csv"] if command == "reconcile" else [])
        result = run(*args, "--intervals", str(10**23))
        assert result.exit_code == 2 and "Traceback" not in result.output


@pytest.mark.parametrize("fmt", ["table", "csv"])
def test_a_reader_that_stops_early_is_not_a_failure(fmt):
    """``kinacc solve fanuc | head -1``: the closed pipe ends the run with status 0 and no
    message (361 tables or rows are far more than a pipe buffer holds)."""
    import subprocess
    import sys

    script = (f"{sys.executable} -m kinacc.cli solve fanuc --format {fmt} | head -1 > /dev/null;"
              " echo ${PIPESTATUS[0]}")
    out = subprocess.run(["bash", "-c", script], capture_output=True, text=True, cwd="/",
                         timeout=120)
    assert out.stdout.strip() == "0", out.stderr
    assert out.stderr == ""
