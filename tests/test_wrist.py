"""The closed-form inverse position of wrist-partitioned 6R arms (kinacc.solve.wrist).

Independent sources: the general forward kinematics of kinacc.solve.kinematics (not the closed
form's own), seeded random configurations whose poses must give them back, and the numeric
multi-start search of kinacc.solve.branch for the number of solutions.

Tolerances: every solution must reproduce its pose to 1e-9 (mm, rad; the brief's figure — the
solver's is ~1e-13); a random configuration is recovered to 1e-6 rad (solutions near a
singular configuration are determined to ~sqrt(eps) · cond only; in practice 1e-8); two
solution lists agree when each solution has a partner within 1e-6 rad (branch.DISTINCT).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from kinacc.analysis import problem_for
from kinacc.geometry.transform import rotation_vector
from kinacc.input.loader import load
from kinacc.solve import wrist
from kinacc.solve.branch import _search, enumerate_solutions
from kinacc.solve.kinematics import walk_transform
from kinacc.solve.position import prescribe
from kinacc.solve.tolerances import DEFAULT
from tests.conftest import FANUC_DH_ROWS, PUMA_DH_ROWS, write

REPRODUCE = 1e-9
RECOVER = 1e-6
SAME = 1e-6

PUMA_DISTAL = PUMA_DH_ROWS
FANUC_PROXIMAL = FANUC_DH_ROWS
# no two of axes 1, 2, 3 meet or are parallel: the quartic route
GENERIC = """    - [1, theta1, 100, 50, 1.1]
    - [2, theta2, 30, 300, 0.4]
    - [3, theta3, 40, 60, -1.2]
    - [4, theta4, 250, 0, 1.3]
    - [5, theta5, 0, 0, -1.0]
    - [6, theta6, 70, 0, 0]"""
GENERIC_PROXIMAL = """    - [0, -, -, 40, 0.3]
    - [1, theta1, 100, 50, 1.1]
    - [2, theta2, 30, 300, 0.4]
    - [3, theta3, 40, 60, -1.2]
    - [4, theta4, 250, 0, 1.3]
    - [5, theta5, 0, 0, -1.0]
    - [6, theta6, 70, -, -]"""
# axes 1 and 2 meet, 2 and 3 are skew: q3 first (elbow-first route)
MEETING_12 = """    - [1, theta1, 300, 0, 1.3]
    - [2, theta2, 30, 300, 0.4]
    - [3, theta3, 40, 60, -1.2]
    - [4, theta4, 250, 0, 1.3]
    - [5, theta5, 0, 0, -1.0]
    - [6, theta6, 70, 0, 0]"""
BASE_TOOL = """tool: {translation: [10, 20, 130], rotation: {rpy: [0.3, -0.2, 0.5]}}
base: {translation: [-50, 20, 100], rotation: {rpy: [0.1, 0.2, -0.4]}}"""


def arm_file(tmp_path, rows, convention="distal", extra="", name="arm.yaml"):
    return write(tmp_path, f"""
name: test arm
units: {{length: mm, angle: rad}}
dh:
  convention: {convention}
  columns: [i, theta, d, a, alpha]
  rows:
{rows}
{extra}
motion:
  time: {{start: 0, stop: 1, intervals: 4}}
  end_effector:
    position: [300, 100, 400]
    orientation: {{rpy: [0.1, 0.2, 0.3]}}
""", name)


def load_arm(path):
    linkage, motion = load(path)
    problem = problem_for(linkage, motion)
    return linkage, motion, problem, wrist.detect(problem)


def reached(problem, q):
    """End-effector poses by the general forward kinematics (kinacc.solve.kinematics), (M, 4, 4)."""
    linkage = problem.linkage
    return walk_transform(linkage, linkage.end_effector_path, q) @ linkage.tool


def pose_error(problem, q, pose):
    T = reached(problem, q)
    position = np.linalg.norm(T[:, :3, 3] - pose[:, :3, 3], axis=-1)
    rotation = np.linalg.norm(rotation_vector(np.swapaxes(pose[:, :3, :3], -1, -2) @ T[:, :3, :3]),
                              axis=-1)
    return position, rotation


def wrapped(a, b):
    d = np.asarray(a) - np.asarray(b)
    return np.max(np.abs(np.remainder(d + math.pi, 2 * math.pi) - math.pi), axis=-1)


def same_sets(a, b):
    """Every configuration of ``a`` has one of ``b`` within SAME, and vice versa."""
    return (all(min(wrapped(x, y) for y in b) < SAME for x in a)
            and all(min(wrapped(y, x) for x in a) < SAME for y in b))


# --- which arms qualify ------------------------------------------------------------------
def test_shipped_arms_are_wrist_partitioned(fanuc, puma):
    for linkage, motion in (fanuc, puma):
        arm = wrist.detect(problem_for(linkage, motion))
        assert arm is not None
        assert arm.route == "shoulder-first" and arm.named


@pytest.mark.parametrize("rows,route,named", [(GENERIC, "quartic", False),
                                              (MEETING_12, "elbow-first", False)])
def test_route_follows_geometry(tmp_path, rows, route, named):
    *_, arm = load_arm(arm_file(tmp_path, rows))
    assert arm.route == route and arm.named is named


def test_arm_without_wrist_centre_falls_back_to_numeric_search(tmp_path):
    # a4 = 30 mm: axes 4 and 5 no longer meet
    rows = PUMA_DISTAL.replace("[4, theta4, 431.8, 0, pi/2]", "[4, theta4, 431.8, 30, pi/2]")
    linkage, motion, problem, arm = load_arm(arm_file(tmp_path, rows))
    assert arm is None
    solutions = enumerate_solutions(problem, prescribe(problem, motion, [0.0]))
    assert not solutions.complete and "numeric search" in solutions.method
    assert all(s.name is None for s in solutions.items)


def test_prismatic_pair_in_the_arm_is_not_a_wrist_arm(tmp_path):
    rows = PUMA_DISTAL.replace("[2, theta2, 0, 431.8, 0]", "[2, 0.3, d2, 431.8, 0]")
    *_, arm = load_arm(arm_file(tmp_path, rows))
    assert arm is None


# --- every solution, all samples ----------------------------------------------------------
@pytest.mark.parametrize("which", ["fanuc", "puma"])
def test_every_solution_reproduces_the_pose_along_the_motion(request, which):
    linkage, motion = request.getfixturevalue(which)
    problem = problem_for(linkage, motion)
    arm = wrist.detect(problem)
    pose = prescribe(problem, motion, motion.grid.times()).pose
    q, valid, degenerate = wrist.solve(arm, pose)
    assert not degenerate.any()
    assert valid.sum(axis=1).min() >= 4          # both motions stay well inside the workspace
    rows, slots = np.nonzero(valid)
    position, rotation = pose_error(problem, q[rows, slots], pose[rows])
    assert position.max() <= REPRODUCE and rotation.max() <= REPRODUCE, (position.max(), rotation.max())
    assert np.all(np.isnan(q[~valid]))


@pytest.mark.parametrize("rows,convention,extra", [
    (PUMA_DISTAL, "distal", ""),
    (PUMA_DISTAL, "distal", BASE_TOOL),
    (FANUC_PROXIMAL, "proximal", ""),
    (FANUC_PROXIMAL, "proximal", BASE_TOOL),
    (GENERIC, "distal", BASE_TOOL),
    (GENERIC_PROXIMAL, "proximal", ""),
    (MEETING_12, "distal", BASE_TOOL),
])
def test_random_configurations_come_back(tmp_path, rows, convention, extra):
    """Pose of a seeded random configuration → the closed form's solutions include it, and
    every one reproduces the pose (general forward kinematics)."""
    *_, problem, arm = load_arm(arm_file(tmp_path, rows, convention, extra))
    rng = np.random.default_rng(4)
    q_true = rng.uniform(-math.pi, math.pi, (400, 6))
    pose = reached(problem, q_true)
    q, valid, degenerate = wrist.solve(arm, pose)
    assert not degenerate.any()
    gap = np.where(valid, wrapped(q, q_true[:, None, :]), np.inf).min(axis=1)
    assert gap.max() < RECOVER, gap.max()
    rows_, slots = np.nonzero(valid)
    position, rotation = pose_error(problem, q[rows_, slots], pose[rows_])
    assert position.max() <= REPRODUCE and rotation.max() <= REPRODUCE
    # solutions come in an even number (real roots of real polynomials, generic poses)
    assert set(np.unique(valid.sum(axis=1))) <= {2, 4, 6, 8}


# --- completeness against the numeric search ---------------------------------------------
@pytest.mark.parametrize("which,t,count", [("fanuc", 0.0, 4), ("fanuc", 3.6, 8), ("puma", 0.0, 8),
                                           ("puma", 1.3, 8)])
def test_count_matches_an_independent_numeric_search(request, which, t, count):
    linkage, motion = request.getfixturevalue(which)
    problem = problem_for(linkage, motion)
    prescribed = prescribe(problem, motion, [t])
    closed = enumerate_solutions(problem, prescribed)
    numeric = _search(problem, prescribed, DEFAULT, starts=1000)
    assert closed.complete
    assert len(closed.items) == len(numeric) == count
    assert same_sets([s.q for s in closed.items], [s.q for s in numeric])


def test_quartic_route_is_complete(tmp_path):
    """The general (quartic) route against the numeric search at seeded random poses."""
    *_, motion, problem, arm = load_arm(arm_file(tmp_path, GENERIC))
    rng = np.random.default_rng(3)     # poses with 4, 8 and 6 real solutions
    pose = reached(problem, rng.uniform(-math.pi, math.pi, (3, 6)))
    q, valid, _ = wrist.solve(arm, pose)
    assert list(valid.sum(axis=1)) == [4, 8, 6]
    for k in range(len(pose)):
        prescribed = prescribe(problem, motion, [0.0])
        prescribed.pose[0] = pose[k]
        numeric = _search(problem, prescribed, DEFAULT, starts=600)
        assert same_sets(list(q[k, valid[k]]), [s.q for s in numeric]), k


def test_wrist_centre_on_axis_1_is_reported_singular(tmp_path):
    # FANUC: W = O6 − 80 · (1, 0, 0) for this orientation; O6 = (80, 0, 600) puts W on axis 1
    path = write(tmp_path, f"""
name: FANUC on its axis
units: {{length: mm, angle: rad}}
dh:
  convention: proximal
  columns: [i, theta, d, a, alpha]
  rows:
{FANUC_PROXIMAL}
motion:
  time: {{start: 0, stop: 1, intervals: 4}}
  end_effector:
    position: [80, 0, 600]
    orientation:
      matrix: [[0, 0, 1], [sqrt(2)/2, -sqrt(2)/2, 0], [sqrt(2)/2, sqrt(2)/2, 0]]
""")
    from click.testing import CliRunner

    from kinacc.cli import main

    result = CliRunner().invoke(main, ["branches", path])
    assert result.exit_code == 1
    assert "infinitely many" in result.stderr and "axis 1" in result.stderr
    assert "Traceback" not in result.output


# --- names --------------------------------------------------------------------------------
def test_names_are_distinct_and_complete(puma):
    problem = problem_for(*puma)
    solutions = enumerate_solutions(problem, prescribe(problem, puma[1], [0.0]))
    assert [s.name for s in solutions.items] == wrist.NAME_ORDER


def test_names_agree_with_the_geometry(fanuc, puma):
    """The names from their definitions (README), computed another way: heights, angles."""
    from kinacc.solve.kinematics import pair_axes

    for linkage, motion in (fanuc, puma):
        problem = problem_for(linkage, motion)
        arm = wrist.detect(problem)
        for t in (0.0, motion.grid.stop / 2):
            for s in enumerate_solutions(problem, prescribe(problem, motion, [t])).items:
                frames = pair_axes(linkage, s.q[None])[0]
                z, o = frames[:, :3, 2], frames[:, :3, 3]
                W = arm_wrist(arm, s.q)
                # elbow: the point of axis 3 in the arm's plane, against the line shoulder → W
                up_axis = z[0]
                plane_normal = z[1]
                S = o[1] - np.dot(o[1] - W, plane_normal) * plane_normal
                E = o[2] - np.dot(o[2] - W, plane_normal) * plane_normal
                along = (W - S) / np.linalg.norm(W - S)
                offset = (E - S) - np.dot(E - S, along) * along
                upward = up_axis - np.dot(up_axis, along) * along - np.dot(up_axis, plane_normal) * plane_normal
                elbow = "up" if np.dot(offset, upward) > 0 else "down"
                # wrist: angle from axis 4 to axis 6 about axis 5, in (−π, π]
                angle = math.atan2(np.dot(np.cross(z[3], z[5]), z[4]), np.dot(z[3], z[5]))
                flip = "no-flip" if angle > 0 else "flip"
                # shoulder: side of the plane through axis 1 parallel to axis 2, against q = 0
                zero = pair_axes(linkage, np.zeros((1, 6)))[0]
                W0 = arm_wrist(arm, np.zeros(6))
                side = np.dot(W - o[0], np.cross(z[0], z[1]))
                side0 = np.dot(W0 - zero[0, :3, 3], np.cross(zero[0, :3, 2], zero[1, :3, 2]))
                shoulder = "front" if side * side0 > 0 else "back"
                assert s.name == f"{shoulder}/{elbow}/{flip}", (linkage.name, t, s.q)


def arm_wrist(arm, q):
    """Wrist centre in the ground frame: the general forward kinematics of link 3 · w3."""
    from kinacc.solve.kinematics import link_poses

    T3 = link_poses(arm.linkage, np.asarray(q)[None])["3"][0]
    return T3[:3, :3] @ arm.w3 + T3[:3, 3]


def test_published_fanuc_branch_is_front_up_flip(fanuc):
    problem = problem_for(*fanuc)
    solutions = enumerate_solutions(problem, prescribe(problem, fanuc[1], [0.0]))
    published = [0.7378150, -2.079407, 0.306659, 1.787951, -0.759903, -2.651654]
    nearest = min(solutions.items, key=lambda s: wrapped(s.q, published))
    assert wrapped(nearest.q, published) < 1e-5   # examples.md's digits
    assert nearest.name == "front/up/flip"


def test_names_do_not_depend_on_base_and_tool(tmp_path):
    """The same arm moved by a base transform and carrying a tool: the same solutions for the
    correspondingly moved pose, with the same names."""
    *_, plain, arm_a = load_arm(arm_file(tmp_path, PUMA_DISTAL, name="a.yaml"))
    *_, moved, arm_b = load_arm(arm_file(tmp_path, PUMA_DISTAL, extra=BASE_TOOL, name="b.yaml"))
    rng = np.random.default_rng(5)
    q_true = rng.uniform(-math.pi, math.pi, (50, 6))
    qa, va, _ = wrist.solve(arm_a, reached(plain, q_true))
    qb, vb, _ = wrist.solve(arm_b, reached(moved, q_true))
    for k in range(len(q_true)):
        a = {name: q for name, q in zip(wrist.names(arm_a, qa[k, va[k]]), qa[k, va[k]])}
        b = {name: q for name, q in zip(wrist.names(arm_b, qb[k, vb[k]]), qb[k, vb[k]])}
        assert set(a) == set(b) and len(a) == va[k].sum()
        for name in a:
            assert wrapped(a[name], b[name]) < RECOVER
