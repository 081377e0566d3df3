"""Closed linkages: assemblies against textbook closed forms and the numeric search, the mirror
symmetries of the branches, Schönflies examples, the Bennett relation, and mobility errors.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from click.testing import CliRunner

from kinacc.analysis import analyse
from kinacc.cli import main
from kinacc.input.catalog import linkage_dir
from kinacc.input.loader import load
from kinacc.model.motion import Branch
from kinacc.solve.branch import _search, enumerate_solutions
from kinacc.solve.closed_forms import raw_assemblies
from kinacc.solve.equations import Problem
from kinacc.solve.kinematics import pair_axes
from kinacc.solve.position import Prescribed, closure_error
from kinacc.solve.tolerances import DEFAULT
from tests.conftest import write

PLANAR = ["planar-four-bar", "slider-crank", "six-bar"]
CLOSED = ["spherical-four-bar"] + PLANAR + ["bennett"]


def shipped(stem):
    return load(str(linkage_dir() / f"{stem}.yaml"))


def _cli(*args):
    return CliRunner().invoke(main, list(args))


def _origins(linkage, q):
    """Pair-frame origins (the pin points as drawn) at configurations q, shape (N, n, 3)."""
    return pair_axes(linkage, np.atleast_2d(q))[..., :3, 3]


# --------------------------------------------------------------------------- Freudenstein
A_, B_, C_, D_ = 40.0, 120.0, 80.0, 100.0  # crank, coupler, rocker, ground (planar-four-bar.yaml)


def textbook_four_bar(theta2, omega2, alpha2, dims=(A_, B_, C_, D_)):
    """Open assembly of the 40/120/80/100 crank-rocker (or of crank, coupler, rocker, ground
    ``dims``), written independently of kinacc.

    Position: Freudenstein's equation K1 cos θ4 − K2 cos θ2 + K3 = cos(θ2 − θ4) as the
    half-angle quadratic A t² + B t + C = 0, t = tan(θ4/2) (Norton's form); the root is the one
    whose triangle A, B, O4 turns the same way as in the file's drawing. Rates: the derivatives
    of the vector loop a e^{iθ2} + b e^{iθ3} = d + c e^{iθ4}, solved by hand.
    """
    a, b, c, d = dims
    K1, K2, K3 = d / a, d / c, (a * a - b * b + c * c + d * d) / (2 * a * c)
    A = np.cos(theta2) - K1 - K2 * np.cos(theta2) + K3
    B = -2 * np.sin(theta2)
    C = K1 - (K2 + 1) * np.cos(theta2) + K3
    roots = [2 * np.arctan2(-B + sign * np.sqrt(B * B - 4 * A * C), 2 * A) for sign in (1, -1)]
    pin_a = a * np.exp(1j * theta2)
    theta4 = None
    for root in roots:
        pin_b = d + c * np.exp(1j * root)
        turn = np.imag(np.conj(pin_b - pin_a) * (d - pin_a))  # (B − A) × (O4 − A)
        theta4 = np.where(turn < 0, root, theta4 if theta4 is not None else root)
    pin_b = d + c * np.exp(1j * theta4)
    np.testing.assert_allclose(np.abs(pin_b - pin_a), b, rtol=1e-13)  # the closed form closes
    theta3 = np.angle(pin_b - pin_a)
    omega3 = a * omega2 * np.sin(theta4 - theta2) / (b * np.sin(theta3 - theta4))
    omega4 = a * omega2 * np.sin(theta2 - theta3) / (c * np.sin(theta4 - theta3))
    # b α3 i e^{iθ3} − c α4 i e^{iθ4} = R, with R the known terms of the second derivative
    R = (-a * (1j * alpha2 - omega2**2) * np.exp(1j * theta2)
         + b * omega3**2 * np.exp(1j * theta3) - c * omega4**2 * np.exp(1j * theta4))
    alpha3 = -np.real(R * np.exp(-1j * theta4)) / (b * np.sin(theta3 - theta4))
    alpha4 = np.real(R * np.exp(-1j * theta3)) / (c * np.sin(theta4 - theta3))
    return theta3, theta4, omega3, omega4, alpha3, alpha4


def _wrapped(a, b):
    return np.vectorize(math.remainder)(a - b, 2 * math.pi)


def test_planar_four_bar_against_freudenstein(tmp_path):
    """Coupler and rocker angles, rates and accelerations of the solver against the textbook
    closed form, to 1e-9 (both are exact; the solver's positions are converged to 1e-12)."""
    text = (linkage_dir() / "planar-four-bar.yaml").read_text()
    text = text.replace("O2: 360*t ", "O2: 30 + 360*t + 40*sin(2*pi*t) ")  # with α2 ≠ 0
    linkage, motion = load(write(tmp_path, text))
    result = analyse(linkage, motion)
    t = result.t
    theta2 = np.radians(30 + 360 * t + 40 * np.sin(2 * np.pi * t))
    omega2 = np.radians(360 + 80 * np.pi * np.cos(2 * np.pi * t))
    alpha2 = np.radians(-160 * np.pi**2 * np.sin(2 * np.pi * t))
    th3, th4, w3, w4, a3, a4 = textbook_four_bar(theta2, omega2, alpha2)
    # the file's pairs: O2 = θ2, A = θ3 − θ2, B = θ4 − θ3, O4 = θ4
    expected_q = np.stack([theta2, th3 - theta2, th4 - th3, th4], axis=1)
    expected_w = np.stack([omega2, w3 - omega2, w4 - w3, w4], axis=1)
    expected_a = np.stack([alpha2, a3 - alpha2, a4 - a3, a4], axis=1)
    assert np.max(np.abs(_wrapped(result.q, expected_q))) < 1e-9
    np.testing.assert_allclose(result.qd, expected_w, rtol=0, atol=1e-9 * np.max(np.abs(expected_w)))
    np.testing.assert_allclose(result.qdd, expected_a, rtol=0, atol=1e-9 * np.max(np.abs(expected_a)))


# --------------------------------------------------------------------------- Schönflies
@pytest.fixture(scope="module", params=CLOSED)
def motion_result(request):
    linkage, motion = shipped(request.param)
    return request.param, analyse(linkage, motion)


def test_planar_examples_adams_style_equals_relative(motion_result):
    """Planar (Schönflies) linkages: every axis stays parallel, E = Ω × ω s = 0, so |α#| = |α|
    at every sample (theory.md); the spatial ones must differ at the pairs off the ground."""
    stem, result = motion_result
    angular = [j for j, p in enumerate(result.linkage.pairs) if p.is_angular]
    magnitude = result.adams_magnitude[:, angular]
    relative = np.abs(result.qdd[:, angular])
    scale = np.max(magnitude)
    if stem in PLANAR:
        np.testing.assert_allclose(magnitude, relative, rtol=1e-12, atol=1e-12 * scale)
        assert np.max(np.linalg.norm(result.difference, axis=-1)) <= 1e-12 * scale
    else:
        linkage = result.linkage
        for j, pair in enumerate(linkage.pairs):
            gap = np.max(result.adams_magnitude[:, j] - np.abs(result.qdd[:, j]))
            if linkage.fixed in (pair.parent, pair.child):
                assert gap <= 1e-12 * scale
            else:
                assert gap > 1e-2 * scale, (pair.name, gap)


def test_bennett_relation():
    """Bennett (1903): θ3 = −θ1, θ4 = −θ2, tan(θ1/2) tan(θ2/2) = sin((α2+α1)/2)/sin((α2−α1)/2),
    with α1 = 30°, α2 = 60° of the file, along the whole motion (exact identities)."""
    q = analyse(*shipped("bennett")).q
    assert np.max(np.abs(_wrapped(q[:, 2], -q[:, 0]))) < 1e-10
    assert np.max(np.abs(_wrapped(q[:, 3], -q[:, 1]))) < 1e-10
    a1, a2 = math.radians(30), math.radians(60)
    ratio = math.sin((a2 + a1) / 2) / math.sin((a2 - a1) / 2)
    np.testing.assert_allclose(np.tan(q[:, 0] / 2) * np.tan(q[:, 1] / 2), ratio, rtol=1e-10)


def test_the_shipped_closed_examples_have_mobility_one(motion_result):
    """n − rank of the loop equations is 1 along the motion (Bennett: 4 − 3 although
    Grübler–Kutzbach counts 6·3 − 5·4 = −2)."""
    from kinacc.solve.mobility import numeric_rank, weighted_jacobian

    _, result = motion_result
    linkage = result.linkage
    problem = Problem.build(linkage, (), with_pose=False)
    for q in result.q[::40]:
        assert len(linkage.pairs) - numeric_rank(weighted_jacobian(problem, q)) == 1


# --------------------------------------------------------------------------- closed forms
def _problem_driven_at(linkage, driven, value):
    problem = Problem.build(linkage, [driven], with_pose=False)
    zeros = np.zeros((1, problem.n_rows))
    prescribed = Prescribed(np.zeros(1), None, zeros, zeros, np.array([[value]]),
                            np.zeros((1, 1)), np.zeros((1, 1)))
    return problem, prescribed


FOUR_PAIR = ["planar-four-bar", "slider-crank", "spherical-four-bar"]


@pytest.fixture(scope="module")
def followed():
    """Configurations the shipped four-pair linkages pass through (away from tangencies)."""
    return {stem: analyse(*shipped(stem), at=[0.23, 0.61]).q for stem in FOUR_PAIR}


def _gap(problem, a, b):
    return float(np.max(np.abs(_wrapped(a, b) / problem.column_weights())))


@pytest.mark.parametrize("stem", FOUR_PAIR)
@pytest.mark.parametrize("driven", [0, 1, 2, 3])
def test_closed_forms_whichever_pair_is_driven(followed, stem, driven):
    """Whichever pair is driven (so every ordering of R and P pairs the closed forms handle),
    the closed form finds two assemblies, one of them the configuration the motion is in;
    unpolished, its candidates already close the loop to rounding."""
    linkage, _ = shipped(stem)
    for q in followed[stem]:
        problem, prescribed = _problem_driven_at(linkage, driven, q[driven])
        closed = enumerate_solutions(problem, prescribed)
        assert closed.complete and closed.method.startswith("closed form")
        assert len(closed.items) == 2
        assert min(_gap(problem, s.q, q) for s in closed.items) < 1e-9
        assert _gap(problem, closed.items[0].q, closed.items[1].q) > 1e-3
        raw = np.array(raw_assemblies(problem, prescribed))
        residual = np.linalg.norm(closure_error(problem, raw, prescribed) * problem.row_weights(),
                                  axis=-1)
        assert np.max(residual) < 1e-11


def _same_as_search(stem, driven, q):
    linkage, _ = shipped(stem)
    problem, prescribed = _problem_driven_at(linkage, driven, q[driven])
    closed = enumerate_solutions(problem, prescribed).items
    numeric = _search(problem, prescribed, DEFAULT)
    assert len(numeric) == len(closed) == 2
    for a, b in zip(closed, numeric):
        assert _gap(problem, a.q, b.q) < 1e-9


@pytest.mark.parametrize("stem, driven", [("planar-four-bar", 0), ("slider-crank", 0),
                                          ("spherical-four-bar", 3)])
def test_closed_forms_find_what_the_numeric_search_finds(followed, stem, driven):
    """The same set of assemblies as 256 seeded Newton starts (the file's driven pair)."""
    _same_as_search(stem, driven, followed[stem][0])


@pytest.mark.slow
@pytest.mark.parametrize("stem", FOUR_PAIR)
@pytest.mark.parametrize("driven", [0, 1, 2, 3])
def test_closed_forms_find_what_the_numeric_search_finds_any_input(followed, stem, driven):
    _same_as_search(stem, driven, followed[stem][1])


def test_six_bar_loops_in_sequence():
    """The Watt six-bar's two four-bar loops solved in turn: 2 × 2 assemblies, each closing
    both loops unpolished; the same four as the numeric search finds (slow test below)."""
    linkage, motion = shipped("six-bar")
    q = analyse(linkage, motion, at=[0.37]).q[0]
    problem, prescribed = _problem_driven_at(linkage, 0, q[0])
    raw = np.array(raw_assemblies(problem, prescribed))
    assert raw.shape == (4, 7)
    residual = np.linalg.norm(closure_error(problem, raw, prescribed) * problem.row_weights(), axis=-1)
    assert np.max(residual) < 1e-11
    assert min(_gap(problem, r, q) for r in raw) < 1e-9


@pytest.mark.slow
def test_six_bar_closed_form_finds_what_the_numeric_search_finds():
    linkage, motion = shipped("six-bar")
    q = analyse(linkage, motion, at=[0.37]).q[0]
    problem, prescribed = _problem_driven_at(linkage, 0, q[0])
    closed = enumerate_solutions(problem, prescribed).items
    numeric = _search(problem, prescribed, DEFAULT)
    assert len(closed) == len(numeric) == 4
    for a, b in zip(closed, numeric):
        assert _gap(problem, a.q, b.q) < 1e-9


def test_a_closed_form_that_does_not_apply_declines(tmp_path):
    # a pair outside every loop is not found by solving loops: decline, the search decides
    text = FLAG % ("[0, 0, 1]", "{O2: 360*t, E: 10*t}")
    linkage, _ = load(write(tmp_path, text))
    problem, prescribed = _problem_driven_at(linkage, 0, 0.0)
    assert raw_assemblies(problem, prescribed) is None
    linkage, _ = shipped("bennett")
    problem, prescribed = _problem_driven_at(linkage, 0, 0.5)
    assert raw_assemblies(problem, prescribed) is None  # neither parallel nor concurrent axes
    assert not enumerate_solutions(problem, prescribed).complete


def test_no_assembly_beyond_the_rockers_limit():
    """Driving the rocker beyond 128.68° (cos θ4 = −0.625, crank and coupler folded): the
    closed form finds no assembly, and just inside the limit two."""
    linkage, _ = shipped("planar-four-bar")
    limit = math.acos(-0.625)
    for value, count in ((limit + 1e-6, 0), (limit - 1e-6, 2)):
        problem, prescribed = _problem_driven_at(linkage, 3, value)
        solutions = enumerate_solutions(problem, prescribed)
        assert solutions.complete and len(solutions.items) == count


# --------------------------------------------------------------------------- branches
def _branches_json(name, *extra):
    result = _cli("branches", name, "--format", "json", *extra)
    assert result.exit_code == 0, result.output
    return json.loads(result.stdout)


@pytest.mark.parametrize("stem, count, closed_form", [
    ("spherical-four-bar", 2, True), ("planar-four-bar", 2, True), ("slider-crank", 2, True),
    ("six-bar", 4, True), ("bennett", 1, False)])
def test_branches_of_every_closed_example(stem, count, closed_form):
    listing = _branches_json(stem)
    assert len(listing["solutions"]) == count
    assert listing["complete"] is closed_form
    assert listing["selected"] is not None and listing["note"] is None
    linkage, motion = shipped(stem)
    problem = Problem.build(linkage, motion.inputs.keys(), with_pose=False)
    here = Prescribed(np.zeros(1), None, np.zeros((1, problem.n_rows)), np.zeros((1, problem.n_rows)),
                      *motion.input_jets(np.array([motion.grid.start])))
    q = np.array([s["positions"] for s in listing["solutions"]])
    assert np.max(np.linalg.norm(closure_error(problem, q, here) * problem.row_weights(), axis=-1)) < 1e-12


def test_branches_four_bar_prints_both_mirror_assemblies():
    """examples.md: at θ4 = 0 the assemblies are (θ1, θ2, θ3) and (−θ1, −θ2, −θ3)."""
    result = _cli("branches", "four-bar", "--at", "0")
    assert result.exit_code == 0
    rows = [line for line in result.stdout.splitlines() if "0.000000" in line]
    assert len(rows) == 2
    assert rows[0].split()[:4] == ["►0", "-1.038268", "-1.672775", "1.772676"]
    assert rows[1].split()[:4] == ["1", "1.038268", "1.672775", "-1.772676"]
    first, second = (np.array(s["positions"]) for s in _branches_json("four-bar", "--at", "0")["solutions"])
    np.testing.assert_allclose(first[:3], [-1.03826786, -1.67277542, 1.77267647], atol=5e-9)
    np.testing.assert_allclose(second[:3], -first[:3], atol=1e-12)


def test_spherical_other_branch_is_the_mirror_motion():
    """Conjugation by RotX(π) maps RotZ(θ) to RotZ(−θ) and keeps RotX(α): the loop closes at −θ
    when it closes at θ. So branch 1 at t is branch 0 at 1 − t (θ4 → −θ4 = θ4(1 − t) mod 2π)
    mirrored: q₁(t) = −q₀(1 − t), ω₁(t) = ω₀(1 − t), α₁(t) = −α₀(1 − t). Checked against the
    examples.md values at 0.35 (branch 0) through the CLI, and along the motion."""
    doc = json.loads(_cli("compare", "four-bar", "--at", "0.65", "--branch", "1", "--format",
                          "json").stdout)
    joints = doc["samples"][0]["joints"]
    reference_q = [-1.60039716, -0.78930721, -0.53985718]
    reference_w = [2.30991962, 3.63563266, -8.84735619]
    reference_a = [42.43720883, -3.48177953, -32.52035964]
    for j in range(3):
        assert math.remainder(joints[j]["position"] + reference_q[j], 2 * math.pi) == pytest.approx(0, abs=5e-8)
        assert joints[j]["velocity"] == pytest.approx(reference_w[j], rel=1e-6)
        assert joints[j]["acceleration"] == pytest.approx(-reference_a[j], rel=1e-6)
    # and at the same instant the other branch gives other results
    other = json.loads(_cli("compare", "four-bar", "--at", "0.35", "--branch", "1", "--format",
                            "json").stdout)["samples"][0]["joints"]
    assert abs(other[0]["acceleration"] - reference_a[0]) > 1.0
    assert abs(other[1]["adams_style"]["magnitude"] - 8.97345388) > 1.0
    linkage, motion = shipped("spherical-four-bar")
    t = np.linspace(0.05, 0.95, 19)
    zero = analyse(linkage, motion, at=t)
    one = analyse(linkage, motion, at=1 - t, branch=Branch(index=1))
    # `one` is reported in increasing time, i.e. at 1 − t reversed
    assert np.max(np.abs(_wrapped(one.q[::-1, :3], -zero.q[:, :3]))) < 1e-9
    np.testing.assert_allclose(one.qd[::-1], zero.qd, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(one.qdd[::-1], -zero.qdd, rtol=1e-9, atol=1e-8)


def _reflect(points, through, other):
    """Reflect ``points`` about the line through ``through`` and ``other`` (in the xy plane)."""
    u = other - through
    u = u / np.linalg.norm(u, axis=-1, keepdims=True)
    r = points - through
    return through + 2 * np.sum(r * u, axis=-1, keepdims=True) * u - r


def test_planar_four_bar_assemblies_are_reflections_of_the_coupler():
    """The two assemblies share the crank pin A and the rocker pivot O4; B is reflected about
    the line A–O4 (the triangle A B O4 is the same, flipped) — at every sample of both followed
    branches, and choosing the other branch changes the results."""
    linkage, motion = shipped("planar-four-bar")
    default = analyse(linkage, motion)
    listing = _branches_json("planar-four-bar")
    other = 1 - listing["selected"]
    crossed = analyse(linkage, motion, branch=Branch(index=other))
    P_open, P_crossed = _origins(linkage, default.q), _origins(linkage, crossed.q)
    A, B, O4 = 1, 2, 3
    np.testing.assert_allclose(P_crossed[:, A], P_open[:, A], atol=1e-9)
    np.testing.assert_allclose(P_crossed[:, B], _reflect(P_open[:, B], P_open[:, A], P_open[:, O4]),
                               atol=1e-9 * 100)
    assert np.min(np.linalg.norm(P_crossed[:, B] - P_open[:, B], axis=-1)) > 1.0  # mm: distinct
    # mirror images turn the other way: the rocker's and coupler's rates change
    assert np.max(np.abs(crossed.qd[:, 3] - default.qd[:, 3])) > 1.0


def test_slider_crank_assemblies_are_reflections_of_the_rod():
    """The two assemblies of the slider-crank reflect the rod about the line through A
    perpendicular to the slide: x_B' = 2 x_A − x_B."""
    linkage, motion = shipped("slider-crank")
    for t in (0.0, 0.2, 0.55, 0.9):
        problem = Problem.build(linkage, motion.inputs.keys(), with_pose=False)
        from kinacc.solve.position import prescribe

        solutions = enumerate_solutions(problem, prescribe(problem, motion, [t]))
        assert len(solutions.items) == 2
        first, second = (_origins(linkage, s.q)[0] for s in solutions.items)
        x_a = first[1, 0]
        assert second[2, 0] == pytest.approx(2 * x_a - first[2, 0], abs=1e-9)
        assert second[2, 1] == pytest.approx(first[2, 1], abs=1e-9) == pytest.approx(20.0, abs=1e-9)


def test_six_bar_has_two_times_two_assemblies():
    listing = _branches_json("six-bar")
    q = np.round(np.array([s["positions"] for s in listing["solutions"]]), 6)
    loop1 = {tuple(row[1:4]) for row in q}
    assert len(loop1) == 2
    for key in loop1:
        assert len({tuple(row[4:]) for row in q if tuple(row[1:4]) == key}) == 2


# --------------------------------------------------------------------------- bad inputs
def _four_bar_with(tmp_path, inputs, name="linkage.yaml"):
    text = (linkage_dir() / "planar-four-bar.yaml").read_text()
    text = text.replace("    O2: 360*t               # one turn per second: ω2 = 2π rad/s", inputs)
    assert inputs in text
    return write(tmp_path, text, name)


def _error(args, status=2):
    result = _cli(*args)
    assert result.exit_code == status, result.output
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("kinacc: error: "), result.stderr
    assert result.stdout == ""
    return lines[0]


@pytest.mark.parametrize("command", ["solve", "branches"])
def test_too_many_and_too_few_inputs(tmp_path, command):
    message = _error([command, _four_bar_with(tmp_path, "    O2: 360*t\n    O4: 60")], 2)
    lines = (linkage_dir() / "planar-four-bar.yaml").read_text().splitlines()
    line = lines.index("  inputs:") + 2  # where the mapping under the file's 'inputs:' starts
    assert f"linkage.yaml:{line}: key 'motion.inputs'" in message
    assert "needs 1 input (its mobility: 4 pairs − rank 3 of the loop equations" in message
    assert "but 2 pairs are driven (O2, O4); any one of O2, A, B, O4 could be the input" in message
    message = _error([command, _four_bar_with(tmp_path, "    {}", "none.yaml")], 2)
    assert "needs 1 input" in message and "but 0 pairs are driven (none)" in message


def test_a_driven_pair_that_does_not_exist(tmp_path):
    message = _error(["solve", _four_bar_with(tmp_path, "    O9: 360*t")], 2)
    assert "key 'motion.inputs.O9': no pair named 'O9'" in message


FLAG = """
name: four-bar with a flag
units: {length: mm, angle: deg}
fixed: ground
pairs:
  - {name: O2, type: R, joins: [ground, crank], axis: [0, 0, 1], point: [0, 0, 0]}
  - {name: A, type: R, joins: [crank, coupler], axis: [0, 0, 1], point: [40, 0, 0]}
  - {name: B, type: R, joins: [coupler, rocker], axis: [0, 0, 1], point: [410/3, sqrt(6400 - (110/3)**2), 0]}
  - {name: O4, type: R, joins: [ground, rocker], axis: %s, point: [100, 0, 0]}
  - {name: E, type: R, joins: [coupler, flag], axis: [0, 0, 1], point: [80, 20, 0]}
motion:
  time: {start: 0, stop: 1, intervals: 10}
  inputs: %s
"""


def test_inputs_that_do_not_determine_the_linkage(tmp_path):
    """Mobility 2 (the loop and a dangling flag): two inputs, but both in the loop."""
    message = _error(["solve", write(tmp_path, FLAG % ("[0, 0, 1]", "{O2: 360*t, A: 10*t}"))], 2)
    assert "the inputs O2, A do not determine the other pairs: 1 freedom stays undetermined" in message
    assert "for example {O2, E} or {A, E}" in message
    good = analyse(*load(write(tmp_path, FLAG % ("[0, 0, 1]", "{O2: 360*t, E: 10*t}"), "ok.yaml")),
                   at=[0.5])
    assert good.qd[0, 4] == pytest.approx(math.radians(10), rel=1e-12)


def test_a_structure_cannot_move(tmp_path):
    """Tilt one axis of the four-bar: a generic spatial 4R loop is rigid (rank 4)."""
    text = FLAG % ("[0, 0.2, 1]", "{O2: 360*t}")
    text = text.replace("  - {name: E", "#")
    message = _error(["solve", write(tmp_path, text)], 2)
    assert "cannot move: its mobility is 0 (4 pairs − rank 4 of the loop equations" in message


def test_unassemblable_start(tmp_path):
    message = _error(["solve", _four_bar_with(tmp_path, "    O4: 360*t")], 1)
    assert message == ("kinacc: error: at t = 0 s: cannot assemble the linkage with inputs "
                       "O4 = 0 rad: the loops do not close for these input values (beyond the "
                       "linkage's range of motion?)")


def test_input_beyond_the_rockers_limit_during_the_motion(tmp_path):
    """Rocker driven from 90° at 60°/s: it reaches its limit 128.682° (cos θ4 = −0.625) at
    t = 0.64470 s; the error names that instant and the input value."""
    message = _error(["solve", _four_bar_with(tmp_path, "    O4: 90 + 60*t")], 1)
    limit = math.acos(-0.625)
    t_limit = (math.degrees(limit) - 90) / 60
    t = float(message.split("at t = ")[1].split(" s:")[0])
    value = float(message.split("O4 = ")[1].split(" rad")[0])
    # the continuation halves the last interval 12 times: 1/360/4096 s ≈ 7e-7 s
    # (and the message rounds t to 6 digits)
    assert abs(t - t_limit) < 1e-5
    assert abs(value - limit) < 1e-5
    assert "cannot follow the branch" in message


def test_singular_start(tmp_path):
    """Driving the coupler-rocker pair B from the drawn configuration (A on the line O2 O4):
    the other pairs' screws are dependent there, although B can be an input elsewhere."""
    drawn = "atan2(sqrt(6400 - (110/3)**2), 110/3) - atan2(sqrt(6400 - (110/3)**2), 290/3)"
    message = _error(["solve", _four_bar_with(tmp_path, f"    B: ({drawn})*180/pi + 10*t")], 1)
    assert message.startswith("kinacc: error: at t = 0 s: the start is a singular configuration")
    assert "with inputs B = 0.460493 rad" in message

