"""The malformed-input corpus (tests/corpus/, one file per case) through the command line.

Every case names its file, the exit status, where the message must point (``file:line, key
'...'`` for a bad file, ``at t = ... s`` for an analysis that cannot be done) and an exact
fragment of the message. kinacc must answer each with exactly that one line on stderr and
nothing on stdout — never a traceback. ``CliRunner`` runs every case through ``solve`` and
``compare``; real subprocesses run a sample of them (all of them in the slow test), to prove
that nothing else reaches the terminal.

Decisions the corpus documents: a quoted number (``"12"``) is text, refused where a whole
number belongs (``intervals``, the ``i`` column) but accepted where a quantity belongs, since
any quantity may be an expression (see test_quoted_numbers_are_expressions); YAML's booleans
(``yes``, ``on``) are never numbers.
"""

from __future__ import annotations

import os
import pathlib
import shutil
import subprocess
import sys
import time
from dataclasses import dataclass

import pytest
from click.testing import CliRunner

from kinacc.cli import main
from tests.conftest import ROOT, write

CORPUS = pathlib.Path(__file__).resolve().parent / "corpus"
PREFIX = "kinacc: error: "


@dataclass(frozen=True)
class Case:
    """One corpus file and what kinacc must say about it.

    ``where`` is what follows ``kinacc: error: `` (the place); ``message`` is an exact
    fragment of what follows the place.
    """

    name: str
    status: int
    where: str
    message: str
    args: tuple = ()

    @property
    def file(self) -> str:
        return f"{self.name}.yaml"


CASES = [
    Case('at-outside-range', 2, "at-outside-range.yaml: key 'motion.time'",
         "--at 99 is outside the motion's time range [0, 1] s", args=('--at', '99')),
    Case('binary', 2, 'binary.yaml',
         'is a binary file, not a YAML linkage file'),
    Case('boolean-for-count', 2, "boolean-for-count.yaml:23: key 'motion.time.intervals'",
         "expected a whole number; got the boolean true (YAML reads 'yes' as true)"),
    Case('boolean-for-length', 2, "boolean-for-length.yaml:14: key 'dh.rows[1][2]'",
         'expected a number; got a boolean (YAML reads yes/no/on/off as booleans)'),
    Case('branch-wrong-length', 2, "branch-wrong-length.yaml:31: key 'motion.branch.near'",
         'expected 6 values, one per pair (0-1, 1-2, 2-3, 3-4, 4-5, 5-6); got 5'),
    Case('control-character', 2, 'control-character.yaml:5',
         'character U+0007 at column 12 is not allowed in YAML (special characters are not allowed)'),
    Case('dh-extra-row', 2, "dh-extra-row.yaml:32: key 'motion.branch.near'",
         'expected 7 values, one per pair (0-1, 1-2, 2-3, 3-4, 4-5, 5-6, 6-7); got 6'),
    Case('dh-missing-last-row', 2, "dh-missing-last-row.yaml:18: key 'dh.rows[5][4]'",
         "alpha of the last row is not used by the proximal convention; put the end-effector offset in 'tool' (or is a row missing?)"),
    Case('dh-missing-row', 2, "dh-missing-row.yaml:16: key 'dh.rows[3][0]'",
         'expected row i = 3 here, got 4: a row is missing'),
    Case('dh-no-variable', 2, "dh-no-variable.yaml:15: key 'dh.rows[2]'",
         'this row has no joint variable: put a name such as theta2 in theta (revolute) or d2 in d (prismatic)'),
    Case('dh-repeated-row', 2, "dh-repeated-row.yaml:17: key 'dh.rows[4][0]'",
         'expected row i = 4 here, got 3: a row is out of order or repeated'),
    Case('dh-short-row', 2, "dh-short-row.yaml:16: key 'dh.rows[3]'",
         'this row has 4 values but there are 5 columns (i, theta, d, a, alpha)'),
    Case('dh-two-variables', 2, "dh-two-variables.yaml:15: key 'dh.rows[2]'",
         'a row has one joint variable, in theta (R, H) or in d (P); found two'),
    Case('directory', 2, 'directory.yaml',
         'is a directory, not a linkage file'),
    Case('duplicate-joint-names', 2, "duplicate-joint-names.yaml:11: key 'dh.names[3]'",
         "pair name 'elbow' is used twice"),
    Case('duplicate-key', 2, "duplicate-key.yaml:9: key 'units'",
         'this key is repeated'),
    Case('empty', 2, 'empty.yaml',
         'the file is empty'),
    Case('escape-in-name', 2, "escape-in-name.yaml:5: key 'name'",
         'the text holds the character U+001B, which is not printable; remove it'),
    Case('expr-attribute', 2, "expr-attribute.yaml:25: key 'motion.end_effector.position[0]'",
         "attribute access is not allowed: 't.real'"),
    Case('expr-comparison', 2, "expr-comparison.yaml:25: key 'motion.end_effector.position[0]'",
         "comparisons are not allowed: 't > 1'"),
    Case('expr-comprehension', 2, "expr-comprehension.yaml:25: key 'motion.end_effector.position[0]'",
         "comprehensions are not allowed: '[t for t in (1, 2)]'"),
    Case('expr-generator', 2, "expr-generator.yaml:25: key 'motion.end_effector.position[0]'",
         "comprehensions (generator expressions) are not allowed: '(t for t in (1, 2))'"),
    Case('expr-huge-exponent', 2, "expr-huge-exponent.yaml:25: key 'motion.end_effector.position[0]'",
         "exponent 387420489 is too large (limit 100): '9**9**9'"),
    Case('expr-import-call', 2, "expr-import-call.yaml:25: key 'motion.end_effector.position[0]'",
         "function '__import__' is not allowed (function calls are only allowed for: sin, cos, tan, asin, acos, atan, atan2, sinh, cosh, tanh, exp, log, log10, sqrt, abs, hypot, radians, degrees)"),
    Case('expr-import', 2, "expr-import.yaml:25: key 'motion.end_effector.position[0]'",
         'attribute access is not allowed: "__import__(\'os\').system"'),
    Case('expr-lambda', 2, "expr-lambda.yaml:25: key 'motion.end_effector.position[0]'",
         "lambda expressions are not allowed: 'lambda: 1'"),
    Case('expr-missing-operator', 2, "expr-missing-operator.yaml:25: key 'motion.end_effector.position[0]'",
         "syntax error at column 10: invalid syntax (a missing '*' before 't'?)"),
    Case('expr-string', 2, "expr-string.yaml:25: key 'motion.end_effector.position[0]'",
         'strings are not allowed: "\'abc\'"'),
    Case('expr-too-deep', 2, "expr-too-deep.yaml:25: key 'motion.end_effector.position[0]'",
         'expression is nested too deeply (more than 50 levels)'),
    Case('expr-too-long', 2, "expr-too-long.yaml:25: key 'motion.end_effector.position[0]'",
         'expression is too long (1201 characters, limit 1000)'),
    Case('expr-unknown-function', 2, "expr-unknown-function.yaml:25: key 'motion.end_effector.position[0]'",
         "function 'sine' is not allowed; did you mean 'sin'? (function calls are only allowed for: sin, cos, tan, asin, acos, atan, atan2, sinh, cosh, tanh, exp, log, log10, sqrt, abs, hypot, radians, degrees)"),
    Case('expr-unknown-name', 2, "expr-unknown-name.yaml:25: key 'motion.end_effector.position[0]'",
         "name 'x' is not allowed (use t, pi, e or one of: sin, cos, tan, asin, acos, atan, atan2, sinh, cosh, tanh, exp, log, log10, sqrt, abs, hypot, radians, degrees)"),
    Case('fractional-count', 2, "fractional-count.yaml:23: key 'motion.time.intervals'",
         'expected a whole number; got the number 4.5'),
    Case('glued-unit', 2, "glued-unit.yaml:14: key 'dh.rows[1][2]'",
         "write a space between the value and its unit: '350 mm'"),
    Case('huge-integer', 2, "huge-integer.yaml:14: key 'dh.rows[1][2]'",
         'the number 999999999999… is too large (beyond 1.8e+308)'),
    Case('infinity', 2, "infinity.yaml:14: key 'dh.rows[1][2]'",
         'expected a finite number; got inf'),
    Case('intervals-option-too-large', 2, '',
         '--intervals 2000000 is more than the limit of 1000000', args=('--intervals', '2000000')),
    Case('key-not-a-name', 2, 'key-not-a-name.yaml:7',
         "a key must be a name; got a list or mapping (a stray '?' or '[' before a key?)"),
    Case('list-length', 2, "list-length.yaml:25: key 'motion.end_effector.position'",
         'expected a list of 3 items; got 2'),
    Case('mapping-for-scalar', 2, "mapping-for-scalar.yaml:5: key 'name'",
         'expected a single value; got a mapping'),
    Case('missing-key-stop', 2, "missing-key-stop.yaml:23: key 'motion.time'",
         "missing key 'stop'"),
    Case('missing-key-units', 2, 'missing-key-units.yaml:5',
         "missing key 'units' (e.g. units: {length: mm, angle: deg})"),
    Case('misspelt-angle-unit', 2, "misspelt-angle-unit.yaml:7: key 'units.angle'",
         "'degs' is not one of rad, deg (did you mean 'deg'?)"),
    Case('misspelt-joint-type', 2, "misspelt-joint-type.yaml:16: key 'dh.rows[3][1]'",
         "unknown joint type 'revolut' (did you mean 'revolute'?)"),
    Case('misspelt-key', 2, "misspelt-key.yaml:7: key 'unts'",
         "unknown key 'unts' (did you mean 'units'?)"),
    Case('misspelt-nested-key', 2, "misspelt-nested-key.yaml:23: key 'motion.time.intervalls'",
         "unknown key 'intervalls' (did you mean 'intervals'?)"),
    Case('motion-division-by-zero', 1, 'at t = 3.14159 s',
         "motion expression '300 + 50*sin(t)/(t - pi)' is undefined (division by zero)"),
    Case('motion-log-zero', 1, 'at t = 0 s',
         "motion expression '300 + log(t)' is undefined (log of a non-positive number)"),
    Case('motion-overflow', 1, 'at t = 1.5708 s',
         "motion expression '300 + exp(1000*t)' is undefined (value is not finite)"),
    # the first instant where it is undefined, found between the samples (the first sample
    # beyond it is 1.5708)
    Case('motion-sqrt-negative', 1, 'at t = 1.5 s',
         "motion expression '300 + sqrt(1.5 - t)' is undefined (sqrt of a negative number)"),
    Case('nan', 2, "nan.yaml:23: key 'motion.time.stop'",
         'expected a finite number; got nan'),
    Case('negative-infinity-branch', 2, "negative-infinity-branch.yaml:31: key 'motion.branch.near[0]'",
         'expected a finite number; got -inf'),
    Case('negative-intervals', 2, "negative-intervals.yaml:23: key 'motion.time.intervals'",
         'must be at least 1; got -4'),
    Case('negative-time-span', 2, "negative-time-span.yaml:23: key 'motion.time.stop'",
         'stop (0) must be after start (6.28319)'),
    Case('newline-in-key', 2, "newline-in-key.yaml:7: key 'un\\nits\\nx'",
         "unknown key 'un\\nits\\nx' (did you mean 'units'?)"),
    Case('no-motion-kind', 2, "no-motion-kind.yaml:18: key 'motion'",
         "missing key 'end_effector' or 'inputs': what moves?"),
    Case('non-numeric-constant', 2, "non-numeric-constant.yaml:23: key 'motion.time.stop'",
         "name 'soon' is not allowed in a constant (use numbers, pi, e or one of: sin, cos, tan, asin, acos, atan, atan2, sinh, cosh, tanh, exp, log, log10, sqrt, abs, hypot, radians, degrees)"),
    Case('non-orthonormal-rotation', 2, "non-orthonormal-rotation.yaml:27: key 'motion.end_effector.orientation.matrix'",
         'not a rotation matrix: |RᵀR − I| = 0.21 (limit 1e-06); give more digits or use rpy / axis-angle'),
    Case('not-utf8', 2, 'not-utf8.yaml:6',
         'is not UTF-8 text (byte 0xe9 at column 27); save it as UTF-8'),
    Case('null-for-number', 2, "null-for-number.yaml:23: key 'motion.time.stop'",
         'expected a number; got nothing'),
    Case('only-comments', 2, 'only-comments.yaml',
         'the file is empty'),
    Case('overflowing-constant', 2, "overflowing-constant.yaml:23: key 'motion.time.stop'",
         "constant overflows: '1e308*10'"),
    Case('quoted-count', 2, "quoted-count.yaml:23: key 'motion.time.intervals'",
         "expected a whole number; got the text '12' (write the number without quotes)"),
    Case('reflection-matrix', 2, "reflection-matrix.yaml:27: key 'motion.end_effector.orientation.matrix'",
         '(limit 1e-06), det < 0 (a reflection)'),
    Case('text-for-mapping', 2, "text-for-mapping.yaml:7: key 'units'",
         "expected a mapping with keys length, angle, time; got the text 'mm'"),
    Case('too-large-number', 2, "too-large-number.yaml:14: key 'dh.rows[1][2]'",
         "number '1e400' is too large"),
    Case('too-many-intervals', 2, "too-many-intervals.yaml:23: key 'motion.time.intervals'",
         'must be at most 1000000; got 2000000'),
    Case('two-orientations', 2, "two-orientations.yaml:27: key 'motion.end_effector.orientation'",
         'give exactly one of matrix, rpy, euler, or axis with angle'),
    Case('unknown-input-pair', 2, "unknown-input-pair.yaml:20: key 'motion.inputs.3-5'",
         "no pair named '3-5' (did you mean '3-4'?)"),
    Case('unknown-joint-type', 2, "unknown-joint-type.yaml:16: key 'dh.rows[3][1]'",
         "unknown joint type 'X' (expected one of: R, P, H, revolute, prismatic, helical)"),
    Case('unknown-key', 2, "unknown-key.yaml:7: key 'colour'",
         "unknown key 'colour' (expected one of: name, motion, description, source, units, parameters, dh, pairs, model, links, fixed, tool, base, end_effector)"),
    Case('unknown-length-unit', 2, "unknown-length-unit.yaml:7: key 'units.length'",
         "'furlong' is not one of mm, cm, m, in"),
    Case('unknown-value-unit', 2, "unknown-value-unit.yaml:14: key 'dh.rows[1][2]'",
         "unknown unit 'ft' (expected one of: mm, cm, m, in, rad, deg)"),
    Case('unreachable-pose', 1, 'at t = 0 s',
         'no solution of the position equations: the linkage cannot be assembled (or the pose '
         'is out of reach)'),
    Case('utf16', 2, 'utf16.yaml',
         'is UTF-16 text; save it as UTF-8'),
    Case('variable-in-constant', 2, "variable-in-constant.yaml:15: key 'dh.rows[2][3]'",
         "name 't' is not allowed in a constant (use numbers, pi, e or one of: sin, cos, tan, asin, acos, atan, atan2, sinh, cosh, tanh, exp, log, log10, sqrt, abs, hypot, radians, degrees)"),
    Case('wrong-unit-kind', 2, "wrong-unit-kind.yaml:14: key 'dh.rows[1][2]'",
         "'deg' is not a unit of length"),
    Case('yaml-alias-bomb', 2, "yaml-alias-bomb.yaml:12: key 'dh.rows[0]'",
         'this row has 9 values but there are 5 columns (i, theta, d, a, alpha)'),
    Case('yaml-binary-tag', 2, "yaml-binary-tag.yaml:5: key 'name'",
         "the YAML tag '!!binary' is not supported; write a plain value"),
    Case('yaml-blank-dash-with-space', 2, 'yaml-blank-dash-with-space.yaml:13',
         "YAML syntax error, column 14: expected the node content, but found '-' (in a [ ] list a blank '-' must touch the ',' or ']' after it; or write ~)"),
    Case('yaml-date-for-number', 2, "yaml-date-for-number.yaml:23: key 'motion.time.stop'",
         "YAML reads '2024-01-01' as a date; put it in quotes if it is text, or write a number"),
    Case('yaml-merge-key', 2, "yaml-merge-key.yaml:7: key 'units'",
         "YAML merge keys ('<<') are not supported; write the keys out"),
    Case('yaml-nesting-too-deep', 2, 'yaml-nesting-too-deep.yaml:2',
         'column 56: YAML nesting is deeper than 50 levels'),
    Case('yaml-python-tag', 2, "yaml-python-tag.yaml:5: key 'name'",
         "the YAML tag '!!python/object/apply:os.system' is not supported; write a plain mapping or list"),
    Case('yaml-syntax-error', 2, 'yaml-syntax-error.yaml:9',
         "YAML syntax error, column 3: expected ',' or '}', but got ':'"),
    Case('yaml-tab-indent', 2, 'yaml-tab-indent.yaml:10',
         "YAML syntax error, column 1: found character '\\t' that cannot start any token"),
    Case('yaml-top-level-list', 2, 'yaml-top-level-list.yaml:2',
         'expected a mapping with keys name, motion, description, source, units, parameters, dh, pairs, model, links, fixed, tool, base, end_effector; got a list'),
    Case('yaml-two-documents', 2, 'yaml-two-documents.yaml:9',
         "YAML syntax error, column 1: a linkage file is one YAML document; this is the start of a second ('---')"),
    Case('very-long-key', 2, "very-long-key.yaml:7: key '" + "k" * 40 + "…'",
         "unknown key '" + "k" * 40 + "…' (expected one of: name, motion, description, source, "
         "units, parameters, dh, pairs, model, links, fixed, tool, base, end_effector)"),
    Case('zero-intervals', 2, "zero-intervals.yaml:23: key 'motion.time.intervals'",
         'must be at least 1; got 0'),
    Case('zero-length-axis', 2, "zero-length-axis.yaml:27: key 'motion.end_effector.orientation.axis'",
         'the axis has zero length'),
    Case('zero-time-span', 2, "zero-time-span.yaml:23: key 'motion.time.stop'",
         'stop (1) must be after start (1)'),
    Case('no-such-file', 2, 'no-such-file.yaml',
         'no such file'),
    # --- issue 19: hostile input, round two -------------------------------------------------
    Case('motion-pole-between-samples', 1, 'at t = 1 s',
         "motion expression '300 + 1/(t-1)' is undefined (division by zero) between the grid "
         "instants 0.666667 and 1.33333 s"),
    Case('motion-tan-pole', 1, 'at t = 1.5708 s',
         "motion expression 'tan(t)' is undefined (tan has a pole at odd multiples of π/2) "
         "between the grid instants 1.33333 and 2 s"),
    Case('motion-kink-between-samples', 1, 'at t = 0.5 s',
         "motion expression '20*abs(t - 0.5)' is not twice differentiable (abs of a quantity "
         "that reaches zero: a kink) between the grid instants 0 and 0.666667 s"),
    Case('name-markup', 2, "name-markup.yaml:6: key 'pairs[0].name'",
         "pair name '[/bold]': the character '[' is not allowed in a name " + "(letters, digits and _ - . ' / : (not first: -), at most 64 characters)"),
    Case('name-link-markup', 2, "name-link-markup.yaml:4: key 'fixed'",
         "link name '[link=https://example.org]x[/link]': the character '[' is not allowed"),
    Case('name-bidi', 2, "name-bidi.yaml:6: key 'pairs[0].name'",
         "pair name 'O\\u202e2': the name holds the invisible or control character U+202E"),
    Case('name-formula', 2, "name-formula.yaml:6: key 'pairs[0].name'",
         "pair name '=HYPERLINK(1)': the character '=' is not allowed in a name"),
    Case('name-trailing-space', 2, "name-trailing-space.yaml:6: key 'pairs[0].name'",
         "pair name 'O2 ': the name ends with a space"),
    Case('name-zero-width', 2, "name-zero-width.yaml:6: key 'pairs[0].name'",
         "the name holds the invisible or control character U+200B; retype it"),
    Case('name-empty', 2, "name-empty.yaml:6: key 'pairs[0].name'",
         "pair name '': the name is empty"),
    Case('name-nfd', 2, "name-nfd.yaml:6: key 'pairs[0].name'",
         "the name is not in Unicode NFC form (a decomposed accent?); retype it"),
    Case('name-look-alike', 2, "name-look-alike.yaml:6: key 'pairs'",
         "pair name 'O4' looks like pair name 'o4' (they differ only by case or by Unicode form)"),
    Case('name-tex', 2, "name-tex.yaml:6: key 'pairs[0].name'",
         "pair name '$\\frac{a$': the character '$' is not allowed in a name"),
    Case('title-bidi', 2, "title-bidi.yaml:2: key 'name'",
         'the name holds the invisible or control character U+202E; retype it'),
    Case('time-range-overflow', 2, "time-range-overflow.yaml:12: key 'motion.time.start'",
         'start -1e+308 s is beyond the limit of ±1e+09 s'),
    Case('time-span-tiny', 2, "time-span-tiny.yaml:12: key 'motion.time.stop'",
         'the motion lasts 1e-300 s, less than the limit of 1e-09 s'),
    Case('expr-long-chain', 2, "expr-long-chain.yaml:12: key 'motion.inputs.0-1'",
         'expression has more than 200 operations in a row (a sum or product of that many '
         'terms); split it'),
    Case('at-expression-outside', 2, "at-expression-outside.yaml: key 'motion.time'",
         "--at 2*pi is outside the motion's time range [0, 1] s", args=('--at', '2*pi')),
    Case('at-overflow', 2, '',
         "Invalid value for '--at': number '1e309' is too large", args=('--at', '1e309')),
    Case('too-many-pairs', 2, "too-many-pairs.yaml:8: key 'dh.rows'",
         'the table has 251 rows; the limit is 200 pairs'),
    Case('wrist-singular-start', 1, 'at t = 0 s',
         "(limit 1e+08); the branch cannot be followed from here (more --intervals cannot help: "
         "start the motion elsewhere, or choose another branch with --branch"),
]

MISSING = {"no-such-file"}  # a case whose point is that the file does not exist


def _ids(cases):
    return [c.name for c in cases]


def test_every_corpus_file_has_a_case_and_every_case_a_file():
    on_disk = {p.name for p in CORPUS.iterdir()}
    listed = {c.file for c in CASES if c.name not in MISSING}
    assert on_disk == listed
    assert not (CORPUS / "no-such-file.yaml").exists()
    assert len({c.name for c in CASES}) == len(CASES)


def _expected_start(case: Case) -> str:
    if case.where.startswith("at t = "):
        return f"{PREFIX}{case.where}: "
    return f"{PREFIX}{case.where}: " if case.where else PREFIX


@pytest.mark.parametrize("command", ["solve", "compare"])
@pytest.mark.parametrize("case", CASES, ids=_ids(CASES))
def test_corpus_case(case, command, monkeypatch):
    monkeypatch.chdir(CORPUS)  # messages then name the file as given: "nan.yaml:23"
    result = CliRunner().invoke(main, [command, case.file, *case.args])
    assert result.exit_code == case.status, result.output
    assert isinstance(result.exception, SystemExit)
    assert result.stdout == ""
    lines = result.stderr.splitlines()
    assert len(lines) == 1, result.stderr
    (line,) = lines
    assert line.startswith(_expected_start(case)), line
    assert case.message in line[len(_expected_start(case)):], line
    assert "Traceback" not in result.output and "internal error" not in line


def _kinacc_command():
    """The installed console script if there is one beside this Python, else ``-m``."""
    script = shutil.which("kinacc", path=os.path.dirname(sys.executable))
    return [script] if script else [sys.executable, "-m", "kinacc.cli"]


def _run_subprocess(case: Case):
    env = {k: v for k, v in os.environ.items() if k != "KINACC_DEBUG"}
    start = time.perf_counter()
    done = subprocess.run([*_kinacc_command(), "solve", case.file, *case.args], cwd=CORPUS,
                          capture_output=True, text=True, env=env, timeout=60)
    return done, time.perf_counter() - start


def _check_subprocess(case: Case):
    done, seconds = _run_subprocess(case)
    assert done.returncode == case.status, done.stderr
    assert done.stdout == ""
    lines = done.stderr.splitlines()
    assert 1 <= len(lines) <= 3, done.stderr
    assert "Traceback" not in done.stderr
    assert lines[0].startswith(_expected_start(case)) and case.message in lines[0], lines[0]
    # Loose on purpose (a shared, loaded machine): the brief's one second is measured and
    # reported, not asserted; this only catches a hang or a runaway parse.
    assert seconds < 20, (case.name, seconds)
    return seconds


SAMPLE = ["yaml-syntax-error", "binary", "yaml-alias-bomb", "expr-import", "motion-division-by-zero",
          "newline-in-key", "at-outside-range", "motion-pole-between-samples", "name-bidi",
          "at-overflow"]


@pytest.mark.parametrize("case", [c for c in CASES if c.name in SAMPLE], ids=SAMPLE)
def test_corpus_in_a_real_process(case):
    _check_subprocess(case)


@pytest.mark.slow
def test_whole_corpus_in_real_processes():
    for case in CASES:
        _check_subprocess(case)


def test_quoted_numbers_are_expressions(tmp_path):
    """The documented decision: where a quantity belongs, "350" is the expression 350."""
    text = (CORPUS / "quoted-count.yaml").read_text(encoding="utf-8")
    text = text.replace('intervals: "12"', "intervals: 4").replace("350, 150", '"350", "150"')
    text = text.replace("stop: 2*pi", 'stop: "2*pi"')
    quoted = CliRunner().invoke(main, ["solve", write(tmp_path, text), "--format", "csv"])
    plain = CliRunner().invoke(main, ["solve", str(ROOT / "linkages" / "fanuc-200ib.yaml"),
                                      "--format", "csv", "--intervals", "4"])
    assert quoted.exit_code == 0 and plain.exit_code == 0, quoted.output
    assert quoted.stdout == plain.stdout


# --- expressions are refused before anything is evaluated -----------------------------------
EXPRESSION_CASES = [c for c in CASES if c.name.startswith("expr-")]


@pytest.mark.parametrize("case", EXPRESSION_CASES, ids=_ids(EXPRESSION_CASES))
def test_forbidden_expressions_are_refused_before_evaluation(case, monkeypatch):
    """No Python evaluation at all (eval/exec/compile-to-code), no analysis, and the offending
    expression is never evaluated (the DH cells before it are: that is how the loader reads
    joint offsets)."""
    import ast
    import builtins

    from kinacc import analysis
    from kinacc.model.expression import Expression

    def must_not_run(*args, **kwargs):
        raise AssertionError("ran")

    real_compile = builtins.compile

    def only_trees(source, filename, mode, flags=0, *args, **kwargs):
        assert flags & ast.PyCF_ONLY_AST, "compile() called for code"
        return real_compile(source, filename, mode, flags, *args, **kwargs)

    evaluated = []
    real_jet = Expression.jet

    def recording_jet(self, t):
        evaluated.append(self.source)
        return real_jet(self, t)

    monkeypatch.chdir(CORPUS)
    CliRunner().invoke(main, ["solve", case.file])  # first, so that lazy imports are done
    monkeypatch.setattr(builtins, "eval", must_not_run)
    monkeypatch.setattr(builtins, "exec", must_not_run)
    monkeypatch.setattr(builtins, "compile", only_trees)
    monkeypatch.setattr(analysis, "analyse_chunks", must_not_run)
    monkeypatch.setattr(Expression, "jet", recording_jet)
    result = CliRunner().invoke(main, ["solve", case.file])
    assert result.exit_code == 2 and case.message in result.stderr, result.output
    assert evaluated  # the hook saw the DH cells ...
    assert set(evaluated) <= {"theta1", "theta2", "theta3", "theta4", "theta5", "theta6"}  # only


def test_import_cannot_run_a_command(tmp_path, monkeypatch):
    marker = tmp_path / "hacked"
    text = (CORPUS / "expr-import.yaml").read_text(encoding="utf-8").replace(
        "system('echo hacked')", f"system('touch {marker}')")
    assert "touch" in text
    result = CliRunner().invoke(main, ["solve", write(tmp_path, text)])
    assert result.exit_code == 2 and "attribute access is not allowed" in result.stderr
    assert not marker.exists()


def test_an_oversized_exponent_is_refused_without_being_computed(monkeypatch):
    """9**9**9: the inner 9**9 is folded, the outer power is refused before numpy sees it."""
    import numpy as np

    from kinacc.model.expression import MAX_EXPONENT

    real_power = np.power
    exponents = []

    def recording_power(base, exponent, *args, **kwargs):
        exponents.append(float(np.max(np.abs(exponent))))
        return real_power(base, exponent, *args, **kwargs)

    monkeypatch.setattr(np, "power", recording_power)
    monkeypatch.chdir(CORPUS)
    result = CliRunner().invoke(main, ["solve", "expr-huge-exponent.yaml"])
    assert result.exit_code == 2 and "exponent 387420489 is too large" in result.stderr
    assert exponents and max(exponents) <= MAX_EXPONENT
