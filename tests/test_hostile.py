"""Hostile input, round two (issue 19): one section per class, each driven through the command
line (``CliRunner``, or real processes where signals and file descriptors are involved).

Every number checked here is checked against an independent source: a closed form of the
linkage (the coaxial screw loop: slide = −pitch · screw angle), a second route through the
code (axis–angle against roll–pitch–yaw about the same axis), or finite differences.
"""

from __future__ import annotations

import json
import math
import re

import numpy as np
import pytest
from click.testing import CliRunner

from kinacc.cli import main
from tests.conftest import PLANAR_2R_HEAD, ROOT, write

LINKAGES = ROOT / "linkages"


def run(*args, **kwargs):
    return CliRunner().invoke(main, [str(a) for a in args], **kwargs)


def one_error_line(result, status):
    """The single ``kinacc: error:`` line of a failed run (and nothing on stdout)."""
    assert result.exit_code == status, result.output
    assert result.stdout == ""
    lines = result.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("kinacc: error: "), result.stderr
    assert "Traceback" not in result.stderr and "internal error" not in result.stderr
    return lines[0]


# --- 1. wrong numbers with exit 0 ------------------------------------------------------------
#: Three coaxial pairs on the z axis: the screw S turns and advances the screw link (pitch
#: 5 mm/rad), the slide P moves the slide along the axis, R turns the slide against the ground.
#: Closure: θ_S + θ_R ≡ 0 (mod 2π) and s_P = −5 θ_S exactly, so every assembly θ_S = −θ_R + 2πk
#: is a different configuration (its slide differs by 10π mm): the H angle is not periodic.
SCREW_LOOP = """name: screw loop
units: {length: mm, angle: deg}
fixed: ground
pairs:
  - {name: S, type: H, joins: [ground, screw], axis: [0, 0, 1], point: [100, 0, 0], pitch: 5}
  - {name: P, type: P, joins: [screw, slide], axis: [0, 0, 1]}
  - {name: R, type: R, joins: [slide, ground], axis: [0, 0, 1], point: [100, 0, 0]}
motion:
  time: {start: 0, stop: 1, intervals: 10}
  inputs: {R: 179 + 200*t}
"""
PITCH = 5.0


def test_every_listed_assembly_of_a_helical_loop_closes(tmp_path):
    path = write(tmp_path, SCREW_LOOP)
    listing = json.loads(run("branches", path, "--format", "json").stdout)
    solutions = [s["positions"] for s in listing["solutions"]]
    assert len(solutions) >= 2  # θ_S on both sides of ±π: the old wrap made one of them open
    for S, P, R in solutions:
        assert abs(P + PITCH * S) < 1e-9 * max(1.0, abs(P))           # slide = −pitch θ_S
        assert abs(math.remainder(S + R, 2 * math.pi)) < 1e-9          # rotations close
    assert len({round(S, 6) for S, _, _ in solutions}) == len(solutions)


def test_following_a_listed_helical_assembly_starts_on_it_and_stays_smooth(tmp_path):
    path = write(tmp_path, SCREW_LOOP)
    listing = json.loads(run("branches", path, "--format", "json").stdout)
    for index, (S0, P0, _) in enumerate(s["positions"] for s in listing["solutions"]):
        done = run("solve", path, "--branch", index, "--format", "json")
        assert done.exit_code == 0, done.output
        samples = json.loads(done.stdout)["samples"]
        S = np.array([s["joints"][0]["position"] for s in samples])
        P = np.array([s["joints"][1]["position"] for s in samples])
        assert abs(S[0] - S0) < 1e-9 and abs(P[0] - P0) < 1e-9
        np.testing.assert_allclose(P, -PITCH * S, rtol=0, atol=1e-9)
        # the slide moves at −pitch θ̇_S = pitch · 200°/s per sample of 0.1 s, no jump
        np.testing.assert_allclose(np.diff(P), PITCH * math.radians(200) * 0.1, rtol=1e-9)
    assert run("check", path, "--samples", 5).exit_code == 0


def test_periodicity_is_a_property_of_revolute_pairs_only():
    from kinacc.model.linkage import Pair

    eye = np.eye(4)
    assert Pair("r", "R", "a", "b", eye, eye).is_periodic
    assert not Pair("h", "H", "a", "b", eye, eye, pitch=1.0).is_periodic
    assert not Pair("p", "P", "a", "b", eye, eye).is_periodic


AXIS_ANGLE = re.compile(r"rpy: \[.*\]")


def _puma_with(orientation: str) -> str:
    text = (LINKAGES / "puma560.yaml").read_text(encoding="utf-8")
    return AXIS_ANGLE.sub(orientation, text)


def test_axis_angle_orientation_with_an_angle_of_t(tmp_path):
    """orientation: {axis: x, angle: φ(t)} is the same motion as rpy: [φ(t), 0, 0]."""
    phi = "pi - 0.3*sin(pi*t/2)"
    axis = write(tmp_path, _puma_with(f"axis: [2, 0, 0]\n      angle: {phi}"), "axis.yaml")
    rpy = write(tmp_path, _puma_with(f"rpy: [{phi}, 0, 0]"), "rpy.yaml")
    a = json.loads(run("solve", axis, "--format", "json", "--intervals", 20).stdout)["samples"]
    b = json.loads(run("solve", rpy, "--format", "json", "--intervals", 20).stdout)["samples"]
    for sa, sb in zip(a, b, strict=True):
        for ja, jb in zip(sa["joints"], sb["joints"], strict=True):
            for key in ("position", "velocity", "acceleration"):
                assert abs(ja[key] - jb[key]) <= 1e-9 * max(1.0, abs(jb[key]))
    assert run("check", axis, "--samples", 10).exit_code == 0  # finite differences agree


def test_axis_angle_rates_against_finite_differences():
    """ω = u φ̇ and α = u φ̈ against central differences of R(t) (vee(Ṙ Rᵀ)) and of ω; with
    h = 1e-4 s the truncation error h² |φ⁽³⁾| / 6 is ~1e-8 and the rounding 1e-16 / h ~1e-12,
    far below the 1e-6 asked."""
    from kinacc.model.expression import parse_expression
    from kinacc.model.motion import AxisAngleOrientation, Scaled

    u = np.array([1.0, 2.0, 2.0]) / 3.0
    orientation = AxisAngleOrientation(u, Scaled(parse_expression("0.7*sin(2*t) + t*t")))
    t = np.array([0.1, 0.8, 1.9])
    h = 1e-4
    R, omega, alpha = orientation.evaluate(t)
    Rp, omega_p, _ = orientation.evaluate(t + h)
    Rm, omega_m, _ = orientation.evaluate(t - h)
    Rdot = (Rp - Rm) / (2 * h)
    W = Rdot @ np.swapaxes(R, -1, -2)
    omega_fd = np.stack([W[:, 2, 1], W[:, 0, 2], W[:, 1, 0]], axis=-1)
    np.testing.assert_allclose(omega, omega_fd, rtol=0, atol=1e-6)
    np.testing.assert_allclose(alpha, (omega_p - omega_m) / (2 * h), rtol=0, atol=1e-6)
    np.testing.assert_allclose(np.cross(omega, u), 0.0, atol=1e-15)  # ω along the axis


POLE_ARM = PLANAR_2R_HEAD + """motion:
  time: {start: 0, stop: 2, intervals: 3}
  inputs: {0-1: "INPUT", 1-2: 10*t}
"""


@pytest.mark.parametrize("expression, at, message", [
    ("300 + 1/(t-1)", "1", ("'300 + 1/(t-1)' is undefined (division by zero) between the grid "
                            "instants 0.666667 and 1.33333 s")),
    ("tan(t) rad", "1.5708", ("'tan(t)' is undefined (tan has a pole at odd multiples of π/2) "
                              "between the grid instants 1.33333 and 2 s")),
    ("10*sqrt((t - 0.5)**2)", "0.5", ("is not twice differentiable (derivative of sqrt "
                                      "undefined at 0) between the grid instants 0 and 0.666667")),
    ("abs(sin(3*t))", "0", ("is not twice differentiable (abs of a quantity that reaches "
                            "zero: a kink)")),
    ("20*abs(t - 0.5)", "0.5", "(abs of a quantity that reaches zero: a kink) between the grid"),
    ("log(1.4 - t)", "1.4", ("(log of a non-positive number) between the grid instants 1.33333 "
                             "and 2 s")),
    ("asin(t - 0.3)", "1.3", "(asin outside [-1, 1]) between the grid instants 0.666667"),
])
def test_a_singularity_between_samples_is_found(tmp_path, expression, at, message):
    path = write(tmp_path, POLE_ARM.replace("INPUT", expression))
    for command in ("solve", "compare"):
        line = one_error_line(run(command, path), 1)
        assert line.startswith(f"kinacc: error: at t = {at} s: motion expression "), line
        assert message in line, line
    checked = run("check", path, "--format", "json")
    assert checked.exit_code == 1
    assert any(message in c.get("detail") or "" for c in json.loads(checked.stdout)["checks"])


@pytest.mark.parametrize("expression", [
    "30*t", "1/(2 + sin(t)*cos(t))", "sqrt(t*t + 1)", "100*(t - t + 1)/(t*t - 2*t + 1.5)",
    "atan2(t + 1, 2 - t)", "tan(t/2)", "exp(-t)*cos(5*t)", "(t + 1)**1.5", "abs(t + 1e-9)",
    "log10(t + 0.001)", "hypot(t, 1)",
])
def test_smooth_expressions_are_proved_smooth(tmp_path, expression):
    path = write(tmp_path, POLE_ARM.replace("INPUT", expression).replace("intervals: 3",
                                                                         "intervals: 7"))
    done = run("solve", path, "--format", "csv")
    assert done.exit_code == 0, done.output


def test_singularity_locates_the_pole_to_the_resolution():
    from kinacc.model.expression import parse_expression
    from kinacc.model.smoothness import RESOLUTION, singularity

    t, reason, lo, hi = singularity(parse_expression("1/(t - 0.123456789)"), 0.0, 1.0)
    assert lo <= 0.123456789 <= hi and hi - lo <= RESOLUTION and reason == "division by zero"
    t, reason, lo, hi = singularity(parse_expression("tan(t)"), 0.0, 2.0)
    assert lo <= math.pi / 2 <= hi
    assert singularity(parse_expression("tan(t)"), 0.0, 1.5) is None
    # the earliest of several
    t, *_ = singularity(parse_expression("1/(t - 0.7) + 1/(t - 0.2)"), 0.0, 1.0)
    assert abs(t - 0.2) < 1e-9


# --- 2. reads and work bounded ---------------------------------------------------------------
def _seconds(function):
    import time

    start = time.perf_counter()
    function()
    return time.perf_counter() - start


def test_reconcile_refuses_a_device_without_reading_it(tmp_path):
    link = tmp_path / "export.csv"
    link.symlink_to("/dev/zero")
    line = one_error_line(run("reconcile", "fanuc", link), 2)
    assert "is a device, not a CSV file" in line


def test_a_named_pipe_without_writer_does_not_block(tmp_path):
    """Real processes: open() of a FIFO blocks until a writer comes, unless O_NONBLOCK."""
    import os
    import subprocess
    import sys

    fifo = tmp_path / "export.csv"
    os.mkfifo(fifo)
    for args in (["reconcile", "fanuc", str(fifo)], ["solve", str(fifo)]):
        done = subprocess.run([sys.executable, "-m", "kinacc", *args], capture_output=True,
                              text=True, timeout=60, check=False)
        assert done.returncode == 2 and "the file is empty" in done.stderr, done.stderr


def test_a_linkage_through_a_pipe_is_read(tmp_path):
    """Process substitution (a FIFO with a writer) still works: the read waits for the data."""
    import os
    import subprocess
    import sys

    fifo = tmp_path / "arm.yaml"
    os.mkfifo(fifo)
    text = (LINKAGES / "fanuc-200ib.yaml").read_bytes()
    reader = subprocess.Popen([sys.executable, "-m", "kinacc", "solve", str(fifo), "--at", "1",
                               "--format", "csv"], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    with open(fifo, "wb") as handle:  # blocks until the reader has opened it
        handle.write(text)
    out, err = reader.communicate(timeout=60)
    assert reader.returncode == 0, err
    assert out.decode().count("\n") == 7


@pytest.mark.parametrize("header, message", [
    ("t," + ",".join(f"c{i}" for i in range(100_000)), "cells; the limit is 1000 columns"),
    ("t," + " " * 100_000 + "[deg/s^2]", "; the limit is 200"),
    ("t,1-2,2-3,1-2", "column 4 '1-2' repeats column 2"),
])
def test_export_headers_are_parsed_in_linear_time(tmp_path, header, message):
    path = tmp_path / "export.csv"
    path.write_text(header + "\n0,1,2,3\n")
    line = one_error_line(run("reconcile", "fanuc", path), 2)
    assert message in line


def test_wide_headers_cost_time_linear_in_their_width(tmp_path):
    """The duplicate check and the unit split within the limits: 1,000 columns of 200
    characters — the old quadratic checks took seconds at this size; measured, not asserted
    as a time (only a loose bound against a hang)."""
    path = tmp_path / "export.csv"
    cells = [f"{'c' * 150}{i:04d} [deg/s^2]" for i in range(999)]
    path.write_text("t," + ",".join(cells) + "\n")
    seconds = _seconds(lambda: run("reconcile", "fanuc", path))
    assert seconds < 30


def test_the_linkage_size_is_bounded_before_rows_are_read(tmp_path, monkeypatch):
    from kinacc.input import loader
    from kinacc.input.limits import MAX_PAIRS

    rows = "\n".join(f"    - [{i}, theta{i}, 0, 10, 0]" for i in range(1, MAX_PAIRS + 100))
    path = write(tmp_path, f"""name: chain
units: {{length: mm, angle: deg}}
dh:
  convention: distal
  columns: [i, theta, d, a, alpha]
  rows:
{rows}
motion:
  time: {{start: 0, stop: 1, intervals: 10}}
  inputs: {{}}
""")
    read = []
    monkeypatch.setattr(loader, "_dh_row", lambda *a: read.append(a))
    line = one_error_line(run("solve", path), 2)
    assert f"key 'dh.rows': the table has {MAX_PAIRS + 99} rows; the limit is {MAX_PAIRS} pairs" in line
    assert read == []


def test_error_lines_are_bounded(tmp_path):
    from kinacc.core.errors import MAX_MESSAGE

    links = "\n".join(f"  - {{name: p{i}, type: R, joins: [l{i}, m{i}], axis: [0, 0, 1], "
                      f"point: [0, 0, 0]}}" for i in range(150))
    path = write(tmp_path, f"""name: scattered
units: {{length: mm, angle: deg}}
fixed: ground
pairs:
  - {{name: g, type: R, joins: [ground, a], axis: [0, 0, 1], point: [0, 0, 0]}}
{links}
motion:
  time: {{start: 0, stop: 1, intervals: 10}}
  inputs: {{g: 10*t}}
""")
    line = one_error_line(run("solve", path), 2)
    assert "links 'l0', 'm0', 'l1', 'm1', 'l2', 'm2', 'l3', 'm3' and 292 more are not connected" in line
    assert len(line) < 300
    from kinacc.cli import printable

    long = printable("x" * 10 * MAX_MESSAGE)   # any message, whatever made it
    assert len(long) <= MAX_MESSAGE + 40 and long.endswith("(9000 more characters)")


# --- 3. lost files ---------------------------------------------------------------------------
@pytest.mark.parametrize("args, message", [
    (["--plot", "{linkage}"], "would overwrite the linkage file"),
    (["--plot", "{dir}/x.png", "-o", "{dir}/x.png"], "--plot and --output name the same file"),
    (["--plot", "{dir}/x.png", "-o", "{dir}/./x.png"], "--plot and --output name the same file"),
    (["-o", "{link}"], "--output would overwrite the linkage file"),
])
def test_an_output_path_may_not_be_an_input_or_another_output(tmp_path, args, message):
    linkage = tmp_path / "four-bar.png"  # a suffix --plot accepts: only the path check stops it
    linkage.write_text((LINKAGES / "planar-four-bar.yaml").read_text())
    (tmp_path / "link.json").symlink_to(linkage)
    before = linkage.read_bytes()
    names = {"linkage": linkage, "dir": tmp_path, "link": tmp_path / "link.json"}
    line = one_error_line(run("solve", linkage, *[a.format(**names) for a in args]), 2)
    assert message in line
    assert linkage.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["four-bar.png", "link.json"]


def test_compare_figures_must_differ(tmp_path):
    path = tmp_path / "f.png"
    line = one_error_line(run("compare", "four-bar", "--plot", path, "--plot-components", path), 2)
    assert "--plot-components and --plot name the same file" in line


# --- 4. signals ------------------------------------------------------------------------------
def _start_long_run(tmp_path):
    import os
    import subprocess
    import sys
    import time

    target = tmp_path / "long.json"
    process = subprocess.Popen([sys.executable, "-m", "kinacc", "solve", "fanuc", "--format",
                                "json", "--intervals", "400000", "-q", "-o", str(target)],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               env={k: v for k, v in os.environ.items() if k != "KINACC_DEBUG"})
    deadline = time.monotonic() + 60
    while not [p for p in tmp_path.iterdir() if p.name.endswith(".tmp")]:
        assert process.poll() is None and time.monotonic() < deadline, process.communicate()
        time.sleep(0.05)
    return process


@pytest.mark.parametrize("signal_name, status", [("SIGINT", 130), ("SIGTERM", 143),
                                                 ("SIGHUP", 129)])
def test_a_signal_ends_the_run_cleanly_and_removes_the_temporary_file(tmp_path, signal_name,
                                                                      status):
    import signal

    process = _start_long_run(tmp_path)
    process.send_signal(getattr(signal, signal_name))
    out, err = process.communicate(timeout=60)
    assert process.returncode == status, err
    assert err == "kinacc: interrupted\n" and out == ""
    assert list(tmp_path.iterdir()) == []  # neither the temporary file nor a partial output


def test_keyboard_interrupt_in_a_command_is_status_130(monkeypatch):
    from kinacc import analysis

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(analysis, "analyse", interrupted)
    result = run("compare", "four-bar", "--at", "0.1")
    assert result.exit_code == 130 and result.stderr == "kinacc: interrupted\n"


@pytest.mark.skipif(not __import__("os").path.exists("/dev/full"), reason="needs /dev/full")
@pytest.mark.parametrize("fmt", ["table", "json", "csv"])
def test_a_full_stdout_is_one_clear_line(fmt):
    import subprocess
    import sys

    with open("/dev/full", "w") as full:
        done = subprocess.run([sys.executable, "-m", "kinacc", "solve", "four-bar", "--format",
                               fmt], stdout=full, stderr=subprocess.PIPE, text=True, timeout=60,
                              check=False)
    assert done.returncode == 1
    assert done.stderr == "kinacc: error: cannot write the output: no space left on the device\n"


def test_a_full_disk_with_output_is_status_1(tmp_path, monkeypatch):
    import errno
    import os

    from kinacc.report import export

    def full(*args, **kwargs):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(export, "write_csv", full)
    line = one_error_line(run("solve", "four-bar", "--format", "csv", "-o", tmp_path / "x.csv"), 1)
    assert line.endswith("x.csv: cannot write: no space left on the device")
    assert list(tmp_path.iterdir()) == []


# --- 5 and 6. names --------------------------------------------------------------------------
FOUR_BAR = """name: TITLE
units: {length: mm, angle: deg}
fixed: GROUND
pairs:
  - {name: CRANK_PAIR, type: R, joins: [GROUND, crank], axis: [0, 0, 1], point: [0, 0, 0]}
  - {name: A, type: R, joins: [crank, coupler], axis: [0, 0, 1], point: [40, 0, 0]}
  - {name: B, type: R, joins: [coupler, ROCKER], axis: [0, 0, 1],
     point: [410/3, sqrt(6400 - (110/3)**2), 0]}
  - {name: O4, type: R, joins: [GROUND2, ROCKER], axis: [0, 0, 1], point: [100, 0, 0]}
motion:
  time: {start: 0, stop: 1, intervals: 36}
  inputs:
    CRANK_PAIR: 360*t
"""


def four_bar(title="planar four-bar", crank="O2", ground="ground", rocker="rocker",
             ground2=None):
    return (FOUR_BAR.replace("TITLE", title).replace("CRANK_PAIR", crank)
            .replace("GROUND2", ground2 or ground).replace("GROUND", ground)
            .replace("ROCKER", rocker))


@pytest.mark.parametrize("name, message", [
    ('"[link=https://example.org]x[/link]"', "the character '[' is not allowed in a name"),
    ('"[/bold]"', "the character '[' is not allowed in a name"),
    ('"a\\tb"', "the name holds a space"),
    ('"x\\u202Ey"', "the invisible or control character U+202E"),
    ('"x\\u2066y"', "the invisible or control character U+2066"),
    ('"$\\\\frac{a$"', "the character '$' is not allowed in a name"),
    ('"=1+2"', "the character '=' is not allowed"),
    ('"+1"', "the character '+' is not allowed"),
    ('"@SUM(A1)"', "the character '@' is not allowed"),
    ('"-1"', "a name may not start with '-'"),
    ('"O2 "', "the name ends with a space"),
    ('"a\\u200Bb"', "the invisible or control character U+200B"),
    ('""', "the name is empty"),
    ('"e\\u0301"', "is not in Unicode NFC form"),
    ("x" * 65, "the name has 65 characters; the limit is 64"),
])
def test_pair_names_outside_the_character_set_are_refused_at_load(tmp_path, name, message):
    path = write(tmp_path, four_bar(crank=name))
    for command in ("solve", "compare", "branches", "check"):
        line = one_error_line(run(command, path), 2)
        assert "key 'pairs[0].name': pair name '" in line and message in line, line


@pytest.mark.parametrize("name", ["0x1F", "012", "1_000", "1:30", ".inf", "on", "1e3", "0o17"])
def test_names_are_the_text_as_written(tmp_path, name):
    """YAML 1.1 number (and boolean) forms stay text: the CSV names the pair as the file."""
    path = write(tmp_path, four_bar(crank=name, ground=name + "g"))
    done = run("solve", path, "--at", "0.25", "--format", "csv")
    assert done.exit_code == 0, done.output
    assert done.stdout.splitlines()[1].split(",")[1] == name
    table = run("compare", path, "--at", "0.25")
    assert table.exit_code == 0 and f"\n{name} " in table.stdout


def test_links_010_and_8_are_two_links(tmp_path):
    """YAML 1.1 reads 010 as the octal 8: the two grounds were merged and this open chain
    was solved as a four-bar, exit 0. As written they are two links: a serial chain."""
    path = write(tmp_path, four_bar(ground="010", ground2="8"))
    line = one_error_line(run("solve", path), 2)
    assert "forward analysis of a serial chain drives every pair; missing: A, B, O4" in line
    merged = write(tmp_path, four_bar(ground="010"), "merged.yaml")
    assert run("solve", merged, "--format", "csv").exit_code == 0


@pytest.mark.parametrize("a, b", [("O2", "o2"), ("ﬁx", "fix"), ("C2", "Ｃ2")])
def test_look_alike_pair_names_are_refused(tmp_path, a, b):
    path = write(tmp_path, four_bar(crank=a).replace("name: O4,", f"name: {b},"))
    line = one_error_line(run("solve", path), 2)
    assert f"pair name '{b}' looks like pair name '{a}'" in line


def test_a_title_with_markup_and_tex_is_written_literally(tmp_path):
    title = "[link=https://example.org]x[/link] $\\frac{a$ [/bold]"
    path = write(tmp_path, four_bar(title=f"'{title}'"))
    for command in (["compare", path, "--at", "0.1"], ["solve", path, "--at", "0.1"],
                    ["compare", path]):
        done = run(*command)
        assert done.exit_code == 0, done.output
        assert done.stdout.startswith(title), done.stdout[:200]
    figure = tmp_path / "f.svg"
    done = run("compare", path, "--plot", figure, "--intervals", "12")
    assert done.exit_code == 0, done.output
    assert figure.stat().st_size > 0


@pytest.mark.parametrize("title, message", [
    ('"x\\u202Ey"', "U+202E"), ('"a\\nb"', "a name must be on one line"), ('"  "', "the name is empty"),
])
def test_linkage_titles_are_one_printable_line(tmp_path, title, message):
    line = one_error_line(run("solve", write(tmp_path, four_bar(title=title))), 2)
    assert "key 'name'" in line and message in line, line


# --- 7. tolerances relative to the linkage's scale -------------------------------------------
def _scaled_fanuc(factor: float) -> str:
    text = (LINKAGES / "fanuc-200ib.yaml").read_text(encoding="utf-8")
    for old, new in (("theta1,  350, 150,", f"theta1,  {350 * factor:g}, {150 * factor:g},"),
                     ("theta2,  0,   250,", f"theta2,  0,   {250 * factor:g},"),
                     ("theta3,  0,   75,", f"theta3,  0,   {75 * factor:g},"),
                     ("theta4,  290, 0,", f"theta4,  {290 * factor:g}, 0,"),
                     ("theta6,  80,", f"theta6,  {80 * factor:g},"),
                     ("position: [300 + 50*sin(t), 200, 650 + 50*cos(t)]",
                      (f"position: [{factor:g}*(300 + 50*sin(t)), {factor:g}*200, "
                       f"{factor:g}*(650 + 50*cos(t))]"))):
        assert old in text
        text = text.replace(old, new)
    return text


@pytest.mark.parametrize("factor", [1e6, 1e12, 1e-6])
def test_a_scaled_fanuc_gives_the_same_angles(tmp_path, factor):
    """Angles, rates and accelerations of a scaled arm are those of the arm (scale invariance)."""
    path = write(tmp_path, _scaled_fanuc(factor))
    scaled = run("solve", path, "--format", "json", "--intervals", 12)
    plain = run("solve", "fanuc", "--format", "json", "--intervals", 12)
    assert scaled.exit_code == 0, scaled.output
    for a, b in zip(json.loads(scaled.stdout)["samples"], json.loads(plain.stdout)["samples"],
                    strict=True):
        for ja, jb in zip(a["joints"], b["joints"], strict=True):
            for key in ("position", "velocity", "acceleration"):
                assert abs(ja[key] - jb[key]) <= 1e-7 * max(1.0, abs(jb[key])), (key, ja, jb)


PPP_GANTRY = """name: PPP gantry
units: {length: mm, angle: deg}
dh:
  convention: distal
  columns: [i, theta, d, a, alpha]
  rows:
    - [1, 0, d1, 0, -90]
    - [2, -90, d2, 0, -90]
    - [3, 0, d3, 0, 0]
motion:
  time: {start: 0, stop: 1, intervals: 100}
MOTION
"""


@pytest.mark.parametrize("motion", [
    "  inputs: {0-1: t*t, 1-2: t*t, 2-3: t*t}",
    ("  end_effector:\n    position: [t*t, t*t, t*t]\n"
     "    orientation: {matrix: [[0, 0, 1], [0, -1, 0], [1, 0, 0]]}"),
])
def test_a_gantry_without_offsets_is_followed(tmp_path, motion):
    """Every offset is zero: the length scale comes from the motion. Each slide is t² (the
    inverse: the end-effector at (t², t², t²) with this DH is d = t² for every pair)."""
    path = write(tmp_path, PPP_GANTRY.replace("MOTION", motion))
    done = run("solve", path, "--format", "json")
    assert done.exit_code == 0, done.output
    for sample in json.loads(done.stdout)["samples"]:
        t = sample["t"]
        for joint in sample["joints"]:
            assert abs(joint["position"] - t * t) < 1e-9
            assert abs(joint["velocity"] - 2 * t) < 1e-9
            assert abs(joint["acceleration"] - 2) < 1e-9
    assert run("check", path).exit_code == 0


# --- 8. non-finite results ------------------------------------------------------------------
def test_a_far_point_is_refused_and_json_stays_strict(tmp_path):
    line = one_error_line(run("solve", "fanuc", "--points", "O6+[1.7e308,1.7e308,1.7e308]",
                              "--at", "1", "--format", "json"), 2)
    assert "the point is more than" in line
    done = run("solve", "fanuc", "--points", "O6+[1e8,0,0]", "--at", "1", "--format", "json")
    assert done.exit_code == 0

    def refuse(name):
        raise ValueError(name)

    json.loads(done.stdout, parse_constant=refuse)  # no NaN, Infinity


def test_non_finite_point_motion_is_an_analysis_error_at_its_instant(monkeypatch, tmp_path):
    from kinacc.derive import points

    real = points.point_acceleration

    def overflowing(V, A_R, P):
        a = real(V, A_R, P)
        a[1:] = np.inf
        return a

    monkeypatch.setattr(points, "point_acceleration", overflowing)
    expected = "kinacc: error: at t = 2 s: the acceleration of point O3 is not a finite number"
    line = one_error_line(run("solve", "fanuc", "--points", "O3", "--at", "1", "--at", "2"), 1)
    assert line == expected
    # streamed JSON: to a file it is all or nothing (on stdout the lines before stay written)
    target = tmp_path / "out.json"
    line = one_error_line(run("solve", "fanuc", "--points", "O3", "--at", "1", "--at", "2",
                              "--format", "json", "-o", target), 1)
    assert line == expected and list(tmp_path.iterdir()) == []


# --- 9. internal errors ----------------------------------------------------------------------
@pytest.mark.parametrize("time, message", [
    ("{start: -1e308, stop: 1e308, intervals: 10}", "start -1e+308 s is beyond the limit"),
    ("{start: 0, stop: 1e-300, intervals: 10}", "the motion lasts 1e-300 s, less than the limit"),
    ("{start: 1e8, stop: 100000000.01, intervals: 10}", "less than the limit of 1e-09 s"),
])
def test_absurd_time_ranges_are_input_errors_at_motion_time(tmp_path, time, message):
    text = four_bar().replace("{start: 0, stop: 1, intervals: 36}", time)
    line = one_error_line(run("solve", write(tmp_path, text)), 2)
    assert "key 'motion.time." in line and message in line, line


def test_an_overflowing_export_cell_is_an_input_error(tmp_path):
    path = tmp_path / "export.csv"
    path.write_text("t,1-2\n0,1e400\n")
    line = one_error_line(run("reconcile", "fanuc", path), 2)
    assert line.endswith("export.csv:2: column 2 '1-2': '1e400' is not a finite number")


# --- 10. messages ----------------------------------------------------------------------------
@pytest.mark.parametrize("args, message", [
    (["solve"], "kinacc: error: Missing argument 'NAME|FILE' (see 'kinacc solve --help')"),
    (["solve", "fanuc", "--format", "xml"], ("kinacc: error: Invalid value for '--format': "
                                             "'xml' is not one of 'table', 'json', 'csv' (see "
                                             "'kinacc solve --help')")),
    (["frobnicate"], "kinacc: error: No such command 'frobnicate' (see 'kinacc --help')"),
    (["compare", "fanuc", "--at", "x"], ("kinacc: error: Invalid value for '--at': name 'x' "
                                         "is not allowed in a constant")),
    (["solve", "fanuc", "--at", "1e309"], ("kinacc: error: Invalid value for '--at': number "
                                           "'1e309' is too large")),
])
def test_usage_errors_are_one_line(args, message):
    result = run(*args)
    assert result.exit_code == 2 and result.stdout == ""
    assert len(result.stderr.splitlines()) == 1 and result.stderr.startswith(message), result.stderr


def test_usage_errors_are_one_line_in_a_real_process():
    import subprocess
    import sys

    done = subprocess.run([sys.executable, "-m", "kinacc", "solve", "fanuc", "--frmat", "json"],
                          capture_output=True, text=True, timeout=60, check=False)
    assert done.returncode == 2 and done.stdout == ""
    assert done.stderr.startswith("kinacc: error: No such option '--frmat'")
    assert len(done.stderr.splitlines()) == 1


def test_a_flat_sum_is_not_nested(tmp_path):
    total = "+".join(["t"] * 59)
    path = write(tmp_path, POLE_ARM.replace("INPUT", total))
    done = run("solve", path, "--at", "1", "--format", "csv")
    assert done.exit_code == 0, done.output
    assert float(done.stdout.splitlines()[1].split(",")[3]) == pytest.approx(math.radians(59))
    deep = write(tmp_path, POLE_ARM.replace("INPUT", "+".join(["t"] * 202)), "deep.yaml")
    assert "more than 200 operations in a row" in one_error_line(run("solve", deep), 2)


def test_a_cr_only_export_is_read(tmp_path):
    path = tmp_path / "mac.csv"
    path.write_bytes(b"t,1-2\r0.5,0.1\r1,0.2\r")
    done = run("reconcile", "fanuc", path, "--format", "csv")
    assert done.exit_code == 0, done.output
    assert len(done.stdout.splitlines()) == 3


# --- --at expressions (issue 18, item 6) ----------------------------------------------------
def test_at_takes_expressions_like_the_files():
    by_expression = run("solve", "fanuc", "--at", "2*pi", "--at", "pi/3", "--format", "csv")
    by_number = run("solve", "fanuc", "--at", repr(2 * math.pi), "--at", repr(math.pi / 3),
                    "--format", "csv")
    assert by_expression.exit_code == 0, by_expression.output
    assert by_expression.stdout == by_number.stdout
    listing = run("branches", "fanuc", "--at", "pi/3", "--format", "json")
    assert json.loads(listing.stdout)["t"] == pytest.approx(math.pi / 3, rel=1e-15)


@pytest.mark.parametrize("typed, edge", [("1.0000000001", 1.0), ("-1e-10", 0.0),
                                         ("1 + 5e-10", 1.0)])
def test_instants_just_beyond_an_end_are_that_end(typed, edge):
    done = run("solve", "four-bar", "--at", typed, "--format", "csv")
    assert done.exit_code == 0, done.output
    assert float(done.stdout.splitlines()[1].split(",")[0]) == edge


@pytest.mark.parametrize("typed", ["1.000000002", "1 + 1e-6", "-0.5"])
def test_an_instant_outside_is_named_as_typed(typed):
    line = one_error_line(run("solve", "four-bar", "--at", typed), 2)
    assert f"--at {typed} is outside the motion's time range [0, 1] s" in line
    line = one_error_line(run("branches", "four-bar", "--at", typed), 2)
    assert f"--at {typed} is outside the motion's time range [0, 1] s" in line
