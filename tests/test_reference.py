"""The two reference linkages of examples.md, to 1e-6 relative, through the CLI's JSON.

The reference values are given to 8–9 significant digits; 1e-6 relative is the brief's
tolerance and leaves two orders of margin over that rounding.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from click.testing import CliRunner

from kinacc.cli import main

FANUC_T = 3.6
FANUC = {  # examples.md §1, joint order 0-1 … 5-6
    "position": [0.79074157, -2.27184363, 0.73839184, 1.53387414, -0.79143115, -2.30368518],
    "velocity": [0.11329272, -0.11788448, -0.02270239, 0.14716494, -0.10794697, -0.20337133],
    "acceleration": [-30.50859e-3, 147.54125e-3, -232.87469e-3, 19.55033e-3, 11.73188e-3, -74.30334e-3],
    "adams": [30.50859e-3, 148.14448e-3, 232.88889e-3, 32.98274e-3, 24.89147e-3, 74.30334e-3],
}
FOUR_BAR_T = 0.35
FOUR_BAR = {  # examples.md §2, pairs 4-1, 1-2, 2-3, 3-4
    "position": [-1.60039716, -0.78930721, -0.53985718, 2.19911486],
    "velocity": [2.30991962, 3.63563266, -8.84735619, 6.28318531],
    "acceleration": [42.43720883, -3.48177953, -32.52035964, 0.0],
    "adams": [42.43720883, 8.97345388, 42.77994973, 0.0],
}


def _json(name, t):
    result = CliRunner().invoke(main, ["compare", name, "--at", str(t), "--format", "json"])
    assert result.exit_code == 0, result.output
    return json.loads(result.stdout)


def _close(actual, expected, digits_abs):
    # 1e-6 relative; a reference of 0 is compared absolutely at the reference's last digit.
    for a, e in zip(actual, expected):
        assert a == pytest.approx(e, rel=1e-6, abs=digits_abs), (actual, expected)


def _wrap(angles, reference):
    return [r + math.remainder(a - r, 2 * math.pi) for a, r in zip(angles, reference)]


@pytest.mark.parametrize("name,t,ref,names,digits", [
    ("fanuc", FANUC_T, FANUC, ["0-1", "1-2", "2-3", "3-4", "4-5", "5-6"], 5e-9),
    ("four-bar", FOUR_BAR_T, FOUR_BAR, ["4-1", "1-2", "2-3", "3-4"], 5e-9),
])
def test_reference_values(name, t, ref, names, digits):
    doc = _json(name, t)
    (sample,) = doc["samples"]
    assert sample["t"] == pytest.approx(t)
    joints = sample["joints"]
    assert [j["name"] for j in joints] == names
    _close(_wrap([j["position"] for j in joints], ref["position"]), ref["position"], digits)
    _close([j["velocity"] for j in joints], ref["velocity"], digits)
    _close([j["acceleration"] for j in joints], ref["acceleration"], digits)
    _close([j["adams_style"]["magnitude"] for j in joints], ref["adams"], digits)


def test_four_bar_ground_pairs_agree_and_others_differ():
    joints = _json("four-bar", FOUR_BAR_T)["samples"][0]["joints"]
    by_name = {j["name"]: j for j in joints}
    for ground in ("4-1", "3-4"):
        j = by_name[ground]
        assert j["adams_style"]["magnitude"] == pytest.approx(abs(j["acceleration"]), rel=1e-12, abs=1e-12)
    for moving in ("1-2", "2-3"):
        j = by_name[moving]
        assert j["adams_style"]["magnitude"] > abs(j["acceleration"]) * 1.1


def test_fanuc_start_branch_is_the_published_one(fanuc):
    from kinacc.analysis import analyse

    linkage, motion = fanuc
    result = analyse(linkage, motion, at=[0.0])
    expected = [0.7378150, -2.079407, 0.306659, 1.787951, -0.759903, -2.651654]
    # examples.md gives the start branch to ~6 digits (θ4 differs by 6.5e-6 from the exact
    # inverse solution of the t = 0 pose, which the solver reaches to 1e-11): it identifies the
    # branch, it is not a reference value.
    np.testing.assert_allclose(result.q[0], expected, atol=1e-5)
    assert result.residual[0] < 1e-11


def test_fanuc_point_acceleration_of_O3_is_tool_independent(fanuc):
    """Point accelerations are not affected by the Adams default: a_O3 from the link's reduced
    acceleration equals the second finite difference of the O3 trajectory."""
    from kinacc.analysis import analyse
    from kinacc.geometry.screw import point_acceleration
    from kinacc.solve.kinematics import link_poses

    linkage, motion = fanuc
    h = 1e-3
    result = analyse(linkage, motion, at=[FANUC_T - h, FANUC_T, FANUC_T + h])
    poses = link_poses(linkage, result.q)
    O3 = poses["3"][:, :3, 3]
    a_fd = (O3[2] - 2 * O3[1] + O3[0]) / h**2
    a = point_acceleration(result.twists["3"][1], result.accelerations["3"][1], O3[1])
    # central second difference: truncation h²/12 · |d⁴r/dt⁴| ≈ 1e-7 · O(1e2) mm/s² here
    np.testing.assert_allclose(a, a_fd, atol=1e-4)
