"""Parallel mechanisms' inverse task leg by leg (kinacc.solve.decompose): the same solution
as the whole linkage's equations, which the legs' pose equations rearrange."""

from __future__ import annotations

import numpy as np
import pytest

import kinacc
from kinacc.analysis import analyse, problem_for
from kinacc.solve import decompose


@pytest.mark.parametrize("name, legs", [("stewart-gough", 6), ("planar-3rpr", 3)])
def test_legs_are_found(name, legs, monkeypatch):
    monkeypatch.setattr(decompose, "SPLIT_ABOVE", 0)      # (the 3-RPR is not split: too small)
    linkage, motion = kinacc.load(name)
    found = decompose.independent_legs(problem_for(linkage, motion))
    assert len(found) == legs
    assert sorted(i for leg in found for i in leg.pairs) == list(range(len(linkage.pairs)))
    for leg in found:    # each a serial arm from the fixed link to the platform, square
        assert not leg.problem.linkage.is_closed
        assert leg.problem.linkage.end_effector == linkage.end_effector
        assert len(leg.problem.unknown) == {"stewart-gough": 6, "planar-3rpr": 3}[name]


@pytest.mark.parametrize("name", ["stewart-gough", "planar-3rpr"])
def test_leg_by_leg_equals_the_whole_linkage(name, monkeypatch):
    """Positions to 1e-9 (weighted: rad and length scales), rates and accelerations to 1e-8
    relative, against the analysis of the whole linkage's loops and task at once."""
    monkeypatch.setattr(decompose, "SPLIT_ABOVE", 0)
    linkage, motion = kinacc.load(name)
    split = analyse(linkage, motion, intervals=90)
    monkeypatch.setattr(decompose, "independent_legs", lambda problem: None)
    whole = analyse(linkage, motion, intervals=90)
    weights = problem_for(linkage, motion).column_weights()
    assert np.max(np.abs(split.q - whole.q) / weights) < 1e-9
    for a, b in ((split.qd, whole.qd), (split.qdd, whole.qdd), (split.adams, whole.adams)):
        assert np.max(np.abs(a - b)) <= 1e-8 * np.max(np.abs(b))
    assert np.max(split.residual) < 1e-11


def test_a_partial_task_is_not_split():
    """With only the platform's position prescribed its orientation is the legs' together."""
    from kinacc import analysis
    from kinacc.input.source import parse_document
    from tests.test_tasks import FIVE_BAR

    linkage, motion = analysis.from_document(parse_document(FIVE_BAR, "five-bar.yaml"))
    assert decompose.independent_legs(problem_for(linkage, motion)) is None


def test_a_wrong_count_in_a_leg_is_said_in_the_whole_linkages_terms(tmp_path):
    """A Stewart–Gough platform with leg 1's slide driven: the task over-determines it; the
    error is the whole linkage's (loops and task), as without the split."""
    from click.testing import CliRunner

    from kinacc.cli import main
    from kinacc.input.catalog import resolve

    with open(resolve("stewart-gough"), encoding="utf-8") as handle:
        text = handle.read()
    text = text.replace(
        "  end_effector:                # the platform frame",
        "  inputs: {leg1: 640}\n  end_effector:                # the platform frame")
    path = tmp_path / "sg.yaml"
    path.write_text(text)
    result = CliRunner().invoke(main, ["solve", str(path)])
    assert result.exit_code == 2, result.output
    assert "the task over-determines the linkage" in result.output
    assert len(result.output.strip().splitlines()) == 1


def test_branches_of_a_parallel_mechanism_are_listed_leg_by_leg():
    """Each U-P-S leg has four inverse solutions at t = 0 (U's two ways to point the leg,
    times the slide's sign): their leg lengths are ±|p + R b_i − a_i|; the whole has 4⁶."""
    import json

    from click.testing import CliRunner

    from kinacc.cli import main
    from tests.test_stewart import leg_closed_form

    result = CliRunner().invoke(main, ["branches", "stewart-gough", "--format", "json"])
    assert result.exit_code == 0, result.output
    listing = json.loads(result.stdout)
    assert listing["solutions"] == [] and listing["assemblies"] == 4096
    length = leg_closed_form(np.array([0.0]))[0][0]
    for k, leg in enumerate(listing["legs"]):
        assert len(leg["solutions"]) == 4 and leg["selected"] is not None
        slide = leg["pairs"].index(f"leg{k + 1}")
        values = sorted(s["positions"][slide] for s in leg["solutions"])
        assert values == pytest.approx([-length[k]] * 2 + [length[k]] * 2, rel=1e-9)
        followed = leg["solutions"][leg["selected"]]["positions"][slide]
        assert followed == pytest.approx(length[k], rel=1e-9)
    result = CliRunner().invoke(main, ["branches", "stewart-gough", "--format", "csv"])
    rows = result.stdout.strip().splitlines()
    assert rows[0].startswith("leg,index,name,selected,condition_number,U1,leg1,S1,")
    assert len(rows) == 1 + 24
