"""Celery tasks of submissions: thin; the services do the work."""

from __future__ import annotations

from celery import shared_task


@shared_task(acks_late=True)
def prune_request_keys() -> int:
    from submissions.services import request_keys_prune

    return request_keys_prune()
