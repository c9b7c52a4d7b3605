"""Fixtures of the API tests: users in every role, a token-authenticated client per user, the
demo benchmark and BSs in every state (made and scored through the services, in process)."""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Callable
from dataclasses import dataclass

import pytest
from django.core.cache import cache
from django.core.files.uploadedfile import SimpleUploadedFile
from rest_framework.test import APIClient
from rest_framework.throttling import SimpleRateThrottle

from catalog.models import BPInstance
from groundtruth.models import GroundTruthKind, GroundTruthSeries
from groundtruth.selectors import series_current_version
from portal.demo import demo_solutions
from portal.tokens import token_create
from scoring.services import submission_score
from submissions.models import Status, Submission
from submissions.services import (
    Details,
    RunUpload,
    Upload,
    submission_create,
    submission_create_complete,
    submission_publish,
)
from tests.factories import CuratorFactory, ReviewerFactory, UserFactory

OFFICE = "DemoOffice_2026-01-05a"
ROLES = ("anonymous", "other", "owner", "reviewer", "staff")


@pytest.fixture(autouse=True)
def isolated(settings, tmp_path, monkeypatch):
    """Own media folder (so "nothing stored" can be checked), fresh throttle counters, and
    request rates high enough that only the tests about them meet them."""
    settings.MEDIA_ROOT = tmp_path / "media"
    cache.clear()
    rates = {"user": "10000/min", "anon": "10000/min", "token_create": "10000/min"}
    monkeypatch.setattr(SimpleRateThrottle, "THROTTLE_RATES", rates)
    yield
    cache.clear()


def client_for(user=None) -> APIClient:
    """An API client authenticated with a fresh personal token of `user` (anonymous: none)."""
    client = APIClient()
    if user is not None:
        _, key = token_create(user=user, name="tests")
        client.credentials(HTTP_AUTHORIZATION=f"Token {key}")
    return client


@pytest.fixture
def users(db) -> dict[str, object]:
    return {
        "anonymous": None,
        "other": UserFactory(),
        "owner": UserFactory(),
        "reviewer": ReviewerFactory(),
        "staff": CuratorFactory(),
    }


@pytest.fixture
def clients(users) -> dict[str, APIClient]:
    return {role: client_for(user) for role, user in users.items()}


@pytest.fixture
def seeded(demo_benchmark):
    """The demo benchmark (seeded once per module; a transactional module seeds its own)."""
    return demo_benchmark


@pytest.fixture
def laser(seeded):
    """The demo laser SLAM BS of the first demo office dataset (its files as bytes)."""
    return demo_solutions(dataset_key=OFFICE)[1]


def corners_number() -> int:
    series = GroundTruthSeries.objects.get(
        kind=GroundTruthKind.CORNERS, location__key="demo-office"
    )
    return series_current_version(series).number


def details_json(solution, **changes) -> dict[str, object]:
    """The `details` of a BS as the API takes them, for a demo solution."""
    uploads = solution.uploads()
    rt = solution.rt
    values = {
        "title": "API laser SLAM",
        "authors": ["Ada Lovelace", "Alan Turing"],
        "corresponding": {"name": "Ada Lovelace", "email": "ada@example.org"},
        "faculty": None,
        "bp": solution.bp_key,
        "dataset": solution.dataset_key,
        "sensors": list(solution.sensor_streams),
        "scale_known": solution.scale_known,
        "features_derived": "feature_procedure" in uploads,
        "trajectory_interpolated": "interpolation" in uploads,
        "rt": {"source": "value", "x": rt.x, "y": rt.y, "theta": rt.theta},
        "mapping_gt_version": corners_number(),
        "draft": False,
    }
    values.update(changes)
    return values


def multipart(solution, details: dict[str, object], *, runs: bool = True, **files) -> dict:
    """The multipart body of POST /api/v1/solutions/: details, every item, the SLE runs."""
    body: dict[str, object] = {"details": json.dumps(details)}
    for item, (name, content) in solution.uploads().items():
        body[item] = SimpleUploadedFile(name, content)
    if runs:
        body["sle_runs"] = json.dumps(
            [
                {"dataset": r.dataset_key, "kidnap": r.kidnap_timestamp}
                for r in solution.localization_runs
            ]
        )
        for index, run in enumerate(solution.localization_runs):
            body[f"sle_run_{index}"] = SimpleUploadedFile(f"run{index:02d}.csv", run.trajectory)
    for item, value in files.items():
        if value is None:
            body.pop(item, None)
        else:
            body[item] = value
    return body


def service_details(solution, **changes) -> Details:
    rt = solution.rt
    uploads = solution.uploads()
    values = {
        "bp_instance": BPInstance.objects.get(
            bp__key=solution.bp_key, dataset__key=solution.dataset_key
        ),
        "title": "A laser SLAM",
        "authors": ["Ada Lovelace"],
        "corresponding_name": "Ada Lovelace",
        "corresponding_email": "ada@example.org",
        "sensor_streams": list(solution.sensor_streams),
        "scale_known": solution.scale_known,
        "features_derived": "feature_procedure" in uploads,
        "trajectory_interpolated": "interpolation" in uploads,
        "rt_source": "value",
        "rt_value": (rt.x, rt.y, rt.theta),
        "mapping_gt_version": corners_number(),
    }
    values.update(changes)
    return Details(**values)


def submitted(owner, solution, *, title: str, score: bool = True, publish: bool = False):
    """A BS of `owner` submitted through the services, scored in process, maybe published."""
    runs = [
        RunUpload(r.dataset_key, r.kidnap_timestamp, Upload(f"run{i}.csv", r.trajectory))
        for i, r in enumerate(solution.localization_runs)
    ]
    submission = submission_create_complete(
        owner=owner,
        details=service_details(solution, title=title),
        files={item: Upload(name, content) for item, (name, content) in solution.uploads().items()},
        runs=runs,
    )
    if score:
        submission_score(submission_id=submission.pk)
        submission.refresh_from_db()
        assert submission.status == Status.SCORED, submission.failure
    if publish:
        submission_publish(submission=submission, user=owner)
        submission.refresh_from_db()
    return submission


@dataclass
class World:
    """BSs in every state: the owner's draft, hidden and published BSs, another user's draft."""

    draft: Submission
    hidden: Submission
    published: Submission
    others_draft: Submission

    def by_name(self) -> dict[str, Submission]:
        return {
            "draft": self.draft,
            "hidden": self.hidden,
            "published": self.published,
            "others_draft": self.others_draft,
        }


@pytest.fixture
def world(users, laser, django_capture_on_commit_callbacks) -> World:
    with django_capture_on_commit_callbacks(execute=False):
        return World(
            draft=submission_create(
                owner=users["owner"], details=service_details(laser, title="Owner's draft")
            ),
            hidden=submitted(users["owner"], laser, title="Owner's hidden BS"),
            published=submitted(users["owner"], laser, title="Owner's published BS", publish=True),
            others_draft=submission_create(
                owner=users["other"], details=service_details(laser, title="Other's draft")
            ),
        )


# Who sees which BS of the world (the selectors' rules).
VISIBLE = {
    "anonymous": {"published"},
    "other": {"published", "others_draft"},
    "owner": {"draft", "hidden", "published"},
    "reviewer": {"hidden", "published"},
    "staff": {"hidden", "published"},
}


def error_of(response) -> dict[str, object]:
    """The error of an answer, checking the one shape every error has."""
    body = response.json()
    assert set(body) == {"error"}, body
    assert set(body["error"]) == {"code", "message", "field", "file", "line", "reason"}, body
    return body["error"]


@pytest.fixture
def capture(django_capture_on_commit_callbacks) -> Callable:
    """No broker in these tests: the scoring task sent on commit is captured, not sent."""
    return lambda: django_capture_on_commit_callbacks(execute=False)


def with_token_ids(solution):
    """The same BS with every feature id `n` written `door_n`."""
    features = b"".join(
        b"door_" + line.lstrip() + b"\n"
        for line in solution.features.splitlines()
        if line.strip() and not line.lstrip().startswith(b"#")
    )
    associations = b"".join(
        b"%s door_%s\n" % tuple(line.split()[:2])
        for line in solution.associations.splitlines()
        if line.strip() and not line.lstrip().startswith(b"#")
    )
    return dataclasses.replace(solution, features=features, associations=associations)
