"""Appointing and removing reviewers: the service (portal.roles), the curators' roles page, the
admin a curator opens from it."""

import pytest
from django.contrib.auth import get_user_model
from django.contrib.messages import get_messages
from django.urls import reverse

from portal.models import Role, RoleChange
from portal.roles import (
    RoleError,
    is_curator,
    is_reviewer,
    role_grant,
    role_revoke,
)
from tests.factories import CuratorFactory, ReviewerFactory, UserFactory

pytestmark = pytest.mark.django_db

PAGE = RoleChange.Via.PAGE


# --------------------------------------------------------------------------------------------
# The service


def test_a_curator_appoints_a_reviewer_and_the_change_is_recorded():
    curator, ada = CuratorFactory(), UserFactory(username="ada")
    record = role_grant(user=ada, role=Role.REVIEWER, actor=curator, via=PAGE)
    assert is_reviewer(get_user_model().objects.get(pk=ada.pk))
    assert record is not None
    assert (record.user, record.role, record.action, record.actor, record.actor_name) == (
        ada,
        Role.REVIEWER,
        RoleChange.Action.GRANTED,
        curator,
        curator.username,
    )
    assert RoleChange.objects.count() == 1


def test_appointing_twice_changes_nothing_and_records_nothing_more():
    curator, ada = CuratorFactory(), UserFactory()
    role_grant(user=ada, role=Role.REVIEWER, actor=curator, via=PAGE)
    assert role_grant(user=ada, role=Role.REVIEWER, actor=curator, via=PAGE) is None
    assert ada.groups.count() == 1
    assert RoleChange.objects.count() == 1


def test_removing_a_reviewer_then_removing_again():
    curator, reviewer = CuratorFactory(), ReviewerFactory()
    record = role_revoke(user=reviewer, role=Role.REVIEWER, actor=curator, via=PAGE)
    assert record.action == RoleChange.Action.REVOKED
    assert not is_reviewer(get_user_model().objects.get(pk=reviewer.pk))
    assert role_revoke(user=reviewer, role=Role.REVIEWER, actor=curator, via=PAGE) is None
    assert RoleChange.objects.count() == 1


def test_a_curator_changes_no_curator_not_even_themselves():
    curator, other = CuratorFactory(), CuratorFactory(username="bea")
    with pytest.raises(RoleError, match="your own role"):
        role_grant(user=curator, role=Role.REVIEWER, actor=curator, via=PAGE)
    with pytest.raises(RoleError, match="bea is a curator"):
        role_revoke(user=other, role=Role.REVIEWER, actor=curator, via=PAGE)
    with pytest.raises(RoleError, match="superuser"):
        role_revoke(user=other, role=Role.CURATOR, actor=curator, via=PAGE)
    with pytest.raises(RoleError, match="superuser"):
        role_grant(user=UserFactory(), role=Role.CURATOR, actor=curator, via=PAGE)
    assert is_curator(get_user_model().objects.get(pk=other.pk))
    assert not RoleChange.objects.exists()


def test_only_curators_change_roles():
    for actor in (UserFactory(), ReviewerFactory()):
        with pytest.raises(RoleError, match="only curators"):
            role_grant(user=UserFactory(), role=Role.REVIEWER, actor=actor, via=PAGE)
    assert not RoleChange.objects.exists()


def test_a_superuser_and_the_command_line_change_curators():
    root = get_user_model().objects.create_superuser("root", "root@example.org", "pw")
    curator = CuratorFactory()
    role_revoke(user=curator, role=Role.CURATOR, actor=root, via=PAGE)
    assert not is_curator(get_user_model().objects.get(pk=curator.pk))
    assert not curator.groups.filter(name="curators").exists()
    record = role_grant(user=curator, role=Role.CURATOR, actor=None, via=RoleChange.Via.COMMAND)
    assert is_curator(get_user_model().objects.get(pk=curator.pk))
    assert curator.groups.filter(name="curators").exists()
    assert (record.actor, record.actor_name) == (None, "manage.py roles")
    with pytest.raises(RoleError, match="root is a superuser"):
        role_revoke(user=root, role=Role.CURATOR, actor=None, via=RoleChange.Via.COMMAND)


def test_nobody_grants_the_submitter_role():
    with pytest.raises(RoleError, match="everyone who signs up"):
        role_grant(user=UserFactory(), role=Role.SUBMITTER, actor=None, via=RoleChange.Via.COMMAND)


# --------------------------------------------------------------------------------------------
# The roles page


def test_the_roles_page_lists_accounts_with_their_roles_and_finds_them(client):
    curator = CuratorFactory(username="carla")
    ReviewerFactory(username="rita")
    UserFactory(username="sam", email="sam@lab.example")
    client.force_login(curator)
    html = client.get(reverse("roles")).content.decode()
    for name, role in (("carla", "curator"), ("rita", "reviewer"), ("sam", "submitter")):
        user = get_user_model().objects.get(username=name)
        assert f'id="user-{user.pk}" data-role="{role}"' in html
    found = client.get(reverse("roles"), {"q": "LAB.example"}).content.decode()
    assert "sam" in found and "rita" not in found


def test_a_curator_appoints_and_removes_a_reviewer_on_the_page(client):
    curator, ada = CuratorFactory(), UserFactory(username="ada")
    client.force_login(curator)
    response = client.post(reverse("roles") + "?q=ada", {"user": ada.pk, "action": "grant"})
    assert response.status_code == 302 and response["Location"] == reverse("roles") + "?q=ada"
    assert is_reviewer(get_user_model().objects.get(pk=ada.pk))
    said = [str(m) for m in get_messages(response.wsgi_request)]
    assert said == ["ada is now a reviewer: they read every submitted BS."]
    page = client.get(reverse("roles")).content.decode()
    assert f'id="user-{ada.pk}" data-role="reviewer"' in page and "appointed reviewer" in page
    response = client.post(reverse("roles"), {"user": ada.pk, "action": "revoke"}, follow=True)
    assert "ada is no longer a reviewer." in response.content.decode()
    assert not is_reviewer(get_user_model().objects.get(pk=ada.pk))
    actions = list(RoleChange.objects.order_by("pk").values_list("action", "actor", "via"))
    assert actions == [("granted", curator.pk, "page"), ("revoked", curator.pk, "page")]


def test_the_page_refuses_to_touch_a_curator_and_says_why(client):
    curator, other = CuratorFactory(), CuratorFactory(username="bea")
    client.force_login(curator)
    page = client.get(reverse("roles")).content.decode()
    assert "curators review already" in page
    response = client.post(reverse("roles"), {"user": other.pk, "action": "grant"}, follow=True)
    assert "Nothing changed: bea is a curator" in response.content.decode()
    assert not RoleChange.objects.exists()
    response = client.post(reverse("roles"), {"user": 999999, "action": "grant"}, follow=True)
    assert "no such account" in response.content.decode()


def test_submitters_and_reviewers_are_refused_the_page_and_anonymous_visitors_sent_to_log_in(
    client,
):
    target = UserFactory()
    for user in (UserFactory(), ReviewerFactory()):
        client.force_login(user)
        assert client.get(reverse("roles")).status_code == 403
        refused = client.post(reverse("roles"), {"user": target.pk, "action": "grant"})
        assert refused.status_code == 403
    client.logout()
    response = client.get(reverse("roles"))
    assert response.status_code == 302 and response["Location"].startswith(reverse("login"))
    assert not target.groups.exists() and not RoleChange.objects.exists()


def test_the_navigation_links_the_roles_page_for_curators_only(client):
    client.force_login(CuratorFactory())
    assert 'id="nav-roles"' in client.get(reverse("home")).content.decode()
    client.force_login(ReviewerFactory())
    assert 'id="nav-roles"' not in client.get(reverse("home")).content.decode()


# --------------------------------------------------------------------------------------------
# The admin a curator reaches from the roles page


def test_a_curator_finds_something_to_view_in_the_admin_and_the_way_to_the_roles_page(client):
    curator = CuratorFactory()
    client.force_login(curator)
    roles_page = client.get(reverse("roles")).content.decode()
    assert f'href="{reverse("admin:index")}"' in roles_page
    index = client.get(reverse("admin:index")).content.decode()
    assert "have permission to view or edit anything" not in index
    assert f'href="{reverse("roles")}"' in index
    assert client.get(reverse("admin:auth_user_changelist")).status_code == 200
    # View, never change: a curator who could edit accounts could make themselves a superuser.
    change = client.post(
        reverse("admin:auth_user_change", args=[curator.pk]),
        {"username": curator.username, "is_superuser": "on", "is_staff": "on"},
    )
    assert change.status_code == 403
    assert not get_user_model().objects.get(pk=curator.pk).is_superuser


def test_the_roles_page_takes_a_bounded_number_of_queries(client, django_assert_max_num_queries):
    curator = CuratorFactory()
    for user in UserFactory.create_batch(30):
        role_grant(user=user, role=Role.REVIEWER, actor=curator, via=PAGE)
    UserFactory.create_batch(30)
    client.force_login(curator)
    with django_assert_max_num_queries(8):
        html = client.get(reverse("roles")).content.decode()
    assert html.count('data-role="reviewer"') == 30
    assert "page 1 of 2" in html
    assert html.count("appointed reviewer") == 20  # the latest changes, newest first
