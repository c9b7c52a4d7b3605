"""The solutions API's views: each translates HTTP to a service or a selector and back."""

from __future__ import annotations

from django.http import FileResponse, Http404
from django.urls import reverse
from drf_spectacular.types import OpenApiTypes
from drf_spectacular.utils import (
    OpenApiParameter,
    OpenApiResponse,
    extend_schema,
)
from rest_framework import exceptions, status
from rest_framework.generics import GenericAPIView
from rest_framework.pagination import PageNumberPagination
from rest_framework.parsers import FormParser, MultiPartParser
from rest_framework.permissions import IsAuthenticated
from rest_framework.request import Request
from rest_framework.response import Response

from portal.api import ApiView, NoNulMixin
from portal.api.errors import ApiError, ErrorSerializer
from portal.api.parsers import JSONParser
from scoring.engine.errors import ScoringError
from submissions.api.inputs import (
    IDEMPOTENCY_HEADER,
    IDEMPOTENCY_KEY_MAX_CHARS,
    TAG,
    FileUploadSerializer,
    NewSolutionDetailsSerializer,
    NewSolutionSerializer,
    RunUploadSerializer,
    SolutionDetailsSerializer,
    created_fields,
    details_json,
    details_of,
    field_sha256s,
    idempotency_key_of,
    json_field,
    received_fields,
    request_fingerprint,
    request_robots,
    request_specs,
    request_uploads,
    robots_field,
    upload_received,
    validated_data_of,
)
from submissions.api.outputs import (
    QuotaSerializer,
    RunSerializer,
    SolutionSerializer,
    SolutionSummarySerializer,
    StatusSerializer,
    StoredFileSerializer,
    file_json,
    run_json,
    runs_json,
)
from submissions.downloads import item_attachment, robot_attachment, run_attachment
from submissions.models import (
    Item,
    LocalizationRun,
    Submission,
)
from submissions.selectors import (
    ListedStatus,
    SubmissionFilters,
    SubmittedOrder,
    quota_of,
    submission_get,
    submissions_list,
)
from submissions.services import (
    IdempotencyKey,
    RequestAnswered,
    RunUpload,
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
        # A submitter asked for by a user who is no reviewer: SubmitterNotPublic, 400.
        return submissions_list(user=request.user, filters=filters, order=order, mine=mine)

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
        key = idempotency_key_of(request)
        if "details" not in request.data and "details" not in request.FILES:
            raise ApiError("details: the BS's details (JSON) are required", field="details")
        given = json_field(request, "details")
        if key is not None:
            # A retry of a request whose answer was lost: the first answer, nothing new (and
            # before the quota, which the first request may have used up).
            first = request_key_answer(
                owner=request.user,
                key=key,
                fingerprint=lambda: request_fingerprint(
                    given, request_specs(request), field_sha256s(received_fields(request))
                ),
            )
            if first is not None:
                return _created_response(request, first, replayed=True)
        data = validated_data_of(NewSolutionDetailsSerializer(data=given))
        if not data["draft"]:
            submission_quota_check(user=request.user)  # before any file is read
        specs = request_specs(request)
        runs_spec = specs["sle_runs"] if isinstance(specs, dict) else specs
        files, runs, fields = request_uploads(request, runs_spec)
        robots = request_robots(request, robots_field(request), fields)
        details = details_of(data)
        idempotency_key = None
        if key is not None:
            sha256s = field_sha256s(created_fields(files, runs, robots))
            fingerprint = request_fingerprint(given, specs, sha256s)
            idempotency_key = IdempotencyKey(key=key, fingerprint=fingerprint)
        try:
            create = submission_create_draft if data["draft"] else submission_create_complete
            submission = create(
                owner=request.user,
                details=details,
                files=files,
                runs=runs,
                robots=robots,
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
        data = validated_data_of(SolutionDetailsSerializer(data=merged))
        submission_update(submission=submission, user=request.user, details=details_of(data))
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
        upload = validated_data_of(FileUploadSerializer(data=request.data))["file"]
        try:
            record = submission_file_attach(
                submission=submission,
                user=request.user,
                item=item,
                upload=upload_received(upload, item, item),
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
        return Response(runs_json(runs, request))

    @extend_schema(
        tags=[TAG],
        summary="Store one SLE localization run in a draft (replacing the same kidnap's)",
        request={"multipart/form-data": RunUploadSerializer},
        responses={201: RunSerializer},
    )
    def post(self, request: Request, pk: int) -> Response:
        submission = _solution(request, pk)
        data = validated_data_of(RunUploadSerializer(data=request.data))
        upload = upload_received(data["file"], Item.TRAJECTORY, "file")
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


class SolutionRobotFileView(_Download, ApiView):
    @extend_schema(
        tags=[TAG],
        summary="Download one robot's trajectory of a multi-robot BS (R1 is 1)",
        responses={(200, "application/octet-stream"): FILE_RESPONSE},
    )
    def get(self, request: Request, pk: int, robot: int) -> FileResponse:
        return robot_attachment(_solution(request, pk), robot)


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
