"""Saving a step of the BS form: its plain fields through submission_update, each file through
its service; every error goes next to its field, and one save shows every problem."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

from django import forms
from django.contrib import messages
from django.http import HttpRequest, HttpResponse
from django.shortcuts import redirect

from scoring.engine.errors import FormatError
from scoring.engine.uploads import safe_display_name
from submissions.forms import (
    DetailsForm,
    ItemFileField,
    RunFileField,
    SLEForm,
    StepForm,
    read_sle_archive,
)
from submissions.models import Item, Submission
from submissions.services import (
    Details,
    RunUpload,
    SubmissionError,
    SubmissionInvalid,
    Upload,
    details_problems,
    submission_file_attach,
    submission_run_attach,
    submission_update,
    submission_uploads_attach,
)
from submissions.views.form_layout import FIELD_ALIASES, STEPS, step_url


def _next_step(slug: str) -> str:
    slugs = [step.slug for step in STEPS]
    return slugs[min(slugs.index(slug) + 1, len(slugs) - 1)]


def _details_of(submission: Submission) -> Details:
    """The submission's current Details, for a step to change some of them."""
    values = (submission.rt_x, submission.rt_y, submission.rt_theta)
    version = submission.mapping_gt_version
    return Details(
        bp_instance=submission.bp_instance,
        title=submission.title,
        authors=list(submission.authors),
        corresponding_name=submission.corresponding_name,
        corresponding_email=submission.corresponding_email,
        faculty_name=submission.faculty_name,
        faculty_email=submission.faculty_email,
        sensor_streams=[stream.key for stream in submission.sensor_streams.all()],
        scale_known=submission.scale_known,
        features_derived=submission.features_derived,
        trajectory_interpolated=submission.trajectory_interpolated,
        rt_source=submission.rt_source,
        rt_value=None if None in values else values,
        mapping_gt_version=version.number if version is not None else None,
        given_map=submission.given_map,
    )


def _error_text(error: Exception) -> str:
    if isinstance(error, SubmissionError):
        return error.message
    return str(error)  # FormatError and the engine's other errors: "file:line: reason"


def add_error(form: StepForm, error: Exception, field_name: str | None = None) -> None:
    """Show the error next to its field: the given one, or SubmissionError.field (each of
    them, for every problem of a SubmissionInvalid)."""
    if isinstance(error, SubmissionInvalid) and field_name is None:
        for problem in error.problems:
            add_error(form, problem)
        return
    target = field_name
    if target is None and isinstance(error, SubmissionError) and error.field:
        target = FIELD_ALIASES.get(error.field, error.field)
    if target not in form.fields:
        target = None
    form.add_error(target, _error_text(error))


# --- Every problem of a step at once -------------------------------------------------------
# A step whose own fields are invalid (a blank title, a bad email) is not saved, but the
# services' rules are still run on the rest of what it gives, so that one save shows every
# problem: the fields' own errors and the rules across fields together.


def _fallback(form: StepForm, name: str) -> object:
    """What stands for an invalid field while the others are checked: its raw text for a
    text field (a bad email is still "given"), else nothing. Problems the services find on
    that field itself are dropped (`add_problems`): the field's own error says it already."""
    if name == "bp_instance" and isinstance(form, DetailsForm):
        return form.instances.get(form.initial.get("bp_instance"))
    value = form[name].value()
    if isinstance(form.fields[name], forms.MultipleChoiceField):
        return [str(v) for v in value or ()]
    if isinstance(form.fields[name], forms.CharField):
        text = value if isinstance(value, str) else ""
        return text.splitlines() if name == "authors" else text
    return None


def add_problems(
    form: StepForm,
    base: Details,
    changes: Callable[[StepForm], dict[str, object]],
) -> None:
    """Run the services' rules on what an invalid step gives, and show what they find."""
    filled = dict(form.cleaned_data)
    for name in form.plain_names():
        if name not in filled:
            filled[name] = _fallback(form, name)
    valid = form.cleaned_data
    form.cleaned_data = filled
    try:
        details = dataclasses.replace(base, **changes(form))
    finally:
        form.cleaned_data = valid
    for problem in details_problems(details):
        target = FIELD_ALIASES.get(problem.field, problem.field)
        if target not in form.errors:
            add_error(form, problem)


def _attach_archive(request: HttpRequest, submission: Submission, form: SLEForm, upload) -> int:
    """All runs of an SLE zip, or none: read from the zip first, then stored all or nothing."""
    data = Upload.received(upload, limit_item=Item.FULL_OUTPUT)  # the archive size limit
    runs: list[RunUpload] = read_sle_archive(data.open(), safe_display_name(data.name), form.slots)
    attached = submission_uploads_attach(submission=submission, user=request.user, runs=runs)
    return len(attached.runs)


def save_step(
    request: HttpRequest,
    submission: Submission,
    form: StepForm,
    changes: Callable[[StepForm], dict[str, object]] | None = None,
) -> list[str]:
    """Store what the POST gives; errors go on the form. Returns what was stored, in words."""
    form.is_valid()
    saved: list[str] = []
    if changes is not None and form.plain_valid():
        try:
            submission_update(
                submission=submission,
                user=request.user,
                details=dataclasses.replace(_details_of(submission), **changes(form)),
            )
            saved.append("your choices on this step")
        except SubmissionError as error:
            add_error(form, error)
    elif changes is not None:
        add_problems(form, _details_of(submission), changes)
    for name, upload in form.uploads().items():
        form_field = form.fields[name]
        try:
            if isinstance(form_field, ItemFileField):
                record = submission_file_attach(
                    submission=submission,
                    user=request.user,
                    item=form_field.item,
                    upload=Upload.received(upload, limit_item=form_field.item),
                )
                saved.append(f"{Item(form_field.item).label} ({record.original_name})")
            elif isinstance(form_field, RunFileField):
                slot = form_field.slot
                record = submission_run_attach(
                    submission=submission,
                    user=request.user,
                    run=RunUpload(
                        dataset=slot.dataset.key,
                        kidnap=slot.kidnap,  # the ground truth's own value
                        upload=Upload.received(upload, limit_item=Item.TRAJECTORY),
                    ),
                )
                saved.append(f"SLE run {slot.dataset.key} at {slot.kidnap_text}")
            elif name == "sle_archive":
                count = _attach_archive(request, submission, form, upload)
                runs = "SLE run" if count == 1 else "SLE runs"
                saved.append(f"{count} {runs} from {safe_display_name(upload.name)}")
        except (FormatError, SubmissionError) as error:
            add_error(form, error, name)
    return saved


def after_save(
    request: HttpRequest, submission: Submission, slug: str, form: StepForm, saved: list[str]
) -> HttpResponse | None:
    """Redirect after a clean save (stay, or go on); None when the step is to be shown again."""
    if form.errors:
        return None
    if saved:
        messages.success(request, "Draft saved: " + "; ".join(saved) + ".")
    else:
        messages.success(request, "Draft saved (nothing new to store).")
    go_on = request.POST.get("action") == "continue"
    return redirect(step_url(submission, _next_step(slug) if go_on else slug))
