"""Scoring on a real Celery worker process, with PostgreSQL and Redis: nothing lost, nothing
scored twice, and the same numbers as `python -m scoring`."""

from __future__ import annotations

import io
import json
import subprocess
import sys

import numpy as np
import pytest
from django.core.management import call_command
from django.utils import timezone

from catalog.models import BPInstance, Dataset
from groundtruth.models import GroundTruthKind
from groundtruth.services import ground_truth_amend, ground_truth_series_get_or_create
from scoring.models import Score, TableEntry
from scoring.tasks import score_submission
from submissions.models import Status, Submission
from submissions.services import Details, Upload, submission_create_complete
from tests.factories import UserFactory
from tests.uploads import tar_gz
from tests.workers import LEASE_S, ROOT, wait_for

pytestmark = pytest.mark.django_db(transaction=True, serialized_rollback=True)

BICOCCA = "Bicocca_2009-02-25b"
DOC = Upload("doc.md", b"# Synthetic test document\n\nEnough to replicate.\n")


def _rec(seconds: int) -> Upload:
    t = np.arange(1, seconds + 1, dtype=float)
    out = io.StringIO()
    np.savetxt(out, np.column_stack([t, 0.004 * t**1.2]), fmt="%.6f")
    return Upload("rec.txt", out.getvalue().encode())


def _submit(owner, dataset: str, trajectory: Upload, *, rec_seconds: int) -> Submission:
    instance = BPInstance.objects.get(bp__key="laser", dataset__key=dataset)
    details = Details(
        bp_instance=instance,
        title=f"Laser SLAM on {dataset}",
        authors=["A. Author"],
        corresponding_name="A. Author",
        corresponding_email="author@example.org",
        sensor_streams=["laser", "odometry"],
    )
    files = {
        "algorithm": DOC,
        "full_output": Upload("output.tar.gz", tar_gz()),
        "output_format": DOC,
        "trajectory": trajectory,
        "rt_explanation": DOC,
        "rec": _rec(rec_seconds),
    }
    return submission_create_complete(owner=owner, details=details, files=files)


def _cli(*args: str) -> dict:
    out = subprocess.run(
        [sys.executable, "-m", "scoring", *args],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=True,
    )
    return json.loads(out.stdout)


def _scored(submission: Submission, timeout: float = 90.0) -> Submission:
    def done():
        submission.refresh_from_db()
        return submission.status in (Status.SCORED, Status.FAILED)

    wait_for(done, timeout=timeout, what=f"BS {submission.pk} to be scored")
    return submission


def _heavy_dataset(dataset_key: str, tmp_path, hours: float = 1.0) -> Upload:
    """A one-hour poseGT at 50 Hz stored as the dataset's GT, and an estimate at 75 Hz.

    Big enough that scoring takes a noticeable time, so a test can kill the worker mid-way.
    """
    rng = np.random.default_rng(7)
    t0 = 1.2356e9
    gt_t = t0 + np.arange(int(3600 * hours * 50)) / 50.0
    est_t = t0 + 0.003 + np.arange(int(3600 * hours * 75)) / 75.0

    def path(t):
        s = (t - t0) / 90.0
        return np.column_stack([30 * np.cos(s), 15 * np.sin(2 * s), np.sin(s)])

    gt = io.StringIO()
    np.savetxt(gt, np.column_stack([gt_t, path(gt_t)]), fmt="%.6f", delimiter=", ")
    series = ground_truth_series_get_or_create(
        kind=GroundTruthKind.POSE, dataset=Dataset.objects.get(key=dataset_key), source="extended"
    )
    ground_truth_amend(
        series=series, content=gt.getvalue().encode(), file_name="gt.csv", author=None
    )
    est = io.StringIO()
    noisy = path(est_t) + rng.normal(0, 0.05, (len(est_t), 3))
    np.savetxt(est, np.column_stack([est_t, noisy]), fmt="%.6f", delimiter=", ")
    return Upload("estimate.csv", est.getvalue().encode())


def test_graphslam_laser_end_to_end_equals_python_m_scoring(rawseeds, start_worker):
    call_command("import_rawseeds", str(rawseeds / BICOCCA), stdout=io.StringIO())
    trajectory = (rawseeds / BICOCCA / "GraphSLAM Laser.csv").read_bytes()
    start_worker()
    submission = _submit(
        UserFactory(), BICOCCA, Upload("GraphSLAM Laser.csv", trajectory), rec_seconds=1755
    )
    assert _scored(submission).status == Status.SCORED, submission.failure
    scores = {(s.measure, s.gt_source): s for s in submission.scores.all()}
    assert set(scores) == {
        ("ate", "groundtruth"),
        ("ate", "extended"),
        ("rpe", "relations"),
        ("rec", ""),
    }
    est = str(rawseeds / BICOCCA / "GraphSLAM Laser.csv")
    for source, name in (("groundtruth", "GROUNDTRUTH.csv"), ("extended", "GT-extended.csv")):
        expected = _cli("ate", "--gt", str(rawseeds / BICOCCA / f"{BICOCCA}-{name}"), "--est", est)
        stored = scores[("ate", source)].summary
        assert stored["translation"] == pytest.approx(expected["translation"])
        assert stored["rotation"] == pytest.approx(expected["rotation"])
        assert stored["rt"] == pytest.approx(expected["rt"])
    assert scores[("ate", "groundtruth")].headline and not scores[("ate", "extended")].headline
    expected = _cli(
        "rpe", "--est", est, "--relations", str(rawseeds / BICOCCA / f"{BICOCCA}.relations")
    )
    assert scores[("rpe", "relations")].summary["translation"] == pytest.approx(
        expected["translation"]
    )
    versions = {v.series.source for v in scores[("ate", "groundtruth")].gt_versions.all()}
    assert versions == {"groundtruth"}


def test_killing_the_worker_while_it_scores_leaves_exactly_one_score_set(tmp_path, start_worker):
    trajectory = _heavy_dataset("Bicocca_2009-02-26a", tmp_path)
    worker = start_worker()
    submission = _submit(UserFactory(), "Bicocca_2009-02-26a", trajectory, rec_seconds=3600)

    def scoring():
        submission.refresh_from_db()
        return submission.status == Status.SCORING

    wait_for(scoring, timeout=60, what="the worker to start scoring")
    worker.kill()
    submission.refresh_from_db()
    assert submission.status == Status.SCORING and submission.attempts == 1
    killed_at = timezone.now()
    start_worker()
    assert _scored(submission, timeout=120).status == Status.SCORED, submission.failure
    recovery_s = (submission.scored_at - killed_at).total_seconds()
    assert submission.attempts == 2
    assert recovery_s >= LEASE_S - 1  # recovered by the sweep, after the lease ran out
    keys = list(
        Score.objects.filter(submission=submission).values_list(
            "measure", "gt_source", "gt_key", "engine_version"
        )
    )
    assert sorted(keys) == sorted(set(keys))
    assert {k[0] for k in keys} == {"ate", "rpe", "rec"}
    print(f"recovered {recovery_s:.1f} s after the kill")


def test_a_bs_stuck_in_scoring_is_swept_and_scored(rawseeds, start_worker):
    call_command("import_rawseeds", str(rawseeds / BICOCCA), stdout=io.StringIO())
    trajectory = (rawseeds / BICOCCA / "GraphSLAM Laser.csv").read_bytes()
    submission = _submit(UserFactory(), BICOCCA, Upload("t.csv", trajectory), rec_seconds=100)
    # As if a worker had claimed it and died, and the broker had lost the message.
    Submission.objects.filter(pk=submission.pk).update(
        status=Status.SCORING, attempts=1, lease_until=timezone.now()
    )
    start_worker()  # its start-up sweep, or the periodic one, finds it
    assert _scored(submission).status == Status.SCORED
    assert submission.attempts == 2
    assert submission.scores.filter(measure="ate").count() == 2


def test_a_poison_bs_ends_failed_after_three_attempts_with_a_message(
    tmp_path, start_worker, monkeypatch
):
    # Six hours: since issue #15's engine, two hours score inside the 1 s limit on this machine.
    trajectory = _heavy_dataset("Bicocca_2009-02-26b", tmp_path, hours=6.0)
    # Every attempt runs out of time: the worker gives the BS back, and the third is the last.
    # Time limits travel in the task message, from the sender's task options (bound from its
    # settings when the task is first used): the sending side gets the limit too.
    # Celery caches a task's send options on its first send: clear the cache too.
    monkeypatch.setattr(score_submission, "soft_time_limit", 1)
    monkeypatch.setattr(score_submission, "_exec_options", None)
    start_worker(CELERY_TASK_SOFT_TIME_LIMIT="1", CELERY_TASK_TIME_LIMIT="30")
    owner = UserFactory(email="poison@example.org")
    submission = _submit(owner, "Bicocca_2009-02-26b", trajectory, rec_seconds=10)
    assert _scored(submission, timeout=180).status == Status.FAILED
    assert submission.attempts == 3
    assert "after 3 attempts" in submission.failure
    # A measure that finished inside the limit keeps its score (a later attempt skips it: the
    # engine got fast enough for ATE on two hours to fit in 1 s), but the BS is not listed.
    assert not TableEntry.objects.filter(submission=submission).exists()
