"""The fast path of numeric tables gives the exact path's table, bit for bit, or steps aside.

The exact path (numpy's reader, then the line scan for errors) is the reference: for every
plain file the fast path's values and row lines are the same; for every other file it returns
None, so that `read_table` keeps the exact path's result and its `file:line: reason`.
These are the numpy path's (`fast.pure_values`, what fast_values takes without the C
extension); test_readers_c.py holds the C path to it.
"""

import re
from unittest import mock

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from scoring.engine.errors import FormatError
from scoring.engine.readers import fast, read_table, table

BICOCCA = "Bicocca_2009-02-25b"


def exact(data: bytes, ncols: int):
    """The exact path's table (the fast path switched off), or its error's text."""
    with mock.patch.object(table, "fast_values", lambda data, allowed: None):
        try:
            return read_table(data, ncols=ncols, name="t.csv")
        except FormatError as error:
            return str(error)


def assert_same_as_exact(data: bytes, ncols: int, *, may_fall_back: bool = False) -> None:
    result = fast.pure_values(data, (ncols,))
    if result is None and may_fall_back:
        return
    assert result is not None
    values, lines = result
    reference = exact(data, ncols)
    assert not isinstance(reference, str), reference
    # Bit for bit: the same doubles, signed zeros included.
    assert values.tobytes() == reference.values.tobytes()
    assert lines.tolist() == [reference.origin.line_of(row) for row in range(len(values))]


column_formats = st.lists(
    st.sampled_from(["%.0f", "%.1f", "%.3f", "%.6f", "%.9f", "%d"]), min_size=1, max_size=8
)
magnitudes = st.sampled_from([1.0, 1e3, 1e6, 1.2356e9])
separators = st.sampled_from([",", ", ", " ", "\t", "  ", " , "])


@settings(max_examples=150, deadline=None)
@given(
    formats=column_formats,
    rows=st.integers(min_value=1, max_value=40),
    magnitude=magnitudes,
    separator=separators,
    seed=st.integers(min_value=0, max_value=2**32 - 1),
    header=st.booleans(),
    trailing_comma=st.booleans(),
    crlf=st.booleans(),
    blank_lines=st.booleans(),
    final_newline=st.booleans(),
)
def test_plain_tables_parse_as_the_exact_path_does(
    formats, rows, magnitude, separator, seed, header, trailing_comma, crlf, blank_lines,
    final_newline,
):  # fmt: skip
    rng = np.random.default_rng(seed)
    values = rng.normal(0.0, magnitude, (rows, len(formats)))
    values[rng.random(values.shape) < 0.1] = 0.0  # zeros, and -0.0 once negated below
    values[rng.random(values.shape) < 0.05] *= -0.0
    lines = [
        separator.join(fmt % value for fmt, value in zip(formats, row, strict=True))
        + ("," if trailing_comma else "")
        for row in values
    ]
    if blank_lines:
        lines = [line for row in lines for line in (row, "   ")]
    if header:
        lines.insert(0, separator.join(f"col{i}" for i in range(len(formats))))
    text = "\n".join(lines) + ("\n" if final_newline else "")
    if crlf:
        text = text.replace("\n", "\r\n")
    # Beyond 15 digits a field may not fit the exact mantissa: the fast path may step aside.
    digits = max(sum(c.isdigit() for c in field) for field in re.split(r"[\s,]+", text))
    assert_same_as_exact(text.encode(), len(formats), may_fall_back=digits > 15)


def test_a_file_of_many_blocks_parses_as_the_exact_path_does(monkeypatch):
    monkeypatch.setattr(fast, "BLOCK_BYTES", 64 * 1024)  # blocks end mid-file, 40 of them
    rng = np.random.default_rng(3)
    values = np.column_stack([1.2356e9 + np.arange(60_000) * 0.02, rng.normal(0, 50, (60_000, 3))])
    text = "".join(f"{t:.6f}, {x:.6f}, {y:.6f}, {a:.6f}\n" for t, x, y, a in values)
    assert len(text) > 4 * fast.BLOCK_BYTES
    assert_same_as_exact(text.encode(), 4)


@pytest.mark.parametrize(
    "text",
    [
        "1 2\n3 1e5\n",  # exponent
        "1 2\n3 +5\n",  # plus sign
        "1 2\n3 5 # note\n",  # comment
        "1,,2\n3,4,5\n",  # empty field
        "1,2\n,3,4\n",  # comma first on a line
        "1 2\n3 4-5\n",  # minus inside a field
        "1 2\n3 4..5\n",  # two points
        "1 2\n3 -.5\n",  # no digit before the point
        "1 2\n3 .5\n",
        "1 2\n3 4 5\n",  # another count of fields
        "1 2\n3 nan\n",
        "1 2\n3 12345678901234567.5\n",  # more digits than a double holds exactly
        "1 2\n3 0.1234567890123456789\n",
        "x y\nz w\n",  # two lines of names
        "x\x00 y\n1 2\n",  # a control character in the header
        "",
        "\n  \n",
    ],
)
def test_other_files_are_left_to_the_exact_path(text):
    assert fast.pure_values(text.encode(), (2, 3)) is None


@pytest.mark.parametrize(
    "text",
    [
        "1, 2, 3\n4, 5, 6\n",  # a comma after every field but a row's last: no byte pass
        "1, 2, 3,\n4, 5, 6,\n",  # after every field
        "1,2,3,\n4,5,6\n",  # trailing comma on one line only: the bytes are checked
        "1, 2 3\n4 ,5, 6\n",  # commas and blanks mixed
        "1 2 3 \n4 5 6\n",  # a trailing blank: row lines by search
        "1 2 3\n\n4 5 6\n\n\n7 8 9\n",  # blank lines between rows
        "\n\n1 2 3\n4 5 6",  # blank lines first, no final newline
    ],
)
def test_comma_and_line_layouts_parse_as_the_exact_path_does(text):
    assert_same_as_exact(text.encode(), 3)


@pytest.mark.parametrize(
    "text",
    [
        "1,2,3\n4, ,5,6\n",  # as many commas as the plain layout, one gap holding two
        "1,2,3,\n,4,5,6\n",  # as many as the trailing-comma layout, one first on a line
        "1,2,3\n4,5,6,,\n",
        "1 2\n3\n4 5 6\n",  # a row across two lines
        "1 2 3\n4 5\n6\n",
    ],
)
def test_misplaced_commas_and_split_rows_are_left_to_the_exact_path(text):
    assert fast.pure_values(text.encode(), (3,)) is None
    assert isinstance(exact(text.encode(), 3), str)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("1 2\n3 4-5\n", "t.csv:2: field 2 is not a number: '4-5'"),
        ("1,,2\n3,4,5\n", "t.csv:1: empty field between two commas"),
        ("1 2\n3 4 5\n", "t.csv:2: expected 2 columns, found 3"),
        ("1 2\n3 1e999\n", "t.csv:2: field 2 is not a finite number"),
    ],
)
def test_read_table_keeps_the_exact_messages(text, message):
    with pytest.raises(FormatError) as raised:
        read_table(text.encode(), ncols=2, name="t.csv")
    assert str(raised.value).startswith(message)
    assert exact(text.encode(), 2).startswith(message)


@pytest.mark.parametrize(
    ("name", "ncols"),
    [
        (f"{BICOCCA}-GT-extended.csv", 4),
        ("GraphSLAM Laser.csv", 4),
        (f"{BICOCCA}.relations", 8),
        (f"{BICOCCA}-GROUNDTRUTH.csv", 13),
    ],
)
def test_the_real_rawseeds_files_take_the_fast_path(rawseeds, name, ncols):
    assert_same_as_exact((rawseeds / BICOCCA / name).read_bytes(), ncols)
