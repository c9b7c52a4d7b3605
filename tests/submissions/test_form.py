"""The multi-step BS form (submissions/views/form.py): every step walked with the test client,
drafts private and resumable, conditional items, the SLE archive layout, and every bad input
refused next to its field with nothing stored."""

import html
import io
import re
import tarfile
import zipfile
from pathlib import Path

import pytest
from django.core.files.uploadedfile import SimpleUploadedFile
from django.template.defaultfilters import filesizeformat
from django.urls import reverse

from catalog.models import BPInstance
from groundtruth.models import GroundTruthKind, GroundTruthSeries
from groundtruth.selectors import series_current_version
from portal import demo
from submissions.models import Item, LocalizationRun, RTSource, Status, Submission, SubmissionFile
from submissions.services import (
    Details,
    RunUpload,
    Upload,
    missing_items,
    submission_create,
    submission_file_attach,
    submission_run_attach,
    submission_submit,
)
from tests.factories import CuratorFactory, ReviewerFactory, UserFactory

pytestmark = pytest.mark.django_db

OFFICE_A, OFFICE_B, CAMPUS = demo.DEMO_DATASET_KEYS
BICOCCA = "Bicocca_2009-02-25b"
BICOCCA_STREAMS = "imu, laser, monocular, odometry, omnidirectional, sonar, stereo, trinocular"
LAYOUT = "<dataset key>/<kidnap timestamp>.csv"

CONTACTS = {
    "title": "Scan-matching SLAM on the demo office",
    "authors": "Ada Lovelace\n  Alan Turing  \n\n",
    "corresponding_name": "Ada Lovelace",
    "corresponding_email": "ada@example.org",
    "faculty_name": "Charles Babbage",
    "faculty_email": "babbage@example.org",
}


# --------------------------------------------------------------------------------------------
# Helpers


def _edit(submission, step):
    return reverse("submissions:edit", args=[submission.pk, step])


def _errors(response, name) -> list[str]:
    """The error texts shown next to field `name` (unescaped)."""
    content = response.content.decode()
    error_id = re.escape(f"id_{name}_error")
    match = re.search(rf'<ul class="errorlist" id="{error_id}">(.*?)</ul>', content)
    if match is None:
        return []
    return [html.unescape(item) for item in re.findall(r"<li>(.*?)</li>", match.group(1), re.S)]


def _stored_files(media_root: Path) -> list[Path]:
    folder = media_root / "submissions"
    return sorted(p for p in folder.rglob("*") if p.is_file()) if folder.exists() else []


def _assert_nothing_stored(media_root: Path) -> None:
    assert SubmissionFile.objects.count() == 0
    assert LocalizationRun.objects.count() == 0
    assert _stored_files(media_root) == []


def _tar(members: dict[str, bytes], mode: str = "w:gz", links: dict[str, str] | None = None):
    buffer = io.BytesIO()
    with tarfile.open(fileobj=buffer, mode=mode) as archive:
        for name, content in members.items():
            info = tarfile.TarInfo(name)
            info.size = len(content)
            archive.addfile(info, io.BytesIO(content))
        for name, target in (links or {}).items():
            info = tarfile.TarInfo(name)
            info.type = tarfile.SYMTYPE
            info.linkname = target
            archive.addfile(info)
    return buffer.getvalue()


def _zip(members: dict[str, bytes], **options) -> bytes:
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", **options) as archive:
        for name, content in members.items():
            archive.writestr(zipfile.ZipInfo(name), content)
    return buffer.getvalue()


def _zip_bomb() -> bytes:
    """One member of 10 MB of zeros, deflated by zlib at level 9 (about 1000:1)."""
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", compression=zipfile.ZIP_DEFLATED, compresslevel=9) as z:
        z.writestr("zeros.bin", bytes(10 * 1024 * 1024))
    return buffer.getvalue()


FULL_OUTPUT = _tar(
    {
        "output/poses.txt": b"1 0 0 0\n2 0.1 0 0\n",
        "output/README.md": b"# Full output\n\nOne pose a line.\n",
    }
)


@pytest.fixture
def user():
    return UserFactory()


@pytest.fixture
def author(client, user):
    client.force_login(user)
    return client


@pytest.fixture
def seeded(demo_benchmark):
    """The demo benchmark (seeded once for the module)."""


@pytest.fixture
def laser(seeded):
    """The demo laser SLAM BS of the first demo office dataset (its files as bytes)."""
    return next(s for s in demo.demo_solutions(dataset_key=OFFICE_A) if s.key == "demo-laser-slam")


def _details(dataset=BICOCCA, **changes) -> Details:
    values = {
        "bp_instance": BPInstance.objects.get(bp__key="laser", dataset__key=dataset),
        "title": CONTACTS["title"],
        "authors": ["Ada Lovelace", "Alan Turing"],
        "corresponding_name": CONTACTS["corresponding_name"],
        "corresponding_email": CONTACTS["corresponding_email"],
        "sensor_streams": ["laser", "odometry"],
    }
    values.update(changes)
    return Details(**values)


@pytest.fixture
def draft(user):
    """An empty draft of a laser BS on a RAWSEEDS dataset (no ground truth needed)."""
    return submission_create(owner=user, details=_details())


def _sle_document(solution) -> bytes:
    return f"# Localization\n\n{solution.localization_algorithm}\n".encode()


def _sle_zip(solution, runs=None) -> bytes:
    runs = solution.localization_runs if runs is None else runs
    return _zip(
        {f"{run.dataset_key}/{run.kidnap_timestamp:.6f}.csv": run.trajectory for run in runs},
        compression=zipfile.ZIP_DEFLATED,
    )


def _complete_draft(user, solution, *, skip=(), **changes) -> Submission:
    """A draft with every required item of `solution`, stored through the services."""
    corners = GroundTruthSeries.objects.get(
        kind=GroundTruthKind.CORNERS, location__key="demo-office"
    )
    details = _details(
        dataset=solution.dataset_key,
        rt_source=RTSource.VALUE,
        rt_value=(solution.rt.x, solution.rt.y, solution.rt.theta),
        mapping_gt_version=series_current_version(corners).number,
        **changes,
    )
    submission = submission_create(owner=user, details=details)
    files = {
        Item.ALGORITHM: ("algorithm.md", solution.documents[5]),
        Item.FULL_OUTPUT: ("output.tar.gz", FULL_OUTPUT),
        Item.OUTPUT_FORMAT: ("format.md", solution.documents[8]),
        Item.RT_EXPLANATION: ("rt.md", solution.documents[15]),
        Item.FEATURES: ("features.txt", solution.features),
        Item.ASSOCIATIONS: ("associations.txt", solution.associations),
        Item.TRAJECTORY: ("trajectory.csv", solution.trajectory),
        Item.REC: ("rec.txt", solution.rec),
    }
    for item, (name, content) in files.items():
        if item not in skip:
            submission_file_attach(
                submission=submission, user=user, item=item, upload=Upload(name, content)
            )
    return submission


# --------------------------------------------------------------------------------------------
# The whole form


def test_walk_every_step_leave_come_back_and_submit(
    client, user, laser, media_root, django_capture_on_commit_callbacks
):
    client.force_login(user)
    instance = BPInstance.objects.get(bp__key="laser", dataset__key=OFFICE_A)
    corners = GroundTruthSeries.objects.get(
        kind=GroundTruthKind.CORNERS, location__key="demo-office"
    )
    version = series_current_version(corners)

    # details (items 1–4): the select is grouped by BP, the streams are checkboxes.
    page = client.get(reverse("submissions:new"))
    assert page.status_code == 200
    assert '<optgroup label="Laser SLAM">' in page.content.decode()
    assert 'type="checkbox" name="sensor_streams" value="laser"' in page.content.decode()
    response = client.post(
        reverse("submissions:new"),
        {
            **CONTACTS,
            "bp_instance": instance.pk,
            "sensor_streams": list(laser.sensor_streams),
            "action": "continue",
        },
    )
    submission = Submission.objects.get(owner=user)
    assert response.status_code == 302 and response["Location"] == _edit(submission, "method")
    assert submission.status == Status.DRAFT
    assert submission.authors == ["Ada Lovelace", "Alan Turing"]
    assert submission.faculty_email == "babbage@example.org"
    assert sorted(s.key for s in submission.sensor_streams.all()) == ["laser", "odometry"]

    # method (items 5, 7, 8, 15; item 6 left out: it is optional). "Save draft" stays.
    rt = laser.rt
    response = client.post(
        _edit(submission, "method"),
        {
            "scale_known": "on",
            "trajectory_interpolated": "on",
            "rt_source": RTSource.VALUE,
            "rt_x": repr(rt.x),
            "rt_y": repr(rt.y),
            "rt_theta": repr(rt.theta),
            "algorithm": SimpleUploadedFile("item05-algorithm.md", laser.documents[5]),
            "full_output": SimpleUploadedFile("output.tar.gz", FULL_OUTPUT),
            "output_format": SimpleUploadedFile("item08-format.md", laser.documents[8]),
            "rt_explanation": SimpleUploadedFile("item15-rt.md", laser.documents[15]),
            "action": "save",
        },
    )
    assert response.status_code == 302 and response["Location"] == _edit(submission, "method")

    # Leave, and come back in a new session: the draft kept what was saved.
    client.logout()
    assert client.get(_edit(submission, "method")).status_code == 302  # to the log-in page
    client.force_login(user)
    listing = client.get(reverse("submissions:list")).content.decode()
    assert CONTACTS["title"] in listing and "draft" in listing
    page = client.get(_edit(submission, "method"))
    content = page.content.decode()
    assert "item05-algorithm.md" in content and "output.tar.gz" in content
    assert filesizeformat(len(FULL_OUTPUT)) in content and "replace it" in content
    assert page.context["form"].initial["rt_x"] == rt.x
    assert page.context["form"].initial["trajectory_interpolated"] is True
    states = {nav.step.slug: nav.state for nav in page.context["steps"]}
    assert states["method"] == "complete" and states["trajectory"] == "missing"
    details = client.get(_edit(submission, "details"))
    assert details.context["form"].initial["title"] == CONTACTS["title"]

    # map (items 9–12): the features were derived, so item 12 is given in the same save.
    response = client.post(
        _edit(submission, "map"),
        {
            "mapping_gt_version": version.number,
            "features_derived": "on",
            "features": SimpleUploadedFile("features.txt", laser.features),
            "associations": SimpleUploadedFile("associations.txt", laser.associations),
            "feature_procedure": SimpleUploadedFile("item12.md", laser.documents[12]),
            "action": "continue",
        },
    )
    assert response.status_code == 302 and response["Location"] == _edit(submission, "trajectory")

    # trajectory (item 13, REC, and item 14: the trajectory was interpolated).
    page = client.get(_edit(submission, "trajectory"))
    assert 'name="interpolation"' in page.content.decode()
    response = client.post(
        _edit(submission, "trajectory"),
        {
            "trajectory": SimpleUploadedFile("trajectory.csv", laser.trajectory),
            "rec": SimpleUploadedFile("rec.txt", laser.rec),
            "interpolation": SimpleUploadedFile("item14.md", laser.documents[14]),
            "action": "continue",
        },
    )
    assert response.status_code == 302 and response["Location"] == _edit(submission, "sle")

    # sle: the other office dataset and its 10 kidnap timestamps are listed; one zip.
    page = client.get(_edit(submission, "sle"))
    content = page.content.decode()
    assert OFFICE_B in content and html.escape(LAYOUT) in content
    for run in laser.localization_runs:
        assert f"{run.kidnap_timestamp:.6f}" in content
    response = client.post(
        _edit(submission, "sle"),
        {
            "sle_algorithm": SimpleUploadedFile("localization.md", _sle_document(laser)),
            "sle_archive": SimpleUploadedFile("runs.zip", _sle_zip(laser)),
            "action": "continue",
        },
    )
    assert response.status_code == 302 and response["Location"] == _edit(submission, "review")

    # review: everything is there.
    page = client.get(_edit(submission, "review"))
    content = page.content.decode()
    assert page.context["missing"] == []
    assert 'id="complete"' in content and "trajectory.csv" in content
    assert {nav.step.slug: nav.state for nav in page.context["steps"]} == {
        "details": "complete",
        "method": "complete",
        "map": "complete",
        "trajectory": "complete",
        "sle": "complete",
        "review": "ready",
    }

    # submit: queued, every file stored; the scoring task is only sent on commit.
    with django_capture_on_commit_callbacks(execute=False) as callbacks:
        response = client.post(reverse("submissions:submit", args=[submission.pk]))
    assert response.status_code == 302
    assert response["Location"] == submission.get_absolute_url()
    assert callbacks  # the scoring task, sent once the transaction commits
    submission.refresh_from_db()
    assert submission.status == Status.QUEUED and submission.submitted_at is not None
    expected = {
        Item.ALGORITHM: laser.documents[5],
        Item.FULL_OUTPUT: FULL_OUTPUT,
        Item.OUTPUT_FORMAT: laser.documents[8],
        Item.RT_EXPLANATION: laser.documents[15],
        Item.FEATURES: laser.features,
        Item.ASSOCIATIONS: laser.associations,
        Item.FEATURE_PROCEDURE: laser.documents[12],
        Item.TRAJECTORY: laser.trajectory,
        Item.INTERPOLATION: laser.documents[14],
        Item.REC: laser.rec,
        Item.SLE_ALGORITHM: _sle_document(laser),
    }
    files = {record.item: record for record in submission.files.all()}
    assert set(files) == set(expected)
    for item, content in expected.items():
        with files[item].file.open("rb") as stored:
            assert stored.read() == content
    runs = list(submission.localization_runs.order_by("kidnap"))
    assert [(r.dataset.key, r.kidnap) for r in runs] == [
        (run.dataset_key, run.kidnap_timestamp) for run in laser.localization_runs
    ]
    for run, given in zip(runs, laser.localization_runs, strict=True):
        with run.file.open("rb") as stored:
            assert stored.read() == given.trajectory
    assert submission.mapping_gt_version == version
    assert (submission.rt_x, submission.rt_y, submission.rt_theta) == (rt.x, rt.y, rt.theta)
    assert len(_stored_files(media_root)) == len(expected) + len(runs)


def test_new_bs_save_draft_stays_on_details(author, user):
    instance = BPInstance.objects.get(bp__key="laser", dataset__key=BICOCCA)
    response = author.post(
        reverse("submissions:new"),
        {**CONTACTS, "bp_instance": instance.pk, "sensor_streams": ["laser"], "action": "save"},
    )
    submission = Submission.objects.get(owner=user)
    assert response["Location"] == _edit(submission, "details")
    page = author.get(_edit(submission, "details"))
    assert page.status_code == 200
    assert "only you can see it" in page.content.decode()


def test_list_shows_drafts_and_submitted_bss_with_their_state(
    author, user, laser, django_capture_on_commit_callbacks
):
    draft = submission_create(owner=user, details=_details(title="A draft"))
    done = _complete_draft(user, laser, title="A submitted one")
    with django_capture_on_commit_callbacks(execute=False):
        submission_submit(submission=done, user=user)
    UserFactory()  # someone else's BSs are not listed
    content = author.get(reverse("submissions:list")).content.decode()
    assert "A draft" in content and "A submitted one" in content
    row = re.search(rf'<tr id="bs-{draft.pk}">(.*?)</tr>', content, re.S).group(1)
    assert "draft" in row and _edit(draft, "method") in row  # the first step with a gap
    row = re.search(rf'<tr id="bs-{done.pk}">(.*?)</tr>', content, re.S).group(1)
    assert "queued" in row and done.get_absolute_url() in row


def test_login_is_required_everywhere(client, draft):
    for url in (
        reverse("submissions:list"),
        reverse("submissions:new"),
        _edit(draft, "details"),
        _edit(draft, "review"),
        reverse("submissions:delete", args=[draft.pk]),
    ):
        response = client.get(url)
        assert response.status_code == 302 and reverse("login") in response["Location"]
    response = client.post(reverse("submissions:submit", args=[draft.pk]))
    assert response.status_code == 302 and reverse("login") in response["Location"]


# --------------------------------------------------------------------------------------------
# Drafts are private; submitted BSs are not editable


@pytest.mark.parametrize("factory", [UserFactory, ReviewerFactory, CuratorFactory])
def test_another_user_gets_404_on_the_drafts_steps(client, draft, factory):
    client.force_login(factory())
    for step in ("details", "method", "map", "trajectory", "sle", "review"):
        assert client.get(_edit(draft, step)).status_code == 404
        assert client.post(_edit(draft, step), {"title": "mine now"}).status_code == 404
    assert client.post(reverse("submissions:submit", args=[draft.pk])).status_code == 404
    assert client.get(reverse("submissions:delete", args=[draft.pk])).status_code == 404
    assert client.post(reverse("submissions:delete", args=[draft.pk])).status_code == 404
    assert draft.title not in client.get(reverse("submissions:list")).content.decode()
    draft.refresh_from_db()
    assert draft.title == CONTACTS["title"] and draft.is_draft


def test_a_submitted_bs_cannot_be_edited(
    author, user, laser, media_root, django_capture_on_commit_callbacks
):
    submission = _complete_draft(user, laser)
    with django_capture_on_commit_callbacks(execute=False):
        submission_submit(submission=submission, user=user)
    stored = _stored_files(media_root)
    for step in ("details", "method", "map", "trajectory", "sle", "review"):
        response = author.get(_edit(submission, step))
        assert response.status_code == 302
        assert response["Location"] == submission.get_absolute_url()
    response = author.post(
        _edit(submission, "trajectory"),
        {"trajectory": SimpleUploadedFile("other.csv", b"1 0 0 0\n2 1 0 0\n")},
    )
    assert response["Location"] == submission.get_absolute_url()
    response = author.post(reverse("submissions:submit", args=[submission.pk]))
    assert response["Location"] == submission.get_absolute_url()
    assert author.post(reverse("submissions:delete", args=[submission.pk])).status_code == 302
    assert (
        "a submitted BS cannot be changed"
        in author.get(reverse("submissions:list")).content.decode()
    )
    submission.refresh_from_db()
    assert submission.status == Status.QUEUED
    assert submission.files.get(item=Item.TRAJECTORY).original_name == "trajectory.csv"
    assert _stored_files(media_root) == stored


def test_deleting_a_draft(author, user, draft, media_root):
    submission_file_attach(
        submission=draft, user=user, item=Item.REC, upload=Upload("rec.txt", b"0 0\n1 0.5\n")
    )
    assert author.get(reverse("submissions:delete", args=[draft.pk])).status_code == 200
    response = author.post(reverse("submissions:delete", args=[draft.pk]))
    assert response["Location"] == reverse("submissions:list")
    assert not Submission.objects.filter(pk=draft.pk).exists()


# --------------------------------------------------------------------------------------------
# Conditional and optional items


def test_item_12_is_asked_only_when_features_were_derived(author, draft):
    page = author.get(_edit(draft, "map"))
    assert 'name="feature_procedure"' not in page.content.decode()
    assert 'id="item12-not-asked"' in page.content.decode()
    assert Item.FEATURE_PROCEDURE not in dict(missing_items(draft))

    # Not derived: an item-12 file sent anyway is not asked for, and not stored.
    author.post(
        _edit(draft, "map"),
        {"feature_procedure": SimpleUploadedFile("item12.md", b"# How\n"), "action": "save"},
    )
    assert not draft.files.filter(item=Item.FEATURE_PROCEDURE).exists()

    response = author.post(_edit(draft, "map"), {"features_derived": "on", "action": "save"})
    assert response.status_code == 302
    draft.refresh_from_db()
    assert draft.features_derived
    page = author.get(_edit(draft, "map"))
    assert 'name="feature_procedure"' in page.content.decode()
    assert "item 12 is required: the features were derived" in page.content.decode()
    assert (Item.FEATURE_PROCEDURE, "item 12 is required: the features were derived") in (
        missing_items(draft)
    )
    review = author.get(_edit(draft, "review")).content.decode()
    assert "item 12 is required: the features were derived" in review


def test_item_14_is_asked_only_when_the_trajectory_was_interpolated(author, draft):
    page = author.get(_edit(draft, "trajectory"))
    assert 'name="interpolation"' not in page.content.decode()
    assert 'id="item14-not-asked"' in page.content.decode()
    review = author.get(_edit(draft, "review")).content.decode()
    assert "not asked: the trajectory was not interpolated" in review

    response = author.post(
        _edit(draft, "method"),
        {"trajectory_interpolated": "on", "scale_known": "on", "rt_source": "fit-trajectory"},
    )
    assert response.status_code == 302
    page = author.get(_edit(draft, "trajectory"))
    assert 'name="interpolation"' in page.content.decode()
    assert "item 14 is required: the trajectory was interpolated" in page.content.decode()
    response = author.post(
        _edit(draft, "trajectory"),
        {"interpolation": SimpleUploadedFile("item14.md", b"# Linear in x, y\n")},
    )
    assert response.status_code == 302
    assert draft.files.get(item=Item.INTERPOLATION).original_name == "item14.md"


def test_item_6_is_optional(author, user, laser, django_capture_on_commit_callbacks):
    submission = _complete_draft(user, laser)
    page = author.get(_edit(submission, "method")).content.decode()
    assert "6 · Source code of the algorithm (optional)" in page
    assert Item.SOURCE_CODE not in dict(missing_items(submission))
    review = author.get(_edit(submission, "review"))
    assert review.context["missing"] == []
    row = re.search(r'<tr id="review-source_code">(.*?)</tr>', review.content.decode(), re.S)
    assert "optional" in row.group(1)
    with django_capture_on_commit_callbacks(execute=False):
        response = author.post(reverse("submissions:submit", args=[submission.pk]))
    assert response["Location"] == submission.get_absolute_url()
    submission.refresh_from_db()
    assert submission.status == Status.QUEUED
    assert not submission.files.filter(item=Item.SOURCE_CODE).exists()


def test_rt_value_needs_x_y_theta_next_to_the_field(author, draft):
    response = author.post(
        _edit(draft, "method"), {"scale_known": "on", "rt_source": "value", "rt_x": "1.5"}
    )
    assert response.status_code == 200
    assert _errors(response, "rt_x") == ["item 15: an RT given as a value needs x, y and theta"]
    draft.refresh_from_db()
    assert draft.rt_source == RTSource.FIT_TRAJECTORY


def test_an_rt_value_without_known_scale_is_refused_next_to_the_rt_source(author, draft):
    response = author.post(
        _edit(draft, "method"),
        {"rt_source": "value", "rt_x": "1", "rt_y": "2", "rt_theta": "0.5"},
    )
    assert _errors(response, "rt_source") == [
        "a BS without known scale has its scale fitted: choose a fit as RT source"
    ]
    draft.refresh_from_db()
    assert draft.scale_known and draft.rt_source == RTSource.FIT_TRAJECTORY


def test_a_faculty_name_without_email_is_refused_next_to_the_email(author, draft):
    response = author.post(
        _edit(draft, "details"),
        {
            **CONTACTS,
            "faculty_email": "",
            "bp_instance": draft.bp_instance_id,
            "sensor_streams": ["laser"],
        },
    )
    assert _errors(response, "faculty_email") == [
        "item 3: give both the faculty person's name and email, or neither"
    ]
    draft.refresh_from_db()
    assert draft.faculty_name == ""


HOLDS = "holds the control character"


@pytest.mark.parametrize(
    ("field", "value", "shown"),
    [
        ("title", "Benign\x1b[2J title", f"item 1: the title: {HOLDS} U+001B (ESC)"),
        ("title", "Benign\r=cmd|' /C calc'!A0", f"item 1: the title: {HOLDS} U+000D"),
        ("title", "SLAM \u202etxet", f"item 1: the title: {HOLDS} U+202E"),
        ("authors", "Ada Lovelace\nAlan\x07 Turing", f"item 2: author 2: {HOLDS} U+0007 (BEL)"),
        (
            "corresponding_name",
            "Ada\x08\x08\x08Eve",
            f"item 3: the corresponding author's name: {HOLDS} U+0008",
        ),
        ("faculty_name", "Charles \u2066Babbage", f"item 3: the faculty person's name: {HOLDS}"),
    ],
)
def test_control_and_bidi_characters_are_refused_next_to_their_field(
    author, draft, field, value, shown
):
    response = author.post(
        _edit(draft, "details"),
        {
            **CONTACTS,
            field: value,
            "bp_instance": draft.bp_instance_id,
            "sensor_streams": ["laser"],
        },
    )
    assert response.status_code == 200
    [error] = _errors(response, field)
    assert error.startswith(shown)
    draft.refresh_from_db()
    assert draft.title == CONTACTS["title"] and draft.faculty_name == ""


# --------------------------------------------------------------------------------------------
# Every problem of a step at once


FACULTY_BOTH = "item 3: give both the faculty person's name and email, or neither"
NOT_LASER = (
    "Laser SLAM uses imu, laser, odometry only: monocular belongs to another BP "
    "(Multisensor SLAM combines streams)"
)


def test_two_independent_problems_of_the_details_step_are_shown_together(author, draft):
    response = author.post(
        _edit(draft, "details"),
        {
            **CONTACTS,
            "faculty_email": "",
            "bp_instance": draft.bp_instance_id,
            "sensor_streams": ["laser", "monocular"],
        },
    )
    assert response.status_code == 200
    assert _errors(response, "faculty_email") == [FACULTY_BOTH]
    assert _errors(response, "sensor_streams") == [NOT_LASER]
    draft.refresh_from_db()
    assert draft.faculty_name == ""
    assert sorted(s.key for s in draft.sensor_streams.all()) == ["laser", "odometry"]


def test_a_new_bs_shows_field_errors_and_the_rules_across_fields_together(author, user):
    instance = BPInstance.objects.get(bp__key="laser", dataset__key=BICOCCA)
    response = author.post(
        reverse("submissions:new"),
        {
            **CONTACTS,
            "title": "",
            "corresponding_email": "not an email",
            "faculty_email": "",
            "bp_instance": instance.pk,
            "sensor_streams": ["laser", "monocular"],
        },
    )
    assert response.status_code == 200
    assert _errors(response, "title") == ["This field is required."]
    assert _errors(response, "corresponding_email") == ["Enter a valid email address."]
    assert _errors(response, "faculty_email") == [FACULTY_BOTH]
    assert _errors(response, "sensor_streams") == [NOT_LASER]
    assert not Submission.objects.exists()


def test_a_rule_on_an_invalid_field_is_not_said_twice(author, draft):
    response = author.post(
        _edit(draft, "details"),
        {**CONTACTS, "authors": "", "bp_instance": draft.bp_instance_id, "sensor_streams": []},
    )
    assert _errors(response, "authors") == ["This field is required."]
    assert _errors(response, "sensor_streams") == ["This field is required."]


def test_the_method_step_shows_a_bad_number_a_rule_and_every_bad_file_at_once(
    author, draft, media_root
):
    response = author.post(
        _edit(draft, "method"),
        {
            "rt_source": "value",
            "rt_x": "east",
            "rt_y": "2",
            "rt_theta": "0.5",
            "algorithm": SimpleUploadedFile("algorithm.html", b"<html><script></script>"),
            "output_format": SimpleUploadedFile("format.md", b""),
        },
    )
    assert response.status_code == 200
    assert _errors(response, "rt_x") == ["Enter a number."]
    assert _errors(response, "rt_source") == [  # scale unknown: the value cannot be used
        "a BS without known scale has its scale fitted: choose a fit as RT source"
    ]
    assert len(_errors(response, "algorithm")) == 1
    assert _errors(response, "output_format") == ["format.md:1: the file is empty"]
    _assert_nothing_stored(media_root)


# --------------------------------------------------------------------------------------------
# SLE: runs one by one, or one zip with the documented layout


def test_sle_run_uploaded_in_its_slot_is_filed_under_the_ground_truths_kidnap(author, user, laser):
    submission = submission_create(owner=user, details=_details(dataset=OFFICE_A))
    page = author.get(_edit(submission, "sle"))
    slot = page.context["localization"][0][1][2].slot
    run = laser.localization_runs[2]
    assert slot.dataset.key == OFFICE_B and slot.kidnap == run.kidnap_timestamp
    response = author.post(
        _edit(submission, "sle"),
        {slot.field_name: SimpleUploadedFile("run03.csv", run.trajectory), "action": "save"},
    )
    assert response.status_code == 302
    stored = submission.localization_runs.get()
    assert (stored.dataset.key, stored.kidnap) == (OFFICE_B, slot.kidnap)
    page = author.get(_edit(submission, "sle")).content.decode()
    assert "run03.csv" in page
    assert (Item.SLE_ALGORITHM, "SLE runs need the localization algorithm's document") in (
        missing_items(submission)
    )


def _bad_layouts(laser):
    good = laser.localization_runs[0]
    good_name = f"{OFFICE_B}/{good.kidnap_timestamp:.6f}.csv"
    second_name = f"{OFFICE_B}/{laser.localization_runs[1].kidnap_timestamp:.6f}.csv"
    return {
        "not-the-layout": (
            {"runs/run01.csv": good.trajectory},
            f"runs.zip: member 'runs/run01.csv' does not follow the layout {LAYOUT}",
        ),
        "flat": (
            {f"{good.kidnap_timestamp:.6f}.csv": good.trajectory},
            f"runs.zip: member '{good.kidnap_timestamp:.6f}.csv' does not follow the layout "
            f"{LAYOUT}",
        ),
        "one-good-one-bad": (
            {good_name: good.trajectory, f"{OFFICE_B}/notes.txt": b"hello"},
            f"runs.zip: member '{OFFICE_B}/notes.txt' does not follow the layout {LAYOUT}",
        ),
        "unknown-dataset": (
            {f"{CAMPUS}/{good.kidnap_timestamp:.6f}.csv": good.trajectory},
            f"runs.zip: member '{CAMPUS}/{good.kidnap_timestamp:.6f}.csv': {CAMPUS} is not a "
            f"localization dataset of this BS's location with kidnap timestamps (expected one of: "
            f"{OFFICE_B})",
        ),
        "unknown-kidnap": (
            {f"{OFFICE_B}/1234.5.csv": good.trajectory},
            f"runs.zip: member '{OFFICE_B}/1234.5.csv': 1234.500000 is not a kidnap timestamp "
            f"of {OFFICE_B}",
        ),
        "bad-run-content": (
            {good_name: good.trajectory, second_name: b"1 0 0 0\n0.5 0 0 0\n"},
            f"runs.zip/{second_name}:2: "
            "timestamp 0.500000 does not increase after 1.000000 on the line before",
        ),
    }


@pytest.mark.parametrize(
    "case",
    [
        "not-the-layout",
        "flat",
        "one-good-one-bad",
        "unknown-dataset",
        "unknown-kidnap",
        "bad-run-content",
    ],
)
def test_sle_zip_with_a_wrong_layout_is_refused_whole(author, user, laser, media_root, case):
    submission = submission_create(owner=user, details=_details(dataset=OFFICE_A))
    members, message = _bad_layouts(laser)[case]
    response = author.post(
        _edit(submission, "sle"),
        {"sle_archive": SimpleUploadedFile("runs.zip", _zip(members)), "action": "continue"},
    )
    assert response.status_code == 200
    assert _errors(response, "sle_archive") == [message]
    _assert_nothing_stored(media_root)


def test_sle_archive_must_be_a_zip(author, user, laser, media_root):
    submission = submission_create(owner=user, details=_details(dataset=OFFICE_A))
    run = laser.localization_runs[0]
    archive = _tar({f"{OFFICE_B}/{run.kidnap_timestamp:.6f}.csv": run.trajectory})
    response = author.post(
        _edit(submission, "sle"), {"sle_archive": SimpleUploadedFile("runs.tar.gz", archive)}
    )
    assert _errors(response, "sle_archive") == [
        f"runs.tar.gz: the SLE runs archive must be a zip ({LAYOUT})"
    ]
    _assert_nothing_stored(media_root)


def test_sle_zip_with_a_corrupt_member_is_refused(author, user, laser, media_root):
    submission = submission_create(owner=user, details=_details(dataset=OFFICE_A))
    run = laser.localization_runs[0]
    member = f"{OFFICE_B}/{run.kidnap_timestamp:.6f}.csv"
    archive = bytearray(_zip({member: run.trajectory}))  # stored: the content is as given
    offset = bytes(archive).index(run.trajectory[:64]) + 10
    archive[offset] ^= 0x01
    response = author.post(
        _edit(submission, "sle"),
        {"sle_archive": SimpleUploadedFile("runs.zip", bytes(archive))},
    )
    assert _errors(response, "sle_archive") == [
        f"runs.zip: member '{member}' cannot be read (Bad CRC-32 for file '{member}')"
    ]
    _assert_nothing_stored(media_root)


def test_sle_zip_is_checked_as_an_archive_first(author, user, laser, media_root):
    submission = submission_create(owner=user, details=_details(dataset=OFFICE_A))
    archive = _zip({f"{OFFICE_B}/../../escape.csv": b"1 0 0 0\n"})
    response = author.post(
        _edit(submission, "sle"), {"sle_archive": SimpleUploadedFile("runs.zip", archive)}
    )
    assert _errors(response, "sle_archive") == [
        f"runs.zip:1: member '{OFFICE_B}/../../escape.csv' climbs out of the archive (..)"
    ]
    _assert_nothing_stored(media_root)


# --------------------------------------------------------------------------------------------
# Bad inputs: one rule each, shown next to the field, nothing stored


def _absolute_zip():
    return _zip({"/etc/passwd": b"root:x:0:0\n"})


BAD_FILES = [
    pytest.param(
        "trajectory",
        "trajectory",
        "traj.csv",
        b"timestamp x y theta\n1 0 0 0\n2 abc 0 0\n",
        "traj.csv:3: field 2 is not a number: 'abc' (the x column)",
        id="trajectory-non-numeric-field",
    ),
    pytest.param(
        "trajectory",
        "trajectory",
        "traj.csv",
        b"1235640000.0 0 0\n1235640000.1 0.1 0\n",
        "traj.csv:1: expected 4 columns (timestamp, x, y, theta) or 8 (TUM: timestamp, x, y, z, "
        "qx, qy, qz, qw), found 3",
        id="trajectory-without-theta",
    ),
    pytest.param(
        "trajectory",
        "trajectory",
        "traj.csv",
        b"0.1 1235640000.0 0 0\n0.2 1235640000.1 0 0\n0.3 1235640000.2 0 0\n",
        "traj.csv:1: field 1 does not look like a timestamp (0.1 is not Unix seconds) but field 2 "
        "does (Unix seconds, increasing from 1235640000.000000): the columns must be timestamp, "
        "x, y, theta (the timestamp first)",
        id="trajectory-x-first",
    ),
    pytest.param(
        "map",
        "features",
        "features.txt",
        b"c1 0 0\nc2 1\n",
        "features.txt:2: expected 3 columns (id, x, y), found 2",
        id="features-two-columns",
    ),
    pytest.param(
        "trajectory",
        "trajectory",
        "traj.csv",
        b"1 0 0 0\n2 nan 0 0\n",
        "traj.csv:2: field 2 is not a finite number (the x column)",
        id="trajectory-nan",
    ),
    pytest.param(
        "trajectory",
        "trajectory",
        "traj.csv",
        b"1 0 0 0\n2 0 0\n",
        "traj.csv:2: expected 4 columns (timestamp, x, y, theta), found 3",
        id="trajectory-wrong-column-count",
    ),
    pytest.param(
        "trajectory",
        "trajectory",
        "traj.csv",
        b"1 0 0 0\n2 0 0 0\n1.5 0 0 0\n",
        "traj.csv:3: timestamp 1.500000 does not increase after 2.000000 on the line before",
        id="trajectory-non-increasing-timestamps",
    ),
    pytest.param(
        "trajectory",
        "trajectory",
        "traj.csv",
        b"",
        "traj.csv:1: the file is empty",
        id="trajectory-empty",
    ),
    pytest.param(
        "trajectory",
        "trajectory",
        "traj.csv",
        b"timestamp x y theta\n",
        "traj.csv:1: only a header line, no data",
        id="trajectory-header-only",
    ),
    pytest.param(
        "map",
        "features",
        "features.txt",
        b"1 0 0\n2 1 1\n1 2 2\n",
        "features.txt:3: duplicate id 1 (first on line 1)",
        id="features-duplicate-id",
    ),
    pytest.param(
        "map",
        "associations",
        "assoc.txt",
        b"1 10\n2 11\n1 12\n",
        "assoc.txt:3: duplicate gt_id 1 (first on line 1)",
        id="associations-duplicate-gt-id",
    ),
    pytest.param(
        "trajectory",
        "rec",
        "rec.txt",
        b"0 0\n1 0.5\n2 0.4\n",
        "rec.txt:3: running time 0.400000 decreases after 0.500000 on the line before",
        id="rec-decreasing-running-time",
    ),
    pytest.param(
        "method",
        "algorithm",
        "algorithm.pdf",
        b"<!DOCTYPE html>\n<html><body><h1>My algorithm</h1></body></html>\n",
        "algorithm.pdf:1: HTML, SVG or XML is not accepted: give a PDF or plain text/Markdown",
        id="document-html-disguised-as-pdf",
    ),
    pytest.param(
        "method",
        "algorithm",
        "algorithm.pdf",
        b"\xef\xbb\xbf<html><body><h1>My algorithm</h1></body></html>\n",
        "algorithm.pdf:1: HTML, SVG or XML is not accepted: give a PDF or plain text/Markdown",
        id="document-html-behind-a-byte-order-mark",
    ),
    pytest.param(
        "method",
        "output_format",
        "format.md",
        b"# Output format\n\nOne pose a line.\n<script>alert('hi')</script>\n",
        "format.md:4: scripts and embedded objects are not accepted in documents",
        id="document-with-script",
    ),
    pytest.param(
        "method",
        "full_output",
        "output.tar.gz",
        _tar({"output/poses.txt": b"1 0 0 0\n", "../evil.txt": b"x"}),
        "output.tar.gz:1: member '../evil.txt' climbs out of the archive (..)",
        id="archive-dotdot-member",
    ),
    pytest.param(
        "method",
        "full_output",
        "output.zip",
        _absolute_zip(),
        "output.zip:1: member '/etc/passwd' has an absolute path",
        id="archive-absolute-path",
    ),
    pytest.param(
        "method",
        "full_output",
        "output.tar.gz",
        _tar({"output/poses.txt": b"1 0 0 0\n"}, links={"output/link": "/etc/passwd"}),
        "output.tar.gz:1: member 'output/link' is a link",
        id="archive-symlink-in-tar",
    ),
    pytest.param(
        "method",
        "full_output",
        "output.zip",
        _zip({"output/poses.txt": b"1 0 0 0\n", "output/inner.zip": _zip({"a.txt": b"a"})}),
        "output.zip:1: member 'output/inner.zip' is an archive: nested archives are not accepted",
        id="archive-nested",
    ),
    pytest.param(
        "method",
        "full_output",
        "output.zip",
        _zip({}),
        "output.zip:1: the archive is empty",
        id="archive-empty-zip",
    ),
]


@pytest.mark.parametrize(("step", "field", "name", "content", "message"), BAD_FILES)
def test_a_bad_file_is_refused_next_to_its_field(
    author, draft, media_root, step, field, name, content, message
):
    response = author.post(
        _edit(draft, step), {field: SimpleUploadedFile(name, content), "action": "continue"}
    )
    assert response.status_code == 200
    assert _errors(response, field) == [message]
    assert 'id="refused"' in response.content.decode()
    _assert_nothing_stored(media_root)


def test_a_zip_bomb_is_refused(author, draft, media_root):
    bomb = _zip_bomb()
    info = zipfile.ZipFile(io.BytesIO(bomb)).infolist()[0]
    assert info.file_size / info.compress_size > 200
    response = author.post(
        _edit(draft, "method"), {"full_output": SimpleUploadedFile("output.zip", bomb)}
    )
    assert _errors(response, "full_output") == [
        "output.zip:1: member 'zeros.bin' unpacks to more than 200× its size (a bomb?)"
    ]
    _assert_nothing_stored(media_root)


def test_a_file_above_the_size_cap_is_refused(author, draft, media_root, settings):
    settings.SUBMISSION_DATA_MAX_BYTES = 100
    content = b"".join(f"{t} 0.000 0.000 0.000\n".encode() for t in range(1, 11))
    assert len(content) > 100
    response = author.post(
        _edit(draft, "trajectory"), {"trajectory": SimpleUploadedFile("traj.csv", content)}
    )
    assert _errors(response, "trajectory") == [
        f"traj.csv:1: {len(content)} bytes is above the limit of 100 bytes for this item"
    ]
    _assert_nothing_stored(media_root)


def test_sensor_streams_not_in_the_dataset_are_refused(author, user):
    instance = BPInstance.objects.get(bp__key="laser", dataset__key=BICOCCA)
    response = author.post(
        reverse("submissions:new"),
        {**CONTACTS, "bp_instance": instance.pk, "sensor_streams": ["laser", "gps"]},
    )
    assert response.status_code == 200
    assert _errors(response, "sensor_streams") == [
        f"gps: not a sensor stream of {BICOCCA} (it has {BICOCCA_STREAMS})"
    ]
    assert not Submission.objects.exists()


def test_sensor_streams_not_in_the_dataset_leave_the_draft_unchanged(author, draft):
    response = author.post(
        _edit(draft, "details"),
        {
            **CONTACTS,
            "title": "Changed",
            "bp_instance": draft.bp_instance_id,
            "sensor_streams": ["gps"],
        },
    )
    assert _errors(response, "sensor_streams") == [
        f"gps: not a sensor stream of {BICOCCA} (it has {BICOCCA_STREAMS})"
    ]
    draft.refresh_from_db()
    assert draft.title == CONTACTS["title"]
    assert sorted(s.key for s in draft.sensor_streams.all()) == ["laser", "odometry"]


def test_the_valid_files_of_a_save_are_stored_when_another_is_refused(author, draft, media_root):
    response = author.post(
        _edit(draft, "trajectory"),
        {
            "trajectory": SimpleUploadedFile("traj.csv", b"1 0 0 0\n2 x 0 0\n"),
            "rec": SimpleUploadedFile("rec.txt", b"0 0\n1 0.5\n2 0.9\n"),
            "action": "continue",
        },
    )
    assert response.status_code == 200
    assert _errors(response, "trajectory") == [
        "traj.csv:2: field 2 is not a number: 'x' (the x column)"
    ]
    assert _errors(response, "rec") == []
    assert "The rest of this save was stored" in response.content.decode()
    assert [f.item for f in draft.files.all()] == [Item.REC]
    assert len(_stored_files(media_root)) == 1


def test_submit_is_refused_while_item_13_is_missing(
    author, user, laser, django_capture_on_commit_callbacks
):
    submission = _complete_draft(user, laser, skip={Item.TRAJECTORY})
    with django_capture_on_commit_callbacks(execute=False) as callbacks:
        response = author.post(reverse("submissions:submit", args=[submission.pk]))
    assert response.status_code == 200
    assert _errors(response, Item.TRAJECTORY) == ["item 13 is required: ATE is mandatory"]
    assert not callbacks
    submission.refresh_from_db()
    assert submission.status == Status.DRAFT and submission.submitted_at is None


def test_submit_is_refused_when_an_association_names_an_unknown_corner(
    author, user, laser, django_capture_on_commit_callbacks
):
    submission = _complete_draft(user, laser)
    feature_id = laser.features.split()[0].decode()
    submission_file_attach(
        submission=submission,
        user=user,
        item=Item.ASSOCIATIONS,
        upload=Upload("assoc.txt", f"# gt_id rec_id\n99999 {feature_id}\n".encode()),
    )
    with django_capture_on_commit_callbacks(execute=False) as callbacks:
        response = author.post(reverse("submissions:submit", args=[submission.pk]))
    assert response.status_code == 200
    [message] = _errors(response, Item.ASSOCIATIONS)
    assert message.startswith("assoc.txt:2: gt_id 99999 is not in ")
    assert not callbacks
    submission.refresh_from_db()
    assert submission.status == Status.DRAFT


def test_a_run_for_a_kidnap_timestamp_is_replaced_not_doubled(author, user, laser):
    submission = submission_create(owner=user, details=_details(dataset=OFFICE_A))
    run = laser.localization_runs[0]
    submission_run_attach(
        submission=submission,
        user=user,
        run=RunUpload(OFFICE_B, run.kidnap_timestamp, Upload("first.csv", run.trajectory)),
    )
    archive = _sle_zip(laser, runs=laser.localization_runs[:2])
    response = author.post(
        _edit(submission, "sle"), {"sle_archive": SimpleUploadedFile("runs.zip", archive)}
    )
    assert response.status_code == 302
    names = sorted(r.original_name for r in submission.localization_runs.all())
    assert len(names) == 2 and "first.csv" not in names
