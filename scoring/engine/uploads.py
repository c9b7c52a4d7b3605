"""Content checks of a BS's documents and archives, judged by their bytes: pure, no Django.

The portal (`submissions/validation.py`) and the command-line client (`rawseeds_client`) run
these same functions, so `rawseeds-portal validate` refuses exactly what an upload would be
refused for, with the same reason. Documents must be PDF or plain UTF-8 text/Markdown, never by
their name or a content type. Archives (items 6 and 7) are inspected without extracting
anything: member count, unpacked size, compression ratio, and every member's path and type.
What only the server knows (its size limits, set by its settings) is passed in or left to it.

`safe_display_name` is how every channel shows a submitter's file name.
"""

from __future__ import annotations

import _compression
import bz2
import gzip
import io
import lzma
import re
import struct
import tarfile
import zipfile
import zlib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import PurePosixPath
from typing import BinaryIO

from scoring.engine.errors import FormatError

# Bidirectional embeddings, overrides, isolates and marks: they make `gpj.exe` look like
# `exe.jpg` in a page or an error message.
BIDI_CONTROLS = frozenset("\u202a\u202b\u202c\u202d\u202e\u2066\u2067\u2068\u2069\u200e\u200f")
MAX_SHOWN = 120


def safe_display_name(name: str) -> str:
    """The submitter's file name, for display only: no path, no control or bidi characters."""
    base = name.replace("\\", "/").rsplit("/", 1)[-1]
    cleaned = "".join(ch for ch in base if ch.isprintable() and ch not in BIDI_CONTROLS)
    cleaned = cleaned.strip() or "upload"
    return cleaned[:MAX_SHOWN]


# Every archive kind is held to the same bounds, counted while it is read (never after a full
# decompression): unpacked bytes at most MAX_COMPRESSION_RATIO times the compressed bytes read
# so far (a zip: its members' compressed sizes, never more than the file's size), and at most
# the unpacked limit in all.
MAX_COMPRESSION_RATIO = 200
# Below this many unpacked bytes no ratio makes a bomb: a tar's headers and zero padding
# compress 100 to 450 times (1,000 one-line files: 1 MB in 2.3 kB of bzip2), and reading a few
# MiB costs milliseconds.
RATIO_FREE_BYTES = 4 * 1024 * 1024
MAX_ARCHIVE_MEMBERS = 20_000
# A zip's central directory is read whole and becomes one object per entry: bounded before
# it is read (about 800 bytes an entry at the member limit).
MAX_CENTRAL_DIRECTORY_BYTES = 16 * 1024 * 1024
# An xz stream names the dictionary its decoder allocates (up to 4 GiB): `xz -9` needs 65 MiB.
MAX_XZ_DECODER_BYTES = 128 * 1024 * 1024
# The portal's default SUBMISSION_ARCHIVE_MAX_UNPACKED_BYTES (a server may set another).
MAX_UNPACKED_BYTES = 4 * 1024 * 1024 * 1024
NESTED_ARCHIVE_SUFFIXES = (".zip", ".tar", ".tgz", ".gz", ".bz2", ".xz", ".7z", ".rar", ".tbz2")
# `<[^<>]*`, not `<[^>]*`: the same documents match (from the last `<` before the handler),
# but in linear time; `<[^>]*` tried every `<` to the end of a text of `<` without `>` (20 KB
# of them took 4.4 s).
_ACTIVE_CONTENT = re.compile(
    rb"<\s*(script|iframe|object|embed)\b|javascript:|<[^<>]*\son[a-z]+\s*=", re.IGNORECASE
)
_PDF_NAME_ESCAPE = re.compile(rb"#([0-9A-Fa-f]{2})")
_MARKUP_START = re.compile(rb"\A\s*<(!doctype|html|svg|\?xml|script|body|head)\b", re.IGNORECASE)
_PDF_ACTIVE = re.compile(rb"/(JavaScript|JS|Launch|EmbeddedFile|OpenAction)\b")
# A PDF's streams hold compressed bytes; outside them a PDF is text, where HTML has no place
# (an HTML/PDF polyglot is HTML to a browser that sniffs it).
_PDF_STREAM = re.compile(rb"stream\r?\n.*?endstream", re.DOTALL)
_PDF_MARKUP = re.compile(
    rb"<\s*(script|html|svg|iframe|object|embed|body)\b|javascript:", re.IGNORECASE
)
# What an archive starts with, whatever its name (a member that is one is a nested archive).
_ARCHIVE_MAGIC = re.compile(
    rb"\APK\x03\x04|\APK\x05\x06|\A\x1f\x8b|\ABZh[1-9]1AY&SY|\A\xfd7zXZ\x00"
    rb"|\A7z\xbc\xaf\x27\x1c|\ARar!\x1a\x07",
)
_SNIFF_BYTES = 264  # enough for a tar header's "ustar" at offset 257
# A tar is read in chunks this big: the bounds are checked after each (so a bomb stops within
# one), and a tar of GiBs is not read through in a million small Python calls.
_TAR_READ_BYTES = 1024 * 1024
_UNREADABLE = (
    zipfile.BadZipFile,
    zlib.error,
    EOFError,
    OSError,
    RuntimeError,
    ValueError,
    NotImplementedError,
)


@dataclass(frozen=True)
class Checked:
    """What a check found out about a file: the content type it really has."""

    content_type: str
    detail: dict[str, object]


class UploadRefused(FormatError):
    """A document or archive that is refused (same shape as the readers' FormatError)."""


def _refuse(name: str, reason: str, line: int = 1) -> UploadRefused:
    return UploadRefused(reason, file=name, line=line)


def check_document(data: bytes, name: str) -> Checked:
    """PDF, or plain UTF-8 text / Markdown without markup that would run in a browser."""
    if data.startswith(b"%PDF-"):
        if b"%%EOF" not in data[-2048:]:
            raise _refuse(name, "a PDF must end with %%EOF: the file is truncated or not a PDF")
        # PDF names may spell letters as #xx escapes (/J#61vaScript is /JavaScript).
        active = _PDF_ACTIVE.search(
            _PDF_NAME_ESCAPE.sub(lambda m: bytes.fromhex(m[1].decode()), data)
        )
        if active:
            raise _refuse(name, f"the PDF carries active content ({active.group(0).decode()})")
        markup = _PDF_MARKUP.search(_PDF_STREAM.sub(b"", data))
        if markup:
            raise _refuse(name, "the PDF carries HTML markup that a browser would run")
        return Checked("application/pdf", {})
    if b"\x00" in data or data.startswith((b"\xff\xfe", b"\xfe\xff")):
        raise _refuse(name, "not a PDF and not plain text (binary or UTF-16 content)")
    try:
        data.decode("utf-8")
    except UnicodeDecodeError as error:
        line = data.count(b"\n", 0, error.start) + 1
        raise _refuse(name, "not a PDF and not UTF-8 text", line=line) from None
    text = data.removeprefix(b"\xef\xbb\xbf")  # a BOM hides no markup, and is no content
    if not text.strip():
        raise _refuse(name, "the document is empty")
    if _MARKUP_START.match(text):
        raise _refuse(name, "HTML, SVG or XML is not accepted: give a PDF or plain text/Markdown")
    active = _ACTIVE_CONTENT.search(data)
    if active:
        line = data.count(b"\n", 0, active.start()) + 1
        raise _refuse(name, "scripts and embedded objects are not accepted in documents", line)
    return Checked("text/markdown; charset=utf-8", {})


def _check_member_path(archive: str, member: str) -> None:
    if not member or "\x00" in member:
        raise _refuse(archive, "a member has an empty or invalid name")
    if member.startswith(("/", "\\")) or re.match(r"^[A-Za-z]:", member):
        raise _refuse(archive, f"member {member!r} has an absolute path")
    parts = PurePosixPath(member.replace("\\", "/")).parts
    if ".." in parts:
        raise _refuse(archive, f"member {member!r} climbs out of the archive (..)")
    if member.lower().endswith(NESTED_ARCHIVE_SUFFIXES):
        raise _refuse(archive, f"member {member!r} is an archive: nested archives are not accepted")


def _is_archive(head: bytes) -> bool:
    return bool(_ARCHIVE_MAGIC.match(head)) or head[257:262] == b"ustar"


def _check_member_content(archive: str, member: str, head: bytes) -> None:
    if _is_archive(head):
        raise _refuse(archive, f"member {member!r} is an archive: nested archives are not accepted")


class _Bounds:
    """The unpacked-size bounds of one archive, checked on running counts."""

    def __init__(self, name: str, limit: int):
        self.name, self.limit = name, limit

    def check(self, unpacked: int, packed: int, what: str = "") -> None:
        """unpacked: bytes unpacked so far; packed: the compressed bytes they came from."""
        if unpacked > self.limit:
            raise _refuse(self.name, f"{what}unpacks to more than {self.limit} bytes")
        if unpacked > RATIO_FREE_BYTES and unpacked > MAX_COMPRESSION_RATIO * packed:
            reason = f"{what}unpacks to more than {MAX_COMPRESSION_RATIO}× its size (a bomb?)"
            raise _refuse(self.name, reason)


def _check_count(archive: str, count: int) -> None:
    if count > MAX_ARCHIVE_MEMBERS:
        raise _refuse(archive, f"more than {MAX_ARCHIVE_MEMBERS} members")


def _zip_directory(source: BinaryIO, name: str) -> None:
    """Refuse a zip whose central directory is too big or lists too many members, before
    `zipfile.ZipFile()` turns every entry into an object (2 million empty members: 1.15 GB).

    The end record is read by zipfile's own function (ZIP64 record and locator included) and
    the directory located and walked exactly as `ZipFile()` then does, so that what is counted
    here is what it would build. The walk reads only the fixed part of each entry and stops at
    the first entry over the limit, whatever count the end record claims.
    """
    try:
        end = zipfile._EndRecData(source)
    except (OSError, zipfile.BadZipFile) as error:
        raise _refuse(name, f"not a readable zip archive ({error})") from None
    if not end:
        return  # ZipFile() refuses it, with its own words
    _check_count(name, end[zipfile._ECD_ENTRIES_TOTAL])
    size = end[zipfile._ECD_SIZE]
    if size > MAX_CENTRAL_DIRECTORY_BYTES:
        reason = f"its member list takes more than {MAX_CENTRAL_DIRECTORY_BYTES} bytes"
        raise _refuse(name, reason)
    start = end[zipfile._ECD_LOCATION] - size
    if end[zipfile._ECD_SIGNATURE] == zipfile.stringEndArchive64:
        start -= zipfile.sizeEndCentDir64 + zipfile.sizeEndCentDir64Locator
    if start < 0:
        return
    source.seek(start)
    directory = source.read(size)
    count = offset = 0
    header = zipfile.sizeCentralDir
    while offset < len(directory):
        count += 1
        _check_count(name, count)
        if offset + header > len(directory):
            return  # truncated: ZipFile() says so
        lengths = struct.unpack_from("<3H", directory, offset + 28)
        offset += header + sum(lengths)


def _check_zip(source: BinaryIO, name: str, limit: int) -> Checked:
    _zip_directory(source, name)
    source.seek(0, io.SEEK_END)
    size = source.tell()
    source.seek(0)
    try:
        archive = zipfile.ZipFile(source)
        members = archive.infolist()
    except _UNREADABLE as error:
        raise _refuse(name, f"not a readable zip archive ({error})") from None
    if not members:
        raise _refuse(name, "the archive is empty")  # as for a tar
    _check_count(name, len(members))
    bounds = _Bounds(name, limit)
    unpacked = packed = 0
    for info in members:
        _check_member_path(name, info.filename)
        mode = info.external_attr >> 16
        if (mode & 0o170000) == 0o120000:
            raise _refuse(name, f"member {info.filename!r} is a symbolic link")
        if info.flag_bits & 0x1:
            raise _refuse(name, f"member {info.filename!r} is encrypted")
        bounds.check(info.file_size, info.compress_size, f"member {info.filename!r} ")
        unpacked += info.file_size
        # Members that claim more compressed bytes than the file holds overlap (a bomb).
        packed = min(packed + info.compress_size, size)
        bounds.check(unpacked, packed)
    for info in members:  # only once every header passed: a bomb is never opened
        if not info.is_dir():
            try:
                with archive.open(info) as member:
                    head = member.read(_SNIFF_BYTES)
            except _UNREADABLE as error:
                reason = f"member {info.filename!r} cannot be read ({error})"
                raise _refuse(name, reason) from None
            _check_member_content(name, info.filename, head)
    return Checked("application/zip", {"members": len(members), "unpacked_bytes": unpacked})


class _CountingReader(io.RawIOBase):
    """A stream that counts the bytes read through it and calls `after` on each chunk, so a
    bound is checked at the first chunk over it (tar bombs are never decompressed whole)."""

    def __init__(self, stream: BinaryIO, after: Callable[[], None] | None = None):
        self._stream, self._after, self.count = stream, after, 0

    def readable(self) -> bool:
        return True

    def readinto(self, buffer: memoryview) -> int:
        chunk = self._stream.read(len(buffer))
        self.count += len(chunk)
        if self._after is not None:
            self._after()
        buffer[: len(chunk)] = chunk
        return len(chunk)


def _decompressor(head: bytes, source: BinaryIO) -> BinaryIO | None:
    if head.startswith(b"\x1f\x8b"):
        return gzip.GzipFile(fileobj=source)
    if head.startswith(b"BZh"):
        return bz2.BZ2File(source)
    if head.startswith(b"\xfd7zXZ\x00"):
        # LZMAFile's own reader (concatenated streams, trailing zeros), which LZMAFile gives
        # no way to pass a memory limit to.
        raw = _compression.DecompressReader(
            source, lzma.LZMADecompressor, lzma.LZMAError, memlimit=MAX_XZ_DECODER_BYTES
        )
        return io.BufferedReader(raw)
    return None


def _check_tar(source: BinaryIO, head: bytes, name: str, limit: int) -> Checked:
    bounds = _Bounds(name, limit)
    packed = _CountingReader(source)
    stream = _decompressor(head, packed)
    raw = _CountingReader(
        stream if stream is not None else packed,
        lambda: bounds.check(raw.count, packed.count),
    )
    count = unpacked = 0
    try:
        buffered = io.BufferedReader(raw, _TAR_READ_BYTES)
        with tarfile.open(fileobj=buffered, mode="r|", bufsize=_TAR_READ_BYTES) as archive:
            for member in archive:
                count += 1
                _check_count(name, count)
                _check_member_path(name, member.name)
                if member.issym() or member.islnk():
                    raise _refuse(name, f"member {member.name!r} is a link")
                if not (member.isfile() or member.isdir()):
                    raise _refuse(name, f"member {member.name!r} is a device or special file")
                unpacked += member.size
                # What the headers claim is bounded before it is read.
                if unpacked > limit:
                    raise _refuse(name, f"unpacks to more than {limit} bytes")
                if member.isfile():
                    content = archive.extractfile(member)
                    _check_member_content(name, member.name, content.read(_SNIFF_BYTES))
    except UploadRefused:
        raise
    except (tarfile.TarError, EOFError, OSError, zlib.error, lzma.LZMAError) as error:
        raise _refuse(name, f"not a readable tar archive ({error})") from None
    if count == 0:
        raise _refuse(name, "the archive is empty")
    return Checked("application/x-tar", {"members": count, "unpacked_bytes": unpacked})


def check_archive(
    data: bytes | BinaryIO, name: str, *, max_unpacked: int = MAX_UNPACKED_BYTES
) -> Checked:
    """A zip or a (compressed) tar, judged by its magic bytes, never extracted; refused when
    its members would unpack to more than `max_unpacked` bytes, or to more than
    MAX_COMPRESSION_RATIO times the compressed bytes they come from.

    data: the archive's bytes, or a seekable binary file (read from its start).
    """
    source = io.BytesIO(data) if isinstance(data, bytes | bytearray | memoryview) else data
    source.seek(0)
    head = source.read(_SNIFF_BYTES)
    source.seek(0)
    if head.startswith((b"PK\x03\x04", b"PK\x05\x06")):
        return _check_zip(source, name, max_unpacked)
    compressed = head.startswith((b"\x1f\x8b", b"BZh", b"\xfd7zXZ\x00"))
    if compressed or head[257:262] == b"ustar":
        return _check_tar(source, head, name, max_unpacked)
    raise _refuse(name, "not a zip or tar archive (.zip, .tar, .tar.gz, .tar.bz2, .tar.xz)")
