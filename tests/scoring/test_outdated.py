"""Re-scoring the BSs an older engine scored (`scoring.outdated`), in-process: which BSs are
outdated, the re-scoring's entries and figures, the command, the pages, the API and the
engine's changelog. The real-worker run is in test_outdated_worker.py."""

from __future__ import annotations

import io

import pytest
from django.core.management import CommandError, call_command
from django.db import IntegrityError, transaction
from django.test import override_settings

from portal.demo import demo_benchmark_seed, demo_solutions_seed
from scoring.engine import ENGINE_VERSION
from scoring.engine.changelog import changelog_blocks, changelog_entries, changelog_entry
from scoring.models import (
    Rescoring,
    RescoringEntry,
    RescoringReason,
    RescoringStatus,
    Score,
    TableEntry,
)
from scoring.outdated import engine_rescoring_start, outdated_submissions, version_key
from scoring.rescoring import rescoring_progress, rescoring_run_entry
from scoring.selectors import headline_scores
from scoring.table import table_entry_refresh
from submissions.models import Submission
from tests.factories import CuratorFactory, ReviewerFactory, UserFactory

pytestmark = pytest.mark.django_db

OLD = "0.9.0"


@pytest.fixture(scope="module")
def world_media(tmp_path_factory):
    media = tmp_path_factory.mktemp("outdated-media")
    with override_settings(MEDIA_ROOT=media):
        yield media


@pytest.fixture(scope="module")
def world(world_media, django_db_setup, django_db_blocker) -> list[int]:
    """The demo benchmark and its nine scored BSs, made once for the module in a transaction
    rolled back at its end; each test runs in a savepoint of it."""
    with django_db_blocker.unblock(), transaction.atomic():
        demo_benchmark_seed()
        demo_solutions_seed()
        yield list(Submission.objects.order_by("pk").values_list("pk", flat=True))
        transaction.set_rollback(True)


@pytest.fixture
def bss(world, world_media, settings) -> list[Submission]:
    settings.MEDIA_ROOT = world_media
    return list(Submission.objects.filter(pk__in=world).order_by("pk"))


def _as_if_scored_by(submission: Submission, engine: str, **filters: object) -> None:
    Score.objects.filter(submission=submission, **filters).update(engine_version=engine)


def _run_all(rescoring: Rescoring) -> None:
    for pk in rescoring.entries.values_list("pk", flat=True):
        rescoring_run_entry(entry_id=pk)


def test_versions_compare_as_numbers_not_as_text():
    assert version_key("1.10.0") > version_key("1.9.3") > version_key("1.9")
    assert version_key("1.0.0rc1") == (1, 0, 0)
    assert version_key("0.9.0") < version_key(ENGINE_VERSION)


def test_outdated_are_the_bss_whose_newest_score_of_a_measure_is_from_an_older_engine(bss):
    whole, one_measure, newer, *current = bss
    _as_if_scored_by(whole, OLD)
    _as_if_scored_by(one_measure, OLD, measure="rec")
    _as_if_scored_by(newer, "2.0.0")  # a newer engine's scores are never called outdated
    assert list(outdated_submissions()) == [whole, one_measure]
    # A superseded old score (a newer one of the same measure and source) is history only.
    rec = Score.objects.get(submission=current[0], measure="rec")
    Score.objects.create(
        submission=current[0],
        measure="rec",
        gt_source="",
        gt_key="",
        engine_version=OLD,
        summary=rec.summary,
        created_at=rec.created_at,
    )
    Score.objects.filter(submission=current[0], engine_version=OLD).update(
        created_at=rec.created_at.replace(year=rec.created_at.year - 1)
    )
    assert list(outdated_submissions()) == [whole, one_measure]


def test_the_rescoring_stores_new_scores_keeps_the_old_as_history_and_shows_the_change(
    bss, django_capture_on_commit_callbacks
):
    fixed, one_measure, *current = bss
    true_ate = TableEntry.objects.get(pk=fixed.pk).ate_mean
    # As if the old engine had a bug: its ATE of `fixed` 0.25 m too high.
    _as_if_scored_by(fixed, OLD)
    for score in Score.objects.filter(submission=fixed, measure="ate"):
        score.summary["translation"]["mean"] += 0.25
        score.save(update_fields=["summary"])
    table_entry_refresh(submission=fixed)
    _as_if_scored_by(one_measure, OLD, measure="rec")
    old_scores = {bs.pk: set(bs.scores.values_list("pk", flat=True)) for bs in bss}
    old_rec = set(one_measure.scores.filter(measure="rec").values_list("pk", flat=True))

    with django_capture_on_commit_callbacks(execute=False) as enqueued:
        rescoring = engine_rescoring_start(started_by="test")
    assert len(enqueued) == 1  # one callback enqueues every entry after the commit
    assert (rescoring.reason, rescoring.engine_version, rescoring.version) == (
        RescoringReason.ENGINE,
        ENGINE_VERSION,
        None,
    )
    assert rescoring.total == 2 and str(rescoring) == f"re-scoring with engine {ENGINE_VERSION}"
    assert set(TableEntry.objects.filter(rescoring=True).values_list("pk", flat=True)) == {
        fixed.pk,
        one_measure.pk,
    }
    _run_all(rescoring)

    assert rescoring_progress(rescoring) == {
        "total": 2,
        "done": 2,
        "failed": 0,
        "running": 0,
        "pending": 0,
        "finished": True,
    }
    entry = rescoring.entries.get(submission=fixed)
    assert entry.before["ate_mean"] == pytest.approx(true_ate + 0.25, abs=1e-12)
    assert entry.after["ate_mean"] == pytest.approx(true_ate, abs=1e-12)
    row = TableEntry.objects.get(pk=fixed.pk)
    assert row.ate_mean == pytest.approx(true_ate, abs=1e-12) and not row.rescoring
    for bs in (fixed, one_measure):
        assert {s.engine_version for s in headline_scores(bs).values()} == {ENGINE_VERSION}
        assert old_scores[bs.pk] <= set(bs.scores.values_list("pk", flat=True))  # history
    # `fixed` was scored again whole; `one_measure` only in its old measure.
    assert fixed.scores.exclude(pk__in=old_scores[fixed.pk]).count() == len(old_scores[fixed.pk])
    new = one_measure.scores.exclude(pk__in=old_scores[one_measure.pk])
    assert list(new.values_list("measure", flat=True)) == ["rec"] * len(old_rec)
    for bs in current:
        assert set(bs.scores.values_list("pk", flat=True)) == old_scores[bs.pk]
    assert not outdated_submissions().exists()
    assert engine_rescoring_start() is None


def test_a_bs_already_taken_is_not_taken_again_even_when_its_old_score_stays_newest(bss):
    _as_if_scored_by(bss[0], OLD)
    first = engine_rescoring_start()
    assert first.total == 1
    assert engine_rescoring_start() is None  # still pending: taken
    RescoringEntry.objects.filter(rescoring=first).update(status=RescoringStatus.FAILED)
    assert engine_rescoring_start() is None  # failed: re-scoring it again would fail again


def test_the_command_lists_starts_and_then_finds_nothing(bss):
    _as_if_scored_by(bss[1], OLD)
    out = io.StringIO()
    call_command("rescore", "--outdated", "--dry-run", stdout=out)
    listed = (
        f"1 BS to re-score with engine {ENGINE_VERSION} (older engines among the scores: {OLD})"
    )
    assert listed in out.getvalue()
    assert f"  {bss[1].pk}  {bss[1].title}" in out.getvalue()
    assert not Rescoring.objects.exists()
    out = io.StringIO()
    call_command("rescore", "--outdated", stdout=out)
    rescoring = Rescoring.objects.get()
    assert out.getvalue().startswith(f"Re-scoring 1 BS with engine {ENGINE_VERSION}")
    assert f"/ground-truth/rescorings/{rescoring.pk}/" in out.getvalue()
    out = io.StringIO()
    call_command("rescore", "--outdated", stdout=out)
    assert "No BS is scored by an engine older than" in out.getvalue()
    assert Rescoring.objects.count() == 1
    with pytest.raises(CommandError, match="--outdated"):
        call_command("rescore")


def test_a_rescoring_is_an_amendment_or_an_engine_upgrade_never_both_or_neither(world):
    for fields in (
        {"reason": RescoringReason.ENGINE},
        {"reason": RescoringReason.AMENDMENT, "engine_version": ENGINE_VERSION},
    ):
        with pytest.raises(IntegrityError), transaction.atomic():
            Rescoring.objects.create(**fields)


def test_every_engine_version_has_a_changelog_entry_saying_what_changed_in_the_numbers():
    entry = changelog_entry(ENGINE_VERSION)
    assert entry is not None and "ATE" in entry, f"CHANGELOG.md has no entry for {ENGINE_VERSION}"
    text = "# log\nintro\n## 1.1.0\nATE fixed.\n\n## 1.0.0\nfirst\n"
    assert changelog_entries(text) == {"1.1.0": "ATE fixed.", "1.0.0": "first"}
    assert changelog_entries("no headings") == {}
    assert changelog_blocks("A\nwrapped.\n\n- one\n  two\n- three\n") == [
        ("p", ["A wrapped."]),
        ("ul", ["one two", "three"]),
    ]


def test_the_pages_are_for_reviewers_and_only_curators_start_a_rescoring(client, bss):
    _as_if_scored_by(bss[2], OLD)
    index = "/ground-truth/rescorings/"
    client.force_login(UserFactory())
    assert client.get(index).status_code == 403
    client.force_login(ReviewerFactory())
    page = client.get(index)
    assert page.status_code == 200 and b"1 BS</strong> is scored by an engine older" in page.content
    assert b'id="rescore-outdated"' not in page.content
    assert client.post(index).status_code == 403 and not Rescoring.objects.exists()

    client.force_login(CuratorFactory())
    assert b'id="rescore-outdated"' in client.get(index).content
    response = client.post(index)
    rescoring = Rescoring.objects.get()
    detail = f"/ground-truth/rescorings/{rescoring.pk}/"
    assert response.status_code == 302 and response["Location"] == detail
    _run_all(rescoring)
    page = client.get(detail).content.decode()
    assert f"Re-scoring with engine {ENGINE_VERSION}" in page and bss[2].title in page
    assert "1 / 1</strong> re-scored" in page and 'id="engine-changelog"' in page
    assert changelog_entry(ENGINE_VERSION).splitlines()[0][:40] in page
    listing = client.get(index).content.decode()
    assert detail in listing and f"engine {ENGINE_VERSION}" in listing
    assert "Every scored BS has current scores" in listing
    poll = client.get(detail, headers={"HX-Request": "true"})
    assert poll["HX-Refresh"] == "true"  # finished: the page reloads with the figures

    api = client.get(f"/api/v1/rescorings/{rescoring.pk}/")  # the session signs the API in
    body = api.json()
    assert api.status_code == 200, body
    assert (body["reason"], body["version"], body["engine_version"]) == (
        "engine",
        None,
        ENGINE_VERSION,
    )
    assert [row["submission_id"] for row in body["rows"]] == [bss[2].pk]
