"""The portal's own lists (a user's API tokens, page and API; the accounts with a role and the
latest role changes) cost the same queries for N and 3N rows (no N+1)."""

from __future__ import annotations

import itertools

import pytest
from django.urls import reverse
from django.utils import timezone

from portal.models import ApiToken, Role, RoleChange
from portal.roles import role_grant
from tests.api.conftest import client_for
from tests.factories import CuratorFactory, UserFactory
from tests.list_queries import assert_flat_queries, html_count, json_rows

pytestmark = pytest.mark.django_db
_serial = itertools.count(1)


def _tokens(user):
    """Active and revoked tokens in turn (made directly: the service caps active ones)."""

    def seed(count: int) -> None:
        for _ in range(count):
            n = next(_serial)
            ApiToken.objects.create(
                user=user,
                name=f"qtoken-{n}",
                prefix=f"q{n:07d}",
                key_hash=f"{n:064x}",
                revoked_at=timezone.now() if n % 2 else None,
            )

    return seed


def _reviewers(curator):
    def seed(count: int) -> None:
        for _ in range(count):
            user = UserFactory(username=f"qreviewer-{next(_serial)}")
            role_grant(user=user, role=Role.REVIEWER, actor=curator, via=RoleChange.Via.PAGE)

    return seed


def test_the_profile_page_lists_the_tokens_without_n_plus_1(client, django_assert_max_num_queries):
    user = UserFactory()
    client.force_login(user)
    assert_flat_queries(
        lambda: client.get(reverse("profile")),
        _tokens(user),
        cap=8,
        listed=html_count(r"qtoken-\d+"),
        assert_max_num_queries=django_assert_max_num_queries,
    )


def test_the_tokens_endpoint_lists_without_n_plus_1(django_assert_max_num_queries):
    user = UserFactory()
    api = client_for(user)
    assert_flat_queries(
        lambda: api.get("/api/v1/auth/tokens/"),
        _tokens(user),
        cap=8,
        listed=lambda answer: json_rows(answer) - 1,  # client_for's own token is listed too
        assert_max_num_queries=django_assert_max_num_queries,
    )


def test_the_roles_page_lists_accounts_and_changes_without_n_plus_1(
    client, django_assert_max_num_queries
):
    curator = CuratorFactory()
    client.force_login(curator)
    page = html_count(r'id="user-\d+" data-role="reviewer"')
    changes = html_count(r'data-label="account">qreviewer-\d+')  # the latest changes' rows
    assert_flat_queries(
        lambda: client.get(reverse("roles")),
        _reviewers(curator),
        cap=8,
        listed=page,
        assert_max_num_queries=django_assert_max_num_queries,
    )
    assert changes(client.get(reverse("roles"))) == 3 * 3
