"""The client's HTTP side without the portal: a scripted stdlib HTTP server stands in for it.

The streamed multipart body (parsed by Django's own parser), the token header, the 429 retry,
the error shape, the configuration file, and the exit codes of the commands."""

from __future__ import annotations

import email.utils
import io
import json
import os
import stat
import threading
import uuid
from collections.abc import Iterator
from dataclasses import dataclass, field
from datetime import UTC, datetime, timedelta
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path

import pytest
from django.core.files.uploadhandler import MemoryFileUploadHandler
from django.http.multipartparser import MultiPartParser

from rawseeds_client import api as client_api
from rawseeds_client import cli, commands, output
from rawseeds_client.api import ClientError, MultipartBody, Portal, retry_after_seconds
from rawseeds_client.config import (
    CONFIG_ENV,
    Config,
    ConfigError,
    config_path,
    load_config,
    save_config,
)
from tests.client.conftest import ROOT

EXAMPLE = ROOT / "examples" / "demo-submission"
DROP = 0  # a scripted "status" that closes the connection without answering


@dataclass
class Seen:
    method: str
    path: str
    headers: dict[str, str]
    body: bytes


@dataclass
class FakePortal:
    """Answers requests with the scripted (status, headers, body) in order; records them."""

    url: str = ""
    answers: list[tuple[int, dict[str, str], object]] = field(default_factory=list)
    seen: list[Seen] = field(default_factory=list)

    def answer(self, status: int, body: object = None, **headers: str) -> None:
        self.answers.append((status, headers, body))

    def error(
        self, status: int, code: str, message: str, headers: dict | None = None, **parts: object
    ) -> None:
        error = {"code": code, "message": message, "field": None, "file": None, "line": None}
        self.answer(status, {"error": {**error, "reason": None, **parts}}, **(headers or {}))


@pytest.fixture
def portal() -> Iterator[FakePortal]:
    fake = FakePortal()

    class Handler(BaseHTTPRequestHandler):
        def _any(self) -> None:
            length = int(self.headers.get("Content-Length") or 0)
            body = self.rfile.read(length) if length else b""
            fake.seen.append(Seen(self.command, self.path, dict(self.headers), body))
            status, headers, payload = fake.answers.pop(0)
            if status == DROP:  # the link breaks before any answer
                self.close_connection = True
                return
            data = payload if isinstance(payload, bytes) else json.dumps(payload).encode()
            self.send_response(status)
            headers = {name.replace("_", "-"): value for name, value in headers.items()}
            headers.setdefault("Content-Type", "application/json")
            for name, value in headers.items():
                self.send_header(name, value)
            self.send_header("Content-Length", str(len(data)))
            self.end_headers()
            self.wfile.write(data)

        do_GET = do_POST = _any

        def log_message(self, *args: object) -> None:
            pass

    server = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
    fake.url = f"http://127.0.0.1:{server.server_port}"
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    yield fake
    server.shutdown()
    server.server_close()


@pytest.fixture
def logged_in(portal, tmp_path, monkeypatch) -> Path:
    path = tmp_path / "config" / "config.toml"
    monkeypatch.setenv(CONFIG_ENV, str(path))
    save_config(Config(url=portal.url, token="secret-token"))
    return path


@pytest.fixture
def no_sleep(monkeypatch) -> list[float]:
    slept: list[float] = []
    monkeypatch.setattr(client_api.time, "sleep", slept.append)
    return slept


# --------------------------------------------------------------------------------------------
# Configuration


def test_the_configuration_is_private_and_read_back(tmp_path, monkeypatch):
    path = tmp_path / "new" / "config.toml"
    monkeypatch.setenv(CONFIG_ENV, str(path))
    assert config_path() == path
    with pytest.raises(ConfigError, match="not logged in: run `rawseeds-portal login"):
        load_config()
    config = Config(url="https://portal.example.org", token='to"ken\\with\nodd characters')
    assert save_config(config) == path
    assert stat.S_IMODE(path.stat().st_mode) == 0o600
    assert stat.S_IMODE(path.parent.stat().st_mode) == 0o700
    assert load_config() == config
    save_config(Config(url="https://other.example.org", token="t2"))  # replaced, still 0600
    assert stat.S_IMODE(path.stat().st_mode) == 0o600
    assert load_config().url == "https://other.example.org"
    assert [p.name for p in path.parent.iterdir()] == ["config.toml"]  # no temporary left
    path.chmod(0o644)
    with pytest.raises(ConfigError, match=r"others may read it \(mode 644\): run `chmod 600"):
        load_config()
    path.chmod(0o600)
    path.write_text('url = "https://portal.example.org"\n')
    with pytest.raises(ConfigError, match="needs `url` and `token`"):
        load_config()


def test_the_default_configuration_path(monkeypatch, tmp_path):
    monkeypatch.delenv(CONFIG_ENV, raising=False)
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path / "xdg"))
    assert config_path() == tmp_path / "xdg" / "rawseeds-portal" / "config.toml"
    monkeypatch.delenv("XDG_CONFIG_HOME")
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    assert config_path() == tmp_path / "home" / ".config" / "rawseeds-portal" / "config.toml"


# --------------------------------------------------------------------------------------------
# The streamed multipart body


def test_the_multipart_body_is_what_django_parses(tmp_path):
    files = {"trajectory": tmp_path / "trajectory.csv", "sle_run_0": tmp_path / 'run "1" é.csv'}
    files["trajectory"].write_bytes(b"1.0 0 0 0\n" * 20_000)  # several chunks
    files["sle_run_0"].write_bytes(b"2.0 0 0 0\n")
    progress: list[tuple[int, int]] = []
    details = json.dumps({"title": "Ünïcode title", "authors": ["A"]})
    body = MultipartBody(
        [("details", details), ("sle_runs", "[]")],
        list(files.items()),
        lambda sent, total: progress.append((sent, total)),
    )
    data = b"".join(body)
    assert len(data) == len(body)
    assert progress[-1] == (len(data), len(data))
    assert [sent for sent, _ in progress] == sorted(sent for sent, _ in progress)
    assert len(progress) > 10  # a bar that moves, not one jump
    assert b"".join(body) == data  # iterable again, whole: a retried request resends it

    parser = MultiPartParser(
        {"CONTENT_TYPE": body.content_type, "CONTENT_LENGTH": str(len(data))},
        io.BytesIO(data),
        [MemoryFileUploadHandler()],
    )
    post, uploaded = parser.parse()
    assert post["details"] == details and post["sle_runs"] == "[]"
    assert uploaded["trajectory"].read() == files["trajectory"].read_bytes()
    assert uploaded["trajectory"].name == "trajectory.csv"
    assert uploaded["sle_run_0"].read() == b"2.0 0 0 0\n"
    assert uploaded["sle_run_0"].name == "run %221%22 é.csv"


def test_a_file_that_changes_during_the_upload_is_refused(tmp_path):
    path = tmp_path / "trajectory.csv"
    path.write_bytes(b"1.0 0 0 0\n")
    body = MultipartBody([], [("trajectory", path)])
    path.write_bytes(b"1.0 0 0 0\n2.0 0 0 0\n")
    with pytest.raises(ClientError, match="changed while it was being uploaded"):
        b"".join(body)


# --------------------------------------------------------------------------------------------
# Requests, errors, 429


def test_an_upload_has_a_length_and_the_token(portal, tmp_path):
    path = tmp_path / "rec.csv"
    path.write_bytes(b"1.0 0.5\n")
    portal.answer(201, {"id": 7, "status": "queued"})
    created = Portal(portal.url + "/", "k3y").solution_create(
        details={"title": "t"}, files=[("rec", path)], sle_runs=[{"dataset": "d", "kidnap": 1.5}]
    )
    assert created == {"id": 7, "status": "queued"}
    (seen,) = portal.seen
    assert (seen.method, seen.path) == ("POST", "/api/v1/solutions/")
    assert seen.headers["Authorization"] == "Token k3y"
    assert int(seen.headers["Content-Length"]) == len(seen.body)
    assert "Transfer-Encoding" not in seen.headers  # WSGI servers do not read chunked bodies
    assert seen.headers["Content-Type"].startswith("multipart/form-data; boundary=")
    assert b'name="sle_runs"\r\nContent-Type: text/plain; charset=utf-8\r\n\r\n' in seen.body
    assert b'[{"dataset": "d", "kidnap": 1.5}]' in seen.body


def test_a_429_is_retried_once_after_its_retry_after(portal, tmp_path, no_sleep):
    path = tmp_path / "rec.csv"
    path.write_bytes(b"1.0 0.5\n")
    portal.error(429, "throttled", "slow down", {"Retry-After": "7"})
    portal.answer(201, {"id": 8})
    assert Portal(portal.url, "k").solution_create(details={}, files=[("rec", path)]) == {"id": 8}
    assert no_sleep == [7.0]
    first, second = portal.seen
    assert first.body == second.body and b"1.0 0.5\n" in second.body  # sent whole again

    portal.error(429, "throttled", "Request was throttled.", {"Retry-After": "3"})
    portal.error(429, "throttled", "Request was throttled.", {"Retry-After": "3"})
    with pytest.raises(ClientError) as caught:
        Portal(portal.url, "k").solution_status(8)
    assert caught.value.status == 429 and str(caught.value) == "Request was throttled."
    assert no_sleep == [7.0, 3.0]

    # The daily quota's Retry-After is hours away: said at once, not slept on.
    quota = "daily submission quota reached: 4 of 4 BSs submitted today (UTC)"
    portal.error(429, "throttled", quota, {"Retry-After": "40000"})
    with pytest.raises(ClientError) as caught:
        Portal(portal.url, "k").solution_status(8)
    assert str(caught.value) == quota and no_sleep == [7.0, 3.0] and len(portal.seen) == 5


def test_a_submission_is_retried_with_its_key_after_a_503_or_a_lost_connection(
    portal, tmp_path, no_sleep
):
    path = tmp_path / "rec.csv"
    path.write_bytes(b"1.0 0.5\n")
    client = Portal(portal.url, "k")
    portal.error(503, "unavailable", "the database is unavailable", {"Retry-After": "5"})
    portal.answer(DROP)
    portal.answer(201, {"id": 9})
    assert client.solution_create(details={}, files=[("rec", path)]) == {"id": 9}
    assert no_sleep == [5.0, 1.0]
    keys = {seen.headers["Idempotency-Key"] for seen in portal.seen}
    (key,) = keys  # one key, sent again on each retry
    assert uuid.UUID(key).version == 4
    assert len({seen.body for seen in portal.seen}) == 1  # sent whole again

    portal.answer(201, {"id": 10})
    client.solution_create(details={}, files=[("rec", path)])
    assert portal.seen[-1].headers["Idempotency-Key"] != key  # a new submission, a new key

    for _ in range(client_api.UNAVAILABLE_RETRIES + 1):
        portal.error(503, "unavailable", "the database is unavailable", {"Retry-After": "5"})
    with pytest.raises(ClientError) as caught:
        client.solution_create(details={}, files=[("rec", path)])
    assert caught.value.status == 503 and len(portal.seen) == 4 + 1 + client_api.UNAVAILABLE_RETRIES

    # Without a key nothing is sent twice: a read says the 503 at once.
    portal.error(503, "unavailable", "the database is unavailable", {"Retry-After": "5"})
    with pytest.raises(ClientError):
        client.solution_status(9)
    assert "Idempotency-Key" not in portal.seen[-1].headers and not portal.answers


def test_retry_after_in_seconds_or_as_a_date():
    assert retry_after_seconds("12") == 12.0
    assert retry_after_seconds(None) == 1.0
    assert retry_after_seconds("soon") == 1.0
    assert retry_after_seconds("100000") == client_api.MAX_RETRY_AFTER_S
    when = email.utils.format_datetime(datetime.now(UTC) + timedelta(seconds=30), usegmt=True)
    assert 25 <= retry_after_seconds(when) <= 30


def test_errors_keep_the_api_error_shape(portal):
    portal.error(
        400,
        "bad_file",
        "trajectory.csv:3: expected 4 columns",
        field="trajectory",
        file="trajectory.csv",
        line=3,
        reason="expected 4 columns",
    )
    with pytest.raises(ClientError) as caught:
        Portal(portal.url, "k").solution(1)
    error = caught.value
    assert (error.status, error.code, error.field, error.bad_input) == (
        400,
        "bad_file",
        "trajectory",
        True,
    )
    assert str(error) == "trajectory.csv:3: expected 4 columns"

    portal.error(400, "invalid", "item 1: the BS needs a title", field="title")
    with pytest.raises(ClientError, match=r"^title: item 1: the BS needs a title$"):
        Portal(portal.url, "k").solution(1)

    portal.answer(502, b"<html><body>Bad gateway</body></html>", Content_Type="text/html")
    with pytest.raises(ClientError) as caught:
        Portal(portal.url, "k").solution(1)
    assert str(caught.value) == f"HTTP 502 Bad Gateway from {portal.url}/api/v1/solutions/1/"
    assert not caught.value.bad_input

    with pytest.raises(ClientError, match=r"cannot reach http://127\.0\.0\.1:9: connection failed"):
        Portal("http://127.0.0.1:9", "k").solution(1)


def test_the_list_and_the_table_follow_their_pages(portal):
    portal.answer(
        200,
        {
            "count": 2,
            "next": f"{portal.url}/api/v1/solutions/?mine=1&page=2",
            "results": [{"id": 2}],
        },
    )
    portal.answer(200, {"count": 2, "next": None, "results": [{"id": 1}]})
    assert Portal(portal.url, "k").solutions_mine() == [{"id": 2}, {"id": 1}]
    assert [s.path for s in portal.seen] == [
        "/api/v1/solutions/?mine=1",
        "/api/v1/solutions/?mine=1&page=2",
    ]

    page = {
        "view": {},
        "total": 3,
        "exported": 2,
        "truncated": True,
        "rows": [{"a": 1}, {"a": 2}],
        "groups": [],
        "best": {},
        "page": 1,
        "size": 2,
        "num_pages": 2,
    }
    portal.answer(200, page)
    portal.answer(200, {**page, "rows": [{"a": 3}], "page": 2})
    table = Portal(portal.url, "k").table(group_by=["dataset", "bp"])
    assert table == {
        "view": {},
        "total": 3,
        "exported": 3,
        "truncated": False,
        "rows": [{"a": 1}, {"a": 2}, {"a": 3}],
        "groups": [],
        "best": {},
    }
    assert portal.seen[-2].path == "/api/v1/table/?group=dataset&group=bp&size=500"
    assert portal.seen[-1].path == "/api/v1/table/?group=dataset&group=bp&size=500&page=2"


# --------------------------------------------------------------------------------------------
# Commands and their exit codes


def test_login_with_a_password_stores_a_new_token(portal, tmp_path, monkeypatch, capsys):
    path = tmp_path / "config.toml"
    monkeypatch.setenv(CONFIG_ENV, str(path))
    monkeypatch.setattr("sys.stdin", io.StringIO("pa ss\n"))
    portal.answer(201, {"id": 1, "name": "ci runner", "token": "new-token"})
    argv = ["login", "--url", portal.url + "/", "--username", "ada", "--password-stdin"]
    assert cli.main([*argv, "--name", "ci runner"]) == 0
    assert json.loads(portal.seen[0].body) == {
        "username": "ada",
        "password": "pa ss",
        "name": "ci runner",
    }
    assert "Authorization" not in portal.seen[0].headers
    assert load_config() == Config(url=portal.url, token="new-token")
    assert "with a new token 'ci runner'" in capsys.readouterr().out

    portal.error(400, "invalid", "no active account with this username and password")
    monkeypatch.setattr("sys.stdin", io.StringIO("wrong\n"))
    assert cli.main(argv) == 2
    assert "no active account" in capsys.readouterr().err
    assert load_config().token == "new-token"  # unchanged


def test_login_with_an_existing_token_checks_it_first(portal, tmp_path, monkeypatch, capsys):
    path = tmp_path / "config.toml"
    monkeypatch.setenv(CONFIG_ENV, str(path))
    portal.error(401, "authentication_failed", "invalid token")
    monkeypatch.setattr("sys.stdin", io.StringIO("bad\n"))
    assert cli.main(["login", "--url", portal.url, "--token-stdin"]) == 1
    assert capsys.readouterr().err == "invalid token\n"
    assert not path.exists()
    portal.answer(200, [{"id": 1, "name": "laptop", "prefix": "good"}])
    monkeypatch.setattr("sys.stdin", io.StringIO("good\n"))
    assert cli.main(["login", "--url", portal.url, "--token-stdin"]) == 0
    assert (portal.seen[-1].path, portal.seen[-1].headers["Authorization"]) == (
        "/api/v1/auth/tokens/",
        "Token good",
    )
    assert load_config().token == "good"
    assert cli.main(["login", "--url", "portal.example.org", "--token-stdin"]) == 2


def test_commands_need_a_login(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv(CONFIG_ENV, str(tmp_path / "none.toml"))
    assert cli.main(["list"]) == 2
    assert "not logged in" in capsys.readouterr().err
    assert cli.main(["submit", str(EXAMPLE)]) == 2


def test_submit_refused_by_the_server_is_bad_input(portal, logged_in, capsys):
    portal.error(
        400,
        "bad_file",
        "trajectory.csv:3: x",
        field="trajectory",
        file="trajectory.csv",
        line=3,
        reason="x",
    )
    assert cli.main(["submit", str(EXAMPLE), "--no-progress"]) == 2
    # Named as validate names it: FOLDER/path, not the server's name of the upload.
    assert capsys.readouterr().err == f"{EXAMPLE}/trajectory.csv:3: x\n"
    portal.answer(500, b"<h1>Server Error (500)</h1>", Content_Type="text/html")
    assert cli.main(["submit", str(EXAMPLE), "--no-progress"]) == 1


def test_scores_name_their_ground_truth_series():
    score = {
        "gt_source": "extended",
        "gt_versions": [
            {
                "series": 12,
                "number": 1,
                "id": 30,
                "kind": "pose",
                "source": "extended",
                "subject": "Bicocca_2009-02-25b",
                "label": "Bicocca_2009-02-25b GT-extended poseGT v1",
            }
        ],
        "engine_version": "1.0.0",
    }
    assert output.scores_text({"ate": score}).splitlines()[0] == (
        "ATE  against extended; GT Bicocca_2009-02-25b GT-extended poseGT v1; engine 1.0.0"
    )


def test_submit_wait_follows_the_scoring(portal, logged_in, capsys, no_sleep, monkeypatch):
    monkeypatch.setattr(commands.time, "sleep", no_sleep.append)
    scores = {
        "ate": {
            "translation": {"n": 3, "mean": 0.5, "std": 0.1, "ci3_low": 0.2, "ci3_high": 0.8},
            "rotation": None,
            "gt_source": "extended",
            "gt_versions": [{"series": 2, "number": 4, "id": 9}],
            "engine_version": "1.0.0",
            "score_id": 1,
            "error": None,
        },
        "rec": {"realtime_factor": 0.35, "shape": "linear", "gt_versions": [], "error": None},
    }
    page = f"{portal.url}/solutions/5/"
    for as_json in (True, False):
        portal.answer(201, {"id": 5, "status": "queued", "page_url": page})
        portal.answer(200, {"id": 5, "status": "queued"})
        portal.answer(200, {"id": 5, "status": "scoring", "current_measure": "ate"})
        portal.answer(200, {"id": 5, "status": "scoring", "current_measure": "ate"})
        portal.answer(200, {"id": 5, "status": "scored", "current_measure": ""})
        portal.answer(200, {"id": 5, "status": "scored", "scores": scores})
        argv = ["submit", str(EXAMPLE), "--wait", "--no-progress"]
        assert cli.main([*argv, "--json"] if as_json else argv) == 0
        out, err = capsys.readouterr()
        if as_json:
            assert json.loads(out) == scores
            assert err.splitlines() == [
                f"submitted BS 5 (queued): {page}",
                "BS 5: queued",
                "BS 5: scoring ate",
                "BS 5: scored",
            ]
        else:
            assert out.splitlines() == [
                f"submitted BS 5 (queued): {page}",
                "BS 5: queued",
                "BS 5: scoring ate",
                "BS 5: scored",
                "ATE  against extended; GT v4 (series 2); engine 1.0.0",
                "  translation            mean 0.5  std 0.1  3σ [0.2, 0.8]  n 3",
                "REC",
                "  realtime_factor        0.35",
                "  shape                  linear",
            ]
    assert [s.path for s in portal.seen[:2]] == [
        "/api/v1/solutions/",
        "/api/v1/solutions/5/status/",
    ]
    assert portal.seen[5].path == "/api/v1/solutions/5/"

    portal.answer(201, {"id": 6, "status": "queued"})
    portal.answer(200, {"id": 6, "status": "failed", "failure": "the worker ran out of attempts"})
    assert cli.main(["submit", str(EXAMPLE), "--wait", "--json", "--no-progress"]) == 1
    out, err = capsys.readouterr()
    assert out == ""
    assert err.splitlines()[-1] == (
        "BS 6: Scoring failed: the worker ran out of attempts. It will not be retried; copy it "
        "into a new draft, fix the files and submit again. (rawseeds-portal copy 6)"
    )

    portal.answer(201, {"id": 7, "status": "queued"})
    portal.answer(200, {"id": 7, "status": "queued"})
    argv = ["submit", str(EXAMPLE), "--wait", "--timeout", "0", "--no-progress"]
    assert cli.main(argv) == 1
    assert "BS 7 is still queued after 0 s" in capsys.readouterr().err


def test_status_of_a_failed_bs_says_the_portal_s_message_and_the_way_forward(
    portal, logged_in, capsys
):
    message = "Scoring failed: ATE: no overlap. It will not be retried; copy it (the portal's)."
    portal.answer(
        200, {"id": 8, "status": "failed", "failure": "ATE: no overlap", "message": message}
    )
    assert cli.main(["status", "8"]) == 1
    assert capsys.readouterr().out == f"BS 8: {message} (rawseeds-portal copy 8)\n"
    portal.answer(200, {"id": 9, "status": "scoring", "current_measure": "rpe", "message": ""})
    assert cli.main(["status", "9"]) == 0
    assert capsys.readouterr().out == "BS 9: scoring rpe\n"
    assert [s.path for s in portal.seen] == [
        "/api/v1/solutions/8/status/",
        "/api/v1/solutions/9/status/",
    ]


def test_copy_prints_the_new_draft_s_id_and_page(portal, logged_in, capsys):
    page = f"{portal.url}/solutions/12/"
    portal.answer(201, {"id": 12, "status": "draft", "copied_from": 8, "page_url": page})
    assert cli.main(["copy", "8"]) == 0
    assert capsys.readouterr().out == f"copied BS 8 into the new draft 12: {page}\n"
    assert (portal.seen[0].method, portal.seen[0].path) == ("POST", "/api/v1/solutions/8/copy/")
    portal.error(409, "not_copyable", "the BS is queued: wait until its scoring has ended")
    assert cli.main(["copy", "8"]) == 2
    assert capsys.readouterr().err == "the BS is queued: wait until its scoring has ended\n"


def test_publish_a_bs_that_is_not_scored_is_refused(portal, logged_in, capsys):
    portal.error(409, "not_scored", "only a scored BS can be published; this one is queued")
    assert cli.main(["publish", "4"]) == 2
    assert capsys.readouterr().err == "only a scored BS can be published; this one is queued\n"
    assert (portal.seen[0].method, portal.seen[0].path) == ("POST", "/api/v1/solutions/4/publish/")


def test_the_progress_bar(monkeypatch):
    class Terminal(io.StringIO):
        def isatty(self) -> bool:
            return True

    log = io.StringIO()
    bar = output.ProgressBar(log)
    for sent in (0, 500, 1000):
        bar(sent, 1000)
    assert log.getvalue() == "uploading [##############################] 100%  1.0 kB / 1.0 kB\n"
    terminal = Terminal()
    bar = output.ProgressBar(terminal)
    bar(250, 1000)
    bar(1000, 1000)
    assert terminal.getvalue().split("\r")[1:] == [
        "uploading [########----------------------]  25%  250 B / 1.0 kB",
        "uploading [##############################] 100%  1.0 kB / 1.0 kB\n",
    ]


def test_the_config_file_is_never_created_by_validate(tmp_path, monkeypatch):
    monkeypatch.setenv(CONFIG_ENV, str(tmp_path / "config.toml"))
    assert cli.main(["validate", str(EXAMPLE)]) == 0
    assert not os.path.exists(tmp_path / "config.toml")


def test_redirects_are_not_followed(portal):
    portal.answer(301, b"", Location="https://portal.example.org/api/v1/solutions/1/")
    with pytest.raises(ClientError) as caught:
        Portal(portal.url, "k").solution(1)
    assert str(caught.value) == (
        f"{portal.url}/api/v1/solutions/1/ redirects to "
        "https://portal.example.org/api/v1/solutions/1/: give the portal's own address to "
        "`rawseeds-portal login --url`"
    )
    assert len(portal.seen) == 1  # the token went nowhere else


def test_a_failed_upload_ends_its_progress_line():
    class Terminal(io.StringIO):
        def isatty(self) -> bool:
            return True

    terminal = Terminal()
    bar = output.ProgressBar(terminal)
    bar(100, 1000)
    bar.close()
    bar.close()
    assert terminal.getvalue().endswith(" 10%  100 B / 1.0 kB\n")


def test_list_all_asks_for_every_bs_the_user_may_see_with_the_filters(portal, logged_in, capsys):
    row = {
        "id": 7,
        "status": "scored",
        "published": False,
        "bp": "laser",
        "dataset": "Bicocca_2009-02-25b",
        "title": "Their SLAM",
    }
    portal.answer(200, {"count": 1, "next": None, "results": [row]})
    argv = ["list", "--all", "--status", "hidden", "--submitter", "bob", "--q", "slam"]
    assert cli.main(argv) == 0
    assert [s.path for s in portal.seen] == [
        "/api/v1/solutions/?status=hidden&submitter=bob&q=slam"
    ]
    assert capsys.readouterr().out.splitlines()[1].split() == [
        "7",
        "scored",
        "no",
        "laser",
        "Bicocca_2009-02-25b",
        "Their",
        "SLAM",
    ]
    portal.answer(200, {"count": 0, "next": None, "results": []})
    assert cli.main(["list", "--status", "failed"]) == 0
    assert portal.seen[-1].path == "/api/v1/solutions/?status=failed&mine=1"
    assert capsys.readouterr().out == "no BS matches\n"


# --------------------------------------------------------------------------------------------
# Server text on the terminal

HOSTILE = "Benign\x1b]8;;http://evil.example/\x07link\x1b]8;;\x07\x1b[2J\x08\r\u202eevil"


def _raw_controls(text: str) -> set[str]:
    return {ch for ch in text if ch != "\n" and (ord(ch) < 0x20 or 0x7F <= ord(ch) < 0xA0)} | (
        set(text) & set("\u202a\u202b\u202c\u202d\u202e\u2066\u2067\u2068\u2069")
    )


def test_server_text_reaches_the_terminal_with_its_controls_made_visible(portal, logged_in, capsys):
    row = {
        "id": 7,
        "status": "scored",
        "published": True,
        "bp": "laser",
        "dataset": "Bicocca_2009-02-25b",
        "title": HOSTILE,
    }
    portal.answer(200, {"count": 1, "next": None, "results": [row]})
    assert cli.main(["list", "--all"]) == 0
    out = capsys.readouterr().out
    assert not _raw_controls(out)
    assert r"Benign\x1b]8;;http://evil.example/\x07link" in out and r"\r\u202eevil" in out

    portal.answer(200, f'id,title\n7,"{HOSTILE}"\n'.encode(), Content_Type="text/csv")
    assert cli.main(["table", "--format", "csv"]) == 0
    out = capsys.readouterr().out
    assert not _raw_controls(out) and out.startswith("id,title\n7,")

    portal.error(400, "invalid", f"no such dataset {HOSTILE}")
    assert cli.main(["status", "7"]) != 0
    err = capsys.readouterr().err
    assert not _raw_controls(err) and r"\x1b[2J\x08" in err
