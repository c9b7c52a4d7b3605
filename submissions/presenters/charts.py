"""Each score's charts on the BS page, kept in the shared cache: each measure's spec
(`scoring.measures`) says what to draw from the stored arrays (and, for the map, the BS's
files); scoring.charts draws."""

from __future__ import annotations

import hashlib

from django.core.cache import cache

from scoring import measures
from scoring.charts import Chart
from scoring.engine.align import RT
from scoring.measures.base import ChartInput
from scoring.models import Score
from scoring.selectors import score_arrays
from submissions.models import Submission, SubmissionFile

# Drawing a score's plots is most of the BS page's time, and they never change: a score is
# immutable, and so are the BS's files and the GT versions it names. They are kept in the
# (shared) cache; the version in the key changes with the way they are drawn or the module
# their Chart class is pickled from (v4: thinned to screen columns), and the time limit
# bounds what an older portal's drawing leaves behind.
CHARTS_CACHE_KEY = "bs-charts:v4"
CHARTS_CACHE_S = 3600


def score_charts(
    submission: Submission, score: Score, files: dict[str, SubmissionFile], *, ate_rt: RT | None
) -> list[Chart]:
    """The score's charts, drawn once and then taken from the cache. `ate_rt` is the RT the
    headline ATE applied (None without one): the map of ME is drawn through it."""
    spec = measures.get(score.measure)
    key = f"{CHARTS_CACHE_KEY}:{score.pk}"
    if spec.charts_use_ate_rt:
        key += ":" + hashlib.sha256(repr(ate_rt).encode()).hexdigest()
    charts = cache.get(key)
    if charts is None:
        charts = spec.charts(
            ChartInput(
                submission=submission,
                score=score,
                arrays=score_arrays(score),
                files=files,
                ate_rt=ate_rt,
                div_key=f"chart-{score.measure}-{score.pk}",
            )
        )
        cache.set(key, charts, CHARTS_CACHE_S)
    return charts
