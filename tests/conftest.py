"""Fixtures shared by the whole suite.

Nothing here imports Django: the engine's tests run without it (`pytest tests/engine -p
no:django`). The fixtures that need Django (tests/django_fixtures.py) are added only when
pytest-django is loaded.
"""

import os
from pathlib import Path

import pytest

# The real RAWSEEDS files live beside the repository (../shared/data/rawseeds), never in it;
# RAWSEEDS_DATA names another folder (a clone that is not beside them, e.g. a git worktree).
RAWSEEDS = Path(
    os.environ.get("RAWSEEDS_DATA")
    or Path(__file__).resolve().parents[2] / "shared" / "data" / "rawseeds"
)


@pytest.fixture(scope="session")
def rawseeds() -> Path:
    if not RAWSEEDS.is_dir():
        pytest.fail(f"the RAWSEEDS sample data is missing: {RAWSEEDS}")
    return RAWSEEDS


def pytest_configure(config: pytest.Config) -> None:
    if config.pluginmanager.has_plugin("django"):
        config.pluginmanager.import_plugin("tests.django_fixtures")


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """A transactional test must restore the migrations' rows (the role groups, the catalog):
    its flush empties them, and the post_migrate handler that re-creates the curators group
    would then clash with the next test's restore. Refused at collection, not found later as
    errors in whichever tests happen to run after it."""
    careless = []
    for item in items:
        marker = item.get_closest_marker("django_db")
        if (
            marker
            and marker.kwargs.get("transaction")
            and not marker.kwargs.get("serialized_rollback")
        ):
            careless.append(item.nodeid)
    if careless:
        raise pytest.UsageError(
            "transactional tests without serialized_rollback=True: " + ", ".join(careless)
        )
    # Playwright runs every test that asks for one of its fixtures (`page`, `browser`, ...)
    # among the browser tests, after their flush: a test outside tests/browser that does so by
    # a chance name (a parameter called `page`) finds the catalog empty, and so do the tests
    # after it. Refused here, where the name is found, not as errors far away.
    astray = [
        item.nodeid
        for item in items
        if "browser_name" in getattr(getattr(item, "callspec", None), "params", {})
        and not item.nodeid.startswith("tests/browser/")
    ]
    if astray:
        raise pytest.UsageError(
            "tests outside tests/browser ask for a Playwright fixture: " + ", ".join(astray)
        )
