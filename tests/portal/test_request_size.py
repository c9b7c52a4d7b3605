"""A request above REQUEST_MAX_BYTES is refused (413) before its body is read, and stores
nothing; one under it reaches its view."""

from __future__ import annotations

import pytest
from django.core.files.uploadedfile import SimpleUploadedFile
from django.test import Client

from portal.tokens import token_create
from submissions.models import Submission
from tests.factories import UserFactory

pytestmark = pytest.mark.django_db

LIMIT = 4096


@pytest.fixture
def small_limit(settings):
    settings.REQUEST_MAX_BYTES = LIMIT


def big_file() -> SimpleUploadedFile:
    return SimpleUploadedFile("trajectory.csv", b"1.0, 0.0, 0.0, 0.0\n" * 1000)


def test_an_api_request_above_the_limit_is_413_in_the_error_shape(small_limit):
    user = UserFactory()
    _, key = token_create(user=user, name="size")
    client = Client(HTTP_AUTHORIZATION=f"Token {key}")
    response = client.post("/api/v1/solutions/", {"trajectory": big_file()})
    assert response.status_code == 413
    error = response.json()["error"]
    assert error["code"] == "too_large"
    length = int(response.wsgi_request.META["CONTENT_LENGTH"])
    assert length > LIMIT
    assert error["message"].startswith(f"the request is {length} bytes, above the limit of {LIMIT}")
    assert Submission.objects.count() == 0


def test_a_page_post_above_the_limit_is_413_with_the_reason(small_limit):
    client = Client()
    client.force_login(UserFactory())
    response = client.post("/solutions/new/", {"trajectory": big_file()})
    assert response.status_code == 413
    assert f"above the limit of {LIMIT} bytes" in response.content.decode()
    assert Submission.objects.count() == 0


def test_a_request_under_the_limit_reaches_its_view(small_limit):
    response = Client().post(
        "/api/v1/auth/token/",
        {"username": "nobody", "password": "wrong", "name": "laptop"},
        content_type="application/json",
    )
    assert response.status_code == 400  # the view's answer: wrong credentials, not a 413
    assert response.json()["error"]["code"] == "invalid_credentials"
