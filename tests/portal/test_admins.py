"""ADMINS from the environment: `Name <address>, ...` as Django's list of (name, address)."""

import pytest
from django.core.exceptions import ImproperlyConfigured

from portal.settings.addresses import admins_parse


def test_names_and_addresses_are_read_in_order():
    value = 'Portal Staff <staff@example.org>, "Doe, Jane" <jane@example.org>,solo@example.org'
    assert admins_parse(value) == [
        ("Portal Staff", "staff@example.org"),
        ("Doe, Jane", "jane@example.org"),
        ("solo@example.org", "solo@example.org"),
    ]


@pytest.mark.parametrize("value", ["", "  ", ","])
def test_nothing_given_is_nobody(value):
    assert admins_parse(value) == []


@pytest.mark.parametrize("value", ["Portal Staff", "Staff <>", "a@example.org, nobody"])
def test_an_entry_without_an_address_stops_the_start(value):
    with pytest.raises(ImproperlyConfigured, match=r"ADMINS: .* has no mail address"):
        admins_parse(value)
