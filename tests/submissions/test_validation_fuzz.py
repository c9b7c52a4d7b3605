"""Fuzzing the portal's own upload checks: whatever the bytes, a check accepts or refuses.

`submissions.validation` judges documents and archives by their bytes before anything is
stored; `groundtruth.parsing` reads a curator's ground-truth file. Nothing may escape them but
`FormatError` (zipfile, tarfile, gzip, lzma and bz2 raise a zoo of their own exceptions, and a
leak would be a 500 in the form and the API). The engine's readers are fuzzed in
tests/engine/test_readers_fuzz.py; here they are reached through the portal's entry points.
"""

from __future__ import annotations

import bz2
import gzip
import io
import lzma
import tarfile
import zipfile

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from groundtruth.models import GroundTruthKind
from groundtruth.parsing import parse
from scoring.engine import uploads
from scoring.engine.errors import FormatError
from scoring.engine.uploads import safe_display_name
from submissions import validation
from submissions.models import ARCHIVE_ITEMS, DOCUMENT_ITEMS, Item

FUZZ = settings(
    max_examples=150,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
NAME = "upload.bin"
# Generated zips may repeat a member name; zipfile warns, and the checker must cope.
pytestmark = pytest.mark.filterwarnings("ignore:Duplicate name:UserWarning")

member_names = st.one_of(
    st.sampled_from(
        ["a.txt", "dir/b.csv", "../up.txt", "/etc/passwd", "C:\\x", "inner.zip", "d/", "x\x00y",
         "..", "a/../../b", "\u202egnp.exe", "é.txt", "", "a" * 300]
    ),
    st.text(min_size=0, max_size=20),
)  # fmt: skip
member_bytes = st.one_of(st.binary(max_size=200), st.just(b"0" * 50_000))


@st.composite
def zips(draw: st.DrawFn) -> bytes:
    """A zip written by zipfile, then maybe cut short or with bytes overwritten."""
    buffer = io.BytesIO()
    method = draw(st.sampled_from([zipfile.ZIP_STORED, zipfile.ZIP_DEFLATED, zipfile.ZIP_BZIP2]))
    with zipfile.ZipFile(buffer, "w", compression=method) as archive:
        for _ in range(draw(st.integers(0, 4))):
            info = zipfile.ZipInfo(draw(member_names) or "x")
            if draw(st.booleans()):
                info.external_attr = draw(st.sampled_from([0o120777, 0o100644, 0o060644])) << 16
            info.compress_type = method
            archive.writestr(info, draw(member_bytes))
    return draw(damaged(buffer.getvalue()))


@st.composite
def tars(draw: st.DrawFn) -> bytes:
    """A tar (maybe gz/bz2/xz) with files, links and devices, then maybe damaged."""
    buffer = io.BytesIO()
    with tarfile.open(fileobj=buffer, mode="w", format=tarfile.GNU_FORMAT) as archive:
        for _ in range(draw(st.integers(0, 4))):
            info = tarfile.TarInfo(draw(member_names))
            info.type = draw(
                st.sampled_from([tarfile.REGTYPE, tarfile.DIRTYPE, tarfile.SYMTYPE,
                                 tarfile.LNKTYPE, tarfile.CHRTYPE, tarfile.FIFOTYPE])
            )  # fmt: skip
            payload = draw(member_bytes) if info.type == tarfile.REGTYPE else b""
            info.size = len(payload)
            info.linkname = draw(st.sampled_from(["", "/etc/passwd", "../x"]))
            archive.addfile(info, io.BytesIO(payload))
    data = buffer.getvalue()
    compress = draw(st.sampled_from([None, gzip.compress, bz2.compress, lzma.compress]))
    return draw(damaged(compress(data) if compress else data))


def damaged(data: bytes) -> st.SearchStrategy[bytes]:
    """The file as written, cut short, or with a few bytes overwritten."""

    @st.composite
    def damage(draw: st.DrawFn) -> bytes:
        kind = draw(st.sampled_from(["intact", "cut", "overwrite"]))
        if kind == "cut" and data:
            return data[: draw(st.integers(0, len(data) - 1))]
        if kind == "overwrite" and data:
            out = bytearray(data)
            for _ in range(draw(st.integers(1, 4))):
                out[draw(st.integers(0, len(out) - 1))] = draw(st.integers(0, 255))
            return bytes(out)
        return data

    return damage()


documents = st.one_of(
    st.binary(max_size=300),
    st.lists(
        st.sampled_from(
            ["%PDF-1.4\n", "%%EOF\n", "/JavaScript", "/J#61vaScript", "/OpenAction", "<script>",
             "<svg onload=alert(1)>", "<!doctype html>", "\ufeff", "javascript:", "text ", "\n",
             "\x00", "\xff\xfe", "# Title\n", "<p onclick = x>", "é", "\r\n"]
        ),
        max_size=12,
    ).map(lambda parts: "".join(parts).encode("utf-8", "surrogatepass")),
)  # fmt: skip


def refuses_only_with_format_error(check, data: bytes) -> None:
    try:
        result = check(data, NAME)
    except FormatError as error:
        assert error.file == NAME
        assert isinstance(error.line, int) and error.line >= 1
        assert error.reason
        return
    assert isinstance(result, uploads.Checked)
    assert result.content_type


@FUZZ
@given(data=documents)
def test_check_document_raises_only_format_error(data):
    refuses_only_with_format_error(uploads.check_document, data)


@FUZZ
@given(data=st.one_of(zips(), tars(), st.binary(max_size=600)))
def test_check_archive_raises_only_format_error(data):
    refuses_only_with_format_error(validation.check_archive, data)


@FUZZ
@given(data=zips())
def test_an_accepted_zip_has_only_safe_regular_members(data):
    try:
        validation.check_archive(data, NAME)
    except FormatError:
        return
    # Independently of the checker: every member is a plain relative path with no link.
    for info in zipfile.ZipFile(io.BytesIO(data)).infolist():
        assert not info.filename.startswith(("/", "\\"))
        assert ".." not in info.filename.replace("\\", "/").split("/")
        assert (info.external_attr >> 16) & 0o170000 != 0o120000


@FUZZ
@given(data=tars())
def test_an_accepted_tar_has_no_links_devices_or_escapes(data):
    try:
        validation.check_archive(data, NAME)
    except FormatError:
        return
    with tarfile.open(fileobj=io.BytesIO(data)) as archive:
        for member in archive.getmembers():
            assert member.isfile() or member.isdir()
            assert not member.name.startswith("/")
            assert ".." not in member.name.split("/")


ALL_ITEMS = sorted(DOCUMENT_ITEMS | ARCHIVE_ITEMS | {Item.FEATURES, Item.ASSOCIATIONS,
                                                     Item.TRAJECTORY, Item.REC})  # fmt: skip


@pytest.mark.parametrize("item", ALL_ITEMS)
@FUZZ
@given(data=st.one_of(st.binary(max_size=300), documents, zips()))
def test_check_item_raises_only_format_error(item, data):
    refuses_only_with_format_error(lambda d, n: validation.check_item(item, d, n), data)


@pytest.mark.parametrize(
    ("item", "data", "reason"),
    [
        (Item.TRAJECTORY, "1235640000.0 1 2 {digits}\n", "field 4 is not a number"),
        (Item.FEATURES, "1 2.0 {digits}\n", "field 3 is not a number"),
        (Item.REC, "1.5 {digits}\n", "field 2 is not a number"),
    ],
)
def test_a_field_of_many_digits_and_a_letter_is_refused_by_check_item(item, data, reason):
    # The number pattern once split a run of digits in n ways before refusing it: 10,000
    # digits took 11 s as a trajectory, 40,000 minutes.
    upload = data.format(digits="0" * 40_000 + "x").encode()
    with pytest.raises(FormatError) as refused:
        validation.check_item(item, upload, NAME)
    assert (refused.value.file, refused.value.line) == (NAME, 1)
    assert refused.value.reason.startswith(f"{reason}: '000000")


def test_a_zip_with_a_member_of_zeros_is_refused_as_a_trajectory_at_once():
    # The input behind a 189 s run of the fuzz test above: a stored member whose name ends in
    # white space, so that its 50,000 zeros start a token of the first line (114 s before).
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w") as archive:
        archive.writestr(zipfile.ZipInfo("x "), b"0" * 50_000)
    with pytest.raises(FormatError) as refused:
        validation.check_item(Item.TRAJECTORY, buffer.getvalue(), NAME)
    assert (refused.value.line, refused.value.reason) == (
        1,
        "not a plain text file (UTF-16 or binary content); save it as UTF-8 text",
    )


@FUZZ
@given(data=st.binary(max_size=300))
def test_check_localization_run_raises_only_format_error(data):
    refuses_only_with_format_error(validation.check_localization_run, data)


@pytest.mark.parametrize("kind", GroundTruthKind.values)
@FUZZ
@given(
    data=st.one_of(
        st.binary(max_size=300),
        st.lists(
            st.sampled_from(["1", "2.5", "-3", "nan", "1e999", ",", " ", "\n", "#", "x", "\r\n"]),
            max_size=60,
        ).map(lambda parts: "".join(parts).encode()),
    )
)
def test_ground_truth_parse_raises_only_format_error(kind, data):
    try:
        parsed = parse(kind, data, name=NAME)
    except FormatError as error:
        assert error.file == NAME and error.reason
        return
    assert len(parsed) > 0


BIDI_AND_CONTROLS = set("\u202a\u202b\u202c\u202d\u202e\u2066\u2067\u2068\u2069\u200e\u200f")


@FUZZ
@given(name=st.text(max_size=400))
def test_safe_display_name_shows_no_path_no_controls_no_bidi(name):
    shown = safe_display_name(name)
    assert 1 <= len(shown) <= 120
    assert "/" not in shown and "\\" not in shown
    assert all(ch.isprintable() for ch in shown)
    assert not (set(shown) & BIDI_AND_CONTROLS)
