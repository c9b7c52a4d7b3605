"""The system under test on private servers: PostgreSQL, Redis, web (gunicorn) and workers.

How it is wired, and why: these tests stop and start PostgreSQL and Redis, so the system runs
against private servers (tests/reliability/servers.py), never the suite's shared ones. The
test process does not use pytest-django's database at all (its `django_db` database lives on
the shared server and is unaffected); it drives the system as a client would, over HTTP with
an API token, and reads the private database with plain SQL (psycopg), which keeps working
across a restart by opening a connection per look. The private cluster is made and migrated
once per session into a template database with a seeded poseGT and a submitter; each test
gets its own copy of it (CREATE DATABASE ... TEMPLATE, a fraction of a second), its own media
folder (a copy of the seeded one) and its own Redis.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

import psycopg
import pytest
import requests

from tests.reliability.servers import CuttableProxy, PrivatePostgres, PrivateRedis, free_port
from tests.uploads import tar_gz
from tests.workers import LEASE_S, ROOT, SWEEP_S, Worker

TEMPLATE = "portal_template"
DOC = b"# Synthetic test document\n\nEnough to replicate.\n"
REC = b"".join(f"{t}.000000 {0.004 * t**1.2:.6f}\n".encode() for t in range(1, 11))
# What every BS of these tests is scored for: the seeded poseGT is the dataset's only one
# ("extended"), so one ATE against it, one RPE from its relative poses, and the REC.
EXPECTED_SCORES = {("ate", "extended"), ("rpe", "extended"), ("rec", "")}
FIGURES: list[str] = []  # printed in the terminal summary, whatever -s says


def pytest_terminal_summary(terminalreporter) -> None:
    if FIGURES:
        terminalreporter.section("fault injection: time to recovery")
        for line in FIGURES:
            terminalreporter.write_line(line)


@dataclass
class Seed:
    postgres: PrivatePostgres
    folder: Path  # estimates
    media: Path  # the ground truth's files, copied for each test
    token: str
    dataset: str


def _django_env(database_url: str, broker_url: str, media: Path) -> dict[str, str]:
    return {
        **os.environ,
        "DJANGO_SETTINGS_MODULE": "portal.settings.test",
        "TEST_DATABASE_URL": database_url,
        "TEST_CELERY_BROKER_URL": broker_url,
        "TEST_MEDIA_ROOT": str(media),
        "SCORING_LEASE_S": str(LEASE_S),
        "SCORING_QUEUE_LEASE_S": str(LEASE_S),
        "SCORING_SWEEP_INTERVAL_S": str(SWEEP_S),
        "API_THROTTLE_USER": "100000/min",
        "SUBMISSION_QUOTA_PER_DAY": "100000",
    }


@pytest.fixture(scope="session")
def seed() -> Iterator[Seed]:
    try:
        postgres = PrivatePostgres()
    except RuntimeError as error:
        pytest.fail(str(error))
    root = Path(tempfile.mkdtemp(prefix="rawseeds-faults-"))
    try:
        with psycopg.connect(postgres.url("postgres"), autocommit=True) as admin:
            admin.execute(f"CREATE DATABASE {TEMPLATE}")
        media = root / "media"
        env = _django_env(postgres.url(TEMPLATE), "memory://", media)
        subprocess.run(
            [sys.executable, "manage.py", "migrate", "--noinput"],
            cwd=ROOT, env=env, check=True, capture_output=True, timeout=300,
        )  # fmt: skip
        done = subprocess.run(
            [sys.executable, "-m", "tests.reliability.agent", str(root)],
            cwd=ROOT, env=env, check=True, capture_output=True, text=True, timeout=300,
        )  # fmt: skip
        seeded = json.loads(done.stdout.strip().splitlines()[-1])
        yield Seed(postgres, root, media, seeded["token"], seeded["dataset"])
    finally:
        postgres.destroy()
        shutil.rmtree(root, ignore_errors=True)


class Web:
    """The portal under gunicorn: what the researchers' clients talk to."""

    def __init__(self, process: subprocess.Popen, port: int, log: Path, token: str):
        self.process = process
        self.url = f"http://127.0.0.1:{port}"
        self.log = log
        self.session = requests.Session()
        self.session.headers["Authorization"] = f"Token {token}"

    def wait_ready(self, timeout: float = 60.0) -> None:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.process.poll() is not None:
                break
            try:
                requests.get(f"{self.url}/api/v1/schema/", timeout=2)
                return
            except requests.RequestException:
                time.sleep(0.1)
        raise AssertionError(f"web not ready:\n{self.log.read_text(errors='replace')[-3000:]}")

    def stop(self) -> None:
        if self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(timeout=20)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()


@dataclass
class System:
    """One test's portal: database, media, Redis, and the processes started on them."""

    seed: Seed
    database: str
    media: Path
    redis: PrivateRedis
    logs: Path
    workers: list[Worker] = field(default_factory=list)
    webs: list[Web] = field(default_factory=list)
    proxy: CuttableProxy | None = None

    @property
    def postgres(self) -> PrivatePostgres:
        return self.seed.postgres

    def database_url(self, **options: str) -> str:
        return self.postgres.url(self.database, **options)

    @property
    def broker_url(self) -> str:
        if self.proxy is not None:
            return f"redis://127.0.0.1:{self.proxy.port}/0"
        return self.redis.url

    def env(self, **options: str) -> dict[str, str]:
        return _django_env(self.database_url(**options), self.broker_url, self.media)

    def start_worker(self, *, extra_env: dict[str, str] | None = None, **db_options: str) -> Worker:
        number = len(self.workers)
        log = self.logs / f"worker-{number}.log"
        command = [
            sys.executable, "-m", "celery", "-A", "portal", "worker", "-B",
            "--concurrency", "1", "--loglevel", "INFO", "--without-gossip", "--without-mingle",
            "--schedule", str(self.logs / f"beat-{number}"), "-n", f"faults{number}@%h",
        ]  # fmt: skip
        with log.open("wb") as out:
            process = subprocess.Popen(
                command, cwd=ROOT,
                env={**self.env(application_name="worker", **db_options), **(extra_env or {})},
                stdout=out, stderr=subprocess.STDOUT, start_new_session=True,
            )  # fmt: skip
        worker = Worker(process, log)
        self.workers.append(worker)
        worker.wait_ready()
        return worker

    def start_web(self, *, extra_env: dict[str, str] | None = None, **db_options: str) -> Web:
        port = free_port()
        log = self.logs / f"web-{len(self.webs)}.log"
        command = [
            sys.executable, "-m", "gunicorn", "portal.wsgi:application",
            "--bind", f"127.0.0.1:{port}", "--workers", "2", "--timeout", "120",
            "--error-logfile", "-",
        ]  # fmt: skip
        with log.open("wb") as out:
            process = subprocess.Popen(
                command, cwd=ROOT,
                env={**self.env(application_name="web", **db_options), **(extra_env or {})},
                stdout=out, stderr=subprocess.STDOUT, start_new_session=True,
            )  # fmt: skip
        web = Web(process, port, log, self.seed.token)
        self.webs.append(web)
        web.wait_ready()
        return web

    def submit(self, web: Web, title: str, *, heavy: bool = False, timeout: float = 60):
        """POST /api/v1/solutions/ as a researcher's client does; returns the response."""
        details = {
            "title": title,
            "authors": ["A. Author"],
            "corresponding": {"name": "A. Author", "email": "author@example.org"},
            "bp": "laser",
            "dataset": self.seed.dataset,
            "sensors": ["laser", "odometry"],
            "rt": {"source": "fit-trajectory"},
        }
        trajectory = (self.seed.folder / ("heavy.csv" if heavy else "light.csv")).read_bytes()
        files = {
            "algorithm": ("algorithm.md", DOC),
            "full_output": ("output.tar.gz", tar_gz()),
            "output_format": ("format.md", DOC),
            "trajectory": ("trajectory.csv", trajectory),
            "rt_explanation": ("rt.md", DOC),
            "rec": ("rec.txt", REC),
        }
        return web.session.post(
            f"{web.url}/api/v1/solutions/",
            data={"details": json.dumps(details)},
            files=files,
            timeout=timeout,
        )

    def query(self, sql: str, *params: object) -> list[tuple]:
        with psycopg.connect(self.database_url(), autocommit=True, connect_timeout=5) as db:
            return db.execute(sql, params).fetchall()

    def solutions(self) -> dict[int, dict[str, object]]:
        """Every submitted BS: id → status, attempts, title, failure, current measure."""
        rows = self.query(
            "SELECT id, status, attempts, title, failure, current_measure "
            "FROM submissions_submission WHERE status <> 'draft'"
        )
        return {
            row[0]: dict(
                zip(("status", "attempts", "title", "failure", "measure"), row[1:], strict=True)
            )
            for row in rows
        }

    def score_counts(self) -> dict[int, dict[tuple[str, str], int]]:
        counts: dict[int, dict[tuple[str, str], int]] = {}
        for bs, measure, source, n in self.query(
            "SELECT submission_id, measure, gt_source, count(*) FROM scoring_score "
            "GROUP BY submission_id, measure, gt_source"
        ):
            counts.setdefault(bs, {})[(measure, source)] = n
        return counts

    def settled(self) -> bool:
        """Every BS is past queued and scoring (or the database cannot say yet)."""
        try:
            states = self.solutions()
        except psycopg.OperationalError:
            return False
        return bool(states) and all(s["status"] in ("scored", "failed") for s in states.values())

    def assert_each_scored_once(self, ids: set[int]) -> dict[int, dict[str, object]]:
        """Exactly the BSs `ids` exist; each is scored, with one score per expected key."""
        states = self.solutions()
        assert set(states) == ids
        stuck = {bs: s for bs, s in states.items() if s["status"] != "scored"}
        assert not stuck, stuck
        counts = self.score_counts()
        for bs in ids:
            assert counts.get(bs) == dict.fromkeys(EXPECTED_SCORES, 1), (bs, counts.get(bs))
        return states

    def assert_files_match_rows(self) -> None:
        """No BS file without its row, no row without its file (files are not transactional)."""
        rows = {
            name
            for (name,) in self.query(
                "SELECT file FROM submissions_submissionfile UNION ALL "
                "SELECT file FROM submissions_localizationrun"
            )
        }
        folder = self.media / "submissions"
        on_disk = (
            {str(p.relative_to(self.media)) for p in folder.rglob("*") if p.is_file()}
            if folder.exists()
            else set()
        )
        assert on_disk == rows, {"without a row": on_disk - rows, "without a file": rows - on_disk}
        incomplete = self.query(
            "SELECT s.id, count(f.id) FROM submissions_submission s "
            "LEFT JOIN submissions_submissionfile f ON f.submission_id = s.id "
            "GROUP BY s.id HAVING count(f.id) <> 6"
        )
        assert not incomplete, f"BSs without their 6 files: {incomplete}"

    def stop_all(self) -> None:
        for worker in self.workers:
            worker.stop()
        for web in self.webs:
            web.stop()
        if self.proxy is not None:
            self.proxy.close()
        self.redis.stop()


@pytest.fixture
def system(seed: Seed, tmp_path: Path) -> Iterator[System]:
    database = f"faults_{os.getpid()}_{time.monotonic_ns()}"
    with psycopg.connect(seed.postgres.url("postgres"), autocommit=True) as admin:
        admin.execute(f"CREATE DATABASE {database} TEMPLATE {TEMPLATE}")
    media = tmp_path / "media"
    shutil.copytree(seed.media, media)
    (tmp_path / "redis").mkdir()
    running = System(seed, database, media, PrivateRedis(tmp_path / "redis"), tmp_path)
    yield running
    running.stop_all()


def record(record_property: Callable[[str, object], None], name: str, seconds: float) -> None:
    """A recovery time: in the junit XML, the terminal summary, and stdout."""
    record_property(name, round(seconds, 2))
    FIGURES.append(f"{name}: {seconds:.1f} s")
    print(f"{name}: {seconds:.1f} s")


def wait_until(
    predicate: Callable[[], object], *, timeout: float, what: str, every: float = 0.1
) -> object:
    """Poll until `predicate` returns something true, and return it."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(every)
    raise AssertionError(f"timed out after {timeout} s waiting for {what}")
