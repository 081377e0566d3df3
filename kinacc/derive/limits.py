"""Where the motion takes a pair outside its range (a URDF ``<limit lower upper>``).

A pair is outside its range at a sample where ``q < lower − ε`` or ``q > upper + ε``, with
``ε`` = :data:`SLACK` (radians, or lengths in the file's unit): the rounding of a value that
sits on the limit is not an excursion. :class:`LimitWatch` takes the reported samples piece by
piece (a streamed run) and keeps, per pair, the first instant outside and the number of samples
outside.
"""

from __future__ import annotations

import numpy as np

from ..core.errors import AnalysisError

#: Allowance beyond a limit before a sample counts as outside it.
SLACK = 1e-9


class LimitWatch:
    """The excursions of the pairs of ``linkage`` over the samples it is shown."""

    def __init__(self, linkage):
        self.linkage = linkage
        limits = linkage.limits or (None,) * len(linkage.pairs)
        self.checked = [i for i, limit in enumerate(limits) if limit is not None]
        self.first = {}      # pair index → (t, q)
        self.count = {}      # pair index → samples outside

    @property
    def active(self) -> bool:
        return bool(self.checked)

    def see(self, t, q) -> None:
        """Take samples at times ``t`` (N,) with pair values ``q`` (N, n)."""
        for i in self.checked:
            limit = self.linkage.limits[i]
            outside = (q[:, i] < limit.lower - SLACK) | (q[:, i] > limit.upper + SLACK)
            if outside.any():
                k = int(np.argmax(outside))
                self.first.setdefault(i, (float(t[k]), float(q[k, i])))
                self.count[i] = self.count.get(i, 0) + int(outside.sum())

    def messages(self) -> list:
        """One line per pair that left its range, in pair order."""
        out = []
        for i in sorted(self.first):
            pair, limit = self.linkage.pairs[i], self.linkage.limits[i]
            unit = "rad" if pair.is_angular else self.linkage.length_unit
            t, q = self.first[i]
            many = self.count[i]
            out.append(f"pair {pair.name} leaves its limits [{limit.lower:.6g}, {limit.upper:.6g}] "
                       f"{unit} at t = {t:.6g} s ({q:.6g} {unit}; {many} sample"
                       f"{'s' * (many != 1)} outside)")
        return out

    def raise_first(self) -> None:
        """An :class:`AnalysisError` at the first excursion seen, if any (``--strict-limits``)."""
        if self.first:
            i = min(self.first, key=lambda j: (self.first[j][0], j))
            raise AnalysisError(self.messages()[sorted(self.first).index(i)] + " (--strict-limits)")
