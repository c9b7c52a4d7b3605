"""Login throttling and the Content-Security-Policy.

Login throttling. Every password check of the portal goes through `django.contrib.auth.
authenticate` (the log-in page, the admin's log-in page, POST /api/v1/auth/token/), so it is
throttled there: failures are counted per username and per client address in Django's cache,
LOGIN_FAILURE_LIMIT (per username) or LOGIN_FAILURE_LIMIT_PER_IP (per address) failures within
LOGIN_FAILURE_WINDOW_S lock further attempts until the window that began at the first failure
ends, even with the right password. `LoginThrottleBackend`, first in AUTHENTICATION_BACKENDS,
refuses a locked attempt before any password is checked; the forms and the token view ask
`login_locked_for` first to answer 429 with the time left. A successful log-in clears the
username's count, never the address's (one account of one's own must not reset the count of
an address guessing other people's passwords). Counts must be shared by every web process:
production refuses to start without a shared cache (CACHE_URL, see settings/production.py).

The Content-Security-Policy (CSP_DIRECTIVES) is sent on every answer, in every setting, so the
browser tests run the pages under it. Scripts are static files; an inline one would need the
request's nonce (`{{ csp_nonce }}` in templates, from the `csp_nonce` context processor).
Plotly charts are JSON data blocks drawn by static/js/charts.js (scoring.charts.figure_html);
Swagger UI's start-up script is served by its view (the split view).
"""

from __future__ import annotations

import hashlib
import math
import secrets
import time
from collections.abc import Callable

from django.conf import settings
from django.contrib import admin
from django.contrib.admin.forms import AdminAuthenticationForm
from django.contrib.auth import views as auth_views
from django.contrib.auth.forms import AuthenticationForm
from django.core.cache import cache
from django.core.exceptions import NON_FIELD_ERRORS, PermissionDenied, ValidationError
from django.http import HttpRequest, HttpResponse

THROTTLED = "throttled"
_PREFIX = "login-failures"


# --------------------------------------------------------------------------------------------
# Who is asking


def client_ip(request: HttpRequest | None) -> str | None:
    """The client's address: REMOTE_ADDR, or with NUM_PROXIES reverse proxies in front, the
    address the outermost of them saw (X-Forwarded-For, counted from the right: entries
    further left are whatever the client chose to send)."""
    if request is None:
        return None
    remote = request.META.get("REMOTE_ADDR") or None
    proxies = settings.NUM_PROXIES
    forwarded = request.META.get("HTTP_X_FORWARDED_FOR", "")
    if proxies and forwarded:
        hops = [hop.strip() for hop in forwarded.split(",") if hop.strip()]
        if hops:
            return hops[-min(proxies, len(hops))]
    return remote


def _key(kind: str, ident: str) -> str:
    # Hashed: a username may hold characters a cache backend refuses in keys (memcached).
    return f"{_PREFIX}:{kind}:{hashlib.sha256(ident.encode()).hexdigest()}"


def _idents(request: HttpRequest | None, username: str | None) -> list[tuple[str, str, int]]:
    """(kind, ident, limit) for each count an attempt belongs to."""
    idents = []
    if username:
        # Case-folded: one lock however the name is spelt (ModelBackend's lookup is exact,
        # so this can only lock more, never let more guesses through).
        idents.append(("user", username.strip().casefold(), settings.LOGIN_FAILURE_LIMIT))
    address = client_ip(request)
    if address:
        idents.append(("ip", address, settings.LOGIN_FAILURE_LIMIT_PER_IP))
    return idents


# --------------------------------------------------------------------------------------------
# The counts


def login_failure_record(*, request: HttpRequest | None, username: str | None) -> None:
    """Count one failed attempt for the username and for the client address."""
    window = settings.LOGIN_FAILURE_WINDOW_S
    for kind, ident, _ in _idents(request, username):
        key = _key(kind, ident)
        # add() is atomic: the first failure of a window fixes its start for every process.
        cache.add(f"{key}:start", time.time(), timeout=window)
        cache.add(f"{key}:n", 0, timeout=window)
        try:
            cache.incr(f"{key}:n")
        except ValueError:  # the window ended between add() and incr()
            cache.set(f"{key}:n", 1, timeout=window)


def login_locked_for(*, request: HttpRequest | None, username: str | None) -> int:
    """Seconds until an attempt for this username from this client is let through (0: now)."""
    window = settings.LOGIN_FAILURE_WINDOW_S
    now = time.time()
    wait = 0.0
    for kind, ident, limit in _idents(request, username):
        key = _key(kind, ident)
        if (cache.get(f"{key}:n") or 0) >= limit:
            start = cache.get(f"{key}:start", now)
            wait = max(wait, start + window - now, 1.0)
    return math.ceil(wait)


def login_failures_reset(*, username: str) -> None:
    key = _key("user", username.strip().casefold())
    cache.delete_many([f"{key}:n", f"{key}:start"])


def locked_message(wait_s: int) -> str:
    minutes = max(1, math.ceil(wait_s / 60))
    unit = "minute" if minutes == 1 else "minutes"
    return f"Too many failed sign-in attempts; try again in {minutes} {unit}."


# Signal receivers (connected in PortalConfig.ready): every authenticate() that fails, and
# every log-in, whichever view asked.
def on_login_failed(
    sender: object, credentials: dict, request: HttpRequest | None = None, **kwargs: object
) -> None:
    login_failure_record(request=request, username=credentials.get("username"))


def on_logged_in(
    sender: object, request: HttpRequest | None, user: object, **kwargs: object
) -> None:
    login_failures_reset(username=user.get_username())


class LoginThrottleBackend:
    """First in AUTHENTICATION_BACKENDS: a locked attempt stops authenticate() here, before
    any backend checks the password (PermissionDenied ends the loop over the backends). It
    has no get_user on purpose: it never logs anyone in, so Django (force_login, login()
    without a backend) must never pick it as a user's backend."""

    def authenticate(
        self, request: HttpRequest | None, username: str | None = None, **credentials: object
    ) -> None:
        if login_locked_for(request=request, username=username):
            raise PermissionDenied(THROTTLED)
        return None


# --------------------------------------------------------------------------------------------
# The log-in pages


class _Throttled:
    """The lock is checked before the password, so a locked form says so (even with the
    right password) instead of "wrong password"; `wait_s` tells the view the time left."""

    wait_s = 0

    def clean(self) -> dict:
        self.wait_s = login_locked_for(request=self.request, username=self.data.get("username"))
        if self.wait_s:
            raise ValidationError(locked_message(self.wait_s), code=THROTTLED)
        return super().clean()


class ThrottledAuthenticationForm(_Throttled, AuthenticationForm):
    pass


class ThrottledAdminAuthenticationForm(_Throttled, AdminAuthenticationForm):
    pass


def throttled_status(response: HttpResponse, form: object) -> HttpResponse:
    if form is not None and form.has_error(NON_FIELD_ERRORS, THROTTLED):
        response.status_code = 429
        response["Retry-After"] = str(form.wait_s)
    return response


class LoginView(auth_views.LoginView):
    authentication_form = ThrottledAuthenticationForm

    def form_invalid(self, form: AuthenticationForm) -> HttpResponse:
        return throttled_status(super().form_invalid(form), form)


def admin_login(request: HttpRequest) -> HttpResponse:
    """The admin's own log-in view (with ThrottledAdminAuthenticationForm as its form, set in
    PortalConfig.ready), answering 429 while locked."""
    response = admin.site.login(request)
    context = getattr(response, "context_data", None) or {}
    return throttled_status(response, context.get("form"))


# --------------------------------------------------------------------------------------------
# Content-Security-Policy

NONCE = "'nonce'"  # in CSP_DIRECTIVES: replaced by 'nonce-<the request's nonce>'


def csp_header(nonce: str) -> str:
    directives = []
    for name, sources in settings.CSP_DIRECTIVES.items():
        values = [f"'nonce-{nonce}'" if source == NONCE else source for source in sources]
        directives.append(" ".join([name, *values]))
    return "; ".join(directives)


class ContentSecurityPolicyMiddleware:
    """A fresh nonce per request (`request.csp_nonce`), and the policy on every answer that
    does not set its own."""

    header = "Content-Security-Policy"

    def __init__(self, get_response: Callable[[HttpRequest], HttpResponse]) -> None:
        self.get_response = get_response

    def __call__(self, request: HttpRequest) -> HttpResponse:
        request.csp_nonce = secrets.token_urlsafe(18)
        response = self.get_response(request)
        if self.header not in response and settings.CSP_DIRECTIVES:
            response[self.header] = csp_header(request.csp_nonce)
        return response


def csp_nonce(request: HttpRequest) -> dict[str, str]:
    """Context processor: `{{ csp_nonce }}` for inline <script> and <style> blocks."""
    return {"csp_nonce": getattr(request, "csp_nonce", "")}
