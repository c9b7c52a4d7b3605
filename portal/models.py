"""The portal's own records: personal API tokens.

A token's key is shown to its owner once, when it is made; only its sha256 is stored (and its
first characters, so that the owner can tell tokens apart). See `portal.tokens`.
"""

from __future__ import annotations

from django.conf import settings
from django.db import models


class ApiToken(models.Model):
    """A personal token for the API (`Authorization: Token <key>`), named by its owner."""

    user = models.ForeignKey(
        settings.AUTH_USER_MODEL, on_delete=models.CASCADE, related_name="api_tokens"
    )
    name = models.CharField(max_length=100, help_text="What the owner calls it (a machine...).")
    prefix = models.CharField(max_length=8, help_text="The key's first 8 characters.")
    key_hash = models.CharField(max_length=64, unique=True, help_text="sha256 of the key, hex.")
    created_at = models.DateTimeField(auto_now_add=True)
    last_used_at = models.DateTimeField(null=True, blank=True)
    revoked_at = models.DateTimeField(null=True, blank=True)

    class Meta:
        ordering = ["-created_at", "-pk"]
        indexes = [models.Index(fields=["user", "-created_at"], name="apitoken_user_created")]

    def __str__(self) -> str:
        return f"{self.name} ({self.prefix}…) of {self.user_id}"

    @property
    def revoked(self) -> bool:
        return self.revoked_at is not None


class Role(models.TextChoices):
    """The portal's roles (portal.roles): what each may do is written there."""

    SUBMITTER = "submitter", "submitter"
    REVIEWER = "reviewer", "reviewer"
    CURATOR = "curator", "curator"


class RoleChange(models.Model):
    """One appointment or removal: who changed whose role, when, and from where.

    Written by `portal.roles` only, in the same transaction as the change itself, so the record
    and the role never disagree. A change that changes nothing (appointing a reviewer twice)
    leaves no record.
    """

    class Action(models.TextChoices):
        GRANTED = "granted", "appointed"
        REVOKED = "revoked", "removed"

    class Via(models.TextChoices):
        PAGE = "page", "the roles page"
        COMMAND = "command", "manage.py roles"

    user = models.ForeignKey(
        settings.AUTH_USER_MODEL, on_delete=models.CASCADE, related_name="role_changes"
    )
    role = models.CharField(max_length=10, choices=Role.choices)
    action = models.CharField(max_length=10, choices=Action.choices)
    # Null for the command line, where nobody is signed in; the name stays if the actor's
    # account is deleted later.
    actor = models.ForeignKey(
        settings.AUTH_USER_MODEL,
        null=True,
        blank=True,
        on_delete=models.SET_NULL,
        related_name="+",
    )
    actor_name = models.CharField(max_length=150)
    via = models.CharField(max_length=10, choices=Via.choices)
    at = models.DateTimeField(auto_now_add=True)

    class Meta:
        ordering = ["-at", "-pk"]
        indexes = [models.Index(fields=["user", "-at"], name="rolechange_user_at")]

    def __str__(self) -> str:
        return f"{self.actor_name} {self.get_action_display()} {self.role} {self.user_id}"
