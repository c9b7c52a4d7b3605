"""What the BS page shows, assembled from the stored BS and its scores: the views render it.

values.py  numbers as shown (4 significant digits) beside the exact ones; facts, stats rows
items.py   the rows of D4.1's 15 items
scores.py  the blocks of the scores, by measure: stats, facts, warnings, SLE runs
charts.py  each score's charts (kept in the shared cache), drawn by scoring.charts
score_csv.py  a score's per-item arrays as CSV
page.py    the whole page's context
"""
