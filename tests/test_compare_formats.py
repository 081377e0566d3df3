"""compare's JSON and CSV carry the comparison (issue 18, item 1): each joint's verdict
(reason code, its text, |E|, |α#| − |α|) and, in JSON, the table's whole-motion summary. The
contract's fields are those of solve, unchanged; solve's output is as before."""

from __future__ import annotations

import csv
import io
import json

import numpy as np
import pytest
from click.testing import CliRunner

import kinacc.analysis
from kinacc.analysis import analyse, load
from kinacc.cli import main
from kinacc.derive import verdict
from kinacc.report import export


def run(*args):
    out = CliRunner().invoke(main, list(args))
    assert out.exit_code == 0, out.output
    return out.stdout


@pytest.fixture(params=["fanuc", "four-bar", "slider-crank"])
def name(request, monkeypatch):
    monkeypatch.setattr(kinacc.analysis, "CHUNK", 9)   # streamed in pieces of 9 samples
    return request.param


def test_json_adds_verdicts_and_summary_and_keeps_every_other_field(name):
    compared = json.loads(run("compare", name, "--format", "json", "--intervals", "40"))
    solved = json.loads(run("solve", name, "--format", "json", "--intervals", "40"))
    summary = compared.pop("summary")
    verdicts = [[joint.pop("verdict") for joint in sample["joints"]]
                for sample in compared["samples"]]
    assert compared == solved                         # the contract's fields, unchanged
    linkage, motion = load(name)
    result = analyse(linkage, motion, intervals=40)
    comparison = verdict.compare(result)
    for k, sample in enumerate(verdicts):
        for j, entry in enumerate(sample):
            code = comparison.reason[k, j]
            assert entry["code"] == verdict.CODE_NAMES[code]
            assert entry["reason"] == verdict.reason_text(code, linkage.pairs[j])
            assert entry["E"] == comparison.perpendicular[k, j]
            expected = comparison.excess[k, j] if comparison.significant[k, j] else 0.0
            assert entry["excess"] == expected
    whole = verdict.summarise(comparison)
    assert summary["samples"] == 41 and summary["t"] == [result.t[0], result.t[-1]]
    assert summary["share_above"] == verdict.DIFFERENCE_SHARE
    for j, pair in enumerate(summary["pairs"]):
        assert pair["name"] == linkage.pairs[j].name
        assert pair["largest"] == whole.largest[j]
        assert pair["at"] == (whole.at[j] if np.isfinite(whole.at[j]) else None)
        assert pair["share"] == whole.share[j]
        assert pair["code"] == verdict.code_name(whole.reason[j])
        assert pair["reason"] == verdict.reason_text(whole.reason[j], linkage.pairs[j])


def test_the_json_summary_is_the_tables(monkeypatch):
    """The numbers of the summary table (FANUC): 1-2 differs most at t = 2.93215 s."""
    document = json.loads(run("compare", "fanuc", "--format", "json"))
    pairs = {p["name"]: p for p in document["summary"]["pairs"]}
    assert pairs["0-1"]["code"] == "fixed_link" and pairs["0-1"]["at"] is None
    assert pairs["5-6"]["reason"] == "agrees: link 6 does not rotate"
    assert f"{pairs['1-2']['at']:.6g}" == "2.93215"
    assert f"{pairs['1-2']['largest'] * 1e3:.8g}" == "16.164693"
    assert f"{pairs['1-2']['share']:.1%}" == "35.2%"
    table = run("compare", "fanuc", "-q")
    assert "16.164693   2.93215        35.2 %" in table


def test_csv_adds_verdict_columns_after_the_contracts(name):
    compared = run("compare", name, "--format", "csv", "--intervals", "40")
    solved = run("solve", name, "--format", "csv", "--intervals", "40")
    rows = list(csv.reader(io.StringIO(compared)))
    assert rows[0] == list(export.CSV_COLUMNS) + ["verdict", "reason"]
    # the first eleven columns are solve's, to the byte
    assert "\n".join(",".join(row[:11]) for row in rows) + "\n" == solved
    linkage, motion = load(name)
    comparison = verdict.compare(analyse(linkage, motion, intervals=40))
    n = len(linkage.pairs)
    for i, row in enumerate(rows[1:]):
        k, j = divmod(i, n)
        assert row[11] == verdict.CODE_NAMES[comparison.reason[k, j]]
        assert row[12] == verdict.reason_text(comparison.reason[k, j], linkage.pairs[j])


def test_solve_json_and_csv_have_no_verdicts():
    assert "verdict" not in run("solve", "four-bar", "--format", "json", "--at", "0.3")
    assert run("solve", "four-bar", "--format", "csv", "--at", "0.3").splitlines()[0] == \
        ",".join(export.CSV_COLUMNS)


def test_compare_at_instants_summarises_those_instants():
    document = json.loads(run("compare", "four-bar", "--format", "json", "--at", "0.1",
                              "--at", "0.35"))
    assert document["summary"]["samples"] == 2
    assert document["summary"]["t"] == [0.1, 0.35]


def test_to_dict_is_the_streamed_document():
    linkage, motion = load("fanuc")
    result = analyse(linkage, motion, at=[0.0, 1.0, 3.6])
    assert json.loads(export.to_json(result, verdicts=True)) == export.to_dict(result, verdicts=True)
