"""Verdicts and their reasons (kinacc.derive.verdict), each on a linkage built for it, and the
whole-motion summary against a closed form.

The reasons follow from E = Ω_parent × ω s (theory.md); every case below is built so that
exactly one reason applies to the pair under test, and the identities |α#| = |α| (agrees) and
|E| > 0 (differs) are checked on the numbers, not only on the labels.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from kinacc.analysis import analyse
from kinacc.derive import verdict
from kinacc.input.loader import load
from tests.conftest import write

CHAIN = """
name: {name}
units: {{length: mm, angle: deg}}
dh:
  convention: distal
  columns: [i, theta, d, a, alpha]
  rows:
{rows}
motion:
  time: {{start: 0, stop: {stop}, intervals: {intervals}}}
  inputs:
{inputs}
"""


def chain(tmp_path, rows, inputs, stop=2, intervals=40, name="test chain"):
    text = CHAIN.format(name=name, stop=stop, intervals=intervals,
                        rows="\n".join(f"    - {r}" for r in rows),
                        inputs="\n".join(f"    {k}: {v}" for k, v in inputs.items()))
    return load(write(tmp_path, text))


def reasons_by_pair(result):
    codes = verdict.reasons(result)
    return {p.name: set(codes[:, j].tolist()) for j, p in enumerate(result.linkage.pairs)}


def assert_numbers_match_reasons(result):
    """Where a pair agrees, |α#| = |α| to rounding; where it differs, |E| > 0."""
    c = verdict.compare(result)
    scale = max(float(np.max(c.adams)), 1e-300)
    agree = c.agrees
    # 1e-12 of the largest |α#|: the products that make α# are exact to ~1e-16 relative
    np.testing.assert_allclose(c.adams[agree], np.abs(c.relative[agree]), rtol=0, atol=1e-12 * scale)
    assert np.all(c.perpendicular[c.reason == verdict.DIFFERS] > 1e-12 * scale)
    # the axial component of α# is α, always (theory.md)
    np.testing.assert_allclose(c.axial, c.relative, rtol=0, atol=1e-12 * scale)


def test_schoenflies_planar_3r(tmp_path):
    """Planar 3R, all axes parallel: pairs off the fixed link agree for the Schönflies reason."""
    linkage, motion = chain(tmp_path, ["[1, theta1, 0, 100, 0]", "[2, theta2, 0, 80, 0]",
                                       "[3, theta3, 0, 60, 0]"],
                            {"0-1": "40*sin(t)", "1-2": "30*t + 20*cos(2*t)", "2-3": "50*t**2"})
    result = analyse(linkage, motion)
    assert reasons_by_pair(result) == {"0-1": {verdict.FIXED}, "1-2": {verdict.SCHOENFLIES},
                                       "2-3": {verdict.SCHOENFLIES}}
    assert_numbers_match_reasons(result)
    # the joints do move relative to each other: the agreement is not trivial
    assert np.median(np.abs(result.qd[:, 1:]), axis=0).min() > 0.1


def test_zero_rate_at_one_instant(tmp_path):
    """Spatial 3R; pair 1-2 follows cos t: ω = 0 at t = 0 (with α ≠ 0), not at t = 1."""
    linkage, motion = chain(tmp_path, ["[1, theta1, 0, 100, 90]", "[2, theta2, 0, 80, 90]",
                                       "[3, theta3, 0, 60, 0]"],
                            {"0-1": "30*t", "1-2": "cos(t) rad", "2-3": "20*sin(t)"})
    result = analyse(linkage, motion, at=[0.0, 1.0])
    codes = verdict.reasons(result)
    assert codes[0, 1] == verdict.NO_RATE
    assert codes[1, 1] == verdict.DIFFERS
    assert result.qdd[0, 1] == pytest.approx(-1.0, rel=1e-12)   # d²/dt² cos t at 0
    assert_numbers_match_reasons(result)


def test_parallel_to_parent_angular_velocity(tmp_path):
    """R(z)-R(z)-R(x): axis 2 ∥ axis 1 so Ω_1 ∥ s_2, but the motion is not Schönflies."""
    linkage, motion = chain(tmp_path, ["[1, theta1, 0, 100, 0]", "[2, theta2, 0, 80, 90]",
                                       "[3, theta3, 0, 60, 0]"],
                            {"0-1": "30*t", "1-2": "20*sin(2*t)", "2-3": "40*t"})
    result = analyse(linkage, motion)
    assert reasons_by_pair(result) == {"0-1": {verdict.FIXED}, "1-2": {verdict.PARALLEL},
                                       "2-3": {verdict.DIFFERS}}
    assert_numbers_match_reasons(result)


def test_prismatic_and_parent_that_does_not_rotate(tmp_path):
    """P-R-R: the prismatic pair has no angular acceleration; pair 1-2's parent only slides."""
    linkage, motion = chain(tmp_path, ["[1, 0, d1, 50, 90]", "[2, theta2, 0, 80, 90]",
                                       "[3, theta3, 0, 60, 0]"],
                            {"0-1": "100*sin(t)", "1-2": "30*t + 10*t**2", "2-3": "40*t + 10*sin(t)"})
    result = analyse(linkage, motion)
    assert reasons_by_pair(result) == {"0-1": {verdict.PRISMATIC}, "1-2": {verdict.PARENT_STILL},
                                       "2-3": {verdict.DIFFERS}}
    assert verdict.reason_text(verdict.PARENT_STILL, linkage.pairs[1]) == "agrees: link 1 does not rotate"
    assert_numbers_match_reasons(result)


def test_fanuc_reasons_at_reference_instant(fanuc):
    """FANUC at 3.6 s: 0-1 on the base; 5-6 agrees because the end-effector only translates
    (Ω_6 = 0, examples.md); the four others differ (as the published Adams values show)."""
    result = analyse(*fanuc, at=[3.6])
    codes = verdict.reasons(result)[0].tolist()
    assert codes == [verdict.FIXED, verdict.DIFFERS, verdict.DIFFERS, verdict.DIFFERS,
                     verdict.DIFFERS, verdict.CHILD_STILL]
    texts = [verdict.reason_text(c, p) for c, p in zip(codes, result.linkage.pairs)]
    assert texts[0] == "agrees: adjacent to the fixed link"
    assert texts[5] == "agrees: link 6 does not rotate"
    assert_numbers_match_reasons(result)


def test_four_bar_pairs_on_fixed_link_agree_along_motion(four_bar):
    """Both pairs on the fixed link agree at every sample, the two others differ (theory.md)
    — except pair 1-2 at θ4 = 0, π, 2π (t = 0, 0.5, 1), where it is at rest (ω = 0)."""
    result = analyse(*four_bar, intervals=60)
    assert reasons_by_pair(result) == {"4-1": {verdict.FIXED}, "1-2": {verdict.DIFFERS, verdict.NO_RATE},
                                       "2-3": {verdict.DIFFERS}, "3-4": {verdict.FIXED}}
    at_rest = verdict.reasons(result)[:, 1] == verdict.NO_RATE
    assert result.t[at_rest].tolist() == [0.0, 0.5, 1.0]
    # at rest to the position accuracy (continued over a whole turn: ~1e-13 of the rates), and
    # a true zero crossing at t = 0.5 (the rate changes sign across it)
    assert np.max(np.abs(result.qd[at_rest, 1])) < 1e-11 * np.max(np.abs(result.qd))
    assert result.qd[29, 1] * result.qd[31, 1] < 0
    assert_numbers_match_reasons(result)


def test_summary_worst_instant_against_closed_form(tmp_path):
    """2R with perpendicular axes: |E_2| = |ω1 ω2|, so |α#_2| − |α_2| has a closed form.

    q1 = 0.5 t + 0.2 t² (rad), q2 = sin 2t (rad): ω1 = 0.5 + 0.4 t, ω2 = 2 cos 2t,
    α2 = −4 sin 2t, and excess(t) = √(α2² + ω1² ω2²) − |α2| on the grid; its argmax is the
    worst instant, and the share of samples above 1 % of |α2| is counted directly.
    """
    linkage, motion = chain(tmp_path, ["[1, theta1, 0, 100, 90]", "[2, theta2, 0, 80, 0]"],
                            {"0-1": "0.5*t + 0.2*t**2 rad", "1-2": "sin(2*t) rad"},
                            stop=2.5, intervals=250)
    result = analyse(linkage, motion)
    summary = verdict.summarise(verdict.compare(result))
    t = result.t
    w1, w2, a2 = 0.5 + 0.4 * t, 2 * np.cos(2 * t), -4 * np.sin(2 * t)
    excess = np.sqrt(a2 ** 2 + (w1 * w2) ** 2) - np.abs(a2)
    k = int(np.argmax(excess))
    assert 0 < k < len(t) - 1            # an interior maximum, not an end of the range
    assert summary.at[1] == t[k]
    # the solver's accelerations are exact to ~1e-13 relative (forward analysis: no solve)
    assert summary.largest[1] == pytest.approx(excess[k], rel=1e-10)
    assert summary.share[1] == pytest.approx(np.mean(excess > 0.01 * np.abs(a2)), abs=0.5 / len(t))
    assert summary.reason[1] == verdict.DIFFERS
    # the pair on the fixed link: no difference anywhere, no instant
    assert summary.largest[0] == 0.0 and math.isnan(summary.at[0]) and summary.share[0] == 0.0
    assert summary.reason[0] == verdict.FIXED


def test_relative_difference_at_reference_instant(fanuc):
    """(|α#| − |α|)/|α| from the examples.md reference values, to their 7 digits."""
    c = verdict.compare(analyse(*fanuc, at=[3.6]))
    alpha = np.array([30.50859, 147.54125, 232.87469, 19.55033, 11.73188, 74.30334])
    sharp = np.array([30.50859, 148.14448, 232.88889, 32.98274, 24.89147, 74.30334])
    # the reference values are rounded to ±0.5e-5 (10⁻³ rad/s²): the ratio to ±1.1e-5/|α|
    err = np.abs(c.relative_difference[0, 1:5] - (sharp / alpha - 1)[1:5])
    assert np.all(err <= 1.1e-5 / alpha[1:5]), err
    assert c.relative_difference[0, 0] == 0.0 and c.relative_difference[0, 5] == 0.0
    # |E| = √(|α#|² − α²) of the reference values; their rounding (±0.5e-5) propagates as
    # ±0.5e-5 (|α#| + |α|) / |E|
    E = np.sqrt(sharp ** 2 - alpha ** 2)
    bound = 0.5e-5 * (sharp + alpha) / np.where(E > 0, E, 1.0)
    assert np.all(np.abs(1e3 * c.perpendicular[0, 1:5] - E[1:5]) <= bound[1:5])
    # pair 1-2: axes 1 and 2 are perpendicular and link 1 turns about axis 1, so |E| = |ω1 ω2|
    # exactly (examples.md ω values, 8 digits)
    assert 1e3 * c.perpendicular[0, 1] == pytest.approx(1e3 * 0.11329272 * 0.11788448, rel=1e-7)


@pytest.mark.parametrize("which,alpha_1", [("fanuc", -math.pi / 2), ("four_bar", math.radians(-80))])
def test_axis_frame_components_of_second_pair(request, which, alpha_1):
    """Pair 1-2 has the fixed link's neighbour as parent: Ω_1 = ω1 s1, so
    E = ω1 ω2 (s1 × s2) = ω1 ω2 sin(α_1) x — along the common normal x, nothing along y
    (proximal DH, twist angle α_1 between the two axes)."""
    linkage, motion = request.getfixturevalue(which)
    result = analyse(linkage, motion, intervals=60)
    j = linkage.pair_index("1-2")
    first = linkage.pair_index("0-1" if which == "fanuc" else "4-1")
    c = verdict.axis_frame_components(result)
    expected_x = result.qd[:, first] * result.qd[:, j] * math.sin(alpha_1)
    scale = np.max(np.abs(c[:, j]))
    np.testing.assert_allclose(c[:, j, 0], expected_x, rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(c[:, j, 1], 0.0, rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(c[:, j, 2], result.qdd[:, j], rtol=0, atol=1e-12 * scale)
