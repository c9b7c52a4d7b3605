"""The score table's page (`?format=csv|json|latex` hands over to the exports)."""

from __future__ import annotations

import hashlib
from dataclasses import replace

from django.core.cache import cache
from django.http import HttpRequest, HttpResponse
from django.shortcuts import render
from django.template.loader import render_to_string
from django.urls import reverse
from django.utils.safestring import mark_safe
from django.views.decorators.http import require_safe

from catalog.models import POSE_SOURCE_NAMES
from portal.ratelimits import rate_limit_hit, too_many_requests
from portal.shared_pages import gets_the_shared_page
from scoring.score_table import (
    ATE_SOURCES,
    EXPORT_MAX_ROWS,
    GROUP_FIELDS,
    HEADLINE_SOURCE_LABEL,
    ScoreTable,
    TableParamError,
    TableParams,
    score_table,
    table_choices,
    table_params_from_query,
    table_sensor_options,
)
from scoring.score_table.caching import TABLE_CACHE_S, public_cache_key
from scoring.score_table.visibility import table_user_sees_public_rows_only
from scoring.table import table_version
from scoring.views.cells import Links, best_cells, group_views, headers, row_view
from scoring.views.exports import export_response
from scoring.views.rows_html import rows_html


def bad_params_response(request: HttpRequest, error: TableParamError) -> HttpResponse:
    return render(
        request,
        "scoring/bad_params.html",
        {"error": error, "table_url": reverse("scoring:table")},
        status=400,
    )


# How long one render of a whole page may hold the right to render it: past this (a render
# that crashed, a process killed mid-way) the next request renders it. Renders take 10–300 ms.
PAGE_RENDER_LOCK_S = 10


@require_safe
def score_table_view(request: HttpRequest) -> HttpResponse:
    """The score table; its state is the query string (see table_params_from_query), and
    `format=csv|json|latex` exports the whole view (up to EXPORT_MAX_ROWS rows)."""
    page_key = _whole_page_key(request)
    if page_key is None:
        return _score_table_response(request)
    version = table_version()
    cached = cache.get(page_key)
    if cached is not None and cached[0] == version:
        return HttpResponse(cached[1])
    # Stale or missing. Every scored BS changes the version, which makes every view stale at
    # once: one request renders each view, and the others arriving meanwhile get the
    # previous version (at most one render old) rather than each rendering it too, or
    # waiting. With no previous version to give, a request renders it itself.
    lock = page_render_lock_key(page_key)
    rendering = cache.add(lock, 1, PAGE_RENDER_LOCK_S)
    if not rendering and cached is not None:
        return HttpResponse(cached[1])
    try:
        response = _score_table_response(request)
        if response.status_code == 200 and not response.has_header("Content-Disposition"):
            cache.set(page_key, (version, response.content), TABLE_CACHE_S)
    finally:
        if rendering:
            cache.delete(lock)
    return response


def _whole_page_key(request: HttpRequest) -> str | None:
    """The cache key of the whole page for an anonymous visitor who brings no session and no
    message (whose page is then the same for all: the same URL), or None. It holds the page
    with the table version it shows. Rendering the page around the cached table was most of
    a cached page's CPU time; served from here it costs one read of the table's version. A
    page is kept only once its URL was valid, so the catalog's choices need not be read to
    serve it."""
    if not gets_the_shared_page(request):
        return None
    return whole_page_key(request.get_full_path())


def whole_page_key(full_path: str) -> str:
    """The cache key of the anonymous page at `full_path` (path and query string)."""
    return f"score-table:public:page:{hashlib.sha256(full_path.encode()).hexdigest()}"


def page_render_lock_key(page_key: str) -> str:
    """The key a request holds while it renders the page of `page_key` afresh."""
    return f"{page_key}:render"


def _score_table_response(request: HttpRequest) -> HttpResponse:
    choices = table_choices()
    try:
        params = table_params_from_query(request.GET, choices=choices)
    except TableParamError as error:
        return bad_params_response(request, error)
    # A signed-in user who sees only the public rows (no hidden BS of their own, not a
    # reviewer) gets the public table: the same rows, so the same HTML, from the same cache;
    # only the page around it is theirs. Anyone else's table is made afresh, with no cache.
    public = table_user_sees_public_rows_only(request.user)
    # One read of the table's version for the page's every cache key (scoring.table).
    version = table_version() if public else None
    viewer = None if public else request.user
    common = {
        "version": version,
        "user": viewer,
        "group_by": list(params.group_by),
        "sort": params.sort,
        "filters": dict(params.filters),
        "source": params.source,
    }
    if params.format:
        # Up to EXPORT_MAX_ROWS rows each, cached or not (another view is another export).
        wait = rate_limit_hit(request=request, scope="export")
        if wait:
            return too_many_requests(request, scope="export", wait_s=wait)
        return export_response(request, params, common)
    # Rendering the rows is most of the page's time, and every visitor who sees the public
    # rows gets the same table: it is kept in the (shared) cache under the view and the
    # table's version. A table with hidden rows (the owner's own, a reviewer's every one) is
    # rendered afresh: no role change or hidden row can leak through a cached copy.
    if not public:
        table_html = _table_html(params, common)
    else:
        key = public_cache_key("table", params, version=version)
        table_html = cache.get(key)
        if table_html is None:
            table_html = _table_html(params, common)
            cache.set(key, table_html, TABLE_CACHE_S)
    context = {
        "table_html": mark_safe(table_html),  # our own template's output, escaped there
        "params": params,
        "choices": choices,
        "group_fields": [(key, level.label) for key, level in GROUP_FIELDS.items()],
        "group_first": params.group_by[0] if params.group_by else "",
        "group_second": params.group_by[1] if len(params.group_by) > 1 else "",
        "sensor_options": table_sensor_options(user=viewer, version=version),
        "source_choices": [("", f"{HEADLINE_SOURCE_LABEL} (each dataset's own)")]
        + [(source, POSE_SOURCE_NAMES[source]) for source in ATE_SOURCES],
        "page_sizes": (25, 50, 100, 200, 500),
    }
    return render(request, "scoring/table.html", context)


def _table_html(params: TableParams, common: dict) -> str:
    table = score_table(**common, page=params.page, page_size=params.page_size)
    if table.page != params.page:  # past the last page: the links say which page it is
        params = replace(params, page=table.page)
    links = Links()
    flat_rows = (
        [row_view(row, table.overall.best, source=table.source, links=links) for row in table.rows]
        if not table.group_by
        else []
    )
    # Inside a group every row has the group's value: its column is left out.
    grouped = set(table.group_by)
    columns = table.columns
    context = {
        "table": table,
        "params": params,
        "grouped": grouped,
        "headers": [h for h in headers(params, table.rows) if h.column.key not in grouped],
        "figure_columns": table.figure_columns,
        # The best-of-group row spans the columns before and after the figures.
        "leading_columns": len(
            [c for c in columns[: columns.index(table.figure_columns[0])] if c.key not in grouped]
        ),
        "trailing_columns": len(columns) - columns.index(table.figure_columns[-1]) - 1,
        "flat_rows": flat_rows,
        "groups": group_views(table, params),
        "overall_bests": best_cells(table.overall, table.source),
        "export_links": [
            (label, "?" + params.query(format=export, page=1))
            for export, label in (("csv", "CSV"), ("json", "JSON"), ("latex", "LaTeX"))
        ],
        "previous_url": "?" + params.query(page=table.page - 1) if table.has_previous else "",
        "next_url": "?" + params.query(page=table.page + 1) if table.has_next else "",
        "export_max": EXPORT_MAX_ROWS,
    }
    _write_rows(context, table)
    return render_to_string("scoring/_table.html", context)  # no request: the same for all


def _write_rows(context: dict, table: ScoreTable) -> None:
    """Each group's rows (or the flat view's) as HTML, in Python: the template around them
    places them (a Django template loop over fifty rows of vectors cost ~55 ms a page)."""

    def write(rows, bests, count, compare_url):
        return rows_html(
            rows=rows,
            bests=bests,
            count=count,
            compare_url=compare_url,
            headers=context["headers"],
            grouped=context["grouped"],
            leading_columns=context["leading_columns"],
            trailing_columns=context["trailing_columns"],
        )

    if not table.group_by:
        context["flat_rows_html"] = write(
            context["flat_rows"], context["overall_bests"], table.total, ""
        )
        return
    for view in context["groups"]:
        for child in view.children:
            child.rows_html = write(child.rows, child.bests, child.group.count, child.compare_url)
        if not view.children:
            view.rows_html = write(view.rows, view.bests, view.group.count, view.compare_url)
