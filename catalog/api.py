"""The catalog in the API (public, read-only): BPs, datasets, BP instances."""

from __future__ import annotations

from django.db.models import QuerySet
from django.shortcuts import get_object_or_404
from drf_spectacular.types import OpenApiTypes
from drf_spectacular.utils import OpenApiParameter, extend_schema, extend_schema_field
from rest_framework import serializers
from rest_framework.permissions import AllowAny
from rest_framework.request import Request
from rest_framework.response import Response

from catalog import selectors
from catalog.models import BenchmarkProblem, BPInstance, Dataset
from groundtruth.selectors import corner_list_locations, dataset_pose_covers, series_list
from portal.api import ApiView
from portal.api.errors import ApiError
from scoring.admissibility import mandatory_measures_on
from scoring.engine.timespan import Span
from submissions.scoreability import instances_problems

TAG = "catalog"


class _Keys(serializers.ListField):
    """The keys of a many-to-many relation (sensor streams)."""

    child = serializers.CharField()

    def to_representation(self, value: object) -> list[str]:
        return sorted(item.key for item in value.all())


class LocationRefSerializer(serializers.Serializer):
    key = serializers.CharField()
    name = serializers.CharField()
    synthetic = serializers.BooleanField()


class BPSerializer(serializers.ModelSerializer):
    sensor_streams = _Keys(help_text="The BP's sensor streams (keys).")
    mandatory_measures = serializers.ListField(
        child=serializers.CharField(),
        help_text="The BP's admissibility rule: measure keys, or a key with a condition on the "
        "dataset's location: `me?corners` (where it has a mappingGT corner list), "
        "`ate?no-corners` (where it has none). An instance's own list resolves it.",
    )
    recommended_measures = serializers.ListField(child=serializers.CharField())
    instance_count = serializers.IntegerField()

    class Meta:
        model = BenchmarkProblem
        fields = (
            "key",
            "name",
            "description",
            "sensor_streams",
            "any_two_streams",
            "mandatory_measures",
            "recommended_measures",
            "instance_count",
        )


class InstanceSerializer(serializers.Serializer):
    key = serializers.CharField(help_text="`bp/dataset`.")
    bp = serializers.CharField(source="bp.key")
    bp_name = serializers.CharField(source="bp.name")
    dataset = serializers.CharField(source="dataset.key")
    location = serializers.CharField(source="dataset.location.key")
    environment = serializers.CharField(source="dataset.environment")
    mandatory_measures = serializers.SerializerMethodField(
        help_text="The measures a BS of this instance needs a good score of to be admissible: "
        "the BP's rule on this dataset (mapping: ME where the location has a corner list, "
        "else ATE)."
    )

    @extend_schema_field(serializers.ListField(child=serializers.CharField()))
    def get_mandatory_measures(self, instance: BPInstance) -> list[str]:
        # One query for a whole list: the root serializer's context keeps the answer.
        corners = self.context.get("corner_list_locations")
        if corners is None:
            corners = self.context["corner_list_locations"] = corner_list_locations()
        has_corners = instance.dataset.location_id in corners
        return list(mandatory_measures_on(instance.bp, has_corners=has_corners))


class BPDetailSerializer(BPSerializer):
    instances = serializers.SerializerMethodField()

    class Meta(BPSerializer.Meta):
        fields = (*BPSerializer.Meta.fields, "instances")

    @extend_schema_field(InstanceSerializer(many=True))
    def get_instances(self, bp: BenchmarkProblem) -> list[dict[str, object]]:
        return InstanceSerializer(selectors.bp_instances(bp).select_related("bp"), many=True).data


class ComponentSerializer(serializers.Serializer):
    order = serializers.IntegerField(help_text="The robot's number: 1, 2, ...")
    dataset = serializers.CharField(source="dataset.key", help_text="The component dataset.")
    shift_s = serializers.FloatField(
        help_text="Where its first pose falls on the common timeline, seconds (0 for all: "
        "the components start together)."
    )
    range_m = serializers.FloatField(help_text="Its sensing range in the check, metres.")


class ConsistencySerializer(serializers.Serializer):
    verdict = serializers.ChoiceField(
        choices=["consistent", "inconsistent", "unchecked"],
        source="consistency_verdict",
        help_text="The latest check of D4.1's condition (at creation, then at each amendment "
        "of a component's poseGT); unchecked: it could not run (see note).",
    )
    checked_at = serializers.DateTimeField(source="consistency_checked_at", allow_null=True)
    conflicts = serializers.IntegerField(source="consistency_conflicts", allow_null=True)
    window_s = serializers.FloatField(source="consistency_window_s", allow_null=True)
    cell_m = serializers.FloatField(source="consistency_cell_m", allow_null=True)
    note = serializers.CharField(source="consistency_note")


class DatasetSerializer(serializers.ModelSerializer):
    location = LocationRefSerializer()
    sensor_streams = _Keys(help_text="The dataset's sensor streams (keys).")
    pose_sources = serializers.ListField(child=serializers.CharField())
    headline_source = serializers.CharField(
        allow_null=True, help_text="The poseGT source the headline scores use."
    )
    multirobot = serializers.BooleanField(
        help_text="A multi-robot dataset: its components, time-shifted (D4.1)."
    )
    components = ComponentSerializer(
        many=True, help_text="A multi-robot dataset's components in order; empty otherwise."
    )
    consistency = serializers.SerializerMethodField()

    class Meta:
        model = Dataset
        fields = (
            "key",
            "location",
            "environment",
            "duration_s",
            "description",
            "sensor_streams",
            "pose_sources",
            "headline_source",
            "synthetic",
            "multirobot",
            "components",
            "consistency",
        )

    @extend_schema_field(ConsistencySerializer(allow_null=True))
    def get_consistency(self, dataset: Dataset) -> dict[str, object] | None:
        """A multi-robot dataset's latest verdict of D4.1's check; null for a session."""
        return ConsistencySerializer(dataset).data if dataset.multirobot else None


class SeriesRefSerializer(serializers.Serializer):
    id = serializers.IntegerField()
    kind = serializers.CharField()
    source = serializers.CharField()
    current_version = serializers.IntegerField(source="current_number", allow_null=True)


class DatasetInstanceSerializer(InstanceSerializer):
    cannot_be_scored = serializers.SerializerMethodField(
        help_text="Why no BS of this instance can be scored yet (ground truth its mandatory "
        "measures need is missing), as the portal's review page says it; null when it can."
    )

    @extend_schema_field(serializers.CharField(allow_null=True))
    def get_cannot_be_scored(self, instance: BPInstance) -> str | None:
        return self.context["cannot_be_scored"].get(instance.pk)


class PoseCoverSerializer(serializers.Serializer):
    source = serializers.CharField(help_text="The poseGT source: groundtruth, gps, extended.")
    label = serializers.CharField()
    start = serializers.FloatField(source="span.start", help_text="Unix seconds.")
    end = serializers.FloatField(source="span.end", help_text="Unix seconds.")
    segments = serializers.ListField(
        child=serializers.ListField(child=serializers.FloatField(), min_length=3, max_length=3),
        help_text="Covered segments [first, last, poses]: runs of poseGT timestamps no more "
        "than 1 s apart (Unix seconds).",
    )


class TimeSpanSerializer(serializers.Serializer):
    start = serializers.FloatField(help_text="The first pose of the dataset's poseGTs, Unix s.")
    end = serializers.FloatField(help_text="The last pose of the dataset's poseGTs, Unix s.")
    pose_ground_truth = PoseCoverSerializer(
        many=True, help_text="The current poseGT of each source, the headline (ATE's) first."
    )


class DatasetDetailSerializer(DatasetSerializer):
    instances = serializers.SerializerMethodField()
    ground_truth = serializers.SerializerMethodField()
    time_span = serializers.SerializerMethodField()

    class Meta(DatasetSerializer.Meta):
        fields = (*DatasetSerializer.Meta.fields, "instances", "ground_truth", "time_span")

    @extend_schema_field(DatasetInstanceSerializer(many=True))
    def get_instances(self, dataset: Dataset) -> list[dict[str, object]]:
        instances = list(selectors.dataset_instances(dataset).select_related("dataset__location"))
        context = {"cannot_be_scored": instances_problems(instances)}
        return DatasetInstanceSerializer(instances, many=True, context=context).data

    @extend_schema_field(TimeSpanSerializer(allow_null=True))
    def get_time_span(self, dataset: Dataset) -> dict[str, object] | None:
        """What `rawseeds-portal validate` checks a trajectory's and a REC's times against
        (null while the dataset has no poseGT)."""
        covers = dataset_pose_covers(dataset)
        span = Span.union([cover.span for cover in covers])
        if span is None:
            return None
        return TimeSpanSerializer(
            {"start": span.start, "end": span.end, "pose_ground_truth": covers}
        ).data

    @extend_schema_field(SeriesRefSerializer(many=True))
    def get_ground_truth(self, dataset: Dataset) -> list[dict[str, object]]:
        """The dataset's series and its location's corner list."""
        order = ("kind", "source", "pk")
        series = [
            *series_list(dataset=dataset).order_by(*order),
            *series_list(location=dataset.location).order_by(*order),
        ]
        return SeriesRefSerializer(series, many=True).data


# --------------------------------------------------------------------------------------------
# Views


class BPListView(ApiView):
    permission_classes = (AllowAny,)

    @extend_schema(
        tags=[TAG],
        summary="The BPs of D4.1: the 7 SLAM BPs, mapping, localization, the 2 multi-robot BPs",
        responses=BPSerializer(many=True),
    )
    def get(self, request: Request) -> Response:
        bps = selectors.bp_list().order_by("order", "key")  # an annotation drops Meta.ordering
        return Response(BPSerializer(bps, many=True).data)


class BPDetailView(ApiView):
    permission_classes = (AllowAny,)

    @extend_schema(tags=[TAG], summary="One BP with its instances", responses=BPDetailSerializer)
    def get(self, request: Request, key: str) -> Response:
        bp = get_object_or_404(selectors.bp_list(), key=key)
        return Response(BPDetailSerializer(bp).data)


class DatasetListView(ApiView):
    permission_classes = (AllowAny,)

    @extend_schema(tags=[TAG], summary="The datasets", responses=DatasetSerializer(many=True))
    def get(self, request: Request) -> Response:
        return Response(DatasetSerializer(selectors.dataset_list(), many=True).data)


class DatasetDetailView(ApiView):
    permission_classes = (AllowAny,)

    @extend_schema(
        tags=[TAG],
        summary="One dataset with its BP instances and ground-truth series",
        responses=DatasetDetailSerializer,
    )
    def get(self, request: Request, key: str) -> Response:
        dataset = get_object_or_404(selectors.dataset_list(), key=key)
        return Response(DatasetDetailSerializer(dataset).data)


def _catalog_filter(request: Request, name: str, queryset: QuerySet) -> str:
    value = request.query_params.get(name, "").strip()
    if value and not queryset.filter(key=value).exists():
        raise ApiError(f"{name}: no {name} {value!r}", code="invalid_parameter", field=name)
    return value


class InstanceListView(ApiView):
    permission_classes = (AllowAny,)

    @extend_schema(
        tags=[TAG],
        summary="BP instances (a BP on a dataset), optionally of one BP or dataset",
        parameters=[
            OpenApiParameter("bp", OpenApiTypes.STR, description="A BP key, e.g. laser."),
            OpenApiParameter("dataset", OpenApiTypes.STR, description="A dataset key."),
        ],
        responses=InstanceSerializer(many=True),
    )
    def get(self, request: Request) -> Response:
        bp = _catalog_filter(request, "bp", BenchmarkProblem.objects.all())
        dataset = _catalog_filter(request, "dataset", Dataset.objects.all())
        instances = BPInstance.objects.select_related("bp", "dataset__location")
        if bp:
            instances = instances.filter(bp__key=bp)
        if dataset:
            instances = instances.filter(dataset__key=dataset)
        return Response(InstanceSerializer(instances, many=True).data)
