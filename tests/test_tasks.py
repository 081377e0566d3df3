"""End-effector tasks beyond a serial arm's full pose (issue 15): the prescribed motion of any
link (a parallel mechanism's inverse task, a coupler path) and partial tasks (the tool point's
position only; the position and the direction of the tool axis, its spin free).

Every number is checked against a closed form written here (inverse kinematics of a 3R
positioning arm and of a five-bar, the leg lengths of a planar 3-RPR and their derivatives), a
forward kinematics written here (plain DH products), or central differences of the solved
positions; the count errors against their expected counts and places.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from click.testing import CliRunner

import kinacc
from kinacc.cli import main
from kinacc.input.catalog import linkage_dir
from kinacc.model.expression import parse_expression
from kinacc.model.motion import DirectionTarget, Scaled
from tests.conftest import FANUC_DH_ROWS, write

#: Central differences of order 8: offsets k = ±1…±4 and their weights for f′ and f″ (h = 1).
#: At H = 0.01 s (the motions' frequencies are at most 2 rad/s) the truncation, ~(2H)⁸/630 of
#: the derivative, is below 1e-16 relative, and the rounding, ~6 ε |f| / H² for f″, about 1e-11
#: of a leg length's acceleration: both far below the tolerances (1e-8).
H = 1e-2
D1 = {1: 4 / 5, 2: -1 / 5, 3: 4 / 105, 4: -1 / 280}
D2 = {0: -205 / 72, 1: 8 / 5, 2: -1 / 5, 3: 8 / 315, 4: -1 / 560}


def derivatives(f, t, h):
    """f′(t) and f″(t) of a function of an array of instants (each row an instant), by the
    8th-order central stencils (:data:`H`)."""
    offsets = np.arange(-4, 5)
    values = f((t[:, None] + offsets[None, :] * h).ravel()).reshape(len(t), 9, -1)
    d1 = sum(w * (values[:, 4 + k] - values[:, 4 - k]) for k, w in D1.items()) / h
    d2 = (D2[0] * values[:, 4] + sum(w * (values[:, 4 + k] + values[:, 4 - k])
                                    for k, w in D2.items() if k)) / h ** 2
    return d1, d2


def relative(a, b) -> float:
    """max |a − b| relative to max |b|."""
    return float(np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300))


# --- a 3-freedom positioning arm: position task, square -----------------------------------
ARM_3R = """name: 3R positioning arm
units: {length: mm, angle: rad}
dh:
  convention: proximal
  columns: [i, theta, d, a, alpha]
  rows:
    - [0, -, -, 0, 0]
    - [1, theta1, 0, 0, -pi/2]
    - [2, theta2, 0, 300, 0]
    - [3, theta3, 0, -, -]
tool: {translation: [250, 0, 0]}
motion:
  time: {start: 0, stop: 2*pi, intervals: 72}
  end_effector:
    position: [300 + 80*cos(t), 100 + 80*sin(t), -150 + 40*sin(2*t)]
  branch:
    near: [0.3, 0.2, 1.0]
"""
L2, L3 = 300.0, 250.0


def point_3r(t):
    t = np.asarray(t, dtype=float)
    return np.stack([300 + 80 * np.cos(t), 100 + 80 * np.sin(t), -150 + 40 * np.sin(2 * t)], -1)


def inverse_3r(t):
    """Closed-form inverse kinematics of the arm above (elbow θ3 > 0, shoulder facing the
    point): the tool point is ``(r cos θ1, r sin θ1, −h)`` with ``r = L2 c2 + L3 c23`` and
    ``h = L2 s2 + L3 s23`` (RotX(−π/2) maps the planar 2R's plane to the vertical one)."""
    p = point_3r(t)
    theta1 = np.arctan2(p[:, 1], p[:, 0])
    r, h = np.hypot(p[:, 0], p[:, 1]), -p[:, 2]
    c3 = (r ** 2 + h ** 2 - L2 ** 2 - L3 ** 2) / (2 * L2 * L3)
    theta3 = np.arccos(c3)
    theta2 = np.arctan2(h, r) - np.arctan2(L3 * np.sin(theta3), L2 + L3 * np.cos(theta3))
    return np.stack([theta1, theta2, theta3], axis=-1)


def test_3r_positioning_arm_follows_its_closed_form_inverse(tmp_path):
    linkage, motion = kinacc.load(write(tmp_path, ARM_3R))
    result = kinacc.analyse(linkage, motion)
    t = result.t
    assert np.max(np.abs(result.q - inverse_3r(t))) <= 1e-9 * math.pi
    qd, qdd = derivatives(inverse_3r, t, H)
    assert relative(result.qd, qd) <= 1e-8
    assert relative(result.qdd, qdd) <= 1e-8
    # the tool point reached, by the arm's own closed-form forward kinematics
    q = result.q
    r = L2 * np.cos(q[:, 1]) + L3 * np.cos(q[:, 1] + q[:, 2])
    h = L2 * np.sin(q[:, 1]) + L3 * np.sin(q[:, 1] + q[:, 2])
    reached = np.stack([r * np.cos(q[:, 0]), r * np.sin(q[:, 0]), -h], -1)
    assert np.max(np.abs(reached - point_3r(t))) <= 1e-9 * (L2 + L3)


# --- a planar 3-RPR parallel manipulator: loops + a pose task ----------------------------
BASE = np.array([[0, 400], [-200 * math.sqrt(3), -200], [200 * math.sqrt(3), -200]])
PLATFORM = np.array([[-60 * math.sqrt(3), 60], [0, -120], [60 * math.sqrt(3), 60]])


def platform_motion(t):
    """p, ṗ, p̈ and φ, φ̇, φ̈ of linkages/planar-3rpr.yaml's platform."""
    p = np.stack([30 * np.sin(t), 20 * np.sin(2 * t)], -1)
    pd = np.stack([30 * np.cos(t), 40 * np.cos(2 * t)], -1)
    pdd = np.stack([-30 * np.sin(t), -80 * np.sin(2 * t)], -1)
    return p, pd, pdd, 0.2 * np.sin(t), 0.2 * np.cos(t), -0.2 * np.sin(t)


def legs(t):
    """Closed form: ``l_i = |d_i|``, ``d_i = p + R b_i − a_i``; with ``c = R b_i``,
    ``ḋ = ṗ + φ̇ k × c``, ``d̈ = p̈ + φ̈ k × c − φ̇² c`` (planar), ``l̇ = d·ḋ / l`` and
    ``l̈ = (ḋ·ḋ + d·d̈ − l̇²) / l``. Returns l, l̇, l̈, each (N, 3)."""
    p, pd, pdd, phi, phid, phidd = platform_motion(np.asarray(t, dtype=float))
    c, s = np.cos(phi), np.sin(phi)
    out = []
    for a, b in zip(BASE, PLATFORM):
        rb = np.stack([c * b[0] - s * b[1], s * b[0] + c * b[1]], -1)
        perp = np.stack([-rb[:, 1], rb[:, 0]], -1)                  # k × (R b)
        d = p + rb - a
        dd = pd + phid[:, None] * perp
        ddd = pdd + phidd[:, None] * perp - (phid ** 2)[:, None] * rb
        length = np.linalg.norm(d, axis=-1)
        rate = np.einsum("ni,ni->n", d, dd) / length
        accel = (np.einsum("ni,ni->n", dd, dd) + np.einsum("ni,ni->n", d, ddd) - rate ** 2) / length
        out.append((length, rate, accel))
    return tuple(np.stack([o[k] for o in out], -1) for k in range(3))


def test_planar_3rpr_leg_lengths_follow_the_closed_form_along_the_whole_motion():
    linkage, motion = kinacc.load(str(linkage_dir() / "planar-3rpr.yaml"))
    result = kinacc.analyse(linkage, motion)
    index = [linkage.pair_index(f"leg{i}") for i in (1, 2, 3)]
    length, rate, accel = legs(result.t)
    assert relative(result.q[:, index], length) <= 1e-8
    assert relative(result.qd[:, index], rate) <= 1e-8
    assert relative(result.qdd[:, index], accel) <= 1e-8
    # every loop closes and the platform follows the pose (the solver's own residual, tight)
    assert np.max(result.residual) <= 1e-11
    # the base pairs turn with the legs: A_i = angle of d_i from its drawn angle
    base = [linkage.pair_index(f"A{i}") for i in (1, 2, 3)]
    assert np.max(np.abs(result.q[:, base] - leg_turns(result.t))) <= 1e-10
    qd, qdd = derivatives(leg_turns, result.t, H)
    assert relative(result.qd[:, base], qd) <= 1e-8
    assert relative(result.qdd[:, base], qdd) <= 1e-8


def leg_turns(t):
    """Each leg's turn from the drawing: ``atan2`` of ``d_i = p + R b_i − a_i`` minus its
    drawn angle (small here: no wrapping), (N, 3)."""
    p, _, _, phi, _, _ = platform_motion(np.asarray(t, dtype=float))
    c, s = np.cos(phi), np.sin(phi)
    out = []
    for a, b in zip(BASE, PLATFORM):
        d = p + np.stack([c * b[0] - s * b[1], s * b[0] + c * b[1]], -1) - a
        out.append(np.arctan2(d[:, 1], d[:, 0]) - math.atan2(b[1] - a[1], b[0] - a[0]))
    return np.stack(out, -1)


def _batched_and_per_sample(linkage, motion, intervals):
    """The batched continuation's path (as the analysis follows it) and the per-sample one,
    from the same start."""
    from kinacc.analysis import problem_for
    from kinacc.solve import batch
    from kinacc.solve.position import follow, prescribe

    problem = problem_for(linkage, motion)
    assert batch.batchable(problem)
    t = np.linspace(motion.grid.start, motion.grid.stop, intervals + 1)
    result = kinacc.analyse(linkage, motion, intervals=intervals)
    prescribed = prescribe(problem, motion, t)
    batched = batch.follow(problem, motion, prescribed, result.q[0])
    per_sample = follow(problem, motion, prescribed, result.q[0])
    return batched, per_sample, problem.column_weights()


def test_planar_3rpr_is_batched_as_the_per_sample_continuation():
    linkage, motion = kinacc.load(str(linkage_dir() / "planar-3rpr.yaml"))
    batched, per_sample, weights = _batched_and_per_sample(linkage, motion, 60)
    assert np.max(np.abs(per_sample - batched) / weights) <= 1e-9


# --- a five-bar whose coupler point follows a path: planar position task ------------------
FIVE_BAR = """name: five-bar coupler path
units: {length: mm, angle: deg}
fixed: ground
pairs:
  - {name: O1, type: R, joins: [ground, crank1],     axis: [0, 0, 1], point: [0, 0, 0]}
  - {name: A,  type: R, joins: [crank1, coupler1],   axis: [0, 0, 1], point: [-30, 30*sqrt(3), 0]}
  - {name: C,  type: R, joins: [coupler1, coupler2], axis: [0, 0, 1], point: [50, 30*sqrt(3) + sqrt(1700), 0]}
  - {name: B,  type: R, joins: [coupler2, crank2],   axis: [0, 0, 1], point: [130, 30*sqrt(3), 0]}
  - {name: O2, type: R, joins: [crank2, ground],     axis: [0, 0, 1], point: [100, 0, 0]}
end_effector: {link: coupler1, point: [50, 30*sqrt(3) + sqrt(1700), 0]}
motion:
  time: {start: 0, stop: 2*pi, intervals: 180}
  end_effector:
    position: [50 + 15*sin(t), 30*sqrt(3) + sqrt(1700) - 10 + 10*cos(t), 0]
"""
CRANK, COUPLER = 60.0, 90.0


def five_bar_cranks(t):
    """Closed form: each crank angle from the triangle (crank, coupler, distance to C), then
    the pair values relative to the drawing (crank 1 at 120°, crank 2 at 60°; O2 joins crank2
    to ground, so its value is minus crank 2's turn)."""
    t = np.asarray(t, dtype=float)
    cx, cy = 50 + 15 * np.sin(t), 30 * math.sqrt(3) + math.sqrt(1700) - 10 + 10 * np.cos(t)

    def angle(x, y):
        r = np.hypot(x, y)
        return np.arctan2(y, x), np.arccos((CRANK ** 2 + r ** 2 - COUPLER ** 2) / (2 * CRANK * r))

    base1, open1 = angle(cx, cy)
    base2, open2 = angle(cx - 100, cy)
    return np.stack([base1 + open1 - math.radians(120), -(base2 - open2 - math.radians(60))], -1)


def test_five_bar_coupler_path_follows_the_closed_form(tmp_path):
    linkage, motion = kinacc.load(write(tmp_path, FIVE_BAR))
    result = kinacc.analyse(linkage, motion)
    cranks = [linkage.pair_index("O1"), linkage.pair_index("O2")]
    assert np.max(np.abs(result.q[:, cranks] - five_bar_cranks(result.t))) <= 1e-9
    qd, qdd = derivatives(five_bar_cranks, result.t, H)
    assert relative(result.qd[:, cranks], qd) <= 1e-8
    assert relative(result.qdd[:, cranks], qdd) <= 1e-8


# --- a 5-axis task: position and tool direction, the spin prescribed as an input ------------
FIVE_AXIS = f"""name: FANUC 5-axis
units: {{length: mm, angle: rad}}
dh:
  convention: proximal
  columns: [i, theta, d, a, alpha]
  rows:
{FANUC_DH_ROWS}
motion:
  time: {{start: 0, stop: 2*pi, intervals: 90}}
  end_effector:
    position: [300 + 50*sin(t), 200, 650 + 50*cos(t)]
    direction: [1, 0.2*sin(t), 0.1]
  inputs: {{5-6: 0.3*sin(t)}}
  branch:
    near: [0.7378150, -2.079407, 0.306659, 1.787951, -0.759903, -2.651654]
"""
#: The FANUC's proximal DH rows (a_{{i−1}}, α_{{i−1}}, d_i), for a forward kinematics written here.
FANUC = [(0, 0, 350), (150, -math.pi / 2, 0), (250, 0, 0), (75, -math.pi / 2, 290),
         (0, math.pi / 2, 0), (0, -math.pi / 2, 80)]


def fanuc_frame(q):
    """T_06 = Π RotX(α_{i−1}) TransX(a_{i−1}) RotZ(θ_i) TransZ(d_i)."""
    T = np.eye(4)
    for theta, (a, alpha, d) in zip(q, FANUC):
        ca, sa, ct, st = math.cos(alpha), math.sin(alpha), math.cos(theta), math.sin(theta)
        T = T @ np.array([[ct, -st, 0, a], [st * ca, ct * ca, -sa, -sa * d],
                          [st * sa, ct * sa, ca, ca * d], [0, 0, 0, 1]])
    return T


def test_five_axis_task_points_the_tool_axis_and_its_rates_are_the_derivatives(tmp_path):
    linkage, motion = kinacc.load(write(tmp_path, FIVE_AXIS))
    result = kinacc.analyse(linkage, motion)
    t = result.t
    d = np.stack([np.ones_like(t), 0.2 * np.sin(t), 0.1 * np.ones_like(t)], -1)
    z = d / np.linalg.norm(d, axis=-1)[:, None]
    frames = np.array([fanuc_frame(q) for q in result.q])
    assert np.max(np.abs(frames[:, :3, 2] - z)) <= 1e-10
    p = np.stack([300 + 50 * np.sin(t), 200 + 0 * t, 650 + 50 * np.cos(t)], -1)
    assert np.max(np.abs(frames[:, :3, 3] - p)) <= 1e-9 * linkage.length_scale
    assert np.max(np.abs(result.q[:, 5] - 0.3 * np.sin(t))) == 0.0        # the spin: the input
    # rates: differences of the solved positions; accelerations: differences of the solved
    # rates (the positions' second differences would be limited by Newton's 1e-12 residual
    # over h²), at 12 instants
    at = t[3:-3:7]
    qd, _ = derivatives(lambda instants: kinacc.analyse(linkage, motion, at=list(instants)).q,
                        at, H)
    qdd, _ = derivatives(lambda instants: kinacc.analyse(linkage, motion, at=list(instants)).qd,
                         at, H)
    here = kinacc.analyse(linkage, motion, at=list(at))
    assert relative(here.qd, qd) <= 1e-8
    assert relative(here.qdd, qdd) <= 1e-8


def test_direction_target_derivatives_are_those_of_the_normalised_vector():
    vector = tuple(Scaled(parse_expression(text)) for text in ("1 + 0.3*sin(2*t)", "0.5*cos(t)",
                                                               "2 - t*t/10"))
    target = DirectionTarget(vector)
    t = np.linspace(0.1, 3.0, 17)

    def unit(instants):
        return target.evaluate(instants)[0]

    z, z_d, z_dd = target.evaluate(t)
    assert np.max(np.abs(np.linalg.norm(z, axis=-1) - 1)) <= 1e-15
    fd1, fd2 = derivatives(unit, t, H)
    assert relative(z_d, fd1) <= 1e-10
    assert relative(z_dd, fd2) <= 1e-8


@pytest.mark.parametrize("text", [ARM_3R, FIVE_BAR, FIVE_AXIS],
                         ids=["3r-position", "five-bar-path", "five-axis"])
def test_partial_tasks_are_batched_as_the_per_sample_continuation(tmp_path, text):
    """The batched Newton (its closure error and Jacobian of a partial task's rows) follows
    the per-sample path (:mod:`kinacc.solve.position`) to Newton's accuracy."""
    linkage, motion = kinacc.load(write(tmp_path, text))
    batched, per_sample, weights = _batched_and_per_sample(linkage, motion, 120)
    assert np.max(np.abs(per_sample - batched) / weights) <= 1e-9


# --- a pan-tilt head in the pairs form: the tool axis drawn along x by 'rotation' ---------
PAN_TILT = """name: pan-tilt head
units: {length: mm, angle: deg}
fixed: ground
pairs:
  - {name: pan,  type: R, joins: [ground, yoke], axis: [0, 0, 1], point: [0, 0, 0]}
  - {name: tilt, type: R, joins: [yoke, head],   axis: [0, 1, 0], point: [0, 0, 200]}
end_effector: {link: head, point: [0, 0, 200], rotation: {axis: [0, 1, 0], angle: 90}}
motion:
  time: {start: 0, stop: 2*pi, intervals: 90}
  end_effector:           # the point where the axes meet stays put: only the direction counts
    position: [0, 0, 200]
    direction: [1, 0.5*sin(t), -0.3 + 0.2*cos(t)]
"""


def pan_tilt(t):
    """Closed form: the tool axis, drawn along x, is ``RotZ(α) RotY(β) x = (cα cβ, sα cβ,
    −sβ)``, so ``α = atan2(d_y, d_x)`` and ``β = atan2(−d_z, hypot(d_x, d_y))``."""
    t = np.asarray(t, dtype=float)
    dx, dy, dz = np.ones_like(t), 0.5 * np.sin(t), -0.3 + 0.2 * np.cos(t)
    return np.stack([np.arctan2(dy, dx), np.arctan2(-dz, np.hypot(dx, dy))], -1)


def test_pan_tilt_head_points_its_rotated_tool_axis(tmp_path):
    linkage, motion = kinacc.load(write(tmp_path, PAN_TILT))
    assert np.allclose(linkage.tool[:3, 2], [1, 0, 0], atol=1e-15)     # 'rotation' turned z to x
    assert np.array_equal(linkage.tool[:3, 3], [0, 0, 200])
    result = kinacc.analyse(linkage, motion)
    assert np.max(np.abs(result.q - pan_tilt(result.t))) <= 1e-10
    qd, qdd = derivatives(pan_tilt, result.t, H)
    assert relative(result.qd, qd) <= 1e-8
    assert relative(result.qdd, qdd) <= 1e-8


def test_a_pose_outside_the_workspace_of_a_parallel_mechanism_is_an_analysis_error(tmp_path):
    text = (linkage_dir() / "planar-3rpr.yaml").read_text().replace(
        "position: [30*sin(t), 20*sin(2*t), 0]", "position: [30*sin(t), 20*sin(2*t), 50]")
    result = CliRunner().invoke(main, ["solve", write(tmp_path, text)])
    assert result.exit_code == 1, result.output
    message = result.output.strip()
    assert len(message.splitlines()) == 1
    assert message.startswith("kinacc: error: at t = 0 s: cannot assemble the linkage with the "
                              "end-effector at its prescribed start")


# --- kinacc check and the CLI on the new cases ---------------------------------------------
@pytest.mark.parametrize("text", [ARM_3R, FIVE_BAR, FIVE_AXIS, PAN_TILT, "stewart-gough", None],
                         ids=["3r-position", "five-bar-path", "five-axis", "pan-tilt",
                              "stewart-gough-of-r-and-p", "planar-3rpr"])
def test_check_passes_on_the_task_cases(tmp_path, text):
    if text == "stewart-gough":
        text = stewart_gough_rr()              # defined below, with its closed-form test
    path = str(linkage_dir() / "planar-3rpr.yaml") if text is None else write(tmp_path, text)
    result = CliRunner().invoke(main, ["check", path])
    assert result.exit_code == 0, result.output
    assert "checks pass" in result.output


def test_solve_json_reports_the_legs_of_the_3rpr():
    path = str(linkage_dir() / "planar-3rpr.yaml")
    result = CliRunner().invoke(main, ["solve", path, "--at", "1.3", "--format", "json"])
    assert result.exit_code == 0, result.output
    joints = {j["name"]: j for j in json.loads(result.output)["samples"][0]["joints"]}
    length, rate, accel = legs(np.array([1.3]))
    for i in (1, 2, 3):
        leg = joints[f"leg{i}"]
        assert leg["type"] == "P"
        got = [leg["position"], leg["velocity"], leg["acceleration"]]
        want = [length[0, i - 1], rate[0, i - 1], accel[0, i - 1]]
        assert np.allclose(got, want, rtol=1e-9, atol=0)


# --- the counts: redundant, over-determined, and the input errors --------------------------
def _line(text: str, start: str) -> int:
    """The line (from 1) of the value of the key that starts a line of ``text`` with ``start``
    (a block mapping's value starts on the next line: where messages place the key)."""
    return next(i for i, line in enumerate(text.splitlines(), 1) if line.startswith(start)) + 1


def _error(tmp_path, text, *args):
    path = write(tmp_path, text)
    result = CliRunner().invoke(main, ["solve", path, *args])
    assert result.exit_code == 2, result.output
    message = result.output.strip()
    assert len(message.splitlines()) == 1, message
    assert "Traceback" not in message
    return path, message


def test_6r_arm_with_a_position_task_is_redundant_by_3(tmp_path):
    text = FIVE_AXIS.replace("    direction: [1, 0.2*sin(t), 0.1]\n", "").replace(
        "  inputs: {5-6: 0.3*sin(t)}\n", "")
    path, message = _error(tmp_path, text)
    line = _line(text, "  end_effector:")
    assert (f"{path}:{line}: key 'motion.end_effector': 6 unknown pairs but 3 independent equations "
            "of the end-effector task: a continuum of solutions (the arm is redundant by 3); "
            "prescribe 3 more pairs under 'inputs'") in message


def test_6r_arm_with_a_direction_task_is_redundant_by_1(tmp_path):
    text = FIVE_AXIS.replace("  inputs: {5-6: 0.3*sin(t)}\n", "")
    path, message = _error(tmp_path, text)
    assert (f"{path}:{_line(text, '  end_effector:')}: key 'motion.end_effector': 6 unknown pairs but 5 independent equations "
            "of the end-effector task: a continuum of solutions (the arm is redundant by 1)"
            ) in message
    assert "5-6" in message


def test_3rpr_with_a_position_task_is_redundant_by_its_rotation(tmp_path):
    text = (linkage_dir() / "planar-3rpr.yaml").read_text()
    text = text.replace("    orientation: {axis: [0, 0, 1], angle: 0.2*sin(t) rad}\n", "")
    _, message = _error(tmp_path, text)
    assert ("key 'motion.end_effector': 9 unknown pairs but 8 independent equations (6 of the "
            "loops, 2 of the end-effector task): a continuum of solutions (the linkage is "
            "redundant by 1); prescribe 1 more pair under 'inputs'") in message


def test_3rpr_with_a_pose_task_and_an_input_is_over_determined(tmp_path):
    text = (linkage_dir() / "planar-3rpr.yaml").read_text().replace(
        "  end_effector:   ", "  inputs: {leg1: 350}\n  end_effector:   ")
    _, message = _error(tmp_path, text)
    assert ("key 'motion.inputs': the loops and the end-effector task have 9 independent "
            "equations and fix 9 of the 9 pairs, but 1 is driven (leg1): the task "
            "over-determines the linkage; remove 'inputs'") in message


@pytest.mark.parametrize("edit, key, words", [
    (lambda s: s.replace("link: coupler1", "link: coupler9"), "end_effector.link",
     "no link named 'coupler9'"),
    (lambda s: s.replace("link: coupler1", "link: ground"), "end_effector.link",
     "is the fixed link"),
    (lambda s: s.replace("end_effector: {link", "# {link"), "motion.end_effector",
     "has no end-effector link: in the 'pairs' form name it with a top-level"),
    (lambda s: s.replace("0]\n  branch", "0]\n  branch").replace(
        "cos(t), 0]\n", "cos(t), 0]\n    direction: [0, 0, 1]\n    orientation: {rpy: [0, 0, 0]}\n"),
     "motion.end_effector.direction", "not both"),
])
def test_task_input_errors_name_the_place(tmp_path, edit, key, words):
    path, message = _error(tmp_path, edit(FIVE_BAR))
    assert f"key '{key}'" in message and words in message and path in message


def test_a_top_level_end_effector_belongs_to_the_pairs_form(tmp_path):
    _, message = _error(tmp_path, ARM_3R.replace("tool:", "end_effector: {link: '3', point: "
                                                    "[1, 2, 3]}\ntool:"))
    assert "key 'end_effector'" in message and "belongs to the 'pairs' form" in message


def test_a_zero_tool_direction_is_an_analysis_error_at_its_instant(tmp_path):
    text = FIVE_AXIS.replace("direction: [1, 0.2*sin(t), 0.1]", "direction: [0, 0, 0]")
    result = CliRunner().invoke(main, ["solve", write(tmp_path, text)])
    assert result.exit_code == 1, result.output
    assert "the tool direction vector is zero" in result.output


# --- a spatial parallel mechanism of R and P pairs: the Stewart–Gough of issue 15 ----------
# Each U pair is written as two R pairs and each S pair as three (axes x, y, z through the
# centre), so the loops + pose machinery is checked in space, independently of S/U pairs.
SG_BASE = [500 * np.array([math.cos(math.radians(a)), math.sin(math.radians(a)), 0.0])
           for a in (-15, 15, 105, 135, 225, 255)]
SG_PLATFORM = [300 * np.array([math.cos(math.radians(a)), math.sin(math.radians(a)), 0.0])
               for a in (-45, 45, 75, 165, 195, 285)]
SG_HEIGHT = 600.0


def _vector(v) -> str:
    return "[" + ", ".join(f"{x:.17g}" for x in v) + "]"


def stewart_gough_rr() -> str:
    """The linkage file: the platform drawn at (0, 0, 600), unrotated; legs U (two R pairs
    across the leg) – P (the leg length) – S (three R pairs)."""
    lines = ["name: Stewart-Gough of R and P pairs", "units: {length: mm, angle: rad}",
             "fixed: ground", "pairs:"]
    for i, (a, b) in enumerate(zip(SG_BASE, SG_PLATFORM), 1):
        b = b + [0, 0, SG_HEIGHT]
        u = (b - a) / np.linalg.norm(b - a)
        e1 = np.cross(u, [0, 0, 1.0])
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(u, e1)
        chain = [("R", f"U{i}a", "ground", f"cross{i}", e1, a),
                 ("R", f"U{i}b", f"cross{i}", f"cylinder{i}", e2, a),
                 ("P", f"leg{i}", f"cylinder{i}", f"rod{i}", u, a),
                 ("R", f"S{i}x", f"rod{i}", f"ball{i}x", [1, 0, 0], b),
                 ("R", f"S{i}y", f"ball{i}x", f"ball{i}y", [0, 1, 0], b),
                 ("R", f"S{i}z", f"ball{i}y", "platform", [0, 0, 1], b)]
        for kind, name, parent, child, axis, point in chain:
            extra = f", position: {np.linalg.norm(b - a):.17g}" if kind == "P" else ""
            lines.append(f"  - {{name: {name}, type: {kind}, joins: [{parent}, {child}], "
                         f"axis: {_vector(axis)}, point: {_vector(point)}{extra}}}")
    lines += [f"end_effector: {{link: platform, point: [0, 0, {SG_HEIGHT:g}]}}",
              "motion:", "  time: {start: 0, stop: 2*pi, intervals: 360}", "  end_effector:",
              "    position: [20*sin(t), 30*sin(2*t), 600 + 40*sin(1.5*t)]",
              "    orientation: {rpy: [0.1*sin(t), 0.08*cos(t), 0.15*sin(t/2)]}"]
    return "\n".join(lines) + "\n"


def stewart_gough_legs(t):
    """``l_i = |p + R b_i − a_i|``, ``R = RotZ(yaw) RotY(pitch) RotX(roll)``, (N, 6)."""
    t = np.asarray(t, dtype=float)
    p = np.stack([20 * np.sin(t), 30 * np.sin(2 * t), 600 + 40 * np.sin(1.5 * t)], -1)
    roll, pitch, yaw = 0.1 * np.sin(t), 0.08 * np.cos(t), 0.15 * np.sin(t / 2)
    cr, sr, cp, sp, cy, sy = (np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch),
                              np.cos(yaw), np.sin(yaw))
    R = np.stack([np.stack([cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr], -1),
                  np.stack([sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr], -1),
                  np.stack([-sp, cp * sr, cp * cr], -1)], -2)
    return np.stack([np.linalg.norm(p + R @ b - a, axis=-1)
                     for a, b in zip(SG_BASE, SG_PLATFORM)], -1)


def test_spatial_stewart_gough_of_r_and_p_pairs_follows_the_leg_closed_form(tmp_path):
    linkage, motion = kinacc.load(write(tmp_path, stewart_gough_rr()))
    assert len(linkage.pairs) == 36 and len(linkage.loops) == 5    # mobility 36 − 30 = 6
    result = kinacc.analyse(linkage, motion)
    legs_at = [linkage.pair_index(f"leg{i}") for i in range(1, 7)]
    assert relative(result.q[:, legs_at], stewart_gough_legs(result.t)) <= 1e-8
    rate, accel = derivatives(stewart_gough_legs, result.t, H)
    assert relative(result.qd[:, legs_at], rate) <= 1e-8
    assert relative(result.qdd[:, legs_at], accel) <= 1e-8
