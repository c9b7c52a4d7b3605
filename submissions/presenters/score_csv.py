"""A score's per-item arrays (ATE per instant, RPE per relation, ...) as CSV."""

from __future__ import annotations

import io

import numpy as np

from catalog.models import Measure
from scoring.engine.data import id_array
from scoring.models import Score

# CSV columns of a score's per-item arrays: (header, array key, printf format).
CSV_COLUMNS = {
    Measure.ATE: (
        ("timestamp", "t", "%.6f"),
        ("d_j", "errors", "%.12g"),
        ("rotation_error", "rotation_errors", "%.12g"),
    ),
    Measure.RPE: (
        ("t1", "t1", "%.6f"),
        ("t2", "t2", "%.6f"),
        ("translation_error", "translation_errors", "%.12g"),
        ("rotation_error", "rotation_errors", "%.12g"),
    ),
    Measure.ME: (
        ("gt_id_a", "gt_a", "%s"),
        ("gt_id_b", "gt_b", "%s"),
        ("d_gt", "d_gt", "%.12g"),
        ("d", "d", "%.12g"),
        ("normalized", "normalized", "%.12g"),
    ),
    Measure.SLE: (
        ("run", "run", "%d"),
        ("timestamp", "t", "%.6f"),
        ("d", "errors", "%.12g"),
        ("rotation_error", "rotation_errors", "%.12g"),
    ),
    Measure.REC: (
        ("timestamp", "t", "%.6f"),
        ("running_time", "running_time", "%.12g"),
        ("fitted", "fitted", "%.12g"),
    ),
}


def score_csv_text(score: Score, arrays: dict[str, np.ndarray]) -> str | None:
    """The CSV of a score's arrays (header row, one row per item); None when it has none."""
    columns = [c for c in CSV_COLUMNS[score.measure] if c[1] in arrays]
    if not columns:
        return None
    # `%s` columns are ids (tokens; scores stored before ids were tokens hold integers).
    data = [
        id_array(arrays[key]) if fmt == "%s" else np.asarray(arrays[key], dtype=np.float64)
        for _, key, fmt in columns
    ]
    if score.measure == Measure.SLE:
        data[0] = data[0] + 1  # runs numbered from 1, as in the page's table
    table = np.empty((len(data[0]), len(data)), dtype=object)
    for index, column in enumerate(data):
        table[:, index] = column
    out = io.StringIO()
    np.savetxt(
        out,
        table,
        fmt=[fmt for _, _, fmt in columns],
        delimiter=",",
        header=",".join(header for header, _, _ in columns),
        comments="",
    )
    return out.getvalue()
