"""Personal API tokens: made, named and revoked by their owner; only a hash is stored.

The key is `secrets.token_urlsafe(32)` (43 characters, 256 bits): unguessable, so an unsalted
sha256 is enough to find the token without ever storing the key (it cannot be recovered from
the database). A revoked token, or one whose user is inactive, authenticates nobody.

A revoked token is kept API_TOKEN_REVOKED_RETENTION_DAYS (its owner sees when it was
revoked), then deleted (`tokens_prune_revoked`): daily for everyone (portal.tasks), and for
its owner whenever they make a new token, so that a list never fills with old revocations.
"""

from __future__ import annotations

import hashlib
import secrets
from datetime import timedelta

from django.conf import settings
from django.contrib.auth.models import AbstractBaseUser
from django.db.models import QuerySet
from django.utils import timezone

from portal.errors import DomainError
from portal.models import ApiToken

PREFIX_LENGTH = 8
NAME_MAX_LENGTH = 100
MAX_ACTIVE_TOKENS = 50  # per user: enough for every machine, not a way to fill the table
# last_used_at is written at most this often per token (not one write per request).
LAST_USED_RESOLUTION = timedelta(minutes=1)


class TokenError(DomainError):
    """A token that cannot be made or revoked; `field` names the input concerned."""

    def __init__(self, message: str, *, field: str | None = None):
        super().__init__(message)
        self.message = message
        self.field = field


def _hash(key: str) -> str:
    return hashlib.sha256(key.encode()).hexdigest()


def tokens_of(user: AbstractBaseUser) -> QuerySet[ApiToken]:
    return ApiToken.objects.filter(user=user.pk).order_by("-created_at", "-pk")


def token_create(*, user: AbstractBaseUser, name: str) -> tuple[ApiToken, str]:
    """A new token of `user` and its key: the only time the key exists outside the client."""
    name = (name or "").strip()
    if not name:
        raise TokenError("give the token a name (the machine or script it is for)", field="name")
    if len(name) > NAME_MAX_LENGTH:
        raise TokenError(f"a token name has at most {NAME_MAX_LENGTH} characters", field="name")
    if "\x00" in name:
        raise TokenError("a token name cannot contain NUL characters", field="name")
    tokens_prune_revoked(user=user)
    active = tokens_of(user).filter(revoked_at__isnull=True).count()
    if active >= MAX_ACTIVE_TOKENS:
        raise TokenError(
            f"you have {active} active tokens: revoke one before making another", field="name"
        )
    key = secrets.token_urlsafe(32)
    token = ApiToken.objects.create(
        user=user, name=name, prefix=key[:PREFIX_LENGTH], key_hash=_hash(key)
    )
    return token, key


def token_revoke(*, token: ApiToken, user: AbstractBaseUser) -> ApiToken:
    """Revoke one of the user's tokens (revoking a revoked token changes nothing)."""
    if token.user_id != user.pk:
        raise TokenError("only the owner of a token may revoke it")
    if token.revoked_at is None:
        token.revoked_at = timezone.now()
        ApiToken.objects.filter(pk=token.pk, revoked_at__isnull=True).update(
            revoked_at=token.revoked_at
        )
    return token


def tokens_prune_revoked(*, user: AbstractBaseUser | None = None) -> int:
    """Delete the tokens revoked more than API_TOKEN_REVOKED_RETENTION_DAYS ago (of `user`
    only, or of everyone); the number deleted. Active tokens are never touched."""
    cutoff = timezone.now() - timedelta(days=settings.API_TOKEN_REVOKED_RETENTION_DAYS)
    old = ApiToken.objects.filter(revoked_at__isnull=False, revoked_at__lt=cutoff)
    if user is not None:
        old = old.filter(user=user.pk)
    deleted, _ = old.delete()
    return deleted


def token_authenticate(key: str) -> ApiToken | None:
    """The active token with this key (its user active), or None; notes when it was used."""
    if not key or len(key) > 200:
        return None
    token = (
        ApiToken.objects.select_related("user")
        .filter(key_hash=_hash(key), revoked_at__isnull=True)
        .first()
    )
    if token is None or not token.user.is_active:
        return None
    now = timezone.now()
    if token.last_used_at is None or now - token.last_used_at >= LAST_USED_RESOLUTION:
        ApiToken.objects.filter(pk=token.pk).update(last_used_at=now)
        token.last_used_at = now
    return token
