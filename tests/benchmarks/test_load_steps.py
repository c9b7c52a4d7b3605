"""benchmarks/load.py's last line: the first user count at which some request type's p95
passed the limit, and the count before it whose every p95 stayed under."""

from __future__ import annotations

import sys
from pathlib import Path

BENCHMARKS = Path(__file__).resolve().parents[2] / "benchmarks"
sys.path.append(str(BENCHMARKS))  # after the project: its portal.py, scoring.py

from load import breaking_point  # noqa: E402
from load_report import RunSummary  # noqa: E402


def _run(users: int, p95: float, worst: str = "BS page") -> RunSummary:
    return RunSummary(users=users, errors=0, worst_type=worst, worst_p95_ms=p95)


def test_the_first_count_past_the_limit_is_named_with_the_one_before():
    runs = [_run(50, 120.0), _run(100, 310.0, "table grouped"), _run(150, 740.0, "API submit")]
    assert breaking_point(runs, 500.0) == (
        "p95 passes 500 ms at 150 users (API submit: 740 ms); at 100 users every p95 was "
        "under it (highest 310 ms, table grouped)"
    )


def test_no_count_past_the_limit_says_up_to_the_most_run():
    line = breaking_point([_run(100, 210.0), _run(300, 499.0)], 500.0)
    assert line.startswith("p95 under 500 ms on every request type up to 300 users")


def test_the_first_count_already_past_says_no_smaller_count_was_run():
    line = breaking_point([_run(100, 900.0)], 500.0)
    assert line.endswith("no smaller count was run")
