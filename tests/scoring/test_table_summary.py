"""The table's summary (TableSummary: rows counted by cell, the minimum of each figure) is kept
by PostgreSQL triggers in the writing transaction: after every kind of change (a BS scored,
hidden, published, re-scored, marked re-scoring, deleted; a bulk insert) it equals a GROUP BY of
the rows themselves, and the table's counts and bests read from it equal those of the rows."""

from __future__ import annotations

import pytest
from django.core.cache import cache
from django.db import connection
from django.db.models import Count, Min
from django.test.utils import CaptureQueriesContext

from scoring.models import SUMMARY_FIGURES, TableEntry, TableSummary
from scoring.score_table import score_table
from scoring.score_table.columns import GROUP_FIELDS, figure_columns_for
from scoring.score_table.params import table_sensor_options
from scoring.score_table.queries import _groups_and_overall
from scoring.score_table.visibility import table_entries_visible_to
from scoring.table import table_entry_mark_rescoring, table_entry_publish, table_entry_write
from submissions.services.publish import submission_hide
from tests.factories import ReviewerFactory, UserFactory
from tests.scoring.factories_table import many_scored, scored_bs

pytestmark = pytest.mark.django_db

CELL = ("published", "bp_id", "dataset_id", "location_id", "environment", "sensors")


def _cells() -> dict[tuple, tuple]:
    return {
        tuple(row[name] for name in CELL): tuple(row[name] for name in ("count", *SUMMARY_FIGURES))
        for row in TableSummary.objects.values(*CELL, "count", *SUMMARY_FIGURES)
    }


def _recounted() -> dict[tuple, tuple]:
    """The cells worked out here from the rows, independently of the triggers."""
    minima = {f"m_{name}": Min(name) for name in SUMMARY_FIGURES}
    rows = TableEntry.objects.values(*CELL).annotate(n=Count("pk"), **minima).order_by()
    return {
        tuple(row[name] for name in CELL): (row["n"], *(row[f"m_{n}"] for n in SUMMARY_FIGURES))
        for row in rows
    }


def _assert_summary_is_the_rows() -> None:
    assert _cells() == _recounted()


def _counts_and_bests(user, group_by=()):
    """The view's groups as read (from the summary when it can) against the rows' aggregate."""
    table = score_table(user=user, group_by=group_by)
    levels = [GROUP_FIELDS[key] for key in group_by]
    groups, overall = _groups_and_overall(
        table_entries_visible_to(user), levels, figure_columns_for()
    )

    def flat(group):
        best = {k: (b.submission_id, b.value) for k, b in group.best.items()}
        return (group.path, group.count, best, [flat(child) for child in group.children])

    return (
        flat(table.overall),
        [flat(g) for g in table.groups],
        flat(overall),
        [flat(g) for g in groups],
    )


def _assert_views_agree() -> None:
    cache.clear()  # a bulk update does not stamp its rows: no cached summary may answer
    for user in (None, ReviewerFactory()):
        for group_by in ((), ("dataset",), ("dataset", "bp"), ("sensors",)):
            summary_overall, summary_groups, rows_overall, rows_groups = _counts_and_bests(
                user, group_by
            )
            assert summary_overall == rows_overall
            assert summary_groups == rows_groups


def test_every_change_of_a_row_keeps_the_summary_equal_to_its_rows():
    owner = UserFactory()
    best = scored_bs(owner=owner, ate_mean=0.2, rpe_translation=0.01)
    other = scored_bs(ate_mean=0.5, sensors=("laser",))
    scored_bs(dataset="Bicocca_2009-02-26a", ate_mean=0.9, me_mean=-0.03)
    _assert_summary_is_the_rows()
    assert TableSummary.objects.filter(published=True).count() == 3
    _assert_views_agree()
    assert score_table(user=None).overall.best["ate_mean"].submission_id == best.pk

    # Hidden by its author: out of the public's cell, into a hidden one; the public's best
    # is the next one.
    submission_hide(submission=best.submission, user=owner)
    _assert_summary_is_the_rows()
    assert score_table(user=None).overall.count == 2
    assert score_table(user=None).overall.best["ate_mean"].submission_id == other.pk
    assert score_table(user=ReviewerFactory()).overall.count == 3
    _assert_views_agree()

    # Published again (what the publishing service's receiver does).
    best.submission.published = True
    best.submission.save(update_fields=["published"])
    table_entry_publish(submission=best.submission)
    _assert_summary_is_the_rows()
    assert score_table(user=None).overall.best["ate_mean"].submission_id == best.pk

    # Re-scored: its figures written anew (the best is now another's), then marked
    # re-scoring (a change that moves no figure).
    values = {"ate_mean": 3.0, "rpe_translation": None, "figures": {"ate_mean": 3.0}}
    assert table_entry_write(submission=best.submission, values=values)
    _assert_summary_is_the_rows()
    table = score_table(user=None)
    assert table.overall.best["ate_mean"].submission_id == other.pk
    assert "rpe_translation" not in table.overall.best
    table_entry_mark_rescoring(submission_ids=[other.submission_id], running=True)
    _assert_summary_is_the_rows()
    _assert_views_agree()

    # Deleted with its BS (the cascade): its cell goes when it was the cell's last row.
    other.submission.delete()
    _assert_summary_is_the_rows()
    assert score_table(user=None).overall.count == 2
    assert TableSummary.objects.filter(published=True).count() == 2
    _assert_views_agree()


def test_a_bulk_insert_and_a_bulk_update_are_counted_once_each_cell():
    many_scored(120)
    _assert_summary_is_the_rows()
    assert sum(TableSummary.objects.values_list("count", flat=True)) == 120
    TableEntry.objects.filter(pk__in=TableEntry.objects.order_by("pk")[:40]).update(
        published=False, ate_mean=0.001
    )
    _assert_summary_is_the_rows()
    _assert_views_agree()
    TableEntry.objects.filter(published=False).delete()
    _assert_summary_is_the_rows()
    cache.clear()
    assert score_table(user=None).overall.count == 80


def test_an_owner_with_hidden_rows_is_counted_from_the_rows():
    owner = UserFactory()
    scored_bs(title="public one", ate_mean=0.4)
    mine = scored_bs(title="hidden one", owner=owner, published=False, ate_mean=0.1)
    table = score_table(user=owner)
    assert table.overall.count == 2
    assert table.overall.best["ate_mean"].submission_id == mine.pk
    assert score_table(user=UserFactory()).overall.count == 1
    assert score_table(user=None).overall.best["ate_mean"].value == 0.4


def _aggregated_over_visible_rows(queries) -> list[str]:
    """The queries that counted the rows a signed-in owner sees (published OR their own)."""
    return [
        q["sql"]
        for q in queries
        if "COUNT(" in q["sql"] and "scoring_tableentry" in q["sql"] and " OR " in q["sql"]
    ]


@pytest.mark.parametrize("group_by", [(), ("dataset",), ("dataset", "bp"), ("sensors",)])
def test_an_owners_hidden_rows_are_merged_into_the_published_cells(group_by):
    """A researcher's own hidden rows are counted apart and merged into the published
    cells: the same counts and bests as the rows' aggregate, without aggregating the rows."""
    owner = UserFactory()
    scored_bs(ate_mean=0.4, rpe_translation=0.02)
    scored_bs(dataset="Bicocca_2009-02-26a", ate_mean=0.7, sensors=("laser",))
    scored_bs(owner=owner, published=False, ate_mean=0.1, rpe_translation=None)
    scored_bs(owner=owner, published=False, dataset="Bicocca_2009-02-26a", ate_mean=0.9)
    scored_bs(owner=owner, ate_mean=0.3)  # published: in the cells already
    cache.clear()
    with CaptureQueriesContext(connection) as queries:
        summary_overall, summary_groups, rows_overall, rows_groups = _counts_and_bests(
            owner, group_by
        )
    assert summary_overall == rows_overall
    assert summary_groups == rows_groups
    assert summary_overall[1] == 5
    assert summary_overall[2]["ate_mean"][1] == 0.1  # the hidden one is the owner's best
    # One aggregate over the visible rows: `_counts_and_bests`'s own, for the comparison.
    assert len(_aggregated_over_visible_rows(queries.captured_queries)) == 1


def test_an_owners_hidden_row_in_a_group_with_no_published_row_is_counted_from_the_rows():
    owner = UserFactory()
    scored_bs(ate_mean=0.4)
    scored_bs(owner=owner, published=False, dataset="Bicocca_2009-02-26a", ate_mean=0.2)
    for group_by in ((), ("dataset",), ("dataset", "bp")):
        cache.clear()
        summary_overall, summary_groups, rows_overall, rows_groups = _counts_and_bests(
            owner, group_by
        )
        assert summary_overall == rows_overall
        assert summary_groups == rows_groups
        assert summary_overall[1] == 2
    assert [g.key for g in score_table(user=owner, group_by=("dataset",)).groups] == [
        "Bicocca_2009-02-25a",
        "Bicocca_2009-02-26a",
    ]


def test_an_owner_is_offered_the_sensor_streams_of_their_hidden_rows_too():
    owner = UserFactory()
    scored_bs(sensors=("laser", "odometry"))
    scored_bs(sensors=("laser",))
    scored_bs(owner=owner, published=False, sensors=("odometry", "sonar"))
    scored_bs(owner=UserFactory(), published=False, sensors=("camera",))  # another's hidden
    cache.clear()
    rows = (
        table_entries_visible_to(owner)
        .order_by("sensors")
        .values_list("sensors", flat=True)
        .distinct()
    )
    offered = table_sensor_options(user=owner)
    assert offered == list(rows)
    assert len(offered) == 3 and not any("camera" in s for s in offered)
    assert not any("sonar" in s for s in table_sensor_options(user=None))
