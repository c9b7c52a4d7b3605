"""JSON read from a request: a bounded nesting depth, and an object where a body is expected.

Python's decoder recurses once per level of nesting: 100,000 levels of `[` raise a
RecursionError, which DRF's parser does not catch (it catches ValueError), so the answer was
an HTML 500. A body that decodes but is not an object (`null`, `0`, `"x"`, `[]`) reached views
that read it as a dict (`"details" in request.data`: a TypeError). Every JSON the API reads,
whether the body or a JSON field of a multipart request (`details`, `sle_runs`), goes through
`json_loads` here; the body must be an object (no endpoint takes anything else).
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from typing import IO, Any

from rest_framework import parsers
from rest_framework.exceptions import ParseError

# The API's deepest document (a BS's details: {"rt": {"x": ...}}) is 2 levels deep; 32 leaves
# room for any client while no later recursion over the value (a serializer, a deep copy) can
# come near Python's recursion limit.
JSON_MAX_DEPTH = 32


class JSONError(ValueError):
    """Text that is not JSON, or JSON nested deeper than JSON_MAX_DEPTH."""


def _refuse_constant(name: str) -> None:
    raise JSONError(f"{name} is not a JSON number")


def json_depth_check(value: object, *, limit: int = JSON_MAX_DEPTH) -> None:
    """Raise JSONError if arrays and objects in `value` nest deeper than `limit` levels
    (iterative: the check itself must not recurse)."""
    stack: list[tuple[object, int]] = [(value, 1)]
    while stack:
        item, depth = stack.pop()
        if isinstance(item, Mapping):
            children = item.values()
        elif isinstance(item, list):
            children = item
        else:
            continue
        if depth > limit:
            raise JSONError(f"nested deeper than {limit} levels")
        stack.extend((child, depth + 1) for child in children)


def json_loads(text: str | bytes) -> Any:
    """Decode JSON text: standard JSON only (no NaN or Infinity), at most JSON_MAX_DEPTH deep.

    Raises JSONError with the reason."""
    try:
        value = json.loads(text, parse_constant=_refuse_constant)
    except RecursionError:
        raise JSONError(f"nested deeper than {JSON_MAX_DEPTH} levels") from None
    except JSONError:
        raise
    except ValueError as error:  # JSONDecodeError, UnicodeDecodeError, too many digits
        raise JSONError(str(error)) from None
    json_depth_check(value)
    return value


class JSONParser(parsers.JSONParser):
    """DRF's JSONParser with json_loads's bounds, and a JSON object as the body."""

    def parse(
        self, stream: IO[bytes], media_type: str | None = None,
        parser_context: Mapping[str, Any] | None = None,
    ) -> Any:
        encoding = (parser_context or {}).get("encoding") or "utf-8"
        try:
            value = json_loads(stream.read().decode(encoding))
        except (JSONError, UnicodeDecodeError) as error:
            raise ParseError(f"JSON parse error - {error}") from None
        if not isinstance(value, dict):
            raise ParseError(
                f"JSON parse error - the body must be a JSON object, not {_kind(value)}"
            )
        return value


def _kind(value: object) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, int | float):
        return "a number"
    if isinstance(value, str):
        return "a string"
    return "an array"
