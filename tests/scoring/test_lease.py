"""The lease machine (scoring/lease.py) that scoring and re-scoring both run: claim, renew,
release, finish and sweep, the same for a BS being scored and for a re-scoring entry."""

from __future__ import annotations

import ast
from datetime import timedelta
from pathlib import Path

import pytest
from django.utils import timezone

from catalog.models import Location
from groundtruth.models import GroundTruthKind
from groundtruth.services import ground_truth_amend, ground_truth_series_get_or_create
from scoring import rescoring, services
from scoring.lease import Lease, TakenOver, lease_claim, lease_claim_many, lease_sweep
from scoring.models import Rescoring, RescoringEntry, RescoringStatus
from submissions.models import Status
from tests.factories import SubmissionFactory

SCORING_DIR = Path(services.__file__).parent
LEASES = {"scoring": services.SCORING, "rescoring": rescoring.RESCORING}


def _source(module: str) -> ast.Module:
    return ast.parse((SCORING_DIR / f"{module}.py").read_text())


def _imported(tree: ast.Module) -> set[str]:
    """Every module imported anywhere in `tree`, at module level or inside functions."""
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module)
        elif isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
    return names


def test_scoring_and_rescoring_run_the_one_lease_machine():
    for module, lease in (("services", services.SCORING), ("rescoring", rescoring.RESCORING)):
        assert isinstance(lease, Lease)
        tree = _source(module)
        assert "scoring.lease" in _imported(tree)
        # The row locks and the attempt counting are the machine's, not written again here.
        attributes = {node.attr for node in ast.walk(tree) if isinstance(node, ast.Attribute)}
        assert "select_for_update" not in attributes, module
        counted = [
            node
            for node in ast.walk(tree)
            if (isinstance(node, ast.keyword) and node.arg == "attempts")
            or (isinstance(node, ast.AugAssign) and getattr(node.target, "attr", "") == "attempts")
        ]
        assert not counted, module


def test_rescoring_uses_nothing_of_the_scoring_service():
    assert "scoring.services" not in _imported(_source("rescoring"))


def _row(kind: str, settings, tmp_path):
    if kind == "scoring":
        return SubmissionFactory(status=Status.QUEUED)
    settings.MEDIA_ROOT = tmp_path / "media"
    series = ground_truth_series_get_or_create(
        kind=GroundTruthKind.CORNERS, location=Location.objects.order_by("pk").first()
    )
    version = ground_truth_amend(
        series=series, content=b"1 0 0\n2 1 0\n3 1 1\n", file_name="c.txt", author=None
    ).version
    return RescoringEntry.objects.create(
        rescoring=Rescoring.objects.create(version=version, total=1),
        submission=SubmissionFactory(status=Status.SCORED),
        status=RescoringStatus.PENDING,
    )


def _rows(kind: str, settings, tmp_path, *, count: int) -> list:
    """`count` rows waiting for a worker (re-scoring entries of one re-scoring)."""
    first = _row(kind, settings, tmp_path)
    if kind == "scoring":
        return [first, *(SubmissionFactory(status=Status.QUEUED) for _ in range(count - 1))]
    more = [
        RescoringEntry.objects.create(
            rescoring=first.rescoring,
            submission=SubmissionFactory(status=Status.SCORED),
            status=RescoringStatus.PENDING,
        )
        for _ in range(count - 1)
    ]
    return [first, *more]


def _nothing(row) -> None:
    raise AssertionError(f"{row} was given up on")


@pytest.mark.django_db
@pytest.mark.parametrize("kind", LEASES)
def test_a_worker_whose_lease_ran_out_is_fenced_off_by_the_next_claim(kind, settings, tmp_path):
    lease = LEASES[kind]
    row = _row(kind, settings, tmp_path)
    first = lease_claim(lease=lease, pk=row.pk, exhausted=_nothing)
    assert first.attempt == 1 and first.row.status == lease.running
    assert lease_claim(lease=lease, pk=row.pk, exhausted=_nothing) is None  # held
    first.renew("ate")
    lease.model.objects.filter(pk=row.pk).update(lease_until=timezone.now())
    second = lease_claim(lease=lease, pk=row.pk, exhausted=_nothing)
    assert second.attempt == 2
    with pytest.raises(TakenOver):
        first.renew("rpe")
    first.release()  # matches nothing: the row stays the second worker's
    assert first.finish(lambda locked: pytest.fail("the first worker finished")) is None
    row.refresh_from_db()
    assert row.status == lease.running and row.attempts == 2
    assert second.finish(lambda locked: locked.pk) == row.pk
    second.release()
    row.refresh_from_db()
    assert row.status == lease.waiting and row.lease_until > timezone.now()


@pytest.mark.django_db
@pytest.mark.parametrize("kind", LEASES)
def test_a_row_out_of_attempts_is_given_up_at_claim_and_at_sweep(kind, settings, tmp_path):
    lease = LEASES[kind]
    row = _row(kind, settings, tmp_path)
    lease.model.objects.filter(pk=row.pk).update(attempts=settings.SCORING_MAX_ATTEMPTS)
    given_up = []
    assert lease_claim(lease=lease, pk=row.pk, exhausted=given_up.append) is None
    lease.model.objects.filter(pk=row.pk).update(status=lease.running, lease_until=None)
    swept = lease_sweep(lease=lease, exhausted=given_up.append, send=_nothing)
    assert swept == [] and [r.pk for r in given_up] == [row.pk, row.pk]


@pytest.mark.django_db
@pytest.mark.parametrize("kind", LEASES)
def test_the_sweep_puts_an_expired_row_back_and_sends_it_after_the_commit(
    kind, settings, tmp_path, django_capture_on_commit_callbacks
):
    lease = LEASES[kind]
    row = _row(kind, settings, tmp_path)
    held = lease_claim(lease=lease, pk=row.pk, exhausted=_nothing)
    assert lease_sweep(lease=lease, exhausted=_nothing, send=_nothing) == []  # lease running
    lease.model.objects.filter(pk=row.pk).update(lease_until=timezone.now() - timedelta(seconds=1))
    sent = []
    with django_capture_on_commit_callbacks(execute=True):
        assert lease_sweep(lease=lease, exhausted=_nothing, send=sent.append) == [row.pk]
    assert sent == [[row.pk]]
    row.refresh_from_db()
    assert row.status == lease.waiting and row.lease_until > timezone.now()
    with pytest.raises(TakenOver):  # the dead worker, were it only slow
        held.renew()


@pytest.mark.django_db
@pytest.mark.parametrize("kind", LEASES)
def test_claiming_many_takes_each_row_under_its_own_attempt_as_one_claim_would(
    kind, settings, tmp_path, django_assert_max_num_queries
):
    lease = LEASES[kind]
    waiting, held, expired, spent, over = _rows(kind, settings, tmp_path, count=5)
    lease_claim(lease=lease, pk=held.pk, exhausted=_nothing)
    lease_claim(lease=lease, pk=expired.pk, exhausted=_nothing)  # its worker died: attempt 1
    lease.model.objects.filter(pk=expired.pk).update(lease_until=timezone.now())
    lease.model.objects.filter(pk=spent.pk).update(attempts=settings.SCORING_MAX_ATTEMPTS)
    lease.model.objects.filter(pk=over.pk).update(
        status="done" if kind == "rescoring" else "scored"
    )
    given_up = []
    pks = [over.pk, spent.pk, expired.pk, held.pk, waiting.pk]
    with django_assert_max_num_queries(4):  # the lock and one UPDATE, in the test's savepoint
        holds = lease_claim_many(lease=lease, pks=pks, exhausted=given_up.append)
    assert sorted(holds) == sorted([waiting.pk, expired.pk]) and given_up == [spent]
    assert (holds[waiting.pk].attempt, holds[expired.pk].attempt) == (1, 2)
    for row in (waiting, expired):
        row.refresh_from_db()
        assert row.status == lease.running and row.lease_until > timezone.now()
        assert row.attempts == holds[row.pk].attempt
    # Each hold is fenced by its own attempt: a takeover of one leaves the other held.
    lease.model.objects.filter(pk=waiting.pk).update(lease_until=timezone.now())
    assert lease_claim(lease=lease, pk=waiting.pk, exhausted=_nothing).attempt == 2
    with pytest.raises(TakenOver):
        holds[waiting.pk].renew()
    holds[expired.pk].renew()
    assert holds[expired.pk].end_if_held(lease.waiting) and not holds[waiting.pk].end_if_held(
        lease.waiting
    )
