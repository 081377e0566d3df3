"""The Adams function expressions kinacc suggests, evaluated by Adams' documented definitions.

Adams/View's function builder defines (ω: a marker's angular velocity in ground; optional
markers default to ground):

    WDTZ(To, From, Along, Ref) = ẑ_Along · (d/dt|Ref ω_To − d/dt|Ref ω_From)
    WDTM(To, From, Ref)        = |d/dt|Ref ω_To − d/dt|Ref ω_From|

with ``d/dt|Ref v = R_Ref · d/dt (R_Refᵀ v)``. The test places the markers as the module says
(I on the child with z along the axis, J on the parent likewise), evaluates the printed
expressions by these definitions — the derivatives by finite differences — and compares with
the reference values of examples.md, an independent source.
"""

from __future__ import annotations

import re

import numpy as np
import pytest
from click.testing import CliRunner

from kinacc.analysis import analyse
from kinacc.cli import main
from kinacc.geometry.transform import invert
from kinacc.report.adams_functions import adams_expressions, marker_names
from kinacc.solve.kinematics import link_poses
from kinacc.verify.check import first_derivative
from tests.test_reference import FANUC, FANUC_T, FOUR_BAR, FOUR_BAR_T

H = 1e-3  # Richardson remainder h⁴|f⁽⁵⁾|/30 ~ 1e-13; rounding 1.5 eps/h ~ 1e-12 rad/s²
_CALL = re.compile(r"^(WDTZ|WDTM)\(([^()]*)\)$")


class AdamsModel:
    """The markers of every pair along a short stencil of instants around ``t``."""

    def __init__(self, linkage, motion, t):
        self.linkage = linkage
        self.times = t + H * np.array([-2, -1, 0, 1, 2.0])
        self.result = analyse(linkage, motion, at=self.times)
        poses = link_poses(linkage, self.result.q)
        self.markers = {}  # name → (link, orientation R (5, 3, 3) in ground)
        for record, pair in zip(adams_expressions(linkage), linkage.pairs):
            R_J = poses[pair.parent][:, :3, :3] @ pair.before[:3, :3]
            R_I = poses[pair.child][:, :3, :3] @ invert(pair.after)[:3, :3]
            self.markers[record.j_marker] = (pair.parent, R_J)
            self.markers[record.i_marker] = (pair.child, R_I)

    def omega(self, marker):
        if marker is None:
            return np.zeros((5, 3))
        link, _ = self.markers[marker]
        return self.result.twists[link][:, :3]

    def derivative_in(self, frame, w):
        """``d/dt|frame w`` at the centre instant."""
        if frame is None:
            return first_derivative(w[None], H)[0]
        R = self.markers[frame][1]
        local = np.einsum("kji,kj->ki", R, w)  # R_frameᵀ w
        return R[2] @ first_derivative(local[None], H)[0]

    def evaluate(self, expression):
        name, args = _CALL.match(expression).groups()
        args = [a.strip() for a in args.split(",")]
        if name == "WDTZ":
            to, frm, along, ref = (args + [None] * 4)[:4]
        else:
            to, frm, ref = (args + [None] * 3)[:3]
            along = None
        d = self.derivative_in(ref, self.omega(to) - self.omega(frm))
        if name == "WDTM":
            return float(np.linalg.norm(d))
        z = np.array([0, 0, 1.0]) if along is None else self.markers[along][1][2][:, 2]
        return float(z @ d)


@pytest.mark.parametrize("which, t, ref", [("fanuc", FANUC_T, FANUC),
                                           ("four_bar", FOUR_BAR_T, FOUR_BAR)])
def test_expressions_give_the_reference_values(request, which, t, ref):
    linkage, motion = request.getfixturevalue(which)
    model = AdamsModel(linkage, motion, t)
    for k, record in enumerate(adams_expressions(linkage)):
        i, j = record.i_marker, record.j_marker
        # reference values to 8–9 digits: 1e-6 relative, 5e-9 absolute (test_reference.py)
        assert model.evaluate(record.relative) == pytest.approx(ref["acceleration"][k], rel=1e-6, abs=5e-9)
        assert model.evaluate(record.default) == pytest.approx(ref["adams"][k], rel=1e-6, abs=5e-9)
        # the module's further claims: the z component in ground is α too (E ⟂ axis), the
        # magnitude with derivatives in J is |α|
        assert model.evaluate(f"WDTZ({i}, {j}, {j})") == pytest.approx(ref["acceleration"][k],
                                                                       rel=1e-6, abs=5e-9)
        assert model.evaluate(f"WDTM({i}, {j}, {j})") == pytest.approx(abs(ref["acceleration"][k]),
                                                                       rel=1e-6, abs=5e-9)


def test_ground_derivative_components_differ_where_E_does(fanuc):
    """Pair 3-4 of the FANUC at t = 3.6: |α#| ≠ |α|, so the default magnitude is not α."""
    model = AdamsModel(*fanuc, FANUC_T)
    record = adams_expressions(fanuc[0])[3]
    assert record.pair == "3-4"
    assert model.evaluate(record.default) > 1.6 * abs(model.evaluate(record.relative))


def test_marker_names_and_prismatic_pairs(tmp_path):
    assert marker_names("1-2") == ("I_1_2", "J_1_2")
    assert marker_names("base-arm") == ("I_base_arm", "J_base_arm")
    from kinacc.input.loader import load
    from tests.conftest import write
    from tests.test_identities import SCARA

    path = write(tmp_path, SCARA % """inputs:
    0-1: t
    1-2: t
    2-3: t
    3-4: 10*t""")
    records = adams_expressions(load(path)[0])
    assert records[3].relative == "ACCZ(I_3_4, J_3_4, J_3_4, J_3_4)" and records[3].default is None
    assert records[0].relative == "WDTZ(I_0_1, J_0_1, J_0_1, J_0_1)"
    assert records[0].default == "WDTM(I_0_1, J_0_1)"


def test_compare_prints_the_expressions_after_the_tables():
    result = CliRunner().invoke(main, ["compare", "four-bar", "--at", "0.35"])
    assert result.exit_code == 0, result.output
    lines = result.stdout.splitlines()
    start = next(k for k, line in enumerate(lines) if line.startswith("In Adams"))
    assert "marker I on the child link, J on the parent" in lines[start]
    assert lines[start + 1].split()[:2] == ["pair", "relative"]
    block = lines[start + 2:]
    rows = {line.split()[0]: line for line in block}
    assert set(rows) == {"4-1", "1-2", "2-3", "3-4"}
    assert "WDTZ(I_2_3, J_2_3, J_2_3, J_2_3)" in rows["2-3"] and "WDTM(I_2_3, J_2_3)" in rows["2-3"]
    assert "I on link 3, J on link 2" in rows["2-3"]
    # the table (and its rich frame) comes first; programs' formats stay pure data
    assert any("verdict" in line for line in lines[:start])
    for fmt in ("json", "csv"):
        out = CliRunner().invoke(main, ["compare", "four-bar", "--at", "0.35", "--format", fmt]).stdout
        assert "WDTZ" not in out
