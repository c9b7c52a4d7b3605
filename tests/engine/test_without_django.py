"""The engine's tests run without Django (`pytest tests/engine -p no:django`): the engine
never imports it, and neither do the suite's root conftest nor these tests."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]  # the repository
# A fast part of the engine's tests (the whole folder takes minutes), with this file.
SUBSET = ["tests/engine/test_without_django.py", "tests/engine/test_stats.py"]
ALONE = "tests/engine/test_without_django.py::test_nothing_here_loads_django"


def test_nothing_here_loads_django():
    if "pytest_django" in sys.modules:
        pytest.skip("run by the suite with Django; the test below runs it without")
    assert "django" not in sys.modules


def test_the_engine_tests_pass_without_django():
    if "pytest_django" not in sys.modules:
        pytest.skip("this is the run without Django")
    run = subprocess.run(
        [
            sys.executable,
            "-m",
            "pytest",
            *SUBSET,
            "-p",
            "no:django",
            "-p",
            "no:cacheprovider",
            "-q",
            "-rA",
        ],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert run.returncode == 0, run.stdout + run.stderr
    assert f"PASSED {ALONE}" in run.stdout, run.stdout
