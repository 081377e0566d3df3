"""Point kinematics (solve --points) against finite differences of the point trajectory and
the closed form of the FANUC's prescribed end-effector circle."""

from __future__ import annotations

import json

import numpy as np
import pytest
from click.testing import CliRunner

from kinacc.analysis import analyse
from kinacc.cli import main
from kinacc.core.errors import InputError
from kinacc.derive.points import parse_points, point_motions

# Five-point central differences, error O(h⁴): ~(h Ω)⁴/30 relative for a motion whose fastest
# frequency is Ω, plus the rounding of solved positions (≲ 1e-13 of ~700 mm) amplified by
# ~5/h². FANUC: Ω ≈ 1 rad/s, h = 0.02 s → truncation ~5e-9, rounding ~1e-7 mm/s² on ~50 mm/s²;
# tolerance 1e-6 of the largest value. Four-bar: the input turns at 2π rad/s and pair 2-3
# whips past 8.8 rad/s near t = 0.45 s (Ω ~ 20 rad/s), so h = 2e-3 s → truncation ~1e-7,
# rounding ~1e-5 mm/s² on ~4e3 mm/s²; tolerance 1e-6 as well.


def _fd(linkage, motion, specs, times, H):
    offsets = np.array([-2, -1, 0, 1, 2]) * H
    at = (times[:, None] + offsets).ravel()
    result = analyse(linkage, motion, at=at)
    assert np.allclose(result.t, np.sort(at))  # instants are distinct and come back sorted
    order = np.argsort(at, kind="stable")
    index = np.empty_like(order)
    index[order] = np.arange(len(at))
    out = []
    for m in point_motions(result, specs):
        p = m.position[index].reshape(len(times), 5, 3)
        v_fd = (p[:, 0] - 8 * p[:, 1] + 8 * p[:, 3] - p[:, 4]) / (12 * H)
        a_fd = (-p[:, 0] + 16 * p[:, 1] - 30 * p[:, 2] + 16 * p[:, 3] - p[:, 4]) / (12 * H ** 2)
        v = m.velocity[index].reshape(len(times), 5, 3)[:, 2]
        a = m.acceleration[index].reshape(len(times), 5, 3)[:, 2]
        out.append((v, v_fd, a, a_fd))
    return out


@pytest.mark.parametrize("which,names,H,tolerance", [
    ("fanuc", ["O3", "O5", "O6+[10,-20,30]"], 0.02, 1e-6),
    ("four_bar", ["O2+[100,0,0]", "O3+[0,50,-40]"], 2e-3, 1e-6),
])
def test_point_kinematics_match_finite_differences(request, which, names, H, tolerance):
    linkage, motion = request.getfixturevalue(which)
    specs = parse_points(names, linkage)
    start, stop = motion.grid.start, motion.grid.stop
    times = np.linspace(start, stop, 9)[1:-1]
    for v, v_fd, a, a_fd in _fd(linkage, motion, specs, times, H):
        assert np.max(np.abs(a)) > 1.0                    # the point does accelerate
        assert np.max(np.abs(v - v_fd)) <= tolerance * np.max(np.abs(v))
        assert np.max(np.abs(a - a_fd)) <= tolerance * np.max(np.abs(a))


def test_fanuc_end_effector_origin_is_the_prescribed_circle(fanuc):
    """O6 follows r(t) = (300 + 50 sin t, 200, 650 + 50 cos t) mm (examples.md), so
    a = (−50 sin t, 0, −50 cos t) mm/s² exactly; the tool frame is the identity (TCP = O6)."""
    linkage, motion = fanuc
    result = analyse(linkage, motion, intervals=36)
    t = result.t
    o6, tcp = point_motions(result, parse_points(["O6,TCP"], linkage))
    expected = {"position": np.stack([300 + 50 * np.sin(t), 200 + 0 * t, 650 + 50 * np.cos(t)], -1),
                "velocity": np.stack([50 * np.cos(t), 0 * t, -50 * np.sin(t)], -1),
                "acceleration": np.stack([-50 * np.sin(t), 0 * t, -50 * np.cos(t)], -1)}
    for name, value in expected.items():
        # pose residual ≤ 1e-12 of the length scale (~1.3e3 mm) bounds the position error
        np.testing.assert_allclose(getattr(o6, name), value, rtol=0, atol=1e-8)
        np.testing.assert_array_equal(getattr(tcp, name), getattr(o6, name))


def test_points_in_json_and_table(fanuc):
    runner = CliRunner()
    result = runner.invoke(main, ["solve", "fanuc", "--at", "3.6", "--points", "O3",
                                  "--format", "json"])
    assert result.exit_code == 0, result.output
    (point,) = json.loads(result.stdout)["samples"][0]["points"]
    assert point["name"] == "O3" and point["link"] == "3"
    linkage, motion = fanuc
    (o3,) = point_motions(analyse(linkage, motion, at=[3.6]), parse_points(["O3"], linkage))
    assert point["acceleration"] == [float(x) for x in o3.acceleration[0]]
    table = runner.invoke(main, ["solve", "fanuc", "--at", "3.6", "--points", "O3"])
    assert table.exit_code == 0, table.output
    row = next(line for line in table.stdout.splitlines() if "acceleration [mm/s²]" in line)
    shown = [float(x) for x in row.split("]")[-1].split()]
    np.testing.assert_allclose(shown[:3], o3.acceleration[0], rtol=0, atol=1e-6)  # 6 decimals
    assert shown[3] == pytest.approx(np.linalg.norm(o3.acceleration[0]), abs=1e-6)
    assert "Adams-style post-processing gives these same values." in table.stdout


@pytest.mark.parametrize("spec,message", [
    ("O9", "not a point of 'FANUC-200iB'; points of this linkage: O0, O1, O2, O3, O4, O5, O6, TCP"),
    ("O3+[1,2]", "expected three numbers in the brackets"),
    ("P3", "not a point of"),
    ("O3+[1,x,2]", "expected three numbers"),
])
def test_bad_point_names_say_what_is_accepted(fanuc, spec, message):
    with pytest.raises(InputError, match=message.replace("[", r"\[").replace("+", r"\+")):
        parse_points([spec], fanuc[0])


def test_point_list_syntax(fanuc):
    specs = parse_points(["O3, O6+[0, 0, 80]", "TCP"], fanuc[0])
    assert [s.name for s in specs] == ["O3", "O6+[0, 0, 80]", "TCP"]
    assert [s.link for s in specs] == ["3", "6", "6"]
    np.testing.assert_array_equal(specs[1].local, [0, 0, 80])


def test_points_with_csv_is_an_input_error():
    result = CliRunner().invoke(main, ["solve", "fanuc", "--at", "1", "--points", "O3",
                                       "--format", "csv"])
    assert result.exit_code == 2
    assert "use --format json" in result.stderr and result.stdout == ""
