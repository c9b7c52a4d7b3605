"""Request rates.

- `UserRateThrottle` / `AnonRateThrottle`: DRF's, per user (per address when anonymous), at
  the rates of REST_FRAMEWORK["DEFAULT_THROTTLE_RATES"] (env API_THROTTLE_USER, _ANON).
- `TokenCreateThrottle`: making a token from a password, per address (env
  API_THROTTLE_TOKEN_CREATE): a brake on password guessing.

The daily submission quota is no rate of requests: `submission_submit`
(submissions/services/submit.py) enforces it under a lock of the user's row, for every path
that submits (`submissions.selectors.quota_of` counts).

Rates are counted in Django's cache (per process with the default local-memory cache). The
address is `portal.security.client_ip`'s, as for the login throttle: X-Forwarded-For counts
only with NUM_PROXIES reverse proxies in front (0 in the embedded default: the header is
whatever the client sent, and trusting it let a rotating value pass every anonymous rate).
"""

from __future__ import annotations

from rest_framework import throttling
from rest_framework.request import Request

from portal.security import client_ip


class _ClientAddress:
    """DRF's address (get_ident) is the login throttle's: one reading of NUM_PROXIES."""

    def get_ident(self, request: Request) -> str:
        return client_ip(request._request) or ""


class UserRateThrottle(_ClientAddress, throttling.UserRateThrottle):
    """Authenticated requests, per user."""

    def allow_request(self, request: Request, view: object) -> bool:
        if not request.user or not request.user.is_authenticated:
            return True  # AnonRateThrottle's
        return super().allow_request(request, view)


class AnonRateThrottle(_ClientAddress, throttling.AnonRateThrottle):
    """Anonymous requests, per client address."""


class TokenCreateThrottle(_ClientAddress, throttling.SimpleRateThrottle):
    """Token requests (a username and a password), per client address."""

    scope = "token_create"

    def get_cache_key(self, request: Request, view: object) -> str:
        return self.cache_format % {"scope": self.scope, "ident": self.get_ident(request)}
