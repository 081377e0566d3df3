"""Safe motion expressions with exact first and second derivatives.

Users write motions in YAML as short formulas of one variable, e.g. ``300 + 50*sin(t)``,
``2*pi*t`` or ``theta2 - pi/2``.  This module turns such text into an immutable
:class:`Expression` that is evaluated vectorised over a numpy array of samples and returns
the value together with its *exact* first and second derivatives.

Safety model
------------
The text is never given to :func:`eval`, :func:`exec` or :func:`compile`.  It is parsed
with ``ast.parse(text, mode="eval")`` only to obtain a syntax tree; that tree is then
walked by a whitelist: every node must be one of

* a number literal (``int`` or ``float``; not ``bool``, complex, strings, bytes, ``None``),
* a name: the variable, ``pi``, ``e`` or one of the named ``parameters`` given to the parser
  (a linkage file's ``parameters:``, constants folded like ``pi``),
* unary ``+``/``-``, binary ``+ - * / **`` (parentheses only group),
* a call, by bare name with positional arguments and the right number of them, of one of
  :data:`FUNCTIONS`.

Anything else (attributes, subscripts, lambdas, comprehensions, comparisons, boolean
operators, conditional expressions, keyword or starred arguments, ``^``, ...) raises
:class:`ExpressionError` naming the construct.  From the accepted tree the module builds
its *own* node objects, which only ever call numpy ufuncs.  Resource use is bounded before
anything expensive happens: the text is at most :data:`MAX_LENGTH` characters, the tree at
most :data:`MAX_DEPTH` levels deep (checked iteratively, before the recursive walk), and a
constant exponent at most :data:`MAX_EXPONENT` in magnitude (checked before the power is
folded, so ``9**9**9`` is refused without being computed).  Purely constant subtrees are
folded once at parse time with floating point under ``np.errstate``; an overflow or a
domain error there is an :class:`ExpressionError`.

Jet rules
---------
Every node maps a jet ``(u, u', u'')`` of its operands to its own jet (forward mode,
second order; derivatives are with respect to the variable).  Constants are the jet
``(c, 0, 0)`` and the variable is ``(t, 1, 0)``.

* sum: ``(a + b, a' + b', a'' + b'')``
* product: ``(ab, a'b + ab', a''b + 2a'b' + ab'')``
* quotient ``v = a/b``: ``v' = (a' - v b')/b``, ``v'' = (a'' - 2v'b' - v b'')/b``
* constant power ``a**n``: ``(a^n, n a^(n-1) a', n(n-1) a^(n-2) a'^2 + n a^(n-1) a'')``;
  ``n = 0, 1, 2`` are handled exactly and a negative base works for integer ``n``
* variable power ``a**b = exp(b log a)`` (needs ``a > 0``): with ``w = b log a``,
  ``(a^b, a^b w', a^b (w'' + w'^2))``
* composition ``f(u)``: ``(f(u), f'(u) u', f''(u) u'^2 + f'(u) u'')``
* two-argument ``f(a, b)`` (``atan2``, ``hypot``): ``f' = f_a a' + f_b b'`` and
  ``f'' = f_aa a'^2 + 2 f_ab a'b' + f_bb b'^2 + f_a a'' + f_b b''``
* ``abs``: derivative ``sign(u) u'``, second derivative ``sign(u) u''`` (at ``u = 0`` the
  derivative is taken as 0).

Evaluation runs under ``np.errstate(all="ignore")``; domain problems (division by exactly
zero, ``sqrt``/``log`` of a negative/non-positive number, ``asin``/``acos`` outside
``[-1, 1]``, points where a derivative does not exist such as ``sqrt`` at 0) are detected
explicitly, and any non-finite value or derivative is caught at the end.  The first
offending sample is reported as an :class:`EvaluationError`.
"""

from __future__ import annotations

import ast
import math
import numbers
import warnings
from dataclasses import field

import numpy as np

from ..core.record import frozen

__all__ = [
    "CONSTANTS",
    "EvaluationError",
    "Expression",
    "ExpressionError",
    "FUNCTIONS",
    "Jet",
    "MAX_DEPTH",
    "MAX_EXPONENT",
    "MAX_LENGTH",
    "constant_value",
    "free_names",
    "parse_expression",
]

MAX_LENGTH = 1000
"""Longest accepted expression text, in characters."""

MAX_DEPTH = 50
"""Deepest accepted nesting of operators and calls in the syntax tree."""

MAX_EXPONENT = 100.0
"""Largest accepted magnitude of a constant exponent."""

#: Longest path through an expression's tree (a flat chain ``a + b + …`` is one nesting
#: level but one tree level per operator): it bounds the recursion of compiling, evaluating
#: and proving it smooth well below Python's stack limit.
MAX_CHAIN = 200

CONSTANTS = {"pi": math.pi, "e": math.e}
"""Named constants an expression may use."""


# --------------------------------------------------------------------------- errors


class ExpressionError(ValueError):
    """The expression text is not acceptable.

    The message is a single user-facing line naming the offending construct.
    """


class EvaluationError(ArithmeticError):
    """The expression is undefined (or not finite) at some sample.

    Parameters
    ----------
    reason : str
        Why, e.g. ``"division by zero"`` or ``"sqrt of a negative number"``.
    index : int
        Index, into the flattened array of samples, of the first offending sample.
    at : float, optional
        The value of the variable at that sample.

    Attributes
    ----------
    reason : str
    index : int
    at : float or None
    """

    def __init__(self, reason: str, index: int, at: float | None = None):
        super().__init__(reason)
        self.reason = reason
        self.index = int(index)
        self.at = at

    def __str__(self) -> str:
        return self.reason

    def __reduce__(self):
        return (type(self), (self.reason, self.index, self.at))


# --------------------------------------------------------------------------- evaluation context


class _Ctx:
    """Collects domain problems found while evaluating one call."""

    __slots__ = ("shape", "problems")

    def __init__(self, shape):
        self.shape = shape
        self.problems: list = []

    def check(self, mask, reason: str) -> None:
        if np.any(mask):
            self.problems.append((mask, reason))


# --------------------------------------------------------------------------- functions
#
# Each one-argument function has a value routine ``v(u, ctx) -> f`` and a jet routine
# ``j(u, ctx) -> (f, f', f'')`` giving the function and its first two derivatives at u.

_LN10 = math.log(10.0)
_RAD = math.pi / 180.0
_DEG = 180.0 / math.pi


def _sin_v(u, ctx):
    return np.sin(u)


def _sin_j(u, ctx):
    s = np.sin(u)
    c = np.cos(u)
    return s, c, -s


def _cos_v(u, ctx):
    return np.cos(u)


def _cos_j(u, ctx):
    s = np.sin(u)
    c = np.cos(u)
    return c, -s, -c


def _tan_v(u, ctx):
    return np.tan(u)


def _tan_j(u, ctx):
    tn = np.tan(u)
    sec2 = 1.0 + tn * tn
    return tn, sec2, 2.0 * tn * sec2


def _asin_v(u, ctx):
    ctx.check(np.abs(u) > 1.0, "asin outside [-1, 1]")
    return np.arcsin(u)


def _asin_j(u, ctx):
    au = np.abs(u)
    ctx.check(au > 1.0, "asin outside [-1, 1]")
    ctx.check(au == 1.0, "derivative of asin undefined at -1 and 1")
    r = 1.0 / np.sqrt(1.0 - u * u)
    return np.arcsin(u), r, u * r * r * r


def _acos_v(u, ctx):
    ctx.check(np.abs(u) > 1.0, "acos outside [-1, 1]")
    return np.arccos(u)


def _acos_j(u, ctx):
    au = np.abs(u)
    ctx.check(au > 1.0, "acos outside [-1, 1]")
    ctx.check(au == 1.0, "derivative of acos undefined at -1 and 1")
    r = 1.0 / np.sqrt(1.0 - u * u)
    return np.arccos(u), -r, -u * r * r * r


def _atan_v(u, ctx):
    return np.arctan(u)


def _atan_j(u, ctx):
    q = 1.0 / (1.0 + u * u)
    return np.arctan(u), q, -2.0 * u * q * q


def _sinh_v(u, ctx):
    return np.sinh(u)


def _sinh_j(u, ctx):
    sh = np.sinh(u)
    ch = np.cosh(u)
    return sh, ch, sh


def _cosh_v(u, ctx):
    return np.cosh(u)


def _cosh_j(u, ctx):
    sh = np.sinh(u)
    ch = np.cosh(u)
    return ch, sh, ch


def _tanh_v(u, ctx):
    return np.tanh(u)


def _tanh_j(u, ctx):
    th = np.tanh(u)
    s2 = 1.0 - th * th
    return th, s2, -2.0 * th * s2


def _exp_v(u, ctx):
    return np.exp(u)


def _exp_j(u, ctx):
    ex = np.exp(u)
    return ex, ex, ex


def _log_v(u, ctx):
    ctx.check(u <= 0.0, "log of a non-positive number")
    return np.log(u)


def _log_j(u, ctx):
    ctx.check(u <= 0.0, "log of a non-positive number")
    r = 1.0 / u
    return np.log(u), r, -r * r


def _log10_v(u, ctx):
    ctx.check(u <= 0.0, "log10 of a non-positive number")
    return np.log10(u)


def _log10_j(u, ctx):
    ctx.check(u <= 0.0, "log10 of a non-positive number")
    r = 1.0 / u
    return np.log10(u), r / _LN10, -r * r / _LN10


def _sqrt_v(u, ctx):
    ctx.check(u < 0.0, "sqrt of a negative number")
    return np.sqrt(u)


def _sqrt_j(u, ctx):
    ctx.check(u < 0.0, "sqrt of a negative number")
    ctx.check(u == 0.0, "derivative of sqrt undefined at 0")
    s = np.sqrt(u)
    d = 0.5 / s
    return s, d, -0.5 * d / u


def _abs_v(u, ctx):
    return np.abs(u)


def _abs_j(u, ctx):
    return np.abs(u), np.sign(u), 0.0


def _radians_v(u, ctx):
    return u * _RAD


def _radians_j(u, ctx):
    return u * _RAD, _RAD, 0.0


def _degrees_v(u, ctx):
    return u * _DEG


def _degrees_j(u, ctx):
    return u * _DEG, _DEG, 0.0


# Two-argument functions: value ``v(a, b, ctx)`` and jet routine
# ``j(a, b, ctx) -> (f, f_a, f_b, f_aa, f_ab, f_bb)``.


def _atan2_v(y, x, ctx):
    ctx.check((y == 0.0) & (x == 0.0), "atan2(0, 0) is undefined")
    return np.arctan2(y, x)


def _atan2_j(y, x, ctx):
    ctx.check((y == 0.0) & (x == 0.0), "atan2(0, 0) is undefined")
    r2 = x * x + y * y
    q = 1.0 / r2
    q2 = q * q
    return (np.arctan2(y, x), x * q, -y * q,
            -2.0 * x * y * q2, (y * y - x * x) * q2, 2.0 * x * y * q2)


def _hypot_v(x, y, ctx):
    return np.hypot(x, y)


def _hypot_j(x, y, ctx):
    ctx.check((x == 0.0) & (y == 0.0), "derivative of hypot undefined at (0, 0)")
    h = np.hypot(x, y)
    q = 1.0 / h
    q3 = q * q * q
    return h, x * q, y * q, y * y * q3, -x * y * q3, x * x * q3


_FUNCS1 = {
    "sin": (_sin_v, _sin_j),
    "cos": (_cos_v, _cos_j),
    "tan": (_tan_v, _tan_j),
    "asin": (_asin_v, _asin_j),
    "acos": (_acos_v, _acos_j),
    "atan": (_atan_v, _atan_j),
    "sinh": (_sinh_v, _sinh_j),
    "cosh": (_cosh_v, _cosh_j),
    "tanh": (_tanh_v, _tanh_j),
    "exp": (_exp_v, _exp_j),
    "log": (_log_v, _log_j),
    "log10": (_log10_v, _log10_j),
    "sqrt": (_sqrt_v, _sqrt_j),
    "abs": (_abs_v, _abs_j),
    "radians": (_radians_v, _radians_j),
    "degrees": (_degrees_v, _degrees_j),
}

_FUNCS2 = {
    "atan2": (_atan2_v, _atan2_j),
    "hypot": (_hypot_v, _hypot_j),
}

FUNCTIONS = ("sin", "cos", "tan", "asin", "acos", "atan", "atan2", "sinh", "cosh", "tanh",
             "exp", "log", "log10", "sqrt", "abs", "hypot", "radians", "degrees")
"""Names of the functions an expression may call (``log`` is the natural logarithm)."""

_FUNCTION_LIST = ", ".join(FUNCTIONS)


# --------------------------------------------------------------------------- nodes
#
# ``value(t, ctx)`` returns the value only; ``jet(t, ctx)`` returns (value, d1, d2).
# Results may be Python/numpy scalars (e.g. a derivative that is identically 0 or 1);
# they broadcast against the sample array and are expanded to its shape at the end.


class _Node:
    __slots__ = ()
    is_const = False


class _Const(_Node):
    __slots__ = ("c",)
    is_const = True

    def __init__(self, c: float):
        self.c = float(c)

    def value(self, t, ctx):
        return self.c

    def jet(self, t, ctx):
        return self.c, 0.0, 0.0


class _Var(_Node):
    __slots__ = ("name",)

    def __init__(self, name: str):
        self.name = name

    def value(self, t, ctx):
        return t

    def jet(self, t, ctx):
        return t, 1.0, 0.0


class _Neg(_Node):
    __slots__ = ("a",)

    def __init__(self, a):
        self.a = a

    def value(self, t, ctx):
        return -self.a.value(t, ctx)

    def jet(self, t, ctx):
        a0, a1, a2 = self.a.jet(t, ctx)
        return -a0, -a1, -a2


class _Add(_Node):
    __slots__ = ("a", "b")

    def __init__(self, a, b):
        self.a, self.b = a, b

    def value(self, t, ctx):
        return self.a.value(t, ctx) + self.b.value(t, ctx)

    def jet(self, t, ctx):
        a0, a1, a2 = self.a.jet(t, ctx)
        b0, b1, b2 = self.b.jet(t, ctx)
        return a0 + b0, a1 + b1, a2 + b2


class _Sub(_Node):
    __slots__ = ("a", "b")

    def __init__(self, a, b):
        self.a, self.b = a, b

    def value(self, t, ctx):
        return self.a.value(t, ctx) - self.b.value(t, ctx)

    def jet(self, t, ctx):
        a0, a1, a2 = self.a.jet(t, ctx)
        b0, b1, b2 = self.b.jet(t, ctx)
        return a0 - b0, a1 - b1, a2 - b2


class _AddConst(_Node):
    """``a + c`` (also ``a - c`` with ``c`` negated, which is exact)."""

    __slots__ = ("a", "c")

    def __init__(self, a, c):
        self.a, self.c = a, c

    def value(self, t, ctx):
        return self.a.value(t, ctx) + self.c

    def jet(self, t, ctx):
        a0, a1, a2 = self.a.jet(t, ctx)
        return a0 + self.c, a1, a2


class _RSubConst(_Node):
    """``c - a``."""

    __slots__ = ("a", "c")

    def __init__(self, a, c):
        self.a, self.c = a, c

    def value(self, t, ctx):
        return self.c - self.a.value(t, ctx)

    def jet(self, t, ctx):
        a0, a1, a2 = self.a.jet(t, ctx)
        return self.c - a0, -a1, -a2


class _Mul(_Node):
    __slots__ = ("a", "b")

    def __init__(self, a, b):
        self.a, self.b = a, b

    def value(self, t, ctx):
        return self.a.value(t, ctx) * self.b.value(t, ctx)

    def jet(self, t, ctx):
        a0, a1, a2 = self.a.jet(t, ctx)
        b0, b1, b2 = self.b.jet(t, ctx)
        return a0 * b0, a1 * b0 + a0 * b1, a2 * b0 + 2.0 * (a1 * b1) + a0 * b2


class _MulConst(_Node):
    __slots__ = ("a", "c")

    def __init__(self, a, c):
        self.a, self.c = a, c

    def value(self, t, ctx):
        return self.a.value(t, ctx) * self.c

    def jet(self, t, ctx):
        a0, a1, a2 = self.a.jet(t, ctx)
        c = self.c
        return a0 * c, a1 * c, a2 * c


class _Div(_Node):
    __slots__ = ("a", "b")

    def __init__(self, a, b):
        self.a, self.b = a, b

    def value(self, t, ctx):
        a0 = self.a.value(t, ctx)
        b0 = self.b.value(t, ctx)
        ctx.check(b0 == 0.0, "division by zero")
        return a0 / b0

    def jet(self, t, ctx):
        a0, a1, a2 = self.a.jet(t, ctx)
        b0, b1, b2 = self.b.jet(t, ctx)
        ctx.check(b0 == 0.0, "division by zero")
        v = a0 / b0
        d1 = (a1 - v * b1) / b0
        d2 = (a2 - 2.0 * (d1 * b1) - v * b2) / b0
        return v, d1, d2


class _DivConst(_Node):
    """``a / c`` with a non-zero constant ``c``."""

    __slots__ = ("a", "c")

    def __init__(self, a, c):
        self.a, self.c = a, c

    def value(self, t, ctx):
        return self.a.value(t, ctx) / self.c

    def jet(self, t, ctx):
        a0, a1, a2 = self.a.jet(t, ctx)
        c = self.c
        return a0 / c, a1 / c, a2 / c


class _RDivConst(_Node):
    """``c / a``."""

    __slots__ = ("a", "c")

    def __init__(self, a, c):
        self.a, self.c = a, c

    def value(self, t, ctx):
        a0 = self.a.value(t, ctx)
        ctx.check(a0 == 0.0, "division by zero")
        return self.c / a0

    def jet(self, t, ctx):
        a0, a1, a2 = self.a.jet(t, ctx)
        ctx.check(a0 == 0.0, "division by zero")
        v = self.c / a0
        d1 = -(v * a1) / a0
        d2 = -(2.0 * (d1 * a1) + v * a2) / a0
        return v, d1, d2


def _fmt(x: float) -> str:
    """A number for a message: integers without a decimal point."""
    if math.isfinite(x) and x == int(x) and abs(x) < 1e16:
        return str(int(x))
    return f"{x:.6g}"


class _PowConst(_Node):
    """``a ** n`` with a constant exponent ``n`` (``|n| <= MAX_EXPONENT``, ``n != 1``)."""

    __slots__ = ("a", "n", "integer")

    def __init__(self, a, n):
        self.a, self.n = a, float(n)
        self.integer = self.n.is_integer()

    def _check(self, a0, ctx, derivs):
        n = self.n
        if not self.integer:
            ctx.check(a0 < 0.0, "negative number raised to a non-integer power")
        if n < 0.0:
            ctx.check(a0 == 0.0, "division by zero (0 raised to a negative power)")
        elif derivs and not self.integer and n < 2.0:
            which = "derivative" if n < 1.0 else "second derivative"
            ctx.check(a0 == 0.0, f"{which} of x**{_fmt(n)} undefined at x = 0")

    def value(self, t, ctx):
        a0 = self.a.value(t, ctx)
        n = self.n
        if n == 0.0:
            return np.power(a0, 0.0)
        if n == 2.0:
            return a0 * a0
        self._check(a0, ctx, False)
        return np.power(a0, n)

    def jet(self, t, ctx):
        a0, a1, a2 = self.a.jet(t, ctx)
        n = self.n
        if n == 0.0:
            return np.power(a0, 0.0), 0.0, 0.0
        if n == 2.0:
            return a0 * a0, 2.0 * (a0 * a1), 2.0 * (a1 * a1 + a0 * a2)
        self._check(a0, ctx, True)
        # One power call: a^(n-2) is finite at a = 0 for every case not flagged above.
        p2 = np.power(a0, n - 2.0)
        p1 = p2 * a0
        return p1 * a0, n * p1 * a1, n * (n - 1.0) * p2 * (a1 * a1) + n * p1 * a2


class _Pow(_Node):
    """``a ** b`` with a non-constant exponent, ``exp(b log a)`` for ``a > 0``."""

    __slots__ = ("a", "b")

    _REASON = "power with a non-constant exponent needs a positive base"

    def __init__(self, a, b):
        self.a, self.b = a, b

    def value(self, t, ctx):
        a0 = self.a.value(t, ctx)
        b0 = self.b.value(t, ctx)
        ctx.check(a0 <= 0.0, self._REASON)
        return np.power(a0, b0)

    def jet(self, t, ctx):
        a0, a1, a2 = self.a.jet(t, ctx)
        b0, b1, b2 = self.b.jet(t, ctx)
        ctx.check(a0 <= 0.0, self._REASON)
        la = np.log(a0)
        l1 = a1 / a0                      # (log a)'
        l2 = (a2 - a1 * l1) / a0          # (log a)''
        w1 = b1 * la + b0 * l1            # w = b log a
        w2 = b2 * la + 2.0 * (b1 * l1) + b0 * l2
        v = np.power(a0, b0)
        return v, v * w1, v * (w2 + w1 * w1)


class _Call1(_Node):
    __slots__ = ("a", "fv", "fj")

    def __init__(self, name, a):
        self.a = a
        self.fv, self.fj = _FUNCS1[name]

    def value(self, t, ctx):
        return self.fv(self.a.value(t, ctx), ctx)

    def jet(self, t, ctx):
        u0, u1, u2 = self.a.jet(t, ctx)
        f, f1, f2 = self.fj(u0, ctx)
        if type(u2) is float and u2 == 0.0:
            # The argument is affine in the variable (u' a constant, u'' = 0): skip the
            # work and temporaries of the general rule.
            if type(u1) is float and u1 == 1.0:
                return f, f1, f2
            return f, f1 * u1, f2 * (u1 * u1)
        return f, f1 * u1, f2 * (u1 * u1) + f1 * u2


class _Call2(_Node):
    __slots__ = ("a", "b", "fv", "fj")

    def __init__(self, name, a, b):
        self.a, self.b = a, b
        self.fv, self.fj = _FUNCS2[name]

    def value(self, t, ctx):
        return self.fv(self.a.value(t, ctx), self.b.value(t, ctx), ctx)

    def jet(self, t, ctx):
        a0, a1, a2 = self.a.jet(t, ctx)
        b0, b1, b2 = self.b.jet(t, ctx)
        f, fa, fb, faa, fab, fbb = self.fj(a0, b0, ctx)
        d1 = fa * a1 + fb * b1
        d2 = (faa * (a1 * a1) + 2.0 * fab * (a1 * b1) + fbb * (b1 * b1)
              + fa * a2 + fb * b2)
        return f, d1, d2


# --------------------------------------------------------------------------- compiler

_FORBIDDEN = {
    ast.Attribute: "attribute access is not allowed",
    ast.Subscript: "subscripts (indexing) are not allowed",
    ast.Slice: "slices are not allowed",
    ast.Lambda: "lambda expressions are not allowed",
    ast.ListComp: "comprehensions are not allowed",
    ast.SetComp: "comprehensions are not allowed",
    ast.DictComp: "comprehensions are not allowed",
    ast.GeneratorExp: "comprehensions (generator expressions) are not allowed",
    ast.IfExp: "conditional expressions (... if ... else ...) are not allowed",
    ast.Compare: "comparisons are not allowed",
    ast.BoolOp: "boolean operators (and, or) are not allowed",
    ast.NamedExpr: "assignment expressions (:=) are not allowed",
    ast.JoinedStr: "f-strings are not allowed",
    ast.FormattedValue: "f-strings are not allowed",
    ast.List: "lists are not allowed",
    ast.Tuple: "tuples are not allowed (is there a stray comma?)",
    ast.Set: "sets are not allowed",
    ast.Dict: "dictionaries are not allowed",
    ast.Starred: "starred expressions are not allowed",
    ast.Await: "'await' is not allowed",
    ast.Yield: "'yield' is not allowed",
    ast.YieldFrom: "'yield' is not allowed",
}

_BINOPS = {ast.Add: "+", ast.Sub: "-", ast.Mult: "*", ast.Div: "/", ast.Pow: "**"}
_BAD_BINOPS = {ast.FloorDiv: "//", ast.Mod: "%", ast.MatMult: "@", ast.LShift: "<<",
               ast.RShift: ">>", ast.BitOr: "|", ast.BitAnd: "&"}
_NOT_EXPR = (ast.expr_context, ast.operator, ast.unaryop, ast.boolop, ast.cmpop)


def _describe(value) -> str:
    if isinstance(value, (bool, np.bool_)):
        return "a boolean"
    if value is None:
        return "nothing (null)"
    if isinstance(value, (list, tuple)):
        return "a list"
    if isinstance(value, dict):
        return "a mapping"
    return f"a {type(value).__name__}"


def _check_variable(variable):
    if not isinstance(variable, str):
        raise ExpressionError(f"variable name must be a string, got {_describe(variable)}")
    if variable.isascii():  # NFKC leaves ASCII alone; unicodedata costs start-up time
        name = variable
    else:
        import unicodedata

        name = unicodedata.normalize("NFKC", variable)
    if not name.isidentifier():
        raise ExpressionError(f"variable name {variable!r} is not a valid identifier")
    if name in CONSTANTS or name in FUNCTIONS:
        raise ExpressionError(f"variable name {variable!r} clashes with a constant or function")
    return name


class _Compiler:
    def __init__(self, text: str, variable: str | None, allow_unknown: bool, parameters=None):
        self.text = text
        self.variable = variable
        self.allow_unknown = allow_unknown
        self.parameters = parameters or {}
        self.names: set[str] = set()
        self.uses_variable = False

    # -- helpers

    def seg(self, node) -> str:
        s = ast.get_source_segment(self.text, node)
        if s is None:  # pragma: no cover - positions are always present from ast.parse
            s = ast.unparse(node)
        s = s.strip()
        if len(s) > 40:
            s = s[:37] + "..."
        return repr(s)

    def fold(self, node: _Node, ast_node) -> _Const:
        ctx = _Ctx(())
        with np.errstate(all="ignore"):
            v = node.value(None, ctx)
        if ctx.problems:
            raise ExpressionError(f"{ctx.problems[0][1]} in {self.seg(ast_node)}")
        v = float(v)
        if math.isnan(v):  # pragma: no cover - every domain problem is caught above
            raise ExpressionError(f"constant {self.seg(ast_node)} is undefined")
        if not math.isfinite(v):
            raise ExpressionError(f"constant overflows: {self.seg(ast_node)}")
        return _Const(v)

    # -- dispatch

    def build(self, node) -> _Node:
        if isinstance(node, ast.Constant):
            return self.constant(node)
        if isinstance(node, ast.Name):
            return self.name(node)
        if isinstance(node, ast.UnaryOp):
            return self.unary(node)
        if isinstance(node, ast.BinOp):
            return self.binary(node)
        if isinstance(node, ast.Call):
            return self.call(node)
        raise ExpressionError(self.forbidden(node))

    def forbidden(self, node) -> str:
        msg = _FORBIDDEN.get(type(node), f"{type(node).__name__} expressions are not allowed")
        return f"{msg}: {self.seg(node)}"

    def constant(self, node) -> _Const:
        v = node.value
        s = self.seg(node)
        if isinstance(v, bool):
            raise ExpressionError(f"booleans are not allowed: {s}")
        if isinstance(v, complex):
            raise ExpressionError(f"complex numbers are not allowed: {s}")
        if isinstance(v, str):
            raise ExpressionError(f"strings are not allowed: {s}")
        if isinstance(v, bytes):
            raise ExpressionError(f"bytes are not allowed: {s}")
        if isinstance(v, (int, float)):
            try:
                f = float(v)
            except OverflowError:
                f = math.inf
            if not math.isfinite(f):
                raise ExpressionError(f"number {s} is too large")
            return _Const(f)
        raise ExpressionError(f"{s} is not allowed")

    def name(self, node) -> _Node:
        name = node.id
        if self.variable is not None and name == self.variable:
            self.uses_variable = True
            return _Var(name)
        if name in CONSTANTS:
            return _Const(CONSTANTS[name])
        if name in self.parameters:
            return _Const(float(self.parameters[name]))
        if name in FUNCTIONS:
            raise ExpressionError(
                f"function '{name}' must be called with arguments, e.g. {name}(...)")
        if self.allow_unknown:
            self.names.add(name)
            return _Var(name)
        allowed = ([self.variable] if self.variable else []) + list(CONSTANTS) + list(self.parameters)
        msg = (f"name {name!r} is not allowed (use {', '.join(allowed)} "
               f"or one of: {_FUNCTION_LIST})")
        if self.variable is None:
            msg = (f"name {name!r} is not allowed in a constant (use numbers, "
                   f"{', '.join(list(CONSTANTS) + list(self.parameters))} or one of: "
                   f"{_FUNCTION_LIST})")
        import difflib
        close = difflib.get_close_matches(name, allowed + list(FUNCTIONS), n=1)
        if close:
            msg += f"; did you mean {close[0]!r}?"
        raise ExpressionError(msg)

    def unary(self, node) -> _Node:
        op = node.op
        if isinstance(op, ast.UAdd):
            return self.build(node.operand)
        if isinstance(op, ast.USub):
            a = self.build(node.operand)
            if a.is_const:
                return _Const(-a.c)
            if isinstance(a, _Neg):
                return a.a
            return _Neg(a)
        sym = "not" if isinstance(op, ast.Not) else "~"
        raise ExpressionError(f"'{sym}' is not allowed: {self.seg(node)}")

    def binary(self, node) -> _Node:
        op = type(node.op)
        if op is ast.BitXor:
            raise ExpressionError(f"'^' is not allowed: use ** for powers ({self.seg(node)})")
        if op not in _BINOPS:
            sym = _BAD_BINOPS.get(op, op.__name__)
            raise ExpressionError(
                f"operator '{sym}' is not allowed (use + - * / **): {self.seg(node)}")
        a = self.build(node.left)
        b = self.build(node.right)
        if op is ast.Pow:
            return self.power(node, a, b)
        if a.is_const and b.is_const:
            if op is ast.Div and b.c == 0.0:
                raise ExpressionError(f"division by zero in {self.seg(node)}")
            return self.fold({ast.Add: _Add, ast.Sub: _Sub, ast.Mult: _Mul,
                              ast.Div: _Div}[op](a, b), node)
        if op is ast.Add:
            if b.is_const:
                return _AddConst(a, b.c)
            if a.is_const:
                return _AddConst(b, a.c)
            return _Add(a, b)
        if op is ast.Sub:
            if b.is_const:
                return _AddConst(a, -b.c)
            if a.is_const:
                return _RSubConst(b, a.c)
            return _Sub(a, b)
        if op is ast.Mult:
            if b.is_const:
                return _MulConst(a, b.c)
            if a.is_const:
                return _MulConst(b, a.c)
            return _Mul(a, b)
        # division
        if b.is_const:
            if b.c == 0.0:
                raise ExpressionError(f"division by zero in {self.seg(node)}")
            return _DivConst(a, b.c)
        if a.is_const:
            return _RDivConst(b, a.c)
        return _Div(a, b)

    def power(self, node, a: _Node, b: _Node) -> _Node:
        if b.is_const:
            n = b.c
            if abs(n) > MAX_EXPONENT:
                raise ExpressionError(
                    f"exponent {_fmt(n)} is too large (limit {_fmt(MAX_EXPONENT)}): "
                    f"{self.seg(node)}")
            if a.is_const:
                return self.fold(_PowConst(a, n), node)
            if n == 1.0:
                return a
            return _PowConst(a, n)
        if a.is_const and a.c <= 0.0:
            raise ExpressionError(
                f"a power with a non-constant exponent needs a positive base, "
                f"got {_fmt(a.c)}: {self.seg(node)}")
        return _Pow(a, b)

    def call(self, node) -> _Node:
        func = node.func
        if not isinstance(func, ast.Name):
            if type(func) in _FORBIDDEN:
                raise ExpressionError(self.forbidden(func))
            raise ExpressionError(
                f"{self.seg(func)} is not a function (use * to multiply); "
                f"function calls are only allowed for: {_FUNCTION_LIST}")
        name = func.id
        if name not in FUNCTIONS:
            if name == self.variable or name in CONSTANTS or name in self.parameters:
                raise ExpressionError(
                    f"{name!r} is not a function (use * to multiply, e.g. {name}*(...))")
            msg = f"function {name!r} is not allowed"
            import difflib
            close = difflib.get_close_matches(name, FUNCTIONS, n=1)
            if close:
                msg += f"; did you mean {close[0]!r}?"
            raise ExpressionError(f"{msg} (function calls are only allowed for: "
                                  f"{_FUNCTION_LIST})")
        if node.keywords:
            raise ExpressionError(
                f"keyword arguments are not allowed, pass arguments by position: "
                f"{self.seg(node)}")
        if any(isinstance(a, ast.Starred) for a in node.args):
            raise ExpressionError(f"starred arguments are not allowed: {self.seg(node)}")
        arity = 2 if name in _FUNCS2 else 1
        if len(node.args) != arity:
            plural = "s" if arity != 1 else ""
            raise ExpressionError(
                f"{name}() takes {arity} argument{plural}, got {len(node.args)}: "
                f"{self.seg(node)}")
        args = [self.build(a) for a in node.args]
        built = _Call1(name, *args) if arity == 1 else _Call2(name, *args)
        if all(a.is_const for a in args):
            return self.fold(built, node)
        return built


_ADDITIVE = (ast.Add, ast.Sub)
_MULTIPLICATIVE = (ast.Mult, ast.Div)


def _same_chain(parent, child) -> bool:
    """``child`` continues ``parent``'s flat chain: ``a + b - c`` is one level, not three
    (Python's tree nests a left-associative chain one level per operator)."""
    if not (isinstance(parent, ast.BinOp) and isinstance(child, ast.BinOp)
            and child is parent.left):
        return False
    return any(isinstance(parent.op, group) and isinstance(child.op, group)
               for group in (_ADDITIVE, _MULTIPLICATIVE))


def _check_depth(tree) -> None:
    """Reject trees nested deeper than MAX_DEPTH, iteratively (no recursion). A flat chain
    of ``+ -`` or of ``* /`` is one level (its length is bounded by MAX_LENGTH)."""
    stack = [(tree, 0, 0)]
    while stack:
        node, depth, height = stack.pop()
        if depth > MAX_DEPTH:
            raise ExpressionError(
                f"expression is nested too deeply (more than {MAX_DEPTH} levels)")
        if height > MAX_CHAIN:
            raise ExpressionError(f"expression has more than {MAX_CHAIN} operations in a row "
                                  "(a sum or product of that many terms); split it")
        for child in ast.iter_child_nodes(node):
            if not isinstance(child, _NOT_EXPR):
                stack.append((child, depth if _same_chain(node, child) else depth + 1,
                              height + 1))


def _compile(text, variable: str | None, allow_unknown: bool, parameters=None):
    """Return ``(root, source, compiler)`` for expression text or a number; ``parameters``
    (name → number) are named constants, folded like ``pi``."""
    if isinstance(text, (bool, np.bool_)) or not isinstance(text, (str, numbers.Real)):
        raise ExpressionError(f"expected a number or an expression, got {_describe(text)}")
    if not isinstance(text, str):
        try:
            v = float(text)
        except OverflowError:
            v = math.inf
        source = str(int(text)) if isinstance(text, numbers.Integral) else repr(v)
        if not math.isfinite(v):
            shown = source if len(source) <= 30 else "a number too large for a float"
            raise ExpressionError(f"expected a finite number, got {shown}")
        return _Const(v), source, _Compiler(source, variable, allow_unknown, parameters)

    source = text
    if len(text) > MAX_LENGTH:
        raise ExpressionError(
            f"expression is too long ({len(text)} characters, limit {MAX_LENGTH})")
    if not text.strip():
        raise ExpressionError("empty expression")
    if "#" in text:
        raise ExpressionError("comments ('#') are not allowed in an expression")
    # Line breaks (YAML block scalars) and tabs become plain spaces, one for one, so that
    # column numbers still refer to the original text.
    norm = "".join(" " if ch.isspace() else ch for ch in text)
    lead = len(norm) - len(norm.lstrip())
    body = norm.strip()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            tree = ast.parse(body, mode="eval")
    except SyntaxError as exc:
        msg = exc.msg or "invalid syntax"
        off = exc.offset
        if off is None:
            raise ExpressionError(f"syntax error: {msg}") from None
        if off < 1 or off > len(body):
            raise ExpressionError(f"syntax error at end of expression: {msg}") from None
        raise ExpressionError(f"syntax error at column {off + lead}: {msg}") from None
    except (RecursionError, MemoryError):
        raise ExpressionError("expression is too complex to parse") from None
    except ValueError as exc:
        raise ExpressionError(f"syntax error: {exc}") from None

    _check_depth(tree.body)
    compiler = _Compiler(body, variable, allow_unknown, parameters)
    try:
        root = compiler.build(tree.body)
    except RecursionError:  # pragma: no cover - depth is bounded above
        raise ExpressionError("expression is too complex") from None
    return root, source, compiler


# --------------------------------------------------------------------------- public API


@frozen(eq=False)
class Jet:
    """Value and exact first and second derivatives of an expression.

    Attributes
    ----------
    value, d1, d2 : numpy.ndarray
        Float arrays of the shape of the samples passed to :meth:`Expression.jet`
        (0-d for a scalar); ``d1`` and ``d2`` are the first and second derivatives with
        respect to the expression's variable.
    """

    value: np.ndarray
    d1: np.ndarray
    d2: np.ndarray


def _as_output(x, shape, *taken):
    """``x`` as a float array of ``shape`` that is not one of the arrays in ``taken``.

    Nodes may return scalars (derivatives that are constant) and may share arrays between
    value and derivatives (``exp``) or with the input (the bare variable); the arrays
    handed to the caller are always distinct and never the caller's own.
    """
    if (isinstance(x, np.ndarray) and x.shape == shape and x.dtype == np.float64
            and not any(x is other for other in taken)):
        return x
    return np.array(np.broadcast_to(np.asarray(x, dtype=float), shape), dtype=float)


@frozen
class Expression:
    """An immutable compiled expression of one variable.

    Create it with :func:`parse_expression`.

    Attributes
    ----------
    source : str
        The original text (for a number, its ``repr``).
    variable : str
        The name of the independent variable.
    is_constant : bool
        True if the variable does not occur in the text.
    """

    source: str
    variable: str
    is_constant: bool
    _root: _Node = field(repr=False, compare=False)

    def _samples(self, t):
        x = np.asarray(t, dtype=float)
        return x, x.shape

    def _raise(self, x, ctx, comps):
        best = None
        for mask, reason in ctx.problems:
            m = np.broadcast_to(mask, ctx.shape).ravel()
            i = int(np.argmax(m))
            if best is None or i < best[0]:
                best = (i, reason)
        for arr, label in comps:
            bad = ~np.isfinite(arr.ravel())
            if bad.any():
                i = int(np.argmax(bad))
                if best is None or i < best[0]:
                    best = (i, f"{label} is not finite")
        if best is None:
            return
        i, reason = best
        flat = x.ravel()
        at = float(flat[i]) if flat.size else None
        raise EvaluationError(reason, i, at)

    def jet(self, t) -> Jet:
        """Evaluate the value and its exact first and second derivatives.

        Parameters
        ----------
        t : float or array_like
            Samples of the variable, any shape.

        Returns
        -------
        Jet
            ``value``, ``d1``, ``d2``: float arrays of shape ``np.shape(t)``.

        Raises
        ------
        EvaluationError
            If the value or a derivative is undefined or not finite at some sample
            (including a non-finite sample); ``index`` is the first such sample in the
            flattened array.
        """
        x, shape = self._samples(t)
        ctx = _Ctx(shape)
        root = self._root
        with np.errstate(all="ignore"):
            if not self.is_constant and not np.isfinite(x).all():
                ctx.check(~np.isfinite(x), f"{self.variable} is not finite")
            if root.is_const:
                v, d1, d2 = np.full(shape, root.c), np.zeros(shape), np.zeros(shape)
            else:
                v, d1, d2 = root.jet(x, ctx)
                v = _as_output(v, shape, x)
                d1 = _as_output(d1, shape, x, v)
                d2 = _as_output(d2, shape, x, v, d1)
            if ctx.problems or not (np.isfinite(v).all() and np.isfinite(d1).all()
                                    and np.isfinite(d2).all()):
                self._raise(x, ctx, [(v, "value"), (d1, "first derivative"),
                                     (d2, "second derivative")])
        return Jet(v, d1, d2)

    def __call__(self, t) -> np.ndarray:
        """Evaluate the value only (no derivatives, so e.g. ``sqrt(t)`` at 0 is fine).

        Parameters
        ----------
        t : float or array_like
            Samples of the variable, any shape.

        Returns
        -------
        numpy.ndarray
            Float array of shape ``np.shape(t)``.

        Raises
        ------
        EvaluationError
            If the value is undefined or not finite at some sample.
        """
        x, shape = self._samples(t)
        ctx = _Ctx(shape)
        root = self._root
        with np.errstate(all="ignore"):
            if not self.is_constant and not np.isfinite(x).all():
                ctx.check(~np.isfinite(x), f"{self.variable} is not finite")
            if root.is_const:
                v = np.full(shape, root.c)
            else:
                v = _as_output(root.value(x, ctx), shape, x)
            if ctx.problems or not np.isfinite(v).all():
                self._raise(x, ctx, [(v, "value")])
        return v


def parse_expression(text, variable: str = "t", parameters=None) -> Expression:
    """Parse expression text (or a number) into an :class:`Expression`.

    Parameters
    ----------
    text : str, int or float
        The expression, e.g. ``"300 + 50*sin(t)"``; an int or float (not a bool) gives a
        constant expression.
    variable : str, optional
        Name of the independent variable, any Python identifier (e.g. ``"θ1"``);
        default ``"t"``.  It may not be ``pi``, ``e`` or a function name.
    parameters : mapping of str to float, optional
        Named constants (a linkage file's ``parameters:``), folded like ``pi``; the caller
        keeps them from shadowing the variable, the constants and the functions.

    Returns
    -------
    Expression

    Raises
    ------
    ExpressionError
        If the text is empty, too long (:data:`MAX_LENGTH`), too deeply nested
        (:data:`MAX_DEPTH`), not valid syntax, uses a construct or name that is not
        allowed, has a constant exponent larger than :data:`MAX_EXPONENT`, or has a
        constant part that overflows or is undefined; or if ``text`` is of another type.
    """
    var = _check_variable(variable)
    root, source, compiler = _compile(text, var, allow_unknown=False, parameters=parameters)
    return Expression(source, var, not compiler.uses_variable, root)


def free_names(text, parameters=None) -> set[str]:
    """Names in an expression that are neither constants nor allowed functions.

    Used to find the joint variable of e.g. ``"theta1 - pi/2"``.  Names are returned in
    Python's NFKC-normalised form.

    Parameters
    ----------
    text : str, int or float
        The expression.
    parameters : mapping of str to float, optional
        Named constants, which are not free names.

    Returns
    -------
    set of str
        For example ``{"theta1"}``; ``t`` counts as a free name here.

    Raises
    ------
    ExpressionError
        Under the same rules as :func:`parse_expression`, except that unknown names are
        allowed (calls of unknown functions are not).
    """
    _root, _source, compiler = _compile(text, None, allow_unknown=True, parameters=parameters)
    return set(compiler.names)


def constant_value(text, parameters=None) -> float:
    """The value of a constant expression such as ``"-pi/2"``.

    Parameters
    ----------
    text : str, int or float
        The expression; it may not contain any variable.
    parameters : mapping of str to float, optional
        Named constants it may use besides ``pi`` and ``e``.

    Returns
    -------
    float

    Raises
    ------
    ExpressionError
        If the text is not a valid expression, or contains a name other than ``pi`` and
        ``e`` (such as ``t``).
    """
    root, _source, _compiler = _compile(text, None, allow_unknown=False, parameters=parameters)
    assert root.is_const
    return root.c
