"""The BS page of the real GraphSLAM BS on Bicocca_2009-02-25b in real headless Chromium
(issue 15, goal 2): its weight, its charts drawn as they are scrolled into view, and its
timings from the browser's own navigation and mark entries, printed (never asserted: the
machine is shared).

Three visits at 1,366 × 768: the first ever with no charts stored (no worker drew them: the
page draws them, then stores them; scoring.drawn_charts), a first visit (a new browser, the
charts stored, as they are once a worker has drawn them after scoring) and a warm one (the
same browser again). "Interactive" is the later of DOMContentLoaded's end and the drawing of
the charts near the first screen. The figures go to `$BS_PAGE_FIGURES` as JSON when it is set
(benchmarks/bs_page.py prints them beside the goals). Screenshots of the whole page, every
chart drawn, at 1,366 and 390 px wide, and of the first screen at 1,366 × 768 and 390 × 844,
go to test-artifacts/."""

from __future__ import annotations

import gzip
import json
import os
import re
from pathlib import Path

import pytest
from django.urls import reverse
from playwright.sync_api import Browser, Page

from scoring.models import ScoreCharts
from tests.bicocca import graphslam_scored
from tests.browser.journeys import UNDRAWN, draw_charts
from tests.factories import UserFactory

pytestmark = pytest.mark.django_db(transaction=True, serialized_rollback=True)

FIGURES_ENV = "BS_PAGE_FIGURES"
FIRST_DRAW_TIMEOUT_MS = 120_000  # with no charts stored the page draws the real 1,755 s path
WIDE, PHONE = {"width": 1366, "height": 768}, {"width": 390, "height": 844}
PAGE_GOAL_BYTES = 250_000  # issue 15: HTML plus chart data of this BS page
BLOCK = re.compile(r'<script type="application/json" data-plotly-for="[^"]+">(.*?)</script>', re.S)

NAVIGATION = """() => {
  const n = performance.getEntriesByType('navigation')[0];
  return {ttfb_ms: n.responseStart, dom_interactive_ms: n.domInteractive,
          dom_content_loaded_ms: n.domContentLoadedEventEnd, load_ms: n.loadEventEnd};
}"""
# The charts charts.js draws without scrolling: those within its margin of the first screen.
NEAR_FIRST_SCREEN = """() => [...document.querySelectorAll('.plotly-graph-div')]
  .filter(div => div.getBoundingClientRect().top < innerHeight + 600).map(div => div.id)"""
# The charts a person sees some of on the first screen, without scrolling.
IN_FIRST_SCREEN = """() => [...document.querySelectorAll('.plotly-graph-div')]
  .filter(div => div.getBoundingClientRect().top < innerHeight).length"""
DRAWN_MARKS = """() => Object.fromEntries(performance.getEntriesByType('mark')
  .filter(m => m.name.startsWith('chart-drawn:')).map(m => [m.name.slice(12), m.startTime]))"""
PLOTLY_RESOURCE = """() => performance.getEntriesByType('resource')
  .filter(r => r.name.includes('plotly.min.js'))
  .map(r => ({transfer: r.transferSize, encoded: r.encodedBodySize, decoded: r.decodedBodySize,
              ms: r.duration}))"""


def _visit(page: Page, url: str) -> dict[str, object]:
    """One visit's timings (ms from the navigation's start) once the charts near the first
    screen are drawn."""
    response = page.goto(url, timeout=FIRST_DRAW_TIMEOUT_MS)
    assert response is not None and response.status == 200
    near = page.evaluate(NEAR_FIRST_SCREEN)
    in_first_screen = page.evaluate(IN_FIRST_SCREEN)
    page.wait_for_function(
        "ids => ids.every(id => performance.getEntriesByName('chart-drawn:' + id).length)",
        arg=near,
        timeout=FIRST_DRAW_TIMEOUT_MS,
    )
    page.wait_for_load_state("load")
    figures = page.evaluate(NAVIGATION)
    drawn = page.evaluate(DRAWN_MARKS)
    first_screen = max((drawn[i] for i in near), default=0.0)
    figures["first_screen_charts_ms"] = first_screen
    figures["interactive_ms"] = max(figures["dom_content_loaded_ms"], first_screen)
    figures["charts_near_first_screen"] = len(near)
    figures["charts_in_first_screen"] = in_first_screen
    figures["body"] = response.body()
    return figures


SCROLL_AND_DRAW = """async id => {
  const start = performance.now();
  document.getElementById(id).scrollIntoView();
  while (!performance.getEntriesByName('chart-drawn:' + id).length)
    await new Promise(resolve => setTimeout(resolve, 5));
  return performance.getEntriesByName('chart-drawn:' + id)[0].startTime - start;
}"""


def _scroll_to_first_chart(page: Page) -> float:
    """ms from scrolling the first chart not drawn yet into view to its being drawn, once the
    page has loaded and plotly.js had the idle time to arrive."""
    page.wait_for_function("() => window.Plotly !== undefined", timeout=FIRST_DRAW_TIMEOUT_MS)
    waiting = page.evaluate(UNDRAWN)
    assert waiting, "every chart was drawn before any scrolling"
    return page.evaluate(SCROLL_AND_DRAW, waiting[0])


def _weight(body: bytes) -> dict[str, int]:
    html = body.decode()
    data = sum(len(block.encode()) for block in BLOCK.findall(html))
    return {
        "html_bytes": len(body),
        "html_gzip_bytes": len(gzip.compress(body)),
        "chart_data_bytes": data,
    }


def _print(figures: dict[str, object]) -> None:
    print("\nBS page, real GraphSLAM Laser on Bicocca_2009-02-25b (Chromium, 1366 px):")
    for name in ("first_ever", "first_visit", "warm"):
        v = figures[name]
        print(
            f"  {name:11} TTFB {v['ttfb_ms']:7.0f} ms"
            f"  DOMContentLoaded {v['dom_content_loaded_ms']:6.0f}"
            f"  charts of the first screen {v['first_screen_charts_ms']:6.0f}  interactive"
            f" {v['interactive_ms']:6.0f} ms  load {v['load_ms']:6.0f} ms"
            f"  ({v['charts_in_first_screen']} chart(s) in the first screen)"
        )
        if "scrolled_chart_drawn_ms" in v:
            print(f"{'':13}a chart scrolled to drawn in {v['scrolled_chart_drawn_ms']:.0f} ms")
    w = figures["weight"]
    print(
        f"  HTML {w['html_bytes'] / 1000:.0f} KB ({w['html_gzip_bytes'] / 1000:.0f} KB gzipped),"
        f" of which chart data {w['chart_data_bytes'] / 1000:.0f} KB; {figures['charts']} charts;"
        f" plotly.js {figures['plotly']['decoded'] / 1000:.0f} KB"
        f" ({figures['plotly']['encoded'] / 1000:.0f} KB over the wire)"
    )


def test_the_graphslam_bs_page_is_light_and_draws_its_charts_when_scrolled_to(
    browser: Browser, live_server, settings, tmp_path, rawseeds, artifacts, capsys
):
    settings.MEDIA_ROOT = tmp_path / "media"
    submission = graphslam_scored(rawseeds, UserFactory())
    url = live_server.url + submission.get_absolute_url()
    # No worker ran: the first ever visit draws the charts (and stores them).
    ScoreCharts.objects.filter(score__submission=submission).delete()
    figures: dict[str, object] = {}

    for visit in ("first_ever", "first_visit"):
        context = browser.new_context(viewport=WIDE)  # a new browser: nothing cached
        page = context.new_page()
        figures[visit] = _visit(page, url)
        if visit == "first_ever":
            assert ScoreCharts.objects.filter(score__submission=submission).exists()
            context.close()
    page.screenshot(path=str(artifacts / "bs-page-graphslam-first-screen-1366.png"))
    # plotly.js arrives once the page is idle: by then, the first chart scrolled to is drawn.
    figures["first_visit"]["scrolled_chart_drawn_ms"] = _scroll_to_first_chart(page)
    figures["plotly"] = page.evaluate(PLOTLY_RESOURCE)[0]
    figures["warm"] = _visit(page, url)  # the same browser again: plotly.js from its cache
    figures["warm"]["scrolled_chart_drawn_ms"] = _scroll_to_first_chart(page)
    body = figures["warm"]["body"]
    for visit in ("first_ever", "first_visit", "warm"):
        figures[visit].pop("body")
    figures["weight"] = _weight(body)

    # Charts far below the first screen wait until they are scrolled to, then draw.
    total = page.locator(".plotly-graph-div").count()
    figures["charts"] = total
    waiting = page.evaluate(UNDRAWN)
    assert total >= 5 and len(waiting) >= 1 and figures["warm"]["charts_near_first_screen"] < total
    assert draw_charts(page) == []
    assert page.locator(".js-plotly-plot").count() == total

    assert figures["weight"]["html_bytes"] <= PAGE_GOAL_BYTES, figures["weight"]
    for viewport, name in ((WIDE, "1366"), (PHONE, "390")):
        page.set_viewport_size(viewport)
        if name == "390":
            page.evaluate("() => scrollTo(0, 0)")
            page.screenshot(path=str(artifacts / "bs-page-graphslam-first-screen-390.png"))
        assert draw_charts(page) == []
        page.screenshot(path=str(artifacts / f"bs-page-graphslam-{name}.png"), full_page=True)
        overflow = page.evaluate("() => document.documentElement.scrollWidth - innerWidth")
        assert overflow <= 0, f"the page is {overflow} px wider than the {name} px screen"

    # The score table has no chart: it loads no plotly.js.
    page.goto(live_server.url + reverse("scoring:table"))
    assert page.evaluate(PLOTLY_RESOURCE) == []
    context.close()

    with capsys.disabled():
        _print(figures)
    if os.environ.get(FIGURES_ENV):
        Path(os.environ[FIGURES_ENV]).write_text(json.dumps(figures, indent=2))
