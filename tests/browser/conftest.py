"""Browser tests: Playwright driving Debian's Chromium (/usr/bin/chromium), never a downloaded
browser (see /work/shared/STACK.md). Screenshots are kept in `<repo>/test-artifacts/`.

Playwright's sync API keeps an asyncio loop running in the main thread from its start until the
end of the session. Django sees that loop in two ways, and both are handled here, for the rest
of the session (the loop outlives these tests):

- it refuses ORM calls while a loop runs in the thread (SynchronousOnlyOperation): the test's
  own calls, and pytest-django's flush and serialized rollback. DJANGO_ALLOW_ASYNC_UNSAFE=true
  lets them through; the code is synchronous, the loop only drives the browser.
- its connections live in an asgiref Local, thread-local while no loop runs and context-local
  once one does: after Playwright starts, the main thread would get new connection objects
  without the catalog pytest-django serialized at set-up (`_test_serialized_contents`), and
  every later `serialized_rollback` test (here and in the rest of the suite) would start from
  an empty database. The main thread's connection objects are put back in place instead.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from pathlib import Path

import pytest

CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
ARTIFACTS = Path(__file__).resolve().parents[2] / "test-artifacts"  # <repo>/test-artifacts
# Where the sweep of every page (test_every_page.py) saves its screenshots.
SCREENSHOTS_ENV = "PORTAL_SCREENSHOTS"
_screenshots_used: list[Path] = []


def screenshots_folder() -> Path:
    """`$PORTAL_SCREENSHOTS`, or `test-artifacts/pages/`: made, and printed at the end of the
    run so that a developer can look at the pages."""
    folder = Path(os.environ.get(SCREENSHOTS_ENV) or ARTIFACTS / "pages").resolve()
    folder.mkdir(parents=True, exist_ok=True)
    if folder not in _screenshots_used:
        _screenshots_used.append(folder)
    return folder


def pytest_terminal_summary(terminalreporter) -> None:
    for folder in _screenshots_used:
        count = len(list(folder.glob("*.png")))
        terminalreporter.write_sep("-", "screenshots of the pages")
        terminalreporter.write_line(f"{count} screenshots in {folder}")


@pytest.fixture(scope="session")
def browser_type_launch_args(browser_type_launch_args: dict) -> dict:
    """pytest-playwright's launch arguments, with Debian's Chromium (`--browser-channel` does
    not work with it)."""
    if not Path(CHROMIUM).exists():
        pytest.fail(f"Debian's chromium is missing: {CHROMIUM} (apt-get install chromium)")
    return {**browser_type_launch_args, "executable_path": CHROMIUM, "args": CHROMIUM_ARGS}


@pytest.fixture(scope="session")
def _django_before_playwright() -> Iterator[dict[str, object]]:
    """Set up before Playwright's loop starts, torn down after it stopped: allows the ORM
    beside the loop, and keeps the main thread's (loop-free) connection objects."""
    from django.db import connections

    before = os.environ.get("DJANGO_ALLOW_ASYNC_UNSAFE")
    os.environ["DJANGO_ALLOW_ASYNC_UNSAFE"] = "true"
    yield {alias: connections[alias] for alias in connections}
    if before is None:
        os.environ.pop("DJANGO_ALLOW_ASYNC_UNSAFE", None)
    else:
        os.environ["DJANGO_ALLOW_ASYNC_UNSAFE"] = before


@pytest.fixture(scope="session")
def playwright(_django_before_playwright: dict[str, object], playwright):
    """pytest-playwright's `playwright`, with the main thread's Django connections kept."""
    from django.db import connections

    for alias, connection in _django_before_playwright.items():
        connections[alias] = connection
    return playwright


@pytest.fixture(scope="session")
def artifacts() -> Path:
    """Where the browser tests keep what a person should look at (in .gitignore)."""
    ARTIFACTS.mkdir(exist_ok=True)
    return ARTIFACTS
