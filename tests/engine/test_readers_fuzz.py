"""Fuzzing the readers: whatever the bytes, a reader returns a valid result or a FormatError.

Nothing else may escape (no ValueError, IndexError, OverflowError, and no RuntimeWarning, which
pyproject.toml turns into an error for the engine's modules). A refusal names the file and a
line that exists; an accepted file gives read-only, finite arrays.
"""

from __future__ import annotations

import dataclasses
import functools

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from scoring.engine import readers
from scoring.engine.data import Trajectory
from scoring.engine.errors import FormatError

READERS = {
    "read_table": functools.partial(readers.read_table, ncols=(2, 4)),
    "read_trajectory": readers.read_trajectory,
    "read_groundtruth": readers.read_groundtruth,
    "read_tum": readers.read_tum,
    "read_relations": readers.read_relations,
    "read_landmarks": readers.read_landmarks,
    "read_associations": readers.read_associations,
    "read_rec": readers.read_rec,
    "read_segments": readers.read_segments,
    "read_gps": readers.read_gps,
    "detect_format": readers.detect_format,
    "read": readers.read,
    "read_ground_truth": readers.read_ground_truth,
    "read_estimate": readers.read_estimate,
}
ANY_COLUMNS = (1, 2, 3, 4, 6, 8, 13, 14)
# The column counts each reader reads, so that generated tables often get past the grammar.
COLUMNS = {
    "read_table": (2, 4),
    "read_trajectory": (4,),
    "read_groundtruth": (13,),
    "read_tum": (8,),
    "read_relations": (8,),
    "read_landmarks": (3,),
    "read_associations": (2,),
    "read_rec": (2,),
    "read_segments": (4, 6),
}

NUMBERS = [
    "0", "1", "2", "-3", "12.5", ".5", "5.", "+7", "1e5", "1E-3", "0.0001", "-0.0", "1e17",
    "1e308", "-1e308", "9e307", "1.7976931348623157e308", "5e-324", "1e-400", "1e999",
    "nan", "-inf", "inf", "Infinity", "3.141592653589793", "4.71238898038469",
    "1223134360.127426", "4530.37044717", "00910.00239600", "0.1", "0.25", "0x10", "1_0",
    "\u0663", "\uff13",
]  # fmt: skip
EXTREMES = ["1e308", "-1e308", "1.7976931348623157e308", "-9e307", "1e200", "-1e200"]
PIECES = [
    *NUMBERS, ",", ", ", " ", "   ", "\t", "\n", "\r\n", "\r", "#", "# c\n", "+", "-", ".", "e",
    "E", "nan", "\ufeff", "\x00", "\xe9", "\u0663", "\u00a0", ",,", "t x y theta\n",
    "$GPGGA,", "$GPGST,", "$GPRMC,", "$", "N", "S", "E", "W", "M", "*7",
]  # fmt: skip
GGA = "{t}, $GPGGA,135538.60,{lat},{ns},{lon},{ew},2,6,2.3,138.505,M,48.022,M,0.6,0000*7"
GST = "{t}, $GPGST,135538.60,5.390,3.831,1.181,277.7,{a},{b},3.930*5"

number = st.one_of(
    st.sampled_from(NUMBERS),
    st.sampled_from(EXTREMES),
    st.floats(allow_nan=False, allow_infinity=False).map(repr),
    st.integers(-(10**20), 10**20).map(str),
)
separator = st.sampled_from([" ", ",", ", ", "\t", " , ", "  "])

# Arbitrary bytes.
raw_bytes = st.binary(max_size=400)

# Arbitrary text from the pieces files are made of.
pieces = st.lists(
    st.one_of(st.sampled_from(PIECES), st.text(alphabet="0123456789+-.,e #\n", max_size=6)),
    max_size=80,
).map(lambda parts: "".join(parts).encode("utf-8"))


@st.composite
def tables(draw: st.DrawFn, columns: tuple[int, ...] = ANY_COLUMNS) -> bytes:
    """Rows of one column count (as real files are), sometimes with a header or a bad line."""
    ncols = draw(st.sampled_from(columns) | st.sampled_from(ANY_COLUMNS))
    rows = draw(st.lists(st.lists(number, min_size=ncols, max_size=ncols), min_size=1, max_size=8))
    sep = draw(separator)
    lines = [sep.join(row) + draw(st.sampled_from(["", ",", " ", " # note"])) for row in rows]
    if draw(st.booleans()):
        lines.insert(0, draw(st.sampled_from(["t x y theta", "# header", "", "id, x, y"])))
    if draw(st.booleans()):
        lines.insert(draw(st.integers(0, len(lines))), draw(st.sampled_from(PIECES)))
    ending = draw(st.sampled_from(["\n", "\r\n"]))
    return (ending.join(lines) + draw(st.sampled_from(["", ending]))).encode("utf-8")


@st.composite
def gps_files(draw: st.DrawFn) -> bytes:
    """GGA/GST lines with plausible and implausible fields."""
    lines = []
    t = 1223134360.0
    for _ in range(draw(st.integers(1, 8))):
        t += draw(st.sampled_from([0.2, 0.0, -0.1, 1.0]))
        stamp = draw(st.one_of(st.just(f"{t:.6f}"), number))
        if draw(st.booleans()):
            lat = draw(st.one_of(st.sampled_from(["4530.37044717", "4530.38", ""]), number))
            lon = draw(st.one_of(st.sampled_from(["00910.00239600", "00910.01", ""]), number))
            ns = draw(st.sampled_from(["N", "S", "", "X"]))
            ew = draw(st.sampled_from(["E", "W", ""]))
            line = GGA.format(t=stamp, lat=lat, ns=ns, lon=lon, ew=ew)
        else:
            a = draw(st.one_of(st.sampled_from(["0.05", "0.19", "0.2", "0.3", "", "-1"]), number))
            b = draw(st.one_of(st.sampled_from(["0.05", "0.1", "0.5"]), number))
            line = GST.format(t=stamp, a=a, b=b)
        if draw(st.integers(0, 9)) == 0:
            line = line[: draw(st.integers(0, len(line)))]
        lines.append(line)
    return ("\n".join(lines) + "\n").encode("utf-8")


def strategy_for(reader_name: str, strategy: str) -> st.SearchStrategy[bytes]:
    if strategy == "tables":
        return tables(COLUMNS.get(reader_name, ANY_COLUMNS))
    return {"bytes": raw_bytes, "pieces": pieces, "gps": gps_files()}[strategy]


# Refusals of the whole file, or of its encoding, may name a line without data on it.
WHOLE_FILE = ("empty", "no data", "no numeric", "no $GPGGA", "no fix", "cannot tell", "is not a ")
ENCODING = ("not UTF-8", "not a plain text", "carriage return")


def check(reader_name: str, data: bytes) -> None:
    name = "fuzz.txt"
    try:
        result = READERS[reader_name](data, name=name)
    except FormatError as error:
        assert error.file == name
        assert isinstance(error.line, int)
        assert 1 <= error.line <= data.count(b"\n") + 1, (error.line, data)
        assert error.reason
        assert str(error) == f"{name}:{error.line}: {error.reason}"
        # The slow scan always finds the bad line numpy refused: never the vague fallback.
        assert "could not be read as a numeric table" not in error.reason, data
        if not any(part in error.reason for part in WHOLE_FILE + ENCODING):
            line = data.decode("utf-8").replace("\r\n", "\n").split("\n")[error.line - 1]
            assert line.split("#", 1)[0].strip(), (error, data)
        return
    if isinstance(result, readers.Format):
        return
    arrays = (
        [result.values]
        if isinstance(result, readers.Table)
        else [
            getattr(result, f.name)
            for f in dataclasses.fields(result)  # type: ignore[arg-type]
            if isinstance(getattr(result, f.name), np.ndarray)
        ]
    )
    assert arrays
    for array in arrays:
        assert array.flags.writeable is False
        assert len(array) > 0
        if array.dtype.kind == "f":
            assert np.all(np.isfinite(array))
    if isinstance(result, Trajectory):
        assert np.all(result.t[1:] > result.t[:-1])
        if result.theta is not None:
            assert np.all((result.theta > -np.pi) & (result.theta <= np.pi))


# GPS-like files go to the readers that can read GPS; table readers refuse them on sight.
GPS_READERS = {"read_gps", "detect_format", "read", "read_ground_truth", "read_estimate"}
CASES = [
    (reader_name, strategy)
    for reader_name in READERS
    for strategy in ("bytes", "pieces", "tables", "gps")
    if strategy != "gps" or reader_name in GPS_READERS
]


@pytest.mark.parametrize(("reader_name", "strategy"), CASES)
@settings(
    max_examples=200,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
@given(data=st.data())
def test_readers_raise_only_format_error(reader_name, strategy, data):
    check(reader_name, data.draw(strategy_for(reader_name, strategy), label=strategy))
