"""Mail addresses given in the environment, read before Django is set up."""

from email.utils import getaddresses

from django.core.exceptions import ImproperlyConfigured


def admins_parse(value: str) -> list[tuple[str, str]]:
    """`Name <a@b>, c@d` as Django's ADMINS: [("Name", "a@b"), ("c@d", "c@d")].

    A name may be quoted to hold a comma (`"Doe, J." <j@d>`). An entry without an address
    stops the portal at start: a typo would otherwise leave the staff untold, silently.
    """
    admins = []
    for name, address in getaddresses([value]):
        if not name and not address:
            continue  # nothing between two commas, or nothing at all
        if "@" not in address:
            raise ImproperlyConfigured(
                f"ADMINS: {name or address!r} has no mail address (Name <a@b>, ...)"
            )
        admins.append((name or address, address))
    return admins
