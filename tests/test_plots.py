"""Figures of every shipped linkage, opened and checked: PNG size and ink, SVG parses as XML
with drawn paths, PDF header. --intervals 60 keeps each analysis short."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
import pytest
from click.testing import CliRunner

from kinacc.cli import main
from kinacc.input.catalog import shipped
from kinacc.input.loader import load

EXAMPLES = sorted(shipped())


def check_figure(path):
    suffix = path.suffix
    data = path.read_bytes()
    assert len(data) > 5_000, f"{path} is suspiciously small ({len(data)} bytes)"
    if suffix == ".png":
        from matplotlib.image import imread

        pixels = imread(str(path))
        height, width = pixels.shape[:2]
        assert width >= 600 and height >= 400
        rgb = pixels[..., :3]
        ink = np.any(rgb < 0.9, axis=-1).mean()       # share of non-white pixels
        assert 0.01 < ink < 0.6, ink
        q = (rgb * 255).astype(np.uint32)
        colours = np.unique((q[..., 0] << 16) | (q[..., 1] << 8) | q[..., 2])
        assert len(colours) > 20                      # lines in several colours, antialiased
    elif suffix == ".svg":
        root = ET.fromstring(data)
        assert root.tag.endswith("svg")
        assert len(root.findall(".//{http://www.w3.org/2000/svg}path")) > 20
    else:
        assert data.startswith(b"%PDF-") and b"%%EOF" in data[-64:]


@pytest.mark.parametrize("suffix", [".png", ".svg", ".pdf"])
@pytest.mark.parametrize("example", EXAMPLES)
def test_figures_of_every_example(tmp_path, example, suffix):
    linkage, motion = load(str(shipped()[example]))
    middle = (motion.grid.start + motion.grid.stop) / 2
    runner = CliRunner()
    compare = tmp_path / f"compare{suffix}"
    parts = tmp_path / f"components{suffix}"
    result = runner.invoke(main, ["compare", example, "--intervals", "60", "--at", f"{middle:.6g}",
                                  "--plot", str(compare), "--plot-components", str(parts)])
    assert result.exit_code == 0, result.output
    solve = tmp_path / f"solve{suffix}"
    result = runner.invoke(main, ["solve", example, "--intervals", "60", "--plot", str(solve),
                                  "--angle-unit", "deg", "--format", "csv"])
    assert result.exit_code == 0, result.output
    for path in (compare, parts, solve):
        check_figure(path)
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        [compare.name, parts.name, solve.name])         # no temporary files left behind


def test_compare_figure_panels_carry_the_verdicts(fanuc):
    """One panel per pair, titled with its verdict; axes labelled with units; the reported
    instant marked on every panel."""
    from kinacc.analysis import analyse
    from kinacc.report.display import Display
    from kinacc.report.plot import compare_figure

    linkage, motion = fanuc
    history = analyse(linkage, motion, intervals=60)
    marks = analyse(linkage, motion, at=[3.6])
    figure = compare_figure(history, marks, Display())
    axes = [ax for ax in figure.axes if ax.get_visible()]
    assert len(axes) == len(linkage.pairs)
    titles = [ax.get_title(loc="left") for ax in axes]
    assert titles[0] == "0-1: agrees: adjacent to the fixed link"
    assert titles[5] == "5-6: agrees: link 6 does not rotate"
    assert all(t.startswith(f"{p.name}: differs by > 1% at ") for t, p in zip(titles[1:5], linkage.pairs[1:5]))
    assert {ax.get_ylabel() for ax in axes[::3]} == {"α, |α#| [10⁻³ rad/s²]"}
    assert all(ax.get_xlabel() == "t [s]" for ax in axes[3:])
    for ax in axes:   # the --at instant: a vertical line at t = 3.6
        assert any(len(line.get_xdata()) == 2 and np.allclose(line.get_xdata(), 3.6)
                   for line in ax.lines)
    legend = figure.legends[0]
    assert legend.get_title().get_text() == "FANUC-200iB: relative joint acceleration α vs Adams-style |α#|"


def test_matplotlib_is_not_imported_without_a_figure():
    import subprocess
    import sys

    code = ("import sys; from click.testing import CliRunner; from kinacc.cli import main; "
            "r = CliRunner().invoke(main, ['compare', 'four-bar', '--at', '0.35']); "
            "assert r.exit_code == 0, r.output; print('matplotlib' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
