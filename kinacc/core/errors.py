"""The two kinds of failure kinacc reports, and nothing else.

* :class:`InputError` — the user's file or command line is wrong (exit status 2).
* :class:`AnalysisError` — the input is well formed but the analysis cannot be done:
  the linkage cannot be assembled, the configuration is singular, a motion expression is
  undefined at some instant (exit status 1).
* :class:`OutputError` — the results cannot be written (a full disk, an I/O error) once the
  work is done (exit status 1: the usage was right, the run failed).

Library code raises them; only the command-line edge (:mod:`kinacc.cli`) turns them into a
message on stderr and an exit status.
"""

from __future__ import annotations

#: Longest error message printed, in characters: a message that lists what it found (pairs,
#: links) is cut there, with the count of what was left out, so that no input can flood a
#: terminal or a log (an unconnected-links message once ran to 187 KB).
MAX_MESSAGE = 1000

#: The signals a ``kinacc`` process turns into an exception (``kinacc.cli.Interrupted``), so
#: that temporary files are removed and the exit status is 128 + the signal's number.
CAUGHT_SIGNALS = ("SIGINT", "SIGTERM", "SIGHUP")


def bounded(message: str, limit: int = MAX_MESSAGE) -> str:
    """``message`` cut to ``limit`` characters, saying how much was cut."""
    if len(message) <= limit:
        return message
    rest = len(message) - limit
    return f"{message[:limit]}… ({rest} more characters)"


class KinaccError(Exception):
    """Base class of every error kinacc reports to a user."""

    exit_status = 1

    def __str__(self) -> str:  # pragma: no cover - trivial
        return self.message

    @property
    def message(self) -> str:
        return self.args[0] if self.args else ""


class InputError(KinaccError):
    """A bad input file or bad usage (exit status 2).

    Parameters
    ----------
    message : str
        What is wrong, and where possible how to fix it.
    file : str, optional
        The file the error was found in.
    line : int, optional
        1-based line number in ``file``.
    key : str, optional
        Dotted path of the offending key, e.g. ``motion.time.stop``.
    """

    exit_status = 2

    def __init__(self, message: str, *, file: str | None = None, line: int | None = None,
                 key: str | None = None):
        super().__init__(message)
        self.file = file
        self.line = line
        self.key = key

    @property
    def message(self) -> str:
        where = []
        if self.file:
            where.append(str(self.file) + (f":{self.line}" if self.line else ""))
        if self.key:
            where.append(f"key '{self.key}'")
        where.append(self.args[0])
        return ": ".join(where)


class AnalysisError(KinaccError):
    """The analysis cannot be completed (exit status 1).

    Parameters
    ----------
    message : str
        Why, in the user's terms (condition number, residual, input value).
    t : float, optional
        The time of the sample at which it failed.
    """

    exit_status = 1

    def __init__(self, message: str, *, t: float | None = None):
        super().__init__(message)
        self.t = t

    @property
    def message(self) -> str:
        if self.t is None:
            return self.args[0]
        return f"at t = {self.t:.6g} s: {self.args[0]}"


class OutputError(KinaccError):
    """The output cannot be written: no space left, an I/O error (exit status 1).

    A path that cannot be written at all (no such directory, permission denied) is found
    before the analysis and is an :class:`InputError`.
    """

    exit_status = 1

    def __init__(self, message: str, *, file: str | None = None):
        super().__init__(message)
        self.file = file

    @property
    def message(self) -> str:
        return f"{self.file}: {self.args[0]}" if self.file else self.args[0]


def describe_os_error(error: OSError) -> str:
    """An OS error in words for a message: ``no space left on the device`` for ENOSPC."""
    import errno

    if error.errno == errno.ENOSPC:
        return "no space left on the device"
    if error.errno == errno.EDQUOT:
        return "disk quota exceeded"
    return error.strerror or str(error)
