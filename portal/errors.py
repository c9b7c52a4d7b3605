"""The base of every app's domain errors, so that the API's error layer (portal/api/errors.py)
answers all of them by this one type and needs to import none of the apps.

Domain code raises its app's subclass with the text the pages show; the pages show `str(error)`
beside `field`, the API answers `{"error": {"code", "message", "field", ...}}` with `status`.
"""

from __future__ import annotations

from collections.abc import Sequence


class DomainError(Exception):
    """A rule of the domain that a change or a request broke; the message is for people."""

    # Machine-readable, the API's `code`; a subclass or an instance may name its own.
    code: str = "invalid"
    # The API's answer when `code` does not decide it (portal/api/errors.py: STATUS_OF_CODE).
    status: int = 400
    # The input concerned (a form field, an item, a query parameter), as the domain names it.
    field: str | None = None
    # Seconds after which the same request may pass (a quota): the API answers 429.
    retry_after: float | None = None
    # Every problem at once, when there are several (each a DomainError with its field).
    problems: Sequence[DomainError] = ()
