"""Who may do what, over every URL pattern of the portal (pages, API, a subset of the admin).

`MATRIX` gives, for each URL name × object × method, the status each role gets: anonymous,
another user, the owner of the BSs, a reviewer, staff (curator). The test fails for a URL
pattern that has no entry, so a new URL cannot be added without deciding who may use it.
Drafts are the owner's alone (404 to everyone else); hidden BSs are the owner's, reviewers'
and staff's; reviewers change nothing; only staff amend the ground truth. The API is asked
with each role's token, and the pages with each role's session. All the answers are collected
first, and every mismatch is reported at once.
"""

from __future__ import annotations

import pytest
from django.db import transaction
from django.test import Client
from django.urls import URLPattern, URLResolver, get_resolver
from rest_framework.test import APIClient

from groundtruth.models import GroundTruthVersion
from portal.demo import demo_benchmark_seed, demo_solutions
from portal.tokens import token_create
from submissions.services import submission_create
from tests.api.conftest import OFFICE, service_details, submitted
from tests.factories import CuratorFactory, ReviewerFactory, UserFactory

pytestmark = pytest.mark.django_db

ROLES = ("anonymous", "other", "owner", "reviewer", "staff")
LOGIN = "login"  # a redirect to the log-in page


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
    out = {role: (ok if role == "owner" else (403 if role in SEES[kind] else 404))
           for role in ROLES}
    out["anonymous"] = anonymous
    return out


# (URL name, path maker, method) → expected per role. Paths are made from the world `w`.
MATRIX: list[tuple[str, object, str, dict]] = [
    ("home", lambda w: "/", "GET", every(200)),
    ("login", lambda w: "/accounts/login/", "GET", every(200)),
    ("logout", lambda w: "/accounts/logout/", "GET", every(405)),
    ("signup", lambda w: "/accounts/signup/", "GET", {**every(302), "anonymous": 200}),
    ("profile", lambda w: "/accounts/profile/", "GET", signed_in(200)),
    ("catalog:bps", lambda w: "/benchmark/problems/", "GET", every(200)),
    ("catalog:bp", lambda w: "/benchmark/problems/laser/", "GET", every(200)),
    ("catalog:datasets", lambda w: "/benchmark/datasets/", "GET", every(200)),
    ("catalog:dataset", lambda w: f"/benchmark/datasets/{OFFICE}/", "GET", every(200)),
    ("catalog:location", lambda w: "/benchmark/locations/demo-office/", "GET", every(200)),
    ("catalog:instance", lambda w: f"/benchmark/instances/laser/{OFFICE}/", "GET", every(200)),
    ("groundtruth:index", lambda w: "/ground-truth/", "GET", every(200)),
    ("groundtruth:create", lambda w: "/ground-truth/new/", "GET", signed_in(405)),
    ("groundtruth:create", lambda w: "/ground-truth/new/", "POST",
     {**signed_in(403), "staff": 404}),  # staff: no such dataset (an empty form)
    ("groundtruth:series", lambda w: f"/ground-truth/{w.version.series_id}/", "GET", every(200)),
    ("groundtruth:amend", lambda w: f"/ground-truth/{w.version.series_id}/amend/", "POST",
     {**signed_in(403), "staff": 400}),
    ("groundtruth:version", lambda w: w.gt("/"), "GET", every(200)),
    ("groundtruth:download", lambda w: w.gt("/download/"), "GET", every(200)),
    ("groundtruth:rescoring", lambda w: w.gt("/rescoring/"), "GET",
     {**every(403), "reviewer": 404, "staff": 404}),  # 404: this version started none
    ("submissions:list", lambda w: "/solutions/", "GET", signed_in(200)),
    ("submissions:new", lambda w: "/solutions/new/", "GET", signed_in(200)),
    ("submissions:helpers", lambda w: "/solutions/helpers/", "GET", signed_in(200)),
    ("submissions:plotly_js", lambda w: "/solutions/plotly.min.js", "GET", every(200)),
    ("scoring:table", lambda w: "/table/", "GET", every(200)),
    ("scoring:compare",
     lambda w: f"/table/compare/laser/{OFFICE}/?bs={w.solutions['published'].pk}", "GET",
     every(200)),
]
for kind in ("draft", "hidden", "published"):
    MATRIX += [
        ("submissions:detail", lambda w, k=kind: w.bs(k, "/"), "GET", seen(kind)),
        ("submissions:status", lambda w, k=kind: w.bs(k, "/status/"), "GET", seen(kind)),
        # The draft has no files yet: 404 to its owner too.
        ("submissions:download", lambda w, k=kind: w.bs(k, "/files/algorithm/"), "GET",
         seen(kind, ok=404 if kind == "draft" else 200)),
        ("api:solution", lambda w, k=kind: "/api/v1" + w.bs(k, "/"), "GET", seen(kind)),
        ("api:solution-status", lambda w, k=kind: "/api/v1" + w.bs(k, "/status/"), "GET",
         seen(kind)),
        ("api:solution-file", lambda w, k=kind: "/api/v1" + w.bs(k, "/files/algorithm/"),
         "GET", seen(kind, ok=404 if kind == "draft" else 200)),
        ("api:solution-runs", lambda w, k=kind: "/api/v1" + w.bs(k, "/runs/"), "GET",
         seen(kind)),
        # Editing is the owner's, of a draft; a submitted BS sends its owner to its page.
        ("submissions:edit", lambda w, k=kind: w.bs(k, "/edit/details/"), "GET",
         {**signed_in(404), "owner": 200 if kind == "draft" else 302}),
        ("submissions:delete", lambda w, k=kind: w.bs(k, "/delete/"), "GET",
         {**signed_in(404), "owner": 200 if kind == "draft" else 302}),
    ]
for kind in ("hidden", "published"):
    MATRIX += [
        ("submissions:run_download", lambda w, k=kind: w.bs(k, f"/runs/{w.run(k)}/"), "GET",
         seen(kind)),
        ("submissions:score_csv", lambda w, k=kind: w.bs(k, f"/scores/{w.score(k)}.csv"), "GET",
         seen(kind)),
        ("api:solution-run", lambda w, k=kind: "/api/v1" + w.bs(k, f"/runs/{w.run(k)}/"), "GET",
         seen(kind)),
        ("api:score-arrays",
         lambda w, k=kind: "/api/v1" + w.bs(k, f"/scores/{w.score(k)}/arrays/"), "GET",
         seen(kind)),
    ]
# Writes: reviewers and staff read a hidden BS but cannot publish it; others do not see it.
MATRIX += [
    ("submissions:publish", lambda w: w.bs("hidden", "/publish/"), "POST",
     {**owner_only("hidden", 302), "other": 404}),
    ("submissions:hide", lambda w: w.bs("published", "/hide/"), "POST",
     {**owner_only("published", 302), "other": 403}),
    ("submissions:submit", lambda w: w.bs("published", "/submit/"), "POST",
     {**signed_in(404), "owner": 302}),
    ("api:solution-publish", lambda w: "/api/v1" + w.bs("hidden", "/publish/"), "POST",
     owner_only("hidden", 200, anonymous=401)),
    ("api:solution-hide", lambda w: "/api/v1" + w.bs("published", "/hide/"), "POST",
     owner_only("published", 200, anonymous=401)),
    ("api:solution-submit", lambda w: "/api/v1" + w.bs("draft", "/submit/"), "POST",
     {**owner_only("draft", 400, anonymous=401)}),
    ("api:gt-versions", lambda w: f"/api/v1/ground-truth/series/{w.version.series_id}/versions/",
     "POST", {**every(403), "anonymous": 401, "staff": 400}),
    ("api:schema", lambda w: "/api/v1/schema/", "GET", every(200)),
    ("api:docs", lambda w: "/api/v1/docs/", "GET", every(200)),
    ("api:token-create", lambda w: "/api/v1/auth/token/", "POST", every(400)),
    ("api:tokens", lambda w: "/api/v1/auth/tokens/", "GET", {**every(200), "anonymous": 401}),
    ("api:token", lambda w: f"/api/v1/auth/tokens/{w.owner_token}/", "DELETE",
     {**every(404), "anonymous": 401, "owner": 204}),
    ("api:bps", lambda w: "/api/v1/bps/", "GET", every(200)),
    ("api:bp", lambda w: "/api/v1/bps/laser/", "GET", every(200)),
    ("api:datasets", lambda w: "/api/v1/datasets/", "GET", every(200)),
    ("api:dataset", lambda w: f"/api/v1/datasets/{OFFICE}/", "GET", every(200)),
    ("api:instances", lambda w: "/api/v1/instances/", "GET", every(200)),
    ("api:gt-series-list", lambda w: "/api/v1/ground-truth/series/", "GET", every(200)),
    ("api:gt-series", lambda w: f"/api/v1/ground-truth/series/{w.version.series_id}/", "GET",
     every(200)),
    ("api:rescoring", lambda w: "/api/v1/rescorings/999999/", "GET",
     {**every(403), "anonymous": 401, "reviewer": 404, "staff": 404}),
    ("api:table", lambda w: "/api/v1/table/", "GET", every(200)),
    ("api:solutions", lambda w: "/api/v1/solutions/", "GET", every(200)),
    ("api:quota", lambda w: "/api/v1/quota/", "GET", {**every(200), "anonymous": 401}),
    ("api:None", lambda w: "/api/v1/nothing-here/", "GET", every(404)),
    # The admin: its log-in, its index, one changelist and one change page.
    ("admin:login", lambda w: "/admin/login/", "GET", {**every(302), "anonymous": 200,
                                                      "other": 200, "owner": 200,
                                                      "reviewer": 200}),
    ("admin:index", lambda w: "/admin/", "GET", {**every(LOGIN), "staff": 200}),
    # Curators are staff without the auth models' permissions.
    ("admin:changelist", lambda w: "/admin/auth/group/", "GET", {**every(LOGIN), "staff": 403}),
    ("admin:change", lambda w: f"/admin/auth/user/{w.users['owner'].pk}/change/", "GET",
     {**every(LOGIN), "staff": 403}),
]




class World:
    def __init__(self):
        demo_benchmark_seed()
        laser = demo_solutions(dataset_key=OFFICE)[1]
        self.users = {
            "other": UserFactory(),
            "owner": UserFactory(),
            "reviewer": ReviewerFactory(),
            "staff": CuratorFactory(),
        }
        owner = self.users["owner"]
        self.solutions = {
            "draft": submission_create(owner=owner, details=service_details(laser, title="D")),
            "hidden": submitted(owner, laser, title="Hidden"),
            "published": submitted(owner, laser, title="Published", publish=True),
        }
        self.version = GroundTruthVersion.objects.order_by("pk").first()
        self.keys = {role: token_create(user=u, name="matrix")[1] for role, u in self.users.items()}
        self.owner_token = token_create(user=owner, name="to revoke")[0].pk

    def bs(self, kind, rest):
        return f"/solutions/{self.solutions[kind].pk}{rest}"

    def gt(self, rest):
        return f"/ground-truth/{self.version.series_id}/v{self.version.number}{rest}"

    def run(self, kind):
        return self.solutions[kind].localization_runs.order_by("pk").first().pk

    def score(self, kind):
        return self.solutions[kind].scores.filter(measure="ate").first().pk


def _routes(resolver=None, prefix="", namespace=""):
    resolver = resolver or get_resolver()
    for entry in resolver.url_patterns:
        if isinstance(entry, URLResolver):
            if entry.namespace == "admin":
                yield "admin:*"
                continue
            inner = ":".join(filter(None, [namespace, entry.namespace]))
            yield from _routes(entry, prefix + str(entry.pattern), inner)
        elif isinstance(entry, URLPattern):
            if str(entry.pattern) == "admin/login/":
                yield "admin:login"  # portal/security.py's, in front of the admin's own
            elif namespace:
                yield f"{namespace}:{entry.name}"
            else:
                yield str(entry.name)


def test_every_url_pattern_has_an_entry_in_the_matrix():
    decided = {name for name, *_ in MATRIX} | {"admin:*"}
    missing = sorted(set(_routes()) - decided)
    assert missing == [], f"URL patterns without a decision in MATRIX: {missing}"


def _status(response):
    if response.status_code == 302 and "/login/" in response.get("Location", ""):
        return LOGIN
    return response.status_code


def test_the_permission_matrix(django_capture_on_commit_callbacks):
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
    for name, path_of, method, expected in MATRIX:
        path = path_of(world)
        for role in ROLES:
            who = apis[role] if path.startswith("/api/") else clients[role]
            # Each request sees the same world: a write (the owner publishing, say) is undone,
            # or it would change what the next role or entry is allowed to do.
            with django_capture_on_commit_callbacks(execute=False), transaction.atomic():
                response = getattr(who, method.lower())(path)
                transaction.set_rollback(True)
            got = _status(response)
            if got != expected[role]:
                want = expected[role]
                mismatches.append(f"{method} {path} ({name}) as {role}: {got}, not {want}")
    assert mismatches == [], "\n".join(mismatches)
