"""The ground-truth entries of the bad-input corpus (tests/corpus/) through every channel a
curator has: the amend form of a series, the form that stores the first version of a new
series, and the API. Each is refused with its file, line and reason, never with a 5xx, and
the database and the storage are exactly as they were before."""

from __future__ import annotations

import html

import pytest
from django.core.files.uploadedfile import SimpleUploadedFile
from django.urls import reverse

from groundtruth.models import GroundTruthKind, GroundTruthSeries
from scoring.engine.uploads import safe_display_name
from tests.api.conftest import client_for, error_of
from tests.corpus import GROUND_TRUTH_ENTRIES, Entry, content_of
from tests.factories import CuratorFactory
from tests.submissions import test_corpus as shared
from tests.submissions.test_form import _errors

pytestmark = pytest.mark.django_db

# The module-wide fixtures of the BS corpus test: the demo benchmark seeded once, one media
# folder, generated entries built once, no API rate limits.
corpus_cache = shared.corpus_cache
corpus_media = shared.corpus_media
fresh_throttles = shared.fresh_throttles
media_root = shared.media_root
seeded = shared.seeded
snapshot = shared.snapshot
MODEL_BACKEND = shared.MODEL_BACKEND

OFFICE = "DemoOffice_2026-01-05a"
# A RAWSEEDS dataset without any ground truth: storing its first version makes a series.
EMPTY_DATASET = "Bicocca_2009-02-26a"


@pytest.fixture
def curator(seeded, db):
    return CuratorFactory()


def _series(kind: str) -> GroundTruthSeries:
    if kind == GroundTruthKind.CORNERS:
        return GroundTruthSeries.objects.get(kind=kind, location__key="demo-office")
    return GroundTruthSeries.objects.filter(kind=kind, dataset__key=OFFICE).first()


def _expected_message(entry: Entry) -> str:
    return f"{safe_display_name(entry.upload_name)}:{entry.line}: "


def _upload(entry: Entry, cache) -> SimpleUploadedFile:
    content = content_of(entry, cache)
    return SimpleUploadedFile(entry.upload_name, content, content_type=entry.content_type)


def _assert_refusal(message: str, entry: Entry) -> None:
    assert message.startswith(_expected_message(entry)), (message, entry.upload_name)
    assert entry.expect in message, message
    assert "\x00" not in message and "\u202e" not in message


@pytest.mark.parametrize("entry", GROUND_TRUTH_ENTRIES, ids=lambda e: e.id)
def test_the_amend_form_refuses_every_corpus_entry_and_stores_nothing(
    client, curator, media_root, corpus_cache, entry
):
    series = _series(entry.kind)
    client.force_login(curator, backend=MODEL_BACKEND)
    before = snapshot(media_root)
    response = client.post(
        reverse("groundtruth:amend", args=[series.pk]),
        {"file": _upload(entry, corpus_cache), "justification": "a corpus entry"},
    )
    assert response.status_code == 400
    errors = _errors(response, "file")
    assert len(errors) == 1, response.content.decode()[:2000]
    _assert_refusal(errors[0], entry)
    assert snapshot(media_root) == before


@pytest.mark.parametrize("entry", GROUND_TRUTH_ENTRIES, ids=lambda e: e.id)
def test_the_first_version_form_refuses_every_corpus_entry_and_stores_nothing(
    client, curator, media_root, corpus_cache, entry
):
    """A refused first version leaves no empty series behind either."""
    subject = {"location": "bovisa"} if entry.kind == "corners" else {"dataset": EMPTY_DATASET}
    client.force_login(curator, backend=MODEL_BACKEND)
    before = snapshot(media_root)
    response = client.post(
        reverse("groundtruth:create"),
        {
            **subject,
            "kind": entry.kind,
            "source": "extended" if entry.kind == "pose" else "",
            "file": _upload(entry, corpus_cache),
        },
        follow=True,
    )
    assert response.status_code == 200
    shown = [html.unescape(str(m)) for m in response.context["messages"]]
    assert len(shown) == 1, shown
    _assert_refusal(shown[0], entry)
    assert snapshot(media_root) == before


@pytest.mark.parametrize("entry", GROUND_TRUTH_ENTRIES, ids=lambda e: e.id)
def test_the_api_refuses_every_corpus_entry_and_stores_nothing(
    curator, media_root, corpus_cache, entry
):
    series = _series(entry.kind)
    api = client_for(curator)
    before = snapshot(media_root)
    response = api.post(
        f"/api/v1/ground-truth/series/{series.pk}/versions/",
        {"file": _upload(entry, corpus_cache), "justification": "a corpus entry"},
        format="multipart",
    )
    assert response.status_code == 400, response.content[:2000]
    error = error_of(response)
    assert (error["code"], error["field"]) == ("bad_file", "file")
    assert (error["file"], error["line"]) == (safe_display_name(entry.upload_name), entry.line)
    assert entry.expect in error["reason"]
    assert error["message"] == f"{error['file']}:{error['line']}: {error['reason']}"
    assert snapshot(media_root) == before


def test_the_corpus_covers_every_ground_truth_kind():
    assert {e.kind for e in GROUND_TRUTH_ENTRIES} == set(GroundTruthKind.values)
