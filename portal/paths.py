"""Paths the database cannot be asked about are refused before any view.

PostgreSQL text holds no NUL character, and text that is not valid Unicode (a lone surrogate)
cannot be sent to it at all: a page that looked such a path parameter up (`/benchmark/
datasets/a%00b/`) ended in a server error. No key, slug or name of the portal holds either,
so such a path is "not found": the API's 404 under /api/, the site's 404 page elsewhere.
Query parameters are each view's to refuse, naming the parameter (the score table's form,
the API's `NoNulMixin`).
"""

from __future__ import annotations

from collections.abc import Callable

from django.http import Http404, HttpRequest, HttpResponse, JsonResponse

MESSAGE = "no such page: the path holds a NUL or a character that is not text"


def storable(text: str) -> bool:
    """Whether PostgreSQL can hold `text`: no NUL, and encodable as UTF-8."""
    if "\x00" in text:
        return False
    try:
        text.encode("utf-8")
    except UnicodeEncodeError:
        return False
    return True


class UnstorablePathMiddleware:
    """After AuthenticationMiddleware: the 404 page it leads to shows who is signed in."""

    def __init__(self, get_response: Callable[[HttpRequest], HttpResponse]) -> None:
        self.get_response = get_response

    def __call__(self, request: HttpRequest) -> HttpResponse:
        if storable(request.path_info):
            return self.get_response(request)
        if request.path_info.startswith("/api/"):
            from portal.api.errors import error_body

            return JsonResponse(error_body("not_found", MESSAGE), status=404)
        raise Http404(MESSAGE)
