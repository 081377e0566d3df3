"""Ranges and peaks of the pair variables over a motion (``kinacc solve`` without ``--at``).

Per pair j over the samples ``t_k``: the range ``[min_k q_kj, max_k q_kj]`` of its position,
the peak ``max_k |q̇_kj|`` of its rate and ``max_k |q̈_kj|`` of its acceleration, each with the
first instant where it occurs. :class:`RunningPeaks` takes consecutive pieces of one motion
(:func:`kinacc.analysis.analyse_chunks`) in memory of one piece; its :class:`Peaks` are those
of the pieces joined, number for number.
"""

from __future__ import annotations

import numpy as np

from ..core.record import frozen


@frozen
class Peaks:
    """Ranges and peaks over a motion; n pairs, SI-with-radians (lengths in the file's unit).

    Attributes
    ----------
    low, high : ndarray, shape (n,)
        Least and largest position.
    speed, speed_at : ndarray, shape (n,)
        ``max |q̇|`` and its first instant.
    acceleration, acceleration_at : ndarray, shape (n,)
        ``max |q̈|`` (the relative acceleration) and its first instant.
    samples : int
    start, stop : float
        The first and last instant.
    """

    low: np.ndarray
    high: np.ndarray
    speed: np.ndarray
    speed_at: np.ndarray
    acceleration: np.ndarray
    acceleration_at: np.ndarray
    samples: int
    start: float
    stop: float


def _largest(values, t):
    """Per column: the largest value and the first instant of it."""
    k = np.argmax(values, axis=0)
    return values[k, np.arange(values.shape[1])], t[k]


class RunningPeaks:
    """:class:`Peaks` of consecutive pieces (Results of one motion), added in turn."""

    def __init__(self):
        self._state = None
        self.samples = 0

    def add(self, result) -> None:
        if len(result.t) == 0:
            return
        t = result.t
        speed, speed_at = _largest(np.abs(result.qd), t)
        accel, accel_at = _largest(np.abs(result.qdd), t)
        low, high = result.q.min(axis=0), result.q.max(axis=0)
        if self._state is None:
            self._state = {"low": low, "high": high, "speed": speed, "speed_at": speed_at,
                           "acceleration": accel, "acceleration_at": accel_at,
                           "start": float(t[0])}
        else:
            s = self._state
            s["low"], s["high"] = np.minimum(s["low"], low), np.maximum(s["high"], high)
            for name, value, at in (("speed", speed, speed_at), ("acceleration", accel, accel_at)):
                later = value > s[name]                      # ties keep the earlier instant
                s[name] = np.where(later, value, s[name])
                s[name + "_at"] = np.where(later, at, s[name + "_at"])
        self._state["stop"] = float(t[-1])
        self.samples += len(t)

    def peaks(self) -> Peaks:
        if self._state is None:
            raise ValueError("no samples")
        return Peaks(samples=self.samples, **self._state)


def peaks(result) -> Peaks:
    """:class:`Peaks` of one Result."""
    running = RunningPeaks()
    running.add(result)
    return running.peaks()
