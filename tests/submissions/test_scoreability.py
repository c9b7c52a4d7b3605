"""What can never be scored is refused before submit (submissions/scoreability.py): on the
review page, by submit itself, and by the API with the same words; REC in the dataset's Unix
time is accepted, converted on the worker and said so on the BS page.

The real `GraphSLAM Laser.csv` of Bicocca_2009-02-25b against its real poseGTs (GROUNDTRUTH
and GT-extended), and the same trajectory with its timestamps counted from 0.
"""

from __future__ import annotations

import html
import importlib
import json
import re

import pytest
from django.apps import apps
from django.core.files.uploadedfile import SimpleUploadedFile
from django.urls import reverse
from rest_framework.test import APIClient

from catalog.models import BPInstance, Dataset
from groundtruth.models import GroundTruthVersion
from groundtruth.selectors import dataset_time_span
from scoring.engine.errors import FormatError
from scoring.models import Score
from scoring.services import submission_score
from submissions.models import Item, Status, Submission
from submissions.scoreability import instance_ground_truth_notes, instance_problems
from submissions.services import (
    SubmissionError,
    Upload,
    submission_file_attach,
    submission_submit,
)
from tests.bicocca import BICOCCA, T0, T1, counted_from_zero, laser_draft, store_pose_ground_truth
from tests.factories import UserFactory
from tests.uploads import tar_gz

pytestmark = pytest.mark.django_db

DOC = b"# A document\n\nEnough to replicate the BS.\n"
RELATIVE_MESSAGE = (
    "graphslam-from-zero.csv: its timestamps span 0.000000 … 1755.224620 s, but the dataset "
    "Bicocca_2009-02-25b spans 1235603336.014442 … 1235605091.239062 s: timestamps are "
    "expected in the dataset's Unix seconds, 1235603336.014442 … 1235605091.239062"
)
NO_POSE_MESSAGE = (
    "Laser SLAM on Bicocca_2009-02-25b: the dataset Bicocca_2009-02-25b has no poseGT yet, and "
    "ATE (mandatory) needs one: a BS of this BP instance cannot be scored until a curator "
    "stores it"
)


def _rec(t0: float = 0.0) -> bytes:
    """Running time 0.5·t, once a second for 20 s, from t0 (0: D4.1's origin)."""
    return b"".join(f"{t0 + k:.6f} {0.5 * k:.6f}\n".encode() for k in range(1, 21))


@pytest.fixture
def graphslam(rawseeds) -> bytes:
    return (rawseeds / BICOCCA / "GraphSLAM Laser.csv").read_bytes()


@pytest.fixture
def from_zero(rawseeds) -> bytes:
    return counted_from_zero(rawseeds)


@pytest.fixture
def bicocca_gt(rawseeds):
    """The real poseGTs of Bicocca_2009-02-25b, stored as a curator stores them."""
    return store_pose_ground_truth(rawseeds)


@pytest.fixture
def user():
    return UserFactory()


def _draft(user, trajectory: bytes, *, name="graphslam-from-zero.csv", rec: bytes | None = None):
    """A draft of a laser BS on Bicocca with every item D4.1 requires."""
    return laser_draft(
        user,
        {
            Item.ALGORITHM: ("algorithm.md", DOC),
            Item.FULL_OUTPUT: ("output.tar.gz", tar_gz()),
            Item.OUTPUT_FORMAT: ("format.md", DOC),
            Item.RT_EXPLANATION: ("rt.md", DOC),
            Item.TRAJECTORY: (name, trajectory),
            Item.REC: ("rec.txt", _rec() if rec is None else rec),
        },
    )


def _review(client, submission) -> str:
    page = client.get(reverse("submissions:edit", args=[submission.pk, "review"]))
    assert page.status_code == 200
    return page.content.decode()


def _unscoreable(content: str) -> list[str]:
    """The problems of the review page's "Cannot be scored" section, as the user reads them."""
    match = re.search(r'<section id="unscoreable".*?</section>', content, re.S)
    if match is None:
        return []
    items = re.findall(r"<li[^>]*>(.*?)</li>", match.group(0), re.S)
    return [html.unescape(re.sub(r"<[^>]+>", "", item)) for item in items]


def _submit_button(content: str) -> str:
    return re.search(r"<button[^>]*>Submit</button>", content).group(0)


# --------------------------------------------------------------------------------------------
# The dataset's span, stored with each poseGT version


def test_the_dataset_span_comes_from_its_stored_pose_versions(bicocca_gt):
    span = dataset_time_span(bicocca_gt)
    assert (span.start, span.end) == (T0, T1)
    extended = GroundTruthVersion.objects.get(series__source="extended")
    assert extended.summary["start"] == T0 and extended.summary["end"] == T1
    segments = extended.summary["segments"]
    # 6580 poses; GT-extended has 40 steps longer than a second (up to 11.2 s).
    assert len(segments) == 41 and sum(n for *_, n in segments) == 6580
    assert dataset_time_span(Dataset.objects.get(key="Bicocca_2009-02-26a")) is None


def test_the_migration_back_fills_the_segments_of_a_version_stored_without_them(bicocca_gt):
    version = GroundTruthVersion.objects.get(series__source="groundtruth")
    expected = version.summary["segments"]
    bare = {k: v for k, v in version.summary.items() if k not in ("segments", "start", "end")}
    GroundTruthVersion.objects.filter(pk=version.pk).update(summary=bare)
    migration = importlib.import_module("groundtruth.migrations.0002_pose_time_segments")
    migration.backfill(apps, None)
    summary = GroundTruthVersion.objects.get(pk=version.pk).summary
    assert summary["segments"] == expected
    assert summary["start"] == 1235604664.443286 and summary["end"] == 1235605067.488693


# --------------------------------------------------------------------------------------------
# The form: review page and submit


def test_the_review_page_refuses_a_trajectory_counted_from_zero(
    client, user, bicocca_gt, from_zero
):
    submission = _draft(user, from_zero)
    client.force_login(user)
    content = _review(client, submission)
    assert _unscoreable(content) == [f"13 · trajectory (timestamp x y theta): {RELATIVE_MESSAGE}"]
    assert "Everything D4.1 requires is there" not in content
    assert " disabled" in _submit_button(content)
    assert "cannot be scored" in content  # the review step in the steps' bar

    # A forced POST is refused the same way, and the BS stays a draft.
    response = client.post(reverse("submissions:submit", args=[submission.pk]))
    assert response.status_code == 200
    assert RELATIVE_MESSAGE in html.unescape(response.content.decode())
    assert Submission.objects.get(pk=submission.pk).status == Status.DRAFT
    with pytest.raises(SubmissionError) as refused:
        submission_submit(submission=submission, user=user)
    assert (refused.value.code, refused.value.field) == ("not_scoreable", Item.TRAJECTORY)
    assert refused.value.message == RELATIVE_MESSAGE


def test_the_real_trajectory_in_the_dataset_s_unix_time_can_be_submitted(
    client, user, bicocca_gt, graphslam
):
    submission = _draft(user, graphslam, name="GraphSLAM Laser.csv")
    client.force_login(user)
    content = _review(client, submission)
    assert _unscoreable(content) == []
    assert "Everything D4.1 requires is there" in content
    assert " disabled" not in _submit_button(content)
    assert submission_submit(submission=submission, user=user).status == Status.QUEUED


def test_a_bp_instance_without_pose_gt_is_named_in_the_choice_and_refused(client, user, graphslam):
    client.force_login(user)
    new = html.unescape(client.get(reverse("submissions:new")).content.decode())
    assert f"{BICOCCA} · indoor, Bicocca (no poseGT yet: cannot be scored)" in new
    submission = _draft(user, graphslam, name="GraphSLAM Laser.csv")
    content = _review(client, submission)
    assert _unscoreable(content) == [f"4 · BP instance: {NO_POSE_MESSAGE}"]
    assert " disabled" in _submit_button(content)
    with pytest.raises(SubmissionError, match="has no poseGT yet") as refused:
        submission_submit(submission=submission, user=user)
    assert refused.value.field == "bp_instance"


def test_a_bp_instance_with_pose_gt_is_not_marked(client, user, bicocca_gt):
    client.force_login(user)
    new = html.unescape(client.get(reverse("submissions:new")).content.decode())
    assert f"{BICOCCA} · indoor, Bicocca</option>" in new
    assert "Bicocca_2009-02-26a · indoor, Bicocca (no poseGT yet: cannot be scored)" in new


# --------------------------------------------------------------------------------------------
# The API


def _api(user) -> APIClient:
    client = APIClient()
    client.force_authenticate(user)
    return client


def test_the_api_submit_answers_400_with_the_review_page_s_message(user, bicocca_gt, from_zero):
    submission = _draft(user, from_zero)
    response = _api(user).post(f"/api/v1/solutions/{submission.pk}/submit/")
    assert response.status_code == 400
    assert response.json()["error"] == {
        "code": "not_scoreable",
        "message": RELATIVE_MESSAGE,
        "field": "trajectory",
        "file": None,
        "line": None,
        "reason": None,
    }
    assert Submission.objects.get(pk=submission.pk).status == Status.DRAFT


def test_the_api_refuses_a_complete_bs_on_an_instance_without_pose_gt(user, graphslam):
    files = {
        "algorithm": ("algorithm.md", DOC),
        "full_output": ("output.tar.gz", tar_gz()),
        "output_format": ("format.md", DOC),
        "rt_explanation": ("rt.md", DOC),
        "trajectory": ("GraphSLAM Laser.csv", graphslam),
        "rec": ("rec.txt", _rec()),
    }
    details = {
        "title": "GraphSLAM",
        "authors": ["Ada Lovelace"],
        "corresponding": {"name": "Ada Lovelace", "email": "ada@example.org"},
        "bp": "laser",
        "dataset": BICOCCA,
        "sensors": ["laser", "odometry"],
        "rt": {"source": "fit-trajectory"},
    }
    body = {k: SimpleUploadedFile(n, c) for k, (n, c) in files.items()}
    response = _api(user).post(
        "/api/v1/solutions/", {"details": json.dumps(details), **body}, format="multipart"
    )
    assert response.status_code == 400, response.json()
    error = response.json()["error"]
    assert (error["code"], error["field"], error["message"]) == (
        "not_scoreable",
        "bp",
        NO_POSE_MESSAGE,
    )
    assert Submission.objects.count() == 0  # all or nothing


def test_the_catalog_api_gives_a_dataset_s_time_span(bicocca_gt):
    detail = APIClient().get(f"/api/v1/datasets/{BICOCCA}/").json()
    span = detail["time_span"]
    assert (span["start"], span["end"]) == (T0, T1)
    sources = [(c["source"], c["label"], c["start"]) for c in span["pose_ground_truth"]]
    assert sources == [
        ("groundtruth", "GROUNDTRUTH", 1235604664.443286),
        ("extended", "GT-extended", T0),
    ]
    assert len(span["pose_ground_truth"][0]["segments"]) == 2
    assert {i["bp"]: i["cannot_be_scored"] for i in detail["instances"]}["laser"] is None
    other = APIClient().get("/api/v1/datasets/Bicocca_2009-02-26a/").json()
    assert other["time_span"] is None
    laser = next(i for i in other["instances"] if i["bp"] == "laser")
    assert laser["cannot_be_scored"].startswith(
        "Laser SLAM on Bicocca_2009-02-26a: the dataset Bicocca_2009-02-26a has no poseGT yet"
    )


# --------------------------------------------------------------------------------------------
# REC in the dataset's Unix time


def test_a_rec_in_neither_time_is_refused_naming_both_spans(user, bicocca_gt, graphslam):
    submission = _draft(user, graphslam, name="GraphSLAM Laser.csv")
    with pytest.raises(FormatError) as refused:
        submission_file_attach(
            submission=submission,
            user=user,
            item=Item.REC,
            upload=Upload("rec-other-day.txt", _rec(1223134360.0)),
        )
    assert str(refused.value) == (
        "rec-other-day.txt:1: timestamps span 1223134361.000000 … 1223134380.000000 s: "
        "neither seconds from the dataset's start (0 … 1755.224620, D4.1) nor the dataset's "
        "Unix time (1235603336.014442 … 1235605091.239062)"
    )
    assert submission.files.get(item=Item.REC).original_name == "rec.txt"  # the old one stays


def test_a_rec_in_unix_time_is_converted_on_the_worker_and_said_so(
    client, user, bicocca_gt, graphslam
):
    submission = _draft(user, graphslam, name="GraphSLAM Laser.csv", rec=_rec(T0))
    submission_submit(submission=submission, user=user)
    submission_score(submission_id=submission.pk)
    assert Submission.objects.get(pk=submission.pk).status == Status.SCORED
    summary = Score.objects.get(submission=submission, measure="rec").summary
    # 0.5·t over t = 1 … 20 s from the start: 10 s in all, half real time, linear.
    assert summary["dataset_start"] == T0
    assert summary["total_s"] == 10.0
    assert summary["realtime_factor"] == pytest.approx(0.5, abs=1e-6)
    assert summary["growth_exponent"] == pytest.approx(1.0, abs=1e-6)
    client.force_login(user)
    page = html.unescape(client.get(submission.get_absolute_url()).content.decode())
    assert "time origin t0" in page and "1235603336.014442" in page
    assert "REC timestamps were in the dataset's Unix time; converted to seconds from its " in page


def test_a_rec_uploaded_before_the_bp_instance_changed_is_checked_again(
    client, user, bicocca_gt, graphslam
):
    submission = _draft(user, graphslam, name="GraphSLAM Laser.csv", rec=_rec(T0))
    other = BPInstance.objects.get(bp__key="laser", dataset__key="Bicocca_2009-02-26a")
    Submission.objects.filter(pk=submission.pk).update(bp_instance=other)
    client.force_login(user)
    problems = _unscoreable(_review(client, Submission.objects.get(pk=submission.pk)))
    assert problems[0].startswith("4 · BP instance: Laser SLAM on Bicocca_2009-02-26a")
    assert problems[-1].startswith(
        "REC running times (timestamp running_time): rec.txt:1: timestamps must count"
    )


def test_an_instance_whose_bp_makes_me_mandatory_needs_the_corner_list(bicocca_gt):
    instance = BPInstance.objects.get(bp__key="laser", dataset__key=BICOCCA)
    assert instance_problems(instance) == []
    instance.bp.mandatory_measures = [*instance.bp.mandatory_measures, "me"]
    instance.bp.save()
    instance = BPInstance.objects.get(pk=instance.pk)
    assert instance_problems(instance) == [
        "Laser SLAM on Bicocca_2009-02-25b: the location Bicocca has no mappingGT corner list "
        "yet, and ME (mandatory for this BP) needs one: a BS of this BP instance cannot be "
        "scored until a curator stores it"
    ]
    assert instance_ground_truth_notes([instance]) == {
        instance.pk: "no mappingGT corners yet: cannot be scored"
    }
