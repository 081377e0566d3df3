"""Quantities derived from an analysis :class:`~kinacc.analysis.Result`.

* :mod:`.verdict` — where and why the Adams-style ``|α#|`` departs from the relative ``α``
  (the reason codes of ``compare``, the whole-motion summary, components in the pair frame);
* :mod:`.points` — position, velocity and acceleration of named points (``solve --points``);
* :mod:`.limits` — where the motion takes a pair outside its range (URDF ``<limit>``);
* :mod:`.dh` — the Denavit–Hartenberg table of a serial chain (``export-dh``).

Pure functions over a Result's arrays. Imports: :mod:`kinacc.analysis` and the layers below
it; not :mod:`kinacc.verify` (its neighbour) or :mod:`kinacc.report`.
"""
