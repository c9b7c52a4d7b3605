"""Idempotency-Keys: a creating request sent twice gets the first answer and stores nothing."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from datetime import datetime, timedelta

from django.conf import settings
from django.contrib.auth.models import AbstractBaseUser
from django.db import IntegrityError, transaction
from django.utils import timezone

from submissions.models import RequestKey, Submission
from submissions.services.errors import SubmissionError


@dataclass(frozen=True)
class IdempotencyKey:
    """A client's Idempotency-Key for one creating request, and that request's fingerprint:
    the same key with another fingerprint is another request, refused."""

    key: str
    fingerprint: str


class RequestKeyReused(SubmissionError):
    def __init__(self, key: str):
        super().__init__(
            f"Idempotency-Key {key!r} came with another request (other details or files) "
            "before: send a new key for a new submission",
            field="Idempotency-Key",
            code="idempotency_key_reused",
        )


class RequestAnswered(Exception):  # an answer to give, not an error
    """The key's first request created `submission`: give its answer again. Raised inside
    the creating transaction, so that what this request made rolls back."""

    def __init__(self, submission: Submission):
        super().__init__(f"already answered with BS {submission.pk}")
        self.submission = submission


def _request_key_cutoff(now: datetime | None = None) -> datetime:
    retention = timedelta(seconds=settings.SUBMISSION_REQUEST_KEY_RETENTION_S)
    return (now or timezone.now()) - retention


def request_key_answer(
    *, owner: AbstractBaseUser, key: str, fingerprint: Callable[[], str]
) -> Submission | None:
    """The BS that the key's first request created, or None if the key is new (or older
    than SUBMISSION_REQUEST_KEY_RETENTION_S); RequestKeyReused if that request was another.

    `fingerprint` is called only for a key seen before, so that a new key costs no read of
    the request's files."""
    first = (
        RequestKey.objects.filter(owner=owner, key=key, created_at__gte=_request_key_cutoff())
        .select_related("submission")
        .first()
    )
    if first is None:
        return None
    if first.fingerprint != fingerprint():
        raise RequestKeyReused(key)
    return first.submission


def request_key_claim(*, submission: Submission, idempotency_key: IdempotencyKey) -> None:
    """Take the key for the new `submission`, early in the transaction that creates it (the
    caller's), so that the key's row commits with the BS or not at all.

    A concurrent request with the same key waits here, on the unique constraint, until the
    first one ends: then it raises RequestAnswered with the first one's BS (or
    RequestKeyReused), or takes the key itself if the first one rolled back.
    """
    owner = submission.owner
    key = idempotency_key.key
    # An expired key not pruned yet is free again.
    RequestKey.objects.filter(owner=owner, key=key, created_at__lt=_request_key_cutoff()).delete()
    try:
        with transaction.atomic():
            RequestKey.objects.create(
                owner=owner,
                key=key,
                fingerprint=idempotency_key.fingerprint,
                submission=submission,
            )
    except IntegrityError:
        # Read committed: this query sees the row of the request that made us wait.
        first = request_key_answer(
            owner=owner, key=key, fingerprint=lambda: idempotency_key.fingerprint
        )
        if first is None:
            raise
        raise RequestAnswered(first) from None


def request_keys_prune(*, now: datetime | None = None) -> int:
    """Forget the keys older than SUBMISSION_REQUEST_KEY_RETENTION_S; how many went."""
    deleted, _ = RequestKey.objects.filter(created_at__lt=_request_key_cutoff(now)).delete()
    return deleted
