"""Readers for every file format the portal accepts (DESIGN.md, "File formats").

All plain-text formats share one grammar: one record per line; fields separated by commas
and/or white space (runs of spaces, trailing spaces and one trailing comma are fine); `#`
starts a comment; one header line of names is allowed before the data. Numbers are decimal
floats. Anything else is refused with a `FormatError` naming the file, the line and the reason.

Parsing runs in numpy's C reader; the line-by-line Python scan only runs once a file is known
to be bad, to say exactly where.
"""

from __future__ import annotations

import enum
import io
import itertools
import os
import re
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import BinaryIO

import numpy as np

from scoring.engine.data import (
    Associations,
    Landmarks,
    Origin,
    RecLog,
    Relations,
    Segments,
    Trajectory,
    id_array,
)
from scoring.engine.errors import FormatError
from scoring.engine.se2 import wrap

Source = str | os.PathLike[str] | bytes | BinaryIO

# A strict decimal float: what the slow scan accepts. np.loadtxt accepts the same language
# (plus nan/inf, which are refused afterwards as not finite).
_NUMBER = re.compile(r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?\Z")
_NON_FINITE = re.compile(r"[+-]?(?:nan|inf|infinity)\Z", re.IGNORECASE)
_SPLIT = re.compile(r"[,\s]+")
_COMMENT = re.compile(r"#[^\n]*")
_EMPTY_FIELD = re.compile(r",[^\S\n]*,")
_LEADING_COMMA = re.compile(r"\n[^\S\n]*,")  # searched in "\n" + text (faster than ^)

# RTK-GPS fixes are kept when both horizontal standard deviations of $GPGST are below this,
# as the RAWSEEDS metrics toolkit does (metres).
GPS_MAX_STD_M = 0.2
# REC timestamps count from the dataset's start (D4.1); a first timestamp beyond this many
# seconds is Unix time, accepted only inside the dataset's span (and converted).
REC_MAX_FIRST_TIMESTAMP_S = 1.0e6
# REC has a line once a second: its last may fall up to a second past the poseGT's last.
REC_SPAN_TOLERANCE_S = 1.0
# No record of any format comes near this many bytes: a longer line is refused before numpy
# parses it (a 100 MB line would otherwise become a 10-million-column row).
MAX_LINE_BYTES = 65536
# A TUM quaternion must be unit within this tolerance.
QUATERNION_NORM_TOLERANCE = 1e-3
# Unix seconds of a RAWSEEDS-era recording lie between 1973 and 2286: a column of such values
# that strictly increases is a timestamp column wherever it stands.
UNIX_TIME_RANGE_S = (1.0e8, 1.0e10)


class Format(enum.Enum):
    """File formats the engine reads. AUTO detects by content, never by file name."""

    AUTO = "auto"
    TRAJECTORY = "trajectory"  # t x y theta (BS item 13, SLE runs, GT-extended)
    GROUNDTRUTH = "groundtruth"  # RAWSEEDS SESSION-GROUNDTRUTH.csv: t x y theta + 3x3 covariance
    GPS = "gps"  # RAWSEEDS SESSION-GPS.csv: NMEA $GPGGA / $GPGST with Unix timestamps
    TUM = "tum"  # t x y z qx qy qz qw
    RELATIONS = "relations"  # t1 t2 x y z roll pitch yaw
    LANDMARKS = "landmarks"  # id x y (features, corners)
    ASSOCIATIONS = "associations"  # gt_id rec_id
    REC = "rec"  # t running_time
    SEGMENTS = "segments"  # x1 y1 x2 y2 or x1 y1 z1 x2 y2 z2

    def __str__(self) -> str:
        return self.value


GROUND_TRUTH_FORMATS = (Format.TRAJECTORY, Format.GROUNDTRUTH, Format.GPS, Format.TUM)
ESTIMATE_FORMATS = (Format.TRAJECTORY, Format.TUM)


@dataclass(frozen=True)
class Layout:
    """The columns of a file layout, named as a user of that file knows them: error messages
    say what was expected in these terms, never in the format detector's."""

    names: tuple[str, ...]
    summary: str | None = None  # how a message lists the columns when there are many
    label: str | None = None  # the layout's name when an item takes several (`TUM`)

    def __len__(self) -> int:
        return len(self.names)

    def columns(self) -> str:
        listed = self.summary or ", ".join(self.names)
        return f"{self.label}: {listed}" if self.label else listed


_COVARIANCE = tuple(f"cov_{a}_{b}" for a in ("x", "y", "theta") for b in ("x", "y", "theta"))
TRAJECTORY_LAYOUT = Layout(("timestamp", "x", "y", "theta"))
GROUNDTRUTH_LAYOUT = Layout(
    ("timestamp", "x", "y", "theta", *_COVARIANCE),
    summary="timestamp, x, y, theta, then the 3x3 covariance of (x, y, theta) row by row",
    label="RAWSEEDS GROUNDTRUTH",
)
TUM_LAYOUT = Layout(("timestamp", "x", "y", "z", "qx", "qy", "qz", "qw"), label="TUM")
RELATIONS_LAYOUT = Layout(("t1", "t2", "x", "y", "z", "roll", "pitch", "yaw"))
LANDMARKS_LAYOUT = Layout(("id", "x", "y"))
ASSOCIATIONS_LAYOUT = Layout(("gt_id", "rec_id"))
REC_LAYOUT = Layout(("timestamp", "running_time"))
SEGMENTS_LAYOUTS = (
    Layout(("x1", "y1", "x2", "y2")),
    Layout(("x1", "y1", "z1", "x2", "y2", "z2"), label="3D"),
)
KIDNAPS_LAYOUT = Layout(("kidnap_timestamp",))
LAYOUTS: dict[Format, tuple[Layout, ...]] = {
    Format.TRAJECTORY: (TRAJECTORY_LAYOUT,),
    Format.GROUNDTRUTH: (GROUNDTRUTH_LAYOUT,),
    Format.TUM: (TUM_LAYOUT,),
    Format.RELATIONS: (RELATIONS_LAYOUT,),
    Format.LANDMARKS: (LANDMARKS_LAYOUT,),
    Format.ASSOCIATIONS: (ASSOCIATIONS_LAYOUT,),
    Format.REC: (REC_LAYOUT,),
    Format.SEGMENTS: SEGMENTS_LAYOUTS,
}


def expected_columns(layouts: tuple[Layout, ...]) -> str:
    """`4 columns (timestamp, x, y, theta) or 8 (TUM: timestamp, x, ...)`."""
    parts = []
    for index, layout in enumerate(layouts):
        count = len(layout)
        unit = f" column{'s' if count != 1 else ''}" if index == 0 else ""
        parts.append(f"{count}{unit} ({layout.columns()})")
    return " or ".join(parts)


# --------------------------------------------------------------------------------------------
# Bytes in, text out


def _load_bytes(source: Source, name: str | None) -> tuple[bytes, str]:
    if isinstance(source, bytes):
        return source, name or "<memory>"
    if isinstance(source, str | os.PathLike):
        path = Path(source)
        return path.read_bytes(), name or path.name
    data = source.read()
    if isinstance(data, str):
        data = data.encode("utf-8")
    return data, name or getattr(source, "name", None) or "<stream>"


def _line_at_offset(data: bytes, offset: int) -> int:
    return data.count(b"\n", 0, offset) + 1


def _check_line_lengths(data: bytes, name: str) -> None:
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


def _decode(data: bytes, name: str) -> str:
    if not data.strip():
        raise FormatError("the file is empty", file=name, line=1)
    if data.startswith((b"\xff\xfe", b"\xfe\xff")) or b"\x00" in data:
        offset = max(data.find(b"\x00"), 0)
        raise FormatError(
            "not a plain text file (UTF-16 or binary content); save it as UTF-8 text",
            file=name,
            line=_line_at_offset(data, offset),
        )
    _check_line_lengths(data, name)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as error:
        raise FormatError(
            f"not UTF-8 text (byte 0x{data[error.start]:02x})",
            file=name,
            line=_line_at_offset(data, error.start),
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


def _data_line_numbers(lines: list[str], skip_header: bool) -> list[int]:
    numbers = [i + 1 for i, line in enumerate(lines) if line.strip()]
    return numbers[1:] if skip_header else numbers


def _is_number(token: str) -> bool:
    return bool(_NUMBER.match(token) or _NON_FINITE.match(token))


def _is_name(token: str) -> bool:
    return not _is_number(token) and token[0] not in "0123456789+-." and not token.isdigit()


def _is_id_header(tokens: list[str]) -> bool:
    return all(token.lower().replace("-", "_") in _ID_HEADER_WORDS for token in tokens)


def _tokens(line: str) -> list[str]:
    stripped = line.strip().removesuffix(",").strip()
    return [token for token in _SPLIT.split(stripped) if token]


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
        tokens = _tokens(line)
        for column, token in enumerate(tokens):
            if column not in ids and not _is_number(token):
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
    if layouts:
        allowed = tuple(len(layout) for layout in layouts)
    elif ncols is None:
        raise TypeError("read_table needs layouts or ncols")
    else:
        allowed = (ncols,) if isinstance(ncols, int) else tuple(ncols)
    data, name = _load_bytes(source, name)
    text = _decode(data, name)
    if "#" in text:
        text = _COMMENT.sub("", text)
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

    lines: list[str] | None = None
    first = _first_data_line(text.split("\n", 64)[:64])
    if first is None:
        lines = text.split("\n")
        first = _first_data_line(lines)
    if first is None:
        raise FormatError("the file has no data lines (only comments)", file=name, line=1)
    first_index, first_line = first
    first_tokens = _tokens(first_line)
    # A header holds names only: a line mixing names and numbers, or with a token that starts
    # like a number (a date, `1_000`), is a data line with a bad field.
    skip_header = all(_is_name(token) for token in first_tokens)
    if skip_header and ids and set(range(len(first_tokens))) <= set(ids):
        # Ids are names too: a line of known header words, or of another count than the
        # next line (`names of the columns` over `c12 r39`), is a header.
        second = _first_data_line(text.split("\n", first_index + 64)[first_index + 1 :][:63])
        skip_header = _is_id_header(first_tokens) or (
            second is not None and len(_tokens(second[1])) != len(first_tokens)
        )

    def lines_of_text() -> list[str]:
        nonlocal lines
        if lines is None:
            lines = text.split("\n")
        return lines

    body = text.replace(",", " ")
    if skip_header:
        # Keep the header's newline so that the remaining lines keep their numbers.
        end = body.find("\n", _offset_of_line(body, first_index))
        body = body[end:] if end >= 0 else ""
        if not body.strip():
            raise FormatError("only a header line, no data", file=name, line=first_index + 1)

    line_numbers: list[int] | None = None

    def line_of(row: int) -> int:
        nonlocal line_numbers
        if line_numbers is None:
            line_numbers = _data_line_numbers(lines_of_text(), skip_header)
        return line_numbers[row] if 0 <= row < len(line_numbers) else row + 1

    origin = Origin(name=name, line_of=line_of)

    def scan() -> FormatError:
        return _scan_for_error(lines_of_text(), name, allowed, skip_header, layouts, ids)

    tokens: np.ndarray | None = None
    try:
        if ids:
            # Three passes of numpy's C reader: the column count (one character a cell, so
            # little memory), the id tokens as text, the numeric columns as float64.
            shape = np.loadtxt(io.StringIO(body), dtype="U1", ndmin=2, comments=None)
            count = shape.shape[1]
            if shape.shape[0] and (count not in allowed or max(ids) >= count):
                raise Table(shape, origin).error(0, _count_error(layouts, allowed, count))
            values = np.zeros(shape.shape, dtype=np.float64)
            if shape.shape[0]:
                with warnings.catch_warnings():
                    # numpy notes that the header's blank line is not counted as a row.
                    warnings.simplefilter("ignore", UserWarning)
                    tokens = np.loadtxt(
                        io.StringIO(body), dtype=str, ndmin=2, comments=None, usecols=ids
                    )
                numeric = tuple(c for c in range(count) if c not in ids)
                if numeric:
                    values[:, numeric] = np.loadtxt(
                        io.StringIO(body), dtype=np.float64, ndmin=2, comments=None,
                        usecols=numeric,
                    )  # fmt: skip
        else:
            values = np.loadtxt(io.StringIO(body), dtype=np.float64, ndmin=2, comments=None)
    except ValueError:
        raise scan() from None
    if values.shape[0] == 0:
        raise FormatError("the file has no data lines", file=name, line=1)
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


def _check_increasing(table: Table, column: int, what: str, *, strict: bool = True) -> None:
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


def _check_timestamp_first(table: Table, layout: Layout) -> None:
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
    low, high = UNIX_TIME_RANGE_S
    increasing = np.all(values[1:] > values[:-1], axis=0)
    unix = np.all((values >= low) & (values <= high), axis=0)
    timelike = increasing & unix
    if timelike[0] or not timelike[1:].any():
        return
    column = int(np.flatnonzero(timelike)[0])
    if not increasing[0]:
        why = "it does not increase"
    else:
        why = f"{values[0, 0]:.6g} is not Unix seconds"
    raise table.error(
        0,
        f"field 1 does not look like a timestamp ({why}) but field {column + 1} does "
        f"(Unix seconds, increasing from {values[0, column]:.6f}): the columns must be "
        f"{layout.columns()} (the timestamp first)",
    )


def _check_unique(table: Table, ids: np.ndarray, what: str) -> None:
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


def _read_timed(source: Source, layout: Layout, name: str | None) -> Table:
    table = read_table(source, layouts=(layout,), name=name)
    _check_timestamp_first(table, layout)
    _check_increasing(table, 0, "timestamp")
    return table


# --------------------------------------------------------------------------------------------
# Formats


def read_trajectory(source: Source, *, name: str | None = None) -> Trajectory:
    """`timestamp x y theta`: a BS trajectory (item 13), an SLE run, or a GT-extended file."""
    table = _read_timed(source, TRAJECTORY_LAYOUT, name)
    values = table.values
    return Trajectory(
        t=values[:, 0], xy=values[:, 1:3], theta=wrap(values[:, 3]), origin=table.origin
    )


def read_groundtruth(source: Source, *, name: str | None = None) -> Trajectory:
    """RAWSEEDS `SESSION-GROUNDTRUTH.csv`: `t x y theta` then the 3x3 covariance, row-major."""
    table = _read_timed(source, GROUNDTRUTH_LAYOUT, name)
    values = table.values
    variances = values[:, [4, 8, 12]]
    negative = np.argwhere(variances < 0)
    if negative.size:
        row, which = negative[0]
        axis = ("x", "y", "theta")[which]
        raise table.error(row, f"negative variance of {axis} in the covariance")
    return Trajectory(
        t=values[:, 0],
        xy=values[:, 1:3],
        theta=wrap(values[:, 3]),
        xy_std=np.sqrt(variances[:, :2]),
        origin=table.origin,
        kind="groundtruth",
    )


def read_tum(source: Source, *, name: str | None = None) -> Trajectory:
    """TUM `timestamp x y z qx qy qz qw`; the yaw is taken from the unit quaternion."""
    table = _read_timed(source, TUM_LAYOUT, name)
    values = table.values
    qx, qy, qz, qw = values[:, 4], values[:, 5], values[:, 6], values[:, 7]
    with np.errstate(over="ignore"):  # a huge component: an infinite norm, refused below
        norm = np.sqrt(qx**2 + qy**2 + qz**2 + qw**2)
    bad = np.flatnonzero(np.abs(norm - 1.0) > QUATERNION_NORM_TOLERANCE)
    if bad.size:
        row = int(bad[0])
        raise table.error(row, f"quaternion is not unit (norm {norm[row]:.6f})")
    yaw = np.arctan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy**2 + qz**2))
    return Trajectory(
        t=values[:, 0], xy=values[:, 1:3], theta=wrap(yaw), origin=table.origin, kind="tum"
    )


def read_relations(source: Source, *, name: str | None = None) -> Relations:
    """RAWSEEDS `SESSION.relations`: `t1 t2 x y z roll pitch yaw`, planar, yaw unwrapped."""
    table = read_table(source, layouts=(RELATIONS_LAYOUT,), name=name)
    values = table.values
    same = np.flatnonzero(values[:, 0] == values[:, 1])
    if same.size:
        raise table.error(int(same[0]), "t1 equals t2: a relation needs two different poses")
    out_of_plane = np.argwhere(values[:, 4:7] != 0.0)
    if out_of_plane.size:
        row, which = out_of_plane[0]
        field_name = ("z", "roll", "pitch")[which]
        raise table.error(row, f"{field_name} is {values[row, 4 + which]}: relations are planar")
    delta = np.column_stack([values[:, 2:4], wrap(values[:, 7])])
    return Relations(t1=values[:, 0], t2=values[:, 1], delta=delta, origin=table.origin)


def read_landmarks(source: Source, *, name: str | None = None) -> Landmarks:
    """`id x y`: BS features (item 10) or mappingGT corners; ids are unique tokens
    (`data.id_array` says when two are the same)."""
    table = read_table(source, layouts=(LANDMARKS_LAYOUT,), name=name, ids=(0,))
    assert table.tokens is not None
    ids = id_array(table.tokens[:, 0])
    _check_unique(table, ids, "id")
    return Landmarks(ids=ids, xy=table.values[:, 1:3], origin=table.origin)


read_features = read_landmarks
read_corners = read_landmarks


def read_associations(source: Source, *, name: str | None = None) -> Associations:
    """`gt_id rec_id` pairs (item 11): each corner and each feature used at most once."""
    table = read_table(source, layouts=(ASSOCIATIONS_LAYOUT,), name=name, ids=(0, 1))
    assert table.tokens is not None
    gt_ids = id_array(table.tokens[:, 0])
    rec_ids = id_array(table.tokens[:, 1])
    _check_unique(table, gt_ids, "gt_id")
    _check_unique(table, rec_ids, "rec_id")
    return Associations(gt_ids=gt_ids, rec_ids=rec_ids, origin=table.origin)


def read_rec(
    source: Source,
    *,
    name: str | None = None,
    dataset_start: float | None = None,
    dataset_end: float | None = None,
) -> RecLog:
    """REC `timestamp running_time`: seconds from the dataset's start, running time in seconds.

    D4.1 counts REC's time from the dataset's start; researchers' logs often carry the
    dataset's Unix time instead. Given the dataset's start (and end, Unix s), a log whose
    timestamps fall inside that span is converted to seconds from the start (the RecLog says
    so in `dataset_start`); one that is neither is refused naming both spans.
    """
    table = read_table(source, layouts=(REC_LAYOUT,), name=name)
    _check_timestamp_first(table, REC_LAYOUT)
    values = table.values
    negative = np.argwhere(values < 0)
    if negative.size:
        row, column = negative[0]
        what = ("timestamp", "running time")[column]
        raise table.error(row, f"{what} is negative")
    _check_increasing(table, 0, "timestamp")
    _check_increasing(table, 1, "running time", strict=False)
    t = values[:, 0]
    if t[0] <= REC_MAX_FIRST_TIMESTAMP_S:
        return RecLog(t=t, running_time=values[:, 1], origin=table.origin)
    found = f"{t[0]:.6f} … {t[-1]:.6f}"
    if dataset_start is None:
        raise table.error(
            0,
            "timestamps must count seconds from the dataset's start (D4.1), "
            f"not Unix time: found {found} (the dataset's start is not known to convert them)",
        )
    end = np.inf if dataset_end is None else dataset_end + REC_SPAN_TOLERANCE_S
    if not (t[0] >= dataset_start and t[-1] <= end):
        if dataset_end is None:
            relative, unix = "D4.1", f"from {dataset_start:.6f}"
        else:
            relative = f"0 … {dataset_end - dataset_start:.6f}, D4.1"
            unix = f"{dataset_start:.6f} … {dataset_end:.6f}"
        raise table.error(
            0,
            f"timestamps span {found} s: neither seconds from the dataset's start "
            f"({relative}) nor the dataset's Unix time ({unix})",
        )
    return RecLog(
        t=t - dataset_start,
        running_time=values[:, 1],
        origin=table.origin,
        dataset_start=float(dataset_start),
    )


def read_segments(source: Source, *, name: str | None = None) -> Segments:
    """Map segments `x1 y1 x2 y2`, or 3D `x1 y1 z1 x2 y2 z2` projected on the floor (z dropped)."""
    table = read_table(source, layouts=SEGMENTS_LAYOUTS, name=name)
    values = table.values
    if values.shape[1] == 6:
        values = values[:, [0, 1, 3, 4]]
    ends = values.reshape(-1, 2, 2)
    with np.errstate(over="ignore"):  # ends ~1e308 apart: an infinite length, not a zero one
        length = np.linalg.norm(ends[:, 1] - ends[:, 0], axis=1)
    short = np.flatnonzero(length == 0)
    if short.size:
        raise table.error(int(short[0]), "the segment has zero length on the floor")
    return Segments(ends=ends, origin=table.origin)


# --------------------------------------------------------------------------------------------
# RTK-GPS


def _gps_error(name: str, number: int, reason: str) -> FormatError:
    return FormatError(reason, file=name, line=number)


def _decimal(token: str) -> float:
    """float(), without the underscores and non-ASCII digits it also takes (`1_5`, `٣`)."""
    if "_" in token or not token.isascii():
        raise ValueError(f"not a decimal number: {token.strip()[:20]!r}")
    return float(token)


def _nmea_degrees(value: str, hemisphere: str, positive: str, negative: str) -> float:
    if hemisphere not in (positive, negative):
        raise ValueError(f"hemisphere {hemisphere!r} is not {positive} or {negative}")
    number = _decimal(value)
    if number < 0:
        raise ValueError(f"{value!r} is negative: NMEA gives the sign by the hemisphere letter")
    degrees = int(number // 100)
    minutes = number - 100 * degrees
    if not 0 <= minutes < 60:
        raise ValueError(f"minutes {minutes} out of range")
    result = degrees + minutes / 60.0
    return result if hemisphere == positive else -result


def read_gps(source: Source, *, name: str | None = None) -> Trajectory:
    """RAWSEEDS `SESSION-GPS.csv`: each line `unix_time, $GPGGA,...` or `unix_time, $GPGST,...`.

    As the RAWSEEDS toolkit does: keep a fix when its $GPGST latitude and longitude standard
    deviations are both below `GPS_MAX_STD_M`, pair it with the preceding $GPGGA position,
    convert to UTM (zone of the first kept fix) and subtract the first kept fix. Returns
    positions only (theta None) with per-fix standard deviations (x east, y north), at the
    Unix timestamps of the paired $GPGGA lines.

    The file has a few tens of thousands of lines at most (5 Hz); the per-line parse is of
    NMEA sentences, which numpy's reader cannot split, and the projection is vectorised.
    """
    data, name = _load_bytes(source, name)
    text = _decode(data, name)
    times: list[float] = []
    lat: list[float] = []
    lon: list[float] = []
    std: list[tuple[float, float]] = []
    fix_lines: list[int] = []
    last_gga: tuple[float, float, float, int] | None = None
    sentences = 0
    for index, raw in enumerate(text.split("\n")):
        line = raw.split("#", 1)[0].strip()  # NMEA uses `*` for checksums, never `#`
        if not line:
            continue
        number = index + 1
        stamp, sep, sentence = line.partition(",")
        if not sep:
            raise _gps_error(name, number, "expected `unix_time, $GPxxx,...`")
        try:
            unix_time = _decimal(stamp)
        except ValueError:
            reason = f"timestamp is not a number: {stamp.strip()[:40]!r}"
            raise _gps_error(name, number, reason) from None
        if not np.isfinite(unix_time):
            raise _gps_error(name, number, "timestamp is not a finite number")
        sentence = sentence.strip().split("*", 1)[0]
        fields = sentence.split(",")
        kind = fields[0]
        if kind == "$GPGGA":
            sentences += 1
            if len(fields) < 10:
                raise _gps_error(name, number, f"$GPGGA has {len(fields) - 1} fields, expected 14")
            if not fields[2] or not fields[4]:
                last_gga = None  # no fix in this epoch
                continue
            try:
                la = _nmea_degrees(fields[2], fields[3], "N", "S")
                lo = _nmea_degrees(fields[4], fields[5], "E", "W")
            except ValueError as error:
                raise _gps_error(name, number, f"bad $GPGGA position: {error}") from None
            if not (-90 <= la <= 90 and -180 <= lo <= 180):
                raise _gps_error(name, number, "latitude or longitude out of range")
            last_gga = (unix_time, la, lo, number)
        elif kind == "$GPGST":
            sentences += 1
            if len(fields) < 9:
                raise _gps_error(name, number, f"$GPGST has {len(fields) - 1} fields, expected 8")
            try:
                lat_std, lon_std = _decimal(fields[6]), _decimal(fields[7])
            except ValueError:
                raise _gps_error(
                    name, number, "$GPGST latitude/longitude deviation is not a number"
                ) from None
            if not (np.isfinite(lat_std) and np.isfinite(lon_std)) or lat_std < 0 or lon_std < 0:
                reason = "$GPGST deviation is not a finite non-negative number"
                raise _gps_error(name, number, reason)
            if lat_std < GPS_MAX_STD_M and lon_std < GPS_MAX_STD_M and last_gga is not None:
                gga_time, la, lo, gga_line = last_gga
                times.append(gga_time)
                lat.append(la)
                lon.append(lo)
                std.append((lon_std, lat_std))
                fix_lines.append(gga_line)
                last_gga = None  # one fix per position
        elif kind.startswith("$"):
            continue  # other NMEA sentences carry nothing the measures use
        else:
            raise _gps_error(name, number, f"expected an NMEA sentence, found {kind[:20]!r}")
    if sentences == 0:
        raise _gps_error(name, 1, "no $GPGGA or $GPGST sentence in the file")
    if not times:
        raise _gps_error(
            name,
            1,
            f"no fix with $GPGST latitude and longitude deviations below {GPS_MAX_STD_M} m",
        )
    t = np.asarray(times)
    bad = np.flatnonzero(t[1:] <= t[:-1])
    if bad.size:
        row = int(bad[0]) + 1
        raise _gps_error(name, fix_lines[row], f"fix timestamp {t[row]:.6f} does not increase")
    east, north = _utm(np.asarray(lat), np.asarray(lon))
    xy = np.column_stack([east - east[0], north - north[0]])
    origin = Origin(name=name, line_of=lambda row: fix_lines[row])
    return Trajectory(t=t, xy=xy, theta=None, xy_std=np.asarray(std), origin=origin, kind="gps")


def _utm(lat: np.ndarray, lon: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    from pyproj import Transformer  # imported here: only GPS ground truth needs it

    zone = int((lon[0] + 180.0) // 6.0) % 60 + 1
    epsg = (32600 if lat[0] >= 0 else 32700) + zone
    transformer = Transformer.from_crs("EPSG:4326", f"EPSG:{epsg}", always_xy=True)
    east, north = transformer.transform(lon, lat)
    return np.asarray(east, dtype=np.float64), np.asarray(north, dtype=np.float64)


# --------------------------------------------------------------------------------------------
# Detection by content


@dataclass(frozen=True)
class _Head:
    """What the first data lines of a file show: NMEA sentences, or the column count of the
    first numeric line (`line`, 1-based) with the numeric lines of that count (`sample`)."""

    gps: bool
    ncols: int = 0
    line: int = 1
    sample: np.ndarray | None = None
    # No numeric line: the column count of the first line with a number in it (a data line
    # with a bad field), for a reader that knows the item to say which field is bad.
    partial: tuple[int, int] | None = None  # (ncols, line)


def _head(data: bytes, name: str) -> _Head:
    truncated = len(data) > _DETECT_BYTES
    head = _decode(data[:_DETECT_BYTES], name) if not truncated else _decode_head(data, name)
    if "$GP" in head:
        return _Head(gps=True)
    lines = _COMMENT.sub("", head).split("\n")
    if truncated:
        lines = lines[:-1]  # the last line may be cut in the middle
    rows = [(i + 1, _tokens(line)) for i, line in enumerate(lines) if line.strip()][:_DETECT_ROWS]
    numeric = [(n, row) for n, row in rows if all(_is_number(token) for token in row)]
    if not numeric:
        tokens = [row for _, row in rows]
        if len(rows) == 1 and not truncated and all(_HEADER_NAME.match(t) for t in tokens[0]):
            raise FormatError("only a header line, no data", file=name, line=rows[0][0])
        # Features with token ids (`c12 1.5 2.0`): numbers but for the first field.
        named = [row for row in tokens if len(row) == 3 and all(map(_is_number, row[1:]))]
        if named and len(named) >= len(tokens) - 1:
            return _Head(gps=False, ncols=3, line=rows[0][0])
        partial = next(((len(row), n) for n, row in rows if any(map(_is_number, row))), None)
        return _Head(gps=False, partial=partial)
    line, first = numeric[0]
    ncols = len(first)
    sample = np.array([[float(token) for token in row] for _, row in numeric if len(row) == ncols])
    return _Head(gps=False, ncols=ncols, line=line, sample=sample)


def detect_format(source: Source, *, name: str | None = None) -> Format:
    """Guess a file's format from its content (its first data lines), never from its name.

    `$GP` sentences: GPS. 13 columns: GROUNDTRUTH. 8 columns: TUM when the last four form unit
    quaternions, RELATIONS otherwise. 4 columns: TRAJECTORY. 3: LANDMARKS. 2: REC when the
    first column increases, the second never decreases and some value is not an integer;
    ASSOCIATIONS otherwise. A reader that knows which item a file is (`read_estimate`,
    `read_ground_truth`) says what that item expects instead of what this guess found.
    """
    data, name = _load_bytes(source, name)
    head = _head(data, name)
    if head.gps:
        return Format.GPS
    if not head.ncols:
        raise FormatError(_NO_NUMERIC_LINE, file=name, line=1)
    ncols, sample = head.ncols, head.sample
    if ncols == 13:
        return Format.GROUNDTRUTH
    if ncols == 4:
        return Format.TRAJECTORY
    if ncols == 3:
        return Format.LANDMARKS
    if ncols == 8:
        assert sample is not None
        with np.errstate(over="ignore"):  # a huge value: an infinite norm, not a unit one
            norms = np.linalg.norm(sample[:, 4:8], axis=1)
        if np.all(np.abs(norms - 1.0) <= QUATERNION_NORM_TOLERANCE):
            return Format.TUM
        return Format.RELATIONS
    if ncols == 2:
        assert sample is not None
        first, second = sample[:, 0], sample[:, 1]
        increasing = np.all(first[1:] > first[:-1]) and np.all(second[1:] >= second[:-1])
        if increasing and np.any(sample != np.round(sample)):
            return Format.REC
        return Format.ASSOCIATIONS
    raise FormatError(f"cannot tell the format from {ncols} columns", file=name, line=head.line)


_DETECT_BYTES = MAX_LINE_BYTES
_NO_NUMERIC_LINE = "cannot tell the format: no numeric data line"
_HEADER_NAME = re.compile(r"[A-Za-z_][\w.()\[\]/-]*\Z")
_DETECT_ROWS = 50


def _decode_head(data: bytes, name: str) -> str:
    head = data[:_DETECT_BYTES]
    if b"\n" not in head:
        _check_line_lengths(data, name)
    # A multi-byte character may be cut at the end: decoding stops before it.
    return _decode(head[: head.rfind(b"\n") + 1] or head, name)


_READERS: dict[Format, Callable[..., object]] = {
    Format.TRAJECTORY: read_trajectory,
    Format.GROUNDTRUTH: read_groundtruth,
    Format.GPS: read_gps,
    Format.TUM: read_tum,
    Format.RELATIONS: read_relations,
    Format.LANDMARKS: read_landmarks,
    Format.ASSOCIATIONS: read_associations,
    Format.REC: read_rec,
    Format.SEGMENTS: read_segments,
}


def read(source: Source, fmt: Format = Format.AUTO, *, name: str | None = None) -> object:
    """Read any supported file; `fmt=AUTO` detects the format by content."""
    data, name = _load_bytes(source, name)
    if fmt is Format.AUTO:
        fmt = detect_format(data, name=name)
    return _READERS[fmt](data, name=name)


def _expected_of(allowed: tuple[Format, ...]) -> str:
    text = expected_columns(tuple(LAYOUTS[f][0] for f in allowed if f in LAYOUTS))
    if Format.GPS in allowed:
        text += " or RAWSEEDS GPS lines (`unix_time, $GPGGA,...`)"
    return text


def _read_one_of(
    source: Source, fmt: Format, allowed: tuple[Format, ...], what: str, name: str | None
) -> Trajectory:
    """Read a file that must be a `what` (a trajectory, a poseGT) in one of `allowed` formats.

    With AUTO the column count chooses among `allowed` only, and a file that fits none is
    refused with what a `what` has, in its own columns: never as the format it looks like.
    """
    data, name = _load_bytes(source, name)
    if fmt is Format.AUTO:
        head = _head(data, name)
        by_count = {len(LAYOUTS[f][0]): f for f in allowed if f in LAYOUTS}
        if head.gps and Format.GPS in allowed:
            fmt = Format.GPS
        elif head.gps:
            raise FormatError(
                f"RAWSEEDS GPS lines are ground truth, not a {what}: expected "
                f"{_expected_of(allowed)}",
                file=name,
                line=_line_at_offset(data, data.find(b"$GP")),
            )
        elif head.ncols in by_count:
            fmt = by_count[head.ncols]
        elif not head.ncols and head.partial and head.partial[0] in by_count:
            fmt = by_count[head.partial[0]]  # its reader names the bad field
        elif not head.ncols:
            raise FormatError(_NO_NUMERIC_LINE, file=name, line=1)
        else:
            raise FormatError(
                f"expected {_expected_of(allowed)}, found {head.ncols}", file=name, line=head.line
            )
    elif fmt not in allowed:
        names = ", ".join(str(f) for f in allowed)
        raise FormatError(f"a {what} is not read as {fmt} (it is {names})", file=name, line=1)
    try:
        result = _READERS[fmt](data, name=name)
    except FormatError as error:
        if fmt is Format.TUM and error.reason.startswith("quaternion is not unit"):
            # 8 columns that are not TUM are most likely a RAWSEEDS relations file.
            raise FormatError(
                f"{error.reason}: 8 columns are read as TUM ({', '.join(TUM_LAYOUT.names)}); a "
                f"relations file ({RELATIONS_LAYOUT.columns()}) is not a {what}",
                file=error.file,
                line=error.line,
            ) from None
        raise
    assert isinstance(result, Trajectory)
    return result


def read_ground_truth(
    source: Source, fmt: Format = Format.AUTO, *, name: str | None = None
) -> Trajectory:
    """A poseGT in any format the engine reads: trajectory/GT-extended, GROUNDTRUTH, GPS, TUM."""
    return _read_one_of(source, fmt, GROUND_TRUTH_FORMATS, "poseGT", name)


def read_estimate(
    source: Source, fmt: Format = Format.AUTO, *, name: str | None = None
) -> Trajectory:
    """A BS trajectory or localization run: `timestamp x y theta` or TUM."""
    return _read_one_of(source, fmt, ESTIMATE_FORMATS, "trajectory", name)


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

    The same errors, on the same lines, as reading it whole: each block after the first is
    read behind the last data line of the block before (so columns, increasing timestamps and
    the format carry across blocks), and a message's line is the file's. Memory is bounded by
    `block_bytes` whatever the file's size; the poses are not kept.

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
    pending = b""  # the file's start, until it holds a data line (a header may come first)
    for first_line, block in _blocks(source, name, block_bytes):
        if tail is None:
            pending += block
            if not _holds_data_line(pending):
                if len(pending) > 2 * max(block_bytes, MAX_LINE_BYTES):
                    raise FormatError(
                        f"no data line in the first {len(pending)} bytes", file=name, line=1
                    )
                continue
            block, pending = pending, b""
        text = block if tail is None else tail[1] + block
        try:
            trajectory = read_estimate(text, fmt, name=name)
        except FormatError as error:
            if error.line is None or tail is None:
                raise
            raise FormatError(
                error.reason, file=error.file, line=_file_line(error.line, tail, first_line)
            ) from None
        if tail is None:
            fmt = Format.TUM if trajectory.kind == "tum" else Format.TRAJECTORY
            t_first = float(trajectory.t[0])
        records += len(trajectory.t) - (0 if tail is None else 1)
        t_last = float(trajectory.t[-1])
        last = trajectory.origin.line_of(len(trajectory.t) - 1)
        tail = (_file_line(last, tail, first_line), _line_bytes(text, last))
    if tail is None:
        # The whole file is its start: no block had a data line after a header.
        trajectory = read_estimate(pending, name=name)
        return CheckedTrajectory(
            records=len(trajectory.t),
            t_first=float(trajectory.t[0]),
            t_last=float(trajectory.t[-1]),
        )
    return CheckedTrajectory(records=records, t_first=t_first, t_last=t_last)


def _holds_data_line(start: bytes) -> bool:
    """Whether the start of a file holds a data line (not only a header and comments)."""
    lines = [m.group() for m in itertools.islice(_CONTENT_LINE.finditer(start), 2)]
    if not lines:
        return False
    first = _tokens(_COMMENT.sub("", lines[0].decode("utf-8", errors="replace")))
    return len(lines) == 2 or not all(_is_name(token) for token in first)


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
