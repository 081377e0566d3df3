"""Choosing, listing and following branches (kinacc.solve.branch, kinacc.solve.tracking, the CLI).

Independent sources: the Newton continuation of kinacc.solve.position (for wrist arms the pipeline
follows the closed form instead), the general forward kinematics, and motions built so that
the singular instant is known exactly.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from click.testing import CliRunner

from kinacc.analysis import analyse, problem_for
from kinacc.cli import main
from kinacc.core.errors import AnalysisError
from kinacc.geometry.transform import rotation_vector
from kinacc.input.catalog import linkage_dir
from kinacc.input.loader import load
from kinacc.model.motion import Branch
from kinacc.solve import wrist
from kinacc.solve.branch import enumerate_solutions
from kinacc.solve.kinematics import walk_transform
from kinacc.solve.position import follow, prescribe
from tests.conftest import FANUC_DH_ROWS, PLANAR_2R_HEAD, PUMA_DH_ROWS, write

PUMA_ROWS = PUMA_DH_ROWS
FANUC_ROWS = FANUC_DH_ROWS
FANUC_ORIENTATION = "matrix: [[0, 0, 1], [sqrt(2)/2, -sqrt(2)/2, 0], [sqrt(2)/2, sqrt(2)/2, 0]]"

# PUMA at q = (0, 0, 0, 0, θ5, 0): the wrist centre (its end-effector origin, no tool) stays at
# (452.12, -150.05, 431.8) and R = RotY(-θ5). With θ5 = 0.6 (t − 0.5) the motion passes through
# the wrist singularity θ5 = 0 at t = 0.5 exactly, between the samples 3/7 and 4/7.
THROUGH_WRIST = f"""
name: PUMA through a wrist singularity
units: {{length: mm, angle: rad}}
dh:
  convention: distal
  columns: [i, theta, d, a, alpha]
  rows:
{PUMA_ROWS}
motion:
  time: {{start: 0, stop: 1, intervals: 7}}
  end_effector:
    position: [452.12, -150.05, 431.8]
    orientation: {{euler: {{axes: zyz, angles: [0, -0.6*(t - 0.5), 0]}}}}
  branch:
    near: [0, 0, 0, 0, -0.3, 0]
"""

# FANUC: the wrist centre W = O6 − (80, 0, 0) moves out along x at height 500 from 300 to 600 mm.
# The front branches reach 549.5 mm from the shoulder (150, 0, 350), the back ones, whose
# shoulder is at (−150, 0, 350), only to x ≈ 378: a back branch ends at t ≈ 0.26.
REACHING_OUT = f"""
name: FANUC reaching out
units: {{length: mm, angle: rad}}
dh:
  convention: proximal
  columns: [i, theta, d, a, alpha]
  rows:
{FANUC_ROWS}
motion:
  time: {{start: 0, stop: 1, intervals: 20}}
  end_effector:
    position: [380 + 300*t, 0, 500]
    orientation: {{{FANUC_ORIENTATION}}}
  branch: {{%s}}
"""


def run(*args):
    return CliRunner().invoke(main, list(args))


def wrapped(a, b):
    d = np.asarray(a) - np.asarray(b)
    return np.abs(np.remainder(d + math.pi, 2 * math.pi) - math.pi)


# --- kinacc branches ----------------------------------------------------------------------
def test_branches_lists_every_fanuc_solution_and_marks_the_published_one():
    result = run("branches", "fanuc", "--at", "0", "--format", "json")
    assert result.exit_code == 0, result.output
    listing = json.loads(result.stdout)
    assert listing["complete"] is True and "closed form" in listing["method"]
    names = [s["name"] for s in listing["solutions"]]
    assert names == ["front/up/no-flip", "front/up/flip", "front/down/no-flip", "front/down/flip"]
    published = [0.7378150, -2.079407, 0.306659, 1.787951, -0.759903, -2.651654]
    selected = listing["solutions"][listing["selected"]]
    assert selected["name"] == "front/up/flip"
    assert np.max(wrapped(selected["positions"], published)) < 1e-5   # examples.md's digits
    # every listed solution reproduces the t = 0 pose, by the general forward kinematics
    linkage, motion = load(str(linkage_dir() / "fanuc-200ib.yaml"))
    target = prescribe(problem_for(linkage, motion), motion, [0.0]).pose[0]
    q = np.array([s["positions"] for s in listing["solutions"]])
    T = walk_transform(linkage, linkage.end_effector_path, q) @ linkage.tool
    assert np.max(np.linalg.norm(T[:, :3, 3] - target[:3, 3], axis=-1)) <= 1e-9
    assert np.max(np.linalg.norm(rotation_vector(target[:3, :3].T @ T[:, :3, :3]), axis=-1)) <= 1e-9
    for s in listing["solutions"]:
        assert 1 < s["condition_number"] < 1e3


def test_branches_table_has_names_and_the_marker():
    result = run("branches", "fanuc", "--at", "0")
    assert result.exit_code == 0, result.output
    lines = result.stdout.splitlines()
    marked = [line for line in lines if "►" in line and "/" in line]
    assert len(marked) == 1 and "front/up/flip" in marked[0] and "1.787957" in marked[0]
    assert "4 solutions (closed form" in result.stdout
    assert "may be incomplete" not in result.stdout


def test_branches_of_a_loop_do_not_come_from_the_wrist_closed_form():
    """The wrist solver declines a loop; the loop closed forms give its two unnamed assemblies."""
    result = run("branches", "four-bar", "--format", "json")
    listing = json.loads(result.stdout)
    assert result.exit_code == 0 and listing["complete"] is True
    assert "wrist" not in listing["method"].lower()
    assert len(listing["solutions"]) == 2 and all(s["name"] is None for s in listing["solutions"])


# --- choosing a branch --------------------------------------------------------------------
@pytest.mark.parametrize("branch", ["name: front/down/no-flip", "index: 2"])
def test_branch_by_name_or_index_in_the_file(tmp_path, branch):
    text = (linkage_dir() / "fanuc-200ib.yaml").read_text(encoding="utf-8")
    text = text.replace("    near: [0.7378150, -2.079407, 0.306659, 1.787951, -0.759903, -2.651654]",
                        f"    {branch}")
    linkage, motion = load(write(tmp_path, text))
    problem = problem_for(linkage, motion)
    start = enumerate_solutions(problem, prescribe(problem, motion, [0.0])).items[2]
    assert start.name == "front/down/no-flip"
    result = analyse(linkage, motion, at=[0.0])
    assert np.max(wrapped(result.q[0], start.q)) < 1e-12


def test_branch_by_name_on_the_command_line():
    by_name = json.loads(run("solve", "puma560", "--at", "1", "--branch", "back/down/flip",
                             "--format", "json").stdout)
    by_index = json.loads(run("solve", "puma560", "--at", "1", "--branch", "7",
                              "--format", "json").stdout)
    assert by_name["samples"] == by_index["samples"]
    default = json.loads(run("solve", "puma560", "--at", "1", "--format", "json").stdout)
    assert default["samples"] != by_name["samples"]


def test_unknown_branch_name_is_a_usage_error():
    result = run("solve", "fanuc", "--branch", "front/sideways/flip")
    assert result.exit_code == 2
    assert "no branch named 'front/sideways/flip'" in result.stderr
    assert "front/up/no-flip" in result.stderr and "Traceback" not in result.output


# --- following: closed form against Newton continuation --------------------------------------
@pytest.mark.parametrize("which,intervals", [("fanuc", 72), ("puma", 50)])
def test_closed_form_and_newton_follow_every_branch_alike(request, which, intervals):
    """Every branch at the start, followed along the whole motion by both solvers."""
    linkage, motion = request.getfixturevalue(which)
    problem = problem_for(linkage, motion)
    times = np.linspace(motion.grid.start, motion.grid.stop, intervals + 1)
    prescribed = prescribe(problem, motion, times)
    solutions = enumerate_solutions(problem, prescribed.row(0)).items
    assert len(solutions) == {"fanuc": 4, "puma": 8}[which]
    for index, solution in enumerate(solutions):
        closed = analyse(linkage, motion, intervals=intervals, branch=Branch(index=index))
        newton = follow(problem, motion, prescribed, solution.q)
        # both solve the pose to ~1e-13; 1e-9 rad leaves margin for cond(J) ≤ 30 here
        assert np.max(wrapped(closed.q, newton)) < 1e-9, (which, solution.name)
        assert closed.branch_switches == ()
        # continuous (unwrapped) output: no 2π jumps between samples
        assert np.max(np.abs(np.diff(closed.q, axis=0))) < 0.5


def test_coarse_grid_is_refined_not_jumped(fanuc):
    """Three intervals over the FANUC circle, where the pairs move further per interval than
    the extrapolation allows: the matching subdivides them and lands on the same branch as
    the fine grid."""
    from kinacc.solve.tolerances import DEFAULT

    linkage, motion = fanuc
    fine = analyse(linkage, motion, at=[3.6])
    coarse = analyse(linkage, motion, at=[3.6], intervals=3)
    grid = analyse(linkage, motion, intervals=3).q
    assert np.max(np.abs(grid[2] - 2 * grid[1] + grid[0])) > DEFAULT.max_step
    assert np.max(wrapped(coarse.q, fine.q)) < 1e-12
    np.testing.assert_allclose(coarse.qdd, fine.qdd, rtol=1e-10, atol=1e-14)


def test_off_grid_instants_are_followed_in_order(puma):
    linkage, motion = puma
    at = [0.0137, 0.5, 1.2345, 1.999]
    result = analyse(linkage, motion, at=at)
    problem = problem_for(linkage, motion)
    pose = prescribe(problem, motion, at).pose
    T = walk_transform(linkage, linkage.end_effector_path, result.q) @ linkage.tool
    assert np.max(np.abs(T - pose)) < 1e-9
    grid = analyse(linkage, motion)
    assert np.max(wrapped(result.q[1], grid.q[50])) < 1e-12    # t = 0.5 is on the grid


# --- singular configurations ----------------------------------------------------------------
def test_motion_through_a_wrist_singularity_stops_naming_the_instant(tmp_path):
    path = write(tmp_path, THROUGH_WRIST)
    result = run("solve", path, "--at", "1")
    assert result.exit_code == 1
    message = result.stderr.strip()
    assert message.count("\n") == 0 and "Traceback" not in result.output
    assert message.startswith("kinacc: error: at t = 0.5 s: ")
    assert "wrist singularity" in message and "--allow-branch-switch" in message
    assert "between samples t = 0.428571 and 0.571429 s" in message
    assert "'front/down/flip'" in message and "'front/down/no-flip'" in message
    assert result.stdout == ""


def test_allow_branch_switch_reports_the_switch(tmp_path):
    path = write(tmp_path, THROUGH_WRIST)
    result = run("solve", path, "--allow-branch-switch", "--format", "json")
    assert result.exit_code == 0, result.output
    assert result.stderr.startswith("kinacc: warning: at t ≈ 0.5 s: ")
    assert "wrist singularity" in result.stderr and "'front/down/no-flip'" in result.stderr
    document = json.loads(result.stdout)
    (switch,) = document["branch_switches"]
    assert switch["condition"] == "wrist"
    assert switch["t"] == pytest.approx(0.5, abs=1e-12)        # symmetric samples around it
    assert switch["between"] == pytest.approx([3 / 7, 4 / 7])
    assert (switch["from"], switch["to"]) == ("front/down/flip", "front/down/no-flip")
    # the path went straight through: θ5 = 0.6 (t − 0.5), the other pairs stay at 0
    t = np.array([s["t"] for s in document["samples"]])
    q = np.array([[j["position"] for j in s["joints"]] for s in document["samples"]])
    np.testing.assert_allclose(q[:, 4], 0.6 * (t - 0.5), atol=1e-12)
    np.testing.assert_allclose(np.delete(q, 4, axis=1), 0.0, atol=1e-12)


def test_no_switch_no_warning():
    result = run("compare", "puma560", "--at", "1", "--format", "json", "--allow-branch-switch")
    assert result.exit_code == 0 and result.stderr == ""
    assert json.loads(result.stdout)["branch_switches"] == []


def test_branch_that_ceases_to_exist_stops(tmp_path):
    path = write(tmp_path, REACHING_OUT % "name: back/up/no-flip")
    for extra in ([], ["--allow-branch-switch"]):
        result = run("solve", path, "--at", "1", *extra)
        assert result.exit_code == 1
        assert "the branch ceases to exist between t = 0.25 and 0.3 s" in result.stderr
        assert "workspace boundary" in result.stderr


def test_front_branch_reaches_out_where_the_back_one_cannot(tmp_path):
    path = write(tmp_path, REACHING_OUT % "name: front/up/flip")
    linkage, motion = load(path)
    result = analyse(linkage, motion)
    assert result.branch_switches == ()
    assert np.max(result.residual) < 1e-12


def test_pose_out_of_reach_stops(tmp_path):
    text = (REACHING_OUT % "name: front/up/flip").replace("380 + 300*t", "380 + 600*t")
    result = run("solve", write(tmp_path, text))
    assert result.exit_code == 1
    assert "no inverse solution: the pose is out of reach" in result.stderr
    # W = 300 + 600 t reaches 150 + sqrt(549.5² − 150²) = 678.6 mm at t ≈ 0.631
    t = float(result.stderr.split("at t = ")[1].split(" s")[0])
    assert 0.631 < t <= 0.631 + 1 / 20


def test_sample_exactly_at_the_wrist_singularity(tmp_path):
    """With 8 intervals t = 0.5 is a sample: there the two wrist solutions coincide (θ5 = 0)."""
    path = write(tmp_path, THROUGH_WRIST)
    result = run("solve", path, "--intervals", "8", "--at", "1")
    assert result.exit_code == 1
    assert result.stderr.startswith("kinacc: error: at t = 0.5 s: two solutions meet here")
    allowed = run("solve", path, "--intervals", "8", "--at", "1", "--allow-branch-switch",
                  "--format", "json")
    assert allowed.exit_code == 0, allowed.output
    (switch,) = json.loads(allowed.stdout)["branch_switches"]
    assert switch["condition"] == "meet" and switch["t"] == 0.5
    assert (switch["from"], switch["to"]) == ("front/down/flip", "front/down/no-flip")
    # reporting the singular instant itself is refused: the rates are unbounded there
    at_singular = run("solve", path, "--intervals", "8", "--at", "0.5", "--allow-branch-switch")
    assert at_singular.exit_code == 1 and "cond(J)" in at_singular.stderr


def _moving_arm(tmp_path, rows, seed):
    """A file for the arm of ``rows`` whose end-effector moves near the pose of a seeded
    random configuration: constant orientation, the origin on a small Lissajous curve."""
    from tests.test_wrist import arm_file, load_arm, reached

    *_, problem, _ = load_arm(arm_file(tmp_path, rows, name="template.yaml"))
    T = reached(problem, np.random.default_rng(seed).uniform(-math.pi, math.pi, (1, 6)))[0]
    x, y, z = (repr(float(v)) for v in T[:3, 3])
    matrix = "[" + ", ".join("[" + ", ".join(repr(float(v)) for v in row) + "]"
                             for row in T[:3, :3]) + "]"
    text = open(arm_file(tmp_path, rows, name="template.yaml")).read()
    text = text.replace("position: [300, 100, 400]",
                        f"position: [{x} + 30*sin(t), {y} + 20*(1 - cos(t)), {z} + 10*sin(2*t)]")
    text = text.replace("orientation: {rpy: [0.1, 0.2, 0.3]}", f"orientation: {{matrix: {matrix}}}")
    text = text.replace("time: {start: 0, stop: 1, intervals: 4}",
                        "time: {start: 0, stop: 2, intervals: 60}")
    return load(write(tmp_path, text, "moving.yaml"))


@pytest.mark.parametrize("route,seed,followed", [("quartic", 1, 8), ("elbow-first", 1, 8),
                                                 ("quartic", 3, 2)])
def test_general_routes_follow_like_newton(tmp_path, route, seed, followed):
    """Arms of the other two routes (the quartic's slots come in eigenvalue order): every
    branch the closed form follows, Newton continuation follows alike; where the closed form
    says a branch ends, Newton cannot follow it either."""
    from kinacc.core.errors import AnalysisError
    from tests.test_wrist import GENERIC, MEETING_12

    linkage, motion = _moving_arm(tmp_path, GENERIC if route == "quartic" else MEETING_12, seed)
    problem = problem_for(linkage, motion)
    assert wrist.detect(problem).route == route
    prescribed = prescribe(problem, motion, motion.grid.times())
    agreed = 0
    for index, solution in enumerate(enumerate_solutions(problem, prescribed.row(0)).items):
        try:
            closed = analyse(linkage, motion, branch=Branch(index=index)).q
        except AnalysisError as error:
            assert "ceases to exist" in error.message
            with pytest.raises(AnalysisError, match="cannot follow the branch"):
                follow(problem, motion, prescribed, solution.q)
            continue
        assert np.max(wrapped(closed, follow(problem, motion, prescribed, solution.q))) < 1e-9
        agreed += 1
    assert agreed == followed


# --- the one-slot shortcut of the tracking ----------------------------------------------------
@pytest.mark.parametrize("which", ["fanuc", "puma"])
def test_one_slot_path_is_the_all_candidates_path_to_the_last_bit(request, which, monkeypatch):
    """Every branch, whole motion: the shortcut (followed slot and its wrist partner only)
    against the matching over all eight candidates — the same arithmetic, so bit for bit."""
    from kinacc.solve import tracking

    linkage, motion = request.getfixturevalue(which)
    problem = problem_for(linkage, motion)
    arm = wrist.detect(problem)
    times = np.linspace(motion.grid.start, motion.grid.stop, 401)
    pose = prescribe(problem, motion, times).pose
    solutions = enumerate_solutions(problem, prescribe(problem, motion, times[:1])).items
    taken = 0
    for solution in solutions:
        fast = tracking._one_slot(arm, times, pose, solution.q, tracking.DEFAULT)
        monkeypatch.setattr(tracking, "_one_slot", lambda *args: None)
        full, switches = tracking.follow(arm, motion, times, pose, solution.q)
        monkeypatch.undo()
        if fast is not None:
            taken += 1
            path, chain = fast
            np.testing.assert_array_equal(tracking._finish(arm, times, path, pose, solution.q, chain),
                                          full)
            assert switches == []
    assert taken == len(solutions)      # no branch of these motions comes near another


def test_one_slot_declines_where_a_branch_meets_another(tmp_path):
    """A motion through θ5 = 0 (the wrist roots meet): the shortcut cannot prove the path and
    leaves the decision to the matching over all candidates, which stops there."""
    from kinacc.solve import tracking

    linkage, motion = load(write(tmp_path, THROUGH_WRIST))
    problem = problem_for(linkage, motion)
    arm = wrist.detect(problem)
    times = np.linspace(motion.grid.start, motion.grid.stop, 201)
    prescribed = prescribe(problem, motion, times)
    q0 = tracking.start(problem, prescribed, motion.branch)
    assert tracking._one_slot(arm, times, prescribed.pose, q0, tracking.DEFAULT) is None
    with pytest.raises(AnalysisError, match="two solutions meet"):   # at t = 0.5, a sample
        tracking.follow(arm, motion, times, prescribed.pose, q0)


TWO_LINK = PLANAR_2R_HEAD + """motion:
  time: {start: 0, stop: 2, intervals: 200}
  inputs: {0-1: 30*t, 1-2: 45*sin(pi*t)}
"""


def test_a_serial_chain_with_every_pair_driven_has_one_solution_exactly(tmp_path):
    """Forward analysis: nothing to solve, so one solution (the inputs), complete — not a
    numeric search that 'may be incomplete' — and the count in the singular."""
    path = tmp_path / "two-link.yaml"
    path.write_text(TWO_LINK)
    result = CliRunner().invoke(main, ["branches", str(path), "--at", "0.5", "--format", "json"])
    assert result.exit_code == 0, result.output
    listing = json.loads(result.stdout)
    assert listing["complete"] is True and listing["method"] == "every pair driven"
    (only,) = listing["solutions"]
    assert only["positions"] == pytest.approx([math.radians(15.0), math.radians(45.0)], rel=1e-15)
    assert listing["selected"] == 0 and only["condition_number"] == 1.0
    table = CliRunner().invoke(main, ["branches", str(path)], env={"COLUMNS": "100"})
    assert "1 solution (every pair driven)." in table.stdout
