"""The lease machine of the work that workers take in turns: scoring a BS, and re-scoring one
after a ground-truth amendment.

A row is *waiting* (its task is on the way) or *running* under a lease that its worker renews
at every step. A worker claims a row under a row lock: one more attempt, a fresh lease. A worker
that dies leaves its lease to run out; the sweep then puts the row back to waiting and sends its
task again, and a row that used up `SCORING_MAX_ATTEMPTS` is given up on. The attempt number
fences a worker whose lease ran out: each of its later writes names the attempt it claimed, so
once another worker has claimed the row they match nothing, and it stops (`TakenOver`).
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from datetime import datetime, timedelta
from typing import TypeVar

from django.conf import settings
from django.db import models, transaction
from django.db.models import F, Q
from django.utils import timezone

logger = logging.getLogger(__name__)

T = TypeVar("T")


class TakenOver(Exception):
    """Another worker claimed the work after this one's lease ran out: stop quietly."""


@dataclass(frozen=True)
class Lease:
    """The states of one kind of leased row (a model with `status`, `attempts`, `lease_until`).

    `step_field` shows the step a worker is at (renewed with the lease); `cleared` are blanked
    when a worker claims, gives back or ends the row; `stamped` are the `auto_now` fields a
    `save(update_fields=…)` must name to be stamped.
    """

    model: type[models.Model]
    waiting: str
    running: str
    step_field: str | None = None
    cleared: Mapping[str, object] = field(default_factory=dict)
    stamped: tuple[str, ...] = ()

    def save(self, row: models.Model, fields: list[str]) -> None:
        row.save(update_fields=[*fields, *self.stamped])

    def clear(self, row: models.Model) -> list[str]:
        for name, value in self.cleared.items():
            setattr(row, name, value)
        return list(self.cleared)

    def held(self, *, pk: int, attempt: int) -> models.QuerySet:
        """The row, if it is still running under `attempt` (the fence of every later write)."""
        return self.model.objects.filter(pk=pk, status=self.running, attempts=attempt)


@dataclass(frozen=True)
class Hold:
    """One claimed attempt at one row: what its worker renews, gives back or finishes."""

    lease: Lease
    row: models.Model
    attempt: int
    renewed: list[float] = field(default_factory=lambda: [time.monotonic()], compare=False)

    def renew(self, step: str = "") -> None:
        """Extend the lease (and show `step`); raise TakenOver when another worker holds it."""
        changes: dict[str, object] = {
            "lease_until": timezone.now() + timedelta(seconds=settings.SCORING_LEASE_S)
        }
        if self.lease.step_field:
            changes[self.lease.step_field] = step
        if not self.lease.held(pk=self.row.pk, attempt=self.attempt).update(**changes):
            raise TakenOver()
        self.renewed[0] = time.monotonic()

    def renew_when_due(self, step: str = "") -> None:
        """`renew` once a third of the lease has passed since the claim or the last renewal:
        for work of many short steps (re-scoring a BS whose measures are mostly stored), whose
        every step would otherwise cost a write. A takeover is then found at the end
        (`end_if_held`), and what was stored meanwhile is idempotent."""
        if time.monotonic() - self.renewed[0] >= settings.SCORING_LEASE_S / 3:
            self.renew(step)

    def end_if_held(self, status: str, **fields: object) -> bool:
        """End the row in `status` with `fields` if this attempt still holds it; False (and
        nothing written) when another worker took over. One fenced UPDATE, whose row lock
        lasts until the caller's transaction commits: `finish` without a read."""
        changes: dict[str, object] = {"status": status, "lease_until": None, **fields}
        changes.update(self.lease.cleared)
        changes.update({name: timezone.now() for name in self.lease.stamped})
        return bool(self.lease.held(pk=self.row.pk, attempt=self.attempt).update(**changes))

    def release(self) -> None:
        """An unexpected error: give the row back to the queue for another attempt."""
        self.lease.held(pk=self.row.pk, attempt=self.attempt).update(
            status=self.lease.waiting,
            lease_until=timezone.now() + timedelta(seconds=settings.SCORING_QUEUE_LEASE_S),
            **self.lease.cleared,
        )

    def finish(self, end: Callable[[models.Model], T]) -> T | None:
        """Run `end(locked row)` in one transaction if this attempt still holds the row;
        None (and nothing run) when another worker took over: its result stands."""
        with transaction.atomic():
            locked = self.lease.model.objects.select_for_update().get(pk=self.row.pk)
            if locked.status != self.lease.running or locked.attempts != self.attempt:
                return None
            return end(locked)


def lease_claim(
    *,
    lease: Lease,
    pk: int,
    exhausted: Callable[[models.Model], None],
    related: tuple[str, ...] = (),
) -> Hold | None:
    """Take the row if it is waiting or its lease ran out; None when it is not there, held by
    another worker, or over (then `exhausted(row)` ends one that used up its attempts).

    `related` are joined for the worker, unlocked: only the row itself is locked, or workers
    would queue behind one another on a row they share (a re-scoring's `Rescoring`)."""
    now = timezone.now()
    with transaction.atomic():
        row = (
            lease.model.objects.select_for_update(of=("self",))
            .select_related(*related)
            .filter(pk=pk)
            .first()
        )
        if row is None or not _claimable(lease, row, now):
            return None
        if row.attempts >= settings.SCORING_MAX_ATTEMPTS:
            exhausted(row)
            return None
        row.status = lease.running
        row.attempts += 1
        row.lease_until = now + timedelta(seconds=settings.SCORING_LEASE_S)
        lease.save(row, ["status", "attempts", "lease_until", *lease.clear(row)])
        return Hold(lease=lease, row=row, attempt=row.attempts)


def lease_claim_many(
    *,
    lease: Lease,
    pks: list[int],
    exhausted: Callable[[models.Model], None],
    related: tuple[str, ...] = (),
) -> dict[int, Hold]:
    """`lease_claim` for many rows in one transaction of two statements (a lock of them all,
    then one UPDATE): the holds by pk of those it took. Each row still gets its own attempt and
    lease, fenced as one claimed alone; a row not taken is left as `lease_claim` leaves it.

    The rows are locked in pk order, so two workers claiming overlapping sets wait, never
    deadlock. A row taken here but worked on last starts its lease at the claim: its worker
    renews it (`Hold.renew_when_due`) once a third of the lease has passed, and a batch must
    end well inside the lease anyway (the task time limit is below it)."""
    now = timezone.now()
    with transaction.atomic():
        rows = list(
            lease.model.objects.select_for_update(of=("self",))
            .select_related(*related)
            .filter(pk__in=pks)
            .order_by("pk")
        )
        taken = []
        for row in rows:
            if not _claimable(lease, row, now):
                continue
            if row.attempts >= settings.SCORING_MAX_ATTEMPTS:
                exhausted(row)
                continue
            taken.append(row)
        if not taken:
            return {}
        until = now + timedelta(seconds=settings.SCORING_LEASE_S)
        lease.model.objects.filter(pk__in=[row.pk for row in taken]).update(
            status=lease.running,
            attempts=F("attempts") + 1,
            lease_until=until,
            **lease.cleared,
            **{name: now for name in lease.stamped},
        )
        holds = {}
        for row in taken:
            row.status, row.attempts, row.lease_until = lease.running, row.attempts + 1, until
            lease.clear(row)
            holds[row.pk] = Hold(lease=lease, row=row, attempt=row.attempts)
        return holds


def _claimable(lease: Lease, row: models.Model, now: datetime) -> bool:
    if row.status == lease.waiting:
        return True
    lease_over = row.lease_until is None or row.lease_until <= now
    return row.status == lease.running and lease_over


def lease_end(*, lease: Lease, row: models.Model, status: str, **fields: object) -> None:
    """End the row's lease in `status`, saving `fields` with it."""
    row.status = status
    row.lease_until = None
    for name, value in fields.items():
        setattr(row, name, value)
    lease.save(row, ["status", "lease_until", *fields, *lease.clear(row)])


def lease_sweep(
    *,
    lease: Lease,
    exhausted: Callable[[models.Model], None],
    send: Callable[[list[int]], None],
    now: datetime | None = None,
) -> list[int]:
    """Put back to waiting every row whose lease ran out (its worker died, or its task was
    lost) and `send(ids)` their tasks after the commit; `exhausted(row)` ends those out of
    attempts. Rows a worker is claiming right now are skipped: it is not stuck."""
    now = now or timezone.now()
    with transaction.atomic():
        stuck = (
            lease.model.objects.select_for_update(skip_locked=True)
            .filter(status__in=[lease.waiting, lease.running])
            .filter(Q(lease_until__lt=now) | Q(lease_until__isnull=True))
        )
        swept: list[int] = []
        for row in stuck:
            if row.attempts >= settings.SCORING_MAX_ATTEMPTS:
                exhausted(row)
                continue
            row.status = lease.waiting
            row.lease_until = timezone.now() + timedelta(seconds=settings.SCORING_QUEUE_LEASE_S)
            lease.save(row, ["status", "lease_until"])
            swept.append(row.pk)
        if swept:
            transaction.on_commit(lambda: send(swept), robust=True)
    return swept
