"""A BS whose features have token ids (`door_101`), on its page in Chromium: scored, its map
drawn with the ids as written in the hover text, at a desktop and a phone width (screenshots
`test-artifacts/bs-token-ids-*.png`)."""

from __future__ import annotations

import json

import pytest
from django.test import Client
from playwright.sync_api import Page, expect

from portal.demo import demo_benchmark_seed, demo_solutions
from submissions.models import Status
from tests.api.conftest import OFFICE, submitted, with_token_ids
from tests.browser.journeys import draw_charts
from tests.factories import UserFactory

pytestmark = pytest.mark.django_db(transaction=True, serialized_rollback=True)

VIEWPORTS = {"desktop": (1366, 768), "phone": (390, 844)}


def test_the_page_of_a_bs_with_token_ids(live_server, page: Page, artifacts):
    demo_benchmark_seed()
    owner = UserFactory()
    solution = with_token_ids(demo_solutions(dataset_key=OFFICE)[1])
    submission = submitted(owner, solution, title="Doors")
    client = Client()
    client.force_login(owner)
    page.context.add_cookies(
        [{"name": "sessionid", "value": client.cookies["sessionid"].value, "url": live_server.url}]
    )
    errors: list[str] = []

    def console(message) -> None:
        if message.type == "error":
            errors.append(message.text)

    page.on("console", console)
    for name, (width, height) in VIEWPORTS.items():
        page.set_viewport_size({"width": width, "height": height})
        page.goto(live_server.url + submission.get_absolute_url())
        expect(page.locator("#bs-status .state")).to_have_text(Status.SCORED.label)
        assert draw_charts(page) == []  # charts.js draws each once scrolled into view
        texts = page.evaluate(
            """() => [...document.querySelectorAll('div.chart .js-plotly-plot')]
                 .flatMap(div => div.data || []).map(trace => trace.text || [])"""
        )
        shown = {str(t) for trace in texts for t in (trace if isinstance(trace, list) else [])}
        assert any(t.startswith("door_") for t in shown), json.dumps(texts)[:400]
        page.screenshot(path=str(artifacts / f"bs-token-ids-{name}.png"), full_page=True)
    # Hovering a feature of the map shows its id as written.
    hovered = page.evaluate(
        """() => {
            const div = [...document.querySelectorAll('div.chart .js-plotly-plot')].find(
                d => (d.data || []).some(t => (t.text || [])[0]?.startsWith?.('door_')));
            const curve = div.data.findIndex(t => (t.text || [])[0]?.startsWith?.('door_'));
            div.scrollIntoView();
            Plotly.Fx.hover(div, [{curveNumber: curve, pointNumber: 0}]);
            return div.id;
        }"""
    )
    label = page.locator(f"#{hovered} .hoverlayer")
    expect(label).to_contain_text("feature door_")
    page.locator(f"#{hovered}").screenshot(path=str(artifacts / "bs-token-ids-map-hover.png"))
    assert errors == []
