"""A design study (``kinacc sweep``): one analysis per variant of a file's parameters, one row each.

Every variant is the same file with other values of its named parameters
(:mod:`kinacc.input.parameters`, :mod:`kinacc.input.variants`). A row holds the values, the
status — ``ok``, ``cannot assemble at t = … s``, ``singular at t = … s`` (an
:class:`~kinacc.core.errors.AnalysisError` at that instant) or ``invalid`` (the values give no
linkage: a derived dimension undefined, a drawing that does not close) — and, for a variant
that ran, per pair over the motion's grid:

* ``peak_acceleration``: max |α| (the relative joint acceleration), ``peak_acceleration_t``
  its first instant;
* ``peak_difference``: |α#| − |α| where its magnitude is largest (what the Adams-style value
  adds; the largest of ``kinacc compare``'s summary), ``peak_difference_t``; None for a
  prismatic pair;
* with the ``velocity`` metric, ``peak_velocity`` (max |ω|) and ``peak_velocity_t``;

and for each ``point`` metric the peak |a| of that point (:mod:`kinacc.derive.points`). A failed
variant is a row; the study goes on.

Cost: the file is parsed once per process (:data:`_PARSED`); a variant is then its build from
the parsed document with the values (~4 ms for the four-bar) and its analysis. The variants run
in this process (``workers = 1``), in ``workers`` local processes
(:class:`concurrent.futures.ProcessPoolExecutor`), or on a Dask distributed cluster; each is
given chunks of variants (values only, and the file's text, never a path it may not see), and
the rows come back in variant order — the same rows whichever way they ran, since each variant
is computed by the same function from the same inputs.
"""

from __future__ import annotations

import math
import os

import numpy as np

from ..core.errors import AnalysisError, InputError
from ..core.record import frozen

#: Parsed documents of this process, by (file, text): a worker parses its study's file once.
_PARSED: dict = {}
#: Variants per chunk handed to a worker at most (and at least 1): small enough to balance the
#: load and show progress, large enough that a chunk's round trip (~1 ms) is negligible.
MAX_CHUNK = 32
#: Seconds to wait for a Dask scheduler to answer (``--dask``).
DASK_TIMEOUT = 10


@frozen
class Study:
    """What every variant of a study shares.

    Attributes
    ----------
    file : str
        The linkage file (for messages; the workers read ``text``).
    text : str
        The file's text.
    intervals : int or None
        Overrides the motion's number of grid intervals.
    velocity : bool
        Also the peak |ω| of each pair.
    points : tuple of str
        Points (``--points`` specs) whose peak |a| each row reports.
    """

    file: str
    text: str
    intervals: int | None = None
    velocity: bool = False
    points: tuple = ()


def _document(study: Study):
    from ..input.source import parse_document, rewalk

    key = (study.file, study.text)
    root = _PARSED.get(key)
    if root is None:
        if len(_PARSED) > 8:
            _PARSED.clear()
        root = _PARSED[key] = parse_document(study.text, study.file)
    return rewalk(root)


def _status(error: AnalysisError):
    message = error.args[0] if error.args else ""
    what = "singular" if "singular" in message.lower() else "cannot assemble"
    if error.t is None:
        return what, None
    return f"{what} at t = {error.t:.6g} s", float(error.t)


def _peak(values: np.ndarray, t: np.ndarray):
    """(max |values|, its first instant) of a (N,) array."""
    k = int(np.argmax(np.abs(values)))
    return float(abs(values[k])), float(t[k])


def run_variant(study: Study, values: dict) -> dict:
    """The row of one variant (module docstring)."""
    from ..analysis import analyse, from_document

    row = {"parameters": dict(values), "status": "ok", "t": None, "message": None, "pairs": []}
    try:
        linkage, motion = from_document(_document(study), values)
        specs = ()
        if study.points:
            from .points import parse_points

            specs = parse_points(study.points, linkage)
        result = analyse(linkage, motion, intervals=study.intervals)
    except InputError as error:
        row.update(status="invalid", t=None, message=error.message)
        return row
    except AnalysisError as error:
        status, t = _status(error)
        row.update(status=status, t=t, message=error.message)
        return row
    except np.linalg.LinAlgError as error:
        row.update(status="cannot assemble", t=None, message=f"numerical failure ({error})")
        return row
    from .joints import reported

    result = reported(result)          # one row per joint (S, U, C: kinacc.derive.joints)
    t = result.t
    difference = result.adams_magnitude - np.abs(result.qdd)
    pairs = []
    for j, pair in enumerate(result.linkage.pairs):
        entry = {"name": pair.name}
        entry["peak_acceleration"], entry["peak_acceleration_t"] = _peak(result.qdd[:, j], t)
        if pair.is_angular:
            k = int(np.argmax(np.abs(difference[:, j])))
            entry["peak_difference"], entry["peak_difference_t"] = (float(difference[k, j]),
                                                                    float(t[k]))
        else:
            entry["peak_difference"] = entry["peak_difference_t"] = None
        if study.velocity:
            entry["peak_velocity"], entry["peak_velocity_t"] = _peak(result.qd[:, j], t)
        pairs.append(entry)
    row["pairs"] = pairs
    if specs:
        from .points import point_motions

        row["points"] = []
        for motion_of_point in point_motions(result, specs):
            peak, at = _peak(np.linalg.norm(motion_of_point.acceleration, axis=-1), t)
            row["points"].append({"name": motion_of_point.spec.name, "peak_acceleration": peak,
                                  "peak_acceleration_t": at})
    return row


def run_chunk(study: Study, chunk) -> list:
    """The rows of a list of variants, in order (a worker's task)."""
    import warnings

    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".* encountered in ", category=RuntimeWarning)
        return [run_variant(study, values) for values in chunk]


def _chunks(variants: list, workers: int) -> list:
    size = max(1, min(MAX_CHUNK, math.ceil(len(variants) / (8 * max(workers, 1)))))
    return [variants[i:i + size] for i in range(0, len(variants), size)]


def default_workers() -> int:
    """All the cores this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def run(study: Study, variants: list, workers: int = 1, dask=None, progress=None) -> list:
    """The rows of all ``variants``, in their order.

    Parameters
    ----------
    study : Study
    variants : list of dict
        Parameter values, name → value in the file's units (:func:`kinacc.input.variants.variants`).
    workers : int
        Local processes; 1 runs here.
    dask : str or distributed.Client, optional
        A Dask distributed scheduler's address (``tcp://host:8786``), or a client: the variants
        run on its workers instead (``workers`` is then ignored).
    progress : callable, optional
        ``progress(done, total)`` as variants finish.

    Raises
    ------
    InputError
        ``dask`` without the ``distributed`` package, or a scheduler that cannot be reached.
    """
    total = len(variants)
    if progress is not None:
        progress(0, total)
    if dask is not None:
        return _run_dask(study, variants, dask, progress)
    if workers <= 1 or total <= 1:
        rows = []
        for chunk in _chunks(variants, 1):
            rows += run_chunk(study, chunk)
            if progress is not None:
                progress(len(rows), total)
        return rows
    from concurrent.futures import ProcessPoolExecutor, as_completed

    chunks = _chunks(variants, workers)
    results: list = [None] * len(chunks)
    done = 0
    with ProcessPoolExecutor(max_workers=min(workers, len(chunks))) as pool:
        futures = {pool.submit(run_chunk, study, chunk): i for i, chunk in enumerate(chunks)}
        for future in as_completed(futures):
            results[futures[future]] = future.result()
            done += len(results[futures[future]])
            if progress is not None:
                progress(done, total)
    return [row for rows in results for row in rows]


def _run_dask(study: Study, variants: list, dask, progress) -> list:
    try:
        from distributed import Client, as_completed
    except ImportError:
        raise InputError("--dask needs the 'distributed' package: "
                         "pip install 'kinacc[dask]'") from None
    own = not isinstance(dask, Client)
    if own:
        try:
            client = Client(dask, timeout=DASK_TIMEOUT)
        except (OSError, TimeoutError, ValueError) as error:
            raise InputError(f"--dask {dask}: cannot reach a Dask scheduler there ({error}); "
                             "start one with 'dask scheduler' (docs/cli.md)") from None
    else:
        client = dask
    try:
        workers = max(1, len(client.scheduler_info().get("workers", {})))
        chunks = _chunks(variants, workers)
        futures = client.map(run_chunk, [study] * len(chunks), chunks, pure=False)
        index = {future.key: i for i, future in enumerate(futures)}
        results: list = [None] * len(chunks)
        done = 0
        for future in as_completed(futures):
            results[index[future.key]] = future.result()
            done += len(results[index[future.key]])
            if progress is not None:
                progress(done, len(variants))
    finally:
        if own:
            client.close()
    return [row for rows in results for row in rows]

