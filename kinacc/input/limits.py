"""Documented ceilings on what one run may ask for (a tiny module: the CLI imports it early).

Memory per sample is ~1 kB while streaming (``analysis.CHUNK`` samples at a time), so the
ceiling on grid intervals bounds run time rather than memory.
"""

from __future__ import annotations

from ..core.errors import InputError

#: Largest number of time intervals of a motion grid (file or ``--intervals``).
MAX_INTERVALS = 1_000_000


#: Largest number of pairs of a linkage. The shipped ones have up to 8; a 200-pair serial
#: chain takes ~2 s and 60 MB for 100 intervals, and the work grows faster than the pairs
#: (a 2,000-pair chain took 55 s and 300 MB), so the bound is checked before any is built.
MAX_PAIRS = 200


def check_pairs(count: int, where) -> None:
    """At most :data:`MAX_PAIRS` pairs, else an input error at ``where`` (a Located node)."""
    if count > MAX_PAIRS:
        raise where.error(f"the linkage has {count} pairs; the limit is {MAX_PAIRS}")


#: Largest |start| and |stop| of a motion's time range, s (about 32 years).
MAX_TIME = 1e9
#: Shortest time span, s, and shortest relative to the instants' size (so that the grid's
#: instants, the finite differences of ``check`` and the smoothness proof stay distinct).
MIN_SPAN = 1e-9


def check_intervals(intervals):
    """``--intervals`` within :data:`MAX_INTERVALS`, else a one-line input error."""
    if intervals is not None and intervals > MAX_INTERVALS:
        raise InputError(f"--intervals {intervals} is more than the limit of {MAX_INTERVALS}")
