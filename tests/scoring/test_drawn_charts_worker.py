"""A real Celery worker draws a BS's charts right after scoring it (scoring.tasks.draw_charts):
the page's first view draws nothing, it reads them."""

from __future__ import annotations

import pytest

from portal.demo import demo_benchmark_seed
from scoring.models import ScoreCharts
from submissions.models import Status
from tests.scoring.test_drawn_charts import UNDRAWABLE, arrays_removed, demo_laser_submitted, page
from tests.workers import wait_for

pytestmark = pytest.mark.django_db(transaction=True, serialized_rollback=True)


def test_the_worker_draws_the_charts_and_the_first_view_only_reads_them(client, start_worker):
    demo_benchmark_seed()
    start_worker()
    submission = demo_laser_submitted()
    stored = ScoreCharts.objects.filter(score__submission=submission)
    wait_for(lambda: stored.count() == 5, timeout=120, what="the worker to draw 5 scores' charts")
    submission.refresh_from_db()
    assert submission.status == Status.SCORED
    arrays_removed(submission)  # this process cannot draw them: the page must read them
    html = page(client, submission)
    assert UNDRAWABLE not in html
    assert html.count('class="plotly-graph-div"') == 7
    for charts in stored.values_list("charts", flat=True):
        for chart in charts:
            assert chart["html"] in html
    assert stored.count() == 5
