"""The C parse of plain tables (readers/_plain.c) gives the numpy path's and numpy.loadtxt's
table bit for bit, or steps aside (None) where the pure path does, whatever the bytes.

`fast.c_values` is the C path and `fast.pure_values` the numpy one, side by side in one
process; `fast_values` takes the C unless RAWSEEDS_ENGINE_PURE=1 (or it is not built).
"""

import os
import subprocess
import sys
import threading
from concurrent.futures import ThreadPoolExecutor
from unittest import mock

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from scoring.engine.errors import FormatError
from scoring.engine.readers import fast, read_table, table
from scoring.engine.readers.layouts import MAX_LINE_BYTES

pytestmark = pytest.mark.skipif(fast._plain is None, reason="the C parser is not built")

BICOCCA = "Bicocca_2009-02-25b"
BOVISA = "Bovisa_2008-10-04"


def exact(data: bytes, ncols: tuple[int, ...]):
    """The exact path's table (the fast paths switched off), or its error's text."""
    with mock.patch.object(table, "fast_values", lambda data, allowed: None):
        try:
            return read_table(data, ncols=ncols, name="t.csv")
        except FormatError as error:
            return str(error)


def same(left, right) -> bool:
    """Two (values, lines) results alike bit for bit (signed zeros included)."""
    return (
        left[0].shape == right[0].shape
        and left[0].tobytes() == right[0].tobytes()
        and left[1].tolist() == right[1].tolist()
    )


def exactly_held(field: str) -> bool:
    """Whether the C's exactness rule takes a field: its digits (the point left out, and the
    fraction's trailing zeros when there are too many digits with them) below 2^53, at most
    22 after the point."""
    digits = field.lstrip("-")
    whole, _, fraction = digits.partition(".")
    if int(whole + fraction) >= 2**53:
        fraction = fraction.rstrip("0")
    return int(whole + fraction) < 2**53 and len(fraction) <= 22


# A field: sign, integer digits, and none, a bare point, or a fraction; up to 22 digits in
# all, past the 15-16 significant digits a double holds.
fields = st.builds(
    lambda sign, whole, point, fraction, zeros: (
        sign + whole + (point + fraction + "0" * zeros if point else "")
    ),
    st.sampled_from(["", "", "-"]),
    st.text("0123456789", min_size=1, max_size=12),
    st.sampled_from(["", ".", "."]),
    st.text("0123456789", min_size=0, max_size=10),
    st.sampled_from([0, 0, 0, 3, 8, 12]),  # printed with more decimals than it has
)
separators = st.sampled_from([",", ", ", " ", "\t", "  ", " , ", "\t,"])


@st.composite
def plain_tables(draw):
    """(text, ncols, the fields of each row, the 1-based line of each row)."""
    ncols = draw(st.integers(min_value=1, max_value=8))
    nrows = draw(st.integers(min_value=1, max_value=30))
    rows = [draw(st.lists(fields, min_size=ncols, max_size=ncols)) for _ in range(nrows)]
    separator = draw(separators)
    trailing = draw(st.sampled_from(["", ",", " ", ", "]))
    lines: list[str] = []
    if draw(st.booleans()):
        lines += [""] * draw(st.integers(0, 2))
        lines.append(separator.join(f"col{i}" for i in range(ncols)))
    row_lines = []
    for row in rows:
        lines += [draw(st.sampled_from(["", "  ", "\t"]))] * draw(st.integers(0, 2))
        lines.append(draw(st.sampled_from(["", " "])) + separator.join(row) + trailing)
        row_lines.append(len(lines))
    end = draw(st.sampled_from(["\n", "\r\n"]))
    text = end.join(lines) + (end if draw(st.booleans()) else "")
    if draw(st.booleans()):
        text = "\ufeff" + text
    return text, ncols, rows, row_lines


@settings(max_examples=250, deadline=None)
@given(plain_tables())
def test_plain_tables_parse_as_numpy_does(case):
    text, ncols, rows, row_lines = case
    data = text.encode()
    c, pure = fast.c_values(data, (ncols,)), fast.pure_values(data, (ncols,))
    # Every field exact: the C takes the file (the pure path may step aside past 16 digits).
    assert (c is not None) == all(exactly_held(field) for row in rows for field in row)
    if pure is not None:
        assert c is not None and same(c, pure)
    if c is not None:
        reference = np.loadtxt([" ".join(row) for row in rows], ndmin=2)
        assert c[0].tobytes() == reference.tobytes()
        assert c[1].tolist() == row_lines
        assert c[0].dtype == np.float64 and c[1].dtype == np.int64


@pytest.mark.parametrize(
    "text",
    [
        "1 2\n3 1e5\n",  # exponent
        "1 2\n3 +5\n",  # plus sign
        "1 2\n3 5 # note\n",  # comment
        "# note\n1 2\n",
        "1,,2\n3,4,5\n",  # empty field
        "1,2\n,3,4\n",  # comma first on a line
        "1, ,2\n",
        "1 2\n3 4-5\n",  # minus inside a field
        "1 2\n3 4-\n",
        "1 2\n3 --5\n",
        "1 2\n3 -\n",
        "1 2\n3 4..5\n",  # two points
        "1 2\n3 4.5.6\n",
        "1 2\n3 -.5\n",  # no digit before the point
        "1 2\n3 .5\n",
        "1 2\n3 4 5\n",  # another count of fields
        "1 2\n3\n",
        "1 2 3 4\n",  # two rows on one line
        "1 2\n3 nan\n",
        "1 2\n3 inf\n",
        "1 2\n3 12345678901234567.5\n",  # more digits than a double holds exactly
        "1 2\n3 12345678901234567.50000\n",
        "1 2\n3 123456789012345670\n",
        "1 2\n3 9007199254740992\n",  # 2^53
        # 184467440738 * 10^8 + 1 is 2^64 + 90448385: a mantissa that wrapped around would pass.
        "1 2\n3 184467440738.00000001\n",
        "1 2\n3 0.00000000000000000000001\n",  # 23 digits after the point
        "x y\nz w\n",  # two lines of names
        "x\x00 y\n1 2\n",  # a control character in the header
        "2009-02-25 x\n1 2\n",  # a header that starts like a number
        "1 2\n3 4\r5 6\n",  # a carriage return alone
        "1 2\r\r\n3 4\n",
        "1 2\n3\x0c4\n",  # form feed
        "1 2\n3 4\x00\n",
        "1 2\n3 \xc2\xa04\n",  # a non-breaking space
        "1 2\n3 ٣\n",  # an Arabic-Indic digit
        "1 2\n3 0x10\n",
        "1 2\n3 1_0\n",
        "\ufeff\ufeff1 2\n",  # a BOM twice
        "",
        "\n  \n",
        "x y\n",  # a header alone
        "x y",
        "1 2\n" + "3" * (MAX_LINE_BYTES // 2) + " 4\n",  # a line near MAX_LINE_BYTES
        "1 2\n" + " " * MAX_LINE_BYTES + "\n3 4\n",
    ],
)
def test_what_the_pure_path_refuses_the_c_refuses(text):
    data = text.encode()
    assert fast.pure_values(data, (2, 3)) is None
    assert fast.c_values(data, (2, 3)) is None


def test_a_column_count_outside_those_allowed_is_refused():
    assert fast.c_values(b"1 2 3\n4 5 6\n", (2, 4)) is None
    assert fast.c_values(b"1 2 3\n4 5 6\n", ()) is None
    assert fast.c_values(b"1 2 3\n4 5 6\n", (2, 3))[0].shape == (2, 3)


@pytest.mark.parametrize(
    "text",
    [
        "\ufeffx, y\r\n\r\n1, 2\r\n-0, 5.\r\n",  # BOM, header, CRLF, -0 and a bare point
        "\n\n x  y \n\n1 2\n3 4",  # blank lines first, no final newline
        "1,2,\n3,4\n",
        "1\t2\n\t3,\t4\t\n",
        "0.1 0.2\n0.3 1.797693134862315\n",
        "1 9007199254740991\n0.000000000000000000001 -0.9007199254740991\n",
    ],
)
def test_layouts_parse_as_the_exact_path_does(text):
    data = text.encode()
    c = fast.c_values(data, (2,))
    reference = exact(data, (2,))
    assert c is not None and not isinstance(reference, str), reference
    assert c[0].tobytes() == reference.values.tobytes()
    assert c[1].tolist() == [reference.origin.line_of(row) for row in range(len(c[0]))]


def test_many_blank_lines_after_a_wide_row_take_no_more_memory_than_the_rows():
    # The output's bound is the rows the bytes can hold: one row of 2,000 fields and a
    # million blank lines would be 16 GB at one row a line.
    data = b" ".join(b"1" for _ in range(2000)) + b"\n" * 1_000_000
    values, lines = fast.c_values(data, (2000,))
    assert values.shape == (1, 2000) and lines.tolist() == [1]


# Bytes that make or break the grammar, for the fuzz below.
PIECES = [
    b"0", b"7", b"-", b".", b",", b" ", b"\t", b"\n", b"\r", b"\r\n", b"e", b"+", b"#", b"x",
    b"\x00", b"\xff", b"\xef\xbb\xbf", b"99999999999999999", b"1e5", b"nan",
]  # fmt: skip
EDITS = st.tuples(
    st.floats(0, 1), st.sampled_from(["insert", "delete", "replace"]), st.sampled_from(PIECES)
)


@settings(max_examples=250, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    case=plain_tables(),
    edits=st.lists(EDITS, max_size=4),
)
def test_mutated_tables_parse_as_the_exact_path_or_fall_back(case, edits):
    text, ncols, _, _ = case
    data = bytearray(text.encode())
    for where, edit, piece in edits:
        at = int(where * len(data))
        if edit == "insert":
            data[at:at] = piece
        elif edit == "delete":
            del data[at : at + len(piece)]
        else:
            data[at : at + len(piece)] = piece
    data = bytes(data)
    allowed = (ncols, ncols + 1)
    c, pure = fast.c_values(data, allowed), fast.pure_values(data, allowed)
    if pure is not None:
        assert c is not None and same(c, pure)
    if c is not None:
        reference = exact(data, allowed)
        assert not isinstance(reference, str), reference
        assert c[0].tobytes() == reference.values.tobytes()
        assert c[1].tolist() == [reference.origin.line_of(row) for row in range(len(c[0]))]


@settings(max_examples=300, deadline=None)
@given(st.binary(max_size=200))
def test_random_bytes_parse_as_the_pure_path_or_fall_back(data):
    c, pure = fast.c_values(data, (1, 2, 3)), fast.pure_values(data, (1, 2, 3))
    if pure is not None:
        assert c is not None and same(c, pure)
    if c is not None:
        reference = exact(data, (1, 2, 3))
        assert not isinstance(reference, str), reference
        assert c[0].tobytes() == reference.values.tobytes()


def test_parsing_in_threads_gives_each_the_same_table():
    rng = np.random.default_rng(5)
    values = rng.normal(0, 100, (50_000, 4))
    data = "".join(f"{a:.6f}, {b:.6f}, {c:.3f}, {d:.9f}\n" for a, b, c, d in values).encode()
    expected = fast.pure_values(data, (4,))
    start = threading.Barrier(4)

    def parse(_):
        start.wait()
        return fast.c_values(data, (4,))

    with ThreadPoolExecutor(4) as pool:
        assert all(same(result, expected) for result in pool.map(parse, range(4)))


@pytest.mark.parametrize(
    ("folder", "name", "ncols"),
    [
        (BICOCCA, f"{BICOCCA}-GT-extended.csv", 4),
        (BICOCCA, "GraphSLAM Laser.csv", 4),
        (BICOCCA, f"{BICOCCA}.relations", 8),
        (BICOCCA, f"{BICOCCA}-GROUNDTRUTH.csv", 13),
        (BOVISA, f"{BOVISA}.relations", 8),
    ],
)
def test_the_real_rawseeds_files_parse_as_the_pure_path_does(rawseeds, folder, name, ncols):
    data = (rawseeds / folder / name).read_bytes()
    c, pure = fast.c_values(data, (ncols,)), fast.pure_values(data, (ncols,))
    assert c is not None and pure is not None and same(c, pure)
    assert not isinstance(exact(data, (ncols,)), str)


def test_the_real_monocular_estimate_with_trailing_zeros_parses_as_the_exact_path(rawseeds):
    # `1223134363.3052900000`: CRLF lines of fields of 20 digits, past 2^53 with the
    # trailing zeros (the pure path falls back), 122313436330529 / 10^5 without them.
    data = (rawseeds / BOVISA / "EKF Monocular.csv").read_bytes()
    assert b"\r\n" in data and b"1223134363.3052900000," in data
    assert fast.pure_values(data, (4,)) is None
    c, reference = fast.c_values(data, (4,)), exact(data, (4,))
    assert c is not None and not isinstance(reference, str), reference
    assert c[0].tobytes() == reference.values.tobytes()
    assert c[1].tolist() == [reference.origin.line_of(row) for row in range(len(c[0]))]


def _parser_in_a_child(pure: str | None) -> str:
    """fast.PARSER in a fresh process, and which parser fast_values used: a field of 21
    digits after the point is exact for the C (m < 2^53) and past the numpy path's 16."""
    env = {k: v for k, v in os.environ.items() if k != "RAWSEEDS_ENGINE_PURE"}
    if pure is not None:
        env["RAWSEEDS_ENGINE_PURE"] = pure
    code = (
        "from scoring.engine.readers import fast\n"
        "taken = fast.fast_values(b'1 0.000000000000000000001\\n', (2,)) is not None\n"
        "print(fast.PARSER, '|', 'C' if taken else 'pure numpy')\n"
    )
    result = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True
    )
    return result.stdout.strip()


def test_rawseeds_engine_pure_keeps_fast_values_on_the_numpy_path():
    assert _parser_in_a_child("1") == "pure numpy | pure numpy"
    assert _parser_in_a_child(None) == "C | C"
    assert _parser_in_a_child("0") == "C | C"
