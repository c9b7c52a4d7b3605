"""`manage.py roles`: appoint and remove reviewers and curators from the server's shell.

    manage.py roles list                       # every curator and reviewer
    manage.py roles grant reviewer USERNAME…   # appoint (idempotent)
    manage.py roles revoke reviewer USERNAME…  # remove (idempotent)
    manage.py roles grant curator USERNAME…    # staff, in the curators group

Whoever runs it operates the server, so it may change any role, curators included (the portal's
roles page lets curators change reviewers only: see portal.roles). Every change is recorded as
done by `manage.py roles`. Exit codes: 0 done (or nothing to change), 1 an unknown username or
a refused change (then nothing at all is changed), 2 a usage error.
"""

from django.contrib.auth import get_user_model
from django.core.management.base import BaseCommand, CommandError
from django.db import transaction

from portal.models import Role, RoleChange
from portal.roles import RoleError, role_grant, role_revoke, role_shown, users_with_roles

GRANTABLE = (Role.REVIEWER.value, Role.CURATOR.value)


class Command(BaseCommand):
    help = "List the portal's reviewers and curators, or appoint and remove them."

    def add_arguments(self, parser):
        actions = parser.add_subparsers(dest="action", required=True, metavar="ACTION")
        actions.add_parser("list", help="every curator and reviewer, with their e-mail address")
        for name, verb in (("grant", "appoint"), ("revoke", "remove")):
            sub = actions.add_parser(name, help=f"{verb} a reviewer or a curator")
            sub.add_argument("role", choices=GRANTABLE)
            sub.add_argument("usernames", nargs="+", metavar="USERNAME")

    def handle(self, *args, action: str, **options) -> None:
        if action == "list":
            self._list()
        else:
            self._change(action, Role(options["role"]), options["usernames"])

    def _list(self) -> None:
        rows = [
            (role_shown(user), user)
            for user in users_with_roles()
            if role_shown(user) != Role.SUBMITTER
        ]
        if not rows:
            self.stdout.write("No curator and no reviewer: everyone is a submitter.")
            return
        width = max(len(user.get_username()) for _, user in rows)
        for role, user in rows:
            state = "" if user.is_active else "  (inactive)"
            self.stdout.write(
                f"{role.value:<9}  {user.get_username():<{width}}  {user.email or '-'}{state}"
            )

    def _change(self, action: str, role: Role, usernames: list[str]) -> None:
        users = get_user_model().objects.filter(username__in=usernames)
        by_name = {user.get_username(): user for user in users}
        unknown = [name for name in usernames if name not in by_name]
        if unknown:
            raise CommandError(
                f"no such user: {', '.join(unknown)} (nothing changed; `manage.py roles list` "
                "lists curators and reviewers)"
            )
        change = role_grant if action == "grant" else role_revoke
        lines = []
        try:
            with transaction.atomic():  # all of them or none
                for name in dict.fromkeys(usernames):
                    record = change(
                        user=by_name[name], role=role, actor=None, via=RoleChange.Via.COMMAND
                    )
                    lines.append(_said(name, role, action, changed=record is not None))
        except RoleError as refused:
            raise CommandError(f"{refused.message} (nothing changed)") from refused
        for line in lines:
            self.stdout.write(line)


def _said(name: str, role: Role, action: str, *, changed: bool) -> str:
    if not changed:
        was = "already" if action == "grant" else "not"
        return f"{name} is {was} a {role.value}: nothing changed"
    return (
        f"{name} is now a {role.value}"
        if action == "grant"
        else (f"{name} is no longer a {role.value}")
    )
