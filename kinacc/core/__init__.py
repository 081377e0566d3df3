"""The bottom layer: what every stage shares and nothing of the domain.

* :mod:`.errors` — the two failures kinacc reports (:class:`~.errors.InputError`, exit 2;
  :class:`~.errors.AnalysisError`, exit 1);
* :mod:`.record` — frozen dataclasses without per-class code generation (start-up time).

Imports: the standard library only.
"""
