"""The package, its tests and its examples are typed and PEP 8: mypy
--strict and pycodestyle (lines of at most 99 characters) find nothing."""

from __future__ import annotations

import os
from pathlib import Path

import pycodestyle  # type: ignore[import-untyped]  # (it ships no type hints)
from mypy import api

PYTHON = Path(__file__).resolve().parents[1]
MITSUBA = PYTHON.parent / "hosts" / "mitsuba"
SOURCES = [str(PYTHON / "decoupled"), str(PYTHON / "tests"), str(PYTHON / "examples"),
           str(PYTHON / "build_ffi.py"), str(PYTHON / "setup.py"), str(MITSUBA)]


def test_mypy_strict() -> None:
    cache = os.environ.get("DECOUPLED_TEST_SCRATCH", str(PYTHON / "build")) + "/mypy-cache"
    # The package under python/, the tests' own modules (conftest) under tests/.
    os.environ["MYPYPATH"] = f"{PYTHON}:{PYTHON / 'tests'}:{PYTHON / 'examples'}:{MITSUBA}"
    out, err, rc = api.run(["--strict", "--cache-dir", cache, "--python-version", "3.11",
                            "--explicit-package-bases", *SOURCES])
    assert rc == 0, out + err


def test_pep8() -> None:
    style = pycodestyle.StyleGuide(max_line_length=99)
    report = style.check_files(SOURCES)
    assert report.total_errors == 0
