"""The bad-input corpus (tests/corpus/) through both channels of a BS: the multi-step form and
the API. Every entry is refused naming the problem (its field, and for line-oriented files its
file, line and reason), never with a 5xx, and the database and the storage are exactly as they
were before the upload."""

from __future__ import annotations

import json

import pytest
from django.apps import apps
from django.core.cache import cache
from django.core.files.uploadedfile import SimpleUploadedFile
from django.db import transaction
from django.test import override_settings
from django.urls import reverse
from rest_framework.throttling import SimpleRateThrottle

from catalog.models import Dataset
from portal import demo
from scoring.engine.uploads import safe_display_name
from submissions.forms import MapForm, MethodForm
from submissions.models import Item
from submissions.services import submission_create
from submissions.views.form_layout import FIELD_STEP
from tests.api.conftest import client_for, details_json, error_of, multipart, service_details
from tests.corpus import SUBMISSION_ENTRIES, Entry, content_of
from tests.factories import UserFactory
from tests.submissions.test_form import _errors

pytestmark = pytest.mark.django_db

OFFICE = "DemoOffice_2026-01-05a"
SOLUTIONS = "/api/v1/solutions/"
# force_login takes the first backend unless told; the portal's first only throttles log-ins.
MODEL_BACKEND = "django.contrib.auth.backends.ModelBackend"


@pytest.fixture(scope="session")
def corpus_cache(tmp_path_factory):
    """Where the generated entries are built, once for the whole session."""
    return tmp_path_factory.mktemp("corpus")


@pytest.fixture(autouse=True)
def fresh_throttles(monkeypatch):
    """A hundred refused uploads by one user are this test's point, not a rate to limit."""
    cache.clear()
    monkeypatch.setattr(
        SimpleRateThrottle, "THROTTLE_RATES", {"user": "10000/min", "anon": "10000/min"}
    )
    yield
    cache.clear()


@pytest.fixture(scope="module")
def corpus_media(tmp_path_factory):
    """One media folder for the module: the demo's ground truth is stored in it once."""
    media = tmp_path_factory.mktemp("corpus-media")
    with override_settings(MEDIA_ROOT=media):
        yield media


@pytest.fixture(scope="module")
def seeded(corpus_media, django_db_setup, django_db_blocker):
    """The demo benchmark, seeded once for the module inside a transaction that is rolled
    back at its end; each test runs in a savepoint of it."""
    with django_db_blocker.unblock(), transaction.atomic():
        demo.demo_benchmark_seed()
        yield
        transaction.set_rollback(True)


@pytest.fixture
def media_root(corpus_media, settings):
    settings.MEDIA_ROOT = corpus_media
    return corpus_media


@pytest.fixture
def laser(seeded, db):
    return next(s for s in demo.demo_solutions(dataset_key=OFFICE) if s.key == "demo-laser-slam")


def snapshot(media_root) -> tuple[dict[str, int], list[str]]:
    """Row counts of every model, and every file under MEDIA_ROOT."""
    counts = {model._meta.label: model.objects.count() for model in apps.get_models()}
    files = sorted(
        str(path.relative_to(media_root)) for path in media_root.rglob("*") if path.is_file()
    )
    return counts, files


def upload(entry: Entry, content: bytes) -> SimpleUploadedFile:
    return SimpleUploadedFile(entry.upload_name, content, content_type=entry.content_type)


def assert_names_the_problem(message: str, entry: Entry) -> None:
    """`file:line: reason` with the name as the portal shows it: no path, no control or bidi
    characters, at most 120 characters."""
    shown = safe_display_name(entry.upload_name)
    assert entry.expect in message, message
    prefix = f"{shown}:{entry.line}: " if entry.line is not None else f"{shown}"
    assert message.startswith(prefix), (message, prefix)
    assert "\x00" not in message and "\u202e" not in message


# --------------------------------------------------------------------------------------------
# The form


def _form_post(draft, entry: Entry, file: SimpleUploadedFile) -> tuple[str, str, dict]:
    """The step, the form field and the POST of a save of the step with only `file` new: the
    step's other fields as stored, so that the save would change nothing else."""
    if entry.kind == "sle_run":
        pk = Dataset.objects.get(key=demo.DEMO_DATASET_KEYS[1]).pk
        step, name = "sle", f"run-{pk}-1"
    elif entry.kind == "sle_archive":
        step, name = "sle", "sle_archive"
    else:
        step, name = FIELD_STEP[entry.field], entry.field
    data: dict[str, object] = {"action": "save", name: file}
    initial = {"method": MethodForm, "map": MapForm}.get(step)
    if initial is not None:
        for key, value in initial.initial_for(draft).items():
            if value is True:
                data[key] = "on"
            elif value not in (False, None):
                data[key] = value
    return step, name, data


@pytest.mark.parametrize("entry", SUBMISSION_ENTRIES, ids=lambda e: e.id)
def test_the_form_refuses_every_corpus_entry_and_stores_nothing(
    client, laser, media_root, corpus_cache, entry
):
    owner = UserFactory()
    # Items 12 and 14 are asked only when the features were derived / poses interpolated.
    draft = submission_create(
        owner=owner,
        details=service_details(laser, features_derived=True, trajectory_interpolated=True),
    )
    client.force_login(owner, backend=MODEL_BACKEND)
    step, name, data = _form_post(draft, entry, upload(entry, content_of(entry, corpus_cache)))
    before = snapshot(media_root)

    response = client.post(reverse("submissions:edit", args=[draft.pk, step]), data)

    assert response.status_code in (200, 400), response.status_code  # the step, re-rendered
    errors = _errors(response, name)
    assert len(errors) == 1, (errors, response.content.decode()[:2000])
    assert_names_the_problem(errors[0], entry)
    assert snapshot(media_root) == before


# --------------------------------------------------------------------------------------------
# The API


def _api_field(entry: Entry) -> str:
    return "sle_run_0" if entry.kind == "sle_run" else entry.field


@pytest.mark.parametrize("entry", [e for e in SUBMISSION_ENTRIES if e.api], ids=lambda e: e.id)
def test_the_api_refuses_every_corpus_entry_and_stores_nothing(
    laser, media_root, corpus_cache, django_capture_on_commit_callbacks, entry
):
    owner = UserFactory()
    api = client_for(owner)
    field = _api_field(entry)
    body = multipart(laser, details_json(laser))
    body[field] = upload(entry, content_of(entry, corpus_cache))
    before = snapshot(media_root)

    with django_capture_on_commit_callbacks(execute=False) as callbacks:
        response = api.post(SOLUTIONS, body, format="multipart")

    assert 400 <= response.status_code < 500, response.content[:2000]
    error = error_of(response)
    assert (error["code"], error["field"]) == ("bad_file", field), error
    assert_names_the_problem(error["message"], entry)
    assert error["file"] == safe_display_name(entry.upload_name)
    assert entry.expect in error["reason"]
    assert error["message"] == f"{error['file']}:{error['line']}: {error['reason']}"
    if entry.line is not None:
        assert error["line"] == entry.line
    assert callbacks == []  # no scoring task was queued
    assert snapshot(media_root) == before


def test_the_corpus_covers_every_upload_kind_and_item():
    """Every item of a BS and the SLE runs have at least one entry (the README lists them)."""
    covered = {e.field for e in SUBMISSION_ENTRIES}
    assert set(Item.values) <= covered | {"features", "associations"}
    assert {"sle_run", "sle_archive"} <= covered
    assert len({e.id for e in SUBMISSION_ENTRIES}) == len(SUBMISSION_ENTRIES)


def test_the_readme_lists_every_entry():
    from tests.corpus import CORPUS, ENTRIES

    readme = (CORPUS / "README.md").read_text()
    missing = [e.id for e in ENTRIES if f"`{e.id}`" not in readme]
    assert missing == []
    assert json.dumps(len(ENTRIES)) in readme  # the count it states
