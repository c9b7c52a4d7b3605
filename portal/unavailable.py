"""A lost database connection is a 503 to retry, not a 500.

When PostgreSQL restarts (or fails over) the requests in flight lose their connection and
those that arrive until it is back cannot open one. Nothing of them was stored: a service's
transaction rolls back with the connection, and its files are removed (submissions.services).
So the answer is "try again in a moment": 503 with Retry-After, in the API's error shape
under /api/ and as a short page elsewhere. Other database errors (an IntegrityError, a bad
query) are bugs and stay 500s.

Two places see such an error. A view's: `DatabaseUnavailableMiddleware.process_exception`.
One raised outside any view (a middleware's own work: the session saved in
SessionMiddleware's response phase, a middleware reading the user): no middleware sees it,
since Django turns each middleware's exception into a response where that middleware sits;
the only place that sees all of them is the 500 handler, `server_error` (the URLconf's
handler500), called with the exception being handled. Under DEBUG Django shows its
traceback page instead, as for any error. The session's save is odd: the database store
reads a failed update as a session deleted meanwhile and SessionMiddleware answers 400
(SessionInterrupted); `bad_request` (handler400) answers 503 when a lost database caused it.
"""

from __future__ import annotations

import logging
import sys
from collections.abc import Callable

from django.db import InterfaceError, OperationalError
from django.http import HttpRequest, HttpResponse, JsonResponse
from django.template.loader import render_to_string
from django.views import defaults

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
        if not _database_unavailable(exception):
            return None
        logger.warning("database unavailable: %s %s: %s", request.method, request.path, exception)
        return unavailable_response(request)


def _database_unavailable(error: BaseException | None) -> bool:
    """Whether `error` is, or was raised while handling, a lost database."""
    seen: set[int] = set()
    while error is not None and id(error) not in seen:
        if isinstance(error, OperationalError | InterfaceError):
            return True
        seen.add(id(error))
        error = error.__cause__ or error.__context__
    return False


def unavailable_response(request: HttpRequest) -> HttpResponse:
    """503 with Retry-After: the API's error shape under /api/, the 503 page elsewhere."""
    if request.path.startswith("/api/"):
        from portal.api.errors import error_body

        response: HttpResponse = JsonResponse(error_body("unavailable", MESSAGE), status=503)
    else:
        # No request context: its processors would ask the database who the user is.
        response = HttpResponse(render_to_string("503.html", {"message": MESSAGE}), status=503)
    response["Retry-After"] = str(RETRY_AFTER_S)
    return response


def bad_request(request: HttpRequest, exception: Exception) -> HttpResponse:
    """handler400: the database session store takes any database error of a session's
    update for a session deleted meanwhile (SessionInterrupted, a 400); one that a lost
    database caused is the 503 it is."""
    if _database_unavailable(exception):
        logger.warning("database unavailable: %s %s: %r", request.method, request.path, exception)
        return unavailable_response(request)
    return defaults.bad_request(request, exception)


def server_error(request: HttpRequest) -> HttpResponse:
    """handler500: a lost database anywhere in the middleware stack is the 503 a view's is;
    anything else is Django's 500. Django logs the answer with its exception."""
    if _database_unavailable(sys.exception()):
        return unavailable_response(request)
    return defaults.server_error(request)
