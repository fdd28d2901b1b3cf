"""Shared set-up of the Python module's tests: where the CLI, the C++ reference program and the
repository are (set by ctest; by hand: PYTHONPATH=build/python pytest tests/python)."""
import os
import subprocess
from pathlib import Path

import pytest

SOURCE = Path(os.environ.get("GH_SOURCE_DIR", Path(__file__).resolve().parents[2]))
BUILD = SOURCE / "build"
CLI = Path(os.environ.get("GH_CLI", BUILD / "apps" / "grainhodge" / "grainhodge"))
REFERENCE = Path(os.environ.get("GH_PYTHON_REFERENCE", BUILD / "tests" / "python_reference"))
PACKING_10K = SOURCE / "tests" / "data" / "packing_10k.csv"


def cli(*args):
    """Runs the grainhodge program (one thread, quiet); fails the test with its stderr if it fails."""
    r = subprocess.run([str(CLI), "--quiet", "--threads", "1", *map(str, args)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return r.stdout


@pytest.fixture
def tmp(tmp_path):
    return tmp_path
