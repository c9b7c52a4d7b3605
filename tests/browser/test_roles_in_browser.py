"""A reviewer appointed by a curator, then reviewing a hidden BS, in real headless Chromium.

The demo curator's way: signs in, opens Roles from the navigation, finds an account, appoints
it reviewer and reads the confirmation. Then that reviewer signs in, opens Review from the
navigation, filters the list to hidden BSs and opens another user's hidden BS. Both pages are
kept at 1,366×768 and 390×844 (`test-artifacts/roles-*.png`, `review-list-*.png`); neither
overflows the window sideways, and the console stays clean. The admin the roles page links
shows the curator something to view (`admin-curator-1366.png`).
"""

from __future__ import annotations

import re

import pytest
from playwright.sync_api import Page, expect

from portal.demo import demo_benchmark_seed, demo_solutions
from portal.roles import is_reviewer
from submissions.models import Status
from tests.api.conftest import OFFICE, submitted
from tests.browser.journeys import log_in
from tests.factories import CuratorFactory, SubmissionFactory, UserFactory

pytestmark = pytest.mark.django_db(transaction=True, serialized_rollback=True)

PASSWORD = "Corner-Review-2026!"
STEP_TIMEOUT_MS = 15_000
BS_PAGE_MS = 90_000
WIDTHS = {"1366": {"width": 1366, "height": 768}, "390": {"width": 390, "height": 844}}


def _account(factory, username: str):
    user = factory(username=username)
    user.set_password(PASSWORD)
    user.save()
    return user


def _counts(message) -> bool:
    return message.type == "error"


def _keep(page: Page, artifacts, name: str) -> None:
    """Screenshots at both widths; the page never needs sideways scrolling."""
    for label, size in WIDTHS.items():
        page.set_viewport_size(size)
        overflow = page.evaluate(
            "document.documentElement.scrollWidth - document.documentElement.clientWidth"
        )
        assert overflow <= 0, f"{name} at {label} px overflows by {overflow} px"
        page.screenshot(path=str(artifacts / f"{name}-{label}.png"), full_page=True)
    page.set_viewport_size(WIDTHS["1366"])


def test_a_curator_appoints_a_reviewer_who_then_opens_a_hidden_bs_from_the_list(
    page: Page, live_server, artifacts, shared_media
):
    page.set_default_timeout(STEP_TIMEOUT_MS)
    page.set_viewport_size(WIDTHS["1366"])
    errors: list[str] = []
    page.on("console", lambda m: errors.append(m.text) if _counts(m) else None)
    page.on("pageerror", lambda e: errors.append(str(e)))

    demo_benchmark_seed()
    laser = demo_solutions(dataset_key=OFFICE)[1]
    bob = UserFactory(username="bob")
    hidden = submitted(bob, laser, title="Bob's hidden laser SLAM")
    published = submitted(bob, laser, title="Bob's published laser SLAM", publish=True)
    failed = SubmissionFactory(
        owner=bob,
        status=Status.FAILED,
        bp_instance=hidden.bp_instance,
        title="Bob's failed laser SLAM",
        failure="no ground truth covers the trajectory",
    )
    _account(CuratorFactory, "carla")
    rita = _account(UserFactory, "rita")
    for n in range(3):
        UserFactory(username=f"student{n}")

    # The curator appoints rita.
    log_in(page, live_server.url, "carla", PASSWORD)
    page.get_by_role("link", name="Roles", exact=True).click()
    expect(page).to_have_url(re.compile(r"/accounts/roles/$"))
    page.fill("#roles-q", "rit")
    page.get_by_role("button", name="Search").click()
    row = page.locator(f"#user-{rita.pk}")
    expect(row).to_have_attribute("data-role", "submitter")
    expect(page.locator("#role-list tr[id^=user-]")).to_have_count(1)
    row.get_by_role("button", name="Appoint reviewer").click()
    expect(page.locator(".message")).to_have_text(
        "rita is now a reviewer: they read every submitted BS."
    )
    expect(page).to_have_url(re.compile(r"/accounts/roles/\?q=rit$"))
    expect(page.locator(f"#user-{rita.pk}")).to_have_attribute("data-role", "reviewer")
    expect(page.locator("#role-changes")).to_contain_text("carla")
    expect(page.locator("#role-changes")).to_contain_text("appointed reviewer")
    assert is_reviewer(rita)
    page.get_by_role("link", name="show all").click()
    _keep(page, artifacts, "roles")
    # The admin the page links: something to view, and the way back to the roles page.
    page.get_by_role("link", name="admin", exact=True).click()
    expect(page.locator("#portal-roles-note")).to_be_visible()
    expect(page.locator("#content")).not_to_contain_text("permission to view or edit anything")
    expect(page.get_by_role("link", name="Users")).to_be_visible()
    page.screenshot(path=str(artifacts / "admin-curator-1366.png"), full_page=True)
    page.get_by_role("link", name="roles page").click()
    expect(page).to_have_url(re.compile(r"/accounts/roles/$"))
    page.get_by_role("button", name="Log out").click()

    # The new reviewer finds bob's hidden BS on the list and opens it.
    log_in(page, live_server.url, "rita", PASSWORD)
    expect(page.locator("header .who")).to_contain_text("reviewer")
    page.get_by_role("link", name="Review", exact=True).click()
    expect(page).to_have_url(re.compile(r"/solutions/review/$"))
    listed = page.locator("#review-list tr[id^=bs-]")
    expect(listed).to_have_count(3)
    for bs in (hidden, published, failed):
        expect(page.locator(f"#bs-{bs.pk}")).to_be_visible()
    _keep(page, artifacts, "review-list")
    page.select_option("#id_status", "hidden")
    page.get_by_role("button", name="Show").click()
    expect(page).to_have_url(re.compile(r"/solutions/review/\?status=hidden$"))
    expect(listed).to_have_count(1)
    expect(page.locator(f"#bs-{hidden.pk}")).to_have_attribute("data-state", "hidden")
    page.get_by_role("link", name="Bob's hidden laser SLAM").click()
    expect(page).to_have_url(re.compile(rf"/solutions/{hidden.pk}/$"))
    # The BS page loads plotly.js (4.8 MB, gzipped as it is sent) before its body: a slow
    # step on a busy machine, so it gets a wait of its own.
    expect(page.locator("h1")).to_contain_text("Bob's hidden laser SLAM", timeout=BS_PAGE_MS)
    expect(page.locator(".bs-status")).to_contain_text("scored")
    assert errors == []
