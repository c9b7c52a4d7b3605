"""The real Bicocca_2009-02-25b as several test packages need it: its poseGTs stored as a
curator stores them, the GraphSLAM trajectory counted from 0, a laser draft on it, and the real
`GraphSLAM Laser.csv` submitted and scored in the test's own process against both of the
session's poseGT sources: GROUNDTRUTH (independent, the headline, part of the path) and
GT-extended (the whole 1,755 s path, the figure RAWSEEDS results are usually quoted against).
The expected means are the RAWSEEDS toolkit's."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
from django.core.management import call_command

from catalog.models import BPInstance, Dataset
from groundtruth.models import GroundTruthKind
from groundtruth.services import ground_truth_amend, ground_truth_series_get_or_create
from scoring.engine import readers
from scoring.services import submission_score
from submissions.models import Status, Submission
from submissions.services import (
    Details,
    Upload,
    submission_create,
    submission_create_complete,
    submission_file_attach,
    submission_publish,
)
from tests.uploads import tar_gz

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


ATE_GROUNDTRUTH_M = 0.05452
ATE_EXTENDED_M = 0.3858
_DOC = Upload("doc.md", b"# GraphSLAM\n\nEnough to replicate.\n")


def _rec(seconds: int) -> Upload:
    t = np.arange(1, seconds + 1, dtype=float)
    out = io.StringIO()
    np.savetxt(out, np.column_stack([t, 0.004 * t**1.2]), fmt="%.6f")
    return Upload("rec.txt", out.getvalue().encode())


def graphslam_scored(rawseeds: Path, owner, *, title: str = "GraphSLAM Laser") -> Submission:
    """The session imported (once), the BS submitted, scored and published by `owner`."""
    if not BPInstance.objects.filter(dataset__key=BICOCCA, dataset__gt_series__isnull=False):
        call_command("import_rawseeds", str(rawseeds / BICOCCA), stdout=io.StringIO())
    details = Details(
        bp_instance=BPInstance.objects.get(bp__key="laser", dataset__key=BICOCCA),
        title=title,
        authors=["G. Grisetti", "C. Stachniss"],
        corresponding_name="G. Grisetti",
        corresponding_email="grisetti@example.org",
        sensor_streams=["laser", "odometry"],
    )
    trajectory = (rawseeds / BICOCCA / "GraphSLAM Laser.csv").read_bytes()
    files = {
        "algorithm": _DOC,
        "full_output": Upload("output.tar.gz", tar_gz()),
        "output_format": _DOC,
        "trajectory": Upload("GraphSLAM Laser.csv", trajectory),
        "rt_explanation": _DOC,
        "rec": _rec(1755),
    }
    submission = submission_create_complete(owner=owner, details=details, files=files)
    submission_score(submission_id=submission.pk)
    submission.refresh_from_db()
    assert submission.status == Status.SCORED, submission.failure
    return submission_publish(submission=submission, user=owner)
