"""`rawseeds-portal validate` asks a live portal for the dataset's time span and refuses what
the portal's review page refuses, in the same words; without a portal it says it skipped that.
"""

from __future__ import annotations

import numpy as np
import pytest

from catalog.models import BPInstance, Dataset
from groundtruth.models import GroundTruthKind
from groundtruth.services import ground_truth_amend, ground_truth_series_get_or_create
from rawseeds_client.cli import main
from rawseeds_client.manifest import shown_path
from scoring.engine import readers
from submissions.scoreability import submission_scoring_problems
from submissions.services import Details, Upload, submission_create, submission_file_attach
from tests.factories import UserFactory

pytestmark = pytest.mark.django_db(transaction=True, serialized_rollback=True)

BICOCCA = "Bicocca_2009-02-25b"


@pytest.fixture
def no_config(monkeypatch, tmp_path):
    monkeypatch.setenv("RAWSEEDS_PORTAL_CONFIG", str(tmp_path / "none.toml"))


@pytest.fixture
def from_zero(rawseeds) -> bytes:
    """The real GraphSLAM trajectory of Bicocca_2009-02-25b, its timestamps counted from 0."""
    trajectory = readers.read_estimate(rawseeds / BICOCCA / "GraphSLAM Laser.csv")
    rows = np.column_stack([trajectory.t - trajectory.t[0], trajectory.xy, trajectory.theta])
    return "".join(f"{t:.6f}, {x:.6f}, {y:.6f}, {th:.6f}\n" for t, x, y, th in rows).encode()


def _store_pose_gt(rawseeds) -> None:
    dataset = Dataset.objects.get(key=BICOCCA)
    series = ground_truth_series_get_or_create(
        kind=GroundTruthKind.POSE, dataset=dataset, source="extended"
    )
    name = f"{BICOCCA}-GT-extended.csv"
    content = (rawseeds / BICOCCA / name).read_bytes()
    ground_truth_amend(series=series, content=content, file_name=name, author=None)


def _portal_says(trajectory: bytes) -> str:
    """What the portal's review page says of this trajectory (after its file name)."""
    user = UserFactory()
    submission = submission_create(
        owner=user,
        details=Details(
            bp_instance=BPInstance.objects.get(bp__key="laser", dataset__key=BICOCCA),
            title="t",
            authors=["A"],
            corresponding_name="A",
            corresponding_email="a@example.org",
            sensor_streams=["laser"],
        ),
    )
    submission_file_attach(
        submission=submission,
        user=user,
        item="trajectory",
        upload=Upload("trajectory.csv", trajectory),
    )
    (problem,) = submission_scoring_problems(submission)
    return problem.message.removeprefix("trajectory.csv: ")


def test_validate_refuses_a_trajectory_counted_from_zero_as_the_portal_does(
    live_server, rawseeds, folder, from_zero, no_config, capsys
):
    _store_pose_gt(rawseeds)
    root = folder(**{"trajectory.csv": from_zero})
    assert main(["validate", str(root), "--url", live_server.url]) == 2
    out, err = capsys.readouterr()
    reason = _portal_says(from_zero)
    assert reason.startswith("its timestamps span 0.000000 … 1755.224620 s, but the dataset")
    assert "timestamps are expected in the dataset's Unix seconds" in reason
    assert err == f"{shown_path(root / 'trajectory.csv')}: {reason}\n1 problem\n"
    assert out == ""


def test_validate_names_an_instance_without_pose_gt(live_server, folder, no_config, capsys):
    root = folder()
    assert main(["validate", str(root), "--url", live_server.url]) == 2
    err = capsys.readouterr().err
    assert err == (
        f"{shown_path(root / 'manifest.toml')}: Laser SLAM on {BICOCCA}: the dataset {BICOCCA} "
        "has no poseGT yet, and ATE (mandatory) needs one: a BS of this BP instance cannot be "
        "scored until a curator stores it\n1 problem\n"
    )


def test_validate_without_a_portal_says_it_skipped_the_time_checks(
    folder, from_zero, no_config, capsys
):
    root = folder(**{"trajectory.csv": from_zero})
    assert main(["validate", str(root)]) == 0
    out = capsys.readouterr().out
    assert out.splitlines()[-1] == (
        "skipped the checks against the dataset's time span (trajectory, poseGT overlap, REC in "
        "Unix time, ground truth of the BP instance): no portal URL (give --url, or run "
        "`rawseeds-portal login`); the portal makes them on submit"
    )
