"""The BS page and what hangs off it: downloads, per-item CSVs, progress and publication.

Views stay thin: who may see a BS is `submissions.selectors`' answer, every change goes
through `submissions.services`, and domain errors become HTTP here (SubmissionNotFound → 404,
SubmissionPermissionError → 403, any other SubmissionError → a message and a redirect). What
the page shows is `submissions.presenters`' (the items, the score blocks, their charts, which
`scoring.charts` draws server-side with plotly's Python API; plotly.js is the partial bundle
vendored in static/vendor/plotly/).
"""

from __future__ import annotations

import hashlib
from collections.abc import Callable
from pathlib import Path

from django.conf import settings
from django.contrib import messages
from django.contrib.auth.decorators import login_required
from django.core.cache import cache
from django.core.exceptions import PermissionDenied
from django.http import FileResponse, Http404, HttpRequest, HttpResponse
from django.shortcuts import redirect, render
from django.urls import reverse
from django.views.decorators.cache import never_cache
from django.views.decorators.gzip import gzip_page
from django.views.decorators.http import require_POST, require_safe

from portal.links import absolute_url
from portal.ratelimits import rate_limited
from portal.shared_pages import gets_the_shared_page
from scoring.charts import PLOTLY_BUNDLE
from scoring.selectors import score_arrays
from submissions.downloads import item_attachment, robot_attachment, run_attachment
from submissions.models import Status, Submission
from submissions.presenters.page import page_context, status_context, submission_page_version
from submissions.presenters.score_csv import score_csv_text
from submissions.selectors import SubmissionNotFound, submission_get
from submissions.services import (
    SubmissionError,
    SubmissionPermissionError,
    submission_copy,
    submission_hide,
    submission_publish,
)

PLOTLY_JS = Path(settings.BASE_DIR) / "static" / PLOTLY_BUNDLE


def _visible_submission(request: HttpRequest, pk: int) -> Submission:
    try:
        return submission_get(user=request.user, pk=pk)
    except SubmissionNotFound:
        raise Http404("no such Benchmark Solution") from None


# An anonymous visitor's page of a BS in a final state is kept this long at most; any change
# it could show makes a new version at once (submission_page_version): the limit bounds what a
# catalog edit (a dataset's name) leaves stale, as for the score table.
PAGE_CACHE_S = 300


@require_safe
@rate_limited("solution_page")  # its plots cost; the status block it polls is not counted
def submission_detail(request: HttpRequest, pk: int) -> HttpResponse:
    submission = _visible_submission(request, pk)
    key = _anonymous_page_key(request, submission)
    if key is None:
        return _detail_response(request, submission)
    version = submission_page_version(submission)
    cached = cache.get(key)
    if cached is not None and cached[0] == version:
        return HttpResponse(cached[1])
    response = _detail_response(request, submission)
    if response.status_code == 200:
        cache.set(key, (version, response.content), PAGE_CACHE_S)
    return response


def _detail_response(request: HttpRequest, submission: Submission) -> HttpResponse:
    context = page_context(
        user=request.user,
        submission=submission,
        page_url=absolute_url(request, submission.get_absolute_url()),
    )
    return render(request, "submissions/detail.html", context)


def _anonymous_page_key(request: HttpRequest, submission: Submission) -> str | None:
    """The cache key of the page as every anonymous visitor gets it (no session, no message,
    a BS no longer queued or scoring, whose status block changes without a new version), or
    None. Half of a browsing visitor's server time was rendering BS pages (~50 ms each), the
    same HTML for all: the page has no inline script, so it holds no request's CSP nonce,
    and an anonymous visitor's has no CSRF token."""
    if not gets_the_shared_page(request):
        return None
    if submission.status not in (Status.SCORED, Status.FAILED):
        return None
    # The host too: a published BS's citation names the page's absolute URL. Not the query
    # string, which the page ignores: any `?x=…` would otherwise be one more copy kept.
    where = f"{request.get_host()}|{request.path}"
    return f"solution-page:public:{hashlib.sha256(where.encode()).hexdigest()}"


@never_cache
@require_safe
def submission_status(request: HttpRequest, pk: int) -> HttpResponse:
    """The status block the BS page polls while the BS is queued or scoring; once the state
    is final it tells htmx to reload the page (once: the reloaded page no longer polls)."""
    submission = _visible_submission(request, pk)
    response = render(request, "submissions/_status.html", status_context(submission))
    if not submission.in_progress and not submission.is_draft:
        response["HX-Refresh"] = "true"
    return response


@require_safe
def file_download(request: HttpRequest, pk: int, item: str) -> FileResponse:
    return item_attachment(_visible_submission(request, pk), item)


@require_safe
def run_download(request: HttpRequest, pk: int, run: int) -> FileResponse:
    return run_attachment(_visible_submission(request, pk), run)


@require_safe
def robot_download(request: HttpRequest, pk: int, robot: int) -> FileResponse:
    """A multi-robot BS's trajectory of robot number `robot` (R1 is 1)."""
    return robot_attachment(_visible_submission(request, pk), robot)


@require_safe
def score_csv(request: HttpRequest, pk: int, score: int) -> HttpResponse:
    """A score's per-item values (ATE per instant, RPE per relation, ...) as CSV."""
    submission = _visible_submission(request, pk)
    record = submission.scores.filter(pk=score).first()
    if record is None:
        raise Http404("this BS has no such score")
    text = score_csv_text(record, score_arrays(record))
    if text is None:
        raise Http404("this score has no per-item values")
    name = f"bs{submission.pk}-{record.measure}-{record.gt_source or 'score'}-{record.pk}.csv"
    response = HttpResponse(text, content_type="text/csv; charset=utf-8")
    response["Content-Disposition"] = f'attachment; filename="{name}"'
    response["X-Content-Type-Options"] = "nosniff"
    return response


@login_required
@require_POST
def submission_publish_view(request: HttpRequest, pk: int) -> HttpResponse:
    return _owner_change(
        request,
        pk,
        submission_publish,
        done="Published: the BS is now in the score table.",
        refused="Publishing was refused: {}",
    )


@login_required
@require_POST
def submission_hide_view(request: HttpRequest, pk: int) -> HttpResponse:
    return _owner_change(
        request, pk, submission_hide, done="Hidden: the BS is out of the score table."
    )


def _owner_change(
    request: HttpRequest,
    pk: int,
    change: Callable[..., object],
    *,
    done: str,
    refused: str = "{}",
) -> HttpResponse:
    """`change(submission=, user=)` of the owner's BS, said in a message on its page; a
    refusal of the rules is said too (`refused` holds its reason), another user's is a 403."""
    submission = _visible_submission(request, pk)
    try:
        change(submission=submission, user=request.user)
    except SubmissionPermissionError as error:
        raise PermissionDenied(error.message) from None
    except SubmissionError as error:
        messages.error(request, refused.format(error.message))
    else:
        messages.success(request, done)
    return redirect(submission)


@login_required
@require_POST
def submission_copy_view(request: HttpRequest, pk: int) -> HttpResponse:
    """A new draft from the owner's failed or scored BS: to the draft's review step, where
    every item carried over is listed and each can be replaced."""
    submission = _visible_submission(request, pk)
    try:
        draft = submission_copy(user=request.user, submission=submission)
    except SubmissionPermissionError as error:
        raise PermissionDenied(error.message) from None
    except SubmissionError as error:
        messages.error(request, f"Copying was refused: {error.message}")
        return redirect(submission)
    messages.success(
        request,
        f"Copied BS #{submission.pk} into this new draft, with every item, file and SLE run: "
        "replace what needs fixing, then submit.",
    )
    return redirect(reverse("submissions:edit", args=[draft.pk, "review"]))


@gzip_page
@require_safe
def plotly_js(request: HttpRequest) -> FileResponse:
    """plotly.js as the vendored partial bundle of the traces the portal draws (1.2 MB, 405 KB
    gzipped: static/vendor/plotly/README.md), gzipped here whatever serves the static files.

    Pages ask for it with `?v=<bundle version>`, so it can be cached for a year.
    """
    response = FileResponse(
        PLOTLY_JS.open("rb"), content_type="application/javascript; charset=utf-8"
    )
    response["Cache-Control"] = "public, max-age=31536000, immutable"
    response["X-Content-Type-Options"] = "nosniff"
    return response
