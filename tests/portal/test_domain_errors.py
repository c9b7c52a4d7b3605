"""Every exception the apps define for a problem a person caused is a portal DomainError, so
that the API's error layer maps one type; the few that are not say here why."""

from __future__ import annotations

import ast
import importlib
from pathlib import Path

from portal.errors import DomainError

ROOT = Path(__file__).resolve().parents[2]
APPS = ("catalog", "groundtruth", "submissions", "scoring", "portal")
# Not a person's mistake, so not a DomainError: each name with the reason.
NOT_DOMAIN = {
    # The model refuses to change a stored version: only a bug reaches it (the admin is
    # read-only, the services store a new version); as a 400 it would hide the bug.
    "groundtruth.models.ImmutableVersionError",
    # The API views' own answer, HTTP already (a DRF APIException): views may speak HTTP.
    "portal.api.errors.ApiError",
    # A PAGE_THROTTLE_* setting that is no rate: the operator's configuration.
    "portal.ratelimits.RateError",
    # Control flow of the lease machine: another worker took over, stop quietly.
    "scoring.lease.TakenOver",
    # An Idempotency-Key's first answer, given again: not an error at all.
    "submissions.services.request_keys.RequestAnswered",
}


def _exception_classes() -> list[str]:
    """module.Class of every class the apps define whose base is an exception (a base named
    …Error or …Exception, or a class of the apps found so), engine and migrations apart."""
    found = []
    for app in APPS:
        for path in sorted((ROOT / app).rglob("*.py")):
            parts = path.relative_to(ROOT).with_suffix("").parts
            if "migrations" in parts or parts[:2] == ("scoring", "engine"):
                continue
            module = ".".join(part for part in parts if part != "__init__")
            for node in ast.parse(path.read_text()).body:
                if isinstance(node, ast.ClassDef) and any(
                    ast.unparse(base).endswith(("Error", "Exception")) for base in node.bases
                ):
                    found.append(f"{module}.{node.name}")
    return found


def _class(qualified: str) -> type:
    module, _, name = qualified.rpartition(".")
    return getattr(importlib.import_module(module), name)


def test_every_app_error_is_a_domain_error_or_said_why_not():
    found = _exception_classes()
    assert "portal.roles.RoleError" in found  # the walk finds them
    wrong = [
        name
        for name in found
        if name not in NOT_DOMAIN
        and issubclass(_class(name), BaseException)
        and not issubclass(_class(name), DomainError)
        and name != "portal.errors.DomainError"
    ]
    assert wrong == []
    assert NOT_DOMAIN <= set(found)  # no stale entry


def test_json_errors_still_are_value_errors():
    from portal.api.parsers import JSONError, json_loads

    assert issubclass(JSONError, ValueError)  # a caller that caught ValueError still does
    try:
        json_loads("[1,")
    except DomainError as error:
        assert isinstance(error, ValueError) and error.code == "parse_error"
    else:
        raise AssertionError("not refused")
