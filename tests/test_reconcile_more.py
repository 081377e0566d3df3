"""reconcile: columns skipped with a note, exit 1 when a compared column matches nothing,
velocity columns, the velocity/acceleration consistency check, the streamed classification
(the same verdicts, errors and relative values in pieces as in one), --branch/-o/-q."""

from __future__ import annotations

import csv
import io

import numpy as np
import pytest
from click.testing import CliRunner

from kinacc.analysis import analyse, analyse_chunks, load
from kinacc.cli import main
from kinacc.input.catalog import linkage_dir
from kinacc.verify.reconcile import read_export, reconcile, reconcile_pieces

TIMES = np.linspace(0.013, 0.987, 41)


def _g(x, digits=8):
    return f"{x:.{digits - 1}e}"


def _export(tmp_path, columns, times=TIMES, name="export.csv"):
    """A CSV with a time column and ``columns`` (header → values), 8 significant digits."""
    lines = ["t," + ",".join(columns)]
    for k, t in enumerate(times):
        lines.append(f"{float(t)!r}," + ",".join(_g(v[k]) for v in columns.values()))
    path = tmp_path / name
    path.write_text("\n".join(lines) + "\n")
    return str(path)


@pytest.fixture(scope="module")
def four_bar_at():
    linkage, motion = load("four-bar")
    return linkage, motion, analyse(linkage, motion, at=TIMES)


def _run(*args):
    return CliRunner().invoke(main, ["reconcile", *args], env={"COLUMNS": "100"})


def test_unmapped_columns_are_skipped_with_a_note(tmp_path, four_bar_at):
    linkage, _, result = four_bar_at
    j = linkage.pair_index("1-2")
    path = _export(tmp_path, {"1-2": result.qdd[:, j], "Torque_1": np.ones(len(TIMES)),
                              "JOINT_7": result.qdd[:, j]})
    out = _run("four-bar", path)
    assert out.exit_code == 0, out.output
    text = " ".join(out.stdout.split())
    assert ("skipped columns 3 'Torque_1', 4 'JOINT_7': not a pair's name; compare one with "
            "--column PAIR=HEADER") in text
    assert "1-2 is the relative joint acceleration of 1-2: use it as it is." in text


def test_a_compared_column_that_matches_nothing_exits_1(tmp_path, four_bar_at):
    linkage, _, result = four_bar_at
    j = linkage.pair_index("2-3")
    path = _export(tmp_path, {"2-3": result.qdd[:, j] * 1.001})
    out = _run("four-bar", path)
    assert out.exit_code == 1
    assert "matches none of α, −α, |α|, |α#| of 2-3" in " ".join(out.stdout.split())
    assert out.stderr == ("kinacc: reconcile: 2-3 matches none of kinacc's quantities to the "
                          "digits printed\n")


def test_velocity_columns_are_classified(tmp_path, four_bar_at):
    linkage, _, result = four_bar_at
    w12, w23 = result.qd[:, linkage.pair_index("1-2")], result.qd[:, linkage.pair_index("2-3")]
    path = _export(tmp_path, {"1-2 [rad/s]": w12, "J23 angular velocity": np.abs(w23),
                              "J12_back (deg/sec)": -np.degrees(w12),
                              "1-2 [rad/s^2]": result.qdd[:, linkage.pair_index("1-2")]})
    export = read_export(path, linkage, {"J23 angular velocity": "2-3", "J12_back": "1-2"})
    assert [c.kind for c in export.columns] == ["velocity", "velocity", "velocity",
                                                "acceleration"]
    verdicts = [(m.column.header, m.verdict) for m in reconcile(result, export)]
    assert verdicts == [("1-2", "relative"), ("J23 angular velocity", "magnitude"),
                        ("J12_back", "reversed"), ("1-2", "relative")]
    out = _run("four-bar", path, "--column", "2-3=J23 angular velocity", "--column",
               "1-2=J12_back")
    assert out.exit_code == 0, out.output
    text = " ".join(out.stdout.split())
    assert "J23 angular velocity is |ω| of 2-3 (Adams' default WM): the sign is lost." in text
    assert "J12_back is −ω of 1-2" in text and "deg/s " in out.stdout


def test_zero_velocity_beside_a_varying_acceleration_is_flagged(tmp_path, four_bar_at):
    """The published comparison's post-processor: ω shown as 0 beside a non-constant α."""
    linkage, _, result = four_bar_at
    j = linkage.pair_index("2-3")
    path = _export(tmp_path, {"2-3 [deg/s]": np.zeros(len(TIMES)),
                              "2-3 [deg/s^2]": np.degrees(result.adams_magnitude[:, j])})
    export = read_export(path, linkage)
    outcome = reconcile_pieces([result], export)
    (problem,) = outcome.inconsistencies
    assert problem.pair == "2-3" and problem.varies and problem.nonzero == len(TIMES)
    out = _run("four-bar", path)
    assert out.exit_code == 1
    assert ("2-3: inconsistent export — 2-3 (velocity) is 0 at every row, but 2-3 (acceleration) "
            "varies") in " ".join(out.stdout.split())
    assert "kinacc: reconcile: 2-3: inconsistent export" in out.stderr
    # one row with ω = 0 and α ≠ 0 is a turning point, not a contradiction; nor is a true ω
    single = _export(tmp_path, {"2-3 [deg/s]": [0.0], "2-3 [deg/s^2]": [5.0]}, times=[0.5],
                     name="one.csv")
    assert reconcile_pieces([result], read_export(single, linkage)).inconsistencies == []
    good = _export(tmp_path, {"2-3 [rad/s]": result.qd[:, j], "2-3 [rad/s^2]": result.qdd[:, j]},
                   name="good.csv")
    assert reconcile_pieces([result], read_export(good, linkage)).inconsistencies == []


def test_pieces_give_the_same_verdicts_and_values(tmp_path, four_bar_at):
    """Rows shuffled and repeated, the analysis in pieces of 7 instants: every figure of every
    column and every relative value is the one of a single piece."""
    linkage, motion, result = four_bar_at
    rng = np.random.default_rng(18)
    order = rng.permutation(np.concatenate([np.arange(len(TIMES)), [3, 3, 17]]))
    times = TIMES[order]
    path = _export(tmp_path, {p.name: result.qdd[order, j] * (1 if j % 2 else -1)
                              for j, p in enumerate(linkage.pairs)} |
                   {"2-3 [rad/s]": result.qd[order, linkage.pair_index("2-3")]}, times=times)
    export = read_export(path, linkage)
    whole = reconcile_pieces([analyse(linkage, motion, at=export.t)], export)
    pieces = reconcile_pieces(analyse_chunks(linkage, motion, at=export.t, chunk=7), export)
    for a, b in zip(whole.matches, pieces.matches):
        assert (a.matches, a.verdict, a.nearest, a.t) == (b.matches, b.verdict, b.nearest, b.t)
        assert a.error == pytest.approx(b.error, rel=1e-12, abs=1e-300)
        assert a.in_digits == pytest.approx(b.in_digits, rel=1e-12)
    assert [m.verdict for m in pieces.matches] == ["reversed", "relative", "reversed",
                                                   "relative", "relative"]
    for pair, values in whole.relative.items():
        np.testing.assert_array_equal(values, pieces.relative[pair])
        np.testing.assert_allclose(values, result.qdd[order, linkage.pair_index(pair)],
                                   rtol=1e-13, atol=1e-12)


def test_reconcile_output_branch_and_quiet(tmp_path, four_bar_at):
    linkage, _, result = four_bar_at
    path = _export(tmp_path, {"1-2": result.qdd[:, linkage.pair_index("1-2")]})
    target = tmp_path / "relative.csv"
    out = _run("four-bar", path, "--format", "csv", "-o", str(target), "-q", "--branch", "0")
    assert out.exit_code == 0, out.output
    assert out.stdout == "" and out.stderr == ""
    rows = list(csv.reader(io.StringIO(target.read_text())))
    assert rows[0] == ["t", "1-2 [rad/s^2]"] and len(rows) == len(TIMES) + 1
    np.testing.assert_allclose([float(r[1]) for r in rows[1:]],
                               result.qdd[:, linkage.pair_index("1-2")], rtol=1e-13)
    other = _run("four-bar", path, "--branch", "1")
    assert other.exit_code == 0         # on the mirror assembly the exported α is −α there
    assert "1-2 is −α of 1-2" in " ".join(other.stdout.split())
    same = _run("four-bar", path, "-o", path)
    assert same.exit_code == 2 and "--output is the export itself" in same.stderr


def test_reconcile_output_never_replaces_the_linkage_file(tmp_path):
    """As for solve and compare (kinacc.report.atomic.check_distinct): before, reconcile -o
    onto the linkage file replaced it with the table, exit 0."""
    import shutil

    linkage = tmp_path / "fanuc.yaml"
    shutil.copy(linkage_dir() / "fanuc-200ib.yaml", linkage)
    before = linkage.read_bytes()
    export = tmp_path / "export.csv"
    export.write_text("t,1-2\n3.6,0.1\n")
    result = _run(str(linkage), str(export), "-o", str(linkage))
    assert result.exit_code == 2, result.output
    assert result.stderr.strip() == (f"kinacc: error: {linkage}: --output would overwrite the "
                                     "linkage file; give another file name")
    assert linkage.read_bytes() == before


def test_check_follows_another_branch():
    out = CliRunner().invoke(main, ["check", "four-bar", "--branch", "1", "--samples", "3",
                                    "--intervals", "36", "--format", "json"])
    assert out.exit_code == 0, out.output
    import json

    assert json.loads(out.stdout)["passed"] is True
    bad = CliRunner().invoke(main, ["check", "four-bar", "--branch", "9"])
    assert bad.exit_code != 0 and "Traceback" not in bad.output
