"""One reader per format: trajectories, the RAWSEEDS GROUNDTRUTH and GPS files, TUM,
relations, landmarks, associations, REC and map segments."""

from __future__ import annotations

import math
from collections.abc import Iterator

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
from scoring.engine.gps import GPSConvention
from scoring.engine.readers.layouts import (
    ASSOCIATIONS_LAYOUT,
    GPS_MAX_STD_M,
    GROUNDTRUTH_LAYOUT,
    LANDMARKS_LAYOUT,
    QUATERNION_NORM_TOLERANCE,
    REC_LAYOUT,
    REC_MAX_FIRST_TIMESTAMP_S,
    REC_SPAN_TOLERANCE_S,
    RELATIONS_LAYOUT,
    SEGMENTS_LAYOUTS,
    TRAJECTORY_LAYOUT,
    TUM_LAYOUT,
    Source,
)
from scoring.engine.readers.table import (
    check_increasing,
    check_timestamp_first,
    check_unique,
    read_table,
    read_timed,
)
from scoring.engine.readers.text import decode, load_bytes
from scoring.engine.se2 import wrap

# --------------------------------------------------------------------------------------------
# Formats


def read_trajectory(source: Source, *, name: str | None = None) -> Trajectory:
    """`timestamp x y theta`: a BS trajectory (item 13), an SLE run, or a GT-extended file."""
    table = read_timed(source, TRAJECTORY_LAYOUT, name)
    values = table.values
    return Trajectory(
        t=values[:, 0], xy=values[:, 1:3], theta=wrap(values[:, 3]), origin=table.origin
    )


def read_groundtruth(source: Source, *, name: str | None = None) -> Trajectory:
    """RAWSEEDS `SESSION-GROUNDTRUTH.csv`: `t x y theta` then the 3x3 covariance, row-major."""
    table = read_timed(source, GROUNDTRUTH_LAYOUT, name)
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
    table = read_timed(source, TUM_LAYOUT, name)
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
    check_unique(table, ids, "id")
    return Landmarks(ids=ids, xy=table.values[:, 1:3], origin=table.origin)


read_features = read_landmarks
read_corners = read_landmarks


def read_associations(source: Source, *, name: str | None = None) -> Associations:
    """`gt_id rec_id` pairs (item 11): each corner and each feature used at most once."""
    table = read_table(source, layouts=(ASSOCIATIONS_LAYOUT,), name=name, ids=(0, 1))
    assert table.tokens is not None
    gt_ids = id_array(table.tokens[:, 0])
    rec_ids = id_array(table.tokens[:, 1])
    check_unique(table, gt_ids, "gt_id")
    check_unique(table, rec_ids, "rec_id")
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
    check_timestamp_first(table, REC_LAYOUT)
    values = table.values
    negative = np.argwhere(values < 0)
    if negative.size:
        row, column = negative[0]
        what = ("timestamp", "running time")[column]
        raise table.error(row, f"{what} is negative")
    check_increasing(table, 0, "timestamp")
    check_increasing(table, 1, "running time", strict=False)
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


def read_gps(
    source: Source, *, name: str | None = None, convention: GPSConvention = GPSConvention.PORTAL
) -> Trajectory:
    """RAWSEEDS `SESSION-GPS.csv`: each line `unix_time, $GPGGA,...` or `unix_time, $GPGST,...`.

    Keep a fix when its $GPGST latitude and longitude standard deviations are both below
    `GPS_MAX_STD_M` (as the RAWSEEDS toolkit does), pair it with the preceding $GPGGA
    position, convert to UTM (zone of the first kept fix) and subtract the first kept fix.
    Returns positions only (theta None) with per-fix standard deviations (x east, y north),
    at the Unix timestamps of the paired $GPGGA lines, or of the $GPGST lines under
    `GPSConvention.TOOLKIT` (`scoring.engine.gps` says how the two conventions differ).

    The file has a few tens of thousands of lines at most (5 Hz); the per-line parse is of
    NMEA sentences, which numpy's reader cannot split, and the projection is vectorised.
    """
    data, name = load_bytes(source, name)
    times: list[float] = []
    lat: list[float] = []
    lon: list[float] = []
    std: list[tuple[float, float]] = []
    fix_lines: list[int] = []
    last_gga: tuple[float, float, float, int] | None = None
    sentences = 0
    for number, unix_time, fields in _nmea_sentences(decode(data, name), name):
        kind = fields[0]
        if kind == "$GPGGA":
            sentences += 1
            last_gga = _gga_position(fields, unix_time, name, number)
        elif kind == "$GPGST":
            sentences += 1
            lat_std, lon_std = _gst_deviations(fields, name, number)
            if lat_std < GPS_MAX_STD_M and lon_std < GPS_MAX_STD_M and last_gga is not None:
                gga_time, la, lo, gga_line = last_gga
                times.append(unix_time if convention is GPSConvention.TOOLKIT else gga_time)
                lat.append(la)
                lon.append(lo)
                std.append((lon_std, lat_std))
                fix_lines.append(gga_line)
                last_gga = None  # one fix per position
        elif not kind.startswith("$"):  # other NMEA sentences carry nothing the measures use
            raise _gps_error(name, number, f"expected an NMEA sentence, found {kind[:20]!r}")
    t = _fix_times(name, sentences, times, fix_lines)
    east, north = _utm(np.asarray(lat), np.asarray(lon))
    xy = np.column_stack([east - east[0], north - north[0]])
    origin = Origin(name=name, line_of=lambda row: fix_lines[row])
    return Trajectory(t=t, xy=xy, theta=None, xy_std=np.asarray(std), origin=origin, kind="gps")


def _nmea_sentences(text: str, name: str) -> Iterator[tuple[int, float, list[str]]]:
    """(line number, Unix time, the sentence's fields) of each line with content; the
    fields without the checksum, the first the sentence's kind (`$GPGGA`)."""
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
        if not math.isfinite(unix_time):  # a Python float: math's test is the cheap one
            raise _gps_error(name, number, "timestamp is not a finite number")
        yield number, unix_time, sentence.strip().split("*", 1)[0].split(",")


def _gga_position(
    fields: list[str], unix_time: float, name: str, number: int
) -> tuple[float, float, float, int] | None:
    """(Unix time, latitude, longitude, line) of a $GPGGA sentence, degrees; None without a
    fix in this epoch."""
    if len(fields) < 10:
        raise _gps_error(name, number, f"$GPGGA has {len(fields) - 1} fields, expected 14")
    if not fields[2] or not fields[4]:
        return None
    try:
        la = _nmea_degrees(fields[2], fields[3], "N", "S")
        lo = _nmea_degrees(fields[4], fields[5], "E", "W")
    except ValueError as error:
        raise _gps_error(name, number, f"bad $GPGGA position: {error}") from None
    if not (-90 <= la <= 90 and -180 <= lo <= 180):
        raise _gps_error(name, number, "latitude or longitude out of range")
    return unix_time, la, lo, number


def _gst_deviations(fields: list[str], name: str, number: int) -> tuple[float, float]:
    """The latitude and longitude standard deviations (m) of a $GPGST sentence."""
    if len(fields) < 9:
        raise _gps_error(name, number, f"$GPGST has {len(fields) - 1} fields, expected 8")
    try:
        lat_std, lon_std = _decimal(fields[6]), _decimal(fields[7])
    except ValueError:
        raise _gps_error(
            name, number, "$GPGST latitude/longitude deviation is not a number"
        ) from None
    if not (math.isfinite(lat_std) and math.isfinite(lon_std)) or lat_std < 0 or lon_std < 0:
        raise _gps_error(name, number, "$GPGST deviation is not a finite non-negative number")
    return lat_std, lon_std


def _fix_times(name: str, sentences: int, times: list[float], fix_lines: list[int]) -> np.ndarray:
    """The kept fixes' timestamps, once there is one and they increase."""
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
    return t


def _utm(lat: np.ndarray, lon: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    from pyproj import Transformer  # imported here: only GPS ground truth needs it

    zone = int((lon[0] + 180.0) // 6.0) % 60 + 1
    epsg = (32600 if lat[0] >= 0 else 32700) + zone
    transformer = Transformer.from_crs("EPSG:4326", f"EPSG:{epsg}", always_xy=True)
    east, north = transformer.transform(lon, lat)
    return np.asarray(east, dtype=np.float64), np.asarray(north, dtype=np.float64)
