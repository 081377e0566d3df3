"""Property tests: whatever file kinacc is given, the command line answers with a result or
one clean error — exit 0, 1 or 2, never a traceback, an "internal error" or a multi-line dump.

Three generators feed ``kinacc solve|compare FILE --intervals 4``: random YAML documents
(nested mappings, lists and scalars, keys drawn from the real format and from noise), random
mutations of the shipped files' data (keys deleted, renamed, values replaced by random scalars,
texts and expressions, list items dropped or repeated), and random edits of their text
(truncation, deleted or repeated lines, inserted YAML punctuation). A fourth property drives a
one-pair arm through the CLI with random valid expressions and checks that the JSON reports
exactly the expression's value and exact derivatives (:mod:`tests.test_expr` checks those
against an independent reference and finite differences).

Example counts are modest (the default run stays fast); ``-m slow`` runs many more.
"""

from __future__ import annotations

import copy
import json
import math

import numpy as np
import pytest
import yaml
from click.testing import CliRunner
from hypothesis import HealthCheck, assume, event, given, settings
from hypothesis import strategies as st

from kinacc.cli import main
from kinacc.input.catalog import linkage_dir
from kinacc.model.expression import ExpressionError, parse_expression
from tests.test_expr import TREES, _closure, _reference, _text

BASES = {name: (linkage_dir() / f"{name}.yaml").read_text(encoding="utf-8")
         for name in ("fanuc-200ib", "spherical-four-bar", "rssr")}
FAST = settings(max_examples=150, deadline=None,
                suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
MANY = settings(max_examples=1500, deadline=None,
                suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])

# --- what a run must look like --------------------------------------------------------------


def run_cli(path, command="solve", fmt="csv"):
    result = CliRunner().invoke(main, [command, str(path), "--intervals", "4", "--format", fmt],
                                catch_exceptions=True)
    check_contract(result, str(path))
    return result


def check_contract(result, path: str):
    """Exit 0 with output and nothing on stderr but ``kinacc: warning: `` lines (one a line;
    e.g. a deg file's input written in radians), or 1/2 with one to three lines on stderr, the
    first ``kinacc: error: `` naming the file (bad input) or the instant (analysis)."""
    assert result.exception is None or isinstance(result.exception, SystemExit), \
        repr(result.exception)
    assert result.exit_code in (0, 1, 2), result.output
    assert "Traceback" not in result.output
    if result.exit_code == 0:
        assert result.stdout
        assert all(line.startswith("kinacc: warning: ") for line in result.stderr.splitlines())
        return
    lines = result.stderr.splitlines()
    assert 1 <= len(lines) <= 3, result.stderr
    assert lines[0].startswith("kinacc: error: "), lines[0]
    assert "internal error" not in result.stderr, lines[0]
    assert result.stdout == ""
    if result.exit_code == 2:
        assert lines[0].startswith(f"kinacc: error: {path}"), lines[0]
    else:
        assert lines[0].startswith("kinacc: error: at t = "), lines[0]


# --- strategies -----------------------------------------------------------------------------
FORMAT_WORDS = ["name", "description", "units", "length", "angle", "time", "dh", "convention",
                "columns", "rows", "loop", "names", "motion", "start", "stop", "intervals",
                "end_effector", "position", "orientation", "matrix", "rpy", "euler", "axes",
                "angles", "axis", "inputs", "branch", "near", "tool", "base", "translation",
                "rotation", "pairs", "i", "theta", "d", "a", "alpha", "a_prev", "alpha_prev",
                "type", "pitch", "0-1", "1-2", "3-4", "4-1"]
VALUE_WORDS = ["mm", "cm", "m", "in", "rad", "deg", "s", "proximal", "distal", "R", "P", "H",
               "revolute", "-", "~", "", "yes", "no", "on", "null", ".nan", ".inf", "-.inf",
               "theta1", "theta2 - pi/2", "d3 + 100", "2*pi*t rad", "-80 deg", "0.35 m",
               "300 + 50*sin(t)", "1/(t - 1)", "sqrt(-t)", "9**9**9", "__import__('os')",
               "t.real", "lambda: 1", "sin(" * 60 + "t" + ")" * 60, "x" * 1200, "1e400",
               "350 ft", "350mm", "2024-01-01", "12", "-pi/2", "sqrt(2)/2", "\x1b[31m", "a\nb"]
SCALARS = st.one_of(
    st.none(), st.booleans(), st.integers(-10**6, 10**6), st.integers(),
    st.integers(2**1000, 2**1100),  # beyond the largest double
    st.floats(allow_nan=True, allow_infinity=True), st.floats(-1e3, 1e3),
    st.text(max_size=12), st.sampled_from(VALUE_WORDS),
)
KEYS = st.one_of(st.sampled_from(FORMAT_WORDS), st.text(max_size=8), st.integers(-3, 10))
DOCUMENTS = st.recursive(
    SCALARS,
    lambda inner: st.lists(inner, max_size=6) | st.dictionaries(KEYS, inner, max_size=6),
    max_leaves=40)
# a top level with the real keys, so that generation reaches past the first check
SHAPED = st.fixed_dictionaries(
    {"name": SCALARS, "units": st.one_of(DOCUMENTS, st.just({"length": "mm", "angle": "rad"})),
     "dh": DOCUMENTS, "motion": DOCUMENTS},
    optional={"description": SCALARS, "tool": DOCUMENTS, "base": DOCUMENTS})


def _dump(data, flow: bool) -> str:
    return yaml.safe_dump(data, default_flow_style=flow, allow_unicode=True, sort_keys=False)


def _paths(node, prefix=()):
    """Every (path) to a value inside nested dicts and lists."""
    out = []
    if isinstance(node, dict):
        for key, value in node.items():
            out.append(prefix + (key,))
            out.extend(_paths(value, prefix + (key,)))
    elif isinstance(node, list):
        for index, value in enumerate(node):
            out.append(prefix + (index,))
            out.extend(_paths(value, prefix + (index,)))
    return out


def _typo(key: str, draw) -> str:
    if not key:
        return draw(st.text(min_size=1, max_size=4))
    i = draw(st.integers(0, len(key) - 1))
    how = draw(st.sampled_from(["drop", "double", "swap", "case", "replace"]))
    if how == "drop":
        return key[:i] + key[i + 1:]
    if how == "double":
        return key[:i] + key[i] + key[i:]
    if how == "swap" and i + 1 < len(key):
        return key[:i] + key[i + 1] + key[i] + key[i + 2:]
    if how == "case":
        return key.upper()
    return key[:i] + draw(st.characters(codec="utf-8")) + key[i + 1:]


def _mutate(data, draw):
    """Apply one random mutation to ``data`` (nested dicts and lists), in place."""
    paths = _paths(data)
    path = draw(st.sampled_from(paths))
    parent = data
    for part in path[:-1]:
        parent = parent[part]
    last = path[-1]
    kind = draw(st.sampled_from(["delete", "replace", "replace", "rename", "repeat", "nest"]))
    if kind == "delete":
        del parent[last]
    elif kind == "replace":
        parent[last] = draw(st.one_of(SCALARS, DOCUMENTS))
    elif kind == "rename" and isinstance(parent, dict):
        value = parent.pop(last)
        parent[_typo(str(last), draw)] = value
    elif kind == "repeat" and isinstance(parent, list):
        parent.insert(last, copy.deepcopy(parent[last]))
    elif kind == "nest":
        parent[last] = [parent[last]]


PUNCTUATION = st.sampled_from(list(":-[]{},#&*!|>'\"%@`?~ \t\n") + ["\n  ", ": ", "- ", "&a ", "*a",
                                                                     "!!str ", "<<: ", "---\n"])


def _edit_text(text: str, draw) -> str:
    kind = draw(st.sampled_from(["truncate", "delete-line", "repeat-line", "insert", "replace-char"]))
    lines = text.splitlines(keepends=True)
    if kind == "truncate":
        return text[:draw(st.integers(min(1, len(text)), len(text)))]
    if kind in ("delete-line", "repeat-line") and lines:
        i = draw(st.integers(0, len(lines) - 1))
        return "".join(lines[:i] + ([lines[i]] * 2 if kind == "repeat-line" else []) + lines[i + 1:])
    at = draw(st.integers(0, len(text)))
    piece = draw(st.one_of(PUNCTUATION, st.text(max_size=4)))
    if kind == "insert":
        return text[:at] + piece + text[at:]
    return text[:at] + piece + text[at + 1:]


@pytest.fixture(scope="module")
def scratch(tmp_path_factory):
    return tmp_path_factory.mktemp("fuzz") / "linkage.yaml"


COMMANDS = st.sampled_from(["solve", "compare"])
FORMATS = st.sampled_from(["csv", "csv", "json", "table"])


# --- the properties -------------------------------------------------------------------------
def _random_documents(scratch, document, flow, command, fmt):
    scratch.write_text(_dump(document, flow), encoding="utf-8")
    event(f"exit {run_cli(scratch, command, fmt).exit_code}")  # --hypothesis-show-statistics


@FAST
@given(document=st.one_of(DOCUMENTS, SHAPED), flow=st.booleans(), command=COMMANDS, fmt=FORMATS)
def test_random_documents(scratch, document, flow, command, fmt):
    _random_documents(scratch, document, flow, command, fmt)


def _mutated(scratch, data, base, count, flow, command, fmt):
    document = yaml.safe_load(BASES[base])
    for _ in range(count):
        if not _paths(document):
            break
        _mutate(document, data.draw)
    scratch.write_text(_dump(document, flow), encoding="utf-8")
    event(f"exit {run_cli(scratch, command, fmt).exit_code}")


@FAST
@given(data=st.data(), base=st.sampled_from(sorted(BASES)), count=st.integers(1, 3),
       flow=st.booleans(), command=COMMANDS, fmt=FORMATS)
def test_mutated_shipped_files(scratch, data, base, count, flow, command, fmt):
    _mutated(scratch, data, base, count, flow, command, fmt)


def _edited(scratch, data, base, count, command):
    text = BASES[base]
    for _ in range(count):
        text = _edit_text(text, data.draw)
    scratch.write_bytes(text.encode("utf-8", errors="surrogatepass"))
    event(f"exit {run_cli(scratch, command).exit_code}")


@FAST
@given(data=st.data(), base=st.sampled_from(sorted(BASES)), count=st.integers(1, 3),
       command=COMMANDS)
def test_edited_shipped_files(scratch, data, base, count, command):
    _edited(scratch, data, base, count, command)


def test_unmutated_bases_succeed(scratch):
    """The generators start from files that work (so failures come from the mutations)."""
    for text in BASES.values():
        scratch.write_text(_dump(yaml.safe_load(text), False), encoding="utf-8")
        assert run_cli(scratch).exit_code == 0


@pytest.mark.slow
@MANY
@given(data=st.data(), base=st.sampled_from(sorted(BASES)), count=st.integers(1, 4),
       flow=st.booleans(), command=COMMANDS, fmt=FORMATS, edit=st.booleans())
def test_many_mutations_and_edits(scratch, data, base, count, flow, command, fmt, edit):
    if edit:
        _edited(scratch, data, base, count, command)
    else:
        _mutated(scratch, data, base, count, flow, command, fmt)


@pytest.mark.slow
@MANY
@given(document=st.one_of(DOCUMENTS, SHAPED), flow=st.booleans(), command=COMMANDS, fmt=FORMATS)
def test_many_random_documents(scratch, document, flow, command, fmt):
    _random_documents(scratch, document, flow, command, fmt)


# --- valid random expressions through the CLI -----------------------------------------------
ONE_PAIR = """name: one pair
units: {{length: mm, angle: {angle}}}
dh:
  convention: distal
  columns: [i, theta, d, a, alpha]
  rows:
    - [1, theta1, 0, 100, 0]
motion:
  time: {{start: 0, stop: 2, intervals: 4}}
  inputs:
    0-1: "{expression}"
"""


@settings(FAST, max_examples=50)
@given(tree=TREES, angle=st.sampled_from(["rad", "deg"]), t0=st.sampled_from([0.4, 1.1, 1.7]))
def test_random_expressions_drive_a_pair_exactly(scratch, tree, angle, t0):
    """The JSON of a driven pair is the expression's value and exact derivatives at t0, in
    rad whatever the file's angle unit; the value also matches the independent reference."""
    text = _text(tree)
    try:
        expression = parse_expression(text)
    except ExpressionError:
        assume(False)  # constant parts refused at parse time: tests/test_expr.py covers them
    value, magnitude = _reference(_closure(tree), t0)
    assume(value is not None)
    scratch.write_text(ONE_PAIR.format(angle=angle, expression=text), encoding="utf-8")
    result = CliRunner().invoke(main, ["solve", str(scratch), "--at", str(t0), "--format", "json"])
    check_contract(result, str(scratch))
    if result.exit_code == 1:
        # undefined at an instant up to t0 (a pole, or a derivative that does not exist) or
        # too steep to follow; the contract (the instant named) was checked above
        assume(False)
    assert result.exit_code == 0, result.output
    (joint,) = json.loads(result.stdout)["samples"][0]["joints"]
    factor = 1.0 if angle == "rad" else math.pi / 180
    jet = expression.jet(np.array([t0]))
    # the same arithmetic, scaled once: equal to rounding of the one multiplication
    for key, exact in (("position", jet.value[0]), ("velocity", jet.d1[0]),
                       ("acceleration", jet.d2[0])):
        assert joint[key] == pytest.approx(exact * factor, rel=1e-15, abs=1e-300), key
    # and the value against math.* (independent of kinacc): rounding differences only
    assert abs(joint["position"] / factor - value) <= 1e-9 * (1 + magnitude)
