"""``kinacc reconcile``: every column of the exports in tests/data classified correctly, the
tolerance derived from the digits printed, and malformed CSVs refused cleanly (exit 2).

The exports are written by tests/data/make_exports.py at instants off the analysis grid and
rounded to 6–8 significant digits. Matching them to half a unit of the last digit is only
possible because off-grid instants are solved exactly: linear interpolation between grid
samples (step 1/360 s) would be off by ~h²|α̈|/8 ≈ 1e-4 relative on the four-bar, a hundred
units of the sixth digit.
"""

from __future__ import annotations

import csv
import io
import math

import numpy as np
import pytest
from click.testing import CliRunner

from kinacc.analysis import analyse
from kinacc.cli import main
from kinacc.verify.reconcile import check_times, last_digit, read_export, reconcile
from tests.conftest import ROOT

DATA = ROOT / "tests" / "data"
FANUC_ARGS = ["--unit", "deg", "--time", "TIME"] + [
    a for k in range(1, 7) for a in ("--column", f"{k - 1}-{k}=JOINT_{k}")]
MIXED_MAP = {"J12_mag": "1-2", "J23_relative": "2-3", "J23_reversed": "2-3", "J12_abs": "1-2",
             "J41": "4-1", "J12_drift": "1-2"}


def _classify(fixture, name, mapping=None, unit=None, time_column=None, slack=0.5):
    linkage, motion = fixture
    export = read_export(str(DATA / name), linkage, mapping, unit, time_column)
    check_times(export, motion.grid)
    result = analyse(linkage, motion, at=export.t)
    return export, result, {m.column.header: m for m in reconcile(result, export, slack)}


@pytest.fixture(scope="module")
def fanuc_export(fanuc):
    mapping = {f"JOINT_{k}": f"{k - 1}-{k}" for k in range(1, 7)}
    return _classify(fanuc, "fanuc_adams_deg.csv", mapping, "deg", "TIME")


@pytest.fixture(scope="module")
def mixed_export(four_bar):
    return _classify(four_bar, "four_bar_mixed_deg.csv", MIXED_MAP)


def test_fanuc_adams_export_is_adams_style(fanuc_export):
    export, result, matches = fanuc_export
    assert {h: m.verdict for h, m in matches.items()} == {f"JOINT_{k}": "adams" for k in range(1, 7)}
    # pairs 0-1 (on the base) and 5-6 (Ω_5 ∥ s_6: the end-effector only translates) have
    # E = 0, so |α#| = |α| there; the middle joints' |α#| is told apart from |α| by 6 digits
    assert set(matches["JOINT_1"].matches) == {"adams", "magnitude"}
    assert set(matches["JOINT_6"].matches) == {"adams", "magnitude"}
    for k in range(2, 6):
        assert matches[f"JOINT_{k}"].matches == ("adams",)


def test_tolerance_is_half_a_unit_of_the_last_digit(fanuc_export, mixed_export):
    """Values rounded to d digits are within half a unit of the last digit, and over a hundred
    instants the largest rounding comes close to it: a digit count off by one would give 5 or
    0.05 here."""
    for export, _, matches in (fanuc_export, mixed_export):
        for match in matches.values():
            if match.verdict != "none":
                assert 0.4 < match.in_digits <= 0.5 + 1e-6, (match.column.header, match.in_digits)
    export, _, _ = fanuc_export
    assert np.all(export.columns[0].digits == 6)


def test_four_bar_relative_export_is_relative(four_bar):
    _, _, matches = _classify(four_bar, "four_bar_relative_rad.csv")
    assert {h: m.verdict for h, m in matches.items()} == {p: "relative" for p in
                                                         ("4-1", "1-2", "2-3", "3-4")}
    # the input pair turns at constant speed: α = 0, so every candidate coincides there
    assert set(matches["3-4"].matches) == {"relative", "reversed", "adams", "magnitude"}
    # 4-1 is on the fixed link (|α#| = |α|) but α changes sign, so only the signed one matches
    assert matches["4-1"].matches == ("relative",)


def test_mixed_export_every_kind(mixed_export):
    _, _, matches = mixed_export
    assert {h: m.verdict for h, m in matches.items()} == {
        "J12_mag": "adams", "J23_relative": "relative", "J23_reversed": "reversed",
        "J12_abs": "magnitude", "J41": "adams", "J12_drift": "none"}
    assert set(matches["J41"].matches) == {"adams", "magnitude"}
    drift = matches["J12_drift"]
    assert drift.nearest == "relative"
    # 0.1 % of |α| ≈ 1150 deg/s² is ~1 deg/s²: hundreds of units of a 6-digit last place
    assert drift.in_digits > 100
    assert math.isclose(drift.error, 1e-3 * np.max(np.abs(drift.column.values)), rel_tol=0.05)


def test_slack_widens_the_tolerance(four_bar):
    _, _, matches = _classify(four_bar, "four_bar_mixed_deg.csv", MIXED_MAP, slack=2000)
    assert matches["J12_drift"].verdict == "relative"


def test_cli_fanuc(fanuc):
    result = CliRunner().invoke(main, ["reconcile", "fanuc", str(DATA / "fanuc_adams_deg.csv")]
                                + FANUC_ARGS)
    assert result.exit_code == 0, result.output
    out = " ".join(result.stdout.split())
    assert "tolerance: every value within (0.5 + 0.5) units of its last printed digit" in out
    assert ("JOINT_2 is the Adams-style |α#| of 1-2 (derivative in ground), not the relative "
            "joint acceleration") in out
    assert "JOINT_1 is the Adams-style |α#| of 0-1, which equals |α| for this pair" in out
    assert "relative joint accelerations α to use (d/dt in the parent link):" in out
    assert out.count("[deg/s^2]") == 6


def test_cli_csv_prints_the_relative_values(four_bar):
    args = ["reconcile", "four-bar", str(DATA / "four_bar_mixed_deg.csv"), "--format", "csv"]
    for header, pair in MIXED_MAP.items():
        args += ["--column", f"{pair}={header}"]
    result = CliRunner().invoke(main, args)
    # J12_drift (0.1 % off) matches nothing: exit 1, said on stderr, the CSV still written
    assert result.exit_code == 1, result.output
    assert result.stderr == ("kinacc: reconcile: J12_drift matches none of kinacc's quantities "
                             "to the digits printed\n")
    rows = list(csv.reader(io.StringIO(result.stdout)))
    assert rows[0] == ["Time", "1-2 [deg/s^2]", "2-3 [deg/s^2]", "4-1 [deg/s^2]"]
    t = np.array([float(r[0]) for r in rows[1:]])
    values = np.array([[float(x) for x in r[1:]] for r in rows[1:]])
    linkage, motion = four_bar
    direct = analyse(linkage, motion, at=t)
    expected = np.degrees(direct.qdd[:, [linkage.pair_index(p) for p in ("1-2", "2-3", "4-1")]])
    np.testing.assert_allclose(values, expected, rtol=1e-13, atol=1e-12)


def test_relative_values_match_the_reference(four_bar, tmp_path):
    """At t = 0.35 s the printed relative values are examples.md's (an independent source)."""
    path = tmp_path / "one.csv"
    path.write_text("t,1-2,2-3\n0.35,8.97345,42.77995\n")
    result = CliRunner().invoke(main, ["reconcile", "four-bar", str(path), "--format", "csv"])
    assert result.exit_code == 0, result.output
    row = list(csv.reader(io.StringIO(result.stdout)))[1]
    assert float(row[1]) == pytest.approx(-3.48177953, rel=1e-6)
    assert float(row[2]) == pytest.approx(-32.52035964, rel=1e-6)
    table = CliRunner().invoke(main, ["reconcile", "four-bar", str(path)]).stdout
    assert "1-2 is the Adams-style |α#| of 1-2" in " ".join(table.split())


def test_exports_are_those_the_script_writes():
    """Regenerating the exports gives the committed files, value for value to one unit of the
    last printed digit (a value at a rounding boundary may round either way on another
    machine)."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("make_exports", DATA / "make_exports.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    for name, make in module.EXPORTS.items():
        fresh = list(csv.reader(io.StringIO(make())))
        kept = list(csv.reader(io.StringIO((DATA / name).read_text())))
        assert fresh[0] == kept[0] and len(fresh) == len(kept), name
        for a_row, b_row in zip(fresh[1:], kept[1:]):
            for a, b in zip(a_row, b_row):
                assert abs(float(a) - float(b)) <= 1.0001 * last_digit(b)[0], (name, a, b)


@pytest.mark.parametrize("text, unit, digits", [
    ("0.0305086", 1e-7, 6), ("3.05086E-02", 1e-7, 6), ("-3.05086e-02", 1e-7, 6),
    ("148", 1.0, 3), ("1.5e3", 100.0, 2), ("0", 1.0, 0), ("0.00000E+00", 1e-5, 0),
    ("1153.9", 0.1, 5), (".5", 0.1, 1), ("2.", 1.0, 1), ("1.23D-02", 1e-4, 3), ("+7", 1.0, 1),
])
def test_last_digit(text, unit, digits):
    place, count = last_digit(text)
    assert place == pytest.approx(unit, rel=1e-12) and count == digits


# --------------------------------------------------------------------------- malformed
GOOD = "t,1-2,2-3\n0.1,1.5,2.5\n0.2,1.6,2.6\n"


@pytest.mark.parametrize("text, args, fragments", [
    ("", [], [":", "the file is empty"]),
    ("# only a comment\n\n", [], ["the file is empty"]),
    ("0.1,1.5,2.5\n0.2,1.6,2.6\n", [], [".csv:1:", "no header line", "time,4-1,1-2,2-3,3-4"]),
    ("t,1-2,2-3\n", [], [".csv:1:", "no data lines"]),
    ("t,1-2,2-3\n0.1,1.5,2.5\n0.2,abc,2.6\n", [], [".csv:3:", "column 2 '1-2': 'abc' is not a number"]),
    ("t,1-2,2-3\n0.1,1.5,2.5\n0.2,,2.6\n", [], [".csv:3:", "column 2 '1-2' is empty"]),
    ("t,1-2,2-3\n0.1,1.5,nan\n", [], [".csv:2:", "column 3 '2-3': 'nan' is not a number"]),
    ("t,1-2,2-3\n0.1,1.5,2.5\n0.2,1.6\n", [], [".csv:3:", "this line has 2 cells, the header has 3"]),
    ("t,1-2,2-3\n0.1,1.5,2.5,7\n", [], [".csv:2:", "this line has 4 cells, the header has 3"]),
    ("t,JOINT_9\n0.1,1.5\n", [], [".csv:1:", "no column to compare", "'JOINT_9'",
                                 "--column PAIR=HEADER"]),
    ("t,1-2,1-2\n0.1,1.5,2.5\n", [], [".csv:1:", "column 3 '1-2' repeats column 2"]),
    ("x,1-2\n0.1,1.5\n", [], [".csv:1:", "no time column", "--time NAME"]),
    ("t,1-2,2-3\n0.1,1.5,2.5\n1.5,1.6,2.6\n", [], [".csv:3:", "column 't': t = 1.5 s is outside "
                                                   "the motion's time range [0, 1] s"]),
    ("t,1-2 [rpm/s],2-3\n0.1,1.5,2.5\n", [], [".csv:1:", "unknown unit 'rpm/s'"]),
    ("t,1-2 [deg/s^2],2-3\n0.1,1.5,2.5\n", ["--unit", "rad"], [".csv:1:", "says deg/s² but --unit is rad"]),
    ("t [min],1-2\n0.1,1.5\n", [], [".csv:1:", "unknown unit 'min'"]),
    (GOOD, ["--column", "9-9=1-2"], ["--column 9-9=1-2: no pair named '9-9'"]),
    (GOOD, ["--column", "1-2=JOINT_2"], [".csv:1:", "no column named 'JOINT_2'"]),
    (GOOD, ["--time", "TIME"], [".csv:1:", "--time TIME: no column named 'TIME'"]),
    ('t,1-2\n0.1,"1.5\n', [], [".csv:", "not a readable CSV table"]),
])
def test_malformed_exports_are_clean_input_errors(tmp_path, text, args, fragments):
    path = tmp_path / "export.csv"
    path.write_text(text, encoding="utf-8")
    result = CliRunner().invoke(main, ["reconcile", "four-bar", str(path)] + args)
    assert result.exit_code == 2, result.output
    assert result.stdout == ""
    message = result.stderr
    assert message.startswith(f"kinacc: error: {path}") or message.startswith("kinacc: error: --")
    assert message.count("\n") == 1 and "Traceback" not in message
    for fragment in fragments:
        assert fragment in message, message


def test_missing_binary_and_bad_option(tmp_path):
    runner = CliRunner()
    result = runner.invoke(main, ["reconcile", "four-bar", str(tmp_path / "none.csv")])
    assert result.exit_code == 2 and "none.csv: no such file" in result.stderr
    binary = tmp_path / "b.csv"
    binary.write_bytes(b"t,1-2\n\0\0\n")
    result = runner.invoke(main, ["reconcile", "four-bar", str(binary)])
    assert result.exit_code == 2 and "b.csv: is a binary file" in result.stderr
    good = tmp_path / "g.csv"
    good.write_text(GOOD)
    result = runner.invoke(main, ["reconcile", "four-bar", str(good), "--column", "1-2"])
    assert result.exit_code == 2 and "expected PAIR=HEADER" in result.stderr


def test_delimiters_comments_and_header_units(four_bar, tmp_path):
    """Semicolons or tabs, '#' comments, a BOM, bracketed units and a trailing delimiter."""
    linkage, motion = four_bar
    body = "\ufeff# exported by a multibody program\nTime (s);1-2 [deg/s^2];\n0.35;514.141;\n"
    path = tmp_path / "semi.csv"
    path.write_text(body, encoding="utf-8")
    export = read_export(str(path), linkage)
    assert export.time_header == "Time" and export.columns[0].unit == "deg"
    assert export.columns[0].values[0] == pytest.approx(math.radians(514.141), rel=1e-15)
    assert export.lines.tolist() == [3]
    tab = tmp_path / "tab.csv"
    tab.write_text("t\t1-2\n0.35\t8.97345\n")
    result = analyse(linkage, motion, at=[0.35])
    (match,) = reconcile(result, read_export(str(tab), linkage))
    assert match.verdict == "adams"


def test_published_adams_values_are_adams_style(fanuc, tmp_path):
    """examples.md's published Adams defaults at t = 3.6 s (an independent source, printed to
    4 decimals of 10⁻³ rad/s²) are within 1.2 units of their last digit of |α#|: --slack 1
    matches every column to |α#|, the default slack leaves the two farthest unmatched."""
    path = tmp_path / "published.csv"
    path.write_text("t,0-1,1-2,2-3,3-4,4-5,5-6\n"
                    "3.6,30.5085e-3,148.1446e-3,232.8890e-3,32.9827e-3,24.8914e-3,74.3033e-3\n")
    linkage, motion = fanuc
    export = read_export(str(path), linkage)
    result = analyse(linkage, motion, at=export.t)
    assert [m.verdict for m in reconcile(result, export, slack=1.0)] == ["adams"] * 6
    default = {m.column.header: m for m in reconcile(result, export)}
    assert {h for h, m in default.items() if m.verdict == "none"} == {"1-2", "2-3"}
    assert all(m.nearest == "adams" and m.in_digits < 1.2 for m in default.values())
