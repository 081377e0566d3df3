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


#: Examples whose figures take seconds to draw (18 rows of pairs): their SVG and PDF are slow tests.
LARGE = ("stewart-gough",)


@pytest.mark.parametrize("example, suffix", [
    pytest.param(example, suffix, marks=[pytest.mark.slow] if example in LARGE and suffix != ".png" else [],
                 id=f"{example}-{suffix}")
    for example in EXAMPLES for suffix in (".png", ".svg", ".pdf")])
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


def _badges(ax):
    return [t for t in ax.texts if t.get_bbox_patch() is not None]


def test_compare_figure_tells_which_pairs_differ_and_by_how_much(fanuc):
    """An overview bar per pair (its largest gap over its peak |α#|, red if it differs), then
    one panel per pair on one shared magnitude axis with |α| and |α#|, the verdict as a
    coloured badge, the reported instant marked on every panel."""
    from matplotlib.colors import to_hex

    from kinacc.analysis import analyse
    from kinacc.derive import verdict
    from kinacc.report.display import Display
    from kinacc.report.plot import BADGE, compare_figure

    linkage, motion = fanuc
    history = analyse(linkage, motion, intervals=60)
    marks = analyse(linkage, motion, at=[3.6])
    figure = compare_figure(history, marks, Display())
    summary = verdict.summarise(verdict.compare(history))
    overview, *axes = [ax for ax in figure.get_axes() if ax.get_visible()]
    row = {label.get_text(): label.get_position()[1] for label in overview.get_yticklabels()}
    assert sorted(row, key=row.get, reverse=True) == [p.name for p in linkage.pairs]  # top down
    # the coloured bars are the largest gaps (10⁻³ rad/s²), red where the pair differs
    bars = {bar.get_y() + bar.get_height() / 2: bar for bar in overview.patches
            if to_hex(bar.get_facecolor()) in (BADGE["differs"][0], BADGE["agrees"][0])}
    for j, pair in enumerate(linkage.pairs):
        bar = bars[row[pair.name]]
        assert bar.get_width() == pytest.approx(summary.largest[j] * 1e3, rel=1e-12)
        colour = BADGE["differs" if summary.reason[j] == verdict.DIFFERS else "agrees"][0]
        assert to_hex(bar.get_facecolor()) == colour
    assert len(axes) == len(linkage.pairs)
    assert [ax.get_title(loc="left") for ax in axes] == [p.name for p in linkage.pairs]
    badges = [_badges(ax)[0] for ax in axes]
    assert badges[0].get_text() == "agrees: adjacent to the fixed link"
    assert badges[5].get_text() == "agrees: link 6 does not rotate"
    for badge, j in zip(badges[1:5], range(1, 5)):
        assert badge.get_text().startswith(f"differs: up to {summary.largest[j] * 1e3:.3g}; > 1% at ")
        assert to_hex(badge.get_bbox_patch().get_facecolor()) == BADGE["differs"][0]
    assert to_hex(badges[0].get_bbox_patch().get_facecolor()) == BADGE["agrees"][0]
    assert {ax.get_ylabel() for ax in axes[::3]} == {"|α|, |α#| [10⁻³ rad/s²]"}
    assert len({ax.get_ylim() for ax in axes}) == 1 and axes[0].get_ylim()[0] == 0  # shared, ≥ 0
    assert all(ax.get_xlabel() == "t [s]" for ax in axes[3:])
    for ax in axes:   # the --at instant: a vertical line at t = 3.6
        assert any(len(line.get_xdata()) == 2 and np.allclose(line.get_xdata(), 3.6)
                   for line in ax.lines)
    legend = figure.legends[0]
    assert legend.get_title().get_text().startswith("FANUC-200iB: where Adams-style |α#| departs")
    assert [t.get_text() for t in legend.get_texts()] == [
        "|α| relative", "|α#| Adams-style", "gap |α#| − |α|  (from E)", "largest gap",
        "reported instants (--at)"]


def test_planar_compare_figure_has_no_phantom_entries_and_no_empty_panel():
    """The four-bar's crank O2 turns at constant speed (α = α# = 0): no panel, a note; every
    other pair agrees, so the legend has no gap entries and every badge is green."""
    from kinacc.analysis import analyse, load
    from kinacc.report.plot import compare_figure

    history = analyse(*load("planar-four-bar"), intervals=60)
    figure = compare_figure(history)
    _overview, *axes = [ax for ax in figure.get_axes() if ax.get_visible()]
    assert [ax.get_title(loc="left") for ax in axes] == ["A", "B", "O4"]
    assert all(ax.lines for ax in axes)
    assert all(_badges(ax)[0].get_text().startswith("agrees") for ax in axes)
    assert [t.get_text() for t in figure.legends[0].get_texts()] == ["|α| relative",
                                                                    "|α#| Adams-style"]
    assert "Not drawn: O2 (input) — α = α# = 0 throughout." in figure.get_supxlabel()


def test_matplotlib_is_not_imported_without_a_figure():
    import subprocess
    import sys

    code = ("import sys; from click.testing import CliRunner; from kinacc.cli import main; "
            "r = CliRunner().invoke(main, ['compare', 'four-bar', '--at', '0.35']); "
            "assert r.exit_code == 0, r.output; print('matplotlib' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
