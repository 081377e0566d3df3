"""Tests of kinacc.model.expression: safe parsing, exact jets, rejections and evaluation errors."""

from __future__ import annotations

import ast
import builtins
import dataclasses
import math
import pickle
import time

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from kinacc.model.expression import (
    FUNCTIONS,
    MAX_DEPTH,
    MAX_LENGTH,
    EvaluationError,
    Expression,
    ExpressionError,
    Jet,
    constant_value,
    free_names,
    parse_expression,
)

LN2 = math.log(2.0)
LN10 = math.log(10.0)

T = np.linspace(-2.5, 2.5, 40)      # general grid (does not contain 0.5)
TP = np.linspace(0.2, 3.0, 29)      # positive grid
T2 = np.linspace(-1.8, 1.8, 37)     # inside (-2, 2) for asin(t/2), acos(t/2)
TT = np.linspace(-1.2, 1.2, 25)     # for tan
TA = np.linspace(-1.4, 1.4, 29)     # cos(t) > 0, away from the atan2 branch cut


def _h(t):
    return np.sqrt(5 * t * t + 4 * t + 1)


# (text, value, first derivative, second derivative, sample grid); the reference
# functions are written by hand.
CASES = [
    ("300 + 50*sin(t)", lambda t: 300 + 50 * np.sin(t), lambda t: 50 * np.cos(t),
     lambda t: -50 * np.sin(t), T),
    ("2*pi*t", lambda t: 2 * np.pi * t, lambda t: 2 * np.pi + 0 * t, lambda t: 0 * t, T),
    ("cos(3*t)", lambda t: np.cos(3 * t), lambda t: -3 * np.sin(3 * t),
     lambda t: -9 * np.cos(3 * t), T),
    ("tan(t)", np.tan, lambda t: 1 / np.cos(t) ** 2,
     lambda t: 2 * np.tan(t) / np.cos(t) ** 2, TT),
    ("asin(t/2)", lambda t: np.arcsin(t / 2), lambda t: 1 / np.sqrt(4 - t * t),
     lambda t: t / (4 - t * t) ** 1.5, T2),
    ("acos(t/2)", lambda t: np.arccos(t / 2), lambda t: -1 / np.sqrt(4 - t * t),
     lambda t: -t / (4 - t * t) ** 1.5, T2),
    ("atan(t)", np.arctan, lambda t: 1 / (1 + t * t), lambda t: -2 * t / (1 + t * t) ** 2, T),
    ("atan2(sin(t), 2*cos(t))", lambda t: np.arctan2(np.sin(t), 2 * np.cos(t)),
     lambda t: 2 / (1 + 3 * np.cos(t) ** 2),
     lambda t: 12 * np.sin(t) * np.cos(t) / (1 + 3 * np.cos(t) ** 2) ** 2, TA),
    ("atan2(1, t)", lambda t: np.arctan2(1, t), lambda t: -1 / (1 + t * t),
     lambda t: 2 * t / (1 + t * t) ** 2, T),
    ("sinh(t) + cosh(2*t)", lambda t: np.sinh(t) + np.cosh(2 * t),
     lambda t: np.cosh(t) + 2 * np.sinh(2 * t), lambda t: np.sinh(t) + 4 * np.cosh(2 * t), T),
    ("tanh(t)", np.tanh, lambda t: 1 - np.tanh(t) ** 2,
     lambda t: -2 * np.tanh(t) * (1 - np.tanh(t) ** 2), T),
    ("exp(-t)*sin(2*t)", lambda t: np.exp(-t) * np.sin(2 * t),
     lambda t: np.exp(-t) * (2 * np.cos(2 * t) - np.sin(2 * t)),
     lambda t: np.exp(-t) * (-3 * np.sin(2 * t) - 4 * np.cos(2 * t)), T),
    ("log(1 + t**2)", lambda t: np.log(1 + t * t), lambda t: 2 * t / (1 + t * t),
     lambda t: 2 * (1 - t * t) / (1 + t * t) ** 2, T),
    ("log10(t)", np.log10, lambda t: 1 / (t * LN10), lambda t: -1 / (t * t * LN10), TP),
    ("sqrt(1 + t*t)", lambda t: np.sqrt(1 + t * t), lambda t: t / np.sqrt(1 + t * t),
     lambda t: 1 / np.sqrt(1 + t * t) ** 3, T),
    ("abs(t - 0.5)", lambda t: np.abs(t - 0.5), lambda t: np.sign(t - 0.5), lambda t: 0 * t, T),
    ("hypot(t, 3)", lambda t: np.hypot(t, 3), lambda t: t / np.hypot(t, 3),
     lambda t: 9 / np.hypot(t, 3) ** 3, T),
    ("hypot(t, 2*t + 1)", _h, lambda t: (5 * t + 2) / _h(t), lambda t: 1 / _h(t) ** 3, T),
    ("radians(90*t)", lambda t: np.pi / 2 * t, lambda t: np.pi / 2 + 0 * t, lambda t: 0 * t, T),
    ("degrees(t)", lambda t: t * 180 / np.pi, lambda t: 180 / np.pi + 0 * t, lambda t: 0 * t, T),
    ("(t - 3)**3", lambda t: (t - 3) ** 3, lambda t: 3 * (t - 3) ** 2, lambda t: 6 * (t - 3), T),
    ("t**2.5", lambda t: t ** 2.5, lambda t: 2.5 * t ** 1.5, lambda t: 3.75 * t ** 0.5, TP),
    ("t**-2", lambda t: t ** -2.0, lambda t: -2 * t ** -3.0, lambda t: 6 * t ** -4.0, TP),
    ("1/(1 + t**2)", lambda t: 1 / (1 + t * t), lambda t: -2 * t / (1 + t * t) ** 2,
     lambda t: (6 * t * t - 2) / (1 + t * t) ** 3, T),
    ("t**t", lambda t: t ** t, lambda t: t ** t * (np.log(t) + 1),
     lambda t: t ** t * ((np.log(t) + 1) ** 2 + 1 / t), TP),
    ("2**t", lambda t: 2.0 ** t, lambda t: 2.0 ** t * LN2, lambda t: 2.0 ** t * LN2 ** 2, T),
    ("e**t", np.exp, np.exp, np.exp, T),
    ("-t**2 + t/3 - 7", lambda t: -t * t + t / 3 - 7, lambda t: -2 * t + 1 / 3,
     lambda t: -2 + 0 * t, T),
    ("2*t**3 - 4*t*t + t - 5", lambda t: 2 * t ** 3 - 4 * t * t + t - 5,
     lambda t: 6 * t * t - 8 * t + 1, lambda t: 12 * t - 8, T),
    ("sin(t)**2 + cos(t)**2", lambda t: 1 + 0 * t, lambda t: 0 * t, lambda t: 0 * t, T),
]


def test_cases_cover_every_function():
    used = set()
    for text, *_ in CASES:
        used |= {n.func.id for n in ast.walk(ast.parse(text, mode="eval"))
                 if isinstance(n, ast.Call)}
    assert used == set(FUNCTIONS)


def _close(actual, expected, rtol=1e-12):
    expected = np.broadcast_to(expected, np.shape(actual))
    scale = max(1.0, float(np.max(np.abs(expected))))
    np.testing.assert_allclose(actual, expected, rtol=rtol, atol=rtol * scale)


@pytest.mark.parametrize("text, f, df, d2f, grid", CASES, ids=[c[0] for c in CASES])
def test_values_and_exact_derivatives(text, f, df, d2f, grid):
    expr = parse_expression(text)
    jet = expr.jet(grid)
    assert jet.value.shape == jet.d1.shape == jet.d2.shape == grid.shape
    _close(jet.value, f(grid))
    _close(expr(grid), f(grid))
    _close(jet.d1, df(grid))
    _close(jet.d2, d2f(grid))


@pytest.mark.parametrize("text, f, df, d2f, grid", CASES, ids=[c[0] for c in CASES])
def test_derivatives_agree_with_finite_differences(text, f, df, d2f, grid):
    expr = parse_expression(text)
    jet = expr.jet(grid)
    scale = max(1.0, *(float(np.max(np.abs(a))) for a in (jet.value, jet.d1, jet.d2)))
    # First derivative: central difference, h = 1e-4.  Truncation error is
    # h^2 |f'''| / 6 ~ 1.7e-9 |f'''| and rounding error ~ eps |f| / h ~ 2e-12 |f|; on these
    # grids |f'''| stays below a few hundred times `scale`'s order, so 1e-6 * scale holds
    # with a wide margin while any wrong formula is off by O(scale).
    h = 1e-4
    fd1 = (expr(grid + h) - expr(grid - h)) / (2 * h)
    np.testing.assert_allclose(jet.d1, fd1, rtol=0, atol=1e-6 * scale)
    # Second derivative: central difference of the exact d1 (same error analysis) ...
    fd2 = (expr.jet(grid + h).d1 - expr.jet(grid - h).d1) / (2 * h)
    np.testing.assert_allclose(jet.d2, fd2, rtol=0, atol=1e-6 * scale)
    # ... and the second difference of values alone, h = 1e-3: truncation h^2 |f''''| / 12
    # ~ 8e-8 |f''''|, rounding ~ 4 eps |f| / h^2 ~ 1e-9 |f|, hence the looser 1e-4.
    h = 1e-3
    sd2 = (expr(grid + h) - 2 * expr(grid) + expr(grid - h)) / (h * h)
    np.testing.assert_allclose(jet.d2, sd2, rtol=0, atol=1e-4 * scale)


def test_negative_base_integer_power():
    jet = parse_expression("(t-3)**3").jet(1.0)
    assert float(jet.value) == -8.0
    assert float(jet.d1) == 12.0
    assert float(jet.d2) == -12.0
    jet = parse_expression("t**-1").jet(-2.0)
    assert (float(jet.value), float(jet.d1), float(jet.d2)) == (-0.5, -0.25, -0.25)


def test_low_powers_are_exact():
    t = np.array([-1.5, 0.0, 2.0])
    j0 = parse_expression("t**0").jet(t)
    assert np.all(j0.value == 1) and np.all(j0.d1 == 0) and np.all(j0.d2 == 0)
    j1 = parse_expression("t**1").jet(t)
    assert np.array_equal(j1.value, t) and np.all(j1.d1 == 1) and np.all(j1.d2 == 0)
    j2 = parse_expression("t**2").jet(t)
    assert np.array_equal(j2.value, t * t)
    assert np.array_equal(j2.d1, 2 * t) and np.all(j2.d2 == 2)


def test_shapes_and_scalars():
    expr = parse_expression("t*t + 1")
    j = expr.jet(2.0)
    assert isinstance(j, Jet)
    assert j.value.shape == () and float(j.value) == 5.0 and float(j.d1) == 4.0
    assert float(j.d2) == 2.0
    grid = np.arange(6.0).reshape(2, 3)
    j = expr.jet(grid)
    assert j.value.shape == j.d1.shape == j.d2.shape == (2, 3)
    assert expr(grid).shape == (2, 3)
    assert expr([1, 2]).tolist() == [2.0, 5.0]
    c = parse_expression("pi/2")
    assert c.is_constant and not expr.is_constant
    j = c.jet(grid)
    assert j.value.shape == (2, 3) and np.all(j.value == np.pi / 2)
    assert np.all(j.d1 == 0) and np.all(j.d2 == 0)
    assert c(1.0).shape == ()


def test_results_do_not_alias_the_input():
    t = np.array([1.0, 2.0])
    j = parse_expression("t").jet(t)
    v = parse_expression("t")(t)
    t[0] = 99.0
    assert j.value[0] == 1.0 and v[0] == 1.0
    assert np.all(j.d1 == 1.0) and np.all(j.d2 == 0.0)
    j = parse_expression("exp(t)").jet(t)       # exp' = exp'' = exp: still three arrays
    j.d1[0] = 0.0
    assert j.value[0] != 0.0 and j.d2[0] != 0.0


def test_numbers_are_constant_expressions():
    for value in (300, 2.5, -1):
        expr = parse_expression(value)
        assert expr.is_constant
        assert np.all(expr.jet([0.0, 1.0]).value == value)
    assert parse_expression(300).source == "300"
    for bad, fragment in ((True, "boolean"), (None, "expected a number"),
                          ([1], "expected a number"), (float("nan"), "finite"),
                          (float("inf"), "finite")):
        with pytest.raises(ExpressionError, match=fragment):
            parse_expression(bad)


def test_expression_is_immutable():
    expr = parse_expression("t + 1")
    assert isinstance(expr, Expression)
    assert expr.source == "t + 1" and expr.variable == "t"
    assert expr == parse_expression("t + 1") and hash(expr) == hash(parse_expression("t + 1"))
    with pytest.raises(dataclasses.FrozenInstanceError):
        expr.source = "t"


def test_multiline_and_leading_space():
    expr = parse_expression("  300 +\n  50*sin(t)\n")
    assert float(expr(0.0)) == 300.0
    with pytest.raises(ExpressionError, match="column 6"):  # the "*"
        parse_expression("  t +* 2")
    with pytest.raises(ExpressionError, match="syntax error"):
        parse_expression("sin(t")


def test_parsing_never_evaluates_or_compiles_code(monkeypatch):
    real_compile = builtins.compile

    def only_ast(source, filename, mode, flags=0, *args, **kwargs):
        assert flags & ast.PyCF_ONLY_AST, "compile() called for code, not just a tree"
        return real_compile(source, filename, mode, flags, *args, **kwargs)

    def no_eval(*args, **kwargs):
        raise AssertionError("eval() called")

    monkeypatch.setattr(builtins, "compile", only_ast)
    monkeypatch.setattr(builtins, "eval", no_eval)
    monkeypatch.setattr(builtins, "exec", no_eval)
    expr = parse_expression("300 + 50*sin(t) + t**t - atan2(t, 2)")
    expr.jet([1.0, 2.0])
    with pytest.raises(ExpressionError):
        parse_expression("__import__('os').system('echo hacked')")


# --------------------------------------------------------------------------- rejections

REJECTIONS = [
    ("__import__('os')", "'__import__' is not allowed"),
    ("__import__('os').system('ls')", "attribute access is not allowed"),
    ("os.system", "attribute access is not allowed"),
    ("t.real", "attribute access is not allowed"),
    ("(lambda: 1)()", "lambda"),
    ("[t for t in x]", "comprehensions are not allowed"),
    ("t if t else 1", "conditional expressions"),
    ("t > 1", "comparisons are not allowed"),
    ("t and 1", "boolean operators"),
    ("(y := t)", "assignment expressions"),
    ("t[0]", "subscripts"),
    ("f'{t}'", "f-strings"),
    ("sin(*t)", "starred"),
    ("sin(t, 1)", "sin() takes 1 argument, got 2"),
    ("atan2(t)", "atan2() takes 2 arguments, got 1"),
    ("sin(x=t)", "keyword arguments are not allowed"),
    ("foo(t)", "function 'foo' is not allowed"),
    ("foo(t)", "function calls are only allowed for: sin, cos"),
    ("t(2)", "'t' is not a function"),
    ("x + 1", "name 'x' is not allowed (use t, pi, e or one of: sin, cos"),
    ("sin + 1", "must be called"),
    ("9**9**9", "exponent 387420489 is too large (limit 100)"),
    ("2**1000", "exponent 1000 is too large"),
    ("t**-101", "exponent -101 is too large"),
    ("1e200**2", "constant overflows"),
    ("1/0", "division by zero"),
    ("t/(1-1)", "division by zero"),
    ("sqrt(-1)", "sqrt of a negative number"),
    ("(-8)**(1/3)", "non-integer power"),
    ("(-2)**t", "positive base"),
    ("'abc'", "strings are not allowed"),
    ("b'abc'", "bytes are not allowed"),
    ("None", "is not allowed"),
    ("1j", "complex numbers are not allowed"),
    ("True", "booleans are not allowed"),
    ("t ^ 2", "use ** for powers"),
    ("t % 2", "operator '%' is not allowed"),
    ("not t", "'not' is not allowed"),
    ("1, 2", "tuples are not allowed"),
    ("t # comment", "comments"),
    ("", "empty expression"),
    ("   \n ", "empty expression"),
    ("t" + " " * 999 + "1", "too long (1001 characters, limit 1000)"),
    ("sin(" * 60 + "t" + ")" * 60, f"nested too deeply (more than {MAX_DEPTH} levels)"),
    ("-" * 60 + "t", "nested too deeply"),
    ("sine(t)", "did you mean 'sin'?"),
    ("2 t", "syntax error at column"),
    ("1 +", "syntax error"),
]


@pytest.mark.parametrize("text, fragment", REJECTIONS, ids=[r[0][:30] for r in REJECTIONS])
def test_rejections(text, fragment):
    with pytest.raises(ExpressionError) as info:
        parse_expression(text)
    message = str(info.value)
    assert fragment in message
    assert "\n" not in message


def test_limits_are_inclusive():
    assert len("t" + " " * (MAX_LENGTH - 1)) == MAX_LENGTH
    parse_expression("t" + " " * (MAX_LENGTH - 1))
    deep = parse_expression("sin(" * MAX_DEPTH + "t" + ")" * MAX_DEPTH)
    assert math.isfinite(float(deep(1.0)))
    parse_expression("(" * 60 + "t" + ")" * 60)      # parentheses add no depth
    assert float(parse_expression("t**100")(1.0)) == 1.0
    assert constant_value("9**9") == 387420489.0


def test_huge_expressions_are_rejected_quickly():
    start = time.perf_counter()
    for text in ("9**9**9**9", "(9**9)**(9**9)", "10**10**10", "-" * 999 + "t",
                 "1" * 1001, "(" * 500 + ")" * 500):
        with pytest.raises(ExpressionError):
            parse_expression(text)
    assert time.perf_counter() - start < 1.0


# --------------------------------------------------------------------------- evaluation errors


def test_division_by_zero_index():
    with pytest.raises(EvaluationError) as info:
        parse_expression("1/(t-1)").jet([0.0, 1.0, 2.0])
    err = info.value
    assert err.index == 1 and "division" in err.reason and str(err) == err.reason
    assert err.at == 1.0
    with pytest.raises(EvaluationError) as info:
        parse_expression("1/(t-1)")([0.0, 1.0, 2.0])
    assert info.value.index == 1


@pytest.mark.parametrize("text, t, index, fragment", [
    ("sqrt(t)", [-1.0], 0, "sqrt of a negative number"),
    ("log(t)", [0.0], 0, "log of a non-positive number"),
    ("log10(t)", [1.0, -3.0], 1, "log10 of a non-positive number"),
    ("asin(t)", 2.0, 0, "asin outside [-1, 1]"),
    ("acos(t)", [0.5, -1.5], 1, "acos outside [-1, 1]"),
    ("sqrt(t)", [4.0, 0.0], 1, "derivative of sqrt undefined at 0"),
    ("asin(t)", [0.0, 1.0], 1, "derivative of asin"),
    ("t**0.5", [1.0, 0.0], 1, "derivative"),
    ("t**-2", [1.0, 0.0], 1, "division by zero"),
    ("t**1.5", [-1.0], 0, "non-integer power"),
    ("t**t", [1.0, 0.0], 1, "positive base"),
    ("atan2(t, t)", [1.0, 0.0], 1, "atan2(0, 0)"),
    ("hypot(t, 0)", [1.0, 0.0], 1, "derivative of hypot"),
    ("exp(t)", [1.0, 1000.0], 1, "not finite"),
    ("exp(exp(t))", [1.0, 7.0, 8.0], 1, "not finite"),
    ("t + 1", [0.0, np.nan], 1, "t is not finite"),
])
def test_evaluation_errors(text, t, index, fragment):
    with pytest.raises(EvaluationError) as info:
        parse_expression(text).jet(t)
    assert info.value.index == index
    assert fragment in info.value.reason


def test_first_offending_sample_is_reported():
    # The division fails at index 2 and the sqrt at index 0; index 0 is reported.
    with pytest.raises(EvaluationError) as info:
        parse_expression("1/(t-1) + sqrt(t-3)").jet([2.0, 5.0, 1.0])
    assert info.value.index == 0 and "sqrt" in info.value.reason
    # Index into the flattened array.
    with pytest.raises(EvaluationError) as info:
        parse_expression("log(t)").jet([[1.0, 2.0], [3.0, -4.0]])
    assert info.value.index == 3


def test_value_only_call_needs_no_derivative():
    assert parse_expression("sqrt(t)")([0.0, 4.0]).tolist() == [0.0, 2.0]
    with pytest.raises(EvaluationError):
        parse_expression("sqrt(t)").jet([0.0, 4.0])


def test_evaluation_error_pickles():
    err = pickle.loads(pickle.dumps(EvaluationError("division by zero", 3, 1.0)))
    assert (err.reason, err.index, err.at, str(err)) == ("division by zero", 3, 1.0,
                                                       "division by zero")
    assert isinstance(err, ArithmeticError)


# --------------------------------------------------------------------------- names, constants


def test_free_names():
    assert free_names("theta1 - pi/2") == {"theta1"}
    assert free_names("θ1") == {"θ1"}
    assert free_names("sin(t) + a*b - e") == {"t", "a", "b"}
    assert free_names("2*pi") == set()
    for bad in ("9**9**9", "foo(q)", "q.x", "q ^ 2", ""):
        with pytest.raises(ExpressionError):
            free_names(bad)


def test_constant_value():
    assert constant_value("-pi/2") == -math.pi / 2
    assert constant_value("2**10") == 1024.0
    assert constant_value(3) == 3.0
    assert constant_value("sqrt(2)*cos(pi/4)") == pytest.approx(1.0, rel=1e-15)
    with pytest.raises(ExpressionError, match="'t' is not allowed"):
        constant_value("t")
    with pytest.raises(ExpressionError):
        constant_value("theta1 + 1")


def test_unicode_variable():
    expr = parse_expression("θ1 - pi/2", variable="θ1")
    jet = expr.jet(0.0)
    assert float(jet.value) == -math.pi / 2
    assert float(jet.d1) == 1.0 and float(jet.d2) == 0.0
    assert expr.variable == "θ1" and not expr.is_constant
    with pytest.raises(ExpressionError, match="'t' is not allowed"):
        parse_expression("t + θ1", variable="θ1")
    for bad in ("pi", "sin", "1x", "a b"):
        with pytest.raises(ExpressionError):
            parse_expression("1", variable=bad)


# --------------------------------------------------------------------------- property test


class _Undefined(Exception):
    """The reference declares the expression unusable at this point."""


_LEAVES = st.one_of(
    st.just(("t",)),
    st.floats(-4.0, 4.0, allow_nan=False).map(lambda x: ("num", round(x, 3))),
    st.integers(1, 5).map(lambda n: ("num", float(n))),
)


def _extend(children):
    return st.one_of(
        st.tuples(st.just("bin"), st.sampled_from("+-*/"), children, children),
        st.tuples(st.just("fn"), st.sampled_from(["sin", "cos"]), children),
        st.tuples(st.just("exp"), children),
        st.tuples(st.just("sqrt1"), children),
        st.tuples(st.just("pow"), children, st.integers(-2, 4)),
    )


TREES = st.recursive(_LEAVES, _extend, max_leaves=8)


def _text(node) -> str:
    kind = node[0]
    if kind == "t":
        return "t"
    if kind == "num":
        return f"({node[1]!r})" if node[1] < 0 else repr(node[1])
    if kind == "bin":
        return f"({_text(node[2])} {node[1]} {_text(node[3])})"
    if kind == "fn":
        return f"{node[1]}({_text(node[2])})"
    if kind == "exp":
        return f"exp({_text(node[1])})"
    if kind == "sqrt1":
        return f"sqrt(1 + ({_text(node[1])})**2)"
    return f"({_text(node[1])})**({node[2]})"


def _closure(node):
    """The same tree as a Python closure ``f(x, mags)`` over floats (independent of kinacc)."""
    kind = node[0]
    if kind == "t":
        return lambda x, mags: x
    if kind == "num":
        c = node[1]
        return lambda x, mags: c
    if kind == "bin":
        op, fa, fb = node[1], _closure(node[2]), _closure(node[3])

        def binary(x, mags):
            a, b = fa(x, mags), fb(x, mags)
            if op == "+":
                r = a + b
            elif op == "-":
                r = a - b
            elif op == "*":
                r = a * b
            else:
                if abs(b) < 1e-3:
                    raise _Undefined
                r = a / b
            mags.append(abs(r))
            return r
        return binary
    if kind == "fn":
        fn, fa = getattr(math, node[1]), _closure(node[2])

        def call(x, mags):
            r = fn(fa(x, mags))
            mags.append(abs(r))
            return r
        return call
    if kind == "exp":
        fa = _closure(node[1])

        def exp(x, mags):
            a = fa(x, mags)
            if abs(a) > 20:
                raise _Undefined
            r = math.exp(a)
            mags.append(r)
            return r
        return exp
    if kind == "sqrt1":
        fa = _closure(node[1])

        def sqrt1(x, mags):
            a = fa(x, mags)
            r = math.sqrt(1 + a * a)
            mags.append(r)
            return r
        return sqrt1
    fa, n = _closure(node[1]), node[2]

    def power(x, mags):
        a = fa(x, mags)
        if n < 0 and abs(a) < 1e-3:
            raise _Undefined
        r = a ** n
        mags.append(abs(r))
        return r
    return power


def _reference(f, x):
    mags = [abs(x)]
    try:
        r = f(x, mags)
    except (_Undefined, OverflowError, ZeroDivisionError):
        return None, None
    m = max(mags)
    if not math.isfinite(r) or m > 1e8:
        return None, None
    return r, m


_STEPS = (2e-3, 1e-3, 5e-4)


def _stencil_derivatives(f, t0, f0):
    """Five-point central differences of the reference ``f`` at ``t0``, for each step.

    Returns ``[(D1(h), D2(h)) for h in _STEPS]`` (both have truncation error O(h^4)), or
    None if the reference is undefined at a stencil point.
    """
    out = []
    for h in _STEPS:
        vals = []
        for k in (-2, -1, 1, 2):
            v, _ = _reference(f, t0 + k * h)
            if v is None:
                return None
            vals.append(v)
        m2, m1, p1, p2 = vals
        d1 = (m2 - 8 * m1 + 8 * p1 - p2) / (12 * h)
        d2 = (-m2 + 16 * m1 - 30 * f0 + 16 * p1 - p2) / (12 * h * h)
        out.append((d1, d2))
    return out


@settings(max_examples=200, deadline=None, derandomize=True)
@given(TREES)
def test_random_expressions_match_reference(tree):
    text = _text(tree)
    try:
        expr = parse_expression(text)
    except ExpressionError as exc:
        # Constant parts such as 1/(2-2) are rightly refused; so are oversized trees.
        msg = str(exc)
        expected = ("division by zero", "overflows", "too long", "too deeply")
        assert any(s in msg for s in expected), msg
        assume(False)
    ref = _closure(tree)
    checked = 0
    for t0 in (-1.7, -0.3, 0.4, 1.1, 2.5):
        value, mag = _reference(ref, t0)
        if value is None:
            continue
        # Value: rounding differences only (e.g. folding, a**n computed via a**(n-2)*a*a).
        assert abs(float(expr(t0)) - value) <= 1e-9 * (1 + mag), (text, t0)
        jet = expr.jet(t0)
        assert abs(float(jet.value) - value) <= 1e-9 * (1 + mag), (text, t0)
        fds = _stencil_derivatives(ref, t0, value)
        if fds is None:
            continue
        # Derivatives against finite differences of the *reference* values.  The error of
        # a 5-point stencil is ~h^4 f^(5)/30 (d1) or ~h^4 f^(6)/90 (d2), so halving h must
        # shrink the difference between successive estimates ~16x; where it does not (the
        # function is not resolved at these steps, e.g. sin of a fast-growing argument) the
        # point is skipped.  `floor` bounds the rounding error, ~eps*mag/h^order, with a
        # 100x margin.
        # A stencil that spans more than a tenth of the function's scale cannot resolve it
        # (sin of a fast-growing argument can alias into apparent convergence): skip.
        if abs(fds[-1][0]) * _STEPS[0] > 0.1 * (1 + abs(value)):
            continue
        ok = True
        for order, exact in ((1, float(jet.d1)), (2, float(jet.d2))):
            big_h, mid_h, small_h = (d[order - 1] for d in fds)
            floor = 1e-13 * (1 + mag) / _STEPS[-1] ** order
            e_big, e_small = abs(big_h - mid_h), abs(mid_h - small_h)
            converged = e_small <= floor or (
                4 * e_small <= e_big <= 64 * e_small
                and e_small <= 1e-4 * (1 + abs(small_h)))
            if not converged:
                ok = False
                break
            tol = e_small + floor + 1e-7 * (1 + abs(small_h))
            assert abs(exact - small_h) <= tol, (text, t0, order, exact, fds)
        checked += ok
    assume(checked > 0)
