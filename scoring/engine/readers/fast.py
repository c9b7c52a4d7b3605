"""A fast path for numeric tables: a file's bytes parsed by numpy array operations.

`fast_values` takes the bytes of a file of the shared grammar and returns its (N, C) float64
table, or None whenever the file holds anything outside the plain case: then `read_table`
takes its exact path (numpy's reader, and the line-by-line scan that names `file:line:
reason`), so every message stays what it was. The plain case is what instruments and
programs write: ASCII decimals `-?D+(.D*)?` separated by spaces, tabs and/or commas, one
record a line, the same count of fields on every line, an optional header line of names;
no comments, exponents, `+` signs, empty fields, or lines near MAX_LINE_BYTES.

How: the field boundaries come from where the bytes switch between separators and number
characters; each field's digits are read eight at a time as one uint64 word (SWAR: three
multiply-and-shift steps turn eight digit bytes into their integer) into an integer mantissa.

Exactness: a decimal of at most 15 significant digits is m / 10^f with m < 2^53 and 10^f
exact (f ≤ 22), so the IEEE quotient is the correctly rounded value, as strtod's (and numpy's
reader's) is. A larger mantissa falls back.

The same grammar is parsed in C by the `_plain` extension (readers/_plain.c) when it was
built (a compiler at install) and RAWSEEDS_ENGINE_PURE=1 is not set: `fast_values` then takes
that path (PARSER says which). The header line stays Python's (`_c_body`); the C gives the
same values and lines, or None, and may accept a little more on exactness alone (each field's
own m < 2^53 and f ≤ 22, not its column's widest; a fraction's trailing zeros dropped when m
would pass 2^53 with them), never an approximation.
"""

from __future__ import annotations

import os
import re

import numpy as np

from scoring.engine.readers.layouts import MAX_LINE_BYTES
from scoring.engine.readers.text import is_name, line_tokens

_NL, _COMMA, _MINUS, _DOT, _ZERO = 10, 44, 45, 46, 48
_PLAIN_BYTES = b"0123456789.-, \t\n"
_PAD = 24  # bytes around the text, so that every 8-byte word read below lies inside
_MAX_DIGITS = 16  # of a field (its integer part and the column's fraction width)
_EXACT_MANTISSA = 2**53
_BOM = b"\xef\xbb\xbf"
# Text parsed at once: about 20 bytes of arrays a byte of text are made and dropped again
# (1 MiB measured a little faster than 256 KiB and than 4 MiB).
BLOCK_BYTES = 1024 * 1024
_PRINTABLE = re.compile(r"[\t\x20-\x7e]*")
_BLANKS = re.compile(rb"[ \t\r\n]*")

try:
    from scoring.engine.readers import _plain
except ImportError:  # not built: no compiler at install
    _plain = None
# RAWSEEDS_ENGINE_PURE=1 keeps fast_values on the numpy path even where the C is built.
_USE_C = _plain is not None and os.environ.get("RAWSEEDS_ENGINE_PURE") != "1"
# Which parser fast_values uses, for figures and reports.
PARSER = "C" if _USE_C else "pure numpy"

# _DIGITS_HIGH[k]: the k most significant bytes of a little-endian word (its last k in memory),
# of each its low four bits (an ASCII digit's value).
_DIGITS_HIGH = np.array(
    [((2**64 - 1) ^ (2 ** (8 * (8 - k)) - 1)) & 0x0F0F0F0F0F0F0F0F for k in range(9)], np.uint64
)
_POWERS = np.array([10**k for k in range(_MAX_DIGITS + 1)], np.uint64)


class _NotPlain(Exception):
    """The file is not in the plain case: the exact path reads it."""


def fast_values(data: bytes, allowed: tuple[int, ...]) -> tuple[np.ndarray, np.ndarray] | None:
    """(values (N, C) float64, lines (N,) int64 1-based file line of each row), or None.

    allowed: the column counts the table may have; another count falls back (the exact path
    says what was expected).
    """
    if _USE_C:
        return c_values(data, allowed)
    return pure_values(data, allowed)


def pure_values(data: bytes, allowed: tuple[int, ...]) -> tuple[np.ndarray, np.ndarray] | None:
    """`fast_values` by numpy array operations (the C extension left aside)."""
    try:
        return _parse_plain(data, allowed)
    except (_NotPlain, ValueError, IndexError):
        # Not the plain case; a ValueError or IndexError would be a gap in the checks above,
        # and the exact path is the authority on every file either way.
        return None


def c_values(data: bytes, allowed: tuple[int, ...]) -> tuple[np.ndarray, np.ndarray] | None:
    """`fast_values` by the C extension (`_plain`, which must be built)."""
    try:
        start, line = _c_body(data)
    except _NotPlain:
        return None
    # A line's limit as the pure path's, which counts _PAD bytes more on a block's first.
    parsed = _plain.parse(data, start, line, allowed, MAX_LINE_BYTES // 2 - _PAD)
    if parsed is None:
        return None
    values, lines, rows, ncols = parsed
    return np.frombuffer(values, np.float64).reshape(rows, ncols), np.frombuffer(lines, np.int64)


def _c_body(data: bytes) -> tuple[int, int]:
    """(the offset of the body, the count of lines before it) for the C parse, which reads
    CRLF line ends itself: the header line of names is judged by `_body_start` on the text
    up to its end alone (CRLF made LF there), without a copy of the file."""
    base = len(_BOM) if data.startswith(_BOM) else 0
    offset = _BLANKS.match(data, base).end()
    newline = data.find(b"\n", offset)
    end = len(data) if newline < 0 else newline + 1
    head = data[base:end].replace(b"\r\n", b"\n")
    if not _body_start(head):
        return base, 0
    # The header is the head's last line (a line holding a lone CR is refused above).
    return end, head.count(b"\n")


def _parse_plain(data: bytes, allowed: tuple[int, ...]) -> tuple[np.ndarray, np.ndarray]:
    data = data.removeprefix(_BOM)
    if b"\r" in data:
        data = data.replace(b"\r\n", b"\n")
    start = _body_start(data)
    if start:
        start += 1  # the body's first line is the header's next
    line = data.count(b"\n", 0, start)  # lines before the body's first
    whole = np.frombuffer(data, dtype=np.uint8)
    blocks, lines = [], []
    for begin, end in _blocks(data, start):
        u, length = _padded(data, whole, begin, end)
        parsed = _parse_block(data, u, length, begin, allowed)
        if parsed is None:
            line += data.count(b"\n", begin, end)
            continue
        values, rows, newline_count = parsed
        allowed = (values.shape[1],)  # every block as the first
        blocks.append(values)
        lines.append(rows + line)
        line += newline_count  # one too many after a last line without one: nothing follows
    if not blocks:
        raise _NotPlain
    return np.concatenate(blocks), np.concatenate(lines)


def _blocks(data: bytes, start: int):
    """(begin, end) of whole-line blocks of about BLOCK_BYTES, each beginning a line: their
    arrays stay in the cache and in memory the allocator reuses (a fresh page costs a fault,
    and a large array is many pages)."""
    while start < len(data):
        end = data.find(b"\n", start + BLOCK_BYTES)
        end = len(data) if end < 0 else end + 1
        yield start, end
        start = end


def _padded(data: bytes, whole: np.ndarray, begin: int, end: int) -> tuple[np.ndarray, int]:
    """(u, length): the block's text at u[_PAD : _PAD + length], ending with a newline, with
    _PAD bytes either side for the 8-byte words read around a field. Inside the file the
    bytes around are the file's own (a view, no copy): a word's bytes outside its field are
    masked, and the bytes scanned are the text's only."""
    if begin >= _PAD and end + _PAD <= len(data) and data[end - 1] == _NL:
        return whole[begin - _PAD : end + _PAD], end - begin
    pad = b" " * _PAD
    body = data[begin:end]
    if not body.endswith(b"\n"):
        body += b"\n"
    return np.frombuffer(pad + body + pad, dtype=np.uint8), len(body)


def _count(text: np.ndarray, byte: int) -> int:
    return int(np.count_nonzero(text == byte))


def _parse_block(
    data: bytes, u: np.ndarray, length: int, begin: int, allowed: tuple[int, ...]
) -> tuple[np.ndarray, np.ndarray, int] | None:
    """(values, 1-based line of each row within the block, the text's newlines) of a block of
    whole lines, or None
    for a block of white space only. u: the block's text padded (`_padded`); begin: its
    offset in data."""
    text = u[_PAD : _PAD + length]
    # The line before the text ends at u[_PAD - 1] (a newline, or the padding): no field
    # starts before the text, and the text's last byte, a newline, ends its last field.
    number = u[_PAD - 1 : _PAD + length] > 44  # digits, '-' and '.'; the rest is below
    edges = np.flatnonzero(number[1:] != number[:-1])
    if not edges.size:
        if data[begin : begin + length].strip():
            raise _NotPlain
        return None
    edges += _PAD
    starts, ends = edges[0::2], edges[1::2]
    newline_count, commas = _count(text, _NL), _count(text, _COMMA)
    _check_bytes(text, starts, ends, newline_count + commas)
    ncols = _column_count(data, begin, length, starts, allowed)
    after = u[ends]  # the byte after each field: a separator or a newline
    newlines, rows = _row_lines(after, text, starts, ends, ncols, newline_count)
    if np.diff(newlines, prepend=0).max() > MAX_LINE_BYTES // 2:
        raise _NotPlain
    if commas:
        _check_commas(data[begin : begin + length], after, ncols, commas)
    negative = _signs(u, starts, _count(text, _MINUS))
    point = _points(u, text, starts, ends, ncols, _count(text, _DOT))
    values = np.empty((len(rows), ncols), dtype=np.float64)
    words = np.ndarray((len(u) - 7,), dtype="<u8", buffer=u, strides=(1,))
    for column in range(ncols):
        field = slice(column, None, ncols)
        values[:, column] = _decimals(
            words, starts[field] + negative[field], ends[field], point[field], negative[field]
        )
    return values, rows, newline_count


def _check_bytes(text: np.ndarray, starts: np.ndarray, ends: np.ndarray, others: int) -> None:
    """Only the plain bytes (_PLAIN_BYTES), told by counts over the text (numpy's vector
    loops; bytes.translate and bytes.count go a byte at a time, several times slower): the
    fields' bytes lie in '-'..'9' but for '/', and the others are blanks, commas and
    newlines (others: the count of the last two)."""
    if int(text.max()) > ord("9") or _count(text, ord("/")):
        raise _NotPlain
    tabs = _count(text, ord("\t")) if int(text.min()) <= ord("\t") else 0
    between = len(text) - int((ends - starts).sum())
    if _count(text, ord(" ")) + tabs + others != between:
        raise _NotPlain  # another character: the exact path says which


def _body_start(data: bytes) -> int:
    """The offset of the header line's newline, or 0 without a header; a first line that is
    neither numbers nor a header of names is for the exact path."""
    stripped = data.lstrip(b" \t\n")
    if not stripped or stripped[:1] in b"-.0123456789":
        return 0
    offset = len(data) - len(stripped)
    end = data.find(b"\n", offset)
    end = len(data) if end < 0 else end
    line = data[offset:end].decode("latin-1")
    # Printable ASCII only (and tabs): a control or non-ASCII character, a comment or a long
    # line is for the exact path to judge.
    if not _PRINTABLE.fullmatch(line) or "#" in line or len(line) > MAX_LINE_BYTES // 2:
        raise _NotPlain
    tokens = line_tokens(line)
    if not tokens or not all(is_name(token) for token in tokens):
        raise _NotPlain
    return end


def _check_commas(body: bytes, after: np.ndarray, ncols: int, commas: int) -> None:
    """No empty field: no comma first on a line, no two commas with only blanks between.

    The layouts programs write are told from the byte after each field (`after`), without
    a pass over the bytes: a comma right after every field but a row's last (`a, b, c`), or
    after every field (`a, b, c,`), and no other comma in the text, leave no gap with two
    commas and no line starting with one. Any other placing of commas is checked over the
    bytes.
    """
    rows = len(after) // ncols
    if commas == rows * (ncols - 1) and np.all(after.reshape(rows, ncols)[:, :-1] == _COMMA):
        return
    if commas == rows * ncols and np.all(after == _COMMA):
        return
    tight = b"\n" + body.translate(None, b" \t")
    if b",," in tight or b"\n," in tight:
        raise _NotPlain


def _column_count(
    data: bytes, begin: int, length: int, starts: np.ndarray, allowed: tuple[int, ...]
) -> int:
    """The count of fields on the first line with any (the block's text is at u[_PAD:],
    data[begin:])."""
    newline = data.find(b"\n", begin + int(starts[0]) - _PAD, begin + length)
    end = _PAD + length - 1 if newline < 0 else newline - begin + _PAD
    ncols = int(np.searchsorted(starts, end))
    if ncols not in allowed or len(starts) % ncols:
        raise _NotPlain
    return ncols


def _row_lines(
    after: np.ndarray,
    text: np.ndarray,
    starts: np.ndarray,
    ends: np.ndarray,
    ncols: int,
    newline_count: int,
) -> tuple[np.ndarray, np.ndarray]:
    """(the u offsets of the text's newlines, (N,) the 1-based line of each row of `ncols`
    fields): each row on one line, one row a line (the text begins a line, so line k ends at
    newlines[k - 1]). after: the byte after each field."""
    row_ends = ends[ncols - 1 :: ncols]
    if newline_count == len(row_ends) and np.all(after[ncols - 1 :: ncols] == _NL):
        # Every row ends right at a newline and the text holds no other: the rows are its
        # lines (what programs write), known without a search per row, or for the newlines.
        return row_ends, np.arange(1, 1 + len(row_ends))
    newlines = np.flatnonzero(text == _NL) + _PAD
    first = np.searchsorted(newlines, starts[0::ncols])
    last = np.searchsorted(newlines, row_ends)
    if np.any(first != last) or np.any(np.diff(first) < 1):
        raise _NotPlain
    return newlines, first + 1


def _signs(u: np.ndarray, starts: np.ndarray, minus_count: int) -> np.ndarray:
    """(M,) bool: the fields that start with '-', followed by a digit; a '-' anywhere else
    falls back."""
    negative = u[starts] == _MINUS
    if int(np.count_nonzero(negative)) != minus_count:
        raise _NotPlain
    if minus_count and np.any(u[starts[negative] + 1] - _ZERO > 9):
        raise _NotPlain
    return negative


def _points(
    u: np.ndarray,
    text: np.ndarray,
    starts: np.ndarray,
    ends: np.ndarray,
    ncols: int,
    dot_count: int,
) -> np.ndarray:
    """(M,) offset of each field's decimal point (its end when it has none): at most one a
    field (`_decimals` checks that a digit precedes it). Fields written with a fixed count of
    decimals per column (printf) are checked without a pass over the bytes."""
    point = ends.copy()
    if dot_count == len(starts):
        for column in range(ncols):
            dot = bytes(u[starts[column] : ends[column]]).find(b".")
            point[column::ncols] = ends[column::ncols] - (ends[column] - starts[column] - dot)
        if dot_count and np.all(u[point] == _DOT):
            return point
        point = ends.copy()
    if dot_count:
        dots = np.flatnonzero(text == _DOT) + _PAD
        field = np.searchsorted(starts, dots, side="right") - 1
        if np.any(np.diff(field) == 0):
            raise _NotPlain
        point[field] = dots
    return point


def _decimals(
    words: np.ndarray,
    first: np.ndarray,
    ends: np.ndarray,
    point: np.ndarray,
    negative: np.ndarray,
) -> np.ndarray:
    """(n,) float64 of n fields: the integer digits from `first` to `point`, the fraction
    after it. words: the uint64 word at every byte offset of the text."""
    int_digits = point - first
    if int(int_digits.min()) < 1:
        # A point not after a digit (`.5`, `-.5`): every other byte of a field is a digit,
        # since a field holds at most one point and a '-' only first.
        raise _NotPlain
    frac_digits = ends - point
    frac_digits -= 1
    np.maximum(frac_digits, 0, out=frac_digits)  # a field without a point has none
    width = int(frac_digits.max())
    if int(int_digits.max()) + width > _MAX_DIGITS:
        raise _NotPlain  # below 10^16 no product wraps around; 2^53 is checked after
    mantissa = _digits_before(words, point, int_digits)
    if width:
        mantissa *= np.uint64(10**width)
        # The fraction's digits end where the field does (none read where it has none).
        fraction = _digits_before(words, ends, frac_digits)
        if int(frac_digits.min()) < width:
            fraction *= _POWERS[width - frac_digits]  # `5` of width 3 is 500
        mantissa += fraction
    if int(mantissa.max()) >= _EXACT_MANTISSA:
        raise _NotPlain
    values = mantissa.astype(np.float64)
    values /= 10.0**width
    return np.negative(values, out=values, where=negative)


def _digits_before(words: np.ndarray, end: np.ndarray, digits: np.ndarray) -> np.ndarray:
    """(n,) uint64: the `digits` (≤ 16) bytes before each `end` as an integer. A column
    printed with one count of digits (a timestamp's integer part, a fixed fraction) takes
    one mask for all its fields instead of one each."""
    fewest, most = int(digits.min()), int(digits.max())
    if fewest == most:
        value = _eight(words[end - 8], _DIGITS_HIGH[min(most, 8)])
        if most > 8:
            high = _eight(words[end - 16], _DIGITS_HIGH[most - 8])
            high *= np.uint64(10**8)
            value += high
        return value
    value = _eight(words[end - 8], _DIGITS_HIGH[np.minimum(digits, 8)])
    if most > 8:
        high = _eight(words[end - 16], _DIGITS_HIGH[np.maximum(digits - 8, 0)])
        high *= np.uint64(10**8)
        value += high
    return value


def _eight(word: np.ndarray, keep: np.ndarray | np.uint64) -> np.ndarray:
    """The ASCII digits of each little-endian word (changed in place) as an integer, its
    first byte in memory the most significant, the bytes outside `keep` read as 0. Each step
    joins neighbouring digit groups with one multiply and one shift: (w * (10 * 2^8 + 1))
    >> 8 is 10 * w + (w >> 8), each byte's digit times ten plus the next byte's."""
    word &= keep  # each kept byte's low four bits: an ASCII digit's value
    word *= np.uint64(10 * 2**8 + 1)
    word >>= np.uint64(8)
    word &= np.uint64(0x00FF00FF00FF00FF)
    word *= np.uint64(100 * 2**16 + 1)
    word >>= np.uint64(16)
    word &= np.uint64(0x0000FFFF0000FFFF)
    word *= np.uint64(10000 * 2**32 + 1)
    word >>= np.uint64(32)
    return word
