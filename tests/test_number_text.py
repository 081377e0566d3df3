"""The text of numbers in JSON and CSV is repr's, byte for byte, whichever way it is made
(:mod:`kinacc.report.number_text`: orjson for long arrays, repr in the band where orjson's
layout differs, for short arrays and for non-finite numbers), and it reads back to the same
double."""

from __future__ import annotations

import numpy as np
import pytest

from kinacc.report import number_text


def awkward(seed: int = 0, size: int = 200_000) -> np.ndarray:
    """Random bit patterns (every exponent, subnormals), numbers around the band's edges and
    repr's switch points, zeros of both signs."""
    rng = np.random.default_rng(seed)
    bits = rng.integers(0, 2 ** 63 - 1, size, dtype=np.int64).view(np.float64)
    bits = bits[np.isfinite(bits)]
    scaled = rng.standard_normal(size) * 10.0 ** rng.integers(-12, 18, size)
    edges = np.array([1e-9, 1e-4, 1e16, 1e-10, 1e15])
    near = np.concatenate([np.nextafter(edges, 0), edges, np.nextafter(edges, np.inf)])
    values = np.concatenate([bits, -bits, scaled, near, -near, [0.0, -0.0, 5e-324, 1.0, 2.0]])
    return rng.permutation(values)


def test_orjson_is_used_for_long_arrays():
    """The probes pass with the installed orjson (else the fast path would never run)."""
    assert number_text._formatter() is not False


@pytest.mark.parametrize("fast", [True, False])
def test_tokens_are_repr_and_round_trip(fast):
    values = awkward()
    text = number_text.tokens(values, fast=fast)
    assert text == [repr(float(x)) for x in values]
    assert np.array_equal(np.array([float(t) for t in text]).view(np.int64), values.view(np.int64))


@pytest.mark.parametrize("separator", [",", ", "])
def test_row_tokens_are_reprs_joined(separator):
    values = awkward(1, 60_000)
    rows = values[:len(values) // 8 * 8].reshape(-1, 8)
    assert number_text.row_tokens(rows, separator, fast=True) == [
        separator.join(repr(float(x)) for x in row) for row in rows]


def test_non_finite_numbers_keep_reprs_text():
    values = np.resize(np.array([1.0, np.nan, -np.inf, np.inf, 1e-7]), 60_000)
    assert number_text.tokens(values, fast=True) == [repr(float(x)) for x in values]
    assert number_text.row_tokens(values.reshape(-1, 4), ",", fast=True)[:2] == [
        "1.0,nan,-inf,inf", "1e-07,1.0,nan,-inf"]


HELD_BACK = r"""
import os, signal, sys, types
from kinacc.cli import Interrupted, _catch_signals
from kinacc.report import number_text

_catch_signals()
seen = []


class Finder:  # a stand-in orjson whose initialisation a SIGHUP interrupts
    def find_spec(self, name, path=None, target=None):
        if name != "orjson":
            return None
        import importlib.machinery
        return importlib.machinery.ModuleSpec(name, self)

    def create_module(self, spec):
        return None

    def exec_module(self, module):
        try:
            os.kill(os.getpid(), signal.SIGHUP)
            for _ in range(1000):  # bytecodes: where a handler would run and raise
                pass
        except BaseException as error:
            seen.append(type(error).__name__)
            raise
        seen.append("initialised")


sys.meta_path.insert(0, Finder())
try:
    number_text._import_undisturbed()
except Interrupted as stop:
    print(seen, stop.signum == signal.SIGHUP)
"""


def test_a_signal_during_the_orjson_import_waits_for_its_end():
    """orjson's extension module crashes (SIGSEGV) when kinacc's signal handler raises inside
    its initialisation: the signal is held back until the import is over, then delivered."""
    import subprocess
    import sys

    done = subprocess.run([sys.executable, "-c", HELD_BACK], capture_output=True, text=True,
                          timeout=60)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "['initialised'] True"
