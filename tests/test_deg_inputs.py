"""Angles in deg files: each input with its unit (and value, rate) in the table's header, and
one warning when a deg file's input is written like radians."""

from __future__ import annotations

import pytest
from click.testing import CliRunner

from kinacc.cli import main
from kinacc.input.units import looks_like_radians, outside_calls
from tests.conftest import write

FOUR_BAR = """name: planar four-bar
units: {{length: mm, angle: {angle}}}
fixed: ground
pairs:
  - {{name: O2, type: R, joins: [ground, crank],   axis: [0, 0, 1], point: [0, 0, 0]}}
  - {{name: A,  type: R, joins: [crank, coupler],  axis: [0, 0, 1], point: [40, 0, 0]}}
  - {{name: B,  type: R, joins: [coupler, rocker], axis: [0, 0, 1],
     point: [410/3, sqrt(6400 - (110/3)**2), 0]}}
  - {{name: O4, type: R, joins: [ground, rocker],  axis: [0, 0, 1], point: [100, 0, 0]}}
motion:
  time: {{start: 0, stop: 1, intervals: 36}}
  inputs: {{O2: "{input}"}}
"""


@pytest.mark.parametrize("source, radians", [
    ("2*pi*t", True), ("pi/4 + t", True), ("(2*pi)*t", True), ("t*pi", True),
    ("360*t", False), ("90*sin(2*pi*t)", False), ("45*sin(pi*t)", False), ("10*t", False),
    ("180*t/2 + cos(pi*t)", False), ("spin*t", False), ("pi2*t", False),
    ("30*sin(atan2(1, pi)*t) + pi", True), ("(atan2(1, 2) - 0.3)*180/pi + 10*t", False),
    ("q0*180 / pi", False), ("pi*180/pi", True),
])
def test_radian_looking_expressions(source, radians):
    assert looks_like_radians(source) is radians


def test_outside_calls_keeps_plain_parentheses():
    assert outside_calls("90*sin(2*pi*(t+1))") == "90*sin()"
    assert outside_calls("(2*pi)*t") == "(2*pi)*t"


def _run(tmp_path, angle, source, *args):
    path = write(tmp_path, FOUR_BAR.format(angle=angle, input=source))
    return path, CliRunner().invoke(main, [*args[:1], path, *args[1:]], env={"COLUMNS": "100"})


@pytest.mark.parametrize("args", [
    ("solve", "--at", "0.1", "--at", "0.2"),
    ("solve", "--format", "json", "--intervals", "3"),
    ("compare",),
    ("compare", "--at", "0.5", "--format", "csv"),
])
def test_a_deg_file_driven_like_radians_is_warned_once(tmp_path, args):
    path, result = _run(tmp_path, "deg", "2*pi*t", *args)
    assert result.exit_code == 0, result.output
    warnings = [line for line in result.stderr.splitlines() if "warning" in line]
    assert len(warnings) == 1
    assert warnings[0].startswith(f"kinacc: warning: {path}:12: angles in this file are in deg")
    assert "'2*pi*t rad'" in warnings[0]


@pytest.mark.parametrize("angle, source", [("deg", "360*t"), ("rad", "2*pi*t"),
                                           ("deg", "2*pi*t rad"), ("deg", "30*sin(2*pi*t)"),
                                           ("deg", "0.5*180/pi + 360*t")])
def test_no_warning_when_the_unit_is_plain(tmp_path, angle, source):
    _, result = _run(tmp_path, angle, source, "solve", "--at", "0.1")
    assert result.exit_code == 0, result.output
    assert "warning" not in result.stderr


def test_the_header_shows_each_input_with_its_unit_value_and_rate(tmp_path):
    """10*t in a deg file is 10 deg/s: the header says so above a velocity column in rad/s
    (0.174533 = 10 π/180)."""
    _, result = _run(tmp_path, "deg", "10*t", "solve", "--at", "0.25")
    lines = result.stdout.splitlines()
    assert lines[:2] == ["planar four-bar — t = 0.25 s",
                         "inputs: O2 = 10*t deg (= 2.5 deg, 10 deg/s)"]
    assert "0.17453293" in result.stdout
    _, result = _run(tmp_path, "deg", "10*t", "compare", "--at", "0.25")
    assert result.stdout.splitlines()[1] == "inputs: O2 = 10*t deg (= 2.5 deg, 10 deg/s)"
    _, result = _run(tmp_path, "rad", "2*pi*t", "compare")
    assert result.stdout.splitlines()[1] == "inputs: O2 = 2*pi*t rad"
