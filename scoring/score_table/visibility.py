"""Who sees which rows of the score table (as `submissions.selectors` for BSs)."""

from __future__ import annotations

from django.contrib.auth import get_user_model
from django.contrib.auth.models import AbstractBaseUser, AnonymousUser
from django.db.models import Exists, Q, QuerySet

from portal.roles import REVIEWERS_GROUP, is_curator, is_reviewer
from scoring.models import TableEntry

User = AbstractBaseUser | AnonymousUser


PUBLIC, EVERY, OWN = "public", "every", "own"


def table_visibility(user: User | None) -> str:
    """Which rows `user` sees: PUBLIC (the published ones: anonymous visitors), EVERY (a
    reviewer's or a curator's) or OWN (the published ones and their own hidden ones)."""
    if user is None or not user.is_authenticated:
        return PUBLIC
    return EVERY if is_reviewer(user) else OWN


def table_entries_visible_to(
    user: User | None, *, visibility: str | None = None
) -> QuerySet[TableEntry]:
    """The rows a user may see: published ones; their own hidden ones; for reviewers and
    curators every hidden one (`visibility`: `table_visibility(user)` when the caller knows
    it). (A row exists only for a scored BS: never a draft.)"""
    visibility = visibility or table_visibility(user)
    queryset = TableEntry.objects.all()
    if visibility == PUBLIC:
        return queryset.filter(published=True)
    if visibility == EVERY:
        return queryset
    return queryset.filter(Q(published=True) | Q(owner_id_copy=user.pk))


def table_visibility_key(user: User | None) -> str:
    """Which rows `user` sees, as a cache key's part, with no query: "public" for anonymous
    visitors, else the user's own ("user:<id>": their hidden rows, a reviewer's every row)."""
    if user is None or not user.is_authenticated:
        return "public"
    return f"user:{user.pk}"


def table_user_sees_public_rows_only(user: User | None) -> bool:
    """Whether `user` sees exactly the anonymous visitor's rows: anonymous, or signed in with
    no hidden row of their own and no reviewer's right to see others' (at most one query).
    Their table is then the public one, which the shared cache holds."""
    if user is None or not user.is_authenticated:
        return True
    if is_curator(user):
        return False
    own_hidden = TableEntry.objects.filter(published=False, owner_id_copy=user.pk)
    sees_more = get_user_model().objects.filter(
        Q(pk=user.pk), Q(groups__name=REVIEWERS_GROUP) | Exists(own_hidden)
    )
    return not sees_more.exists()
