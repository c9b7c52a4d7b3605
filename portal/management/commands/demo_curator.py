"""`manage.py demo_curator`: the demo curator account that `make run` prints.

Idempotent: a second run resets the password and the flags, so the printed credentials always
work. The password is public (it is in the README and the Makefile's output), so the command
refuses to run with DEBUG off unless `--force`: a demo password must never reach production.
"""

from django.conf import settings
from django.contrib.auth import get_user_model
from django.contrib.auth.models import Group
from django.core.management.base import BaseCommand, CommandError
from django.db import transaction
from django.urls import reverse

from portal.roles import CURATORS_GROUP

USERNAME = "curator"
PASSWORD = "rawseeds-demo"


class Command(BaseCommand):
    help = "Create (or reset) the demo curator account and print its credentials."

    def add_arguments(self, parser):
        parser.add_argument(
            "--url",
            default="http://127.0.0.1:8000/",
            help="where the portal runs, to print the login address (default: %(default)s)",
        )
        parser.add_argument(
            "--force",
            action="store_true",
            help="run even with DEBUG off (never on a public server: the password is public)",
        )

    def handle(self, *args, url: str, force: bool, **options) -> None:
        if not settings.DEBUG and not force:
            raise CommandError(
                "DEBUG is off: refusing to create an account with a public demo password "
                "(pass --force if this really is a demo machine)."
            )
        with transaction.atomic():
            user, created = get_user_model().objects.get_or_create(username=USERNAME)
            user.set_password(PASSWORD)
            user.is_staff = True  # curators are staff: portal.roles.is_curator
            user.is_active = True
            user.save()
            # The group comes from portal/migrations/0001_roles.py; get_or_create keeps the
            # command working on a database where it was removed by hand.
            group, _ = Group.objects.get_or_create(name=CURATORS_GROUP)
            user.groups.add(group)

        login_url = url.rstrip("/") + reverse("login")
        self.stdout.write(
            f"Demo curator account ({'created' if created else 'password reset'}):\n"
            f"  username   {USERNAME}\n"
            f"  password   {PASSWORD}\n"
            f"  log in at  {login_url}"
        )
