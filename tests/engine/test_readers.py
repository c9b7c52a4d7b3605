"""The readers (scoring.engine.readers): real RAWSEEDS files, every refusal rule, detection.

Every refusal is checked for its exact 1-based line (counting every line of the file: comments,
blank lines and the header included) and for a substring of its reason.
"""

from __future__ import annotations

import dataclasses
import functools
import io
import math
import warnings
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from pyproj import Transformer

from scoring.engine import readers
from scoring.engine.data import Associations, Landmarks, RecLog, Relations, Segments, Trajectory
from scoring.engine.errors import FormatError
from scoring.engine.readers import Format

BICOCCA = "Bicocca_2009-02-25b"
BOVISA = "Bovisa_2008-10-04"
GROUNDTRUTH = f"{BICOCCA}/{BICOCCA}-GROUNDTRUTH.csv"
GT_EXTENDED = f"{BICOCCA}/{BICOCCA}-GT-extended.csv"
BICOCCA_RELATIONS = f"{BICOCCA}/{BICOCCA}.relations"
GRAPHSLAM = f"{BICOCCA}/GraphSLAM Laser.csv"
GPS = f"{BOVISA}/{BOVISA}-GPS.csv"
BOVISA_RELATIONS = f"{BOVISA}/{BOVISA}.relations"
EKF = f"{BOVISA}/EKF Monocular.csv"


# --------------------------------------------------------------------------------------------
# Helpers


def refused(
    reader: Callable[..., object], data: bytes | str, line: int, reason: str, name: str = "f.txt"
) -> FormatError:
    """Assert that `reader` refuses `data` at `line` with `reason` in its message."""
    if isinstance(data, str):
        data = data.encode("utf-8")
    with pytest.raises(FormatError) as info:
        reader(data, name=name)
    error = info.value
    assert (error.file, error.line) == (name, line), str(error)
    assert reason in error.reason, str(error)
    assert str(error) == f"{name}:{line}: {error.reason}"
    return error


def text(*lines: str) -> bytes:
    return ("\n".join(lines) + "\n").encode("utf-8")


def nmea_lat(degrees: float) -> tuple[str, str]:
    whole = int(abs(degrees))
    return f"{whole:02d}{(abs(degrees) - whole) * 60:011.8f}", "N" if degrees >= 0 else "S"


def nmea_lon(degrees: float) -> tuple[str, str]:
    whole = int(abs(degrees))
    return f"{whole:03d}{(abs(degrees) - whole) * 60:011.8f}", "E" if degrees >= 0 else "W"


def gga(t: float | str, lat: float = 45.5061741195, lon: float = 9.1667066) -> str:
    la, ns = nmea_lat(lat)
    lo, ew = nmea_lon(lon)
    stamp = t if isinstance(t, str) else f"{t:.6f}"
    return f"{stamp}, $GPGGA,135538.60,{la},{ns},{lo},{ew},2,6,2.3,138.505,M,48.022,M,0.6,0000*7"


def gst(t: float | str, lat_std: float | str = 0.05, lon_std: float | str = 0.1) -> str:
    stamp = t if isinstance(t, str) else f"{t:.6f}"
    return f"{stamp}, $GPGST,135538.60,5.390,3.831,1.181,277.7,{lat_std},{lon_std},3.930*5"


def arrays_of(result: object) -> dict[str, np.ndarray]:
    return {
        f.name: getattr(result, f.name)
        for f in dataclasses.fields(result)  # type: ignore[arg-type]
        if isinstance(getattr(result, f.name), np.ndarray)
    }


read_table3 = functools.partial(readers.read_table, ncols=3)

# Three valid lines of each table format (space separated), the reader and its column count.
TABLES: dict[str, tuple[Callable[..., object], int, list[str]]] = {
    "trajectory": (
        readers.read_trajectory,
        4,
        ["1.0 0.5 0.25 0.1", "2.0 0.75 0.5 0.2", "3.0 1.0 0.75 0.3"],
    ),
    "groundtruth": (
        readers.read_groundtruth,
        13,
        [f"{t} 0.5 0.25 0.1 0.01 0 0 0 0.04 0 0 0 0.09" for t in ("1.0", "2.0", "3.0")],
    ),
    "tum": (
        readers.read_tum,
        8,
        ["1.0 0.5 0.25 0 0 0 0 1", "2.0 0.75 0.5 0 0 0 0.6 0.8", "3.0 1.0 0.75 0 0 0 0.8 0.6"],
    ),
    "relations": (
        readers.read_relations,
        8,
        ["1.0 2.0 0.1 0.0 0 0 0 0.01", "2.0 3.0 0.1 0.0 0 0 0 0.02", "3.0 4.0 0.1 0 0 0 0 0.03"],
    ),
    "landmarks": (readers.read_landmarks, 3, ["1 0.5 0.25", "2 0.75 0.5", "3 1.0 0.75"]),
    "associations": (readers.read_associations, 2, ["1 10", "2 11", "3 12"]),
    "rec": (readers.read_rec, 2, ["0.5 0.125", "1.0 0.25", "1.5 0.375"]),
    "segments": (readers.read_segments, 4, ["0 0 1 0", "1 0 1 1", "1 1 0 1"]),
    "table": (read_table3, 3, ["1 2 3", "4 5 6", "7 8 9"]),
}
TABLE_KINDS = list(TABLES)
# Columns holding id tokens, where a word is an id, not a bad number.
ID_FIELDS = {"landmarks": {0}, "associations": {0, 1}}


def skip_id_field(kind: str, column: int) -> None:
    if column in ID_FIELDS.get(kind, ()):
        pytest.skip("an id is any token: this field takes a word")


GPS_LINES = [
    gga(1.0),
    gst(1.01),
    gga(1.2, 45.5062, 9.1668),
    gst(1.21),
    gga(1.4, 45.5063, 9.1669),
    gst(1.41),
]
# Every reader with a valid sample: the table formats and GPS.
SAMPLES: dict[str, tuple[Callable[..., object], list[str]]] = {
    kind: (reader, lines) for kind, (reader, _, lines) in TABLES.items()
}
SAMPLES["gps"] = (readers.read_gps, GPS_LINES)
ALL_KINDS = list(SAMPLES)

# Three lines of a comment and blanks before the data: data row i is on file line 4 + i.
PREFIX = ["# a comment, with a comma", "", "   \t"]


def replace_field(line: str, column: int, token: str) -> str:
    fields = line.split()
    fields[column] = token
    return " ".join(fields)


def values_of(result: object) -> list[np.ndarray]:
    if isinstance(result, readers.Table):
        return [result.values]
    return [array for _, array in sorted(arrays_of(result).items())]


def assert_same_content(a: object, b: object) -> None:
    for x, y in zip(values_of(a), values_of(b), strict=True):
        np.testing.assert_array_equal(x, y)


# --------------------------------------------------------------------------------------------
# 1. The real RAWSEEDS files


def test_real_groundtruth_has_5829_rows_and_xy_std_from_the_covariance_diagonal(rawseeds):
    path = rawseeds / GROUNDTRUTH
    gt = readers.read_groundtruth(path)
    raw = np.loadtxt(path, delimiter=",")
    assert raw.shape == (5829, 13)
    assert len(gt) == 5829 and gt.kind == "groundtruth" and gt.name == path.name
    np.testing.assert_array_equal(gt.t, raw[:, 0])
    np.testing.assert_array_equal(gt.xy, raw[:, 1:3])
    np.testing.assert_allclose(gt.theta, raw[:, 3], atol=1e-12)  # all within (-pi, pi]
    np.testing.assert_array_equal(gt.xy_std, np.sqrt(raw[:, [4, 8]]))
    assert gt.t[0] == 1235604664.443286  # Unix seconds, nothing subtracted


@pytest.mark.parametrize(
    ("relative", "rows", "first"),
    [
        (GT_EXTENDED, 6580, (1235603336.014442, -0.000581, -0.035454, 0.001580)),
        (GRAPHSLAM, 6580, (1235603336.014442, 0.0, 0.0, 0.0)),
        # CRLF line endings throughout.
        (EKF, 57733, (1223134363.30529, -0.034073, 0.000508, 0.0009025228)),
    ],
    ids=["GT-extended", "GraphSLAM Laser", "EKF Monocular"],
)
def test_real_trajectories_parse_with_their_row_counts(rawseeds, relative, rows, first):
    trajectory = readers.read_trajectory(rawseeds / relative)
    assert len(trajectory) == rows
    assert trajectory.xy.shape == (rows, 2) and trajectory.theta.shape == (rows,)
    assert (trajectory.t[0], *trajectory.xy[0], trajectory.theta[0]) == pytest.approx(
        first, abs=1e-12
    )
    assert np.all(np.diff(trajectory.t) > 0)
    assert trajectory.xy_std is None


@pytest.mark.parametrize(
    ("relative", "rows"),
    [(BICOCCA_RELATIONS, 9514), (BOVISA_RELATIONS, 13339)],
    ids=["Bicocca", "Bovisa"],
)
def test_real_relations_parse_with_their_row_counts(rawseeds, relative, rows):
    path = rawseeds / relative
    relations = readers.read_relations(path)
    raw = np.loadtxt(path)
    assert raw.shape == (rows, 8) and len(relations) == rows
    np.testing.assert_array_equal(relations.t1, raw[:, 0])
    np.testing.assert_array_equal(relations.t2, raw[:, 1])
    np.testing.assert_array_equal(relations.delta[:, :2], raw[:, 2:4])
    assert np.all((relations.delta[:, 2] > -np.pi) & (relations.delta[:, 2] <= np.pi))


def test_real_bovisa_relations_include_t2_before_t1(rawseeds):
    relations = readers.read_relations(rawseeds / BOVISA_RELATIONS)
    assert np.any(relations.t2 < relations.t1)
    assert relations.t2[-1] < relations.t1[-1]  # the last line goes back in time


def expected_gps_fixes(path: Path) -> tuple[int, list[float], list[tuple[str, str, str, str]]]:
    """Independently of the reader: count the GST lines passing the 0.2 m rule, and pair each
    with the preceding GGA line (its timestamp and NMEA position)."""
    passing = 0
    times: list[float] = []
    positions: list[tuple[str, str, str, str]] = []
    last_gga: list[str] | None = None
    for line in path.read_text().splitlines():
        fields = line.split(",")
        if fields[1].strip() == "$GPGGA":
            last_gga = fields
        elif fields[1].strip() == "$GPGST":
            if float(fields[7]) < 0.2 and float(fields[8]) < 0.2:
                passing += 1
                if last_gga is not None:
                    times.append(float(last_gga[0]))
                    positions.append((last_gga[3], last_gga[4], last_gga[5], last_gga[6]))
                    last_gga = None
    return passing, times, positions


def nmea_to_degrees(value: str, hemisphere: str) -> float:
    number = float(value)
    degrees = math.floor(number / 100)
    result = degrees + (number - 100 * degrees) / 60
    return -result if hemisphere in ("S", "W") else result


def test_real_gps_keeps_the_fixes_passing_the_0_2_m_rule_at_their_gga_timestamps(rawseeds):
    path = rawseeds / GPS
    passing, times, positions = expected_gps_fixes(path)
    assert passing == 6770  # checked by hand with awk
    gps = readers.read_gps(path)
    assert len(gps) == passing == len(times)
    assert gps.theta is None and not gps.has_orientation and gps.kind == "gps"
    np.testing.assert_array_equal(gps.t, times)
    assert tuple(gps.xy[0]) == (0.0, 0.0)
    # The same positions projected independently (Milan: UTM zone 32 north).
    lat = np.array([nmea_to_degrees(p[0], p[1]) for p in positions])
    lon = np.array([nmea_to_degrees(p[2], p[3]) for p in positions])
    east, north = Transformer.from_crs("EPSG:4326", "EPSG:32632", always_xy=True).transform(
        lon, lat
    )
    np.testing.assert_allclose(gps.xy[:, 0], east - east[0], atol=1e-6)
    np.testing.assert_allclose(gps.xy[:, 1], north - north[0], atol=1e-6)
    assert gps.xy_std.shape == (passing, 2)
    assert np.all(gps.xy_std < 0.2)
    # Rows map to the lines of the paired $GPGGA sentences.
    lines = path.read_text().splitlines()
    for row in (0, 1, passing - 1):
        line = lines[gps.origin.line_of(row) - 1]
        assert "$GPGGA" in line and float(line.split(",")[0]) == gps.t[row]


@pytest.mark.parametrize(
    ("relative", "fmt"),
    [
        (GROUNDTRUTH, Format.GROUNDTRUTH),
        (GT_EXTENDED, Format.TRAJECTORY),
        (BICOCCA_RELATIONS, Format.RELATIONS),
        (GRAPHSLAM, Format.TRAJECTORY),
        (GPS, Format.GPS),
        (BOVISA_RELATIONS, Format.RELATIONS),
        (EKF, Format.TRAJECTORY),
    ],
    ids=lambda value: value if isinstance(value, str) else str(value),
)
def test_detect_format_of_each_real_file(rawseeds, relative, fmt):
    path = rawseeds / relative
    assert readers.detect_format(path) is fmt
    assert readers.detect_format(path.read_bytes(), name="anything.txt") is fmt
    result = readers.read(path)
    assert len(result) > 0  # type: ignore[arg-type]


@pytest.mark.parametrize("relative", [GROUNDTRUTH, GT_EXTENDED, GPS])
def test_real_ground_truth_files_read_as_ground_truth(rawseeds, relative):
    assert isinstance(readers.read_ground_truth(rawseeds / relative), Trajectory)


@pytest.mark.parametrize("relative", [GRAPHSLAM, EKF])
def test_real_bs_trajectories_read_as_estimates(rawseeds, relative):
    assert readers.read_estimate(rawseeds / relative).theta is not None


# --------------------------------------------------------------------------------------------
# The known UTM answer


def test_gps_offset_of_a_second_fix_matches_pyproj_utm():
    lat1, lon1 = 45.5061741195, 9.1667066
    lat2, lon2 = 45.5072, 9.1689
    to_utm = Transformer.from_crs("EPSG:4326", "EPSG:32632", always_xy=True)
    e1, n1 = to_utm.transform(lon1, lat1)
    assert (e1, n1) == pytest.approx((513022.829, 5039195.946), abs=1e-3)
    e2, n2 = to_utm.transform(lon2, lat2)
    assert nmea_lat(lat1) == ("4530.37044717", "N")
    assert nmea_lon(lon1) == ("00910.00239600", "E")
    data = text(gga(10.0, lat1, lon1), gst(10.01), gga(10.2, lat2, lon2), gst(10.21))
    gps = readers.read_gps(data, name="x-GPS.csv")
    assert len(gps) == 2
    np.testing.assert_array_equal(gps.xy[0], [0.0, 0.0])
    np.testing.assert_allclose(gps.xy[1], [e2 - e1, n2 - n1], atol=1e-3)
    assert 150 < gps.xy[1][0] < 200 and 100 < gps.xy[1][1] < 150  # north-east, ~200 m


@pytest.mark.parametrize(
    ("lat1", "lon1", "lat2", "lon2", "epsg"),
    [
        (-33.45, -70.66, -33.4512, -70.6587, 32719),  # Santiago: south, west
        (40.7128, -74.0060, 40.7139, -74.0041, 32618),  # New York: north, west
        (-33.8688, 151.2093, -33.8671, 151.2110, 32756),  # Sydney: south, east
    ],
    ids=["south-west", "north-west", "south-east"],
)
def test_gps_hemispheres_and_zone_of_the_first_fix(lat1, lon1, lat2, lon2, epsg):
    to_utm = Transformer.from_crs("EPSG:4326", f"EPSG:{epsg}", always_xy=True)
    e1, n1 = to_utm.transform(lon1, lat1)
    e2, n2 = to_utm.transform(lon2, lat2)
    gps = readers.read_gps(text(gga(1.0, lat1, lon1), gst(1.1), gga(2.0, lat2, lon2), gst(2.1)))
    np.testing.assert_allclose(gps.xy[1], [e2 - e1, n2 - n1], atol=1e-3)


# --------------------------------------------------------------------------------------------
# GPS rules


def test_gps_keeps_fixes_strictly_below_0_2_m_paired_with_the_preceding_gga():
    data = text(
        gga(1.0),
        gst(1.01, 0.2, 0.1),  # latitude deviation not below 0.2: dropped
        gga(2.0),
        gst(2.01, 0.1, 0.2),  # longitude deviation not below 0.2: dropped
        gga(3.0),
        gst(3.01, 0.05, 0.15),  # kept, paired with the GGA at 3.0
        gst(3.02, 0.01, 0.01),  # no new GGA since the last kept fix: dropped
        "3.1, $GPRMC,135538.60,A,4530.37,N,00910.00,E,0.0,0.0,041008,,*00",  # ignored
        gga(4.0, 45.5062, 9.1668),
        gst(4.5, 0.199, 0.199),  # kept, at the GGA's time 4.0
    )
    gps = readers.read_gps(data, name="g.csv")
    np.testing.assert_array_equal(gps.t, [3.0, 4.0])
    # xy_std is (east, north) = (longitude deviation, latitude deviation)
    np.testing.assert_array_equal(gps.xy_std, [[0.15, 0.05], [0.199, 0.199]])
    assert [gps.origin.line_of(row) for row in range(2)] == [5, 9]
    assert gps.theta is None


def test_gps_gga_without_position_is_not_paired():
    empty = "2.0, $GPGGA,135538.60,,,,,0,0,,,M,,M,,*66"
    data = text(gga(1.0), gst(1.01), empty, gst(2.01), gga(3.0, 45.5062, 9.1668), gst(3.01))
    np.testing.assert_array_equal(readers.read_gps(data).t, [1.0, 3.0])


GPS_BAD = [
    ("not NMEA", "1.5, hello", "expected an NMEA sentence, found 'hello'"),
    ("no comma", "1.5 $GPGGA", "expected `unix_time, $GPxxx,...`"),
    ("timestamp word", gga("abc"), "timestamp is not a number: 'abc'"),
    ("timestamp empty", gga(""), "timestamp is not a number"),
    ("timestamp nan", gga("nan"), "timestamp is not a finite number"),
    ("timestamp inf", gga("inf"), "timestamp is not a finite number"),
    ("timestamp 1e999", gga("1e999"), "timestamp is not a finite number"),
    ("timestamp underscore", gga("1_5"), "timestamp is not a number"),
    ("timestamp hex", gga("0x10"), "timestamp is not a number"),
    ("gst lat word", gst(1.5, "abc", 0.1), "$GPGST latitude/longitude deviation is not a number"),
    ("gst lon word", gst(1.5, 0.1, "x"), "$GPGST latitude/longitude deviation is not a number"),
    ("gst empty", gst(1.5, "", 0.1), "deviation is not a number"),
    ("gst underscore", gst(1.5, "0_1", 0.1), "deviation is not a number"),
    ("gst nan", gst(1.5, "nan", 0.1), "deviation is not a finite non-negative number"),
    ("gst negative", gst(1.5, 0.1, -0.1), "deviation is not a finite non-negative number"),
    ("gst few fields", "1.5, $GPGST,135538.60,5.390,3.831", "$GPGST has 3 fields, expected 8"),
    ("gga few fields", "1.5, $GPGGA,135538.60,4530.37,N,00910.00,E", "$GPGGA has 5 fields"),
    ("gga bare", "1.5, $GPGGA", "$GPGGA has 0 fields"),
    ("gga hemisphere", gga(1.5).replace(",N,", ",X,"), "bad $GPGGA position"),
    ("gga minutes", gga(1.5).replace("4530.37", "4560.37"), "bad $GPGGA position"),
    ("gga lat word", gga(1.5).replace("4530.37044717", "north"), "bad $GPGGA position"),
    ("gga lat inf", gga(1.5).replace("4530.37044717", "inf"), "bad $GPGGA position"),
    ("gga lat 1e999", gga(1.5).replace("4530.37044717", "1e999"), "bad $GPGGA position"),
    ("gga lat nan", gga(1.5).replace("4530.37044717", "nan"), "bad $GPGGA position"),
    ("gga lat out", gga(1.5).replace("4530.37044717", "9130.0"), "out of range"),
]


@pytest.mark.parametrize(("bad", "reason"), [c[1:] for c in GPS_BAD], ids=[c[0] for c in GPS_BAD])
def test_gps_bad_line_is_refused_with_its_line(bad, reason):
    # Two good fixes, then the bad line on line 7 (after a comment and a blank line).
    data = text("# RTK-GPS", gga(1.0), gst(1.01), "", gga(1.2, 45.5062, 9.1668), gst(1.21), bad)
    refused(readers.read_gps, data, 7, reason)


@pytest.mark.parametrize(
    ("second", "reason"),
    [(1.0, "fix timestamp 1.000000 does not increase"), (0.5, "fix timestamp 0.500000")],
    ids=["duplicate", "decreasing"],
)
def test_gps_fix_timestamps_must_increase(second, reason):
    data = text(gga(1.0), gst(1.01), "", gga(second, 45.5062, 9.1668), gst(1.5))
    refused(readers.read_gps, data, 4, reason)  # the line of the second fix's GGA


def test_gps_without_any_fix_passing_the_rule_is_refused():
    data = text(gga(1.0), gst(1.01, 0.3, 0.1), gga(2.0), gst(2.01, 0.1, 0.25))
    refused(readers.read_gps, data, 1, "no fix with $GPGST latitude and longitude deviations")


def test_gps_with_only_unknown_sentences_is_refused():
    refused(readers.read_gps, text("1.0, $GPRMC,1,2,3"), 1, "no $GPGGA or $GPGST sentence")


# --------------------------------------------------------------------------------------------
# 2. Shared grammar: every table reader


@pytest.mark.parametrize("kind", TABLE_KINDS)
def test_valid_sample_reads(kind):
    reader, _, lines = TABLES[kind]
    result = reader(text(*lines), name="ok.txt")
    rows = result.values if isinstance(result, readers.Table) else result
    assert len(rows) == 3  # type: ignore[arg-type]


BAD_TOKENS = [
    ("abc", "field 2 is not a number: 'abc'"),
    ("1.2.3", "field 2 is not a number: '1.2.3'"),
    ("0x10", "field 2 is not a number: '0x10'"),
    ("1_0", "field 2 is not a number: '1_0'"),
    ("1d5", "field 2 is not a number: '1d5'"),
    ("\u0663", "field 2 is not a number"),  # an Arabic-Indic digit: not a decimal float
    ("\uff13", "field 2 is not a number"),  # a full-width digit
    ("nan", "field 2 is not a finite number"),
    ("NaN", "field 2 is not a finite number"),
    ("-nan", "field 2 is not a finite number"),
    ("inf", "field 2 is not a finite number"),
    ("-inf", "field 2 is not a finite number"),
    ("Infinity", "field 2 is not a finite number"),
    ("1e999", "field 2 is not a finite number"),
    ("-1e999", "field 2 is not a finite number"),
]


@pytest.mark.parametrize("row", [0, 2], ids=["first-row", "third-row"])
@pytest.mark.parametrize(("token", "reason"), BAD_TOKENS, ids=[t[0] for t in BAD_TOKENS])
@pytest.mark.parametrize("kind", TABLE_KINDS)
def test_bad_field_is_refused_at_its_line(kind, token, reason, row):
    reader, _, lines = TABLES[kind]
    lines = list(lines)
    lines[row] = replace_field(lines[row], 1, token)
    if kind == "associations":  # field 2 is rec_id: an id is any token, these included
        assert reader(text(*PREFIX, *lines)).rec_ids[row] == token
        return
    refused(reader, text(*PREFIX, *lines), 4 + row, reason)


@pytest.mark.parametrize("delta", [1, -1], ids=["one-more", "one-fewer"])
@pytest.mark.parametrize("kind", TABLE_KINDS)
def test_wrong_column_count_is_refused_at_the_first_data_line(kind, delta):
    reader, ncols, lines = TABLES[kind]
    if delta > 0:
        lines = [f"{line} 7" for line in lines]
    else:
        lines = [line.rsplit(" ", 1)[0] for line in lines]
    refused(reader, text(*PREFIX, *lines), 4, f"found {ncols + delta}")


@pytest.mark.parametrize("delta", [1, -1], ids=["one-more", "one-fewer"])
@pytest.mark.parametrize("kind", TABLE_KINDS)
def test_line_whose_column_count_changes_is_refused(kind, delta):
    reader, ncols, lines = TABLES[kind]
    lines = list(lines)
    lines[2] = f"{lines[2]} 7" if delta > 0 else lines[2].rsplit(" ", 1)[0]
    error = refused(reader, text(*PREFIX, *lines), 6, f"found {ncols + delta}")
    assert "columns" in error.reason


def test_segments_changing_from_2d_to_3d_is_refused():
    data = text("0 0 1 0", "1 0 1 1", "0 0 0 1 1 1")
    refused(readers.read_segments, data, 3, "expected 4 columns like the lines before, found 6")


TIMED = ["trajectory", "groundtruth", "tum", "rec"]


@pytest.mark.parametrize(
    ("new_time", "reason"),
    [
        ("2.0", "duplicate timestamp 2.000000"),
        ("1.5", "timestamp 1.500000 does not increase after 2.000000"),
        ("-7", "does not increase"),
    ],
    ids=["duplicate", "decreasing", "far-back"],
)
@pytest.mark.parametrize("kind", TIMED)
def test_timestamps_must_strictly_increase(kind, new_time, reason):
    reader, _, lines = TABLES[kind]
    lines = list(lines)
    if kind == "rec":  # REC times are 0.5, 1.0, 1.5: scale the test's times by two
        new_time = {"2.0": "1.0", "1.5": "0.75", "-7": "0.25"}[new_time]
        reason = reason.replace("2.000000", "1.000000").replace("1.500000", "0.750000")
    lines[2] = replace_field(lines[2], 0, new_time)
    refused(reader, text(*PREFIX, *lines), 6, reason)


@pytest.mark.parametrize(
    ("reader", "lines", "line", "reason"),
    [
        (readers.read_landmarks, ["1 0 0", "2 0 0", "1 1 1"], 3, "duplicate id 1 (first on line 1"),
        (readers.read_landmarks, ["5 0 0", "7 0 0", "5.0 1 1", "7 2 2"], 3, "duplicate id 5"),
        (readers.read_associations, ["1 10", "2 11", "1 12"], 3, "duplicate gt_id 1"),
        (readers.read_associations, ["1 10", "2 11", "3 10"], 3, "duplicate rec_id 10"),
        (readers.read_associations, ["1 10", "2 11", "3 11"], 3, "(first on line 2)"),
    ],
    ids=["landmark", "landmark-as-float", "gt_id", "rec_id", "rec_id-first-line"],
)
def test_duplicate_ids_are_refused(reader, lines, line, reason):
    refused(reader, text(*lines), line, reason)


def test_read_features_and_read_corners_are_read_landmarks():
    assert readers.read_features is readers.read_landmarks
    assert readers.read_corners is readers.read_landmarks


def test_ids_are_tokens_kept_as_written():
    landmarks = readers.read_landmarks(text("c12 0 0", "L3 0 1", "door_2 1 1", "2.5 2 2", "é 3 3"))
    assert landmarks.ids.tolist() == ["c12", "L3", "door_2", "2.5", "é"]
    associations = readers.read_associations(text("c12 r39", "L3 1e17", "door_2 x"))
    assert associations.gt_ids.tolist() == ["c12", "L3", "door_2"]
    assert associations.rec_ids.tolist() == ["r39", "100000000000000000", "x"]


def test_integer_valued_numbers_are_one_id():
    landmarks = readers.read_landmarks(text("1.0 0 0", "2e0 0 0", "-3 1 1", "007 2 2", "+8 3 3"))
    assert landmarks.ids.tolist() == ["1", "2", "-3", "7", "8"]
    refused(readers.read_landmarks, text("7 0 0", "c 1 1", "7.0 2 2"), 3, "duplicate id 7")
    refused(readers.read_associations, text("1 a", "2 b", "01 c"), 3, "duplicate gt_id 1")


def test_ids_are_case_sensitive_text():
    assert readers.read_landmarks(text("c12 0 0", "C12 1 1")).ids.tolist() == ["c12", "C12"]
    refused(readers.read_landmarks, text("c12 0 0", "c12 1 1"), 2, "duplicate id c12")


@pytest.mark.parametrize("reader", [readers.read_landmarks, readers.read_associations])
@pytest.mark.parametrize("control", ["\x01", "\x08", "\x1b", "\x7f", "\x9f"])
def test_an_id_with_a_control_character_is_refused(reader, control):
    line = f"c{control}1 0 0" if reader is readers.read_landmarks else f"c{control}1 r1"
    refused(reader, text("# ids", line), 2, "control character U+")


def test_associations_header_words_and_id_tokens():
    assert readers.read_associations(text("gt_id rec_id", "c1 r1")).gt_ids.tolist() == ["c1"]
    assert readers.read_associations(text("Corner Feature", "c1 r1")).gt_ids.tolist() == ["c1"]
    # A first line of two tokens over lines of two tokens is data, not a header.
    assert readers.read_associations(text("c1 r1", "c2 r2")).gt_ids.tolist() == ["c1", "c2"]


# Empty and near-empty files, for every reader: (data, line, reason for tables, reason for gps)
NEAR_EMPTY = [
    ("empty", b"", 1, "the file is empty", "the file is empty"),
    ("whitespace", b"  \n\t\n \r\n\n", 1, "the file is empty", "the file is empty"),
    ("comments", b"# a\n\n# b, c\n", 1, "no data lines", "no $GPGGA or $GPGST sentence"),
    ("header", b"# names\nt, x, y, theta\n\n# end\n", 2, "only a header line", "timestamp"),
]


@pytest.mark.parametrize(
    ("data", "line", "reason", "gps_reason"),
    [c[1:] for c in NEAR_EMPTY],
    ids=[c[0] for c in NEAR_EMPTY],
)
@pytest.mark.parametrize("kind", ALL_KINDS)
def test_empty_files_are_refused(kind, data, line, reason, gps_reason):
    reader = SAMPLES[kind][0]
    refused(reader, data, line, gps_reason if kind == "gps" else reason)


@pytest.mark.parametrize(
    ("data", "reason"),
    [
        (b"", "the file is empty"),
        (b" \n\n", "the file is empty"),
        (b"# only\n# comments\n", "no numeric data line"),
        (b"t x y theta\n", "only a header line, no data"),
    ],
    ids=["empty", "whitespace", "comments", "header"],
)
def test_detect_format_refuses_empty_files(data, reason):
    refused(readers.detect_format, data, 1, reason)


@pytest.mark.parametrize(
    "header",
    ["t x y theta", "timestamp, x, y, theta,", "a"],
    ids=["spaces", "commas", "one-name"],
)
@pytest.mark.parametrize("kind", TABLE_KINDS)
def test_header_line_then_data_is_accepted(kind, header):
    reader, _, lines = TABLES[kind]
    plain = reader(text(*lines))
    with_header = reader(text("# produced by hand", "", header, *lines))
    assert_same_content(plain, with_header)


@pytest.mark.parametrize("kind", TABLE_KINDS)
def test_line_numbers_after_a_header_count_the_header(kind):
    skip_id_field(kind, 1)
    reader, _, lines = TABLES[kind]
    lines = list(lines)
    lines[2] = replace_field(lines[2], 1, "oops")
    refused(reader, text("# c", "names of columns", "", *lines), 6, "field 2 is not a number")


@pytest.mark.parametrize("kind", TABLE_KINDS)
def test_a_second_header_line_is_refused(kind):
    skip_id_field(kind, 0)
    reader, _, lines = TABLES[kind]
    refused(reader, text("names", "more names", *lines), 2, "field 1 is not a number: 'more'")


@pytest.mark.parametrize("kind", TABLE_KINDS)
def test_a_first_line_mixing_names_and_numbers_is_a_bad_data_line(kind):
    skip_id_field(kind, 0)
    reader, _, lines = TABLES[kind]
    lines = list(lines)
    lines[0] = replace_field(lines[0], 0, "t")
    refused(reader, text("", *lines), 2, "field 1 is not a number: 't'")


@pytest.mark.parametrize("kind", TABLE_KINDS)
def test_comments_and_blank_lines_count_in_line_numbers(kind):
    skip_id_field(kind, 1)
    reader, _, lines = TABLES[kind]
    bad = replace_field(lines[2], 1, "x")
    data = text(
        "# first",
        lines[0] + "  # a trailing comment, with, commas",
        "",
        "   # indented comment",
        "\t",
        lines[1],
        "#",
        bad,
    )
    refused(reader, data, 8, "field 2 is not a number: 'x'")


@pytest.mark.parametrize("kind", TABLE_KINDS)
def test_comments_and_blank_lines_count_in_line_numbers_of_later_checks(kind):
    # Errors found after parsing (here: a wrong column count everywhere) name the right line.
    reader, _, lines = TABLES[kind]
    data = text("# c", "", *(f"{line} 1" for line in lines))
    refused(reader, data, 3, "found")


@pytest.mark.parametrize(
    "separate",
    [
        lambda fields: ",".join(fields) + ",",
        lambda fields: ",   ".join(fields) + " ,  ",
        lambda fields: "   ".join(fields) + "   ",
        lambda fields: "\t".join(fields),
        lambda fields: " ,\t".join(fields) + "\t,",
        lambda fields: "  " + ", ".join(fields),
    ],
    ids=["trailing-comma", "comma-spaces", "runs-of-spaces", "tabs", "mixed", "indented"],
)
@pytest.mark.parametrize("kind", TABLE_KINDS)
def test_separators_trailing_comma_and_runs_of_spaces_are_accepted(kind, separate):
    reader, _, lines = TABLES[kind]
    plain = reader(text(*lines))
    separated = reader(text(*(separate(line.split()) for line in lines)))
    assert_same_content(plain, separated)


@pytest.mark.parametrize(
    "join",
    [
        lambda fields: ",".join(fields[:1]) + ",," + ",".join(fields[1:]),
        lambda fields: fields[0] + ", ,\t" + ",".join(fields[1:]),
        lambda fields: ",".join(fields) + ",,",
        lambda fields: "," + ",".join(fields),
        lambda fields: " , " + ",".join(fields),
        lambda fields: "\u00a0," + ",".join(fields),
        lambda fields: fields[0] + ",\u00a0," + ",".join(fields[1:]),
    ],
    ids=["two-commas", "blanks", "two-trailing", "leading", "blank-lead", "nbsp-lead", "nbsp"],
)
@pytest.mark.parametrize("kind", TABLE_KINDS)
def test_empty_field_between_commas_is_refused(kind, join):
    reader, _, lines = TABLES[kind]
    lines = [",".join(line.split()) for line in lines]
    lines[2] = join(lines[2].split(","))
    refused(reader, text(*PREFIX, *lines), 6, "empty field")


@pytest.mark.parametrize("kind", TABLE_KINDS)
def test_a_line_of_only_a_comma_is_refused_and_does_not_shift_line_numbers(kind):
    reader, _, lines = TABLES[kind]
    refused(reader, text(lines[0], ",", *lines[1:]), 2, "empty field")


# --------------------------------------------------------------------------------------------
# Encodings and line endings, for every reader


@pytest.mark.parametrize(
    "encoding", ["utf-16", "utf-16-le", "utf-16-be", "utf-32"], ids=lambda e: e
)
@pytest.mark.parametrize("kind", [*ALL_KINDS, "detect"])
def test_utf16_and_utf32_are_refused(kind, encoding):
    reader, lines = SAMPLES.get(kind, (readers.detect_format, TABLES["trajectory"][2]))
    data = ("\n".join(lines) + "\n").encode(encoding)
    refused(reader, data, 1, "not a plain text file (UTF-16 or binary content)")


@pytest.mark.parametrize("kind", [*ALL_KINDS, "detect"])
def test_binary_content_is_refused_at_its_line(kind):
    reader, lines = SAMPLES.get(kind, (readers.detect_format, TABLES["trajectory"][2]))
    data = text(*lines[:2]) + b"\x89PNG\x00\x01\x02\xff\n"
    refused(reader, data, 3, "not a plain text file")


@pytest.mark.parametrize("bad", [b"\xff", b"\xc3\x28", b"\xe9t\xe9", b"\xed\xa0\x80"])
@pytest.mark.parametrize("kind", [*ALL_KINDS, "detect"])
def test_invalid_utf8_is_refused_with_its_line(kind, bad):
    reader, lines = SAMPLES.get(kind, (readers.detect_format, TABLES["trajectory"][2]))
    data = text("# comment", *lines[:2], "") + b"# caf" + bad + b"\n" + text(*lines[2:])
    error = refused(reader, data, 5, "not UTF-8 text")
    assert f"0x{bad[0]:02x}" in error.reason


@pytest.mark.parametrize("kind", ALL_KINDS)
def test_utf8_bom_is_accepted_and_ignored_as_excel_writes_it(kind):
    reader, lines = SAMPLES[kind]
    assert_same_content(reader(text(*lines)), reader(b"\xef\xbb\xbf" + text(*lines)))


@pytest.mark.parametrize("kind", TABLE_KINDS)
def test_utf8_bom_before_a_header_is_accepted(kind):
    reader, _, lines = TABLES[kind]
    assert_same_content(reader(text(*lines)), reader(b"\xef\xbb\xbf" + text("names", *lines)))


@pytest.mark.parametrize("kind", ALL_KINDS)
def test_crlf_line_endings_are_accepted_as_windows_files(kind):
    reader, lines = SAMPLES[kind]
    crlf = text(*lines).replace(b"\n", b"\r\n")
    assert_same_content(reader(text(*lines)), reader(crlf))


@pytest.mark.parametrize("kind", ALL_KINDS)
def test_crlf_line_numbers_are_unchanged(kind):
    skip_id_field(kind, 1)
    reader, lines = SAMPLES[kind]
    lines = [*lines, "1 2 bad"] if kind == "gps" else [*lines[:2], replace_field(lines[2], 1, "x")]
    data = text("# windows", "", *lines).replace(b"\n", b"\r\n")
    refused(reader, data, len(lines) + 2, "")


@pytest.mark.parametrize("where", [1, 3], ids=["first-line", "third-line"])
@pytest.mark.parametrize("kind", [*ALL_KINDS, "detect"])
def test_lone_cr_is_refused_as_old_mac_line_endings(kind, where):
    reader, lines = SAMPLES.get(kind, (readers.detect_format, TABLES["trajectory"][2]))
    lines = list(lines)
    if where == 1:
        data = "\r".join(lines).encode() + b"\r"
    else:
        data = text(lines[0], "", lines[1] + "\r" + lines[2])
    refused(reader, data, where, "carriage return inside a line")


# --------------------------------------------------------------------------------------------
# Format-specific rules


@pytest.mark.parametrize(("column", "axis"), [(4, "x"), (8, "y"), (12, "theta")])
def test_groundtruth_negative_variance_is_refused(column, axis):
    lines = list(TABLES["groundtruth"][2])
    fields = lines[1].split()
    fields[column] = "-0.000001"
    lines[1] = " ".join(fields)
    refused(readers.read_groundtruth, text(*PREFIX, *lines), 5, f"negative variance of {axis}")


def test_groundtruth_negative_off_diagonal_and_minus_zero_are_accepted():
    line = "1.0 0.5 0.25 0.1 0.01 -0.002 0 -0.002 0.04 -0.0 0 -0.0 -0.0"
    gt = readers.read_groundtruth(text(line))
    np.testing.assert_array_equal(gt.xy_std, [[0.1, 0.2]])


def test_groundtruth_xy_std_is_the_square_root_of_the_diagonal():
    gt = readers.read_groundtruth(text(*TABLES["groundtruth"][2]))
    np.testing.assert_allclose(gt.xy_std, [[0.1, 0.2]] * 3, rtol=1e-15)
    assert gt.kind == "groundtruth"


@pytest.mark.parametrize(
    "quaternion", ["0 0 0 2", "0 0 0 0", "0.5 0.5 0.5 0.6", "0 0 0 0.998", "0 0 0 -1.002"]
)
def test_tum_non_unit_quaternion_is_refused(quaternion):
    lines = list(TABLES["tum"][2])
    lines[1] = "2.0 0.75 0.5 0.0 " + quaternion
    refused(readers.read_tum, text(*PREFIX, *lines), 5, "quaternion is not unit")


@pytest.mark.parametrize("yaw", [0.0, 0.3, -1.2, 2.5, np.pi, -np.pi, 3 * np.pi / 2])
def test_tum_yaw_comes_from_the_quaternion_wrapped(yaw):
    qz, qw = math.sin(yaw / 2), math.cos(yaw / 2)
    tum = readers.read_tum(text(f"1.0 0 0 0 0 0 {qz!r} {qw!r}", "2.0 0 0 0 0 0 0 1.0009"))
    expected = math.atan2(math.sin(yaw), math.cos(yaw))
    if expected == -math.pi:
        expected = math.pi
    assert -np.pi < tum.theta[0] <= np.pi
    assert math.cos(tum.theta[0] - expected) == pytest.approx(1.0, abs=1e-12)
    assert tum.theta[1] == 0.0
    assert tum.kind == "tum"


@pytest.mark.parametrize(("column", "what"), [(4, "z"), (5, "roll"), (6, "pitch")])
def test_relations_out_of_plane_are_refused(column, what):
    lines = list(TABLES["relations"][2])
    fields = lines[2].split()
    fields[column] = "0.001"
    lines[2] = " ".join(fields)
    refused(readers.read_relations, text(*PREFIX, *lines), 6, f"{what} is 0.001")


def test_relations_t1_equal_t2_is_refused():
    lines = list(TABLES["relations"][2])
    lines[1] = "2.0 2.0 0.1 0 0 0 0 0"
    refused(readers.read_relations, text(*PREFIX, *lines), 5, "t1 equals t2")


def test_relations_t2_before_t1_and_minus_zero_are_accepted():
    relations = readers.read_relations(text("5.0 1.0 -1 0.5 -0.0 0 -0.0 0.2", "1 2 1 0 0 0 0 0"))
    np.testing.assert_array_equal(relations.t1, [5.0, 1.0])
    np.testing.assert_array_equal(relations.t2, [1.0, 2.0])
    np.testing.assert_allclose(relations.delta[0], [-1.0, 0.5, 0.2], rtol=0, atol=1e-15)


@pytest.mark.parametrize(
    ("yaw", "wrapped"), [(4.0, 4.0 - 2 * np.pi), (-4.0, 2 * np.pi - 4.0), (7.0, 7.0 - 2 * np.pi)]
)
def test_relations_yaw_is_wrapped(yaw, wrapped):
    relations = readers.read_relations(text(f"1 2 0.5 0 0 0 0 {yaw}"))
    assert relations.delta[0, 2] == pytest.approx(wrapped, abs=1e-12)


@pytest.mark.parametrize(
    ("lines", "line", "reason"),
    [
        (["0.5 0.1", "1.0 -0.2"], 2, "running time is negative"),
        (["-0.5 0.1", "1.0 0.2"], 1, "timestamp is negative"),
        (["0.5 0.1", "1.0 0.2", "1.5 -0.0001"], 3, "running time is negative"),
        (["0.5 0.3", "1.0 0.2"], 2, "running time 0.200000 decreases after 0.300000"),
        (["1223134360.1 0.5", "1223134361.1 0.7"], 1, "not Unix time"),
        (["1000000.5 0.5", "1000001 0.7"], 1, "count seconds from the dataset's start"),
    ],
    ids=["negative-running", "negative-time", "negative-late", "decreasing", "unix", "over-1e6"],
)
def test_rec_rules(lines, line, reason):
    refused(readers.read_rec, text(*lines), line, reason)


def test_rec_equal_running_time_is_accepted():
    rec = readers.read_rec(text("0 0", "0.5 0.25", "1.0 0.25", "999999 0.25"))
    assert isinstance(rec, RecLog)
    np.testing.assert_array_equal(rec.running_time, [0.0, 0.25, 0.25, 0.25])
    np.testing.assert_array_equal(rec.t, [0.0, 0.5, 1.0, 999999.0])


@pytest.mark.parametrize(
    "bad",
    ["2 2 2 2", "2 2 -0.0 2 2 0.0", "1 1 0 1 1 5", "0 0 0 -0 0 0"],
    ids=["2d", "3d-minus-zero", "3d-vertical", "3d-point"],
)
def test_segments_of_zero_floor_length_are_refused(bad):
    lines = list(TABLES["segments"][2]) if len(bad.split()) == 4 else ["0 0 0 1 0 0", "1 0 0 1 1 0"]
    refused(readers.read_segments, text(*PREFIX, *lines, bad), 4 + len(lines), "zero length")


def test_3d_segments_are_projected_on_the_floor():
    segments = readers.read_segments(text("0 0 0 1 0 3", "1 0 2 1 1 2"))
    np.testing.assert_array_equal(segments.ends, [[[0, 0], [1, 0]], [[1, 0], [1, 1]]])


# --------------------------------------------------------------------------------------------
# 3. Inputs unchanged, outputs read-only, angles wrapped


READ_ONLY_CASES = {
    **{kind: (reader, text(*lines)) for kind, (reader, lines) in SAMPLES.items()},
    "read": (readers.read, text(*TABLES["tum"][2])),
    "ground_truth": (readers.read_ground_truth, text(*TABLES["groundtruth"][2])),
    "estimate": (readers.read_estimate, text(*TABLES["trajectory"][2])),
    "3d-segments": (readers.read_segments, text("0 0 0 1 0 3", "1 0 2 1 1 2")),
}


@pytest.mark.parametrize("kind", list(READ_ONLY_CASES))
def test_readers_return_read_only_arrays(kind):
    reader, data = READ_ONLY_CASES[kind]
    result = reader(data)
    arrays = {"values": result.values} if isinstance(result, readers.Table) else arrays_of(result)
    assert arrays
    for field, array in arrays.items():
        assert array.flags.writeable is False, field
        with pytest.raises(ValueError, match="read-only"):
            array[...] = 0


@pytest.mark.parametrize("kind", list(READ_ONLY_CASES))
def test_readers_do_not_change_their_input_file(kind, tmp_path):
    reader, data = READ_ONLY_CASES[kind]
    path = tmp_path / "input.txt"
    path.write_bytes(data)
    path.chmod(0o444)
    before = path.stat()
    from_path = reader(path)
    from_str = reader(str(path))
    assert path.read_bytes() == data
    assert path.stat().st_mtime_ns == before.st_mtime_ns
    assert_same_content(from_path, from_str)
    assert_same_content(from_path, reader(data))
    if not isinstance(from_path, readers.Table):
        assert from_path.name == "input.txt"  # type: ignore[attr-defined]


def test_readers_accept_bytes_and_binary_streams_alike():
    data = text("1 0 0 0", "2 0 0 1")
    from_bytes = readers.read_trajectory(data)
    from_stream = readers.read_trajectory(io.BytesIO(data))
    assert_same_content(from_bytes, from_stream)
    assert from_bytes.name == "<memory>"
    assert readers.read_trajectory(data, name="given.csv").name == "given.csv"


@pytest.mark.parametrize(
    ("theta", "expected"),
    [
        (repr(3 * np.pi / 2), -np.pi / 2),
        (repr(np.pi), np.pi),
        (repr(-np.pi), np.pi),
        ("-4.71238898038469", np.pi / 2),
        ("6.283185307179586", 0.0),
        ("-0.5", -0.5),
        ("100", 100 - 32 * np.pi),
    ],
    ids=["3pi/2", "pi", "-pi", "-3pi/2", "2pi", "small", "100"],
)
@pytest.mark.parametrize("kind", ["trajectory", "groundtruth"])
def test_theta_is_wrapped_to_half_open_interval(kind, theta, expected):
    line = f"1.0 0 0 {theta}" + (" 1 0 0 0 1 0 0 0 1" if kind == "groundtruth" else "")
    result = TABLES[kind][0](text(line))
    assert -np.pi < result.theta[0] <= np.pi  # type: ignore[attr-defined]
    assert result.theta[0] == pytest.approx(expected, abs=1e-12)  # type: ignore[attr-defined]


def test_pi_stays_pi_and_minus_pi_becomes_pi_exactly():
    trajectory = readers.read_trajectory(text(f"1 0 0 {np.pi!r}", f"2 0 0 {-np.pi!r}"))
    assert trajectory.theta.tolist() == [np.pi, np.pi]


def test_extreme_finite_values_do_not_warn():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        trajectory = readers.read_trajectory(text("-1e308 0 0 0", "1e308 1e308 -1e308 1e308"))
        assert len(trajectory) == 2
        refused(readers.read_trajectory, text("1e308 0 0 0", "-1e308 0 0 0"), 2, "not increase")
        refused(readers.read_tum, text("1 0 0 0 1e200 0 0 1"), 1, "quaternion is not unit")
        assert readers.detect_format(text("-1e308 0.5", "1e308 0.75")) is Format.REC
        assert readers.detect_format(text("1 0 0 0 1e200 0 0 1")) is Format.RELATIONS
        segments = readers.read_segments(text("-1e308 0 1e308 0"))
        assert len(segments) == 1


# --------------------------------------------------------------------------------------------
# 4. Detection by content


DETECTED = {
    "trajectory": Format.TRAJECTORY,
    "groundtruth": Format.GROUNDTRUTH,
    "tum": Format.TUM,
    "relations": Format.RELATIONS,
    "landmarks": Format.LANDMARKS,
    "associations": Format.ASSOCIATIONS,
    "rec": Format.REC,
    "gps": Format.GPS,
}
READ_TYPES = {
    Format.TRAJECTORY: Trajectory,
    Format.GROUNDTRUTH: Trajectory,
    Format.TUM: Trajectory,
    Format.GPS: Trajectory,
    Format.RELATIONS: Relations,
    Format.LANDMARKS: Landmarks,
    Format.ASSOCIATIONS: Associations,
    Format.REC: RecLog,
    Format.SEGMENTS: Segments,
}


@pytest.mark.parametrize(
    "name", ["x.tum", "gt.relations", "a-GPS.csv", "b-GROUNDTRUTH.csv", "c.rec", "noext"]
)
@pytest.mark.parametrize("kind", list(DETECTED))
def test_detect_format_by_content_not_by_name(kind, name, tmp_path):
    data = text("# a header comment", *SAMPLES[kind][1])
    assert readers.detect_format(data, name=name) is DETECTED[kind]
    path = tmp_path / name
    path.write_bytes(data)
    assert readers.detect_format(path) is DETECTED[kind]
    result = readers.read(data, name=name)
    assert isinstance(result, READ_TYPES[DETECTED[kind]])
    if DETECTED[kind] is Format.GROUNDTRUTH:
        assert result.kind == "groundtruth"  # type: ignore[attr-defined]


@pytest.mark.parametrize("kind", list(DETECTED))
def test_detect_format_with_header_bom_and_crlf(kind):
    header = "" if kind == "gps" else "names of the columns\n"
    data = b"\xef\xbb\xbf" + (header + "\n".join(SAMPLES[kind][1]) + "\n").encode()
    assert readers.detect_format(data.replace(b"\n", b"\r\n")) is DETECTED[kind]


def test_tum_and_relations_are_told_apart_by_unit_quaternions():
    tum = text("1 2 0.5 0 0 0 0 1", "2 3 0.5 0 0.6 0 0 0.8")
    relations = text("1 2 0.5 0 0 0 0 0.3", "2 3 0.5 0 0 0 0 -0.2")
    assert readers.detect_format(tum, name="a.relations") is Format.TUM
    assert readers.detect_format(relations, name="a.tum") is Format.RELATIONS
    assert isinstance(readers.read(relations, name="a.tum"), Relations)
    assert readers.read(tum, name="a.relations").kind == "tum"  # type: ignore[attr-defined]


def test_rec_and_associations_are_told_apart_by_non_integers():
    assert readers.detect_format(text("0.5 0.1", "1.0 0.1", "1.5 0.2")) is Format.REC
    assert readers.detect_format(text("1 10", "2 11")) is Format.ASSOCIATIONS
    assert readers.detect_format(text("2 0.5", "1 0.7")) is Format.ASSOCIATIONS  # not increasing


def test_explicit_format_overrides_detection():
    data = text("1 0", "2 1")
    assert isinstance(readers.read(data), Associations)
    assert isinstance(readers.read(data, Format.REC), RecLog)
    assert isinstance(readers.read(text("0 0 1 0"), Format.SEGMENTS), Segments)


@pytest.mark.parametrize("ncols", [1, 5, 6, 7, 9, 12, 14])
def test_detect_format_refuses_unknown_column_counts(ncols):
    data = text(" ".join(["1"] * ncols), " ".join(["2"] * ncols))
    refused(readers.detect_format, data, 1, f"cannot tell the format from {ncols} columns")


def test_read_ground_truth_refuses_a_relations_file_clearly():
    data = text(*TABLES["relations"][2])
    error = refused(readers.read_ground_truth, data, 1, "quaternion is not unit")
    assert "a relations file (t1, t2, x, y, z, roll, pitch, yaw) is not a poseGT" in error.reason
    error = refused(readers.read_ground_truth, text("1 10", "2 11"), 1, "expected 4 columns")
    assert "(timestamp, x, y, theta)" in error.reason
    assert "13 (RAWSEEDS GROUNDTRUTH" in error.reason and "RAWSEEDS GPS" in error.reason
    assert error.reason.endswith("found 2")
    with pytest.raises(FormatError, match="a poseGT is not read as relations"):
        readers.read_ground_truth(text(*TABLES["tum"][2]), Format.RELATIONS)


@pytest.mark.parametrize("kind", ["trajectory", "groundtruth", "tum", "gps"])
def test_read_ground_truth_accepts_its_formats(kind):
    reader, lines = SAMPLES[kind]
    assert_same_content(readers.read_ground_truth(text(*lines)), reader(text(*lines)))


def test_read_estimate_refuses_gps():
    error = refused(readers.read_estimate, text(*GPS_LINES), 1, "GPS lines are ground truth")
    assert "expected 4 columns (timestamp, x, y, theta)" in error.reason


@pytest.mark.parametrize(
    ("kind", "found"), [("groundtruth", 13), ("landmarks", 3), ("rec", 2), ("segments", 4)]
)
def test_read_estimate_refuses_other_formats_in_a_trajectory_s_terms(kind, found):
    if found == 4:
        return  # 4 columns are a trajectory's count: read as one (segments have no timestamp)
    error = refused(readers.read_estimate, text(*SAMPLES[kind][1]), 1, "expected 4 columns")
    assert error.reason == (
        "expected 4 columns (timestamp, x, y, theta) or 8 (TUM: timestamp, x, y, z, qx, qy, "
        f"qz, qw), found {found}"
    )


def test_read_estimate_names_a_non_unit_quaternion_and_the_relations_it_may_be():
    error = refused(readers.read_estimate, text(*SAMPLES["relations"][1]), 1, "is not unit")
    assert "a relations file (t1, t2, x, y, z, roll, pitch, yaw) is not a trajectory" in (
        error.reason
    )


def test_a_trajectory_missing_theta_says_what_a_trajectory_has():
    data = text("1235640000.0 0 0", "1235640000.1 0.1 0")
    error = refused(readers.read_estimate, data, 1, "expected 4 columns (timestamp, x, y, theta)")
    assert error.reason.endswith("found 3")
    reason = "expected 4 columns (timestamp, x, y, theta), found 3"
    refused(readers.read_trajectory, data, 1, reason)


@pytest.mark.parametrize(
    ("reader", "lines", "line", "reason"),
    [
        (readers.read_landmarks, ["1 0"], 1, "expected 3 columns (id, x, y), found 2"),
        (readers.read_associations, ["1 2 3"], 1, "expected 2 columns (gt_id, rec_id), found 3"),
        (readers.read_rec, ["1"], 1, "expected 2 columns (timestamp, running_time), found 1"),
        (readers.read_relations, ["1 2 3"], 1, "expected 8 columns (t1, t2, x, y, z, roll, pitch"),
        (readers.read_groundtruth, ["1 2 3 4"], 1, "13 columns (RAWSEEDS GROUNDTRUTH: "),
        (readers.read_segments, ["1 2 3"], 1, "expected 4 columns (x1, y1, x2, y2) or 6 (3D: "),
        (readers.read_trajectory, ["1 2 abc 4"], 1, "field 3 is not a number: 'abc' (the y"),
        (readers.read_landmarks, ["c1 2 nan"], 1, "field 3 is not a finite number (the y column)"),
        (readers.read_rec, ["1 fast"], 1, "field 2 is not a number: 'fast' (the running_time"),
    ],
)
def test_each_item_kind_is_refused_in_its_own_terms(reader, lines, line, reason):
    refused(reader, text(*lines), line, reason)


X_FIRST = ["0.10 1235640000.0 0 0", "0.20 1235640000.1 0 0.1", "0.30 1235640000.2 0 0.2"]


@pytest.mark.parametrize("xs", [("0.10", "0.20", "0.30"), ("0.30", "0.20", "0.10")])
def test_a_timestamp_in_the_second_column_is_recognised(xs):
    # x increasing (a robot driving straight) or decreasing: refused the same way.
    lines = [f"{x} {line.split(' ', 1)[1]}" for x, line in zip(xs, X_FIRST, strict=True)]
    for reader in (readers.read_trajectory, readers.read_estimate, readers.read_ground_truth):
        error = refused(reader, text(*lines), 1, "field 1 does not look like a timestamp")
        assert "field 2 does (Unix seconds, increasing from 1235640000.000000)" in error.reason
        assert "timestamp, x, y, theta (the timestamp first)" in error.reason


def test_timestamps_from_zero_in_the_first_column_are_left_to_the_span_checks():
    trajectory = readers.read_trajectory(text("0.0 1 2 0", "0.1 1 2 0"))
    assert trajectory.t.tolist() == [0.0, 0.1]


def test_rec_with_unix_time_in_the_second_column_is_recognised():
    refused(readers.read_rec, text("0.5 1235640000.0", "1.5 1235640001.0"), 1, "does not look like")


@pytest.mark.parametrize("kind", ["trajectory", "tum"])
def test_read_estimate_accepts_trajectories_and_tum(kind):
    reader, lines = SAMPLES[kind]
    assert_same_content(readers.read_estimate(text(*lines)), reader(text(*lines)))


def test_detect_format_reads_only_the_head_of_a_large_file():
    lines = [f"{1000 + i * 0.01:.2f} {i * 0.001:.3f} 0.5 0.1" for i in range(20000)]
    data = text(*lines) + "é, a bad end".encode()
    assert len(data) > 65536
    assert readers.detect_format(data) is Format.TRAJECTORY
    refused(readers.read, data, 20001, "field 1 is not a number")


def test_a_gps_sentence_in_a_comment_is_text_not_gps():
    # Found by the readers' fuzz test: `#$GPGGA,` was taken for RAWSEEDS GPS lines.
    text = b"# from $GPGGA, converted\n1 2 3 0.5\n2 3 4 0.5\n"
    trajectory = readers.read_estimate(text, name="t.csv")
    assert list(trajectory.t) == [1.0, 2.0]
    with pytest.raises(FormatError) as refused:
        readers.read_estimate(b"#$GPGGA,\n", name="t.csv")
    assert "GPS" not in str(refused.value)
    with pytest.raises(FormatError) as gps:
        readers.read_estimate(b"# a comment\n1235000000.0, $GPGGA,1,2\n", name="t.csv")
    assert "RAWSEEDS GPS lines are ground truth" in str(gps.value)
    assert gps.value.line == 2
