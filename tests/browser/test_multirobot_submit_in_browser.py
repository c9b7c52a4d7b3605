"""A multi-robot BS in real headless Chromium: the trajectory step of a draft on 25b twice
shows one upload and one item 15 per component, named by the component; both robots' real
GraphSLAM trajectories are uploaded there (R2 given in the GT frame), the BS is submitted and
scored, and its page shows the pooled figures, each robot's and each robot's plots.
Screenshots at 1,366 and 390 px: `test-artifacts/multirobot-bs-*`."""

from __future__ import annotations

import json

import pytest
from playwright.sync_api import Page, expect

from scoring.services import submission_score
from submissions.models import RTSource, Status, Submission
from submissions.services import submission_submit
from tests.api.conftest import client_for
from tests.browser.journeys import log_in, screenshots
from tests.factories import UserFactory
from tests.scoring.test_multirobot_scoring import BICOCCA, multirobot_request, twice

pytestmark = pytest.mark.django_db(transaction=True, serialized_rollback=True)

__all__ = ["twice"]  # the fixture, shared
TIMEOUT_MS = 90_000


@pytest.fixture(autouse=True)
def patient_expect():
    """Scoring and plotly take seconds on a busy 2-core machine; Playwright's default (5 s)
    is given back after the test."""
    expect.set_options(timeout=TIMEOUT_MS)
    yield
    expect.set_options(timeout=5_000)


def test_a_multirobot_bs_through_the_form(
    page: Page, live_server, artifacts, shared_media, rawseeds, twice, tmp_path
):
    page.set_default_timeout(TIMEOUT_MS)
    owner = UserFactory(username="rita")
    body = multirobot_request(rawseeds, twice)
    robots = {name: body.pop(name) for name in ("robot_0", "robot_1")}
    body.pop("robots")
    details = json.loads(body["details"])
    body["details"] = json.dumps({**details, "draft": True})
    response = client_for(owner).post("/api/v1/solutions/", body, format="multipart")
    assert response.status_code == 201, response.json()
    draft = Submission.objects.get(pk=response.json()["id"])
    paths = []
    for index, upload in enumerate(robots.values(), start=1):
        path = tmp_path / f"robot{index}.txt"
        path.write_bytes(upload.getvalue())
        paths.append(path)

    log_in(page, live_server.url, "rita")
    page.goto(f"{live_server.url}/solutions/{draft.pk}/edit/trajectory/")
    expect(page.locator("#robots")).to_contain_text(f"Trajectory of R1 {BICOCCA}")
    expect(page.locator("#robots")).to_contain_text(f"RT of R2 {BICOCCA}")
    expect(page.locator("#field-trajectory")).to_have_count(0)  # no single item 13
    expect(page.locator("#robots")).to_contain_text("Still missing: item 13 of robot R1")
    screenshots(page, artifacts, "multirobot-bs-trajectory-step")
    page.set_input_files("#id_robot_1", str(paths[0]))
    page.set_input_files("#id_robot_2", str(paths[1]))
    page.select_option("#id_robot_2_rt_source", RTSource.FIT_TRAJECTORY)
    page.get_by_role("button", name="Save draft").click()
    expect(page.locator("body")).to_contain_text(f"the trajectory of R2 {BICOCCA} (robot2.txt)")
    expect(page.locator("#stored-robot_1")).to_contain_text("robot1.txt")
    screenshots(page, artifacts, "multirobot-bs-trajectory-stored")

    robots_stored = list(draft.robot_trajectories.order_by("component__order"))
    assert [r.original_name for r in robots_stored] == ["robot1.txt", "robot2.txt"]
    submission_submit(submission=draft, user=owner)
    submission_score(submission_id=draft.pk)
    draft.refresh_from_db()
    assert draft.status == Status.SCORED, draft.failure

    page.goto(f"{live_server.url}/solutions/{draft.pk}/")
    ate = page.locator("#measure-ate")
    expect(ate).to_contain_text("pooled over the robots · translation error")
    expect(ate).to_contain_text(f"R1 {BICOCCA} · translation error")
    expect(ate).to_contain_text(f"R2 {BICOCCA}: Trajectory over the poseGT")
    screenshots(page, artifacts, "multirobot-bs-page")
