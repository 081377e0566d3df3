"""Figures (``--plot``, ``--plot-components``): histories over the whole motion.

matplotlib is imported here only, inside the functions, with the headless Agg canvas (no
pyplot, no display, no global state). A figure is written to a temporary file in the target
folder and moved over the target with ``os.replace``, so a failure leaves an existing file as
it was. :func:`check_path` is called before the analysis runs, so a bad path costs nothing.

Colours are the same in every panel and figure: :data:`COLOURS`.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..core.errors import InputError
from ..derive import verdict
from .display import Display, auto_scale, power_label

#: Figure formats by suffix.
FORMATS = {".png": "png", ".svg": "svg", ".pdf": "pdf"}
#: Resolution of PNG figures (dots per inch).
DPI = 120
#: One colour per quantity, the same in every panel (matplotlib's tab10 palette).
COLOURS = {
    "relative": "#1f77b4",     # α, and α#·s which equals it
    "adams": "#ff7f0e",        # |α#|
    "magnitude": "#4d4d4d",    # |α|
    "e_x": "#2ca02c",          # E·x
    "e_y": "#9467bd",          # E·y
    "e_norm": "#d62728",       # |E|, the largest gap
    "gap": "#e8554e",          # the gap |α#| − |α|, filled from 0
    "mark": "#000000",         # --at instants
}


def check_path(path: str, option: str = "--plot") -> Path:
    """Check that a figure can be written at ``path``: known suffix, writable folder.

    Raises
    ------
    InputError
        Unknown suffix, missing or unwritable folder, or ``path`` is a folder.
    """
    target = Path(path)
    suffix = target.suffix.lower()
    if suffix not in FORMATS:
        shown = f"'{target.suffix}'" if target.suffix else "no suffix"
        raise InputError(f"{option} {path}: unknown figure format ({shown}); the suffix picks it: "
                         f"{', '.join(FORMATS)}")
    from .atomic import check_output_path

    try:
        check_output_path(path, tuple(FORMATS))
    except InputError as error:
        raise InputError(f"{option} {path}: {error.args[0]}") from None
    return target


def save(figure, path) -> None:
    """Write ``figure`` to ``path`` whole or not at all (:func:`kinacc.report.atomic.atomic_write`).

    Raises
    ------
    InputError
        The file cannot be written.
    """
    from .atomic import atomic_write

    fmt = FORMATS[Path(path).suffix.lower()]
    atomic_write(path, lambda handle: figure.savefig(handle, format=fmt, dpi=DPI), binary=True)


def _figure(n_panels: int, width: float = 4.3, height: float = 2.55, sharey: bool = False,
            overview: int = 0):
    """A Figure on the Agg canvas with a grid of panels (shared t axis; ``sharey``: one value
    axis for all, so that panels compare by eye). ``overview``: the number of bars of an
    overview panel spanning the top (returned as a fourth value, None without one)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    ncols = 1 if n_panels == 1 else (2 if n_panels in (2, 4) else 3)
    nrows = math.ceil(n_panels / ncols)
    top = 0.42 + 0.24 * overview if overview else 0.0
    figure = Figure(figsize=(width * max(ncols, 2) + 0.6, height * nrows + 1.35 + top),
                    layout="constrained")
    FigureCanvasAgg(figure)
    if overview:
        upper, lower = figure.subfigures(2, 1, height_ratios=[top, height * nrows])
        bars = upper.subplots()
        axes = lower.subplots(nrows, ncols, sharex=True, sharey=sharey, squeeze=False)
    else:
        bars = None
        axes = figure.subplots(nrows, ncols, sharex=True, sharey=sharey, squeeze=False)
    for ax in axes.ravel()[n_panels:]:
        ax.set_visible(False)
    for ax in axes.ravel()[:n_panels]:
        ax.grid(True, color="#dddddd", linewidth=0.6)
        ax.axhline(0.0, color="#999999", linewidth=0.6)
        ax.tick_params(labelsize=8)
    if overview:
        return figure, axes, ncols, bars
    return figure, axes, ncols


def _label_axes(axes, n_panels: int, ncols: int, ylabel: str) -> None:
    for i, ax in enumerate(axes.ravel()[:n_panels]):
        if i % ncols == 0:
            ax.set_ylabel(ylabel, fontsize=9)
        if i + ncols >= n_panels:
            ax.set_xlabel("t [s]", fontsize=9)
            ax.tick_params(labelbottom=True)


def _marks(ax, times) -> None:
    for t in times:
        ax.axvline(t, color=COLOURS["mark"], linewidth=0.7, linestyle=":", zorder=1)


def _unit(display: Display, scale: float) -> str:
    return f"{power_label(scale)}{display.angle_unit}/s²"


def compare_figure(history, marks=None, display: Display = Display(), summary=None):
    """Which pairs differ and by how much, at a glance: one panel per pair on one shared
    magnitude axis, ``|α|`` and Adams-style ``|α#|`` with the gap between them filled (it is
    ``√(α² + |E|²) − |α|``), the verdict as a coloured badge, the largest gap marked and
    labelled, the ``--at`` instants marked.

    Pairs with nothing to compare get no panel but a line under the figure: prismatic pairs,
    and pairs whose α and α# are zero throughout (a driven pair turning at constant speed);
    other driven pairs are titled "(input)".

    Parameters
    ----------
    history : Result
        The whole motion (the grid).
    marks : Result, optional
        The reported instants, drawn as markers.
    summary : kinacc.derive.verdict.Summary, optional
        Of the whole motion, when ``history`` is decimated (:mod:`kinacc.report.history`).
    """
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    comparison = verdict.compare(history)
    if summary is None:
        summary = verdict.summarise(comparison)
    pairs = history.linkage.pairs
    driven = set(getattr(history.motion, "inputs", {}) or {})
    f = display.angle_factor
    scale = display.acceleration_scale(f * comparison.adams)
    unit = _unit(display, scale)
    shown, notes = _compared_pairs(history, comparison, driven)
    figure, axes, ncols, overview = _figure(max(len(shown), 1), sharey=True,
                                            overview=len(shown))
    t = history.t
    marked = verdict.compare(marks) if marks is not None else None
    if overview is not None:
        _overview(overview, [pairs[j] for j in shown], summary, shown,
                  f * comparison.adams[:, shown] / scale, f * summary.largest[shown] / scale, unit)
    top = f * max(float(np.max(comparison.adams[:, shown], initial=0.0)),
                  float(np.max(np.abs(comparison.relative[:, shown]), initial=0.0))) / scale
    any_gap = False
    for j, ax in zip(shown, axes.ravel()):
        pair = pairs[j]
        magnitude = f * np.abs(comparison.relative[:, j]) / scale
        sharp = f * comparison.adams[:, j] / scale
        gap = np.where(comparison.significant[:, j], sharp - magnitude, 0.0).clip(min=0.0)
        ax.fill_between(t, 0.0, gap, color=COLOURS["gap"], alpha=0.55, linewidth=0, zorder=2)
        ax.plot(t, magnitude, color=COLOURS["relative"], linewidth=2.0, zorder=3)
        ax.plot(t, sharp, color=COLOURS["adams"], linewidth=1.3, zorder=4)
        if np.isfinite(summary.at[j]):
            any_gap = True
            k = int(np.argmin(np.abs(t - summary.at[j])))
            ax.plot([t[k]], [gap[k]], marker="v", color=COLOURS["e_norm"], markersize=5,
                    zorder=5)
        if marked is not None:
            _marks(ax, marked.t)
            ax.plot(marked.t, f * np.abs(marked.relative[:, j]) / scale, "o",
                    color=COLOURS["relative"], markersize=4.5, markeredgecolor="white",
                    markeredgewidth=0.6, zorder=7)
            ax.plot(marked.t, f * marked.adams[:, j] / scale, "s", color=COLOURS["adams"],
                    markersize=4.5, markeredgecolor="white", markeredgewidth=0.6, zorder=7)
        ax.set_title(pair.name + (" (input)" if j in driven else ""), fontsize=10.5,
                     loc="left", weight="bold")
        _badge(ax, pair, summary, j, f * summary.largest[j] / scale)
    if top > 0:
        axes.ravel()[0].set_ylim(0.0, 1.22 * top)   # shared: room for the badges
    if not shown:
        _empty(axes.ravel()[0], None, "no angular pair to compare")
    _label_axes(axes, max(len(shown), 1), ncols, f"|α|, |α#| [{unit}]")
    handles = [Line2D([], [], color=COLOURS["relative"], linewidth=2.0, label="|α| relative"),
               Line2D([], [], color=COLOURS["adams"], linewidth=1.3, label="|α#| Adams-style")]
    if any_gap:
        handles += [Patch(color=COLOURS["gap"], alpha=0.55, label="gap |α#| − |α|  (from E)"),
                    Line2D([], [], color=COLOURS["e_norm"], marker="v", markersize=5,
                           linestyle="none", label="largest gap")]
    if marked is not None:
        handles.append(Line2D([], [], color=COLOURS["mark"], linewidth=0.7, linestyle=":",
                              marker="o", markersize=4, label="reported instants (--at)"))
    _heading(figure, f"{history.linkage.name}: where Adams-style |α#| departs from the "
             "relative |α|", handles)
    from .table import EXPLANATION

    _footnote(figure, "\n".join([EXPLANATION] + notes))
    return figure


def _compared_pairs(history, comparison, driven):
    """The pairs that get a panel, and a note for the others (prismatic, or driven with α and
    α# zero throughout)."""
    shown, prismatic, still = [], [], []
    largest = max(float(np.max(comparison.adams, initial=0.0)),
                  float(np.max(np.abs(comparison.relative), initial=0.0)))
    for j, pair in enumerate(history.linkage.pairs):
        if not pair.is_angular:
            prismatic.append(pair.name)
            continue
        peak = max(float(np.max(comparison.adams[:, j], initial=0.0)),
                   float(np.max(np.abs(comparison.relative[:, j]), initial=0.0)))
        if peak <= verdict.NOISE * largest:
            still.append(pair.name + (" (input)" if j in driven else ""))
            continue
        shown.append(j)
    notes = []
    if still:
        notes.append(f"Not drawn: {', '.join(still)} — α = α# = 0 throughout.")
    if prismatic:
        notes.append(f"Not drawn: {', '.join(prismatic)} — prismatic (no angular acceleration).")
    return shown, notes


def _overview(ax, pairs, summary, indices, adams, largest, unit: str) -> None:
    """One bar per pair: its largest gap |α#| − |α| over the motion (red if it differs,
    green if it agrees), over a grey bar of its peak |α#| for scale, the gap's value written
    at its end."""
    y = np.arange(len(pairs))[::-1]
    peak = np.max(adams, axis=0, initial=0.0)
    ax.barh(y, peak, height=0.7, color="#e6e6e6", zorder=1)
    differs = np.array([summary.reason[j] == verdict.DIFFERS for j in indices])
    colours = np.where(differs, BADGE["differs"][0], BADGE["agrees"][0])
    ax.barh(y, largest, height=0.7, color=colours, zorder=2)
    for yy, pair, gap, peak_j, bad in zip(y, pairs, largest, peak, differs):
        text = (f"gap up to {gap:.3g}  ({gap / peak_j:.0%} of its peak |α#|)" if bad
                and peak_j > 0 else "agrees: |α#| = |α|")
        ax.text(max(gap, 0.0) + 0.01 * float(np.max(peak, initial=1.0)), yy, "  " + text,
                va="center", fontsize=8, color=BADGE["differs" if bad else "agrees"][0],
                weight="bold", zorder=3)
    ax.set_yticks(y, [p.name for p in pairs], fontsize=9)
    ax.set_xlim(0.0, 1.02 * float(np.max(peak, initial=1.0)))
    ax.set_ylim(-0.6, len(pairs) - 0.4)
    ax.tick_params(axis="x", labelsize=8)
    ax.set_xlabel(f"largest |α#| − |α| over the motion (colour), peak |α#| (grey)  [{unit}]",
                  fontsize=8.5)
    ax.grid(True, axis="x", color="#dddddd", linewidth=0.6, zorder=0)
    for side in ("top", "right"):
        ax.spines[side].set_visible(False)


#: Badge colours: the pair differs, or agrees (|α#| = |α| at every sample, for a named reason).
BADGE = {"differs": ("#d62728", "white"), "agrees": ("#2ca02c", "white")}


def _badge(ax, pair, summary, j, largest: float) -> None:
    """The verdict in the panel's top right corner: red "differs" with by how much and how
    often (``largest``: the largest gap in the panel's unit), green "agrees" with the
    reason."""
    code = summary.reason[j]
    if code == verdict.DIFFERS:
        text = (f"differs: up to {largest:.3g}; > {verdict.DIFFERENCE_SHARE:.0%} at "
                f"{summary.share[j]:.0%} of t")
        face, ink = BADGE["differs"]
    else:
        text = verdict.reason_text(code, pair)
        face, ink = BADGE["agrees"]
    ax.text(0.985, 0.955, text, transform=ax.transAxes, ha="right", va="top", fontsize=8,
            color=ink, weight="bold", zorder=8,
            bbox={"boxstyle": "round,pad=0.3", "facecolor": face, "edgecolor": "none"})


def plain_text(text: str) -> str:
    """``text`` as matplotlib draws it literally: a ``$`` would start TeX mathtext (the
    linkage's name is the user's text; pair and link names cannot hold ``$``)."""
    return text.replace("$", r"\$")


def _heading(figure, title: str, handles, ncols=None) -> None:
    """The title naming the linkage, with the legend under it, above the panels.

    (A titled legend rather than ``suptitle`` + legend: constrained layout stacks those two
    on top of each other.)"""
    figure.legend(handles=handles, loc="outside upper center", ncols=ncols or len(handles),
                  fontsize=8.5, frameon=False, title=plain_text(title),
                  title_fontproperties={"size": 12, "weight": "bold"})


def _footnote(figure, text: str) -> None:
    """A line under the panels (the figure's x label slot, which the layout makes room for).
    DejaVu Sans has no ⟂ (U+27C2): ⊥ (U+22A5) is drawn instead."""
    figure.supxlabel(text.replace("⟂", "⊥"), fontsize=8.5, color="#333333")


def _panel_title(pair, summary, j) -> str:
    code = summary.reason[j]
    if code == verdict.DIFFERS:
        return (f"{pair.name}: differs by > {verdict.DIFFERENCE_SHARE:.0%} at "
                f"{summary.share[j]:.0%} of samples")
    return f"{pair.name}: {verdict.reason_text(code, pair)}"


def _empty(ax, pair, text: str) -> None:
    if pair is not None:
        ax.set_title(pair.name, fontsize=9.5, loc="left")
    ax.text(0.5, 0.5, text, transform=ax.transAxes, ha="center", va="center", fontsize=9,
            color="#555555")
    ax.set_yticks([])


def components_figure(history, marks=None, display: Display = Display(), summary=None):
    """One panel per pair: ``α#`` decomposed in a frame aligned with the pair axis and fixed in
    the parent link (:func:`kinacc.derive.verdict.axis_frame_components`): the axial component
    ``α#·s`` (= α) and the perpendicular ones ``E·x``, ``E·y``, with ``|E|``."""
    from matplotlib.lines import Line2D

    components = verdict.axis_frame_components(history)                  # (N, n, 3)
    comparison = verdict.compare(history)
    if summary is None:
        summary = verdict.summarise(comparison)
    pairs = history.linkage.pairs
    f = display.angle_factor
    scale = display.acceleration_scale(f * components)
    driven = set(getattr(history.motion, "inputs", {}) or {})
    shown, notes = _compared_pairs(history, comparison, driven)
    figure, axes, ncols = _figure(max(len(shown), 1))
    if not shown:
        _empty(axes.ravel()[0], None, "no angular pair to compare")
    t = history.t
    styles = (("e_x", 0, "-", 1.2), ("e_y", 1, "-", 1.2))
    for j, ax in zip(shown, axes.ravel()):
        pair = pairs[j]
        c = f * components[:, j] / scale
        ax.plot(t, f * comparison.perpendicular[:, j] / scale, color=COLOURS["e_norm"],
                linewidth=1.1, linestyle="--")
        for key, axis, style, width in styles:
            ax.plot(t, c[:, axis], color=COLOURS[key], linewidth=width, linestyle=style)
        ax.plot(t, c[:, 2], color=COLOURS["relative"], linewidth=1.6)
        if marks is not None:
            _marks(ax, marks.t)
        ax.set_title(_panel_title(pair, summary, j), fontsize=9.5, loc="left")
    _label_axes(axes, max(len(shown), 1), ncols, f"α# components [{_unit(display, scale)}]")
    handles = [Line2D([], [], color=COLOURS["relative"], linewidth=1.6, label="axial α#·s  (= α)"),
               Line2D([], [], color=COLOURS["e_x"], linewidth=1.2, label="E·x"),
               Line2D([], [], color=COLOURS["e_y"], linewidth=1.2, label="E·y"),
               Line2D([], [], color=COLOURS["e_norm"], linewidth=1.1, linestyle="--", label="|E|  (⊥ axis)")]
    _heading(figure, f"{history.linkage.name}: α# = α s + E in each pair's axis frame", handles)
    frame = ("Frame fixed in the parent link: z = pair axis s, x = the parent frame's x (the DH "
             "common normal). E = Ω_parent × ω s has no z component.")
    _footnote(figure, "\n".join([frame, *notes]))
    return figure


def solve_figure(history, marks=None, display: Display = Display(), inputs=()):
    """Position, velocity and acceleration histories of every pair (rows), angular and linear
    pairs in separate columns; one colour per pair. ``inputs``: indices of the driven pairs
    (marked in the legend)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    linkage = history.linkage
    angular = np.array([p.is_angular for p in linkage.pairs])
    groups = [kind for kind in (True, False) if np.any(angular == kind)]
    figure = Figure(figsize=(6.2 * len(groups) + 0.6, 8.0), layout="constrained")
    FigureCanvasAgg(figure)
    axes = figure.subplots(3, len(groups), sharex=True, squeeze=False)
    palette = [f"C{j % 10}" for j in range(len(linkage.pairs))]
    f = display.angle_factor
    names = ("position", "velocity", "acceleration")
    for g, kind in enumerate(groups):
        selected = np.flatnonzero(angular == kind)
        factor = f if kind else 1.0
        data = [factor * history.q[:, selected], factor * history.qd[:, selected],
                factor * history.qdd[:, selected]]
        scale = display.scale if display.scale is not None else auto_scale(data[2])
        data[2] = data[2] / scale
        base = display.angle_unit if kind else linkage.length_unit
        units = (base, f"{base}/s", f"{power_label(scale)}{base}/s²")
        for row in range(3):
            ax = axes[row, g]
            ax.grid(True, color="#dddddd", linewidth=0.6)
            ax.tick_params(labelsize=8)
            for column, j in enumerate(selected):
                ax.plot(history.t, data[row][:, column], color=palette[j], linewidth=1.4,
                        label=linkage.pairs[j].name)
            if marks is not None:
                _marks(ax, marks.t)
            ax.set_ylabel(f"{names[row]} [{units[row]}]", fontsize=9)
            if row == 0 and len(groups) > 1:
                ax.set_title("angular pairs (R, H)" if kind else "prismatic pairs (P)",
                             fontsize=9.5, loc="left")
        axes[2, g].set_xlabel("t [s]", fontsize=9)
    from matplotlib.lines import Line2D

    handles = [Line2D([], [], color=palette[j], linewidth=1.4,
                      label=p.name + (" (input)" if j in inputs else ""))
               for j, p in enumerate(linkage.pairs)]
    _heading(figure, f"{linkage.name}: pair positions, velocities and accelerations", handles,
             ncols=min(len(handles), 8))
    return figure
