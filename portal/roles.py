"""The three roles of the portal, and how they change.

- submitter: anyone who signs up; sees and changes their own BSs.
- reviewer: member of the `reviewers` group; reads every submitted BS, hidden ones included,
  and changes nothing.
- curator: staff; manages the catalog and the ground truth, appoints and removes reviewers.
  Curators are also in the `curators` group, which carries the admin's view permissions
  (`curator_permissions_ensure`), never a change permission on accounts: a curator who could
  edit users in the admin could make themselves a superuser.

Who may change a role (`role_grant`, `role_revoke`):
- a curator appoints and removes reviewers (the roles page), but leaves curators alone, their
  own account included: a curator cannot demote another curator, nor themselves by mistake;
- a superuser may change anyone's role, and the command line (`manage.py roles`, run by whoever
  operates the server, `actor=None`) may too; only they make or remove curators.
Every change is recorded as a `RoleChange`, in the same transaction; a change that changes
nothing (appointing a reviewer twice) is no error and leaves no record.
"""

from __future__ import annotations

from django.contrib.auth import get_user_model
from django.contrib.auth.models import AbstractBaseUser, AnonymousUser, Group, Permission
from django.db import transaction
from django.db.models import Exists, OuterRef, Q, QuerySet

from portal.errors import DomainError
from portal.models import Role, RoleChange

REVIEWERS_GROUP = "reviewers"
CURATORS_GROUP = "curators"
# What a curator may see in the admin (app label, model): view permissions only.
CURATOR_ADMIN_VIEWS = (
    ("auth", "user"),
    ("auth", "group"),
    ("portal", "rolechange"),
    ("catalog", "sensorstream"),
    ("catalog", "location"),
    ("catalog", "dataset"),
    ("catalog", "benchmarkproblem"),
    ("catalog", "bpinstance"),
    ("groundtruth", "groundtruthseries"),
    ("groundtruth", "groundtruthversion"),
)

User = AbstractBaseUser | AnonymousUser


def is_curator(user: User) -> bool:
    return bool(user.is_authenticated and user.is_active and user.is_staff)


def is_reviewer(user: User) -> bool:
    """Reviewers read everything; curators (staff) can too."""
    if not (user.is_authenticated and user.is_active):
        return False
    return is_curator(user) or user.groups.filter(name=REVIEWERS_GROUP).exists()


def role_of(user: User) -> str:
    if is_curator(user):
        return "curator"
    if is_reviewer(user):
        return "reviewer"
    return "submitter" if user.is_authenticated else "anonymous"


# --------------------------------------------------------------------------------------------
# Changes


class RoleError(DomainError):
    """A role change that is refused, in words for the page and the command line."""

    def __init__(self, message: str) -> None:
        super().__init__(message)
        self.message = message


def role_grant(
    *, user: AbstractBaseUser, role: Role, actor: AbstractBaseUser | None, via: RoleChange.Via
) -> RoleChange | None:
    """Give `user` the role; the record of the change, or None if they had it already."""
    return _role_change(user=user, role=role, on=True, actor=actor, via=via)


def role_revoke(
    *, user: AbstractBaseUser, role: Role, actor: AbstractBaseUser | None, via: RoleChange.Via
) -> RoleChange | None:
    """Take the role from `user`; the record of the change, or None if they did not have it."""
    return _role_change(user=user, role=role, on=False, actor=actor, via=via)


def _role_change(
    *,
    user: AbstractBaseUser,
    role: Role,
    on: bool,
    actor: AbstractBaseUser | None,
    via: RoleChange.Via,
) -> RoleChange | None:
    role = Role(role)
    if role == Role.SUBMITTER:
        raise RoleError("everyone who signs up is a submitter: there is nothing to change")
    with transaction.atomic():
        # Locked, so that two curators changing the same account one after the other each see
        # the other's result (and record a change only if theirs made one).
        user = get_user_model().objects.select_for_update().get(pk=user.pk)
        _check_may_change(user=user, role=role, actor=actor)
        if role == Role.REVIEWER:
            changed = _set_member(user, REVIEWERS_GROUP, on)
        else:
            changed = _set_curator(user, on)
        if not changed:
            return None
        return RoleChange.objects.create(
            user=user,
            role=role,
            action=RoleChange.Action.GRANTED if on else RoleChange.Action.REVOKED,
            actor=actor,
            actor_name=actor.get_username() if actor is not None else "manage.py roles",
            via=via,
        )


def _check_may_change(
    *, user: AbstractBaseUser, role: Role, actor: AbstractBaseUser | None
) -> None:
    if actor is None or (actor.is_active and actor.is_superuser):
        return
    if not is_curator(actor):
        raise RoleError("only curators change roles")
    if role == Role.CURATOR:
        raise RoleError(
            "curators are made and removed by a superuser (the admin) or with manage.py roles"
        )
    if user.is_staff:
        whose = "your own role" if user.pk == actor.pk else f"{user.get_username()} is a curator"
        raise RoleError(
            f"{whose}: a curator's role is changed by a superuser (the admin) or with "
            "manage.py roles, not here"
        )


def _set_member(user: AbstractBaseUser, group_name: str, on: bool) -> bool:
    # The groups come from portal/migrations/0001_roles.py; get_or_create keeps this working
    # on a database where one was removed by hand.
    group, _ = Group.objects.get_or_create(name=group_name)
    member = user.groups.filter(pk=group.pk).exists()
    if member == on:
        return False
    if on:
        user.groups.add(group)
    else:
        user.groups.remove(group)
    return True


def _set_curator(user: AbstractBaseUser, on: bool) -> bool:
    if not on and user.is_superuser:
        raise RoleError(
            f"{user.get_username()} is a superuser, who is always a curator: change that "
            "in the admin"
        )
    in_group = _set_member(user, CURATORS_GROUP, on)
    if user.is_staff == on:
        return in_group
    user.is_staff = on
    user.save(update_fields=["is_staff"])
    return True


def curator_permissions_ensure(*, using: str = "default", **kwargs: object) -> None:
    """Give the curators group the admin's view permissions (CURATOR_ADMIN_VIEWS).

    Connected to post_migrate for every app: permissions exist only once each app has migrated,
    so a data migration could not do it on a fresh database, and the last app's signal finds
    them all. Idempotent."""
    group, _ = Group.objects.using(using).get_or_create(name=CURATORS_GROUP)
    wanted = Q()
    for app_label, model in CURATOR_ADMIN_VIEWS:
        wanted |= Q(
            content_type__app_label=app_label,
            content_type__model=model,
            codename=f"view_{model}",
        )
    group.permissions.add(*Permission.objects.using(using).filter(wanted))


# --------------------------------------------------------------------------------------------
# Reads


def users_with_roles(*, search: str = "") -> QuerySet:
    """Every account, with `in_reviewers` (a bool) for its role, filtered by a text found in
    the username, the e-mail address or the name; curators first, then by username."""
    members = Group.objects.filter(name=REVIEWERS_GROUP, user=OuterRef("pk"))
    queryset = get_user_model().objects.annotate(in_reviewers=Exists(members))
    search = search.strip()
    if search:
        queryset = queryset.filter(
            Q(username__icontains=search)
            | Q(email__icontains=search)
            | Q(first_name__icontains=search)
            | Q(last_name__icontains=search)
        )
    return queryset.order_by("-is_staff", "-in_reviewers", "username")


def role_shown(user: AbstractBaseUser) -> Role:
    """The role of a row of `users_with_roles` (no query)."""
    if user.is_active and user.is_staff:
        return Role.CURATOR
    if user.is_active and user.in_reviewers:
        return Role.REVIEWER
    return Role.SUBMITTER


def role_changes_recent(*, limit: int = 20) -> QuerySet[RoleChange]:
    return RoleChange.objects.select_related("user")[:limit]
