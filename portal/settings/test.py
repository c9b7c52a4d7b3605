"""The suite runs against PostgreSQL and Redis (URLs from the environment, local by default)."""

import os
from pathlib import Path
from urllib.parse import urlsplit, urlunsplit

from django.core.exceptions import ImproperlyConfigured

from portal.settings.base import *  # noqa: F403
from portal.settings.base import VAR_DIR, env

DEFAULT_BROKER = "redis://127.0.0.1:6379/12"
# Redis databases the suite's Celery workers must never be given: the load benchmark's smoke
# run empties its own (tests/benchmarks/test_load_smoke.py), the rescore benchmark its 13.
BENCHMARK_REDIS_DBS = {13, 14}
# Set once the variables below are this xdist worker's: the processes a test starts (Celery
# workers, gunicorn) inherit them and PYTEST_XDIST_WORKER, and must not derive them again.
PER_WORKER_MARK = "RAWSEEDS_TEST_WORKER"


def _redis_db(url: str) -> int:
    return int(urlsplit(url).path.strip("/") or 0)


def per_xdist_worker_environment() -> None:
    """Under pytest-xdist (`-n N`) every worker process runs its own tests at the same time as
    the others, so what a test empties or fills must be its worker's alone: the Celery broker
    (tests/workers.py flushes it) is db `base - i` of TEST_CELERY_BROKER_URL's server for
    worker `gw<i>` (base, base-1, ...), and the media folder TEST_MEDIA_ROOT gets a `-gw<i>`
    suffix. Written back into the environment, where the worker processes and servers that
    tests start read them. pytest-django gives each worker its own test database (`_gw<i>`).
    Without xdist nothing changes."""
    worker = os.environ.get("PYTEST_XDIST_WORKER")
    if not worker or os.environ.get(PER_WORKER_MARK) == worker:
        return
    index = int(worker.removeprefix("gw"))
    count = int(os.environ.get("PYTEST_XDIST_WORKER_COUNT") or index + 1)
    broker = urlsplit(os.environ.get("TEST_CELERY_BROKER_URL") or DEFAULT_BROKER)
    base = _redis_db(broker.geturl())
    used = set(range(base - count + 1, base + 1))
    load_db = os.environ.get("TEST_LOAD_REDIS_URL")
    reserved = BENCHMARK_REDIS_DBS | ({_redis_db(load_db)} if load_db else set())
    if base - count + 1 < 0 or used & reserved:
        raise ImproperlyConfigured(
            f"TEST_CELERY_BROKER_URL: {count} xdist workers take Redis dbs "
            f"{base - count + 1}..{base}, which must be 0 or above and not the benchmarks' "
            f"{sorted(reserved)}: choose another base db"
        )
    os.environ["TEST_CELERY_BROKER_URL"] = urlunsplit(broker._replace(path=f"/{base - index}"))
    media = os.environ.get("TEST_MEDIA_ROOT") or str(VAR_DIR / "test-media")
    os.environ["TEST_MEDIA_ROOT"] = f"{Path(media)}-{worker}"
    os.environ[PER_WORKER_MARK] = worker


per_xdist_worker_environment()

DATABASES = {
    "default": env.db("TEST_DATABASE_URL", default="postgres://postgres@127.0.0.1:5432/rawseeds")
}
CELERY_BROKER_URL = env("TEST_CELERY_BROKER_URL", default=DEFAULT_BROKER)
CELERY_BROKER_TRANSPORT_OPTIONS = {
    "visibility_timeout": CELERY_VISIBILITY_TIMEOUT,  # noqa: F405
    "unacked_restore_interval": 2,
    "unacked_restore_throttle": 1,
}
PASSWORD_HASHERS = ["django.contrib.auth.hashers.MD5PasswordHasher"]  # speed: tests only
EMAIL_BACKEND = "django.core.mail.backends.locmem.EmailBackend"
# Worker processes started by the tests read the same files: they get the same folder.
MEDIA_ROOT = env.path("TEST_MEDIA_ROOT", default=str(VAR_DIR / "test-media"))
