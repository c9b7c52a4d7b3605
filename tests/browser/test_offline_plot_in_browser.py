"""The HTML of `rawseeds-score … --plot` and of `compare --plot`, opened from disk in Chromium
with every request but file:// refused: each chart is drawn, with no console error."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from playwright.sync_api import Browser, expect

from scoring.engine.cli import main

BICOCCA = "Bicocca_2009-02-25b"
WIDTHS = (1366, 390)
# The page holds plotly.js (4.8 MB): Chromium parses it in a second on an idle machine, and in
# 20 s when the machine's two cores are shared by a few test runs.
LOAD_TIMEOUT_MS = 120_000


def _open_offline(browser: Browser, page_file: Path, width: int):
    """A page opened at `width` px with the network cut off; the requests it tried and the
    errors it logged."""
    context = browser.new_context(viewport={"width": width, "height": 900})
    tried: list[str] = []
    errors: list[str] = []

    def refuse(route) -> None:
        tried.append(route.request.url)
        route.abort()

    # Every request but the page's own file:// one (which a route would hold up) is refused.
    context.route(re.compile(r"^(?!file:)"), refuse)
    page = context.new_page()
    page.on("console", lambda message: message.type == "error" and errors.append(message.text))
    page.on("pageerror", lambda error: errors.append(str(error)))
    page.goto(page_file.as_uri(), timeout=LOAD_TIMEOUT_MS)
    return context, page, tried, errors


def _charts_drawn(page, ids: list[str]) -> None:
    for div in ids:
        expect(page.locator(f"#{div} svg.main-svg").first).to_be_visible(timeout=LOAD_TIMEOUT_MS)
        assert page.evaluate(f"document.getElementById('{div}').data.length") >= 1


@pytest.fixture
def scored(rawseeds, tmp_path):
    gt = rawseeds / BICOCCA / f"{BICOCCA}-GT-extended.csv"
    est = rawseeds / BICOCCA / "GraphSLAM Laser.csv"
    plot, saved = tmp_path / "graphslam.html", tmp_path / "graphslam.zip"
    argv = ["ate", "--gt", str(gt), "--est", str(est), "--plot", str(plot)]
    assert main([*argv, "--save-results", str(saved)]) == 0
    other = tmp_path / "graphslam-vs-groundtruth.zip"
    gt_laser = rawseeds / BICOCCA / f"{BICOCCA}-GROUNDTRUTH.csv"
    argv = ["ate", "--gt", str(gt_laser), "--est", str(est), "--save-results", str(other)]
    assert main(argv) == 0
    return plot, [saved, other]


def test_the_plot_and_the_comparison_draw_offline(browser, scored, tmp_path, artifacts, capsys):
    plot, saved = scored
    compared = tmp_path / "compare.html"
    assert main(["compare", *map(str, saved), "--plot", str(compared)]) == 0
    capsys.readouterr()
    pages = {
        plot: ["chart-1-trajectory", "chart-2-ate-errors"],
        compared: ["chart-1-trajectories", "chart-2-ate-errors"],
    }
    for page_file, ids in pages.items():
        context, page, tried, errors = _open_offline(browser, page_file, WIDTHS[0])
        try:
            _charts_drawn(page, ids)
            expect(page.locator("h1")).to_contain_text("rawseeds-score")
            for width in WIDTHS:  # one load (they are slow), then narrower: charts follow
                page.set_viewport_size({"width": width, "height": 900})
                _charts_drawn(page, ids)
                page.wait_for_function(
                    f"document.documentElement.scrollWidth <= {width}", timeout=20_000
                )
                shot = artifacts / f"offline-{page_file.stem}-{width}.png"
                page.screenshot(path=str(shot), full_page=True)
            assert tried == [] and errors == []
        finally:
            context.close()
