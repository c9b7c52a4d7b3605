"""Uploads and ground truth in an S3-compatible object store (issue #16, "Object storage and
many worker hosts"): a worker with an empty MEDIA_ROOT of its own scores a BS submitted
through the API, downloads stream from the store, a GT amendment re-scores from it, and the
numbers are those of the same BS scored on the local filesystem.

The store is moto's S3 server on loopback (tests/object_store.py), the worker a real Celery
process given the environment a deployment sets (STORAGE_BACKEND=s3 and the S3_* variables).
"""

from __future__ import annotations

import numpy as np
import pytest
from botocore.response import StreamingBody

from catalog.models import Location
from groundtruth.models import GroundTruthKind, GroundTruthSeries
from groundtruth.selectors import version_content
from portal.demo import demo_benchmark_seed, demo_solutions
from portal.stored import stored_stream
from scoring.engine import readers
from scoring.engine.data import Landmarks
from scoring.engine.maps import corners_text
from scoring.models import Score
from scoring.rescoring import rescoring_progress
from submissions.models import Status, Submission
from tests.api.conftest import client_for, details_json, multipart, submitted
from tests.factories import UserFactory, ground_truth_amend_and_rescore
from tests.workers import wait_for

OFFICE = "DemoOffice_2026-01-05a"
SOLUTIONS = "/api/v1/solutions/"


def _files_under(folder) -> list:
    return [path for path in folder.rglob("*") if path.is_file()] if folder.exists() else []


def _headline(submission: Submission, measure: str) -> Score:
    return submission.scores.filter(measure=measure, headline=True).latest("created_at")


def _mean(score: Score) -> float:
    block = "normalized" if score.measure == "me" else "translation"
    return score.summary[block]["mean"]


def _moved_first_corner(content: bytes, dx: float) -> bytes:
    corners = readers.read_landmarks(content, name="corners")
    xy = np.array(corners.xy)
    xy[0, 0] += dx
    return corners_text(Landmarks(ids=corners.ids, xy=xy)).encode()


@pytest.mark.django_db(transaction=True, serialized_rollback=True)
def test_a_worker_with_no_local_files_scores_serves_and_rescores_from_the_object_store(
    object_store, shared_media, start_worker, tmp_path
):
    demo_benchmark_seed()  # its ground-truth files go to the bucket
    worker_media = tmp_path / "worker-media"
    worker_media.mkdir()
    worker_env = {"TEST_MEDIA_ROOT": str(worker_media), **object_store.env()}
    worker = start_worker(**worker_env)
    laser = demo_solutions(dataset_key=OFFICE)[1]
    owner = UserFactory()
    client = client_for(owner)
    response = client.post(SOLUTIONS, multipart(laser, details_json(laser)), format="multipart")
    assert response.status_code == 201, response.json()
    submission = Submission.objects.get(pk=response.json()["id"])
    wait_for(
        lambda: Submission.objects.get(pk=submission.pk).status == Status.SCORED,
        timeout=120,
        what="the worker to score the BS",
    )
    # Nothing on either host's disk: every upload, GT file and score array is in the bucket.
    assert _files_under(worker_media) == [] and _files_under(shared_media) == []
    keys = object_store.keys()
    assert any(key.startswith(f"submissions/{submission.pk}/trajectory-") for key in keys)
    assert sum(key.startswith("scores/") for key in keys) >= 2, keys

    # A download is the object's body as it arrives, not a copy made first.
    record = submission.files.get(item="trajectory")
    body = stored_stream(record.file)
    assert isinstance(body, StreamingBody)  # read as it arrives, no copy made first
    body.close()
    download = client.get(f"{SOLUTIONS}{submission.pk}/files/trajectory/")
    assert download.status_code == 200
    assert int(download["Content-Length"]) == len(laser.trajectory)
    assert b"".join(download.streaming_content) == laser.trajectory

    # The web process scoring the same files in-process (also from the bucket) agrees. The
    # worker is stopped meanwhile: it would claim the twin's task as soon as it is committed
    # and leave it "scoring" to the in-process call (a race the faster engine made common).
    worker.stop()
    twin = submitted(owner, laser, title="the same files, scored in-process")
    start_worker(**worker_env)  # for the re-scoring below (the twin's task is then a no-op)
    submission.refresh_from_db()
    for measure in ("ate", "me"):
        worker_mean = _mean(_headline(submission, measure))
        assert worker_mean == pytest.approx(_mean(_headline(twin, measure)), abs=1e-12)
        assert np.isfinite(worker_mean)

    # An amendment of the corner list re-scores from the store on the worker.
    series = GroundTruthSeries.objects.get(
        kind=GroundTruthKind.CORNERS, location=Location.objects.get(key="demo-office")
    )
    v1 = series.versions.get(number=1)
    amendment, rescoring = ground_truth_amend_and_rescore(
        series=series,
        content=_moved_first_corner(version_content(v1), 1.0),
        file_name="office-v2.txt",
        author=None,
        justification="the first corner is 1 m further east on the as-built drawing",
    )
    wait_for(lambda: rescoring_progress(rescoring)["finished"], timeout=120, what="the re-scoring")
    assert rescoring_progress(rescoring)["failed"] == 0
    assert Score.objects.filter(
        submission=submission, measure="me", gt_versions=amendment.version
    ).exists()
    assert _files_under(worker_media) == [] and _files_under(shared_media) == []
