"""The library API a newcomer meets: kinacc.load/analyse/branches/check, python -m kinacc,
help(kinacc), and `kinacc examples NAME [--show]`.

Independent sources: the reference values of the published FANUC table (as in
test_reference.py, to the digits printed there), the shipped files' own bytes, and the
CLI's output for the same job.
"""

from __future__ import annotations

import doctest
import json
import subprocess
import sys

import numpy as np
import pytest
from click.testing import CliRunner

import kinacc
from kinacc.cli import main
from kinacc.core.errors import InputError
from kinacc.input.catalog import linkage_dir
from tests.conftest import write

#: Relative joint accelerations of the FANUC-200iB at t = 3.6 s, rad/s² (the published table,
#: 1e-3 rad/s² to five decimals).
FANUC_QDD_3_6 = np.array([-30.50859, 147.54125, -232.87469, 19.55033, 11.73188, -74.30334]) * 1e-3


def test_load_takes_the_names_the_cli_takes():
    by_name = kinacc.load("fanuc")
    by_path = kinacc.load(str(linkage_dir() / "fanuc-200ib.yaml"))
    assert by_name[0].name == by_path[0].name == "FANUC-200iB"
    assert by_name[0].source == by_path[0].source
    for name in ("four-bar", "puma", "six-bar", "spherical-four-bar"):
        linkage, motion = kinacc.load(name)
        assert linkage.pairs and motion.grid.intervals > 0


def test_load_of_an_unknown_name_is_an_input_error():
    with pytest.raises(InputError, match=r"'fanuk' is neither a file nor a shipped example "
                                         r"\(did you mean 'fanuc'\?\)"):
        kinacc.load("fanuk")


def test_analyse_reproduces_the_published_fanuc_row():
    result = kinacc.analyse(*kinacc.load("fanuc"), at=[3.6])
    assert result.qdd.shape == (1, 6)
    np.testing.assert_allclose(result.qdd[0], FANUC_QDD_3_6, rtol=0, atol=0.6e-8)
    assert isinstance(result, kinacc.Result)


def test_branches_and_check_are_the_commands_data():
    linkage, motion = kinacc.load("four-bar")
    listing = kinacc.branches(linkage, motion, at=0.25)
    printed = CliRunner().invoke(main, ["branches", "four-bar", "--at", "0.25", "--format", "json"])
    assert printed.exit_code == 0
    assert listing == json.loads(printed.stdout)
    verification = kinacc.check(linkage, motion, samples=10)
    assert verification.passed and not verification.failed
    assert [c.name for c in verification.checks][:3] == ["residual", "velocity", "acceleration"]


def test_the_drawing_of_a_pairs_file_is_checked_on_load(monkeypatch):
    """analysis.load (what the CLI and kinacc.load use) runs the solver's closure check on the
    configuration a ``pairs:`` file draws; with the limit below any residual it must refuse."""
    from kinacc.solve import position

    kinacc.load("six-bar")
    monkeypatch.setattr(position, "REFERENCE_CLOSURE", -1.0)
    with pytest.raises(InputError, match="key 'pairs': the reference configuration is not "
                                         "assembled") as caught:
        kinacc.load("six-bar")
    assert caught.value.file.endswith("six-bar.yaml")
    kinacc.load("fanuc")  # a DH table draws nothing: no check


def test_import_kinacc_is_light():
    code = ("import sys; import kinacc; "
            "print(sorted(m for m in ('numpy', 'yaml', 'click', 'kinacc.analysis') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd="/",
                         timeout=60)
    assert out.stdout.strip() == "[]"


def test_help_kinacc_gives_a_working_example():
    """The package docstring's example runs and prints what it shows (doctest)."""
    assert ">>> import kinacc" in kinacc.__doc__
    failures, tried = doctest.testmod(kinacc, verbose=False)[:2]
    assert tried >= 5 and failures == 0


@pytest.mark.parametrize("argv", [
    [sys.executable, "-m", "kinacc", "compare", "fanuc", "--at", "3.6", "--format", "json"],
    [sys.executable, "-c", "import kinacc; print(kinacc.analyse(*kinacc.load('fanuc'), "
                           "at=[3.6]).qdd.tolist())"],
])
def test_module_entry_and_one_liner_work_from_any_directory(argv, tmp_path):
    out = subprocess.run(argv, capture_output=True, text=True, cwd=tmp_path, timeout=120)
    assert out.returncode == 0, out.stderr
    if "-m" in argv:
        joints = json.loads(out.stdout)["samples"][0]["joints"]
        qdd = [j["acceleration"] for j in joints]
    else:
        qdd = json.loads(out.stdout)[0]
    np.testing.assert_allclose(qdd, FANUC_QDD_3_6, rtol=0, atol=0.6e-8)


def test_python_m_kinacc_names_itself_kinacc(tmp_path):
    out = subprocess.run([sys.executable, "-m", "kinacc", "--help"], capture_output=True,
                         text=True, cwd=tmp_path, timeout=60)
    assert out.returncode == 0 and out.stdout.startswith("Usage: kinacc ")


# --------------------------------------------------------------------------- kinacc examples


def run(*args):
    return CliRunner().invoke(main, list(args))


def test_examples_name_prints_description_and_file():
    result = run("examples", "fanuc")
    assert result.exit_code == 0
    lines = result.stdout.splitlines()
    assert lines[0].startswith("fanuc-200ib (fanuc): Serial 6R wrist-partitioned arm")
    assert lines[1] == f"file: {linkage_dir() / 'fanuc-200ib.yaml'}"
    assert "kinacc examples fanuc --show > my-linkage.yaml" in lines[2]
    listing = run("examples").stdout.splitlines()
    assert lines[0] in listing  # the same line as in the list


@pytest.mark.parametrize("name, stem", [("four-bar", "spherical-four-bar"), ("six-bar", "six-bar"),
                                        ("puma560", "puma560")])
def test_examples_show_prints_the_file_byte_for_byte(name, stem, tmp_path):
    result = CliRunner().invoke(main, ["examples", name, "--show"])
    assert result.exit_code == 0
    assert result.stdout_bytes == (linkage_dir() / f"{stem}.yaml").read_bytes()
    # the copy is a working linkage file under its new name
    copy = write(tmp_path, result.stdout, "my-linkage.yaml")
    assert kinacc.load(copy)[0].name == kinacc.load(name)[0].name


@pytest.mark.parametrize("args, message", [
    (("examples", "fanu"), "kinacc: error: 'fanu' is not a shipped example (did you mean 'fanuc'?)"),
    (("examples", "../linkages/fanuc-200ib"), "kinacc: error: '../linkages/fanuc-200ib' is not a "
                                              "shipped example"),
    (("examples", "--show"), "kinacc: error: --show needs the NAME of an example"),
])
def test_examples_refuses_what_is_not_an_example(args, message):
    result = run(*args)
    assert result.exit_code == 2
    assert message in result.stderr
    assert "Traceback" not in result.output
