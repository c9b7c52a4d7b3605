"""The comparison page's reads: an instance's entries and the ATE scores to overlay."""

from __future__ import annotations

from collections.abc import Mapping

from django.db.models import F

from scoring.models import Score
from scoring.score_table.columns import (
    TableParamError,
    ate_source_field,
    figure_columns_for,
    source_validate,
)
from scoring.score_table.params import param_integer, param_single, param_values
from scoring.score_table.queries import TableRow, row_fields, table_row
from scoring.score_table.visibility import User, table_entries_visible_to

MAX_COMPARE = 8  # BSs overlaid on one comparison page
COMPARE_CANDIDATES = 200  # BSs of an instance offered to choose from (best ATE first)


# --------------------------------------------------------------------------------------------
# The comparison page's reads


def instance_entries(
    *,
    user: User | None,
    bp_key: str,
    dataset_key: str,
    source: str = "",
    limit: int = COMPARE_CANDIDATES,
) -> list[TableRow]:
    """The BSs of one BP instance the user may see, best ATE (against `source`, the
    headline's when empty) first, missing last."""
    values = (
        table_entries_visible_to(user)
        .filter(bp__key=bp_key, dataset__key=dataset_key)
        .order_by(
            F(ate_source_field(source_validate(source))).asc(nulls_last=True), "submission_id"
        )
        .values(*row_fields())[:limit]
    )
    return [table_row(item, [], figure_columns_for(source)) for item in values]


def ate_scores(*, submission_ids: list[int], source: str = "") -> dict[int, Score]:
    """The newest ATE score of each BS against `source` (the headline one when empty: the
    one its table row shows), with the GT versions it was computed against. Two queries
    whatever the number of BSs."""
    scores: dict[int, Score] = {}
    against = {"gt_source": source} if source else {"headline": True}
    queryset = (
        Score.objects.filter(submission_id__in=submission_ids, measure="ate", **against)
        .prefetch_related("gt_versions__series")
        .order_by("submission_id", "-created_at", "-pk")
    )
    for score in queryset:
        scores.setdefault(score.submission_id, score)
    return scores


def compare_ids_from_query(query: Mapping[str, object]) -> list[int]:
    """The `bs` parameters of a comparison URL: distinct BS ids, at most MAX_COMPARE (its
    `source` is read by `compare_source_from_query`)."""
    unknown = sorted(set(query.keys()) - {"bs", "source"})
    if unknown:
        raise TableParamError(unknown[0], "unknown parameter; known: bs, source")
    ids: list[int] = []
    for text in param_values(query, "bs"):
        for part in text.split(","):
            if part.strip():
                number = param_integer(part.strip(), "bs", 1, 2**63 - 1, 0)
                if number not in ids:
                    ids.append(number)
    if len(ids) > MAX_COMPARE:
        raise TableParamError("bs", f"at most {MAX_COMPARE} BSs at once, not {len(ids)}")
    return ids


def compare_source_from_query(query: Mapping[str, object]) -> str:
    return source_validate(param_single(query, "source"))
