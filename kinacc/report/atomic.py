"""Output files that are either complete or untouched: check early, write aside, then rename.

:func:`check_output_path` is called by the CLI *before* the analysis runs, so that a path that
cannot be written (no such directory, a directory, a read-only place, a wrong suffix) is a
usage error (exit 2) at once rather than after minutes of computation. :func:`atomic_write`
then writes through a temporary file in the same directory and :func:`os.replace`-s it over the
target only when the writer has finished: if the writer raises (an analysis error half-way
through a streamed table, a full disk, Ctrl-C), the temporary file is removed and an existing
file at ``path`` is left exactly as it was.

Used by ``--output`` (tables, JSON, CSV) and ``--plot`` (figures)::

    check_output_path(path, (".png", ".svg", ".pdf"))      # before the analysis
    atomic_write(path, lambda f: figure.savefig(f, format="png"), binary=True)

Paths that are not regular files (``/dev/null``, ``/dev/stdout``, a named pipe) cannot be
replaced by renaming and are written directly.
"""

from __future__ import annotations

import os
import stat

from ..core.errors import InputError, OutputError, describe_os_error


def _target(path) -> str:
    """The file that will be written: symbolic links are followed, so a link keeps pointing
    at the (new) file instead of being replaced by it."""
    return os.path.realpath(os.fspath(path))


def check_output_path(path, suffixes=None) -> str:
    """Check that ``path`` can be written, before any work is done.

    Parameters
    ----------
    path : str or os.PathLike
        The output file the user asked for.
    suffixes : sequence of str, optional
        Allowed suffixes, lower case with the dot (``(".png", ".svg", ".pdf")``); the
        suffix of ``path`` is compared case-insensitively.

    Returns
    -------
    str
        The suffix of ``path`` in lower case (``""`` if it has none).

    Raises
    ------
    InputError
        The suffix is not allowed, ``path`` is a directory, its directory does not exist or
        is not a directory, or the directory (or an existing file) is not writable.
    """
    shown = os.fspath(path)
    if not shown:
        raise InputError("the output path is empty")
    suffix = os.path.splitext(shown)[1].lower()
    if suffixes is not None and suffix not in suffixes:
        raise InputError(f"the suffix {suffix or '(none)'!r} is not one of "
                         f"{', '.join(suffixes)}; it picks the format", file=shown)
    target = _target(shown)
    if os.path.isdir(target):
        raise InputError("is a directory; give a file name", file=shown)
    folder = os.path.dirname(target) or "."
    if not os.path.exists(folder):
        raise InputError(f"cannot write: the directory {os.path.dirname(shown) or '.'!r} "
                         "does not exist", file=shown)
    if not os.path.isdir(folder):
        raise InputError(f"cannot write: {os.path.dirname(shown)!r} is not a directory",
                         file=shown)
    if os.path.exists(target) and not _is_regular(target):
        if not os.access(target, os.W_OK):
            raise InputError("cannot write: permission denied", file=shown)
        return suffix
    try:  # the real test of writability (os.access says yes to root on a read-only mount)
        import tempfile

        with tempfile.NamedTemporaryFile(dir=folder, prefix=".kinacc-probe-"):
            pass
    except OSError as error:
        raise InputError(f"cannot write in the directory {os.path.dirname(shown) or '.'!r}: "
                         f"{error.strerror or error}", file=shown) from None
    if os.path.exists(target) and not os.access(target, os.W_OK):
        raise InputError("cannot write: the file is read-only", file=shown)
    return suffix


def check_distinct(outputs: dict, inputs: dict) -> None:
    """No output path is an input or another output.

    Parameters
    ----------
    outputs : dict of str → path or None
        Option → path (``{"--output": ..., "--plot": ...}``); None entries are ignored.
    inputs : dict of str → path
        What each input is (``{"the linkage file": path}``).

    Raises
    ------
    InputError
        Naming the option and what it would overwrite. Devices and pipes (``/dev/null``) may
        be named more than once: nothing is replaced there.
    """
    seen = []
    for option, path in outputs.items():
        if path is None:
            continue
        for label, other in inputs.items():
            if other is not None and _same(path, other):
                raise InputError(f"{option} would overwrite {label}; give another file name",
                                 file=os.fspath(path))
        for other_option, other in seen:
            if _same(path, other) and not _device(path):
                raise InputError(f"{option} and {other_option} name the same file; each output "
                                 "needs its own", file=os.fspath(path))
        seen.append((option, path))


def _same(a, b) -> bool:
    if _target(a) == _target(b):
        return True
    try:
        return os.path.samefile(a, b)
    except OSError:
        return False


def _device(path) -> bool:
    target = _target(path)
    return os.path.exists(target) and not _is_regular(target)


def _is_regular(path: str) -> bool:
    return stat.S_ISREG(os.stat(path).st_mode)


def atomic_write(path, writer, *, binary: bool = False, encoding: str = "utf-8") -> None:
    """Write a file all at once: ``writer(handle)`` fills a temporary file, which then
    replaces ``path``.

    Parameters
    ----------
    path : str or os.PathLike
        The file to write. An existing regular file keeps its permissions; a new one gets
        the usual ``0o666`` less the umask.
    writer : callable
        Called once with an open file (text with ``encoding``, or binary if ``binary``); it
        writes the content. Whatever it raises propagates, after the temporary file is
        removed and with ``path`` untouched.
    binary : bool, optional
        Open the temporary file in binary mode (figures).
    encoding : str, optional
        Text encoding; default UTF-8.

    Raises
    ------
    InputError
        The temporary file cannot be created (permission denied, no such directory).
    OutputError
        It cannot be written or renamed (disk full, an I/O error), naming ``path``.

    A signal that ends the process (SIGTERM, SIGHUP, SIGINT) reaches the writer as an
    exception (:func:`kinacc.cli.main` turns them into one), so the temporary file is removed
    then too.
    """
    shown = os.fspath(path)
    target = _target(shown)
    mode = "wb" if binary else "w"
    text_args = {} if binary else {"encoding": encoding, "newline": ""}
    if os.path.exists(target) and not _is_regular(target):
        # a device or pipe: nothing to replace, write straight through
        try:
            with open(target, mode, **text_args) as handle:
                writer(handle)
        except OSError as error:
            raise OutputError(f"cannot write: {describe_os_error(error)}", file=shown) from None
        return
    import secrets  # here: it loads hashlib and OpenSSL (~3 MB), needed only to write a file

    folder = os.path.dirname(target) or "."
    permissions = stat.S_IMODE(os.stat(target).st_mode) if os.path.exists(target) else 0o666
    temporary = os.path.join(folder, f".{os.path.basename(target)}.{secrets.token_hex(4)}.tmp")
    opened = False  # whether os.open ran: a signal may land before the next line does
    try:
        try:
            descriptor = os.open(temporary, os.O_WRONLY | os.O_CREAT | os.O_EXCL, permissions)
        except OSError as error:
            raise InputError(f"cannot write: {error.strerror or error}", file=shown) from None
        opened = True
        if os.path.exists(target):
            os.chmod(descriptor, permissions)  # exactly the old permissions, whatever the umask
        with os.fdopen(descriptor, mode, **text_args) as handle:
            writer(handle)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(temporary, target)
    except BaseException as error:
        # the temporary file exists unless os.open itself failed (then nothing was created,
        # and a file of that name is not ours); a signal between os.open and `opened = True`
        # is not an InputError, so the file is removed then too
        if opened or not isinstance(error, InputError):
            try:
                os.unlink(temporary)
            except OSError:
                pass
        if isinstance(error, OSError):
            raise OutputError(f"cannot write: {describe_os_error(error)}", file=shown) from None
        raise
