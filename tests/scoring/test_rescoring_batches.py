"""Re-scoring in batches on real workers: a worker killed in the middle of a batch loses
nothing and scores nothing twice (its running entry's lease runs out, the sweep sends the
rest again)."""

from __future__ import annotations

import pytest

from groundtruth.selectors import version_content
from portal.demo import demo_benchmark_seed, demo_solutions_seed
from portal.demo.copies import demo_solution_copies
from scoring.models import RescoringStatus, Score, TableEntry
from scoring.rescoring import rescoring_progress
from submissions.models import Submission
from tests.factories import ground_truth_amend_and_rescore
from tests.scoring.test_rescoring import _associated, _corner_series, _moved
from tests.workers import wait_for

OFFICE_LASER = "Demo laser SLAM on DemoOffice_2026-01-05a"


@pytest.mark.django_db(transaction=True, serialized_rollback=True)
def test_a_worker_killed_in_a_batch_leaves_every_bs_rescored_once(start_worker, shared_media):
    demo_benchmark_seed()
    demo_solutions_seed()
    copies = demo_solution_copies(title=OFFICE_LASER, count=40)
    series = _corner_series()
    current = series.versions.order_by("-number").first()
    corner = min(_associated(Submission.objects.get(pk=copies[0])))
    worker = start_worker()
    amendment, rescoring = ground_truth_amend_and_rescore(
        series=series,
        content=_moved(version_content(current), corner, 1.0),
        file_name="moved.txt",
        author=None,
        justification="a corner moved",
    )
    wait_for(
        lambda: rescoring.entries.filter(status=RescoringStatus.DONE).exists(),
        timeout=120,
        what="the first entry to be re-scored",
    )
    worker.kill()
    assert not rescoring_progress(rescoring)["finished"], "killed too late to show anything"
    start_worker()
    wait_for(
        lambda: rescoring_progress(rescoring)["finished"],
        timeout=240,
        what="the re-scoring to finish after the kill",
    )
    progress = rescoring_progress(rescoring)
    assert progress["failed"] == 0 and progress["done"] == rescoring.total
    for pk in copies:
        keys = list(
            Score.objects.filter(submission_id=pk).values_list(
                "measure", "gt_source", "gt_key", "engine_version"
            )
        )
        assert len(keys) == len(set(keys)), "a BS was scored twice against the same versions"
        assert Score.objects.filter(
            submission_id=pk, measure="me", gt_versions=amendment.version
        ).exists()
        row = TableEntry.objects.get(pk=pk)
        assert not row.rescoring and str(amendment.version) in row.gt_versions
