"""The API's one error shape, and where it is documented in the schema.

Every error answer of /api/v1/ is::

    {"error": {"code": "...", "message": "...", "field": ..., "file": ..., "line": ...,
               "reason": ...}}

and, when a BS's details break several rules, `"errors": [{"field", "message"}, ...]` with
every one of them (the form shows the same list, each beside its field).

`code` is machine-readable, `message` is the text the portal's pages show for the same error
(a refused file: `file:line: reason`, exactly as the form prints it), `field` names the input
concerned (a details key such as `title` or `rt.x`, an item such as `trajectory`, `sle_runs`,
`sle_run_2`, a query parameter of the score table), and `file`, `line`, `reason` are set when a
file was refused. `exception_handler` (DRF's EXCEPTION_HANDLER) maps the domain's exceptions,
every app's a `portal.errors.DomainError` (so this module imports no app):

| exception | status | code |
|---|---|---|
| scoring.engine FormatError (a refused file) | 400 | `bad_file` |
| any other engine error (files that cannot be scored together) | 400 | `invalid` |
| DomainError with `retry_after` (SubmissionQuotaExceeded) | 429 | `throttled`, `Retry-After` |
| any other DomainError | STATUS_OF_CODE[.code], else `.status` | `.code` |
| - SubmissionError | 400 (403: permission_denied; 409: not_draft, ...; 422: see below) | `.code` |
| - SubmissionNotFound | 404 | `not_found` |
| - GroundTruthError | 400 | `ground_truth_refused` |
| - TableParamError | 400 | `invalid_parameter` (field: the parameter) |
| - SubmitterNotPublic (?submitter= from a user who is no reviewer) | 400 | `invalid_parameter` |
| - TokenError (a token name) | 400 | `invalid` |
| Http404 | 404 | `not_found` |
| wrong username or password (POST auth/token/) | 400 | `invalid_credentials` |
| NotAuthenticated / AuthenticationFailed | 401 | `not_authenticated` / `authentication_failed` |
| PermissionDenied | 403 | `permission_denied` |
| Throttled | 429 | `throttled`, with `Retry-After` (seconds) |
| a request above REQUEST_MAX_BYTES, a JSON body above API_JSON_MAX_BYTES | 413 | `too_large` |
| a JSON body not an object, nested too deep, or not JSON (parsers.py) | 400 | `parse_error` |
| an Idempotency-Key sent before with another request | 422 | `idempotency_key_reused` |
| a path holding a NUL (portal/paths.py) | 404 | `not_found` |
| database unreachable (portal/unavailable.py) | 503 | `unavailable`, with `Retry-After` |
| DRF ValidationError | 400 | `invalid`, with the first field |

`AutoSchema` (DRF's DEFAULT_SCHEMA_CLASS) adds these error answers to every operation of the
OpenAPI schema, so that a client (and schemathesis) knows every status it can get.
"""

from __future__ import annotations

import inspect
from typing import Any

from django.core.exceptions import PermissionDenied as DjangoPermissionDenied
from django.http import Http404, HttpRequest, JsonResponse
from django.urls import Resolver404, resolve
from django.views.decorators.csrf import csrf_exempt
from drf_spectacular.openapi import AutoSchema as SpectacularAutoSchema
from drf_spectacular.plumbing import get_doc
from rest_framework import exceptions, serializers, status
from rest_framework.response import Response
from rest_framework.views import set_rollback

from portal.errors import DomainError
from scoring.engine.errors import FormatError, ScoringError

CONFLICT_CODES = frozenset({"not_draft", "not_scored", "not_admissible", "not_copyable"})
# The request is well formed, but its Idempotency-Key came with another request before.
UNPROCESSABLE_CODES = frozenset({"idempotency_key_reused"})
# The codes whose status is the same whichever domain error carries them.
STATUS_OF_CODE = {
    "permission_denied": status.HTTP_403_FORBIDDEN,
    **dict.fromkeys(CONFLICT_CODES, status.HTTP_409_CONFLICT),
    **dict.fromkeys(UNPROCESSABLE_CODES, status.HTTP_422_UNPROCESSABLE_ENTITY),
}
# DomainError.field (the services' and the form's names) → the API's input names.
SUBMISSION_FIELDS = {
    "bp_instance": "bp",
    "sensor_streams": "sensors",
    "corresponding_name": "corresponding.name",
    "corresponding_email": "corresponding.email",
    "faculty_name": "faculty.name",
    "faculty_email": "faculty.email",
    "rt_source": "rt.source",
    "rt_value": "rt",
}


def error_body(
    code: str,
    message: str,
    *,
    field: str | None = None,
    file: str | None = None,
    line: int | None = None,
    reason: str | None = None,
) -> dict[str, dict[str, object]]:
    return {
        "error": {
            "code": code,
            "message": message,
            "field": field,
            "file": file,
            "line": line,
            "reason": reason,
        }
    }


class ApiError(exceptions.APIException):
    """An error a view raises with every part of the error shape given."""

    def __init__(
        self,
        message: str,
        *,
        code: str = "invalid",
        status_code: int = status.HTTP_400_BAD_REQUEST,
        field: str | None = None,
        file: str | None = None,
        line: int | None = None,
        reason: str | None = None,
    ) -> None:
        super().__init__(detail=message, code=code)
        self.status_code = status_code
        self.body = error_body(code, message, field=field, file=file, line=line, reason=reason)

    @classmethod
    def from_scoring_error(cls, error: ScoringError, *, field: str | None = None) -> ApiError:
        """A refused file (FormatError) or files the engine cannot score together."""
        return cls(
            str(error),  # the form's text: "file:line: reason"
            code="bad_file" if isinstance(error, FormatError) else "invalid",
            field=field,
            file=error.file,
            line=error.line,
            reason=error.reason,
        )


def _first_error(detail: object, path: tuple[str, ...] = ()) -> tuple[tuple[str, ...], str]:
    """The path and text of the first message of a ValidationError's detail."""
    if isinstance(detail, dict):
        for key, value in detail.items():
            return _first_error(value, (*path, str(key)))
        return path, "invalid input"
    if isinstance(detail, list):
        for index, value in enumerate(detail):
            if isinstance(value, dict):
                return _first_error(value, (*path, str(index)))
            if isinstance(value, list):
                return _first_error(value, path)
            return path, str(value)
        return path, "invalid input"
    return path, str(detail)


def _field_name(path: tuple[str, ...]) -> str | None:
    parts = [part for part in path if part not in ("non_field_errors", "__all__")]
    return ".".join(parts) or None


def _api_field(error: DomainError) -> str | None:
    return SUBMISSION_FIELDS.get(error.field, error.field) if error.field else None


def _domain_response(error: DomainError) -> tuple[int, dict[str, Any]]:
    body = error_body(error.code, str(error), field=_api_field(error))
    if len(error.problems) > 1:
        # Every problem at once, as the form shows them; `message` joins them all.
        body["error"]["errors"] = [
            {"field": _api_field(problem), "message": str(problem)} for problem in error.problems
        ]
    return STATUS_OF_CODE.get(error.code, error.status), body


def _response_for(exc: Exception) -> tuple[int, dict[str, Any], dict[str, str]] | None:
    headers: dict[str, str] = {}
    if isinstance(exc, ApiError):
        return exc.status_code, exc.body, headers
    if isinstance(exc, ScoringError):
        return 400, ApiError.from_scoring_error(exc).body, headers
    if isinstance(exc, DomainError) and exc.retry_after is not None:
        # A throttle to clients (the daily quota): wait and retry.
        exc = exceptions.Throttled(wait=exc.retry_after, detail=str(exc))
    if isinstance(exc, DomainError):
        code, body = _domain_response(exc)
        return code, body, headers
    if isinstance(exc, Http404):
        return 404, error_body("not_found", str(exc) or "not found"), headers
    if isinstance(exc, DjangoPermissionDenied):
        message = str(exc) or "you may not do this"
        return 403, error_body("permission_denied", message), headers
    if isinstance(exc, exceptions.ValidationError):
        path, message = _first_error(exc.detail)
        return 400, error_body("invalid", message, field=_field_name(path)), headers
    if isinstance(exc, exceptions.Throttled):
        if exc.wait is not None:
            headers["Retry-After"] = str(int(exc.wait))
        return 429, error_body("throttled", str(exc.detail)), headers
    if isinstance(exc, exceptions.APIException):
        auth_header = getattr(exc, "auth_header", None)
        if auth_header:
            headers["WWW-Authenticate"] = auth_header
        code = {
            exceptions.NotAuthenticated: "not_authenticated",
            exceptions.AuthenticationFailed: "authentication_failed",
            exceptions.PermissionDenied: "permission_denied",
            exceptions.NotFound: "not_found",
        }.get(type(exc), exc.default_code)
        path, message = _first_error(exc.detail)
        return exc.status_code, error_body(str(code), message), headers
    return None


def exception_handler(exc: Exception, context: dict[str, object]) -> Response | None:
    """DRF's EXCEPTION_HANDLER: every known error as the one shape; None (a 500) otherwise."""
    answer = _response_for(exc)
    if answer is None:
        return None
    status_code, body, headers = answer
    set_rollback()
    return Response(body, status=status_code, headers=headers)


@csrf_exempt  # it changes nothing: an unknown endpoint is a 404 whatever the method
def not_found(request: HttpRequest, *args: object, **kwargs: object) -> JsonResponse:
    """Any /api/v1/ path that names no endpoint: the error shape, not the HTML 404 page."""
    message = f"no API endpoint {request.path}"
    if not request.path.endswith("/"):
        try:
            match = resolve(request.path + "/")
        except Resolver404:
            match = None
        if match is not None and match.func is not not_found:
            message += f" (the API's paths end with a slash: {request.path}/)"
    return JsonResponse(error_body("not_found", message), status=404)


# --------------------------------------------------------------------------------------------
# The schema


class ProblemSerializer(serializers.Serializer):
    field = serializers.CharField(allow_null=True, help_text="The input concerned.")
    message = serializers.CharField(help_text="The text the form shows beside that input.")


class ErrorDetailSerializer(serializers.Serializer):
    code = serializers.CharField(help_text="Machine-readable, e.g. bad_file, not_draft.")
    message = serializers.CharField(help_text="The text the portal's pages show.")
    field = serializers.CharField(allow_null=True, help_text="The input concerned.")
    file = serializers.CharField(allow_null=True, help_text="A refused file's name.")
    line = serializers.IntegerField(allow_null=True, help_text="Its line, from 1.")
    reason = serializers.CharField(allow_null=True, help_text="Why it was refused.")
    errors = ProblemSerializer(
        many=True,
        required=False,
        help_text="Details that break several rules: every problem (field and message); "
        "`message` joins them, `field` is the first one's.",
    )


class ErrorSerializer(serializers.Serializer):
    error = ErrorDetailSerializer()


ERROR_DESCRIPTIONS = {
    "400": "Invalid input: a refused file (bad_file, with file, line and reason), a rule of "
    "the BS (its code), a bad parameter (invalid_parameter), a body that is not a JSON "
    "object or is nested more than 32 levels deep (parse_error).",
    "401": "No credentials where they are needed, or a bad or revoked token.",
    "403": "Not allowed (permission_denied): another user's BS, a curator's or reviewer's "
    "endpoint.",
    "404": "No such object that you may see (not_found).",
    "409": "The BS is in the wrong state (not_draft, not_scored, not_admissible, not_copyable).",
    "413": "The request is above REQUEST_MAX_BYTES, or its JSON body above "
    "API_JSON_MAX_BYTES (too_large): refused before it was read.",
    "415": "The body's content type is not one the endpoint reads.",
    "429": "Throttled: too many requests, or the daily submission quota is used up. "
    "Retry-After says in how many seconds to try again.",
    "503": "The portal's database is unreachable for a moment (unavailable); nothing of the "
    "request was stored. Retry-After says in how many seconds to try again.",
}
SAFE_ERRORS = ("400", "401", "403", "404", "429", "503")
WRITE_ERRORS = (*SAFE_ERRORS, "409", "413", "415")


class AutoSchema(SpectacularAutoSchema):
    """drf-spectacular's schema, with the error answers every operation can give."""

    def get_description(self) -> str:
        """The method's docstring, or the view's own (never one inherited from a base)."""
        method = getattr(self.view, self.method.lower(), None)
        own = self.view.__class__.__dict__.get("__doc__")
        return get_doc(method) or (inspect.cleandoc(own) if own else "")

    def _get_response_bodies(self, direction: str = "response") -> dict[str, object]:
        responses = super()._get_response_bodies(direction)
        if direction != "response":
            return responses
        component = self.resolve_serializer(ErrorSerializer, "response")
        codes = SAFE_ERRORS if self.method in ("GET", "HEAD", "OPTIONS") else WRITE_ERRORS
        for code in codes:
            if code in responses:
                continue
            answer: dict[str, object] = {
                "description": ERROR_DESCRIPTIONS[code],
                "content": {"application/json": {"schema": component.ref}},
            }
            if code in ("429", "503"):
                answer["headers"] = {
                    "Retry-After": {
                        "schema": {"type": "integer"},
                        "description": "Seconds to wait before trying again.",
                    }
                }
            responses[code] = answer
        return dict(sorted(responses.items()))
