"""Streamed summaries (issue 14): what is gathered piece by piece equals what the whole Result
gives, number for number — the compare summary, solve's ranges and peaks, check's grid
statistics — and the figures' decimated history keeps every extremum exactly.

Pieces of 7 samples (``analyse_chunks(..., chunk=7)``) run the same arithmetic on the same
inputs as one piece (tests/test_limits.py), so equality is asked to the last bit."""

from __future__ import annotations

import numpy as np
import pytest

from kinacc.analysis import analyse, analyse_chunks, concatenate, load, problem_for
from kinacc.derive import verdict
from kinacc.derive.peaks import RunningPeaks, peaks
from kinacc.report import history
from kinacc.verify import check

LINKAGES = ["fanuc", "four-bar", "planar-four-bar", "slider-crank", "bennett"]


@pytest.fixture(scope="module", params=LINKAGES)
def pieces(request):
    linkage, motion = load(request.param)
    return list(analyse_chunks(linkage, motion, intervals=60, chunk=7))


def assert_same(a, b):
    """Two records of arrays and numbers equal to the bit (NaN equal to NaN)."""
    for name in a.__dataclass_fields__:
        x, y = getattr(a, name), getattr(b, name)
        np.testing.assert_array_equal(np.asarray(x), np.asarray(y), err_msg=name)


def test_the_streamed_compare_summary_is_the_tables(pieces):
    whole = concatenate(pieces)
    running = verdict.RunningSummary()
    for piece in pieces:
        running.add(verdict.compare(piece))
    streamed = running.summary()
    reference = verdict.summarise(verdict.compare(whole))
    assert_same(streamed, reference)
    assert (streamed.start, streamed.stop, streamed.samples) == (whole.t[0], whole.t[-1], 61)


def test_the_summary_is_what_its_definition_says(pieces):
    """Independently of RunningSummary: the largest gap, its first instant, the share."""
    whole = concatenate(pieces)
    comparison = verdict.compare(whole)
    summary = verdict.summarise(comparison)
    gap = np.where(comparison.significant, np.abs(comparison.adams - np.abs(comparison.relative)),
                   0.0)
    for j in range(gap.shape[1]):
        assert summary.largest[j] == gap[:, j].max()
        if gap[:, j].max() > 0:
            assert summary.at[j] == whole.t[np.flatnonzero(gap[:, j] == gap[:, j].max())[0]]
        above = comparison.significant[:, j] & (gap[:, j] > 0.01 * np.abs(comparison.relative[:, j]))
        assert summary.share[j] == above.sum() / len(whole.t)


def test_ties_keep_the_first_instant():
    """A largest gap met again in a later piece keeps the earlier instant, as argmax does."""
    linkage, motion = load("fanuc")
    first = analyse(linkage, motion, at=[1.0, 2.0])
    comparison = verdict.compare(first)
    running = verdict.RunningSummary()
    running.add(comparison)
    running.add(comparison)  # the same values again, "later"
    np.testing.assert_array_equal(running.summary().at, verdict.summarise(comparison).at)


def test_the_streamed_peaks_are_the_whole_motions(pieces):
    whole = concatenate(pieces)
    running = RunningPeaks()
    for piece in pieces:
        running.add(piece)
    streamed = running.peaks()
    assert_same(streamed, peaks(whole))
    np.testing.assert_array_equal(streamed.low, whole.q.min(axis=0))
    np.testing.assert_array_equal(streamed.high, whole.q.max(axis=0))
    k = np.argmax(np.abs(whole.qdd), axis=0)
    np.testing.assert_array_equal(streamed.acceleration, np.abs(whole.qdd).max(axis=0))
    np.testing.assert_array_equal(streamed.acceleration_at, whole.t[k])
    k = np.argmax(np.abs(whole.qd), axis=0)
    np.testing.assert_array_equal(streamed.speed_at, whole.t[k])


@pytest.mark.parametrize("name", ["fanuc", "four-bar", "slider-crank"])
def test_check_in_pieces_is_check_of_the_whole_grid(name):
    """verify() in pieces of 7 against the checks computed from the whole Result by the
    functions that define them (time_scale, plan, residual_check, identity_checks)."""
    linkage, motion = load(name)
    streamed = check.verify(linkage, motion, intervals=50, samples=12, chunk=7)
    whole = analyse(linkage, motion, intervals=50)
    steps, centers = check.plan(whole, motion, 12)
    assert streamed.steps == steps
    assert streamed.steps.time_scale == check.time_scale(whole, problem_for(linkage, motion).column_weights())
    identities = check.identity_checks(whole)
    assert list(streamed.checks[-3:]) == identities
    at = (centers[:, None] + steps.h * check.OFFSETS[None, :]).ravel()
    stencil = analyse(linkage, motion, at=at, intervals=50)
    assert streamed.checks[0] == check.residual_check(whole, stencil)
    assert streamed == check.verify(linkage, motion, intervals=50, samples=12)


def test_the_decimated_history_keeps_every_extremum(monkeypatch):
    """With 40 runs over 3,001 samples, each drawn quantity's least and largest value of every
    run is kept at its own instant: the global extrema, and the largest gap where the summary
    says it is."""
    monkeypatch.setattr(history, "KEEP_ALL", 100)
    monkeypatch.setattr(history, "BUCKETS", 40)
    linkage, motion = load("fanuc")
    pieces = list(analyse_chunks(linkage, motion, intervals=3000, chunk=700))
    whole = concatenate(pieces)
    kept = history.History(len(whole.t), components=True)
    running = verdict.RunningSummary()
    for piece in pieces:
        comparison = verdict.compare(piece)
        kept.add(piece, comparison)
        running.add(comparison)
    small = kept.result()
    assert len(small.t) < len(whole.t) / 4
    rows = np.searchsorted(whole.t, small.t)
    np.testing.assert_array_equal(whole.t[rows], small.t)
    full = history.drawn(whole, verdict.compare(whole), components=True)
    part = history.drawn(small, verdict.compare(small), components=True)
    np.testing.assert_array_equal(full[rows], part)          # the same samples, the same values
    bucket = np.arange(len(whole.t)) * 40 // len(whole.t)
    for b in range(40):
        run = full[bucket == b]
        mine = part[bucket[rows] == b]
        np.testing.assert_array_equal(mine.max(axis=0), run.max(axis=0))
        np.testing.assert_array_equal(mine.min(axis=0), run.min(axis=0))
    summary = running.summary()
    for j, at in enumerate(summary.at):
        if np.isfinite(at):
            assert at in small.t


def test_a_short_history_is_kept_whole(four_bar):
    pieces = list(analyse_chunks(*four_bar, intervals=30, chunk=7))
    kept = history.History(31)
    for piece in pieces:
        kept.add(piece)
    np.testing.assert_array_equal(kept.result().q, concatenate(pieces).q)
