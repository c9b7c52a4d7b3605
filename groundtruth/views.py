"""Ground-truth pages: everyone browses and downloads versions; only curators amend."""

from django.contrib import messages
from django.contrib.auth.decorators import login_required
from django.core.exceptions import PermissionDenied
from django.http import FileResponse, HttpRequest, HttpResponse
from django.shortcuts import get_object_or_404, redirect, render
from django.views.decorators.http import require_http_methods, require_safe

from catalog.models import Dataset, Location
from groundtruth.forms import AmendForm
from groundtruth.models import GroundTruthSeries, GroundTruthVersion
from groundtruth.selectors import series_list, series_versions
from groundtruth.services import (
    Amendment,
    GroundTruthError,
    ground_truth_amend,
    ground_truth_series_store,
)
from portal.downloads import attachment
from portal.roles import is_curator, is_reviewer
from scoring.engine.errors import FormatError
from scoring.models import Rescoring
from scoring.rescoring import rescoring_progress, rescoring_rows


@require_safe
def series_index(request: HttpRequest) -> HttpResponse:
    return render(request, "groundtruth/series_index.html", {"series_list": series_list()})


@require_safe
def series_detail(request: HttpRequest, pk: int) -> HttpResponse:
    series = get_object_or_404(
        GroundTruthSeries.objects.select_related("location", "dataset"), pk=pk
    )
    context = {
        "series": series,
        "versions": series_versions(series),
        "form": AmendForm() if is_curator(request.user) else None,
    }
    return render(request, "groundtruth/series_detail.html", context)


@require_safe
def version_detail(request: HttpRequest, pk: int, number: int) -> HttpResponse:
    version = get_object_or_404(
        GroundTruthVersion.objects.select_related("series__location", "series__dataset", "author"),
        series_id=pk,
        number=number,
    )
    return render(request, "groundtruth/version_detail.html", {"version": version})


@require_safe
def version_download(request: HttpRequest, pk: int, number: int) -> FileResponse:
    version = get_object_or_404(GroundTruthVersion, series_id=pk, number=number)
    stem = str(version.series).replace(" ", "_").replace("(", "").replace(")", "")
    return attachment(version.file, filename=f"{stem}_v{version.number}.txt")


def _store_upload(series: GroundTruthSeries, form: AmendForm, request: HttpRequest) -> Amendment:
    """The curator's upload as the series' next version; re-scoring starts with it."""
    upload = form.cleaned_data["file"]
    return ground_truth_amend(
        series=series,
        content=upload.read(),
        file_name=upload.name,
        author=request.user,
        justification=form.cleaned_data["justification"],
    )


@login_required
@require_http_methods(["POST"])
def series_amend(request: HttpRequest, pk: int) -> HttpResponse:
    if not is_curator(request.user):
        raise PermissionDenied("only curators amend the ground truth")
    series = get_object_or_404(GroundTruthSeries, pk=pk)
    form = AmendForm(request.POST, request.FILES)
    if form.is_valid():
        try:
            amendment = _store_upload(series, form, request)
        except (FormatError, GroundTruthError) as error:
            form.add_error(
                "file" if isinstance(error, FormatError) else "justification", str(error)
            )
        else:
            messages.success(request, f"Stored version {amendment.version.number}.")
            return redirect(amendment.version)
    context = {"series": series, "versions": series_versions(series), "form": form}
    return render(request, "groundtruth/series_detail.html", context, status=400)


@login_required
@require_http_methods(["POST"])
def series_create(request: HttpRequest) -> HttpResponse:
    """Store a file in a series of a location or dataset, creating the series if it is new."""
    if not is_curator(request.user):
        raise PermissionDenied("only curators store ground truth")
    location = dataset = None
    if request.POST.get("location"):
        location = get_object_or_404(Location, key=request.POST["location"])
    else:
        dataset = get_object_or_404(Dataset, key=request.POST.get("dataset", ""))
    form = AmendForm(request.POST, request.FILES)
    back = (location or dataset).get_absolute_url()
    if not form.is_valid():
        messages.error(request, "; ".join(e for errors in form.errors.values() for e in errors))
        return redirect(back)
    upload = form.cleaned_data["file"]
    try:
        amendment = ground_truth_series_store(
            kind=request.POST.get("kind", ""),
            location=location,
            dataset=dataset,
            source=request.POST.get("source", ""),
            content=upload.read(),
            file_name=upload.name,
            author=request.user,
            justification=form.cleaned_data["justification"],
        )
    except (FormatError, GroundTruthError) as error:
        messages.error(request, str(error))
        return redirect(back)
    messages.success(request, f"Stored {amendment.version}.")
    return redirect(amendment.version)


@login_required
@require_safe
def rescoring_detail(request: HttpRequest, pk: int, number: int) -> HttpResponse:
    """Progress and summary of the re-scoring a version started (curators and reviewers)."""
    if not is_reviewer(request.user):
        raise PermissionDenied("the re-scoring summary is for curators and reviewers")
    version = get_object_or_404(
        GroundTruthVersion.objects.select_related("series"), series_id=pk, number=number
    )
    rescoring = get_object_or_404(Rescoring, version=version)
    progress = rescoring_progress(rescoring)
    context = {"version": version, "rescoring": rescoring, "progress": progress}
    if request.headers.get("HX-Request"):
        response = render(request, "groundtruth/_rescoring_progress.html", context)
        if progress["finished"]:
            response["HX-Refresh"] = "true"
        return response
    context["rows"] = rescoring_rows(rescoring)
    return render(request, "groundtruth/rescoring.html", context)
