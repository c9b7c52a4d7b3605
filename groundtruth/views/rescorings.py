"""Re-scoring pages: every re-scoring (after a ground-truth amendment or an engine upgrade)
with its progress, and the curator's button that re-scores the BSs an older engine scored
(`scoring.outdated`). Curators and reviewers read them; only curators start a re-scoring."""

from django.contrib import messages
from django.contrib.auth.decorators import login_required
from django.core.exceptions import PermissionDenied
from django.db.models import Count, Q
from django.http import HttpRequest, HttpResponse
from django.shortcuts import get_object_or_404, redirect, render
from django.template.defaultfilters import pluralize
from django.urls import reverse
from django.views.decorators.http import require_http_methods, require_safe

from portal.roles import is_curator, is_reviewer
from scoring.engine import ENGINE_VERSION
from scoring.engine.changelog import changelog_blocks, changelog_entry
from scoring.models import Rescoring, RescoringStatus
from scoring.outdated import engine_rescoring_start, outdated_submissions
from scoring.rescoring import rescoring_progress, rescoring_rows

FINISHED = [RescoringStatus.DONE, RescoringStatus.FAILED]


def rescoring_page(request: HttpRequest, rescoring: Rescoring, progress_url: str) -> HttpResponse:
    """The progress, before/after and rank-change page of one re-scoring; the progress part
    alone for htmx's polling (a full reload once it finishes)."""
    progress = rescoring_progress(rescoring)
    context = {
        "version": rescoring.version,
        "rescoring": rescoring,
        "progress": progress,
        "progress_url": progress_url,
        "changelog": _changelog(rescoring),
    }
    if request.headers.get("HX-Request"):
        response = render(request, "groundtruth/_rescoring_progress.html", context)
        if progress["finished"]:
            response["HX-Refresh"] = "true"
        return response
    context["rows"] = rescoring_rows(rescoring)
    return render(request, "groundtruth/rescoring.html", context)


def _changelog(rescoring: Rescoring) -> list[tuple[str, list[str]]] | None:
    """What the engine's changelog says of an engine re-scoring's version (None otherwise)."""
    if rescoring.version is not None:
        return None
    entry = changelog_entry(rescoring.engine_version)
    return changelog_blocks(entry) if entry else []


def _check_reviewer(request: HttpRequest) -> None:
    if not is_reviewer(request.user):
        raise PermissionDenied("the re-scorings are for curators and reviewers")


@login_required
@require_safe
def rescoring_detail_by_id(request: HttpRequest, pk: int) -> HttpResponse:
    """One re-scoring, whatever started it (curators and reviewers)."""
    _check_reviewer(request)
    rescoring = get_object_or_404(Rescoring.objects.select_related("version__series"), pk=pk)
    return rescoring_page(request, rescoring, reverse("groundtruth:rescoring-detail", args=[pk]))


@login_required
@require_http_methods(["GET", "HEAD", "POST"])
def rescoring_index(request: HttpRequest) -> HttpResponse:
    """Every re-scoring, newest first, and how many BSs an older engine scored; a curator's
    POST re-scores those with the current engine."""
    _check_reviewer(request)
    if request.method == "POST":
        if not is_curator(request.user):
            raise PermissionDenied("only curators start a re-scoring")
        rescoring = engine_rescoring_start(started_by=request.user.get_username())
        if rescoring is None:
            messages.info(request, f"No BS is scored by an engine older than {ENGINE_VERSION}.")
            return redirect("groundtruth:rescorings")
        total = rescoring.total
        messages.success(request, f"Re-scoring {total} BS{pluralize(total)} with {ENGINE_VERSION}.")
        return redirect("groundtruth:rescoring-detail", pk=rescoring.pk)
    rescorings = Rescoring.objects.select_related("version__series").annotate(
        finished=Count("entries", filter=Q(entries__status__in=FINISHED)),
        failed=Count("entries", filter=Q(entries__status=RescoringStatus.FAILED)),
    )
    context = {
        "rescorings": rescorings.order_by("-created_at", "-pk")[:200],
        "outdated": outdated_submissions().count(),
        "engine_version": ENGINE_VERSION,
        "is_curator": is_curator(request.user),
    }
    return render(request, "groundtruth/rescorings.html", context)
