"""Odd requests are refused, never a server error (README: bad input is never a 5xx).

Two sweeps over the URLconf (enumerated as tests/portal/test_permission_matrix.py does, so a
new URL is swept without being listed here):

- every URL pattern with a path parameter, each parameter in turn given a NUL, an overlong
  value and odd Unicode, on PostgreSQL, by every method the view accepts, anonymous and as a
  curator (who gets past every sign-in and role check to the database lookups);
- every API endpoint that reads JSON, with `null`, numbers, strings, arrays, deep nesting and
  huge numbers as the body (and as the multipart `details` and `sle_runs` of a new BS).

A page answers a 4xx page (or its ordinary answer); the API answers its error shape.
"""

from __future__ import annotations

import re
from urllib.parse import quote

import pytest
from django.db import transaction
from django.test import Client
from rest_framework.parsers import JSONParser
from rest_framework.test import APIClient
from rest_framework.throttling import SimpleRateThrottle

from portal.api.parsers import json_depth
from portal.tokens import token_create
from tests.factories import CuratorFactory, SubmissionFactory
from tests.portal.test_permission_matrix import PARAMETER, _accepted, _routes

pytestmark = pytest.mark.django_db

# Each as it goes into the URL: percent-encoded text, or raw bytes already encoded.
ODD_PATH_VALUES = [
    quote("a\x00b"),
    quote("\x00"),
    "x" * 5000,
    "9" * 30,  # an int parameter above any database integer
    "9" * 5000,  # above Python's int-from-text digit limit
    quote("\u202eevil"),  # right-to-left override
    quote("caf\u00e9\u0301"),  # a combining accent
    quote("\U0001f600"),
    quote("\ufeffbom"),
    "%ED%A0%80",  # a lone surrogate, UTF-8 encoded: not valid UTF-8
    "%FF%FE",
    "%C0%80",  # an overlong NUL
    quote("a\nb"),
]


@pytest.fixture
def sweep_world(settings, tmp_path, monkeypatch):
    settings.MEDIA_ROOT = tmp_path / "media"
    # Thousands of requests: the rates are not what these tests are about.
    rates = {"user": "1000000/min", "anon": "1000000/min", "token_create": "1000000/min"}
    monkeypatch.setattr(SimpleRateThrottle, "THROTTLE_RATES", rates)
    curator = CuratorFactory()
    draft = SubmissionFactory(owner=curator, status="draft", submitted_at=None)
    return curator, draft


def _is_api_error(response) -> bool:
    try:
        body = response.json()
    except ValueError:
        return False
    return isinstance(body, dict) and set(body) == {"error"} and "code" in body["error"]


def _problem(method, path, response) -> str | None:
    status = response.status_code
    if status >= 500:
        error = getattr(response, "exc_info", None)
        cause = f" ({error[0].__name__}: {str(error[1])[:120]})" if error else ""
        return f"{method} {path[:120]}: {status}{cause}"
    if path.startswith("/api/") and status >= 400 and not _is_api_error(response):
        return f"{method} {path}: {status} without the API's error shape"
    return None


def _send(client, method, path, **extra):
    # Each request sees the same world: a write is undone.
    with transaction.atomic():
        response = client.generic(method, path, **extra)
        transaction.set_rollback(True)
    return response


def _paths_with_odd_parameters(draft):
    """Every route with a path parameter: (name, callback, path) with one parameter odd and
    the others real (the curator's draft), so each lookup in turn meets the odd value."""
    from django.urls import get_resolver

    def walk(resolver, prefix=""):
        for entry in resolver.url_patterns:
            if hasattr(entry, "url_patterns"):
                if getattr(entry, "namespace", None) == "admin":
                    continue
                yield from walk(entry, prefix + str(entry.pattern))
            else:
                route = str(entry.pattern)
                if not route.startswith("^"):
                    yield prefix + route, entry.callback

    real = {
        "pk": str(draft.pk),
        "item": "algorithm",
        "step": "details",
        "key": "laser",
        "bp": "laser",
        "dataset": "x",
        "run": "1",
        "robot": "1",
        "score": "1",
        "number": "1",
    }
    for route, callback in walk(get_resolver()):
        names = [m.group(0) for m in PARAMETER.finditer(route)]
        for index, _ in enumerate(names):
            for value in ODD_PATH_VALUES:
                counter = iter(range(len(names)))

                def fill(match, index=index, value=value, counter=counter):
                    if next(counter) == index:
                        return value
                    return real[re.sub(r"<(?:\w+:)?(\w+)>", r"\1", match.group(0))]

                yield callback, "/" + PARAMETER.sub(fill, route)


def test_odd_path_parameters_are_a_4xx_on_every_url_pattern(sweep_world):
    curator, draft = sweep_world
    anonymous = Client(raise_request_exception=False)
    signed_in = Client(raise_request_exception=False)
    signed_in.force_login(curator)
    problems = []
    methods_of: dict[object, set[str]] = {}
    for callback, path in _paths_with_odd_parameters(draft):
        if callback not in methods_of:
            methods_of[callback] = _accepted(path, callback, signed_in)
        methods = methods_of[callback]
        for method in sorted(methods | {"GET"}):
            for client in (anonymous, signed_in):
                response = _send(client, method, path)
                problem = _problem(method, path, response)
                if problem:
                    problems.append(problem)
    assert problems == [], f"{len(problems)} odd paths:\n" + "\n".join(sorted(set(problems)))


def test_a_nul_in_the_path_of_a_page_is_a_404_page(sweep_world):
    for path in (
        "/benchmark/datasets/a%00b/",
        "/benchmark/instances/laser/a%00b/",
        "/table/compare/laser/a%00b/",
    ):
        response = Client().get(path)
        assert response.status_code == 404, path
        assert response["Content-Type"].startswith("text/html")
        assert "<h1>Not found</h1>" in response.content.decode()  # the site's page
    response = Client().get("/api/v1/datasets/a%00b/")
    assert response.status_code == 404 and _is_api_error(response)
    # The admin's object pages too (not in the sweep above): a curator reaches its lookup.
    curator, _ = sweep_world
    client = Client()
    client.force_login(curator)
    assert client.get("/admin/auth/user/a%00b/change/").status_code == 404


# --------------------------------------------------------------------------------------------
# JSON bodies

DEEP = 100_000
ODD_BODIES = {
    "null": b"null",
    "zero": b"0",
    "negative": b"-1",
    "float": b"3.25",
    "overflowing float": b"1e999",
    "huge integer": b"9" * 4000,
    "too many digits": b"9" * 5000,
    "string": b'"text"',
    "true": b"true",
    "empty array": b"[]",
    "array": b'[1, "a", null]',
    "array of objects": b'[{"title": "x"}]',
    "deep arrays": b"[" * DEEP + b"]" * DEEP,
    "deep objects": b'{"a":' * DEEP + b"1" + b"}" * DEEP,
    "deep inside an object": b'{"title": ' + b"[" * DEEP + b"]" * DEEP + b"}",
    "moderately deep": b'{"title": ' + b"[" * 500 + b"]" * 500 + b"}",
    "huge number inside": b'{"title": ' + b"9" * 4000 + b', "rt": {"x": 1e999}}',
    "not JSON": b"{",
    "NaN": b"NaN",
    "NUL": b'{"title": "a\\u0000b"}',
}


def _json_endpoints(draft, token_pk):
    """(path, method) of every API endpoint whose view reads JSON, with real objects in the
    path, so that its view reaches the body."""
    real = {"pk": str(draft.pk), "item": "algorithm", "run": "1", "score": "1", "key": "laser"}
    for name, path, callback in _routes():
        view = getattr(callback, "view_class", None)
        parsers = getattr(view, "parser_classes", ())  # DRF's views only
        if not any(issubclass(parser, JSONParser) for parser in parsers):
            continue
        route = path
        if name == "api:token":
            route = f"/api/v1/auth/tokens/{token_pk}/"
        elif "/solutions/1/" in path:
            route = path.replace("/solutions/1/", f"/solutions/{real['pk']}/")
        for method in ("POST", "PUT", "PATCH", "DELETE"):
            if hasattr(view, method.lower()):
                yield name, route, method


def test_odd_json_bodies_are_the_api_s_error_shape_on_every_json_endpoint(sweep_world):
    curator, draft = sweep_world
    token, key = token_create(user=curator, name="sweep")
    signed_in = APIClient(raise_request_exception=False)
    signed_in.credentials(HTTP_AUTHORIZATION=f"Token {key}")
    endpoints = list(_json_endpoints(draft, token.pk))
    assert {name for name, _, _ in endpoints} >= {
        "api:solutions",
        "api:solution",
        "api:token-create",
    }
    problems = []
    for _, path, method in endpoints:
        for client in (APIClient(raise_request_exception=False), signed_in):
            for label, body in ODD_BODIES.items():
                response = _send(client, method, path, data=body, content_type="application/json")
                problem = _problem(method, path, response)
                if problem:
                    problems.append(f"{label}: {problem}")
    assert problems == [], f"{len(problems)} odd bodies:\n" + "\n".join(problems)


def test_odd_json_in_the_fields_of_a_multipart_submission_is_refused(sweep_world):
    curator, _ = sweep_world
    client = Client(raise_request_exception=False)
    client.force_login(curator)
    problems = []
    for field in ("details", "sle_runs"):
        for label, body in ODD_BODIES.items():
            data = {"details": '{"draft": true}', field: body.decode()}
            with transaction.atomic():
                response = client.post("/api/v1/solutions/", data)
                transaction.set_rollback(True)
            problem = _problem("POST", "/api/v1/solutions/", response)
            if problem:
                problems.append(f"{field} {label}: {problem}")
            elif response.status_code != 400:
                problems.append(f"{field} {label}: {response.status_code}, not 400")
    assert problems == [], "\n".join(problems)


@pytest.mark.parametrize("body", [b"null", b"0", b"12.5", b'"x"', b"[]"])
def test_a_json_body_that_is_no_object_is_a_400_on_solutions(sweep_world, body):
    curator, _ = sweep_world
    _, key = token_create(user=curator, name="sweep")
    client = APIClient()
    client.credentials(HTTP_AUTHORIZATION=f"Token {key}")
    response = client.post("/api/v1/solutions/", data=body, content_type="application/json")
    assert response.status_code == 400
    assert response.json()["error"]["code"] == "parse_error"
    assert "JSON object" in response.json()["error"]["message"]


def test_a_json_body_above_the_limit_is_a_413_before_it_is_decoded(sweep_world, settings):
    settings.API_JSON_MAX_BYTES = 1000
    body = b'{"username": "' + b"a" * 1000 + b'", "password": "x"}'
    response = APIClient().post("/api/v1/auth/token/", data=body, content_type="application/json")
    assert response.status_code == 413
    assert response.json()["error"]["code"] == "too_large"
    curator, _ = sweep_world
    client = Client()
    client.force_login(curator)
    # A multipart field above the limit is refused as a JSON body is (issue #12, item 4).
    response = client.post("/api/v1/solutions/", {"details": body.decode()})
    assert response.status_code == 413
    error = response.json()["error"]
    assert error["code"] == "too_large" and error["field"] == "details"
    assert "above the limit of 1000 bytes" in error["message"]


def test_json_nesting_is_counted_on_the_bytes_outside_strings():
    for text, depth in [
        ('[1, "a\\\\"]', 1),
        ('["\\"[", [[]]]', 3),
        ('{"a": "\\\\\\"[[["}', 1),
        ("[]", 1),
        ('"x"', 0),
        ('[[["]]]"]]]', 3),
        ('{"a": [{"b": []}]}', 4),
        ("[" * 40 + "]" * 40, 40),
    ]:
        assert json_depth(text.encode()) == depth, text


def test_deep_json_on_the_token_endpoint_is_a_400_in_the_error_shape(sweep_world):
    response = APIClient().post(
        "/api/v1/auth/token/", data=ODD_BODIES["deep arrays"], content_type="application/json"
    )
    assert response.status_code == 400
    error = response.json()["error"]
    assert error["code"] == "parse_error" and "nested" in error["message"]
