"""The review step of the BS form: everything entered, what is missing and why."""

from __future__ import annotations

from dataclasses import dataclass

from django.http import HttpRequest, HttpResponse
from django.shortcuts import redirect

from submissions.forms import localization_datasets
from submissions.models import Item, Submission
from submissions.scoreability import submission_scoring_problems
from submissions.views.form_layout import FIELD_STEP, label_of, render_step, step_url, still_missing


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
    """The review's sections of rows; each row takes its error out of `errors` (what is left
    belongs to no row)."""
    missing = dict(still_missing(submission))
    sections = [
        ("Details and choices", _detail_rows(submission, missing)),
        ("Items", _item_rows(submission, missing)),
    ]
    for _, rows in sections:
        for row in rows:
            row.error = errors.pop(row.key, "")
    return sections


def _detail_rows(submission: Submission, missing: dict[str, str]) -> list[ReviewRow]:
    rt = (submission.rt_x, submission.rt_y, submission.rt_theta)
    version = submission.mapping_gt_version
    streams = ", ".join(s.key for s in submission.sensor_streams.all())
    return [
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


# What the review says of an optional item that is not given.
OPTIONAL_NOTES = {
    Item.SOURCE_CODE: "optional",
    Item.FEATURES: "optional (ME)",
    Item.ASSOCIATIONS: "optional (ME)",
    Item.SLE_ALGORITHM: "optional (SLE)",
}


def _item_note(submission: Submission, item: Item) -> str:
    """Why an item that is neither given nor missing is not needed."""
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
    unasked, why = not_asked.get(item, (False, ""))
    return why if unasked else OPTIONAL_NOTES.get(item, "")


def _item_rows(submission: Submission, missing: dict[str, str]) -> list[ReviewRow]:
    files = {record.item: record for record in submission.files.all()}
    items = []
    for item in Item:
        record = files.get(item.value)
        note = missing.get(item.value, "")
        if not note and record is None:
            note = _item_note(submission, item)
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
    return items


def render_review(
    request: HttpRequest, submission: Submission, errors: dict[str, str] | None = None
) -> HttpResponse:
    errors = dict(errors or {})
    sections = _review_rows(submission, errors)
    missing = [
        (key, label_of(key), why, step_url(submission, FIELD_STEP.get(key, "review")))
        for key, why in still_missing(submission)
    ]
    unscoreable = [
        (problem, label_of(problem.field), step_url(submission, FIELD_STEP[problem.field]))
        for problem in submission_scoring_problems(submission)
    ]
    return render_step(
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


def step_review(request: HttpRequest, submission: Submission) -> HttpResponse:
    if request.method == "POST":
        return redirect(step_url(submission, "review"))
    return render_review(request, submission)
