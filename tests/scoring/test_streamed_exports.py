"""The exports stream: the body written chunk by chunk from a server-side cursor is the file
the whole view makes at once, and its memory does not grow with the rows."""

from __future__ import annotations

import json
import tracemalloc

import pytest

from scoring.score_table import EXPORT_MAX_ROWS, score_table, table_csv, table_json, table_latex
from scoring.score_table.queries import EXPORT_CHUNK_ROWS
from tests.factories import ReviewerFactory
from tests.scoring.factories_table import many_scored, scored_bs

pytestmark = pytest.mark.django_db

TABLE = "/table/"
WHOLE = {"csv": table_csv, "json": table_json, "latex": table_latex}


def _streamed(client, query: dict) -> bytes:
    response = client.get(TABLE, query)
    assert response.status_code == 200 and response.streaming
    return b"".join(response.streaming_content)


@pytest.mark.parametrize("group_by", [[], ["dataset"], ["dataset", "bp"]])
@pytest.mark.parametrize("export", ["csv", "json", "latex"])
def test_the_streamed_export_is_the_whole_views_file_byte_for_byte(client, group_by, export):
    # More rows than a chunk, so that the body is several chunks joined; odd titles too.
    many_scored(EXPORT_CHUNK_ROWS + 37)
    scored_bs(title='=cmd\r"quoted", naïve & 50% {braces}', ate_mean=0.01, sle_mean=None)
    reviewer = ReviewerFactory()
    client.force_login(reviewer)
    body = _streamed(client, {"format": export, "group": group_by, "sort": "-rpe_translation"})
    table = score_table(
        user=reviewer, group_by=group_by, sort="-rpe_translation", page_size=EXPORT_MAX_ROWS
    )
    whole = WHOLE[export](table)
    text = body.decode()
    if export == "latex":  # the page it came from is the request's: the rest is the table's
        assert "\n% View: " in text
        text = "\n".join(line for line in text.split("\n") if not line.startswith("% View: "))
    assert text == whole
    if export == "json":  # one json.dumps of the whole document, its separators and all
        document = json.loads(body)
        assert json.dumps(document, ensure_ascii=False).encode() == body
        assert document["exported"] == document["total"] == EXPORT_CHUNK_ROWS + 38
        assert len(document["rows"]) == EXPORT_CHUNK_ROWS + 38


def _peak_mib(client, export: str) -> float:
    tracemalloc.start()
    try:
        response = client.get(TABLE, {"format": export})
        size = sum(len(chunk) for chunk in response.streaming_content)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert size > 0
    return peak / 2**20


@pytest.mark.parametrize("export", ["csv", "json"])
def test_an_export_takes_the_same_memory_for_1000_or_8000_rows(client, export):
    client.force_login(ReviewerFactory())  # a signed-in user's export: never cached
    many_scored(1000)
    small = _peak_mib(client, export)
    many_scored(7000)
    large = _peak_mib(client, export)
    # Eight times the rows (a body eight times longer: several MiB) within a chunk's worth
    # of the smaller peak: what grows is only the number of chunks sent.
    assert large < small * 1.3 + 1.0, (small, large)
