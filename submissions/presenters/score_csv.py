"""A score's per-item arrays (ATE per instant, RPE per relation, ...) as CSV."""

from __future__ import annotations

import io

import numpy as np

from scoring import measures
from scoring.engine.data import id_array
from scoring.models import Score


def score_csv_text(score: Score, arrays: dict[str, np.ndarray]) -> str | None:
    """The CSV of a score's arrays (header row, one row per item), with its measure's CSV
    columns (`MeasureSpec.csv_columns`); None when it has none."""
    if score.measure not in measures.keys():
        return None
    spec = measures.get(score.measure)
    columns = [c for c in spec.csv_columns if c.array in arrays]
    if not columns:
        return None
    # `%s` columns are ids (tokens; scores stored before ids were tokens hold integers).
    data = [
        id_array(arrays[c.array]) if c.fmt == "%s" else np.asarray(arrays[c.array], np.float64)
        for c in columns
    ]
    for index, column in enumerate(columns):
        if column.offset:  # SLE's runs, numbered from 1 as in the page's table
            data[index] = data[index] + column.offset
    table = np.empty((len(data[0]), len(data)), dtype=object)
    for index, column in enumerate(data):
        table[:, index] = column
    out = io.StringIO()
    np.savetxt(
        out,
        table,
        fmt=[c.fmt for c in columns],
        delimiter=",",
        header=",".join(c.header for c in columns),
        comments="",
    )
    return out.getvalue()
