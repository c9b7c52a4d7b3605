"""The archive bounds of `scoring.engine.uploads.check_archive`, which the form, the API and
the client share: the same ratio and size bounds for every archive kind, counted while a tar
streams, and a zip's member count read from its end records before any entry is built.

Hostile archives are built at test time (tests/corpus/generate.py) and checked in a process of
their own, whose peak memory is measured (`benchmarks/archives.py`, which prints the figures).
"""

from __future__ import annotations

import bz2
import gzip
import io
import lzma
import struct
import tarfile
import zipfile
import zlib

import numpy as np
import pytest

from benchmarks.archives import measure
from scoring.engine import uploads
from scoring.engine.uploads import UploadRefused, check_archive
from tests.corpus import generate

MB = 1024 * 1024
GIB = 1024 * MB
# Far above what a bounded check allocates (under 1 MiB), far below what building the entries
# of 320,000 members takes (130 MiB; a million: 400 MiB) or holding a decompressed bomb.
MEMORY_BOUND_MB = 50
BOMB = "unpacks to more than 200× its size (a bomb?)"


def _gz(data: bytes) -> bytes:
    return gzip.compress(data, mtime=0)


COMPRESSORS = {"gz": _gz, "bz2": bz2.compress, "xz": lzma.compress}


def _tar(members: dict[str, bytes], compress=None) -> bytes:
    buffer = io.BytesIO()
    with tarfile.open(fileobj=buffer, mode="w", format=tarfile.GNU_FORMAT) as archive:
        for name, content in members.items():
            info = tarfile.TarInfo(name)
            info.size = len(content)
            archive.addfile(info, io.BytesIO(content))
    data = buffer.getvalue()
    return compress(data) if compress else data


def _measured(tmp_path, data: bytes, **limits):
    path = tmp_path / "archive"
    path.write_bytes(data)
    result = measure(path, **limits)
    print(f"\n{len(data) / MB:.2f} MB: {result.seconds:.3f} s, +{result.peak_mb:.1f} MiB")
    return result


@pytest.mark.parametrize("kind", COMPRESSORS)
def test_a_tar_bomb_is_refused_at_the_ratio_without_being_decompressed(tmp_path, kind):
    bomb = generate.tar_bomb(COMPRESSORS[kind], GIB)
    assert len(bomb) < 2 * MB

    result = _measured(tmp_path, bomb)

    assert result.reason == f"archive:1: {BOMB}"
    assert result.peak_mb < MEMORY_BOUND_MB


@pytest.mark.parametrize(
    "archive",
    [
        pytest.param(lambda: generate.zip64_with_members(1_000_000), id="zip64"),
        pytest.param(lambda: generate.zip_with_wrapped_count(320_000), id="plain-count-wrapped"),
    ],
)
def test_a_zip_listing_too_many_members_is_refused_before_any_entry_is_built(tmp_path, archive):
    result = _measured(tmp_path, archive())

    assert result.reason == "archive:1: more than 20000 members"
    assert result.peak_mb < MEMORY_BOUND_MB


def test_a_zip_whose_member_list_is_too_big_is_refused_before_it_is_read():
    data = generate.zip_central_directory_too_big()
    with pytest.raises(UploadRefused) as refused:
        check_archive(data, "output.zip")
    assert refused.value.reason == "its member list takes more than 16777216 bytes"


def test_the_zip64_end_record_is_where_the_count_is_read():
    """65,536 members are more than a plain end record can count: the ZIP64 one says so."""
    data = generate.zip64_with_members(0x10000)
    assert zipfile.ZipFile(io.BytesIO(data)).infolist()[0].filename == "a.txt"
    with pytest.raises(UploadRefused, match="more than 20000 members"):
        check_archive(data, "output.zip")


@pytest.mark.parametrize("kind", COMPRESSORS)
def test_a_tar_is_stopped_at_the_unpacked_limit_whatever_its_headers_claim(kind):
    """A GNU long-name header of 9 MiB is no member's size, and incompressible: only the
    running count of unpacked bytes stops it."""
    name = np.random.default_rng(1).integers(1, 256, 9 * MB, dtype=np.uint8).tobytes()
    info = tarfile.TarInfo("././@LongLink")
    info.type = tarfile.GNUTYPE_LONGNAME
    info.size = len(name)
    header = info.tobuf(tarfile.GNU_FORMAT) + name + bytes(-len(name) % 512)
    data = COMPRESSORS[kind](header + _tar({"output/README.md": b"# output\n"}))

    with pytest.raises(UploadRefused) as refused:
        check_archive(data, "output.tar", max_unpacked=8 * MB)
    assert refused.value.reason == f"unpacks to more than {8 * MB} bytes"


@pytest.mark.parametrize("kind", COMPRESSORS)
def test_a_tar_of_many_small_files_compressing_past_the_ratio_is_accepted(kind):
    """1,000 one-line files: headers and padding compress up to 450:1, but 1 MB is no bomb."""
    files = {f"output/{i:04d}.txt": f"{i} 0.1 0.2 0.3\n".encode() for i in range(1000)}
    data = _tar(files, COMPRESSORS[kind])
    checked = check_archive(data, "output.tar")
    assert checked.detail["members"] == 1000


def test_a_zip_member_of_a_few_zeros_is_no_bomb():
    """The ratio counts from RATIO_FREE_BYTES on, for a zip's members as for a tar's stream."""
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", compression=zipfile.ZIP_DEFLATED) as archive:
        archive.writestr("output/zeros.bin", bytes(uploads.RATIO_FREE_BYTES))
    info = zipfile.ZipFile(buffer).infolist()[0]
    assert info.file_size / info.compress_size > uploads.MAX_COMPRESSION_RATIO

    assert check_archive(buffer.getvalue(), "output.zip").detail["members"] == 1


def test_members_that_claim_more_than_the_file_holds_are_a_bomb():
    """Overlapping members each claim 150:1 of a compressed size the file does not have."""
    data = bytearray(
        generate._zip({"a.bin": b"x" * 64, "b.bin": b"y" * 64}, compression=zipfile.ZIP_STORED)
    )
    offset = data.find(b"PK\x01\x02")
    while offset >= 0:
        struct.pack_into("<II", data, offset + 20, MB, 150 * MB)
        offset = data.find(b"PK\x01\x02", offset + 4)
    with pytest.raises(UploadRefused) as refused:
        check_archive(bytes(data), "output.zip")
    assert refused.value.reason == BOMB


def test_a_tar_read_from_a_file_is_checked_as_its_bytes(tmp_path):
    """The check takes an open file too (an upload kept on disk), read from its start."""
    path = tmp_path / "bomb.tar.gz"
    path.write_bytes(generate.tar_bomb(_gz, 64 * MB))
    with path.open("rb") as file:
        file.read(10)
        with pytest.raises(UploadRefused, match=r"200× its size"):
            check_archive(file, "bomb.tar.gz")


def test_an_xz_tar_that_asks_for_a_huge_dictionary_is_refused():
    """The dictionary size is in the xz block header (here patched to 1 GiB): the decoder
    would allocate it whatever the data, so it is bounded like any other memory."""
    data = bytearray(lzma.compress(_tar({"output/README.md": b"# output\n"})))
    header = 12  # the block header follows the 12-byte stream header
    size = (data[header] + 1) * 4
    assert data[header + 2 : header + 5] == b"\x21\x01\x16"  # LZMA2, 1 property: 8 MiB
    data[header + 4] = 36  # 2 << (36 // 2 + 11): 1 GiB
    struct.pack_into("<I", data, header + size - 4, zlib.crc32(data[header : header + size - 4]))
    assert lzma.decompress(bytes(data))  # a valid xz stream, for an unbounded decoder

    with pytest.raises(UploadRefused) as refused:
        check_archive(bytes(data), "output.tar.xz")
    assert refused.value.reason.startswith("not a readable tar archive (Memory usage limit")


def test_a_document_of_many_angle_brackets_is_judged_at_once():
    # `<[^>]*\son…=` tried every `<` to the end of a text of `<` without `>`: 20 KB took
    # 4.4 s, these 300 KB about 16 minutes. The handler after them is still found, on its line.
    brackets = b"<" * 300_000
    assert uploads.check_document(brackets + b"\nplain text\n", "notes.txt") is not None
    with pytest.raises(UploadRefused) as refused:
        uploads.check_document(brackets + b"\n\n<a onclick=run()>x</a>\n", "notes.txt")
    assert str(refused.value) == (
        "notes.txt:3: scripts and embedded objects are not accepted in documents"
    )
