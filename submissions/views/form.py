"""The author's side of a Benchmark Solution: the list of their BSs and the multi-step form.

The form collects the 15 items of D4.1 ("List of items constituting a BS") and what the measures
need besides, in six steps:

- `details`: items 1–4 (title, authors, contacts, BP instance) and the sensor streams used;
  for a new BS this step is `submission_new`, which creates the draft;
- `method`: items 5, 6 (optional), 7, 8, whether the scale is known, whether the trajectory was
  interpolated (then item 14 is asked), and item 15 (RT source, its value, its explanation);
- `map` (optional, for ME): items 9, 10, 11, and 12 when the features were derived;
- `trajectory`: item 13, the REC file, and item 14 when the trajectory was interpolated;
- `sle` (optional): the localization algorithm and one run per localization dataset and
  kidnap timestamp, as files or as one zip (`submissions.forms.read_sle_archive`);
- `review`: everything entered, what is missing and why, and the Submit button.

A draft is private: only its owner opens its steps (anyone else gets 404), and a submitted BS
is no longer editable. Every write goes through `submissions.services`; every file is checked
there by the scoring engine's readers, and a refused file is shown next to its field with its
`file:line: reason` and is not stored, while the other fields of the same save are.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass

from django import forms
from django.contrib import messages
from django.contrib.auth.decorators import login_required
from django.http import Http404, HttpRequest, HttpResponse
from django.shortcuts import redirect, render
from django.urls import reverse
from django.views.decorators.http import require_http_methods, require_POST, require_safe

from scoring.engine.errors import FormatError, ScoringError
from scoring.engine.uploads import safe_display_name
from submissions.forms import (
    SLE_ARCHIVE_LAYOUT,
    DetailsForm,
    ItemFileField,
    MapForm,
    MethodForm,
    RunFileField,
    SLEForm,
    StepForm,
    TrajectoryForm,
    dataset_streams,
    localization_datasets,
    mapping_versions,
    read_sle_archive,
)
from submissions.models import Item, LocalizationRun, RTSource, Submission, SubmissionFile
from submissions.scoreability import submission_scoring_problems
from submissions.selectors import can_change, submissions_listed_of, submissions_of
from submissions.services import (
    Details,
    RunUpload,
    SubmissionError,
    SubmissionInvalid,
    Upload,
    details_problems,
    missing_items,
    submission_create,
    submission_delete_draft,
    submission_file_attach,
    submission_run_attach,
    submission_submit,
    submission_update,
    submission_uploads_attach,
)


@dataclass(frozen=True)
class Step:
    slug: str
    title: str
    what: str
    optional: bool = False


STEPS = (
    Step("details", "Details", "items 1–4, sensor streams"),
    Step("method", "Method", "items 5–8, scale, RT (item 15)"),
    Step("map", "Map", "items 9–12, for ME", optional=True),
    Step("trajectory", "Trajectory", "item 13, REC, item 14"),
    Step("sle", "SLE", "localization runs", optional=True),
    Step("review", "Review", "check and submit"),
)
STEP_BY_SLUG = {step.slug: step for step in STEPS}

# Where each item and each field of Details is asked (for links and for errors).
FIELD_STEP = {
    "title": "details",
    "authors": "details",
    "corresponding_name": "details",
    "corresponding_email": "details",
    "faculty_name": "details",
    "faculty_email": "details",
    "bp_instance": "details",
    "sensor_streams": "details",
    "scale_known": "method",
    "trajectory_interpolated": "method",
    "rt_source": "method",
    "rt_value": "method",
    Item.ALGORITHM: "method",
    Item.SOURCE_CODE: "method",
    Item.FULL_OUTPUT: "method",
    Item.OUTPUT_FORMAT: "method",
    Item.RT_EXPLANATION: "method",
    "mapping_gt_version": "map",
    "features_derived": "map",
    Item.FEATURES: "map",
    Item.ASSOCIATIONS: "map",
    Item.FEATURE_PROCEDURE: "map",
    Item.TRAJECTORY: "trajectory",
    Item.REC: "trajectory",
    Item.INTERPOLATION: "trajectory",
    Item.SLE_ALGORITHM: "sle",
    "sle_runs": "sle",
}
STEP_ITEMS = {
    slug: {key for key, where in FIELD_STEP.items() if where == slug} for slug in STEP_BY_SLUG
}
# SubmissionError.field values that are shown on another field of the form.
FIELD_ALIASES = {"rt_value": "rt_x", "sle_runs": "sle_archive"}

PARTIAL_SAVE_NOTE = (
    "Each file is checked by the scoring engine's readers when you save. A refused file is not "
    "stored (its error, with file, line and reason, is shown next to it); the other fields and "
    "files of the same save are stored."
)


# --------------------------------------------------------------------------------------------
# Helpers


def _posted(request: HttpRequest) -> object:
    """The form's data on a POST, even an empty one (`request.POST or None` would leave that
    form unbound: no errors, no cleaned_data, and saving it was a server error)."""
    return request.POST if request.method == "POST" else None


def _uploaded(request: HttpRequest) -> object:
    return request.FILES if request.method == "POST" else None


def _own_submission_or_404(request: HttpRequest, pk: int) -> Submission:
    """The user's own BS (any state); anyone else's, draft or not, is a 404."""
    submission = submissions_of(request.user).filter(pk=pk).first()
    if submission is None or not can_change(request.user, submission):
        raise Http404("no such BS among yours")
    return submission


def _not_editable(request: HttpRequest, submission: Submission) -> HttpResponse:
    messages.info(
        request,
        f"This BS is {submission.get_status_display()}: a submitted BS cannot be changed.",
    )
    return redirect(submission.get_absolute_url())


def _step_url(submission: Submission, slug: str) -> str:
    return reverse("submissions:edit", args=[submission.pk, slug])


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
    )


def _error_text(error: Exception) -> str:
    if isinstance(error, SubmissionError):
        return error.message
    return str(error)  # FormatError and the engine's other errors: "file:line: reason"


def _add_error(form: StepForm, error: Exception, field_name: str | None = None) -> None:
    """Show the error next to its field: the given one, or SubmissionError.field (each of
    them, for every problem of a SubmissionInvalid)."""
    if isinstance(error, SubmissionInvalid) and field_name is None:
        for problem in error.problems:
            _add_error(form, problem)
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
    that field itself are dropped (`_add_problems`): the field's own error says it already."""
    if name == "bp_instance" and isinstance(form, DetailsForm):
        return form.instances.get(form.initial.get("bp_instance"))
    value = form[name].value()
    if isinstance(form.fields[name], forms.MultipleChoiceField):
        return [str(v) for v in value or ()]
    if isinstance(form.fields[name], forms.CharField):
        text = value if isinstance(value, str) else ""
        return text.splitlines() if name == "authors" else text
    return None


def _add_problems(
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
            _add_error(form, problem)


def _missing(submission: Submission) -> list[tuple[str, str]]:
    """missing_items, plus item 9 when associations are stored without it (submit refuses)."""
    missing = list(missing_items(submission))
    has_associations = any(file.item == Item.ASSOCIATIONS for file in submission.files.all())
    if has_associations and submission.mapping_gt_version_id is None:
        missing.append(
            ("mapping_gt_version", "item 9: name the mappingGT version the associations refer to")
        )
    return missing


def _label_of(key: str) -> str:
    if key in Item.values:
        return Item(key).label
    return {
        "mapping_gt_version": "9 · mappingGT version",
        "sle_runs": "SLE runs",
        "bp_instance": "4 · BP instance",
    }.get(key, key.replace("_", " "))


@dataclass
class NavStep:
    step: Step
    url: str | None
    state: str  # complete | missing | optional | ready | new
    missing: int
    current: bool


def _nav(submission: Submission | None, current: str) -> list[NavStep]:
    if submission is None:
        return [NavStep(step, None, "new", 0, step.slug == current) for step in STEPS]
    missing = _missing(submission)
    present = set(submission.files.values_list("item", flat=True))
    has_runs = submission.localization_runs.exists()
    nav = []
    for step in STEPS:
        if step.slug == "review":
            count = len(missing)
            state = "ready" if not count else "missing"
        else:
            count = sum(1 for key, _ in missing if key in STEP_ITEMS[step.slug])
            given = bool(present & STEP_ITEMS[step.slug])
            if step.slug == "map":
                given = given or submission.mapping_gt_version_id is not None
            if step.slug == "sle":
                given = given or has_runs
            if count:
                state = "missing"
            elif step.optional and not given:
                state = "optional"
            else:
                state = "complete"
        nav.append(
            NavStep(step, _step_url(submission, step.slug), state, count, step.slug == current)
        )
    return nav


@dataclass
class FileRow:
    """A file field of a step with what is stored for it and why it is still needed."""

    field: object  # the BoundField
    stored: SubmissionFile | LocalizationRun | None
    missing: str | None = None


def _file_rows(form: StepForm, submission: Submission) -> dict[str, FileRow]:
    stored = {record.item: record for record in submission.files.all()}
    reasons = dict(_missing(submission))
    return {
        name: FileRow(form[name], stored.get(form.fields[name].item), reasons.get(name))
        for name in form.file_names()
        if isinstance(form.fields[name], ItemFileField)
    }


def _render_step(
    request: HttpRequest,
    submission: Submission | None,
    slug: str,
    form: StepForm | None,
    *,
    saved: list[str] | None = None,
    **context: object,
) -> HttpResponse:
    context.update(
        {
            "submission": submission,
            "step": STEP_BY_SLUG[slug],
            "steps": _nav(submission, slug),
            "form": form,
            "saved": saved or [],
            "refused": bool(form is not None and form.errors),
            "partial_save_note": PARTIAL_SAVE_NOTE,
        }
    )
    if form is not None and submission is not None:
        context.setdefault("files", _file_rows(form, submission))
    return render(request, f"submissions/step_{slug}.html", context)


# --------------------------------------------------------------------------------------------
# Saving a step: its plain fields through submission_update, each file through its service


def _attach_archive(request: HttpRequest, submission: Submission, form: SLEForm, upload) -> int:
    """All runs of an SLE zip, or none: read from the zip first, then stored all or nothing."""
    data = Upload.received(upload, limit_item=Item.FULL_OUTPUT)  # the archive size limit
    runs: list[RunUpload] = read_sle_archive(data.open(), safe_display_name(data.name), form.slots)
    attached = submission_uploads_attach(submission=submission, user=request.user, runs=runs)
    return len(attached.runs)


def _save_step(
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
            _add_error(form, error)
    elif changes is not None:
        _add_problems(form, _details_of(submission), changes)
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
            _add_error(form, error, name)
    return saved


def _after_save(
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
    return redirect(_step_url(submission, _next_step(slug) if go_on else slug))


# --------------------------------------------------------------------------------------------
# The steps


def _details_changes(form: DetailsForm, submission: Submission | None) -> dict[str, object]:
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
    return changes


def _step_details(request: HttpRequest, submission: Submission) -> HttpResponse:
    form = DetailsForm(_posted(request), initial=DetailsForm.initial_for(submission))
    saved: list[str] = []
    if request.method == "POST":
        location_before = submission.bp_instance.dataset.location_id
        saved = _save_step(request, submission, form, lambda f: _details_changes(f, submission))
        submission.refresh_from_db()
        location_after = submission.bp_instance.dataset.location_id
        if location_after != location_before and submission.localization_runs.exists():
            messages.warning(
                request,
                "The BP instance is now at another location: the SLE runs stored for the old "
                "one no longer apply.",
            )
        response = _after_save(request, submission, "details", form, saved)
        if response is not None:
            return response
    return _render_step(
        request, submission, "details", form, saved=saved, dataset_streams=dataset_streams()
    )


def _step_method(request: HttpRequest, submission: Submission) -> HttpResponse:
    form = MethodForm(
        _posted(request), _uploaded(request), initial=MethodForm.initial_for(submission)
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

        saved = _save_step(request, submission, form, changes)
        response = _after_save(request, submission, "method", form, saved)
        if response is not None:
            return response
        submission.refresh_from_db()
    return _render_step(
        request, submission, "method", form, saved=saved, rt_value_source=RTSource.VALUE
    )


def _step_map(request: HttpRequest, submission: Submission) -> HttpResponse:
    form = MapForm(
        _posted(request),
        _uploaded(request),
        submission=submission,
        initial=MapForm.initial_for(submission),
    )
    saved: list[str] = []
    if request.method == "POST":

        def changes(f: MapForm) -> dict[str, object]:
            return {
                "mapping_gt_version": f.cleaned_data["mapping_gt_version"],
                "features_derived": f.cleaned_data["features_derived"],
            }

        saved = _save_step(request, submission, form, changes)
        response = _after_save(request, submission, "map", form, saved)
        if response is not None:
            return response
        submission.refresh_from_db()
    stored_procedure = submission.files.filter(item=Item.FEATURE_PROCEDURE).first()
    return _render_step(
        request,
        submission,
        "map",
        form,
        saved=saved,
        versions=mapping_versions(submission),
        unasked_procedure=None if "feature_procedure" in form.fields else stored_procedure,
    )


def _step_trajectory(request: HttpRequest, submission: Submission) -> HttpResponse:
    form = TrajectoryForm(_posted(request), _uploaded(request), submission=submission)
    saved: list[str] = []
    if request.method == "POST":
        saved = _save_step(request, submission, form)
        response = _after_save(request, submission, "trajectory", form, saved)
        if response is not None:
            return response
    stored_interpolation = submission.files.filter(item=Item.INTERPOLATION).first()
    return _render_step(
        request,
        submission,
        "trajectory",
        form,
        saved=saved,
        unasked_interpolation=None if "interpolation" in form.fields else stored_interpolation,
    )


@dataclass
class SlotRow:
    slot: object  # forms.RunSlot
    field: object  # its BoundField


def _step_sle(request: HttpRequest, submission: Submission) -> HttpResponse:
    datasets = localization_datasets(submission)
    form = SLEForm(_posted(request), _uploaded(request), datasets=datasets)
    saved: list[str] = []
    if request.method == "POST":
        saved = _save_step(request, submission, form)
        response = _after_save(request, submission, "sle", form, saved)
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
    return _render_step(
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


@dataclass
class ReviewRow:
    key: str
    label: str
    value: str
    step: str
    note: str = ""
    error: str = ""
    size: int | None = None  # a stored file's size: value is then its name
    missing: bool = False  # note says why the item is still needed


def _review_rows(submission: Submission, errors: dict[str, str]) -> list[tuple[str, list]]:
    missing = dict(_missing(submission))
    files = {record.item: record for record in submission.files.all()}
    rt = (submission.rt_x, submission.rt_y, submission.rt_theta)
    version = submission.mapping_gt_version
    streams = ", ".join(s.key for s in submission.sensor_streams.all())
    details = [
        ReviewRow("title", "1 · Title", submission.title, "details"),
        ReviewRow("authors", "2 · Authors", "; ".join(submission.authors), "details"),
        ReviewRow(
            "corresponding_email",
            "3 · Corresponding author",
            f"{submission.corresponding_name} <{submission.corresponding_email}>",
            "details",
        ),
        ReviewRow(
            "faculty_email",
            "3 · Faculty person",
            f"{submission.faculty_name} <{submission.faculty_email}>"
            if submission.faculty_email
            else "—",
            "details",
        ),
        ReviewRow("bp_instance", "4 · BP instance", str(submission.bp_instance), "details"),
        ReviewRow("sensor_streams", "Sensor streams used", streams, "details"),
        ReviewRow(
            "scale_known", "Scale known", "yes" if submission.scale_known else "no", "method"
        ),
        ReviewRow("rt_source", "15 · RT source", submission.get_rt_source_display(), "method"),
        ReviewRow(
            "rt_value",
            "15 · RT value (x, y, theta)",
            ", ".join(f"{v:.6f}" for v in rt) if None not in rt else "—",
            "method",
        ),
        ReviewRow(
            "trajectory_interpolated",
            "Trajectory interpolated",
            "yes (item 14 asked)" if submission.trajectory_interpolated else "no",
            "method",
        ),
        ReviewRow(
            "features_derived",
            "Features derived from a non-corner map",
            "yes (item 12 asked)" if submission.features_derived else "no",
            "map",
        ),
        ReviewRow(
            "mapping_gt_version",
            "9 · mappingGT version",
            f"v{version.number}" if version else "—",
            "map",
            note=missing.get("mapping_gt_version", ""),
            missing="mapping_gt_version" in missing,
        ),
    ]
    not_asked = {
        Item.FEATURE_PROCEDURE: (
            not submission.features_derived,
            "not asked: the features were not derived",
        ),
        Item.INTERPOLATION: (
            not submission.trajectory_interpolated,
            "not asked: the trajectory was not interpolated",
        ),
    }
    optional = {
        Item.SOURCE_CODE: "optional",
        Item.FEATURES: "optional (ME)",
        Item.ASSOCIATIONS: "optional (ME)",
        Item.SLE_ALGORITHM: "optional (SLE)",
    }
    items = []
    for item in Item:
        record = files.get(item.value)
        note = missing.get(item.value, "")
        if not note and record is None:
            unasked, why = not_asked.get(item, (False, ""))
            note = why if unasked else optional.get(item, "")
        items.append(
            ReviewRow(
                item.value,
                item.label,
                record.original_name if record else "—",
                FIELD_STEP[item.value],
                note,
                size=record.size if record else None,
                missing=item.value in missing,
            )
        )
    runs = submission.localization_runs.count()
    expected = sum(len(entry.slots) for entry in localization_datasets(submission))
    items.append(
        ReviewRow("sle_runs", "SLE runs", f"{runs} of {expected} expected", "sle", "optional (SLE)")
    )
    sections = [("Details and choices", details), ("Items", items)]
    for _, rows in sections:
        for row in rows:
            row.error = errors.pop(row.key, "")
    return sections


def _render_review(
    request: HttpRequest, submission: Submission, errors: dict[str, str] | None = None
) -> HttpResponse:
    errors = dict(errors or {})
    sections = _review_rows(submission, errors)
    missing = [
        (key, _label_of(key), why, _step_url(submission, FIELD_STEP.get(key, "review")))
        for key, why in _missing(submission)
    ]
    unscoreable = [
        (problem, _label_of(problem.field), _step_url(submission, FIELD_STEP[problem.field]))
        for problem in submission_scoring_problems(submission)
    ]
    return _render_step(
        request,
        submission,
        "review",
        None,
        sections=sections,
        missing=missing,
        unscoreable=unscoreable,
        other_errors=list(errors.values()),
        submit_error=bool(errors) or any(row.error for _, rows in sections for row in rows),
    )


def _step_review(request: HttpRequest, submission: Submission) -> HttpResponse:
    if request.method == "POST":
        return redirect(_step_url(submission, "review"))
    return _render_review(request, submission)


_STEP_VIEWS = {
    "details": _step_details,
    "method": _step_method,
    "map": _step_map,
    "trajectory": _step_trajectory,
    "sle": _step_sle,
    "review": _step_review,
}


# --------------------------------------------------------------------------------------------
# The views


@login_required
@require_safe
def submission_list(request: HttpRequest) -> HttpResponse:
    """The user's BSs, drafts and submitted, newest change first."""
    rows = []
    for submission in submissions_listed_of(request.user):
        if submission.is_draft:
            missing = _missing(submission)
            first = FIELD_STEP.get(missing[0][0], "review") if missing else "review"
            rows.append((submission, _step_url(submission, first), len(missing)))
        else:
            rows.append((submission, submission.get_absolute_url(), 0))
    return render(request, "submissions/list.html", {"rows": rows})


@login_required
@require_http_methods(["GET", "POST"])
def submission_new(request: HttpRequest) -> HttpResponse:
    """Step 1 of a new BS: items 1–4 and the sensor streams; creates the private draft."""
    initial = {
        "corresponding_name": request.user.get_full_name(),
        "corresponding_email": request.user.email,
    }
    form = DetailsForm(_posted(request), initial=initial)
    if request.method == "POST" and form.is_valid():
        try:
            submission = submission_create(
                owner=request.user, details=Details(**_details_changes(form, None))
            )
        except SubmissionError as error:
            _add_error(form, error)
        else:
            messages.success(request, "Draft created: only you can see it until you submit it.")
            go_on = request.POST.get("action") == "continue"
            return redirect(_step_url(submission, "method" if go_on else "details"))
    elif request.method == "POST":
        blank = Details(
            bp_instance=None, title="", authors=[], corresponding_name="", corresponding_email=""
        )
        _add_problems(form, blank, lambda f: _details_changes(f, None))
    return _render_step(request, None, "details", form, dataset_streams=dataset_streams())


@login_required
@require_http_methods(["GET", "POST"])
def submission_edit(request: HttpRequest, pk: int, step: str) -> HttpResponse:
    if step not in _STEP_VIEWS:
        raise Http404("no such step")
    submission = _own_submission_or_404(request, pk)
    if not submission.is_draft:
        return _not_editable(request, submission)
    return _STEP_VIEWS[step](request, submission)


@login_required
@require_POST
def submission_submit_view(request: HttpRequest, pk: int) -> HttpResponse:
    submission = _own_submission_or_404(request, pk)
    if not submission.is_draft:
        return _not_editable(request, submission)
    try:
        submitted = submission_submit(submission=submission, user=request.user)
    except SubmissionError as error:
        if error.code == "not_draft":
            return _not_editable(request, Submission.objects.get(pk=submission.pk))
        return _render_review(request, submission, {error.field or "": error.message})
    except ScoringError as error:
        # The services let the engine's MeasureError (an association naming an unknown
        # corner or feature) through: show it on the associations like their FormatError.
        return _render_review(request, submission, {Item.ASSOCIATIONS: str(error)})
    messages.success(
        request, "Submitted: the BS is queued for scoring. Its page shows the progress."
    )
    return redirect(submitted.get_absolute_url())


@login_required
@require_http_methods(["GET", "POST"])
def submission_delete(request: HttpRequest, pk: int) -> HttpResponse:
    submission = _own_submission_or_404(request, pk)
    if not submission.is_draft:
        return _not_editable(request, submission)
    if request.method == "POST":
        try:
            submission_delete_draft(submission=submission, user=request.user)
        except SubmissionError as error:
            messages.error(request, error.message)
            return redirect(_step_url(submission, "review"))
        messages.success(request, f"Draft “{submission.title}” deleted.")
        return redirect("submissions:list")
    return render(request, "submissions/delete.html", {"submission": submission})
