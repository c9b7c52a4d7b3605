"""Security of the portal's pages: login throttling, Argon2, CSRF on every form, the
Content-Security-Policy header, and uploaded files that are never served inline."""

from __future__ import annotations

import re

import pytest
from django.contrib.auth.hashers import check_password, make_password
from django.core.cache import cache
from django.test import Client
from django.urls import URLPattern, URLResolver, get_resolver, reverse
from rest_framework.test import APIClient

from groundtruth.models import GroundTruthSeries, GroundTruthVersion
from portal.demo import demo_solutions
from portal.tokens import token_create
from scoring.engine.uploads import UploadRefused
from submissions.services import Upload, submission_create, submission_create_complete
from tests.api.conftest import OFFICE, service_details, submitted
from tests.factories import CuratorFactory, UserFactory

pytestmark = pytest.mark.django_db

LOGIN = reverse("login")
ADMIN_LOGIN = "/admin/login/"
TOKEN = reverse("api:token-create")


@pytest.fixture
def laser(demo_benchmark):
    """The demo benchmark, and its laser SLAM BS of the first office dataset (files as bytes)."""
    return demo_solutions(dataset_key=OFFICE)[1]


@pytest.fixture
def limits(settings):
    settings.LOGIN_FAILURE_LIMIT = 3
    settings.LOGIN_FAILURE_LIMIT_PER_IP = 5
    settings.LOGIN_FAILURE_WINDOW_S = 600
    return settings


def _login(client, username, password, url=LOGIN, **extra):
    return client.post(url, {"username": username, "password": password}, **extra)


# --------------------------------------------------------------------------------------------
# Login throttling


def test_the_login_page_locks_a_username_after_the_limit_even_for_the_right_password(limits):
    UserFactory(username="ada")
    client = Client()
    for _ in range(3):
        response = _login(client, "ada", "wrong")
        assert response.status_code == 200  # the form again, "wrong password"
    response = _login(client, "ada", "password")
    assert response.status_code == 429
    assert "Too many failed sign-in attempts; try again in 10 minutes" in response.content.decode()
    assert 590 <= int(response["Retry-After"]) <= 600
    assert "_auth_user_id" not in client.session
    # Another username from another address is not concerned.
    UserFactory(username="bob")
    other = Client(REMOTE_ADDR="10.0.0.2")
    assert _login(other, "bob", "password").status_code == 302


def test_the_lock_is_per_username_whatever_the_address_and_case(limits):
    UserFactory(username="ada")
    for number in range(3):
        _login(Client(REMOTE_ADDR=f"10.0.1.{number}"), "ada", "wrong")
    response = _login(Client(REMOTE_ADDR="10.0.2.1"), "ADA", "password")
    assert response.status_code == 429


def test_the_lock_is_per_address_across_usernames(limits):
    UserFactory(username="ada")
    client = Client(REMOTE_ADDR="10.0.3.1")
    for number in range(5):
        _login(client, f"nobody{number}", "wrong")
    assert _login(client, "ada", "password").status_code == 429
    assert _login(Client(REMOTE_ADDR="10.0.3.2"), "ada", "password").status_code == 302


def test_a_success_resets_the_username_count_but_not_the_address_count(limits):
    UserFactory(username="ada")
    client = Client(REMOTE_ADDR="10.0.4.1")
    for _ in range(2):
        _login(client, "ada", "wrong")
    assert _login(client, "ada", "password").status_code == 302
    client.logout()
    for _ in range(2):
        assert _login(Client(REMOTE_ADDR="10.0.4.2"), "ada", "wrong").status_code == 200
    # Two failures after the reset: not locked (3 would be, had the reset not happened).
    assert _login(Client(REMOTE_ADDR="10.0.4.3"), "ada", "password").status_code == 302


def test_the_lock_ends_with_its_window(limits, monkeypatch):
    UserFactory(username="ada")
    client = Client()
    clock = [1_000_000.0]
    monkeypatch.setattr("portal.security.time.time", lambda: clock[0])
    for _ in range(3):
        _login(client, "ada", "wrong")
    assert _login(client, "ada", "password").status_code == 429
    clock[0] += 300
    assert "try again in 5 minutes" in _login(client, "ada", "password").content.decode()
    # The entries expire with the window (in the cache's own clock): as they would.
    cache.clear()
    assert _login(client, "ada", "password").status_code == 302


def test_behind_a_proxy_the_address_is_the_one_the_proxy_saw(limits, settings):
    settings.NUM_PROXIES = 1
    UserFactory(username="ada")
    for number in range(5):
        # Each client sends its own forged X-Forwarded-For; the proxy appends the real one.
        _login(
            Client(),
            f"nobody{number}",
            "wrong",
            HTTP_X_FORWARDED_FOR=f"192.0.2.{number}, 203.0.113.9",
        )
    locked = _login(Client(), "ada", "password", HTTP_X_FORWARDED_FOR="203.0.113.9")
    assert locked.status_code == 429
    free = _login(Client(), "ada", "password", HTTP_X_FORWARDED_FOR="203.0.113.10")
    assert free.status_code == 302


def test_the_admin_login_is_throttled(limits):
    CuratorFactory(username="root")
    client = Client()
    for _ in range(3):
        assert _login(client, "root", "wrong", url=ADMIN_LOGIN).status_code == 200
    response = _login(client, "root", "password", url=ADMIN_LOGIN)
    assert response.status_code == 429
    assert "Too many failed sign-in attempts" in response.content.decode()
    assert "_auth_user_id" not in client.session


def test_the_api_token_endpoint_locks_a_username_per_guesses(limits):
    UserFactory(username="ada")
    api = APIClient()
    body = {"username": "ada", "password": "wrong", "name": "laptop"}
    for number in range(3):
        # From three addresses: the per-address rate (DRF's throttle) is not what stops them.
        response = api.post(TOKEN, body, format="json", REMOTE_ADDR=f"10.0.5.{number}")
        assert response.status_code == 400
        assert response.json()["error"]["code"] == "invalid_credentials"
    response = api.post(
        TOKEN, {**body, "password": "password"}, format="json", REMOTE_ADDR="10.0.5.9"
    )
    assert response.status_code == 429
    error = response.json()["error"]
    assert error["code"] == "throttled" and "Too many failed sign-in attempts" in error["message"]
    assert int(response["Retry-After"]) > 0


def _rate(settings, scope: str) -> int:
    """The number of requests a rate of the settings lets through (e.g. 30 of "30/min")."""
    return int(settings.REST_FRAMEWORK["DEFAULT_THROTTLE_RATES"][scope].split("/")[0])


def test_a_rotating_x_forwarded_for_does_not_pass_the_anonymous_api_rate(settings):
    """With no proxy in front (the embedded default), X-Forwarded-For is what the client chose:
    a new value per request must not make a new client."""
    assert settings.NUM_PROXIES == 0 and settings.REST_FRAMEWORK["NUM_PROXIES"] == 0
    limit = _rate(settings, "anon")
    api = APIClient()
    statuses = [
        api.get(
            "/api/v1/bps/", HTTP_X_FORWARDED_FOR=f"198.51.100.{number % 250}, 10.0.0.1"
        ).status_code
        for number in range(limit + 1)
    ]
    assert statuses == [200] * limit + [429]


def test_a_rotating_x_forwarded_for_does_not_pass_the_token_rate(settings):
    limit = _rate(settings, "token_create")
    api = APIClient()
    statuses = [
        api.post(
            TOKEN,
            {"username": f"nobody{number}", "password": "wrong", "name": "x"},
            format="json",
            HTTP_X_FORWARDED_FOR=f"198.51.100.{number}",
        ).status_code
        for number in range(limit + 1)
    ]
    assert statuses == [400] * limit + [429]


def test_behind_a_proxy_the_api_rate_counts_the_address_the_proxy_saw(settings):
    """NUM_PROXIES=1: the API's rates read the address as the login throttle does."""
    settings.NUM_PROXIES = 1
    limit = _rate(settings, "anon")
    api = APIClient()
    for number in range(limit):
        forged = f"192.0.2.{number}, 203.0.113.9"  # the proxy appends what it saw
        assert api.get("/api/v1/bps/", HTTP_X_FORWARDED_FOR=forged).status_code == 200
    assert api.get("/api/v1/bps/", HTTP_X_FORWARDED_FOR="203.0.113.9").status_code == 429
    assert api.get("/api/v1/bps/", HTTP_X_FORWARDED_FOR="203.0.113.10").status_code == 200


# --------------------------------------------------------------------------------------------
# Passwords


def test_the_base_settings_hash_passwords_with_argon2(settings):
    from portal.settings import base

    settings.PASSWORD_HASHERS = base.PASSWORD_HASHERS
    encoded = make_password("a-long-passphrase-42")
    assert encoded.startswith("argon2$argon2id$")
    assert check_password("a-long-passphrase-42", encoded)
    assert not check_password("another", encoded)


# --------------------------------------------------------------------------------------------
# CSRF


def _html_patterns(resolver=None, prefix=""):
    """Every URL pattern outside the API and the admin, as (route, pattern)."""
    resolver = resolver or get_resolver()
    for entry in resolver.url_patterns:
        route = prefix + str(entry.pattern)
        if isinstance(entry, URLResolver):
            if route.startswith(("api/", "admin/")):
                continue
            yield from _html_patterns(entry, route)
        elif isinstance(entry, URLPattern):
            yield route, entry


def test_no_view_is_csrf_exempt_but_the_api_catch_all():
    exempt = []
    for route, pattern in _html_patterns():
        if getattr(pattern.callback, "csrf_exempt", False):
            exempt.append(route)
    assert exempt == []


def test_a_post_without_a_token_is_refused_on_every_page(laser):
    user = CuratorFactory()
    client = Client(enforce_csrf_checks=True)
    client.force_login(user)
    routes = []
    for route, _ in _html_patterns():
        path = "/" + re.sub(r"<(?:int:)?\w+>|<\w+:\w+>", "1", route)
        path = path.replace("<int:pk>", "1")
        routes.append(path)
        response = client.post(path, {"anything": "1"})
        assert response.status_code == 403, (path, response.status_code)
        assert b"CSRF" in response.content, path
    for path in ("/admin/login/", "/admin/auth/user/add/", "/admin/"):
        assert client.post(path, {}).status_code == 403, path
    assert len(routes) > 20


def test_every_post_form_carries_the_csrf_token(laser, client):
    owner = CuratorFactory()
    bs = submitted(owner, laser, title="Mine")
    draft = submission_create(owner=owner, details=service_details(laser, title="Draft"))
    series = GroundTruthSeries.objects.order_by("pk").first()
    client.force_login(owner)
    pages = [
        reverse("home"),
        reverse("profile"),
        reverse("submissions:new"),
        reverse("submissions:list"),
        reverse("submissions:edit", args=[draft.pk, "details"]),
        reverse("submissions:delete", args=[draft.pk]),
        reverse("submissions:detail", args=[bs.pk]),
        reverse("submissions:helpers"),
        reverse("groundtruth:index"),
        reverse("groundtruth:series", args=[series.pk]),
        reverse("scoring:table"),
        reverse("roles"),
        reverse("submissions:review"),
        "/admin/",
        "/admin/password_change/",
    ]
    anonymous = [reverse("login"), reverse("signup"), "/admin/login/"]
    forms_seen = 0
    for url, who in [(u, client) for u in pages] + [(u, Client()) for u in anonymous]:
        response = who.get(url)
        assert response.status_code == 200, url
        html = response.content.decode()
        for form in re.findall(r"<form\b[^>]*>.*?</form>", html, flags=re.S | re.I):
            opening = form[: form.index(">") + 1]
            if re.search(r'method\s*=\s*"?post', opening, flags=re.I):
                forms_seen += 1
                assert 'name="csrfmiddlewaretoken"' in form, (url, opening)
    assert forms_seen >= len(pages) + len(anonymous)  # every signed-in page has the log-out form


def test_the_api_enforces_csrf_for_sessions_not_for_tokens():
    user = UserFactory()
    session = APIClient(enforce_csrf_checks=True)
    session.force_login(user)
    body = {"name": "x"}
    refused = session.post(reverse("api:solutions"), body, format="json")
    assert refused.status_code == 403 and "CSRF" in refused.json()["error"]["message"]
    _, key = token_create(user=user, name="t")
    token = APIClient(enforce_csrf_checks=True)
    token.credentials(HTTP_AUTHORIZATION=f"Token {key}")
    answered = token.post(reverse("api:solutions"), body, format="json")
    assert answered.status_code == 400  # past CSRF: refused for its content only


# --------------------------------------------------------------------------------------------
# Headers and downloads


def test_every_answer_has_the_content_security_policy(client):
    response = client.get(reverse("home"))
    policy = dict(
        part.strip().split(" ", 1) for part in response["Content-Security-Policy"].split(";")
    )
    assert policy["default-src"] == "'self'"
    assert re.fullmatch(r"'self' 'nonce-[\w-]{20,}'", policy["script-src"])
    assert policy["object-src"] == "'none'" and policy["frame-ancestors"] == "'none'"
    assert policy["base-uri"] == "'self'" and policy["form-action"] == "'self'"
    again = client.get(reverse("home"))["Content-Security-Policy"]
    assert again != response["Content-Security-Policy"]  # a fresh nonce per answer


HOSTILE_HTML = b"<!doctype html><html><body><script>alert(document.cookie)</script></body></html>\n"
HOSTILE_SVG = (
    b'<svg xmlns="http://www.w3.org/2000/svg"><script>alert(document.cookie)</script></svg>\n'
)


def test_html_and_svg_documents_are_refused_on_upload(laser):
    files = {item: Upload(name, content) for item, (name, content) in laser.uploads().items()}
    for item, upload in (
        ("algorithm", Upload("a.html", HOSTILE_HTML)),
        ("rt_explanation", Upload("rt.svg", HOSTILE_SVG)),
    ):
        with pytest.raises(UploadRefused, match="HTML, SVG or XML is not accepted"):
            submission_create_complete(
                owner=UserFactory(),
                details=service_details(laser, title="Hostile"),
                files={**files, item: upload},
                runs=[],
            )


def test_stored_files_are_never_served_inline(laser, settings):
    """Even a stored file that got past the upload checks, with a record claiming text/html:
    every download is an attachment, nosniff, with a type a browser does not render."""
    owner = UserFactory()
    bs = submitted(owner, laser, title="Hostile", score=False)
    for item, name, content in (
        ("algorithm", "algorithm.html", HOSTILE_HTML),
        ("rt_explanation", "rt.svg", HOSTILE_SVG),
    ):
        record = bs.files.get(item=item)
        with record.file.storage.open(record.file.name, "wb") as stored:
            stored.write(content)
        record.original_name = name
        record.content_type = "image/svg+xml" if name.endswith(".svg") else "text/html"
        record.save()
    run = bs.localization_runs.order_by("pk").first()
    client = Client()
    client.force_login(owner)
    api = APIClient()
    _, key = token_create(user=owner, name="t")
    api.credentials(HTTP_AUTHORIZATION=f"Token {key}")
    version = GroundTruthVersion.objects.order_by("pk").first()
    urls = [
        (client, reverse("submissions:download", args=[bs.pk, "algorithm"]), HOSTILE_HTML),
        (client, reverse("submissions:download", args=[bs.pk, "rt_explanation"]), HOSTILE_SVG),
        (api, reverse("api:solution-file", args=[bs.pk, "algorithm"]), HOSTILE_HTML),
        (api, reverse("api:solution-file", args=[bs.pk, "rt_explanation"]), HOSTILE_SVG),
        (client, reverse("submissions:run_download", args=[bs.pk, run.pk]), None),
        (api, reverse("api:solution-run", args=[bs.pk, run.pk]), None),
        (client, reverse("groundtruth:download", args=[version.series_id, version.number]), None),
        (client, reverse("scoring:table") + "?format=csv", None),
    ]
    for who, url, content in urls:
        response = who.get(url)
        assert response.status_code == 200, url
        assert response["Content-Disposition"].startswith("attachment;"), url
        assert response["X-Content-Type-Options"] == "nosniff", url
        kind = response["Content-Type"].split(";")[0]
        assert kind in {"text/plain", "text/csv", "application/octet-stream"}, (url, kind)
        if content is not None:
            assert b"".join(response.streaming_content) == content
    # MEDIA_ROOT is never routed: a stored file is not reachable by its path.
    stored = bs.files.get(item="algorithm").file.name
    assert client.get("/" + settings.MEDIA_URL + stored).status_code == 404
