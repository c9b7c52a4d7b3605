"""Benchmark Solutions through the API: creating one in one request or as a draft file by
file, the same refusals as the form, who sees and changes what (lists included), the BS's
scores and arrays, and the score table with the page's parameters."""

from __future__ import annotations

import html
import json
import re
from pathlib import Path

import pytest
from django.core.files.uploadedfile import SimpleUploadedFile
from django.urls import reverse

from scoring.models import Score
from scoring.selectors import current_scores, submission_scores
from submissions.models import LocalizationRun, Status, Submission, SubmissionFile
from tests.api.conftest import (
    ROLES,
    VISIBLE,
    client_for,
    details_json,
    error_of,
    multipart,
)

pytestmark = pytest.mark.django_db

SOLUTIONS = "/api/v1/solutions/"


def _url(submission, suffix: str = "") -> str:
    return f"{SOLUTIONS}{submission.pk}/{suffix}"


def _stored_files(media_root: Path) -> list[Path]:
    folder = media_root / "submissions"
    return sorted(p for p in folder.rglob("*") if p.is_file()) if folder.exists() else []


def _assert_nothing_stored(media_root: Path) -> None:
    assert Submission.objects.count() == 0
    assert SubmissionFile.objects.count() == 0
    assert LocalizationRun.objects.count() == 0
    assert _stored_files(media_root) == []


def _form_errors(response, name: str) -> list[str]:
    """The texts the submission form shows next to field `name` (as tests/submissions do)."""
    content = response.content.decode()
    match = re.search(rf'<ul class="errorlist" id="id_{name}_error">(.*?)</ul>', content, re.S)
    if match is None:
        return []
    return [html.unescape(item) for item in re.findall(r"<li>(.*?)</li>", match.group(1), re.S)]


# --------------------------------------------------------------------------------------------
# Creating a BS


def test_one_multipart_request_creates_and_queues_a_complete_bs(users, laser, capture, settings):
    owner = client_for(users["owner"])
    with capture() as callbacks:
        response = owner.post(SOLUTIONS, multipart(laser, details_json(laser)), format="multipart")
    assert response.status_code == 201, response.json()
    assert callbacks, "the scoring task is sent once the transaction commits"
    body = response.json()
    submission = Submission.objects.get(pk=body["id"])
    assert response["Location"] == f"/api/v1/solutions/{submission.pk}/"
    assert body["status"] == submission.status == Status.QUEUED
    assert body["published"] is False and body["is_owner"] is True
    assert (body["bp"], body["dataset"], body["location"]) == (
        "laser",
        laser.dataset_key,
        "demo-office",
    )
    assert body["submitted_at"] is not None and body["scores"] == {} and body["missing"] == []
    assert body["details"]["authors"] == ["Ada Lovelace", "Alan Turing"]
    assert body["details"]["rt"] == {
        "source": "value",
        "x": laser.rt.x,
        "y": laser.rt.y,
        "theta": laser.rt.theta,
    }
    uploads = laser.uploads()
    assert set(body["items"]) == set(uploads)
    for item, (name, content) in uploads.items():
        record = submission.files.get(item=item)
        assert body["items"][item]["name"] == name
        assert body["items"][item]["size"] == len(content)
        with record.file.open("rb") as stored:
            assert stored.read() == content
    runs = list(submission.localization_runs.order_by("kidnap"))
    assert [(r.dataset.key, r.kidnap) for r in runs] == [
        (r.dataset_key, r.kidnap_timestamp) for r in laser.localization_runs
    ]
    assert [r["name"] for r in body["runs"]] == [
        f"run{i:02d}.csv" for i in range(len(laser.localization_runs))
    ]
    # The download links of the answer give the files back.
    trajectory = owner.get(body["items"]["trajectory"]["download_url"])
    assert trajectory.status_code == 200
    assert b"".join(trajectory.streaming_content) == laser.trajectory
    run = owner.get(body["runs"][0]["download_url"])
    assert b"".join(run.streaming_content) == laser.localization_runs[0].trajectory


def test_a_draft_filled_file_by_file_then_submitted(users, laser, capture):
    owner = client_for(users["owner"])
    details = details_json(laser, draft=True)
    response = owner.post(
        SOLUTIONS,
        {
            "details": json.dumps(details),
            "trajectory": SimpleUploadedFile("trajectory.csv", laser.trajectory),
        },
        format="multipart",
    )
    assert response.status_code == 201, response.json()
    draft = Submission.objects.get(pk=response.json()["id"])
    assert draft.status == Status.DRAFT and list(draft.files.values_list("item", flat=True)) == [
        "trajectory"
    ]
    missing = {entry["item"] for entry in response.json()["missing"]}
    assert {"algorithm", "rec", "full_output"} <= missing
    assert "trajectory" not in missing

    # Submitting too early says what is missing, with the form's words.
    with capture():
        early = owner.post(_url(draft, "submit/"))
    assert early.status_code == 400
    assert error_of(early)["code"] == "incomplete"
    assert error_of(early)["field"] == "algorithm"
    assert error_of(early)["message"] == "item 5 is required"

    for item, (name, content) in laser.uploads().items():
        if item == "trajectory":
            continue
        put = owner.put(
            _url(draft, f"files/{item}/"),
            {"file": SimpleUploadedFile(name, content)},
            format="multipart",
        )
        assert put.status_code == 200, put.json()
        assert put.json()["item"] == item and put.json()["size"] == len(content)
    for index, run in enumerate(laser.localization_runs):
        posted = owner.post(
            _url(draft, "runs/"),
            {
                "file": SimpleUploadedFile(f"run{index}.csv", run.trajectory),
                "dataset": run.dataset_key,
                "kidnap": repr(run.kidnap_timestamp),
            },
            format="multipart",
        )
        assert posted.status_code == 201, posted.json()
        assert posted.json()["dataset"] == run.dataset_key
    assert len(owner.get(_url(draft, "runs/")).json()) == len(laser.localization_runs)

    # A file replaced in the draft: the new one is stored, the old one goes.
    again = owner.put(
        _url(draft, "files/algorithm/"),
        {"file": SimpleUploadedFile("algorithm-v2.md", b"# Algorithm\n\nVersion 2.\n")},
        format="multipart",
    )
    assert again.status_code == 200
    assert draft.files.get(item="algorithm").original_name == "algorithm-v2.md"

    with capture() as callbacks:
        submitted = owner.post(_url(draft, "submit/"))
    assert submitted.status_code == 200, submitted.json()
    assert callbacks
    assert submitted.json()["status"] == Status.QUEUED
    draft.refresh_from_db()
    assert draft.status == Status.QUEUED and draft.submitted_at is not None
    # A submitted BS is no longer a draft: its files stay as they are.
    late = owner.put(
        _url(draft, "files/algorithm/"),
        {"file": SimpleUploadedFile("a.md", b"# late\n")},
        format="multipart",
    )
    assert late.status_code == 409 and error_of(late)["code"] == "not_draft"


def test_details_may_come_as_a_json_file_part(users, laser):
    owner = client_for(users["owner"])
    details = json.dumps(details_json(laser, draft=True)).encode()
    response = owner.post(
        SOLUTIONS,
        {"details": SimpleUploadedFile("details.json", details, "application/json")},
        format="multipart",
    )
    assert response.status_code == 201, response.json()
    assert Submission.objects.get().status == Status.DRAFT


def test_a_draft_s_details_change_by_patch(users, world):
    owner = client_for(users["owner"])
    response = owner.patch(
        _url(world.draft), {"title": "Renamed", "authors": ["Grace Hopper"]}, format="json"
    )
    assert response.status_code == 200, response.json()
    assert response.json()["details"]["title"] == "Renamed"
    world.draft.refresh_from_db()
    assert (world.draft.title, world.draft.authors) == ("Renamed", ["Grace Hopper"])
    # The services' rules, with their texts and the API's field names.
    empty = owner.patch(_url(world.draft), {"sensors": []}, format="json")
    assert empty.status_code == 400
    assert error_of(empty) == {
        "code": "invalid",
        "message": "name the sensor streams the BS used",
        "field": "sensors",
        "file": None,
        "line": None,
        "reason": None,
    }
    assert owner.patch(_url(world.hidden), {"title": "x"}, format="json").status_code == 409
    for role, on_draft, on_hidden in (
        ("anonymous", 401, 401),
        ("other", 404, 404),
        ("reviewer", 404, 403),  # reviewers see a hidden BS, and change nothing
        ("staff", 404, 403),
    ):
        client = client_for(users[role])
        assert client.patch(_url(world.draft), {"title": "x"}, format="json").status_code == (
            on_draft
        ), role
        assert client.patch(_url(world.hidden), {"title": "x"}, format="json").status_code == (
            on_hidden
        ), role
    world.hidden.refresh_from_db()
    assert world.hidden.title == "Owner's hidden BS"


# --------------------------------------------------------------------------------------------
# Refusals: the form's texts, one shape, nothing stored

BAD_TRAJECTORIES = [
    pytest.param(
        b"timestamp x y theta\n1 0 0 0\n2 abc 0 0\n",
        3,
        "field 2 is not a number: 'abc' (the x column)",
        id="non-numeric",
    ),
    pytest.param(
        b"1 0 0 0\n2 nan 0 0\n", 2, "field 2 is not a finite number (the x column)", id="nan"
    ),
    pytest.param(
        b"1235640000.0 0 0\n1235640000.1 0.1 0\n",
        1,
        "expected 4 columns (timestamp, x, y, theta) or 8 (TUM: timestamp, x, y, z, qx, qy, qz, "
        "qw), found 3",
        id="no-theta",
    ),
    pytest.param(b"", 1, "the file is empty", id="empty"),
]


@pytest.mark.parametrize(("content", "line", "reason"), BAD_TRAJECTORIES)
def test_a_bad_trajectory_is_refused_with_the_form_s_text_and_nothing_is_stored(
    users, laser, capture, settings, client, content, line, reason
):
    owner = client_for(users["owner"])
    body = multipart(laser, details_json(laser), trajectory=SimpleUploadedFile("traj.csv", content))
    with capture():
        response = owner.post(SOLUTIONS, body, format="multipart")
    assert response.status_code == 400
    error = error_of(response)
    assert error == {
        "code": "bad_file",
        "message": f"traj.csv:{line}: {reason}",
        "field": "trajectory",
        "file": "traj.csv",
        "line": line,
        "reason": reason,
    }
    _assert_nothing_stored(settings.MEDIA_ROOT)

    # The submission form shows the same text for the same file.
    draft_response = owner.post(
        SOLUTIONS, {"details": json.dumps(details_json(laser, draft=True))}, format="multipart"
    )
    draft = Submission.objects.get(pk=draft_response.json()["id"])
    client.force_login(users["owner"])
    page = client.post(
        reverse("submissions:edit", args=[draft.pk, "trajectory"]),
        {"trajectory": SimpleUploadedFile("traj.csv", content), "action": "save"},
    )
    assert _form_errors(page, "trajectory") == [error["message"]]
    # And the draft's file endpoint too; the draft keeps no trajectory.
    put = owner.put(
        _url(draft, "files/trajectory/"),
        {"file": SimpleUploadedFile("traj.csv", content)},
        format="multipart",
    )
    assert put.status_code == 400 and error_of(put) == error
    assert not draft.files.filter(item="trajectory").exists()


def test_a_bad_run_is_refused_naming_its_field(users, laser, capture, settings):
    owner = client_for(users["owner"])
    body = multipart(
        laser, details_json(laser), sle_run_1=SimpleUploadedFile("run01.csv", b"1 0 0\n")
    )
    with capture():
        response = owner.post(SOLUTIONS, body, format="multipart")
    assert response.status_code == 400
    error = error_of(response)
    assert (error["code"], error["field"], error["file"], error["line"]) == (
        "bad_file",
        "sle_run_1",
        "run01.csv",
        1,
    )
    assert error["message"] == f"run01.csv:1: {error['reason']}"
    _assert_nothing_stored(settings.MEDIA_ROOT)


def test_a_bad_document_in_a_draft_request_leaves_nothing_behind(users, laser, settings):
    owner = client_for(users["owner"])
    body = multipart(
        laser,
        details_json(laser, draft=True),
        algorithm=SimpleUploadedFile("algo.html", b"<html><script>x()</script></html>"),
    )
    response = owner.post(SOLUTIONS, body, format="multipart")
    assert response.status_code == 400
    error = error_of(response)
    assert (error["code"], error["field"], error["file"], error["line"]) == (
        "bad_file",
        "algorithm",
        "algo.html",
        1,
    )
    _assert_nothing_stored(settings.MEDIA_ROOT)


@pytest.mark.parametrize(
    ("changes", "field", "message"),
    [
        ({"title": "  "}, "title", "item 1: the BS needs a title"),
        ({"authors": []}, "authors", "item 2: name at least one author"),
        (
            {"corresponding": {"name": "", "email": ""}},
            "corresponding.email",
            "item 3: the corresponding author's name and email are required",
        ),
        (
            {"faculty": {"name": "Babbage", "email": ""}},
            "faculty.email",
            "item 3: give both the faculty person's name and email, or neither",
        ),
        (
            {"rt": {"source": "value"}},
            "rt",
            "item 15: an RT given as a value needs x, y and theta",
        ),
        (
            {"sensors": ["monocular"]},
            "sensors",
            "Laser SLAM uses imu, laser, odometry only: monocular belongs to another BP "
            "(Multisensor SLAM combines streams)",
        ),
        ({"mapping_gt_version": 99}, "mapping_gt_version", None),
        (
            {"title": "A\x1b[2JB"},
            "title",
            "item 1: the title: holds the control character U+001B (ESC) at character 2; "
            "control and bidirectional-override characters are not allowed",
        ),
        ({"title": "Benign\r=cmd"}, "title", None),
        ({"authors": ["Ada", "\u202eAlan"]}, "authors", None),
        (
            {"corresponding": {"name": "Ada\x07", "email": "ada@example.org"}},
            "corresponding.name",
            None,
        ),
        ({"faculty": {"name": "Babbage\x9b", "email": "b@example.org"}}, "faculty.name", None),
    ],
)
def test_the_services_rules_refuse_details_with_their_texts(
    users, laser, capture, settings, changes, field, message
):
    owner = client_for(users["owner"])
    with capture():
        response = owner.post(
            SOLUTIONS, multipart(laser, details_json(laser, **changes)), format="multipart"
        )
    assert response.status_code == 400, response.json()
    error = error_of(response)
    assert error["field"] == field
    if message is not None:
        assert error["message"] == message
    _assert_nothing_stored(settings.MEDIA_ROOT)


@pytest.mark.parametrize(
    ("body", "field"),
    [
        ({"details": "{not json"}, "details"),
        ({}, "details"),
        ({"details": json.dumps({"title": "x"})}, "authors"),
        ({"details": "UNKNOWN_KEY"}, "colour"),
        ({"details": "BAD_BP"}, "bp"),
        ({"details": "BAD_RT"}, "rt.x"),
        ({"details": "DRAFT", "spaceship": SimpleUploadedFile("a.txt", b"x")}, "spaceship"),
        ({"details": "DRAFT", "comment": "hello"}, "comment"),
        ({"details": "DRAFT", "sle_runs": "[{}]"}, "sle_runs.0.dataset"),
        ({"details": "DRAFT", "sle_run_0": SimpleUploadedFile("r.csv", b"1 0 0 0\n")}, "sle_runs"),
    ],
)
def test_malformed_requests_are_refused_with_the_field(users, laser, settings, body, field):
    owner = client_for(users["owner"])
    placeholders = {
        "UNKNOWN_KEY": details_json(laser, colour="blue"),
        "BAD_BP": details_json(laser, bp="laser", dataset="Nowhere_2000-01-01"),
        "BAD_RT": details_json(laser, rt={"source": "value", "x": "east", "y": 0, "theta": 0}),
        "DRAFT": details_json(laser, draft=True),
    }
    if body.get("details") in placeholders:
        body = {**body, "details": json.dumps(placeholders[body["details"]])}
    response = owner.post(SOLUTIONS, body, format="multipart")
    assert response.status_code == 400, response.json()
    assert error_of(response)["field"] == field
    _assert_nothing_stored(settings.MEDIA_ROOT)


def test_an_incomplete_bs_is_refused_whole(users, laser, capture, settings):
    owner = client_for(users["owner"])
    with capture():
        response = owner.post(
            SOLUTIONS, multipart(laser, details_json(laser), rec=None), format="multipart"
        )
    assert response.status_code == 400
    assert error_of(response)["code"] == "incomplete"
    assert error_of(response)["field"] == "rec"
    assert error_of(response)["message"] == "the REC file is required: REC is mandatory"
    _assert_nothing_stored(settings.MEDIA_ROOT)


def test_writes_need_an_account(laser, settings):
    anonymous = client_for()
    response = anonymous.post(SOLUTIONS, multipart(laser, details_json(laser)), format="multipart")
    assert response.status_code == 401
    assert error_of(response)["code"] == "not_authenticated"
    assert response["WWW-Authenticate"] == "Token"
    _assert_nothing_stored(settings.MEDIA_ROOT)


# --------------------------------------------------------------------------------------------
# Who sees what: detail, status, files, lists


def test_every_role_sees_exactly_its_bss_in_the_list(clients, world):
    ids = {name: bs.pk for name, bs in world.by_name().items()}
    for role in ROLES:
        response = clients[role].get(SOLUTIONS)
        assert response.status_code == 200, role
        listed = {entry["id"] for entry in response.json()["results"]}
        assert listed == {ids[name] for name in VISIBLE[role]}, role
        assert response.json()["count"] == len(VISIBLE[role]), role
        # Filters narrow the same visible set; they never widen it.
        for status, names in (
            ("scored", {"hidden", "published"}),
            ("draft", {"draft", "others_draft"}),
        ):
            found = clients[role].get(SOLUTIONS, {"status": status}).json()["results"]
            assert {e["id"] for e in found} == {ids[n] for n in VISIBLE[role] & names}, role
    # ?mine=1: one's own BSs, drafts included.
    own = {
        "other": {world.others_draft.pk},
        "owner": {world.draft.pk, world.hidden.pk, world.published.pk},
        "reviewer": set(),
        "staff": set(),
    }
    for role, expected in own.items():
        response = clients[role].get(SOLUTIONS, {"mine": "1"})
        assert {entry["id"] for entry in response.json()["results"]} == expected, role


def test_mine_needs_an_account(world):
    response = client_for().get(SOLUTIONS, {"mine": "1"})
    assert response.status_code == 401


def test_the_list_is_paginated(users, world):
    owner = client_for(users["owner"])
    first = owner.get(SOLUTIONS, {"size": 2}).json()
    assert first["count"] == 3 and len(first["results"]) == 2 and first["next"]
    second = owner.get(first["next"]).json()
    assert len(second["results"]) == 1 and second["next"] is None
    assert owner.get(SOLUTIONS, {"page": 9}).status_code == 404


def test_detail_status_files_and_arrays_follow_the_object_permissions(clients, world):
    for role, name, submission in (
        (role, name, bs) for role in ROLES for name, bs in world.by_name().items()
    ):
        client = clients[role]
        visible = name in VISIBLE[role]
        for suffix in ("", "status/", "runs/"):
            response = client.get(_url(submission, suffix))
            assert response.status_code == (200 if visible else 404), (role, name, suffix)
            if not visible:
                assert error_of(response)["code"] == "not_found"
        download = client.get(_url(submission, "files/trajectory/"))
        has_file = submission.files.filter(item="trajectory").exists()
        assert download.status_code == (200 if visible and has_file else 404), name
        for run in submission.localization_runs.all()[:1]:
            assert client.get(_url(submission, f"runs/{run.pk}/")).status_code == (
                200 if visible else 404
            )
        for score in Score.objects.filter(submission=submission)[:1]:
            arrays = client.get(_url(submission, f"scores/{score.pk}/arrays/"))
            assert arrays.status_code == (200 if visible else 404), name


def test_files_download_whatever_the_accept_header(clients, world, laser):
    response = clients["anonymous"].get(
        _url(world.published, "files/trajectory/"), HTTP_ACCEPT="application/octet-stream"
    )
    assert response.status_code == 200
    assert response["Content-Type"] == "text/plain; charset=utf-8"
    assert response["Content-Disposition"] == 'attachment; filename="trajectory.csv"'
    assert b"".join(response.streaming_content) == laser.trajectory
    missing = clients["owner"].get(
        _url(world.draft, "files/trajectory/"), HTTP_ACCEPT="application/octet-stream"
    )
    assert missing.status_code == 404 and error_of(missing)["code"] == "not_found"


def test_a_hidden_bs_and_a_draft_are_the_same_404_as_a_missing_one(clients, world):
    missing = clients["other"].get(f"{SOLUTIONS}999999/")
    hidden = clients["other"].get(_url(world.hidden))
    assert error_of(missing) == error_of(hidden)
    huge = clients["other"].get(f"{SOLUTIONS}{2**70}/")
    assert huge.status_code == 404


def test_a_published_bs_carries_its_citation_and_a_hidden_one_none(clients, world, settings):
    settings.PORTAL_URL = "https://rawseeds.example.org"
    body = clients["anonymous"].get(_url(world.published)).json()
    citation = body["citation"]
    page = "https://rawseeds.example.org" + world.published.get_absolute_url()
    assert citation["url"] == page and citation["text"].endswith(page)
    assert citation["bibtex"].startswith(f"@misc{{{citation['key']},")
    engines = {h["engine_version"] for h in body["score_history"] if h["current"]}
    assert citation["engine_versions"] == sorted(engines)
    current = current_scores(submission_scores(world.published)).values()
    versions = sorted({str(v) for score in current for v in score.gt_versions.all()})
    assert versions and citation["gt_versions"] == versions
    assert clients["owner"].get(_url(world.hidden)).json()["citation"] is None


# --------------------------------------------------------------------------------------------
# Who changes what: every role tries, the owner last (the only one who may)

WRITERS = ("anonymous", "other", "reviewer", "staff", "owner")


def test_publishing_a_hidden_bs(clients, world):
    expected = {"anonymous": 401, "other": 404, "reviewer": 403, "staff": 403, "owner": 200}
    for role in WRITERS:
        response = clients[role].post(_url(world.hidden, "publish/"))
        assert response.status_code == expected[role], role
        world.hidden.refresh_from_db()
        assert world.hidden.published is (role == "owner"), role
    assert response.json()["published"] is True
    listed = {e["id"] for e in client_for().get(SOLUTIONS).json()["results"]}
    assert world.hidden.pk in listed  # anonymous readers see it now


def test_hiding_a_published_bs(clients, world):
    expected = {"anonymous": 401, "other": 403, "reviewer": 403, "staff": 403, "owner": 200}
    for role in WRITERS:
        response = clients[role].post(_url(world.published, "hide/"))
        assert response.status_code == expected[role], role
        world.published.refresh_from_db()
        assert world.published.published is (role != "owner"), role
        if expected[role] == 403:
            assert error_of(response) == {
                "code": "permission_denied",
                "message": "only the author of a BS may change it",
                "field": None,
                "file": None,
                "line": None,
                "reason": None,
            }
    listed = {e["id"] for e in client_for().get(SOLUTIONS).json()["results"]}
    assert world.published.pk not in listed


def test_uploading_into_submitting_and_deleting_a_draft(clients, world, laser, capture):
    refused = {"anonymous": 401, "other": 404, "reviewer": 404, "staff": 404}
    for role in WRITERS:
        upload = clients[role].put(
            _url(world.draft, "files/trajectory/"),
            {"file": SimpleUploadedFile("trajectory.csv", laser.trajectory)},
            format="multipart",
        )
        assert upload.status_code == refused.get(role, 200), role
        assert world.draft.files.filter(item="trajectory").exists() is (role == "owner")
    run = laser.localization_runs[0]
    for role in WRITERS:
        posted = clients[role].post(
            _url(world.draft, "runs/"),
            {
                "file": SimpleUploadedFile("run.csv", run.trajectory),
                "dataset": run.dataset_key,
                "kidnap": repr(run.kidnap_timestamp),
            },
            format="multipart",
        )
        assert posted.status_code == refused.get(role, 201), role
        assert world.draft.localization_runs.exists() is (role == "owner"), role
    for role in refused:
        with capture():
            submit = clients[role].post(_url(world.draft, "submit/"))
        assert submit.status_code == refused[role], role
        world.draft.refresh_from_db()
        assert world.draft.status == Status.DRAFT
    for role in WRITERS:
        delete = clients[role].delete(_url(world.draft))
        assert delete.status_code == refused.get(role, 204), role
        assert Submission.objects.filter(pk=world.draft.pk).exists() is (role != "owner")
    assert not SubmissionFile.objects.filter(submission_id=world.draft.pk).exists()


def test_states_refuse_what_they_do_not_allow(users, world, laser, capture):
    owner = client_for(users["owner"])
    delete = owner.delete(_url(world.hidden))
    assert delete.status_code == 409 and error_of(delete)["code"] == "not_draft"
    with capture():
        resubmit = owner.post(_url(world.published, "submit/"))
    assert resubmit.status_code == 409
    publish_draft = owner.post(_url(world.draft, "publish/"))
    assert publish_draft.status_code == 409 and error_of(publish_draft)["code"] == "not_scored"
    unknown_item = owner.put(
        _url(world.draft, "files/spaceship/"),
        {"file": SimpleUploadedFile("a.txt", b"x")},
        format="multipart",
    )
    assert unknown_item.status_code == 404
    run = owner.post(
        _url(world.draft, "runs/"),
        {
            "file": SimpleUploadedFile("run.csv", laser.localization_runs[0].trajectory),
            "dataset": laser.dataset_key,  # the map's own dataset: not a localization one
            "kidnap": "1",
        },
        format="multipart",
    )
    assert run.status_code == 400 and error_of(run)["field"] == "sle_runs"


# --------------------------------------------------------------------------------------------
# Scores and arrays


def test_a_scored_bs_has_its_headline_scores_as_the_engine_prints_them(users, world):
    response = client_for().get(_url(world.published))
    assert response.status_code == 200
    body = response.json()
    expected_keys = {
        "id",
        "title",
        "authors",
        "status",
        "published",
        "bp",
        "dataset",
        "location",
        "created_at",
        "updated_at",
        "submitted_at",
        "scored_at",
        "failure",
        "failure_notice",
        "copied_from",
        "current_measure",
        "attempts",
        "items",
        "scores",
        "scores_by_source",
        "details",
        "runs",
        "missing",
        "score_history",
        "robots",
        "citation",
        "is_owner",
        "url",
        "page_url",
    }
    assert set(body) == expected_keys
    assert body["status"] == "scored" and body["is_owner"] is False
    assert list(body["scores"]) == ["ate", "rpe", "me", "sle", "rec"]
    for measure, entry in body["scores"].items():
        score = Score.objects.get(pk=entry["score_id"])
        assert score.measure == measure and score.headline
        summary = {k: v for k, v in entry.items() if k in score.summary}
        assert summary == score.summary  # exactly the engine's summary
        assert entry["engine_version"] == score.engine_version
        assert entry["error"] is None
        assert [
            {key: ref[key] for key in ("series", "number", "id")} for ref in entry["gt_versions"]
        ] == [
            {"series": v.series_id, "number": v.number, "id": v.pk}
            for v in sorted(score.gt_versions.all(), key=lambda v: (v.series.kind, v.pk))
        ]
        for ref, version in zip(
            entry["gt_versions"],
            sorted(score.gt_versions.all(), key=lambda v: (v.series.kind, v.pk)),
            strict=True,
        ):
            assert ref["kind"] == version.series.kind
            assert ref["subject"] == version.series.subject.key
            assert ref["label"].startswith(version.series.subject.key + " ")
            assert ref["label"].endswith(f" v{version.number}")
        assert bool(entry["gt_versions"]) is (measure != "rec")  # REC needs no ground truth
    assert body["scores"]["ate"]["gt_source"] == "groundtruth"
    pose = [ref for ref in body["scores"]["ate"]["gt_versions"] if ref["kind"] == "pose"]
    assert [ref["label"] for ref in pose] == [
        f"{world.published.bp_instance.dataset.key} GROUNDTRUTH poseGT v{pose[0]['number']}"
    ]
    assert body["scores"]["ate"]["translation"]["mean"] < 0.1
    current = {e["score_id"] for e in body["score_history"] if e["current"]}
    assert current == {entry["score_id"] for entry in body["scores"].values()}


def test_arrays_of_a_score(users, world):
    ate = world.published.scores.get(measure="ate", headline=True)
    response = client_for().get(_url(world.published, f"scores/{ate.pk}/arrays/"))
    assert response.status_code == 200
    arrays = response.json()
    assert {"t", "errors", "estimate_xy"} <= set(arrays)
    assert len(arrays["t"]) == len(arrays["errors"]) == ate.summary["coverage"]["scored"]
    assert all(len(row) == 2 for row in arrays["estimate_xy"][:10])
    other_bs = world.hidden.scores.first()
    wrong = client_for().get(_url(world.published, f"scores/{other_bs.pk}/arrays/"))
    assert wrong.status_code == 404  # a score of another BS, through this one


def test_status_is_the_polling_shape(users, world):
    response = client_for(users["owner"]).get(_url(world.hidden, "status/"))
    assert response.json() == {
        "id": world.hidden.pk,
        "status": "scored",
        "current_measure": "",
        "attempts": 1,
        "failure": "",
        "message": "",
    }


def test_a_failed_bs_s_status_says_no_retry_is_coming(users, world):
    Submission.objects.filter(pk=world.hidden.pk).update(
        status=Status.FAILED, failure="ATE: no ground-truth timestamp falls inside\nREC: empty."
    )
    owner = client_for(users["owner"])
    status = owner.get(_url(world.hidden, "status/")).json()
    assert status["status"] == "failed" and status["attempts"] == 1
    assert status["message"] == (
        "Scoring failed: ATE: no ground-truth timestamp falls inside; REC: empty. It will "
        "not be retried; copy it into a new draft, fix the files and submit again."
    )
    assert owner.get(_url(world.hidden)).json()["failure_notice"] == status["message"]


# --------------------------------------------------------------------------------------------
# Copy into a new draft


def test_copying_a_bs_answers_201_with_the_new_draft(clients, users, world):
    Submission.objects.filter(pk=world.hidden.pk).update(status=Status.FAILED, failure="ATE: x")
    before = clients["owner"].get(_url(world.hidden)).json()
    response = clients["owner"].post(_url(world.hidden, "copy/"))
    assert response.status_code == 201, response.json()
    draft = response.json()
    assert response["Location"] == reverse("api:solution", args=[draft["id"]])
    assert draft["id"] != world.hidden.pk
    assert (draft["status"], draft["copied_from"], draft["is_owner"]) == (
        "draft",
        world.hidden.pk,
        True,
    )
    assert draft["details"] == before["details"]
    assert {item: f["sha256"] for item, f in draft["items"].items()} == {
        item: f["sha256"] for item, f in before["items"].items()
    }
    assert [(r["dataset"], r["kidnap"], r["sha256"]) for r in draft["runs"]] == [
        (r["dataset"], r["kidnap"], r["sha256"]) for r in before["runs"]
    ]
    assert draft["scores"] == {} and draft["missing"] == []
    assert clients["owner"].get(_url(world.hidden)).json() == before  # unchanged
    copied = clients["owner"].get(draft["items"]["trajectory"]["download_url"])
    original = clients["owner"].get(before["items"]["trajectory"]["download_url"])
    assert b"".join(copied.streaming_content) == b"".join(original.streaming_content)


def test_only_the_owner_copies_others_get_403_or_404(clients, world):
    expected = {
        "hidden": {"anonymous": 401, "other": 404, "reviewer": 403, "staff": 403},
        "published": {"anonymous": 401, "other": 403, "reviewer": 403, "staff": 403},
    }
    count = Submission.objects.count()
    for kind, answers in expected.items():
        for role, code in answers.items():
            response = clients[role].post(_url(getattr(world, kind), "copy/"))
            assert response.status_code == code, (kind, role)
    assert Submission.objects.count() == count


def test_a_draft_or_a_queued_bs_is_a_conflict(clients, world):
    response = clients["owner"].post(_url(world.draft, "copy/"))
    assert response.status_code == 409
    assert error_of(response)["code"] == "not_copyable"
    Submission.objects.filter(pk=world.hidden.pk).update(status=Status.QUEUED)
    response = clients["owner"].post(_url(world.hidden, "copy/"))
    assert response.status_code == 409
    assert error_of(response)["message"] == ("the BS is queued: wait until its scoring has ended")


def test_details_with_two_problems_list_both(users, laser, capture, settings):
    changes = {"faculty": {"name": "Babbage", "email": ""}, "sensors": ["monocular"]}
    with capture():
        response = client_for(users["owner"]).post(
            SOLUTIONS, multipart(laser, details_json(laser, **changes)), format="multipart"
        )
    assert response.status_code == 400
    error = response.json()["error"]
    assert error["errors"] == [
        {
            "field": "faculty.email",
            "message": "item 3: give both the faculty person's name and email, or neither",
        },
        {
            "field": "sensors",
            "message": "Laser SLAM uses imu, laser, odometry only: monocular belongs to "
            "another BP (Multisensor SLAM combines streams)",
        },
    ]
    assert error["field"] == "faculty.email"
    assert error["message"] == "; ".join(e["message"] for e in error["errors"])
    _assert_nothing_stored(settings.MEDIA_ROOT)


# --------------------------------------------------------------------------------------------
# The score table


def test_the_table_shows_what_each_role_may_see(clients, world):
    scored = {world.hidden.pk: True, world.published.pk: False}  # id → hidden
    for role in ROLES:
        response = clients[role].get("/api/v1/table/")
        assert response.status_code == 200
        rows = {row["submission_id"]: row for row in response.json()["rows"]}
        visible = {
            bs.pk
            for name, bs in world.by_name().items()
            if name in VISIBLE[role] and bs.pk in scored
        }
        assert set(rows) == visible, role
        assert all(rows[pk]["hidden"] is scored[pk] for pk in rows), role


def test_the_table_takes_the_page_s_parameters_and_answers_its_json(clients, users, world, client):
    query = {"group": ["dataset", "bp"], "sort": "-ate_mean", "bp": "laser", "size": "1"}
    response = clients["owner"].get("/api/v1/table/", query)
    assert response.status_code == 200, response.json()
    body = response.json()
    assert body["view"] == {
        "group_by": ["dataset", "bp"],
        "sort": "-ate_mean",
        "filters": {"bp": "laser"},
        "source": None,
    }
    assert body["total"] == 2 and len(body["rows"]) == 1 and body["num_pages"] == 2
    assert body["groups"][0]["field"] == "dataset" and body["groups"][0]["groups"][0]["count"] == 2
    # The page's own JSON export of the same view, same user: the same rows and groups.
    client.force_login(users["owner"])
    page = client.get("/table/", {**query, "format": "json"})
    exported = json.loads(b"".join(page.streaming_content))  # exports stream (issue #15)
    assert exported["groups"] == body["groups"] and exported["best"] == body["best"]
    assert [r["submission_id"] for r in exported["rows"]][:1] == [
        r["submission_id"] for r in body["rows"]
    ]


@pytest.mark.parametrize(
    ("query", "field"),
    [
        ({"group": "colour"}, "group"),
        ({"sort": "nonsense"}, "sort"),
        ({"bp": "nope"}, "bp"),
        ({"size": "0"}, "size"),
        ({"page": "abc"}, "page"),
        ({"colour": "blue"}, "colour"),
        ({"format": "csv"}, "format"),
        ({"text": "a\x00b"}, "text"),
    ],
)
def test_a_bad_table_parameter_is_a_400_naming_it(clients, query, field, seeded):
    response = clients["anonymous"].get("/api/v1/table/", query)
    assert response.status_code == 400
    assert error_of(response)["code"] == "invalid_parameter"
    assert error_of(response)["field"] == field


def test_a_draft_holding_a_control_character_from_before_is_not_submitted(users, laser, capture):
    owner = client_for(users["owner"])
    body = multipart(laser, details_json(laser, draft=True))
    pk = owner.post(SOLUTIONS, body, format="multipart").json()["id"]
    # Stored before text items were checked (or copied from such a BS).
    Submission.objects.filter(pk=pk).update(title="Benign\x1b]0;owned\x07")
    with capture() as sent:
        response = owner.post(f"{SOLUTIONS}{pk}/submit/")
    assert response.status_code == 400
    error = error_of(response)
    assert error["field"] == "title" and "U+001B (ESC)" in error["message"]
    assert Submission.objects.get(pk=pk).status == Status.DRAFT and not sent


def test_a_scored_bs_is_answered_in_queries_that_do_not_grow_with_its_scores(
    users, world, django_assert_max_num_queries
):
    from django.db import connection
    from django.test.utils import CaptureQueriesContext

    api = client_for(users["owner"])

    def queries() -> int:
        with CaptureQueriesContext(connection) as captured:
            assert api.get(_url(world.published)).status_code == 200
        return len(captured)

    queries()  # the first request of a client reads what later ones find cached
    first = queries()
    # An older copy of every score, as a re-scoring leaves them: the history doubles.
    for score in list(world.published.scores.all()):
        versions = list(score.gt_versions.all())
        score.pk = None
        score.headline = False
        score.engine_version = f"{score.engine_version}-older"  # one score per engine
        score.save()
        score.gt_versions.set(versions)
    body = api.get(_url(world.published)).json()
    assert len(body["score_history"]) == 2 * world.published.scores.filter(headline=True).count()
    assert queries() == first
    with django_assert_max_num_queries(24):
        api.get(_url(world.published))
