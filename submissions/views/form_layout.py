"""The BS form's steps, where each field and item is asked, and a step rendered with its
navigation (what each step still misses) and its file rows."""

from __future__ import annotations

from dataclasses import dataclass

from django.http import HttpRequest, HttpResponse
from django.shortcuts import render
from django.urls import reverse

from submissions.forms import ItemFileField, StepForm
from submissions.models import Item, LocalizationRun, Submission, SubmissionFile
from submissions.requirements import Need
from submissions.services import missing_items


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
    "given_map": "map",
    "features_derived": "map",
    Item.FEATURES: "map",
    Item.ASSOCIATIONS: "map",
    Item.FEATURE_PROCEDURE: "map",
    Item.TRAJECTORY: "trajectory",
    Item.REC: "trajectory",
    Item.INTERPOLATION: "trajectory",
    Item.SLE_ALGORITHM: "sle",
    "sle_runs": "sle",
    "robots": "trajectory",  # a multi-robot BS's trajectories, one per component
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


def posted_data(request: HttpRequest) -> object:
    """The form's data on a POST, even an empty one (`request.POST or None` would leave that
    form unbound: no errors, no cleaned_data, and saving it was a server error)."""
    return request.POST if request.method == "POST" else None


def posted_files(request: HttpRequest) -> object:
    return request.FILES if request.method == "POST" else None


def step_url(submission: Submission, slug: str) -> str:
    return reverse("submissions:edit", args=[submission.pk, slug])


def still_missing(submission: Submission) -> list[tuple[str, str]]:
    """missing_items, plus item 9 when associations are stored without it (submit refuses)."""
    missing = list(missing_items(submission))
    has_associations = any(file.item == Item.ASSOCIATIONS for file in submission.files.all())
    if has_associations and submission.mapping_gt_version_id is None:
        missing.append(
            ("mapping_gt_version", "item 9: name the mappingGT version the associations refer to")
        )
    return missing


def label_of(key: str) -> str:
    if key in Item.values:
        return Item(key).label
    return {
        "mapping_gt_version": "9 · mappingGT version",
        "sle_runs": "SLE runs",
        "robots": "13 · the robots' trajectories",
        "bp_instance": "4 · BP instance",
        "given_map": "the map the robot localized in",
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
    missing = still_missing(submission)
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
            NavStep(step, step_url(submission, step.slug), state, count, step.slug == current)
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
    reasons = dict(still_missing(submission))
    return {
        name: FileRow(form[name], stored.get(form.fields[name].item), reasons.get(name))
        for name in form.file_names()
        if isinstance(form.fields[name], ItemFileField)
    }


@dataclass(frozen=True)
class NotApplicableRow:
    """An item the BP instance makes not applicable, why, and a file stored for it before."""

    item: str
    label: str
    why: str
    stored: SubmissionFile | None


def not_applicable_rows(form: StepForm, submission: Submission) -> list[NotApplicableRow]:
    """The step's items that do not apply (a file stored for one is kept, not scored)."""
    stored = {record.item: record for record in submission.files.all()}
    return [
        NotApplicableRow(item, Item(item).label, why, stored.get(item))
        for item, why in getattr(form, "not_applicable", {}).items()
    ]


def _step_optional(step: Step, form: StepForm | None) -> bool:
    """An optional step stays so unless the BP makes one of its items mandatory (the map of
    a mapping BS where there are corners, the map choice of a self-localization BS)."""
    rows = getattr(form, "need_rows", [])
    return step.optional and not any(need.need == Need.MANDATORY for _, _, need in rows)


def render_step(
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
            "step_optional": _step_optional(STEP_BY_SLUG[slug], form),
        }
    )
    if form is not None and submission is not None:
        context.setdefault("files", _file_rows(form, submission))
    return render(request, f"submissions/step_{slug}.html", context)
