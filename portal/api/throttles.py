"""Request rates and the daily submission quota.

- `UserRateThrottle` / `AnonRateThrottle`: DRF's, per user (per address when anonymous), at
  the rates of REST_FRAMEWORK["DEFAULT_THROTTLE_RATES"] (env API_THROTTLE_USER, _ANON).
- `TokenCreateThrottle`: making a token from a password, per address (env
  API_THROTTLE_TOKEN_CREATE): a brake on password guessing.
- `SubmissionQuota`: SUBMISSION_QUOTA_PER_DAY BSs submitted per user per UTC day; a BS whose
  scoring failed does not count. The views that submit (creating a complete BS, submitting a
  draft) check it before they call the services; a draft being saved is not a submission.

Rates are counted in Django's cache (per process with the default local-memory cache). The
address is `portal.security.client_ip`'s, as for the login throttle: X-Forwarded-For counts
only with NUM_PROXIES reverse proxies in front (0 in the embedded default: the header is
whatever the client sent, and trusting it let a rotating value pass every anonymous rate).
"""

from __future__ import annotations

from dataclasses import dataclass
from datetime import UTC, datetime, timedelta

from django.conf import settings
from django.contrib.auth.models import AbstractBaseUser
from django.utils import timezone
from rest_framework import throttling
from rest_framework.request import Request

from portal.security import client_ip
from submissions.models import Status, Submission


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


@dataclass(frozen=True)
class Quota:
    limit: int
    used: int
    remaining: int
    resets_at: datetime


def _day_start(now: datetime) -> datetime:
    return now.astimezone(UTC).replace(hour=0, minute=0, second=0, microsecond=0)


def quota_of(user: AbstractBaseUser, *, now: datetime | None = None) -> Quota:
    """Today's (UTC) submission quota of a user: BSs submitted today that did not fail."""
    now = now or timezone.now()
    start = _day_start(now)
    used = (
        Submission.objects.filter(owner=user.pk, submitted_at__gte=start)
        .exclude(status__in=[Status.FAILED, Status.DRAFT])
        .count()
    )
    limit = settings.SUBMISSION_QUOTA_PER_DAY
    return Quota(
        limit=limit, used=used, remaining=max(0, limit - used), resets_at=start + timedelta(days=1)
    )


class SubmissionQuota(throttling.BaseThrottle):
    """At most SUBMISSION_QUOTA_PER_DAY submitted BSs per user per UTC day."""

    def allow_request(self, request: Request, view: object) -> bool:
        if not request.user or not request.user.is_authenticated:
            return True  # writes need an account anyway
        self.quota = quota_of(request.user)
        return self.quota.remaining > 0

    def wait(self) -> float:
        return max(1.0, (self.quota.resets_at - timezone.now()).total_seconds())

    def message(self) -> str:
        return (
            f"daily submission quota reached: {self.quota.used} of {self.quota.limit} BSs "
            "submitted today (UTC); BSs whose scoring failed do not count."
        )
