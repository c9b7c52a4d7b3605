"""`readers.check_estimate_file`: a trajectory checked a block at a time says what reading it
whole says (issue #12, item 4), for any block size."""

from __future__ import annotations

import io

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from scoring.engine import readers
from scoring.engine.errors import FormatError

SEPARATORS = st.sampled_from([" ", ",", ", ", "\t"])
DEFECTS = ("letter", "three_columns", "back_in_time", "nan", "duplicate")


@st.composite
def trajectory_files(draw) -> bytes:
    """A trajectory (plain or TUM, maybe a header, comments, blank lines, CRLF) with at most
    one defect: what a researcher's file looks like, right or with one mistake."""
    poses = draw(st.integers(1, 80))
    tum = draw(st.booleans())
    defect_at = draw(st.one_of(st.none(), st.integers(0, poses - 1)))
    defect = draw(st.sampled_from(DEFECTS))
    newline = draw(st.sampled_from(["\n", "\r\n"]))
    lines = []
    if draw(st.booleans()):
        lines.append("timestamp x y z qx qy qz qw" if tum else "# t x y theta\ntimestamp x y theta")
    t = 1_235_640_000.0
    for index in range(poses):
        for _ in range(draw(st.integers(0, 1))):
            lines.append(draw(st.sampled_from(["", "# a comment", "   "])))
        t += draw(st.sampled_from([0.05, 0.1, 1.0]))
        row = [f"{t:.6f}", f"{index * 0.1:.3f}", "-2.5"]
        row += ["0", "0", "0", "0", "1"] if tum else ["0.25"]
        if index == defect_at:
            if defect == "letter":
                row[2] = "x"
            elif defect == "three_columns":
                row = row[:3]
            elif defect == "back_in_time":
                row[0] = f"{t - 10:.6f}"
            elif defect == "nan":
                row[1] = "nan"
            else:
                row[0] = f"{t - draw(st.sampled_from([0.05, 0.1, 1.0])):.6f}"
        text = draw(SEPARATORS).join(row)
        if draw(st.booleans()):
            text += draw(st.sampled_from([" # note", ",", "  "]))
        lines.append(text)
    end = newline if draw(st.booleans()) else ""
    return (newline.join(lines) + end).encode()


def _whole(data: bytes) -> tuple:
    try:
        trajectory = readers.read_estimate(data, name="run.csv")
    except FormatError as error:
        return ("refused", error.line, error.reason)
    return ("ok", len(trajectory.t), float(trajectory.t[0]), float(trajectory.t[-1]))


def _blocks(data: bytes, block_bytes: int) -> tuple:
    try:
        checked = readers.check_estimate_file(
            io.BytesIO(data), name="run.csv", block_bytes=block_bytes
        )
    except FormatError as error:
        return ("refused", error.line, error.reason)
    return ("ok", checked.records, checked.t_first, checked.t_last)


@settings(max_examples=300, deadline=None)
@given(data=trajectory_files(), block_bytes=st.integers(1, 400))
def test_blocks_say_what_the_whole_read_says(data, block_bytes):
    assert _blocks(data, block_bytes) == _whole(data)


def test_a_defect_far_into_a_large_file_is_named_on_its_line(tmp_path):
    t = 1_235_640_000.0 + np.arange(200_000) * 0.05
    t[150_000] = t[149_999]  # a duplicate timestamp on line 150,001
    path = tmp_path / "run.csv"
    np.savetxt(path, np.column_stack([t, np.zeros((t.size, 3))]), fmt="%.6f")
    with pytest.raises(FormatError) as refused:
        readers.check_estimate_file(path, block_bytes=64 * 1024)
    assert refused.value.line == 150_001
    assert refused.value.reason.startswith("duplicate timestamp")
    assert _whole(path.read_bytes()) == ("refused", 150_001, refused.value.reason)


def test_a_line_longer_than_the_bound_in_a_later_block_is_refused_on_its_line():
    poses = b"".join(b"%.1f 0 0 0\n" % (1235640000.0 + i) for i in range(10))
    data = poses + b"1235640011.0 " * 10_000 + b"\n"
    with pytest.raises(FormatError) as refused:
        readers.check_estimate_file(io.BytesIO(data), name="run.csv", block_bytes=4096)
    assert (refused.value.line, refused.value.reason) == (
        11,
        f"the line is longer than {readers.MAX_LINE_BYTES} bytes (one record a line)",
    )


def test_a_start_without_a_data_line_is_refused_past_two_blocks():
    data = b"timestamp x y theta\n" + b"# comment\n" * 20_000 + b"1235640000.0 0 0 0\n"
    with pytest.raises(FormatError, match="no data line in the first"):
        readers.check_estimate_file(io.BytesIO(data), name="run.csv", block_bytes=1024)
    # Within the bound, the data line is found behind the comments.
    within = b"timestamp x y theta\n" + b"# comment\n" * 500 + b"1235640000.0 0 0 0\n"
    assert _blocks(within, 1024) == _whole(within) == ("ok", 1, 1235640000.0, 1235640000.0)


# 40,000 digits and a letter: a token the number pattern once split in n ways before refusing
# it (n² backtracking: 10,000 digits took 10 s, this size minutes), on each of the lines the
# check looks at (a block's start, detection, the scan that names the field).
LONG_DIGITS = "0" * 40_000 + "x"


@pytest.mark.parametrize(
    ("lines", "line", "reason"),
    [
        ([f"1235640000.0 1 2 {LONG_DIGITS}"], 1, "field 4 is not a number"),
        ([f"{LONG_DIGITS} x y theta", "1235640000.0 1 2 3"], 1, "field 1 is not a number"),
        (["1235640000.0 1 2 3", f"1235640001.0 1 2 {LONG_DIGITS}"], 2, "field 4 is not"),
    ],
)
def test_a_token_of_many_digits_and_a_letter_is_refused_on_its_line(lines, line, reason):
    data = ("\n".join(lines) + "\n").encode()
    for block_bytes in (readers.CHECK_BLOCK_BYTES, 1024):
        with pytest.raises(FormatError) as refused:
            readers.check_estimate_file(io.BytesIO(data), name="run.csv", block_bytes=block_bytes)
        assert refused.value.line == line
        assert refused.value.reason.startswith(f"{reason}")
        assert "'0000000000000000000000000000000000000...'" in refused.value.reason
