"""The real Bicocca_2009-02-25b as several test packages need it: its poseGTs stored as a
curator stores them, the GraphSLAM trajectory counted from 0, a laser draft on it."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from catalog.models import BPInstance, Dataset
from groundtruth.models import GroundTruthKind
from groundtruth.services import ground_truth_amend, ground_truth_series_get_or_create
from scoring.engine import readers
from submissions.models import Submission
from submissions.services import Details, Upload, submission_create, submission_file_attach

BICOCCA = "Bicocca_2009-02-25b"
T0, T1 = 1235603336.014442, 1235605091.239062  # GT-extended's first and last pose
POSE_FILES = {"groundtruth": "GROUNDTRUTH", "extended": "GT-extended"}


def store_pose_ground_truth(rawseeds: Path, sources=("groundtruth", "extended")) -> Dataset:
    dataset = Dataset.objects.get(key=BICOCCA)
    for source in sources:
        series = ground_truth_series_get_or_create(
            kind=GroundTruthKind.POSE, dataset=dataset, source=source
        )
        name = f"{BICOCCA}-{POSE_FILES[source]}.csv"
        content = (rawseeds / BICOCCA / name).read_bytes()
        ground_truth_amend(series=series, content=content, file_name=name, author=None)
    return dataset


def counted_from_zero(rawseeds: Path) -> bytes:
    """The real `GraphSLAM Laser.csv` with its timestamps counted from its first pose."""
    trajectory = readers.read_estimate(rawseeds / BICOCCA / "GraphSLAM Laser.csv")
    rows = np.column_stack([trajectory.t - trajectory.t[0], trajectory.xy, trajectory.theta])
    return "".join(f"{t:.6f}, {x:.6f}, {y:.6f}, {th:.6f}\n" for t, x, y, th in rows).encode()


def laser_draft(user, files: dict[str, tuple[str, bytes]]) -> Submission:
    """A laser SLAM draft on Bicocca_2009-02-25b (RT fitted to the trajectory) with `files`."""
    submission = submission_create(
        owner=user,
        details=Details(
            bp_instance=BPInstance.objects.get(bp__key="laser", dataset__key=BICOCCA),
            title="GraphSLAM on Bicocca",
            authors=["Ada Lovelace"],
            corresponding_name="Ada Lovelace",
            corresponding_email="ada@example.org",
            sensor_streams=["laser", "odometry"],
        ),
    )
    for item, (name, content) in files.items():
        submission_file_attach(
            submission=submission, user=user, item=item, upload=Upload(name, content)
        )
    return submission
