"""Exports of the score table: the whole filtered, sorted view as CSV, JSON or LaTeX."""

from __future__ import annotations

import csv
import io
import json
import math
import re
from collections.abc import Iterable, Iterator

from catalog.models import (
    POSE_SOURCE_NAMES,
)
from scoring.engine.latex import latex_text
from scoring.numbers import figure_latex
from scoring.score_table.columns import (
    ATE_SOURCES,
    REC_VECTOR_LABELS,
    VECTOR_LABELS,
    Column,
    ate_source_field,
    figure_columns_for,
    measure_column_keys,
)
from scoring.score_table.queries import (
    EXPORT_CHUNK_ROWS,
    Best,
    Group,
    ScoreTable,
    TableExport,
    TableRow,
)

# --------------------------------------------------------------------------------------------
# Exports: the whole filtered, sorted view (score_table_export, or score_table with
# page_size=EXPORT_MAX_ROWS). Each is written as a stream of text chunks (`*_chunks`) a few
# hundred rows each, so that a streamed response holds one chunk at a time; `table_csv` and
# its siblings join the chunks of a table already read.


def export_of(table: ScoreTable) -> TableExport:
    """A table already read (its rows in memory) as an export of its rows."""

    def versions() -> tuple[list[str], list[str]]:
        gt = sorted({label for row in table.rows for label in row.gt_versions})
        engines = sorted({label for row in table.rows for label in row.engine_versions})
        return gt, engines

    return TableExport(
        table=table, exported=len(table.rows), rows=iter(table.rows), versions=versions
    )


def _chunked(rows: Iterable[TableRow], size: int = EXPORT_CHUNK_ROWS) -> Iterator[list[TableRow]]:
    chunk: list[TableRow] = []
    for row in rows:
        chunk.append(row)
        if len(chunk) == size:
            yield chunk
            chunk = []
    if chunk:
        yield chunk


# Beside each figure some items of its D4.1 vector, as the JSON's `vectors` has them: std and
# the 3σ bounds of a stats block; REC's total running time and growth exponent (its vector is
# its summary). Each measure's column says which (`MeasureColumn.csv_vector`).


def csv_header() -> tuple[str, ...]:
    """The CSV export's header: the BS, each figure with its vector's items, the ATE per
    poseGT source, REC's shape, and the row's state."""
    return (
        "submission_id",
        "title",
        "authors",
        "bp",
        "dataset",
        "location",
        "environment",
        "sensors",
        *(name for c in figure_columns_for() for name in (c.key, *(n for n, _ in c.csv_vector))),
        "ate_source",
        *(ate_source_field(source) for source in ATE_SOURCES),
        "rec_shape",
        "admissible",
        "submitted_at",
        "gt_versions",
        "hidden",
        "rescoring",
    )


# A line that starts with one of these is a formula to a spreadsheet; a CR or LF inside a
# field starts a line of its own there, so each line gets the guard.
_FORMULA_LINE_START = re.compile(r"(?:^|(?<=[\r\n]))(?=[=+\-@\t])")


def _csv_text(text: str) -> str:
    """Text a spreadsheet will not run as a formula: a quote before each line's formula
    start (OWASP's advice, line by line: `Benign\r=cmd` is two lines in a spreadsheet)."""
    return _FORMULA_LINE_START.sub("'", text)


def _finite(number: object) -> object:
    if isinstance(number, float) and not math.isfinite(number):
        return None
    return number


def _csv_number(value: object) -> str:
    return repr(value) if isinstance(value, int | float) and _finite(value) is not None else ""


def _csv_figures(row: TableRow, column: Column) -> list[str]:
    vector = row.vectors.get(column.vector)
    vector = vector if isinstance(vector, list) else []

    def item(index: int) -> str:
        return _csv_number(vector[index]) if index < len(vector) else ""

    return [_csv_number(row.figures[column.key]), *(item(i) for _, i in column.csv_vector)]


def _csv_record(row: TableRow, figure_columns: tuple[Column, ...]) -> list[object]:
    figures = [text for c in figure_columns for text in _csv_figures(row, c)]
    return [
        row.submission_id,
        _csv_text(row.title),
        _csv_text(row.authors),
        row.bp,
        row.dataset,
        _csv_text(row.location),
        row.environment,
        row.sensors,
        *figures,
        row.ate_source,
        *(_csv_number(row.ate_by_source.get(source)) for source in ATE_SOURCES),
        row.rec_shape,
        "yes" if row.admissible else "no",
        row.submitted_at.isoformat() if row.submitted_at else "",
        _csv_text("; ".join(row.gt_versions)),
        "yes" if row.hidden else "no",
        "yes" if row.rescoring else "no",
    ]


def table_csv(table: ScoreTable) -> str:
    """The rows as CSV: one header line, then a line per BS, in the view's order; figures
    at full precision with their D4.1 vectors, missing ones empty; `ate_source` names the
    poseGT source of each row's ATE (the view's `source`, or the row's headline), and
    `ate_<source>` gives its ATE mean against every source."""
    return "".join(table_csv_chunks(export_of(table)))


def table_csv_chunks(export: TableExport) -> Iterator[str]:
    """`table_csv` of an export, a chunk of EXPORT_CHUNK_ROWS lines at a time."""
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(csv_header())
    figure_columns = export.table.figure_columns
    for chunk in _chunked(export.rows):
        for row in chunk:
            record = _csv_record(row, figure_columns)
            if any(isinstance(value, str) and "\r" in value for value in record):
                out.write(_csv_line_quoting_cr(record))
            else:
                writer.writerow(record)
        yield out.getvalue()
        out.seek(0)
        out.truncate()
    if out.tell():
        yield out.getvalue()


def _csv_line_quoting_cr(record: list[object]) -> str:
    """A CSV line whose fields holding a CR are quoted too (Python's csv quotes a field for
    the line terminator's characters only, here LF: a bare CR would end the line for
    spreadsheets that read CR as a line break)."""
    line = io.StringIO()
    csv.writer(line, lineterminator="\r\n").writerow(record)
    return line.getvalue()[:-2] + "\n"


def row_json(row: TableRow) -> dict[str, object]:
    """A row as the JSON export has it (a non-finite number, if any, becomes null there)."""
    return {
        "submission_id": row.submission_id,
        "title": row.title,
        "authors": row.authors,
        "bp": row.bp,
        "bp_name": row.bp_name,
        "dataset": row.dataset,
        "location": row.location,
        "environment": row.environment,
        "sensors": row.sensors.split("+") if row.sensors else [],
        **row.figures,
        "ate_source": row.ate_source or None,
        "ate_by_source": row.ate_by_source,
        "rec_shape": row.rec_shape or None,
        "admissible": row.admissible,
        "submitted_at": row.submitted_at.isoformat() if row.submitted_at else None,
        "gt_versions": row.gt_versions,
        "vectors": row.vectors,
        "hidden": row.hidden,
        "rescoring": row.rescoring,
    }


def _best_json(best: dict[str, Best]) -> dict[str, object]:
    return {
        key: {"submission_id": b.submission_id, "title": b.title, "value": b.value}
        for key, b in best.items()
    }


def _group_json(group: Group) -> dict[str, object]:
    return {
        "field": group.field,
        "key": group.key,
        "label": group.label,
        "count": group.count,
        "best": _best_json(group.best),
        "groups": [_group_json(child) for child in group.children],
    }


def table_json(table: ScoreTable) -> str:
    """The view (grouping, sort, filters), the columns, every row with its figures and D4.1
    vectors, the groups with their counts and bests, and the overall bests."""
    return "".join(table_json_chunks(export_of(table)))


def table_json_chunks(export: TableExport) -> Iterator[str]:
    """`table_json` of an export: the document up to `"rows": [`, the rows EXPORT_CHUNK_ROWS
    at a time, then the groups and bests; the same text as one `json.dumps` of the whole
    document (its default separators)."""
    table = export.table
    head = {
        "view": {
            "group_by": list(table.group_by),
            "sort": table.sort,
            "filters": table.filters,
            "source": table.source or None,
        },
        "total": table.total,
        "exported": export.exported,
        "truncated": export.truncated,
        "columns": [
            {
                "key": c.key,
                "label": c.label,
                "unit": c.unit,
                "lower_is_better": c.lower_is_better if c.is_figure else None,
                "vector": c.vector or None,
            }
            for c in table.columns
        ],
        "vector_items": {"default": list(VECTOR_LABELS), "rec": list(REC_VECTOR_LABELS)},
    }
    yield _json_text(head)[:-1] + ', "rows": ['
    first = True
    for chunk in _chunked(export.rows):
        text = _json_text([row_json(row) for row in chunk])[1:-1]
        yield text if first else ", " + text
        first = False
    tail = {
        "groups": [_group_json(group) for group in table.groups],
        "best": _best_json(table.overall.best),
    }
    yield "], " + _json_text(tail)[1:]


def _json_text(value: object) -> str:
    # No indent: only then does the json module use its C encoder (10,000 rows in ~0.2 s).
    try:
        return json.dumps(value, ensure_ascii=False, allow_nan=False)
    except ValueError:  # NaN or infinity somewhere: JSON has no such numbers, null instead
        return json.dumps(_json_finite(value), ensure_ascii=False, allow_nan=False)


def _json_finite(value: object) -> object:
    if isinstance(value, dict):
        return {key: _json_finite(item) for key, item in value.items()}
    if isinstance(value, list):
        return [_json_finite(item) for item in value]
    return _finite(value)


def _latex_number(value: float | None, bold: bool) -> str:
    text = figure_latex(value)
    return rf"\textbf{{{text}}}" if bold and text != "--" else text


def _latex_columns(table: ScoreTable) -> list[Column]:
    """The paper's columns: the grouped fields are the group headers instead."""
    keys = ["title", "authors", "bp", "dataset", "sensors", *measure_column_keys(), "admissible"]
    by_key = {column.key: column for column in table.columns}
    return [by_key[key] for key in keys if key not in table.group_by]


def _latex_cell(row: TableRow, column: Column, best: dict[str, Best]) -> str:
    if column.is_figure:
        chosen = best.get(column.key)
        bold = chosen is not None and chosen.submission_id == row.submission_id
        return _latex_number(row.figures[column.key], bold)
    if column.key == "title":
        marks = [
            r" \emph{(hidden)}" if row.hidden else "",
            r" \emph{(re-scoring)}" if row.rescoring else "",
        ]
        return latex_text(row.title) + "".join(marks)
    if column.key == "admissible":
        return "yes" if row.admissible else "no"
    if column.key == "sensors":
        return latex_text(row.sensors.replace("+", ", ")) if row.sensors else "--"
    value = row.value(column.key)
    return latex_text(str(value)) if value not in (None, "") else "--"


def table_latex(table: ScoreTable, *, url: str = "") -> str:
    """A booktabs `tabular` of the view, ready for a paper: escaped text, figures as the
    page writes them (`scoring.numbers`, scientific notation for tiny ones) and units and
    the ATE's poseGT source in the header, `--` for a missing figure, the best figure of each
    group (of the view when ungrouped) in bold, groups as \\multicolumn header lines."""
    return "".join(table_latex_chunks(export_of(table), url=url))


def table_latex_chunks(export: TableExport, *, url: str = "") -> Iterator[str]:
    """`table_latex` of an export, EXPORT_CHUNK_ROWS rows at a time (the rows are in the
    order of their groups: a group's header is written where its first row comes)."""
    table = export.table
    columns = _latex_columns(table)
    width = len(columns)
    spec = "".join("r" if c.is_figure else "l" for c in columns)
    lines = _latex_header(export, url)
    lines += [
        rf"\begin{{tabular}}{{{spec}}}",
        r"\toprule",
        " & ".join(c.latex_label for c in columns) + r" \\",
        r"\midrule",
    ]

    def header(group: Group, indent: bool) -> str:
        label = rf"\textbf{{{latex_text(group.field_label)}: {latex_text(group.label)}}}"
        if indent:
            label = r"\quad " + label
        count = f"{group.count} BS" + ("" if group.count == 1 else "s")
        return rf"\multicolumn{{{width}}}{{l}}{{{label} ({count})}} \\"

    depth = len(table.group_by)
    by_path = _groups_by_path(table.groups)
    best = table.overall.best
    outer: tuple | None = None
    inner: tuple | None = None
    for chunk in _chunked(export.rows):
        for row in chunk:
            if depth and row.group_path[:1] != outer:
                if outer is not None:
                    lines.append(r"\midrule")
                outer = row.group_path[:1]
                lines.append(header(by_path[outer], indent=False))
                best = by_path[outer].best
                inner = None
            if depth == 2 and row.group_path != inner:
                inner = row.group_path
                lines.append(header(by_path[inner], indent=True))
                best = by_path[inner].best
            lines.append(" & ".join(_latex_cell(row, c, best) for c in columns) + r" \\")
        yield "\n".join(lines) + "\n"
        lines = []
    lines += [r"\bottomrule", r"\end{tabular}", ""]
    yield "\n".join(lines)


def _groups_by_path(groups: list[Group]) -> dict[tuple, Group]:
    by_path: dict[tuple, Group] = {}
    for group in groups:
        by_path[group.path] = group
        for child in group.children:
            by_path[child.path] = child
    return by_path


def _latex_header(export: TableExport, url: str) -> list[str]:
    """The comment lines above the tabular: what the view is, where it is (`url`, the page it
    was exported from) and the ground-truth and engine versions behind its numbers."""
    lines = [
        '% RAWSEEDS Benchmark Portal score table (measures of D4.1 "Benchmark Problems").',
        "% Needs \\usepackage{booktabs}. " + latex_text(_view_summary(export)),
    ]
    if url:
        # The view it was made from, to find it again (the export link without `format`).
        lines.append("% View: " + url.replace("\n", " "))
    versions, engines = export.versions()
    if versions:
        lines.append("% Ground-truth versions behind the numbers: " + "; ".join(versions))
    if engines:
        lines.append("% Scoring engine versions behind the numbers: " + ", ".join(engines))
    return lines


def _view_summary(export: TableExport) -> str:
    table = export.table
    noun = "BS" if table.total == 1 else "BSs"
    parts = [f"{export.exported} of {table.total} {noun}", f"sorted by {table.sort}"]
    against = POSE_SOURCE_NAMES[table.source] if table.source else "each dataset's headline"
    parts.append(f"ATE against {against} poseGT")
    if table.group_by:
        parts.append("grouped by " + " then ".join(table.group_by))
    if table.filters:
        parts.append("filters " + ", ".join(f"{k}={v}" for k, v in table.filters.items()))
    return "; ".join(parts) + "."
