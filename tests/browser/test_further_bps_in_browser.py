"""A self-localization BS submitted through the browser form, in real headless Chromium, and
scored by a real worker: the steps say what each item is for the BP (from its rule), the map
choice makes items 10 and 11 not applicable, and ME is not computed. The steps are kept as
screenshots at laptop and phone width (`test-artifacts/further-bp-*.png`)."""

from __future__ import annotations

import re

import pytest
from playwright.sync_api import Page, expect

from catalog.models import BPInstance
from portal.demo import demo_benchmark_seed, demo_solutions
from scoring.models import Score
from submissions.models import GivenMap, Item, RTSource, Status, Submission
from tests.browser.journeys import screenshots
from tests.browser.test_submit_in_browser import (
    DEMO_DATASET,
    SCORED_TIMEOUT_MS,
    STEP_TIMEOUT_MS,
    _fill_details,
    _save,
    _sign_up,
    _write,
)

pytestmark = pytest.mark.django_db(transaction=True, serialized_rollback=True)


def _need(page: Page, item: str):
    return page.locator(f"#need-{item} .need")


def test_a_localization_bs_in_the_mappinggt_submitted_in_the_browser(
    page: Page, live_server, start_worker, tmp_path, artifacts
):
    page.set_default_timeout(STEP_TIMEOUT_MS)
    demo_benchmark_seed()
    start_worker()
    solution = next(
        s for s in demo_solutions(dataset_key=DEMO_DATASET) if s.key == "demo-laser-slam"
    )
    uploads = {
        item: _write(tmp_path / "upload", name, content)
        for item, (name, content) in solution.uploads().items()
    }
    instance = BPInstance.objects.get(bp__key="localization", dataset__key=DEMO_DATASET)
    title = "Self-localization submitted in a browser"

    _sign_up(page, live_server.url, "browser-localizer")
    _fill_details(page, instance=instance, title=title, streams=solution.sensor_streams)
    _save(page, "Save and continue", "method")
    page.set_input_files("#id_algorithm", uploads["algorithm"])
    page.set_input_files("#id_full_output", uploads["full_output"])
    page.set_input_files("#id_output_format", uploads["output_format"])
    page.check("#id_scale_known")
    page.check(f"input[name=rt_source][value={RTSource.VALUE}]")
    page.fill("#id_rt_x", repr(solution.rt.x))
    page.fill("#id_rt_y", repr(solution.rt.y))
    page.fill("#id_rt_theta", repr(solution.rt.theta))
    page.set_input_files("#id_rt_explanation", uploads["rt_explanation"])
    _save(page, "Save and continue", "map")

    # The map step asks for the map; before the choice, the BS's own map is informative.
    expect(page.locator("input[name=given_map]")).to_have_count(2)
    expect(_need(page, "features")).to_have_text("informative")
    expect(page.locator("#step-map")).to_have_attribute("data-state", "missing")
    screenshots(page, artifacts, "further-bp-map-step")
    page.check(f"input[name=given_map][value={GivenMap.MAPPING_GT}]")
    page.select_option("#id_mapping_gt_version", value="1")
    _save(page, "Save draft", "map")
    # The mappingGT is the map: items 10 and 11 are not applicable, not asked.
    expect(page.locator("#id_features")).to_have_count(0)
    expect(page.locator("#id_associations")).to_have_count(0)
    expect(page.locator("#features-not-applicable")).to_contain_text("not applicable")
    expect(page.locator("#associations-not-applicable")).to_contain_text("ME is not computed")
    expect(page.locator("#map-step-note")).to_contain_text("items 10–12 are not applicable")
    screenshots(page, artifacts, "further-bp-map-step-mappinggt")
    page.get_by_role("button", name="Save and continue").click()
    expect(page).to_have_url(re.compile(r"/edit/trajectory/$"))

    # The trajectory step says both are mandatory for this BP, from its rule.
    expect(page.locator("legend").first).to_contain_text("for Self-localization on")
    expect(_need(page, "trajectory")).to_have_text("mandatory")
    expect(_need(page, "rec")).to_have_text("mandatory")
    expect(page.locator("#need-rec")).to_contain_text("REC mandatory")
    screenshots(page, artifacts, "further-bp-trajectory-step")
    page.set_input_files("#id_trajectory", uploads["trajectory"])
    _save(page, "Save draft", "trajectory")
    page.get_by_role("link", name=re.compile("Review")).first.click()
    expect(page).to_have_url(re.compile(r"/edit/review/$"))
    expect(page.locator("body")).to_contain_text("the REC file is required: REC is mandatory")
    page.locator("#step-trajectory a").click()
    page.set_input_files("#id_rec", uploads["rec"])
    _save(page, "Save draft", "trajectory")
    page.get_by_role("link", name=re.compile("Review")).first.click()

    expect(page.locator("#complete")).to_be_visible()
    page.get_by_role("button", name="Submit", exact=True).click()
    expect(page).to_have_url(re.compile(r"/solutions/\d+/$"))
    expect(page.locator("#bs-status .state")).to_have_text(
        Status.SCORED.label, timeout=SCORED_TIMEOUT_MS
    )
    expect(page.locator("body")).to_contain_text(
        "Mandatory for this BP instance (admissible with a good score of each): ATE, REC."
    )
    submission = Submission.objects.get(owner__username="browser-localizer", title=title)
    assert submission.given_map == GivenMap.MAPPING_GT
    assert submission.mapping_gt_version.number == 1
    assert not submission.files.filter(item__in=[Item.FEATURES, Item.ASSOCIATIONS]).exists()
    measures = set(Score.objects.filter(submission=submission).values_list("measure", flat=True))
    assert {"ate", "rpe", "rec"} <= measures and "me" not in measures
