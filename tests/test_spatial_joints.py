"""Spherical, universal and cylindrical joints (issue 15): compositions of one-freedom pairs,
reported as one joint, checked against closed forms, identities and finite differences.

* RSSR: the output angle against the quadratic in tan(φ/2) and its implicit derivatives;
  the coupler's idle spin reported and held, not asked for; two assemblies.
* Every S and U joint: α# − α_rel = Ω_parent × ω_rel; the joint's α# equals the sum of its
  components' Adams-style vectors (two routes); ω_rel, α_rel, α# against central differences
  of the solved link orientations.
* An S joint driven through its chart's gimbal lock: solved, equal to the closed form.
* A Hooke's joint: the output shaft's angle tan φ₂ = tan φ₁ / cos β and its rates.
* A C joint in place of a slider: the offset slider-crank's closed form.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from click.testing import CliRunner

import kinacc
import kinacc.input.catalog
from kinacc.analysis import analyse, parent_paths
from kinacc.cli import main
from kinacc.derive.joints import joint_motion, reported
from kinacc.solve.kinematics import link_poses
from tests.conftest import write


def run_cli(args):
    """Exit code, stdout and stderr of ``kinacc ARGS``."""
    result = CliRunner().invoke(main, args)
    return result.exit_code, result.stdout, result.stderr

# RSSR dimensions, as linkages/rssr.yaml (mm): crank a about z; rocker pivot D, axis x
A_CRANK, B_COUPLER, C_ROCKER = 40.0, 150.0, 80.0
D = np.array([-60.0, 120.0, 70.0])


def rssr_closed_form(theta, theta_dot, b=B_COUPLER, b_dot=0.0, b_ddot=0.0):
    """Rocker angle φ (from −y about x), rate and acceleration for crank angle θ at constant
    rate (and coupler length b(t)): P cos φ + Q sin φ + R = 0 solved as a quadratic in
    tan(φ/2), derivatives by implicit differentiation of F(θ, φ, b) = 0 (F_b = −2b,
    F_bb = −2, no mixed b terms)."""
    a, c = A_CRANK, C_ROCKER
    P = -2 * c * (D[1] - a * np.sin(theta))
    Q = -2 * c * D[2] * np.ones_like(theta)
    R = (D[0] - a * np.cos(theta)) ** 2 + (D[1] - a * np.sin(theta)) ** 2 + D[2] ** 2 \
        + c ** 2 - b ** 2
    phi = 2 * np.arctan((-Q + np.sqrt(P ** 2 + Q ** 2 - R ** 2)) / (R - P))
    dP, ddP = 2 * c * a * np.cos(theta), -2 * c * a * np.sin(theta)
    dR = 2 * a * (D[0] * np.sin(theta) - D[1] * np.cos(theta))
    ddR = 2 * a * (D[0] * np.cos(theta) + D[1] * np.sin(theta))
    F_t = dP * np.cos(phi) + dR
    F_p = -P * np.sin(phi) + Q * np.cos(phi)
    F_tt = ddP * np.cos(phi) + ddR
    F_tp = -dP * np.sin(phi)
    F_pp = -P * np.cos(phi) - Q * np.sin(phi)
    phi_dot = -(F_t * theta_dot - 2 * b * b_dot) / F_p
    phi_ddot = -(F_tt * theta_dot ** 2 + 2 * F_tp * theta_dot * phi_dot + F_pp * phi_dot ** 2
                 - 2 * b_dot ** 2 - 2 * b * b_ddot) / F_p
    return phi, phi_dot, phi_ddot


@pytest.fixture(scope="module")
def rssr():
    linkage, motion = kinacc.load("rssr")
    return analyse(linkage, motion)


def test_rssr_output_angle_matches_the_closed_form_along_the_whole_motion(rssr):
    """To 1e-10 rad (angle), 1e-10 relative (rates): the quadratic is independent of the
    solver; 361 samples, one full crank turn."""
    linkage = rssr.linkage
    O2, O4 = linkage.pair_index("O2"), linkage.pair_index("O4")
    theta, theta_dot = rssr.q[:, O2], rssr.qd[:, O2]
    phi, phi_dot, phi_ddot = rssr_closed_form(theta, theta_dot)
    phi0 = rssr_closed_form(np.zeros(1), np.zeros(1))[0][0]
    got = rssr.q[:, O4] + phi0                 # the file reports the turn from the drawing
    assert np.max(np.abs(np.angle(np.exp(1j * (got - phi))))) < 1e-10
    assert np.max(np.abs(rssr.qd[:, O4] - phi_dot)) < 1e-10 * np.max(np.abs(phi_dot))
    assert np.max(np.abs(rssr.qdd[:, O4] - phi_ddot)) < 1e-10 * np.max(np.abs(phi_ddot))
    # and the rates against central differences of the closed-form angle (Richardson,
    # h = 1e-4 s: truncation ~(h ω)⁴ ≈ 1e-14, rounding ~1e-16/h² ≈ 1e-8 of the acceleration)
    h = 1e-4

    def angle(t):
        return rssr_closed_form(2 * np.pi * t, np.full_like(t, 2 * np.pi))[0]

    t = rssr.t[(rssr.t > 2 * h) & (rssr.t < 1 - 2 * h)]
    values = np.stack([angle(t + k * h) for k in (-2, -1, 0, 1, 2)], axis=1)
    d1 = (4 * (values[:, 3] - values[:, 1]) / (2 * h) - (values[:, 4] - values[:, 0]) / (4 * h)) / 3
    d2 = (4 * (values[:, 3] - 2 * values[:, 2] + values[:, 1]) / h ** 2
          - (values[:, 4] - 2 * values[:, 2] + values[:, 0]) / (4 * h ** 2)) / 3
    inside = np.isin(rssr.t, t)
    assert np.max(np.abs(rssr.qd[inside, O4] - d1)) < 1e-9 * np.max(np.abs(d1))
    assert np.max(np.abs(rssr.qdd[inside, O4] - d2)) < 1e-6 * np.max(np.abs(d2))
    # the rocker swings between 69.6° and 137.9°, as the file says
    assert math.degrees(phi.min()) == pytest.approx(69.587, abs=1e-3)
    assert math.degrees(phi.max()) == pytest.approx(137.875, abs=1e-3)


def test_rssr_idle_spin_is_reported_and_held_not_asked_for():
    code, out, err = run_cli(["solve", "rssr", "--at", "0.25"])
    assert code == 0, err
    assert "1 idle freedom: coupler's spin about A–B" in out
    code, out, _ = run_cli(["solve", "rssr", "--at", "0.25", "--format", "json"])
    assert code == 0
    document = json.loads(out)
    assert document["idle_freedoms"] == [{"links": ["coupler"], "about": ["A", "B"], "held": "B~z"}]
    joints = {j["name"]: j for j in document["samples"][0]["joints"]}
    assert [j["name"] for j in document["samples"][0]["joints"]] == ["O2", "A", "B", "O4"]
    assert joints["A"]["type"] == "S"
    held = [c for c in joints["B"]["components"] if c["held"]]
    assert [c["name"] for c in held] == ["B~z"] and held[0]["velocity"] == 0.0


def test_rssr_lists_its_two_assemblies():
    code, out, err = run_cli(["branches", "rssr", "--format", "json"])
    assert code == 0, err
    listing = json.loads(out)
    assert len(listing["solutions"]) == 2
    assert listing["pairs"] == ["O2", "A", "B", "O4"] and listing["driven"] == ["O2"]
    # the two rocker angles are the quadratic's two roots at θ = 0
    a, c = A_CRANK, C_ROCKER
    P, Q = -2 * c * D[1], -2 * c * D[2]
    R = (D[0] - a) ** 2 + D[1] ** 2 + D[2] ** 2 + c ** 2 - B_COUPLER ** 2
    roots = [2 * math.atan((-Q + s * math.sqrt(P * P + Q * Q - R * R)) / (R - P)) for s in (1, -1)]
    O4 = listing["pairs"].index("O4")
    turned = sorted(s["positions"][O4] for s in listing["solutions"])
    expected = sorted(math.remainder(r - roots[0], 2 * math.pi) for r in roots)
    assert turned == pytest.approx(expected, abs=1e-9)


def vector_joints(result):
    return [j for j in result.linkage.joints if j.is_vector]


@pytest.mark.parametrize("name", ["rssr", "double-wishbone", "stewart-gough"])
def test_joint_identities(name):
    """α# − α_rel = Ω_parent × ω_rel to 1e-12 relative, with Ω_parent from the links' states
    (link_states along the tree); the joint's α# equals the sum of its components' α#
    (analysis.rates, per one-freedom pair): two independent routes to the same vector —
    for every S and U joint of the shipped linkages."""
    rssr = analyse(*kinacc.load(name))
    omega_parents = parent_paths(rssr.linkage) @ (rssr.qd[..., None] * rssr.screws[..., :3])
    for joint in vector_joints(rssr):
        motion = joint_motion(rssr, joint)
        scale = np.max(np.linalg.norm(motion.sharp, axis=-1))
        omega_parent = rssr.twists[joint.parent][:, :3]
        scale_w = np.max(np.linalg.norm(omega_parent, axis=-1), initial=1e-300)
        assert np.max(np.abs(omega_parent - omega_parents[:, joint.components[0]])) <= 1e-12 * scale_w
        E = np.cross(omega_parent, motion.omega)
        assert np.max(np.abs(motion.sharp - motion.alpha - E)) <= 1e-12 * scale
        summed = rssr.adams[:, list(joint.components)].sum(axis=1)
        assert np.max(np.abs(summed - motion.sharp)) <= 1e-12 * scale


def relative_rotation(result, joint):
    poses = link_poses(result.linkage, result.q)
    P = poses[joint.parent][:, :3, :3]
    return P, np.swapaxes(P, -1, -2) @ poses[joint.child][:, :3, :3]


@pytest.mark.parametrize("name", ["rssr", "double-wishbone", "stewart-gough"])
def test_joint_vectors_match_differences_of_the_solved_orientations(name):
    """ω_rel, α_rel (derivative in the parent) and α# (in the ground) against central
    differences of R_rel = R_parentᵀ R_child from link poses at t ± h, t ± 2h (Richardson):
    truncation ~(h/τ)⁴, rounding ~1e-16/h²: 1e-6 relative is tight for h = 1e-3 of the
    motion's duration (τ ≥ 0.1 s here), for every S and U joint."""
    linkage, motion = kinacc.load(name)
    duration = motion.grid.stop - motion.grid.start
    h = 1e-3 * duration
    centres = motion.grid.start + duration * np.linspace(0.05, 0.95, 7)
    at = (centres[:, None] + h * np.array([-2, -1, 0, 1, 2])[None, :]).ravel()
    result = analyse(linkage, motion, at=at)
    index = np.searchsorted(result.t, at).reshape(len(centres), 5)

    def d1(x):
        return (4 * (x[:, 3] - x[:, 1]) / (2 * h) - (x[:, 4] - x[:, 0]) / (4 * h)) / 3

    def d2(x):
        return (4 * (x[:, 3] - 2 * x[:, 2] + x[:, 1]) / h ** 2
                - (x[:, 4] - 2 * x[:, 2] + x[:, 0]) / (4 * h ** 2)) / 3

    def vee(M):
        return 0.5 * np.stack([M[..., 2, 1] - M[..., 1, 2], M[..., 0, 2] - M[..., 2, 0],
                               M[..., 1, 0] - M[..., 0, 1]], -1)

    poses = link_poses(result.linkage, result.q)
    for joint in vector_joints(result):
        motion_ = joint_motion(result, joint)
        P, R = relative_rotation(result, joint)
        P, R = P[index], R[index]
        Rt = np.swapaxes(R[:, 2], -1, -2)
        omega = np.einsum("mij,mj->mi", P[:, 2], vee(d1(R) @ Rt))
        alpha = np.einsum("mij,mj->mi", P[:, 2], vee(d2(R) @ Rt))
        C = poses[joint.child][:, :3, :3][index]
        Pa = poses[joint.parent][:, :3, :3][index]
        sharp = vee(d2(C) @ np.swapaxes(C[:, 2], -1, -2)) - vee(d2(Pa) @ np.swapaxes(Pa[:, 2], -1, -2))
        centre = index[:, 2]
        for got, expected in ((motion_.omega[centre], omega), (motion_.alpha[centre], alpha),
                              (motion_.sharp[centre], sharp)):
            scale = np.max(np.linalg.norm(got, axis=-1))
            assert np.max(np.linalg.norm(got - expected, axis=-1)) <= 1e-6 * scale, joint.name


def test_check_passes_on_rssr():
    code, out, err = run_cli(["check", "rssr"])
    assert code == 0, out + err
    for name in ("joint_angular_velocity", "joint_angular_acceleration", "joint_adams_vector"):
        assert name in out


BALL_THROUGH_LOCK = """\
name: arm on a ball joint
units: {length: mm, angle: deg}
fixed: ground
pairs:
  - {name: hinge, type: R, joins: [ground, arm], axis: [0, 1, 0], point: [10, 20, 30]}
  - {name: ball, type: S, joins: [arm, ground], point: [10, 20, 30]}
motion:
  time: {start: 0, stop: 1, intervals: 90}
  inputs: {hinge: 180*t**2}
"""


def test_an_s_joint_passes_its_charts_gimbal_lock(tmp_path):
    """The ball's relative rotation is Ry(−θ): its file chart locks at θ = 90°
    (b = ±π/2). Re-charting carries it through: ω_rel = −θ̇ y, α_rel = −θ̈ y exactly, and the
    Adams-style vector equals α_rel (the parent, the arm, turns about the same axis)."""
    path = write(tmp_path, BALL_THROUGH_LOCK, "ball.yaml")
    linkage, motion = kinacc.load(path)
    result = analyse(linkage, motion)
    (joint,) = result.linkage.joints
    m = joint_motion(result, joint)
    t = result.t
    theta_dot, theta_ddot = np.radians(360 * t), np.radians(360) * np.ones_like(t)
    y = np.array([0.0, 1.0, 0.0])
    assert np.max(np.abs(m.omega + theta_dot[:, None] * y)) < 1e-9
    assert np.max(np.abs(m.alpha + theta_ddot[:, None] * y)) < 1e-9
    assert np.max(np.abs(m.sharp - m.alpha)) < 1e-9
    # the rotation angle from the drawing is θ
    assert np.max(np.abs(m.angle - np.radians(180 * t ** 2))) < 1e-9
    code, out, err = run_cli(["check", path])
    assert code == 0, out + err


HOOKE = """\
name: Hooke's joint
units: {length: mm, angle: deg}
parameters:
  beta: 30 deg
fixed: ground
pairs:
  - {name: input, type: R, joins: [ground, shaft1], axis: [1, 0, 0], point: [0, 0, 0]}
  - {name: cross, type: U, joins: [shaft1, shaft2], point: [0, 0, 0],
     axes: [[0, 0, 1], [-sin(radians(beta)), cos(radians(beta)), 0]]}
  - {name: output, type: R, joins: [ground, shaft2], axis: [cos(radians(beta)), sin(radians(beta)), 0],
     point: [0, 0, 0]}
motion:
  time: {start: 0, stop: 1, intervals: 120}
  inputs: {input: 360*t}
"""


def test_hookes_joint_output_follows_the_classical_closed_form(tmp_path):
    """Input shaft about x, output shaft at β = 30° in the xy plane, the cross's arms along z
    (in the input yoke) and (−sin β, cos β, 0) (in the output yoke) in the drawing. The arms
    u = Rx(φ₁) z = (0, −sin φ₁, cos φ₁) and v = (−sin β cos φ₂, cos β cos φ₂, sin φ₂) stay
    perpendicular: tan φ₂ = cos β tan φ₁, hence ω₂/ω₁ = cos β / (1 − sin²β sin²φ₁); to 1e-10."""
    path = write(tmp_path, HOOKE, "hooke.yaml")
    linkage, motion = kinacc.load(path)
    result = analyse(linkage, motion)
    i, o = linkage.pair_index("input"), linkage.pair_index("output")
    beta = math.radians(30)
    phi1, w1 = result.q[:, i], result.qd[:, i]
    phi2 = result.q[:, o]
    expected = np.arctan2(math.cos(beta) * np.sin(phi1), np.cos(phi1))
    assert np.max(np.abs(np.angle(np.exp(1j * (phi2 - expected))))) < 1e-10
    ratio = math.cos(beta) / (1 - math.sin(beta) ** 2 * np.sin(phi1) ** 2)
    assert np.max(np.abs(result.qd[:, o] - ratio * w1)) < 1e-10 * np.max(np.abs(w1))
    code, out, err = run_cli(["check", path])
    assert code == 0, out + err
    code, out, err = run_cli(["compare", path, "--at", "0.1"])
    assert code == 0 and "cross " in out and "WDTM(I_cross, J_cross, J_cross)" in out


C_SLIDER = """\
name: slider-crank on a cylindrical pair
units: {length: mm, angle: deg}
fixed: ground
pairs:
  - {name: O, type: R, joins: [ground, crank], axis: [0, 0, 1], point: [0, 0, 0]}
  - {name: A, type: R, joins: [crank, rod], axis: [0, 0, 1], point: [30, 0, 0]}
  - {name: B, type: R, joins: [rod, slider], axis: [0, 0, 1], point: [30 + sqrt(100**2 - 10**2), 10, 0]}
  - {name: S, type: C, joins: [ground, slider], axis: [1, 0, 0], point: [0, 10, 0]}
motion:
  time: {start: 0, stop: 1, intervals: 120}
  inputs: {O: 360*t}
"""


def test_a_cylindrical_pair_in_place_of_a_slider(tmp_path):
    """An offset slider-crank (crank 30, rod 100, offset 10 mm) whose slider runs on a C
    pair: the slide is x_B − x_B0 with x_B = r cos θ + √(l² − (e − r sin θ)²), the rotation
    stays 0; reported as two rows S.rotation and S.slide."""
    path = write(tmp_path, C_SLIDER, "c.yaml")
    linkage, motion = kinacc.load(path)
    result = reported(analyse(linkage, motion))
    rows = [p.name for p in result.linkage.pairs]
    assert rows == ["O", "A", "B", "S.rotation", "S.slide"]
    theta = result.q[:, 0]
    x = 30 * np.cos(theta) + np.sqrt(100 ** 2 - (10 - 30 * np.sin(theta)) ** 2)
    x0 = 30 + math.sqrt(100 ** 2 - 10 ** 2)
    assert np.max(np.abs(result.q[:, 4] - (x - x0))) < 1e-9
    assert np.max(np.abs(result.q[:, 3])) < 1e-12 and np.max(np.abs(result.qd[:, 3])) < 1e-12


@pytest.mark.parametrize("text, message", [
    ("{name: b, type: S, joins: [arm, ground]}", "a type S pair needs 'point': its centre"),
    ("{name: b, type: S, joins: [arm, ground], point: [0, 0, 0], axis: [0, 0, 1]}",
     "an S pair is given by its centre"),
    ("{name: b, type: U, joins: [arm, ground], point: [0, 0, 0]}", "needs 'axes"),
    ("{name: b, type: U, joins: [arm, ground], point: [0, 0, 0], axes: [[0, 0, 1], [0, 0, 2]]}",
     "parallel"),
    ("{name: b, type: C, joins: [arm, ground], point: [0, 0, 0]}", "needs 'axis'"),
    ("{name: b, type: Q, joins: [arm, ground], point: [0, 0, 0]}", "R, P, H (one freedom), C, U and S"),
])
def test_joint_input_errors(tmp_path, text, message):
    path = write(tmp_path, name="bad.yaml", text=f"""\
name: bad
units: {{length: mm, angle: deg}}
fixed: ground
pairs:
  - {{name: hinge, type: R, joins: [ground, arm], axis: [0, 1, 0], point: [0, 0, 0]}}
  - {text}
motion:
  time: {{start: 0, stop: 1, intervals: 10}}
  inputs: {{hinge: 10*t}}
""")
    code, _, err = run_cli(["solve", path])
    assert code == 2, err
    assert message in err and "bad.yaml:6" in err and len(err.strip().splitlines()) == 1


def test_continuous_euler_reconstructs_the_rotations_and_stays_continuous():
    """Along a seeded smooth path of rotations that passes near the chart's lock (b → π/2),
    the angles give back every rotation to 1e-12 and move by less than the largest step
    of the path times the chart's amplification there (no branch or 2π jumps)."""
    from kinacc.geometry.transform import ELEMENTARY_ROTATION
    from kinacc.model.composition import continuous_euler

    rz, ry, rx = (ELEMENTARY_ROTATION[k] for k in "zyx")
    t = np.linspace(0, 1, 2001)
    a, b, c = 3 * np.sin(2 * t), 1.4 * np.sin(3 * t) + 0.3 * t, 2 * t - 1
    M = rz(a) @ ry(b) @ rx(c)
    angles = continuous_euler(M, np.array([a[0], b[0], c[0]]))
    back = rz(angles[:, 0]) @ ry(angles[:, 1]) @ rx(angles[:, 2])
    assert np.max(np.abs(back - M)) < 1e-12
    assert np.max(np.abs(np.diff(angles, axis=0))) < 0.05
    # the path's own angles are a continuous solution: it is the one found
    assert np.max(np.abs(angles - np.stack([a, b, c], axis=-1))) < 1e-9


def test_a_motion_that_starts_at_the_charts_gimbal_lock(tmp_path):
    """The start (θ = 90°) is the file chart's lock: the mobility check, the branch listing's
    condition number and the rates are judged in charts centred there — cond(J) ≈ 1, not a
    'singular configuration'. All accelerations are zero here: the consistency of the
    acceleration equations is judged against Ω², not against rounding."""
    path = write(tmp_path, BALL_THROUGH_LOCK.replace("180*t**2", "90 + 90*t"), "ball90.yaml")
    code, out, err = run_cli(["solve", path, "--at", "0.5", "--format", "json"])
    assert code == 0, err
    (ball,) = [j for j in json.loads(out)["samples"][0]["joints"] if j["name"] == "ball"]
    assert ball["relative_angular_velocity"] == pytest.approx([0.0, -math.pi / 2, 0.0], abs=1e-12)
    code, out, err = run_cli(["branches", path, "--format", "json"])
    assert code == 0, err
    (solution,) = json.loads(out)["solutions"]
    assert solution["condition_number"] < 10
    code, out, err = run_cli(["check", path])
    assert code == 0, out + err


def test_an_idle_spin_of_a_chain_s_p_s(tmp_path):
    """The RSSR with a telescopic coupler (a P pair along A–B, driven): the chain coupler1,
    coupler2 spins idly about A–B — found and held, not asked for. The rocker follows the
    closed form with the coupler length b(t) = 150 + 5 sin 2πt, to 1e-10."""
    with open(kinacc.input.catalog.resolve("rssr"), encoding="utf-8") as handle:
        text = handle.read()
    text = text.replace("[ground, crank, coupler, rocker]", "[ground, crank, coupler1, coupler2, rocker]")
    text = text.replace("joins: [crank, coupler]", "joins: [crank, coupler1]")
    text = text.replace("  - {name: B,  type: S, joins: [coupler, rocker],", """  - {name: slide, type: P, joins: [coupler1, coupler2],
     axis: [-60 - crank, 120 - rocker*cos(phi0), 70 - rocker*sin(phi0)], position: coupler}
  - {name: B,  type: S, joins: [coupler2, rocker],""")
    text = text.replace("inputs: {O2: 360*t}", "inputs: {O2: 360*t, slide: 150 + 5*sin(2*pi*t)}")
    path = write(tmp_path, text, "telescopic.yaml")
    linkage, motion = kinacc.load(path)
    result = analyse(linkage, motion)
    assert [f.links for f in result.problem.idle] == [("coupler1", "coupler2")]
    t = result.t
    b = 150 + 5 * np.sin(2 * np.pi * t)
    b_dot, b_ddot = 10 * np.pi * np.cos(2 * np.pi * t), -20 * np.pi ** 2 * np.sin(2 * np.pi * t)
    O2, O4 = linkage.pair_index("O2"), linkage.pair_index("O4")
    phi, phi_dot, phi_ddot = rssr_closed_form(result.q[:, O2], result.qd[:, O2], b, b_dot, b_ddot)
    phi0 = rssr_closed_form(np.zeros(1), np.zeros(1))[0][0]
    assert np.max(np.abs(np.angle(np.exp(1j * (result.q[:, O4] + phi0 - phi))))) < 1e-10
    assert np.max(np.abs(result.qd[:, O4] - phi_dot)) < 1e-10 * np.max(np.abs(phi_dot))
    assert np.max(np.abs(result.qdd[:, O4] - phi_ddot)) < 1e-10 * np.max(np.abs(phi_ddot))
    code, out, err = run_cli(["solve", path, "--at", "0.3"])
    assert code == 0, err
    assert "1 idle freedom: coupler1, coupler2: spin about A–B" in out


@pytest.mark.parametrize("inputs, message", [
    ("{ball: 90*t}", "'ball' is a spherical (S) pair: its rotation has 3 freedoms, so it cannot be driven"),
    ("{ball~z: 90*t}", "no pair named 'ball~z'"),
    ("{hinge: 90*t}\n  branch: {near: [0, 0, 0, 0]}", "give 'near' by name"),
])
def test_joints_cannot_be_driven_by_name_or_component(tmp_path, inputs, message):
    text = BALL_THROUGH_LOCK.replace("inputs: {hinge: 180*t**2}", f"inputs: {inputs}")
    code, _, err = run_cli(["solve", write(tmp_path, text, "b.yaml")])
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1, err


def test_a_driven_pair_after_a_joint_is_marked_as_the_input(tmp_path):
    """The report's rows are not the solver's pairs: the input mark follows the names."""
    path = write(tmp_path, BALL_THROUGH_LOCK.replace(
        """  - {name: hinge, type: R, joins: [ground, arm], axis: [0, 1, 0], point: [10, 20, 30]}
  - {name: ball, type: S, joins: [arm, ground], point: [10, 20, 30]}""",
        """  - {name: ball, type: S, joins: [arm, ground], point: [10, 20, 30]}
  - {name: hinge, type: R, joins: [ground, arm], axis: [0, 1, 0], point: [10, 20, 30]}"""), "b.yaml")
    for command in (["solve", path, "--at", "0.5"], ["solve", path]):
        code, out, err = run_cli(command)
        assert code == 0, err
        rows = {line.split()[0]: line for line in out.splitlines() if line.split()[:1] in (["ball"], ["hinge"])}
        assert "R input" in rows["hinge"] and "input" not in rows["ball"]


def test_reconcile_reads_a_joints_columns(tmp_path, rssr):
    """An export's columns name the report's rows: an S joint's |α_rel| column is recognised
    as the relative value and its |α#| column as Adams' default (WDTM(I, J, J) and WDTM(I, J),
    printed to 6 decimals)."""
    view = reported(rssr)
    A, B = (view.linkage.pair_index(n) for n in ("A", "B"))
    lines = ["time,A,B_adams"] + [f"{float(t)!r},{view.qdd[k, A]:.6f},{view.adams_magnitude[k, B]:.6f}"
                                  for k, t in enumerate(view.t[:60])]
    export = tmp_path / "export.csv"
    export.write_text("\n".join(lines) + "\n")
    code, out, err = run_cli(["reconcile", "rssr", str(export), "--column", "B=B_adams"])
    assert code == 0, err
    rows = {line.split("│")[1].strip(): line for line in out.splitlines() if line.count("│") > 5}
    assert "relative α" in rows["A"] and "Adams-style |α#|" in rows["B_adams"]
