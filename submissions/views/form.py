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

The steps' definitions and their rendering are in form_layout.py, saving a step in
form_saving.py, the steps in form_steps.py, the review step in form_review.py; here the views.
"""

from __future__ import annotations

from django.contrib import messages
from django.contrib.auth.decorators import login_required
from django.http import Http404, HttpRequest, HttpResponse
from django.shortcuts import redirect, render
from django.views.decorators.http import require_http_methods, require_POST, require_safe

from scoring.engine.errors import ScoringError
from submissions.forms import DetailsForm, dataset_streams
from submissions.models import Item, Submission
from submissions.selectors import can_change, submissions_listed_of, submissions_of
from submissions.services import (
    Details,
    SubmissionError,
    submission_create,
    submission_delete_draft,
    submission_submit,
)
from submissions.views.form_layout import (
    FIELD_STEP,
    posted_data,
    render_step,
    step_url,
    still_missing,
)
from submissions.views.form_review import render_review, step_review
from submissions.views.form_saving import add_error, add_problems
from submissions.views.form_steps import (
    details_changes,
    step_details,
    step_map,
    step_method,
    step_sle,
    step_trajectory,
)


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


_STEP_VIEWS = {
    "details": step_details,
    "method": step_method,
    "map": step_map,
    "trajectory": step_trajectory,
    "sle": step_sle,
    "review": step_review,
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
            missing = still_missing(submission)
            first = FIELD_STEP.get(missing[0][0], "review") if missing else "review"
            rows.append((submission, step_url(submission, first), len(missing)))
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
    form = DetailsForm(posted_data(request), initial=initial)
    if request.method == "POST" and form.is_valid():
        try:
            submission = submission_create(
                owner=request.user, details=Details(**details_changes(form, None))
            )
        except SubmissionError as error:
            add_error(form, error)
        else:
            messages.success(request, "Draft created: only you can see it until you submit it.")
            go_on = request.POST.get("action") == "continue"
            return redirect(step_url(submission, "method" if go_on else "details"))
    elif request.method == "POST":
        blank = Details(
            bp_instance=None, title="", authors=[], corresponding_name="", corresponding_email=""
        )
        add_problems(form, blank, lambda f: details_changes(f, None))
    return render_step(request, None, "details", form, dataset_streams=dataset_streams())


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
        return render_review(request, submission, {error.field or "": error.message})
    except ScoringError as error:
        # The services let the engine's MeasureError (an association naming an unknown
        # corner or feature) through: show it on the associations like their FormatError.
        return render_review(request, submission, {Item.ASSOCIATIONS: str(error)})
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
            return redirect(step_url(submission, "review"))
        messages.success(request, f"Draft “{submission.title}” deleted.")
        return redirect("submissions:list")
    return render(request, "submissions/delete.html", {"submission": submission})
