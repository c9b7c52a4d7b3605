"""The three roles of the portal.

- submitter: anyone who signs up; sees and changes their own BSs.
- reviewer: member of the `reviewers` group; reads every submitted BS, hidden ones included,
  and changes nothing.
- curator: staff; manages the catalog and the ground truth.
"""

from django.contrib.auth.models import AbstractBaseUser, AnonymousUser

REVIEWERS_GROUP = "reviewers"
CURATORS_GROUP = "curators"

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
