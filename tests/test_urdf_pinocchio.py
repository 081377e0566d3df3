"""URDF input against descriptions nobody here wrote: example-robot-data's UR5, Panda and Kinova
Jaco, read by kinacc and by Pinocchio (``pin``, both in the ``test`` extra), compared over a
motion to 1e-10: the pose, velocity and acceleration of every link frame on the chain and of the
tip frame. Then the inverse tasks: the UR5 tip pose through the general Newton solver (it is not
wrist-partitioned) passes ``kinacc check``; the 7-joint Panda with one pair prescribed.
"""

from __future__ import annotations

import importlib.metadata
import pathlib

import numpy as np
import pytest

pin = pytest.importorskip("pinocchio")

from kinacc.analysis import analyse, load
from kinacc.solve.kinematics import link_poses

TOL = 1e-10


def robot_file(relative: str) -> pathlib.Path:
    """A URDF shipped by the ``example-robot-data`` wheel (under its cmeel prefix)."""
    try:
        files = importlib.metadata.files("example-robot-data") or ()
    except importlib.metadata.PackageNotFoundError:
        pytest.skip("example-robot-data is not installed (pip install '.[test]')")
    for entry in files:
        if str(entry).endswith("share/example-robot-data/robots/" + relative):
            return pathlib.Path(entry.locate()).resolve()
    pytest.fail(f"example-robot-data has no {relative}")


ROBOTS = {
    "ur5": ("ur_description/urdf/ur5_robot.urdf", "base_link", "tool0"),
    "panda": ("panda_description/urdf/panda.urdf", "panda_link0", "panda_hand_tcp"),
    "kinova": ("kinova_description/robots/kinova.urdf", "base", "j2s6s200_end_effector"),
}


def joint_motion(n):
    """q_i(t) = c_i + a_i sin(w_i t + φ_i): the YAML expressions and their exact jets."""
    c = np.linspace(-0.6, 0.7, n)
    a = np.linspace(0.5, 0.2, n)
    w = np.linspace(1.3, 2.9, n)
    phi = np.linspace(0.1, 1.1, n)
    texts = [f"{float(c[i])!r} + {float(a[i])!r}*sin({float(w[i])!r}*t + {float(phi[i])!r})"
             for i in range(n)]

    def jets(t):
        arg = w[None, :] * t[:, None] + phi[None, :]
        return (c + a * np.sin(arg), a * w * np.cos(arg), -a * w ** 2 * np.sin(arg))

    return texts, jets


def write_forward(tmp_path, key, intervals=40):
    relative, base, tip = ROBOTS[key]
    urdf = robot_file(relative)
    model = pin.buildModelFromUrdf(str(urdf))
    names = [model.names[j] for j in range(1, model.njoints)]
    chain_names = [n for n in names if not n.startswith("panda_finger")]
    texts, jets = joint_motion(len(chain_names))
    inputs = ", ".join(f"{n}: {e}" for n, e in zip(chain_names, texts))
    path = tmp_path / f"{key}.yaml"
    path.write_text(f"""name: {key}
units: {{length: m, angle: rad}}
model: {{urdf: {urdf}, base: {base}, tip: {tip}}}
motion:
  time: {{start: 0, stop: 2, intervals: {intervals}}}
  inputs: {{{inputs}}}
""")
    return path, model, chain_names, jets


def pinocchio_state(model, names, q, qd, qdd):
    """Pinocchio's q, v, a vectors from the chain's joint values (continuous joints: cos, sin)."""
    Q, V, A = pin.neutral(model), np.zeros(model.nv), np.zeros(model.nv)
    for k, name in enumerate(names):
        joint = model.joints[model.getJointId(name)]
        if joint.nq == 2:
            Q[joint.idx_q:joint.idx_q + 2] = np.cos(q[k]), np.sin(q[k])
        else:
            Q[joint.idx_q] = q[k]
        V[joint.idx_v], A[joint.idx_v] = qd[k], qdd[k]
    return Q, V, A


def point_state(twist, accel, p):
    """A frame origin's classical velocity and acceleration from kinacc's ground-frame states
    ``(ω ; v_O)`` and ``(α ; a_O − ω × v_O)`` (``theory.md``)."""
    w, vO, al, aR = twist[:3], twist[3:], accel[:3], accel[3:]
    v = vO + np.cross(w, p)
    return w, v, al, aR + np.cross(al, p) + np.cross(w, v)


@pytest.mark.parametrize("key", sorted(ROBOTS))
def test_forward_analysis_agrees_with_pinocchio(tmp_path, key):
    path, model, names, jets = write_forward(tmp_path, key)
    linkage, motion = load(str(path))
    assert list(linkage.pair_names) == names                  # joint names from the URDF
    result = analyse(linkage, motion)
    q, qd, qdd = jets(result.t)
    np.testing.assert_allclose(result.q, q, atol=1e-13)
    poses = link_poses(linkage, result.q)
    data = model.createData()
    tip = model.getFrameId(ROBOTS[key][2])
    zero = model.createData()
    pin.framesForwardKinematics(model, zero, pin.neutral(model))
    worst = 0.0
    for k in range(len(result.t)):
        Q, V, A = pinocchio_state(model, names, q[k], qd[k], qdd[k])
        pin.forwardKinematics(model, data, Q, V, A)
        pin.updateFramePlacements(model, data)
        frames = [(tip, poses[linkage.end_effector][k] @ linkage.tool, linkage.end_effector)]
        for pair in linkage.pairs:                            # every link frame on the chain
            fid = model.getFrameId(pair.child)
            frames.append((fid, poses[pair.child][k] @ zero.oMf[fid].homogeneous, pair.child))
        for fid, T, body in frames:
            ref = data.oMf[fid].homogeneous
            worst = max(worst, np.abs(T - ref).max())
            assert np.abs(T - ref).max() < TOL, (key, body, "pose")
            v_ref = pin.getFrameVelocity(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
            a_ref = pin.getFrameClassicalAcceleration(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
            w, v, al, a = point_state(result.twists[body][k], result.accelerations[body][k],
                                      T[:3, 3])
            for mine, theirs, what in ((w, v_ref.angular, "ω"), (v, v_ref.linear, "v"),
                                       (al, a_ref.angular, "α"), (a, a_ref.linear, "a")):
                assert np.abs(mine - theirs).max() < TOL, (key, body, what, k)
    assert worst < TOL


def test_lengths_in_millimetres_scale_exactly(tmp_path):
    """units.length: mm converts the URDF's metres (positions ×1000, angles unchanged)."""
    path, *_ = write_forward(tmp_path, "ur5", intervals=4)
    metres = analyse(*load(str(path)))
    mm = tmp_path / "ur5-mm.yaml"
    mm.write_text(path.read_text().replace("length: m,", "length: mm,"))
    # the inputs are angles: the same expressions hold in any length unit
    millimetres = analyse(*load(str(mm)))
    assert millimetres.linkage.length_unit == "mm"
    np.testing.assert_allclose(millimetres.q, metres.q, atol=1e-14)
    end = metres.linkage.end_effector
    np.testing.assert_allclose(millimetres.twists[end][:, 3:], 1000 * metres.twists[end][:, 3:],
                               rtol=1e-12, atol=1e-9)


def _ur5_inverse(tmp_path, intervals=60):
    """The UR5's tip follows a circle at constant orientation, from a forward pose at t = 0."""
    urdf = robot_file(ROBOTS["ur5"][0])
    start = [0.3, -1.2, 1.4, -0.8, 1.1, 0.4]
    model = pin.buildModelFromUrdf(str(urdf))
    data = model.createData()
    pin.framesForwardKinematics(model, data, np.array(start))
    T = data.oMf[model.getFrameId("tool0")].homogeneous
    R, p = T[:3, :3], T[:3, 3]
    rows = ", ".join("[" + ", ".join(repr(float(x)) for x in row) + "]" for row in R)
    path = tmp_path / "ur5-inverse.yaml"
    path.write_text(f"""name: UR5 circle
units: {{length: m, angle: rad}}
model: {{urdf: {urdf}, tip: tool0}}
motion:
  time: {{start: 0, stop: 1, intervals: {intervals}}}
  end_effector:
    position: [{float(p[0])!r} + 0.05*sin(2*pi*t), {float(p[1])!r} - 0.05 + 0.05*cos(2*pi*t), {float(p[2])!r}]
    orientation: {{matrix: [{rows}]}}
  branch: {{near: {start}}}
""")
    return path, model, start


def test_ur5_inverse_task_passes_kinacc_check(tmp_path):
    from click.testing import CliRunner

    from kinacc.cli import main

    path, model, start = _ur5_inverse(tmp_path)
    linkage, motion = load(str(path))
    result = analyse(linkage, motion)
    np.testing.assert_allclose(result.q[0], start, atol=1e-9)
    # the solved joints, put into Pinocchio, reach the prescribed tip pose
    data = model.createData()
    target = motion.pose.evaluate(result.t)[0]
    for k in range(0, len(result.t), 7):
        pin.framesForwardKinematics(model, data, result.q[k])
        assert np.abs(data.oMf[model.getFrameId("tool0")].homogeneous - target[k]).max() < 1e-9
    run = CliRunner().invoke(main, ["check", str(path), "--samples", "12"])
    assert run.exit_code == 0, run.output
    assert "all 8 checks pass" in run.output
    from kinacc.analysis import branches

    assert branches(linkage, motion)["complete"] is False   # numeric search: no closed form


def test_panda_tip_pose_with_one_prescribed_pair(tmp_path):
    """Seven joints: panda_joint3 prescribed, the tip pose prescribed, the other six solved."""
    urdf = robot_file(ROBOTS["panda"][0])
    start = [0.1, -0.5, 0.2, -2.0, 0.3, 1.8, 0.6]
    model = pin.buildModelFromUrdf(str(urdf))
    data = model.createData()
    q_pin = pin.neutral(model)
    q_pin[:7] = start
    pin.framesForwardKinematics(model, data, q_pin)
    T = data.oMf[model.getFrameId("panda_hand_tcp")].homogeneous
    rows = ", ".join("[" + ", ".join(repr(float(x)) for x in row) + "]" for row in T[:3, :3])
    p = T[:3, 3]
    path = tmp_path / "panda.yaml"
    path.write_text(f"""name: Panda line
units: {{length: m, angle: rad}}
model: {{urdf: {urdf}, tip: panda_hand_tcp}}
motion:
  time: {{start: 0, stop: 1, intervals: 50}}
  end_effector:
    position: [{float(p[0])!r} + 0.1*t*t, {float(p[1])!r}, {float(p[2])!r} - 0.05*t]
    orientation: {{matrix: [{rows}]}}
  inputs: {{panda_joint3: 0.2 + 0.3*sin(t)}}
  branch: {{near: {start}}}
""")
    linkage, motion = load(str(path))
    result = analyse(linkage, motion)
    np.testing.assert_allclose(result.q[0], start, atol=1e-9)
    target = motion.pose.evaluate(result.t)[0]
    for k in range(0, len(result.t), 5):
        q_pin[:7] = result.q[k]
        pin.framesForwardKinematics(model, data, q_pin)
        assert np.abs(data.oMf[model.getFrameId("panda_hand_tcp")].homogeneous - target[k]).max() < 1e-9
    np.testing.assert_allclose(result.q[:, 2], 0.2 + 0.3 * np.sin(result.t), atol=1e-14)
    # velocities: Pinocchio's frame Jacobian times the solved rates gives the prescribed twist
    V = motion.pose.evaluate(result.t)[1]
    for k in range(0, len(result.t), 10):
        q_pin[:7] = result.q[k]
        J = pin.computeFrameJacobian(model, data, q_pin, model.getFrameId("panda_hand_tcp"),
                                     pin.LOCAL_WORLD_ALIGNED)[:, :7]
        twist = J @ result.qd[k]                                   # (ṗ ; ω) of the tip
        p_k = target[k][:3, 3]
        np.testing.assert_allclose(twist[3:], V[k][:3], atol=1e-9)
        np.testing.assert_allclose(twist[:3], V[k][3:] + np.cross(V[k][:3], p_k), atol=1e-9)


@pytest.mark.parametrize("key", sorted(ROBOTS))
@pytest.mark.parametrize("convention", ["proximal", "distal"])
def test_export_dh_of_real_robots_has_their_kinematics(tmp_path, key, convention):
    """The DH file export-dh writes for each robot, loaded back, puts the tip where Pinocchio
    does (to 1e-9: the file's numbers have 12 significant digits)."""
    from click.testing import CliRunner

    from kinacc.cli import main
    from kinacc.input.loader import load as load_file

    relative, base, tip = ROBOTS[key]
    urdf = robot_file(relative)
    run = CliRunner().invoke(main, ["export-dh", str(urdf), "--base", base, "--tip", tip,
                                    "--convention", convention])
    assert run.exit_code == 0, run.output
    (tmp_path / "dh.yaml").write_text(run.stdout)
    dh, _ = load_file(str(tmp_path / "dh.yaml"))
    model = pin.buildModelFromUrdf(str(urdf))
    data = model.createData()
    names = list(dh.pair_names)
    fid = model.getFrameId(tip)
    for q in np.random.default_rng(7).uniform(-2.5, 2.5, (20, len(names))):
        Q, _, _ = pinocchio_state(model, names, q, q, q)
        pin.framesForwardKinematics(model, data, Q)
        T = link_poses(dh, q[None, :])[dh.end_effector][0] @ dh.tool
        assert np.abs(T - data.oMf[fid].homogeneous).max() < 1e-9


def test_panda_inverse_task_passes_kinacc_check(tmp_path):
    from click.testing import CliRunner

    from kinacc.cli import main

    test_panda_tip_pose_with_one_prescribed_pair(tmp_path)
    run = CliRunner().invoke(main, ["check", str(tmp_path / "panda.yaml"), "--samples", "10"])
    assert run.exit_code == 0, run.output
    assert "all 8 checks pass" in run.output
