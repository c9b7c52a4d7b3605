"""Issue #12, item 4: an upload costs a request a bounded amount of memory, whatever its size.

Uploads are spooled to disk by Django and then checked, hashed and stored a chunk at a time
(a trajectory is checked a block at a time by the engine); every part has a cap of its own,
the JSON parts (`details`, `sle_runs`) included. The memory test drives one real request
through Django's WSGI handler (every middleware, DRF, the services, PostgreSQL) with its body
streamed from a file, and reads the process's peak resident memory from the kernel: the peak
is reset just before the request (`/proc/self/clear_refs`), so what earlier tests used does
not count.
"""

from __future__ import annotations

import hashlib
import io
import json
from pathlib import Path

import numpy as np
import pytest
from django.core.files.uploadedfile import SimpleUploadedFile
from django.test.client import ClientHandler

from portal.tokens import token_create
from submissions.models import Submission
from submissions.services import submission_create
from tests.api.conftest import client_for, details_json, multipart, service_details

MiB = 1024 * 1024
SOLUTIONS = "/api/v1/solutions/"
BOUNDARY = "----rawseeds-memory-test"


def _peak_rss_reset() -> None:
    Path("/proc/self/clear_refs").write_text("5")


def _rss_kib(field: str) -> int:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith(field + ":"):
            return int(line.split()[1])
    raise AssertionError(field)


def _trajectory(path: Path, *, poses: int) -> tuple[float, float]:
    """A valid `timestamp x y theta` file of `poses` lines; its first and last timestamps."""
    t = 1_235_640_000.0 + np.arange(poses) * 0.05
    rng = np.random.default_rng(7)
    table = np.column_stack([t, rng.uniform(-50, 50, (poses, 2)), rng.uniform(-3, 3, poses)])
    np.savetxt(path, table, fmt="%.6f")
    return float(t[0]), float(t[-1])


def _multipart_file(path: Path, body: Path, *, field: str, name: str) -> int:
    """Write a multipart body holding `path` as the file part `field`; its length."""
    head = (
        f'--{BOUNDARY}\r\nContent-Disposition: form-data; name="{field}"; '
        f'filename="{name}"\r\nContent-Type: text/csv\r\n\r\n'
    ).encode()
    with body.open("wb") as out, path.open("rb") as content:
        out.write(head)
        while chunk := content.read(MiB):
            out.write(chunk)
        out.write(f"\r\n--{BOUNDARY}--\r\n".encode())
    return body.stat().st_size


def test_a_large_trajectory_costs_the_request_little_memory(users, laser, tmp_path):
    owner = users["owner"]
    draft = submission_create(owner=owner, details=service_details(laser))
    trajectory = tmp_path / "trajectory.csv"
    first, last = _trajectory(trajectory, poses=1_500_000)
    size = trajectory.stat().st_size
    # 66 MB: read whole and parsed, it cost the request about 550 MB; read whole and checked
    # in blocks, 81 MB; streamed and checked in blocks, 12 MB (measured here).
    assert size > 60 * MiB
    body = tmp_path / "body"
    length = _multipart_file(trajectory, body, field="file", name="trajectory.csv")
    _, key = token_create(user=owner, name="memory test")
    with body.open("rb") as stream:
        environ = {
            "REQUEST_METHOD": "PUT",
            "PATH_INFO": f"{SOLUTIONS}{draft.pk}/files/trajectory/",
            "SERVER_NAME": "testserver",
            "SERVER_PORT": "80",
            "SERVER_PROTOCOL": "HTTP/1.1",
            "wsgi.url_scheme": "http",
            "wsgi.input": stream,
            "wsgi.errors": io.StringIO(),
            "CONTENT_TYPE": f"multipart/form-data; boundary={BOUNDARY}",
            "CONTENT_LENGTH": str(length),
            "HTTP_AUTHORIZATION": f"Token {key}",
            "HTTP_ACCEPT": "application/json",
            "REMOTE_ADDR": "127.0.0.1",
        }
        # The test client's handler: Django's whole stack, without closing the test's
        # database connection at the request's end.
        handler = ClientHandler()
        before = _rss_kib("VmRSS")
        _peak_rss_reset()
        response = handler(environ)
        peak = _rss_kib("VmHWM")
    growth_mb = (peak - before) / 1024
    assert response.status_code == 200, response.content[:500]
    assert growth_mb < 40, f"the request's peak was {growth_mb:.0f} MB above the idle process"
    stored = draft.files.get(item="trajectory")
    assert stored.size == size
    assert stored.sha256 == hashlib.sha256(trajectory.read_bytes()).hexdigest()
    assert stored.summary == {"records": 1_500_000, "time_span": [first, last]}
    with stored.file.open("rb") as handle:
        assert hashlib.sha256(handle.read()).hexdigest() == stored.sha256


def test_a_details_part_above_the_json_limit_is_a_413_and_stores_nothing(users, laser, settings):
    settings.API_JSON_MAX_BYTES = 4096
    details = json.dumps({**details_json(laser), "padding": "x" * 8192}).encode()
    for part in (
        SimpleUploadedFile("details.json", details, content_type="application/json"),
        details.decode(),
    ):
        body = {**multipart(laser, details_json(laser)), "details": part}
        response = client_for(users["owner"]).post(SOLUTIONS, body, format="multipart")
        assert response.status_code == 413, response.content
        error = response.json()["error"]
        assert error["code"] == "too_large" and error["field"] == "details"
        assert "above the limit of 4096 bytes" in error["message"]
    assert not Submission.objects.exists()


def test_an_sle_runs_part_above_the_json_limit_is_a_413(users, laser, settings):
    settings.API_JSON_MAX_BYTES = 4096
    runs = json.dumps([{"dataset": "x" * 100, "kidnap": 1.0}] * 100)
    body = multipart(
        laser,
        details_json(laser),
        sle_runs=SimpleUploadedFile("runs.json", runs.encode(), content_type="application/json"),
    )
    response = client_for(users["owner"]).post(SOLUTIONS, body, format="multipart")
    assert response.status_code == 413
    assert response.json()["error"]["field"] == "sle_runs"
    assert not Submission.objects.exists()


@pytest.mark.parametrize("item", ["features", "associations", "rec"])
def test_the_small_tables_have_a_cap_of_their_own(users, laser, settings, item):
    """Features, associations and REC are read whole: their cap is far below a trajectory's."""
    settings.SUBMISSION_TABLE_MAX_BYTES = 1000
    draft = submission_create(owner=users["owner"], details=service_details(laser))
    content = b"# a comment line of a file above the cap\n" * 40
    response = client_for(users["owner"]).put(
        f"{SOLUTIONS}{draft.pk}/files/{item}/",
        {"file": SimpleUploadedFile(f"{item}.txt", content)},
        format="multipart",
    )
    assert response.status_code == 400
    error = response.json()["error"]
    assert f"{len(content)} bytes is above the limit of 1000 bytes" in error["message"]
    assert not draft.files.exists()
    # A trajectory of the same size is within its own cap: refused for its content only.
    response = client_for(users["owner"]).put(
        f"{SOLUTIONS}{draft.pk}/files/trajectory/",
        {"file": SimpleUploadedFile("trajectory.csv", content)},
        format="multipart",
    )
    assert "above the limit" not in response.json()["error"]["message"]
