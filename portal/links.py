"""Absolute links to the portal's own pages, for what leaves it (a citation, an export's
header): on its public address (`PORTAL_URL`) when set, else on the host the request came to,
which Django has checked against ALLOWED_HOSTS. Imports no app."""

from __future__ import annotations

from django.conf import settings
from django.http import HttpRequest


def absolute_url(request: HttpRequest, path: str) -> str:
    """`path` (with its query, if any) on the portal's public address or the request's host."""
    base = getattr(settings, "PORTAL_URL", "")
    if base:
        return base.rstrip("/") + path
    return request.build_absolute_uri(path)
