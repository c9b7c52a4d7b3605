"""A mapping BS and a self-localization BS of the real Bicocca_2009-02-25b, scored by a real
Celery worker, in the score table grouped by BP, its CSV/JSON/LaTeX exports and the compare
page, each judged by its BP's rule.

Known answers: the localization BS is the real `GraphSLAM Laser.csv`, whose ATE against the
GROUNDTRUTH poseGT (RT fitted to the trajectory) is the RAWSEEDS toolkit's 0.05452 m
(tests/bicocca.py); the mapping BS's features are a corner list scaled by 1.02 and moved
rigidly, so that every pair's normalized distance difference, and ME's mean, is 0.02 exactly
with a std of 0 (hand-computed: (1.02·D − D)/D).
"""

from __future__ import annotations

import csv
import io
import json
import re

import numpy as np
import pytest
from django.core.management import call_command
from django.urls import reverse

from catalog.models import BPInstance, Location
from groundtruth.models import GroundTruthKind
from groundtruth.services import ground_truth_amend, ground_truth_series_get_or_create
from scoring.admissibility import mandatory_measures_of
from scoring.models import TableEntry
from submissions.models import Status
from submissions.services import Details, Upload, submission_create_complete, submission_publish
from tests.bicocca import ATE_GROUNDTRUTH_M, BICOCCA, _rec
from tests.factories import UserFactory
from tests.uploads import tar_gz
from tests.workers import wait_for

pytestmark = pytest.mark.django_db(transaction=True, serialized_rollback=True)

DOC = Upload("doc.md", b"# Synthetic test document\n\nEnough to replicate.\n")
# A corner list for Bicocca (synthetic: the real mappingGT drawings are not in the test data).
CORNERS = np.array([[0.0, 0.0], [12.0, 0.0], [12.0, 8.0], [0.0, 8.0], [5.0, 3.0], [30.0, -4.0]])
SCALE = 1.02


def _corner_list() -> None:
    location = Location.objects.get(datasets__key=BICOCCA)
    series = ground_truth_series_get_or_create(kind=GroundTruthKind.CORNERS, location=location)
    text = "".join(f"{i} {x:.6f} {y:.6f}\n" for i, (x, y) in enumerate(CORNERS, start=1))
    ground_truth_amend(series=series, content=text.encode(), file_name="corners.txt", author=None)


def _features() -> bytes:
    """The corners scaled by SCALE, rotated by 0.3 rad and moved by (4, -2) m, ids f1…f6."""
    c, s = np.cos(0.3), np.sin(0.3)
    moved = SCALE * CORNERS @ np.array([[c, s], [-s, c]]) + np.array([4.0, -2.0])
    return "".join(f"f{i} {x:.9f} {y:.9f}\n" for i, (x, y) in enumerate(moved, start=1)).encode()


def _details(bp: str, **extra) -> Details:
    return Details(
        bp_instance=BPInstance.objects.get(bp__key=bp, dataset__key=BICOCCA),
        title=f"{bp} BS on Bicocca",
        authors=["A. Author"],
        corresponding_name="A. Author",
        corresponding_email="author@example.org",
        sensor_streams=["laser", "odometry"],
        **extra,
    )


def _common() -> dict[str, Upload]:
    return {
        "algorithm": DOC,
        "full_output": Upload("output.tar.gz", tar_gz()),
        "output_format": DOC,
        "rt_explanation": DOC,
    }


def _submit_both(rawseeds, owner):
    # Mapping: the map only (no trajectory, no REC), its RT a value (there is no ATE).
    mapping = submission_create_complete(
        owner=owner,
        details=_details(
            "mapping", rt_source="value", rt_value=(0.0, 0.0, 0.0), mapping_gt_version=1
        ),
        files={
            **_common(),
            "features": Upload("features.txt", _features()),
            "associations": Upload(
                "associations.txt", "".join(f"{i} f{i}\n" for i in range(1, 7)).encode()
            ),
        },
    )
    trajectory = (rawseeds / BICOCCA / "GraphSLAM Laser.csv").read_bytes()
    localization = submission_create_complete(
        owner=owner,
        details=_details("localization", given_map="mapping-gt", mapping_gt_version=1),
        files={
            **_common(),
            "trajectory": Upload("GraphSLAM Laser.csv", trajectory),
            "rec": _rec(1755),
        },
    )
    return mapping, localization


def _scored(*submissions) -> None:
    def done():
        for submission in submissions:
            submission.refresh_from_db()
        return all(s.status in (Status.SCORED, Status.FAILED) for s in submissions)

    wait_for(done, timeout=120, what="both BSs to be scored")
    for submission in submissions:
        assert submission.status == Status.SCORED, submission.failure


def test_mapping_and_localization_bss_scored_by_a_worker_and_shown_everywhere(
    rawseeds, start_worker, client
):
    call_command("import_rawseeds", str(rawseeds / BICOCCA), stdout=io.StringIO())
    _corner_list()
    owner = UserFactory()
    start_worker()
    mapping, localization = _submit_both(rawseeds, owner)
    _scored(mapping, localization)

    # Each judged by its BP's rule: mapping needs ME here (Bicocca now has corners), not ATE.
    assert mandatory_measures_of(mapping.bp_instance) == ("me",)
    assert mandatory_measures_of(localization.bp_instance) == ("ate", "rec")
    assert {s.measure for s in mapping.scores.all()} == {"me"}
    assert {s.measure for s in localization.scores.all()} >= {"ate", "rpe", "rec"}
    assert "me" not in {s.measure for s in localization.scores.all()}  # the map was given
    rows = {row.submission_id: row for row in TableEntry.objects.all()}
    assert rows[mapping.pk].admissible and rows[mapping.pk].ate_mean is None
    assert rows[mapping.pk].me_mean == pytest.approx(SCALE - 1, abs=1e-9)
    assert rows[localization.pk].admissible
    assert rows[localization.pk].ate_mean == pytest.approx(ATE_GROUNDTRUTH_M, abs=5e-5)
    for submission in (mapping, localization):
        submission_publish(submission=submission, user=owner)

    _in_the_table(client, mapping, localization)
    _in_the_exports(client, mapping, localization)
    _in_the_compare_pages(client, mapping, localization)


def _in_the_table(client, mapping, localization) -> None:
    page = client.get(reverse("scoring:table"), {"group": "bp"}).content.decode()
    assert "2 BSs in this view, in 2 groups." in page
    # One group per BP, in the catalog's order, each holding its own BS's row.
    groups = re.findall(r'<details class="group" open id="group-\d+">(.*?)</details>', page, re.S)
    assert [g.split("</summary>")[0].split("<span")[0].strip() for g in groups] == [
        "<summary>BP: Mapping",
        "<summary>BP: Self-localization",
    ]
    assert f"bs-{mapping.pk}" in groups[0] and f"bs-{localization.pk}" in groups[1]


def _in_the_exports(client, mapping, localization) -> None:
    url = reverse("scoring:table")
    records = list(
        csv.DictReader(io.StringIO(client.get(url, {"format": "csv"}).getvalue().decode()))
    )
    by_id = {int(r["submission_id"]): r for r in records}
    assert float(by_id[mapping.pk]["me_mean"]) == pytest.approx(SCALE - 1, abs=1e-9)
    assert by_id[mapping.pk]["ate_mean"] == ""
    assert float(by_id[localization.pk]["ate_mean"]) == pytest.approx(ATE_GROUNDTRUTH_M, abs=5e-5)
    document = json.loads(client.get(url, {"format": "json"}).getvalue())
    shown = {row["submission_id"]: row for row in document["rows"]}
    assert {mapping.pk, localization.pk} <= shown.keys()
    latex = client.get(url, {"format": "latex", "group": "bp"}).getvalue().decode()
    assert "mapping BS on Bicocca" in latex and "localization BS on Bicocca" in latex
    # The anonymous exports are cached per view: the BP filter is part of the key.
    only_mapping = client.get(url, {"format": "csv", "bp": "mapping"}).getvalue().decode()
    only_localization = client.get(url, {"format": "csv", "bp": "localization"}).getvalue().decode()
    assert "mapping BS" in only_mapping and "localization BS" not in only_mapping
    assert "localization BS" in only_localization and "mapping BS" not in only_localization


def _in_the_compare_pages(client, mapping, localization) -> None:
    for submission in (mapping, localization):
        url = reverse("scoring:compare", args=[submission.bp_instance.bp.key, BICOCCA])
        response = client.get(url, {"bs": submission.pk})
        assert response.status_code == 200
        assert submission.title in response.content.decode()
