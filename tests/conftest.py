"""Fixtures shared by the whole suite."""

import os
from pathlib import Path

import pytest
from django.core.cache import cache

from tests.workers import shared_media, start_worker  # noqa: F401 - fixtures for every test

# The real RAWSEEDS files live beside the repository (../shared/data/rawseeds), never in it;
# RAWSEEDS_DATA names another folder (a clone that is not beside them, e.g. a git worktree).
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


@pytest.fixture
def page_rates_lifted(settings) -> None:
    """For a test that walks many pages from one address within a minute (every table view's
    exports, say): the pages' rates (portal/ratelimits.py) are not what it is about."""
    settings.PAGE_THROTTLE_RATES = {
        scope: {kind: "1000000/min" for kind in rates}
        for scope, rates in settings.PAGE_THROTTLE_RATES.items()
    }


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """A transactional test must restore the migrations' rows (the role groups, the catalog):
    its flush empties them, and the post_migrate handler that re-creates the curators group
    would then clash with the next test's restore. Refused at collection, not found later as
    errors in whichever tests happen to run after it."""
    careless = []
    for item in items:
        marker = item.get_closest_marker("django_db")
        if marker and marker.kwargs.get("transaction") and not marker.kwargs.get(
            "serialized_rollback"
        ):
            careless.append(item.nodeid)
    if careless:
        raise pytest.UsageError(
            "transactional tests without serialized_rollback=True: " + ", ".join(careless)
        )
