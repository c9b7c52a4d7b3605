"""Fixtures for every test that runs with Django (registered by tests/conftest.py when
pytest-django is loaded; the engine's tests run without it)."""

import shutil
from pathlib import Path

import pytest
from django.core.cache import cache
from django.db import connections, transaction
from django.test import override_settings
from pytest_django.plugin import blocking_manager_key

from tests.object_store import object_store, object_store_server  # noqa: F401 - fixtures
from tests.workers import shared_media, start_worker  # noqa: F401 - fixtures for every test


def _restores_itself(item: pytest.Item | None) -> bool:
    marker = item.get_closest_marker("django_db") if item else None
    return bool(marker and marker.kwargs.get("transaction"))  # serialized_rollback: conftest.py


@pytest.hookimpl(wrapper=True)
def pytest_runtest_teardown(item: pytest.Item, nextitem: pytest.Item | None):
    """A transactional test ends with a flush: every table empty, the migrations' rows (the
    catalog, the role groups) gone; the next one restores them first (serialized_rollback).
    Run alone, pytest-django puts every transactional test after the others; under xdist
    `--dist loadfile` a worker runs a file's transactional tests and then another file's
    rolled-back ones, which would find an empty database. So the rows are put back here unless
    the next test restores them itself. After the last test (no next one) the session's test
    database is already dropped: nothing to restore."""
    result = yield
    if nextitem is not None and _restores_itself(item) and not _restores_itself(nextitem):
        with item.config.stash[blocking_manager_key].unblock():
            for connection in connections.all():
                if hasattr(connection, "_test_serialized_contents"):
                    connection.creation.deserialize_db_from_string(
                        connection._test_serialized_contents
                    )
    return result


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


@pytest.fixture(scope="module")
def _demo_benchmark_of_module(
    tmp_path_factory, django_db_setup, django_db_blocker
) -> tuple[object, Path]:
    """The demo benchmark seeded once for a module (seeding is a second or two, and most of
    the time of a test that needs it), inside a transaction rolled back at the module's end:
    each test runs in a savepoint of it, so what one test changes the next does not see.
    Its ground-truth files are kept in a folder of their own, copied into each test's."""
    from portal.demo import demo_benchmark_seed  # the apps are ready only once Django is set up

    media = tmp_path_factory.mktemp("demo-benchmark")
    with (
        override_settings(MEDIA_ROOT=media),
        django_db_blocker.unblock(),
        transaction.atomic(),
    ):
        benchmark = demo_benchmark_seed()
        yield benchmark, media
        transaction.set_rollback(True)


@pytest.fixture
def demo_benchmark(request, _demo_benchmark_of_module, db, settings) -> object:
    """What `demo_benchmark_seed()` gives, seeded once per module (see above), for a
    non-transactional test; its ground-truth files are copied into the test's MEDIA_ROOT.
    A transactional test seeds for itself: its flush would meet the module's transaction."""
    marker = request.node.get_closest_marker("django_db")
    if marker and marker.kwargs.get("transaction"):
        raise pytest.UsageError(f"{request.node.nodeid}: demo_benchmark is not transactional")
    benchmark, media = _demo_benchmark_of_module
    here = Path(settings.MEDIA_ROOT)
    if here.resolve() != media.resolve():
        shutil.copytree(media, here, dirs_exist_ok=True)
    return benchmark
