"""Under pytest-xdist each worker process gets its own Redis broker db and media folder
(portal/settings/test.py): a test on one worker flushes its broker (tests/workers.py) and fills
its media while the other worker's tests run."""

import os

import pytest
from django.core.exceptions import ImproperlyConfigured

from portal.settings import test as test_settings

VARIABLES = (
    "PYTEST_XDIST_WORKER",
    "PYTEST_XDIST_WORKER_COUNT",
    "TEST_CELERY_BROKER_URL",
    "TEST_MEDIA_ROOT",
    "TEST_LOAD_REDIS_URL",
    test_settings.PER_WORKER_MARK,
)


@pytest.fixture
def environ(monkeypatch) -> pytest.MonkeyPatch:
    for name in VARIABLES:
        monkeypatch.delenv(name, raising=False)
    return monkeypatch


def _worker(environ, worker: str, count: int) -> dict[str, str]:
    environ.setenv("PYTEST_XDIST_WORKER", worker)
    environ.setenv("PYTEST_XDIST_WORKER_COUNT", str(count))
    test_settings.per_xdist_worker_environment()
    return {name: os.environ.get(name) for name in VARIABLES}


def test_each_worker_gets_the_db_below_the_previous_and_its_own_media(environ):
    environ.setenv("TEST_CELERY_BROKER_URL", "redis://127.0.0.1:6379/8")
    environ.setenv("TEST_MEDIA_ROOT", "/srv/media")
    first = _worker(environ, "gw0", 3)
    assert first["TEST_CELERY_BROKER_URL"] == "redis://127.0.0.1:6379/8"
    assert first["TEST_MEDIA_ROOT"] == "/srv/media-gw0"

    environ.setenv("TEST_CELERY_BROKER_URL", "redis://127.0.0.1:6379/8")
    environ.setenv("TEST_MEDIA_ROOT", "/srv/media")
    environ.delenv(test_settings.PER_WORKER_MARK)
    third = _worker(environ, "gw2", 3)
    assert third["TEST_CELERY_BROKER_URL"] == "redis://127.0.0.1:6379/6"
    assert third["TEST_MEDIA_ROOT"] == "/srv/media-gw2"
    assert third[test_settings.PER_WORKER_MARK] == "gw2"


def test_a_process_started_by_a_test_keeps_what_its_worker_was_given(environ):
    """A Celery worker started by a test inherits PYTEST_XDIST_WORKER: deriving again would
    put it on the next worker's broker."""
    environ.setenv("TEST_CELERY_BROKER_URL", "redis://127.0.0.1:6379/12")
    given = _worker(environ, "gw1", 2)
    assert given["TEST_CELERY_BROKER_URL"] == "redis://127.0.0.1:6379/11"
    again = _worker(environ, "gw1", 2)
    assert again == given


def test_without_xdist_nothing_changes(environ):
    environ.setenv("TEST_CELERY_BROKER_URL", "redis://127.0.0.1:6379/8")
    test_settings.per_xdist_worker_environment()
    assert os.environ["TEST_CELERY_BROKER_URL"] == "redis://127.0.0.1:6379/8"
    assert "TEST_MEDIA_ROOT" not in os.environ


@pytest.mark.parametrize(
    ("base", "count", "load", "named"),
    [
        (1, 3, None, "-1..1"),  # below db 0
        (15, 2, None, "14..15"),  # the load smoke's default 14
        (10, 2, "redis://127.0.0.1:6379/9", "9..10"),  # TEST_LOAD_REDIS_URL's db
    ],
)
def test_workers_are_refused_a_db_below_0_or_a_benchmarks(environ, base, count, load, named):
    environ.setenv("TEST_CELERY_BROKER_URL", f"redis://127.0.0.1:6379/{base}")
    if load:
        environ.setenv("TEST_LOAD_REDIS_URL", load)
    with pytest.raises(ImproperlyConfigured, match=named):
        _worker(environ, "gw0", count)
