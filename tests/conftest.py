"""Shared fixtures: the shipped linkages, loaded once per session."""

from __future__ import annotations

import os
import pathlib

import pytest

from kinacc.input.catalog import linkage_dir
from kinacc.input.loader import load

ROOT = pathlib.Path(__file__).resolve().parent.parent


#: DH rows of the two wrist-partitioned arms, for tests that write variants of them.
PUMA_DH_ROWS = """    - [1, theta1, 0, 0, pi/2]
    - [2, theta2, 0, 431.8, 0]
    - [3, theta3, 150.05, 20.32, -pi/2]
    - [4, theta4, 431.8, 0, pi/2]
    - [5, theta5, 0, 0, -pi/2]
    - [6, theta6, 0, 0, 0]"""
FANUC_DH_ROWS = """    - [0, -, -, 0, 0]
    - [1, theta1, 350, 150, -pi/2]
    - [2, theta2, 0, 250, 0]
    - [3, theta3, 0, 75, -pi/2]
    - [4, theta4, 290, 0, pi/2]
    - [5, theta5, 0, 0, -pi/2]
    - [6, theta6, 80, -, -]"""

#: A planar 2R arm (links 300 and 200 mm, distal DH), as a file head: add its ``motion:``.
PLANAR_2R_HEAD = """name: planar 2R arm
units: {length: mm, angle: deg}
dh:
  convention: distal
  columns: [i, theta, d, a, alpha]
  rows:
    - [1, theta1, 0, 300, 0]
    - [2, theta2, 0, 200, 0]
"""

#: A SCARA-like RRRP arm (all axes parallel: a Schönflies chain), distal DH, as a file head.
SCARA_HEAD = """units: {length: mm, angle: deg}
dh:
  convention: distal
  columns: [i, theta, d, a, alpha]
  rows:
    - [1, theta1, 400, 325, 0]
    - [2, theta2, 0, 275, 180]
    - [3, theta3, 0, 0, 0]
    - [4, 0, d4, 0, 0]
"""


def write(tmp_path, text: str, name: str = "linkage.yaml") -> str:
    """Write ``text`` to a file in ``tmp_path`` and return its path."""
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return str(path)


@pytest.fixture(scope="session")
def fanuc():
    return load(str(linkage_dir() / "fanuc-200ib.yaml"))


@pytest.fixture(scope="session")
def puma():
    return load(str(linkage_dir() / "puma560.yaml"))


@pytest.fixture(scope="session")
def four_bar():
    return load(str(linkage_dir() / "spherical-four-bar.yaml"))


@pytest.fixture(autouse=True)
def _no_debug(monkeypatch):
    monkeypatch.delenv("KINACC_DEBUG", raising=False)
    os.environ.setdefault("COLUMNS", "100")
