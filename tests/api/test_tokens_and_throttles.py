"""Personal API tokens (made once, stored as a hash, revoked), session authentication, the
profile page, request rates and the daily submission quota."""

from __future__ import annotations

import hashlib
from datetime import timedelta

import pytest
from django.urls import reverse
from django.utils import timezone
from rest_framework.test import APIClient
from rest_framework.throttling import SimpleRateThrottle

from portal.models import ApiToken
from portal.tokens import token_authenticate, token_create, tokens_prune_revoked
from submissions.models import Status, Submission
from submissions.selectors import quota_of
from tests.api.conftest import client_for, details_json, error_of, multipart
from tests.factories import UserFactory

pytestmark = pytest.mark.django_db


def _rates(monkeypatch, **rates: str) -> None:
    base = {"user": "10000/min", "anon": "10000/min", "token_create": "10000/min"}
    monkeypatch.setattr(SimpleRateThrottle, "THROTTLE_RATES", {**base, **rates})


# --------------------------------------------------------------------------------------------
# Tokens


def test_a_token_is_made_from_a_password_shown_once_and_stored_as_a_hash():
    user = UserFactory()
    client = APIClient()
    response = client.post(
        "/api/v1/auth/token/",
        {"username": user.username, "password": "password", "name": "lab workstation"},
        format="json",
    )
    assert response.status_code == 201, response.json()
    body = response.json()
    assert set(body) == {"id", "name", "token"} and body["name"] == "lab workstation"
    key = body["token"]
    assert len(key) >= 40
    token = ApiToken.objects.get(pk=body["id"])
    assert token.user == user and token.prefix == key[:8]
    assert token.key_hash == hashlib.sha256(key.encode()).hexdigest()
    stored = [str(value) for value in ApiToken.objects.filter(pk=token.pk).values().get().values()]
    assert all(key not in value for value in stored)  # the key itself is nowhere

    client.credentials(HTTP_AUTHORIZATION=f"Token {key}")
    listing = client.get("/api/v1/auth/tokens/")
    assert listing.status_code == 200
    [entry] = listing.json()
    assert set(entry) == {
        "id",
        "name",
        "prefix",
        "created_at",
        "last_used_at",
        "revoked",
        "revoked_at",
    }
    assert entry["prefix"] == key[:8] and entry["revoked"] is False
    assert entry["last_used_at"] is not None  # it was just used
    assert key not in listing.content.decode()


def test_a_revoked_token_is_refused(users):
    user = users["owner"]
    token, key = token_create(user=user, name="old laptop")
    client = APIClient()
    client.credentials(HTTP_AUTHORIZATION=f"Token {key}")
    assert client.get("/api/v1/quota/").status_code == 200
    assert client.delete(f"/api/v1/auth/tokens/{token.pk}/").status_code == 204
    token.refresh_from_db()
    assert token.revoked_at is not None
    response = client.get("/api/v1/quota/")
    assert response.status_code == 401
    assert error_of(response) == {
        "code": "authentication_failed",
        "message": "invalid or revoked token",
        "field": None,
        "file": None,
        "line": None,
        "reason": None,
    }
    # A public endpoint too: a bad token is an error, never anonymous access.
    assert client.get("/api/v1/bps/").status_code == 401
    assert token_authenticate(key) is None


def test_nobody_lists_or_revokes_another_user_s_tokens(users):
    token, _ = token_create(user=users["owner"], name="mine")
    other = client_for(users["other"])
    assert token.pk not in {t["id"] for t in other.get("/api/v1/auth/tokens/").json()}
    response = other.delete(f"/api/v1/auth/tokens/{token.pk}/")
    assert response.status_code == 404
    token.refresh_from_db()
    assert token.revoked_at is None
    assert client_for().get("/api/v1/auth/tokens/").status_code == 401
    assert client_for().delete(f"/api/v1/auth/tokens/{token.pk}/").status_code == 401


@pytest.mark.parametrize(
    "header",
    ["Token", "Token a b", "Token not-a-real-key", "Token " + "x" * 300, "token wrong"],
)
def test_malformed_or_unknown_keys_are_401(users, header):
    client = APIClient()
    client.credentials(HTTP_AUTHORIZATION=header)
    response = client.get("/api/v1/quota/")
    assert response.status_code == 401
    assert error_of(response)["code"] == "authentication_failed"
    assert response["WWW-Authenticate"] == "Token"


def test_an_inactive_user_s_token_is_refused(users):
    user = users["owner"]
    client = client_for(user)
    user.is_active = False
    user.save()
    assert client.get("/api/v1/quota/").status_code == 401


@pytest.mark.parametrize(
    ("body", "code", "field"),
    [
        ({"username": "nobody", "password": "password", "name": "x"}, "invalid_credentials", None),
        ({"username": "USER", "password": "wrong", "name": "x"}, "invalid_credentials", None),
        ({"username": "USER", "password": "password"}, "invalid", "name"),
        ({"username": "USER", "password": "password", "name": "   "}, "invalid", "name"),
        ({"password": "password", "name": "x"}, "invalid", "username"),
    ],
)
def test_bad_credentials_make_no_token(body, code, field):
    user = UserFactory()
    body = {k: (user.username if v == "USER" else v) for k, v in body.items()}
    response = APIClient().post("/api/v1/auth/token/", body, format="json")
    assert response.status_code == 400
    assert (error_of(response)["code"], error_of(response)["field"]) == (code, field)
    assert not ApiToken.objects.exists()


def test_session_authentication_for_the_browser(users, laser):
    client = APIClient(enforce_csrf_checks=True)
    client.force_login(users["owner"])
    assert client.get("/api/v1/quota/").status_code == 200
    # Writes from a session need the CSRF token, as every form of the portal.
    response = client.post("/api/v1/solutions/", {"details": "{}"}, format="multipart")
    assert response.status_code == 403
    assert error_of(response)["code"] == "permission_denied"
    assert "CSRF" in error_of(response)["message"]


# --------------------------------------------------------------------------------------------
# The profile page


def test_the_profile_page_makes_names_shows_once_and_revokes_tokens(client, users):
    assert client.get(reverse("profile")).status_code == 302  # log in first
    client.force_login(users["owner"])
    page = client.get(reverse("profile"))
    assert page.status_code == 200
    assert "You have no token yet" in page.content.decode()

    made = client.post(reverse("profile"), {"action": "create", "name": "cluster job"})
    assert made.status_code == 200
    key = made.context["new_key"]
    token = ApiToken.objects.get(user=users["owner"])
    assert token.name == "cluster job" and token.prefix == key[:8]
    assert key in made.content.decode()
    assert made["Cache-Control"].startswith("max-age=0")  # never cached

    again = client.get(reverse("profile")).content.decode()
    assert key not in again  # shown once
    assert "cluster job" in again and f"{key[:8]}…" in again

    refused = client.post(reverse("profile"), {"action": "create", "name": ""})
    assert refused.status_code == 400 and ApiToken.objects.count() == 1

    other_token, _ = token_create(user=users["other"], name="not yours")
    client.post(reverse("profile"), {"action": "revoke", "token": str(other_token.pk)})
    other_token.refresh_from_db()
    assert other_token.revoked_at is None
    revoked = client.post(reverse("profile"), {"action": "revoke", "token": str(token.pk)})
    assert revoked.status_code == 302
    token.refresh_from_db()
    assert token.revoked_at is not None
    assert token_authenticate(key) is None


def test_making_tokens_on_the_profile_page_is_throttled_per_user(client, users, settings):
    rate = settings.PAGE_THROTTLE_RATES["token_create"]["user"]
    assert rate == settings.REST_FRAMEWORK["DEFAULT_THROTTLE_RATES"]["token_create"]  # as the API
    limit = int(rate.split("/")[0])
    client.force_login(users["owner"])
    for number in range(limit):
        made = client.post(reverse("profile"), {"action": "create", "name": f"job {number}"})
        assert made.status_code == 200
    refused = client.post(reverse("profile"), {"action": "create", "name": "one more"})
    assert refused.status_code == 429
    wait = int(refused["Retry-After"])
    assert 1 <= wait <= 60
    assert f"You made too many tokens just now: try again in {wait} seconds." in (
        refused.content.decode()
    )
    assert refused.context["new_key"] is None
    assert ApiToken.objects.filter(user=users["owner"]).count() == limit
    # Revoking and reading the page are not held back, nor is another user.
    token = ApiToken.objects.filter(user=users["owner"]).first()
    revoked = client.post(reverse("profile"), {"action": "revoke", "token": str(token.pk)})
    assert revoked.status_code == 302
    assert client.get(reverse("profile")).status_code == 200
    client.force_login(users["other"])
    assert client.post(reverse("profile"), {"action": "create", "name": "x"}).status_code == 200


def test_the_profile_page_shows_the_remaining_quota(client, users, laser, settings, capture):
    settings.SUBMISSION_QUOTA_PER_DAY = 5
    with capture():
        response = client_for(users["owner"]).post(
            "/api/v1/solutions/", multipart(laser, details_json(laser)), format="multipart"
        )
    assert response.status_code == 201
    client.force_login(users["owner"])
    content = client.get(reverse("profile")).content.decode()
    assert "You can submit <strong>4</strong> more BSs today" in content
    assert "1 of 5 submitted since midnight UTC" in content


# --------------------------------------------------------------------------------------------
# Pruning revoked tokens


def _tokens(*owners) -> list[ApiToken]:
    return [token_create(user=owner, name=f"token {n}")[0] for n, owner in enumerate(owners)]


def _revoked_ago(token: ApiToken, *, days: float) -> ApiToken:
    ApiToken.objects.filter(pk=token.pk).update(
        revoked_at=timezone.now() - timedelta(days=days),
        created_at=timezone.now() - timedelta(days=days + 100),
    )
    return token


def test_revoked_tokens_past_the_retention_are_pruned_and_active_ones_never(users, settings):
    settings.API_TOKEN_REVOKED_RETENTION_DAYS = 30
    old, others_old, recent, active = _tokens(
        users["owner"], users["other"], users["owner"], users["owner"]
    )
    _revoked_ago(old, days=31)
    _revoked_ago(others_old, days=400)
    _revoked_ago(recent, days=29)
    ApiToken.objects.filter(pk=active.pk).update(created_at=timezone.now() - timedelta(days=900))
    assert tokens_prune_revoked() == 2
    assert set(ApiToken.objects.values_list("pk", flat=True)) == {recent.pk, active.pk}
    assert tokens_prune_revoked() == 0


def test_making_a_token_prunes_its_owners_old_revoked_ones(users, settings):
    settings.API_TOKEN_REVOKED_RETENTION_DAYS = 30
    old, others_old, recent = _tokens(users["owner"], users["other"], users["owner"])
    _revoked_ago(old, days=31)
    _revoked_ago(others_old, days=31)
    _revoked_ago(recent, days=1)
    new, _ = token_create(user=users["owner"], name="new one")
    # Another user's wait for the daily task.
    assert set(ApiToken.objects.values_list("pk", flat=True)) == {others_old.pk, recent.pk, new.pk}


def test_the_daily_task_prunes_revoked_tokens(users, settings):
    from portal.tasks import prune_revoked_tokens

    entry = settings.CELERY_BEAT_SCHEDULE["prune-revoked-tokens"]
    assert entry["task"] == prune_revoked_tokens.name and entry["schedule"] == 24 * 3600
    [old] = _tokens(users["owner"])
    _revoked_ago(old, days=settings.API_TOKEN_REVOKED_RETENTION_DAYS + 1)
    assert prune_revoked_tokens() == 1
    assert not ApiToken.objects.filter(pk=old.pk).exists()


# --------------------------------------------------------------------------------------------
# Request rates


def test_the_user_rate_gives_429_with_retry_after(users, monkeypatch, seeded):
    _rates(monkeypatch, user="3/min")
    client = client_for(users["owner"])
    for _ in range(3):
        assert client.get("/api/v1/bps/").status_code == 200
    response = client.get("/api/v1/bps/")
    assert response.status_code == 429
    wait = int(response["Retry-After"])
    assert 0 < wait <= 60
    error = error_of(response)
    assert error["code"] == "throttled"
    assert error["message"].endswith(f"Expected available in {wait} seconds.")
    # Per user: another one is not held back.
    assert client_for(users["other"]).get("/api/v1/bps/").status_code == 200


def test_the_anonymous_rate_counts_per_address(monkeypatch, seeded):
    _rates(monkeypatch, anon="2/min")
    client = APIClient()
    assert [client.get("/api/v1/bps/").status_code for _ in range(3)] == [200, 200, 429]
    elsewhere = APIClient(REMOTE_ADDR="10.0.0.7")
    assert elsewhere.get("/api/v1/bps/").status_code == 200


def test_making_tokens_from_passwords_is_throttled(monkeypatch):
    _rates(monkeypatch, token_create="2/min")
    user = UserFactory()
    client = APIClient()
    body = {"username": user.username, "password": "wrong", "name": "x"}
    codes = [client.post("/api/v1/auth/token/", body, format="json").status_code for _ in range(3)]
    assert codes == [400, 400, 429]
    good = {**body, "password": "password"}
    response = client.post("/api/v1/auth/token/", good, format="json")
    assert response.status_code == 429 and int(response["Retry-After"]) > 0


# --------------------------------------------------------------------------------------------
# The daily submission quota


def test_the_quota_refuses_the_submission_past_it_and_failed_ones_do_not_count(
    users, laser, settings, capture
):
    settings.SUBMISSION_QUOTA_PER_DAY = 2
    client = client_for(users["owner"])
    assert client.get("/api/v1/quota/").json()["remaining"] == 2

    def submit(**changes):
        with capture():
            body = multipart(laser, details_json(laser, **changes))
            return client.post("/api/v1/solutions/", body, format="multipart")

    assert submit(title="first").status_code == 201
    assert submit(title="second").status_code == 201
    refused = submit(title="third")
    assert refused.status_code == 429
    wait = int(refused["Retry-After"])
    midnight = quota_of(users["owner"]).resets_at
    assert abs((timezone.now() + timedelta(seconds=wait)) - midnight) < timedelta(seconds=5)
    error = error_of(refused)
    assert error["code"] == "throttled"
    assert error["message"].startswith("daily submission quota reached: 2 of 2 BSs")
    assert error["message"].endswith(f"Expected available in {wait} seconds.")
    assert Submission.objects.filter(owner=users["owner"]).count() == 2

    quota = client.get("/api/v1/quota/").json()
    assert (quota["limit"], quota["used"], quota["remaining"]) == (2, 2, 0)
    assert quota["resets_at"] == midnight.isoformat().replace("+00:00", "Z")

    # A draft is not a submission: it is saved; submitting it is refused like the others.
    draft = submit(title="a draft", draft=True)
    assert draft.status_code == 201
    with capture():
        held = client.post(f"/api/v1/solutions/{draft.json()['id']}/submit/")
    assert held.status_code == 429

    # A BS whose scoring failed gives its place back.
    Submission.objects.filter(title="first").update(status=Status.FAILED)
    assert client.get("/api/v1/quota/").json()["remaining"] == 1
    assert submit(title="third").status_code == 201
    assert submit(title="fourth").status_code == 429
    # Another user has a quota of their own.
    with capture():
        other = client_for(users["other"]).post(
            "/api/v1/solutions/", multipart(laser, details_json(laser)), format="multipart"
        )
    assert other.status_code == 201


def test_yesterday_s_submissions_do_not_count(users, laser, settings, capture):
    settings.SUBMISSION_QUOTA_PER_DAY = 1
    client = client_for(users["owner"])
    with capture():
        first = client.post(
            "/api/v1/solutions/", multipart(laser, details_json(laser)), format="multipart"
        )
    Submission.objects.filter(pk=first.json()["id"]).update(
        submitted_at=quota_of(users["owner"]).resets_at - timedelta(days=1, seconds=1)
    )
    assert client.get("/api/v1/quota/").json()["used"] == 0
    with capture():
        second = client.post(
            "/api/v1/solutions/", multipart(laser, details_json(laser)), format="multipart"
        )
    assert second.status_code == 201


def test_the_quota_needs_an_account():
    response = APIClient().get("/api/v1/quota/")
    assert response.status_code == 401
