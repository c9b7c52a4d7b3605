"""Bytes in, text out, and the tokens of a line: what every reader shares before a table.

`decode` turns a file's bytes into text or refuses them with a `file:line` error (empty,
binary, UTF-16, not UTF-8, carriage returns, too-long lines); `line_tokens`, `is_number` and
`is_name` are the shared grammar's fields, used where a reader looks at lines one by one (a
header, an error's place, detection, a block's start).
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import numpy as np

from scoring.engine.errors import FormatError
from scoring.engine.readers.layouts import MAX_LINE_BYTES, Source

# A strict decimal float: what the slow scan accepts. np.loadtxt accepts the same language
# (plus nan/inf, which are refused afterwards as not finite). The digits after the point are
# only tried after a point: `[0-9]+\.?[0-9]*` could split a run of digits in n ways, and a
# token of 50,000 digits and a letter took minutes to refuse (n² backtracking).
_NUMBER = re.compile(r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?\Z")
_NON_FINITE = re.compile(r"[+-]?(?:nan|inf|infinity)\Z", re.IGNORECASE)
_SPLIT = re.compile(r"[,\s]+")
# `#` to the end of the line: a comment.
COMMENT = re.compile(r"#[^\n]*")

# --------------------------------------------------------------------------------------------
# Bytes in, text out


def load_bytes(source: Source, name: str | None) -> tuple[bytes, str]:
    """The bytes of `source` and the name messages give it."""
    if isinstance(source, bytes):
        return source, name or "<memory>"
    if isinstance(source, str | os.PathLike):
        path = Path(source)
        return path.read_bytes(), name or path.name
    data = source.read()
    if isinstance(data, str):
        data = data.encode("utf-8")
    return data, name or getattr(source, "name", None) or "<stream>"


def line_at_offset(data: bytes, offset: int) -> int:
    """The 1-based line of byte `offset`."""
    return data.count(b"\n", 0, offset) + 1


def check_line_lengths(data: bytes, name: str) -> None:
    """Refuse a line longer than MAX_LINE_BYTES (one record a line)."""
    if len(data) <= MAX_LINE_BYTES:
        return
    ends = np.flatnonzero(np.frombuffer(data, dtype=np.uint8) == 0x0A)
    lengths = np.diff(np.concatenate(([-1], ends, [len(data)]))) - 1
    too_long = np.flatnonzero(lengths > MAX_LINE_BYTES)
    if too_long.size:
        raise FormatError(
            f"the line is longer than {MAX_LINE_BYTES} bytes (one record a line)",
            file=name,
            line=int(too_long[0]) + 1,
        )


def decode(data: bytes, name: str) -> str:
    """UTF-8 text with `\\n` line ends (a BOM and CRLF are fine), or a FormatError."""
    if not data.strip():
        raise FormatError("the file is empty", file=name, line=1)
    if data.startswith((b"\xff\xfe", b"\xfe\xff")) or b"\x00" in data:
        offset = max(data.find(b"\x00"), 0)
        raise FormatError(
            "not a plain text file (UTF-16 or binary content); save it as UTF-8 text",
            file=name,
            line=line_at_offset(data, offset),
        )
    check_line_lengths(data, name)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as error:
        raise FormatError(
            f"not UTF-8 text (byte 0x{data[error.start]:02x})",
            file=name,
            line=line_at_offset(data, error.start),
        ) from None
    text = text.removeprefix("\ufeff").replace("\r\n", "\n")
    if "\r" in text:
        raise FormatError(
            "carriage return inside a line (old Mac line endings?)",
            file=name,
            line=text.count("\n", 0, text.index("\r")) + 1,
        )
    return text


# --------------------------------------------------------------------------------------------
# The tokens of a line


def is_number(token: str) -> bool:
    """A decimal float, or NaN/inf (refused later, as not finite)."""
    return bool(_NUMBER.match(token) or _NON_FINITE.match(token))


def is_name(token: str) -> bool:
    """A header's word: not a number, and not starting like one (a date, `1_000`)."""
    return not is_number(token) and token[0] not in "0123456789+-." and not token.isdigit()


def line_tokens(line: str) -> list[str]:
    """The fields of a line (comments already removed): commas and/or white space separate
    them, and one trailing comma is fine."""
    stripped = line.strip().removesuffix(",").strip()
    return [token for token in _SPLIT.split(stripped) if token]
