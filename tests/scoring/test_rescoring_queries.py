"""Re-scoring scales with workers (issue #15): a batch of re-scored BSs costs at most 10
queries each, for N BSs as for 3N, with the worker's ground-truth caches warm."""

from __future__ import annotations

import pytest
from django.db import connection
from django.test.utils import CaptureQueriesContext

from groundtruth.selectors import version_content
from portal.demo import demo_benchmark_seed, demo_solutions_seed
from portal.demo.copies import demo_solution_copies
from scoring import truth_cache
from scoring.models import RescoringStatus, Score, TableEntry
from scoring.rescoring import rescoring_run_entries
from submissions.models import Submission
from tests.factories import ground_truth_amend_and_rescore
from tests.scoring.test_rescoring import _associated, _corner_series, _moved

N = 3
OFFICE_LASER = "Demo laser SLAM on DemoOffice_2026-01-05a"
# The test's own transaction turns every transaction of the code into a savepoint: those
# statements are the test's, not the worker's (which runs in autocommit), so not counted.
_SAVEPOINTS = ("SAVEPOINT", "RELEASE SAVEPOINT", "ROLLBACK TO SAVEPOINT")


def _statements(entry_ids: list[int]) -> int:
    with CaptureQueriesContext(connection) as queries:
        ended = rescoring_run_entries(entry_ids=entry_ids)
    assert [e.pk for e in ended] == entry_ids
    return sum(not q["sql"].startswith(_SAVEPOINTS) for q in queries.captured_queries)


@pytest.mark.django_db
def test_a_batch_costs_at_most_10_queries_per_bs_for_n_and_3n_bss(
    settings, tmp_path, django_capture_on_commit_callbacks
):
    settings.MEDIA_ROOT = tmp_path / "media"
    truth_cache.clear()
    demo_benchmark_seed()
    demo_solutions_seed()
    copies = demo_solution_copies(title=OFFICE_LASER, count=1 + 4 * N)
    template = Submission.objects.get(pk=copies[0])
    series = _corner_series()
    current = series.versions.order_by("-number").first()
    corner = min(_associated(template))  # a corner it associates: its ME is computed again
    with django_capture_on_commit_callbacks(execute=False):
        amendment, rescoring = ground_truth_amend_and_rescore(
            series=series,
            content=_moved(version_content(current), corner, 1.0),
            file_name="moved.txt",
            author=None,
            justification="a corner moved",
        )
    entries = dict(rescoring.entries.values_list("submission_id", "pk"))
    ids = [entries[pk] for pk in copies]
    rescoring_run_entries(entry_ids=ids[:1])  # a worker's first batch fills its caches
    few = _statements(ids[1 : 1 + N])
    more = _statements(ids[1 + N :])
    print(f"{few / N:.2f} queries per BS for {N} BSs, {more / (3 * N):.2f} for {3 * N}")
    assert few <= 10 * N and more <= 10 * 3 * N
    assert more / (3 * N) <= few / N  # the batch's own reads are shared, nothing grows per BS
    assert set(rescoring.entries.filter(pk__in=ids).values_list("status", flat=True)) == {
        RescoringStatus.DONE
    }
    new_me = Score.objects.filter(
        submission_id__in=copies, measure="me", gt_versions=amendment.version
    )
    assert new_me.count() == len(copies)
    rows = TableEntry.objects.filter(pk__in=copies)
    assert not rows.filter(rescoring=True).exists()
    assert all(str(amendment.version) in row.gt_versions for row in rows)
    assert len({row.me_mean for row in rows}) == 1  # copies of one BS: the same new ME
    assert rows.first().me_mean == pytest.approx(new_me.first().summary["normalized"]["mean"])
