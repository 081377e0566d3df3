"""The identities of theory.md at every sample of the shipped linkages, and Schönflies chains.

Exact arithmetic: E ⟂ s, α#·s = α and |α#|² = α² + |E|² hold to rounding, so the tolerances are
1e-12 relative to the magnitudes involved.
"""

from __future__ import annotations

import numpy as np
import pytest

from kinacc.analysis import analyse
from kinacc.input.loader import load
from tests.conftest import SCARA_HEAD, write


@pytest.fixture(scope="module", params=["fanuc", "puma", "four_bar"])
def result(request):
    linkage, motion = request.getfixturevalue(request.param)
    return analyse(linkage, motion)


def test_difference_is_perpendicular_to_axis(result):
    E = result.difference
    s = result.screws[..., :3]
    scale = np.linalg.norm(result.adams, axis=-1) + 1e-300
    assert np.all(np.abs(np.sum(E * s, axis=-1)) <= 1e-12 * scale + 1e-15)


def test_axial_component_of_adams_style_is_relative(result):
    s = result.screws[..., :3]
    axial = np.sum(result.adams * s, axis=-1)
    np.testing.assert_allclose(axial, result.qdd, rtol=1e-12, atol=1e-14)


def test_pythagoras(result):
    lhs = result.adams_magnitude**2
    rhs = result.qdd**2 + np.sum(result.difference**2, axis=-1)
    np.testing.assert_allclose(lhs, rhs, rtol=1e-12, atol=1e-28)


def test_adams_style_is_difference_of_absolute_angular_accelerations(result):
    """α#_ik = α_k^abs − α_i^abs, from the link states (an independent route to α#)."""
    for j, pair in enumerate(result.linkage.pairs):
        expected = result.accelerations[pair.child][:, :3] - result.accelerations[pair.parent][:, :3]
        np.testing.assert_allclose(result.adams[:, j], expected, rtol=1e-10, atol=1e-12)


def test_pairs_on_the_fixed_link_agree(result):
    linkage = result.linkage
    for j, pair in enumerate(linkage.pairs):
        if linkage.fixed in (pair.parent, pair.child):
            assert np.max(np.linalg.norm(result.difference[:, j], axis=-1)) <= 1e-12 * (
                1 + np.max(np.abs(result.qdd[:, j])))


def test_residuals_are_tiny(result):
    assert np.max(result.residual) < 1e-12


SCARA = "\nname: SCARA RRRP\n" + SCARA_HEAD + """motion:
  time: {start: 0, stop: 2, intervals: 100}
  %s
"""


def test_schoenflies_forward_relative_equals_adams_style(tmp_path):
    """All axes parallel (SCARA): E = 0, so |α#| = |α| at every sample (theory.md)."""
    path = write(tmp_path, SCARA % """inputs:
    1-2: 30*sin(2*t) + 10*t**2
    2-3: 40*cos(t)
    3-4: 90*t - 20*t**3
    0-1: 20*t + 15*sin(3*t)""")
    result = analyse(*load(path))
    angular = [j for j, p in enumerate(result.linkage.pairs) if p.is_angular]
    np.testing.assert_allclose(result.adams_magnitude[:, angular], np.abs(result.qdd[:, angular]),
                               rtol=1e-12, atol=1e-12)
    assert np.max(np.abs(result.difference)) < 1e-12
    # the prescribed accelerations come back exactly: (deg → rad) d²/dt² of the input
    t = result.t
    np.testing.assert_allclose(result.qdd[:, 2], np.radians(-40 * np.cos(t)), rtol=1e-12, atol=1e-14)
    # prismatic pair: no angular acceleration
    assert np.all(result.adams_magnitude[:, 3] == 0)


def test_schoenflies_inverse(tmp_path):
    """Inverse analysis of the 4-freedom SCARA along a Schönflies motion (least squares, with
    the consistency of the over-determined rate equations checked)."""
    path = write(tmp_path, SCARA % """end_effector:
    position: [400 + 50*cos(t), 100 + 50*sin(t), 300 - 20*t]
    orientation: {rpy: [180 deg, 0, 30*t deg]}
  branch:
    near: [0, 60, 0, 100]""")
    result = analyse(*load(path))
    angular = [j for j, p in enumerate(result.linkage.pairs) if p.is_angular]
    np.testing.assert_allclose(result.adams_magnitude[:, angular], np.abs(result.qdd[:, angular]),
                               rtol=1e-12, atol=1e-12)
    assert np.max(result.residual) < 1e-12
