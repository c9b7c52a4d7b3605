"""benchmarks/load.py end to end with tiny bounds: it builds the stack (its own database,
gunicorn, 2 Celery workers), runs the locust scenario, prints every request type with no
error, scores what it submitted, stops by itself and leaves nothing behind.

No database of the suite: the benchmark makes and drops its own (`rawseeds_load_smoke`, with
the xdist worker's `_gw<i>` under `-n`) on the server of TEST_DATABASE_URL, and uses its own
Redis database (TEST_LOAD_REDIS_URL, by default db 14 of TEST_CELERY_BROKER_URL's server),
which it empties: portal/settings/test.py keeps the suite's per-worker brokers off it."""

from __future__ import annotations

import os
import re
import socket
import subprocess
import sys
from pathlib import Path
from urllib.parse import urlsplit, urlunsplit

import psycopg
import pytest

ROOT = Path(__file__).resolve().parents[2]
pytestmark = pytest.mark.slow

_WORKER = os.environ.get("PYTEST_XDIST_WORKER")
DATABASE = "rawseeds_load_smoke" + (f"_{_WORKER}" if _WORKER else "")
REQUEST_TYPES = (
    "table page",
    "table grouped",
    "table sorted",
    "table filtered",
    "table page 2",
    "BS page",
    "status poll",
    "API submit",
    "API solution poll",
)
# ... errors, error %, and the server's CPU ms per request (none for "submit → scored").
ROW = re.compile(
    r"^(?P<name>.+?)\s+(?P<count>\d+)(?:\s+\d+){3}\s+(?P<errors>\d+)\s+[\d.]+%(?:\s+[\d.]+){0,2}$"
)


def _server(url: str) -> str:
    parts = urlsplit(url)
    return urlunsplit((parts.scheme, parts.netloc, "", "", ""))


def _database_exists(server: str) -> bool:
    with psycopg.connect(f"{server}/postgres", autocommit=True) as connection:
        found = connection.execute("SELECT 1 FROM pg_database WHERE datname = %s", [DATABASE])
        return found.fetchone() is not None


def test_the_load_benchmark_runs_with_no_error_and_cleans_up():
    server = _server(os.environ.get("TEST_DATABASE_URL", "postgres://postgres@127.0.0.1:5432"))
    broker = urlsplit(os.environ.get("TEST_CELERY_BROKER_URL", "redis://127.0.0.1:6379/12"))
    redis = os.environ.get(
        "TEST_LOAD_REDIS_URL", urlunsplit((broker.scheme, broker.netloc, "/14", "", ""))
    )
    env = {**os.environ, "BENCH_DATABASE_URL": server, "BENCH_LOAD_REDIS": redis}
    for name in ("DJANGO_SETTINGS_MODULE", "DATABASE_URL", "CELERY_BROKER_URL", "CACHE_URL"):
        env.pop(name, None)  # the benchmark's processes get production's variables, not ours
    # 5 users, one of them submitting; almost no think time, so that in 8 s every browsing
    # request type comes up (the rarest has 1 chance in 19 per request, of about 150). No
    # ramp-up: every request is in the table, the submitter's first BS sent at once.
    done = subprocess.run(
        [
            sys.executable, str(ROOT / "benchmarks" / "load.py"), "--users", "5",
            "--duration", "8", "--bs", "200", "--database", DATABASE, "--think", "0,0.1",
            "--poll", "0.5", "--gunicorn-workers", "2", "--threads", "2", "--ramp", "0",
        ],
        cwd=ROOT, env=env, capture_output=True, text=True, timeout=240,
    )  # fmt: skip
    out = done.stdout
    assert done.returncode == 0, out + done.stderr

    rows = {}
    for line in out.splitlines():
        if match := ROW.match(line.strip()):
            rows[match["name"]] = (int(match["count"]), int(match["errors"]))
    for name in REQUEST_TYPES:
        assert name in rows, f"no row {name!r} in:\n{out}"
        count, errors = rows[name]
        assert count > 0 and errors == 0, f"{name}: {count} requests, {errors} errors\n{out}"
    total = re.search(r"^errors: (\d+) of (\d+)$", out, re.M)
    assert total is not None and total[1] == "0" and int(total[2]) > 0, out
    # What was submitted got scored by the workers, within the run.
    bss = re.search(r"BSs submitted (\d+), scored (\d+), failed (\d+)", out)
    assert bss is not None and int(bss[2]) >= 1 and bss[3] == "0", out
    assert rows["submit → scored"] == (int(bss[2]), 0), out

    # Torn down: the database is gone and nothing listens where gunicorn did.
    assert not _database_exists(server)
    port = int(re.search(r"gunicorn at http://127\.0\.0\.1:(\d+)", out)[1])
    with socket.socket() as probe:
        assert probe.connect_ex(("127.0.0.1", port)) != 0, "gunicorn still answers"
