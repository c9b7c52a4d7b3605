"""The corpus entries too big or too hostile to commit: built at test time, once per session.

Each function returns the file's bytes; `materialize` writes them into the session's cache
folder (so a 100 MB body is built once, however many channels submit it) and reads them back.
Archives are built here too, with exact control over member names, types and headers, which
a committed binary would hide from the reader.
"""

from __future__ import annotations

import io
import struct
import tarfile
import zipfile
from collections.abc import Callable
from pathlib import Path

MB = 1024 * 1024
# The small tables (features, associations, REC) are capped at SUBMISSION_TABLE_MAX_BYTES
# (8 MiB): their big entries stay below it, so that their content is what is refused.
REC_ROWS = 700_000


# --------------------------------------------------------------------------------------------
# Big data files


def trajectory_100mb_single_line() -> bytes:
    """100 MB of valid-looking poses without one line end: one record the size of a file."""
    pose = b"1235640000.0 0.1 0.2 0.3 "
    return pose * (100 * MB // len(pose))


def features_7mb_single_line() -> bytes:
    """The same for features (below their 8 MiB cap), read without format detection."""
    feature = b"1 0.5 0.5 "
    return feature * (7 * MB // len(feature))


def rec_700k_rows() -> bytes:
    """700,000 REC lines (8 days at one a second, just below the 8 MiB cap), the very last one
    going back in time."""
    body = " 1\n".join(map(str, range(REC_ROWS - 1))) + " 1\n"
    return body.encode() + f"{REC_ROWS - 1} 0.5\n".encode()


def document_over_the_size_cap() -> bytes:
    """Plain text one byte above the document limit: refused by its size before it is read.
    Django is imported here, not at the top: the engine's tests import this module without it."""
    from django.conf import settings

    return b"a" * (settings.SUBMISSION_DOCUMENT_MAX_BYTES + 1)


# --------------------------------------------------------------------------------------------
# Archives


def _zip(members: dict[str, bytes], *, compression: int = zipfile.ZIP_DEFLATED) -> bytes:
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", compression=compression) as archive:
        for name, content in members.items():
            archive.writestr(zipfile.ZipInfo(name), content, compress_type=compression)
    return buffer.getvalue()


def _tar(members: list[tarfile.TarInfo | tuple[str, bytes]], mode: str = "w:gz") -> bytes:
    buffer = io.BytesIO()
    with tarfile.open(fileobj=buffer, mode=mode, format=tarfile.GNU_FORMAT) as archive:
        for member in members:
            if isinstance(member, tarfile.TarInfo):
                archive.addfile(member)
            else:
                name, content = member
                info = tarfile.TarInfo(name)
                info.size = len(content)
                archive.addfile(info, io.BytesIO(content))
    return buffer.getvalue()


def _special(name: str, kind: bytes, linkname: str = "") -> tarfile.TarInfo:
    info = tarfile.TarInfo(name)
    info.type = kind
    info.linkname = linkname
    return info


README = b"# Full output\n\nOne pose a line.\n"


def zip_slip() -> bytes:
    return _zip({"output/README.md": README, "../../etc/cron.d/evil": b"* * * * * root sh\n"})


def zip_absolute_path() -> bytes:
    return _zip({"/etc/passwd": b"root:x:0:0::/root:/bin/sh\n"})


def zip_windows_drive() -> bytes:
    return _zip({"C:\\Windows\\evil.txt": b"x\n"})


def zip_backslash_slip() -> bytes:
    return _zip({"output\\..\\..\\evil.txt": b"x\n"})


def zip_symlink() -> bytes:
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w") as archive:
        info = zipfile.ZipInfo("output/passwd")
        info.external_attr = 0o120777 << 16  # a symbolic link, as Info-ZIP stores one
        archive.writestr(info, "/etc/passwd")
    return buffer.getvalue()


def zip_bomb() -> bytes:
    """One member of 50 MB of zeros, deflated about 1000:1."""
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED, compresslevel=9) as archive:
        archive.writestr("zeros.bin", bytes(50 * MB))
    return buffer.getvalue()


def zip_overlapping_claims() -> bytes:
    """Central-directory entries that claim 3.5 GB each at a ratio below the bomb threshold
    (as overlapping-file bombs do): only the total unpacked size gives it away."""
    data = _zip({f"part{i}.bin": b"x" * 64 for i in range(2)}, compression=zipfile.ZIP_STORED)
    out = bytearray(data)
    claimed, compressed = 3_500 * MB, 20 * MB
    offset = out.find(b"PK\x01\x02")
    while offset >= 0:
        struct.pack_into("<II", out, offset + 20, compressed, claimed)
        offset = out.find(b"PK\x01\x02", offset + 4)
    return bytes(out)


def zip_nested_by_name() -> bytes:
    return _zip({"output/README.md": README, "output/more.zip": _zip({"a.txt": b"a\n"})})


def zip_nested_disguised() -> bytes:
    """An archive inside, under a text file's name: found by its magic bytes."""
    return _zip({"output/README.md": README, "output/log.txt": _zip({"a.txt": b"a\n"})})


def zip_encrypted() -> bytes:
    out = bytearray(_zip({"secret.txt": b"x\n"}, compression=zipfile.ZIP_STORED))
    for signature, flag_offset in ((b"PK\x03\x04", 6), (b"PK\x01\x02", 8)):
        offset = out.find(signature)
        struct.pack_into("<H", out, offset + flag_offset, 0x1)
    return bytes(out)


def zip_empty() -> bytes:
    return _zip({})


def zip_truncated() -> bytes:
    data = _zip({"output/README.md": README * 50})
    return data[: len(data) // 2]


def zip_too_many_members() -> bytes:
    from scoring.engine.uploads import MAX_ARCHIVE_MEMBERS

    return _zip(
        {f"output/{i:05d}.txt": b"" for i in range(MAX_ARCHIVE_MEMBERS + 1)},
        compression=zipfile.ZIP_STORED,
    )


def _listing(members: int) -> tuple[bytes, bytes]:
    """One empty file's local header, and a central directory listing it `members` times
    (a zip's listing is read from its central directory alone)."""
    name = b"a.txt"
    local = struct.pack("<4s2B4HL2L2H", b"PK\x03\x04", 20, 0, 0, 0, 0, 0, 0, 0, 0, len(name), 0)
    entry = struct.pack(
        "<4s4B4HL2L5H2L", b"PK\x01\x02", 20, 3, 20, 0, 0, 0, 0, 0, 0, 0, 0, len(name), 0,
        0, 0, 0, 0, 0,
    )  # fmt: skip
    return local + name, (entry + name) * members


def zip64_with_members(members: int) -> bytes:
    """A ZIP64 archive listing `members` empty files: its count is in the ZIP64 end record
    (the plain one says 0xFFFF), as any writer stores more than 65,535 members."""
    local, directory = _listing(members)
    record = struct.pack(
        "<4sQ2H2L4Q", b"PK\x06\x06", 44, 45, 45, 0, 0, members, members, len(directory),
        len(local),
    )  # fmt: skip
    locator = struct.pack("<4sLQL", b"PK\x06\x07", 0, len(local) + len(directory), 1)
    end = struct.pack("<4s4H2LH", b"PK\x05\x06", 0, 0, 0xFFFF, 0xFFFF, 0xFFFFFFFF, 0xFFFFFFFF, 0)
    return local + directory + record + locator + end


def zip_with_wrapped_count(members: int) -> bytes:
    """A plain zip listing `members` empty files whose end record holds the count modulo
    65,536 (as writers without ZIP64 store it): only the member list tells the truth."""
    local, directory = _listing(members)
    count = members % 0x10000
    end = struct.pack("<4s4H2LH", b"PK\x05\x06", 0, 0, count, count, len(directory), len(local), 0)
    return local + directory + end


def zip64_too_many_members() -> bytes:
    return zip64_with_members(100_000)


def zip_count_wraps() -> bytes:
    return zip_with_wrapped_count(70_000)


def zip_central_directory_too_big() -> bytes:
    """300 members with 60 kB comments: a 17 MiB member list for a handful of files."""
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", compression=zipfile.ZIP_STORED) as archive:
        for i in range(300):
            info = zipfile.ZipInfo(f"output/{i:03d}.txt")
            info.comment = b"c" * 60_000
            archive.writestr(info, b"1 0 0 0\n")
    return buffer.getvalue()


def tar_bomb(compress: Callable[[bytes], bytes], unpacked: int = 1024 * MB) -> bytes:
    """A tar of one member of `unpacked` zeros, as concatenated compressed streams (gzip
    members, bzip2 and xz streams are read one after the other): built in a second, a few kB
    to 1 MB on disk, `unpacked` bytes once decompressed."""
    chunk = 8 * MB
    info = tarfile.TarInfo("output/zeros.bin")
    info.size = unpacked
    first = compress(info.tobuf(tarfile.GNU_FORMAT) + bytes(chunk))
    return first + compress(bytes(chunk)) * (unpacked // chunk - 1) + compress(bytes(1024))


def tar_gz_bomb() -> bytes:
    import gzip

    return tar_bomb(lambda data: gzip.compress(data, mtime=0))


def tar_bz2_bomb() -> bytes:
    import bz2

    return tar_bomb(bz2.compress)


def tar_xz_bomb() -> bytes:
    import lzma

    return tar_bomb(lzma.compress)


def tar_slip() -> bytes:
    return _tar([("output/README.md", README), ("output/../../../etc/evil", b"x\n")])


def tar_absolute_path() -> bytes:
    return _tar([("/etc/evil", b"x\n")])


def tar_symlink() -> bytes:
    return _tar([("output/README.md", README), _special("output/key", tarfile.SYMTYPE, "/root")])


def tar_hardlink() -> bytes:
    return _tar([_special("output/shadow", tarfile.LNKTYPE, "/etc/shadow")])


def tar_device() -> bytes:
    return _tar([_special("output/sda", tarfile.BLKTYPE)])


def tar_fifo() -> bytes:
    return _tar([_special("output/pipe", tarfile.FIFOTYPE)], mode="w")


def tar_nested_by_name() -> bytes:
    return _tar([("output/README.md", README), ("output/inner.tar.gz", _tar([("a", b"a")]))])


def tar_nested_disguised() -> bytes:
    return _tar([("output/README.md", README), ("output/poses.txt", _tar([("a", b"a")]))])


def gzip_of_text() -> bytes:
    import gzip

    return gzip.compress(b"1 0 0 0\n2 0.1 0 0\n", mtime=0)


def tar_truncated() -> bytes:
    data = _tar([("output/README.md", README * 200)], mode="w")
    return data[:700]


def sle_zip_slip() -> bytes:
    return _zip({"../DemoOffice_2026-01-05b/1767605410.178020.csv": b"1767605410.2 0 0 0\n"})


def sle_tar_gz() -> bytes:
    return _tar([("DemoOffice_2026-01-05b/1767605410.178020.csv", b"1767605410.2 0 0 0\n")])


def sle_zip_nested() -> bytes:
    return _zip({"DemoOffice_2026-01-05b/runs.zip": _zip({"a.csv": b"1 0 0 0\n"})})


# --------------------------------------------------------------------------------------------


GENERATORS: dict[str, Callable[[], bytes]] = {
    name: function
    for name, function in globals().items()
    if callable(function)
    and getattr(function, "__module__", None) == __name__
    and not name.startswith("_")
    and name != "materialize"
}


def materialize(generator: str, folder: Path) -> bytes:
    """The generated file's bytes, built into `folder` on first use and read back after."""
    path = folder / generator
    if not path.exists():
        content = GENERATORS[generator]()
        partial = path.with_suffix(".partial")
        partial.write_bytes(content)
        partial.rename(path)
        return content
    return path.read_bytes()
