"""JSON read from a request: bounded in size and nesting, and an object where a body is expected.

Python's decoder recurses once per level of nesting: 100,000 levels of `[` raised a
RecursionError, which DRF's parser does not catch (it catches ValueError), so the answer was
an HTML 500. A body that decodes but is not an object (`null`, `0`, `"x"`, `[]`) reached views
that read it as a dict (`"details" in request.data`: a TypeError). And DRF reads a JSON body
from the request's stream, past Django's DATA_UPLOAD_MAX_MEMORY_SIZE (which only
`request.body` checks), so a body of REQUEST_MAX_BYTES would have been decoded in memory.

Every JSON the API reads, the body or a JSON field of a multipart request (`details`,
`sle_runs`), goes through `json_loads`: at most API_JSON_MAX_BYTES, at most JSON_MAX_DEPTH
levels deep (counted on the bytes before anything is decoded), standard JSON only (no NaN or
Infinity). The body must also be an object: no endpoint takes anything else.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from typing import IO, Any

import numpy as np
from django.conf import settings
from rest_framework import parsers
from rest_framework.exceptions import ParseError

from portal.errors import DomainError

# The API's deepest document (a BS's details: {"rt": {"x": ...}}) is 2 levels deep; 32 leaves
# room for any client, and nothing that later walks the value can come near Python's limit.
JSON_MAX_DEPTH = 32
QUOTE, BACKSLASH = ord('"'), ord("\\")
OPENERS, CLOSERS = (ord("["), ord("{")), (ord("]"), ord("}"))


class JSONError(DomainError, ValueError):
    """Text that is not JSON, or JSON above the bounds; the message is the reason."""

    code = "parse_error"


class JSONTooLarge(JSONError):
    code = "too_large"
    status = 413


def json_depth(data: bytes) -> int:
    """How deep arrays and objects nest in JSON text `data` (UTF-8; valid JSON assumed, as
    the decoder checks the rest), counted without decoding: brackets outside strings.

    Vectorised: quotes escaped by an odd run of backslashes are not string delimiters; a
    bracket is outside strings when an even number of delimiters precede it."""
    b = np.frombuffer(data, dtype=np.uint8)
    quotes = np.flatnonzero(b == QUOTE)
    backslash = b == BACKSLASH
    if quotes.size and backslash.any():
        padded = np.concatenate(([0], backslash.view(np.int8), [0]))
        edges = np.flatnonzero(np.diff(padded))
        starts, ends = edges[::2], edges[1::2]  # runs of backslashes: b[start:end]
        run = np.minimum(np.searchsorted(ends, quotes), ends.size - 1)
        escaped = (ends[run] == quotes) & ((ends[run] - starts[run]) % 2 == 1)
        quotes = quotes[~escaped]
    opens = np.flatnonzero(np.isin(b, OPENERS))
    if not opens.size:
        return 0
    closes = np.flatnonzero(np.isin(b, CLOSERS))
    opens = opens[np.searchsorted(quotes, opens) % 2 == 0]
    closes = closes[np.searchsorted(quotes, closes) % 2 == 0]
    if not opens.size:
        return 0
    # At the k-th opener (from 1), the depth is k minus the closers before it.
    depths = np.arange(1, opens.size + 1) - np.searchsorted(closes, opens)
    return int(depths.max())


def json_loads(text: str | bytes) -> Any:
    """Decode JSON text within the bounds above. Raises JSONError with the reason."""
    data = text.encode("utf-8", errors="surrogatepass") if isinstance(text, str) else text
    limit = settings.API_JSON_MAX_BYTES
    if len(data) > limit:
        raise JSONTooLarge(f"{len(data)} bytes of JSON, above the limit of {limit} bytes")
    if json_depth(data) > JSON_MAX_DEPTH:
        raise JSONError(f"nested deeper than {JSON_MAX_DEPTH} levels")
    try:
        return json.loads(data, parse_constant=_refuse_constant)
    except RecursionError:  # not reached within JSON_MAX_DEPTH; kept as a bound of its own
        raise JSONError(f"nested deeper than {JSON_MAX_DEPTH} levels") from None
    except JSONError:
        raise
    except ValueError as error:  # JSONDecodeError, UnicodeDecodeError, too many digits
        raise JSONError(str(error)) from None


def _refuse_constant(name: str) -> None:
    raise JSONError(f"{name} is not a JSON number")


class JSONParser(parsers.JSONParser):
    """DRF's JSONParser with json_loads's bounds, and a JSON object as the body."""

    def parse(
        self,
        stream: IO[bytes],
        media_type: str | None = None,
        parser_context: Mapping[str, Any] | None = None,
    ) -> Any:
        # Not at module level: DRF reads its settings, and so imports this module, while
        # errors.py's own imports of DRF run.
        from portal.api.errors import ApiError

        encoding = (parser_context or {}).get("encoding") or "utf-8"
        data = stream.read(settings.API_JSON_MAX_BYTES + 1)  # never more than one byte over
        try:
            if encoding.lower().replace("-", "") != "utf8":
                data = data.decode(encoding).encode("utf-8", errors="surrogatepass")
            value = json_loads(data)
        except JSONTooLarge:
            raise ApiError(
                f"the JSON body is above the limit of {settings.API_JSON_MAX_BYTES} bytes; "
                "files go in multipart uploads",
                code="too_large",
                status_code=413,
            ) from None
        except (JSONError, UnicodeError, LookupError) as error:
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
