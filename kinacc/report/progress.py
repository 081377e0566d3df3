"""A progress bar on stderr for long analyses (rich.progress), shown only to people.

The solver knows nothing of rich: :func:`kinacc.solve.position.follow` calls a plain
``progress(done, total)`` callback. :class:`TerminalProgress` is such a callback that stays
silent for the first :data:`DELAY` seconds — most analyses are over by then — and draws a bar
afterwards; :func:`progress_for` gives one only when stderr is a terminal and ``--quiet`` is off.
"""

from __future__ import annotations

import sys
import time

#: Seconds before a bar appears: analyses shorter than about a second show nothing.
DELAY = 1.0
#: Seconds between redraws of the bar.
REFRESH = 0.1


class TerminalProgress:
    """``progress(done, total)`` callback drawing a rich bar on ``stream`` after a delay.

    Parameters
    ----------
    description : str
    stream : file-like, default sys.stderr
    delay : float
        Seconds of silence before the bar appears.
    clock : callable
        Returns seconds (monotonic); injectable for tests.
    """

    def __init__(self, description: str, stream=None, delay: float = DELAY, clock=time.monotonic):
        self.description = description
        self.stream = stream if stream is not None else sys.stderr
        self.delay = delay
        self.clock = clock
        self.start = clock()
        self.last_draw = -float("inf")
        self._progress = None
        self._task = None
        self._total = None

    def __call__(self, done: int, total: int) -> None:
        now = self.clock()
        if self._progress is None:
            if now - self.start < self.delay or done >= total:
                return
            from rich.console import Console
            from rich.progress import (
                BarColumn,
                Progress,
                TaskProgressColumn,
                TextColumn,
                TimeRemainingColumn,
            )

            console = Console(file=self.stream, stderr=self.stream is sys.stderr)
            self._progress = Progress(TextColumn("{task.description}"), BarColumn(),
                                      TaskProgressColumn(), TimeRemainingColumn(),
                                      console=console, auto_refresh=False, transient=True)
            self._progress.start()
        if self._task is None or total != self._total:
            if self._task is not None:
                self._progress.remove_task(self._task)
            self._task = self._progress.add_task(self.description, total=total)
            self._total = total
        self._progress.update(self._task, completed=done)
        if now - self.last_draw >= REFRESH or done >= total:
            self._progress.refresh()
            self.last_draw = now

    @property
    def shown(self) -> bool:
        """Whether the bar has appeared."""
        return self._progress is not None

    def close(self) -> None:
        """Remove the bar (it is transient) and restore the terminal."""
        if self._progress is not None:
            self._progress.stop()
            self._progress = None
            self._task = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False


def progress_for(description: str, quiet: bool, stream=None):
    """A :class:`TerminalProgress` if ``stream`` (stderr) is a terminal and not ``quiet``, else None."""
    stream = stream if stream is not None else sys.stderr
    if quiet or not getattr(stream, "isatty", lambda: False)():
        return None
    return TerminalProgress(description, stream)
