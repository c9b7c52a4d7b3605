"""A curator builds a multi-robot dataset in real headless Chromium, at laptop width (1,366)
and at phone width (390): two Bicocca sessions holding the real 25b GROUNDTRUTH, unshifted,
are checked (inconsistent: the conflicts table and the chart of both paths with the conflicts
marked), the suggested shifts are filled in by their button (consistent), and Save opens the
new dataset's page with its components and verdict. Screenshots: `test-artifacts/multirobot-*`;
no page overflows sideways, no template text shows, the console stays clean."""

from __future__ import annotations

import re

import pytest
from playwright.sync_api import Page, expect

from catalog.models import Dataset
from tests.browser.journeys import log_in
from tests.factories import CuratorFactory
from tests.groundtruth.test_multirobot import GROUNDTRUTH, A, B, store_pose

pytestmark = pytest.mark.django_db(transaction=True, serialized_rollback=True)

WIDTHS = {"1366": {"width": 1366, "height": 768}, "390": {"width": 390, "height": 844}}
STEP_TIMEOUT_MS = 90_000
TEMPLATE_SYNTAX = re.compile(r"\{#|\{%|\{\{|#\}|%\}|\}\}")


@pytest.fixture(autouse=True)
def patient_expect():
    """The check and the page's plotly take seconds on a busy 2-core machine; Playwright's
    default (5 s) is given back after the test."""
    expect.set_options(timeout=STEP_TIMEOUT_MS)
    yield
    expect.set_options(timeout=5_000)


def _looked_at(page: Page, artifacts, name: str) -> None:
    text = page.locator("body").inner_text()
    assert not TEMPLATE_SYNTAX.search(text), f"{name}: template text on the page"
    overflow = page.evaluate(
        "document.documentElement.scrollWidth - document.documentElement.clientWidth"
    )
    assert overflow <= 0, f"{name} overflows by {overflow} px"
    page.screenshot(path=str(artifacts / f"{name}.png"), full_page=True)


@pytest.mark.parametrize("width", WIDTHS)
def test_a_curator_checks_fixes_and_saves_a_multirobot_dataset(
    page: Page, live_server, artifacts, shared_media, rawseeds, width
):
    page.set_default_timeout(STEP_TIMEOUT_MS)
    page.set_viewport_size(WIDTHS[width])
    errors: list[str] = []
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda e: errors.append(str(e)))
    content = (rawseeds / GROUNDTRUTH).read_bytes()
    store_pose(A, content)
    store_pose(B, content)
    curator = CuratorFactory(username="carla")
    log_in(page, live_server.url, "carla")

    page.goto(live_server.url + "/ground-truth/")
    page.click("#multirobot-link")
    key = f"Bicocca_multi-{width}"
    page.fill("#id_key", key)
    page.select_option("select[name=components-0-dataset]", A)
    page.select_option("select[name=components-1-dataset]", B)
    page.get_by_role("button", name="Check").click()

    result = page.locator("#check-result")
    expect(result.locator(".verdict")).to_have_text("inconsistent")
    assert page.locator("#conflicts tbody tr").count() > 0
    chart = page.locator("#consistency-chart")
    chart.scroll_into_view_if_needed()  # charts.js draws a chart when it nears the viewport
    expect(chart.locator(".main-svg").first).to_be_visible()
    # Both paths and their stretches in conflict, and the crosses of the conflicts.
    assert chart.locator(".scatterlayer .trace").count() == 5
    _looked_at(page, artifacts, f"multirobot-check-{width}")

    page.click("#use-suggested")
    expect(page.locator("#check-result .verdict")).to_have_text("consistent")
    shift = float(page.input_value("input[name=components-1-shift_s]"))
    assert shift != 0.0
    _looked_at(page, artifacts, f"multirobot-suggested-{width}")

    page.get_by_role("button", name="Save").click()
    expect(page.locator("h1")).to_have_text(key)
    expect(page.locator("#verdict .verdict")).to_have_text("consistent")
    expect(page.locator("#components tbody tr")).to_have_count(2)
    _looked_at(page, artifacts, f"multirobot-dataset-{width}")

    dataset = Dataset.objects.get(key=key)
    assert [c.shift_s for c in dataset.components.order_by("order")] == [0.0, shift]
    assert dataset.bp_instances.count() == 2
    assert curator.is_staff
    assert not errors, errors
