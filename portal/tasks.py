"""Celery tasks of the portal app: thin; the services do the work."""

from __future__ import annotations

from celery import shared_task


@shared_task(acks_late=True)
def prune_revoked_tokens() -> int:
    """Daily (CELERY_BEAT_SCHEDULE): tokens revoked longer ago than the retention go."""
    from portal.tokens import tokens_prune_revoked

    return tokens_prune_revoked()
