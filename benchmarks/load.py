"""Load: the portal under concurrent users, served as in production, on loopback only.

What it builds (and tears down at the end, also after a failure or Ctrl-C):
- a PostgreSQL database (`rawseeds_load` on BENCH_DATABASE_URL's server, dropped and
  recreated), migrated (the RAWSEEDS catalog), with the demo benchmark (`seed_demo`: nine
  scored demo BSs with their files and plots) and `--bs` generated scored BSs spread over the
  77 BP instances (benchmarks/portal.py's `populate`), so that the table is realistic;
- gunicorn on 127.0.0.1 and a free port (`--gunicorn-workers` processes × `--threads`,
  gthread; 3 × 4 by default for 2 cores, with a keep-alive longer than a user's think time),
  2 Celery workers on a Redis database (BENCH_LOAD_REDIS, db 14, emptied before and after;
  also the cache, under its own prefix), all with production's settings
  (benchmarks/load_settings.py says what differs and why);
- submitter accounts, each with a password (the log-in page) and an API token.

Then it runs the locust scenario of benchmarks/locustfile.py headless at each user count of
`--users`: a ramp-up of `--ramp` seconds (10: the users arrive within its first 5 s, the
submitters log in and send their first BS each at a random moment of it), whose requests are
summed up in one line, then `--duration` seconds measured. It prints, per count, every
request type's count,
p50/p95/p99 latency (ms, exact, from every request's time) and error rate, the time from an
API submission to its scores, whether the score table's p95 stays under 500 ms at 50 users,
and the CPU time of each part (gunicorn, the workers, locust) beside the machine's, and each
request type's mean server CPU per request (`X-Request-CPU-Ms`, benchmarks/load_cpu.py): on a
shared machine, what other processes took makes the figures pessimistic. Printed, never
asserted: the exit status is 0 when the run completed, errors or not.

The API's rate limits, the pages' (portal/ratelimits.py) and the daily submission quota are
raised for the run (a few accounts submit one BS after another, every request from one
address): API_THROTTLE_USER, API_THROTTLE_ANON, PAGE_THROTTLE_*, SUBMISSION_QUOTA_PER_DAY in
the environment of the server.

Steps: the counts of `--users` are run in ascending order, and the runs stop after the first
count (at or above 100, issue 15's target count) at which the p95 of some request type passes
`--stop-ms` (500 ms); the last line names that count, the number of users this machine serves
with every p95 under 500 ms lying between it and the count before (`--users 100` alone: just
the 100-user figures and whether they pass).

`.venv/bin/python benchmarks/load.py [--users 50,100,150,200,300] [--duration 30] [--bs 3000]`
(`make bench-load`: about 5 minutes).
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib.util
import json
import os
import resource
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request
from dataclasses import dataclass, field
from pathlib import Path
from urllib.parse import urlsplit

from celery_workers import worker_command
from load_report import TARGET_100_USERS, RunSummary, report, submitters_for

ROOT = Path(__file__).resolve().parents[1]
HERE = Path(__file__).resolve().parent
SERVER = os.environ.get("BENCH_DATABASE_URL", "postgres://postgres@127.0.0.1:5432").rstrip("/")
REDIS = os.environ.get("BENCH_LOAD_REDIS", "redis://127.0.0.1:6379/14")
HOST = "127.0.0.1"  # loopback only: nothing here listens anywhere else
SUBMITTER_PASSWORD = "load-" + secrets.token_hex(8)


def _run_args() -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "--users", default="50,100,150,200,300", help="concurrent users, one run each, ascending"
    )
    parser.add_argument(
        "--stop-ms",
        type=float,
        default=500.0,
        help="stop after the first count (at or above 100) where a type's p95 passes this",
    )
    parser.add_argument(
        "--duration", type=float, default=30.0, help="seconds measured per run, after the ramp"
    )
    parser.add_argument(
        "--ramp",
        type=float,
        default=10.0,
        help="seconds before each run's measured part: users arrive (in its first 5 s), "
        "submitters log in and send their first BS (reported apart; 0: none)",
    )
    parser.add_argument("--bs", type=int, default=3000, help="generated scored BSs")
    parser.add_argument("--database", default="rawseeds_load", help="database to (re)create")
    parser.add_argument("--gunicorn-workers", type=int, default=3)
    parser.add_argument("--threads", type=int, default=4, help="gunicorn threads per worker")
    parser.add_argument(
        "--worker-nice",
        type=int,
        default=10,
        help="the Celery workers' nice level: scoring yields the cores to the pages",
    )
    parser.add_argument(
        "--think", default="1,4", help="seconds a browsing user waits between pages (min,max)"
    )
    parser.add_argument(
        "--poll", type=float, default=2.0, help="status poll interval, s (the page's htmx: 2)"
    )
    parser.add_argument(
        "--resubmit", default="20,40", help="seconds a submitter takes to the next BS (min,max)"
    )
    args = parser.parse_args()
    args.user_counts = sorted({int(n) for n in args.users.split(",") if n.strip()})
    low, high = (float(x) for x in args.think.split(","))
    args.think_range = (low, high)
    low, high = (float(x) for x in args.resubmit.split(","))
    args.resubmit_range = (low, high)
    if not args.user_counts or min(args.user_counts) < 2:
        parser.error("--users: counts of at least 2 (a submitter and a browsing user)")
    return args


# --------------------------------------------------------------------------------------------
# The database


def _admin(sql: str) -> None:
    import psycopg

    parts = urlsplit(SERVER)
    with psycopg.connect(
        host=parts.hostname or HOST,
        port=parts.port or 5432,
        user=parts.username or "postgres",
        password=parts.password,
        dbname="postgres",
        autocommit=True,
    ) as connection:
        connection.execute(sql)


def database_recreate(name: str) -> None:
    _admin(f'DROP DATABASE IF EXISTS "{name}" WITH (FORCE)')
    _admin(f'CREATE DATABASE "{name}"')


def database_drop(name: str) -> None:
    _admin(f'DROP DATABASE IF EXISTS "{name}" WITH (FORCE)')


def _redis_empty() -> None:
    import redis

    redis.Redis.from_url(REDIS).flushdb()  # the benchmark's own database, never another


def environment(database: str, folder: Path) -> dict[str, str]:
    """The environment of every process of the portal: production's variables."""
    return {
        **os.environ,
        "DJANGO_SETTINGS_MODULE": "load_settings",
        # ROOT first: benchmarks/portal.py must not hide the portal package.
        "PYTHONPATH": os.pathsep.join([str(ROOT), str(HERE)]),
        "SECRET_KEY": secrets.token_urlsafe(50),
        "ALLOWED_HOSTS": HOST,
        "DATABASE_URL": f"{SERVER}/{database}",
        "CELERY_BROKER_URL": REDIS,
        "CACHE_URL": REDIS,
        "SECURE_SSL_REDIRECT": "false",
        "SECURE_HSTS_SECONDS": "0",
        "NUM_PROXIES": "0",  # no proxy in front: the client address is the socket's
        "VAR_DIR": str(folder / "var"),
        "MEDIA_ROOT": str(folder / "media"),
        "STATIC_ROOT": str(folder / "static"),
        "LOG_LEVEL": "WARNING",
        "API_THROTTLE_USER": "100000/min",
        "API_THROTTLE_ANON": "100000/min",
        # Every simulated visitor browses from one address: the page rates would stop them.
        "PAGE_THROTTLE_EXPORT_USER": "100000/min",
        "PAGE_THROTTLE_EXPORT_ANON": "100000/min",
        "PAGE_THROTTLE_SOLUTION_USER": "100000/min",
        "PAGE_THROTTLE_SOLUTION_ANON": "100000/min",
        "PAGE_THROTTLE_HELPERS_USER": "100000/min",
        "SUBMISSION_QUOTA_PER_DAY": "100000",
        "DEBUG": "0",
    }


def seed(env: dict[str, str], *, bs: int, submitters: int) -> dict[str, object]:
    """Migrate, the demo benchmark, `bs` generated BSs and the submitters; in this process."""
    os.environ.update(env)
    sys.path[:0] = [str(ROOT), str(HERE)]
    import django

    django.setup()
    from django.contrib.auth import get_user_model
    from django.core.management import call_command

    from portal.tokens import token_create
    from scoring.models import TableEntry

    call_command("migrate", verbosity=0)
    with open(os.devnull, "w") as quiet:
        call_command("seed_demo", stdout=quiet)
    demo = list(TableEntry.objects.filter(published=True).values_list("submission_id", flat=True))
    spec = importlib.util.spec_from_file_location("bench_portal", HERE / "portal.py")
    bench_portal = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench_portal)
    bench_portal.populate(bs)
    generated = list(
        TableEntry.objects.filter(published=True)
        .exclude(submission_id__in=demo)
        .order_by("?")
        .values_list("submission_id", flat=True)[:500]
    )
    accounts = []
    users = get_user_model()
    for number in range(submitters):
        user = users.objects.create_user(
            username=f"load-submitter-{number:02d}",
            email=f"load-submitter-{number:02d}@example.org",
            password=SUBMITTER_PASSWORD,
        )
        _, key = token_create(user=user, name="load benchmark")
        accounts.append({"username": user.username, "password": SUBMITTER_PASSWORD, "token": key})
    from django.db import connections

    connections.close_all()
    return {"demo_bs": demo, "generated_bs": generated, "submitters": accounts}


# --------------------------------------------------------------------------------------------
# Processes: every one started in its own session, stopped through the pid it was given


@dataclass
class Processes:
    started: list[tuple[str, subprocess.Popen]] = field(default_factory=list)

    def start(self, name: str, command: list[str], env: dict[str, str], log: Path):
        with log.open("wb") as out:
            process = subprocess.Popen(
                command,
                cwd=ROOT,
                env=env,
                stdout=out,
                stderr=subprocess.STDOUT,
                start_new_session=True,
            )
        self.started.append((name, process))
        return process

    def stop_all(self) -> None:
        for _, process in self.started:
            if process.poll() is None:
                os.killpg(process.pid, signal.SIGTERM)
        for _, process in self.started:
            try:
                process.wait(timeout=20)
            except subprocess.TimeoutExpired:
                os.killpg(process.pid, signal.SIGKILL)
                process.wait()
        self.started.clear()


def free_port() -> int:
    with socket.socket() as probe:
        probe.bind((HOST, 0))
        return probe.getsockname()[1]


def wait_for_http(url: str, process: subprocess.Popen, log: Path, timeout: float = 60) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if process.poll() is not None:
            raise RuntimeError(f"gunicorn exited with {process.returncode}:\n{log.read_text()}")
        try:
            with urllib.request.urlopen(url, timeout=5) as answer:
                if answer.status == 200:
                    return
        except (urllib.error.URLError, ConnectionError, TimeoutError):
            pass
        time.sleep(0.3)
    raise RuntimeError(f"no answer from {url} within {timeout:.0f} s:\n{log.read_text()}")


def warm_up(url: str, plan: dict, threads: int) -> None:
    """Each page a few times per server thread, unrecorded: the figures are of a portal that
    has been running (imports done, templates compiled, connections open), not of its start."""
    paths = [
        "/table/",
        "/table/?group=dataset&group=bp",
        "/table/?sort=-me_mean&page=2",
        "/table/?location=bicocca",
        *(f"/solutions/{pk}/" for pk in plan["demo_bs"][:3]),
        *(f"/solutions/{pk}/" for pk in plan["generated_bs"][:3]),
    ]
    for _ in range(threads):
        for path in paths:
            with urllib.request.urlopen(url + path, timeout=60) as answer:
                answer.read()


def cpu_seconds(sessions: list[int]) -> dict[int, float]:
    """CPU time (user + system, s) of every live process of each session (by session id)."""
    tick = os.sysconf("SC_CLK_TCK")
    found = dict.fromkeys(sessions, 0.0)
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue  # gone meanwhile
        session = int(fields[3])
        if session in found:
            found[session] += (int(fields[11]) + int(fields[12])) / tick
    return found


def machine_busy() -> tuple[float, float]:
    """(busy, total) CPU seconds of the whole machine since boot, from /proc/stat."""
    values = [int(v) for v in Path("/proc/stat").read_text().split("\n", 1)[0].split()[1:]]
    idle = values[3] + values[4]  # idle + iowait
    tick = os.sysconf("SC_CLK_TCK")
    return (sum(values) - idle) / tick, sum(values) / tick


# --------------------------------------------------------------------------------------------
# One run of the scenario


def run_locust(
    *, env: dict[str, str], url: str, users: int, duration: float, plan: dict, folder: Path
) -> dict:
    plan_file = folder / f"plan-{users}.json"
    records = folder / f"records-{users}.json"
    plan_file.write_text(json.dumps({**plan, "submitters_count": submitters_for(users)}))
    log = folder / f"locust-{users}.log"
    spawn_rate = max(1.0, users / 5.0)  # every user in within 5 s
    command = [
        sys.executable,
        "-m",
        "locust",
        "-f",
        str(HERE / "locustfile.py"),
        "--headless",
        "-u",
        str(users),
        "-r",
        f"{spawn_rate:g}",
        "-t",
        f"{duration:g}s",
        "-H",
        url,
        "--stop-timeout",
        "15",
        "--only-summary",
        "--loglevel",
        "WARNING",
    ]
    locust_env = {**env, "LOAD_PLAN": str(plan_file), "LOAD_RECORDS": str(records)}
    with log.open("wb") as out:
        finished = subprocess.run(
            command,
            cwd=ROOT,
            env=locust_env,
            stdout=out,
            stderr=subprocess.STDOUT,
            timeout=duration + 120,
            check=False,
        )
    if not records.exists():
        raise RuntimeError(
            f"locust wrote no records (exit {finished.returncode}):\n" + log.read_text()[-4000:]
        )
    return json.loads(records.read_text())


def main() -> int:
    args = _run_args()
    sys.stdout.reconfigure(line_buffering=True)  # the figures as they come, also into a file
    folder = Path(tempfile.mkdtemp(prefix="rawseeds-load-"))
    processes = Processes()

    def interrupted(signum, frame):
        raise KeyboardInterrupt

    # Both tear down; SIGINT is set too, as a shell starting this in the background has it
    # ignored.
    signal.signal(signal.SIGTERM, interrupted)
    signal.signal(signal.SIGINT, interrupted)
    database_recreate(args.database)
    try:
        env = environment(args.database, folder)
        _redis_empty()
        started = time.perf_counter()
        plan = seed(env, bs=args.bs, submitters=submitters_for(max(args.user_counts)))
        print(
            f"database {args.database}: migrated and seeded in "
            f"{time.perf_counter() - started:.1f} s: {len(plan['demo_bs'])} demo BSs, "
            f"{args.bs:,} generated BSs, {len(plan['submitters'])} submitter accounts"
        )
        plan.update(
            think=args.think_range,
            poll=args.poll,
            resubmit=args.resubmit_range,
            ramp=args.ramp,
            submission=str(ROOT / "examples" / "demo-submission"),
        )
        url = start_servers(processes, args, env, folder)
        warm_up(url, plan, args.gunicorn_workers * args.threads)
        sessions = {name: process.pid for name, process in processes.started}
        summaries: list[RunSummary] = []
        for users in args.user_counts:
            summaries.append(
                timed_run(
                    args, env=env, url=url, users=users, plan=plan, folder=folder,
                    sessions=sessions,
                )
            )  # fmt: skip
            if users >= TARGET_100_USERS and summaries[-1].worst_p95_ms > args.stop_ms:
                break
        report_servers(processes, folder)
        print(f"\nall runs: {sum(run.errors for run in summaries)} errors")
        print(breaking_point(summaries, args.stop_ms))
        return 0
    except KeyboardInterrupt:
        print("interrupted: tearing down", file=sys.stderr)
        return 130
    finally:
        for number in (signal.SIGTERM, signal.SIGINT):  # the teardown itself runs to its end
            signal.signal(number, signal.SIG_IGN)
        processes.stop_all()
        if "django.db" in sys.modules:
            from django.db import connections

            connections.close_all()
        database_drop(args.database)
        _redis_empty()
        shutil.rmtree(folder, ignore_errors=True)
        print(f"database {args.database} dropped; servers stopped")


def breaking_point(summaries: list[RunSummary], limit_ms: float) -> str:
    """The line naming the first user count at which some request type's p95 passed
    `limit_ms`, and the count before it, whose every p95 stayed under."""
    below = [run for run in summaries if run.worst_p95_ms <= limit_ms]
    over = next((run for run in summaries if run.worst_p95_ms > limit_ms), None)
    if over is None:
        last = summaries[-1]
        return (
            f"p95 under {limit_ms:.0f} ms on every request type up to {last.users} users, the "
            f"most run (highest p95 {last.worst_p95_ms:.0f} ms, {last.worst_type})"
        )
    before = [run for run in below if run.users < over.users]
    under = (
        f"; at {before[-1].users} users every p95 was under it (highest "
        f"{before[-1].worst_p95_ms:.0f} ms, {before[-1].worst_type})"
        if before
        else "; no smaller count was run"
    )
    return (
        f"p95 passes {limit_ms:.0f} ms at {over.users} users ({over.worst_type}: "
        f"{over.worst_p95_ms:.0f} ms){under}"
    )


def _gunicorn_command(port: int, args: argparse.Namespace) -> list[str]:
    return [
        sys.executable,
        "-m",
        "gunicorn",
        "portal.wsgi:application",
        "--bind",
        f"{HOST}:{port}",
        "--workers",
        str(args.gunicorn_workers),
        "--threads",
        str(args.threads),
        "--worker-class",
        "gthread",
        "--timeout",
        "120",
        "--log-level",
        "warning",
        # Idle connections stay open longer than a user thinks: closed at 2 s (the
        # default), a request sent as the server closes is reset, which no browser or
        # proxy in front would let a user see (they retry) but a load client counts.
        "--keep-alive",
        "15",
    ]


def start_servers(
    processes: Processes, args: argparse.Namespace, env: dict[str, str], folder: Path
) -> str:
    """gunicorn and the 2 Celery workers, once gunicorn answers; returns the portal's URL."""
    port = free_port()
    url = f"http://{HOST}:{port}"
    log = folder / "gunicorn.log"
    gunicorn = processes.start("gunicorn", _gunicorn_command(port, args), env, log)
    for number in range(2):
        processes.start(
            f"worker {number}",
            ["nice", "-n", str(args.worker_nice), *worker_command(f"load{number}")],
            env,
            folder / f"worker-{number}.log",
        )
    wait_for_http(f"{url}/table/", gunicorn, log)
    print(
        f"gunicorn at {url}: {args.gunicorn_workers} workers × {args.threads} threads "
        f"(gthread); 2 Celery workers (concurrency 1, nice {args.worker_nice}) on {REDIS}; "
        f"{os.cpu_count()} CPUs"
    )
    print(
        f"think time {args.think_range[0]:g}–{args.think_range[1]:g} s, "
        f"status polls every {args.poll:g} s, a submitter's next BS after "
        f"{args.resubmit_range[0]:g}–{args.resubmit_range[1]:g} s"
    )
    return url


def split_ramp(result: dict, ramp_s: float) -> tuple[list[list], dict]:
    """The requests that started in the run's first `ramp_s` seconds, and the result with
    only the others: the figures of a portal under a steady load, not of everyone arriving
    at once. Each record ends with the time it ended (the run starts with the first request).
    The BSs' times to their scores are all kept."""
    requests = result["requests"]
    if ramp_s <= 0 or not requests:
        return [], result
    started = [record[-1] - record[1] / 1000.0 for record in requests]
    end_of_ramp = min(started) + ramp_s
    ramp = [r for r, t in zip(requests, started, strict=True) if t < end_of_ramp]
    measured = [r for r, t in zip(requests, started, strict=True) if t >= end_of_ramp]
    return ramp, {**result, "requests": measured}


def ramp_line(users: int, ramp_s: float, ramp: list[list]) -> str:
    """One line on the ramp-up's requests: how many, their p95, the slowest type's."""
    if not ramp:
        return f"ramp-up ({ramp_s:g} s, not in the table below): no request"
    by_type: dict[str, list[float]] = {}
    for record in ramp:
        by_type.setdefault(record[0], []).append(record[1])
    worst = max(by_type, key=lambda name: _p95(by_type[name]))
    every = [record[1] for record in ramp]
    return (
        f"\nramp-up of {users} users ({ramp_s:g} s, not in the table below: users arriving, "
        f"submitters logging in and sending their first BS): {len(ramp)} requests, "
        f"{sum(1 for r in ramp if r[2])} errors, p95 {_p95(every):.0f} ms; slowest type "
        f"{worst}, p95 {_p95(by_type[worst]):.0f} ms"
    )


def _p95(values: list[float]) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, round(0.95 * (len(ordered) - 1)))]


def timed_run(
    args: argparse.Namespace,
    *,
    env: dict[str, str],
    url: str,
    users: int,
    plan: dict,
    folder: Path,
    sessions: dict[str, int],
) -> RunSummary:
    """One run of the scenario at `users`, its report and the CPU time each part took;
    returns the report's summary."""
    before = cpu_seconds(list(sessions.values()))
    busy_before, total_before = machine_busy()
    client_before = resource.getrusage(resource.RUSAGE_CHILDREN)
    result = run_locust(
        env=env, url=url, users=users, duration=args.ramp + args.duration, plan=plan,
        folder=folder,
    )  # fmt: skip
    client_after = resource.getrusage(resource.RUSAGE_CHILDREN)
    busy_after, total_after = machine_busy()
    after = cpu_seconds(list(sessions.values()))
    ramp, measured = split_ramp(result, args.ramp)
    if args.ramp > 0:
        print(ramp_line(users, args.ramp, ramp))
    summary = report(users, args.duration, measured)
    # An error of the ramp-up is an error of the run all the same.
    summary = dataclasses.replace(summary, errors=summary.errors + sum(1 for r in ramp if r[2]))
    used = {name: after[pid] - before[pid] for name, pid in sessions.items()}
    used["locust (the client)"] = (
        client_after.ru_utime
        + client_after.ru_stime
        - client_before.ru_utime
        - client_before.ru_stime
    )
    cpus = os.cpu_count() or 1
    busy = busy_after - busy_before
    ours = sum(used.values())
    print(
        "CPU seconds during the run: "
        + ", ".join(f"{name} {seconds:.0f}" for name, seconds in used.items())
        + f"; the machine {busy:.0f} of {(total_after - total_before):.0f} "
        f"({cpus} CPUs): PostgreSQL, Redis and other processes "
        f"{max(0.0, busy - ours):.0f}; load average {os.getloadavg()[0]:.2f}"
    )
    return summary


def report_servers(processes: Processes, folder: Path) -> None:
    """What went wrong on the servers' side: a process that exited, worrying log lines."""
    for name, process in processes.started:
        if process.poll() is not None:
            print(f"{name} exited during the run ({process.returncode})")
    for log in sorted(folder.glob("*.log")):
        lines = log.read_text(errors="replace").splitlines()
        worrying = [
            line
            for line in lines
            if "Traceback" in line
            or "ERROR" in line
            or "CRITICAL" in line
            or "WORKER TIMEOUT" in line
        ]
        if worrying:  # the server's side of an error, before the folder goes
            print(f"{log.name}: {len(worrying)} worrying lines; the last 30 lines:")
            print("\n".join(lines[-30:]))


if __name__ == "__main__":
    sys.exit(main())
