"""Serial arms whose end-effector task is not square: a redundant 7R arm (more unknown pairs
than task equations) is an input error with the counts; with one pair prescribed beside the
pose it is solved, and its solution is checked against an independent forward kinematics
(plain DH products written here) and against central differences of its positions."""

from __future__ import annotations

import math

import numpy as np
import pytest
from click.testing import CliRunner

import kinacc
from kinacc.cli import main
from tests.conftest import write

DH_7R = [  # distal DH rows: d, a, alpha (theta is the joint variable)
    (300, 0, math.pi / 2), (0, 0, -math.pi / 2), (400, 0, math.pi / 2), (0, 0, -math.pi / 2),
    (400, 0, math.pi / 2), (0, 0, -math.pi / 2), (100, 0, 0)]

ARM_7R = """name: 7R arm
units: {length: mm, angle: rad}
dh:
  convention: distal
  columns: [i, theta, d, a, alpha]
  rows:
    - [1, theta1, 300, 0, pi/2]
    - [2, theta2, 0, 0, -pi/2]
    - [3, theta3, 400, 0, pi/2]
    - [4, theta4, 0, 0, -pi/2]
    - [5, theta5, 400, 0, pi/2]
    - [6, theta6, 0, 0, -pi/2]
    - [7, theta7, 100, 0, 0]
motion:
  time: {start: 0, stop: 1, intervals: 20}
INPUTS  end_effector:
    position: [300 + 50*sin(t), 100, 500]
    orientation: {rpy: [pi, 0.2*t, 0]}
"""


def arm(tmp_path, inputs: str = "") -> str:
    return write(tmp_path, ARM_7R.replace("INPUTS", f"  inputs: {inputs}\n" if inputs else ""))


def _dh(theta, d, a, alpha):
    ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
    return np.array([[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st],
                     [0, sa, ca, d], [0, 0, 0, 1]])


def forward(q) -> np.ndarray:
    """T_07 = Π RotZ(θ_i) TransZ(d_i) TransX(a_i) RotX(α_i): written here, not kinacc's."""
    T = np.eye(4)
    for theta, (d, a, alpha) in zip(q, DH_7R):
        T = T @ _dh(theta, d, a, alpha)
    return T


def target(t) -> np.ndarray:
    """The pose the file prescribes: R = RotZ(yaw) RotY(pitch) RotX(roll), rpy = (π, 0.2 t, 0)."""
    roll, pitch = math.pi, 0.2 * t
    Rx = np.array([[1, 0, 0], [0, math.cos(roll), -math.sin(roll)], [0, math.sin(roll), math.cos(roll)]])
    Ry = np.array([[math.cos(pitch), 0, math.sin(pitch)], [0, 1, 0], [-math.sin(pitch), 0, math.cos(pitch)]])
    T = np.eye(4)
    T[:3, :3] = Ry @ Rx
    T[:3, 3] = [300 + 50 * math.sin(t), 100, 500]
    return T


@pytest.mark.parametrize("command", ["solve", "branches", "check", "compare"])
def test_redundant_pose_task_is_an_input_error_with_the_counts(tmp_path, command):
    path = arm(tmp_path)
    result = CliRunner().invoke(main, [command, path])
    assert result.exit_code == 2, result.output
    message = result.output.strip()
    assert len(message.splitlines()) == 1
    assert f"{path}:17: key 'motion.end_effector': 7 unknown pairs but 6 independent equations" in message
    assert "a continuum of solutions (the arm is redundant by 1)" in message
    # every joint but the elbow can be prescribed: the pose fixes the shoulder–wrist distance,
    # which fixes the elbow angle
    assert message.endswith("any one of 0-1, 1-2, 2-3, 4-5, 5-6, 6-7 will do")


def test_prescribing_a_pair_the_task_fixes_is_refused(tmp_path):
    result = CliRunner().invoke(main, ["solve", arm(tmp_path, "{3-4: 1.9}")])
    assert result.exit_code == 2, result.output
    assert "the end-effector task already fixes the inputs 3-4, so 1 freedom stays undetermined" \
        in result.output


def test_driving_a_square_arm_beside_its_pose_is_refused(tmp_path):
    from tests.conftest import PUMA_DH_ROWS

    text = f"""name: PUMA
units: {{length: mm, angle: rad}}
dh:
  convention: distal
  columns: [i, theta, d, a, alpha]
  rows:
{PUMA_DH_ROWS}
motion:
  time: {{start: 0, stop: 1, intervals: 10}}
  inputs: {{1-2: 0.5}}
  end_effector:
    position: [450, -200, 100]
    orientation: {{rpy: [pi, 0, 0]}}
"""
    result = CliRunner().invoke(main, ["solve", write(tmp_path, text)])
    assert result.exit_code == 2, result.output
    assert ("the end-effector task has 6 independent equations and fixes 6 of the 6 pairs, but 1 "
            "is driven (1-2): the task over-determines the arm; remove 'inputs'") in result.output


def test_one_prescribed_pair_makes_the_7r_task_square_and_solved(tmp_path):
    linkage, motion = kinacc.load(arm(tmp_path, "{2-3: 0.3 + 0.1*t}"))
    result = kinacc.analyse(linkage, motion)
    t = result.t
    assert len(t) == 21
    np.testing.assert_allclose(result.q[:, 2], 0.3 + 0.1 * t, rtol=0, atol=1e-15)
    for k in range(len(t)):  # the solved pairs reach the prescribed pose (independent FK)
        reached, wanted = forward(result.q[k]), target(t[k])
        np.testing.assert_allclose(reached[:3, :3], wanted[:3, :3], atol=1e-10)
        np.testing.assert_allclose(reached[:3, 3], wanted[:3, 3], atol=1e-8)   # mm, 1e-11 relative


def test_7r_rates_are_the_derivatives_of_its_positions(tmp_path):
    """Central differences (h = 1e-4 s, truncation ~h² ≈ 1e-8 of the values) of the positions."""
    linkage, motion = kinacc.load(arm(tmp_path, "{2-3: 0.3 + 0.1*t}"))
    h, instants = 1e-4, [0.2, 0.5, 0.8]
    at = sorted(x + k * h for x in instants for k in (-1, 0, 1))
    result = kinacc.analyse(linkage, motion, at=at)
    q = result.q.reshape(len(instants), 3, -1)
    qd = result.qd.reshape(len(instants), 3, -1)[:, 1]
    qdd = result.qdd.reshape(len(instants), 3, -1)[:, 1]
    np.testing.assert_allclose((q[:, 2] - q[:, 0]) / (2 * h), qd, rtol=0, atol=1e-7)
    np.testing.assert_allclose((q[:, 2] - 2 * q[:, 1] + q[:, 0]) / h**2, qdd, rtol=0, atol=1e-4)


def test_7r_with_one_prescribed_pair_passes_check(tmp_path):
    result = CliRunner().invoke(main, ["check", arm(tmp_path, "{2-3: 0.3 + 0.1*t}")])
    assert result.exit_code == 0, result.output
    assert "all 8 checks pass" in result.output
