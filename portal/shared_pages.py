"""Which requests may get a page kept in the shared cache for every anonymous visitor."""

from __future__ import annotations

from django.conf import settings
from django.http import HttpRequest


def gets_the_shared_page(request: HttpRequest) -> bool:
    """An anonymous visitor with no session and no message waiting: their page is the same
    as every other such visitor's at the same URL (the score table, a BS's page)."""
    if request.user.is_authenticated or request.COOKIES.get(settings.SESSION_COOKIE_NAME):
        return False
    return not request.COOKIES.get(getattr(settings, "MESSAGE_COOKIE_NAME", "messages"))
