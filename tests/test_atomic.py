"""Nothing half-written: kinacc.report.atomic and the --output option of solve and compare."""

from __future__ import annotations

import errno
import os
import stat

import pytest
from click.testing import CliRunner

from kinacc import analysis
from kinacc.cli import main
from kinacc.core.errors import AnalysisError, InputError, OutputError
from kinacc.report.atomic import atomic_write, check_output_path
from tests.test_corpus import CORPUS

AS_ROOT = hasattr(os, "geteuid") and os.geteuid() == 0
needs_permissions = pytest.mark.skipif(AS_ROOT, reason="root ignores permission bits")


def _leftovers(folder):
    """Temporary files atomic_write may have left behind."""
    return sorted(p.name for p in folder.iterdir() if p.name.endswith(".tmp"))


# --- atomic_write ---------------------------------------------------------------------------
def test_writes_the_whole_file_and_leaves_no_temporary(tmp_path):
    target = tmp_path / "out.csv"
    atomic_write(target, lambda f: f.write("a,b\n1,2\n"))
    assert target.read_text() == "a,b\n1,2\n"
    assert _leftovers(tmp_path) == []


def test_text_is_utf8_with_newlines_untranslated(tmp_path):
    target = tmp_path / "out.txt"
    atomic_write(target, lambda f: f.write("α\n"))
    assert target.read_bytes() == "α\n".encode("utf-8")


def test_binary_mode(tmp_path):
    target = tmp_path / "figure.png"
    atomic_write(target, lambda f: f.write(b"\x89PNG\r\n"), binary=True)
    assert target.read_bytes() == b"\x89PNG\r\n"


@pytest.mark.parametrize("failure", [RuntimeError("boom"), KeyboardInterrupt(),
                                     AnalysisError("singular", t=1.0)])
def test_a_failing_writer_leaves_the_old_file_untouched(tmp_path, failure):
    target = tmp_path / "out.json"
    target.write_text("the old content\n")

    def writer(handle):
        handle.write("half of the new")
        raise failure

    with pytest.raises(type(failure)):
        atomic_write(target, writer)
    assert target.read_text() == "the old content\n"
    assert _leftovers(tmp_path) == []


def test_a_failing_writer_creates_nothing(tmp_path):
    def writer(handle):
        handle.write("x")
        raise RuntimeError("boom")

    with pytest.raises(RuntimeError):
        atomic_write(tmp_path / "new.json", writer)
    assert list(tmp_path.iterdir()) == []


def test_disk_full_is_an_output_error_and_the_old_file_stays(tmp_path):
    target = tmp_path / "out.csv"
    target.write_text("old\n")

    def writer(handle):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    with pytest.raises(OutputError, match="cannot write: no space left on the device") as info:
        atomic_write(target, writer)
    assert info.value.file == str(target)
    assert target.read_text() == "old\n" and _leftovers(tmp_path) == []


def test_cannot_create_the_temporary_file(tmp_path, monkeypatch):
    def refuse(*args, **kwargs):
        raise PermissionError(errno.EACCES, os.strerror(errno.EACCES))

    monkeypatch.setattr(os, "open", refuse)
    with pytest.raises(InputError, match="cannot write: Permission denied"):
        atomic_write(tmp_path / "out.csv", lambda f: f.write("x"))


def test_existing_permissions_are_kept_new_files_follow_the_umask(tmp_path):
    old = tmp_path / "old.csv"
    old.write_text("x")
    old.chmod(0o640)
    atomic_write(old, lambda f: f.write("y"))
    assert stat.S_IMODE(old.stat().st_mode) == 0o640 and old.read_text() == "y"
    umask = os.umask(0o022)
    try:
        atomic_write(tmp_path / "new.csv", lambda f: f.write("z"))
    finally:
        os.umask(umask)
    assert stat.S_IMODE((tmp_path / "new.csv").stat().st_mode) == 0o644


def test_a_symbolic_link_keeps_pointing_at_the_new_file(tmp_path):
    real = tmp_path / "real.json"
    real.write_text("old")
    link = tmp_path / "link.json"
    link.symlink_to(real)
    atomic_write(link, lambda f: f.write("new"))
    assert link.is_symlink() and real.read_text() == "new"


@pytest.mark.skipif(not os.path.exists("/dev/null"), reason="needs /dev/null")
def test_a_device_is_written_through_not_replaced():
    before = os.stat("/dev/null")
    atomic_write("/dev/null", lambda f: f.write("discarded"))
    after = os.stat("/dev/null")
    assert stat.S_ISCHR(after.st_mode) and after.st_rdev == before.st_rdev
    assert check_output_path("/dev/null") == ""


# --- check_output_path ----------------------------------------------------------------------
def test_check_accepts_a_new_file_and_returns_the_suffix(tmp_path):
    assert check_output_path(tmp_path / "a.json") == ".json"
    assert check_output_path(tmp_path / "Figure.PNG", (".png", ".svg", ".pdf")) == ".png"
    assert list(tmp_path.iterdir()) == []  # checking writes nothing


@pytest.mark.parametrize("make, fragment", [
    (lambda d: d / "no-such-dir" / "out.json", "cannot write: the directory"),
    (lambda d: d, "is a directory; give a file name"),
    (lambda d: (d / "file.txt").write_text("x") and d / "file.txt" / "out.json",
     "is not a directory"),
    (lambda d: "", "the output path is empty"),
])
def test_check_refuses(tmp_path, make, fragment):
    with pytest.raises(InputError, match=fragment):
        check_output_path(make(tmp_path))


def test_check_refuses_a_suffix_that_picks_no_format(tmp_path):
    with pytest.raises(InputError, match=r"the suffix '\.jpg' is not one of \.png, \.svg, \.pdf"):
        check_output_path(tmp_path / "figure.jpg", (".png", ".svg", ".pdf"))
    with pytest.raises(InputError, match=r"the suffix '\(none\)'"):
        check_output_path(tmp_path / "figure", (".png",))


def test_check_refuses_an_unwritable_directory_simulated(tmp_path, monkeypatch):
    """Permission bits do not stop root, so the refusal of the probe file is simulated here
    (and tested for real below when not root)."""
    import tempfile

    def denied(*args, **kwargs):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(tempfile, "NamedTemporaryFile", denied)
    with pytest.raises(InputError, match="cannot write in the directory .*Permission denied"):
        check_output_path(tmp_path / "out.json")


@needs_permissions
def test_check_refuses_an_unwritable_directory(tmp_path):
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    try:
        with pytest.raises(InputError, match="(?i)permission denied"):
            check_output_path(locked / "out.json")
    finally:
        locked.chmod(0o700)


@needs_permissions
def test_check_refuses_a_read_only_file(tmp_path):
    target = tmp_path / "out.json"
    target.write_text("x")
    target.chmod(0o444)
    with pytest.raises(InputError, match="read-only"):
        check_output_path(target)


# --- --output -------------------------------------------------------------------------------
@pytest.mark.parametrize("command, fmt", [("solve", "json"), ("compare", "csv"), ("solve", "table")])
def test_output_holds_exactly_what_stdout_would(tmp_path, command, fmt):
    args = [command, "four-bar", "--at", "0.35", "--at", "0.5", "--intervals", "20", "--format", fmt]
    to_stdout = CliRunner().invoke(main, args)
    target = tmp_path / f"out.{fmt}"
    to_file = CliRunner().invoke(main, [*args, "--output", str(target)])
    assert to_stdout.exit_code == 0 and to_file.exit_code == 0, to_file.output
    assert to_file.stdout == "" and to_file.stderr == ""
    assert target.read_text(encoding="utf-8") == to_stdout.stdout
    assert _leftovers(tmp_path) == []


def test_a_failed_analysis_leaves_the_existing_output_untouched(tmp_path):
    target = tmp_path / "results.json"
    target.write_text("results of yesterday\n")
    result = CliRunner().invoke(main, ["solve", str(CORPUS / "motion-division-by-zero.yaml"),
                                       "--format", "json", "--output", str(target)])
    assert result.exit_code == 1
    assert "at t = 3.14159 s" in result.stderr
    assert target.read_text() == "results of yesterday\n"
    assert _leftovers(tmp_path) == []


@pytest.mark.parametrize("fmt", ["json", "csv", "table"])
def test_a_failure_half_way_through_the_stream_leaves_the_file_untouched(tmp_path, monkeypatch, fmt):
    """Pieces of 10 samples; the rates of the third piece fail after two were written."""
    monkeypatch.setattr(analysis, "CHUNK", 10)
    real_rates = analysis.rates
    calls = []

    def failing_rates(problem, motion, t, Q, tol=analysis.DEFAULT):
        calls.append(len(t))
        if len(calls) == 3:
            raise AnalysisError("singular configuration (injected)", t=float(t[0]))
        return real_rates(problem, motion, t, Q, tol)

    monkeypatch.setattr(analysis, "rates", failing_rates)
    target = tmp_path / f"out.{fmt}"
    target.write_text("previous run\n")
    result = CliRunner().invoke(main, ["solve", "four-bar", "--intervals", "40", "--format", fmt,
                                       "--output", str(target)])
    assert result.exit_code == 1, result.output
    assert "singular configuration (injected)" in result.stderr
    assert calls[:2] == [10, 10]
    assert target.read_text() == "previous run\n"
    assert _leftovers(tmp_path) == []


def test_an_unusable_output_path_is_refused_before_the_analysis(tmp_path, monkeypatch):
    def must_not_run(*args, **kwargs):
        raise AssertionError("the analysis ran")

    monkeypatch.setattr(analysis, "analyse_chunks", must_not_run)
    monkeypatch.setattr("kinacc.input.loader.load", must_not_run)
    for path, fragment in ((tmp_path / "missing" / "out.json", "does not exist"),
                           (tmp_path, "is a directory")):
        result = CliRunner().invoke(main, ["solve", "fanuc", "--output", str(path)])
        assert result.exit_code == 2
        assert result.stderr.startswith(f"kinacc: error: {path}: cannot write" if "missing" in
                                        str(path) else f"kinacc: error: {path}: is a directory")
        assert fragment in result.stderr and result.stdout == ""


def test_output_may_not_overwrite_the_input(tmp_path):
    source = tmp_path / "arm.yaml"
    source.write_text((CORPUS.parent.parent / "linkages" / "fanuc-200ib.yaml").read_text())
    before = source.read_text()
    result = CliRunner().invoke(main, ["solve", str(source), "--output", str(source)])
    assert result.exit_code == 2
    assert "--output would overwrite the linkage file" in result.stderr
    assert source.read_text() == before
