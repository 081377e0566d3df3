"""Tables piped to a file or another program: every line whole (no hard wrap at a terminal
width that is not there), no trailing spaces; COLUMNS, when set, is honoured."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest
from click.testing import CliRunner

from kinacc.cli import main
from tests.conftest import ROOT

EXPORT = str(ROOT / "tests" / "data" / "four_bar_relative_rad.csv")

#: Every command that prints a table, with arguments that keep it short.
COMMANDS = [
    ["solve", "planar-four-bar", "--at", "0.3", "--points", "Ocoupler+[60,0,0]", "--links"],
    ["solve", "fanuc", "--at", "3.6"],
    ["compare", "planar-four-bar", "--at", "0.3"],
    ["compare", "fanuc", "--intervals", "36"],
    ["branches", "fanuc", "--at", "0"],
    ["check", "four-bar", "--samples", "3", "--intervals", "36"],
    ["reconcile", "four-bar", EXPORT],
]


def _run(args, columns=None):
    env = {"COLUMNS": columns}          # None: not set at all
    result = CliRunner().invoke(main, args, env=env)
    assert result.exit_code == 0, result.output
    return result.stdout


@pytest.mark.parametrize("args", COMMANDS, ids=[" ".join(a[:2]) for a in COMMANDS])
def test_piped_tables_are_unwrapped_and_have_no_trailing_spaces(args):
    piped = _run(args)
    lines = piped.split("\n")
    assert all(line == line.rstrip() for line in lines)
    assert piped == _run(args, "1000")   # laid out as in an unlimited width
    narrow = _run(args, "70")            # COLUMNS is honoured
    assert all(len(line) <= 70 for line in narrow.split("\n")), max(narrow.split("\n"), key=len)
    assert all(line == line.rstrip() for line in narrow.split("\n"))


def test_a_real_pipe_keeps_long_lines_whole():
    """The issue's example: 'I on link rocker, J on link coupler' was cut at 100 columns."""
    env = {k: v for k, v in os.environ.items() if k != "COLUMNS"}
    out = subprocess.run([sys.executable, "-m", "kinacc", "compare", "planar-four-bar", "--at",
                          "0.3", "--scale", "1"], capture_output=True, text=True, env=env,
                         check=True, timeout=120)
    assert "I on link rocker, J on link coupler\n" in out.stdout
    longest = max(out.stdout.split("\n"), key=len)
    assert len(longest) > 100 and longest == longest.rstrip()
