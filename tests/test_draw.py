"""kinacc draw: the drawn skeleton against forward kinematics written out in the test.

The joint positions and axis directions are read from the figure's artists (``gid``
``pair:NAME``: first point on the pair's axis, second point one arrow length along it), not
from pixels, and compared with the FANUC's proximal DH product (the file's table, typed here)
and with the planar four-bar's textbook positions. Tolerance 1e-9 mm: the same products of
rotations in another order (rounding ~1e-13 of ~700 mm).
"""

from __future__ import annotations

import numpy as np
import pytest
from click.testing import CliRunner

from kinacc.analysis import analyse, load
from kinacc.cli import main
from kinacc.report.drawing import drawing_figure

# FANUC-200iB, proximal DH: row i = (d_i, a_{i-1}, alpha_{i-1}) for T_{i-1,i} =
# RotX(alpha_{i-1}) TransX(a_{i-1}) RotZ(theta_i) TransZ(d_i) (linkages/fanuc-200ib.yaml).
FANUC = [(350, 0, 0), (0, 150, -np.pi / 2), (0, 250, 0), (290, 75, -np.pi / 2),
         (0, 0, np.pi / 2), (80, 0, -np.pi / 2)]


def _rx(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])


def _rz(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])


def _trans(x, y, z):
    T = np.eye(4)
    T[:3, 3] = (x, y, z)
    return T


def fanuc_frames(theta):
    """Frames 1…6 of the FANUC (ground2frame_i) for joint angles ``theta``."""
    T, frames = np.eye(4), []
    for (d, a, alpha), q in zip(FANUC, theta):
        T = T @ _rx(alpha) @ _trans(a, 0, 0) @ _rz(q) @ _trans(0, 0, d)
        frames.append(T)
    return frames


def drawn_axes(figure, names):
    """Joint point and unit axis of each pair, from the figure's ``pair:NAME`` lines."""
    lines = {line.get_gid(): line for line in figure.axes[0].get_lines()}
    out = {}
    for name in names:
        x, y, z = lines[f"pair:{name}"].get_data_3d()
        start, end = np.array([x[0], y[0], z[0]]), np.array([x[1], y[1], z[1]])
        out[name] = (start, (end - start) / np.linalg.norm(end - start))
    return out


@pytest.mark.parametrize("t", [0.0, 3.6])
def test_fanuc_drawing_is_the_dh_forward_kinematics(t):
    linkage, motion = load("fanuc")
    result = analyse(linkage, motion, at=[t])
    names = [p.name for p in linkage.pairs]
    drawn = drawn_axes(drawing_figure(result, 0, frames=True), names)
    for name, frame in zip(names, fanuc_frames(result.q[0])):
        point, axis = drawn[name]
        assert np.max(np.abs(point - frame[:3, 3])) <= 1e-9
        assert np.max(np.abs(axis - frame[:3, 2])) <= 1e-12
    # the end-effector origin O6 is on the prescribed circle (examples.md)
    o6 = fanuc_frames(result.q[0])[-1][:3, 3]
    assert o6 == pytest.approx([300 + 50 * np.sin(t), 200, 650 + 50 * np.cos(t)], abs=1e-6)


def test_four_bar_drawing_is_the_textbook_positions():
    linkage, motion = load("planar-four-bar")
    result = analyse(linkage, motion, at=[0.2])
    q = dict(zip([p.name for p in linkage.pairs], result.q[0]))
    theta2, theta4 = q["O2"], q["O4"]
    expected = {"O2": [0, 0, 0], "A": [40 * np.cos(theta2), 40 * np.sin(theta2), 0],
                "O4": [100, 0, 0], "B": [100 + 80 * np.cos(theta4), 80 * np.sin(theta4), 0]}
    figure = drawing_figure(result, 0)
    drawn = drawn_axes(figure, expected)
    for name, point in expected.items():
        assert np.max(np.abs(drawn[name][0] - point)) <= 1e-9, name
        assert drawn[name][1] == pytest.approx([0, 0, 1], abs=1e-12)
    assert np.linalg.norm(drawn["B"][0] - drawn["A"][0]) == pytest.approx(120, rel=1e-12)
    coupler = {line.get_gid(): line for line in figure.axes[0].get_lines()}["link:coupler"]
    ends = np.array(coupler.get_data_3d()).T
    assert np.allclose(ends, [drawn["A"][0], drawn["B"][0]], atol=1e-9)


def test_a_slide_is_drawn_where_the_slider_is():
    """The slider-crank's P pair S: its arrow starts at the pin B (on the slider) and points
    along the slide, the ground x axis."""
    linkage, motion = load("slider-crank")
    result = analyse(linkage, motion, at=[0.2])
    drawn = drawn_axes(drawing_figure(result, 0), ["S", "B"])
    assert np.max(np.abs(drawn["S"][0] - drawn["B"][0])) <= 1e-12
    assert np.abs(drawn["S"][1]) == pytest.approx([1, 0, 0], abs=1e-12)


def test_animation_frames_follow_the_motion():
    """Redrawn at another sample, the arrows move to that sample's forward kinematics."""
    linkage, motion = load("fanuc")
    result = analyse(linkage, motion, at=[0.0, 1.0, 2.0])
    figure = drawing_figure(result, 0)
    names = [p.name for p in linkage.pairs]
    figure.kinacc_update(2)
    drawn = drawn_axes(figure, names)
    for name, frame in zip(names, fanuc_frames(result.q[2])):
        assert np.max(np.abs(drawn[name][0] - frame[:3, 3])) <= 1e-9


def test_draw_command_writes_png_and_gif(tmp_path):
    from PIL import Image

    runner = CliRunner()
    png, gif = tmp_path / "f.png", tmp_path / "f.gif"
    out = runner.invoke(main, ["draw", "fanuc", "--at", "0", "-o", str(png)])
    assert out.exit_code == 0, out.output
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    out = runner.invoke(main, ["draw", "fanuc", "--animate", str(gif), "--steps", "3"])
    assert out.exit_code == 0, out.output
    with Image.open(gif) as image:
        assert image.format == "GIF" and image.n_frames == 3
    assert sorted(p.name for p in tmp_path.iterdir()) == ["f.gif", "f.png"]  # no temporaries


@pytest.mark.parametrize("args, fragment", [
    ([], "nothing to draw to"),
    (["--animate", "x.png"], "an animation is a .gif file"),
    (["-o", "x.txt"], "unknown figure format"),
    (["--at", "99", "-o", "x.png"], "fanuc-200ib.yaml"),
])
def test_draw_refuses_bad_input(tmp_path, monkeypatch, args, fragment):
    monkeypatch.chdir(tmp_path)
    out = CliRunner().invoke(main, ["draw", "fanuc", *args])
    assert out.exit_code == 2 and fragment in out.stderr and "Traceback" not in out.output
    assert list(tmp_path.iterdir()) == []
