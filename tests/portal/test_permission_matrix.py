"""Who may do what, over every URL pattern of the portal and every method its view accepts
(pages, API, a subset of the admin).

`MATRIX` gives, for each URL name × object × method (and, for a write, a request body), the
status each role gets: anonymous, another user, the owner of the BSs, a reviewer, staff
(curator). Drafts are the owner's alone (404 to everyone else); hidden BSs are the owner's,
reviewers' and staff's; reviewers change nothing; only staff amend the ground truth. The API is
asked with each role's token, and the pages with each role's session.

Two tests:

- every URL pattern, and every method its view accepts, has an entry: a new URL, or a new
  method on an old one, cannot be added without deciding who may use it. The methods are the
  view's own: a class-based view's `http_method_names` that it has a handler for (Django and
  DRF alike); a function view is asked with a method nobody handles, and the 405 of
  `require_http_methods` and friends names the ones it allows (one that answers anything else
  takes every method). HEAD and OPTIONS are left to the entries that check them.
- the matrix itself: all the answers are collected first, and every mismatch is reported at
  once. A write is rolled back after each request, so every request sees the same world. Bodies
  are minimal where that is enough (an allowed role gets its 200/400 with the form's errors, one
  that is not gets 401/403/404/login), and valid where a check of the body would come before the
  check of who asks (file uploads, SLE runs, ground-truth versions): there the services decide.
"""

from __future__ import annotations

import copy
import json
import re
from typing import NamedTuple

import numpy as np
import pytest
from django.core.files.uploadedfile import SimpleUploadedFile
from django.db import transaction
from django.test import Client
from django.urls import URLPattern, URLResolver, get_resolver, resolve
from rest_framework.test import APIClient
from rest_framework.throttling import SimpleRateThrottle

from groundtruth.models import GroundTruthKind, GroundTruthSeries, GroundTruthVersion
from groundtruth.selectors import series_current_version, version_content
from portal.demo import demo_benchmark_seed, demo_solutions
from portal.tokens import token_create
from scoring.engine import readers
from scoring.engine.data import Landmarks
from scoring.engine.maps import corners_text
from submissions.services import submission_create
from tests.api.conftest import OFFICE, details_json, service_details, submitted
from tests.factories import (
    CuratorFactory,
    ReviewerFactory,
    UserFactory,
    ground_truth_amend_and_rescore,
)

pytestmark = pytest.mark.django_db

ROLES = ("anonymous", "other", "owner", "reviewer", "staff")
LOGIN = "login"  # a redirect to the log-in page
KINDS = ("draft", "hidden", "published")
STEPS = ("details", "method", "map", "trajectory", "sle", "review")
WRITES = ("POST", "PUT", "PATCH", "DELETE")
REQUIRED_STEPS = {"details", "method"}  # the steps an empty save is refused on


class Entry(NamedTuple):
    name: str
    path: object  # world → path
    method: str
    expected: dict
    body: object = None  # world → the request's data (made again for every request)


def every(status):
    return dict.fromkeys(ROLES, status)


def signed_in(status, anonymous=LOGIN):
    return {"anonymous": anonymous, **dict.fromkeys(ROLES[1:], status)}


# Who sees which BS: a draft is the owner's; hidden: owner, reviewer, staff; published: all.
SEES = {
    "draft": {"owner"},
    "hidden": {"owner", "reviewer", "staff"},
    "published": set(ROLES),
}


def seen(kind, ok=200, hidden=404):
    return {role: ok if role in SEES[kind] else hidden for role in ROLES}


def owner_only(kind, ok, anonymous=LOGIN):
    out = {
        role: (ok if role == "owner" else (403 if role in SEES[kind] else 404)) for role in ROLES
    }
    out["anonymous"] = anonymous
    return out


def _file(name, content):
    return SimpleUploadedFile(name, content)


def _multirobot_body(action):
    rows = {}
    for i, (key, shift) in enumerate(((OFFICE, 0), ("DemoOffice_2026-01-05b", 1000))):
        rows |= {
            f"components-{i}-dataset": key,
            f"components-{i}-shift_s": shift,
            f"components-{i}-range_m": 30,
        }
    return {
        "key": "DemoOffice_multi",
        "window_s": 10,
        "cell_m": 1,
        "action": action,
        "components-TOTAL_FORMS": 2,
        "components-INITIAL_FORMS": 0,
        **rows,
    }


MATRIX: list[Entry] = [
    Entry("home", lambda w: "/", "GET", every(200)),
    Entry("home", lambda w: "/", "HEAD", every(200)),
    Entry("home", lambda w: "/", "PUT", every(405)),
    # The icon browsers ask for on every page: a permanent redirect to the static one.
    Entry("favicon", lambda w: "/favicon.ico", "GET", every(301)),
    Entry("login", lambda w: "/accounts/login/", "GET", every(200)),
    # An empty form: its errors, for everyone (the view's PUT is Django's, the same as POST).
    Entry("login", lambda w: "/accounts/login/", "POST", every(200)),
    Entry("login", lambda w: "/accounts/login/", "PUT", every(200)),
    Entry("logout", lambda w: "/accounts/logout/", "GET", every(405)),
    Entry("logout", lambda w: "/accounts/logout/", "POST", every(302)),
    Entry("signup", lambda w: "/accounts/signup/", "GET", {**every(302), "anonymous": 200}),
    Entry("signup", lambda w: "/accounts/signup/", "POST", {**every(302), "anonymous": 200}),
    Entry("profile", lambda w: "/accounts/profile/", "GET", signed_in(200)),
    # Making a token is every signed-in user's; the new key is on the answer (200).
    Entry(
        "profile",
        lambda w: "/accounts/profile/",
        "POST",
        signed_in(200),
        lambda w: {"action": "create", "name": "matrix"},
    ),
    # Roles: curators appoint and remove reviewers; nobody else may even look.
    Entry("roles", lambda w: "/accounts/roles/", "GET", {**signed_in(403), "staff": 200}),
    # An empty change: nothing changed, said on the page it redirects to.
    Entry("roles", lambda w: "/accounts/roles/", "POST", {**signed_in(403), "staff": 302}),
    Entry(
        "roles",
        lambda w: "/accounts/roles/",
        "POST",
        {**signed_in(403), "staff": 302},
        lambda w: {"user": w.users["other"].pk, "action": "grant"},
    ),
    Entry(
        "roles",
        lambda w: "/accounts/roles/",
        "POST",
        {**signed_in(403), "staff": 302},
        lambda w: {"user": w.users["reviewer"].pk, "action": "revoke"},
    ),
    Entry("roles", lambda w: "/accounts/roles/", "PUT", signed_in(405)),
    Entry("catalog:bps", lambda w: "/benchmark/problems/", "GET", every(200)),
    Entry("catalog:bp", lambda w: "/benchmark/problems/laser/", "GET", every(200)),
    Entry("catalog:datasets", lambda w: "/benchmark/datasets/", "GET", every(200)),
    Entry("catalog:dataset", lambda w: f"/benchmark/datasets/{OFFICE}/", "GET", every(200)),
    Entry("catalog:location", lambda w: "/benchmark/locations/demo-office/", "GET", every(200)),
    Entry("catalog:instance", lambda w: f"/benchmark/instances/laser/{OFFICE}/", "GET", every(200)),
    Entry("groundtruth:index", lambda w: "/ground-truth/", "GET", every(200)),
    Entry("groundtruth:create", lambda w: "/ground-truth/new/", "GET", signed_in(405)),
    Entry(
        "groundtruth:create",
        lambda w: "/ground-truth/new/",
        "POST",
        {**signed_in(403), "staff": 404},
    ),  # staff: no such dataset (an empty form)
    # A real next version of the office's corner list: stored (and redirected to) for staff.
    Entry(
        "groundtruth:create",
        lambda w: "/ground-truth/new/",
        "POST",
        {**signed_in(403), "staff": 302},
        lambda w: {
            "location": "demo-office",
            "kind": "corners",
            "justification": "moved",
            "file": _file("corners.txt", w.moved_corners),
        },
    ),
    # Multi-robot datasets: curators build, check and save them; nobody else may look.
    Entry(
        "groundtruth:multirobot",
        lambda w: "/ground-truth/multirobot/",
        "GET",
        {**signed_in(403), "staff": 200},
    ),
    # An empty form: its errors for staff.
    Entry(
        "groundtruth:multirobot",
        lambda w: "/ground-truth/multirobot/",
        "POST",
        {**signed_in(403), "staff": 400},
    ),
    # The two office sessions, the second after the first: checked (200), then saved (302).
    Entry(
        "groundtruth:multirobot",
        lambda w: "/ground-truth/multirobot/",
        "POST",
        {**signed_in(403), "staff": 200},
        lambda w: _multirobot_body("check"),
    ),
    Entry(
        "groundtruth:multirobot",
        lambda w: "/ground-truth/multirobot/",
        "POST",
        {**signed_in(403), "staff": 302},
        lambda w: _multirobot_body("save"),
    ),
    Entry("groundtruth:multirobot", lambda w: "/ground-truth/multirobot/", "PUT", signed_in(405)),
    Entry(
        "groundtruth:series", lambda w: f"/ground-truth/{w.version.series_id}/", "GET", every(200)
    ),
    Entry(
        "groundtruth:amend",
        lambda w: f"/ground-truth/{w.version.series_id}/amend/",
        "POST",
        {**signed_in(403), "staff": 400},
    ),
    Entry(
        "groundtruth:amend",
        lambda w: f"/ground-truth/{w.corners.pk}/amend/",
        "POST",
        {**signed_in(403), "staff": 302},
        lambda w: {"justification": "moved", "file": _file("corners.txt", w.moved_corners)},
    ),
    Entry(
        "groundtruth:amend", lambda w: f"/ground-truth/{w.corners.pk}/amend/", "PUT", signed_in(405)
    ),
    Entry("groundtruth:version", lambda w: w.gt("/"), "GET", every(200)),
    Entry("groundtruth:download", lambda w: w.gt("/download/"), "GET", every(200)),
    Entry(
        "groundtruth:rescoring",
        lambda w: w.gt("/rescoring/"),
        "GET",
        {**signed_in(403), "reviewer": 404, "staff": 404},
    ),  # 404: this version started none
    # The re-scoring the world's amendment started, with its hidden and published BSs.
    Entry(
        "groundtruth:rescoring",
        lambda w: w.rescoring_page,
        "GET",
        {**signed_in(403), "reviewer": 200, "staff": 200},
    ),
    # Every re-scoring (amendments, engine upgrades): read by reviewers, started by curators
    # (here no BS is outdated: the curator is sent back to the list).
    Entry(
        "groundtruth:rescorings",
        lambda w: "/ground-truth/rescorings/",
        "GET",
        {**signed_in(403), "reviewer": 200, "staff": 200},
    ),
    Entry(
        "groundtruth:rescorings",
        lambda w: "/ground-truth/rescorings/",
        "POST",
        {**signed_in(403), "staff": 302},
    ),
    Entry("groundtruth:rescorings", lambda w: "/ground-truth/rescorings/", "PUT", signed_in(405)),
    Entry(
        "groundtruth:rescoring-detail",
        lambda w: f"/ground-truth/rescorings/{w.rescoring.pk}/",
        "GET",
        {**signed_in(403), "reviewer": 200, "staff": 200},
    ),
    Entry(
        "groundtruth:rescoring-detail",
        lambda w: "/ground-truth/rescorings/999999/",
        "GET",
        {**signed_in(403), "reviewer": 404, "staff": 404},
    ),
    Entry("submissions:list", lambda w: "/solutions/", "GET", signed_in(200)),
    # The reviewer's list: every submitted BS, hidden ones included, for reviewers and staff.
    Entry(
        "submissions:review",
        lambda w: "/solutions/review/",
        "GET",
        {**signed_in(403), "reviewer": 200, "staff": 200},
    ),
    Entry(
        "submissions:review",
        lambda w: "/solutions/review/?status=hidden",
        "HEAD",
        {**signed_in(403), "reviewer": 200, "staff": 200},
    ),
    # A bad filter is the form's 400 for those who may use the list, and tells nobody else.
    Entry(
        "submissions:review",
        lambda w: "/solutions/review/?status=nonsense",
        "GET",
        {**signed_in(403), "reviewer": 400, "staff": 400},
    ),
    Entry("submissions:review", lambda w: "/solutions/review/", "POST", signed_in(405)),
    Entry("submissions:new", lambda w: "/solutions/new/", "GET", signed_in(200)),
    # An empty details step: the form again, with its errors, for anyone signed in.
    Entry("submissions:new", lambda w: "/solutions/new/", "POST", signed_in(200)),
    Entry("submissions:helpers", lambda w: "/solutions/helpers/", "GET", signed_in(200)),
    # Nothing to compute from: 400 with the form's errors, for anyone signed in.
    Entry("submissions:helpers", lambda w: "/solutions/helpers/", "POST", signed_in(400)),
    Entry(
        "submissions:helpers",
        lambda w: "/solutions/helpers/",
        "POST",
        signed_in(400),
        lambda w: {"helper": "rt"},
    ),
    Entry("submissions:plotly_js", lambda w: "/solutions/plotly.min.js", "GET", every(200)),
    Entry("scoring:table", lambda w: "/table/", "GET", every(200)),
    Entry("scoring:table", lambda w: "/table/", "POST", every(405)),
    Entry(
        "scoring:compare",
        lambda w: f"/table/compare/laser/{OFFICE}/?bs={w.solutions['published'].pk}",
        "GET",
        every(200),
    ),
]
for kind in KINDS:
    MATRIX += [
        Entry("submissions:detail", lambda w, k=kind: w.bs(k, "/"), "GET", seen(kind)),
        Entry("submissions:detail", lambda w, k=kind: w.bs(k, "/"), "HEAD", seen(kind)),
        Entry("submissions:status", lambda w, k=kind: w.bs(k, "/status/"), "GET", seen(kind)),
        # The draft has no files yet: 404 to its owner too.
        Entry(
            "submissions:download",
            lambda w, k=kind: w.bs(k, "/files/algorithm/"),
            "GET",
            seen(kind, ok=404 if kind == "draft" else 200),
        ),
        Entry("api:solution", lambda w, k=kind: "/api/v1" + w.bs(k, "/"), "GET", seen(kind)),
        Entry(
            "api:solution-status",
            lambda w, k=kind: "/api/v1" + w.bs(k, "/status/"),
            "GET",
            seen(kind),
        ),
        Entry(
            "api:solution-file",
            lambda w, k=kind: "/api/v1" + w.bs(k, "/files/algorithm/"),
            "GET",
            seen(kind, ok=404 if kind == "draft" else 200),
        ),
        Entry(
            "api:solution-runs", lambda w, k=kind: "/api/v1" + w.bs(k, "/runs/"), "GET", seen(kind)
        ),
        # Editing is the owner's, of a draft; a submitted BS sends its owner to its page.
        Entry(
            "submissions:delete",
            lambda w, k=kind: w.bs(k, "/delete/"),
            "GET",
            {**signed_in(404), "owner": 200 if kind == "draft" else 302},
        ),
        # The owner's draft goes (to the list, 302); anyone else's is not found.
        Entry(
            "submissions:delete",
            lambda w, k=kind: w.bs(k, "/delete/"),
            "POST",
            {**signed_in(404), "owner": 302},
        ),
        # A draft's owner gets the review with what is missing (200); the others' is a 302
        # to the BS's page (not editable) for its owner, and not found for anyone else.
        Entry(
            "submissions:submit",
            lambda w, k=kind: w.bs(k, "/submit/"),
            "POST",
            {**signed_in(404), "owner": 200 if kind == "draft" else 302},
        ),
        # The page's publish and hide: no one but the owner; a draft is nobody else's to see.
        Entry(
            "submissions:publish",
            lambda w, k=kind: w.bs(k, "/publish/"),
            "POST",
            {**owner_only(kind, 302)},
        ),
        Entry(
            "submissions:hide",
            lambda w, k=kind: w.bs(k, "/hide/"),
            "POST",
            {**owner_only(kind, 302)},
        ),
        # Copying into a new draft: the owner's, of a scored (or failed) BS; a draft is
        # refused with a message on its page (302 all the same).
        Entry(
            "submissions:copy",
            lambda w, k=kind: w.bs(k, "/copy/"),
            "POST",
            {**owner_only(kind, 302)},
        ),
        # The API: details (PATCH), deleting, files and runs are the owner's, of a draft;
        # others who see the BS are refused (403), the owner of a submitted one gets 409.
        Entry(
            "api:solution",
            lambda w, k=kind: "/api/v1" + w.bs(k, "/"),
            "PATCH",
            owner_only(kind, 200 if kind == "draft" else 409, anonymous=401),
            lambda w: {"title": "Renamed"},
        ),
        Entry(
            "api:solution",
            lambda w, k=kind: "/api/v1" + w.bs(k, "/"),
            "DELETE",
            owner_only(kind, 204 if kind == "draft" else 409, anonymous=401),
        ),
        Entry(
            "api:solution",
            lambda w, k=kind: "/api/v1" + w.bs(k, "/"),
            "PUT",
            {**every(405), "anonymous": 401},
        ),
        Entry(
            "api:solution-file",
            lambda w, k=kind: "/api/v1" + w.bs(k, "/files/algorithm/"),
            "PUT",
            owner_only(kind, 200 if kind == "draft" else 409, anonymous=401),
            lambda w: {"file": _file(*w.laser.uploads()["algorithm"])},
        ),
        Entry(
            "api:solution-file",
            lambda w, k=kind: "/api/v1" + w.bs(k, "/files/algorithm/"),
            "POST",
            {**every(405), "anonymous": 401},
            lambda w: {"file": _file(*w.laser.uploads()["algorithm"])},
        ),
        Entry(
            "api:solution-runs",
            lambda w, k=kind: "/api/v1" + w.bs(k, "/runs/"),
            "POST",
            owner_only(kind, 201 if kind == "draft" else 409, anonymous=401),
            lambda w: w.run_body(),
        ),
        Entry(
            "api:solution-submit",
            lambda w, k=kind: "/api/v1" + w.bs(k, "/submit/"),
            "POST",
            owner_only(kind, 400 if kind == "draft" else 409, anonymous=401),
        ),
        Entry(
            "api:solution-publish",
            lambda w, k=kind: "/api/v1" + w.bs(k, "/publish/"),
            "POST",
            owner_only(kind, 409 if kind == "draft" else 200, anonymous=401),
        ),
        Entry(
            "api:solution-copy",
            lambda w, k=kind: "/api/v1" + w.bs(k, "/copy/"),
            "POST",
            owner_only(kind, 409 if kind == "draft" else 201, anonymous=401),
        ),
        # Hiding a draft leaves it as it is, unpublished (200); publishing it is a conflict.
        Entry(
            "api:solution-hide",
            lambda w, k=kind: "/api/v1" + w.bs(k, "/hide/"),
            "POST",
            owner_only(kind, 200, anonymous=401),
        ),
    ]
    for step in STEPS:
        MATRIX += [
            Entry(
                "submissions:edit",
                lambda w, k=kind, s=step: w.bs(k, f"/edit/{s}/"),
                "GET",
                {**signed_in(404), "owner": 200 if kind == "draft" else 302},
            ),
            # An empty save of a draft's step: the step again with its errors (200) where it
            # has required fields, else saved (nothing new) and redirected (302); others 404.
            Entry(
                "submissions:edit",
                lambda w, k=kind, s=step: w.bs(k, f"/edit/{s}/"),
                "POST",
                {
                    **signed_in(404),
                    "owner": 200 if kind == "draft" and step in REQUIRED_STEPS else 302,
                },
            ),
        ]
for kind in ("hidden", "published"):
    MATRIX += [
        Entry(
            "submissions:run_download",
            lambda w, k=kind: w.bs(k, f"/runs/{w.run(k)}/"),
            "GET",
            seen(kind),
        ),
        Entry(
            "submissions:score_csv",
            lambda w, k=kind: w.bs(k, f"/scores/{w.score(k)}.csv"),
            "GET",
            seen(kind),
        ),
        Entry(
            "api:solution-run",
            lambda w, k=kind: "/api/v1" + w.bs(k, f"/runs/{w.run(k)}/"),
            "GET",
            seen(kind),
        ),
        Entry(
            "api:score-arrays",
            lambda w, k=kind: "/api/v1" + w.bs(k, f"/scores/{w.score(k)}/arrays/"),
            "GET",
            seen(kind),
        ),
    ]
# The world's BSs are single-robot: no robot trajectory for anyone (a multi-robot BS's are
# seen as its runs are: tests/scoring/test_multirobot_scoring.py).
MATRIX += [
    Entry(
        "submissions:robot_download", lambda w: w.bs("published", "/robots/1/"), "GET", every(404)
    ),
    Entry(
        "api:solution-robot",
        lambda w: "/api/v1" + w.bs("published", "/robots/1/"),
        "GET",
        {**every(404), "anonymous": 404},
    ),
]
MATRIX += [
    Entry("submissions:detail", lambda w: w.bs("published", "/"), "OPTIONS", every(405)),
    Entry("submissions:detail", lambda w: w.bs("published", "/"), "DELETE", every(405)),
    Entry("submissions:publish", lambda w: w.bs("hidden", "/publish/"), "PUT", signed_in(405)),
    Entry("submissions:edit", lambda w: w.bs("draft", "/edit/nothing/"), "GET", signed_in(404)),
    # An empty body: refused before anything is stored, for anyone signed in.
    Entry(
        "api:solutions", lambda w: "/api/v1/solutions/", "POST", {**every(400), "anonymous": 401}
    ),
    # A draft with valid details: anyone signed in makes their own.
    Entry(
        "api:solutions",
        lambda w: "/api/v1/solutions/",
        "POST",
        {**every(201), "anonymous": 401},
        lambda w: {"details": json.dumps(details_json(w.laser, draft=True))},
    ),
    Entry("api:solutions", lambda w: "/api/v1/solutions/", "OPTIONS", every(200)),
    Entry(
        "api:gt-versions",
        lambda w: f"/api/v1/ground-truth/series/{w.version.series_id}/versions/",
        "POST",
        {**every(403), "anonymous": 401, "staff": 400},
    ),
    Entry(
        "api:gt-versions",
        lambda w: f"/api/v1/ground-truth/series/{w.corners.pk}/versions/",
        "POST",
        {**every(403), "anonymous": 401, "staff": 201},
        lambda w: {"justification": "moved", "file": _file("corners.txt", w.moved_corners)},
    ),
    Entry("api:schema", lambda w: "/api/v1/schema/", "GET", every(200)),
    Entry("api:docs", lambda w: "/api/v1/docs/", "GET", every(200)),
    Entry("api:token-create", lambda w: "/api/v1/auth/token/", "POST", every(400)),
    # The owner's own credentials give a token to whoever sends them (no session needed).
    Entry(
        "api:token-create",
        lambda w: "/api/v1/auth/token/",
        "POST",
        every(201),
        lambda w: {"username": w.users["owner"].username, "password": PASSWORD, "name": "matrix"},
    ),
    Entry("api:token-create", lambda w: "/api/v1/auth/token/", "DELETE", every(405)),
    Entry("api:tokens", lambda w: "/api/v1/auth/tokens/", "GET", {**every(200), "anonymous": 401}),
    Entry("api:tokens", lambda w: "/api/v1/auth/tokens/", "POST", {**every(405), "anonymous": 401}),
    Entry(
        "api:token",
        lambda w: f"/api/v1/auth/tokens/{w.owner_token}/",
        "DELETE",
        {**every(404), "anonymous": 401, "owner": 204},
    ),
    Entry(
        "api:token",
        lambda w: f"/api/v1/auth/tokens/{w.owner_token}/",
        "GET",
        {**every(405), "anonymous": 401},
    ),
    Entry("api:bps", lambda w: "/api/v1/bps/", "GET", every(200)),
    Entry("api:bp", lambda w: "/api/v1/bps/laser/", "GET", every(200)),
    Entry("api:datasets", lambda w: "/api/v1/datasets/", "GET", every(200)),
    Entry("api:dataset", lambda w: f"/api/v1/datasets/{OFFICE}/", "GET", every(200)),
    Entry("api:instances", lambda w: "/api/v1/instances/", "GET", every(200)),
    Entry("api:gt-series-list", lambda w: "/api/v1/ground-truth/series/", "GET", every(200)),
    Entry(
        "api:gt-series",
        lambda w: f"/api/v1/ground-truth/series/{w.version.series_id}/",
        "GET",
        every(200),
    ),
    Entry(
        "api:rescoring",
        lambda w: "/api/v1/rescorings/999999/",
        "GET",
        {**every(403), "anonymous": 401, "reviewer": 404, "staff": 404},
    ),
    Entry(
        "api:rescoring",
        lambda w: f"/api/v1/rescorings/{w.rescoring.pk}/",
        "GET",
        {**every(403), "anonymous": 401, "reviewer": 200, "staff": 200},
    ),
    Entry("api:table", lambda w: "/api/v1/table/", "GET", every(200)),
    Entry("api:solutions", lambda w: "/api/v1/solutions/", "GET", every(200)),
    Entry("api:solutions", lambda w: "/api/v1/solutions/?status=hidden", "GET", every(200)),
    # Who submitted a BS is not public: only reviewers and staff ask by submitter.
    Entry(
        "api:solutions",
        lambda w: "/api/v1/solutions/?submitter=nobody",
        "GET",
        {**every(400), "reviewer": 200, "staff": 200},
    ),
    Entry("api:quota", lambda w: "/api/v1/quota/", "GET", {**every(200), "anonymous": 401}),
    # The admin: its log-in, its index, one changelist and one change page.
    Entry("admin:login", lambda w: "/admin/login/", "GET", {**every(200), "staff": 302}),
    Entry("admin:login", lambda w: "/admin/login/", "POST", every(200)),
    Entry("admin:login", lambda w: "/admin/login/", "PUT", every(200)),
    Entry("admin:index", lambda w: "/admin/", "GET", {**every(LOGIN), "staff": 200}),
    # Curators (the curators group) view accounts, never change them.
    Entry(
        "admin:changelist", lambda w: "/admin/auth/group/", "GET", {**every(LOGIN), "staff": 200}
    ),
    Entry(
        "admin:change",
        lambda w: f"/admin/auth/user/{w.users['owner'].pk}/change/",
        "GET",
        {**every(LOGIN), "staff": 200},
    ),
    Entry(
        "admin:change",
        lambda w: f"/admin/auth/user/{w.users['owner'].pk}/change/",
        "POST",
        {**every(LOGIN), "staff": 403},
        lambda w: {"username": w.users["owner"].username, "is_superuser": "on"},
    ),
]
# Anything else under /api/v1/ is the API's 404, whatever the method.
MATRIX += [
    Entry("api:None", lambda w: "/api/v1/nothing-here/", method, every(404))
    for method in ("GET", *WRITES)
]

PASSWORD = "matrix-password"


def _moved(content: bytes) -> bytes:
    """The corner list with its first corner half a metre further east."""
    corners = readers.read_landmarks(content, name="c")
    xy = np.array(corners.xy)
    xy[0, 0] += 0.5
    return corners_text(Landmarks(ids=corners.ids, xy=xy)).encode()


class World:
    def __init__(self):
        demo_benchmark_seed()
        self.laser = laser = demo_solutions(dataset_key=OFFICE)[1]
        self.users = {
            "other": UserFactory(),
            "owner": UserFactory(),
            "reviewer": ReviewerFactory(),
            "staff": CuratorFactory(),
        }
        owner = self.users["owner"]
        owner.set_password(PASSWORD)
        owner.save()
        self.solutions = {
            "draft": submission_create(owner=owner, details=service_details(laser, title="D")),
            "hidden": submitted(owner, laser, title="Hidden"),
            "published": submitted(owner, laser, title="Published", publish=True),
        }
        self.version = GroundTruthVersion.objects.order_by("pk").first()
        self.keys = {role: token_create(user=u, name="matrix")[1] for role, u in self.users.items()}
        self.owner_token = token_create(user=owner, name="to revoke")[0].pk
        # A real re-scoring: the office's corners amended, its scored BSs affected.
        self.corners = GroundTruthSeries.objects.get(
            kind=GroundTruthKind.CORNERS, location__key="demo-office"
        )
        current = version_content(series_current_version(self.corners))
        amendment, self.rescoring = ground_truth_amend_and_rescore(
            series=self.corners,
            content=_moved(current),
            file_name="corners-v2.txt",
            author=self.users["staff"],
            justification="the first corner is half a metre further east",
        )
        assert self.rescoring is not None and self.rescoring.total >= 1
        version = amendment.version
        self.rescoring_page = f"/ground-truth/{self.corners.pk}/v{version.number}/rescoring/"
        self.moved_corners = _moved(version_content(version))

    def bs(self, kind, rest):
        return f"/solutions/{self.solutions[kind].pk}{rest}"

    def gt(self, rest):
        return f"/ground-truth/{self.version.series_id}/v{self.version.number}{rest}"

    def run(self, kind):
        return self.solutions[kind].localization_runs.order_by("pk").first().pk

    def score(self, kind):
        return self.solutions[kind].scores.filter(measure="ate").first().pk

    def run_body(self):
        run = self.laser.localization_runs[0]
        return {
            "file": _file("run.csv", run.trajectory),
            "dataset": run.dataset_key,
            "kidnap": repr(run.kidnap_timestamp),
        }


# --------------------------------------------------------------------------------------------
# Every pattern, every method


ANY_METHOD = ("GET", *WRITES)
NOBODY_HANDLES = "BREW"  # a method no view of the portal is written for
SAMPLE = {"int": "1", "slug": "x", "str": "x", "path": "x"}
PARAMETER = re.compile(r"<(?:(\w+):)?\w+>")


def _routes(resolver=None, prefix="", namespace=""):
    """(URL name, a path it resolves, its callback) for every URL pattern but the admin's."""
    resolver = resolver or get_resolver()
    for entry in resolver.url_patterns:
        if isinstance(entry, URLResolver):
            if entry.namespace == "admin":
                yield "admin:*", None, None
                continue
            inner = ":".join(filter(None, [namespace, entry.namespace]))
            yield from _routes(entry, prefix + str(entry.pattern), inner)
        elif isinstance(entry, URLPattern):
            route = str(entry.pattern)
            if route.startswith("^"):
                path = "/" + prefix + "unknown/"  # the API's catch-all
            else:
                path = "/" + prefix + PARAMETER.sub(lambda m: SAMPLE[m.group(1) or "str"], route)
            if route == "admin/login/":
                name = "admin:login"  # portal/security.py's, in front of the admin's own
            elif namespace:
                name = f"{namespace}:{entry.name}"
            else:
                name = str(entry.name)
            yield name, path, entry.callback


def _accepted(path, callback, client):
    """The methods the view behind `path` answers, HEAD and OPTIONS aside."""
    view_class = getattr(callback, "view_class", None)
    if view_class is not None:  # Django's and DRF's class-based views
        methods = {m.upper() for m in view_class.http_method_names if hasattr(view_class, m)}
    else:
        response = client.generic(NOBODY_HANDLES, path)
        if response.status_code == 405 and response.has_header("Allow"):
            methods = {m.strip() for m in response["Allow"].split(",")}
        else:
            methods = set(ANY_METHOD)  # it answered a method nobody handles: it takes them all
    return methods - {"HEAD", "OPTIONS"}


def test_every_method_of_every_url_pattern_has_an_entry_in_the_matrix():
    # Signed in, so login_required lets the probe through to the view's method check.
    client = Client()
    client.force_login(CuratorFactory())
    decided = {(entry.name, entry.method) for entry in MATRIX}
    names = {entry.name for entry in MATRIX} | {"admin:*"}
    missing = []
    for name, path, callback in _routes():
        if name == "admin:*":
            continue
        if name not in names:
            missing.append(f"{name}: no entry at all")
            continue
        assert resolve(path.split("?")[0]).func is callback, path
        for method in sorted(_accepted(path, callback, client)):
            if (name, method) not in decided:
                missing.append(f"{method} {name}")
    assert missing == [], "accepted but without a decision in MATRIX:\n" + "\n".join(missing)


def test_the_probe_sees_what_a_view_allows():
    """The coverage test above is only as good as `_accepted`: check it against views whose
    methods are known from their code."""
    client = Client()
    client.force_login(CuratorFactory())
    routes = {name: (path, callback) for name, path, callback in _routes()}
    known = {
        "submissions:detail": {"GET"},  # require_safe
        "submissions:publish": {"POST"},  # require_POST
        "submissions:edit": {"GET", "POST"},  # require_http_methods
        "logout": {"POST"},  # Django's LogoutView
        "login": {"GET", "POST", "PUT"},  # a FormView: PUT is its POST
        "api:solution": {"GET", "PATCH", "DELETE"},  # DRF handlers
        "api:None": set(ANY_METHOD),  # a plain function: it answers everything
    }
    for name, methods in known.items():
        assert _accepted(*routes[name], client) == methods, name


# --------------------------------------------------------------------------------------------
# The matrix


def _status(response):
    if response.status_code == 302 and "/login/" in response.get("Location", ""):
        return LOGIN
    return response.status_code


def _send(who, method, path, body, api):
    call = getattr(who, method.lower())
    if body is None:
        return call(path)
    if api:
        files = any(isinstance(value, SimpleUploadedFile) for value in body.values())
        return call(path, body, format="multipart" if files else "json")
    return call(path, body)


def test_the_permission_matrix(django_capture_on_commit_callbacks, settings, tmp_path, monkeypatch):
    # The world's files and everything a request stores go to a folder of this test's own.
    settings.MEDIA_ROOT = tmp_path / "media"
    # Hundreds of API requests per role: the rates are not what this test is about.
    rates = {"user": "100000/min", "anon": "100000/min", "token_create": "100000/min"}
    monkeypatch.setattr(SimpleRateThrottle, "THROTTLE_RATES", rates)
    with django_capture_on_commit_callbacks(execute=False):
        world = World()
    clients = {"anonymous": Client()}
    apis = {"anonymous": APIClient()}
    for role, user in world.users.items():
        clients[role] = Client()
        clients[role].force_login(user)
        apis[role] = APIClient()
        apis[role].credentials(HTTP_AUTHORIZATION=f"Token {world.keys[role]}")
    mismatches = []
    for entry in MATRIX:
        path = entry.path(world)
        api = path.startswith("/api/")
        for role in ROLES:
            who = apis[role] if api else clients[role]
            body = entry.body(world) if entry.body else None
            # Each request sees the same world: a write (the owner publishing, say) is undone,
            # or it would change what the next role or entry is allowed to do.
            # The client's cookies too: logging out, say, must not sign the next request out.
            cookies = copy.deepcopy(who.cookies)
            with django_capture_on_commit_callbacks(execute=False), transaction.atomic():
                response = _send(who, entry.method, path, body, api)
                transaction.set_rollback(True)
            who.cookies = cookies
            got = _status(response)
            if got != entry.expected[role]:
                want = entry.expected[role]
                mismatches.append(
                    f"{entry.method} {path} ({entry.name}) as {role}: {got}, not {want}"
                )
    assert mismatches == [], "\n".join(mismatches)
