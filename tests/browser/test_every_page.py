"""Every page a user can reach, looked at as a person would, in headless Chromium at 1366×768
and at 390×844, for each role: anonymous, a submitter, a reviewer and a curator.

The world: the demo benchmark with its 9 scored, published BSs, and a submitter's draft,
failed, hidden and published BSs (titles with quotes and an ampersand, which must reach the
user as characters), and a finished re-scoring after an amendment of the office's corners.
Every page fails the test on:

- template syntax in the visible text (`{#`, `{%`, `{{`, `#}`, `%}`, `}}`): a tag Django did
  not parse (a two-line `{# #}` comment shows itself);
- HTML entity text visible to the user (`&quot;`, `&amp;`, `&#39;` …): text escaped twice;
- any console error or uncaught script error;
- any failed request or answer >= 400 of the page or of what it loads (the favicon is fetched
  explicitly: headless Chromium does not always ask for it);
- horizontal overflow of the page (`document.scrollingElement.scrollWidth > innerWidth`) at
  1366 px, and at 390 px too. Wide content (the score table, a vector) belongs in a
  deliberately scrollable wrapper (`overflow-x: auto`): such a wrapper scrolls inside itself
  and does not widen the page, so the page-level check holds at both widths; the message names
  the elements sticking out, none of them inside a scrollable box.

Exports and downloads are fetched with the page's session and must answer 200. Every URL
pattern outside the API and the admin is either visited (or fetched) or listed in EXCLUDED
with a reason, so a new page cannot be skipped silently. Screenshots are saved under
`SCREENSHOTS` (`$PORTAL_SCREENSHOTS`, default `test-artifacts/pages/`), printed at the end of
the run.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from urllib.parse import parse_qs, urlsplit

import numpy as np
import pytest
from django.conf import settings as django_settings
from django.contrib.auth import BACKEND_SESSION_KEY, HASH_SESSION_KEY, SESSION_KEY
from django.contrib.sessions.backends.db import SessionStore
from django.urls import URLPattern, URLResolver, get_resolver, resolve, reverse
from playwright.sync_api import Browser, Page

from groundtruth.models import GroundTruthKind, GroundTruthSeries, GroundTruthVersion
from groundtruth.selectors import series_current_version, version_content
from portal.demo import demo_benchmark_seed, demo_solutions, demo_solutions_seed
from scoring.engine import readers
from scoring.rescoring import rescoring_run_entry
from scoring.score_table import GROUP_FIELDS
from submissions.models import Status, Submission
from submissions.services import submission_create
from tests.api.conftest import OFFICE, service_details, submitted
from tests.browser.conftest import screenshots_folder
from tests.browser.journeys import draw_charts
from tests.factories import (
    CuratorFactory,
    ReviewerFactory,
    UserFactory,
    ground_truth_amend_and_rescore,
)

pytestmark = pytest.mark.django_db(transaction=True, serialized_rollback=True)

WIDTHS = {"1366": {"width": 1366, "height": 768}, "390": {"width": 390, "height": 844}}
STEP_TIMEOUT_MS = 60_000  # a BS page draws a dozen plots: slow on a busy 2-core machine
STEPS = ("details", "method", "map", "trajectory", "sle", "review")
# Titles a user may well type: each character must reach the page as itself.
QUOTED = 'Laser "GraphSLAM" & friends'
APOSTROPHE = "Bob's <b>odometry</b>"
TEMPLATE_SYNTAX = re.compile(r"\{#|\{%|\{\{|#\}|%\}|\}\}")
ENTITY = re.compile(r"&(?:#\d+|#x[0-9a-fA-F]+|[a-zA-Z][a-zA-Z0-9]{1,7});")

# URL patterns outside the API and the admin that no person looks at as a page, and why.
EXCLUDED = {
    "logout": "POST only (the header's button); it redirects",
    "groundtruth:create": "POST only: its form is on the ground-truth index, visited",
    "groundtruth:amend": "POST only: its form is on the series page, visited",
    "submissions:submit": "POST only: the review step's button, visited",
    "submissions:publish": "POST only: the BS page's button, visited",
    "submissions:hide": "POST only: the BS page's button, visited",
    "submissions:copy": "POST only: the failed and scored BS pages' button, visited",
    "submissions:robot_download": "a multi-robot BS's trajectory, a download (the sweep's BSs "
    "are single-robot; tests/scoring/test_multirobot_scoring.py fetches one)",
}
# Fetched (not rendered): downloads, exports, fragments and scripts; each must answer 200.
FETCHED = {
    "groundtruth:download",
    "submissions:status",
    "submissions:download",
    "submissions:run_download",
    "submissions:score_csv",
    "submissions:plotly_js",
    "favicon",
}

# The elements wider than the viewport that are not inside a scrollable box: what makes the
# page overflow, named for the failure message.
OVERFLOW = """() => {
  const width = window.innerWidth;
  const page = document.scrollingElement.scrollWidth;
  if (page <= width) return [];
  const scrolls = (el) => {
    for (let p = el.parentElement; p && p !== document.body; p = p.parentElement) {
      const x = getComputedStyle(p).overflowX;
      if (x === "auto" || x === "scroll" || x === "hidden" || x === "clip") return true;
    }
    return false;
  };
  const name = (el) => el.tagName.toLowerCase() + (el.id ? "#" + el.id : "")
    + (el.classList.length ? "." + [...el.classList].join(".") : "");
  const sticksOut = (el) => el.getBoundingClientRect().right > width + 1;
  const out = [];
  for (const el of document.body.querySelectorAll("*")) {
    // The outermost elements sticking out: their children would only repeat them.
    const parent = el.parentElement;
    if (sticksOut(el) && el.getBoundingClientRect().width > 0 && !scrolls(el)
        && (parent === document.body || !sticksOut(parent))) {
      const right = Math.round(el.getBoundingClientRect().right);
      out.push(`${name(parent)} > ${name(el)} (right edge ${right} px)`);
    }
  }
  return [`page ${page} px wide in ${width} px`, ...out.slice(0, 8)];
}"""


# The scrollable wrappers (`.scroll`) whose content is wider than they are.
SCROLLED = """() => [...document.querySelectorAll(".scroll")]
  .filter((el) => el.scrollWidth > el.clientWidth + 1)
  .map((el) => `${el.scrollWidth} px of table in ${el.clientWidth} px`)"""


# --------------------------------------------------------------------------------------------
# The world


def _moved_corners(content: bytes) -> bytes:
    """The corner list with its first corner half a metre further east."""
    corners = readers.read_landmarks(content, name="corners")
    xy = np.array(corners.xy, dtype=float)
    xy[0, 0] += 0.5
    lines = [f"{cid} {x:.6f} {y:.6f}" for cid, (x, y) in zip(corners.ids, xy, strict=True)]
    return ("\n".join(lines) + "\n").encode()


@dataclass
class World:
    users: dict[str, object] = field(default_factory=dict)
    bs: dict[str, Submission] = field(default_factory=dict)
    rescoring_url: str = ""
    rescoring_id: int = 0
    corners: int = 0  # the amended corner list's series


def _world() -> World:
    demo_benchmark_seed()
    demo_solutions_seed()
    laser = demo_solutions(dataset_key=OFFICE)[1]
    submitter = UserFactory(username="sweep-submitter")
    world = World(
        users={
            "submitter": submitter,
            "reviewer": ReviewerFactory(username="sweep-reviewer"),
            "curator": CuratorFactory(username="sweep-curator"),
        }
    )
    world.bs["draft"] = submission_create(
        owner=submitter, details=service_details(laser, title=f"Draft: {QUOTED}")
    )
    world.bs["published"] = submitted(submitter, laser, title=QUOTED, publish=True)
    world.bs["hidden"] = submitted(submitter, laser, title=APOSTROPHE)
    failed = submitted(submitter, laser, title="Relative-time laser run", score=False)
    # As scoring leaves a BS whose every attempt failed (scoring.services._fail).
    Submission.objects.filter(pk=failed.pk).update(
        status=Status.FAILED,
        attempts=django_settings.SCORING_MAX_ATTEMPTS,
        failure="ATE: fewer than 2 ground-truth timestamps fall inside the estimate's time span",
    )
    world.bs["failed"] = Submission.objects.get(pk=failed.pk)
    # A finished re-scoring: the office's corners amended, every affected BS re-scored here.
    corners = GroundTruthSeries.objects.get(
        kind=GroundTruthKind.CORNERS, location__key="demo-office"
    )
    amendment, rescoring = ground_truth_amend_and_rescore(
        series=corners,
        content=_moved_corners(version_content(series_current_version(corners))),
        file_name="corners-v2.txt",
        author=world.users["curator"],
        justification='the first corner is half a metre further east ("door" side)',
    )
    assert rescoring is not None and rescoring.total >= 1
    for entry in rescoring.entries.all():
        rescoring_run_entry(entry_id=entry.pk)
    world.corners = corners.pk
    world.rescoring_id = rescoring.pk
    world.rescoring_url = reverse(
        "groundtruth:rescoring", args=[corners.pk, amendment.version.number]
    )
    return world


# --------------------------------------------------------------------------------------------
# What each role looks at


@dataclass(frozen=True)
class Visit:
    label: str  # the screenshot's name
    url: str
    status: int = 200
    fits: bool = False  # its tables need no scrolling of their own at 1366 px either


def _table_views(bs: Submission) -> list[Visit]:
    table = reverse("scoring:table")
    views = [Visit("table", table, fits=True)]
    views += [Visit(f"table-by-{key}", f"{table}?group={key}", fits=True) for key in GROUP_FIELDS]
    views += [
        Visit("table-by-bp-dataset", f"{table}?group=bp&group=dataset", fits=True),
        Visit("table-sorted", f"{table}?sort=-sle_mean", fits=True),
        Visit("table-filtered", f"{table}?text=laser&bp=laser", fits=True),
        Visit("table-small-pages", f"{table}?size=25&page=2"),
        Visit("table-bad-parameter", f"{table}?group=colour", status=400),
        *[
            Visit(f"table-source-{source}", f"{table}?source={source}", fits=True)
            for source in ("groundtruth", "extended")
        ],
        Visit("table-source-by-dataset", f"{table}?source=extended&group=dataset", fits=True),
    ]
    instance = bs.bp_instance
    same = Submission.objects.filter(
        bp_instance=instance, status=Status.SCORED, published=True
    ).values_list("pk", flat=True)
    compare = reverse("scoring:compare", args=[instance.bp.key, instance.dataset.key])
    chosen = "&".join(f"bs={pk}" for pk in same)
    views.append(Visit("compare", f"{compare}?{chosen}"))
    views.append(Visit("compare-source", f"{compare}?{chosen}&source=extended"))
    return views


def _public(world: World) -> list[Visit]:
    bs = world.bs["published"]
    instance = bs.bp_instance
    series = GroundTruthSeries.objects.order_by("pk")
    pose = series.filter(kind=GroundTruthKind.POSE).first() or series.first()
    number = GroundTruthVersion.objects.filter(series=pose).order_by("number").first().number
    key = instance.dataset.key
    visits = [
        Visit("home", reverse("home")),
        Visit("bps", reverse("catalog:bps")),
        Visit("bp", reverse("catalog:bp", args=[instance.bp.key])),
        Visit("datasets", reverse("catalog:datasets")),
        Visit("dataset", reverse("catalog:dataset", args=[instance.dataset.key])),
        Visit("location", reverse("catalog:location", args=[instance.dataset.location.key])),
        Visit("instance", reverse("catalog:instance", args=[instance.bp.key, key])),
        Visit("ground-truth", reverse("groundtruth:index")),
        Visit("ground-truth-series", reverse("groundtruth:series", args=[pose.pk])),
        Visit("ground-truth-version", reverse("groundtruth:version", args=[pose.pk, number])),
        Visit("bs-published", bs.get_absolute_url()),
        Visit("api-docs", reverse("api:docs")),
    ]
    demo = Submission.objects.exclude(owner=world.users["submitter"]).filter(published=True)
    visits.append(Visit("bs-demo", demo.order_by("pk").first().get_absolute_url()))
    return visits + _table_views(bs)


def _visits(world: World) -> dict[str, list[Visit]]:
    bs = world.bs
    draft = bs["draft"]
    signed_in = [
        Visit("profile", reverse("profile")),
        Visit("my-solutions", reverse("submissions:list")),
        Visit("new", reverse("submissions:new")),
        Visit("helpers", reverse("submissions:helpers")),
    ]
    return {
        "anonymous": [
            *_public(world),
            Visit("login", reverse("login")),
            Visit("signup", reverse("signup")),
        ],
        "submitter": [
            *signed_in,
            *[
                Visit(f"draft-{step}", reverse("submissions:edit", args=[draft.pk, step]))
                for step in STEPS
            ],
            Visit("draft-delete", reverse("submissions:delete", args=[draft.pk])),
            Visit("bs-draft", draft.get_absolute_url()),
            Visit("bs-failed", bs["failed"].get_absolute_url()),
            Visit("bs-hidden", bs["hidden"].get_absolute_url()),
            Visit("bs-published", bs["published"].get_absolute_url()),
            Visit("table", reverse("scoring:table")),
        ],
        "reviewer": [
            *signed_in[:2],
            Visit("bs-failed", bs["failed"].get_absolute_url()),
            Visit("bs-hidden", bs["hidden"].get_absolute_url()),
            Visit("rescoring", world.rescoring_url),
            Visit("table", reverse("scoring:table")),
            Visit("review", reverse("submissions:review")),
            Visit("review-hidden", reverse("submissions:review") + "?status=hidden"),
        ],
        # What differs for a curator: the amend and create forms, every hidden BS.
        "curator": [
            Visit("home", reverse("home")),
            Visit("ground-truth", reverse("groundtruth:index")),
            Visit("ground-truth-series", reverse("groundtruth:series", args=[world.corners])),
            Visit("multirobot", reverse("groundtruth:multirobot")),
            Visit("bs-hidden", bs["hidden"].get_absolute_url()),
            Visit("rescoring", world.rescoring_url),
            Visit("rescorings", reverse("groundtruth:rescorings")),
            Visit(
                "rescoring-by-id",
                reverse("groundtruth:rescoring-detail", args=[world.rescoring_id]),
            ),
            Visit("table", reverse("scoring:table"), fits=True),
            Visit("profile", reverse("profile")),
            Visit("roles", reverse("roles")),
            Visit("roles-search", reverse("roles") + "?q=sweep"),
            Visit("review", reverse("submissions:review")),
        ],
    }


def _fetches(world: World) -> list[str]:
    """Downloads, exports, the status fragment and scripts: fetched as the submitter."""
    bs = world.bs["published"]
    table = reverse("scoring:table")
    urls = [f"{table}?format={export}" for export in ("csv", "json", "latex")]
    urls += [f"{table}?group=bp&format={export}" for export in ("csv", "json", "latex")]
    urls += [
        reverse("submissions:status", args=[bs.pk]),
        reverse("submissions:plotly_js"),
        reverse("submissions:download", args=[bs.pk, bs.files.order_by("pk").first().item]),
        reverse("submissions:run_download", args=[bs.pk, bs.localization_runs.first().pk]),
        reverse("submissions:score_csv", args=[bs.pk, bs.scores.order_by("pk").first().pk]),
        reverse("favicon"),
    ]
    version = GroundTruthVersion.objects.order_by("pk").first()
    urls.append(reverse("groundtruth:download", args=[version.series_id, version.number]))
    return urls


def _page_names(resolver=None, namespace: str = ""):
    """The names of every URL pattern but the API's and the admin's."""
    for entry in (resolver or get_resolver()).url_patterns:
        if isinstance(entry, URLResolver):
            if entry.namespace in ("admin", "api"):
                continue
            yield from _page_names(entry, ":".join(filter(None, [namespace, entry.namespace])))
        elif isinstance(entry, URLPattern) and entry.name:
            yield f"{namespace}:{entry.name}" if namespace else entry.name


def _name_of(url: str) -> str:
    return resolve(urlsplit(url).path).view_name


# --------------------------------------------------------------------------------------------
# Looking at a page


@dataclass
class Watch:
    """What the browser reports while a page loads: console errors, failed requests."""

    problems: list[str] = field(default_factory=list)
    refused: str = ""  # the URL of a page expected to answer >= 400 (the console says so)

    def attach(self, page: Page) -> None:
        page.on("console", self._console)
        page.on("pageerror", lambda error: self.problems.append(f"script error: {error}"))
        page.on("requestfailed", self._failed)
        page.on("response", self._response)

    def _console(self, message) -> None:
        refused = self.refused and message.location.get("url") == self.refused
        if message.type == "error" and not refused:
            self.problems.append(f"console error: {message.text}")

    def _failed(self, request) -> None:
        # A request still in flight when the next page opens is aborted by the browser.
        if request.failure != "net::ERR_ABORTED":
            self.problems.append(f"request failed: {request.url} ({request.failure})")

    def _response(self, response) -> None:
        if response.status >= 400 and response.request.resource_type != "document":
            self.problems.append(f"{response.status}: {response.url}")


def _look(
    page: Page, base: str, visit: Visit, watch: Watch, width: str, exports: set[str]
) -> list[str]:
    watch.problems.clear()
    watch.refused = base + visit.url if visit.status >= 400 else ""
    response = page.goto(base + visit.url)
    page.wait_for_load_state("load")
    problems = []
    if response is None or response.status != visit.status:
        problems.append(f"answered {response and response.status}, expected {visit.status}")
    text = page.locator("body").inner_text() + "\n" + page.title()
    for pattern, what in ((TEMPLATE_SYNTAX, "template syntax"), (ENTITY, "entity text")):
        for match in pattern.finditer(text):
            around = text[max(0, match.start() - 40) : match.end() + 40].replace("\n", " ")
            problems.append(f"{what} visible: …{around}…")
    # The export links as the page gives them (CSV, JSON, LaTeX of this view): fetched later.
    exports.update(page.eval_on_selector_all("a[href*='format=']", "as => as.map(a => a.href)"))
    icons = page.locator("link[rel~=icon]")
    if icons.count() == 0:
        problems.append("no <link rel=icon>")
    undrawn = draw_charts(page)  # charts.js draws each chart as it is scrolled into view
    if undrawn:
        problems.append("charts not drawn: " + ", ".join(undrawn))
    overflow = page.evaluate(OVERFLOW)
    if overflow:
        problems.append(f"horizontal overflow at {width} px: " + "; ".join(overflow))
    if visit.fits and width == "1366":
        scrolled = page.evaluate(SCROLLED)
        if scrolled:
            problems.append("a table needs scrolling at 1366 px: " + "; ".join(scrolled))
    return problems + watch.problems


def _session_cookie(user, base: str) -> dict[str, object]:
    session = SessionStore()
    session[SESSION_KEY] = str(user.pk)
    session[BACKEND_SESSION_KEY] = "django.contrib.auth.backends.ModelBackend"
    session[HASH_SESSION_KEY] = user.get_session_auth_hash()
    session.save()
    return {"name": django_settings.SESSION_COOKIE_NAME, "value": session.session_key, "url": base}


# --------------------------------------------------------------------------------------------
# The test


def test_every_page_at_both_widths_for_every_role(
    browser: Browser, live_server, settings, tmp_path, page_rates_lifted
):
    settings.MEDIA_ROOT = tmp_path / "media"
    world = _world()
    base = live_server.url
    folder = screenshots_folder()
    for old in folder.glob("*.png"):  # a page gone since the last run leaves no stale picture
        old.unlink()
    visits = _visits(world)

    # Every page of the URLconf is looked at, fetched, or excluded with a reason.
    reached = {_name_of(v.url) for role in visits.values() for v in role}
    reached |= {_name_of(url) for url in _fetches(world)}
    unaccounted = set(_page_names()) - reached - set(EXCLUDED)
    assert not unaccounted, f"pages neither visited nor excluded: {sorted(unaccounted)}"
    assert not (set(EXCLUDED) & reached), "an excluded page is visited: drop its exclusion"
    assert FETCHED <= reached

    problems: list[str] = []
    for role, role_visits in visits.items():
        context = browser.new_context(viewport=WIDTHS["1366"])
        if role != "anonymous":
            context.add_cookies([_session_cookie(world.users[role], base)])
        page = context.new_page()
        page.set_default_timeout(STEP_TIMEOUT_MS)
        watch = Watch()
        watch.attach(page)
        exports: set[str] = set()
        for width, viewport in WIDTHS.items():
            page.set_viewport_size(viewport)
            for visit in role_visits:
                found = _look(page, base, visit, watch, width, exports)
                problems += [f"{role} {visit.label} @{width}: {p}" for p in found]
                page.screenshot(
                    path=str(folder / f"{role}-{visit.label}-{width}.png"), full_page=True
                )
        fetches = [base + url for url in _fetches(world)] if role == "submitter" else []
        for url in fetches + sorted(exports):
            answer = context.request.get(url)
            if answer.status != 200:
                problems.append(f"{role} fetch {url}: {answer.status}")
            answer.dispose()
        if role == "anonymous":  # every table view's three exports
            formats = {parse_qs(urlsplit(url).query)["format"][0] for url in exports}
            assert formats == {"csv", "json", "latex"}
            assert len(exports) >= 3 * len([v for v in role_visits if v.fits])
        context.close()
    (folder / "problems.txt").write_text("".join(f"{p}\n" for p in problems))
    assert problems == [], f"{len(problems)} problems:\n" + "\n".join(problems)
