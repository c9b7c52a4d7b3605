"""Scores in the API: the score table (the page's parameters, the page's JSON export) and a
score's per-item arrays."""

from __future__ import annotations

import json

import numpy as np
from django.core.cache import cache
from django.http import Http404
from drf_spectacular.types import OpenApiTypes
from drf_spectacular.utils import OpenApiParameter, extend_schema
from rest_framework import serializers
from rest_framework.permissions import AllowAny
from rest_framework.request import Request
from rest_framework.response import Response

from portal.api import ApiView
from scoring.score_table import (
    ATE_SOURCES,
    DEFAULT_PAGE_SIZE,
    DEFAULT_SORT,
    MAX_PAGE,
    MAX_PAGE_SIZE,
    TableParamError,
    TableParams,
    figure_columns_for,
    score_table,
    table_choices,
    table_json,
    table_params_from_query,
)
from scoring.score_table.caching import TABLE_CACHE_S, public_cache_key
from scoring.selectors import score_arrays
from scoring.table import table_version
from submissions.selectors import submission_get

TAG = "scores"


# --------------------------------------------------------------------------------------------
# The table's JSON (scoring.score_table.table_json), described for the schema


class TableViewSerializer(serializers.Serializer):
    group_by = serializers.ListField(child=serializers.CharField())
    sort = serializers.CharField()
    filters = serializers.DictField(child=serializers.CharField())
    source = serializers.ChoiceField(
        choices=ATE_SOURCES, allow_null=True, help_text="ATE's poseGT source; null: headline."
    )


class TableColumnSerializer(serializers.Serializer):
    key = serializers.CharField()
    label = serializers.CharField()
    unit = serializers.CharField(allow_blank=True)
    lower_is_better = serializers.BooleanField(allow_null=True)
    vector = serializers.CharField(allow_null=True)


class VectorItemsSerializer(serializers.Serializer):
    default = serializers.ListField(child=serializers.CharField())
    rec = serializers.ListField(child=serializers.CharField())


class BestSerializer(serializers.Serializer):
    submission_id = serializers.IntegerField()
    title = serializers.CharField()
    value = serializers.FloatField()


def _figure_fields() -> dict[str, serializers.Field]:
    return {
        column.key: serializers.FloatField(allow_null=True, help_text=column.label)
        for column in figure_columns_for()
    }


TableRowSerializer = type(
    "TableRowSerializer",
    (serializers.Serializer,),
    {
        "submission_id": serializers.IntegerField(),
        "title": serializers.CharField(),
        "authors": serializers.CharField(allow_blank=True),
        "bp": serializers.CharField(),
        "bp_name": serializers.CharField(),
        "dataset": serializers.CharField(),
        "location": serializers.CharField(),
        "environment": serializers.CharField(),
        "sensors": serializers.ListField(child=serializers.CharField()),
        **_figure_fields(),
        "ate_source": serializers.CharField(
            allow_null=True, help_text="The poseGT source of ate_mean."
        ),
        "ate_by_source": serializers.DictField(
            child=serializers.FloatField(allow_null=True),
            help_text="The ATE mean against each poseGT source (null: none there).",
        ),
        "rec_shape": serializers.CharField(allow_null=True),
        "admissible": serializers.BooleanField(),
        "submitted_at": serializers.DateTimeField(allow_null=True),
        "gt_versions": serializers.ListField(child=serializers.CharField()),
        "vectors": serializers.DictField(
            child=serializers.ListField(child=serializers.JSONField())
        ),
        "hidden": serializers.BooleanField(),
        "rescoring": serializers.BooleanField(),
        "__module__": __name__,
        "__doc__": "A BS's row: its headline figures and their D4.1 vectors.",
    },
)


class InnerGroupSerializer(serializers.Serializer):
    field = serializers.CharField()
    key = serializers.CharField(allow_blank=True)
    label = serializers.CharField(allow_blank=True)
    count = serializers.IntegerField()
    best = serializers.DictField(child=BestSerializer())
    groups = serializers.ListField(child=serializers.DictField(), help_text="Always empty.")


class GroupSerializer(InnerGroupSerializer):
    groups = InnerGroupSerializer(many=True, help_text="The inner level, when grouped twice.")


class TableSerializer(serializers.Serializer):
    view = TableViewSerializer()
    total = serializers.IntegerField(help_text="Rows in the whole filtered view.")
    exported = serializers.IntegerField(help_text="Rows in this answer (this page's).")
    truncated = serializers.BooleanField()
    columns = TableColumnSerializer(many=True)
    vector_items = VectorItemsSerializer()
    rows = TableRowSerializer(many=True)
    groups = GroupSerializer(many=True, help_text="The whole view's groups, with counts, bests.")
    best = serializers.DictField(child=BestSerializer(), help_text="The view's bests.")
    page = serializers.IntegerField()
    size = serializers.IntegerField()
    num_pages = serializers.IntegerField()


TABLE_PARAMETERS = [
    OpenApiParameter(
        "group",
        OpenApiTypes.STR,
        many=True,
        description="Group by (0–2 levels, repeated or comma-separated): dataset, location, "
        "bp, sensors, environment.",
    ),
    OpenApiParameter(
        "sort",
        OpenApiTypes.STR,
        description=f"A column key, `-key` for descending (default {DEFAULT_SORT}); missing "
        "values sort last both ways.",
    ),
    OpenApiParameter("bp", OpenApiTypes.STR, description="Only this BP (key)."),
    OpenApiParameter("dataset", OpenApiTypes.STR, description="Only this dataset (key)."),
    OpenApiParameter("location", OpenApiTypes.STR, description="Only this location (key)."),
    OpenApiParameter(
        "environment",
        OpenApiTypes.STR,
        enum=["indoor", "mixed", "outdoor"],
        description="Only this environment.",
    ),
    OpenApiParameter(
        "sensors", OpenApiTypes.STR, description="Only these sensor streams, `+`-joined keys."
    ),
    OpenApiParameter("text", OpenApiTypes.STR, description="In titles and authors."),
    OpenApiParameter(
        "source",
        OpenApiTypes.STR,
        enum=list(ATE_SOURCES),
        description="The poseGT source of the ATE column (default: each dataset's headline); "
        "sorting and the groups' bests follow it.",
    ),
    OpenApiParameter(
        "page",
        {"type": "integer", "minimum": 1, "maximum": MAX_PAGE},
        description="A page past the last is the last.",
    ),
    OpenApiParameter(
        "size",
        {"type": "integer", "minimum": 1, "maximum": MAX_PAGE_SIZE},
        description=f"Rows per page (default {DEFAULT_PAGE_SIZE}).",
    ),
]


class ScoreTableView(ApiView):
    permission_classes = (AllowAny,)

    @extend_schema(
        tags=[TAG],
        summary="The score table, as the page shows it to you",
        description=(
            "The parameters are the score table page's (/table/); the answer is the page's "
            "JSON export of the view, for one page of rows, with the groups' counts and bests "
            "over the whole view. Hidden BSs are in it for their owner, reviewers and curators."
        ),
        parameters=TABLE_PARAMETERS,
        responses=TableSerializer,
    )
    def get(self, request: Request) -> Response:
        if request.query_params.get("format"):
            raise TableParamError(
                "format", "the API answers JSON; the CSV and LaTeX exports are the page's"
            )
        params = table_params_from_query(request.query_params, choices=table_choices())
        # As the page (scoring/views/table.py): every anonymous caller of a view gets the
        # same answer, kept under the view and the table's version; a signed-in caller's
        # (hidden rows of their own, a reviewer's every one) is made afresh.
        if request.user.is_authenticated:
            return Response(_table_body(request.user, params, None))
        version = table_version()
        key = public_cache_key("api", params, version=version)
        body = cache.get(key)
        if body is None:
            body = _table_body(request.user, params, version)
            cache.set(key, body, TABLE_CACHE_S)
        return Response(body)


def _table_body(user: object, params: TableParams, version: str | None) -> dict[str, object]:
    table = score_table(
        version=version,
        user=user,
        group_by=list(params.group_by),
        sort=params.sort,
        filters=dict(params.filters),
        page=params.page,
        page_size=params.page_size,
        source=params.source,
    )
    body = json.loads(table_json(table))
    body.update(page=table.page, size=table.page_size, num_pages=table.num_pages)
    return body


# --------------------------------------------------------------------------------------------
# A score's arrays


def _json_array(array: np.ndarray) -> list[object]:
    """An array as nested lists, with NaN and infinities as null (JSON has no such numbers)."""
    if np.issubdtype(array.dtype, np.floating):
        values = array.astype(object)
        values[~np.isfinite(array)] = None
        return values.tolist()
    return array.tolist()


class ScoreArraysView(ApiView):
    permission_classes = (AllowAny,)

    @extend_schema(
        tags=[TAG],
        summary="A score's per-item arrays (ATE per instant, RPE per relation, ...)",
        description=(
            "The arrays stored with the score, by name (as `scoring.selectors.score_arrays` "
            "reads them): 1-D arrays as lists, 2-D ones (e.g. `estimate_xy`) as lists of rows; "
            "a non-finite number is null. Empty when the score has none."
        ),
        responses={
            200: {
                "type": "object",
                "additionalProperties": {"type": "array", "items": {}},
            }
        },
    )
    def get(self, request: Request, pk: int, score: int) -> Response:
        submission = submission_get(user=request.user, pk=pk)
        record = submission.scores.filter(pk=score).first()
        if record is None:
            raise Http404("this BS has no such score")
        return Response({name: _json_array(a) for name, a in score_arrays(record).items()})
