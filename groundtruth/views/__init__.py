"""Ground-truth pages: everyone browses and downloads versions; only curators amend, and only
curators build multi-robot datasets (their consistency check reads the components' poseGT)."""

from django.contrib import messages
from django.contrib.auth.decorators import login_required
from django.core.exceptions import PermissionDenied
from django.http import FileResponse, HttpRequest, HttpResponse
from django.shortcuts import get_object_or_404, redirect, render
from django.views.decorators.http import require_http_methods, require_safe

from catalog.models import Dataset, Location
from catalog.selectors import multirobot_datasets
from groundtruth.forms import AmendForm, ComponentFormSet, MultiRobotForm
from groundtruth.models import GroundTruthSeries, GroundTruthVersion
from groundtruth.multirobot import (
    ComponentSpec,
    MultiRobotError,
    MultiRobotInconsistent,
    multirobot_check,
    multirobot_dataset_create,
    multirobot_suggest_shifts,
)
from groundtruth.presenters import check_view
from groundtruth.selectors import series_list, series_versions
from groundtruth.services import (
    Amendment,
    GroundTruthError,
    ground_truth_amend,
    ground_truth_series_store,
)
from groundtruth.views.rescorings import rescoring_page
from portal.downloads import attachment
from portal.roles import is_curator, is_reviewer
from scoring.charts import PLOTLY_BUNDLE_VERSION
from scoring.engine.errors import FormatError
from scoring.models import Rescoring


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
    rescoring = get_object_or_404(Rescoring.objects.select_related("version"), version=version)
    return rescoring_page(request, rescoring, request.path)


# --------------------------------------------------------------------------------------------
# The curator's multi-robot page: build a multi-robot dataset, check it, save it


COMPONENTS_PREFIX = "components"


def _component_rows(data: dict[str, str], *, extra: int = 0) -> ComponentFormSet:
    """The posted rows again, unbound (no errors shown), with `extra` new rows: "add row"."""
    total = int(data.get(f"{COMPONENTS_PREFIX}-TOTAL_FORMS", 0) or 0)
    fields = ("dataset", "shift_s", "range_m")
    initial = []
    for i in range(min(total, ComponentFormSet.max_num)):
        posted = {f: data.get(f"{COMPONENTS_PREFIX}-{i}-{f}", "") for f in fields}
        initial.append({f: value for f, value in posted.items() if value})
    initial += [{} for _ in range(min(extra, ComponentFormSet.max_num - len(initial)))]
    return ComponentFormSet(prefix=COMPONENTS_PREFIX, initial=initial)


def _multirobot_page(
    request: HttpRequest,
    form: MultiRobotForm,
    formset: ComponentFormSet,
    *,
    check=None,
    status: int = 200,
) -> HttpResponse:
    context = {
        "form": form,
        "formset": formset,
        "check": check,
        "existing": multirobot_datasets(),
        "plotly_version": PLOTLY_BUNDLE_VERSION,
    }
    return render(request, "groundtruth/multirobot.html", context, status=status)


def _specs(formset: ComponentFormSet) -> list[ComponentSpec]:
    return [
        ComponentSpec(dataset=row["dataset"], shift_s=row["shift_s"], range_m=row["range_m"])
        for row in (f.cleaned_data for f in formset.forms)
        if row
    ]


def _with_suggested_shifts(data):
    """The posted form with each component's shift replaced by its suggested one (the
    hidden `suggested-N` fields the check's "Use the suggested shifts" button sends)."""
    data = data.copy()
    for key in [k for k in data if k.startswith("suggested-")]:
        index = key.removeprefix("suggested-")
        if index.isdigit() and data[key] not in ("", "None"):
            data[f"{COMPONENTS_PREFIX}-{index}-shift_s"] = data[key]
    return data


@login_required
@require_http_methods(["GET", "POST"])
def multirobot(request: HttpRequest) -> HttpResponse:
    """Curators: build a multi-robot dataset (key, components with shifts, the check's
    parameters), "Check" it against D4.1's condition (the verdict, the conflicts, the chart,
    the suggested shifts) and "Save" it, which the service refuses when it is inconsistent."""
    if not is_curator(request.user):
        raise PermissionDenied("only curators build multi-robot datasets")
    if request.method == "GET":
        return _multirobot_page(
            request, MultiRobotForm(), ComponentFormSet(prefix=COMPONENTS_PREFIX)
        )
    action = request.POST.get("action", "check")
    if action == "add_row":
        return _multirobot_page(
            request, MultiRobotForm(request.POST), _component_rows(request.POST, extra=1)
        )
    data = _with_suggested_shifts(request.POST) if action == "use_suggested" else request.POST
    form = MultiRobotForm(data)
    formset = ComponentFormSet(data, prefix=COMPONENTS_PREFIX)
    if not (form.is_valid() and formset.is_valid()):
        return _multirobot_page(request, form, formset, status=400)
    window_s = form.cleaned_data["window_s"]
    cell_m = form.cleaned_data["cell_m"]
    try:
        if action == "save":
            dataset = multirobot_dataset_create(
                curator=request.user,
                key=form.cleaned_data["key"],
                description=form.cleaned_data["description"],
                components=_specs(formset),
                window_s=window_s,
                cell_m=cell_m,
            )
            messages.success(request, f"Created the multi-robot dataset {dataset.key}.")
            return redirect(dataset)
        check = multirobot_check(components=_specs(formset), window_s=window_s, cell_m=cell_m)
    except MultiRobotInconsistent as error:
        form.add_error(None, str(error))
        view = check_view(error.check, suggested=multirobot_suggest_shifts(error.check))
        return _multirobot_page(request, form, formset, check=view, status=400)
    except MultiRobotError as error:
        form.add_error(None, str(error))
        return _multirobot_page(request, form, formset, status=400)
    suggested = None if check.result.consistent else multirobot_suggest_shifts(check)
    return _multirobot_page(request, form, formset, check=check_view(check, suggested=suggested))
