"""A segment map too dense for the corner bound, in real headless Chromium: refused beside its
field with the reason, and the page stays usable. Kept in `test-artifacts/` at 1366×768 and
390×844."""

from __future__ import annotations

import re

import pytest
from playwright.sync_api import Page, expect

from tests.browser.journeys import STEP_TIMEOUT_MS, log_in, screenshots
from tests.factories import UserFactory
from tests.submissions.test_helpers_page import _random_walls

pytestmark = pytest.mark.django_db(transaction=True, serialized_rollback=True)


def test_a_too_dense_segment_map_is_refused_beside_its_field(
    page: Page, live_server, artifacts, tmp_path
):
    page.set_default_timeout(STEP_TIMEOUT_MS)
    page.set_viewport_size({"width": 1366, "height": 768})
    user = UserFactory()
    walls = tmp_path / "walls.txt"
    walls.write_bytes(_random_walls(1000, 10.0))
    log_in(page, live_server.url, user.username)
    page.goto(f"{live_server.url}/solutions/helpers/")

    page.set_input_files("#id_corners-segments", str(walls))
    page.fill("#id_corners-tolerance", "10")
    page.fill("#id_corners-min_angle_deg", "1")
    page.get_by_role("button", name="Derive the corners").click()

    expect(page.locator("#id_corners-segments_error")).to_have_text(
        re.compile(
            r"walls\.txt: \d+ pairs of segment ends lie within 10 m of each other, which can"
            r" make more than the limit of 5000 corners: lower the tolerance"
        )
    )
    screenshots(page, artifacts, "helpers-corners-refused")
