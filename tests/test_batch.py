"""The batched Newton continuation (kinacc.solve.batch) against the per-sample one it replaces.

The reference is the per-sample path kept in kinacc.solve.position (``follow``, ``advance``:
Newton from the previous sample advanced by its velocity, halving where a step fails) and,
for the rates, a per-sample least-squares solve (LAPACK's SVD-based ``lstsq``) of the weighted
equations ``J_u q̇_u = V − J_in q̇_in`` and ``J_u q̈_u = A_R − L − J_in q̈_in`` (theory.md) at the
reference positions. Agreement is asked to 1e-10: positions in rad (lengths divided by the
linkage's length scale), rates and accelerations relative to their largest magnitude over the
motion. Both paths stop Newton at a weighted residual below 1e-12, so they agree to about
that times cond(J).

Every failure the per-sample path reports must come from the batched one too, with the same
message at the same instant (± one sample): an input beyond the range of motion (Newton does
not converge), a singular configuration, the solution jumping between branches — the last
two with tightened tolerances, which make them happen at a known sample.
"""

from __future__ import annotations

import re

import numpy as np
import pytest

import kinacc
from kinacc.analysis import analyse, checked_start, problem_for
from kinacc.core.errors import AnalysisError
from kinacc.geometry.adams import adams_style
from kinacc.input.catalog import linkage_dir
from kinacc.model.motion import TimeGrid
from kinacc.solve import batch, wrist
from kinacc.solve.position import advance, follow, prescribe, rates_at
from kinacc.solve.tolerances import DEFAULT, Tolerances
from tests.conftest import write

SHIPPED = sorted(linkage_dir().glob("*.yaml"))
#: Reduced grids: enough samples that the coarse pass and the fill both run (> 4 · STRIDE).
INTERVALS = 120


def newton_linkages():
    """Shipped linkages followed by the batched Newton continuation in one chart (those with
    S joints are followed in re-centred charts: tests/test_spatial_joints.py)."""
    out = []
    for path in SHIPPED:
        linkage, motion = kinacc.load(str(path))
        if wrist.detect(problem_for(linkage, motion)) is None and not linkage.spherical:
            out.append(path)
    return out


NEWTON = newton_linkages()


def test_the_newton_linkages_are_the_expected_ones():
    assert [p.stem for p in NEWTON] == ["bennett", "offset-wrist-6r", "planar-3rpr", "planar-four-bar",
                                        "redundant-7r", "six-bar", "slider-crank",
                                        "spherical-four-bar"]


def reference(linkage, motion, intervals):
    """Per-sample positions (position.follow) and per-sample lstsq rates on a grid."""
    problem = problem_for(linkage, motion)
    t = TimeGrid(motion.grid.start, motion.grid.stop, intervals).times()
    prescribed = prescribe(problem, motion, t)
    q0 = checked_start(problem, motion, motion.branch, prescribed.row(0))
    Q = follow(problem, motion, prescribed, q0)
    screws = kinacc.solve.kinematics.screws_at(linkage, Q)
    J = problem.jacobian(screws)
    known, unknown = list(problem.known), list(problem.unknown)
    rw, cw = problem.row_weights(), problem.column_weights()[unknown]
    qd = np.zeros_like(Q)
    qdd = np.zeros_like(Q)
    qd[:, known], qdd[:, known] = prescribed.qd, prescribed.qdd
    for k in range(len(t)):
        A = J[k][:, unknown] * rw[:, None] * cw[None, :]
        b = prescribed.V[k] - J[k][:, known] @ prescribed.qd[k]
        qd[k, unknown] = np.linalg.lstsq(A, b * rw, rcond=None)[0] * cw
    lie = problem.lie_screws(screws, qd)
    for k in range(len(t)):
        A = J[k][:, unknown] * rw[:, None] * cw[None, :]
        b = prescribed.A[k] - lie[k] - J[k][:, known] @ prescribed.qdd[k]
        qdd[k, unknown] = np.linalg.lstsq(A, b * rw, rcond=None)[0] * cw
    angular = screws[..., :3]
    from kinacc.analysis import parent_paths
    rate_axes = qd[..., None] * angular
    sharp = adams_style(qdd, qd, angular, parent_paths(linkage) @ rate_axes, rate_axes)
    return t, Q, qd, qdd, sharp


@pytest.mark.parametrize("path", NEWTON, ids=[p.stem for p in NEWTON])
def test_batched_analysis_agrees_with_the_per_sample_path(path):
    linkage, motion = kinacc.load(str(path))
    t, Q, qd, qdd, sharp = reference(linkage, motion, INTERVALS)
    result = analyse(linkage, motion, intervals=INTERVALS)
    np.testing.assert_array_equal(result.t, t)
    weights = problem_for(linkage, motion).column_weights()
    assert np.max(np.abs(result.q - Q) / weights) < 1e-10
    for mine, theirs in ((result.qd, qd), (result.qdd, qdd), (result.adams, sharp)):
        assert np.max(np.abs(mine - theirs)) < 1e-10 * np.max(np.abs(theirs))
    assert np.max(result.residual) < DEFAULT.position


@pytest.mark.parametrize("name", ["six-bar", "bennett"])
def test_fallback_and_restarts_give_the_same_path(name, monkeypatch):
    """With the guard so tight that most samples go to the per-sample path, and restarts after
    every two misses, the machinery that hands samples over and back yields the same path."""
    linkage, motion = kinacc.load(name)
    problem = problem_for(linkage, motion)
    t = TimeGrid(motion.grid.start, motion.grid.stop, INTERVALS).times()
    prescribed = prescribe(problem, motion, t)
    q0 = checked_start(problem, motion, motion.branch, prescribed.row(0))
    wanted = follow(problem, motion, prescribed, q0)
    calls = []
    original = batch.advance

    def counted(*args, **kwargs):
        calls.append(1)
        return original(*args, **kwargs)

    monkeypatch.setattr(batch, "advance", counted)
    assert np.max(np.abs(batch.follow(problem, motion, prescribed, q0) - wanted)) < 1e-10
    assert not calls                       # clean motion: no sample needs the per-sample path
    monkeypatch.setattr(batch, "GUARD", 1e-4)
    monkeypatch.setattr(batch, "RESUME", 2)
    got = batch.follow(problem, motion, prescribed, q0)
    assert len(calls) > 10
    assert np.max(np.abs(got - wanted)) < 1e-10
    # never meeting the batched path again: restarts, short segments used up and renewed
    segments = []
    original_segment = batch.segment
    monkeypatch.setattr(batch, "segment", lambda *a: segments.append(1) or original_segment(*a))
    monkeypatch.setattr(batch, "ALIGN", -1.0)
    monkeypatch.setattr(batch, "MIN_SPAN", 5)
    got = batch.follow(problem, motion, prescribed, q0)
    assert len(segments) > 5
    assert np.max(np.abs(got - wanted)) < 1e-10


@pytest.mark.parametrize("name", ["spherical-four-bar", "offset-wrist-6r", "slider-crank"])
def test_off_grid_instants_are_the_per_sample_continuation(name):
    """Many --at instants off the grid: each is the per-sample step from the grid sample at or
    before it (predictor, Newton), all solved at once."""
    linkage, motion = kinacc.load(name)
    problem = problem_for(linkage, motion)
    grid = motion.grid.times()
    rng = np.random.default_rng(13)
    at = np.sort(rng.uniform(motion.grid.start, motion.grid.stop, 300))
    at = np.concatenate([at, grid[[0, 5, -1]]])
    result = analyse(linkage, motion, at=at)
    on_grid = analyse(linkage, motion)
    wanted = []
    for x in result.t:
        k = max(int(np.searchsorted(grid, x, side="right")) - 1, 0)
        if abs(grid[k] - x) <= 1e-14 * max(1.0, abs(x)):
            wanted.append(on_grid.q[k])
            continue
        here = prescribe(problem, motion, [grid[k]])
        qd = rates_at(problem, on_grid.q[k], here)
        wanted.append(advance(problem, motion, on_grid.q[k], qd, float(grid[k]),
                              prescribe(problem, motion, [x]), DEFAULT)[0])
    weights = problem.column_weights()
    assert len(result.t) == len(at)
    assert np.max(np.abs(result.q - np.array(wanted)) / weights) < 1e-10


# --- failures: the same message at the same instant ---------------------------------------------
def _failure(function):
    with pytest.raises(AnalysisError) as caught:
        function()
    return caught.value


def _same_failure(problem, motion, prescribed, q0, tol):
    theirs = _failure(lambda: follow(problem, motion, prescribed, q0, tol))
    mine = _failure(lambda: batch.follow(problem, motion, prescribed, q0, tol))
    step = float(np.max(np.diff(prescribed.t)))
    assert abs(mine.t - theirs.t) <= step * (1 + 1e-9), (mine, theirs)
    numbers = re.compile(r"-?\d+(\.\d+)?(e[-+]?\d+)?")
    assert numbers.sub("#", mine.message) == numbers.sub("#", theirs.message)
    if mine.t == theirs.t:       # the inputs named are the same; a non-converging Newton's
        # residual and cond(J) are chaotic in the last bits of its start (1e-12 apart here)
        assert mine.message.split("(inputs")[1:] == theirs.message.split("(inputs")[1:]
    return mine


def _grid(name, intervals=INTERVALS, text_change=None, tmp_path=None):
    if text_change is None:
        linkage, motion = kinacc.load(name)
    else:
        text = (linkage_dir() / f"{name}.yaml").read_text()
        old, new = text_change
        assert old in text
        linkage, motion = kinacc.load(write(tmp_path, text.replace(old, new)))
    problem = problem_for(linkage, motion)
    t = TimeGrid(motion.grid.start, motion.grid.stop, intervals).times()
    prescribed = prescribe(problem, motion, t)
    return problem, motion, prescribed, checked_start(problem, motion, motion.branch,
                                                      prescribed.row(0))


def test_range_limit_is_reported_where_the_per_sample_path_reports_it(tmp_path):
    """The rocker driven beyond its limit (test_closed's case, cos θ4 = −0.625 at t ≈ 0.6447)."""
    change = ("    O2: 360*t               # one turn per second: ω2 = 2π rad/s", "    O4: 90 + 60*t")
    problem, motion, prescribed, q0 = _grid("planar-four-bar", 360, change, tmp_path)
    error = _same_failure(problem, motion, prescribed, q0, DEFAULT)
    assert "Newton did not converge" in error.message and "range of motion" in error.message
    assert abs(error.t - 0.6447) < 2e-3
    # through the whole analysis and the CLI's message alike
    with pytest.raises(AnalysisError, match="cannot follow the branch") as caught:
        analyse(problem.linkage, motion)
    assert abs(caught.value.t - error.t) <= 1 / 360


def test_arm_out_of_reach_is_reported_alike(tmp_path):
    """The offset-wrist arm's circle grown until it leaves the workspace."""
    change = ("position: [300 + 50*sin(t), 200, 650 + 50*cos(t)]",
              "position: [300 + 600*sin(t), 200, 650 + 50*cos(t)]")
    problem, motion, prescribed, q0 = _grid("offset-wrist-6r", 360, change, tmp_path)
    error = _same_failure(problem, motion, prescribed, q0, DEFAULT)
    assert "cannot follow the branch" in error.message


PARALLELOGRAM = """
name: parallelogram
units: {length: mm, angle: deg}
fixed: ground
pairs:
  - {name: O2, type: R, joins: [ground, crank], axis: [0, 0, 1], point: [0, 0, 0]}
  - {name: A, type: R, joins: [crank, coupler], axis: [0, 0, 1], point: [0, 40, 0]}
  - {name: B, type: R, joins: [coupler, rocker], axis: [0, 0, 1], point: [100, 40, 0]}
  - {name: O4, type: R, joins: [ground, rocker], axis: [0, 0, 1], point: [100, 0, 0]}
motion:
  time: {start: 0, stop: 0.5, intervals: 360}
  inputs:
    O2: 360*t
"""


def test_singular_configuration_is_reported_alike(tmp_path):
    """A parallelogram four-bar (40/100/40 on a 100 mm ground) drawn with the crank upright:
    at t = 0.25 s (sample 180) the crank has turned 90° and all four pivots are on one line —
    the change point, where J_u loses rank."""
    linkage, motion = kinacc.load(write(tmp_path, PARALLELOGRAM))
    problem = problem_for(linkage, motion)
    prescribed = prescribe(problem, motion, motion.grid.times())
    q0 = checked_start(problem, motion, motion.branch, prescribed.row(0))
    error = _same_failure(problem, motion, prescribed, q0, DEFAULT)
    assert error.t == 0.25
    assert "cannot follow the branch: singular configuration, cond(J) = " in error.message
    with pytest.raises(AnalysisError, match="singular configuration") as caught:
        analyse(linkage, motion)
    assert caught.value.t == 0.25


@pytest.mark.parametrize("name", ["six-bar", "bennett", "offset-wrist-6r"])
def test_condition_limit_is_met_where_the_per_sample_path_meets_it(name):
    """A condition limit between the motion's smallest and largest cond(J): the per-sample path
    stops where it first exceeds it (naming it as its message does for a custom limit); the
    batched one at the same sample with the same message."""
    problem, motion, prescribed, q0 = _grid(name)
    Q = follow(problem, motion, prescribed, q0)
    cond = problem.conditions(kinacc.solve.kinematics.screws_at(problem.linkage, Q))
    limit = float(np.quantile(cond, 0.5))
    tol = Tolerances(condition=limit, max_bisections=3)
    _same_failure(problem, motion, prescribed, q0, tol)


@pytest.mark.parametrize("name", ["planar-four-bar", "spherical-four-bar"])
def test_branch_meeting_is_reported_alike(name):
    """A largest accepted step so small that no sample can satisfy it: the per-sample path says
    the solution jumps between branches at the first sample; so does the batched one."""
    problem, motion, prescribed, q0 = _grid(name)
    tol = Tolerances(max_step=1e-12, max_bisections=2)
    error = _same_failure(problem, motion, prescribed, q0, tol)
    assert "the solution jumps between branches" in error.message
    assert prescribed.t[0] < error.t <= prescribed.t[1]      # (a sub-step's instant)


def test_failure_late_in_a_long_motion_is_found(tmp_path):
    """The rocker's limit reached late in a fine grid: the coarse pass stops before it, the
    per-sample path names the instant."""
    change = ("    O2: 360*t               # one turn per second: ω2 = 2π rad/s", "    O4: 90 + 60*t")
    problem, motion, prescribed, q0 = _grid("planar-four-bar", 2000, change, tmp_path)
    _same_failure(problem, motion, prescribed, q0, DEFAULT)
