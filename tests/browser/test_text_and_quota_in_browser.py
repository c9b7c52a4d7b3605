"""What a person sees when the portal refuses text that would reach other people's screens (a
control or bidi character in a title, a look-alike username) and a submission past the daily
quota, in real headless Chromium; the pages are kept in `test-artifacts/` at 1366×768 and
390×844."""

from __future__ import annotations

import pytest
from playwright.sync_api import Page, expect

from portal.demo import demo_benchmark_seed, demo_solutions
from submissions.models import Status, Submission
from submissions.services import (
    RunUpload,
    Upload,
    submission_create,
    submission_file_attach,
    submission_run_attach,
)
from tests.api.conftest import OFFICE, service_details, submitted
from tests.browser.journeys import STEP_TIMEOUT_MS, log_in, screenshots
from tests.factories import UserFactory

pytestmark = pytest.mark.django_db(transaction=True, serialized_rollback=True)


def test_a_look_alike_username_is_refused_at_sign_up(page: Page, live_server, artifacts):
    page.set_default_timeout(STEP_TIMEOUT_MS)
    UserFactory(username="alice")
    page.goto(live_server.url + "/accounts/signup/")
    page.fill("#id_username", "\u0430lice")  # Cyrillic а
    page.fill("#id_email", "mallory@example.org")
    page.fill("#id_password1", "a-long-passphrase-42")
    page.fill("#id_password2", "a-long-passphrase-42")
    page.get_by_role("button", name="Create account").click()
    expect(page.get_by_text("This username looks like one already taken")).to_be_visible()
    screenshots(page, artifacts, "signup-lookalike")


def test_a_control_character_in_the_title_is_refused_next_to_it(page: Page, live_server, artifacts):
    page.set_default_timeout(STEP_TIMEOUT_MS)
    demo_benchmark_seed()
    user = UserFactory()
    solution = demo_solutions(dataset_key=OFFICE)[1]
    draft = submission_create(owner=user, details=service_details(solution))
    log_in(page, live_server.url, user.username)
    page.goto(f"{live_server.url}/solutions/{draft.pk}/edit/details/")
    page.fill("#id_title", "Benign\x1b]0;owned\x07 \u202eMALS")
    page.get_by_role("button", name="Save draft").click()
    expect(page.locator("#id_title_error")).to_contain_text(
        "item 1: the title: holds the control character U+001B (ESC) at character 7"
    )
    screenshots(page, artifacts, "details-control-character")
    draft.refresh_from_db()
    assert draft.title == "A laser SLAM"


def test_the_form_s_submit_past_the_quota_says_why(page: Page, live_server, artifacts, settings):
    page.set_default_timeout(STEP_TIMEOUT_MS)
    settings.SUBMISSION_QUOTA_PER_DAY = 1
    demo_benchmark_seed()
    user = UserFactory()
    solution = demo_solutions(dataset_key=OFFICE)[1]
    submitted(user, solution, title="Today's one", score=False)
    draft = submission_create(owner=user, details=service_details(solution, title="One more"))
    for item, (name, content) in solution.uploads().items():
        submission_file_attach(submission=draft, user=user, item=item, upload=Upload(name, content))
    for index, run in enumerate(solution.localization_runs):
        upload = Upload(f"run{index}.csv", run.trajectory)
        run_upload = RunUpload(run.dataset_key, run.kidnap_timestamp, upload)
        submission_run_attach(submission=draft, user=user, run=run_upload)
    log_in(page, live_server.url, user.username)
    page.goto(f"{live_server.url}/solutions/{draft.pk}/edit/review/")
    page.get_by_role("button", name="Submit").click()
    expect(page.get_by_text("daily submission quota reached: 1 of 1 BSs")).to_be_visible()
    screenshots(page, artifacts, "review-quota-reached")
    assert Submission.objects.get(pk=draft.pk).status == Status.DRAFT
