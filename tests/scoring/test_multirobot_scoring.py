"""A multi-robot BS on the real Bicocca_2009-02-25b twice (the second robot shifted by more
than the session's length: consistent), submitted through the API with the real `GraphSLAM
Laser.csv` as both robots' trajectories: each robot's ATE is the single-robot ATE of the same
file on 25b, the pooled one the stats of both robots' errors together."""

from __future__ import annotations

import io
import json

import numpy as np
import pytest
from django.core.management import call_command
from django.urls import reverse

from catalog.models import Dataset
from groundtruth.models import GroundTruthKind, GroundTruthSeries
from groundtruth.multirobot import ComponentSpec, multirobot_dataset_create
from groundtruth.selectors import (
    multirobot_ground_truth,
    series_current_version,
    version_content,
    version_parse,
)
from groundtruth.services import ground_truth_amend
from scoring.engine import readers
from scoring.engine.ate import ate
from scoring.models import Score
from scoring.rescoring import rescoring_run_entry, rescoring_start
from scoring.services import submission_score
from submissions.models import Status, Submission
from submissions.services import submission_publish
from tests.api.conftest import client_for
from tests.factories import CuratorFactory, UserFactory
from tests.uploads import tar_gz

BICOCCA = "Bicocca_2009-02-25b"
SHIFT_S = 2000.0  # more than the session's 1,755 s


@pytest.fixture
def twice(rawseeds) -> Dataset:
    call_command("import_rawseeds", str(rawseeds / BICOCCA), stdout=io.StringIO())
    session = Dataset.objects.get(key=BICOCCA)
    return multirobot_dataset_create(
        curator=CuratorFactory(),
        key="Bicocca_25b-twice",
        components=[
            ComponentSpec(dataset=session),
            ComponentSpec(dataset=session, shift_s=SHIFT_S),
        ],
    )


def _shifted(trajectory, offset: float) -> bytes:
    rows = np.column_stack([trajectory.t + offset, trajectory.xy, trajectory.theta])
    return "".join(f"{t:.6f} {x:.6f} {y:.6f} {th:.6f}\n" for t, x, y, th in rows).encode()


def multirobot_request(rawseeds, dataset: Dataset, *, bp: str = "multirobot-slam") -> dict:
    """The multipart body of a multi-robot BS: GraphSLAM Laser.csv moved onto the common
    timeline as each robot's trajectory (its RT fitted to its poseGT)."""
    estimate = readers.read_estimate(rawseeds / BICOCCA / "GraphSLAM Laser.csv")
    shifted = multirobot_ground_truth(dataset)
    doc = b"# A document\n\nEnough to replicate.\n"
    seconds = int(SHIFT_S + 1760)
    rec = "".join(f"{t} {0.004 * t:.6f}\n" for t in range(1, seconds + 1)).encode()
    details = {
        "title": "GraphSLAM twice",
        "authors": ["G. Grisetti"],
        "corresponding": {"name": "G. Grisetti", "email": "g@example.org"},
        "bp": bp,
        "dataset": dataset.key,
        "sensors": ["laser", "odometry"],
    }
    body = {
        "details": json.dumps(details),
        "robots": json.dumps([{"component": "R1"}, {"component": "R2", "rt": None}]),
        "algorithm": io.BytesIO(doc),
        "full_output": io.BytesIO(tar_gz()),
        "output_format": io.BytesIO(doc),
        "rt_explanation": io.BytesIO(doc),
        "rec": io.BytesIO(rec),
    }
    for index, one in enumerate(shifted):
        content = _shifted(estimate, one.offset_s)
        body[f"robot_{index}"] = _named(content, f"robot{index + 1}.txt")
    for name in ("algorithm", "output_format", "rt_explanation"):
        body[name].name = f"{name}.md"
    body["full_output"].name = "output.tar.gz"
    body["rec"].name = "rec.txt"
    return body


def _named(content: bytes, name: str) -> io.BytesIO:
    stream = io.BytesIO(content)
    stream.name = name
    return stream


def expected_figures(rawseeds, dataset: Dataset) -> tuple[float, np.ndarray]:
    """The single-robot ATE of GraphSLAM Laser.csv on 25b's headline poseGT (its RT fitted),
    and its errors: each robot's figures, and twice over the pooled ones'."""
    estimate = readers.read_estimate(rawseeds / BICOCCA / "GraphSLAM Laser.csv")
    truth = version_parse(multirobot_ground_truth(dataset)[0].version)
    alone = ate(estimate, truth)
    return alone.translation.mean, alone.errors


def score_mean(submission: Submission) -> float:
    return Score.objects.get(submission=submission, measure="ate").summary["translation"]["mean"]


def check_scores(submission: Submission, rawseeds, dataset: Dataset) -> None:
    mean, errors = expected_figures(rawseeds, dataset)
    score = Score.objects.get(submission=submission, measure="ate")
    robots = score.summary["robots"]
    assert [r["name"] for r in robots] == [f"R1 {BICOCCA}", f"R2 {BICOCCA}"]
    for robot in robots:
        assert robot["translation"]["mean"] == pytest.approx(mean, rel=1e-6)
        assert robot["translation"]["n"] == len(errors)
    pooled = np.concatenate([errors, errors])
    assert score.summary["translation"]["n"] == 2 * len(errors)
    assert score.summary["translation"]["mean"] == pytest.approx(pooled.mean(), rel=1e-6)
    assert score.summary["translation"]["std"] == pytest.approx(pooled.std(ddof=1), rel=1e-6)
    rpe = Score.objects.get(submission=submission, measure="rpe")
    assert len(rpe.summary["robots"]) == 2 and rpe.ok
    entry = submission.table_entry
    assert entry.ate_mean == pytest.approx(pooled.mean(), rel=1e-6)


@pytest.mark.django_db
def test_a_multirobot_bs_is_scored_per_robot_and_pooled(rawseeds, twice, client):
    owner = UserFactory()
    response = client_for(owner).post(
        "/api/v1/solutions/", multirobot_request(rawseeds, twice), format="multipart"
    )
    assert response.status_code == 201, response.json()
    body = response.json()
    submission = Submission.objects.get(pk=body["id"])
    assert [robot["component"] for robot in body["robots"]] == [f"R1 {BICOCCA}", f"R2 {BICOCCA}"]
    assert body["robots"][0]["rt"]["source"] == "fit-trajectory"
    submission_score(submission_id=submission.pk)
    submission.refresh_from_db()
    assert submission.status == Status.SCORED, submission.failure
    check_scores(submission, rawseeds, twice)
    # The BS page: the pooled figures, then each robot's, and each robot's plots.
    client.force_login(owner)
    page = client.get(submission.get_absolute_url()).content.decode()
    assert "pooled over the robots · translation error" in page
    for robot in (f"R1 {BICOCCA}", f"R2 {BICOCCA}"):
        assert f"{robot} · translation error" in page
        assert f"{robot}: Trajectory over the poseGT" in page
    mean = Score.objects.get(submission=submission, measure="ate").summary["robots"][1]
    assert f"{mean['translation']['mean']:.3f}"[:4] in page
    # Each robot's trajectory is a download, for those who may see the BS only.
    sent = multirobot_request(rawseeds, twice)
    robot_two = reverse("submissions:robot_download", args=[submission.pk, 2])
    assert robot_two in page
    download = client.get(robot_two)
    assert b"".join(download.streaming_content) == sent["robot_1"].getvalue()
    api_robots = client_for(owner).get(f"/api/v1/solutions/{submission.pk}/").json()["robots"]
    assert api_robots[1]["download_url"].endswith(f"/solutions/{submission.pk}/robots/2/")
    stranger = client_for(UserFactory())
    assert stranger.get(f"/api/v1/solutions/{submission.pk}/robots/2/").status_code == 404
    assert client_for(owner).get(f"/api/v1/solutions/{submission.pk}/robots/3/").status_code == 404
    # Admissible (pooled ATE and REC): published, one row of the table with the pooled figure.
    submission_publish(submission=submission, user=owner)
    rows = json.loads(client.get(reverse("scoring:table") + "?format=json").getvalue())
    [row] = [r for r in rows["rows"] if r["title"] == "GraphSLAM twice"]
    assert row["bp"] == "multirobot-slam" and row["admissible"]
    assert row["ate_mean"] == pytest.approx(score_mean(submission))
    assert row["vectors"]["ate"][1] == pytest.approx(
        Score.objects.get(submission=submission, measure="ate").summary["translation"]["std"]
    )
    # The CSV and LaTeX exports hold it; the compare page draws it beside the others.
    csv_text = client.get(reverse("scoring:table") + "?format=csv&bp=multirobot-slam").getvalue()
    assert b"GraphSLAM twice" in csv_text
    latex = client.get(reverse("scoring:table") + "?format=latex&bp=multirobot-slam").getvalue()
    assert b"GraphSLAM twice" in latex
    compare = client.get(
        reverse("scoring:compare", args=["multirobot-slam", twice.key]), {"bs": submission.pk}
    )
    assert compare.status_code == 200
    assert 'id="compare-trajectories"' in compare.content.decode()


@pytest.mark.django_db
def test_a_bad_robot_file_names_the_robot_file_and_line_and_stores_nothing(rawseeds, twice):
    body = multirobot_request(rawseeds, twice)
    body["robot_1"] = _named(b"1.0 2.0 3.0 0.0\n0.5 2.0 3.0 0.0\n", "r2.txt")
    response = client_for(UserFactory()).post("/api/v1/solutions/", body, format="multipart")
    assert response.status_code == 400
    text = json.dumps(response.json())
    assert "r2.txt:2" in text and "robot R2" in text
    assert not Submission.objects.exists()


@pytest.mark.django_db
def test_a_missing_robot_is_refused(rawseeds, twice):
    body = multirobot_request(rawseeds, twice)
    del body["robot_1"]
    body["robots"] = json.dumps([{"component": "R1"}])
    response = client_for(UserFactory()).post("/api/v1/solutions/", body, format="multipart")
    assert response.status_code == 400
    assert "robot R2" in json.dumps(response.json())
    assert not Submission.objects.exists()


@pytest.mark.django_db
def test_amending_a_components_posegt_rescores_each_robot(rawseeds, twice):
    owner = UserFactory()
    response = client_for(owner).post(
        "/api/v1/solutions/", multirobot_request(rawseeds, twice), format="multipart"
    )
    submission = Submission.objects.get(pk=response.json()["id"])
    submission_score(submission_id=submission.pk)
    before = Score.objects.get(submission=submission, measure="ate")
    # The component's headline poseGT amended: its first half only.
    series = GroundTruthSeries.objects.get(
        kind=GroundTruthKind.POSE, dataset__key=BICOCCA, source="groundtruth"
    )
    lines = version_content(series_current_version(series)).decode().splitlines(keepends=True)
    half = "".join(lines[: len(lines) // 2]).encode()
    version = ground_truth_amend(
        series=series, content=half, file_name="half.csv", author=None, justification="half"
    ).version
    rescoring = rescoring_start(version=version)
    assert rescoring is not None
    for entry in rescoring.entries.filter(submission=submission):
        rescoring_run_entry(entry_id=entry.pk)
    after = Score.objects.filter(submission=submission, measure="ate").exclude(pk=before.pk).get()
    assert version in after.gt_versions.all() and before.gt_versions.get() != version
    robots = after.summary["robots"]
    assert all(
        r["translation"]["n"] < b["translation"]["n"]
        for r, b in zip(robots, before.summary["robots"], strict=True)
    )
    assert after.summary["translation"]["n"] == sum(r["translation"]["n"] for r in robots)
    submission.table_entry.refresh_from_db()
    assert submission.table_entry.ate_mean == pytest.approx(after.summary["translation"]["mean"])


@pytest.mark.django_db
def test_a_robot_in_its_components_unix_time_is_refused_at_submit(rawseeds, twice):
    body = multirobot_request(rawseeds, twice)
    # The file as the session publishes it (Unix seconds), not on the common timeline.
    body["robot_1"] = _named(
        (rawseeds / BICOCCA / "GraphSLAM Laser.csv").read_bytes(), "GraphSLAM Laser.csv"
    )
    response = client_for(UserFactory()).post("/api/v1/solutions/", body, format="multipart")
    assert response.status_code == 400
    error = response.json()["error"]
    assert error["code"] == "not_scoreable", error
    assert error["message"].startswith(f"GraphSLAM Laser.csv: robot R2 {BICOCCA}: its timestamps")
    assert "common timeline" in error["message"]
    assert not Submission.objects.exists()
