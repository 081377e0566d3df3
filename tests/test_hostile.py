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
from tests.conftest import ROOT, write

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


POLE_ARM = """name: planar 2R arm
units: {length: mm, angle: deg}
dh:
  convention: distal
  columns: [i, theta, d, a, alpha]
  rows:
    - [1, theta1, 0, 300, 0]
    - [2, theta2, 0, 200, 0]
motion:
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
    ("abs(sin(3*t))", "1.0472", ("is not twice differentiable (abs of a quantity that changes "
                                 "sign: a kink)")),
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
    "atan2(t + 1, 2 - t)", "tan(t/2)", "exp(-t)*cos(5*t)", "(t + 1)**1.5", "abs(t + 1)",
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
