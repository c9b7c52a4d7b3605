"""The daily submission quota holds whatever path submits and however many requests race:
`submission_submit` counts under a lock of the user's row (real PostgreSQL transactions,
one connection per thread)."""

from __future__ import annotations

import threading

import pytest
from django.db import connection
from django.test import Client
from django.urls import reverse

from portal.demo import demo_benchmark_seed
from submissions.models import Status, Submission
from submissions.selectors import quota_of
from tests.api.conftest import client_for, details_json, multipart

QUOTA = 4
PER_PATH = 4  # 12 requests in all for 4 places


@pytest.fixture
def seeded(db):
    """Seeded by each test: this module has a transactional test, which cannot share the
    module-wide seed (tests/django_fixtures.py: `demo_benchmark`)."""
    return demo_benchmark_seed()


def _race(calls: list) -> list[int]:
    """Run every call at once, each on its own thread (and database connection)."""
    barrier = threading.Barrier(len(calls))
    codes: list[int] = [0] * len(calls)

    def run(index: int) -> None:
        try:
            barrier.wait()
            codes[index] = calls[index]()
        finally:
            connection.close()

    threads = [threading.Thread(target=run, args=(i,)) for i in range(len(calls))]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    return codes


# Transactional (each thread its own connection) and, like every such test here, restoring the
# migrations' rows (groups, catalog) that a flush empties: the tests after it need them.
@pytest.mark.django_db(transaction=True, serialized_rollback=True)
def test_concurrent_submissions_through_the_api_and_the_form_pass_exactly_the_quota(
    users, laser, settings
):
    settings.SUBMISSION_QUOTA_PER_DAY = QUOTA
    owner = users["owner"]
    api = client_for(owner)

    def draft(title: str) -> int:
        body = multipart(laser, details_json(laser, title=title, draft=True))
        response = api.post("/api/v1/solutions/", body, format="multipart")
        assert response.status_code == 201, response.json()
        return response.json()["id"]

    form_drafts = [draft(f"form {n}") for n in range(PER_PATH)]
    api_drafts = [draft(f"api submit {n}") for n in range(PER_PATH)]
    creates = [multipart(laser, details_json(laser, title=f"api {n}")) for n in range(PER_PATH)]

    def form_submit(pk: int):
        browser = Client()
        browser.force_login(owner)
        return lambda: browser.post(reverse("submissions:submit", args=[pk])).status_code

    def api_submit(pk: int):
        client = client_for(owner)
        return lambda: client.post(f"/api/v1/solutions/{pk}/submit/").status_code

    def api_create(body: dict):
        client = client_for(owner)
        return lambda: client.post("/api/v1/solutions/", body, format="multipart").status_code

    calls = (
        [form_submit(pk) for pk in form_drafts]
        + [api_submit(pk) for pk in api_drafts]
        + [api_create(body) for body in creates]
    )
    codes = _race(calls)

    submitted = Submission.objects.filter(owner=owner).exclude(status=Status.DRAFT)
    assert submitted.count() == QUOTA
    assert quota_of(owner).used == QUOTA
    # Each path answers its own way: the form redirects to the BS or shows the review page
    # again with the reason; the API says 200/201 or 429.
    form_codes, submit_codes, create_codes = (
        codes[:PER_PATH],
        codes[PER_PATH : 2 * PER_PATH],
        codes[2 * PER_PATH :],
    )
    assert set(form_codes) <= {302, 200}
    assert set(submit_codes) <= {200, 429} and set(create_codes) <= {201, 429}
    passed = form_codes.count(302) + submit_codes.count(200) + create_codes.count(201)
    assert passed == QUOTA
    # A refused create leaves nothing: only the drafts made above and the quota's BSs.
    assert Submission.objects.filter(owner=owner).count() == 2 * PER_PATH + create_codes.count(201)


@pytest.mark.django_db
def test_the_form_s_submit_obeys_the_quota_and_says_why(users, laser, settings, capture):
    settings.SUBMISSION_QUOTA_PER_DAY = 1
    owner = users["owner"]
    api = client_for(owner)
    with capture():
        assert (
            api.post(
                "/api/v1/solutions/", multipart(laser, details_json(laser)), format="multipart"
            ).status_code
            == 201
        )
    body = multipart(laser, details_json(laser, title="held back", draft=True))
    pk = api.post("/api/v1/solutions/", body, format="multipart").json()["id"]

    browser = Client()
    browser.force_login(owner)
    with capture() as sent:
        response = browser.post(reverse("submissions:submit", args=[pk]))
    assert response.status_code == 200
    page = response.content.decode()
    assert "daily submission quota reached: 1 of 1 BSs submitted today (UTC)" in page
    assert Submission.objects.get(pk=pk).status == Status.DRAFT
    assert not sent  # nothing queued for scoring
