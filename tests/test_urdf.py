"""URDF input (docs/urdf.md): a small arm against its closed form, every command with a URDF
source, limits, refusals naming file, line and element, hostile XML, and export-dh.

The same checks against real robot descriptions and Pinocchio are in test_urdf_pinocchio.py.
"""

from __future__ import annotations

import resource
import subprocess
import sys

import numpy as np
import pytest
import yaml
from click.testing import CliRunner

from kinacc.analysis import analyse, load
from kinacc.cli import main
from kinacc.core.errors import InputError
from kinacc.input.loader import load as load_file
from kinacc.solve.kinematics import link_poses

ARM = """<?xml version="1.0"?>
<robot name="three-axis arm">
  <link name="base_link"/>
  <link name="turret"/>
  <link name="upper_arm"/>
  <link name="forearm"/>
  <link name="tool"/>
  <joint name="waist" type="continuous">
    <parent link="base_link"/>
    <child link="turret"/>
    <origin xyz="0 0 0.3"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="shoulder" type="revolute">
    <parent link="turret"/>
    <child link="upper_arm"/>
    <origin rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5" upper="1.5" effort="50" velocity="2"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <origin xyz="0.4 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="30" velocity="2"/>
  </joint>
  <joint name="flange" type="fixed">
    <parent link="forearm"/>
    <child link="tool"/>
    <origin xyz="0.3 0 0"/>
  </joint>
</robot>
"""

MOTION = """motion:
  time: {start: 0, stop: 2, intervals: 50}
  inputs: {waist: 0.5*t, shoulder: 0.8*sin(pi*t/2), elbow: 1.2*t}
"""


@pytest.fixture
def arm(tmp_path):
    (tmp_path / "arm.urdf").write_text(ARM)
    (tmp_path / "motion.yaml").write_text(MOTION)
    return tmp_path


def run(*words):
    return CliRunner().invoke(main, [str(w) for w in words])


def tip_closed_form(q):
    """The arm's tool origin: a planar 2R (0.4 m, 0.3 m) in the vertical plane the waist turns,
    0.3 m above the base."""
    q1, q2, q3 = q.T
    reach = 0.4 * np.cos(q2) + 0.3 * np.cos(q2 + q3)
    return np.stack([np.cos(q1) * reach, np.sin(q1) * reach,
                     0.3 + 0.4 * np.sin(q2) + 0.3 * np.sin(q2 + q3)], axis=-1)


def test_the_chain_is_the_urdf_joints_and_matches_the_closed_form(arm):
    linkage, motion = load(str(arm / "arm.urdf"), str(arm / "motion.yaml"))
    assert linkage.pair_names == ("waist", "shoulder", "elbow")
    assert [p.kind for p in linkage.pairs] == ["R", "R", "R"]   # continuous → R
    assert linkage.links == ("base_link", "turret", "upper_arm", "forearm")  # fixed: folded
    assert linkage.name == "three-axis arm" and linkage.length_unit == "m"
    result = analyse(linkage, motion)
    T = link_poses(linkage, result.q)[linkage.end_effector] @ linkage.tool
    np.testing.assert_allclose(T[:, :3, 3], tip_closed_form(result.q), atol=1e-14)
    # the tool frame's velocity is the time derivative of the closed form (central differences)
    h = 1e-6
    t = result.t[5:-5]
    q = np.stack([0.5 * t, 0.8 * np.sin(np.pi * t / 2), 1.2 * t], -1)
    dq = np.stack([0.5 + 0 * t, 0.4 * np.pi * np.cos(np.pi * t / 2), 1.2 + 0 * t], -1)
    fd = (tip_closed_form(q + h * dq) - tip_closed_form(q - h * dq)) / (2 * h)
    w, vO = result.twists[linkage.end_effector][5:-5, :3], result.twists[linkage.end_effector][5:-5, 3:]
    v = vO + np.cross(w, T[5:-5, :3, 3])
    np.testing.assert_allclose(v, fd, atol=1e-8)


def test_model_key_in_a_linkage_file_with_its_units(arm):
    (arm / "robots").mkdir()
    (arm / "robots" / "arm.urdf").write_text(ARM)
    (arm / "reach.yaml").write_text("""name: arm in mm
units: {length: mm, angle: deg}
model: {urdf: robots/arm.urdf, base: base_link, tip: tool}
tool: {translation: [0, 0, 10]}
motion:
  time: {start: 0, stop: 2, intervals: 10}
  inputs: {waist: 30*t, shoulder: 45*sin(pi*t/2), elbow: 80*t}
""")
    linkage, motion = load(str(arm / "reach.yaml"))   # the URDF path is relative to the file
    assert linkage.name == "arm in mm" and linkage.length_unit == "mm"
    result = analyse(linkage, motion)
    T = link_poses(linkage, result.q)[linkage.end_effector] @ linkage.tool
    tool_origin = tip_closed_form(result.q) * 1000
    # the file's tool sits 10 mm along the URDF tool frame's z, which is the elbow axis
    z = result.axes[:, 2]
    np.testing.assert_allclose(T[:, :3, 3], tool_origin + 10 * z, atol=1e-10)
    np.testing.assert_allclose(result.q[:, 2], np.radians(80) * result.t, atol=1e-14)


@pytest.mark.parametrize("command", [["solve", "--at", "1"], ["compare", "--at", "1"],
                                     ["solve", "--format", "csv"], ["compare", "--format", "json"],
                                     ["check", "--samples", "5"], ["branches"]])
def test_every_command_takes_a_urdf_with_its_motion(arm, command):
    result = run(command[0], arm / "arm.urdf", "--motion", arm / "motion.yaml", *command[1:])
    assert result.exit_code == 0, result.output
    assert "waist" in result.stdout


def test_reconcile_takes_a_urdf_with_its_motion(arm):
    csv = run("solve", arm / "arm.urdf", "--motion", arm / "motion.yaml", "--format", "csv")
    rows = [line.split(",") for line in csv.stdout.splitlines()]
    header = rows[0]
    t, pair, acc = header.index("t"), header.index("joint"), header.index("acceleration")
    export = ["t,elbow,shoulder"]
    samples = {}
    for row in rows[1:]:
        samples.setdefault(row[t], {})[row[pair]] = float(row[acc])
    for time, values in samples.items():
        export.append(f"{time},{values['elbow']:.9g},{values['shoulder']:.9g}")
    (arm / "export.csv").write_text("\n".join(export) + "\n")
    result = run("reconcile", arm / "arm.urdf", arm / "export.csv", "--motion", arm / "motion.yaml")
    assert result.exit_code == 0, result.output
    assert "shoulder" in result.stdout


def test_limits_are_warned_and_strict_limits_makes_them_an_error(arm):
    (arm / "far.yaml").write_text(MOTION.replace("elbow: 1.2*t", "elbow: 1.5*t"))
    warned = run("solve", arm / "arm.urdf", "--motion", arm / "far.yaml", "--format", "csv")
    assert warned.exit_code == 0
    line = warned.stderr.strip()
    # 1.5 t > 2.5 from t = 5/3 s: the first grid instant after it is 1.68 s (grid step 0.04 s)
    assert line == ("kinacc: warning: pair elbow leaves its limits [-2.5, 2.5] rad at t = 1.68 s "
                    "(2.52 rad; 9 samples outside)")
    strict = run("solve", arm / "arm.urdf", "--motion", arm / "far.yaml", "--strict-limits")
    assert strict.exit_code == 1 and strict.stdout == ""
    assert "pair elbow leaves its limits" in strict.stderr
    inside = run("solve", arm / "arm.urdf", "--motion", arm / "motion.yaml", "--strict-limits")
    assert inside.exit_code == 0 and inside.stderr == ""


# --- refusals: one line, the file, the line, the element; exit 2 -----------------------------
def _refused(tmp_path, urdf, motion=MOTION, extra=()):
    (tmp_path / "bad.urdf").write_text(urdf)
    (tmp_path / "m.yaml").write_text(motion)
    result = run("solve", tmp_path / "bad.urdf", "--motion", tmp_path / "m.yaml", *extra)
    assert result.exit_code == 2, result.output
    assert result.stdout == "" and len(result.stderr.splitlines()) == 1, result.stderr
    assert "Traceback" not in result.output
    return result.stderr.strip()


@pytest.mark.parametrize("change, line, message", [
    (('type="revolute">\n    <parent link="upper_arm"/>', 'type="floating">\n    <parent link="upper_arm"/>'),
     21, "joint 'elbow': a floating joint (six freedoms) cannot be a pair"),
    (('type="continuous"', 'type="planar"'), 8, "joint 'waist': a planar joint (three freedoms)"),
    (('<axis xyz="0 0 1"/>\n    <limit lower="-2.5"', '<axis xyz="0 0 1"/>\n    <mimic joint="shoulder"/>\n    <limit lower="-2.5"'),
     21, "joint 'elbow': mimics joint 'shoulder': mimic (coupled) joints are not supported"),
    (('type="continuous"', 'type="revolut"'), 8, "unknown joint type 'revolut' (did you mean 'revolute'?)"),
    (('<origin xyz="0.4 0 0"/>', '<origin xyz="0.4 0"/>'), 24, "joint 'elbow': <origin xyz=\"0.4 0\"> is not 3 finite numbers"),
    (('<child link="forearm"/>', '<child link="fore_arm"/>'), 23, "<child> names no link of the URDF: 'fore_arm' (did you mean 'forearm'?)"),
    (('<axis xyz="0 0 1"/>\n    <limit lower="-1.5"', '<axis xyz="0 0 0"/>\n    <limit lower="-1.5"'), 18, "joint 'shoulder': the axis has zero length"),
    (('lower="-2.5" upper="2.5"', 'lower="2.5" upper="-2.5"'), 26, "<limit> lower 2.5 is above upper -2.5"),
    (('<link name="tool"/>', '<link name="tool">'), 33, "XML syntax error, column 3: mismatched tag"),
    (('</robot>', ('<link name="x"/><link name="y"/>\n<joint name="xy" type="fixed"><parent link="x"/>'
                   '<child link="y"/></joint>\n<joint name="yx" type="fixed"><parent link="y"/>'
                   '<child link="x"/></joint>\n</robot>')),
     35, "joint 'yx': the joints form a cycle (through links x, y); a URDF is a tree"),
    (('<parent link="forearm"/>\n    <child link="tool"/>', '<parent link="tool"/>\n    <child link="forearm"/>'),
     28, "joint 'flange': link 'forearm' is already the child of joint 'elbow' (a URDF is a tree)"),
    (('<robot name="three-axis arm">', '<robot name="three-axis arm" xmlns:xacro="http://www.ros.org/wiki/xacro">\n<xacro:macro name="m"/>'),
     3, "this is a xacro file; expand it first"),
    # names become pair and link names: the same character set as a linkage file's
    (('<joint name="elbow"', '<joint name="[link=https://example.org]x[/link]"'), 21,
     "<joint> name '[link=https://example.org]x[/link]': the character '[' is not allowed"),
    (('<link name="tool"/>', '<link name="tool\u202e"/>'), 7,
     "the name holds the invisible or control character U+202E"),
])
def test_bad_urdfs_are_refused_naming_line_and_element(tmp_path, change, line, message):
    old, new = change
    assert old in ARM
    text = _refused(tmp_path, ARM.replace(old, new))
    assert text.startswith(f"kinacc: error: {tmp_path / 'bad.urdf'}:{line}: "), text
    assert message in text, text


def test_unknown_base_or_tip_names_the_linkage_file_key(arm):
    (arm / "m.yaml").write_text("model: {tip: tol}\n" + MOTION)
    result = run("solve", arm / "arm.urdf", "--motion", arm / "m.yaml")
    assert result.exit_code == 2
    assert result.stderr.strip() == (
        f"kinacc: error: {arm / 'm.yaml'}:1: key 'model.tip': the URDF {arm / 'arm.urdf'} has "
        "no link 'tol' (the tip) (did you mean 'tool'?)")


@pytest.mark.parametrize("words, message", [
    (["solve", "{arm}"], "a URDF describes the robot, not its motion: give the motion with --motion"),
    (["solve", "fanuc", "--motion", "{motion}"], "--motion goes with a URDF robot description"),
    (["solve", "{missing}", "--motion", "{motion}"], "no such file"),
])
def test_urdf_and_motion_go_together(arm, words, message):
    paths = {"arm": arm / "arm.urdf", "motion": arm / "motion.yaml", "missing": arm / "none.urdf"}
    result = run(*[w.format(**paths) for w in words])
    assert result.exit_code == 2 and message in result.stderr, result.output


def test_a_motion_file_describes_no_linkage_of_its_own(arm):
    (arm / "m.yaml").write_text("model: {urdf: arm.urdf}\n" + MOTION)
    result = run("solve", arm / "arm.urdf", "--motion", arm / "m.yaml")
    assert result.exit_code == 2 and "remove 'model.urdf'" in result.stderr


def test_a_branching_tree_asks_for_the_tip(tmp_path):
    two = ARM.replace("</robot>", """  <link name="camera"/>
  <joint name="pan" type="revolute">
    <parent link="turret"/>
    <child link="camera"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>""")
    text = _refused(tmp_path, two)
    assert "the URDF tree branches at link 'turret' (to upper_arm, camera); say which link is the tip" in text


# --- hostile XML --------------------------------------------------------------------------
BOMB = """<?xml version="1.0"?>
<!DOCTYPE robot [
  <!ENTITY a "aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa">
""" + "".join(f'  <!ENTITY {chr(98 + i)} "' + f"&{chr(97 + i)};" * 10 + '">\n' for i in range(9)) + """]>
<robot name="&j;"><link name="base"/></robot>
"""
EXTERNAL = """<?xml version="1.0"?>
<!DOCTYPE robot [<!ENTITY secret SYSTEM "file:///etc/passwd">]>
<robot name="&secret;"><link name="base"/></robot>
"""
PARAMETER = """<?xml version="1.0"?>
<!DOCTYPE robot [<!ENTITY % remote SYSTEM "http://example.invalid/evil.dtd"> %remote;]>
<robot name="x"><link name="base"/></robot>
"""


@pytest.mark.parametrize("text, line", [(BOMB, 3), (EXTERNAL, 2), (PARAMETER, 2)],
                         ids=["billion-laughs", "external-entity", "parameter-entity"])
def test_entities_are_refused_before_expansion(tmp_path, text, line):
    """In a real process with its address space capped at 1 GB (the bomb expands to 10⁹ × 81
    bytes): exit 2, one line naming the file and line. The timeout only guards against a hang;
    the time is measured in the report (docs/urdf.md), not asserted."""
    path = tmp_path / "evil.urdf"
    path.write_text(text)
    (tmp_path / "m.yaml").write_text(MOTION)

    def cap():
        resource.setrlimit(resource.RLIMIT_AS, (1 << 30, 1 << 30))

    done = subprocess.run([sys.executable, "-m", "kinacc", "solve", str(path), "--motion",
                           str(tmp_path / "m.yaml")], capture_output=True, text=True,
                          timeout=60, preexec_fn=cap, check=False)
    assert done.returncode == 2, done.stderr
    assert done.stdout == ""
    assert done.stderr.strip().startswith(f"kinacc: error: {path}:{line}: the URDF declares ")
    assert "entities are refused" in done.stderr and len(done.stderr.splitlines()) == 1
    assert "root:" not in done.stderr            # nothing of /etc/passwd


@pytest.mark.skipif(not __import__("os").path.exists("/dev/zero"), reason="needs /dev/zero")
def test_a_device_named_as_a_urdf_is_refused_before_it_is_read(tmp_path):
    """The one bounded reader (kinacc.input.source.read_bounded) serves URDFs too: a link to
    /dev/zero would otherwise be read without end."""
    (tmp_path / "zero.urdf").symlink_to("/dev/zero")
    (tmp_path / "m.yaml").write_text(MOTION)
    result = run("solve", tmp_path / "zero.urdf", "--motion", tmp_path / "m.yaml")
    assert result.exit_code == 2, result.output
    assert result.stderr.strip() == (f"kinacc: error: {tmp_path / 'zero.urdf'}: is a device, "
                                     "not a URDF file; give a file")


def test_size_and_element_bounds(tmp_path, monkeypatch):
    from kinacc.input import urdf

    assert "file is too large" in _refused(tmp_path, ARM + "<!--" + "x" * urdf.MAX_URDF_BYTES + "-->")
    deep = "<robot name='x'>" + "<a>" * 60 + "</a>" * 60 + "</robot>"
    with pytest.raises(InputError, match="nesting is deeper than 50"):
        urdf.read_robot(_write(tmp_path, deep))
    monkeypatch.setattr(urdf, "MAX_ELEMENTS", 10)
    with pytest.raises(InputError, match="more than 10 XML elements"):
        urdf.read_robot(_write(tmp_path, ARM))


def _write(tmp_path, text):
    path = tmp_path / "t.urdf"
    path.write_text(text)
    return str(path)


# --- export-dh ----------------------------------------------------------------------------
def _table(text):
    document = yaml.safe_load(text)
    return document, [list(r) for r in document["dh"]["rows"]]


@pytest.mark.parametrize("name, convention", [("fanuc", "proximal"), ("puma", "distal")])
def test_export_dh_gives_back_the_published_tables(name, convention):
    """The shipped FANUC (proximal) and PUMA 560 (distal) tables come back row for row (the
    PUMA's tool offset of 100 mm along z6 becomes d6)."""
    result = run("export-dh", name, "--convention", convention)
    assert result.exit_code == 0, result.output
    document, rows = _table(result.stdout)
    if name == "fanuc":
        assert rows == [[0, "-", "-", 0, 0], [1, "theta1", 350, 150, "-pi/2"],
                        [2, "theta2", 0, 250, 0], [3, "theta3", 0, 75, "-pi/2"],
                        [4, "theta4", 290, 0, "pi/2"], [5, "theta5", 0, 0, "-pi/2"],
                        [6, "theta6", 80, "-", "-"]]
    else:
        assert rows == [[1, "theta1", 0, 0, "pi/2"], [2, "theta2", 0, 431.8, 0],
                        [3, "theta3", 150.05, 20.32, "-pi/2"], [4, "theta4", 431.8, 0, "pi/2"],
                        [5, "theta5", 0, 0, "-pi/2"], [6, "theta6", 100, 0, 0]]
    assert "base" not in document and "tool" not in document


@pytest.mark.parametrize("convention", ["proximal", "distal"])
def test_export_dh_of_a_urdf_runs_and_has_the_same_kinematics(arm, convention):
    result = run("export-dh", arm / "arm.urdf", "--convention", convention)
    assert result.exit_code == 0, result.output
    (arm / "dh.yaml").write_text(result.stdout)
    dh, _ = load_file(str(arm / "dh.yaml"))
    urdf, _ = load(str(arm / "arm.urdf"), str(arm / "motion.yaml"))
    q = np.random.default_rng(4).uniform(-3, 3, (50, 3))
    a = link_poses(dh, q)[dh.end_effector] @ dh.tool
    b = link_poses(urdf, q)[urdf.end_effector] @ urdf.tool
    np.testing.assert_allclose(a, b, atol=1e-12)
    _, rows = _table(result.stdout)
    if convention == "distal":
        assert rows == [[1, "theta1", 0.3, 0, "pi/2"], [2, "theta2", 0, 0.4, 0],
                        [3, "theta3", 0, 0.3, 0]]
    solved = run("solve", arm / "dh.yaml", "--at", "0")
    assert solved.exit_code == 0, solved.output


def test_export_dh_refuses_what_has_no_table(arm):
    closed = run("export-dh", "four-bar")
    assert closed.exit_code == 2
    assert "is not a serial arm" in closed.stderr and "export-dh writes the table of a serial chain" in closed.stderr
    mixed = run("export-dh", "fanuc", "--tip", "6")
    assert mixed.exit_code == 2 and "--base and --tip choose the chain of a URDF" in mixed.output
    fixed_only = run("export-dh", arm / "arm.urdf", "--base", "forearm")
    assert fixed_only.exit_code == 2
    assert "the chain from 'forearm' to 'tool' has no movable joint" in fixed_only.stderr


def test_base_places_the_urdf_base_link_in_the_ground_frame(arm):
    (arm / "placed.yaml").write_text("""name: placed arm
units: {length: mm, angle: rad}
base: {translation: [100, 0, 50], rotation: {rpy: [0, 0, pi/2]}}
model: {urdf: arm.urdf}
motion:
  time: {start: 0, stop: 2, intervals: 10}
  inputs: {waist: 0.5*t, shoulder: 0.8*sin(pi*t/2), elbow: 1.2*t}
""")
    linkage, motion = load(str(arm / "placed.yaml"))
    result = analyse(linkage, motion)
    T = link_poses(linkage, result.q)[linkage.end_effector] @ linkage.tool
    p = tip_closed_form(result.q) * 1000
    turned = np.stack([-p[:, 1], p[:, 0], p[:, 2]], -1) + [100, 0, 50]   # RotZ(π/2), then shift
    np.testing.assert_allclose(T[:, :3, 3], turned, atol=1e-10)


@pytest.mark.parametrize("command", [["describe"], ["sweep", "--vary", "reach=1:2:1"]])
def test_describe_and_sweep_say_how_to_give_a_urdf_parameters(arm, command):
    """They read a linkage file's own parameters: a bare URDF is refused with the way to write
    one (before, it was parsed as YAML: "YAML syntax error")."""
    result = run(command[0], arm / "arm.urdf", *command[1:])
    assert result.exit_code == 2, result.output
    assert result.stderr.strip() == (
        f"kinacc: error: {arm / 'arm.urdf'}: kinacc {command[0]} reads a linkage file, and a "
        "URDF has no parameters of its own: write a linkage file with 'model: {urdf: arm.urdf}' "
        "and its motion (docs/urdf.md), and give that")


def test_parameters_in_a_model_file_reach_its_tool_and_a_sweep(arm):
    """A 'model:' file's parameters work as in any linkage file: --set moves its tool point
    along the URDF tool frame (checked against the closed form), and sweep runs its variants."""
    (arm / "reach.yaml").write_text("""name: arm with a tool
units: {length: m, angle: rad}
parameters:
  offset: 0.1 m
model: {urdf: arm.urdf}
tool: {translation: [0, 0, offset]}
motion:
  time: {start: 0, stop: 2, intervals: 10}
  inputs: {waist: 0.5*t, shoulder: 0.8*sin(pi*t/2), elbow: 1.2*t}
""")
    for offset in (0.1, 0.25):
        linkage, motion = load(str(arm / "reach.yaml"), given={"offset": str(offset)})
        result = analyse(linkage, motion)
        T = link_poses(linkage, result.q)[linkage.end_effector] @ linkage.tool
        np.testing.assert_allclose(T[:, :3, 3],
                                   tip_closed_form(result.q) + offset * result.axes[:, 2],
                                   atol=1e-12)
    described = run("describe", arm / "reach.yaml", "--set", "offset=0.25")
    assert described.exit_code == 0, described.output
    assert "offset = 0.25 m   (--set)" in described.stdout
    swept = run("sweep", arm / "reach.yaml", "--vary", "offset=0.1,0.2", "--workers", "1",
                "--format", "csv")
    assert swept.exit_code == 0, swept.output
    import csv
    import io
    import math

    rows = list(csv.DictReader(io.StringIO(swept.stdout)))
    assert [row["offset"] for row in rows] == ["0.1", "0.2"]      # one row per variant
    for row in rows:   # shoulder = 0.8 sin(πt/2): peak |α| = 0.8 (π/2)² at t = 1
        assert row["status"] == "ok"
        assert float(row["shoulder.peak_acceleration"]) == pytest.approx(0.8 * (math.pi / 2) ** 2,
                                                                        rel=1e-12)
        assert float(row["shoulder.peak_acceleration_t"]) == 1.0
