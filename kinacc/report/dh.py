"""``kinacc export-dh``: a DH table (:mod:`kinacc.derive.dh`) written as a linkage file.

The output is a complete linkage file in the ``dh:`` form (docs/format.md) — name, units,
``base``, the table as printed, ``tool`` and a motion holding every pair at 0 to edit — so that it
runs as it is and reads like a textbook's table. Numbers are written with 12 significant digits;
angles within 1e-12 of a multiple of π/2 as ``pi/2``, ``-pi/2``, ``pi``.
"""

from __future__ import annotations

import json
import math

import numpy as np

_QUARTERS = {1: "pi/2", -1: "-pi/2", 2: "pi", -2: "-pi"}


def number(value: float) -> str:
    """``value`` with 12 significant digits (``0`` for zero and below 1e-14: rounding)."""
    text = f"{value:.12g}" if abs(value) >= 1e-14 else "0"
    return "0" if text in ("0", "-0") else text


def angle(value: float) -> str:
    """An angle in radians, as a multiple of π/2 where it is one."""
    quarters = round(value / (math.pi / 2))
    if quarters in _QUARTERS and abs(value - quarters * math.pi / 2) < 1e-12:
        return _QUARTERS[quarters]
    return number(value)


def _offset(variable: str, value: float, text) -> str:
    if value == 0.0:
        return variable
    shown = text(abs(value))
    return f"{variable} {'-' if value < 0 else '+'} {shown}"


def _transform(T) -> str | None:
    """``{translation: …, rotation: {matrix: …}}`` or None for the identity."""
    if np.allclose(T, np.eye(4), rtol=0, atol=1e-13):
        return None
    parts = []
    if not np.allclose(T[:3, 3], 0, rtol=0, atol=1e-13):
        parts.append("translation: [" + ", ".join(number(x) for x in T[:3, 3]) + "]")
    if not np.allclose(T[:3, :3], np.eye(3), rtol=0, atol=1e-13):
        rows = ", ".join("[" + ", ".join(number(x) for x in row) + "]" for row in T[:3, :3])
        parts.append(f"rotation: {{matrix: [{rows}]}}")
    return "{" + ", ".join(parts) + "}"


def to_yaml(table, linkage, source: str) -> str:
    """The linkage file of ``table`` (see the module docstring)."""
    unit = linkage.length_unit
    lines = [f"# DH table ({table.convention}) of {linkage.name}, from {source} (kinacc export-dh)",
             f"name: {json.dumps(linkage.name)}",
             f"units: {{length: {unit}, angle: rad}}"]
    base = _transform(table.base)
    if base is not None:
        lines.append(f"base: {base}          # frame 0 in the ground frame")
    lines += ["dh:", f"  convention: {table.convention}",
              "  columns: [i, theta, d, a, alpha]",
              "  names: [" + ", ".join(json.dumps(row.name) for row in table.rows) + "]",
              "  rows:"]
    rows = table.rows
    if table.convention == "proximal":
        lines.append("    - [0, -, -, 0, 0]")
    for i, row in enumerate(rows, start=1):
        if row.kind == "R":
            theta, d = _offset(f"theta{i}", row.theta, angle), number(row.d)
        else:
            theta, d = angle(row.theta), _offset(f"d{i}", row.d, number)
        last = i == len(rows) and table.convention == "proximal"
        a, alpha = ("-", "-") if last else (number(row.a), angle(row.alpha))
        lines.append(f"    - [{i}, {theta}, {d}, {a}, {alpha}]")
    tool = _transform(table.tool)
    if tool is not None:
        lines.append(f"tool: {tool}          # the end-effector frame in frame {len(rows)}")
    inputs = ", ".join(f"{json.dumps(row.name)}: 0" for row in rows)
    lines += ["motion:                   # every pair held at 0: write the motion here",
              "  time: {start: 0, stop: 1, intervals: 10}",
              f"  inputs: {{{inputs}}}"]
    return "\n".join(lines) + "\n"
