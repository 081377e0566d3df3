"""``kinacc sweep``: the peaks per variant against the closed form, failed variants as rows, the
same rows serially, in local processes and through a Dask LocalCluster, and the --vary errors.
"""

from __future__ import annotations

import csv
import io
import json
import math

import numpy as np
import pytest

from kinacc.derive.sweep import Study, run
from kinacc.input.catalog import example
from kinacc.input.variants import Vary, variants
from tests.test_closed import _cli, _error, textbook_four_bar


def _rocker(a, d=100.0, intervals=360):
    """Closed-form α4 of the four-bar (crank a, ground d) at the grid instants, O2 = 360 t deg."""
    t = np.linspace(0.0, 1.0, intervals + 1)
    *_, alpha4 = textbook_four_bar(2 * np.pi * t, np.full_like(t, 2 * np.pi), np.zeros_like(t),
                                   dims=(a, 120.0, 80.0, d))
    return t, alpha4


def test_peak_rocker_acceleration_per_crank_agrees_with_the_closed_form():
    """``sweep planar-four-bar --vary crank=30:50:5 --format csv``: per crank length the peak
    |α| of O4 (the rocker) and its instant are the closed form's over the same grid (1e-9)."""
    result = _cli("sweep", "planar-four-bar", "--vary", "crank=30:50:5", "--format", "csv",
                  "--workers", "1")
    assert result.exit_code == 0, result.stderr
    rows = list(csv.DictReader(io.StringIO(result.stdout)))
    assert [float(r["crank"]) for r in rows] == [30.0, 35.0, 40.0, 45.0, 50.0]
    for row in rows:
        assert row["status"] == "ok" and row["message"] == ""
        t, alpha4 = _rocker(float(row["crank"]))
        k = int(np.argmax(np.abs(alpha4)))
        assert math.isclose(float(row["O4.peak_acceleration"]), abs(alpha4[k]), rel_tol=1e-9)
        assert float(row["O4.peak_acceleration_t"]) == pytest.approx(t[k], abs=1e-12)
        # a planar linkage: the Adams-style value is the relative one (E = 0)
        assert abs(float(row["O4.peak_difference"])) < 1e-9
    # the figure: 150.1 rad/s² at a 50 mm crank (110.6 on the sed-edited file)
    assert float(rows[-1]["O4.peak_acceleration"]) == pytest.approx(150.05, abs=0.01)


def test_a_variant_that_cannot_assemble_is_a_row_with_its_instant():
    """ground = 180 (with crank 40, coupler 120, rocker 80): |AO4| exceeds 200 mm once
    cos θ2 < (40² + 180² − 200²)/(2·40·180); the row says so within a grid step of that
    instant, and the variants after it run."""
    result = _cli("sweep", "planar-four-bar", "--vary", "ground=100,180,110", "--format", "json",
                  "--workers", "1", "--intervals", "90")
    assert result.exit_code == 0, result.stderr
    document = json.loads(result.stdout)
    rows = document["variants"]
    assert [r["parameters"] for r in rows] == [{"ground": 100.0}, {"ground": 180.0},
                                               {"ground": 110.0}]
    assert [r["status"] for r in rows][0::2] == ["ok", "ok"]
    failed = rows[1]
    limit = math.acos((40**2 + 180**2 - 200**2) / (2 * 40 * 180)) / (2 * math.pi)
    assert failed["status"] == f"cannot assemble at t = {failed['t']:.6g} s"
    assert abs(failed["t"] - limit) <= 1 / 90
    assert "cannot follow the branch" in failed["message"] and failed["pairs"] == []
    assert [p["name"] for p in rows[2]["pairs"]] == ["O2", "A", "B", "O4"]
    for key in ("peak_acceleration", "peak_acceleration_t", "peak_difference",
                "peak_difference_t"):
        assert isinstance(rows[2]["pairs"][3][key], float)


def test_invalid_variant_is_a_row():
    """crank = 70: the drawing at θ2 = 0 has no B (beyond > rocker): an 'invalid' row naming
    the derived parameter; the next variant runs."""
    result = _cli("sweep", "planar-four-bar", "--vary", "crank=70,40", "--format", "csv",
                  "--workers", "1", "--intervals", "12")
    rows = list(csv.DictReader(io.StringIO(result.stdout)))
    assert rows[0]["status"] == "invalid"
    assert "key 'parameters.height': sqrt of a negative number" in rows[0]["message"]
    assert rows[1]["status"] == "ok"


def _study(**options):
    path = example("planar-four-bar")
    return Study(file=path, text=open(path, encoding="utf-8").read(), intervals=24, **options)


GRID = [{"crank": c, "ground": g} for c in (30.0, 40.0, 50.0) for g in (100.0, 180.0)]


def test_local_processes_give_the_serial_rows():
    study = _study(velocity=True, points=("Ocoupler+[60,10,0]",))
    serial = run(study, GRID, workers=1)
    assert run(study, GRID, workers=2) == serial
    assert [r["status"] == "ok" for r in serial] == [True, False] * 3
    assert serial[0]["points"][0]["name"] == "Ocoupler+[60,10,0]"
    assert serial[0]["pairs"][0]["peak_velocity"] == pytest.approx(2 * math.pi, rel=1e-12)


def test_dask_local_cluster_gives_the_serial_rows():
    distributed = pytest.importorskip("distributed")
    study = _study()
    serial = run(study, GRID, workers=1)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            assert run(study, GRID, dask=client) == serial
        # and by address, as --dask gives it
        result = _cli("sweep", "planar-four-bar", "--vary", "crank=30,40,50", "--vary",
                      "ground=100,180", "--intervals", "24", "--format", "json",
                      "--dask", cluster.scheduler_address)
    assert result.exit_code == 0, result.stderr
    rows = json.loads(result.stdout)["variants"]
    assert [r["parameters"] for r in rows] == GRID
    assert [r["pairs"] for r in rows] == [r["pairs"] for r in serial]


def test_dask_unreachable_is_one_line(monkeypatch):
    pytest.importorskip("distributed")
    monkeypatch.setattr("kinacc.derive.sweep.DASK_TIMEOUT", 1)
    line = _error(["sweep", "planar-four-bar", "--vary", "crank=30,40", "--dask",
                   "tcp://127.0.0.1:9"])
    assert "--dask tcp://127.0.0.1:9: cannot reach a Dask scheduler there" in line


# --------------------------------------------------------------------------- variants
def test_grid_values_read_as_typed():
    assert variants([Vary("x", (0.0, 1.0)), Vary("y", (5.0, 6.0, 7.0))]) == [
        {"x": 0.0, "y": 5.0}, {"x": 0.0, "y": 6.0}, {"x": 0.0, "y": 7.0},
        {"x": 1.0, "y": 5.0}, {"x": 1.0, "y": 6.0}, {"x": 1.0, "y": 7.0}]
    from kinacc.input.loader import file_parameters
    from kinacc.input.source import read_document
    from kinacc.input.variants import parse_vary

    units, parameters = file_parameters(read_document(example("planar-four-bar")))
    assert parse_vary("crank=0:1:0.1", parameters, units).values == tuple(
        float(f"0.{k}") if k < 10 else 1.0 for k in range(11))
    assert parse_vary("crank=3cm:5cm:5mm", parameters, units).values == (
        30.0, 35.0, 40.0, 45.0, 50.0)
    assert parse_vary("coupler=110,120 mm,13cm", parameters, units).values == (110.0, 120.0, 130.0)


def test_samples_are_seeded_and_in_range():
    ranges = [Vary("crank", (), 38.0, 42.0), Vary("coupler", (110.0, 120.0, 130.0))]
    first = variants(ranges, samples=200, seed=7)
    assert first == variants(ranges, samples=200, seed=7)
    assert first != variants(ranges, samples=200, seed=8)
    crank = np.array([v["crank"] for v in first])
    assert crank.min() >= 38.0 and crank.max() <= 42.0 and np.ptp(crank) > 3.5
    assert {v["coupler"] for v in first} == {110.0, 120.0, 130.0}
    result = _cli("sweep", "planar-four-bar", "--vary", "crank=38:42", "--samples", "3",
                  "--seed", "7", "--intervals", "12", "--workers", "1", "--format", "json")
    rows = json.loads(result.stdout)["variants"]
    assert [r["parameters"]["crank"] for r in rows] == [
        v["crank"] for v in variants(ranges[:1], samples=3, seed=7)]


@pytest.mark.parametrize("args, message", [
    (["--vary", "crnk=30:50:5"], ("--vary crnk=30:50:5: the file has no parameter 'crnk' "
                                 "(did you mean 'crank'?)")),
    (["--vary", "crank=30deg:50:5"], ("--vary crank=30deg:50:5: 'crank' is a length; 'deg' is a "
                                     "unit of angle")),
    (["--vary", "crank=30ft:50:5"], "unknown unit 'ft' (units of length: mm, cm, m, in)"),
    (["--vary", "crank=50:30:5"], ("--vary crank=50:30:5: the range is empty (HIGH 30 is below "
                                  "LOW 50)")),
    (["--vary", "crank=30:50:0"], "the range is empty (the step must be above 0; got 0)"),
    (["--vary", "crank=30:50"], ("--vary crank=30:50 has no step: give LOW:HIGH:STEP, or draw "
                                "from the range with --samples N")),
    (["--vary", "crank=30,,50"], "--vary crank=30,,50: an empty value in the list"),
    (["--vary", "crank"], "--vary crank: expected NAME=LOW:HIGH:STEP or NAME=V1,V2,…"),
    (["--vary", "reach=1:2:1"], "'reach' is derived (reach: ground - crank); vary crank, ground"),
    (["--vary", "crank=30,40", "--vary", "crank=1,2"], "--vary crank is given 2 times"),
    (["--vary", "crank=30,40", "--set", "crank=3"], "--vary crank and --set crank: give one"),
    (["--vary", "crank=30,40", "--set", "rocker=3deg"], "'rocker' is a length"),
    (["--vary", "crank=30,40", "--metric", "speed"], "--metric speed: expected 'velocity'"),
    (["--vary", "crank=30,40", "--metric", "point=O9"], "--points O9: not a point of"),
    ([], "sweep needs at least one --vary NAME=SPEC"),
])
def test_bad_vary_is_one_line_and_status_2(args, message):
    line = _error(["sweep", "planar-four-bar", *args])
    assert message in line, line


def test_sweep_table_lists_every_variant():
    result = _cli("sweep", "planar-four-bar", "--vary", "crank=40,50", "--intervals", "36",
                  "--workers", "1")
    assert result.exit_code == 0, result.stderr
    assert "planar four-bar — 2 variants: peak |α|" in result.stdout
    assert "largest |α#| − |α|" in result.stdout
    lines = [line for line in result.stdout.splitlines() if line.lstrip().startswith(("40", "50"))]
    assert len(lines) == 4 and all(" ok " in line for line in lines)


@pytest.mark.parametrize("workers", [1, 2])
def test_progress_counts_the_variants_to_the_total(workers):
    """The progress callback (a bar on a terminal) goes from 0 to the number of variants."""
    calls = []
    run(_study(), GRID, workers=workers, progress=lambda done, total: calls.append((done, total)))
    assert calls[0] == (0, len(GRID)) and calls[-1] == (len(GRID), len(GRID))
    assert [done for done, _ in calls] == sorted(done for done, _ in calls)


def test_point_metric_is_the_closed_form():
    """A point of the crank 40 mm from O2 (the pin A of the 40 mm crank), which turns at a
    constant ω = 2π rad/s: |a| = ω² · 40 mm at every instant, whatever the crank's length
    (1e-9 relative); the crank's peak velocity is ω."""
    result = _cli("sweep", "planar-four-bar", "--vary", "crank=40,50", "--intervals", "12",
                  "--workers", "1", "--format", "json", "--metric", "point=Ocrank+[40,0,0]",
                  "--metric", "velocity")
    assert result.exit_code == 0, result.stderr
    rows = json.loads(result.stdout)["variants"]
    omega = 2 * math.pi
    assert len(rows) == 2
    for row in rows:
        (point,) = row["points"]
        assert point["name"] == "Ocrank+[40,0,0]"
        assert math.isclose(point["peak_acceleration"], omega**2 * 40.0, rel_tol=1e-9)
        assert math.isclose(row["pairs"][0]["peak_velocity"], omega, rel_tol=1e-12)
