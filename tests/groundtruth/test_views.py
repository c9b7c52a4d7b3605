"""Everyone browses and downloads ground truth; only curators (staff) store versions."""

import pytest
from django.core.files.uploadedfile import SimpleUploadedFile
from django.urls import reverse

from catalog.models import Location
from groundtruth.models import GroundTruthKind
from groundtruth.services import ground_truth_amend, ground_truth_series_get_or_create
from tests.factories import CuratorFactory, ReviewerFactory, UserFactory

pytestmark = pytest.mark.django_db

CORNERS = b"1 0 0\n2 4 0\n3 4 3\n"


@pytest.fixture
def series():
    location = Location.objects.get(key="bovisa")
    series = ground_truth_series_get_or_create(kind=GroundTruthKind.CORNERS, location=location)
    ground_truth_amend(series=series, content=CORNERS, file_name="bovisa.txt", author=None)
    return series


def _amend(client, series, content=b"1 0 0\n2 5 0\n3 4 3\n", justification="corner 2 moved"):
    return client.post(
        reverse("groundtruth:amend", args=[series.pk]),
        {"file": SimpleUploadedFile("new.txt", content), "justification": justification},
    )


@pytest.mark.parametrize("who", ["anonymous", "submitter", "reviewer", "curator"])
def test_everyone_browses_and_downloads_versions(client, series, who):
    user = {
        "anonymous": None,
        "submitter": UserFactory,
        "reviewer": ReviewerFactory,
        "curator": CuratorFactory,
    }[who]
    if user:
        client.force_login(user())
    assert client.get(reverse("groundtruth:index")).status_code == 200
    assert client.get(series.get_absolute_url()).status_code == 200
    assert client.get(reverse("groundtruth:version", args=[series.pk, 1])).status_code == 200
    download = client.get(reverse("groundtruth:download", args=[series.pk, 1]))
    assert download.status_code == 200
    assert download["Content-Disposition"].startswith("attachment;")
    assert download["X-Content-Type-Options"] == "nosniff"
    assert b"".join(download.streaming_content) == CORNERS


def test_anonymous_is_sent_to_log_in(client, series):
    response = _amend(client, series)
    assert response.status_code == 302 and reverse("login") in response["Location"]
    assert series.versions.count() == 1


@pytest.mark.parametrize("factory", [UserFactory, ReviewerFactory])
def test_submitters_and_reviewers_cannot_amend(client, series, factory):
    client.force_login(factory())
    assert _amend(client, series).status_code == 403
    assert series.versions.count() == 1
    page = client.get(series.get_absolute_url()).content.decode()
    assert "Store new version" not in page


def test_a_curator_amends_and_sees_the_diff(client, series):
    client.force_login(CuratorFactory())
    response = _amend(client, series)
    assert response.status_code == 302
    assert response["Location"] == reverse("groundtruth:version", args=[series.pk, 2])
    page = client.get(response["Location"]).content.decode()
    assert "Changes from version 1" in page
    assert "1 moved" in page and "corner 2 moved" in page


def test_the_form_shows_file_line_and_reason_and_the_missing_justification(client, series):
    client.force_login(CuratorFactory())
    response = _amend(client, series, content=b"1 0 0\n2 x 0\n")
    assert response.status_code == 400
    assert "new.txt:2: field 2 is not a number" in response.content.decode()
    response = _amend(client, series, justification="")
    assert response.status_code == 400
    assert "needs a written justification" in response.content.decode()
    assert series.versions.count() == 1


def test_a_curator_stores_the_first_version_of_a_new_series(client):
    client.force_login(CuratorFactory())
    response = client.post(
        reverse("groundtruth:create"),
        {
            "dataset": "Bovisa_2008-10-06",
            "kind": "kidnaps",
            "source": "",
            "file": SimpleUploadedFile("kidnaps.txt", b"1223134400.0\n1223134500.0\n"),
        },
    )
    assert response.status_code == 302
    page = client.get(response["Location"]).content.decode()
    assert "SLE kidnap timestamps of Bovisa_2008-10-06" in page


def test_a_submitter_cannot_create_a_series(client):
    client.force_login(UserFactory())
    response = client.post(
        reverse("groundtruth:create"),
        {"location": "bicocca", "kind": "corners", "file": SimpleUploadedFile("c.txt", CORNERS)},
    )
    assert response.status_code == 403
