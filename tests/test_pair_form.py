"""The ``pairs:`` form of a linkage file: what it builds, and every way it can be wrong.

Each bad file must give exit status 2 and one line naming the file, the line and the key.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from kinacc.analysis import analyse
from kinacc.cli import main
from kinacc.core.errors import InputError
from kinacc.geometry.transform import axis_frame
from kinacc.input.loader import load
from kinacc.model.linkage import Linkage, Pair
from kinacc.solve.position import check_reference_closure
from tests.conftest import ROOT, write

# A planar four-bar, 40/120/80 on 100 mm (the shipped one without the positions).
FOUR_BAR = """
name: four-bar
units: {{length: mm, angle: deg}}
fixed: ground
{links}
pairs:
  - {{name: O2, type: R, joins: [ground, crank], axis: [0, 0, 1], point: [0, 0, 0]}}
  - {{name: A, type: R, joins: [crank, coupler], axis: {axis_a}, point: [40, 0, 0]}}
  - {{name: B, type: R, joins: [coupler, rocker], axis: [0, 0, 1], point: [410/3, sqrt(6400 - (110/3)**2), 0]}}
  - {{name: O4, type: R, joins: [ground, rocker], axis: [0, 0, 1], point: [100, 0, 0]}}
{extra}
motion:
  time: {{start: 0, stop: 1, intervals: 36}}
  inputs: {{O2: 360*t}}
"""


def four_bar(links="", axis_a="[0, 0, 1]", extra=""):
    return FOUR_BAR.format(links=links, axis_a=axis_a, extra=extra)


def _fails(tmp_path, text):
    """Run ``kinacc solve`` on ``text``; return the error line (asserting exit 2, one line)."""
    path = write(tmp_path, text)
    result = CliRunner().invoke(main, ["solve", path, "--format", "csv"])
    assert result.exit_code == 2, result.output
    assert result.stdout == ""
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("kinacc: error: ") and "Traceback" not in result.stderr
    return lines[0]


def test_reference_configuration_and_positions(tmp_path):
    """At t = 0 the input equals its reference value, so the solution is the drawing itself:
    every pair at its 'position' (default 0), every link frame on the ground frame."""
    linkage, motion = load(write(tmp_path, four_bar()))
    assert linkage.pair_names == ("O2", "A", "B", "O4")
    assert linkage.links == ("ground", "crank", "coupler", "rocker") and linkage.fixed == "ground"
    assert len(linkage.loops) == 1
    result = analyse(linkage, motion, at=[0.0])
    np.testing.assert_allclose(result.q[0], 0.0, atol=1e-12)
    # the axes are where the file draws them
    np.testing.assert_allclose(result.axes[0], [[0, 0, 1]] * 4, atol=1e-15)
    # with positions the reported values are offset by them; the motion is the same
    shifted = four_bar().replace("point: [40, 0, 0]}", "point: [40, 0, 0], position: 10}")
    other = analyse(*load(write(tmp_path, shifted, "shifted.yaml")), at=[0.0, 0.3])
    base = analyse(linkage, motion, at=[0.0, 0.3])
    np.testing.assert_allclose(other.q[:, 1] - base.q[:, 1], math.radians(10), atol=1e-12)
    np.testing.assert_allclose(np.delete(other.q, 1, axis=1), np.delete(base.q, 1, axis=1), atol=1e-12)
    np.testing.assert_allclose(other.qdd, base.qdd, rtol=1e-12, atol=1e-12)


def test_axis_is_normalised_and_its_sense_is_the_pair_sense(tmp_path):
    base = analyse(*load(write(tmp_path, four_bar())), at=[0.1, 0.6])
    long = analyse(*load(write(tmp_path, four_bar(axis_a="[0, 0, 5]"), "long.yaml")), at=[0.1, 0.6])
    np.testing.assert_allclose(long.q, base.q, atol=1e-12)
    np.testing.assert_allclose(long.qd, base.qd, rtol=1e-12, atol=1e-12)
    # the reversed axis turns the other way: variable, rate and acceleration change sign
    flipped = analyse(*load(write(tmp_path, four_bar(axis_a="[0, 0, -2]"), "flip.yaml")), at=[0.1, 0.6])
    np.testing.assert_allclose(flipped.q[:, 1], -base.q[:, 1], atol=1e-12)
    np.testing.assert_allclose(flipped.qdd[:, 1], -base.qdd[:, 1], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(flipped.axes[:, 1], -base.axes[:, 1], atol=1e-15)


def test_names_default_to_parent_child_and_links_are_inferred(tmp_path):
    text = four_bar().replace("name: A, ", "").replace("name: B, ", "")
    linkage, _ = load(write(tmp_path, text))
    assert linkage.pair_names == ("O2", "crank-coupler", "coupler-rocker", "O4")


def test_axis_frame_is_a_right_handed_frame_on_the_axis():
    rng = np.random.default_rng(7)
    for _ in range(20):
        s = rng.normal(size=3)
        s /= np.linalg.norm(s)
        p = rng.normal(size=3) * 100
        F = axis_frame(s, p)
        np.testing.assert_allclose(F[:3, :3].T @ F[:3, :3], np.eye(3), atol=1e-14)
        assert np.linalg.det(F[:3, :3]) == pytest.approx(1.0, abs=1e-14)
        np.testing.assert_allclose(F[:3, 2], s, atol=1e-15)
        np.testing.assert_allclose(F[:3, 3], p, atol=0)


BAD = [
    # (what, change to the file, fragment of the message, key in the message)
    ("unknown link", lambda t: t.replace("joins: [crank, coupler]", "joins: [crank, cuopler]"),
     "unknown link 'cuopler' (did you mean 'coupler'?)", "pairs[1].joins[1]",
     "links: [ground, crank, coupler, rocker]"),
    ("self join", lambda t: t.replace("joins: [coupler, rocker]", "joins: [rocker, rocker]"),
     "joins link 'rocker' to itself", "pairs[2].joins", ""),
    ("unused link", lambda t: t, "link 'spare' is not connected to the fixed link 'ground'", "pairs",
     "links: [ground, crank, coupler, rocker, spare]"),
    ("zero axis", lambda t: t.replace("axis: [0, 0, 1], point: [100", "axis: [0, 0, 0], point: [100"),
     "the axis has zero length", "pairs[3].axis", ""),
    ("duplicate name", lambda t: t.replace("name: B,", "name: A,"), "pair name 'A' is used twice",
     "pairs[2].name", ""),
    ("fixed not listed", lambda t: t.replace("fixed: ground", "fixed: base"),
     "the fixed link 'base' is not in 'links'", "fixed", "links: [ground, crank, coupler, rocker]"),
    ("repeated link", lambda t: t, "link 'crank' is listed twice", "links[2]",
     "links: [ground, crank, crank, rocker]"),
    ("no fixed", lambda t: t.replace("fixed: ground\n", ""), "needs 'fixed: LINK'", None, ""),
    ("no point", lambda t: t.replace(", point: [40, 0, 0]", ""), "needs 'point'", "pairs[1]", ""),
    ("bad type", lambda t: t.replace("name: B, type: R", "name: B, type: Q"),
     "unknown pair type 'Q'", "pairs[2].type", ""),
    ("pitch on R", lambda t: t.replace("point: [100, 0, 0]}", "point: [100, 0, 0], pitch: 2}"),
     "only a helical (H) pair has a pitch", "pairs[3].pitch", ""),
    ("H without pitch", lambda t: t.replace("name: B, type: R", "name: B, type: H"),
     "needs a 'pitch'", "pairs[2]", ""),
    ("three links joined", lambda t: t.replace("joins: [ground, rocker]", "joins: [ground, rocker, crank]"),
     "'joins' lists the two links", "pairs[3].joins", ""),
    ("unknown key", lambda t: t.replace("name: O4,", "name: O4, axis2: 1,"), "unknown key 'axis2'",
     "pairs[3].axis2", ""),
    ("axes on R", lambda t: t.replace("name: O4,", "name: O4, axes: 1,"),
     "'axes' belongs to a universal (U) pair", "pairs[3].axes", ""),
    ("length unit on an angle", lambda t: t.replace("point: [40, 0, 0]}", "point: [40, 0, 0], position: 3 mm}"),
     "'mm' is not a unit of angle", "pairs[1].position", ""),
]


@pytest.mark.parametrize("what, change, fragment, key, links", BAD, ids=[b[0] for b in BAD])
def test_bad_pairs_files(tmp_path, what, change, fragment, key, links):
    message = _fails(tmp_path, change(four_bar(links=links)))
    assert fragment in message
    assert "linkage.yaml:" in message  # the file and a line
    if key is not None:
        assert f"key '{key}'" in message


def test_links_not_connected_to_the_ground(tmp_path):
    text = four_bar(extra="  - {name: X, type: R, joins: [left, right], axis: [0, 0, 1], point: [0, 0, 0]}")
    message = _fails(tmp_path, text)
    assert "links 'left', 'right' are not connected to the fixed link 'ground'" in message


def test_dh_and_pairs_keys_do_not_mix(tmp_path):
    text = four_bar().replace("fixed: ground", "fixed: ground\ndh: {convention: distal, rows: []}")
    assert "either as a 'dh' table, as 'pairs' or as a 'model'" in _fails(tmp_path, text)
    spherical = (ROOT / "linkages" / "spherical-four-bar.yaml").read_text()
    message = _fails(tmp_path, spherical.replace("units:", "fixed: '4'\nunits:"))
    assert "'fixed' belongs to the 'pairs' form" in message


def test_reference_closure_guard_rejects_an_unassembled_drawing():
    """By construction every loop of the pairs form closes at the reference configuration; the
    guard that checks it must still catch a linkage whose pairs do not (here a pair whose
    'after' is not the inverse of its 'before', as a broken construction would give)."""
    def pair(name, parent, child, point, after_shift=0.0):
        F = axis_frame([0, 0, 1], point)
        after = np.linalg.inv(F)
        after[0, 3] += after_shift
        return Pair(name, "R", parent, child, F, after)

    pairs = (pair("O2", "g", "a", [0, 0, 0]), pair("A", "a", "b", [40, 0, 0]),
             pair("B", "b", "c", [137, 71, 0], after_shift=0.5), pair("O4", "g", "c", [100, 0, 0]))
    linkage = Linkage("broken", "mm", pairs, ("g", "a", "b", "c"), "g")

    class Where:
        def error(self, message):
            return InputError(message, file="x.yaml", line=3, key="pairs")

    with pytest.raises(InputError, match="the reference configuration is not assembled: the loop "
                                         r"through pairs .* does not close \(residual"):
        check_reference_closure(linkage, {i: 0.0 for i in range(4)}, Where())
    good = Linkage("good", "mm", pairs[:2] + (pair("B", "b", "c", [137, 71, 0]),) + pairs[3:],
                   ("g", "a", "b", "c"), "g")
    assert check_reference_closure(good, {i: 0.0 for i in range(4)}, Where()) < 1e-14


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(axis=st.lists(st.sampled_from(["0", "1", "-1", "0.5", "1e-12", "x", "~", "[1]"]), min_size=0, max_size=4),
       link=st.sampled_from(["crank", "coupler", "rocker", "ground", "0", "~", "yes", "[a]", "{}"]),
       name=st.sampled_from(["A", "O2", "~", "[1, 2]", "B"]))
def test_mutated_files_load_or_fail_cleanly(tmp_path, axis, link, name):
    """Property: a mutated pairs file gives a result or exit 2 with one clean line, never a
    traceback."""
    text = four_bar(axis_a="[" + ", ".join(axis) + "]").replace("joins: [coupler, rocker]", f"joins: [{link}, rocker]")
    text = text.replace("name: A,", f"name: {name},")
    result = CliRunner().invoke(main, ["solve", write(tmp_path, text), "--at", "0.2", "--format", "csv"])
    assert result.exit_code in (0, 1, 2), result.output
    if result.exit_code:
        assert result.stderr.startswith("kinacc: error: ") and "Traceback" not in result.stderr
        assert "internal error" not in result.stderr
        assert len(result.stderr.strip().splitlines()) == 1


def test_the_documented_example_runs(tmp_path):
    """The pairs-form example of docs/format.md is the shipped four-bar without the positions:
    the same motion, so the same rates and accelerations."""
    readme = (ROOT / "docs" / "format.md").read_text()
    start = readme.index("```yaml\n# file: four-bar-pairs.yaml\nname: planar four-bar")
    block = readme[start + len("```yaml\n"): readme.index("```", start + 8)]
    documented = analyse(*load(write(tmp_path, block)), at=[0.2, 0.7])
    shipped = analyse(*load(str(ROOT / "linkages" / "planar-four-bar.yaml")), at=[0.2, 0.7])
    np.testing.assert_allclose(documented.qd, shipped.qd, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(documented.qdd, shipped.qdd, rtol=1e-12, atol=1e-11)
