"""Tables for people (rich): ``solve`` and ``compare`` at the reported instants.

Numbers are shown in the display units of :class:`~kinacc.report.display.Display` (angle unit,
power of ten for accelerations), with 8 significant digits on the largest of a table's
accelerations; values that are rounding of the arithmetic (:data:`kinacc.derive.verdict.NOISE`) are
shown as 0. JSON and CSV (:mod:`kinacc.report.export`) are not affected by any of this.
"""

from __future__ import annotations

import numpy as np

from ..analysis import Result
from ..derive import verdict
from .display import Display, decimals_for, number, percent, power_label

#: What the difference means, in one line (shown under every comparison table).
EXPLANATION = ("|α#| = √(α² + |E|²): Adams differentiates ω s in the ground frame, adding "
               "E = Ω_parent × ω s ⟂ axis.")
SUMMARY_NOTE = (f"samples > {verdict.DIFFERENCE_SHARE:.0%}: share of the grid where |α#| − |α| > "
                f"{verdict.DIFFERENCE_SHARE:.0%} of |α|.")
POINTS_NOTE = "Point accelerations are convention-free: Adams-style post-processing gives these same values."
LINKS_NOTE = "Link states are convention-free: ω and α = dω/dt of each link in the ground frame."
TABLE_WIDTH = 100


def _escape(text: str) -> str:
    from rich.markup import escape

    return escape(text)


def _table(title: str):
    from rich import box
    from rich.table import Table

    return Table(title=_escape(title), title_justify="left", box=box.SIMPLE_HEAD,
                 show_edge=False, pad_edge=False, collapse_padding=True)


def _headed(table, lines):
    """``table`` with ``lines`` between its title and its header (the driven inputs), printed
    at the console's width (a rich title would wrap at the table's)."""
    if not lines:
        return table
    from rich.console import Group
    from rich.text import Text

    title, table.title = table.title, None
    return Group(Text.from_markup(title), _note(*lines), table)


def input_lines(linkage, motion, result: Result | None = None, k: int | None = None) -> list:
    """The driven inputs as the file writes them, each with its unit: ``inputs: O2 = 360*t deg``
    and, at sample ``k``, its value and rate there in that unit (``= 126 deg, 360 deg/s``), so
    that a deg file's ``10*t`` is seen to be 10 deg/s, not 10 rad/s."""
    if motion is None or not motion.inputs:
        return []
    # a report's one-row-per-joint view (kinacc.derive.joints): the motion names the solved pairs
    linkage = getattr(linkage, "solved", linkage)
    result = getattr(result, "solved", result)
    u = linkage.length_unit
    parts = []
    for i in sorted(motion.inputs):
        pair, scaled = linkage.pairs[i], motion.inputs[i]
        unit = _input_unit(pair, scaled.factor, u)
        text = f"{pair.name} = {scaled.expression.source}{unit}"
        if k is not None and unit.strip() in ("rad", "deg", u):
            value, rate = result.q[k, i] / scaled.factor, result.qd[k, i] / scaled.factor
            if abs(rate) <= 1e-12 * max(abs(value), 1.0):
                rate = 0.0      # the rounding of a derivative that is zero (45*sin(pi*t) at 0.5)
            text += f" (= {value:.6g}{unit}, {rate:.6g}{unit}/s)"
        parts.append(text)
    lines = ["inputs: " + "; ".join(parts)]
    if linkage.joints:
        from ..solve.idle import describe, idle_freedoms

        idle = describe(idle_freedoms(linkage)[1])
        if idle:
            lines.append(idle + " (held: it moves no other link)")
    return lines


def _joint_notes(linkage, compare: bool = False) -> list:
    """What an S or U row holds (:mod:`kinacc.derive.joints`), when the table has one."""
    kinds = sorted({p.kind for p in linkage.pairs if p.kind in ("S", "U")})
    if not kinds:
        return []
    which = " and ".join(kinds)
    if compare:
        return [f"{which}: relative α is |α_rel| (d/dt in the parent), α#·s is α#·ω_rel/|ω_rel|; "
                "α# = α_rel + E with E = Ω_parent × ω_rel ⟂ ω_rel, not ⟂ α_rel, so |α#| may "
                "also be below |α_rel|; the vectors: --format json."]
    return [f"{which}: position is the angle of the relative rotation from the drawing, "
            "velocity |ω_rel|, acceleration |α_rel| (d/dt in the parent); the vectors: "
            "--format json."]


def _note(*lines: str):
    """Lines printed under a table at the full width (a caption would wrap at the table's)."""
    from rich.text import Text

    return Text("\n".join(lines), no_wrap=False)


def _pair_arrays(result: Result):
    return np.array([p.is_angular for p in result.linkage.pairs])


def compare_tables(result: Result, display: Display = Display()):
    """One table per reported instant: per pair α, |α#|, α#·s, |E|, relative difference and
    the verdict with its reason (:mod:`kinacc.derive.verdict`)."""
    comparison = verdict.compare(result)
    f = display.angle_factor
    scale = display.acceleration_scale(f * np.concatenate([comparison.adams.ravel(),
                                                           comparison.relative.ravel()]))
    unit = f"{power_label(scale)}{display.unit(True, '', 2)}"
    values = f * np.stack([comparison.relative, comparison.adams, comparison.axial,
                           comparison.perpendicular]) / scale          # (4, N, n)
    largest = float(np.max(np.abs(values), initial=0.0))
    decimals = decimals_for(largest)
    zero = verdict.NOISE * largest
    tables = []
    for k, t in enumerate(result.t):
        table = _table(f"{result.linkage.name} — joint accelerations at t = {t:.6g} s, in {unit}")
        table.add_column("pair")
        for header in ("relative α", "|α#| Adams", "α#·s", "|E|", "Δ/|α|"):
            table.add_column(_escape(header), justify="right")
        table.add_column("verdict")
        for j, pair in enumerate(result.linkage.pairs):
            code = comparison.reason[k, j]
            reason = verdict.reason_text(code, pair)
            if not pair.is_angular:
                table.add_row(pair.name, "—", number(0.0, decimals, 1.0), "—", "—", "—", reason)
                continue
            a, m, ax, e = values[:, k, j]
            table.add_row(pair.name, number(a, decimals, zero), number(m, decimals, zero),
                          number(ax, decimals, zero), number(e, decimals, zero),
                          percent(comparison.relative_difference[k, j]),
                          reason if code != verdict.DIFFERS else "[bold]differs[/bold]")
        tables += [_headed(table, input_lines(result.linkage, result.motion, result, k)),
                   _note(EXPLANATION, *_joint_notes(result.linkage, compare=True))]
    return tables


def summary_tables(result: Result, display: Display = Display()):
    """The comparison over the whole motion of ``result`` (:func:`summary_table`)."""
    return summary_table(result.linkage, verdict.summarise(verdict.compare(result)), display,
                         result.motion)


def summary_table(linkage, summary, display: Display = Display(), motion=None):
    """The comparison over a whole motion (:class:`kinacc.derive.verdict.Summary`, streamed
    by ``compare``): per pair the largest |(|α#| − |α|)|, its instant, the share of samples
    where the two differ by more than 1 %, and the verdict."""
    f = display.angle_factor
    scale = display.acceleration_scale(f * summary.largest)
    unit = f"{power_label(scale)}{display.unit(True, '', 2)}"
    largest = f * summary.largest / scale
    decimals = decimals_for(float(np.max(largest, initial=0.0)))
    table = _table(f"{linkage.name} — relative α vs Adams-style |α#| over "
                   f"{summary.samples} samples, t = {summary.start:.6g} … {summary.stop:.6g} s")
    table.add_column("pair")
    table.add_column(_escape(f"largest |α#| − |α| [{unit}]"), justify="right")
    table.add_column(_escape("at t [s]"), justify="right")
    table.add_column(f"samples > {verdict.DIFFERENCE_SHARE:.0%}", justify="right")
    table.add_column("verdict")
    for j, pair in enumerate(linkage.pairs):
        code = summary.reason[j]
        reason = verdict.reason_text(code, pair)
        if code == verdict.DIFFERS:
            reason = "[bold]differs[/bold]"
        if not pair.is_angular:
            table.add_row(pair.name, "—", "—", "—", reason)
            continue
        at = summary.at[j]
        table.add_row(pair.name, number(largest[j], decimals, 0.0),
                      "—" if not np.isfinite(at) else f"{at:.6g}",
                      percent(summary.share[j]), reason)
    return [_headed(table, input_lines(linkage, motion)),
            _note(EXPLANATION, SUMMARY_NOTE, *_joint_notes(linkage, compare=True))]


PEAKS_HINT = ("Tables at instants: --at T (repeatable) or --per-instant; every sample: "
              "--format csv|json.")


def peaks_table(linkage, peaks, display: Display = Display(), motion=None, points=False):
    """``solve`` without ``--at``: per pair over the motion (:class:`kinacc.derive.peaks.Peaks`)
    the range of its position, its peak |velocity| and peak |α| with their instants, under
    the inputs (:func:`input_lines`), then a hint to the per-instant tables and the machine
    formats."""
    angular = np.array([p.is_angular for p in linkage.pairs])
    factor = np.where(angular, display.angle_factor, 1.0)
    low, high = peaks.low * factor, peaks.high * factor
    speed, acceleration = peaks.speed * factor, peaks.acceleration * factor
    scales = {kind: display.acceleration_scale(acceleration[angular == kind])
              if np.any(angular == kind) else 1.0 for kind in (True, False)}
    acceleration = acceleration / np.where(angular, scales[True], scales[False])
    mixed = angular.any() and not angular.all()

    def unit(kind, order):
        prefix = power_label(scales[kind]) if order == 2 else ""
        return prefix + display.unit(kind, linkage.length_unit, order)

    def decimals(values, kind):
        return decimals_for(float(np.max(np.abs(values[angular == kind]), initial=0.0)))

    table = _table(f"{linkage.name} — {peaks.samples} samples, t = {peaks.start:.6g} … "
                   f"{peaks.stop:.6g} s: range and peaks per pair")
    kind0 = bool(angular.all()) if len(angular) else True
    headers = [("min", 0), ("max", 0), ("peak speed", 1), ("at t [s]", None),
               ("peak |α|", 2), ("at t [s]", None)]
    table.add_column("pair")
    table.add_column("type")
    for header, order in headers:
        if order is not None and not mixed:
            header = f"{header} [{unit(kind0, order)}]"
        table.add_column(_escape(header), justify="right")
    from ..derive.joints import shown_inputs

    driven = shown_inputs(linkage, motion)
    extent = np.maximum(np.abs(low), np.abs(high))
    places = {kind: (decimals(extent, kind), decimals(speed, kind), decimals(acceleration, kind))
              for kind in (True, False)}
    for j, pair in enumerate(linkage.pairs):
        kind = bool(angular[j])
        suffix = [f" {unit(kind, order)}" if mixed else "" for order in (0, 1, 2)]
        d = places[kind]
        table.add_row(pair.name, pair.kind + (" input" if j in driven else ""),
                      f"{number(low[j], d[0])}{suffix[0]}", f"{number(high[j], d[0])}{suffix[0]}",
                      f"{number(speed[j], d[1])}{suffix[1]}", f"{peaks.speed_at[j]:.6g}",
                      f"{number(acceleration[j], d[2])}{suffix[2]}",
                      f"{peaks.acceleration_at[j]:.6g}")
    notes = [PEAKS_HINT] + _joint_notes(linkage)
    if points:
        notes.append("--points are reported at instants: give --at or --per-instant.")
    return [_headed(table, input_lines(linkage, motion)), _note(*notes)]


def _pose_lines(result: Result, motion, k: int) -> list:
    """What the solution satisfies at sample k: the prescribed pose (the driven inputs are in
    the table's header, :func:`input_lines`), and the closure residual."""
    if motion is None:
        return []
    lines = []
    u = result.linkage.length_unit
    task = None if motion.pose is None else motion.pose.task
    if task in ("position", "direction"):
        T = motion.pose.evaluate(result.t[k:k + 1])[0][0]
        point = ", ".join(f"{x:.6g}" for x in T[:3, 3])
        lines.append(f"end-effector point prescribed: ({point}) {u}")
        if task == "direction":
            axis = ", ".join(f"{x:.6g}" for x in np.where(np.abs(T[:3, 2]) < 1e-12, 0.0, T[:3, 2]))
            lines.append(f"  tool axis z = ({axis}), the spin about it free")
    elif task == "pose":
        T = motion.pose.evaluate(result.t[k:k + 1])[0][0]
        origin = ", ".join(f"{x:.6g}" for x in T[:3, 3])
        R = np.where(np.abs(T[:3, :3]) < 1e-12, 0.0, T[:3, :3])   # re-orthonormalisation noise
        rows = ", ".join("[" + ", ".join(f"{x:.6g}" for x in row) + "]" for row in R)
        lines.append(f"end-effector pose prescribed: origin ({origin}) {u}")
        lines.append(f"  orientation R = [{rows}]")
    lines.append(f"closure residual {result.residual[k]:.1e}, cond(J) = {result.condition[k]:.3g}")
    return lines


def _input_unit(pair, factor: float, length_unit: str) -> str:
    """The unit an input expression is written in, from its factor to SI-with-radians."""
    import math

    if pair.is_angular:
        known = {1.0: "rad", math.pi / 180.0: "deg"}
        return " " + known.get(factor, f"× {factor:.6g} rad")
    return f" {length_unit}" if factor == 1.0 else f" × {factor:.6g} {length_unit}"


def solve_tables(result: Result, display: Display = Display(), motion=None, points=(),
                 links=False):
    """Per reported instant: positions, velocities and accelerations of every pair, what they
    satisfy (prescribed pose or inputs), the named points' kinematics (``--points``) and, with
    ``links``, every link's absolute angular velocity and acceleration (``--links``)."""
    linkage = result.linkage
    angular = _pair_arrays(result)
    factor = np.where(angular, display.angle_factor, 1.0)                   # (n,)
    q, qd = result.q * factor, result.qd * factor
    qdd = result.qdd * factor
    scales = {kind: display.acceleration_scale(qdd[:, angular == kind]) if np.any(angular == kind)
              else 1.0 for kind in (True, False)}
    acc = qdd / np.where(angular, scales[True], scales[False])
    mixed = angular.any() and not angular.all()
    columns = {"position": (q, 0), "velocity": (qd, 1), "acceleration": (acc, 2)}
    decimals = {}
    for name, (values, _) in columns.items():
        for kind in (True, False):
            sel = values[:, angular == kind]
            decimals[name, kind] = decimals_for(float(np.max(np.abs(sel), initial=0.0)))

    def unit(kind, order):
        prefix = power_label(scales[kind]) if order == 2 else ""
        return prefix + display.unit(kind, linkage.length_unit, order)

    from ..derive.joints import shown_inputs

    driven = shown_inputs(linkage, motion)
    motions = _point_motions(result, points)
    states = _link_motions(result) if links else []
    tables = []
    for k, t in enumerate(result.t):
        table = _table(f"{linkage.name} — t = {t:.6g} s")
        table.add_column("pair")
        table.add_column("type")
        kind0 = bool(angular.all()) if len(angular) else True
        for name, (_, order) in columns.items():
            header = name if mixed else f"{name} [{unit(kind0, order)}]"
            table.add_column(_escape(header), justify="right")
        for j, pair in enumerate(linkage.pairs):
            kind = bool(angular[j])
            cells = []
            for name, (values, order) in columns.items():
                text = number(values[k, j], decimals[name, kind])
                cells.append(f"{text} {unit(kind, order)}" if mixed else text)
            table.add_row(pair.name, pair.kind + (" input" if j in driven else ""), *cells)
        tables.append(_headed(table, input_lines(result.linkage, motion, result, k)))
        lines = _pose_lines(result, motion, k) + _joint_notes(linkage)
        if lines:
            tables.append(_note(*lines))
        if motions:
            tables += _points_table(result, motions, k)
        if states:
            tables += _links_table(result, states, display, k)
    return tables


def _link_motions(result):
    from ..derive.links import link_motions

    return link_motions(result)


def _links_table(result: Result, states, display: Display, k: int):
    """Absolute angular velocity and acceleration of every moving link at sample k, and its
    frame origin's velocity and acceleration (ground frame)."""
    u = result.linkage.length_unit
    f = display.angle_factor
    a = display.angle_unit
    table = _table(f"{result.linkage.name} — links at t = {result.t[k]:.6g} s (absolute, ground "
                   "frame)")
    table.add_column("link")
    table.add_column("quantity")
    for header in ("x", "y", "z", "magnitude"):
        table.add_column(header, justify="right")
    for state in states:
        if state.link == result.linkage.fixed:
            continue
        rows = (("ω", f * state.angular_velocity, f"{a}/s"),
                ("α", f * state.angular_acceleration, f"{a}/s²"),
                ("origin velocity", state.origin.velocity, f"{u}/s"),
                ("origin acceleration", state.origin.acceleration, f"{u}/s²"))
        for i, (what, values, unit) in enumerate(rows):
            v = values[k]
            largest = float(np.max(np.abs(values), initial=0.0))
            d = decimals_for(largest)
            zero = 1e-12 * largest
            table.add_row(_escape(state.link) if i == 0 else "", _escape(f"{what} [{unit}]"),
                          *(number(x, d, zero) for x in v), number(float(np.linalg.norm(v)), d, zero))
    return [table, _note(LINKS_NOTE)]


def _point_motions(result, points):
    from ..derive.points import point_motions

    return point_motions(result, points)


def _points_table(result: Result, motions, k: int):
    """Position, velocity and acceleration of the named points at sample k (ground frame)."""
    u = result.linkage.length_unit
    table = _table(f"{result.linkage.name} — points at t = {result.t[k]:.6g} s (ground frame)")
    table.add_column("point")
    table.add_column("quantity")
    for header in ("x", "y", "z", "magnitude"):
        table.add_column(header, justify="right")
    for motion in motions:
        rows = (("position", motion.position, u), ("velocity", motion.velocity, f"{u}/s"),
                ("acceleration", motion.acceleration, f"{u}/s²"))
        for i, (what, values, unit) in enumerate(rows):
            v = values[k]
            d = decimals_for(float(np.max(np.abs(values), initial=0.0)))
            zero = 1e-12 * float(np.max(np.abs(values), initial=0.0))
            table.add_row(_escape(motion.spec.name) if i == 0 else "", _escape(f"{what} [{unit}]"),
                          *(number(x, d, zero) for x in v), number(float(np.linalg.norm(v)), d, zero))
    return [table, _note(POINTS_NOTE)]


def _broken_pipe():
    import os
    import sys

    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, sys.stdout.fileno())  # Python's final flush must not fail again
    raise BrokenPipeError


#: Console width when output is neither a terminal nor sized by ``COLUMNS``: wide enough that
#: nothing kinacc prints wraps (a pipe or a file gets each line whole).
UNWRAPPED = 1000


def table_width(file) -> int:
    """Columns tables are laid out in: ``COLUMNS`` if set (a positive integer), else the
    terminal's width when ``file`` is a terminal, else :data:`UNWRAPPED` (no hard wrap in a
    pipe or a file)."""
    import os
    import shutil

    columns = os.environ.get("COLUMNS", "").strip()
    if columns.isdigit() and int(columns) > 0:
        return int(columns)
    if _is_terminal(file):
        return shutil.get_terminal_size((TABLE_WIDTH, 24)).columns
    return UNWRAPPED


def _is_terminal(file) -> bool:
    try:
        return bool(file.isatty())
    except (AttributeError, ValueError):
        return False


def render(tables, file=None, spaced: bool = True) -> None:
    """Print tables with rich to ``file`` (stdout by default), :func:`table_width` wide;
    ``spaced``: a blank line after every item but a table or the last.

    To a terminal rich writes directly (with its styles); anywhere else each item is laid out
    as plain text and written with the trailing spaces of rich's padding removed, one item at
    a time.
    """
    import io
    import sys

    from rich.console import Console, Group
    from rich.table import Table

    file = sys.stdout if file is None else file
    width = table_width(file)
    terminal = _is_terminal(file)
    console = Console(file=file if terminal else io.StringIO(), width=width, highlight=False,
                      force_terminal=terminal or None)
    # a closed pipe (``kinacc solve … | head``) is the reader's choice, not a failure: rich
    # would exit 1; raise it for the CLI edge, which exits 0 as for JSON and CSV
    console.on_broken_pipe = _broken_pipe
    items = list(tables)
    for index, item in enumerate(items):
        console.print(item)
        if spaced and not isinstance(item, (Table, Group)) and index < len(items) - 1:
            console.print()
        if not terminal:
            text = console.file.getvalue()
            console.file.seek(0)
            console.file.truncate()
            try:
                file.write("\n".join(line.rstrip() for line in text.split("\n")))
            except BrokenPipeError:
                _broken_pipe()


def branch_table(listing: dict):
    """The solutions of ``kinacc branches`` (:func:`kinacc.analysis.branches`); of a parallel
    mechanism's inverse task, one table per leg."""
    if listing.get("legs"):
        return _leg_branch_tables(listing)
    from rich import box
    from rich.table import Table

    count = len(listing["solutions"])
    caption = (f"{count} solution{'' if count == 1 else 's'} ({listing['method']}"
               + ("" if listing["complete"] else "; the list may be incomplete") + "). "
               + "► marks the branch the file follows."
               + (f" {listing['note']}" if listing.get("note") else ""))
    if listing.get("idle_freedoms"):
        caption += (f" Idle: {'; '.join(', '.join(f['links']) + ' spin about ' + '–'.join(f['about']) for f in listing['idle_freedoms'])}"
                    " (held; solutions that differ only by it are one).")
    title = f"{listing['linkage']} — solutions at t = {listing['t']:.6g} s (angles in rad)"
    table = Table(title=title, title_justify="left", caption=caption, caption_justify="left",
                  box=box.SIMPLE_HEAD, collapse_padding=True, pad_edge=False,
                  min_width=min(len(title), 100))
    named = any(s["name"] for s in listing["solutions"])
    table.add_column("#", justify="right", no_wrap=True)
    if named:
        table.add_column("name", no_wrap=True)
    for name in listing["pairs"]:
        table.add_column(name + (" (in)" if name in listing["driven"] else ""), justify="right",
                         no_wrap=True)
    table.add_column("cond(J)", justify="right", no_wrap=True)
    for s in listing["solutions"]:
        row = [("►" if s["index"] == listing["selected"] else " ") + str(s["index"])]
        if named:
            row.append(s["name"] or "")
        row += [f"{x:.6f}".replace("-0.000000", "0.000000") for x in s["positions"]]
        row += [f"{s['condition_number']:.3g}"]
        table.add_row(*row)
    return table


def _leg_branch_tables(listing: dict):
    """One :func:`branch_table` per leg, and how many assemblies the whole has."""
    from rich.console import Group

    parts = []
    for leg in listing["legs"]:
        part = branch_table({**leg, "linkage": f"{listing['linkage']}, leg {leg['leg']}",
                             "t": listing["t"], "note": None, "driven": [],
                             "idle_freedoms": None})
        parts.append(part)
    count = listing["assemblies"]
    text = (f"{listing['linkage']}: the platform's pose fixes each leg apart ({listing['method']}); "
            f"the assemblies of the whole are every combination of the legs' solutions: {count}"
            + ("" if listing["complete"] else " or more") + ". ► marks the branch the file follows."
            + (f" {listing['note']}" if listing.get("note") else ""))
    return Group(*parts, _note(text))
