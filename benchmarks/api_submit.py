"""What one API submission costs the server: CPU ms and queries, in-process, with its profile.

The POST of benchmarks/locustfile.py's submitter (examples/demo-submission through
`/api/v1/solutions/` with a token), through the whole stack (Django's test client: middleware,
token auth, throttles, the checks and storage, the response), against a temporary SQLite
database (or `--database-url`, e.g. a PostgreSQL one, which must exist and be empty: it is
migrated and seeded with the demo benchmark). Prints the median CPU time (process time) and
wall time of `--runs` submissions, the queries of one, and with `--profile` the function calls
per submission (a measure the other processes of a shared machine do not disturb) and the top
entries of a cProfile of `--profile` more. Figures only: nothing here passes or fails.

    .venv/bin/python benchmarks/api_submit.py [--runs 20] [--profile 10]
"""

from __future__ import annotations

import argparse
import cProfile
import io
import json
import os
import pstats
import statistics
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

from demo_request import demo_submission  # beside this script

ROOT = Path(__file__).resolve().parents[1]
DEMO = ROOT / "examples" / "demo-submission"
BOUNDARY = "api-submit-benchmark-boundary"
MULTIPART = f"multipart/form-data; boundary={BOUNDARY}"


def _submission() -> tuple[dict, dict]:
    """The locustfile's request: details, item files and SLE runs (bytes)."""
    details, files, sle_runs = demo_submission(DEMO)
    uploads = {field: (name, data) for field, name, data in files}
    return details, {"files": uploads, "sle_runs": sle_runs}


def _arguments() -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--runs", type=int, default=20, help="submissions measured")
    parser.add_argument("--profile", type=int, default=0, help="submissions profiled after")
    parser.add_argument("--top", type=int, default=25, help="profile entries printed")
    parser.add_argument("--dump", default=None, help="write the profile's stats to this file")
    parser.add_argument("--database-url", default=None, help="default: a temporary SQLite")
    parser.add_argument("--queries", action="store_true", help="print the queries of one")
    return parser.parse_args()


def _portal(args: argparse.Namespace) -> Callable[[bytes], None]:
    """Django set up on a new database with the demo benchmark and a submitter's token; the
    function that submits an encoded body of the demo BS."""
    folder = Path(tempfile.mkdtemp(prefix="api-submit-"))
    os.environ.setdefault("DJANGO_SETTINGS_MODULE", "portal.settings.base")
    os.environ["VAR_DIR"] = str(folder)
    os.environ["MEDIA_ROOT"] = str(folder / "media")
    os.environ["API_THROTTLE_USER"] = "100000/min"
    os.environ["SUBMISSION_QUOTA_PER_DAY"] = "100000"
    if args.database_url:
        os.environ["DATABASE_URL"] = args.database_url
    sys.path.insert(0, str(ROOT))
    import django

    django.setup()
    from django.conf import settings
    from django.contrib.auth import get_user_model
    from django.core.management import call_command
    from django.test import Client

    from portal.tokens import token_create

    settings.ALLOWED_HOSTS = ["127.0.0.1", "testserver"]
    call_command("migrate", verbosity=0)
    with open(os.devnull, "w") as quiet:
        call_command("seed_demo", stdout=quiet)
    user = get_user_model().objects.create_user(username="submitter", password="x-" * 8)
    _, key = token_create(user=user, name="benchmark")
    client = Client(HTTP_HOST="127.0.0.1", HTTP_AUTHORIZATION=f"Token {key}")

    def submit(encoded: bytes) -> None:
        response = client.post("/api/v1/solutions/", encoded, content_type=MULTIPART)
        if response.status_code != 201:
            raise SystemExit(f"HTTP {response.status_code}: {response.content[:500]!r}")

    return submit


def _encoder() -> Callable[[int], bytes]:
    from django.core.files.uploadedfile import SimpleUploadedFile
    from django.test.client import encode_multipart

    details, request = _submission()

    def body(number: int) -> bytes:
        # Encoded before the clock starts: what a client spends, not the server.
        data = {
            "details": json.dumps({**details, "title": f"{details['title']} ({number})"}),
            "sle_runs": request["sle_runs"],
        }
        for field, (name, content) in request["files"].items():
            data[field] = SimpleUploadedFile(name, content)
        return encode_multipart(BOUNDARY, data)

    return body


def _queries_of(submit: Callable[[bytes], None], encoded: bytes) -> list[str]:
    from django.db import connection

    queries: list[str] = []

    def count(execute, sql, params, many, context):
        queries.append(sql)
        return execute(sql, params, many, context)

    with connection.execute_wrapper(count):
        submit(encoded)
    return queries


def _profiled(args: argparse.Namespace, submit, body) -> None:
    profile = cProfile.Profile()
    for number in range(args.profile):
        encoded = body(1000 + number)
        profile.enable()
        submit(encoded)
        profile.disable()
    if args.dump:
        profile.dump_stats(args.dump)
    out = io.StringIO()
    stats = pstats.Stats(profile, stream=out)
    print(f"function calls per submission: {stats.total_calls / args.profile:.0f}")
    if args.top:
        stats.sort_stats("cumulative").print_stats(args.top)
        stats.sort_stats("tottime").print_stats(args.top)
    print(out.getvalue())


def main() -> None:
    args = _arguments()
    submit = _portal(args)
    body = _encoder()
    submit(body(0))  # imports, first queries: not measured
    queries = _queries_of(submit, body(1))
    cpu, wall = [], []
    for number in range(args.runs):
        encoded = body(100 + number)
        start_cpu, start_wall = time.process_time(), time.perf_counter()
        submit(encoded)
        cpu.append((time.process_time() - start_cpu) * 1000)
        wall.append((time.perf_counter() - start_wall) * 1000)
    from django.db import connection

    print(
        f"API submission of examples/demo-submission ({connection.vendor}, {args.runs} runs): "
        f"CPU median {statistics.median(cpu):.1f} ms (min {min(cpu):.1f}), "
        f"wall median {statistics.median(wall):.1f} ms, {len(queries)} queries"
    )
    if args.queries:
        for sql in queries:
            print(sql[:200])
    if args.profile:
        _profiled(args, submit, body)


if __name__ == "__main__":
    main()
