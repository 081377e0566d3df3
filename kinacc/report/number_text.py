"""The text of numbers in JSON and CSV: the shortest text that reads back to the same double.

That is what ``repr(float)`` writes (and ``json.dumps``): ``0.1``, ``2.0``, ``-0.0``,
``1e-05``, ``1e+16``. Turning a million doubles into such text one ``repr`` at a time costs
~0.2 µs each — most of a CSV or JSON run. :func:`tokens` gets the same text for a whole array
from orjson, which formats a float64 array in one call (~0.03 µs a number), and from ``repr``
only where orjson's text differs from it:

* orjson writes the digits ``repr`` writes, but in the band ``1e-9 ≤ |x| < 1e-4`` its layout
  differs (``0.00001`` for ``1e-05``, ``1e-7`` for ``1e-07``); those numbers, few in
  kinematic output, are written by ``repr``;
* non-finite numbers (orjson writes ``null``; this module is given finite arrays, and keeps
  ``repr``'s ``nan``/``inf`` should one come);
* an orjson whose text differs from ``repr`` outside that band (checked once per process on
  :data:`PROBES`), no orjson at all, or an array of fewer than :data:`SMALL` numbers: everything
  is written by ``repr``.

So the text is ``repr``'s, byte for byte, whichever way it was made (``tests/test_number_text.py``).
"""

from __future__ import annotations

import numpy as np

#: Where orjson's layout of a number differs from ``repr``'s (module docstring): [low, high).
BAND = (1e-9, 1e-4)
#: Numbers whose orjson text must be ``repr``'s for orjson to be used: the switch points of
#: repr's layout (1e16, 1e-4, the band's edges), 17-digit numbers, whole numbers, zeros of
#: both signs, the extremes of the double range and subnormals.
PROBES = (0.0, -0.0, 1.0, 2.0, -3.0, 0.1, 0.1 + 0.2, 1 / 3, 100.0, 123456789.0, 1e15,
          9999999999999998.0, 1e16, 1.5e16, 1.2345678901234568e17, 1e22, 1e-4, 1.5e-4,
          9.999999999999999e-10, 1e-10, 1.234e-20, 5e-324, 2.2250738585072014e-308,
          1.7976931348623157e308, -1.7976931348623157e308, 6.283185307179586, -2.5e-300)

#: Arrays of fewer numbers are written by ``repr`` alone (~0.5 µs a number here, against
#: ~3.5 ms to import orjson with the json package it loads, then ~0.05 µs a number): a
#: ``--at`` run (tens to hundreds of numbers) does without orjson, while a shipped motion's
#: 361 samples (~36,000 numbers in compare's JSON) are written by it — measured in whole
#: processes, interleaved: `compare fanuc --format json` 155 → 142 ms (SMALL 50,000 → 5,000).
SMALL = 5_000

_orjson = None  # the orjson module once it passed the probes, False if it is absent or failed


def _formatter():
    """orjson, if it writes :data:`PROBES` as ``repr`` does; else False (imported on first use:
    a run that writes no JSON or CSV does not load it)."""
    global _orjson
    if _orjson is None:
        try:
            orjson = _import_undisturbed()
        except ImportError:  # pragma: no cover - orjson is a dependency
            _orjson = False
        else:
            text = orjson.dumps(np.array(PROBES), option=orjson.OPT_SERIALIZE_NUMPY)
            _orjson = orjson if text[1:-1].decode("ascii").split(",") == _repr_tokens(PROBES) else False
    return _orjson


def _import_undisturbed():
    """``import orjson`` with the signals kinacc catches held back until it is done.

    Their handlers raise an exception in the main thread (so that ``--output``'s temporary file
    is removed); raised while orjson's extension module initialises, it crashes the process
    (a segmentation fault, seen about once in 30 SIGHUPs timed to land there). Here a signal
    that arrives meanwhile is only noted, and delivered to its handler once the import is
    over."""
    import signal
    import threading

    from ..core.errors import CAUGHT_SIGNALS

    if threading.current_thread() is not threading.main_thread():
        import orjson  # handlers run in the main thread only: nothing to hold back here

        return orjson
    pending, saved = [], {}

    def note(signum, frame):
        pending.append(signum)

    for name in CAUGHT_SIGNALS:
        number = getattr(signal, name, None)
        handler = signal.getsignal(number) if number is not None else None
        if callable(handler):
            saved[number] = handler
            signal.signal(number, note)
    try:
        import orjson
    finally:
        for number, handler in saved.items():
            signal.signal(number, handler)
        for number in pending:
            saved[number](number, None)
    return orjson


def _repr_tokens(values) -> list:
    """``repr`` of each float."""
    return list(map(float.__repr__, values))


def _fast(size: int, fast) -> bool:
    """Whether to use orjson for ``size`` numbers (``fast``: the caller's choice, else by
    size, :data:`SMALL`)."""
    return (size >= SMALL if fast is None else fast) and bool(_formatter())


def tokens(values, fast=None) -> list:
    """The shortest round-trip text of every number of ``values``, as ``repr`` writes it.

    Parameters
    ----------
    values : ndarray of float64, any shape
        Read in C order.
    fast : bool, optional
        Use orjson (if it passed its probes); default: for :data:`SMALL` numbers or more.

    Returns
    -------
    list of str
        ``repr(float(x))`` for each ``x`` of ``values.ravel()`` (str, not bytes: joining
        str is ~4× faster than joining bytes).
    """
    flat = np.ascontiguousarray(values, dtype=np.float64).ravel()
    if flat.size == 0:
        return []
    if not _fast(flat.size, fast) or not np.isfinite(flat).all():
        return _repr_tokens(flat.tolist())
    orjson = _orjson
    out = orjson.dumps(flat, option=orjson.OPT_SERIALIZE_NUMPY)[1:-1].decode("ascii").split(",")
    size = np.abs(flat)
    band = np.flatnonzero((size >= BAND[0]) & (size < BAND[1]))
    if band.size:
        for i, text in zip(band.tolist(), _repr_tokens(flat[band].tolist())):
            out[i] = text
    return out


def row_tokens(rows, separator: str = ", ", fast=None) -> list:
    """The text of each row of ``rows``, its numbers (as :func:`tokens` writes them) joined by
    ``separator``, e.g. ``"q,q̇,q̈,…"`` in a CSV row.

    Parameters
    ----------
    rows : ndarray of float64, shape (M, w)
    separator : str
        Without ``[`` or ``]``.
    fast : bool, optional
        As for :func:`tokens`.

    Returns
    -------
    list of str, length M
    """
    rows = np.ascontiguousarray(rows, dtype=np.float64)
    if len(rows) == 0:
        return []
    if not _fast(rows.size, fast) or not np.isfinite(rows).all():
        return [separator.join(map(float.__repr__, row)) for row in rows.tolist()]
    orjson = _orjson
    # "[[x,y,z],[x,y,z]]" (→ "[[x, y, z], [x, y, z]]" for ", ") → one token per row
    text = orjson.dumps(rows, option=orjson.OPT_SERIALIZE_NUMPY).decode("ascii")
    if separator != ",":
        text = text.replace(",", separator)
    out = text[2:-2].split("]" + separator + "[")
    size = np.abs(rows)
    band = np.flatnonzero(((size >= BAND[0]) & (size < BAND[1])).any(axis=1))
    for i, row in zip(band.tolist(), rows[band].tolist()):
        out[i] = separator.join(map(float.__repr__, row))
    return out
