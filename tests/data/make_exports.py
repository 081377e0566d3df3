"""Write the CSV exports the reconcile tests read, as multibody programs print them.

Run from the repository root: ``python tests/data/make_exports.py``. The values are kinacc's
own, at instants off the analysis grid, rounded to the digits such programs print:

* ``fanuc_adams_deg.csv`` — what MSC Adams shows by default for the FANUC-200iB's joints, the
  Adams-style magnitude |α#| in deg/s², ``%.5E`` (6 significant digits), Adams-like column
  names (``TIME``, ``JOINT_1`` … ``JOINT_6``: joint k is pair ``(k-1)-k``);
* ``four_bar_relative_rad.csv`` — the spherical four-bar's relative α in rad/s², ``%.8g``,
  columns named as the pairs;
* ``four_bar_mixed_deg.csv`` — one column of each kind, deg/s² in the headers, ``%.6g``:
  |α#| of 1-2, α and −α of 2-3, |α| of 1-2, |α#| of 4-1 (a pair on the fixed link, where
  |α#| = |α|), and α of 1-2 scaled by 1.001 (a 0.1 % error: matches nothing).

``tests/test_reconcile.py`` checks that regenerating gives the committed files.
"""

from __future__ import annotations

import math
import pathlib
import sys

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent.parent))

from kinacc.analysis import analyse  # noqa: E402
from kinacc.input.catalog import linkage_dir  # noqa: E402
from kinacc.input.loader import load  # noqa: E402

DEG = 180.0 / math.pi


def _table(header, times, columns, fmt, time_fmt="%.4f"):
    lines = [",".join(header)]
    for k, t in enumerate(times):
        lines.append(",".join([time_fmt % t] + [fmt % c[k] for c in columns]))
    return "\n".join(lines) + "\n"


def _at(linkage, motion, text_times):
    """Analyse at the instants as they will be read back from the file (parsed text)."""
    times = np.array([float(x) for x in text_times])
    result = analyse(linkage, motion, at=times)
    rows = np.searchsorted(result.t, times)
    return times, result, rows


def fanuc_adams_deg() -> str:
    linkage, motion = load(str(linkage_dir() / "fanuc-200ib.yaml"))
    times, result, rows = _at(linkage, motion, ["%.4f" % t for t in np.arange(0.0, 6.25, 0.05)])
    columns = [result.adams_magnitude[rows, j] * DEG for j in range(6)]
    return _table(["TIME"] + [f"JOINT_{k}" for k in range(1, 7)], times, columns, "%.5E")


def four_bar_relative_rad() -> str:
    linkage, motion = load(str(linkage_dir() / "spherical-four-bar.yaml"))
    times, result, rows = _at(linkage, motion, ["%.4f" % t for t in np.linspace(0.0, 1.0, 101)])
    columns = [result.qdd[rows, j] for j in range(4)]
    return _table(["time"] + list(linkage.pair_names), times, columns, "%.8g")


def four_bar_mixed_deg() -> str:
    linkage, motion = load(str(linkage_dir() / "spherical-four-bar.yaml"))
    times, result, rows = _at(linkage, motion,
                              ["%.4f" % t for t in np.arange(0.005, 1.0, 0.01)])
    p12, p23, p41 = (linkage.pair_index(n) for n in ("1-2", "2-3", "4-1"))
    alpha = result.qdd[rows] * DEG
    sharp = result.adams_magnitude[rows] * DEG
    header = ["Time (s)", "J12_mag [deg/s^2]", "J23_relative [deg/s^2]", "J23_reversed [deg/s^2]",
              "J12_abs [deg/s^2]", "J41 [deg/s^2]", "J12_drift [deg/s^2]"]
    columns = [sharp[:, p12], alpha[:, p23], -alpha[:, p23], np.abs(alpha[:, p12]),
               sharp[:, p41], 1.001 * alpha[:, p12]]
    return _table(header, times, columns, "%.6g")


EXPORTS = {
    "fanuc_adams_deg.csv": fanuc_adams_deg,
    "four_bar_relative_rad.csv": four_bar_relative_rad,
    "four_bar_mixed_deg.csv": four_bar_mixed_deg,
}


def main() -> None:
    for name, make in EXPORTS.items():
        (HERE / name).write_text(make(), encoding="utf-8")
        print(f"wrote {HERE / name}")


if __name__ == "__main__":
    main()
