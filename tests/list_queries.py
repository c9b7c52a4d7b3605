"""No N+1 on a list: a page or endpoint answers N objects and 3N objects in the same number of
queries, and under a cap. Each app's tests/<app>/test_list_queries.py uses it."""

from __future__ import annotations

import re
from collections.abc import Callable

from django.core.cache import cache
from django.db import connection
from django.test.utils import CaptureQueriesContext

# Few enough that 3N fit on the first page of every paginated list (20 rows and more).
N = 3


def assert_flat_queries(
    fetch: Callable[[], object],
    seed: Callable[[int], object],
    *,
    cap: int,
    listed: Callable[[object], int],
    assert_max_num_queries,
) -> None:
    """`seed(count)` adds `count` objects to the list that `fetch()` answers (status 200);
    `listed(answer)` counts the rows it shows. The queries for N and for 3N more rows must be
    the same, and at most `cap` (`assert_max_num_queries`: pytest-django's fixture)."""
    fetch()  # a first request warms what a process keeps (content types, the session)
    seed(N)
    cache.clear()  # the anonymous table's cache and the rate counters: every query counts
    with CaptureQueriesContext(connection) as few:
        answer = fetch()
    assert answer.status_code == 200, answer.content[:500]
    shown = listed(answer)
    seed(2 * N)
    cache.clear()
    with assert_max_num_queries(cap) as more:
        again = fetch()
    assert again.status_code == 200, again.content[:500]
    assert listed(again) - shown == 2 * N, "the new rows are not all on the page"
    assert len(more) == len(few), (
        f"{len(few)} queries for {shown} rows, {len(more)} for {listed(again)}: N+1"
    )


def json_rows(answer) -> int:
    """The rows of an API list: a page's `results`, or the list itself."""
    body = answer.json()
    return len(body["results"]) if isinstance(body, dict) else len(body)


def html_count(pattern: str) -> Callable[[object], int]:
    """The rows of a page: the distinct matches of `pattern` (a regular expression; each row
    names its object once or more, e.g. a key in a link and in a title)."""
    return lambda answer: len(set(re.findall(pattern, answer.content.decode())))
