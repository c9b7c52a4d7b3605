"""The anonymous score table and its exports come from the cache, and any change of its rows
shows at once: every write of scoring/table.py changes the table's version, so a cached table
never outlives the rows it shows; a signed-in user who sees only the public rows gets the
public table, and the tables of those who see hidden rows (their own, a reviewer's) and
signed-in users' exports are never cached."""

from __future__ import annotations

import pytest
from django.core.cache import cache
from django.db import connection
from django.test.utils import CaptureQueriesContext

from scoring.models import TableEntry
from scoring.table import table_entry_mark_rescoring, table_entry_publish, table_entry_refresh
from scoring.views.table import page_render_lock_key, whole_page_key
from submissions.models import Status
from tests.factories import ReviewerFactory, UserFactory
from tests.scoring.factories_table import scored_bs

pytestmark = pytest.mark.django_db

TABLE = "/table/"


def _page(client, path: str = TABLE) -> str:
    response = client.get(path)
    assert response.status_code == 200
    return response.content.decode()


def _rename_behind_the_tables_back(entry: TableEntry, title: str) -> None:
    # A write that does not go through scoring/table.py (and so leaves the version alone):
    # what the page shows afterwards tells a cached table from a fresh one.
    TableEntry.objects.filter(pk=entry.pk).update(title=title)


def test_an_anonymous_table_is_served_from_the_cache(client):
    entry = scored_bs(title="first title")
    assert "first title" in _page(client)
    _rename_behind_the_tables_back(entry, "second title")
    page = _page(client)
    assert "first title" in page and "second title" not in page
    # Another view is another table.
    assert "second title" in _page(client, TABLE + "?sort=-ate_mean")


def test_marking_a_rescoring_shows_at_once(client):
    entry = scored_bs(title="settled")
    assert "re-scoring…</span>" not in _page(client)
    _rename_behind_the_tables_back(entry, "renamed")
    table_entry_mark_rescoring(submission_ids=[entry.submission_id], running=True)
    page = _page(client)
    assert "re-scoring…</span>" in page and "renamed" in page


def test_hiding_and_publishing_show_at_once(client):
    entry = scored_bs(title="soon hidden")
    assert "soon hidden" in _page(client)
    submission = entry.submission
    submission.published = False
    submission.save(update_fields=["published"])
    table_entry_publish(submission=submission)
    assert "soon hidden" not in _page(client)
    submission.published = True
    submission.save(update_fields=["published"])
    table_entry_publish(submission=submission)
    assert "soon hidden" in _page(client)


def test_a_new_row_and_a_removed_row_show_at_once(client):
    kept = scored_bs(title="kept row")
    assert "kept row" in _page(client)
    gone = scored_bs(title="new row")
    assert "new row" in _page(client)
    gone.submission.status, gone.submission.published = Status.FAILED, False
    gone.submission.save(update_fields=["status", "published"])
    table_entry_refresh(submission=gone.submission)  # no longer scored: its row goes
    page = _page(client)
    assert "new row" not in page and "kept row" in page
    assert TableEntry.objects.filter(pk=kept.pk).exists()


def test_signed_in_users_who_see_hidden_rows_never_get_a_cached_table(client):
    hidden = scored_bs(title="hidden one", published=False)
    scored_bs(title="public one")
    anonymous = _page(client)
    assert "public one" in anonymous and "hidden one" not in anonymous
    client.force_login(hidden.submission.owner)
    assert "hidden one" in _page(client)  # the owner's own hidden BS, after the public copy
    _rename_behind_the_tables_back(hidden, "hidden, renamed")
    assert "hidden, renamed" in _page(client)
    client.force_login(ReviewerFactory())
    assert "hidden, renamed" in _page(client)
    client.logout()
    page = _page(client)
    assert "public one" in page and "hidden, renamed" not in page and "hidden one" not in page


def test_a_signed_in_user_with_no_hidden_bs_gets_the_public_table_from_the_cache(client):
    hidden = scored_bs(title="secret row", published=False)
    public = scored_bs(title="first title")
    assert "first title" in _page(client)  # kept for the anonymous visitors
    _rename_behind_the_tables_back(public, "second title")
    someone = UserFactory()  # signed in, with no hidden BS
    client.force_login(someone)
    page = _page(client)
    assert "first title" in page and "secret row" not in page  # the public table, kept
    assert someone.username in page  # the page around it is theirs
    # The owner of a hidden BS, and a reviewer, see it: their table is made afresh.
    client.force_login(hidden.submission.owner)
    page = _page(client)
    assert "secret row" in page and "second title" in page
    client.force_login(ReviewerFactory())
    page = _page(client)
    assert "secret row" in page and "second title" in page
    # Once the hidden BS is published its owner sees only public rows: the public table.
    hidden.submission.published = True
    hidden.submission.save(update_fields=["published"])
    table_entry_publish(submission=hidden.submission)
    client.force_login(hidden.submission.owner)
    assert "secret row" in _page(client)


# --------------------------------------------------------------------------------------------
# Exports


def _export(client, query: str = "?format=csv") -> tuple[str, list[str]]:
    """The export's text and the SQL it cost."""
    with CaptureQueriesContext(connection) as queries:
        response = client.get(TABLE + query)
        text = response.getvalue().decode()  # a streamed export reads its rows as it is sent
    assert response.status_code == 200
    return text, [q["sql"] for q in queries.captured_queries]


def _reads_rows(sql: list[str]) -> bool:
    """Whether the SQL read the table's rows (the version's MAX(updated_at) reads none)."""
    return any('FROM "scoring_tableentry"' in q and "MAX(updated_at)" not in q for q in sql)


def test_an_anonymous_export_is_served_from_the_cache_until_a_bs_changes(client, page_rates_lifted):
    entry = scored_bs(title="first title")
    text, sql = _export(client)
    assert "first title" in text and _reads_rows(sql)
    _rename_behind_the_tables_back(entry, "second title")
    again, sql_again = _export(client)
    assert again == text  # the cached file
    assert not _reads_rows(sql_again) and len(sql_again) < len(sql)
    # Paging does not change an export; another format or view is another export.
    assert _export(client, "?format=csv&page=2&size=25")[0] == text
    assert "second title" in _export(client, "?format=json")[0]
    assert "second title" in _export(client, "?format=csv&sort=-ate_mean")[0]
    # The BS changes (its row is written anew): the next export is fresh.
    table_entry_refresh(submission=entry.submission)
    fresh, sql_fresh = _export(client)
    assert "first title" in fresh and _reads_rows(sql_fresh)  # the row rewritten from its BS
    _rename_behind_the_tables_back(entry, "third title")
    table_entry_publish(submission=entry.submission)
    assert "third title" in _export(client)[0]


def test_signed_in_users_never_get_a_cached_export(client, page_rates_lifted):
    hidden = scored_bs(title="hidden one", published=False)
    scored_bs(title="public one")
    anonymous, _ = _export(client)
    assert "public one" in anonymous and "hidden one" not in anonymous
    client.force_login(hidden.submission.owner)
    own, sql = _export(client)
    assert "hidden one" in own and _reads_rows(sql)
    _rename_behind_the_tables_back(hidden, "hidden, renamed")
    assert "hidden, renamed" in _export(client)[0]
    client.logout()
    assert _export(client)[0] == anonymous


def test_the_api_table_is_cached_for_anonymous_callers_like_the_page(client):
    entry = scored_bs(title="first title")
    first = client.get("/api/v1/table/").json()
    assert [row["title"] for row in first["rows"]] == ["first title"]
    _rename_behind_the_tables_back(entry, "second title")
    assert client.get("/api/v1/table/").json() == first  # the cached answer
    # A signed-in caller's answer is made afresh; a change of the row shows at once.
    client.force_login(ReviewerFactory())
    assert client.get("/api/v1/table/").json()["rows"][0]["title"] == "second title"
    client.logout()
    table_entry_publish(submission=entry.submission)
    assert client.get("/api/v1/table/").json()["rows"][0]["title"] == "second title"


def test_an_anonymous_visitor_without_a_session_gets_the_whole_page_from_the_cache(client):
    entry = scored_bs(title="first title")
    first = client.get(TABLE + "?sort=-ate_mean")
    assert first.status_code == 200 and first.templates  # rendered
    with CaptureQueriesContext(connection) as queries:
        again = client.get(TABLE + "?sort=-ate_mean")
    assert again.content == first.content and not again.templates  # served whole
    assert len(queries.captured_queries) == 1  # the table's version, nothing else
    # A visitor who brings a session (messages, a half-done log-in) gets the page rendered.
    client.cookies["sessionid"] = "any"
    assert client.get(TABLE + "?sort=-ate_mean").templates
    del client.cookies["sessionid"]
    # A change of the table shows at once; an export is never kept as a page.
    _rename_behind_the_tables_back(entry, "second title")
    table_entry_publish(submission=entry.submission)
    assert "second title" in client.get(TABLE + "?sort=-ate_mean").content.decode()
    export = client.get(TABLE + "?format=csv")
    assert export["Content-Disposition"] and client.get(TABLE + "?format=csv").templates == []


def test_while_one_request_renders_a_changed_page_the_others_get_the_previous_one(client):
    # A scored BS makes every view stale at once: the request that takes a view's render
    # lock renders it, and those arriving meanwhile get the page before the change, instead
    # of all rendering the same page together.
    path = TABLE + "?sort=-ate_mean"
    entry = scored_bs(title="first title")
    first = client.get(path)
    _rename_behind_the_tables_back(entry, "second title")
    table_entry_publish(submission=entry.submission)  # a new version of the table
    lock = page_render_lock_key(whole_page_key(path))
    assert cache.add(lock, 1, 10)  # another request is rendering this page now
    during = client.get(path)
    assert during.content == first.content and not during.templates
    # A page nobody has kept yet is rendered, whoever holds its lock.
    other = TABLE + "?sort=ate_mean"
    assert cache.add(page_render_lock_key(whole_page_key(other)), 1, 10)
    assert "second title" in _page(client, other)
    cache.delete(lock)  # that render is done (it would have kept the new page)
    after = client.get(path)
    assert after.templates and "second title" in after.content.decode()
    assert cache.add(lock, 1, 10)  # the lock was let go after the render
    assert client.get(path).content == after.content  # the new page, kept
