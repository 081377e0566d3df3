"""Proof that a motion expression is finite and smooth *between* the samples, by interval
arithmetic on its expression tree.

Evaluating an expression at the grid instants finds a pole only if it lands on one:
``300 + 1/(t - 1)`` on 0…2 with 3 intervals, or ``tan(t)`` across π/2, would pass. Here every
node of the tree (:mod:`kinacc.model.expression`) is evaluated on *intervals* of ``t``
(Moore's interval extension: for ``t ∈ [a, b]`` each node returns ``[lo, hi]`` containing every
value it can take there). A piece of the time range is **proved** smooth when no node meets a
point where it, or its first two derivatives, is undefined:

* a divisor (``/``, a negative power) whose interval excludes 0;
* ``log``, ``log10``, ``sqrt`` and a non-integer power of an argument whose interval is > 0;
* ``asin``/``acos`` of an argument inside (−1, 1); ``tan`` of one containing no odd multiple of
  π/2; ``abs`` of one that does not reach 0; ``atan2``/``hypot`` away from (0, 0); a power
  with a non-constant exponent of a positive base.

A piece that is not proved is bisected, down to :data:`RESOLUTION` of the time span: the
overestimation of interval arithmetic (``t - t`` is ``[a − b, b − a]``) shrinks with the width,
a real singularity does not. What is left is a singularity, reported at the earliest one
(:func:`singularity`). Overflow (``exp(1000*t)``) is left to the evaluation at the samples,
which names the first instant where a value is not finite.
"""

from __future__ import annotations

import math

import numpy as np

from . import expression as ex

#: Pieces of the time range proved first (then bisected where the proof fails). A prime, so
#: that no piece ends on a round instant: a kink (``abs(t - 0.5)``) exactly at a piece's end
#: would have each side proved smooth on its own.
PIECES = 1021
#: Width, relative to the time span, below which an unproved piece is a singularity.
RESOLUTION = 1e-12
#: Largest number of unproved pieces bisected at once (the earliest are kept).
MAX_LIVE = 4096

_HALF_PI = 0.5 * math.pi
_TWO_PI = 2.0 * math.pi


class _Problems:
    """The pieces where some node is not proved smooth, with the first (innermost) reason."""

    def __init__(self, n: int):
        self.bad = np.zeros(n, dtype=bool)
        self.reason = np.full(n, "", dtype=object)

    def flag(self, mask, reason: str) -> None:
        mask = np.broadcast_to(mask, self.bad.shape) & ~self.bad
        if mask.any():
            self.reason[mask] = reason
            self.bad |= mask


def _contains(lo, hi, point, period):
    """Whether ``[lo, hi]`` contains ``point + k·period`` for some integer k."""
    return np.floor((hi - point) / period) >= np.ceil((lo - point) / period)


def _clean(lo, hi):
    """Bounds with NaN (∞ − ∞, 0 · ∞ after an overflow) widened to the whole line."""
    bad = np.isnan(lo) | np.isnan(hi)
    if np.any(bad):
        lo = np.where(bad, -np.inf, lo)
        hi = np.where(bad, np.inf, hi)
    return lo, hi


def _mul(a, b, c, d):
    products = np.stack(np.broadcast_arrays(a * c, a * d, b * c, b * d))
    products = np.where(np.isnan(products), 0.0, products)  # 0 · ∞: the zero factor wins
    return products.min(axis=0), products.max(axis=0)


def _reciprocal(lo, hi, problems, reason):
    """``1 / [lo, hi]``; pieces whose interval holds 0 are flagged and get the whole line."""
    zero = (lo <= 0.0) & (hi >= 0.0)
    problems.flag(zero, reason)
    with np.errstate(divide="ignore"):
        r_lo, r_hi = 1.0 / hi, 1.0 / lo
    return np.where(zero, -np.inf, r_lo), np.where(zero, np.inf, r_hi)


def _sin(lo, hi):
    """Exact range of sin on ``[lo, hi]``: the end values, and ±1 where a peak is inside."""
    a, b = np.sin(lo), np.sin(hi)
    top = np.where(_contains(lo, hi, _HALF_PI, _TWO_PI), 1.0, np.maximum(a, b))
    bottom = np.where(_contains(lo, hi, -_HALF_PI, _TWO_PI), -1.0, np.minimum(a, b))
    wide = ~((hi - lo) < _TWO_PI)
    return np.where(wide, -1.0, bottom), np.where(wide, 1.0, top)


def _increasing(f):
    return lambda lo, hi, problems: (f(lo), f(hi))


def _tan(lo, hi, problems):
    pole = _contains(lo, hi, _HALF_PI, math.pi) | ~((hi - lo) < math.pi)
    problems.flag(pole, "tan has a pole at odd multiples of π/2")
    return np.where(pole, -np.inf, np.tan(lo)), np.where(pole, np.inf, np.tan(hi))


def _arc(name, decreasing):
    f = {"asin": np.arcsin, "acos": np.arccos}[name]

    def bounds(lo, hi, problems):
        problems.flag((lo < -1.0) | (hi > 1.0), f"{name} outside [-1, 1]")
        problems.flag((lo <= -1.0) | (hi >= 1.0), f"derivative of {name} undefined at -1 and 1")
        a, b = f(np.clip(lo, -1.0, 1.0)), f(np.clip(hi, -1.0, 1.0))
        return (b, a) if decreasing else (a, b)

    return bounds


def _positive(name, f, reason):
    def bounds(lo, hi, problems):
        problems.flag(lo <= 0.0, reason)
        return f(np.maximum(lo, 0.0)), f(np.maximum(hi, 0.0))

    return bounds


def _sqrt(lo, hi, problems):
    problems.flag(lo < 0.0, "sqrt of a negative number")
    problems.flag(lo <= 0.0, "derivative of sqrt undefined at 0")
    return np.sqrt(np.maximum(lo, 0.0)), np.sqrt(np.maximum(hi, 0.0))


def _cosh(lo, hi, problems):
    a, b = np.cosh(lo), np.cosh(hi)
    spans = (lo < 0.0) & (hi > 0.0)
    return np.where(spans, 1.0, np.minimum(a, b)), np.maximum(a, b)


def _abs(lo, hi, problems):
    # where the argument reaches 0 (even at a piece's end, or the range's: the jet's sign(0)
    # is 0 there, neither one-sided derivative)
    problems.flag((lo <= 0.0) & (hi >= 0.0), "abs of a quantity that reaches zero: a kink")
    a, b = np.abs(lo), np.abs(hi)
    spans = (lo < 0.0) & (hi > 0.0)
    return np.where(spans, 0.0, np.minimum(a, b)), np.maximum(a, b)


_FUNCS1 = {
    "sin": lambda lo, hi, p: _sin(lo, hi),
    "cos": lambda lo, hi, p: _sin(lo + _HALF_PI, hi + _HALF_PI),
    "tan": _tan,
    "asin": _arc("asin", False),
    "acos": _arc("acos", True),
    "atan": _increasing(np.arctan),
    "sinh": _increasing(np.sinh),
    "cosh": _cosh,
    "tanh": _increasing(np.tanh),
    "exp": _increasing(np.exp),
    "log": _positive("log", np.log, "log of a non-positive number"),
    "log10": _positive("log10", np.log10, "log10 of a non-positive number"),
    "sqrt": _sqrt,
    "abs": _abs,
    "radians": _increasing(lambda x: x * (math.pi / 180.0)),
    "degrees": _increasing(lambda x: x * (180.0 / math.pi)),
}
_NAME_OF = {fv: name for name, (fv, _fj) in ex._FUNCS1.items()}
_NAME_OF2 = {fv: name for name, (fv, _fj) in ex._FUNCS2.items()}


def _power(lo, hi, n, integer, problems):
    """``[lo, hi] ** n`` for a constant ``n``."""
    if n == 0.0:
        return np.ones_like(lo), np.ones_like(hi)
    if integer:
        if n < 0.0:
            lo, hi = _reciprocal(lo, hi, problems, "division by zero (0 raised to a negative power)")
            n = -n
        a, b = lo ** n, hi ** n
        if int(n) % 2:
            return a, b
        spans = (lo < 0.0) & (hi > 0.0)
        return (np.where(spans, 0.0, np.minimum(a, b)), np.maximum(a, b))
    problems.flag(lo < 0.0, "negative number raised to a non-integer power")
    if n < 2.0:
        which = "derivative" if n < 1.0 else "second derivative"
        problems.flag(lo <= 0.0, f"{which} of x**{ex._fmt(n)} undefined at x = 0")
    a, b = np.maximum(lo, 0.0) ** n, np.maximum(hi, 0.0) ** n
    return (a, b) if n > 0.0 else (b, a)


def _bounds(node, lo, hi, problems):
    """``[low, high]`` of ``node`` for the variable in ``[lo, hi]`` (arrays of pieces)."""
    kind = type(node)
    if kind is ex._Const:
        return np.full_like(lo, node.c), np.full_like(hi, node.c)
    if kind is ex._Var:
        return lo, hi
    if kind is ex._Neg:
        a, b = _bounds(node.a, lo, hi, problems)
        return -b, -a
    if kind in (ex._Add, ex._Sub, ex._Mul, ex._Div, ex._Pow):
        a, b = _bounds(node.a, lo, hi, problems)
        c, d = _bounds(node.b, lo, hi, problems)
        if kind is ex._Add:
            out = a + c, b + d
        elif kind is ex._Sub:
            out = a - d, b - c
        elif kind is ex._Mul:
            out = _mul(a, b, c, d)
        elif kind is ex._Div:
            out = _mul(a, b, *_reciprocal(c, d, problems, "division by zero"))
        else:  # a ** b = exp(b log a), a > 0
            problems.flag(a <= 0.0, ex._Pow._REASON)
            la, lb = np.log(np.maximum(a, 0.0)), np.log(np.maximum(b, 0.0))
            w_lo, w_hi = _mul(la, lb, c, d)
            out = np.exp(w_lo), np.exp(w_hi)
        return _clean(*out)
    if kind is ex._AddConst:
        a, b = _bounds(node.a, lo, hi, problems)
        return a + node.c, b + node.c
    if kind is ex._RSubConst:
        a, b = _bounds(node.a, lo, hi, problems)
        return node.c - b, node.c - a
    if kind in (ex._MulConst, ex._DivConst):
        a, b = _bounds(node.a, lo, hi, problems)
        a, b = (a * node.c, b * node.c) if kind is ex._MulConst else (a / node.c, b / node.c)
        return _clean(np.minimum(a, b), np.maximum(a, b))
    if kind is ex._RDivConst:
        a, b = _bounds(node.a, lo, hi, problems)
        r_lo, r_hi = _reciprocal(a, b, problems, "division by zero")
        r_lo, r_hi = r_lo * node.c, r_hi * node.c
        return _clean(np.minimum(r_lo, r_hi), np.maximum(r_lo, r_hi))
    if kind is ex._PowConst:
        a, b = _bounds(node.a, lo, hi, problems)
        return _clean(*_power(a, b, node.n, node.integer, problems))
    if kind is ex._Call1:
        a, b = _bounds(node.a, lo, hi, problems)
        return _clean(*_FUNCS1[_NAME_OF[node.fv]](a, b, problems))
    if kind is ex._Call2:
        a, b = _bounds(node.a, lo, hi, problems)
        c, d = _bounds(node.b, lo, hi, problems)
        origin = (a <= 0.0) & (b >= 0.0) & (c <= 0.0) & (d >= 0.0)
        if _NAME_OF2[node.fv] == "atan2":
            problems.flag(origin, "atan2(0, 0) is undefined")
            return np.full_like(lo, -math.pi), np.full_like(hi, math.pi)
        problems.flag(origin, "derivative of hypot undefined at (0, 0)")
        x_lo = np.where((a <= 0.0) & (b >= 0.0), 0.0, np.minimum(np.abs(a), np.abs(b)))
        y_lo = np.where((c <= 0.0) & (d >= 0.0), 0.0, np.minimum(np.abs(c), np.abs(d)))
        return (np.hypot(x_lo, y_lo),
                np.hypot(np.maximum(np.abs(a), np.abs(b)), np.maximum(np.abs(c), np.abs(d))))
    raise TypeError(f"no interval extension for {kind.__name__}")  # pragma: no cover


def singularity(expression: ex.Expression, start: float, stop: float, pieces: int = PIECES):
    """The earliest instant in ``[start, stop]`` where ``expression`` is not proved finite and
    twice differentiable (module docstring), or None if it is proved everywhere.

    Parameters
    ----------
    expression : Expression
    start, stop : float
        The time range, ``start < stop``, both finite.
    pieces : int, optional
        Equal pieces proved first.

    Returns
    -------
    None or (float, str, float, float)
        The instant (the middle of the last unproved piece), the reason (as
        :class:`~kinacc.model.expression.EvaluationError` words it) and the piece's ends.
    """
    if expression.is_constant:
        return None
    root = expression._root
    span = stop - start
    edges = np.linspace(start, stop, pieces + 1)
    lo, hi = edges[:-1], edges[1:]
    with np.errstate(all="ignore"):
        while True:
            problems = _Problems(len(lo))
            _bounds(root, lo, hi, problems)
            bad = np.flatnonzero(problems.bad)
            if not bad.size:
                return None
            if hi[bad[0]] - lo[bad[0]] <= RESOLUTION * span:
                first = bad[0]
                return (0.5 * (lo[first] + hi[first]), str(problems.reason[first]),
                        float(lo[first]), float(hi[first]))
            bad = bad[:MAX_LIVE]
            middle = 0.5 * (lo[bad] + hi[bad])
            lo = np.stack([lo[bad], middle], axis=1).ravel()
            hi = np.stack([middle, hi[bad]], axis=1).ravel()


def motion_expressions(motion) -> list:
    """Every expression of ``t`` a :class:`~kinacc.model.motion.Motion` holds (its inputs, the
    end-effector's position, orientation angles and tool direction)."""
    found = [motion.inputs[i] for i in sorted(motion.inputs)]
    pose = motion.pose
    if pose is not None:
        found += list(pose.position)
        if pose.direction is not None:
            found += list(pose.direction.vector)
        orientation = pose.orientation
        found += list(getattr(orientation, "angles", ()))
        if getattr(orientation, "angle", None) is not None:
            found.append(orientation.angle)
    return [s.expression for s in found]


def check_motion(motion, start: float, stop: float, grid) -> None:
    """Refuse a motion whose expressions are not proved smooth on ``[start, stop]``.

    Parameters
    ----------
    motion : Motion
    start, stop : float
        The part of the time range that will be analysed.
    grid : ndarray
        The grid instants: a singularity within :data:`SNAP` of the span from one is reported
        at that instant, else as lying between the two instants around it.

    Raises
    ------
    AnalysisError
        At the earliest singularity of any expression, naming the expression and the reason.
    """
    from ..core.errors import AnalysisError

    if not stop > start:
        return
    found = []
    for expression in motion_expressions(motion):
        hit = singularity(expression, start, stop)
        if hit is not None:
            found.append((hit[0], hit[1], expression.source))
    if not found:
        return
    t, reason, source = min(found)
    grid = np.asarray(grid, dtype=float)
    k = int(np.argmin(np.abs(grid - t)))
    where = ""
    if abs(grid[k] - t) <= SNAP * (stop - start):
        t = float(grid[k])
    else:
        after = int(np.searchsorted(grid, t))
        if 0 < after < len(grid):
            where = f" between the grid instants {grid[after - 1]:.6g} and {grid[after]:.6g} s"
    smooth = reason.startswith(("derivative", "second derivative", "abs"))
    state = "is not twice differentiable" if smooth else "is undefined"
    raise AnalysisError(f"motion expression '{source}' {state} ({reason}){where}", t=t)


#: A singularity this close to a grid instant (relative to the span) is reported at it.
SNAP = 1e-9
