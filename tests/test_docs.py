"""The documentation tells the truth (sqlite-utils' habit): its examples run and print what
they show, every command and option is documented, every file it names exists.

Conventions of the documents (README.md and docs/*.md):

* a fenced ``text`` block whose first line is ``$ kinacc ARGS`` is run (one command, from a
  temporary directory, COLUMNS=100) and the rest of the block is what it prints — stdout, then
  stderr; with ``> FILE`` at the end, stdout goes to FILE and the block shows stderr. Lines are
  compared after stripping trailing spaces; a line ``…`` stands for any number of lines;
* a fenced block whose first line is ``# file: NAME`` (XML: ``<!-- file: NAME -->``) is written
  to NAME in that directory before the document's commands run (a document can define the
  files its examples use);
* ``>>>`` examples of docs/library.md and the README are doctests.
"""

from __future__ import annotations

import doctest
import pathlib
import re
import shlex

import click
import pytest
from click.testing import CliRunner

from kinacc.cli import main
from kinacc.input.catalog import shipped
from tests.conftest import ROOT

DOCS = [ROOT / "README.md"] + sorted((ROOT / "docs").glob("*.md"))
FENCE = re.compile(r"^```(?P<lang>[\w-]*)\n(?P<body>.*?)^```$", re.S | re.M)


def blocks(path: pathlib.Path):
    """``(language, body)`` of every fenced block of a document."""
    return [(m["lang"], m["body"]) for m in FENCE.finditer(path.read_text(encoding="utf-8"))]


def file_blocks(path):
    """Name → text of the ``# file: NAME`` blocks of a document (in XML, whose comments are
    not ``#``, the first line is ``<!-- file: NAME -->``)."""
    found = {}
    for _, body in blocks(path):
        first = body.split("\n", 1)[0]
        if first.startswith("# file: "):
            found[first[len("# file: "):].strip()] = body
        elif first.startswith("<!-- file: ") and first.endswith(" -->"):
            found[first[len("<!-- file: "):-len(" -->")].strip()] = body
    return found


def commands():
    """``(document, command line, expected lines)`` of every runnable block."""
    found = []
    for path in DOCS:
        for lang, body in blocks(path):
            lines = body.rstrip("\n").split("\n")
            if lang == "text" and lines[0].startswith("$ kinacc "):
                found.append((path, lines[0][2:], lines[1:]))
    return found


def matches(expected, actual) -> bool:
    """Line-by-line equality where a line ``…`` matches any run of lines (none included)."""
    if not expected:
        return not actual
    if expected[0].strip() == "…":
        return any(matches(expected[1:], actual[k:]) for k in range(len(actual) + 1))
    return bool(actual) and expected[0] == actual[0] and matches(expected[1:], actual[1:])


def test_the_documents_have_runnable_examples():
    assert len(commands()) >= 8
    assert {p.name for p, _, _ in commands()} >= {"README.md", "cli.md"}


@pytest.mark.parametrize("path, line, expected", commands(),
                         ids=[f"{p.name}: {c}" for p, c, _ in commands()])
def test_documented_command_prints_what_the_document_shows(path, line, expected, tmp_path,
                                                           monkeypatch):
    for name, text in file_blocks(path).items():
        (tmp_path / name).write_text(text, encoding="utf-8")
    monkeypatch.chdir(tmp_path)
    words = shlex.split(line)[1:]  # without "kinacc"
    target = None
    if len(words) >= 2 and words[-2] == ">":
        words, target = words[:-2], words[-1]
    result = CliRunner().invoke(main, words, env={"COLUMNS": "100"})
    assert "Traceback" not in result.output
    if target is not None:
        (tmp_path / target).write_bytes(result.stdout_bytes)
        shown = result.stderr
    else:
        shown = result.stdout + result.stderr
    actual = [row.rstrip() for row in shown.rstrip("\n").split("\n")] if shown.strip() else []
    expected = [row.rstrip() for row in expected]
    assert matches(expected, actual), "\n".join(["printed:"] + actual)


@pytest.mark.parametrize("name, least", [("docs/library.md", 15), ("README.md", 3)])
def test_library_examples_run_as_shown(name, least):
    text = (ROOT / name).read_text(encoding="utf-8")
    test = doctest.DocTestParser().get_doctest(text, {}, name, name, 0)
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS)
    runner.run(test)
    assert runner.tries >= least and runner.failures == 0


def _commands():
    return sorted(main.commands.items())


def test_every_command_and_option_is_in_the_cli_reference():
    reference = (ROOT / "docs" / "cli.md").read_text(encoding="utf-8")
    missing = []
    for name, command in _commands():
        if f"kinacc {name}" not in reference:
            missing.append(f"kinacc {name}")
        for param in command.params:
            if isinstance(param, click.Option):
                for option in param.opts + param.secondary_opts:
                    if not re.search(re.escape(option) + r"(?![\w-])", reference):
                        missing.append(f"kinacc {name} {option}")
    for param in main.params:
        for option in getattr(param, "opts", ()):
            if option != "--help" and option not in reference:
                missing.append(f"kinacc {option}")
    assert not missing, f"not in docs/cli.md: {missing}"


def test_every_command_has_help_with_an_example():
    for name, command in _commands():
        result = CliRunner().invoke(main, [name, "--help"], env={"COLUMNS": "100"})
        assert result.exit_code == 0
        assert "Examples:" in result.output and f"kinacc {name}" in result.output, name


LINK = re.compile(r"\]\((?P<target>[^)\s]+)\)")
NAMED_FILE = re.compile(r"`(?P<name>[\w./-]+\.(?:yaml|yml|md|csv|png|py|toml))`")


def produced(path) -> set:
    """Files a document's own commands write (``> out.json``, ``--plot f.png``, ``-o x.csv``)."""
    out = set()
    for _, body in blocks(path):
        for line in body.split("\n"):
            line = line.lstrip("$ ").strip()
            if not line.startswith("kinacc "):
                continue
            words = line.split()
            for flag, value in zip(words, words[1:]):
                if flag in (">", "--plot", "--plot-components", "-o", "--output"):
                    out.add(value)
    return out


@pytest.mark.parametrize("path", DOCS, ids=[p.name for p in DOCS])
def test_every_file_a_document_names_exists(path):
    """Links resolve, and a file named in backticks is in the repository, a shipped example,
    defined by a ``# file:`` block or written by one of the document's commands."""
    text = path.read_text(encoding="utf-8")
    here = path.parent
    broken = []
    for m in LINK.finditer(text):
        target = m["target"].split("#")[0]
        if target and not re.match(r"^[a-z]+://", target) and not (here / target).exists():
            broken.append(target)
    defined = set(file_blocks(path)) | produced(path)
    examples = {p.name for p in shipped().values()}
    for m in NAMED_FILE.finditer(text):
        name = m["name"]
        if not ((ROOT / name).exists() or (here / name).exists() or name in examples
                or name in defined or pathlib.Path(name).name in defined):
            broken.append(name)
    assert not broken, f"{path.name} names files nobody has: {sorted(set(broken))}"


def test_no_document_points_to_the_unshipped_specification():
    """theory.md, examples.md and cli.md were the project's specification, which users do not
    get: a document may name them only where docs/ has its own."""
    for path in DOCS:
        text = path.read_text(encoding="utf-8")
        assert "shipped with the project's specification" not in text, path.name
        for name in ("theory.md", "examples.md", "cli.md"):
            assert name not in text or (ROOT / "docs" / name).exists(), (path.name, name)


def test_the_readme_is_a_front_page():
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    assert len(readme.encode("utf-8")) <= 13_000
    quick = re.search(r"## Quick start\n+```sh\n(.*?)```", readme, re.S).group(1).splitlines()
    assert quick == ["python3 -m venv .venv && . .venv/bin/activate",
                     "pip install . && kinacc compare fanuc",
                     "pip install '.[test]' && pytest"]
    for doc in ("format.md", "cli.md", "library.md", "theory.md", "performance.md"):
        assert f"](docs/{doc})" in readme, doc
