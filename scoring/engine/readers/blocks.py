"""Checking a large trajectory a block at a time, with the errors a whole read gives."""

from __future__ import annotations

import itertools
import os
import re
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import BinaryIO

import numpy as np

from scoring.engine.data import Trajectory
from scoring.engine.errors import FormatError
from scoring.engine.readers.detect import read_estimate
from scoring.engine.readers.layouts import MAX_LINE_BYTES, Format
from scoring.engine.readers.text import COMMENT, is_name, line_tokens

# --------------------------------------------------------------------------------------------
# Checking a large file a block at a time

# What a request may hold of a file at once while checking it: the blocks' text and numpy's
# parse of them cost about 18 times this (a 1 MiB block: 18 MB at its peak, measured on a
# 225 MB trajectory; larger blocks are no faster).
CHECK_BLOCK_BYTES = 1024 * 1024
# A line with content other than a comment (a header or a data line).
_CONTENT_LINE = re.compile(rb"^[^\S\n]*[^#\s][^\n]*", re.MULTILINE)


@dataclass(frozen=True)
class CheckedTrajectory:
    """What a check of a whole trajectory file found: its poses and its time span (Unix s)."""

    records: int
    t_first: float
    t_last: float


def _blocks(stream: BinaryIO, name: str, block_bytes: int):
    """(first line number, bytes) of consecutive whole-line blocks of about `block_bytes`; a
    file of one block is one block, whatever its lines, as a whole read sees it."""
    line = 1
    data = stream.read(block_bytes)
    while True:
        more = stream.read(block_bytes)
        if not more:
            if data:
                yield line, data
            return
        end = data.rfind(b"\n") + 1
        if end == 0 and len(data) > MAX_LINE_BYTES:
            raise FormatError(
                f"the line is longer than {MAX_LINE_BYTES} bytes (one record a line)",
                file=name,
                line=line,
            )
        if end:
            yield line, data[:end]
            line += data.count(b"\n", 0, end)
        data = data[end:] + more


def check_estimate_file(
    source: str | os.PathLike[str] | BinaryIO,
    *,
    name: str | None = None,
    block_bytes: int = CHECK_BLOCK_BYTES,
) -> CheckedTrajectory:
    """Check a trajectory file as `read_estimate` does, holding one block of it at a time.

    Each block after the first is read behind the last data line of the block before (so
    columns, increasing timestamps and the format carry across blocks), and a message's line
    is the file's: a file with one defect gets the error a whole read gives, on the same line;
    with several, the first of the earliest bad block. A start of more than two blocks without
    a data line (only a header and comments) is refused. Memory is bounded by `block_bytes`
    whatever the file's size; the poses are not kept.

    source: a path, or a seekable binary file (read from its start).
    """
    if isinstance(source, str | os.PathLike):
        with open(source, "rb") as stream:
            shown = name or Path(source).name
            return check_estimate_file(stream, name=shown, block_bytes=block_bytes)
    name = name or getattr(source, "name", None) or "<stream>"
    source.seek(0)
    records = 0
    t_first = t_last = 0.0
    fmt = Format.AUTO
    tail: tuple[int, bytes] | None = None  # the last data line so far: (its number, its bytes)
    blocks = _from_first_data_line(_blocks(source, name, block_bytes), name, block_bytes)
    for first_line, block in blocks:
        text = block if tail is None else tail[1] + block
        trajectory = _read_block(text, fmt, name, tail, first_line)
        if tail is None:
            fmt = Format.TUM if trajectory.kind == "tum" else Format.TRAJECTORY
            t_first = float(trajectory.t[0])
        records += len(trajectory.t) - (0 if tail is None else 1)
        t_last = float(trajectory.t[-1])
        last = trajectory.origin.line_of(len(trajectory.t) - 1)
        tail = (_file_line(last, tail, first_line), _line_bytes(text, last))
    return CheckedTrajectory(records=records, t_first=t_first, t_last=t_last)


def _from_first_data_line(
    blocks: Iterator[tuple[int, bytes]], name: str, block_bytes: int
) -> Iterator[tuple[int, bytes]]:
    """The blocks, the first joined with those after it until it holds a data line (a header
    may come first); a file without a data line is one block, for `read_estimate` to refuse."""
    pending: bytes | None = b""  # the file's start, until it holds a data line
    for first_line, block in blocks:
        if pending is None:
            yield first_line, block
            continue
        pending += block
        if _holds_data_line(pending):
            yield 1, pending
            pending = None
        elif len(pending) > 2 * max(block_bytes, MAX_LINE_BYTES):
            raise FormatError(f"no data line in the first {len(pending)} bytes", file=name, line=1)
    if pending is not None:
        yield 1, pending


def _read_block(
    text: bytes, fmt: Format, name: str, tail: tuple[int, bytes] | None, first_line: int
) -> Trajectory:
    """`read_estimate` of a block (behind the tail line), its errors on the file's lines."""
    try:
        return read_estimate(text, fmt, name=name)
    except FormatError as error:
        if error.line is None or tail is None:
            raise
        raise FormatError(
            error.reason, file=error.file, line=_file_line(error.line, tail, first_line)
        ) from None


def _holds_data_line(start: bytes) -> bool:
    """Whether the start of a file holds a data line (not only a header and comments)."""
    lines = [m.group() for m in itertools.islice(_CONTENT_LINE.finditer(start), 2)]
    if not lines:
        return False
    first = line_tokens(COMMENT.sub("", lines[0].decode("utf-8", errors="replace")))
    return len(lines) == 2 or not all(is_name(token) for token in first)


def _file_line(line: int, tail: tuple[int, bytes] | None, first_line: int) -> int:
    """The file's line of a block's `line`: the block is read behind the tail line."""
    if tail is None:
        return line
    return tail[0] if line == 1 else first_line + line - 2


def _line_bytes(data: bytes, line: int) -> bytes:
    """The 1-based `line` of `data`, with a newline."""
    ends = np.flatnonzero(np.frombuffer(data, dtype=np.uint8) == 0x0A)
    start = int(ends[line - 2]) + 1 if line > 1 else 0
    end = int(ends[line - 1]) if line - 1 < len(ends) else len(data)
    return data[start:end] + b"\n"
