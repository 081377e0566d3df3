"""Named parameters of a linkage file, ``--set`` and ``kinacc describe``.

The planar four-bar on parameters against Freudenstein's closed form for other crank lengths
(to 1e-9 rad, as the shipped file in test_closed), parameters in every kind of cell against the
same file written with numbers (bit for bit), and the input errors with their place.
"""

from __future__ import annotations

import csv
import io
import math

import numpy as np
import pytest

from kinacc.analysis import analyse, load
from kinacc.input.catalog import linkage_dir
from kinacc.solve.kinematics import pair_axes
from tests.conftest import FANUC_DH_ROWS, write
from tests.test_closed import _cli, _error, textbook_four_bar


def _csv(text: str):
    rows = list(csv.DictReader(io.StringIO(text)))
    t = np.array(sorted({float(r["t"]) for r in rows}))
    names = list(dict.fromkeys(r["joint"] for r in rows))
    q = np.array([float(r["position"]) for r in rows]).reshape(len(t), len(names))
    qdd = np.array([float(r["acceleration"]) for r in rows]).reshape(len(t), len(names))
    return t, names, q, qdd


def _wrapped(a, b):
    return np.vectorize(math.remainder)(a - b, 2 * math.pi)


# --------------------------------------------------------------------------- the four-bar
@pytest.mark.parametrize("crank", ["30", "45mm", "5 cm", "55"])
def test_set_crank_gives_the_freudenstein_angles(crank):
    """``solve planar-four-bar --set crank=… --format csv``: every pair's angle is Freudenstein's
    for that crank with the other three lengths unchanged (1e-9 rad), and so the
    acceleration of the rocker."""
    result = _cli("solve", "planar-four-bar", "--set", f"crank={crank}", "--format", "csv")
    assert result.exit_code == 0, result.stderr
    t, names, q, qdd = _csv(result.stdout)
    assert names == ["O2", "A", "B", "O4"]
    a = {"30": 30.0, "45mm": 45.0, "5 cm": 50.0, "55": 55.0}[crank]
    theta2 = 2 * np.pi * t
    th3, th4, _w3, _w4, _a3, a4 = textbook_four_bar(theta2, np.full_like(t, 2 * np.pi),
                                                    np.zeros_like(t), dims=(a, 120.0, 80.0, 100.0))
    expected = np.stack([theta2, th3 - theta2, th4 - th3, th4], axis=1)
    assert np.max(np.abs(_wrapped(q, expected))) < 1e-9
    np.testing.assert_allclose(qdd[:, 3], a4, rtol=0, atol=1e-9 * np.max(np.abs(a4)))


@pytest.mark.parametrize("crank", [30.0, 50.0])
def test_set_crank_changes_the_crank_only(crank):
    """In the drawing, |O2A| is the crank and |AB| = 120, |O4B| = 80, |O2O4| = 100 (1e-12 mm)."""
    linkage, _ = load("planar-four-bar", given={"crank": crank})
    points = pair_axes(linkage, np.array([linkage.reference]))[0, :, :3, 3]
    o2, a, b, o4 = points
    lengths = [np.linalg.norm(a - o2), np.linalg.norm(b - a), np.linalg.norm(b - o4),
               np.linalg.norm(o4 - o2)]
    np.testing.assert_allclose(lengths, [crank, 120.0, 80.0, 100.0], rtol=0, atol=1e-12)
    described = _cli("describe", "planar-four-bar", "--set", f"crank={crank:g}").stdout
    assert f"  crank   = {crank:g} mm   (--set)" in described
    assert "coupler  between A and B: length 120, twist 0" in described
    assert f"crank    between O2 and A: length {crank:g}, twist 0" in described


@pytest.mark.parametrize("stem, name, value, check", [
    ("slider-crank", "crank", 60.0, lambda p: np.linalg.norm(p[1] - p[0])),
    ("slider-crank", "rod", 180.0, lambda p: np.linalg.norm(p[2] - p[1])),
    ("six-bar", "crank", 45.0, lambda p: np.linalg.norm(p[1] - p[0])),
    ("six-bar", "link5", 95.0, lambda p: np.linalg.norm(p[5] - p[4])),
])
def test_the_other_planar_examples_change_one_length(stem, name, value, check):
    linkage, _ = load(stem, given={name: value})
    points = pair_axes(linkage, np.array([linkage.reference]))[0, :, :3, 3]
    assert abs(check(points) - value) < 1e-12
    base, _ = load(stem)
    base_points = pair_axes(base, np.array([base.reference]))[0, :, :3, 3]
    # every other pin distance on the same link stays
    if stem == "six-bar":
        kept = [(2, 3, 80.0), (4, 6, 60.0)] if name == "crank" else [(1, 2, 120.0), (5, 6, 60.0)]
        for i, j, length in kept:
            assert abs(np.linalg.norm(points[j] - points[i]) - length) < 1e-12
            assert abs(np.linalg.norm(base_points[j] - base_points[i]) - length) < 1e-12


# --------------------------------------------------------------------------- every kind of cell
FANUC_ON_PARAMETERS = """name: FANUC-200iB
units: {length: mm, angle: rad}
parameters:
  d1: 350 mm
  a1: 15 cm
  a2: 250
  a3: 75 mm
  d4: 0.29 m
  d6: 80 mm
  quarter: pi/2
  radius: 50 mm
  centre_x: 300 mm
  centre_z: d1 + 300 mm
  root: sqrt(2)/2
  start1: 0.7378150
dh:
  convention: proximal
  columns: [i, theta, d, a, alpha]
  rows:
    - [0, -, -, 0, 0]
    - [1, theta1, d1, a1, -quarter]
    - [2, theta2, 0, a2, 0]
    - [3, theta3, 0, a3, -quarter]
    - [4, theta4, d4, 0, quarter]
    - [5, theta5, 0, 0, -quarter]
    - [6, theta6, d6, -, -]
motion:
  time: {start: 0, stop: 2*pi, intervals: 360}
  end_effector:
    position: [centre_x + radius*sin(t), 200, centre_z + radius*cos(t)]
    orientation:
      matrix: [[0, 0, 1], [root, -root, 0], [root, root, 0]]
  branch:
    near: [start1, -2.079407, 0.306659, 1.787951, -0.759903, -2.651654]
"""


def test_parameters_in_dh_cells_motion_and_branch_match_the_numbers(tmp_path):
    """The FANUC written with parameters (DH cells, a unit conversion, a derived value, the
    end-effector motion, the orientation matrix, the branch) is the shipped file, bit for bit."""
    ours = analyse(*load(write(tmp_path, FANUC_ON_PARAMETERS)), at=[0.0, 1.3, 3.6])
    shipped = analyse(*load("fanuc"), at=[0.0, 1.3, 3.6])
    for key in ("q", "qd", "qdd", "adams"):
        assert np.array_equal(getattr(ours, key), getattr(shipped, key)), key
    assert "    - [1, theta1, 350, 150, -pi/2]" in FANUC_DH_ROWS  # the same table as the tests'


def test_parameters_in_tool_and_base(tmp_path):
    """tool/base translations from parameters equal the numbers they stand for."""
    head = "name: arm\nunits: {length: mm, angle: deg}\n"
    body = """dh:
  convention: distal
  columns: [i, theta, d, a, alpha]
  rows:
    - [1, theta1, 0, L, 0]
    - [2, theta2, 0, L, 0]
tool: {translation: [tip, 0, 0], rotation: {rpy: [0, 0, turn]}}
base: {translation: [0, 0, lift]}
motion:
  time: {start: 0, stop: 1, intervals: 10}
  inputs: {0-1: speed*t, 1-2: 30 + speed*t}
"""
    numbers = body.replace("L,", "100,").replace("tip", "20").replace("turn", "15") \
        .replace("lift", "5").replace("speed", "90")
    named = "parameters: {L: 100 mm, tip: 2 cm, turn: 15 deg, lift: 5, speed: 90}\n" + body
    a = analyse(*load(write(tmp_path, head + named, "named.yaml")))
    b = analyse(*load(write(tmp_path, head + numbers, "numbers.yaml")))
    assert np.array_equal(a.linkage.tool, b.linkage.tool)
    assert np.array_equal(a.linkage.pairs[0].before, b.linkage.pairs[0].before)
    assert np.array_equal(a.qdd, b.qdd) and np.array_equal(a.q, b.q)


# --------------------------------------------------------------------------- errors in the file
def _four_bar_parameters(tmp_path, old: str, new: str) -> str:
    text = (linkage_dir() / "planar-four-bar.yaml").read_text()
    assert old in text
    return write(tmp_path, text.replace(old, new))


def _line_of(path, needle) -> int:
    return next(i for i, line in enumerate(open(path), 1) if needle in line)


@pytest.mark.parametrize("old, new, needle, message", [
    ("  reach: ground - crank ", "  reach: ground - crank - height ", "  reach:",
     "the parameters depend on each other in a cycle: reach → height → beyond → reach"),
    ("  reach: ground - crank ", "  reach: ground - crnk ", "  reach:",
     "key 'parameters.reach': unknown name 'crnk' (did you mean 'crank'?)"),
    ("  reach: ground - crank ", "  reach: ground - t ", "  reach:",
     "unknown name 't'"),
    ("  crank: 40 mm ", "  t: 40 mm ", "  t: 40 mm",
     "a parameter cannot be named 't': that is the motion's time variable"),
    ("  crank: 40 mm ", "  pi: 40 mm ", "  pi: 40 mm",
     "a parameter cannot be named 'pi': that is a constant"),
    ("  crank: 40 mm ", "  sin: 40 mm ", "  sin: 40 mm",
     "a parameter cannot be named 'sin': that is a function"),
    ("  crank: 40 mm ", "  crank: 40 ft ", "  crank: 40 ft", "unknown unit 'ft'"),
    ("  crank: 40 mm ", "  crank: 40mm ", "  crank: 40mm",
     "write a space between the value and its unit: '40 mm'"),
    ("    point: [crank, 0, 0]", "    point: [crank + shaft, 0, 0]", "point: [crank + shaft",
     "name 'shaft' is not allowed in a constant"),
])
def test_parameter_errors_name_the_place(tmp_path, old, new, needle, message):
    path = _four_bar_parameters(tmp_path, old, new)
    line = _error(["solve", path])
    assert f"linkage.yaml:{_line_of(path, needle)}:" in line, line
    assert message in line, line


def test_a_parameter_shadowed_in_a_dh_cell_is_not_its_variable(tmp_path):
    """A DH cell's joint variable is its one name that is not a parameter."""
    text = (linkage_dir() / "fanuc-200ib.yaml").read_text().replace(
        "units: {length: mm, angle: rad}\n",
        "units: {length: mm, angle: rad}\nparameters: {shift: 0}\n"
    ).replace("[1,    theta1,  350", "[1,    theta1 + shift,  350")
    a = analyse(*load(write(tmp_path, text)), at=[1.0])
    b = analyse(*load("fanuc"), at=[1.0])
    assert np.array_equal(a.q, b.q)


# --------------------------------------------------------------------------- --set errors
@pytest.mark.parametrize("args, message", [
    (["--set", "crnk=50"],
     "--set crnk=50: the file has no parameter 'crnk' (did you mean 'crank'?)"),
    (["--set", "crank=5deg"], "--set crank=5deg: 'crank' is a length; 'deg' is a unit of angle"),
    (["--set", "crank=5ft"], "--set crank=5ft: unknown unit 'ft' (units of length: mm, cm, m, in)"),
    (["--set", "reach=5"], ("--set reach=5: 'reach' is derived (reach: ground - crank); set crank, "
                           "ground instead")),
    (["--set", "crank"], "--set 'crank': expected NAME=VALUE, e.g. --set crank=45mm"),
    (["--set", "crank=4", "--set", "crank=5"], "--set crank is given 2 times; give it once"),
    (["--set", "crank=100"], "key 'parameters.bx': division by zero"),
])
@pytest.mark.parametrize("command", ["solve", "compare", "branches", "check", "describe"])
def test_bad_set_is_one_line_and_status_2(command, args, message):
    line = _error([command, "planar-four-bar", *args])
    assert message in line, line


def test_set_on_a_file_without_parameters():
    line = _error(["solve", "fanuc", "--set", "crank=4"])
    assert "--set crank=4: the file has no parameter 'crank' (it declares no 'parameters:')" in line


def test_set_on_reconcile(tmp_path):
    """reconcile reads the linkage with --set too: a bad name is refused before the export."""
    line = _error(["reconcile", "planar-four-bar", str(tmp_path / "none.csv"), "--set", "crnk=1"])
    assert "did you mean 'crank'?" in line


# --------------------------------------------------------------------------- describe
@pytest.mark.parametrize("name, lengths, twists, offsets", [
    ("fanuc", [150, 250, 75, 0, 0], [90, 0, 90, 90, 90], {"3-4": 290, "4-5": 0}),
    ("bennett", [50, 100 * math.sin(math.pi / 3), 50, 100 * math.sin(math.pi / 3)],
     [30, 60, 30, 60], {"4-1": 0, "1-2": 0, "2-3": 0, "3-4": 0}),
    ("planar-four-bar", [100, 40, 120, 80], [0, 0, 0, 0], {}),
])
def test_link_dimensions_are_the_tables(name, lengths, twists, offsets):
    """Each link's common normal and twist are the DH table's |a| and |α| (the Bennett loop too,
    which is not assembled at zero pair values), the offsets its d (1e-9)."""
    from kinacc.derive.dimensions import link_dimensions, pair_offsets

    linkage, _ = load(name)
    dimensions = link_dimensions(linkage)
    np.testing.assert_allclose([d.length for d in dimensions], lengths, rtol=0, atol=1e-9)
    np.testing.assert_allclose(np.degrees([d.twist for d in dimensions]), twists, rtol=0,
                               atol=1e-9)
    found = {o.pair: o.offset for o in pair_offsets(linkage) if o.offset is not None}
    assert found.keys() == offsets.keys()
    for pair, value in offsets.items():
        assert abs(found[pair] - value) < 1e-9
