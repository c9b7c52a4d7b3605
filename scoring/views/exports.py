"""The score table's exports: the whole view as CSV, JSON or LaTeX."""

from __future__ import annotations

from dataclasses import replace

from django.core.cache import cache
from django.http import HttpRequest, HttpResponse, QueryDict
from django.utils.encoding import iri_to_uri

from portal.links import absolute_url
from scoring.score_table import (
    DEFAULT_PAGE_SIZE,
    EXPORT_MAX_ROWS,
    TableParams,
    score_table,
    table_csv,
    table_json,
    table_latex,
)
from scoring.score_table.caching import TABLE_CACHE_S, public_cache_key

EXPORTS = {
    "csv": ("text/csv; charset=utf-8", "csv", table_csv),
    "json": ("application/json; charset=utf-8", "json", table_json),
    "latex": ("application/x-tex; charset=utf-8", "tex", table_latex),
}


def export_response(request: HttpRequest, params: TableParams, common: dict) -> HttpResponse:
    """The whole view as a file. Anonymous visitors' exports are cached as their table is
    (the key holds the table's version, so a cached export is never stale); a signed-in
    user's is made afresh."""
    content_type, extension, render_export = EXPORTS[params.format]

    def body() -> str:
        table = score_table(**common, page=1, page_size=EXPORT_MAX_ROWS)
        if params.format == "latex":
            return render_export(table, url=_view_url(request))
        return render_export(table)

    if request.user.is_authenticated:
        text = body()
    else:
        # Paging does not change an export: one entry whatever page the link came from.
        key = public_cache_key(
            "export",
            replace(params, page=1, page_size=DEFAULT_PAGE_SIZE),
            version=common["version"],
        )
        text = cache.get(key)
        if text is None:
            text = body()
            cache.set(key, text, TABLE_CACHE_S)
    response = HttpResponse(text, content_type=content_type)
    response["Content-Disposition"] = f'attachment; filename="rawseeds-score-table.{extension}"'
    response["X-Content-Type-Options"] = "nosniff"
    return response


def _view_url(request: HttpRequest) -> str:
    """The page of the view an export was made from: its query without `format` and `page`."""
    query: QueryDict = request.GET.copy()
    for name in ("format", "page"):
        query.pop(name, None)
    encoded = query.urlencode()
    # ASCII (a path's non-ASCII characters %-encoded): the export's header is plain pdflatex.
    return iri_to_uri(absolute_url(request, request.path + (f"?{encoded}" if encoded else "")))
