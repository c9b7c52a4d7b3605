"""The table sorted by BP, dataset or location orders by the rows' copies of the catalog's sort
keys (`scoring.sort_copies`): the order must be the joined catalog's as it is now, after a row
is written by any means, moved to another dataset, and after the catalog is renamed,
reordered or grows."""

from __future__ import annotations

import pytest
from django.db import connection
from django.db.models import F
from django.test.utils import CaptureQueriesContext

from catalog.models import BenchmarkProblem, BPInstance, Dataset, Location
from scoring.models import TableEntry
from scoring.score_table import score_table
from scoring.score_table.queries import _filtered
from scoring.table import table_version
from tests.scoring.factories_table import many_scored, scored_bs

pytestmark = pytest.mark.django_db

# What each sort means, read through the join (the order before the copies).
BY_CATALOG = {
    "bp": (F("bp__order"), F("bp__key")),
    "dataset": (F("dataset__key"),),
    "location": (F("location__name"),),
}


def _ids(sort: str, **view: object) -> list[int]:
    return [row.submission_id for row in score_table(user=None, sort=sort, page_size=500).rows]


def _joined(sort: str) -> list[int]:
    """The sort's order computed from the catalog, independently of the copies."""
    key = sort.lstrip("-")
    terms = [
        term.desc(nulls_last=True) if sort.startswith("-") else term.asc(nulls_last=True)
        for term in BY_CATALOG[key]
    ]
    rows = TableEntry.objects.filter(published=True).order_by(*terms, "submission_id")
    return list(rows.values_list("submission_id", flat=True))


def _assert_every_catalog_sort_is_the_joined_one() -> None:
    for key in BY_CATALOG:
        for sort in (key, "-" + key):
            assert _ids(sort) == _joined(sort), sort


def _copies() -> set[tuple]:
    return set(
        TableEntry.objects.values_list(
            "bp_order_copy", "bp_key_copy", "dataset_key_copy", "location_name_copy"
        )
    )


def _catalog() -> set[tuple]:
    return set(
        TableEntry.objects.values_list("bp__order", "bp__key", "dataset__key", "location__name")
    )


def test_rows_written_in_bulk_or_one_by_one_sort_as_the_joined_catalog():
    # bulk_create and create give no copies (the model's defaults): the database writes them.
    many_scored(40)
    scored_bs(bp="multisensor", dataset="Bovisa_2008-10-04")
    assert _copies() == _catalog()
    assert len({key for _, _, key, _ in _copies()}) > 3  # several datasets to order
    _assert_every_catalog_sort_is_the_joined_one()


def test_a_renamed_dataset_moves_its_rows_in_the_dataset_sort():
    first = scored_bs(dataset="Bicocca_2009-02-25a", title="bicocca")
    scored_bs(dataset="Bovisa_2008-10-04", title="bovisa", bp="laser")
    assert _ids("dataset")[0] == first.pk
    version = table_version()
    dataset = Dataset.objects.get(key="Bicocca_2009-02-25a")
    dataset.key = "Zeta_2009-02-25a"
    dataset.save()
    assert _ids("dataset")[-1] == first.pk
    assert _ids("-dataset")[0] == first.pk
    # The rows are stamped: a cached page of the old order is stale at once.
    assert table_version() != version
    _assert_every_catalog_sort_is_the_joined_one()


def test_a_renamed_location_and_a_reordered_bp_move_their_rows():
    many_scored(30)
    _assert_every_catalog_sort_is_the_joined_one()
    # A queryset update (no save, no signal) is followed too.
    first_location = TableEntry.objects.order_by("location__name").first().location
    Location.objects.filter(pk=first_location.pk).update(name="Zzz " + first_location.name)
    first_bp = TableEntry.objects.order_by("bp__order", "bp__key").first().bp
    bp = BenchmarkProblem.objects.get(pk=first_bp.pk)
    bp.order = 1000
    bp.save()
    assert TableEntry.objects.filter(bp_order_copy=1000).count() == (
        TableEntry.objects.filter(bp=first_bp).count()
    )
    _assert_every_catalog_sort_is_the_joined_one()
    # A key that ties the order is the tie-breaker of the BP sort.
    BenchmarkProblem.objects.update(order=7)
    _assert_every_catalog_sort_is_the_joined_one()


def test_a_new_dataset_and_a_row_moved_to_it_sort_by_its_key():
    many_scored(12)
    old = Dataset.objects.get(key="Bovisa_2008-10-04")
    new = Dataset.objects.create(
        key="Aardvark_2010-01-01",
        location=old.location,
        environment=old.environment,
        pose_sources=old.pose_sources,
    )
    laser = BenchmarkProblem.objects.get(key="laser")
    BPInstance.objects.create(bp=laser, dataset=new)
    made = scored_bs(bp="laser", dataset=new.key, title="aardvark")
    assert _ids("dataset")[0] == made.pk
    moved = TableEntry.objects.exclude(pk=made.pk).order_by("-dataset__key").first()
    TableEntry.objects.filter(pk=moved.pk).update(dataset=new)
    assert sorted(_ids("dataset")[:2]) == sorted([made.pk, moved.pk])
    _assert_every_catalog_sort_is_the_joined_one()


def _plan_of_page(**view: object) -> str:
    """The plan of the page query the table sends for `view`, sequential scans priced out (at
    a test's few rows any plan is cheap: this asks which indexes can serve it at all)."""
    with CaptureQueriesContext(connection) as queries:
        score_table(user=None, **view)
    page = next(q["sql"] for q in queries.captured_queries if "LIMIT" in q["sql"])
    with connection.cursor() as cursor:
        cursor.execute("SET LOCAL enable_seqscan = off")
        cursor.execute("SET LOCAL enable_sort = off")
        cursor.execute("EXPLAIN " + page)
        return "\n".join(row[0] for row in cursor.fetchall())


@pytest.mark.parametrize("sort", ["bp", "-bp", "dataset", "-dataset", "location", "-location"])
def test_a_page_sorted_by_the_catalog_is_an_index_walk(sort):
    # The index must be the ordering's very expression (NULLS LAST, ties by id) to serve it.
    many_scored(20)
    plan = _plan_of_page(sort=sort)
    direction = "desc" if sort.startswith("-") else "asc"
    assert f"table_sort_{sort.lstrip('-')}_{direction}" in plan, plan


def test_the_text_filter_finds_its_rows_through_the_trigram_indexes():
    # The indexes must be the filter's very expressions (Django's icontains: UPPER(col::text)).
    many_scored(20)
    matching = _filtered(TableEntry.objects.all(), {"text": "bulk bs 0001"}).values("pk")
    sql, params = matching.query.sql_with_params()
    with connection.cursor() as cursor:
        cursor.execute("SET LOCAL enable_seqscan = off")
        cursor.execute("EXPLAIN " + sql, params)
        plan = "\n".join(row[0] for row in cursor.fetchall())
    assert "table_title_trgm" in plan and "table_authors_trgm" in plan, plan
