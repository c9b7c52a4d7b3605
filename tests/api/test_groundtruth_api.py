"""Ground truth through the API: everyone reads and downloads; curators amend (with the
form's refusals), and curators and reviewers follow the re-scoring an amendment starts."""

from __future__ import annotations

import pytest
from django.core.files.uploadedfile import SimpleUploadedFile

from groundtruth.models import GroundTruthKind, GroundTruthSeries, GroundTruthVersion
from groundtruth.selectors import series_current_version, version_content
from scoring.models import Rescoring
from tests.api.conftest import OFFICE, ROLES, client_for, error_of

pytestmark = pytest.mark.django_db


def _kidnaps() -> GroundTruthSeries:
    return GroundTruthSeries.objects.get(kind=GroundTruthKind.KIDNAPS, dataset__key=OFFICE)


def _amended(series: GroundTruthSeries) -> bytes:
    """The current version without its last kidnap timestamp: a valid amendment."""
    lines = version_content(series_current_version(series)).splitlines(keepends=True)
    return b"".join(lines[:-1])


def _versions_url(series: GroundTruthSeries) -> str:
    return f"/api/v1/ground-truth/series/{series.pk}/versions/"


@pytest.mark.parametrize("role", ROLES)
def test_everyone_reads_series_and_downloads_versions(clients, seeded, role):
    client = clients[role]
    listing = client.get("/api/v1/ground-truth/series/")
    assert listing.status_code == 200
    assert {s["id"] for s in listing.json()} == set(
        GroundTruthSeries.objects.values_list("pk", flat=True)
    )
    series = _kidnaps()
    body = client.get(f"/api/v1/ground-truth/series/{series.pk}/").json()
    assert (body["kind"], body["dataset"], body["location"]) == ("kidnaps", OFFICE, None)
    [version] = body["versions"]
    stored = series_current_version(series)
    assert version["number"] == 1 and version["sha256"] == stored.sha256
    assert version["rows"] == stored.rows and version["diff"] is None
    assert version["download_url"] == f"http://testserver/ground-truth/{series.pk}/v1/download/"
    download = client.get(version["download_url"])
    assert download.status_code == 200
    assert b"".join(download.streaming_content) == version_content(stored)


def test_an_unknown_series_is_a_404(seeded):
    response = client_for().get("/api/v1/ground-truth/series/999999/")
    assert response.status_code == 404 and error_of(response)["code"] == "not_found"


@pytest.mark.parametrize(
    ("role", "expected"),
    [("anonymous", 401), ("other", 403), ("owner", 403), ("reviewer", 403), ("staff", 201)],
)
def test_only_curators_amend(clients, seeded, capture, role, expected):
    series = _kidnaps()
    with capture():
        response = clients[role].post(
            _versions_url(series),
            {
                "file": SimpleUploadedFile("kidnaps-v2.txt", _amended(series)),
                "justification": "the last kidnap was outside the session",
            },
            format="multipart",
        )
    assert response.status_code == expected
    assert series.versions.count() == (2 if expected == 201 else 1)
    if expected == 403:
        assert error_of(response) == {
            "code": "permission_denied",
            "message": "only curators amend the ground truth",
            "field": None,
            "file": None,
            "line": None,
            "reason": None,
        }


def test_an_amendment_answers_its_version_diff_and_re_scoring(clients, users, world, capture):
    series = _kidnaps()
    with capture() as callbacks:
        response = clients["staff"].post(
            _versions_url(series),
            {
                "file": SimpleUploadedFile("kidnaps-v2.txt", _amended(series)),
                "justification": "the last kidnap was outside the session",
            },
            format="multipart",
        )
    assert response.status_code == 201, response.json()
    assert callbacks  # the re-scoring tasks, sent on commit
    body = response.json()
    version = GroundTruthVersion.objects.get(series=series, number=2)
    assert body["version"]["number"] == 2
    assert body["version"]["author_name"] == users["staff"].username
    assert body["version"]["justification"] == "the last kidnap was outside the session"
    assert body["diff"] == version.diff and body["diff"] is not None
    rescoring = Rescoring.objects.get(version=version)
    assert body["rescoring"] == {"id": rescoring.pk, "total": rescoring.total}
    assert body["version"]["rescoring"] == body["rescoring"]
    assert rescoring.total == 2  # the world's two scored BSs have SLE runs at the location

    # Following it: curators and reviewers only.
    url = f"/api/v1/rescorings/{rescoring.pk}/"
    for role, expected in [
        ("anonymous", 401),
        ("other", 403),
        ("owner", 403),
        ("reviewer", 200),
        ("staff", 200),
    ]:
        assert clients[role].get(url).status_code == expected, role
    progress = clients["reviewer"].get(url).json()
    assert progress["version"] == {"series": series.pk, "number": 2, "label": str(version)}
    assert progress["progress"] == {
        "total": 2,
        "done": 0,
        "failed": 0,
        "running": 0,
        "pending": 2,
        "finished": False,
    }
    assert {row["submission_id"] for row in progress["rows"]} == {
        world.hidden.pk,
        world.published.pk,
    }
    assert all(row["status"] == "pending" for row in progress["rows"])
    assert clients["staff"].get("/api/v1/rescorings/999999/").status_code == 404


def test_a_bad_file_is_refused_with_its_line_and_nothing_is_stored(clients, seeded, settings):
    series = _kidnaps()
    before = sorted(p.name for p in settings.MEDIA_ROOT.rglob("*") if p.is_file())
    response = clients["staff"].post(
        _versions_url(series),
        {
            "file": SimpleUploadedFile("kidnaps.txt", b"1767605410.178020\nnoon\n"),
            "justification": "typo",
        },
        format="multipart",
    )
    assert response.status_code == 400
    error = error_of(response)
    assert (error["code"], error["field"], error["file"], error["line"]) == (
        "bad_file",
        "file",
        "kidnaps.txt",
        2,
    )
    assert error["message"] == f"kidnaps.txt:2: {error['reason']}"
    assert series.versions.count() == 1
    assert sorted(p.name for p in settings.MEDIA_ROOT.rglob("*") if p.is_file()) == before


def test_a_file_above_the_limit_is_refused_naming_the_limit(clients, seeded, settings):
    settings.GROUND_TRUTH_MAX_BYTES = 20
    series = _kidnaps()
    content = b"1767605410.178020\n1767605420.5\n"
    upload = SimpleUploadedFile("kidnaps.txt", content)
    response = clients["staff"].post(
        _versions_url(series), {"file": upload, "justification": "more"}, format="multipart"
    )
    assert response.status_code == 400
    assert error_of(response)["message"] == (
        f"kidnaps.txt: {len(content)} bytes is above the limit of 20 bytes"
    )
    assert series.versions.count() == 1


def test_an_amendment_needs_a_justification_and_a_change(clients, seeded):
    series = _kidnaps()
    unjustified = clients["staff"].post(
        _versions_url(series),
        {"file": SimpleUploadedFile("k.txt", _amended(series))},
        format="multipart",
    )
    assert unjustified.status_code == 400
    assert error_of(unjustified)["code"] == "ground_truth_refused"
    assert error_of(unjustified)["message"] == (
        f"version 2 of {series} needs a written justification"
    )
    same = clients["staff"].post(
        _versions_url(series),
        {
            "file": SimpleUploadedFile("k.txt", version_content(series_current_version(series))),
            "justification": "again",
        },
        format="multipart",
    )
    assert same.status_code == 400
    assert error_of(same)["message"] == "k.txt is identical to version 1: nothing to amend"
    missing = clients["staff"].post(
        _versions_url(series), {"justification": "x"}, format="multipart"
    )
    assert missing.status_code == 400 and error_of(missing)["field"] == "file"
    assert series.versions.count() == 1
