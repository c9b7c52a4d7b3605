"""Fixtures for every test that runs with Django (registered by tests/conftest.py when
pytest-django is loaded; the engine's tests run without it)."""

import pytest
from django.core.cache import cache

from tests.workers import shared_media, start_worker  # noqa: F401 - fixtures for every test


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
