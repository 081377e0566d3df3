"""The whole-motion history a figure draws, gathered piece by piece and decimated.

A figure panel is ~500 pixels wide; a motion of 1,000,000 samples would hold ~2.2 kB of
results per sample (2.2 GB) to draw 2,000 samples per pixel. :class:`History` takes the
consecutive pieces of the analysis (:func:`kinacc.analysis.analyse_chunks`) and keeps, of each
of :data:`BUCKETS` consecutive runs of samples, the first and the last sample and, for every
drawn quantity, the samples of its least and its largest value there (min-max decimation):
each drawn line passes through every sample where a quantity is extreme within its run, so
peaks stay exactly where and as high as they are — in particular the largest |α#| − |α| of
each pair, the instant the comparison figure marks. Motions of at most :data:`KEEP_ALL`
samples are kept whole (the figure is then the same as from the whole Result).
"""

from __future__ import annotations

import numpy as np

from ..analysis import STORED, concatenate
from ..derive import verdict

#: Runs of samples a long history is cut into (≥ 4 per pixel of a ~500-pixel panel).
BUCKETS = 2000
#: Histories of at most this many samples are kept whole (~2.2 kB a sample of a 6-pair arm).
KEEP_ALL = 20_000


def drawn(result, comparison=None, components: bool = False) -> np.ndarray:
    """The quantities the figures draw, one column each, shape (N, columns): q, q̇, q̈ (the
    solve figure; q̈ is also the relative α of the comparison), and with ``comparison`` (the
    comparison figure) |α#|, the gap ``|(|α#| − |α|)|`` the summary takes its largest of, and
    |E|; with ``components`` the axis-frame components of α#
    (:func:`verdict.axis_frame_components`)."""
    columns = [result.q, result.qd, result.qdd]
    if comparison is not None:
        gap = np.where(comparison.significant, np.abs(comparison.excess), 0.0)
        columns += [comparison.adams, gap, comparison.perpendicular]
    if components:
        columns.append(verdict.axis_frame_components(result).reshape(len(result.t), -1))
    return np.concatenate(columns, axis=1)


class History:
    """The decimated whole-motion history (module docstring).

    Parameters
    ----------
    total : int
        Number of samples the pieces hold in all.
    components : bool
        Also keep the extrema of the axis-frame components (``--plot-components``).
    """

    def __init__(self, total: int, components: bool = False):
        self.total = total
        self.components = components
        self.done = 0
        self.kept = []

    def add(self, piece, comparison=None) -> None:
        """Take the next piece; ``comparison`` (:func:`verdict.compare` of it) for the
        comparison figures."""
        N = len(piece.t)
        if self.total <= KEEP_ALL:
            self.kept.append(piece)
        else:
            index = np.arange(self.done, self.done + N)
            bucket = index * BUCKETS // self.total
            cuts = np.flatnonzero(np.diff(bucket)) + 1
            values = drawn(piece, comparison, self.components)
            keep = []
            for start, stop in zip(np.r_[0, cuts], np.r_[cuts, N]):
                run = values[start:stop]
                keep += [start, stop - 1]
                keep += (start + np.argmin(run, axis=0)).tolist()
                keep += (start + np.argmax(run, axis=0)).tolist()
            rows = np.unique(keep)
            self.kept.append(_rows(piece, rows))
        self.done += N

    def result(self):
        """One Result of the kept samples, in order."""
        return concatenate(self.kept)


def _rows(result, rows):
    """``result`` at the samples ``rows`` only."""
    from dataclasses import replace

    return replace(result, **{name: getattr(result, name)[rows] for name in STORED})
