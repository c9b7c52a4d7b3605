"""Formats told by content (never by name), and the readers of an item that takes several."""

from __future__ import annotations

import itertools
import re
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from scoring.engine.data import (
    Trajectory,
)
from scoring.engine.errors import FormatError
from scoring.engine.gps import GPSConvention
from scoring.engine.readers.formats import (
    read_associations,
    read_gps,
    read_groundtruth,
    read_landmarks,
    read_rec,
    read_relations,
    read_segments,
    read_trajectory,
    read_tum,
)
from scoring.engine.readers.layouts import (
    ESTIMATE_FORMATS,
    GROUND_TRUTH_FORMATS,
    LAYOUTS,
    MAX_LINE_BYTES,
    QUATERNION_NORM_TOLERANCE,
    RELATIONS_LAYOUT,
    TUM_LAYOUT,
    Format,
    Source,
    expected_columns,
)
from scoring.engine.readers.text import (
    COMMENT,
    check_line_lengths,
    decode,
    is_number,
    line_tokens,
    load_bytes,
)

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
    head = decode(data[:_DETECT_BYTES], name) if not truncated else _decode_head(data, name)
    uncommented = COMMENT.sub("", head)  # keeps the newlines: line numbers stay the file's
    if "$GP" in uncommented:  # in a comment, `$GP` is text, not a sentence
        return _Head(gps=True, line=uncommented[: uncommented.index("$GP")].count("\n") + 1)
    lines = uncommented.split("\n")
    if truncated:
        lines = lines[:-1]  # the last line may be cut in the middle
    # Only the first rows are looked at: tokenising the whole 64 KiB head cost more than the
    # parse of a large file's body.
    content = itertools.islice(
        ((i, line) for i, line in enumerate(lines) if line.strip()), _DETECT_ROWS
    )
    rows = [(i + 1, line_tokens(line)) for i, line in content]
    numeric = [(n, row) for n, row in rows if all(is_number(token) for token in row)]
    if not numeric:
        tokens = [row for _, row in rows]
        if len(rows) == 1 and not truncated and all(_HEADER_NAME.match(t) for t in tokens[0]):
            raise FormatError("only a header line, no data", file=name, line=rows[0][0])
        # Features with token ids (`c12 1.5 2.0`): numbers but for the first field.
        named = [row for row in tokens if len(row) == 3 and all(map(is_number, row[1:]))]
        if named and len(named) >= len(tokens) - 1:
            return _Head(gps=False, ncols=3, line=rows[0][0])
        partial = next(((len(row), n) for n, row in rows if any(map(is_number, row))), None)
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
    data, name = load_bytes(source, name)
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
        check_line_lengths(data, name)
    # A multi-byte character may be cut at the end: decoding stops before it.
    return decode(head[: head.rfind(b"\n") + 1] or head, name)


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
    data, name = load_bytes(source, name)
    if fmt is Format.AUTO:
        fmt = detect_format(data, name=name)
    return _READERS[fmt](data, name=name)


def _expected_of(allowed: tuple[Format, ...]) -> str:
    text = expected_columns(tuple(LAYOUTS[f][0] for f in allowed if f in LAYOUTS))
    if Format.GPS in allowed:
        text += " or RAWSEEDS GPS lines (`unix_time, $GPGGA,...`)"
    return text


def _read_one_of(
    source: Source,
    fmt: Format,
    allowed: tuple[Format, ...],
    what: str,
    name: str | None,
    gps_convention: GPSConvention = GPSConvention.PORTAL,
) -> Trajectory:
    """Read a file that must be a `what` (a trajectory, a poseGT) in one of `allowed` formats.

    With AUTO the column count chooses among `allowed` only, and a file that fits none is
    refused with what a `what` has, in its own columns: never as the format it looks like.
    """
    data, name = load_bytes(source, name)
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
                line=head.line,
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
    options = {"convention": gps_convention} if fmt is Format.GPS else {}
    try:
        result = _READERS[fmt](data, name=name, **options)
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
    source: Source,
    fmt: Format = Format.AUTO,
    *,
    name: str | None = None,
    gps_convention: GPSConvention = GPSConvention.PORTAL,
) -> Trajectory:
    """A poseGT in any format the engine reads: trajectory/GT-extended, GROUNDTRUTH, GPS, TUM;
    RTK-GPS read in `gps_convention`'s clock (`scoring.engine.gps`)."""
    return _read_one_of(source, fmt, GROUND_TRUTH_FORMATS, "poseGT", name, gps_convention)


def read_estimate(
    source: Source, fmt: Format = Format.AUTO, *, name: str | None = None
) -> Trajectory:
    """A BS trajectory or localization run: `timestamp x y theta` or TUM."""
    return _read_one_of(source, fmt, ESTIMATE_FORMATS, "trajectory", name)
