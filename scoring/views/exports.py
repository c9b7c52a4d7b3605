"""The score table's exports: the whole view as CSV, JSON or LaTeX, streamed.

An export is written as it is sent (`StreamingHttpResponse`): its rows come from a server-side
cursor a chunk at a time (`scoring.score_table.score_table_export`), so its memory does not
grow with the view (docs/reliability.md, "Page rates and cached exports", for the figures).
Its bounds are those of every export: EXPORT_MAX_ROWS rows and the `export` page rate.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import replace

from django.core.cache import cache
from django.http import HttpRequest, HttpResponse, QueryDict, StreamingHttpResponse
from django.utils.encoding import iri_to_uri

from portal.links import absolute_url
from scoring.score_table import DEFAULT_PAGE_SIZE, TableParams
from scoring.score_table.caching import TABLE_CACHE_S, public_cache_key
from scoring.score_table.exports import (
    table_csv_chunks,
    table_json_chunks,
    table_latex_chunks,
)
from scoring.score_table.queries import score_table_export

EXPORTS = {
    "csv": ("text/csv; charset=utf-8", "csv", table_csv_chunks),
    "json": ("application/json; charset=utf-8", "json", table_json_chunks),
    "latex": ("application/x-tex; charset=utf-8", "tex", table_latex_chunks),
}
# An anonymous export is kept in the cache when its whole text is at most this long (a copy
# of it is gathered while it streams: the memory an export may take beyond its chunk). A
# longer one (about 3,000 rows of JSON) is streamed afresh each time, within the export rate.
EXPORT_CACHE_MAX_CHARS = 4 * 2**20


def export_response(request: HttpRequest, params: TableParams, common: dict) -> HttpResponse:
    """The whole view as a file, streamed. Anonymous visitors' exports are cached as their
    table is (the key holds the table's version, so a cached export is never stale), when not
    longer than EXPORT_CACHE_MAX_CHARS; a signed-in user's is made afresh."""
    content_type, extension, chunks_of = EXPORTS[params.format]

    def chunks() -> Iterator[str]:
        export = score_table_export(**common)
        if params.format == "latex":
            return chunks_of(export, url=_view_url(request))
        return chunks_of(export)

    if request.user.is_authenticated:
        response = StreamingHttpResponse(_encoded(chunks()), content_type=content_type)
    else:
        # Paging does not change an export: one entry whatever page the link came from.
        key = public_cache_key(
            "export",
            replace(params, page=1, page_size=DEFAULT_PAGE_SIZE),
            version=common["version"],
        )
        text = cache.get(key)
        if text is not None:
            response = HttpResponse(text, content_type=content_type)
        else:
            response = StreamingHttpResponse(
                _encoded(_caching(chunks(), key)), content_type=content_type
            )
    response["Content-Disposition"] = f'attachment; filename="rawseeds-score-table.{extension}"'
    response["X-Content-Type-Options"] = "nosniff"
    return response


def _encoded(chunks: Iterator[str]) -> Iterator[bytes]:
    for chunk in chunks:
        yield chunk.encode()


def _caching(chunks: Iterator[str], key: str) -> Iterator[str]:
    """The chunks, passed on as they come; their whole text put in the cache at the end when
    it is at most EXPORT_CACHE_MAX_CHARS long (a longer copy is dropped as soon as it is)."""
    kept: list[str] | None = []
    length = 0
    for chunk in chunks:
        if kept is not None:
            length += len(chunk)
            if length <= EXPORT_CACHE_MAX_CHARS:
                kept.append(chunk)
            else:
                kept = None
        yield chunk
    if kept is not None:
        cache.set(key, "".join(kept), TABLE_CACHE_S)


def _view_url(request: HttpRequest) -> str:
    """The page of the view an export was made from: its query without `format` and `page`."""
    query: QueryDict = request.GET.copy()
    for name in ("format", "page"):
        query.pop(name, None)
    encoded = query.urlencode()
    # ASCII (a path's non-ASCII characters %-encoded): the export's header is plain pdflatex.
    return iri_to_uri(absolute_url(request, request.path + (f"?{encoded}" if encoded else "")))
