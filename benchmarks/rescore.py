"""Wall time to re-score 1,000 BSs after a corner amendment, with 1 and 2 worker processes.

Run alone (`python benchmarks/rescore.py`) or from `benchmarks/portal.py`. It creates its own
PostgreSQL database and Redis database, builds 1,000 scored BSs by copying one demo BS (same
files, same scores: what matters is the re-scoring work), amends the office corner list, and
times real `celery worker` processes until every entry is done. Prints figures, asserts
nothing. Target: at least 20 BSs a second with 2 workers.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DATABASE = os.environ.get("BENCH_RESCORE_DATABASE", "rawseeds_bench_rescore")
BROKER = os.environ.get("BENCH_RESCORE_BROKER", "redis://127.0.0.1:6379/13")
ADMIN_URL = os.environ.get(
    "BENCH_ADMIN_DATABASE_URL", "postgres://postgres@127.0.0.1:5432/postgres"
)
BSS = int(os.environ.get("BENCH_RESCORE_BSS", "1000"))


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
    from django.db import transaction

    from portal.demo import demo_benchmark_seed, demo_solutions_seed
    from scoring.models import Score, TableEntry
    from submissions.models import Submission, SubmissionFile

    demo_benchmark_seed()
    demo_solutions_seed()
    template = Submission.objects.get(title__startswith="Demo laser SLAM on DemoOffice_2026-01-05a")
    files = list(template.files.all())
    scores = list(template.scores.prefetch_related("gt_versions"))
    streams = list(template.sensor_streams.all())
    with transaction.atomic():
        clones = []
        for number in range(count):
            clone = Submission.objects.get(pk=template.pk)
            clone.pk = None
            clone.title = f"{template.title} #{number}"
            clones.append(clone)
        Submission.objects.bulk_create(clones, batch_size=500)
        ids = [c.pk for c in clones]
        through = Submission.sensor_streams.through
        through.objects.bulk_create(
            [through(submission_id=pk, sensorstream_id=s.pk) for pk in ids for s in streams]
        )
        SubmissionFile.objects.bulk_create(
            [
                SubmissionFile(
                    submission_id=pk,
                    item=f.item,
                    file=f.file.name,
                    original_name=f.original_name,
                    content_type=f.content_type,
                    sha256=f.sha256,
                    size=f.size,
                )
                for pk in ids
                for f in files
            ],
            batch_size=2000,
        )
        new_scores = [
            Score(
                submission_id=pk,
                measure=s.measure,
                gt_source=s.gt_source,
                gt_key=s.gt_key,
                engine_version=s.engine_version,
                headline=s.headline,
                summary=s.summary,
                error=s.error,
                arrays=s.arrays.name,
            )
            for pk in ids
            for s in scores
        ]
        Score.objects.bulk_create(new_scores, batch_size=2000)
        links = Score.gt_versions.through
        versions = {s.measure + s.gt_source: [v.pk for v in s.gt_versions.all()] for s in scores}
        links.objects.bulk_create(
            [
                links(score_id=n.pk, groundtruthversion_id=v)
                for n in new_scores
                for v in versions[n.measure + n.gt_source]
            ],
            batch_size=5000,
        )
        entries = []
        for pk, clone in zip(ids, clones, strict=True):
            row = TableEntry.objects.get(pk=template.pk)
            row.submission_id, row.title = pk, clone.title
            entries.append(row)
        TableEntry.objects.bulk_create(entries, batch_size=1000)
    return ids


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
                [
                    sys.executable,
                    "-m",
                    "celery",
                    "-A",
                    "portal",
                    "worker",
                    "--concurrency",
                    "1",
                    "--loglevel",
                    "WARNING",
                    "--without-gossip",
                    "--without-mingle",
                    "-n",
                    f"bench{number}@%h",
                ],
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
        for workers_count, delta in ((1, 1.0), (2, 1.0)):
            redis.Redis.from_url(BROKER).flushdb()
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
            progress = rescoring_progress(rescoring)
            rate = progress["total"] / elapsed
            print(
                f"{workers_count} worker(s): re-scored {progress['total']:,} BSs "
                f"({progress['failed']} failed) in {elapsed:.1f} s = {rate:.1f} BSs/s"
                + ("   (target: at least 20 BSs/s with 2 workers)" if workers_count == 2 else "")
            )
    from django.db import connections

    connections.close_all()
    _recreate_database_drop()


def _recreate_database_drop() -> None:
    import psycopg

    with psycopg.connect(ADMIN_URL, autocommit=True) as connection:
        connection.execute(f'DROP DATABASE IF EXISTS "{DATABASE}" WITH (FORCE)')


if __name__ == "__main__":
    run()
