"""What a person sees past a page's rate (issue #12, item 5), in real headless Chromium: the
429 page says what was asked too often and when to come back, fits a phone, and is kept in
`test-artifacts/` at 1366×768 and 390×844."""

from __future__ import annotations

import pytest
from playwright.sync_api import Page, expect

from tests.browser.journeys import STEP_TIMEOUT_MS, log_in, screenshots
from tests.factories import UserFactory

pytestmark = pytest.mark.django_db(transaction=True, serialized_rollback=True)


def test_the_helpers_page_past_its_rate_says_when_to_come_back(
    page: Page, live_server, artifacts, settings
):
    page.set_default_timeout(STEP_TIMEOUT_MS)
    settings.PAGE_THROTTLE_RATES = {**settings.PAGE_THROTTLE_RATES, "helpers": {"user": "1/min"}}
    user = UserFactory()
    log_in(page, live_server.url, user.username)
    first = page.goto(live_server.url + "/solutions/helpers/")
    assert first.status == 200
    refused = page.goto(live_server.url + "/solutions/helpers/")
    assert refused.status == 429
    assert 1 <= int(refused.headers["retry-after"]) <= 60
    expect(page.get_by_role("heading", name="Too many requests")).to_be_visible()
    expect(page.locator("main")).to_contain_text(
        "You asked for helper requests more often than the portal answers (at most 1 a minute)"
    )
    expect(page.locator("main")).to_contain_text("Try again in")
    # The way round the rate is the table's, said only on an export's page.
    expect(page.locator("main")).not_to_contain_text("score table")
    assert "{{" not in page.content() and "{%" not in page.content()
    screenshots(page, artifacts, "rate-limited")
    page.set_viewport_size({"width": 390, "height": 844})
    overflow = page.evaluate("document.documentElement.scrollWidth - window.innerWidth")
    assert overflow <= 0, f"the page is {overflow} px wider than a phone"
