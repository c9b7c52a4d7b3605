"""The BS page draws a score's plots once and keeps them (stored in the database,
scoring.drawn_charts, where a worker stores them too): a score, the BS's files and the GT
versions it names never change, so the kept plots are the ones it would draw again."""

from __future__ import annotations

import re

import pytest

from scoring.models import Score, ScoreCharts
from tests.submissions.test_page import (  # noqa: F401 - the BS page's module-wide fixtures
    laser,
    media_root,
    owner,
    page_media,
    queued,
    scored,
    seeded,
    world,
)

pytestmark = pytest.mark.django_db

CHART = re.compile(
    r'<div id="chart-[^"]+" class="plotly-graph-div" style="height:\d+px"></div>'
    r'<script type="application/json" data-plotly-for="[^"]+">.*?</script>',
    re.S,
)


def _charts(client, submission) -> tuple[list[str], str]:
    response = client.get(submission.get_absolute_url())
    assert response.status_code == 200
    html = response.content.decode()
    return CHART.findall(html), html


def test_the_plots_are_drawn_once_and_kept(client, scored):  # noqa: F811
    client.force_login(scored.owner)
    first, _ = _charts(client, scored)
    assert len(first) == 7  # every measure's plots (tests/submissions/test_page.py)
    # The stored arrays behind the plots made unreadable: a second look still shows the same
    # plots, so they were not drawn again...
    for score in Score.objects.filter(submission=scored).exclude(arrays=""):
        with score.arrays.storage.open(score.arrays.name, "wb") as stored:
            stored.write(b"not an npz archive")
    second, html = _charts(client, scored)
    assert second == first and "could not be drawn" not in html
    # ...and drawing them again now would fail: the test did reach what the page draws from.
    ScoreCharts.objects.all().delete()
    third, html = _charts(client, scored)
    assert third == [] and "the plots could not be drawn" in html
