"""Bad input files: one line naming file, line and key, exit status 2, no traceback."""

from __future__ import annotations

import math

import pytest
from click.testing import CliRunner

from kinacc.cli import main
from kinacc.input.catalog import linkage_dir
from tests.conftest import write

FANUC = (linkage_dir() / "fanuc-200ib.yaml").read_text(encoding="utf-8")


def run(*args):
    return CliRunner().invoke(main, list(args))


def mutate(tmp_path, old, new, count=1):
    assert FANUC.count(old) >= 1, old
    return write(tmp_path, FANUC.replace(old, new, count))


def line_of(text, fragment):
    return text[: text.index(fragment)].count("\n") + 1


CASES = [
    # (old, new, expected fragments, key)
    ("name: FANUC-200iB\n", "", ["missing key 'name'"], None),
    ("  time: {start: 0, stop: 2*pi, intervals: 360}", "  tmie: {start: 0, stop: 2*pi, intervals: 360}",
     ["unknown key 'tmie'", "did you mean 'time'"], "motion.tmie"),
    ("intervals: 360", "intervals: yes", ["expected a whole number", "boolean"], "motion.time.intervals"),
    ("intervals: 360", "intervals: 0", ["must be at least 1"], "motion.time.intervals"),
    ("stop: 2*pi", "stop: two*pi", ["name 'two' is not allowed"], "motion.time.stop"),
    ("300 + 50*sin(t)", "__import__('os').system('ls')", ["not allowed"], "motion.end_effector.position[0]"),
    ("650 + 50*cos(t)", "650 + 50*cos(t) + foo(t)", ["foo"], "motion.end_effector.position[2]"),
    ("length: mm", "length: furlong", ["'furlong' is not one of", "mm"], "units.length"),
    ("angle: rad", "angle: degrees", ["'degrees' is not one of", "did you mean 'deg'"], "units.angle"),
    ("    - [3,    theta3,  0,   75,  -pi/2]\n", "", ["expected row i = 3", "missing"], "dh.rows[3][0]"),
    ("[2,    theta2,  0,   250, 0    ]", "[2,    theta2,  0,   250]", ["4 values", "5 columns"], "dh.rows[2]"),
    ("convention: proximal", "convention: craig", ["'craig' is not one of"], "dh.convention"),
    ("[sqrt(2)/2, sqrt(2)/2,  0]]", "[sqrt(2)/2, sqrt(2)/3,  0]]", ["not a rotation matrix", "|RᵀR − I|"],
     "motion.end_effector.orientation.matrix"),
    ("near: [0.7378150, -2.079407, 0.306659, 1.787951, -0.759903, -2.651654]",
     "near: [0.7378150, -2.079407, 0.306659]", ["expected 6 values"], "motion.branch.near"),
    ("[1,    theta1,  350", "[1,    theta1,  .nan", ["finite"], "dh.rows[1][2]"),
]


@pytest.mark.parametrize("old,new,fragments,key", CASES, ids=[c[2][0][:30] for c in CASES])
def test_bad_file(tmp_path, old, new, fragments, key):
    path = mutate(tmp_path, old, new)
    result = run("solve", path)
    assert result.exit_code == 2, result.output
    assert result.stdout == ""
    message = result.stderr.strip()
    assert len(message.splitlines()) == 1, message
    assert message.startswith(f"kinacc: error: {path}:"), message
    for fragment in fragments:
        assert fragment in message, message
    if key:
        assert f"key '{key}'" in message, message
    assert "Traceback" not in result.output


def test_line_number_points_at_the_key(tmp_path):
    text = FANUC.replace("intervals: 360", "intervals: -3")
    path = write(tmp_path, text)
    message = run("solve", path).stderr
    assert f"{path}:{line_of(text, 'intervals: -3')}:" in message


def test_yaml_syntax_error_gives_line_and_column(tmp_path):
    path = write(tmp_path, "name: x\nunits: {length: mm\nmotion: 1\n")
    result = run("solve", path)
    assert result.exit_code == 2
    assert "YAML syntax error, column" in result.stderr
    assert f"{path}:" in result.stderr


def test_missing_file_and_unknown_name():
    result = run("solve", "no/such/file.yaml")
    assert result.exit_code == 2 and "no such file" in result.stderr
    result = run("compare", "fanuk")
    assert result.exit_code == 2 and "did you mean 'fanuc'" in result.stderr


def test_undefined_expression_is_an_analysis_error_naming_the_instant(tmp_path):
    path = mutate(tmp_path, "650 + 50*cos(t)", "650 + 50*cos(t) + 1/(t - 1)")
    result = run("solve", path, "--intervals", "4", "--at", "1")
    assert result.exit_code == 1, result.output
    assert "at t = 1 s" in result.stderr and "division by zero" in result.stderr


def test_at_outside_the_motion_is_bad_usage():
    result = run("compare", "fanuc", "--at", "7")
    assert result.exit_code == 2
    assert "outside the motion's time range" in result.stderr


def test_unreachable_pose_is_an_analysis_failure(tmp_path):
    path = mutate(tmp_path, "300 + 50*sin(t)", "300 + 5000*sin(t)")
    result = run("solve", path, "--intervals", "20")
    assert result.exit_code == 1, result.output
    assert "at t = " in result.stderr and "out of reach" in result.stderr
    assert "Traceback" not in result.output


def test_a_whole_number_beyond_int64_in_a_motion_is_read_as_a_number(tmp_path):
    """YAML reads 1947111321950560360698936123457536 as a Python int that numpy cannot hold
    (np.isfinite raised TypeError: an internal error); it is a finite double like 1.947e36."""
    from kinacc.input.loader import load

    text = (linkage_dir() / "spherical-four-bar.yaml").read_text(encoding="utf-8")
    big = text.replace("3-4: 2*pi*t rad", "3-4: 1947111321950560360698936123457536")
    assert big != text
    path = write(tmp_path, big)
    _, motion = load(path)
    value, _, _ = motion.inputs[3].jet([0.0])
    assert value[0] == pytest.approx(1947111321950560360698936123457536 * math.pi / 180, rel=1e-15)
    result = run("solve", path, "--intervals", "4", "--format", "csv")
    assert result.exit_code == 0 and "internal error" not in result.output, result.output
