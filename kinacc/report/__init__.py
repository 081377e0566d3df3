"""Rendering for people (rich tables, figures) and programs (JSON, CSV), and the commands'
sequences without click.

* :mod:`.run` — what ``solve`` and ``compare`` do: check, load, analyse, plot, write;
* :mod:`.table`, :mod:`.export`, :mod:`.plot` — tables; JSON and CSV (the ``docs/cli.md``
  contract, streamed); figures (matplotlib, imported only here);
* :mod:`.checks`, :mod:`.reconciliation` — ``check`` and ``reconcile`` reports;
* :mod:`.adams_functions` — the Adams function expressions of the relative acceleration;
* :mod:`.dh` — ``export-dh``: a DH table written as a linkage file;
* :mod:`.display`, :mod:`.progress`, :mod:`.atomic` — display units, the progress bar, output
  files written whole or not at all.

Imports: every layer below (:mod:`kinacc.derive`, :mod:`kinacc.verify`, :mod:`kinacc.analysis`,
…); only :mod:`kinacc.cli` imports this.
"""
