"""Documented ceilings on what one run may ask for (a tiny module: the CLI imports it early).

Memory per sample is ~1 kB while streaming (``analysis.CHUNK`` samples at a time), so the
ceiling on grid intervals bounds run time rather than memory.
"""

from __future__ import annotations

from ..core.errors import InputError

#: Largest number of time intervals of a motion grid (file or ``--intervals``).
MAX_INTERVALS = 1_000_000


def check_intervals(intervals):
    """``--intervals`` within :data:`MAX_INTERVALS`, else a one-line input error."""
    if intervals is not None and intervals > MAX_INTERVALS:
        raise InputError(f"--intervals {intervals} is more than the limit of {MAX_INTERVALS}")
