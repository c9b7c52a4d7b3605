"""The score table's pages: the table itself (with its exports) and the comparison per BP instance.

Views stay thin: what a user may see and how rows are grouped, sorted and filtered are
`scoring.score_table`'s answers; a bad parameter (`TableParamError`) becomes a 400 here. What is
left in this package is presentation: cells.py (the cells, rows, groups and header links as
shown), table.py (the table's page), exports.py (CSV, JSON, LaTeX), caching.py (what anonymous
visitors share), compare.py (the comparison page).
"""

from scoring.views.compare import compare_view
from scoring.views.table import score_table_view

__all__ = ["compare_view", "score_table_view"]
