"""The two kinds of failure kinacc reports, and nothing else.

* :class:`InputError` — the user's file or command line is wrong (exit status 2).
* :class:`AnalysisError` — the input is well formed but the analysis cannot be done:
  the linkage cannot be assembled, the configuration is singular, a motion expression is
  undefined at some instant (exit status 1).

Library code raises them; only the command-line edge (:mod:`kinacc.cli`) turns them into a
message on stderr and an exit status.
"""

from __future__ import annotations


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
