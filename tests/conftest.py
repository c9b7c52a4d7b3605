"""Fixtures shared by the whole suite."""

from pathlib import Path

import pytest

from tests.workers import shared_media, start_worker  # noqa: F401 - fixtures for every test

# The real RAWSEEDS files live beside the repository (../shared/data/rawseeds), never in it.
RAWSEEDS = Path(__file__).resolve().parents[2] / "shared" / "data" / "rawseeds"


@pytest.fixture(scope="session")
def rawseeds() -> Path:
    if not RAWSEEDS.is_dir():
        pytest.fail(f"the RAWSEEDS sample data is missing: {RAWSEEDS}")
    return RAWSEEDS
