"""The real `GraphSLAM Laser.csv` on Bicocca_2009-02-25b, submitted and scored in the test's
own process against both of the session's poseGT sources: GROUNDTRUTH (independent, the
headline, part of the path) and GT-extended (the whole 1,755 s path, the figure RAWSEEDS
results are usually quoted against). The expected means are the RAWSEEDS toolkit's."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
from django.core.management import call_command

from catalog.models import BPInstance
from scoring.services import submission_score
from submissions.models import Status, Submission
from submissions.services import Details, Upload, submission_create_complete, submission_publish
from tests.uploads import tar_gz

BICOCCA = "Bicocca_2009-02-25b"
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
