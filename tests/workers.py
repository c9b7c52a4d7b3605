"""A real Celery worker process against the test PostgreSQL database and Redis (fixtures
`start_worker` and `shared_media`, registered for the whole suite in tests/conftest.py).

Tests that use it are transactional (the worker must see committed rows) and restore the
catalog's migration data afterwards (`serialized_rollback`). Leases and the sweep are short so
that recovery after a killed worker happens in seconds, not the production minutes.
"""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest
import redis
from django.conf import settings
from django.db import connection

ROOT = Path(__file__).resolve().parents[1]  # the repository
LEASE_S = 4
SWEEP_S = 2
RETRY_DELAY_S = 1  # production's 5 s: the tests wait for the retries, they do not time them


@pytest.fixture
def shared_media(settings, tmp_path) -> Path:
    media = tmp_path / "media"
    settings.MEDIA_ROOT = media
    settings.SCORING_LEASE_S = LEASE_S
    settings.SCORING_QUEUE_LEASE_S = LEASE_S
    return media


def _database_url() -> str:
    db = connection.settings_dict
    return f"postgres://{db['USER']}@{db['HOST'] or '127.0.0.1'}:{db['PORT'] or 5432}/{db['NAME']}"


class Worker:
    """One `celery worker -B` process group; killable like a machine that dies."""

    def __init__(self, process: subprocess.Popen, log: Path):
        self.process = process
        self.log = log

    def wait_ready(self, timeout: float = 60.0) -> None:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if "ready." in self.log.read_text(errors="replace"):
                return
            if self.process.poll() is not None:
                break
            time.sleep(0.2)
        raise AssertionError(f"worker not ready:\n{self.log.read_text(errors='replace')[-3000:]}")

    def kill(self) -> None:
        """SIGKILL the whole process group: main process, pool children and beat."""
        if self.process.poll() is None:
            os.killpg(self.process.pid, signal.SIGKILL)
            self.process.wait(timeout=30)

    @contextlib.contextmanager
    def consumer_frozen(self) -> Iterator[None]:
        """SIGSTOP the main process only: it takes no new message from the broker while its
        pool child goes on with (and renews the lease of) the task it already has.

        A test that needs messages to wait in the broker cannot count on a task outlasting
        its own steps: the engine keeps getting faster.
        """
        os.kill(self.process.pid, signal.SIGSTOP)
        try:
            yield
        finally:
            os.kill(self.process.pid, signal.SIGCONT)

    def stop(self) -> None:
        if self.process.poll() is None:
            os.killpg(self.process.pid, signal.SIGTERM)
            try:
                self.process.wait(timeout=20)
            except subprocess.TimeoutExpired:
                self.kill()


@pytest.fixture
def start_worker(shared_media, tmp_path) -> Iterator[Callable[..., Worker]]:
    broker = settings.CELERY_BROKER_URL
    redis.Redis.from_url(broker).flushdb()
    workers: list[Worker] = []

    def start(**extra_env: str) -> Worker:
        number = len(workers)
        log = tmp_path / f"worker-{number}.log"
        env = {
            **os.environ,
            "DJANGO_SETTINGS_MODULE": "portal.settings.test",
            "TEST_DATABASE_URL": _database_url(),
            "TEST_CELERY_BROKER_URL": broker,
            "TEST_MEDIA_ROOT": str(shared_media),
            "SCORING_LEASE_S": str(LEASE_S),
            "SCORING_QUEUE_LEASE_S": str(LEASE_S),
            "SCORING_SWEEP_INTERVAL_S": str(SWEEP_S),
            "SCORING_RETRY_DELAY_S": str(RETRY_DELAY_S),
            **extra_env,
        }
        command = [
            sys.executable,
            "-m",
            "celery",
            "-A",
            "portal",
            "worker",
            "-B",
            "--concurrency",
            "1",
            "--loglevel",
            "INFO",
            "--without-gossip",
            "--without-mingle",
            "--schedule",
            str(tmp_path / f"beat-{number}"),
            "-n",
            f"test{number}@%h",
        ]
        with log.open("wb") as out:
            process = subprocess.Popen(
                command,
                cwd=ROOT,
                env=env,
                stdout=out,
                stderr=subprocess.STDOUT,
                start_new_session=True,
            )
        worker = Worker(process, log)
        workers.append(worker)
        worker.wait_ready()
        return worker

    yield start
    # Killed, not stopped: the test is over, and a warm shutdown (its beat, its pool) costs
    # seconds per worker; nothing it leaves matters (the broker is emptied, the rows flushed).
    for worker in workers:
        worker.kill()
    redis.Redis.from_url(broker).flushdb()


def wait_for(predicate: Callable[[], object], *, timeout: float, what: str) -> object:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(0.05)
    raise AssertionError(f"timed out after {timeout} s waiting for {what}")
