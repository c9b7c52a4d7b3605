"""schemathesis against the live schema: the portal under gunicorn on a free loopback port,
on the test database prepared here (migrated, the demo benchmark and its scored BSs seeded, a
submitter with a token, a BS of theirs, a draft and a re-scoring), then `schemathesis run` on
/api/v1/schema/ with the checks: no server error, every answer conforms to the schema.

As a submitter, every operation is exercised but DELETE (it would revoke the run's own token
or delete its data half-way); as a curator, the reads only curators and reviewers have. Known
ids are given to schemathesis (a config file) so that the operations on one BS, series,
score, run and re-scoring reach their code and not only their 404.
"""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest
from django.conf import settings
from django.db import connection

from groundtruth.models import GroundTruthKind, GroundTruthSeries
from groundtruth.selectors import series_current_version, version_content
from portal.demo import demo_benchmark_seed, demo_solutions, demo_solutions_seed
from portal.tokens import token_create
from submissions.services import submission_create
from tests.api.conftest import OFFICE, service_details, submitted
from tests.factories import CuratorFactory, UserFactory, ground_truth_amend_and_rescore

ROOT = Path(__file__).resolve().parents[2]
SCHEMATHESIS = Path(sys.executable).with_name("schemathesis")
MAX_EXAMPLES = 10
RUN_TIMEOUT_S = 150


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def _database_url() -> str:
    db = connection.settings_dict
    host, port = db["HOST"] or "127.0.0.1", db["PORT"] or 5432
    password = f":{db['PASSWORD']}" if db.get("PASSWORD") else ""
    return f"postgres://{db['USER']}{password}@{host}:{port}/{db['NAME']}"


def _prepare(monkeypatch) -> dict[str, object]:
    """The data the run works on; scoring happens here, in process (no broker, no worker)."""
    monkeypatch.setattr("scoring.services.scoring_enqueue", lambda **kwargs: None)
    monkeypatch.setattr("scoring.rescoring.entries_enqueue", lambda ids: None)
    demo_benchmark_seed()
    demo_solutions_seed()
    laser = demo_solutions(dataset_key=OFFICE)[1]
    user = UserFactory(username="schemathesis")
    _, key = token_create(user=user, name="schemathesis")
    solution = submitted(user, laser, title="schemathesis's hidden BS")
    submission_create(owner=user, details=service_details(laser, title="schemathesis's draft"))
    kidnaps = GroundTruthSeries.objects.get(kind=GroundTruthKind.KIDNAPS, dataset__key=OFFICE)
    content = version_content(series_current_version(kidnaps))
    curator = CuratorFactory()
    _, curator_key = token_create(user=curator, name="schemathesis")
    _, rescoring = ground_truth_amend_and_rescore(
        series=kidnaps,
        content=b"".join(content.splitlines(keepends=True)[:-1]),
        file_name="kidnaps-v2.txt",
        author=curator,
        justification="the last kidnap is outside the session",
    )
    assert rescoring is not None
    return {
        "key": key,
        "curator_key": curator_key,
        "bs": solution.pk,
        "score": solution.scores.get(measure="ate", headline=True).pk,
        "run": solution.localization_runs.first().pk,
        "series": kidnaps.pk,
        "rescoring": rescoring.pk,
    }


def _config(data: dict[str, object], path: Path) -> Path:
    path.write_text(
        f"""
[parameters]
"path.id" = {data["bs"]}
"path.score" = {data["score"]}
"path.run" = {data["run"]}

[[operations]]
include-path = "/api/v1/bps/{{key}}/"
parameters = {{ "path.key" = "laser" }}

[[operations]]
include-path = "/api/v1/datasets/{{key}}/"
parameters = {{ "path.key" = "{OFFICE}" }}

[[operations]]
include-path-regex = "^/api/v1/ground-truth/series/"
parameters = {{ "path.id" = {data["series"]} }}

[[operations]]
include-path = "/api/v1/rescorings/{{id}}/"
parameters = {{ "path.id" = {data["rescoring"]} }}
"""
    )
    return path


def _serve(port: int, tmp_path: Path) -> subprocess.Popen:
    env = {
        **{k: v for k, v in os.environ.items() if not k.startswith("DJANGO_")},
        "DJANGO_SETTINGS_MODULE": "portal.settings.base",
        "DEBUG": "false",
        "DATABASE_URL": _database_url(),
        "CELERY_BROKER_URL": settings.CELERY_BROKER_URL,
        "VAR_DIR": str(tmp_path / "var"),
        "MEDIA_ROOT": str(settings.MEDIA_ROOT),
        # The run makes ~1000 requests in a minute: rates and quota out of its way.
        "API_THROTTLE_USER": "1000000/min",
        "API_THROTTLE_ANON": "1000000/min",
        "API_THROTTLE_TOKEN_CREATE": "1000000/min",
        "SUBMISSION_QUOTA_PER_DAY": "1000000",
    }
    log = (tmp_path / "gunicorn.log").open("w")
    return subprocess.Popen(
        [
            sys.executable,
            "-m",
            "gunicorn",
            "portal.wsgi",
            "--bind",
            f"127.0.0.1:{port}",
            # One worker: hypothesis describes its filters by parsing lambda sources, and
            # CPython 3.11's ast.parse is not thread-safe ("AST constructor recursion depth
            # mismatch" in schemathesis's threads, seen here).
            "--workers",
            "1",
            "--timeout",
            "60",
        ],
        cwd=ROOT,
        env=env,
        stdout=log,
        stderr=subprocess.STDOUT,
        start_new_session=True,
    )


def _wait_ready(url: str, server: subprocess.Popen, log: Path, timeout: float = 60) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if server.poll() is not None:
            break
        try:
            with urllib.request.urlopen(f"{url}/api/v1/bps/", timeout=5) as response:
                if response.status == 200:
                    return
        except OSError:
            time.sleep(0.3)
    raise AssertionError(f"gunicorn did not start:\n{log.read_text()[-3000:]}")


def _stop(server: subprocess.Popen) -> None:
    if server.poll() is None:
        os.killpg(server.pid, signal.SIGTERM)
        try:
            server.wait(timeout=20)
        except subprocess.TimeoutExpired:
            os.killpg(server.pid, signal.SIGKILL)
            server.wait(timeout=10)


def _schemathesis(url: str, key: str, config: Path, *selection: str) -> tuple[int, str]:
    run = subprocess.run(
        [
            str(SCHEMATHESIS),
            "--config-file",
            str(config),
            "run",
            f"{url}/api/v1/schema/",
            "--url",
            url,
            "--header",
            f"Authorization: Token {key}",
            "--checks",
            "not_a_server_error,response_schema_conformance",
            *selection,
            "--max-examples",
            str(MAX_EXAMPLES),
            "--seed",
            "20261214",
            "--no-shrink",
            # One worker: hypothesis describes its filters by parsing lambda sources, and
            # CPython 3.11's ast.parse is not thread-safe ("AST constructor recursion depth
            # mismatch" in schemathesis's threads, seen here).
            "--workers",
            "1",
            "--request-timeout",
            "30",
        ],
        cwd=config.parent,
        capture_output=True,
        text=True,
        timeout=RUN_TIMEOUT_S,
    )
    output = run.stdout + run.stderr
    print(output)  # shown with -s, and on failure
    return run.returncode, output


@pytest.mark.slow
@pytest.mark.django_db(transaction=True, serialized_rollback=True)
def test_schemathesis_finds_no_server_error_and_every_answer_conforms(tmp_path, monkeypatch):
    data = _prepare(monkeypatch)
    config = _config(data, tmp_path / "schemathesis.toml")
    port = _free_port()
    url = f"http://127.0.0.1:{port}"
    server = _serve(port, tmp_path)
    try:
        _wait_ready(url, server, tmp_path / "gunicorn.log")
        started = time.monotonic()
        # A submitter: every operation but DELETE.
        submitter = _schemathesis(url, data["key"], config, "--exclude-method", "DELETE")
        # A curator: what only curators and reviewers read (their writes are tested in
        # test_groundtruth_api.py: a generated file that happened to parse would be stored).
        curator = _schemathesis(
            url,
            data["curator_key"],
            config,
            "--include-path-regex",
            "^/api/v1/(rescorings|ground-truth)/",
            "--exclude-method",
            "POST",
        )
        elapsed = time.monotonic() - started
    finally:
        _stop(server)
    server_log = (tmp_path / "gunicorn.log").read_text()
    for code, output in (submitter, curator):
        assert code == 0, f"{output[-8000:]}\n--- gunicorn ---\n{server_log[-3000:]}"
        assert "Tested:" in output and " passed" in output, output
    assert "Traceback" not in server_log, server_log[-5000:]
    print(f"schemathesis: {elapsed:.0f} s for both runs")
