"""Benchmark Solutions in the API: what the submission form and the BS page do, through the
same services (`submissions.services`) and selectors (`submissions.selectors`).

Who sees what is the selectors' answer everywhere, lists included: a draft is its owner's
only, a hidden BS its owner's, the reviewers' and the curators', a published one everyone's;
anything else is a 404, whether it exists or not. Who may change what is the services' answer
(403 `permission_denied` for another user's BS, 409 when the state does not allow it).

Creating a BS (`POST /api/v1/solutions/`) takes one multipart request:

- `details`: a JSON object (items 1–4, 9, 15 and the choices; see `SolutionDetailsSerializer`), with
  `"draft": false` (the default) to submit at once, all or nothing
  (`submission_create_complete`), or `"draft": true` for a private draft to fill file by file
  (`submission_create_draft`, all or nothing too);
- one file field per item, named by the item (`trajectory`, `rec`, `algorithm`, ...);
- SLE localization runs as file fields `sle_run_0`, `sle_run_1`, … with a JSON field
  `sle_runs` = `[{"dataset": "...", "kidnap": 1235676452.20854}, ...]` in the same order:
  entry i describes file `sle_run_i`.

A refused file is answered 400 `bad_file` with its field, file, line and reason, and the
message the form shows (`file:line: reason`); nothing of the request is stored.
"""

from __future__ import annotations

import hashlib
import json
import math
import re
from collections.abc import Mapping

from django.conf import settings
from django.core.files.uploadedfile import UploadedFile
from django.http import FileResponse, Http404
from django.template.defaultfilters import pluralize
from django.urls import reverse
from drf_spectacular.types import OpenApiTypes
from drf_spectacular.utils import (
    OpenApiParameter,
    OpenApiResponse,
    extend_schema,
    extend_schema_field,
)
from rest_framework import exceptions, serializers, status
from rest_framework.generics import GenericAPIView
from rest_framework.pagination import PageNumberPagination
from rest_framework.parsers import FormParser, MultiPartParser
from rest_framework.permissions import IsAuthenticated
from rest_framework.request import Request
from rest_framework.response import Response

from catalog.models import BPInstance, PoseSource, pose_source_name
from groundtruth.models import GroundTruthKind
from portal.api import ApiView, NoNulMixin
from portal.api.errors import ApiError, ErrorSerializer
from portal.api.parsers import JSONError, JSONParser, JSONTooLarge, json_loads
from scoring.engine.errors import ScoringError
from scoring.engine.uploads import safe_display_name
from scoring.models import Score
from scoring.selectors import current_scores, headline_scores, source_rank, submission_scores
from submissions.downloads import item_attachment, run_attachment
from submissions.models import (
    Item,
    LocalizationRun,
    RTSource,
    Status,
    Submission,
    SubmissionFile,
)
from submissions.selectors import (
    ListedStatus,
    SubmissionFilters,
    SubmittedOrder,
    SubmitterNotPublic,
    quota_of,
    submission_get,
    submissions_list,
)
from submissions.services import (
    Details,
    IdempotencyKey,
    RequestAnswered,
    RunUpload,
    Upload,
    missing_items,
    request_key_answer,
    submission_copy,
    submission_create_complete,
    submission_create_draft,
    submission_delete_draft,
    submission_file_attach,
    submission_hide,
    submission_publish,
    submission_quota_check,
    submission_run_attach,
    submission_submit,
    submission_update,
)

TAG = "solutions"
RUN_FIELD = re.compile(r"sle_run_(0|[1-9][0-9]{0,3})")
TEXT_FIELDS = ("details", "sle_runs")
MEASURE_ORDER = ("ate", "rpe", "me", "sle", "rec")


# --------------------------------------------------------------------------------------------
# Input


class _Finite(serializers.FloatField):
    def to_internal_value(self, data: object) -> float:
        value = super().to_internal_value(data)
        if not math.isfinite(value):
            raise serializers.ValidationError("a finite number is required")
        return value


class ContactSerializer(serializers.Serializer):
    name = serializers.CharField(allow_blank=True, max_length=150)
    email = serializers.EmailField(allow_blank=True)


class RTSerializer(serializers.Serializer):
    source = serializers.ChoiceField(
        choices=RTSource.values, help_text="Item 15: how RT(1st pose → GT frame) was found."
    )
    x = _Finite(required=False, allow_null=True, default=None, help_text="m (source value)")
    y = _Finite(required=False, allow_null=True, default=None, help_text="m (source value)")
    theta = _Finite(required=False, allow_null=True, default=None, help_text="rad")


class _Strict(serializers.Serializer):
    """Unknown keys are refused (a typo is not silently ignored)."""

    def to_internal_value(self, data: object) -> dict[str, object]:
        if isinstance(data, dict):
            unknown = sorted(set(data) - set(self.fields))
            if unknown:
                raise serializers.ValidationError(
                    {unknown[0]: f"unknown field; known: {', '.join(self.fields)}"}
                )
        return super().to_internal_value(data)


class SolutionDetailsSerializer(_Strict):
    """Items 1–4, 9, 15 and the choices: what the form's Details, Method and Map steps ask.
    The rules (a title, an author, streams that fit the BP, ...) are the services'."""

    title = serializers.CharField(max_length=200, allow_blank=True, help_text="Item 1.")
    authors = serializers.ListField(
        child=serializers.CharField(allow_blank=True, max_length=200), help_text="Item 2."
    )
    corresponding = ContactSerializer(help_text="Item 3: the corresponding author.")
    faculty = ContactSerializer(
        allow_null=True, required=False, default=None, help_text="Item 3: a faculty person."
    )
    bp = serializers.CharField(help_text="Item 4: the BP's key, e.g. laser.")
    dataset = serializers.CharField(help_text="Item 4: the dataset's key.")
    sensors = serializers.ListField(
        child=serializers.CharField(max_length=40), help_text="The sensor streams used (keys)."
    )
    scale_known = serializers.BooleanField(default=True)
    features_derived = serializers.BooleanField(default=False, help_text="Item 12 applies.")
    trajectory_interpolated = serializers.BooleanField(default=False, help_text="Item 14.")
    rt = RTSerializer(required=False, default=None, allow_null=True)
    mapping_gt_version = serializers.IntegerField(
        required=False,
        allow_null=True,
        default=None,
        min_value=1,
        max_value=2**31 - 1,
        help_text="Item 9: the number of the location's mappingGT version.",
    )

    def validate(self, data: dict[str, object]) -> dict[str, object]:
        instance = (
            BPInstance.objects.select_related("bp", "dataset__location")
            .filter(bp__key=data["bp"], dataset__key=data["dataset"])
            .first()
        )
        if instance is None:
            raise serializers.ValidationError(
                {"bp": f"no BP instance {data['bp']} on {data['dataset']}"}
            )
        data["instance"] = instance
        return data


class NewSolutionDetailsSerializer(SolutionDetailsSerializer):
    draft = serializers.BooleanField(
        default=False, help_text="true: a private draft; false: submit now, all or nothing."
    )


class RunSpecSerializer(_Strict):
    dataset = serializers.CharField(help_text="Another dataset of the BS's location.")
    kidnap = _Finite(help_text="The kidnap timestamp the run starts at (Unix seconds).")


class RunUploadSerializer(serializers.Serializer):
    file = serializers.FileField(allow_empty_file=True, help_text="The localization trajectory.")
    dataset = serializers.CharField()
    kidnap = _Finite()


class FileUploadSerializer(serializers.Serializer):
    # Empty files go on to the services, which say "file:1: the file is empty" (as the form).
    file = serializers.FileField(allow_empty_file=True)


# For the schema: the multipart fields of a new BS.
NewSolutionSerializer = type(
    "NewSolutionSerializer",
    (serializers.Serializer,),
    {
        "__module__": __name__,
        "__doc__": "A new BS: its details, a file per item, its SLE runs.",
        "details": serializers.CharField(
            help_text="A JSON object: the fields of SolutionDetails, and draft (boolean)."
        ),
        **{
            item.value: serializers.FileField(required=False, help_text=f"Item {item.label}.")
            for item in Item
        },
        "sle_runs": serializers.CharField(
            required=False,
            help_text='JSON: [{"dataset": "...", "kidnap": 1235676452.20854}, ...]; entry i '
            "describes the file field sle_run_i.",
        ),
        "sle_run_0": serializers.FileField(
            required=False, help_text="The first SLE run's file (then sle_run_1, ...)."
        ),
    },
)


def _json_value(request: Request, name: str) -> object:
    """A JSON field of the request: parsed already (a JSON body), or text (multipart; a file
    part is read too, for `-F details=@details.json`, never more than one byte past
    API_JSON_MAX_BYTES: 413 above)."""
    if name in request.FILES:
        limit = settings.API_JSON_MAX_BYTES
        value = request.FILES[name].read(limit + 1).decode("utf-8", errors="replace")
    else:
        value = request.data.get(name)
    if isinstance(value, str):
        try:
            return json_loads(value)
        except JSONTooLarge:
            raise ApiError(
                f"{name}: above the limit of {settings.API_JSON_MAX_BYTES} bytes of JSON",
                field=name,
                code="too_large",
                status_code=413,
            ) from None
        except JSONError as error:
            raise ApiError(f"{name}: not accepted as JSON ({error})", field=name) from None
    return value


def _sle_runs_value(request: Request) -> object:
    """The sle_runs field's JSON (read once: a file part cannot be read again)."""
    return _json_value(request, "sle_runs") if "sle_runs" in request.data else []


def _validated(serializer: serializers.Serializer) -> dict[str, object]:
    serializer.is_valid(raise_exception=True)
    return serializer.validated_data


def _details_of(data: dict[str, object]) -> Details:
    faculty = data.get("faculty") or {}
    rt = data.get("rt") or {"source": RTSource.FIT_TRAJECTORY}
    values = (rt.get("x"), rt.get("y"), rt.get("theta"))
    given = rt["source"] == RTSource.VALUE and None not in values
    return Details(
        bp_instance=data["instance"],
        title=data["title"],
        authors=list(data["authors"]),
        corresponding_name=data["corresponding"]["name"],
        corresponding_email=data["corresponding"]["email"],
        faculty_name=faculty.get("name", ""),
        faculty_email=faculty.get("email", ""),
        sensor_streams=list(data["sensors"]),
        scale_known=data["scale_known"],
        features_derived=data["features_derived"],
        trajectory_interpolated=data["trajectory_interpolated"],
        rt_source=rt["source"],
        rt_value=values if given else None,
        mapping_gt_version=data.get("mapping_gt_version"),
    )


def details_json(submission: Submission) -> dict[str, object]:
    """A BS's details in the shape SolutionDetailsSerializer reads (for GET and PATCH)."""
    version = submission.mapping_gt_version
    faculty = None
    if submission.faculty_name or submission.faculty_email:
        faculty = {"name": submission.faculty_name, "email": submission.faculty_email}
    return {
        "title": submission.title,
        "authors": list(submission.authors),
        "corresponding": {
            "name": submission.corresponding_name,
            "email": submission.corresponding_email,
        },
        "faculty": faculty,
        "bp": submission.bp_instance.bp.key,
        "dataset": submission.bp_instance.dataset.key,
        "sensors": sorted(stream.key for stream in submission.sensor_streams.all()),
        "scale_known": submission.scale_known,
        "features_derived": submission.features_derived,
        "trajectory_interpolated": submission.trajectory_interpolated,
        "rt": {
            "source": submission.rt_source,
            "x": submission.rt_x,
            "y": submission.rt_y,
            "theta": submission.rt_theta,
        },
        "mapping_gt_version": version.number if version is not None else None,
    }


def _received(upload: UploadedFile, item: str, field: str) -> Upload:
    """Upload.received, a refusal answered naming the request's field."""
    try:
        return Upload.received(upload, limit_item=item)
    except ScoringError as error:
        raise ApiError.from_scoring_error(error, field=field) from error


def _create_uploads(
    request: Request, specs: object
) -> tuple[dict[str, Upload], list[RunUpload], dict[str, str]]:
    """The item files and SLE runs (`specs`: the sle_runs field's JSON) of a new BS, and
    which field each file name came from."""
    for name in request.data:
        if name not in TEXT_FIELDS and name not in request.FILES:
            raise ApiError(
                f"{name}: unknown field; give details, sle_runs, a file per item "
                f"({', '.join(Item.values)}) and sle_run_0, sle_run_1, …",
                field=name,
            )
    run_files: dict[int, object] = {}
    files: dict[str, Upload] = {}
    fields: dict[str, str] = {}
    for name in request.FILES:
        if name in TEXT_FIELDS:
            continue
        uploads = request.FILES.getlist(name)
        if len(uploads) != 1:
            raise ApiError(f"{name}: give one file, not {len(uploads)}", field=name)
        match = RUN_FIELD.fullmatch(name)
        if match:
            run_files[int(match.group(1))] = uploads[0]
        elif name in Item.values:
            files[name] = _received(uploads[0], name, name)
            fields.setdefault(safe_display_name(uploads[0].name), name)
        else:
            raise ApiError(
                f"{name}: unknown item; items are {', '.join(Item.values)}, SLE runs "
                "sle_run_0, sle_run_1, …",
                field=name,
            )
    if not isinstance(specs, list):
        raise ApiError("sle_runs: a JSON list of {dataset, kidnap}", field="sle_runs")
    given = RunSpecSerializer(data=specs, many=True)
    if not given.is_valid():
        raise exceptions.ValidationError({"sle_runs": given.errors})
    if sorted(run_files) != list(range(len(specs))):
        raise ApiError(
            f"sle_runs describes {len(specs)} run{pluralize(len(specs))}: give the files "
            f"sle_run_0 … sle_run_{len(specs) - 1} (got {len(run_files)})"
            if specs
            else f"{len(run_files)} SLE run files without sle_runs to describe them",
            field="sle_runs",
        )
    runs = []
    for index, spec in enumerate(given.validated_data):
        name = f"sle_run_{index}"
        upload = _received(run_files[index], Item.TRAJECTORY, name)
        fields.setdefault(safe_display_name(run_files[index].name), name)
        runs.append(RunUpload(dataset=spec["dataset"], kidnap=spec["kidnap"], upload=upload))
    return files, runs, fields


IDEMPOTENCY_HEADER = "Idempotency-Key"
IDEMPOTENCY_KEY_MAX_CHARS = 255
PRINTABLE_ASCII = re.compile(r"[\x20-\x7e]*")


def _idempotency_key(request: Request) -> str | None:
    """The request's Idempotency-Key (None without one); a malformed one is a 400."""
    key = request.headers.get(IDEMPOTENCY_HEADER)
    if key is None:
        return None
    problem = None
    if not key:
        problem = "empty"
    elif len(key) > IDEMPOTENCY_KEY_MAX_CHARS:
        problem = f"{len(key)} characters, above the limit of {IDEMPOTENCY_KEY_MAX_CHARS}"
    else:
        odd = PRINTABLE_ASCII.match(key).end()
        if odd < len(key):
            problem = f"character {odd + 1} is U+{ord(key[odd]):04X}, not printable ASCII"
    if problem:
        raise ApiError(
            f"{IDEMPOTENCY_HEADER}: {problem}; send printable ASCII of at most "
            f"{IDEMPOTENCY_KEY_MAX_CHARS} characters, e.g. a uuid4, one per submission",
            field=IDEMPOTENCY_HEADER,
        )
    return key


def _fingerprint(details: object, specs: object, sha256s: Mapping[str, str]) -> str:
    """What makes a creating request the same request: its details and SLE runs (as
    parsed JSON, so spacing and key order do not count) and each file field's sha256."""
    canonical = json.dumps(
        {"details": details, "sle_runs": specs, "files": dict(sha256s)},
        sort_keys=True,
        separators=(",", ":"),
    )
    return hashlib.sha256(canonical.encode()).hexdigest()


def _received_sha256s(request: Request) -> dict[str, str]:
    """Each file field's sha256, streamed from the received upload (nothing else read)."""
    sha256s = {}
    for name in request.FILES:
        if name in TEXT_FIELDS:
            continue
        digest = hashlib.sha256()
        for upload in request.FILES.getlist(name):
            for chunk in upload.chunks():
                digest.update(chunk)
        sha256s[name] = digest.hexdigest()
    return sha256s


def _read_sha256s(files: Mapping[str, Upload], runs: list[RunUpload]) -> dict[str, str]:
    """Each file field's sha256, from the uploads `_create_uploads` took (as _received_sha256s)."""
    sha256s = {item: upload.sha256() for item, upload in files.items()}
    for index, run in enumerate(runs):
        sha256s[f"sle_run_{index}"] = run.upload.sha256()
    return sha256s


# --------------------------------------------------------------------------------------------
# Output


class ItemFileSerializer(serializers.Serializer):
    name = serializers.CharField(help_text="The file name the submitter gave.")
    size = serializers.IntegerField()
    sha256 = serializers.CharField()
    content_type = serializers.CharField(help_text="As detected from the content.")
    uploaded_at = serializers.DateTimeField()
    download_url = serializers.URLField()


class RunSerializer(serializers.Serializer):
    id = serializers.IntegerField()
    dataset = serializers.CharField()
    kidnap = serializers.FloatField()
    name = serializers.CharField()
    size = serializers.IntegerField()
    sha256 = serializers.CharField()
    download_url = serializers.URLField()


class MissingSerializer(serializers.Serializer):
    item = serializers.CharField()
    reason = serializers.CharField()


class GTVersionRefSerializer(serializers.Serializer):
    series = serializers.IntegerField()
    number = serializers.IntegerField()
    id = serializers.IntegerField()
    kind = serializers.CharField(help_text="corners, pose, relations or kidnaps.")
    source = serializers.CharField(help_text="The poseGT source (pose only, else empty).")
    subject = serializers.CharField(help_text="The dataset (or, for corners, the location).")
    label = serializers.CharField(
        help_text="The version named for people: `Bicocca_2009-02-25b GT-extended poseGT v1`."
    )


SCORE_SCHEMA = {
    "type": "object",
    "description": "The engine's summary exactly as `python -m scoring` prints it, with "
    "what the score was computed against. `error` says why a measure could not be computed "
    "(its summary keys are then absent).",
    "properties": {
        "gt_source": {"type": "string", "nullable": True},
        "gt_source_name": {
            "type": "string",
            "nullable": True,
            "description": "The source as RAWSEEDS names it: GROUNDTRUTH, GT-extended, RTK-GPS.",
        },
        "gt_versions": {
            "type": "array",
            "items": {
                "type": "object",
                "properties": {
                    "series": {"type": "integer"},
                    "number": {"type": "integer"},
                    "id": {"type": "integer"},
                    "kind": {"type": "string"},
                    "source": {"type": "string"},
                    "subject": {"type": "string"},
                    "label": {"type": "string"},
                },
                "required": ["series", "number", "id", "kind", "source", "subject", "label"],
            },
        },
        "engine_version": {"type": "string"},
        "score_id": {"type": "integer"},
        "error": {"type": "string", "nullable": True},
        "arrays_url": {"type": "string", "format": "uri"},
    },
    "required": ["gt_versions", "engine_version", "score_id", "error", "arrays_url"],
    "additionalProperties": True,
}


class ScoreHistorySerializer(serializers.Serializer):
    score_id = serializers.IntegerField()
    measure = serializers.CharField()
    gt_source = serializers.CharField(allow_blank=True)
    gt_versions = GTVersionRefSerializer(many=True)
    engine_version = serializers.CharField()
    headline = serializers.BooleanField()
    current = serializers.BooleanField(
        help_text="Against the current version of every GT series it used: the score "
        "`scores_by_source` shows for its measure and poseGT source (any source)."
    )
    ok = serializers.BooleanField()
    created_at = serializers.DateTimeField()
    arrays_url = serializers.URLField()


def _absolute(request: Request | None, url: str) -> str:
    return request.build_absolute_uri(url) if request is not None else url


# How people name a poseGT source (the RAWSEEDS file it comes from).
_SOURCE_NAMES = {
    PoseSource.GROUNDTRUTH: "GROUNDTRUTH",
    PoseSource.GPS: "RTK-GPS",
    PoseSource.EXTENDED: "GT-extended",
}
_KIND_NAMES = {
    GroundTruthKind.CORNERS: "mappingGT corners",
    GroundTruthKind.POSE: "poseGT",
    GroundTruthKind.RELATIONS: "RPE relations",
    GroundTruthKind.KIDNAPS: "SLE kidnap timestamps",
}


def _versions(score: object) -> list[dict[str, object]]:
    """The GT versions a score was computed against: ids, and what each is in words."""
    refs = []
    for version in sorted(score.gt_versions.all(), key=lambda v: (v.series.kind, v.pk)):
        series = version.series
        subject = series.subject.key if series.subject is not None else ""
        what = " ".join(
            part
            for part in (subject, _SOURCE_NAMES.get(series.source, series.source))
            if part
        )
        refs.append(
            {
                "series": version.series_id,
                "number": version.number,
                "id": version.pk,
                "kind": series.kind,
                "source": series.source,
                "subject": subject,
                "label": f"{what} {_KIND_NAMES.get(series.kind, series.kind)} v{version.number}",
            }
        )
    return refs


def _arrays_url(request: Request | None, score: object) -> str:
    url = reverse("api:score-arrays", args=[score.submission_id, score.pk])
    return _absolute(request, url)


class SolutionSummarySerializer(serializers.Serializer):
    id = serializers.IntegerField()
    title = serializers.CharField()
    authors = serializers.ListField(child=serializers.CharField())
    status = serializers.ChoiceField(choices=Status.values)
    published = serializers.BooleanField()
    bp = serializers.CharField(source="bp_instance.bp.key")
    dataset = serializers.CharField(source="bp_instance.dataset.key")
    location = serializers.CharField(source="bp_instance.dataset.location.key")
    created_at = serializers.DateTimeField()
    updated_at = serializers.DateTimeField()
    submitted_at = serializers.DateTimeField(allow_null=True)
    scored_at = serializers.DateTimeField(allow_null=True)
    is_owner = serializers.SerializerMethodField()
    url = serializers.SerializerMethodField(help_text="This BS in the API.")
    page_url = serializers.SerializerMethodField(help_text="Its page in the portal.")

    def get_is_owner(self, submission: Submission) -> bool:
        request = self.context.get("request")
        user = getattr(request, "user", None)
        return bool(user is not None and user.is_authenticated and submission.owner_id == user.pk)

    def get_url(self, submission: Submission) -> str:
        url = reverse("api:solution", args=[submission.pk])
        return _absolute(self.context.get("request"), url)

    def get_page_url(self, submission: Submission) -> str:
        return _absolute(self.context.get("request"), submission.get_absolute_url())


class SolutionSerializer(SolutionSummarySerializer):
    failure = serializers.CharField(allow_blank=True, help_text="Why scoring failed.")
    failure_notice = serializers.CharField(
        allow_blank=True,
        help_text="A failed BS: the reason, and that it will not be retried (copy it).",
    )
    copied_from = serializers.IntegerField(
        source="copied_from_id", allow_null=True, help_text="The BS this one was copied from."
    )
    current_measure = serializers.CharField(allow_blank=True)
    attempts = serializers.IntegerField()
    details = serializers.SerializerMethodField()
    items = serializers.SerializerMethodField()
    runs = serializers.SerializerMethodField()
    missing = serializers.SerializerMethodField()
    scores = serializers.SerializerMethodField()
    scores_by_source = serializers.SerializerMethodField()
    score_history = serializers.SerializerMethodField()

    @extend_schema_field(SolutionDetailsSerializer)
    def get_details(self, submission: Submission) -> dict[str, object]:
        return details_json(submission)

    @extend_schema_field(serializers.DictField(child=ItemFileSerializer()))
    def get_items(self, submission: Submission) -> dict[str, dict[str, object]]:
        request = self.context.get("request")
        items = {}
        for record in submission.files.all():
            url = reverse("api:solution-file", args=[submission.pk, record.item])
            items[record.item] = ItemFileSerializer(
                {
                    "name": record.original_name,
                    "size": record.size,
                    "sha256": record.sha256,
                    "content_type": record.content_type,
                    "uploaded_at": record.uploaded_at,
                    "download_url": _absolute(request, url),
                }
            ).data
        return {item: items[item] for item in Item.values if item in items}

    @extend_schema_field(RunSerializer(many=True))
    def get_runs(self, submission: Submission) -> list[dict[str, object]]:
        return [
            run_json(run, self.context.get("request"))
            for run in submission.localization_runs.select_related("dataset")
        ]

    @extend_schema_field(MissingSerializer(many=True))
    def get_missing(self, submission: Submission) -> list[dict[str, str]]:
        """What a draft still lacks to be submitted, and why (empty once submitted)."""
        if submission.status != Status.DRAFT:
            return []
        return [{"item": item, "reason": why} for item, why in missing_items(submission)]

    @extend_schema_field({"type": "object", "additionalProperties": SCORE_SCHEMA})
    def get_scores(self, submission: Submission) -> dict[str, dict[str, object]]:
        """The headline score of each measure (the score table's default figures)."""
        request = self.context.get("request")
        scores = {
            measure: score_json(score, request)
            for measure, score in headline_scores(submission).items()
        }
        return {m: scores[m] for m in sorted(scores, key=_measure_rank)}

    @extend_schema_field(
        {
            "type": "object",
            "description": "The current score of each measure against each poseGT source "
            "(ATE against GROUNDTRUTH and GT-extended, ...), by measure then source; ME and "
            "REC, which need no poseGT, under the source \"\".",
            "additionalProperties": {"type": "object", "additionalProperties": SCORE_SCHEMA},
        }
    )
    def get_scores_by_source(self, submission: Submission) -> dict[str, dict[str, object]]:
        request = self.context.get("request")
        current = sorted(
            current_scores(submission_scores(submission)).items(),
            key=lambda item: (_measure_rank(item[0][0]), source_rank(item[0][1])),
        )
        scores: dict[str, dict[str, object]] = {}
        for (measure, source), score in current:
            scores.setdefault(measure, {})[source] = score_json(score, request)
        return scores

    @extend_schema_field(ScoreHistorySerializer(many=True))
    def get_score_history(self, submission: Submission) -> list[dict[str, object]]:
        """Every score of the BS (old ones stay as history after a re-scoring)."""
        request = self.context.get("request")
        history = submission_scores(submission)
        current = {score.pk for score in current_scores(history).values()}
        return ScoreHistorySerializer(
            [
                {
                    "score_id": score.pk,
                    "measure": score.measure,
                    "gt_source": score.gt_source,
                    "gt_versions": _versions(score),
                    "engine_version": score.engine_version,
                    "headline": score.headline,
                    "current": score.pk in current,
                    "ok": score.ok,
                    "created_at": score.created_at,
                    "arrays_url": _arrays_url(request, score),
                }
                for score in history
            ],
            many=True,
        ).data


def score_json(score: Score, request: Request | None) -> dict[str, object]:
    """A score as the API shows it: the engine's summary and what it was computed against."""
    body = dict(score.summary) if isinstance(score.summary, dict) else {}
    body.update(
        gt_source=score.gt_source or body.get("gt_source") or None,
        gt_source_name=pose_source_name(score.gt_source) or None,
        gt_versions=_versions(score),
        engine_version=score.engine_version,
        score_id=score.pk,
        error=score.error or None,
        arrays_url=_arrays_url(request, score),
    )
    return body


def _measure_rank(measure: str) -> int:
    return MEASURE_ORDER.index(measure) if measure in MEASURE_ORDER else len(MEASURE_ORDER)


def run_json(run: LocalizationRun, request: Request | None) -> dict[str, object]:
    url = reverse("api:solution-run", args=[run.submission_id, run.pk])
    return RunSerializer(
        {
            "id": run.pk,
            "dataset": run.dataset.key,
            "kidnap": run.kidnap,
            "name": run.original_name,
            "size": run.size,
            "sha256": run.sha256,
            "download_url": _absolute(request, url),
        }
    ).data


def file_json(record: SubmissionFile, request: Request | None) -> dict[str, object]:
    url = reverse("api:solution-file", args=[record.submission_id, record.item])
    return {
        "item": record.item,
        "name": record.original_name,
        "size": record.size,
        "sha256": record.sha256,
        "content_type": record.content_type,
        "uploaded_at": record.uploaded_at,
        "download_url": _absolute(request, url),
    }


class StoredFileSerializer(ItemFileSerializer):
    item = serializers.ChoiceField(choices=Item.values)


class StatusSerializer(serializers.Serializer):
    id = serializers.IntegerField()
    status = serializers.ChoiceField(choices=Status.values)
    current_measure = serializers.CharField(allow_blank=True, help_text="While scoring.")
    attempts = serializers.IntegerField()
    failure = serializers.CharField(allow_blank=True)
    message = serializers.CharField(
        allow_blank=True,
        help_text="The state in words; for a failed BS the reason, and that no retry is "
        "coming: copy it into a new draft (POST .../copy/), fix it and submit again.",
    )


class QuotaSerializer(serializers.Serializer):
    limit = serializers.IntegerField(help_text="BSs a user may submit per UTC day.")
    used = serializers.IntegerField(help_text="Submitted today, not failed.")
    remaining = serializers.IntegerField()
    resets_at = serializers.DateTimeField(help_text="The next UTC midnight.")


# --------------------------------------------------------------------------------------------
# Views


def _solution(request: Request, pk: int) -> Submission:
    """The BS if the user may see it (SubmissionNotFound → 404 otherwise)."""
    return submission_get(user=request.user, pk=pk)


def _solution_response(request: Request, pk: int, code: int = 200) -> Response:
    submission = submission_get(user=request.user, pk=pk)
    body = SolutionSerializer(submission, context={"request": request}).data
    return Response(body, status=code)


class SolutionPagination(PageNumberPagination):
    page_size = 50
    page_size_query_param = "size"
    max_page_size = 200


class SolutionListView(NoNulMixin, GenericAPIView):
    serializer_class = SolutionSummarySerializer
    pagination_class = SolutionPagination
    parser_classes = (MultiPartParser, FormParser, JSONParser)

    def get_queryset(self) -> object:
        """`submissions_list` for the query string: the reviewer's list's filters."""
        request = self.request
        params = request.query_params
        mine = params.get("mine") in ("1", "true")
        if mine and not request.user.is_authenticated:
            raise exceptions.NotAuthenticated("?mine=1 lists your BSs: authenticate")
        for name, known in (("status", ListedStatus.values), ("order", SubmittedOrder.values)):
            wanted = params.get(name, "")
            if wanted and wanted not in known:
                raise ApiError(
                    f"{name}: {wanted!r}; known: {', '.join(known)}",
                    code="invalid_parameter",
                    field=name,
                )
        filters = SubmissionFilters(
            status=params.get("status", ""),
            bp=params.get("bp", ""),
            dataset=params.get("dataset", ""),
            submitter=params.get("submitter", ""),
            text=params.get("q", ""),
        )
        order = SubmittedOrder(params["order"]) if params.get("order") else None
        try:
            return submissions_list(user=request.user, filters=filters, order=order, mine=mine)
        except SubmitterNotPublic as refused:
            raise ApiError(
                "submitter: only reviewers and curators list BSs by submitter",
                code="invalid_parameter",
                field="submitter",
            ) from refused

    @extend_schema(
        tags=[TAG],
        operation_id="solutions_list",
        summary="The BSs you may see (published ones; yours; every submitted one for reviewers)",
        description=(
            "Reviewers and curators get every submitted BS of every submitter (queued, "
            "scoring, failed, hidden, published) and their own drafts; the filters are the "
            "reviewer's list's (`/solutions/review/`)."
        ),
        responses=SolutionSummarySerializer(many=True),
        parameters=[
            OpenApiParameter(
                "mine", OpenApiTypes.STR, enum=["0", "1"], description="1: only yours, drafts too."
            ),
            OpenApiParameter(
                "status",
                OpenApiTypes.STR,
                enum=ListedStatus.values,
                description=(
                    "A state: hidden is scored and not published; scored is both hidden and "
                    "published."
                ),
            ),
            OpenApiParameter("bp", OpenApiTypes.STR, description="Only this BP (key)."),
            OpenApiParameter("dataset", OpenApiTypes.STR, description="Only this dataset."),
            OpenApiParameter(
                "submitter", OpenApiTypes.STR, description="Only this submitter's (username)."
            ),
            OpenApiParameter(
                "q", OpenApiTypes.STR, description="A text in the title or among the authors."
            ),
            OpenApiParameter(
                "order",
                OpenApiTypes.STR,
                enum=SubmittedOrder.values,
                description="By the date submitted (default: newest created first).",
            ),
        ],
    )
    def get(self, request: Request) -> Response:
        page = self.paginate_queryset(self.get_queryset())
        serializer = SolutionSummarySerializer(page, many=True, context={"request": request})
        return self.get_paginated_response(serializer.data)

    @extend_schema(
        tags=[TAG],
        summary="Create a BS from one multipart request: submitted at once, or a draft",
        description=(
            "Multipart fields: `details` (JSON, see SolutionDetails, plus `draft`), one file "
            "field per item named by the item (`algorithm`, `source_code`, `full_output`, "
            "`output_format`, `features`, `associations`, `feature_procedure`, `trajectory`, "
            "`interpolation`, `rt_explanation`, `rec`, `sle_algorithm`), and SLE runs as file "
            "fields `sle_run_0`, `sle_run_1`, … described by the JSON field `sle_runs` = "
            '`[{"dataset", "kidnap"}, ...]` in the same order.\n\n'
            "With `draft` false the BS is stored and queued for scoring in one transaction, "
            "or nothing is stored (a missing item: 400 `incomplete`); this counts against the "
            "daily submission quota (429 once it is used up). With `draft` true a private "
            "draft is stored with the files given; add files with PUT .../files/{item}/, runs "
            "with POST .../runs/, then POST .../submit/.\n\n"
            "Send an `Idempotency-Key` (a uuid4, one per submission) and retry with the same "
            "key after a 503 or a lost connection: a key this user sent before with the same "
            "request answers that request's 201 again (the same BS, `Idempotent-Replayed: "
            "true`) and stores nothing, for SUBMISSION_REQUEST_KEY_RETENTION_S (a day)."
        ),
        parameters=[
            OpenApiParameter(
                IDEMPOTENCY_HEADER,
                OpenApiTypes.STR,
                OpenApiParameter.HEADER,
                description=(
                    f"1 to {IDEMPOTENCY_KEY_MAX_CHARS} printable ASCII characters (400 "
                    "otherwise), e.g. a uuid4. Each user's keys are their own. The same key "
                    "with other details or files is refused (422 idempotency_key_reused)."
                ),
            )
        ],
        request={"multipart/form-data": NewSolutionSerializer},
        responses={
            201: SolutionSerializer,
            422: OpenApiResponse(
                ErrorSerializer,
                description="The Idempotency-Key came with another request before "
                "(idempotency_key_reused): nothing was stored.",
            ),
        },
    )
    def post(self, request: Request) -> Response:
        if not request.user.is_authenticated:
            raise exceptions.NotAuthenticated()
        key = _idempotency_key(request)
        if "details" not in request.data and "details" not in request.FILES:
            raise ApiError("details: the BS's details (JSON) are required", field="details")
        given = _json_value(request, "details")
        if key is not None:
            # A retry of a request whose answer was lost: the first answer, nothing new (and
            # before the quota, which the first request may have used up).
            first = request_key_answer(
                owner=request.user,
                key=key,
                fingerprint=lambda: _fingerprint(
                    given, _sle_runs_value(request), _received_sha256s(request)
                ),
            )
            if first is not None:
                return _created_response(request, first, replayed=True)
        data = _validated(NewSolutionDetailsSerializer(data=given))
        if not data["draft"]:
            submission_quota_check(user=request.user)  # before any file is read
        specs = _sle_runs_value(request)
        files, runs, fields = _create_uploads(request, specs)
        details = _details_of(data)
        idempotency_key = None
        if key is not None:
            fingerprint = _fingerprint(given, specs, _read_sha256s(files, runs))
            idempotency_key = IdempotencyKey(key=key, fingerprint=fingerprint)
        try:
            create = submission_create_draft if data["draft"] else submission_create_complete
            submission = create(
                owner=request.user,
                details=details,
                files=files,
                runs=runs,
                idempotency_key=idempotency_key,
            )
        except RequestAnswered as answered:  # a concurrent request with the key came first
            return _created_response(request, answered.submission, replayed=True)
        except ScoringError as error:
            raise ApiError.from_scoring_error(error, field=fields.get(error.file)) from error
        return _created_response(request, submission)


def _created_response(request: Request, submission: Submission, *, replayed: bool = False):
    response = _solution_response(request, submission.pk, status.HTTP_201_CREATED)
    response["Location"] = reverse("api:solution", args=[submission.pk])
    if replayed:
        response["Idempotent-Replayed"] = "true"
    return response


class SolutionDetailView(ApiView):
    parser_classes = (JSONParser,)

    @extend_schema(
        tags=[TAG], summary="One BS: details, items, runs and scores", responses=SolutionSerializer
    )
    def get(self, request: Request, pk: int) -> Response:
        return _solution_response(request, pk)

    @extend_schema(
        tags=[TAG],
        summary="Change a draft's details (the keys given replace the stored ones)",
        request=SolutionDetailsSerializer(partial=True),
        responses=SolutionSerializer,
    )
    def patch(self, request: Request, pk: int) -> Response:
        submission = _solution(request, pk)
        if not isinstance(request.data, dict):
            raise ApiError("a JSON object of details is expected")
        merged = {**details_json(submission), **request.data}
        data = _validated(SolutionDetailsSerializer(data=merged))
        submission_update(submission=submission, user=request.user, details=_details_of(data))
        return _solution_response(request, pk)

    @extend_schema(tags=[TAG], summary="Delete a draft", responses={204: None})
    def delete(self, request: Request, pk: int) -> Response:
        submission_delete_draft(submission=_solution(request, pk), user=request.user)
        return Response(status=status.HTTP_204_NO_CONTENT)


class SolutionStatusView(ApiView):
    @extend_schema(
        tags=[TAG],
        summary="A BS's state (poll it while queued or scoring)",
        responses=StatusSerializer,
    )
    def get(self, request: Request, pk: int) -> Response:
        submission = _solution(request, pk)
        return Response(
            {
                "id": submission.pk,
                "status": submission.status,
                "current_measure": submission.current_measure,
                "attempts": submission.attempts,
                "failure": submission.failure,
                "message": submission.failure_notice,
            }
        )


FILE_RESPONSE = OpenApiResponse(
    {"type": "string", "format": "binary"}, description="The file, as an attachment."
)


def _item_or_404(item: str) -> str:
    if item not in Item.values:
        raise Http404(f"no item {item!r}; items: {', '.join(Item.values)}")
    return item


ITEM_PARAMETER = OpenApiParameter(
    "item", OpenApiTypes.STR, OpenApiParameter.PATH, enum=Item.values, description="The item."
)


class _Download:
    """A file answer whatever the Accept header (errors are JSON all the same)."""

    def perform_content_negotiation(self, request: Request, force: bool = False) -> object:
        return super().perform_content_negotiation(request, force=True)


class SolutionFileView(_Download, ApiView):
    parser_classes = (MultiPartParser, FormParser)

    @extend_schema(
        tags=[TAG],
        summary="Download one item's file",
        parameters=[ITEM_PARAMETER],
        responses={(200, "application/octet-stream"): FILE_RESPONSE},
    )
    def get(self, request: Request, pk: int, item: str) -> FileResponse:
        return item_attachment(_solution(request, pk), _item_or_404(item))

    @extend_schema(
        tags=[TAG],
        summary="Store (or replace) one item's file in a draft",
        description="The file is checked by the scoring engine's readers before it is stored: "
        "a refused one is answered bad_file with its line and reason, and not stored.",
        parameters=[ITEM_PARAMETER],
        request={"multipart/form-data": FileUploadSerializer},
        responses=StoredFileSerializer,
    )
    def put(self, request: Request, pk: int, item: str) -> Response:
        submission = _solution(request, pk)
        _item_or_404(item)
        upload = _validated(FileUploadSerializer(data=request.data))["file"]
        try:
            record = submission_file_attach(
                submission=submission,
                user=request.user,
                item=item,
                upload=_received(upload, item, item),
            )
        except ScoringError as error:
            raise ApiError.from_scoring_error(error, field=item) from error
        return Response(StoredFileSerializer(file_json(record, request)).data)


class SolutionRunsView(ApiView):
    parser_classes = (MultiPartParser, FormParser)

    @extend_schema(tags=[TAG], summary="A BS's SLE runs", responses=RunSerializer(many=True))
    def get(self, request: Request, pk: int) -> Response:
        submission = _solution(request, pk)
        runs = submission.localization_runs.select_related("dataset")
        return Response([run_json(run, request) for run in runs])

    @extend_schema(
        tags=[TAG],
        summary="Store one SLE localization run in a draft (replacing the same kidnap's)",
        request={"multipart/form-data": RunUploadSerializer},
        responses={201: RunSerializer},
    )
    def post(self, request: Request, pk: int) -> Response:
        submission = _solution(request, pk)
        data = _validated(RunUploadSerializer(data=request.data))
        upload = _received(data["file"], Item.TRAJECTORY, "file")
        try:
            run = submission_run_attach(
                submission=submission,
                user=request.user,
                run=RunUpload(dataset=data["dataset"], kidnap=data["kidnap"], upload=upload),
            )
        except ScoringError as error:
            raise ApiError.from_scoring_error(error, field="file") from error
        run = LocalizationRun.objects.select_related("dataset").get(pk=run.pk)
        return Response(run_json(run, request), status=status.HTTP_201_CREATED)


class SolutionRunFileView(_Download, ApiView):
    @extend_schema(
        tags=[TAG],
        summary="Download one SLE run's file",
        responses={(200, "application/octet-stream"): FILE_RESPONSE},
    )
    def get(self, request: Request, pk: int, run: int) -> FileResponse:
        return run_attachment(_solution(request, pk), run)


class SolutionSubmitView(ApiView):
    @extend_schema(
        tags=[TAG],
        summary="Submit a draft: it is queued for scoring (counts against the daily quota)",
        request=None,
        responses=SolutionSerializer,
    )
    def post(self, request: Request, pk: int) -> Response:
        submission = _solution(request, pk)
        submission_submit(submission=submission, user=request.user)
        return _solution_response(request, pk)


class SolutionCopyView(ApiView):
    @extend_schema(
        tags=[TAG],
        summary="Copy your failed or scored BS into a new draft (the BS stays as it is)",
        description="The draft has every detail, item file (copied, not shared) and SLE run "
        "of the BS, and `copied_from` names it. Only the BS's owner may copy it (403 for "
        "others who see it); a draft, queued or scoring BS is a conflict (409 not_copyable).",
        request=None,
        responses={201: SolutionSerializer},
    )
    def post(self, request: Request, pk: int) -> Response:
        draft = submission_copy(user=request.user, submission=_solution(request, pk))
        response = _solution_response(request, draft.pk, status.HTTP_201_CREATED)
        response["Location"] = reverse("api:solution", args=[draft.pk])
        return response


class SolutionPublishView(ApiView):
    @extend_schema(
        tags=[TAG],
        summary="Publish a scored BS in the score table (it needs its ATE and REC)",
        request=None,
        responses=SolutionSerializer,
    )
    def post(self, request: Request, pk: int) -> Response:
        submission_publish(submission=_solution(request, pk), user=request.user)
        return _solution_response(request, pk)


class SolutionHideView(ApiView):
    @extend_schema(
        tags=[TAG],
        summary="Hide a BS: out of the score table (reviewers still see it)",
        request=None,
        responses=SolutionSerializer,
    )
    def post(self, request: Request, pk: int) -> Response:
        submission_hide(submission=_solution(request, pk), user=request.user)
        return _solution_response(request, pk)


class QuotaView(ApiView):
    permission_classes = (IsAuthenticated,)

    @extend_schema(tags=[TAG], summary="Your submission quota of today", responses=QuotaSerializer)
    def get(self, request: Request) -> Response:
        quota = quota_of(request.user)
        return Response(
            QuotaSerializer(
                {
                    "limit": quota.limit,
                    "used": quota.used,
                    "remaining": quota.remaining,
                    "resets_at": quota.resets_at,
                }
            ).data
        )
