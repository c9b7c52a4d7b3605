"""A tar bomb chosen in the form's method step, in real headless Chromium: refused next to its
field with the reason, nothing stored. The page is kept in `test-artifacts/` at 1366×768 and
390×844."""

from __future__ import annotations

import bz2

import pytest
from playwright.sync_api import Page, expect

from submissions.models import SubmissionFile
from submissions.services import submission_create
from tests.browser.journeys import STEP_TIMEOUT_MS, log_in, screenshots
from tests.corpus.generate import tar_bomb
from tests.factories import UserFactory
from tests.submissions.test_form import _details

pytestmark = pytest.mark.django_db(transaction=True, serialized_rollback=True)


def test_a_tar_bomb_is_refused_next_to_its_field(page: Page, live_server, artifacts, tmp_path):
    page.set_default_timeout(STEP_TIMEOUT_MS)
    page.set_viewport_size({"width": 1366, "height": 768})
    user = UserFactory()
    draft = submission_create(owner=user, details=_details())
    bomb = tmp_path / "source.tar.bz2"
    bomb.write_bytes(tar_bomb(bz2.compress))  # 6 kB, 1 GiB unpacked
    log_in(page, live_server.url, user.username)
    page.goto(f"{live_server.url}/solutions/{draft.pk}/edit/method/")

    page.set_input_files("#id_source_code", str(bomb))
    page.get_by_role("button", name="Save draft").click()

    expect(page.locator("#id_source_code_error")).to_have_text(
        "source.tar.bz2:1: unpacks to more than 200× its size (a bomb?)"
    )
    screenshots(page, artifacts, "method-tar-bomb-refused")
    assert not SubmissionFile.objects.filter(submission=draft).exists()
