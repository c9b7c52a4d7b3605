"""A lost database connection is a 503 to retry, not a 500.

When PostgreSQL restarts (or fails over) the requests in flight lose their connection and
those that arrive until it is back cannot open one. Nothing of them was stored: a service's
transaction rolls back with the connection, and its files are removed (submissions.services).
So the answer is "try again in a moment": 503 with Retry-After, in the API's error shape
under /api/ and as a short page elsewhere. Other database errors (an IntegrityError, a bad
query) are bugs and stay 500s.
"""

from __future__ import annotations

import logging
from collections.abc import Callable

from django.db import InterfaceError, OperationalError
from django.http import HttpRequest, HttpResponse, JsonResponse
from django.template.loader import render_to_string

logger = logging.getLogger(__name__)

RETRY_AFTER_S = 5
MESSAGE = (
    "The portal's database is unavailable for a moment; nothing of this request was "
    f"stored. Try again in {RETRY_AFTER_S} seconds."
)


class DatabaseUnavailableMiddleware:
    def __init__(self, get_response: Callable[[HttpRequest], HttpResponse]) -> None:
        self.get_response = get_response

    def __call__(self, request: HttpRequest) -> HttpResponse:
        return self.get_response(request)

    def process_exception(self, request: HttpRequest, exception: Exception) -> HttpResponse | None:
        if not isinstance(exception, OperationalError | InterfaceError):
            return None
        logger.warning("database unavailable: %s %s: %s", request.method, request.path, exception)
        if request.path.startswith("/api/"):
            from portal.api.errors import error_body

            response: HttpResponse = JsonResponse(error_body("unavailable", MESSAGE), status=503)
        else:
            # No request context: its processors would ask the database who the user is.
            response = HttpResponse(render_to_string("503.html", {"message": MESSAGE}), status=503)
        response["Retry-After"] = str(RETRY_AFTER_S)
        return response
