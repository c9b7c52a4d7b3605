"""Request rates of the pages that cost the most: the score-table exports, the BS page (its
plots), the helpers page and making an API token on the profile page.

The API has DRF's throttles (portal/api/throttles.py); these pages are Django views, so they
count here, with the same reading of who is asking: per user when signed in, per client
address when anonymous (`portal.security.client_ip`: X-Forwarded-For counts only behind
NUM_PROXIES proxies, so a client cannot rotate it). Each scope of PAGE_THROTTLE_RATES has a
rate per kind ("user", "anon"; a scope without one is not limited for that kind: the helpers
and profile pages are sign-in only). A window begins at its first request and lasts the
rate's period; past the rate a request is answered 429 with `Retry-After`, the seconds left
of the window, and a page saying so (templates/429.html).

Counts are in Django's cache, shared by every web process with production's CACHE_URL (the
local-memory default counts per process). `cache.add` and `cache.incr` are atomic in Redis and
in the local-memory cache, so two processes never both take the last request of a window.
"""

from __future__ import annotations

import functools
import hashlib
import math
import time
from collections.abc import Callable
from dataclasses import dataclass

from django.conf import settings
from django.core.cache import cache
from django.http import HttpRequest, HttpResponse
from django.shortcuts import render

from portal.security import client_ip

_PREFIX = "page-rate"
_PERIODS = {"s": 1, "m": 60, "h": 3600, "d": 86400}

# What each scope is called on the 429 page.
SCOPE_NAMES = {
    "export": "score-table exports",
    "solution_page": "Benchmark Solution pages",
    "helpers": "helper requests",
    "token_create": "new API tokens",
}


class RateError(ValueError):
    """A rate that is not `N/period` (period s, m, h or d, DRF's form: "30/min")."""


@dataclass(frozen=True)
class Rate:
    requests: int
    period_s: int

    def __str__(self) -> str:
        unit = {1: "second", 60: "minute", 3600: "hour", 86400: "day"}[self.period_s]
        return f"{self.requests} a {unit}"


def rate_parse(text: str) -> Rate:
    """ "30/min" → Rate(30, 60); the period's first letter counts, as in DRF."""
    number, _, period = (text or "").partition("/")
    if not number.strip().isdigit() or not period.strip() or period.strip()[0] not in _PERIODS:
        raise RateError(f"{text!r} is no rate: write N/s, N/min, N/hour or N/day")
    return Rate(int(number), _PERIODS[period.strip()[0]])


def _who(request: HttpRequest) -> tuple[str, str]:
    user = getattr(request, "user", None)
    if user is not None and user.is_authenticated:
        return "user", str(user.pk)
    return "anon", client_ip(request) or ""


def rate_of(*, request: HttpRequest, scope: str) -> Rate | None:
    """The rate this request counts against (None: not limited)."""
    kind, _ = _who(request)
    text = settings.PAGE_THROTTLE_RATES[scope].get(kind)
    return rate_parse(text) if text else None


def rate_limit_hit(*, request: HttpRequest, scope: str) -> int:
    """Count one request of `scope`; the seconds to wait if it is past the rate (0: serve it)."""
    rate = rate_of(request=request, scope=scope)
    if rate is None:
        return 0
    kind, ident = _who(request)
    # Hashed: an address of IPv6 holds ':' (and a key stays short whatever the ident).
    key = f"{_PREFIX}:{scope}:{kind}:{hashlib.sha256(ident.encode()).hexdigest()}"
    now = time.time()
    # add() is atomic: the first request of a window fixes its start for every process.
    cache.add(f"{key}:start", now, timeout=rate.period_s)
    cache.add(f"{key}:n", 0, timeout=rate.period_s)
    try:
        count = cache.incr(f"{key}:n")
    except ValueError:  # the window ended between add() and incr()
        cache.set(f"{key}:n", 1, timeout=rate.period_s)
        count = 1
    if count <= rate.requests:
        return 0
    start = cache.get(f"{key}:start", now)
    return max(1, math.ceil(start + rate.period_s - now))


def too_many_requests(request: HttpRequest, *, scope: str, wait_s: int) -> HttpResponse:
    """The 429 page: what was asked too often, the rate, and when to try again."""
    context = {
        "what": SCOPE_NAMES[scope],
        "export": scope == "export",  # the page then says how a script reads the table
        "rate": rate_of(request=request, scope=scope),
        "wait_s": wait_s,
    }
    response = render(request, "429.html", context, status=429)
    response["Retry-After"] = str(wait_s)
    return response


def rate_limited(scope: str) -> Callable:
    """A view every request of which counts against `scope`'s rate."""

    def decorate(view: Callable[..., HttpResponse]) -> Callable[..., HttpResponse]:
        @functools.wraps(view)
        def wrapped(request: HttpRequest, *args: object, **kwargs: object) -> HttpResponse:
            wait = rate_limit_hit(request=request, scope=scope)
            if wait:
                return too_many_requests(request, scope=scope, wait_s=wait)
            return view(request, *args, **kwargs)

        return wrapped

    return decorate
