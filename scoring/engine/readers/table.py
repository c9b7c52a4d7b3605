"""The shared table grammar: `read_table` in numpy's C reader, with a line-by-line scan only
to locate an error, and the checks several formats share."""

from __future__ import annotations

import io
import re
import warnings
from dataclasses import dataclass

import numpy as np

from scoring.engine.data import Origin
from scoring.engine.errors import FormatError
from scoring.engine.readers.fast import fast_values
from scoring.engine.readers.layouts import (
    UNIX_TIME_RANGE_S,
    Layout,
    Source,
    expected_columns,
)
from scoring.engine.readers.text import (
    COMMENT,
    decode,
    is_name,
    is_number,
    line_tokens,
    load_bytes,
)

_EMPTY_FIELD = re.compile(r",[^\S\n]*,")
_LEADING_COMMA = re.compile(r"\n[^\S\n]*,")  # searched in "\n" + text (faster than ^)

# --------------------------------------------------------------------------------------------
# The shared table grammar


@dataclass(frozen=True)
class Table:
    """A parsed table: `values` (N, C) float64, and how rows map to file lines.

    `tokens` (N, K) str holds the K id columns (`read_table(ids=...)`), as written; their
    places in `values` hold 0.
    """

    values: np.ndarray
    origin: Origin
    tokens: np.ndarray | None = None

    @property
    def name(self) -> str:
        return self.origin.name

    def error(self, row: int, reason: str) -> FormatError:
        return FormatError(reason, file=self.name, line=self.origin.line_of(int(row)))


# Id columns hold tokens (DESIGN.md: `12`, `c12`, `door_2`): whitespace and commas separate
# fields and `#` starts a comment, so a token cannot hold them; a control character is refused
# (those that are white space, like U+001C, separate fields as in every file).
_CONTROL = re.compile(r"[\x00-\x08\x0e-\x1b\x7f-\x84\x86-\x9f]")
# A first line of names only is a header; in a file of id columns only (associations), ids
# are names too, so there a header must use these words (case-insensitive; `-` is `_`).
_ID_HEADER_WORDS = frozenset(
    {
        "id", "ids", "gt", "rec", "gt_id", "rec_id", "gtid", "recid", "gt_ids", "rec_ids",
        "corner", "feature", "corner_id", "feature_id", "mappinggt", "mappinggt_id",
        "landmark", "landmark_id", "bs_id", "id_gt", "id_rec",
    }
)  # fmt: skip


def _is_id_header(tokens: list[str]) -> bool:
    return all(token.lower().replace("-", "_") in _ID_HEADER_WORDS for token in tokens)


def _column_name(layouts: tuple[Layout, ...], count: int | None, column: int) -> str:
    """` (the y column)`: a 0-based column named by the layout of `count` columns (or by the
    only layout), or nothing when no layout names it."""
    named = [layout for layout in layouts if len(layout) == count] or (
        list(layouts) if len(layouts) == 1 else []
    )
    if named and column < len(named[0]):
        return f" (the {named[0].names[column]} column)"
    return ""


def _count_error(layouts: tuple[Layout, ...], allowed: tuple[int, ...], found: int) -> str:
    expected = expected_columns(layouts) if layouts else _columns_text(allowed)
    return f"expected {expected}, found {found}"


def _scan_for_error(
    lines: list[str],
    name: str,
    allowed: tuple[int, ...],
    skip_header: bool,
    layouts: tuple[Layout, ...] = (),
    ids: tuple[int, ...] = (),
) -> FormatError:
    """Find the first bad line of a table that numpy refused (slow: error path only)."""
    expected: int | None = None
    seen_data = False
    for index, line in enumerate(lines):
        if not line.strip():
            continue
        if skip_header and not seen_data:
            seen_data = True
            continue
        seen_data = True
        number = index + 1
        tokens = line_tokens(line)
        for column, token in enumerate(tokens):
            if column not in ids and not is_number(token):
                shown = token if len(token) <= 40 else token[:37] + "..."
                which = _column_name(layouts, len(tokens), column)
                return FormatError(
                    f"field {column + 1} is not a number: {shown!r}{which}", file=name, line=number
                )
        if len(tokens) not in allowed:
            return FormatError(_count_error(layouts, allowed, len(tokens)), file=name, line=number)
        if expected is None:
            expected = len(tokens)
        elif len(tokens) != expected:
            return FormatError(
                f"expected {expected} columns like the lines before, found {len(tokens)}",
                file=name,
                line=number,
            )
    return FormatError("could not be read as a numeric table", file=name, line=1)


def _columns_text(ncols: tuple[int, ...]) -> str:
    if len(ncols) == 1:
        return f"{ncols[0]} column{'s' if ncols[0] != 1 else ''}"
    return " or ".join(str(n) for n in ncols) + " columns"


def _first_data_line(lines: list[str]) -> tuple[int, str] | None:
    for index, line in enumerate(lines):
        if line.strip():
            return index, line
    return None


def read_table(
    source: Source,
    *,
    ncols: int | tuple[int, ...] | None = None,
    name: str | None = None,
    header: list[str] | None = None,
    layouts: tuple[Layout, ...] = (),
    ids: tuple[int, ...] = (),
) -> Table:
    """Parse a file of the shared grammar into an (N, C) float64 table.

    layouts: the accepted layouts (their column counts, and the names messages use); or
    ncols, the accepted column counts, unnamed. ids: the columns that hold id tokens, kept
    as text in `Table.tokens`. header: unused (kept for callers; any header line of names is
    skipped). Refuses non-numeric fields, NaN/inf,
    wrong or changing column counts, empty fields, empty and header-only files, control
    characters in an id.
    """
    layouts = tuple(layouts)
    allowed = _allowed_counts(layouts, ncols)
    data, name = load_bytes(source, name)
    if not ids:
        fast = fast_values(data, allowed)
        if fast is not None:
            values, lines = fast
            origin = Origin(name=name, line_of=_RowLines(lines))
            return _checked_table(values, None, origin, allowed, layouts)
    text = decode(data, name)
    if "#" in text:
        text = COMMENT.sub("", text)
    _check_fields(text, name, ids)
    lines = _Lines(text)
    first_index, skip_header = _first_line(lines, name, ids)
    lines.skip_header = skip_header
    body = _numeric_body(text, first_index, skip_header, name)
    origin = Origin(name=name, line_of=lines.line_of)
    try:
        values, tokens = _parse(body, origin, allowed, layouts, ids)
    except ValueError:
        raise _scan_for_error(lines.all(), name, allowed, skip_header, layouts, ids) from None
    return _checked_table(values, tokens, origin, allowed, layouts)


class _RowLines:
    """The 1-based file line of each row the fast path parsed (as `_Lines.line_of`)."""

    __slots__ = ("_lines",)

    def __init__(self, lines: np.ndarray) -> None:
        self._lines = lines

    def __call__(self, row: int) -> int:
        return int(self._lines[row]) if 0 <= row < len(self._lines) else row + 1


def _allowed_counts(
    layouts: tuple[Layout, ...], ncols: int | tuple[int, ...] | None
) -> tuple[int, ...]:
    """The column counts a table may have: its layouts', or `ncols`."""
    if layouts:
        return tuple(len(layout) for layout in layouts)
    if ncols is None:
        raise TypeError("read_table needs layouts or ncols")
    return (ncols,) if isinstance(ncols, int) else tuple(ncols)


def _check_fields(text: str, name: str, ids: tuple[int, ...]) -> None:
    """Refuse what numpy's reader would take or misplace: an empty field (two commas, or a
    comma first on a line), and a control character in a file with id columns."""
    empty_field = _EMPTY_FIELD.search(text)
    if empty_field:
        line = text.count("\n", 0, empty_field.start()) + 1
        raise FormatError("empty field between two commas", file=name, line=line)
    padded = "\n" + text
    leading_comma = _LEADING_COMMA.search(padded)
    if leading_comma:
        line = padded.count("\n", 0, leading_comma.start() + 1)
        raise FormatError("empty field before the first comma", file=name, line=line)
    if ids:
        control = _CONTROL.search(text)
        if control:
            line = text.count("\n", 0, control.start()) + 1
            raise FormatError(
                f"control character U+{ord(control.group()):04X}: an id is a token of "
                "printable characters without whitespace",
                file=name,
                line=line,
            )


class _Lines:
    """The lines of a table's text and the file line of each row, split only when asked (an
    error, or a row's line): a good file is parsed without a Python loop over its lines."""

    __slots__ = ("_lines", "_numbers", "skip_header", "text")

    def __init__(self, text: str) -> None:
        self.text = text
        self.skip_header = False
        self._lines: list[str] | None = None
        self._numbers: list[int] | None = None

    def all(self) -> list[str]:
        if self._lines is None:
            self._lines = self.text.split("\n")
        return self._lines

    def head(self, start: int, count: int) -> list[str]:
        """Up to `count` lines from the 0-based `start`, without splitting the whole text."""
        if self._lines is not None:
            return self._lines[start : start + count]
        return self.text.split("\n", start + count)[start:][:count]

    def line_of(self, row: int) -> int:
        """The 1-based file line of data row `row` (the header is not a row)."""
        if self._numbers is None:
            numbers = [i + 1 for i, line in enumerate(self.all()) if line.strip()]
            self._numbers = numbers[1:] if self.skip_header else numbers
        return self._numbers[row] if 0 <= row < len(self._numbers) else row + 1


def _first_line(lines: _Lines, name: str, ids: tuple[int, ...]) -> tuple[int, bool]:
    """The 0-based index of the first line with content, and whether it is a header."""
    first = _first_data_line(lines.head(0, 64))
    if first is None:
        first = _first_data_line(lines.all())
    if first is None:
        raise FormatError("the file has no data lines (only comments)", file=name, line=1)
    first_index, first_line = first
    first_tokens = line_tokens(first_line)
    # A header holds names only: a line mixing names and numbers, or with a token that starts
    # like a number (a date, `1_000`), is a data line with a bad field.
    skip_header = all(is_name(token) for token in first_tokens)
    if skip_header and ids and set(range(len(first_tokens))) <= set(ids):
        # Ids are names too: a line of known header words, or of another count than the
        # next line (`names of the columns` over `c12 r39`), is a header.
        second = _first_data_line(lines.head(first_index + 1, 63))
        skip_header = _is_id_header(first_tokens) or (
            second is not None and len(line_tokens(second[1])) != len(first_tokens)
        )
    return first_index, skip_header


def _numeric_body(text: str, first_index: int, skip_header: bool, name: str) -> str:
    """What numpy's reader parses: the text with commas as spaces, without the header."""
    body = text.replace(",", " ")
    if skip_header:
        # Keep the header's newline so that the remaining lines keep their numbers.
        end = body.find("\n", _offset_of_line(body, first_index))
        body = body[end:] if end >= 0 else ""
        if not body.strip():
            raise FormatError("only a header line, no data", file=name, line=first_index + 1)
    return body


def _parse(
    body: str,
    origin: Origin,
    allowed: tuple[int, ...],
    layouts: tuple[Layout, ...],
    ids: tuple[int, ...],
) -> tuple[np.ndarray, np.ndarray | None]:
    """(N, C) float64 values, and (N, K) str tokens of the id columns; ValueError for a
    table numpy's reader refuses."""
    if not ids:
        return np.loadtxt(io.StringIO(body), dtype=np.float64, ndmin=2, comments=None), None
    # Three passes of numpy's C reader: the column count (one character a cell, so little
    # memory), the id tokens as text, the numeric columns as float64.
    shape = np.loadtxt(io.StringIO(body), dtype="U1", ndmin=2, comments=None)
    count = shape.shape[1]
    if shape.shape[0] and (count not in allowed or max(ids) >= count):
        raise Table(shape, origin).error(0, _count_error(layouts, allowed, count))
    values = np.zeros(shape.shape, dtype=np.float64)
    if not shape.shape[0]:
        return values, None
    with warnings.catch_warnings():
        # numpy notes that the header's blank line is not counted as a row.
        warnings.simplefilter("ignore", UserWarning)
        tokens = np.loadtxt(io.StringIO(body), dtype=str, ndmin=2, comments=None, usecols=ids)
    numeric = tuple(c for c in range(count) if c not in ids)
    if numeric:
        values[:, numeric] = np.loadtxt(
            io.StringIO(body), dtype=np.float64, ndmin=2, comments=None, usecols=numeric
        )
    return values, tokens


def _checked_table(
    values: np.ndarray,
    tokens: np.ndarray | None,
    origin: Origin,
    allowed: tuple[int, ...],
    layouts: tuple[Layout, ...],
) -> Table:
    """The read-only Table of what numpy parsed, once it has rows of an allowed count of
    finite numbers."""
    if values.shape[0] == 0:
        raise FormatError("the file has no data lines", file=origin.name, line=1)
    values.setflags(write=False)
    if tokens is not None:
        tokens.setflags(write=False)
    table = Table(values=values, origin=origin, tokens=tokens)
    count = values.shape[1]
    if count not in allowed:
        raise table.error(0, _count_error(layouts, allowed, count))
    finite = np.isfinite(values)
    if not finite.all():
        row, column = np.argwhere(~finite)[0]
        which = _column_name(layouts, count, int(column))
        raise table.error(row, f"field {column + 1} is not a finite number{which}")
    return table


def _offset_of_line(text: str, index: int) -> int:
    offset = 0
    for _ in range(index):
        offset = text.index("\n", offset) + 1
    return offset


# --------------------------------------------------------------------------------------------
# Checks shared by several formats


def check_increasing(table: Table, column: int, what: str, *, strict: bool = True) -> None:
    values = table.values[:, column]
    previous, current = values[:-1], values[1:]
    bad = np.flatnonzero(current <= previous) if strict else np.flatnonzero(current < previous)
    if bad.size:
        row = int(bad[0]) + 1
        relation = "does not increase" if strict else "decreases"
        reason = (
            f"{what} {values[row]:.6f} {relation} after {values[row - 1]:.6f} on the line before"
        )
        if strict and values[row] == values[row - 1]:
            reason = f"duplicate {what} {values[row]:.6f}"
        raise table.error(row, reason)


def check_timestamp_first(table: Table, layout: Layout) -> None:
    """Refuse a file whose timestamps stand in another column than the first.

    The rule: a column is a timestamp column when it strictly increases and every value is of
    Unix-time magnitude (`UNIX_TIME_RANGE_S`). When the first column is not one and another
    is, the columns are in the wrong order, whether or not the first happens to increase
    (x of a robot driving straight does). A first column that increases from 0 is left to
    the checks that know the dataset's span.
    """
    values = table.values
    if len(values) < 2:
        return
    # A column at a time, the first before the others (a good file's timestamps come first):
    # numpy's reductions along the rows of an (N, C) table cost several times more.
    if _timelike(values[:, 0]):
        return
    others = [column for column in range(1, values.shape[1]) if _timelike(values[:, column])]
    if not others:
        return
    column = others[0]
    first = values[:, 0]
    if not np.all(first[1:] > first[:-1]):
        why = "it does not increase"
    else:
        why = f"{values[0, 0]:.6g} is not Unix seconds"
    raise table.error(
        0,
        f"field 1 does not look like a timestamp ({why}) but field {column + 1} does "
        f"(Unix seconds, increasing from {values[0, column]:.6f}): the columns must be "
        f"{layout.columns()} (the timestamp first)",
    )


def _timelike(values: np.ndarray) -> bool:
    """Strictly increasing, and of Unix-time magnitude throughout."""
    low, high = UNIX_TIME_RANGE_S
    if not np.all(values[1:] > values[:-1]):
        return False
    return bool(np.all((values >= low) & (values <= high)))


def check_unique(table: Table, ids: np.ndarray, what: str) -> None:
    order = np.argsort(ids, kind="stable")
    repeated = np.flatnonzero(ids[order][1:] == ids[order][:-1])
    if repeated.size:
        rows = order[repeated + 1]
        row = int(rows.min())
        first = int(np.flatnonzero(ids == ids[row])[0])
        raise table.error(
            row,
            f"duplicate {what} {ids[row]} (first on line {table.origin.line_of(first)})",
        )


def read_timed(source: Source, layout: Layout, name: str | None) -> Table:
    table = read_table(source, layouts=(layout,), name=name)
    check_timestamp_first(table, layout)
    check_increasing(table, 0, "timestamp")
    return table
