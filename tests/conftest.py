"""Fixtures shared by the whole suite."""

import os
from pathlib import Path

import pytest
from django.core.cache import cache

from tests.workers import shared_media, start_worker  # noqa: F401 - fixtures for every test

# The real RAWSEEDS files live beside the repository (../shared/data/rawseeds), never in it;
# $RAWSEEDS_DATA names them for a checkout kept elsewhere (a second worktree).
RAWSEEDS = Path(
    os.environ.get("RAWSEEDS_DATA")
    or Path(__file__).resolve().parents[2] / "shared" / "data" / "rawseeds"
)


@pytest.fixture(scope="session")
def rawseeds() -> Path:
    if not RAWSEEDS.is_dir():
        pytest.fail(f"the RAWSEEDS sample data is missing: {RAWSEEDS}")
    return RAWSEEDS


@pytest.fixture(autouse=True)
def _fresh_cache() -> None:
    """Login-failure counts and API request rates live in the cache (per process): every test
    starts with none, so one test's failed log-ins never lock another's."""
    cache.clear()
