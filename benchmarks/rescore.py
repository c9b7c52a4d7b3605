"""Wall time to re-score 1,000 BSs after a corner amendment, with 1 and 2 worker processes.

Run alone (`python benchmarks/rescore.py`) or from `benchmarks/portal.py`. It creates its own
PostgreSQL database and Redis database, builds 1,000 scored BSs by copying one demo BS (same
files, same scores: what matters is the re-scoring work), amends the office corner list, and
times real `celery worker` processes until every entry is done. Prints figures (with the CPU
seconds the workers used, from their rusage, and the load average: the machine may be shared),
asserts nothing. Target (issue #15): at least 40 BSs a second with 2 workers, at most 10
queries per BS.
"""

from __future__ import annotations

import os
import resource
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from celery_workers import worker_command

ROOT = Path(__file__).resolve().parents[1]
DATABASE = os.environ.get("BENCH_RESCORE_DATABASE", "rawseeds_bench_rescore")
BROKER = os.environ.get("BENCH_RESCORE_BROKER", "redis://127.0.0.1:6379/13")
ADMIN_URL = os.environ.get(
    "BENCH_ADMIN_DATABASE_URL", "postgres://postgres@127.0.0.1:5432/postgres"
)
BSS = int(os.environ.get("BENCH_RESCORE_BSS", "1000"))
OFFICE_LASER = "Demo laser SLAM on DemoOffice_2026-01-05a"


def _recreate_database() -> None:
    import psycopg

    with psycopg.connect(ADMIN_URL, autocommit=True) as connection:
        connection.execute(f'DROP DATABASE IF EXISTS "{DATABASE}" WITH (FORCE)')
        connection.execute(f'CREATE DATABASE "{DATABASE}"')


def _environment(media: Path) -> dict[str, str]:
    base = ADMIN_URL.rsplit("/", 1)[0]
    return {
        **os.environ,
        "DJANGO_SETTINGS_MODULE": "portal.settings.test",
        "TEST_DATABASE_URL": f"{base}/{DATABASE}",
        "TEST_CELERY_BROKER_URL": BROKER,
        "TEST_MEDIA_ROOT": str(media),
        "PYTHONPATH": str(ROOT),
    }


def _setup(media: Path) -> None:
    os.environ.update(_environment(media))
    sys.path.insert(0, str(ROOT))
    import django

    django.setup()
    from django.core.management import call_command

    call_command("migrate", verbosity=0)


def _clone_bss(count: int) -> list[int]:
    """`count` copies of the demo laser-SLAM BS of the office: rows only, sharing its files."""
    from portal.demo import demo_benchmark_seed, demo_solutions_seed
    from portal.demo.copies import demo_solution_copies

    demo_benchmark_seed()
    demo_solutions_seed()
    return demo_solution_copies(title=OFFICE_LASER, count=count)


def _amend(delta: float) -> object:

    import numpy as np

    from catalog.models import Location
    from groundtruth.models import GroundTruthKind, GroundTruthSeries
    from groundtruth.selectors import series_current_version, version_content
    from groundtruth.services import ground_truth_amend
    from scoring.engine import readers
    from scoring.engine.data import Landmarks
    from scoring.engine.maps import corners_text
    from scoring.selectors import version_rescoring

    series = GroundTruthSeries.objects.get(
        kind=GroundTruthKind.CORNERS, location=Location.objects.get(key="demo-office")
    )
    current = series_current_version(series)
    corners = readers.read_landmarks(version_content(current), name="c")
    xy = np.array(corners.xy)
    xy[0, 0] += delta
    moved = corners_text(Landmarks(ids=corners.ids, xy=xy))
    amendment = ground_truth_amend(
        series=series,
        content=moved.encode(),
        file_name="bench.txt",
        author=None,
        justification=f"benchmark: corner moved by {delta} m",
    )
    return version_rescoring(version=amendment.version)


def _start_workers(count: int, media: Path, logs: Path) -> list[subprocess.Popen]:
    workers = []
    for number in range(count):
        log = (logs / f"worker-{number}.log").open("wb")
        workers.append(
            subprocess.Popen(
                worker_command(f"bench{number}"),
                cwd=ROOT,
                env=_environment(media),
                stdout=log,
                stderr=subprocess.STDOUT,
                start_new_session=True,
            )
        )
    return workers


def _stop(workers: list[subprocess.Popen]) -> None:
    for worker in workers:
        if worker.poll() is None:
            os.killpg(worker.pid, signal.SIGTERM)
    for worker in workers:
        try:
            worker.wait(timeout=30)
        except subprocess.TimeoutExpired:
            os.killpg(worker.pid, signal.SIGKILL)
            worker.wait()


def run() -> None:
    import redis

    _recreate_database()
    with tempfile.TemporaryDirectory(prefix="rescore-bench-") as folder:
        media = Path(folder) / "media"
        _setup(media)
        from scoring.rescoring import rescoring_progress

        started = time.perf_counter()
        _clone_bss(BSS)
        took = time.perf_counter() - started
        print(f"built {BSS:,} scored BSs (plus the demo's) in {took:.1f} s")
        rates = {}
        for workers_count, delta in ((1, 1.0), (2, 1.0)):
            redis.Redis.from_url(BROKER).flushdb()
            cpu_before = _children_cpu()
            workers = _start_workers(workers_count, media, Path(folder))
            time.sleep(4)  # let them connect: the timing is of re-scoring, not of start-up
            try:
                started = time.perf_counter()
                rescoring = _amend(delta)
                while not rescoring_progress(rescoring)["finished"]:
                    time.sleep(0.2)
                elapsed = time.perf_counter() - started
            finally:
                _stop(workers)
            cpu = _children_cpu() - cpu_before  # start-up included: the workers are reaped
            progress = rescoring_progress(rescoring)
            rate = rates[workers_count] = progress["total"] / elapsed
            print(
                f"{workers_count} worker(s): re-scored {progress['total']:,} BSs "
                f"({progress['failed']} failed) in {elapsed:.1f} s = {rate:.1f} BSs/s; "
                f"workers' CPU {cpu:.1f} s ({1000 * cpu / progress['total']:.1f} ms per BS, "
                f"with start-up); load average {_load()}"
                + ("   (target: at least 40 BSs/s with 2 workers)" if workers_count == 2 else "")
            )
        print(f"scaling 1 -> 2 workers: {rates[2] / rates[1]:.2f}x")
        redis.Redis.from_url(BROKER).flushdb()
        _print_queries_per_bs(_amend(1.0), redis.Redis.from_url(BROKER))
    from django.db import connections

    connections.close_all()
    _recreate_database_drop()


def _print_queries_per_bs(rescoring, broker) -> None:
    """The queries of one batch of re-scoring, run in this process (no worker running)."""
    from django.db import connection
    from django.test.utils import CaptureQueriesContext

    from scoring.rescoring import BATCH, rescoring_run_entries

    broker.flushdb()  # the amendment's tasks: this process runs one batch itself
    ids = list(rescoring.entries.order_by("pk").values_list("pk", flat=True)[: BATCH + 1])
    rescoring_run_entries(entry_ids=ids[:1])  # the worker's caches, as after its first batch
    connection.queries_log.clear()  # full from the set-up: the capture would count nothing
    with CaptureQueriesContext(connection) as queries:
        rescoring_run_entries(entry_ids=ids[1:])
    control = sum(q["sql"] in ("BEGIN", "COMMIT") for q in queries.captured_queries)
    count = len(ids) - 1
    print(
        f"queries: {(len(queries) - control) / count:.1f} statements per re-scored BS in a "
        f"batch of {count} (target: at most 10), and {control / count:.1f} BEGIN/COMMIT"
    )


def _children_cpu() -> float:
    """User + system CPU seconds of the child processes reaped so far (the workers)."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def _load() -> str:
    return " ".join(f"{value:.2f}" for value in os.getloadavg())


def _recreate_database_drop() -> None:
    import psycopg

    with psycopg.connect(ADMIN_URL, autocommit=True) as connection:
        connection.execute(f'DROP DATABASE IF EXISTS "{DATABASE}" WITH (FORCE)')


if __name__ == "__main__":
    run()
