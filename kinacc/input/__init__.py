"""Files in, model out: reading a linkage file and building :mod:`kinacc.model` objects from it.

* :mod:`.source` — YAML with locations: every value knows its file, line and key; size,
  node and nesting budgets;
* :mod:`.units` — the file's units and per-value suffixes (``-80 deg``);
* :mod:`.values` — typed cells: constants and expressions with units, pair types, ``--at``
  instants;
* :mod:`.loader` — the linkage file (DH table or ``pairs:``) and its motion → Linkage, Motion;
* :mod:`.pair_form` — the ``pairs:`` form: axes and points of an assembled drawing → pairs;
* :mod:`.urdf` — URDF robot descriptions, read safely (defusedxml); a chain → pairs;
* :mod:`.urdf_form` — the ``model:`` form (a URDF chain) and ``--motion`` files;
* :mod:`.catalog` — the shipped examples and how a NAME|FILE argument resolves;
* :mod:`.limits` — documented ceilings of one run (light: the CLI imports it first);
* :mod:`.names` — pair and link names: the text as written, a documented character set, no
  look-alikes.

Every error is an :class:`~kinacc.core.errors.InputError` naming the file, line and key.
Imports: :mod:`kinacc.model`, :mod:`kinacc.geometry`, :mod:`kinacc.core` — never the solver
(checks that need it run in :func:`kinacc.analysis.load`).
"""
