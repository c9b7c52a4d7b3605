"""Bounds on uploads that apply before any view reads them.

What is checked of each uploaded file, and how its name is shown, is in
scoring/engine/uploads.py (shared with the command-line client).
"""

from __future__ import annotations

from collections.abc import Callable

from django.conf import settings
from django.http import HttpRequest, HttpResponse, JsonResponse


class RequestTooLargeMiddleware:
    """Refuse a request whose body is above REQUEST_MAX_BYTES before any of it is read.

    Each item has its own cap (SUBMISSION_*_MAX_BYTES, GROUND_TRUTH_MAX_BYTES), but those are
    checked once Django has streamed the whole upload to a temporary file: without a bound on
    the request, one upload of many gigabytes would fill the disk first. The Content-Length
    is what is checked: Django reads no body without one, so a chunked body never gets past
    it either.
    """

    def __init__(self, get_response: Callable[[HttpRequest], HttpResponse]) -> None:
        self.get_response = get_response

    def __call__(self, request: HttpRequest) -> HttpResponse:
        try:
            length = int(request.META.get("CONTENT_LENGTH") or 0)
        except ValueError:
            length = 0  # Django treats an unreadable length as no body
        limit = settings.REQUEST_MAX_BYTES
        if length <= limit:
            return self.get_response(request)
        message = (
            f"the request is {length} bytes, above the limit of {limit} bytes: send fewer or "
            "smaller files at once"
        )
        if request.path.startswith("/api/"):
            from portal.api.errors import error_body

            return JsonResponse(error_body("too_large", message), status=413)
        return HttpResponse(
            f"<!doctype html><title>Request too large</title><p>{message}</p>",
            status=413,
            content_type="text/html; charset=utf-8",
        )
