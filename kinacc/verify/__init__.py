"""Second opinions on an analysis: independent routes and other programs' numbers.

* :mod:`.check` — ``kinacc check``: residuals, finite differences of positions and rates,
  rotation matrices instead of screws, the identities of ``α#``;
* :mod:`.reconcile` — ``kinacc reconcile``: what each column of an Adams/SolidWorks export is.

Imports: :mod:`kinacc.analysis` and the layers below it; not :mod:`kinacc.derive` (its
neighbour) or :mod:`kinacc.report`.
"""
