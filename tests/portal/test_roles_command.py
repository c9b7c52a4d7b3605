"""`manage.py roles`: grant, revoke, list; unknown users; exit codes; idempotent."""

import subprocess
import sys
from io import StringIO
from pathlib import Path

import pytest
from django.contrib.auth import get_user_model
from django.core.management import CommandError, call_command

from portal.models import RoleChange
from portal.roles import is_curator, is_reviewer
from tests.factories import CuratorFactory, ReviewerFactory, UserFactory

pytestmark = pytest.mark.django_db

REPO = Path(__file__).resolve().parents[2]


def _roles(*args: str) -> str:
    out = StringIO()
    call_command("roles", *args, stdout=out)
    return out.getvalue()


def _fresh(user):
    return get_user_model().objects.get(pk=user.pk)


def test_grant_then_grant_again_then_revoke_a_reviewer():
    ada = UserFactory(username="ada")
    assert _roles("grant", "reviewer", "ada") == "ada is now a reviewer\n"
    assert is_reviewer(_fresh(ada))
    assert _roles("grant", "reviewer", "ada") == "ada is already a reviewer: nothing changed\n"
    assert _roles("revoke", "reviewer", "ada") == "ada is no longer a reviewer\n"
    assert _roles("revoke", "reviewer", "ada") == "ada is not a reviewer: nothing changed\n"
    assert not is_reviewer(_fresh(ada))
    changes = RoleChange.objects.order_by("pk").values_list("action", "actor_name", "via")
    assert list(changes) == [
        ("granted", "manage.py roles", "command"),
        ("revoked", "manage.py roles", "command"),
    ]


def test_an_unknown_user_changes_nobody():
    ada = UserFactory(username="ada")
    with pytest.raises(CommandError, match="no such user: nobody") as refused:
        _roles("grant", "reviewer", "ada", "nobody")
    assert refused.value.returncode == 1
    assert not is_reviewer(_fresh(ada)) and not RoleChange.objects.exists()


def test_a_refused_change_changes_nobody():
    ada = UserFactory(username="ada")
    get_user_model().objects.create_superuser("root", "root@example.org", "pw")
    CuratorFactory(username="carla")
    with pytest.raises(CommandError, match="root is a superuser"):
        _roles("revoke", "curator", "carla", "root")
    assert is_curator(get_user_model().objects.get(username="carla"))
    assert not is_reviewer(_fresh(ada)) and not RoleChange.objects.exists()


def test_grant_and_revoke_a_curator():
    bea = UserFactory(username="bea")
    assert _roles("grant", "curator", "bea") == "bea is now a curator\n"
    bea = _fresh(bea)
    assert is_curator(bea) and bea.groups.filter(name="curators").exists()
    assert _roles("revoke", "curator", "bea") == "bea is no longer a curator\n"
    assert not is_curator(_fresh(bea))


def test_list_names_every_curator_and_reviewer_and_no_submitter():
    assert _roles("list") == "No curator and no reviewer: everyone is a submitter.\n"
    CuratorFactory(username="carla")
    ReviewerFactory(username="rita", email="rita@lab.example")
    UserFactory(username="sam")
    lines = _roles("list").splitlines()
    assert [line.split() for line in lines] == [
        ["curator", "carla", "carla@example.org"],
        ["reviewer", "rita", "rita@lab.example"],
    ]


def test_a_usage_error_exits_2_from_the_shell():
    """As an operator runs it (an unknown user exits 1: CommandError's returncode, above)."""

    def run(*args: str) -> subprocess.CompletedProcess:
        return subprocess.run(
            [sys.executable, "manage.py", "roles", *args],
            cwd=REPO,
            capture_output=True,
            text=True,
            check=False,
        )

    usage = run("grant", "reviewr", "ada")
    assert usage.returncode == 2 and "invalid choice: 'reviewr'" in usage.stderr
    assert run().returncode == 2
