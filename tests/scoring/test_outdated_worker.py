"""`manage.py rescore --outdated` on a real worker: the BSs an older engine scored get new
scores from this engine, their old scores stay as history, their table rows are refreshed,
the others are untouched, and a second run enqueues nothing."""

from __future__ import annotations

import io

import pytest
from django.core.management import call_command

from portal.demo import demo_benchmark_seed, demo_solutions_seed
from scoring.engine import ENGINE_VERSION
from scoring.models import Rescoring, RescoringEntry, Score, TableEntry
from scoring.rescoring import rescoring_progress
from scoring.selectors import headline_scores
from scoring.table import table_entry_refresh
from submissions.models import Submission
from tests.workers import wait_for

OLD = "0.9.0"
SHIFT = 0.25  # metres: the "bug" of the old engine in the ATE of the first outdated BS


@pytest.mark.django_db(transaction=True, serialized_rollback=True)
def test_rescore_outdated_rescores_exactly_the_bss_an_older_engine_scored(start_worker):
    demo_benchmark_seed()
    demo_solutions_seed()
    bss = list(Submission.objects.order_by("pk"))
    outdated, current = bss[:3], bss[3:]
    true_ate = TableEntry.objects.get(pk=outdated[0].pk).ate_mean
    Score.objects.filter(submission__in=outdated).update(engine_version=OLD)
    for score in Score.objects.filter(submission=outdated[0], measure="ate"):
        score.summary["translation"]["mean"] += SHIFT
        score.save(update_fields=["summary"])
    table_entry_refresh(submission=outdated[0])
    assert TableEntry.objects.get(pk=outdated[0].pk).ate_mean == pytest.approx(true_ate + SHIFT)
    before = {bs.pk: set(bs.scores.values_list("pk", flat=True)) for bs in bss}
    refreshed_at = {e.pk: e.updated_at for e in TableEntry.objects.all()}
    start_worker()

    out = io.StringIO()
    call_command("rescore", "--outdated", stdout=out)
    assert out.getvalue().startswith(f"Re-scoring 3 BSs with engine {ENGINE_VERSION}"), out
    rescoring = Rescoring.objects.get()
    wait_for(lambda: rescoring_progress(rescoring)["finished"], timeout=120, what="the re-scoring")
    assert rescoring_progress(rescoring)["failed"] == 0

    for bs in outdated:
        scores = set(bs.scores.values_list("pk", flat=True))
        assert before[bs.pk] < scores  # the old ones kept as history
        new = Score.objects.filter(pk__in=scores - before[bs.pk])
        assert set(new.values_list("engine_version", flat=True)) == {ENGINE_VERSION}
        assert new.count() == len(before[bs.pk])  # every old score has its successor
        assert {s.engine_version for s in headline_scores(bs).values()} == {ENGINE_VERSION}
        assert set(
            Score.objects.filter(pk__in=before[bs.pk]).values_list("engine_version", flat=True)
        ) == {OLD}
        row = TableEntry.objects.get(pk=bs.pk)
        assert row.updated_at > refreshed_at[bs.pk] and not row.rescoring
    assert TableEntry.objects.get(pk=outdated[0].pk).ate_mean == pytest.approx(true_ate, abs=1e-12)
    entry = rescoring.entries.get(submission=outdated[0])
    assert entry.before["ate_mean"] - entry.after["ate_mean"] == pytest.approx(SHIFT, abs=1e-12)
    for bs in current:
        assert set(bs.scores.values_list("pk", flat=True)) == before[bs.pk]
        assert TableEntry.objects.get(pk=bs.pk).updated_at == refreshed_at[bs.pk]

    out = io.StringIO()
    call_command("rescore", "--outdated", stdout=out)
    assert "No BS is scored by an engine older than" in out.getvalue()
    assert Rescoring.objects.count() == 1 and RescoringEntry.objects.count() == 3
