"""Request rates of the costly pages (portal/ratelimits.py): the score-table exports, the BS
page and the helpers page answer 429 with Retry-After past their rate, per user when signed in
and per address when anonymous, and a forged X-Forwarded-For makes no new address."""

from __future__ import annotations

import pytest
from django.test import Client
from django.urls import reverse

from portal.ratelimits import Rate, RateError, rate_parse
from tests.factories import UserFactory
from tests.scoring.factories_table import scored_bs

pytestmark = pytest.mark.django_db

EXPORT = reverse("scoring:table") + "?format=csv"
HELPERS = reverse("submissions:helpers")


@pytest.fixture
def rates(settings):
    """Small rates, so that each test makes a few requests (the defaults: base.py)."""
    settings.PAGE_THROTTLE_RATES = {
        "export": {"user": "3/min", "anon": "2/min"},
        "solution_page": {"user": "3/min", "anon": "2/min"},
        "helpers": {"user": "3/min"},
        "token_create": {"user": "2/min"},
    }


def _signed_in() -> Client:
    client = Client()
    client.force_login(UserFactory())
    return client


def _statuses(client: Client, path: str, n: int, **extra: str) -> list[int]:
    return [client.get(path, **extra).status_code for _ in range(n)]


def _assert_429(response) -> None:
    assert response.status_code == 429
    assert 1 <= int(response["Retry-After"]) <= 60
    page = " ".join(response.content.decode().split())
    assert "<h1>Too many requests</h1>" in page
    assert f"Try again in {response['Retry-After']} second" in page


def test_rates_are_read_as_drf_writes_them():
    assert rate_parse("30/min") == Rate(30, 60)
    assert rate_parse("5/s") == Rate(5, 1)
    assert rate_parse("100/hour") == Rate(100, 3600)
    assert str(rate_parse("1/day")) == "1 a day"
    for bad in ("", "30", "x/min", "30/fortnight", "-1/min"):
        with pytest.raises(RateError):
            rate_parse(bad)


def test_the_default_rates_are_valid(settings):
    for scope in settings.PAGE_THROTTLE_RATES.values():
        for text in scope.values():
            assert rate_parse(text).requests > 0


# --------------------------------------------------------------------------------------------
# The score-table exports


def test_exports_are_limited_per_address_for_anonymous_visitors(rates):
    scored_bs()
    client = Client()
    assert _statuses(client, EXPORT, 2) == [200, 200]
    refused = client.get(EXPORT)
    _assert_429(refused)
    assert "score-table exports" in refused.content.decode()
    # The table page itself is not an export.
    assert client.get(reverse("scoring:table")).status_code == 200
    # Another address is another visitor.
    assert client.get(EXPORT, REMOTE_ADDR="203.0.113.7").status_code == 200


def test_a_rotating_x_forwarded_for_does_not_pass_the_export_rate(rates, settings):
    assert settings.NUM_PROXIES == 0
    client = Client()
    statuses = [
        client.get(EXPORT, HTTP_X_FORWARDED_FOR=f"198.51.100.{number}").status_code
        for number in range(3)
    ]
    assert statuses == [200, 200, 429]


def test_behind_a_proxy_the_export_rate_counts_the_address_the_proxy_saw(rates, settings):
    settings.NUM_PROXIES = 1
    client = Client()
    for number in range(2):
        forged = f"192.0.2.{number}, 203.0.113.9"  # the proxy appends what it saw
        assert client.get(EXPORT, HTTP_X_FORWARDED_FOR=forged).status_code == 200
    assert client.get(EXPORT, HTTP_X_FORWARDED_FOR="203.0.113.9").status_code == 429
    assert client.get(EXPORT, HTTP_X_FORWARDED_FOR="203.0.113.10").status_code == 200


def test_exports_are_limited_per_user(rates):
    scored_bs()
    client = _signed_in()
    assert _statuses(client, EXPORT, 3) == [200] * 3
    # Every format and view counts against the one rate.
    _assert_429(client.get(reverse("scoring:table") + "?format=json&sort=-ate_mean"))
    # Another user from the same address is not held back.
    assert _signed_in().get(EXPORT).status_code == 200


# --------------------------------------------------------------------------------------------
# The BS page


def test_the_bs_page_is_limited_per_address_for_anonymous_visitors(rates):
    page = scored_bs().submission.get_absolute_url()
    client = Client()
    assert _statuses(client, page, 2) == [200, 200]
    refused = client.get(page)
    _assert_429(refused)
    assert "Benchmark Solution pages" in refused.content.decode()
    assert client.get(page, HTTP_X_FORWARDED_FOR="198.51.100.1").status_code == 429
    assert client.get(page, REMOTE_ADDR="203.0.113.7").status_code == 200


def test_the_bs_page_is_limited_per_user(rates):
    page = scored_bs().submission.get_absolute_url()
    client = _signed_in()
    assert _statuses(client, page, 3) == [200] * 3
    _assert_429(client.get(page))
    assert _signed_in().get(page).status_code == 200


# --------------------------------------------------------------------------------------------
# The helpers page


def test_the_helpers_page_is_limited_per_user_get_and_post_alike(rates):
    client = _signed_in()
    assert _statuses(client, HELPERS, 2) == [200, 200]
    # A post without its file is a 400, and counts as the page's third request.
    assert client.post(HELPERS, {"helper": "corners"}).status_code == 400
    _assert_429(client.post(HELPERS, {"helper": "corners"}))
    _assert_429(client.get(HELPERS))
    assert _signed_in().get(HELPERS).status_code == 200


def test_anonymous_visitors_of_the_helpers_page_are_sent_to_sign_in(rates):
    client = Client()
    assert {r.status_code for r in (client.get(HELPERS) for _ in range(5))} == {302}
