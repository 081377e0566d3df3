"""Start-up cost: commands import only what they use (issue: fast start-up).

Each check runs a fresh interpreter and lists the heavy modules it imported; matplotlib only
with --plot, scipy and sympy never for the shipped examples, rich never for --format json.
"""

from __future__ import annotations

import ast
import subprocess
import sys

import pytest

HEAVY = ("matplotlib", "scipy", "sympy", "rich", "pandas", "IPython")
#: Lighter modules a JSON or CSV run does without (each costs 1-3 ms of a ~200 ms process):
#: the table renderers, pathlib (names resolve with os.path), the json package (the writer
#: uses json's C string escaper only) and unicodedata (control characters by regex).
LAZY = ("kinacc.report.table", "kinacc.derive.verdict", "kinacc.report.adams_functions", "pathlib",
        "json", "unicodedata")

PROBE = """
import sys
before = set(sys.modules)  # what site imported (an editable install's finder brings pathlib)
from kinacc.cli import main
try:
    main({args!r})
except SystemExit:
    pass
new = set(sys.modules) - before
seen = {{m.split('.')[0] for m in new}} | new
print(repr(sorted(seen & set({heavy!r}))), file=sys.stderr)
"""


def imported(*args, among=HEAVY):
    """Which of the modules ``among`` a fresh ``kinacc ARGS`` imported beyond what the
    interpreter had at start (a top-level name stands for its package)."""
    code = PROBE.format(args=list(args), heavy=among)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd="/",
                         timeout=120)
    return set(ast.literal_eval(out.stderr.strip().splitlines()[-1]))


def test_help_imports_nothing_heavy():
    assert imported("--help") == set()


@pytest.mark.parametrize("name", ["fanuc", "four-bar"])
def test_compare_json_imports_nothing_heavy(name):
    assert imported("compare", name, "--format", "json", "--at", "0") == set()


def test_compare_table_needs_only_rich():
    assert imported("compare", "fanuc", "--at", "3.6") == {"rich"}


def test_plot_brings_matplotlib(tmp_path):
    assert "matplotlib" in imported("compare", "four-bar", "--intervals", "20",
                                    "--plot", str(tmp_path / "f.png"), "--quiet")


@pytest.mark.parametrize("args", [("solve", "fanuc", "--format", "json", "--at", "3.6"),
                                  ("solve", "four-bar", "--format", "csv", "--at", "0.35"),
                                  ("solve", "puma", "--format", "json", "--points", "O3", "--at", "1")])
def test_json_and_csv_runs_skip_the_table_modules_pathlib_json_and_unicodedata(args):
    """A short run (a few instants) also leaves orjson, and the json package it loads, alone."""
    assert imported(*args, among=LAZY + ("orjson",)) == set()


def test_a_whole_motion_json_run_skips_the_table_modules_and_writes_by_orjson():
    """The 361 samples of a shipped motion are past kinacc.report.number_text.SMALL numbers:
    orjson writes them (and brings the json package, which is then no longer avoided)."""
    assert imported("solve", "fanuc", "--format", "json", among=LAZY + ("orjson",)) == \
        {"orjson", "json"}


@pytest.mark.parametrize("fmt", ["json", "csv"])
def test_compare_json_and_csv_need_only_the_verdicts(fmt):
    """compare's JSON and CSV carry the verdicts (kinacc.derive.verdict), nothing else of
    the table's modules; a short run leaves orjson (and the json package it loads) alone."""
    assert imported("compare", "fanuc", "--format", fmt, "--at", "3.6",
                    among=LAZY + ("orjson",)) == {"kinacc.derive.verdict"}


def test_a_long_run_brings_orjson():
    """Past kinacc.report.number_text.SMALL numbers the writer uses orjson (so the test above
    can fail)."""
    assert "orjson" in imported("solve", "four-bar", "--format", "csv", "--intervals", "3000",
                                among=("orjson",))


def test_a_table_run_imports_the_table_modules():
    """The probe sees these modules when they are used (so the test above can fail)."""
    assert {"kinacc.report.table", "kinacc.derive.verdict"} <= imported("compare", "fanuc", "--at", "3.6",
                                                                 among=LAZY)


@pytest.mark.parametrize("call, expected", [("main()", "tuned"), ("main(['examples'])", "default")])
def test_the_collector_is_tuned_only_for_a_process_run(call, expected):
    """As the process's command (arguments from sys.argv) kinacc raises the collector's
    young-generation threshold (~15 ms of a compare run); called with explicit arguments, as
    tests and embedding programs do, it leaves the interpreter alone."""
    code = ("import gc, sys\nfrom kinacc.cli import GC_YOUNG_THRESHOLD, main\n"
            "before = gc.get_threshold()\nsys.argv = ['kinacc', 'examples']\n"
            f"try:\n    {call}\nexcept SystemExit:\n    pass\n"
            "after = gc.get_threshold()\n"
            "print('tuned' if after == (GC_YOUNG_THRESHOLD,) + before[1:] else "
            "'default' if after == before else after, file=sys.stderr)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert "fanuc-200ib (fanuc)" in out.stdout
    assert out.stderr.strip().splitlines()[-1] == expected
