"""`Idempotency-Key` on POST /api/v1/solutions/: a retry of a submission whose answer was lost
gets the first answer and stores nothing (submissions.services: `request_key_claim`)."""

from __future__ import annotations

import threading
from datetime import timedelta
from pathlib import Path

import pytest
from django.core.files.uploadedfile import SimpleUploadedFile
from django.db import connection
from django.utils import timezone

from portal.demo import demo_benchmark_seed
from submissions.models import RequestKey, Status, Submission
from submissions.services import files as service_files
from submissions.services import request_keys_prune
from tests.api.conftest import client_for, details_json, error_of, multipart

SOLUTIONS = "/api/v1/solutions/"
KEY = "3f0c1b8e-5d2a-4c47-9a61-0c1d7e2b9f10"


@pytest.fixture
def seeded(db):
    """Seeded by each test: this module has a transactional test, which cannot share the
    module-wide seed (tests/django_fixtures.py: `demo_benchmark`)."""
    return demo_benchmark_seed()


def _post(client, body: dict, key: str | None = KEY):
    headers = {} if key is None else {"HTTP_IDEMPOTENCY_KEY": key}
    return client.post(SOLUTIONS, body, format="multipart", **headers)


def _stored_files(media_root: Path) -> list[Path]:
    """The BSs' files (the ground truth's live beside them)."""
    folder = Path(media_root) / "submissions"
    return sorted(p for p in folder.rglob("*") if p.is_file()) if folder.exists() else []


@pytest.fixture
def check_item_calls(monkeypatch) -> list[str]:
    """The items whose files the services check (and parse): the costly part of a request."""
    calls: list[str] = []
    real = service_files.read_item

    def spy(item, *args, **kwargs):
        calls.append(item)
        return real(item, *args, **kwargs)

    monkeypatch.setattr(service_files, "read_item", spy)
    return calls


def test_the_same_key_twice_makes_one_bs_and_answers_the_same(
    users, laser, capture, settings, check_item_calls
):
    # The first request takes the last place of the quota: its retry is still answered.
    settings.SUBMISSION_QUOTA_PER_DAY = 1
    owner = client_for(users["owner"])
    with capture():
        first = _post(owner, multipart(laser, details_json(laser)))
    assert first.status_code == 201, first.json()
    checked = len(check_item_calls)
    assert checked > 0

    again = _post(owner, multipart(laser, details_json(laser)))

    assert again.status_code == 201, again.json()
    assert again.json() == first.json()
    assert again["Location"] == first["Location"]
    assert again["Idempotent-Replayed"] == "true"
    assert "Idempotent-Replayed" not in first
    assert Submission.objects.filter(owner=users["owner"]).count() == 1
    assert len(check_item_calls) == checked  # no file of the retry was checked again
    assert RequestKey.objects.get().submission_id == first.json()["id"]


def test_the_same_key_for_a_draft_makes_one_draft(users, laser):
    owner = client_for(users["owner"])
    body = details_json(laser, draft=True)
    first = _post(owner, multipart(laser, body))
    again = _post(owner, multipart(laser, body))
    assert (first.status_code, again.status_code) == (201, 201)
    assert again.json() == first.json() and first.json()["status"] == Status.DRAFT
    assert Submission.objects.count() == 1


def test_another_user_with_the_same_key_gets_a_bs_of_its_own(users, laser, capture):
    with capture():
        mine = _post(client_for(users["owner"]), multipart(laser, details_json(laser)))
        theirs = _post(client_for(users["other"]), multipart(laser, details_json(laser)))
    assert (mine.status_code, theirs.status_code) == (201, 201)
    assert mine.json()["id"] != theirs.json()["id"]
    assert "Idempotent-Replayed" not in theirs
    assert Submission.objects.count() == 2


@pytest.mark.parametrize(
    "change",
    [
        pytest.param({"details": {"title": "another title"}}, id="details"),
        pytest.param({"rec": b"0.0 0.0\n1.0 0.5\n2.0 1.1\n"}, id="a file"),
        pytest.param({"details": {"draft": True}}, id="draft"),
    ],
)
def test_the_same_key_with_another_request_is_refused(
    users, laser, capture, settings, change, check_item_calls
):
    owner = client_for(users["owner"])
    with capture():
        first = _post(owner, multipart(laser, details_json(laser)))
    assert first.status_code == 201
    before = _stored_files(settings.MEDIA_ROOT)
    checked = len(check_item_calls)
    files = {}
    if "rec" in change:
        files["rec"] = SimpleUploadedFile("rec.txt", change["rec"])

    details = details_json(laser, **change.get("details", {}))
    other = _post(owner, multipart(laser, details, **files))

    assert other.status_code == 422, other.json()
    error = error_of(other)
    assert error["code"] == "idempotency_key_reused"
    assert error["field"] == "Idempotency-Key"
    assert error["message"] == (
        f"Idempotency-Key {KEY!r} came with another request (other details or files) "
        "before: send a new key for a new submission"
    )
    assert Submission.objects.count() == 1
    assert _stored_files(settings.MEDIA_ROOT) == before
    assert len(check_item_calls) == checked


@pytest.mark.parametrize(
    ("key", "problem"),
    [
        ("", "empty"),
        ("k" * 256, "256 characters, above the limit of 255"),
        ("abc\x01def", "character 4 is U+0001, not printable ASCII"),
        ("clé", "character 3 is U+00E9, not printable ASCII"),
        ("tab\there", "character 4 is U+0009, not printable ASCII"),
    ],
)
def test_a_malformed_key_is_a_400(users, laser, settings, key, problem):
    response = _post(client_for(users["owner"]), multipart(laser, details_json(laser)), key=key)
    assert response.status_code == 400
    error = error_of(response)
    assert (error["code"], error["field"]) == ("invalid", "Idempotency-Key")
    assert error["message"] == (
        f"Idempotency-Key: {problem}; send printable ASCII of at most 255 characters, e.g. "
        "a uuid4, one per submission"
    )
    assert Submission.objects.count() == 0 and RequestKey.objects.count() == 0
    assert _stored_files(settings.MEDIA_ROOT) == []


def test_the_longest_key_is_accepted(users, laser, capture):
    with capture():
        response = _post(
            client_for(users["owner"]), multipart(laser, details_json(laser)), key="k" * 255
        )
    assert response.status_code == 201


def test_a_refused_request_keeps_no_key_so_its_corrected_retry_is_stored(
    users, laser, capture, settings
):
    """The key's row is in the BS's transaction: a request that stores nothing keeps no key."""
    owner = client_for(users["owner"])
    refused = _post(owner, multipart(laser, details_json(laser), rec=None))
    assert refused.status_code == 400 and error_of(refused)["code"] == "incomplete"
    assert RequestKey.objects.count() == 0
    with capture():
        stored = _post(owner, multipart(laser, details_json(laser)))
    assert stored.status_code == 201 and "Idempotent-Replayed" not in stored
    assert Submission.objects.count() == 1


def test_keys_are_kept_for_the_retention_then_pruned(users, laser, capture, settings):
    settings.SUBMISSION_REQUEST_KEY_RETENTION_S = 3600
    owner = client_for(users["owner"])
    with capture():
        first = _post(owner, multipart(laser, details_json(laser)))
    assert request_keys_prune() == 0
    RequestKey.objects.update(created_at=timezone.now() - timedelta(seconds=3601))

    # Past the retention the key is new again (its old row, not pruned yet, is replaced).
    with capture():
        again = _post(owner, multipart(laser, details_json(laser)))
    assert again.status_code == 201 and again.json()["id"] != first.json()["id"]
    assert RequestKey.objects.get().submission_id == again.json()["id"]

    RequestKey.objects.update(created_at=timezone.now() - timedelta(seconds=3601))
    assert request_keys_prune() == 1
    assert RequestKey.objects.count() == 0
    assert Submission.objects.count() == 2  # pruning forgets keys, never BSs


@pytest.mark.django_db(transaction=True, serialized_rollback=True)
@pytest.mark.parametrize("draft", [False, True], ids=["submitted", "draft"])
def test_concurrent_duplicates_make_one_bs_and_all_get_its_answer(users, laser, draft):
    """Real PostgreSQL transactions, one connection per thread: the duplicates wait on the
    key's unique constraint while the first request stores the BS, then answer with it."""
    owner = users["owner"]
    requests = 4
    bodies = [multipart(laser, details_json(laser, draft=draft)) for _ in range(requests)]
    clients = [client_for(owner) for _ in range(requests)]
    barrier = threading.Barrier(requests)
    answers: list[object] = [None] * requests

    def run(index: int) -> None:
        try:
            barrier.wait()
            answers[index] = _post(clients[index], bodies[index])
        finally:
            connection.close()

    threads = [threading.Thread(target=run, args=(i,)) for i in range(requests)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()

    assert [answer.status_code for answer in answers] == [201] * requests
    ids = {answer.json()["id"] for answer in answers}
    assert len(ids) == 1
    assert Submission.objects.filter(owner=owner).count() == 1
    assert RequestKey.objects.get().submission_id == ids.pop()
    assert sum("Idempotent-Replayed" in answer for answer in answers) == requests - 1
