"""Two journeys of a new user, in real headless Chromium: the way forward after a failed
scoring (copy the BS into a new draft, find every item there, submit it, see it scored), and
a details step that shows every problem of one save at once (the fields' own errors, which
the browser itself stops, are tests/submissions/test_form.py's). The pages are kept in
`test-artifacts/` at 1366×768 and 390×844."""

from __future__ import annotations

import re

import pytest
from playwright.sync_api import Page, expect

from catalog.models import BPInstance
from portal.demo import demo_benchmark_seed, demo_solutions
from submissions.models import FAILED_NEXT_STEP, Status, Submission
from tests.browser.journeys import STEP_TIMEOUT_MS, log_in, screenshots
from tests.factories import UserFactory, failed_submission

pytestmark = pytest.mark.django_db(transaction=True, serialized_rollback=True)

SCORED_TIMEOUT_MS = 120_000
FAILURE = "ATE: fewer than 2 ground-truth timestamps fall inside the estimate's time span"


def test_copy_a_failed_bs_into_a_draft_and_submit_it_again(
    page: Page, live_server, start_worker, artifacts
):
    page.set_default_timeout(STEP_TIMEOUT_MS)
    page.set_viewport_size({"width": 1366, "height": 768})
    demo_benchmark_seed()
    user = UserFactory()
    solution = next(
        s
        for s in demo_solutions(dataset_key="DemoOffice_2026-01-05a")
        if s.key == "demo-laser-slam"
    )
    failed = failed_submission(user, solution, failure=FAILURE)
    start_worker()

    log_in(page, live_server.url, user.username)
    page.goto(live_server.url + failed.get_absolute_url())
    expect(page.locator("#bs-status .state")).to_have_text(Status.FAILED.label)
    expect(page.locator("#failure-notice")).to_have_text(
        f"Scoring failed: {FAILURE}. {FAILED_NEXT_STEP}"
    )
    expect(page.locator("#bs-status")).not_to_contain_text("attempt")
    screenshots(page, artifacts, "bs-failed")

    page.get_by_role("button", name="Copy into a new draft").click()
    expect(page).to_have_url(re.compile(r"/solutions/\d+/edit/review/$"))
    draft = Submission.objects.get(copied_from=failed)
    assert page.url.endswith(f"/solutions/{draft.pk}/edit/review/")
    expect(page.locator("#copied-from")).to_contain_text(f"Copied from BS #{failed.pk}")
    expect(page.locator("#copied-from a")).to_have_attribute("href", failed.get_absolute_url())
    expect(page.locator("#complete")).to_be_visible()  # every item is there: ready to submit
    expect(page.locator("#step-review")).to_have_attribute("data-state", "ready")
    for item, (name, _) in solution.uploads().items():
        expect(page.locator(f"#review-{item}")).to_contain_text(name)
    runs = len(solution.localization_runs)
    expect(page.locator("#review-sle_runs")).to_contain_text(f"{runs} of {runs} expected")
    screenshots(page, artifacts, "bs-copied-draft-review")

    # The trajectory step shows the stored trajectory, replaceable.
    page.locator("#step-trajectory a").click()
    expect(page.locator("#stored-trajectory")).to_contain_text(solution.uploads()["trajectory"][0])
    page.locator("#step-review a").click()
    page.get_by_role("button", name="Submit", exact=True).click()

    expect(page).to_have_url(re.compile(rf"/solutions/{draft.pk}/$"))
    expect(page.locator("#bs-status .state")).to_have_text(
        Status.SCORED.label, timeout=SCORED_TIMEOUT_MS
    )
    expect(page.locator("#copied-from")).to_contain_text(f"copied from BS #{failed.pk}")
    screenshots(page, artifacts, "bs-copy-scored")
    failed.refresh_from_db()
    assert (failed.status, failed.failure) == (Status.FAILED, FAILURE)  # left as it was


def test_the_details_step_shows_every_problem_of_one_save(page: Page, live_server, artifacts):
    page.set_default_timeout(STEP_TIMEOUT_MS)
    page.set_viewport_size({"width": 1366, "height": 768})
    user = UserFactory()
    instance = BPInstance.objects.get(bp__key="laser", dataset__key="Bicocca_2009-02-25b")
    log_in(page, live_server.url, user.username)
    page.get_by_role("link", name="Submit a BS").click()
    page.fill("#id_title", "Two problems in one save")
    page.fill("#id_authors", "A. Researcher")
    page.fill("#id_corresponding_name", "A. Researcher")
    page.fill("#id_faculty_name", "Prof. Faculty")  # and no email
    page.select_option("#id_bp_instance", value=str(instance.pk))
    for stream in ("laser", "monocular"):  # monocular is not a Laser SLAM stream
        page.check(f"input[name=sensor_streams][value={stream}]")
    page.get_by_role("button", name="Save draft").click()

    expect(page.locator("#id_faculty_email_error")).to_have_text(
        "item 3: give both the faculty person's name and email, or neither"
    )
    expect(page.locator("#id_sensor_streams_error")).to_have_text(
        "Laser SLAM uses imu, laser, odometry only: monocular belongs to another BP "
        "(Multisensor SLAM combines streams)"
    )
    expect(page.locator(".field.has-error")).to_have_count(2)
    screenshots(page, artifacts, "details-every-problem")
    assert not Submission.objects.filter(owner=user).exists()

    # Fixing both at once is enough: one more save, and the draft is made.
    page.fill("#id_faculty_email", "faculty@example.org")
    page.uncheck("input[name=sensor_streams][value=monocular]")
    page.get_by_role("button", name="Save draft").click()
    expect(page).to_have_url(re.compile(r"/solutions/\d+/edit/details/$"))
    expect(page.locator(".errorlist")).to_have_count(0)
    assert Submission.objects.get(owner=user).faculty_email == "faculty@example.org"
