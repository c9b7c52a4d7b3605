"""Score-table speed: every view of the table page, the JSON API table and the exports, at
10,000 and at 100,000 scored BSs side by side (issue #15: every table view under 100 ms at
100,000).

For each size of `--bs` it creates a dedicated PostgreSQL database (`rawseeds_bench`, dropped
at the end, also after a failure; with `--keep`, `rawseeds_bench_<size>`, kept and used again
by the next run with `--keep`, migrated first, to EXPLAIN its queries or time a change without
seeding again), migrates it (which loads the RAWSEEDS catalog: 7 BPs × 11
datasets = 77 BP instances), then bulk-creates the scored BSs with their score-table rows spread
over the SLAM BPs' instances — `bulk_create`, not the services: this is a read benchmark. Some
rows are hidden, some are being re-scored, and measures are missing at realistic rates (SLE most
often). It is VACUUMed and ANALYZEd, as autovacuum leaves a table that is read.

Then it requests each view through Django's test client (the whole middleware stack, in this
process) and prints, per view, the median and the fastest server time of N runs after a
warm-up, each rendered afresh (the cache cleared: the first visitor of a view after a change),
the time spent in SQL, the number of SQL queries, the response size and the peak of Python
allocations; anonymous pages and exports also as served from the cache. At the end, every view
at each size side by side, and the slowest table view at the largest against the goal.

Figures only: nothing here passes or fails. Run it with `.venv/bin/python benchmarks/portal.py`
(`--runs`, `--bs 10000,100000`, `--keep`, `--no-rescore`; PostgreSQL from
BENCH_DATABASE_URL, default postgres@127.0.0.1:5432, the database's name from BENCH_DATABASE).
On a shared machine the figures are pessimistic: the load average is printed beside them.
"""

from __future__ import annotations

import argparse
import os
import random
import statistics
import sys
import time
import tracemalloc
from datetime import UTC, datetime, timedelta
from pathlib import Path
from urllib.parse import urlsplit

import psycopg
from psycopg import sql

ROOT = Path(__file__).resolve().parents[1]
# Another name (BENCH_DATABASE) lets two checkouts on one server run it at once.
DATABASE = os.environ.get("BENCH_DATABASE", "rawseeds_bench")
TARGET_MS = 100.0  # issue #15: every table view at 100,000 BSs
SERVER = os.environ.get("BENCH_DATABASE_URL", "postgres://postgres@127.0.0.1:5432")


def _admin_connection() -> psycopg.Connection:
    parts = urlsplit(SERVER)
    return psycopg.connect(
        host=parts.hostname or "127.0.0.1",
        port=parts.port or 5432,
        user=parts.username or "postgres",
        password=parts.password,
        dbname="postgres",
        autocommit=True,
    )


def database_create() -> None:
    with _admin_connection() as connection:
        connection.execute(
            sql.SQL("DROP DATABASE IF EXISTS {} WITH (FORCE)").format(sql.Identifier(DATABASE))
        )
        connection.execute(sql.SQL("CREATE DATABASE {}").format(sql.Identifier(DATABASE)))


def database_exists() -> bool:
    with _admin_connection() as connection:
        found = connection.execute("SELECT 1 FROM pg_database WHERE datname = %s", [DATABASE])
        return found.fetchone() is not None


def database_drop() -> None:
    with _admin_connection() as connection:
        connection.execute(
            sql.SQL("DROP DATABASE IF EXISTS {} WITH (FORCE)").format(sql.Identifier(DATABASE))
        )


def django_setup() -> None:
    """Django on the benchmark's database; called again for another (`--keep`: one a size)."""
    os.environ["DJANGO_SETTINGS_MODULE"] = "portal.settings.test"
    os.environ["TEST_DATABASE_URL"] = f"{SERVER.rstrip('/')}/{DATABASE}"
    if "django.apps" in sys.modules and sys.modules["django.apps"].apps.ready:
        from django.conf import settings
        from django.db import connections

        connections.close_all()
        settings.DATABASES["default"]["NAME"] = DATABASE
        connections["default"].settings_dict["NAME"] = DATABASE
        return
    os.environ["DEBUG"] = "0"  # as served: no query log kept
    sys.path.insert(0, str(ROOT))
    import django

    django.setup()
    from django.conf import settings

    settings.ALLOWED_HOSTS = [*settings.ALLOWED_HOSTS, "testserver"]
    # Speed, not the pages' rates (portal/ratelimits.py): one client asks every view often.
    settings.PAGE_THROTTLE_RATES = {
        scope: {kind: "1000000/min" for kind in rates}
        for scope, rates in settings.PAGE_THROTTLE_RATES.items()
    }


def populate(count: int, seed: int = 2009) -> dict[str, int]:
    """`count` scored BSs and their table rows, spread over every BP instance."""
    from django.contrib.auth import get_user_model
    from django.contrib.auth.models import Group
    from django.db import connection

    from catalog.models import BPInstance, SensorStream
    from portal.roles import REVIEWERS_GROUP
    from scoring.models import TableEntry

    rng = random.Random(seed)
    users = get_user_model()
    owners = users.objects.bulk_create(
        [users(username=f"bench{i:03d}", email=f"bench{i:03d}@example.org") for i in range(200)]
    )
    reviewer = users.objects.create(username="bench-reviewer")
    reviewer.groups.add(Group.objects.get(name=REVIEWERS_GROUP))
    # The SLAM BPs' instances (a BP named by its sensor stream, or multisensor), as the
    # figures of issue #15 were measured on; the further BPs (mapping, ...) name no stream.
    stream_keys = set(SensorStream.objects.values_list("key", flat=True))
    instances = [
        instance
        for instance in BPInstance.objects.select_related("bp", "dataset__location")
        if instance.bp.key in stream_keys or instance.bp.key == "multisensor"
    ]
    plans = [_plan(instances[number % len(instances)], rng) for number in range(count)]
    submissions = _submissions(plans, owners)
    entries = [
        _table_entry(submission, plan, rng)
        for submission, plan in zip(submissions, plans, strict=True)
    ]
    TableEntry.objects.bulk_create(entries, batch_size=2000)
    with connection.cursor() as cursor:
        cursor.execute("VACUUM ANALYZE")
    return {
        "bs": len(entries),
        "instances": len(instances),
        "hidden": sum(1 for e in entries if not e.published),
        "rescoring": sum(1 for e in entries if e.rescoring),
        "reviewer": reviewer.pk,
    }


def populated_already() -> dict[str, int]:
    """The figures `populate` returned, read back from a kept database."""
    from django.contrib.auth import get_user_model

    from scoring.models import TableEntry

    entries = TableEntry.objects.all()
    return {
        "bs": entries.count(),
        "instances": entries.values("bp", "dataset").distinct().count(),
        "hidden": entries.filter(published=False).count(),
        "rescoring": entries.filter(rescoring=True).count(),
        "reviewer": get_user_model().objects.get(username="bench-reviewer").pk,
    }


def _plan(instance, rng: random.Random) -> tuple:
    """One BS to make: (its BP instance, its sensor streams, published, its figures)."""
    bp = instance.bp.key
    if bp == "multisensor":
        used = rng.choice([("laser", "monocular"), ("laser", "stereo"), ("laser", "sonar")])
    else:
        used = (bp,)
    used = tuple(sorted({*used, *rng.choice([(), ("odometry",), ("odometry", "imu")])}))
    published = rng.random() < 0.95
    figures = {
        "ate_mean": rng.lognormvariate(-1.5, 0.8),
        "rpe_translation": rng.lognormvariate(-4.0, 0.6) if rng.random() < 0.9 else None,
        "rpe_rotation": rng.lognormvariate(-6.0, 0.6),
        "me_mean": rng.gauss(0.0, 0.02) if rng.random() < 0.75 else None,
        "sle_mean": rng.lognormvariate(-1.0, 1.0)
        if instance.dataset.location.key == "bicocca" and rng.random() < 0.6
        else None,
        "rec_realtime_factor": rng.lognormvariate(-0.5, 1.0),
    }
    if not published and rng.random() < 0.3:
        figures["ate_mean"] = None  # an inadmissible one: its author keeps it hidden
    if figures["rpe_translation"] is None:
        figures["rpe_rotation"] = None
    return instance, used, published, figures


def _submissions(plans: list[tuple], owners: list) -> list:
    """The planned BSs, scored, with their sensor streams: two bulk inserts."""
    from catalog.models import SensorStream
    from submissions.models import Status, Submission

    start = datetime(2009, 3, 1, tzinfo=UTC)
    submissions = Submission.objects.bulk_create(
        [
            Submission(
                owner=owners[number % len(owners)],
                bp_instance=instance,
                title=f"Benchmark SLAM variant {number:05d} on {instance.dataset.key}",
                authors=[f"Author {number % 997}", f"Coauthor {number % 89}"],
                corresponding_name=f"Author {number % 997}",
                corresponding_email="author@example.org",
                status=Status.SCORED,
                published=published,
                submitted_at=start + timedelta(hours=number),
                scored_at=start + timedelta(hours=number, minutes=5),
            )
            for number, (instance, _, published, _) in enumerate(plans)
        ],
        batch_size=2000,
    )
    streams = {stream.key: stream for stream in SensorStream.objects.all()}
    through = Submission.sensor_streams.through
    through.objects.bulk_create(
        [
            through(submission_id=submission.pk, sensorstream_id=streams[key].pk)
            for submission, (_, used, _, _) in zip(submissions, plans, strict=True)
            for key in used
        ],
        batch_size=5000,
    )
    return submissions


def _table_entry(submission, plan: tuple, rng: random.Random):
    """The score-table row of a planned BS, with the vectors its figures make."""
    from scoring.models import TableEntry

    instance, used, published, figures = plan
    vectors = {}
    for key, vector in (
        ("ate_mean", "ate"),
        ("rpe_translation", "rpe_translation"),
        ("rpe_rotation", "rpe_rotation"),
        ("me_mean", "me"),
        ("sle_mean", "sle"),
    ):
        mean = figures[key]
        if mean is not None:
            std = abs(mean) * 0.6
            vectors[vector] = [mean, std, mean - 3 * std, mean + 3 * std]
    rtf = figures["rec_realtime_factor"]
    exponent = rng.uniform(0.8, 1.9)
    shape = "sub-linear" if exponent < 0.95 else "linear" if exponent < 1.05 else ("super-linear")
    vectors["rec"] = [rtf * 1800.0, rtf, exponent, shape]
    dataset = instance.dataset
    return TableEntry(
        submission=submission,
        owner_id_copy=submission.owner_id,
        published=published,
        bp=instance.bp,
        dataset=dataset,
        location=dataset.location,
        environment=dataset.environment,
        sensors="+".join(used),
        title=submission.title,
        authors=", ".join(submission.authors),
        submitted_at=submission.submitted_at,
        **figures,
        me_abs_mean=abs(figures["me_mean"]) if figures["me_mean"] is not None else None,
        rec_shape=shape,
        admissible=figures["ate_mean"] is not None,
        vectors=vectors,
        gt_versions=[
            f"poseGT ({(dataset.pose_sources or ['groundtruth'])[0]}) of {dataset.key} v1",
            f"RPE relations of {dataset.key} v1",
        ],
        rescoring=rng.random() < 0.02,
    )


def measure(client, url: str, runs: int, *, cached: bool = False) -> dict[str, float]:
    """Server time of `url`: rendered afresh each time, or (`cached`) served from the cache
    the view fills for anonymous visitors; SQL and the peak of Python allocations (MiB, by
    tracemalloc, one more request) beside it."""
    from django.core.cache import cache
    from django.db import connection
    from django.test.utils import CaptureQueriesContext

    def get(url: str):
        # A streamed export is written as it is read: it is timed (and measured) to its end.
        response = client.get(url)
        if response.streaming:
            response.body_size = sum(len(chunk) for chunk in response.streaming_content)
        else:
            response.body_size = len(response.content)
        return response

    response = get(url)  # warm-up: templates compiled, caches filled
    assert response.status_code == 200, (url, response.status_code)
    if not cached:
        cache.clear()
    with CaptureQueriesContext(connection) as captured:
        response = get(url)
    queries = list(captured.captured_queries)  # a view of the log, which the next request resets
    sql_ms = sum(float(q["time"]) for q in queries) * 1000.0
    times = []
    for _ in range(runs):
        # The whole render each time unless `cached`: the view keeps an anonymous table and
        # export in the cache (scoring.views), which would otherwise time a cache lookup.
        if not cached:
            cache.clear()
        started = time.perf_counter()
        response = get(url)
        times.append((time.perf_counter() - started) * 1000.0)
    if not cached:
        cache.clear()
    tracemalloc.start()
    get(url)
    peak_mib = tracemalloc.get_traced_memory()[1] / 2**20
    tracemalloc.stop()
    return {
        "median_ms": statistics.median(times),
        "min_ms": min(times),
        "sql_ms": sql_ms,
        "queries": len(queries),
        "kib": response.body_size / 1024.0,
        "peak_mib": peak_mib,
    }


# The views timed, as (label, who, URL): who is "anonymous", "reviewer" or "owner" (a
# researcher signed in, with hidden BSs of their own: their table is theirs). The last page is
# asked as page 100000: a page past the last is the last (score_table).
VIEWS = [
    ("table, flat (50 rows, ATE ascending)", "anonymous", "/table/"),
    ("table, flat, ATE descending", "anonymous", "/table/?sort=-ate_mean"),
    ("table, grouped by dataset", "anonymous", "/table/?group=dataset"),
    ("table, grouped: BP within dataset", "anonymous", "/table/?group=dataset&group=bp"),
    ("table, grouped by sensor streams", "anonymous", "/table/?group=sensors"),
    (
        "table, grouped, -RPE, page 3",
        "anonymous",
        "/table/?group=dataset&group=bp&sort=-rpe_translation&page=3",
    ),
    ("table, flat, sorted -ME, page 40", "anonymous", "/table/?sort=-me_mean&page=40"),
    ("table, flat, last page", "anonymous", "/table/?page=100000"),
    ("table, flat, -submitted, last page", "anonymous", "/table/?sort=-submitted_at&page=100000"),
    ("table, text filter 'variant 01'", "anonymous", "/table/?text=variant+01"),
    ("table, text filter, no match", "anonymous", "/table/?text=zzzz"),
    (
        "table, filter dataset + text",
        "anonymous",
        "/table/?dataset=Bicocca_2009-02-25a&text=Author+1",
    ),
    ("table, flat, reviewer (hidden too)", "reviewer", "/table/"),
    ("table, grouped, reviewer", "reviewer", "/table/?group=dataset&group=bp"),
    ("table, flat, owner of hidden BSs", "owner", "/table/"),
    ("table, grouped, owner of hidden BSs", "owner", "/table/?group=dataset&group=bp"),
    ("table, flat, 500 rows a page", "anonymous", "/table/?size=500"),
    ("API table, flat", "anonymous", "/api/v1/table/"),
    ("API table, grouped", "anonymous", "/api/v1/table/?group=dataset&group=bp"),
    ("export JSON (whole view)", "anonymous", "/table/?format=json"),
    ("export JSON, grouped", "anonymous", "/table/?group=dataset&group=bp&format=json"),
    ("export CSV (whole view)", "anonymous", "/table/?format=csv"),
    ("export LaTeX, grouped", "anonymous", "/table/?group=dataset&group=bp&format=latex"),
    ("export JSON, reviewer", "reviewer", "/table/?format=json"),
    ("compare page, choices only", "anonymous", "/table/compare/laser/Bicocca_2009-02-25a/"),
]
# Anonymous pages as a second visitor gets them: from the cache.
CACHED_VIEWS = [
    ("table, flat, anonymous, cached", "anonymous", "/table/"),
    ("API table, anonymous, cached", "anonymous", "/api/v1/table/"),
    ("export JSON, anonymous, cached", "anonymous", "/table/?format=json"),
    ("export CSV, anonymous, cached", "anonymous", "/table/?format=csv"),
]
# Every sort of the flat table in both directions: the slowest of them is printed.
SORT_KEYS = (
    "title",
    "authors",
    "bp",
    "dataset",
    "location",
    "environment",
    "sensors",
    "ate_mean",
    "rpe_translation",
    "rpe_rotation",
    "me_mean",
    "sle_mean",
    "rec_realtime_factor",
    "rec_shape",
    "admissible",
    "submitted_at",
    "gt_versions",
)
TABLE_VIEW_PREFIX = "table, "
COLUMNS = ("median_ms", "sql_ms", "queries", "kib", "peak_mib")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "--bs",
        default="10000,100000",
        help="scored BSs to create, one run per size (comma-separated)",
    )
    parser.add_argument("--runs", type=int, default=9, help="timed requests per view")
    parser.add_argument(
        "--keep",
        action="store_true",
        help="keep each size's database (named <BENCH_DATABASE>_<size>) and use it again next "
        "time instead of seeding it afresh (migrated first: a new migration is applied)",
    )
    parser.add_argument(
        "--no-rescore", action="store_true", help="skip the re-scoring figures at the end"
    )
    args = parser.parse_args()
    sizes = [int(size) for size in args.bs.split(",")]
    global DATABASE
    base = DATABASE
    by_size = {}
    for size in sizes:
        DATABASE = f"{base}_{size}" if args.keep else base
        django_setup()
        kept = args.keep and database_exists()
        if not kept:
            database_create()
        try:
            made = _migrate_and_populate(size, kept=kept)
            by_size[size] = _measure_views(made["reviewer"], args.runs)
        finally:
            from django.db import connections

            connections.close_all()
            if not args.keep:
                database_drop()
    print_side_by_side(by_size)
    print(
        f"(median of {args.runs} requests after a warm-up, each rendered afresh (cache "
        "cleared) unless 'cached'; Django test client in-process, DEBUG off; SQL ms and "
        "queries from one more request; the machine may be shared: see the load average)"
    )


def print_side_by_side(by_size: dict[int, dict[str, dict[str, float]]]) -> None:
    """Every view's median and SQL time at each size, then the verdict at the largest."""
    sizes = list(by_size)
    print()
    head = "".join(f"{f'{size:,} BSs: ms':>16} {'SQL':>6} {'q':>3}" for size in sizes)
    print(f"{'view':<44}{head}")
    for label in by_size[sizes[0]]:
        cells = "".join(
            f"{by_size[s][label]['median_ms']:>16.1f} {by_size[s][label]['sql_ms']:>6.1f} "
            f"{by_size[s][label]['queries']:>3d}"
            for s in sizes
        )
        print(f"{label:<44}{cells}")
    largest = by_size[sizes[-1]]
    tables = {k: v for k, v in largest.items() if k.startswith(TABLE_VIEW_PREFIX)}
    worst = max(tables, key=lambda k: tables[k]["median_ms"])
    median = tables[worst]["median_ms"]
    verdict = "under" if median <= TARGET_MS else "OVER"
    print(
        f"\nslowest table view at {sizes[-1]:,} BSs: {worst}, {median:.1f} ms median, "
        f"{verdict} the {TARGET_MS:.0f} ms goal (issue #15)"
    )


def _migrate_and_populate(bs: int, *, kept: bool = False) -> dict[str, int]:
    """Migrate the benchmark's database and fill it with `bs` scored BSs (unless `kept`: it
    holds them from an earlier run), saying how long."""
    from django.core.management import call_command
    from django.db import connection

    started = time.perf_counter()
    call_command("migrate", verbosity=0)
    migrated = time.perf_counter()
    made = populated_already() if kept else populate(bs)
    populated = time.perf_counter()
    print(
        f"database {DATABASE}: migrated in {migrated - started:.1f} s; "
        f"{made['bs']:,} scored BSs over {made['instances']} BP instances "
        f"({made['hidden']} hidden, {made['rescoring']} being re-scored) "
        f"bulk-created in {populated - migrated:.1f} s; load average {os.getloadavg()[0]:.1f}"
    )
    with connection.cursor() as cursor:
        cursor.execute("SELECT version()")
        print(cursor.fetchone()[0].split(",")[0])
    return made


def _measure_views(reviewer_pk: int, runs: int) -> dict[str, dict[str, float]]:
    """Every view's figures by label, printed as a table as they come."""
    from django.contrib.auth import get_user_model
    from django.test import Client

    from scoring.models import TableEntry

    reviewer = Client()
    reviewer.force_login(get_user_model().objects.get(pk=reviewer_pk))
    owner = Client()
    hidden = TableEntry.objects.filter(published=False).order_by("submission_id").first()
    if hidden is not None:  # else the owner's views are the public's
        owner.force_login(get_user_model().objects.get(pk=hidden.owner_id_copy))
    clients = {"anonymous": Client(), "reviewer": reviewer, "owner": owner}
    print()
    print(
        f"{'view':<44} {'median ms':>10} {'min ms':>8} {'SQL ms':>8} {'queries':>8} "
        f"{'KiB':>8} {'peak MiB':>9}"
    )
    sorts = [
        (
            f"table, sort {'-' if down else ''}{key}",
            "anonymous",
            f"/table/?sort={'-' if down else ''}{key}",
        )
        for key in SORT_KEYS
        for down in (False, True)
    ]
    results = {}
    for (label, who, url), cached in [
        *((view, False) for view in VIEWS),
        *((view, False) for view in sorts),
        *((view, True) for view in CACHED_VIEWS),
    ]:
        figures = measure(clients[who], url, runs, cached=cached)
        results[label] = figures
        print(
            f"{label:<44} {figures['median_ms']:>10.1f} {figures['min_ms']:>8.1f} "
            f"{figures['sql_ms']:>8.1f} {figures['queries']:>8d} {figures['kib']:>8.0f} "
            f"{figures['peak_mib']:>9.1f}",
            flush=True,
        )
    return results


def rescoring() -> None:
    """The re-scoring figures: their own process, database and workers (benchmarks/rescore.py)."""
    import subprocess

    print("\nre-scoring 1,000 BSs after a corner amendment (benchmarks/rescore.py):", flush=True)
    subprocess.run([sys.executable, str(Path(__file__).with_name("rescore.py"))], check=False)


if __name__ == "__main__":
    main()
    if "--no-rescore" not in sys.argv:
        rescoring()
