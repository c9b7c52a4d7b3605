"""Ground truth in the API: series and their immutable versions (everyone reads, downloads
from the pages' own download view), amendments (curators) and the re-scoring they start
(curators and reviewers follow it)."""

from __future__ import annotations

from django.shortcuts import get_object_or_404
from django.urls import reverse
from drf_spectacular.utils import extend_schema, extend_schema_field
from rest_framework import serializers, status
from rest_framework.parsers import FormParser, MultiPartParser
from rest_framework.permissions import AllowAny, BasePermission, IsAuthenticated
from rest_framework.request import Request
from rest_framework.response import Response

from groundtruth.models import GroundTruthSeries, GroundTruthVersion
from groundtruth.selectors import series_list, series_versions
from groundtruth.services import ground_truth_amend, ground_truth_check_size
from portal.api import ApiView
from portal.api.errors import ApiError
from portal.roles import is_curator, is_reviewer
from scoring.engine.errors import ScoringError
from scoring.models import Rescoring, RescoringReason
from scoring.rescoring import rescoring_progress, rescoring_rows
from scoring.selectors import version_rescoring

TAG = "ground truth"
SERIES_ORDER = ("kind", "location__key", "dataset__key", "source", "pk")


class IsCurator(BasePermission):
    message = "only curators amend the ground truth"

    def has_permission(self, request: Request, view: object) -> bool:
        return is_curator(request.user)


class IsReviewer(BasePermission):
    message = "the re-scoring summary is for curators and reviewers"

    def has_permission(self, request: Request, view: object) -> bool:
        return is_reviewer(request.user)


class RescoringRefSerializer(serializers.Serializer):
    id = serializers.IntegerField()
    total = serializers.IntegerField(help_text="BSs affected.")


class VersionSerializer(serializers.ModelSerializer):
    # Declared, not derived from the model: a derived integer's range is the database's,
    # and the schema must be the same whatever the database.
    number = serializers.IntegerField()
    size = serializers.IntegerField(help_text="Bytes.")
    rows = serializers.IntegerField(help_text="Records the engine read from the file.")
    summary = serializers.JSONField(help_text="What the file holds (counts, spans).")
    diff = serializers.JSONField(allow_null=True, help_text="Against the previous version.")
    download_url = serializers.SerializerMethodField()
    rescoring = serializers.SerializerMethodField()

    class Meta:
        model = GroundTruthVersion
        fields = (
            "number",
            "original_name",
            "author_name",
            "created_at",
            "sha256",
            "size",
            "justification",
            "rows",
            "summary",
            "diff",
            "download_url",
            "rescoring",
        )

    def get_download_url(self, version: GroundTruthVersion) -> str:
        url = reverse("groundtruth:download", args=[version.series_id, version.number])
        request = self.context.get("request")
        return request.build_absolute_uri(url) if request is not None else url

    @extend_schema_field(RescoringRefSerializer(allow_null=True))
    def get_rescoring(self, version: GroundTruthVersion) -> dict[str, int] | None:
        # Joined by get_versions for a whole list (one query); None when there is none.
        rescoring = getattr(version, "rescoring", None)
        return {"id": rescoring.pk, "total": rescoring.total} if rescoring else None


class SeriesSerializer(serializers.ModelSerializer):
    label = serializers.CharField(source="__str__")
    location = serializers.CharField(source="location.key", allow_null=True, default=None)
    dataset = serializers.CharField(source="dataset.key", allow_null=True, default=None)
    version_count = serializers.IntegerField()
    current_version = serializers.IntegerField(source="current_number", allow_null=True)

    class Meta:
        model = GroundTruthSeries
        fields = (
            "id",
            "kind",
            "label",
            "location",
            "dataset",
            "source",
            "version_count",
            "current_version",
        )


class SeriesDetailSerializer(SeriesSerializer):
    versions = serializers.SerializerMethodField(help_text="Newest first.")

    class Meta(SeriesSerializer.Meta):
        fields = (*SeriesSerializer.Meta.fields, "versions")

    @extend_schema_field(VersionSerializer(many=True))
    def get_versions(self, series: GroundTruthSeries) -> list[dict[str, object]]:
        versions = series_versions(series).select_related("rescoring")
        return VersionSerializer(versions, many=True, context=self.context).data


class AmendSerializer(serializers.Serializer):
    file = serializers.FileField(help_text="Any format the scoring engine reads for the kind.")
    justification = serializers.CharField(
        required=False,
        allow_blank=True,
        default="",
        help_text="Required for every version after the first: what was wrong, how you know.",
    )


class AmendmentSerializer(serializers.Serializer):
    version = VersionSerializer()
    diff = serializers.JSONField(allow_null=True)
    rescoring = RescoringRefSerializer(allow_null=True)


class FigureChangeSerializer(serializers.Serializer):
    name = serializers.CharField()
    before = serializers.FloatField(allow_null=True)
    after = serializers.FloatField(allow_null=True)
    changed = serializers.BooleanField()


class RescoringRowSerializer(serializers.Serializer):
    submission_id = serializers.IntegerField()
    title = serializers.CharField()
    bp = serializers.CharField()
    dataset = serializers.CharField()
    status = serializers.CharField()
    attempts = serializers.IntegerField()
    message = serializers.CharField(allow_blank=True)
    finished_at = serializers.DateTimeField(allow_null=True)
    figures = FigureChangeSerializer(many=True)
    rank_before = serializers.IntegerField(allow_null=True)
    rank_after = serializers.IntegerField(allow_null=True)


class ProgressSerializer(serializers.Serializer):
    total = serializers.IntegerField()
    done = serializers.IntegerField()
    failed = serializers.IntegerField()
    running = serializers.IntegerField()
    pending = serializers.IntegerField()
    finished = serializers.BooleanField()


class VersionRefSerializer(serializers.Serializer):
    series = serializers.IntegerField()
    number = serializers.IntegerField()
    label = serializers.CharField()


class RescoringSerializer(serializers.Serializer):
    id = serializers.IntegerField()
    reason = serializers.ChoiceField(
        choices=RescoringReason.choices,
        help_text="amendment: a new ground-truth version (`version`); engine: an engine upgrade "
        "(`engine_version`, the engine the BSs are re-scored with; `version` is null).",
    )
    version = VersionRefSerializer(allow_null=True)
    engine_version = serializers.CharField(allow_blank=True)
    started_by = serializers.CharField(allow_blank=True)
    created_at = serializers.DateTimeField()
    progress = ProgressSerializer()
    rows = RescoringRowSerializer(many=True)


def _rescoring_json(rescoring: Rescoring) -> dict[str, object]:
    version = rescoring.version
    rows = []
    for row in rescoring_rows(rescoring):
        entry, submission = row["entry"], row["submission"]
        rows.append(
            {
                "submission_id": submission.pk,
                "title": submission.title,
                "bp": submission.bp_instance.bp.key,
                "dataset": submission.bp_instance.dataset.key,
                "status": entry.status,
                "attempts": entry.attempts,
                "message": entry.message,
                "finished_at": entry.finished_at,
                "figures": row["figures"],
                "rank_before": row["rank_before"],
                "rank_after": row["rank_after"],
            }
        )
    return RescoringSerializer(
        {
            "id": rescoring.pk,
            "reason": rescoring.reason,
            "version": (
                {"series": version.series_id, "number": version.number, "label": str(version)}
                if version
                else None
            ),
            "engine_version": rescoring.engine_version,
            "started_by": rescoring.started_by,
            "created_at": rescoring.created_at,
            "progress": rescoring_progress(rescoring),
            "rows": rows,
        }
    ).data


# --------------------------------------------------------------------------------------------
# Views


class SeriesListView(ApiView):
    permission_classes = (AllowAny,)

    @extend_schema(
        tags=[TAG],
        summary="Every ground-truth series (corner lists, poseGTs, relations, kidnaps)",
        responses=SeriesSerializer(many=True),
    )
    def get(self, request: Request) -> Response:
        series = series_list().order_by(*SERIES_ORDER)  # an annotation drops Meta.ordering
        return Response(SeriesSerializer(series, many=True).data)


class SeriesDetailView(ApiView):
    permission_classes = (AllowAny,)

    @extend_schema(
        tags=[TAG],
        summary="One series with its versions (newest first) and their download links",
        responses=SeriesDetailSerializer,
    )
    def get(self, request: Request, pk: int) -> Response:
        series = get_object_or_404(series_list(), pk=pk)
        return Response(SeriesDetailSerializer(series, context={"request": request}).data)


class SeriesVersionCreateView(ApiView):
    permission_classes = (IsAuthenticated, IsCurator)
    parser_classes = (MultiPartParser, FormParser)

    @extend_schema(
        tags=[TAG],
        summary="Store a new version of a series (curators), and start the re-scoring",
        description=(
            "The file is read by the scoring engine first: a bad one is refused (bad_file, "
            "with file, line and reason) and nothing is stored. Every version after the first "
            "needs a justification. The BSs the new version affects are re-scored by the "
            "workers; `rescoring` says which re-scoring to follow (null when none is affected)."
        ),
        request={"multipart/form-data": AmendSerializer},
        responses={201: AmendmentSerializer},
    )
    def post(self, request: Request, pk: int) -> Response:
        series = get_object_or_404(GroundTruthSeries, pk=pk)
        given = AmendSerializer(data=request.data)
        given.is_valid(raise_exception=True)
        upload = given.validated_data["file"]
        ground_truth_check_size(size=upload.size, file_name=upload.name)
        try:
            amendment = ground_truth_amend(
                series=series,
                content=upload.read(),
                file_name=upload.name,
                author=request.user,
                justification=given.validated_data["justification"],
            )
        except ScoringError as error:
            raise ApiError.from_scoring_error(error, field="file") from error
        rescoring = version_rescoring(version=amendment.version)
        body = {
            "version": VersionSerializer(amendment.version, context={"request": request}).data,
            "diff": amendment.diff,
            "rescoring": {"id": rescoring.pk, "total": rescoring.total} if rescoring else None,
        }
        return Response(body, status=status.HTTP_201_CREATED)


class RescoringDetailView(ApiView):
    permission_classes = (IsAuthenticated, IsReviewer)

    @extend_schema(
        tags=[TAG],
        summary="Progress of a re-scoring, with each affected BS's figures before and after",
        responses=RescoringSerializer,
    )
    def get(self, request: Request, pk: int) -> Response:
        rescoring = get_object_or_404(Rescoring.objects.select_related("version__series"), pk=pk)
        return Response(_rescoring_json(rescoring))
