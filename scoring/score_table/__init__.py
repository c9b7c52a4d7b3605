"""The score table as a read: rows, groups, sorting, filters, visibility, exports.

`columns` (the catalogue; the measures' columns are the registry's, `scoring.measures`),
`params` (the URL's state), `queries` (visibility, groups, the page), `compare` (the
comparison page's reads), `exports` (CSV, JSON, LaTeX).

Everything here reads `TableEntry`, the score table's read model (one row per scored BS with
its headline figures against the current ground truth, see `scoring.table`), so that a page
costs the same few SQL queries whatever the number of BSs:

- the catalog choices that validate the URL's parameters (`table_choices`, 4 small queries);
- one GROUP BY query for the groups' counts and the minimum of every measure, over the whole
  filtered view (not the page): over the cells of the table's summary (`TableSummary`, the
  rows counted by publication, BP, dataset, location, environment and sensor streams, kept by
  PostgreSQL triggers in the writing transaction: a few hundred cells at 100,000 rows) when
  they can answer the view, else over its rows (a text filter; a signed-in user with hidden
  rows of their own; SQLite; a measure with no typed column);
- one query for which entry is each group's best, with its title: over the few rows whose
  figure equals a group's minimum (`measure IN (minima)`, indexed), window functions
  (FIRST_VALUE ... OVER (PARTITION BY the group keys ORDER BY the measure NULLS LAST, id));
- one query for the rows of the page (LIMIT/OFFSET, ordered by the group keys, then the sort).

An export (`score_table_export`) reads the same summary, then its rows through a server-side
cursor as the response streams them (`exports.table_*_chunks`): its memory does not grow with
the view.

Nested groups (BP within dataset) are computed at the inner level only; the outer groups'
counts and bests are rolled up from them in Python (the minimum of minima is the minimum).

Visibility (as `submissions.selectors`): a published BS is everyone's; a scored BS that is not
published (hidden) is its owner's, the reviewers' and the curators'. Drafts never have a row.

Missing figures sort last in both directions (`NULLS LAST`), and a text column sorts its empty
values last too. ME sorts, and its best is chosen, on |ME mean|: a map errs by shrinking or by
growing. The view's state is the URL's query string: `table_params_from_query` reads and
validates it, `TableParams.query` writes it back.
"""

from scoring.score_table.columns import (
    ATE_SOURCES,
    GROUP_FIELDS,
    HEADLINE_SOURCE_LABEL,
    REC_VECTOR_LABELS,
    VECTOR_LABELS,
    Column,
    TableParamError,
    columns_for,
    figure_columns_for,
)
from scoring.score_table.compare import (
    MAX_COMPARE,
    ate_scores,
    compare_ids_from_query,
    compare_source_from_query,
    instance_entries,
)
from scoring.score_table.exports import (
    csv_header,
    row_json,
    table_csv,
    table_json,
    table_latex,
)
from scoring.score_table.params import (
    DEFAULT_PAGE_SIZE,
    DEFAULT_SORT,
    EXPORT_MAX_ROWS,
    MAX_PAGE,
    MAX_PAGE_SIZE,
    TableParams,
    table_choices,
    table_params_from_query,
    table_sensor_options,
)
from scoring.score_table.queries import (
    Best,
    Group,
    ScoreTable,
    TableRow,
    score_table,
)

__all__ = [
    "ATE_SOURCES",
    "DEFAULT_PAGE_SIZE",
    "DEFAULT_SORT",
    "EXPORT_MAX_ROWS",
    "GROUP_FIELDS",
    "HEADLINE_SOURCE_LABEL",
    "MAX_COMPARE",
    "MAX_PAGE",
    "MAX_PAGE_SIZE",
    "REC_VECTOR_LABELS",
    "VECTOR_LABELS",
    "Best",
    "Column",
    "Group",
    "ScoreTable",
    "TableParamError",
    "TableParams",
    "TableRow",
    "ate_scores",
    "columns_for",
    "compare_ids_from_query",
    "compare_source_from_query",
    "csv_header",
    "figure_columns_for",
    "instance_entries",
    "row_json",
    "score_table",
    "table_choices",
    "table_csv",
    "table_json",
    "table_latex",
    "table_params_from_query",
    "table_sensor_options",
]
