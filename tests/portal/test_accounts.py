"""Sign-up, log-in, log-out, and the three roles."""

import pytest
from django.contrib.auth import get_user_model
from django.contrib.auth.models import AnonymousUser
from django.urls import reverse

from portal.roles import is_curator, is_reviewer, role_of
from tests.factories import CuratorFactory, ReviewerFactory, UserFactory

pytestmark = pytest.mark.django_db


def test_sign_up_makes_a_logged_in_submitter(client):
    response = client.post(
        reverse("signup"),
        {
            "username": "ada",
            "email": "ada@example.org",
            "password1": "a-long-passphrase-42",
            "password2": "a-long-passphrase-42",
        },
    )
    assert response.status_code == 302
    user = get_user_model().objects.get(username="ada")
    assert role_of(user) == "submitter" and not user.is_staff
    assert user.password.startswith("md5$") or user.password.startswith("argon2")
    page = client.get(reverse("home")).content.decode()
    assert "ada" in page and "Log out" in page


def test_sign_up_refuses_a_weak_password(client):
    response = client.post(
        reverse("signup"),
        {"username": "bob", "email": "b@example.org", "password1": "123", "password2": "123"},
    )
    assert response.status_code == 200
    assert not get_user_model().objects.filter(username="bob").exists()


def test_log_in_and_out(client):
    UserFactory(username="carla")
    response = client.post(reverse("login"), {"username": "carla", "password": "password"})
    assert response.status_code == 302
    assert "carla" in client.get(reverse("home")).content.decode()
    client.post(reverse("logout"))
    assert "Log in" in client.get(reverse("home")).content.decode()


def test_roles():
    submitter, reviewer, curator = UserFactory(), ReviewerFactory(), CuratorFactory()
    assert [role_of(u) for u in (submitter, reviewer, curator)] == [
        "submitter",
        "reviewer",
        "curator",
    ]
    assert not is_reviewer(submitter) and is_reviewer(reviewer) and is_reviewer(curator)
    assert not is_curator(reviewer) and is_curator(curator)
    assert role_of(AnonymousUser()) == "anonymous"
    curator.is_active = False
    assert not is_curator(curator)


@pytest.mark.parametrize(
    "lookalike",
    ["\u0430lice", "\u0430l\u0456\u0441\u0435", "AL\u0406CE", "a1ice", "\u03b1lice"],
)
def test_a_username_that_passes_for_another_is_refused_at_sign_up(client, lookalike):
    UserFactory(username="alice")
    response = client.post(
        reverse("signup"),
        {
            "username": lookalike,
            "email": "mallory@example.org",
            "password1": "a-long-passphrase-42",
            "password2": "a-long-passphrase-42",
        },
    )
    assert response.status_code == 200
    assert "looks like one already taken" in response.content.decode()
    assert get_user_model().objects.count() == 1


def test_a_username_unlike_the_others_is_accepted(client):
    UserFactory(username="alice")
    response = client.post(
        reverse("signup"),
        {
            "username": "alicia",
            "email": "alicia@example.org",
            "password1": "a-long-passphrase-42",
            "password2": "a-long-passphrase-42",
        },
    )
    assert response.status_code == 302
