"""The rows of one score-table group as HTML, written in Python rather than a template.

The table page's rows are most of its rendering: fifty rows of a dozen cells, each figure with
its D4.1 vector, were ~55 ms of Django template work a page at 100,000 BSs (issue #15, goal 4:
every view within 100 ms), where the SQL took 5–30 ms. The same markup built with
`format_html`-style escaping costs a few milliseconds. What a cell shows is still decided in
`scoring.views.cells` (Cell, RowView, Header, BestCell); this module only writes it out.
Every value is escaped as `{{ }}` in a template escapes it (`_e`).
"""

from __future__ import annotations

import html
from collections.abc import Iterable, Sequence

from django.utils.safestring import SafeString, mark_safe
from django.utils.timezone import template_localtime

from scoring.views.cells import BestCell, Cell, Header, RowView

_HIDDEN_BADGE = (
    ' <span class="badge hidden" title="not published: you see it as its author, a reviewer'
    ' or a curator">hidden</span>'
)
_RESCORING_BADGE = (
    ' <span class="badge rescoring" title="a re-scoring against new ground truth is running:'
    ' these figures are the previous ones">re-scoring…</span>'
)
_INADMISSIBLE_BADGE = (
    '<span class="badge inadmissible" title="a measure mandatory for its BP (D4.1: ATE and REC'
    ' for SLAM) has no good score">no</span>'
)
_MISSING = '<span class="muted">—</span>'


def _e(value: object) -> str:
    """`conditional_escape(value)`, without its lazy-string wrapper (a page's ~4,000 calls of
    it were half of the rows' time): what is safe already passes as it is, anything else is
    escaped by `html.escape`, which Django's `escape` is (the same five entities). Most
    values (numbers, names, labels) have none of the five characters: five `in` scans cost
    less than `html.escape`'s five replacements (42,000 calls on a 500-row page)."""
    if type(value) is str:
        text = value
    elif hasattr(value, "__html__"):
        return value.__html__()
    else:
        text = str(value)
    if "&" in text or "<" in text or ">" in text or '"' in text or "'" in text:
        return html.escape(text)
    return text


def _plural(count: int) -> str:
    return "" if count == 1 else "s"


def _header(header: Header) -> str:
    css = ("num" if header.column.is_figure else "") + (" sorted" if header.state else "")
    hint = f' title="{_e(header.hint)}"' if header.hint else ""
    unit = f' <span class="unit">({_e(header.column.unit)})</span>' if header.column.unit else ""
    source = f' <span class="source">{_e(header.source)}</span>' if header.source else ""
    arrow = {"asc": " ▲", "desc": " ▼"}.get(header.state, "")
    return (
        f'<th class="{css}"{hint}><a href="{_e(header.url)}">{_e(header.label)}{unit}{source}</a>'
        f"{arrow}</th>"
    )


def _best(cell: BestCell) -> str:
    title = f' title="{_e(cell.title)}"' if cell.title else ""
    text = f'<a href="{_e(cell.url)}">{_e(cell.text)}</a>' if cell.url else _e(cell.text)
    return f'<td class="num"{title}>{text}</td>'


def _figure(cell: Cell) -> str:
    css = _e(cell.css) + (" best" if cell.best else "")
    if cell.vector:
        items = "".join(f"<dt>{_e(label)}</dt><dd>{_e(value)}</dd>" for label, value in cell.vector)
        summary = f"<summary>{_e(cell.text)}</summary>"
        body = f'<details>{summary}<dl class="vector">{items}</dl></details>'
    else:
        body = _e(cell.text)
    return f'<td class="{css}" title="{_e(cell.title)}" data-column="{_e(cell.key)}">{body}</td>'


def _joined(parts: Iterable[str], between: str) -> str:
    return between.join(_e(part) for part in parts)


def _row(view: RowView, grouped: set[str] | frozenset[str]) -> str:
    row = view.row
    css = ("hidden-bs" if row.hidden else "") + (" rescoring" if row.rescoring else "")
    cells = [
        f'<td class="title"><a href="{_e(view.url)}">{_e(row.title)}</a>'
        f"{_HIDDEN_BADGE if row.hidden else ''}{_RESCORING_BADGE if row.rescoring else ''}</td>",
        f'<td class="authors" title="{_e(row.authors)}">{_e(view.authors_short)}</td>',
    ]
    if "bp" not in grouped:
        cells.append(f"<td>{_e(row.bp_name)}</td>")
    if "dataset" not in grouped:
        cells.append(
            f'<td><a href="{_e(view.compare_url)}" title="compare the BSs of {_e(row.bp_name)}'
            f' on {_e(row.dataset)}">{_joined(view.dataset_parts, "_<wbr>")}</a></td>'
        )
    if "location" not in grouped:
        cells.append(f"<td>{_e(row.location_name)}</td>")
    if "environment" not in grouped:
        cells.append(f"<td>{_e(row.environment)}</td>")
    if "sensors" not in grouped:
        streams = _joined(view.sensor_streams, "+<wbr>") if row.sensors else _MISSING
        cells.append(f"<td>{streams}</td>")
    cells.extend(_figure(cell) for cell in view.figures)
    cells.append(f"<td>{_e(row.rec_shape) if row.rec_shape else _MISSING}</td>")
    cells.append(f"<td>{'yes' if row.admissible else _INADMISSIBLE_BADGE}</td>")
    # strftime, not Django's date format: the same "Y-m-d" at a tenth of its cost a row.
    submitted = (
        template_localtime(row.submitted_at).strftime("%Y-%m-%d") if row.submitted_at else _MISSING
    )
    cells.append(f'<td class="date">{submitted}</td>')
    versions = list(row.gt_versions or ())
    if versions:
        items = "".join(f"<li>{_e(label)}</li>" for label in versions)
        shown = (
            f'<details><summary>{len(versions)}</summary><ul class="versions">{items}</ul>'
            "</details>"
        )
    else:
        shown = _MISSING
    cells.append(f'<td class="versions" title="{_joined(versions, "; ")}">{shown}</td>')
    return (
        f'<tr id="bs-{_e(row.submission_id)}" class="{css}">\n  ' + "\n  ".join(cells) + "\n</tr>"
    )


def rows_html(
    *,
    rows: Sequence[RowView],
    bests: Sequence[BestCell],
    count: int,
    compare_url: str,
    headers: Sequence[Header],
    grouped: set[str] | frozenset[str],
    leading_columns: int,
    trailing_columns: int,
) -> SafeString:
    """One group's table (or the flat view's): headers, the group's best entries, the rows. A
    column the rows are grouped by is left out (`grouped`): the group's heading says it."""
    parts = [
        '<div class="scroll">\n<table class="scores">\n<thead>\n<tr>',
        "".join(_header(header) for header in headers),
        "</tr>\n</thead>\n<tbody>",
    ]
    if bests:
        compare = f' · <a href="{_e(compare_url)}">compare the best</a>' if compare_url else ""
        parts.append(
            f'<tr class="best-row">\n  <td colspan="{leading_columns}">best of {count}'
            f" BS{_plural(count)}{compare}</td>\n  "
            + "".join(_best(cell) for cell in bests)
            + f'\n  <td colspan="{trailing_columns}"></td>\n</tr>'
        )
    parts.extend(_row(view, grouped) for view in rows)
    parts.append("</tbody>\n</table>\n</div>")
    return mark_safe("\n".join(parts))  # every value above went through _e
