"""The steps of the BS form that collect items: details, method, map, trajectory, SLE."""

from __future__ import annotations

from dataclasses import dataclass

from django.contrib import messages
from django.http import HttpRequest, HttpResponse

from submissions.forms import (
    SLE_ARCHIVE_LAYOUT,
    DetailsForm,
    MapForm,
    MethodForm,
    SLEForm,
    TrajectoryForm,
    dataset_streams,
    localization_datasets,
    mapping_versions,
)
from submissions.models import Item, RTSource, Submission
from submissions.views.form_layout import (
    not_applicable_rows,
    posted_data,
    posted_files,
    render_step,
)
from submissions.views.form_robots import robot_rows, save_robots
from submissions.views.form_saving import after_save, save_step


def details_changes(form: DetailsForm, submission: Submission | None) -> dict[str, object]:
    data = form.cleaned_data
    changes: dict[str, object] = {
        "bp_instance": data["bp_instance"],
        "title": data["title"],
        "authors": data["authors"],
        "corresponding_name": data["corresponding_name"],
        "corresponding_email": data["corresponding_email"],
        "faculty_name": data["faculty_name"],
        "faculty_email": data["faculty_email"],
        "sensor_streams": list(data["sensor_streams"]),
    }
    if submission is not None and data["bp_instance"] is not None:
        old_location = submission.bp_instance.dataset.location_id
        if data["bp_instance"].dataset.location_id != old_location:
            # Item 9 names a corner list of the old location: it no longer applies.
            changes["mapping_gt_version"] = None
    if data["bp_instance"] is not None and not data["bp_instance"].bp.in_given_map:
        changes["given_map"] = ""  # the map choice is the self-localization BP's alone
    return changes


def step_details(request: HttpRequest, submission: Submission) -> HttpResponse:
    form = DetailsForm(posted_data(request), initial=DetailsForm.initial_for(submission))
    saved: list[str] = []
    if request.method == "POST":
        location_before = submission.bp_instance.dataset.location_id
        saved = save_step(request, submission, form, lambda f: details_changes(f, submission))
        submission.refresh_from_db()
        location_after = submission.bp_instance.dataset.location_id
        if location_after != location_before and submission.localization_runs.exists():
            messages.warning(
                request,
                "The BP instance is now at another location: the SLE runs stored for the old "
                "one no longer apply.",
            )
        response = after_save(request, submission, "details", form, saved)
        if response is not None:
            return response
    return render_step(
        request, submission, "details", form, saved=saved, dataset_streams=dataset_streams()
    )


def step_method(request: HttpRequest, submission: Submission) -> HttpResponse:
    form = MethodForm(
        posted_data(request), posted_files(request), initial=MethodForm.initial_for(submission)
    )
    saved: list[str] = []
    if request.method == "POST":

        def changes(f: MethodForm) -> dict[str, object]:
            return {
                "scale_known": f.cleaned_data["scale_known"],
                "trajectory_interpolated": f.cleaned_data["trajectory_interpolated"],
                "rt_source": f.cleaned_data["rt_source"],
                "rt_value": f.rt_value(),
            }

        saved = save_step(request, submission, form, changes)
        response = after_save(request, submission, "method", form, saved)
        if response is not None:
            return response
        submission.refresh_from_db()
    return render_step(
        request, submission, "method", form, saved=saved, rt_value_source=RTSource.VALUE
    )


def step_map(request: HttpRequest, submission: Submission) -> HttpResponse:
    form = MapForm(
        posted_data(request),
        posted_files(request),
        submission=submission,
        initial=MapForm.initial_for(submission),
    )
    saved: list[str] = []
    if request.method == "POST":

        def changes(f: MapForm) -> dict[str, object]:
            chosen = {
                "mapping_gt_version": f.cleaned_data["mapping_gt_version"],
                "features_derived": f.cleaned_data.get("features_derived", False),
            }
            if "given_map" in f.fields:
                chosen["given_map"] = f.cleaned_data["given_map"]
            return chosen

        saved = save_step(request, submission, form, changes)
        response = after_save(request, submission, "map", form, saved)
        if response is not None:
            return response
        submission.refresh_from_db()
    stored_procedure = submission.files.filter(item=Item.FEATURE_PROCEDURE).first()
    return render_step(
        request,
        submission,
        "map",
        form,
        saved=saved,
        versions=mapping_versions(submission),
        unasked_procedure=None if "feature_procedure" in form.fields else stored_procedure,
        not_applicable=not_applicable_rows(form, submission),
    )


def step_trajectory(request: HttpRequest, submission: Submission) -> HttpResponse:
    form = TrajectoryForm(posted_data(request), posted_files(request), submission=submission)
    saved: list[str] = []
    if request.method == "POST":
        saved = save_step(request, submission, form)
        saved += save_robots(request, submission, form)
        response = after_save(request, submission, "trajectory", form, saved)
        if response is not None:
            return response
    stored_interpolation = submission.files.filter(item=Item.INTERPOLATION).first()
    return render_step(
        request,
        submission,
        "trajectory",
        form,
        saved=saved,
        unasked_interpolation=None if "interpolation" in form.fields else stored_interpolation,
        robots=robot_rows(form, submission),
        not_applicable=not_applicable_rows(form, submission),
    )


@dataclass
class SlotRow:
    slot: object  # forms.RunSlot
    field: object  # its BoundField


def step_sle(request: HttpRequest, submission: Submission) -> HttpResponse:
    datasets = localization_datasets(submission)
    form = SLEForm(posted_data(request), posted_files(request), datasets=datasets)
    saved: list[str] = []
    if request.method == "POST":
        saved = save_step(request, submission, form)
        response = after_save(request, submission, "sle", form, saved)
        if response is not None:
            return response
        datasets = localization_datasets(submission)  # what is stored now
        for slot in (s for entry in datasets for s in entry.slots):
            form.fields[slot.field_name].slot = slot
    matched = {slot.stored.pk for entry in datasets for slot in entry.slots if slot.stored}
    localization = [
        (entry, [SlotRow(slot, form[slot.field_name]) for slot in entry.slots])
        for entry in datasets
    ]
    return render_step(
        request,
        submission,
        "sle",
        form,
        saved=saved,
        localization=localization,
        other_runs=submission.localization_runs.exclude(pk__in=matched).select_related("dataset"),
        layout=SLE_ARCHIVE_LAYOUT,
        example=next(
            (slot.member_name for entry in datasets for slot in entry.slots),
            "Bicocca_2009-02-26a/1235676452.208540.csv",
        ),
    )
