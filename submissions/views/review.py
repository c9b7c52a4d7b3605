"""The reviewer's list: every submitted BS of every submitter, filtered, sorted by the date it
was submitted, a page at a time. Who is listed is `submissions.selectors.submissions_for_review`'s
answer; this module reads the query string and shows the rows."""

from __future__ import annotations

from django import forms
from django.contrib.auth.decorators import login_required
from django.core.exceptions import PermissionDenied
from django.core.paginator import Paginator
from django.http import HttpRequest, HttpResponse
from django.shortcuts import render
from django.views.decorators.http import require_safe

from catalog.models import BenchmarkProblem, Dataset
from submissions.selectors import (
    ListedStatus,
    NotAReviewer,
    SubmissionFilters,
    SubmittedOrder,
    listed_status_of,
    submissions_for_review,
)

PAGE_SIZE = 25
# A draft is never on this list: its state is not offered.
REVIEW_STATUSES = [(s.value, s.label) for s in ListedStatus if s != ListedStatus.DRAFT]


class ReviewFilterForm(forms.Form):
    status = forms.ChoiceField(required=False, choices=[("", "any"), *REVIEW_STATUSES])
    bp = forms.ChoiceField(required=False, label="BP")
    dataset = forms.ChoiceField(required=False)
    submitter = forms.CharField(required=False, max_length=150)
    q = forms.CharField(required=False, max_length=200, label="Title or author")
    # Newest first is the empty choice, so that the default view's URL carries no order.
    order = forms.ChoiceField(
        required=False,
        choices=[("", SubmittedOrder.NEWEST.label), SubmittedOrder.choices[1]],
        label="Sort",
    )

    def __init__(self, *args: object, **kwargs: object) -> None:
        super().__init__(*args, **kwargs)
        self.fields["bp"].choices = [
            ("", "any"),
            *BenchmarkProblem.objects.order_by("order", "key").values_list("key", "name"),
        ]
        self.fields["dataset"].choices = [
            ("", "any"),
            *((key, key) for key in Dataset.objects.order_by("key").values_list("key", flat=True)),
        ]

    def filters(self) -> SubmissionFilters:
        data = self.cleaned_data
        return SubmissionFilters(
            status=data["status"],
            bp=data["bp"],
            dataset=data["dataset"],
            submitter=data["submitter"].strip(),
            text=data["q"],
        )

    def sort_order(self) -> SubmittedOrder:
        return SubmittedOrder(self.cleaned_data["order"] or SubmittedOrder.NEWEST)


@login_required
@require_safe
def review_list(request: HttpRequest) -> HttpResponse:
    form = ReviewFilterForm(request.GET)
    valid = form.is_valid()
    try:
        queryset = submissions_for_review(
            user=request.user,
            filters=form.filters() if valid else SubmissionFilters(),
            order=form.sort_order() if valid else SubmittedOrder.NEWEST,
        )
    except NotAReviewer as refused:
        raise PermissionDenied(str(refused)) from refused
    if not valid:
        # Nothing listed: the form says which parameter is wrong.
        return render(request, "submissions/review.html", {"form": form}, status=400)
    page = Paginator(queryset, PAGE_SIZE).get_page(request.GET.get("page"))
    context = {
        "form": form,
        "page": page,
        "rows": [(submission, listed_status_of(submission)) for submission in page],
        "query": _without_page(request),
    }
    return render(request, "submissions/review.html", context)


def _without_page(request: HttpRequest) -> str:
    """The query string of the current view without its page (for the pager's links)."""
    query = request.GET.copy()
    query.pop("page", None)
    return query.urlencode()
