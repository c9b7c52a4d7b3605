"""The GT-extended ATE in the score table, in real headless Chromium: a visitor opens the
table, sees the real GraphSLAM BS's ATE against GROUNDTRUTH under a header that says so,
picks GT-extended in the form's poseGT source and sees the GT-extended figure (0.3858 m, the
RAWSEEDS toolkit's) under "ATE mean vs GT-extended"; the choice stays in the URL and in the
links (sorting keeps it), and the BS page shows both sources' cards with their plots.
Screenshots at 1,366×768 and 390×844 go to test-artifacts/."""

from __future__ import annotations

import re
from urllib.parse import parse_qs, urlsplit

import pytest
from django.urls import reverse
from playwright.sync_api import Page, expect

from scoring.models import Score
from scoring.numbers import figure_text
from tests.bicocca import ATE_EXTENDED_M, ATE_GROUNDTRUTH_M, graphslam_scored
from tests.browser.journeys import draw_charts
from tests.factories import UserFactory

pytestmark = pytest.mark.django_db(transaction=True, serialized_rollback=True)

STEP_TIMEOUT_MS = 15_000
# The BS page draws four plots of the real 1,755 s path on its first visit (then cached): on
# a loaded machine that can take longer than a step.
FIRST_DRAW_TIMEOUT_MS = 120_000
VIEWPORTS = {"desktop": {"width": 1366, "height": 768}, "phone": {"width": 390, "height": 844}}


def _params(url: str) -> dict[str, list[str]]:
    return parse_qs(urlsplit(url).query)


def _ate_header(page: Page):
    return page.locator("table.scores th a", has_text="ATE mean").first


def test_the_visitor_picks_gt_extended_and_sees_its_ate_in_the_table(
    page: Page, live_server, settings, tmp_path, rawseeds, artifacts
):
    page.set_default_timeout(STEP_TIMEOUT_MS)
    settings.MEDIA_ROOT = tmp_path / "media"
    submission = graphslam_scored(rawseeds, UserFactory())
    means = {
        score.gt_source: score.summary["translation"]["mean"]
        for score in Score.objects.filter(submission=submission, measure="ate")
    }
    assert means["groundtruth"] == pytest.approx(ATE_GROUNDTRUTH_M, abs=5e-6)
    assert means["extended"] == pytest.approx(ATE_EXTENDED_M, abs=5e-5)
    row = page.locator(f"tr#bs-{submission.pk}")
    ate_cell = row.locator("td.num").first
    ate_figure = ate_cell.locator("summary")

    for name, viewport in VIEWPORTS.items():
        page.set_viewport_size(viewport)
        page.goto(live_server.url + reverse("scoring:table"))
        expect(_ate_header(page)).to_have_text("ATE mean (m) vs GROUNDTRUTH")
        expect(ate_figure).to_have_text(figure_text(means["groundtruth"]))
        page.screenshot(
            path=str(artifacts / f"ate-sources-table-headline-{name}.png"), full_page=True
        )

        page.get_by_label("ATE against poseGT").select_option(label="GT-extended")
        page.get_by_role("button", name="Apply").click()
        page.wait_for_url(lambda url: _params(url).get("source") == ["extended"])
        expect(_ate_header(page)).to_have_text("ATE mean (m) vs GT-extended")
        expect(ate_figure).to_have_text(figure_text(means["extended"]))
        expect(ate_cell).to_have_attribute(
            "title", re.compile(r"^ATE mean against GT-extended: 0\.385")
        )
        expect(page.get_by_label("ATE against poseGT")).to_have_value("extended")
        page.screenshot(
            path=str(artifacts / f"ate-sources-table-extended-{name}.png"), full_page=True
        )

    # Sorting by the header keeps the source.
    _ate_header(page).click()
    page.wait_for_url(lambda url: _params(url).get("sort") == ["-ate_mean"])
    assert _params(page.url).get("source") == ["extended"]
    expect(_ate_header(page)).to_have_text(re.compile(r"^ATE mean \(m\) vs GT-extended"))

    # The BS page: the headline card first, then GT-extended's, each with its two plots.
    for name, viewport in VIEWPORTS.items():
        page.set_viewport_size(viewport)
        page.goto(live_server.url + submission.get_absolute_url(), timeout=FIRST_DRAW_TIMEOUT_MS)
        cards = page.locator("#measure-ate div.score[data-source]")
        expect(cards).to_have_count(2)
        expect(cards.nth(0)).to_contain_text("headline")
        expect(cards.nth(0)).to_contain_text("ATE against the poseGT GROUNDTRUTH")
        expect(cards.nth(1)).to_contain_text("ATE against the poseGT GT-extended")
        assert draw_charts(page, FIRST_DRAW_TIMEOUT_MS) == []  # each drawn once in view
        for index in (0, 1):
            expect(cards.nth(index).locator(".plotly-graph-div .main-svg").first).to_be_visible()
        page.locator("#measure-ate").screenshot(
            path=str(artifacts / f"ate-sources-bs-page-{name}.png")
        )

    # The compare page: the source chosen there too, named on the figures and the plots.
    compare = reverse("scoring:compare", args=["laser", submission.bp_instance.dataset.key])
    for name, viewport in VIEWPORTS.items():
        page.set_viewport_size(viewport)
        page.goto(f"{live_server.url}{compare}?bs={submission.pk}", timeout=FIRST_DRAW_TIMEOUT_MS)
        expect(page.locator("table.side")).to_contain_text("ATE mean vs GROUNDTRUTH")
        page.get_by_label("ATE against poseGT").select_option(label="GT-extended")
        page.get_by_role("button", name="Compare").click()
        page.wait_for_url(
            lambda url: _params(url).get("source") == ["extended"], timeout=FIRST_DRAW_TIMEOUT_MS
        )
        expect(page.locator("table.side")).to_contain_text("ATE mean vs GT-extended")
        expect(page.locator("table.side")).to_contain_text(figure_text(means["extended"]))
        errors = page.locator("h2", has_text="ATE error over time, against GT-extended")
        expect(errors).to_be_visible()
        assert draw_charts(page) == []
        expect(page.locator(".plotly-graph-div .main-svg").first).to_be_visible()
        page.screenshot(path=str(artifacts / f"ate-sources-compare-{name}.png"), full_page=True)
