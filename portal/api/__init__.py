"""The portal's REST API, /api/v1/ (Django REST framework, schema by drf-spectacular).

Views stay thin: they parse the input, call the same services and selectors as the pages, and
serialize. They live beside the code they call: catalog/api.py, groundtruth/api.py,
submissions/api/ (views.py), scoring/api.py and portal/api/tokens.py; portal/api/urls.py
routes them.
Authentication (auth.py), the error shape (errors.py) and the throttles (throttles.py) are
shared by all of them, as is `ApiView` below.
"""

from __future__ import annotations

from rest_framework.request import Request
from rest_framework.views import APIView

from portal.api.errors import ApiError


class NoNulMixin:
    """Refuse a NUL character in the path or the query string before anything reads them:
    PostgreSQL text cannot hold one, so it could only end as a server error."""

    def initial(self, request: Request, *args: object, **kwargs: object) -> None:
        for name, value in kwargs.items():
            if "\x00" in str(value):
                raise ApiError(
                    f"{name}: contains a NUL character", code="not_found", status_code=404
                )
        for name, values in request.query_params.lists():
            if "\x00" in name or any("\x00" in value for value in values):
                raise ApiError(
                    f"{name}: contains a NUL character",
                    code="invalid_parameter",
                    field=name.replace("\x00", ""),
                )
        super().initial(request, *args, **kwargs)


class ApiView(NoNulMixin, APIView):
    """The base of the API's views."""
