"""The BS page of the real GraphSLAM BS on Bicocca_2009-02-25b, beside issue 15's goals.

Prints the plotly.js bundles' weights (the Python package's full plotly.min.js, served
before, and the vendored partial bundle the pages load now), then runs the browser test
`tests/browser/test_bs_page_speed_in_browser.py` (real Chromium against a live server on its
own test database: the BS submitted, scored and published as a researcher does) and prints its
figures beside the goals: interactive within 1 s warm and 2 s on a first visit, HTML plus
chart data within 250 KB.

Figures only: nothing here passes or fails (the test asserts the page's weight and that every
chart draws, never a time). Run it with `.venv/bin/python benchmarks/bs_page.py`; the test's
database and Redis come from TEST_DATABASE_URL and TEST_CELERY_BROKER_URL as for pytest.
Timings depend on what else the machine runs: say so beside them.
"""

from __future__ import annotations

import gzip
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import plotly

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from scoring.charts import PLOTLY_BUNDLE  # noqa: E402

TEST = "tests/browser/test_bs_page_speed_in_browser.py"
GOALS = {"warm": 1_000.0, "first_visit": 2_000.0}
PAGE_GOAL_KB = 250.0


def _bundle_row(name: str, path: Path) -> str:
    raw = path.read_bytes()
    return f"  {name:44} {len(raw) / 1e3:8.0f} KB  {len(gzip.compress(raw, 9)) / 1e3:6.0f} KB"


def _print_bundles() -> None:
    print("plotly.js bundles                               minified  gzip -9")
    full = Path(plotly.__file__).parent / "package_data" / "plotly.min.js"
    print(_bundle_row("every trace (Python plotly's, before)", full))
    print(_bundle_row("scatter, bar, box (vendored, loaded now)", ROOT / "static" / PLOTLY_BUNDLE))


def _run_test(out: Path) -> dict:
    env = {**os.environ, "BS_PAGE_FIGURES": str(out)}
    command = [sys.executable, "-m", "pytest", TEST, "-q", "-p", "no:randomly", "-x"]
    done = subprocess.run(command, cwd=ROOT, env=env, capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"{TEST} failed:\n{done.stdout[-4000:]}\n{done.stderr[-2000:]}")
    return json.loads(out.read_text())


def _print_figures(figures: dict) -> None:
    print("\nBS page in Chromium at 1366 px (ms from the navigation's start)")
    print("  visit        TTFB  DOMContentLoaded  interactive  goal    scrolled chart drawn")
    for visit in ("first_ever", "first_visit", "warm"):
        v = figures[visit]
        goal = f"<= {GOALS[visit]:.0f}" if visit in GOALS else "—"
        scrolled = v.get("scrolled_chart_drawn_ms")
        print(
            f"  {visit:11} {v['ttfb_ms']:6.0f} {v['dom_content_loaded_ms']:17.0f}"
            f" {v['interactive_ms']:12.0f}  {goal:7} {scrolled or 0:10.0f}"
        )
    w = figures["weight"]
    print(
        f"\n  HTML plus chart data {w['html_bytes'] / 1e3:.0f} KB (goal <= {PAGE_GOAL_KB:.0f} KB),"
        f" {w['html_gzip_bytes'] / 1e3:.0f} KB gzipped; chart data"
        f" {w['chart_data_bytes'] / 1e3:.0f} KB in {figures['charts']} charts"
    )
    p = figures["plotly"]
    print(f"  plotly.js {p['decoded'] / 1e3:.0f} KB, {p['encoded'] / 1e3:.0f} KB over the wire")
    first = figures["warm"].get("charts_in_first_screen", 0)
    print("  first_ever: no charts stored, the page draws them (then stores them): what a")
    print("  view meets when no worker drew them; first_visit: a new browser, the charts")
    print("  stored, as a worker stores them right after scoring; warm: the same browser")
    print("  again. Interactive: the later of DOMContentLoaded's end and the charts near the")
    print(f"  first screen drawn ({first} chart(s) show in the first 1366 x 768 screen).")


def main() -> None:
    _print_bundles()
    with tempfile.TemporaryDirectory() as folder:
        _print_figures(_run_test(Path(folder) / "figures.json"))


if __name__ == "__main__":
    main()
