"""What keeps the score table fast at 100,000 rows (issue #15, goal 4) keeps it right: a page
in the back half read from the end in the reversed ordering, the view's summary (groups,
counts, bests) shared by its pages and sorts in the cache, one per visibility, and the table's
version from MAX(updated_at) and a deletion count instead of COUNT(*)."""

from __future__ import annotations

import pytest
from django.db import connection
from django.test.utils import CaptureQueriesContext
from django.utils import timezone

from scoring.models import TableEntry
from scoring.score_table import score_table
from scoring.table import table_entry_mark_rescoring, table_entry_publish, table_version
from submissions.models import Submission
from submissions.services import submission_hide
from tests.factories import ReviewerFactory, UserFactory
from tests.scoring.factories_table import many_scored, scored_bs

pytestmark = pytest.mark.django_db

TABLE = "/table/"


def _ids(**view: object) -> list[int]:
    table = score_table(user=None, **view)
    return [row.submission_id for row in table.rows]


@pytest.mark.parametrize("group_by", [(), ("dataset", "bp")])
@pytest.mark.parametrize(
    "sort", ["ate_mean", "-rpe_translation", "sle_mean", "-me_mean", "-submitted_at", "title"]
)
def test_every_page_is_the_slice_of_the_whole_view_also_read_from_the_end(group_by, sort):
    # 61 rows, 7 a page: pages 5 to 9 are in the back half (read reversed, turned round),
    # the last one short; missing figures (RPE, ME, SLE) must stay last in both directions.
    many_scored(61)
    whole = _ids(group_by=group_by, sort=sort, page_size=500)
    assert len(whole) == 61
    paged = [
        submission_id
        for page in range(1, 10)
        for submission_id in _ids(group_by=group_by, sort=sort, page=page, page_size=7)
    ]
    assert paged == whole


def _aggregates(sql: list[str]) -> int:
    """The view's summary read: its minima, of its rows or of the table's summary's cells."""
    return sum(
        1 for q in sql if 'MIN("scoring_tableentry"' in q or 'MIN("scoring_tablesummary"' in q
    )


def _get(client, query: str = "") -> list[str]:
    with CaptureQueriesContext(connection) as queries:
        response = client.get(TABLE + query)
    assert response.status_code == 200
    return [q["sql"] for q in queries.captured_queries]


def test_the_pages_and_sorts_of_a_view_share_its_summary_until_a_row_changes(client):
    entries = many_scored(30)
    assert _aggregates(_get(client)) == 1
    # Another sort and page: rows read afresh, the counts and bests from the cache.
    assert _aggregates(_get(client, "?sort=-ate_mean&page=2&size=10")) == 0
    # Another grouping or filter is another summary.
    assert _aggregates(_get(client, "?group=dataset")) == 1
    entry = entries[0]
    TableEntry.objects.filter(pk=entry.pk).update(published=False)
    table_entry_publish(submission=entry.submission)  # stamps the row: a new version
    assert _aggregates(_get(client, "?sort=title")) == 1


def test_a_summary_is_never_shared_across_visibilities():
    owner = UserFactory()
    scored_bs(title="public one")
    scored_bs(title="hidden one", owner=owner, published=False)
    # The public, the owner of the hidden one, a reviewer, a user with no hidden row, again
    # the public: each after the others' summaries are in the cache.
    viewers = (None, owner, ReviewerFactory(), UserFactory(), None)
    counts = [score_table(user=who).overall.count for who in viewers]
    assert counts == [1, 2, 2, 1, 1]


def test_a_bs_deleted_with_its_row_changes_the_table_version(client):
    first = scored_bs(title="first, deleted")
    scored_bs(title="second, kept")  # the newest updated_at: MAX does not move
    before = table_version()
    assert "first, deleted" in client.get(TABLE).content.decode()
    first.submission.delete()  # the row goes by the cascade
    assert not TableEntry.objects.filter(pk=first.pk).exists()
    assert table_version() != before
    assert "first, deleted" not in client.get(TABLE).content.decode()


def test_a_hidden_bs_scored_or_rescored_leaves_the_public_version_alone():
    scored_bs(title="public")
    hidden = scored_bs(title="hidden, being scored", published=False)
    before = table_version()

    # A new BS is hidden until its owner publishes it: its writes change no public view.
    scored_bs(title="another new one", published=False)
    table_entry_mark_rescoring(submission_ids=[hidden.submission_id], running=True)
    TableEntry.objects.filter(pk=hidden.pk).update(ate_mean=9.0, updated_at=timezone.now())

    assert table_version() == before


def test_every_change_of_the_public_table_changes_its_version(client):
    public = scored_bs(title="public one")
    other = scored_bs(title="public two")
    owner = public.submission.owner
    seen = {table_version()}

    def changed() -> bool:
        version = table_version()
        new = version not in seen
        seen.add(version)
        return new

    table_entry_mark_rescoring(submission_ids=[other.submission_id], running=True)
    assert changed()  # a published row marked re-scoring
    TableEntry.objects.filter(pk=other.pk).update(ate_mean=2.5, updated_at=timezone.now())
    assert changed()  # a published row re-scored
    # Hidden: the newest stamp is no longer a published row's; only the count says so.
    submission_hide(submission=public.submission, user=owner)
    assert changed()
    assert "public one" not in client.get(TABLE).content.decode()
    # Published again (as submission_publish does, which would also ask for real scores).
    Submission.objects.filter(pk=public.submission_id).update(published=True)
    public.submission.refresh_from_db()
    table_entry_publish(submission=public.submission)
    assert changed()
    assert "public one" in client.get(TABLE).content.decode()


def test_a_rolled_back_deletion_leaves_the_version_alone():
    from django.db import transaction

    entry = scored_bs(title="stays")
    before = table_version()
    with pytest.raises(RuntimeError), transaction.atomic():
        entry.submission.delete()
        raise RuntimeError("rolled back")
    assert table_version() == before


def test_the_text_filter_has_trigram_indexes_on_postgresql():
    if connection.vendor != "postgresql":
        pytest.skip("trigram indexes are PostgreSQL's")
    with connection.cursor() as cursor:
        cursor.execute(
            "SELECT indexname, indexdef FROM pg_indexes WHERE tablename = 'scoring_tableentry' "
            "AND indexname LIKE '%%trgm'"
        )
        found = dict(cursor.fetchall())
    assert set(found) == {"table_title_trgm", "table_authors_trgm"}
    with connection.cursor() as cursor:
        cursor.execute(
            "SELECT indexdef FROM pg_indexes WHERE indexname = 'table_pub_me_abs_mean_desc'"
        )
        (sort_index,) = cursor.fetchone()
    # The page of `sort=-me_mean` (|ME| descending, missing last, ties by id) of the public.
    assert "me_abs_mean DESC NULLS LAST, submission_id" in sort_index
    assert sort_index.endswith("WHERE published")
    assert all("gin_trgm_ops" in definition for definition in found.values())
    # The index's expression is the filter's, as Django writes it (else the planner cannot
    # use it; benchmarks/portal.py shows the plan at 100,000 rows).
    assert "upper((title)::text) gin_trgm_ops" in found["table_title_trgm"]
    filtered = str(score_table_filter_sql("variant 01"))
    assert 'UPPER("scoring_tableentry"."title"::text) LIKE UPPER(' in filtered


def score_table_filter_sql(text: str) -> str:
    from scoring.score_table.queries import _filtered

    return str(_filtered(TableEntry.objects.all(), {"text": text}).query)
