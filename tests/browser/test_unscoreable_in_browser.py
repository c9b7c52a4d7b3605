"""A trajectory that can never be scored is refused before submit, in headless Chromium.

A researcher picks Bicocca_2009-02-25b (its real poseGTs stored), uploads the real
`GraphSLAM Laser.csv` with its timestamps counted from 0, and reaches the review page: it says
the BS cannot be scored, with both spans, and the Submit button is disabled. Uploading the
real file in the dataset's Unix time clears it; scored, its REC (in the dataset's Unix time)
shows as converted. Screenshots of the review page and the BS page at 1366×768 and 390×844 are
kept in `test-artifacts/`.
"""

from __future__ import annotations

import re

import pytest
from playwright.sync_api import Page, expect

from catalog.models import BPInstance
from groundtruth.models import GroundTruthVersion
from scoring.services import submission_score
from submissions.models import Item, Status, Submission
from submissions.services import Upload, submission_file_attach
from tests.bicocca import BICOCCA, T0, counted_from_zero, store_pose_ground_truth
from tests.browser.journeys import STEP_TIMEOUT_MS, screenshots
from tests.uploads import tar_gz

pytestmark = pytest.mark.django_db(transaction=True, serialized_rollback=True)

PASSWORD = "Corridor-Kidnap-2026!"
DOC = b"# A document\n\nEnough to replicate the BS.\n"
# A REC log in the dataset's Unix time, as researchers' logs carry it: 0.5 s of running time
# per second of data, once a second for 20 s.
REC_UNIX = b"".join(f"{T0 + k:.6f} {0.5 * k:.6f}\n".encode() for k in range(1, 21))


def test_a_trajectory_counted_from_zero_is_refused_before_submit_with_both_spans(
    page: Page, live_server, shared_media, rawseeds, tmp_path, artifacts
):
    page.set_default_timeout(STEP_TIMEOUT_MS)
    page.set_viewport_size({"width": 1366, "height": 768})
    store_pose_ground_truth(rawseeds)
    instance = BPInstance.objects.get(bp__key="laser", dataset__key=BICOCCA)
    relative = tmp_path / "graphslam-from-zero.csv"
    relative.write_bytes(counted_from_zero(rawseeds))

    page.goto(live_server.url + "/")
    page.get_by_role("link", name="Sign up").click()
    page.fill("#id_username", "span-researcher")
    page.fill("#id_email", "span-researcher@example.org")
    page.fill("#id_password1", PASSWORD)
    page.fill("#id_password2", PASSWORD)
    page.get_by_role("button", name="Create account").click()
    page.get_by_role("link", name="Submit a BS").click()
    page.fill("#id_title", "GraphSLAM, timestamps from zero")
    page.fill("#id_authors", "A. Researcher")
    page.fill("#id_corresponding_name", "A. Researcher")
    # Instances still waiting for their poseGT say so in the choice; this one has it.
    options = page.locator("#id_bp_instance option")
    expect(options.filter(has_text="Bicocca_2009-02-26a")).to_contain_text(["no poseGT yet"])
    expect(page.locator(f'#id_bp_instance option[value="{instance.pk}"]')).not_to_contain_text(
        "poseGT"
    )
    page.select_option("#id_bp_instance", value=str(instance.pk))
    page.check("input[name=sensor_streams][value=laser]")
    page.get_by_role("button", name="Save and continue").click()
    expect(page).to_have_url(re.compile(r"/edit/method/$"))

    # The documents and archives as the method step would store them (not what is tested).
    submission = Submission.objects.get(owner__username="span-researcher")
    for item, name, content in (
        (Item.ALGORITHM, "algorithm.md", DOC),
        (Item.FULL_OUTPUT, "output.tar.gz", tar_gz()),
        (Item.OUTPUT_FORMAT, "format.md", DOC),
        (Item.RT_EXPLANATION, "rt.md", DOC),
        (Item.REC, "rec.txt", REC_UNIX),
    ):
        submission_file_attach(
            submission=submission, user=submission.owner, item=item, upload=Upload(name, content)
        )

    # The trajectory step accepts the file (it is a valid trajectory) ...
    page.locator("#step-trajectory a").click()
    page.set_input_files("#id_trajectory", str(relative))
    page.get_by_role("button", name="Save draft").click()
    expect(page.locator("#refused")).to_have_count(0)

    # ... and the review page refuses it before submit, with both spans.
    page.locator("#step-review a").click()
    expect(page).to_have_url(re.compile(r"/edit/review/$"))
    problem = page.locator("#unscoreable-trajectory")
    expect(problem).to_have_text(
        "13 · trajectory (timestamp x y theta): graphslam-from-zero.csv: its timestamps span "
        "0.000000 … 1755.224620 s, but the dataset Bicocca_2009-02-25b spans "
        "1235603336.014442 … 1235605091.239062 s: timestamps are expected in the dataset's "
        "Unix seconds, 1235603336.014442 … 1235605091.239062"
    )
    expect(page.locator("#complete")).to_have_count(0)
    expect(page.get_by_role("button", name="Submit")).to_be_disabled()
    expect(page.locator("#step-review .state")).to_have_text("cannot be scored")
    screenshots(page, artifacts, "review-cannot-be-scored")
    assert Submission.objects.get(pk=submission.pk).status == Status.DRAFT

    # The real file, in the dataset's Unix time, clears it: the BS can be submitted.
    page.locator("#review-trajectory a").click()
    page.set_input_files("#id_trajectory", str(rawseeds / BICOCCA / "GraphSLAM Laser.csv"))
    page.get_by_role("button", name="Save draft").click()
    page.locator("#step-review a").click()
    expect(page.locator("#unscoreable")).to_have_count(0)
    expect(page.locator("#complete")).to_be_visible()
    page.get_by_role("button", name="Submit").click()
    expect(page.locator("main")).to_contain_text("queued")
    assert Submission.objects.get(pk=submission.pk).status == Status.QUEUED

    # Scored (the task's body, here in the test's process): the REC was converted, and the BS
    # page says so with its origin.
    submission_score(submission_id=submission.pk)
    # The queued page follows the status by itself and reloads once it is scored.
    expect(page.locator("main")).to_contain_text(
        "REC timestamps were in the dataset's Unix time; converted to seconds from its start t0",
        timeout=60_000,
    )
    expect(page.locator("main")).to_contain_text("1235603336.014442")
    screenshots(page, artifacts, "bs-page-rec-converted")
    version = GroundTruthVersion.objects.get(series__source="extended")
    page.goto(live_server.url + version.get_absolute_url())
    expect(page.locator("main")).not_to_contain_text("segments")
    screenshots(page, artifacts, "gt-version-pose")
