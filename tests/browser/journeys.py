"""What the browser journeys share: signing in through the log-in page, a screenshot of the
page at a laptop and a phone width (saved for a developer to look at), and the page's charts
drawn (static/js/charts.js draws a chart when it is scrolled near the viewport)."""

from __future__ import annotations

from pathlib import Path

from playwright.sync_api import Error as PlaywrightError
from playwright.sync_api import Page, expect

STEP_TIMEOUT_MS = 20_000  # one step of a journey on a loaded 2-core machine
SIZES = {"wide": (1366, 768), "phone": (390, 844)}


def log_in(page: Page, base_url: str, username: str, password: str = "password") -> None:
    """Sign in as a person does; "password" is UserFactory's."""
    page.goto(base_url + "/accounts/login/")
    page.fill("#id_username", username)
    page.fill("#id_password", password)
    page.get_by_role("button", name="Log in").click()
    expect(page.locator("header .who")).to_contain_text(username)


def screenshots(page: Page, folder: Path, name: str) -> None:
    """`name-wide.png` and `name-phone.png`, whole pages; the page is left at laptop width."""
    for size, (width, height) in SIZES.items():
        page.set_viewport_size({"width": width, "height": height})
        page.screenshot(path=str(folder / f"{name}-{size}.png"), full_page=True)
    page.set_viewport_size(dict(zip(("width", "height"), SIZES["wide"], strict=True)))


UNDRAWN = """() => [...document.querySelectorAll('.plotly-graph-div')]
    .filter(div => !div.querySelector('.main-svg')).map(div => div.id)"""


def draw_charts(page: Page, timeout_ms: int = STEP_TIMEOUT_MS) -> list[str]:
    """Scroll each chart of the page into view, wait until it is drawn, scroll back to the top;
    the ids of the charts that did not draw (none, when all is well)."""
    for chart in page.locator(".plotly-graph-div").all():
        try:
            chart.scroll_into_view_if_needed(timeout=timeout_ms)
            chart.locator(".main-svg").first.wait_for(state="attached", timeout=timeout_ms)
        except PlaywrightError:
            pass  # reported below, with every other chart that did not draw
    page.evaluate("window.scrollTo(0, 0)")
    return page.evaluate(UNDRAWN)
