"""What one API submission of a whole BS costs: each file is read and parsed once (the tables
its checks read are what submit's own checks take, never read back from storage), in a
bounded number of queries; a bad table still gets its `file:line: reason` and stores nothing.
benchmarks/api_submit.py prints the CPU time beside these counts."""

from __future__ import annotations

from pathlib import Path

import pytest
from django.core.files.storage import FileSystemStorage
from django.core.files.uploadedfile import SimpleUploadedFile

from submissions.models import LocalizationRun, Submission, SubmissionFile
from tests.api.conftest import client_for, details_json, error_of, multipart

pytestmark = pytest.mark.django_db
SOLUTIONS = "/api/v1/solutions/"
# The queries of the demo BS's submission through the API (ten SLE runs) on PostgreSQL: 57
# before the tables were passed on to submit and the catalog reads were shared.
QUERIES = 38


@pytest.fixture
def opened(monkeypatch) -> list[str]:
    """The names of the stored files opened for reading, through the storage (the edge)."""
    names: list[str] = []
    real = FileSystemStorage.open

    def spy(self, name, mode="rb"):
        if "r" in mode:
            names.append(name)
        return real(self, name, mode)

    monkeypatch.setattr(FileSystemStorage, "open", spy)
    return names


def _stored(media_root: Path) -> list[Path]:
    folder = Path(media_root) / "submissions"
    return sorted(p for p in folder.rglob("*") if p.is_file()) if folder.exists() else []


def test_a_whole_bs_is_submitted_without_reading_its_files_back(users, laser, capture, opened):
    with capture():
        response = client_for(users["owner"]).post(
            SOLUTIONS, multipart(laser, details_json(laser)), format="multipart"
        )
    assert response.status_code == 201, response.json()
    submission = Submission.objects.get(pk=response.json()["id"])
    own = {f.file.name for f in submission.files.all()}
    own |= {r.file.name for r in submission.localization_runs.all()}
    assert own and not own & set(opened)  # features, associations, REC: parsed on upload only


def test_an_api_submission_takes_a_bounded_number_of_queries(
    users, laser, capture, django_assert_max_num_queries
):
    owner = client_for(users["owner"])
    with capture():  # the first request of a client reads what later ones find cached
        owner.post(SOLUTIONS, multipart(laser, details_json(laser)), format="multipart")
        with django_assert_max_num_queries(QUERIES):
            response = owner.post(
                SOLUTIONS, multipart(laser, details_json(laser)), format="multipart"
            )
    assert response.status_code == 201, response.json()


def test_an_unknown_corner_is_refused_at_once_and_nothing_is_stored(
    users, laser, capture, settings
):
    feature = laser.features.split()[0].decode()
    body = multipart(
        laser,
        details_json(laser),
        associations=SimpleUploadedFile("assoc.txt", f"# gt_id rec_id\n99999 {feature}\n".encode()),
    )
    with capture() as sent:
        response = client_for(users["owner"]).post(SOLUTIONS, body, format="multipart")
    assert response.status_code == 400
    error = error_of(response)
    # The message the form gives for the same file at submit, which reads it from storage.
    assert error["message"].startswith("assoc.txt:2: gt_id 99999 is not in ")
    assert error["field"] == "associations"
    assert not sent
    assert not Submission.objects.exists()
    assert not SubmissionFile.objects.exists() and not LocalizationRun.objects.exists()
    assert _stored(settings.MEDIA_ROOT) == []
