"""The pages under their Content-Security-Policy, in real headless Chromium.

A curator logs in through the log-in form and opens the score table (and applies its form,
whose empty-field dropping is a static script now), the comparison page, a demo BS's page with
its plots, the submission form, the helpers page (deriving corners, which draws a plot), the
re-scoring page (htmx), the API's Swagger UI and the admin's index. Every page must report no
violation of the policy (the `securitypolicyviolation` events and the console's CSP errors),
and every plotly figure on it must be drawn (an SVG in each chart div): a figure blocked by
the policy would leave an empty div.
"""

from __future__ import annotations

import pytest
from django.urls import reverse
from playwright.sync_api import Page, expect

from groundtruth.models import GroundTruthSeries
from portal.demo import demo_benchmark_seed, demo_solutions_seed
from submissions.models import Status, Submission
from tests.factories import CuratorFactory

pytestmark = pytest.mark.django_db(transaction=True, serialized_rollback=True)

STEP_TIMEOUT_MS = 15_000
ROOM = b"# x1 y1 x2 y2\n0.1 0 3.9 0\n4 0.1 4 2.9\n3.9 3 0.1 3\n0 2.9 0 0.1\n"
LISTEN = """
window.__cspViolations = [];
document.addEventListener("securitypolicyviolation", (e) => {
  window.__cspViolations.push(`${e.violatedDirective} blocked ${e.blockedURI || "inline"} `
    + `at ${e.sourceFile || document.location.pathname}:${e.lineNumber}`);
});
"""


def _violations(page: Page, console: list[str]) -> list[str]:
    found = page.evaluate("window.__cspViolations || []")
    return found + [text for text in console if "Content Security Policy" in text]


def _visit(page: Page, url: str, console: list[str]) -> None:
    console.clear()
    response = page.goto(url)
    assert response is not None and response.status == 200, url
    assert "Content-Security-Policy" in {k.title(): v for k, v in response.headers.items()}
    page.wait_for_load_state("load")


def _plots_drawn(page: Page) -> int:
    """The number of figures on the page, after checking that each one was drawn."""
    blocks = page.locator("script[data-plotly-for]")
    count = blocks.count()
    for index in range(count):
        div_id = blocks.nth(index).get_attribute("data-plotly-for")
        page.locator(f"[id='{div_id}']").scroll_into_view_if_needed()  # drawn when in view
        expect(page.locator(f"[id='{div_id}'] svg.main-svg").first).to_be_visible()
    return count


def test_every_page_works_under_the_content_security_policy(
    page: Page, live_server, settings, tmp_path
):
    page.set_default_timeout(STEP_TIMEOUT_MS)
    settings.MEDIA_ROOT = tmp_path / "media"
    demo_benchmark_seed()
    demo_solutions_seed()
    CuratorFactory(username="csp-curator")
    scored = Submission.objects.filter(status=Status.SCORED).order_by("pk")
    bs = scored.first()
    same_instance = list(scored.filter(bp_instance=bs.bp_instance).values_list("pk", flat=True))
    series = GroundTruthSeries.objects.order_by("pk").first()
    console: list[str] = []
    page.on("console", lambda message: console.append(message.text))
    page.add_init_script(LISTEN)
    base = live_server.url

    _visit(page, base + reverse("login"), console)
    page.fill("#id_username", "csp-curator")
    page.fill("#id_password", "password")
    page.get_by_role("button", name="Log in").click()
    expect(page.locator("header .who")).to_contain_text("csp-curator")
    assert _violations(page, console) == []

    _visit(page, base + reverse("scoring:table"), console)
    before = page.url
    page.get_by_role("button", name="Apply").click()
    page.wait_for_url(lambda url: url != before)
    assert "=&" not in page.url and not page.url.endswith("=")  # empty fields were dropped
    assert _violations(page, console) == []

    drawn = {}
    pages = {
        "bs": reverse("submissions:detail", args=[bs.pk]),
        "compare": reverse(
            "scoring:compare", args=[bs.bp_instance.bp.key, bs.bp_instance.dataset.key]
        )
        + "?"
        + "&".join(f"bs={pk}" for pk in same_instance),
        "form": reverse("submissions:new"),
        "series": reverse("groundtruth:series", args=[series.pk]),
        "docs": reverse("api:docs"),
        "admin": reverse("admin:index"),
    }
    for name, url in pages.items():
        _visit(page, base + url, console)
        drawn[name] = _plots_drawn(page)
        if name == "docs":
            expect(page.locator(".swagger-ui .info .title")).to_contain_text("RAWSEEDS")
        assert _violations(page, console) == [], (name, _violations(page, console))

    _visit(page, base + reverse("submissions:helpers"), console)
    page.set_input_files(
        "input[name='corners-segments']",
        files=[{"name": "room.txt", "mimeType": "text/plain", "buffer": ROOM}],
    )
    page.get_by_role("button", name="Derive the corners").click()
    expect(page.locator("#helper-segments")).to_be_attached()
    drawn["helpers"] = _plots_drawn(page)
    assert _violations(page, console) == []

    assert drawn["bs"] >= 5 and drawn["compare"] == 2 and drawn["helpers"] == 1, drawn
